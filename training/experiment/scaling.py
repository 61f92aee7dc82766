"""The data-scaling curve: several ``experiment transfer`` runs, one per pre-training size.

Each run folder (``experiment transfer --views N --out RUN_N``) holds a ``results.json``;
:func:`scaling_points` reads one value per (size, arm, evaluation, alignment, metric) from
them: the mean and s.d. over seeds, with the 95 % bootstrap interval where the run has one.
:func:`scaling_markdown` writes the tables (rows: arms, columns: sizes) and
:func:`scaling_plot` one panel per headline metric against the number of views (log axis).

    python -m training experiment scaling RUN_300 RUN_3000 RUN_10000 --out runs/scaling

Nothing is retrained or re-evaluated here: a point is exactly what its run reported.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from synthgen.errors import UsageError

#: Depth metrics read from every run's per-image evaluations (``arms[arm]["evals"]``).
DEPTH_METRICS = ("abs_rel", "rmse", "delta1")
#: People-level keys of the held-out synthgen crowd (``arms[arm]["people"]``): median over people.
PEOPLE_METRICS = ("ground_error_m_median", "depth_rel_median", "spearman")
#: Distance bins of the held-out crowd reported on their own (issue 23's targets are per bin).
PEOPLE_BINS = ("10-25 m", "25-50 m")
#: People-v1 keys (``people_v1[set]["models"]``), averaged over seeds.
PEOPLE_V1_METRICS = ("error_3d_median", "depth_abs_rel", "spearman")
#: Lower is better, except for these.
HIGHER_IS_BETTER = frozenset({"delta1", "delta2", "delta3", "spearman"})

#: The panels of the plot: (source, alignment, metric), where they exist in the runs.
HEADLINE = (("pre_zs_outdoor_lidar", "lsq", "abs_rel"),
            ("pre_zs_outdoor_lidar", "none", "abs_rel"),
            ("pre_people", "none", "ground_error_m_median [10-25 m]"),
            ("pre_people", "none", "ground_error_m_median [25-50 m]"),
            ("pre_people", "none", "spearman"),
            ("pv1_pretrain:street_people", "metric", "depth_abs_rel"),
            ("pv1_pretrain:street_people", "metric", "spearman"),
            ("eval", "none", "abs_rel"),
            ("zeroshot", "none", "abs_rel"))


def load_runs(paths: list[str | Path]) -> list[tuple[int, dict[str, Any], Path]]:
    """``(views, results, folder)`` of each run folder, sorted by views.

    ``views`` is the run's ``--views`` (or, without it, every pre-training frame it used).
    Raises :class:`UsageError` naming the folder when a run has no readable ``results.json``
    or two runs have the same size.
    """
    runs = []
    for p in paths:
        folder = Path(p)
        path = folder / "results.json" if folder.is_dir() else folder
        try:
            results = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise UsageError(f"{p}: no results.json (not an 'experiment transfer' folder, or it has not "
                             f"finished an arm yet)") from None
        except (OSError, ValueError) as exc:
            raise UsageError(f"{p}: cannot read results.json: {exc}") from None
        if results.get("experiment") != "transfer" or "arms" not in results:
            raise UsageError(f"{p}: results.json is not from 'experiment transfer'")
        runs.append((run_views(results), results, path.parent))
    sizes = [v for v, _, _ in runs]
    if len(set(sizes)) != len(sizes):
        dup = sorted({v for v in sizes if sizes.count(v) > 1})
        raise UsageError(f"two runs pre-trained on the same number of views ({dup}): give one run per size")
    return sorted(runs, key=lambda r: r[0])


def run_views(results: dict[str, Any]) -> int:
    """Pre-training views of a run: ``--views`` when given, else all its synthetic frames."""
    views = results.get("views") or {}
    if views.get("n"):
        return int(views["n"])
    frames = (results.get("data") or {}).get("synthetic_frames") or {}
    return int(sum(frames.values()))


def scaling_points(runs: list[tuple[int, dict[str, Any], Path]]) -> list[dict[str, Any]]:
    """One row per (views, arm, source, align, metric) that a run reported.

    Each row: ``views``, ``arm``, ``label``, ``source`` (an evaluation name such as
    ``pre_zs_outdoor_lidar``, ``pre_people`` / ``people`` for the held-out crowd, or
    ``pv1_PHASE:SET`` for a people-v1 set), ``align``, ``metric``, ``mean``, ``sd``,
    ``n_seeds`` and ``ci95`` (``[lo, hi]`` or None).
    """
    rows: list[dict[str, Any]] = []
    for views, results, _ in runs:
        for arm, entry in results["arms"].items():
            base = {"views": views, "arm": arm, "label": entry.get("label", arm), "n_seeds": entry.get("n_seeds", 0)}
            for source, by_align in (entry.get("evals") or {}).items():
                for align in ("none", "median", "lsq"):
                    block = by_align.get(align)
                    if not isinstance(block, dict):
                        continue
                    for metric in DEPTH_METRICS:
                        if metric in block.get("mean", {}):
                            rows.append({**base, "source": source, "align": align, "metric": metric,
                                         "mean": block["mean"][metric], "sd": block.get("sd", {}).get(metric),
                                         "ci95": (block.get("ci95") or {}).get(metric)})
            for source, by_align in (entry.get("people") or {}).items():
                for align, p in by_align.items():
                    for metric in (m for m in PEOPLE_METRICS if m in p):
                        rows.append({**base, "source": source, "align": align, "metric": metric,
                                     "mean": p[metric][0], "sd": p[metric][1], "ci95": None})
                        for b in PEOPLE_BINS:
                            if b in p.get("by_distance", {}) and metric in p["by_distance"][b]:
                                m, s = p["by_distance"][b][metric]
                                rows.append({**base, "source": source, "align": align, "metric": f"{metric} [{b}]",
                                             "mean": m, "sd": s, "ci95": None})
        rows.extend(_people_v1_rows(views, results))
    return rows


def _people_v1_rows(views: int, results: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for name, block in (results.get("people_v1") or {}).items():
        groups: dict[tuple[str, str, str, str], list[float]] = {}
        for model in block.get("models", []):
            for align, summary in model["by_align"].items():
                for metric in PEOPLE_V1_METRICS:
                    value = summary.get(metric)
                    if value is not None and math.isfinite(value):
                        groups.setdefault((model["arm"], model["phase"], align, metric), []).append(value)
        for (arm, phase, align, metric), values in groups.items():
            entry = results["arms"].get(arm, {})
            rows.append({"views": views, "arm": arm, "label": entry.get("label", arm), "n_seeds": len(values),
                         "source": f"pv1_{phase}:{name}", "align": align, "metric": metric,
                         "mean": float(np.mean(values)), "sd": float(np.std(values, ddof=1)) if len(values) > 1 else 0.0,
                         "ci95": None})
    return rows


def _cell(row: dict[str, Any] | None) -> str:
    if row is None or row["mean"] is None or not math.isfinite(row["mean"]):
        return "-"
    text = f"{row['mean']:.3f}"
    if row["n_seeds"] > 1 and row["sd"] is not None and math.isfinite(row["sd"]):
        text += f" ± {row['sd']:.3f}"
    if row.get("ci95"):
        text += f" [{row['ci95'][0]:.3f}, {row['ci95'][1]:.3f}]"
    return text


def scaling_markdown(rows: list[dict[str, Any]], runs: list[tuple[int, dict[str, Any], Path]]) -> str:
    """``scaling.md``: the runs, then one table per (source, align, metric): arms by sizes."""
    sizes = sorted({r["views"] for r in rows} | {v for v, _, _ in runs})
    lines = ["# Data-scaling curve", "",
             "One `experiment transfer` run per pre-training size (`--views N`, whole builds in a seeded order). "
             "Cells: mean ± s.d. over seeds [95 % bootstrap CI over images, where the run has one]. "
             "↓ lower is better, ↑ higher.", "",
             "| views | run | budget | seeds | arms |", "|---|---|---|---|---|"]
    for views, results, folder in runs:
        lines.append(f"| {views} | `{folder}` | {results.get('budget')} | {len(results.get('seeds', []))} | "
                     f"{', '.join(results['arms'])} |")
    lines.append("")
    keys = sorted({(r["source"], r["align"], r["metric"]) for r in rows})
    index = {(r["source"], r["align"], r["metric"], r["arm"], r["views"]): r for r in rows}
    labels = {r["arm"]: r["label"] for r in rows}
    for source, align, metric in keys:
        arrow = "↑" if metric.split(" ")[0] in HIGHER_IS_BETTER else "↓"
        lines += [f"## `{source}`, {align}, {metric} {arrow}", "",
                  "| arm | " + " | ".join(f"{v} views" for v in sizes) + " |", "|---|" + "---|" * len(sizes)]
        for arm in sorted(labels):
            cells = [_cell(index.get((source, align, metric, arm, v))) for v in sizes]
            if any(c != "-" for c in cells):
                lines.append(f"| ({arm}) {labels[arm]} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def scaling_plot(rows: list[dict[str, Any]], path: str | Path) -> list[tuple[str, str, str]]:
    """Write the headline panels (:data:`HEADLINE` present in ``rows``) to ``path``; returns them.

    One line per arm, metric against views on a log axis, error bars one s.d. over seeds.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    have = {(r["source"], r["align"], r["metric"]) for r in rows}
    panels = [key for key in HEADLINE if key in have]
    if not panels:
        panels = sorted(have)[:4]
    sizes = sorted({r["views"] for r in rows})
    cols = min(4, max(1, len(panels)))
    nrows = max(1, math.ceil(len(panels) / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.4 * nrows), squeeze=False)
    for ax, (source, align, metric) in zip(axes.ravel(), panels):
        for arm in sorted({r["arm"] for r in rows}):
            pts = sorted((r["views"], r["mean"], r["sd"] or 0.0) for r in rows
                         if (r["source"], r["align"], r["metric"], r["arm"]) == (source, align, metric, arm)
                         and r["mean"] is not None and math.isfinite(r["mean"]))
            if pts:
                x, y, e = map(np.asarray, zip(*pts))
                ax.errorbar(x, y, yerr=e, marker="o", capsize=3, label=f"({arm})")
        ax.set_xscale("log")
        ax.set_xticks(sizes, [str(v) for v in sizes])   # the run sizes, not powers of ten
        ax.minorticks_off()
        ax.set_xlabel("pre-training views")
        arrow = "↑" if metric.split(" ")[0] in HIGHER_IS_BETTER else "↓"
        ax.set_title(f"{source}\n{align}, {metric} {arrow}", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    for ax in axes.ravel()[len(panels):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return panels


def run_scaling_cli(args: Any) -> int:
    """``experiment scaling RUN [RUN ...] --out DIR``: scaling.md, scaling.json, scaling.png."""
    if len(args.runs) < 2:
        raise UsageError(f"experiment scaling: give at least two runs (got {len(args.runs)})")
    runs = load_runs(args.runs)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    rows = scaling_points(runs)
    out.mkdir(parents=True, exist_ok=True)
    (out / "scaling.json").write_text(json.dumps({"runs": [{"views": v, "path": str(f)} for v, _, f in runs],
                                                  "points": rows}, indent=1) + "\n", encoding="utf-8")
    (out / "scaling.md").write_text(scaling_markdown(rows, runs) + "\n", encoding="utf-8")
    panels = scaling_plot(rows, out / "scaling.png")
    print(f"experiment scaling: {len(runs)} runs ({', '.join(str(v) for v, _, _ in runs)} views), "
          f"{len(rows)} points, {len(panels)} panels -> {out}/scaling.md, scaling.json, scaling.png")
    return 0
