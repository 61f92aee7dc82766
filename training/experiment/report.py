"""The transfer experiment's report: aggregation over seeds, bootstrap intervals, paired
comparisons, the people table, ``results.md`` and the plots (see :mod:`training.experiment.run`)."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np



from .people_v1 import people_v1_markdown
from .plan import (ALIGNS, ARMS, BOOTSTRAP_SEED, CI_METRICS, CONTRASTS, EVAL_VERSION, KEY_METRICS,
                   N_SAMPLE_IMAGES, PRETRAIN_ENCODING, REAL_MAX_DEPTH, TABLE_METRICS, Plan, _fmt_s)


def _predictions(ckpt: Path, source: Any, device: str | None, size: tuple[int, int],
                 n: int | None = None) -> list[np.ndarray]:
    import cv2

    from ..eval.inference import Predictor

    pred = Predictor(ckpt, device=device)
    out = []
    for i in range(len(source) if n is None else min(n, len(source))):
        s = source.load(i)
        d = pred.predict(s.rgb, None)
        out.append(cv2.resize(d, size, interpolation=cv2.INTER_LINEAR))
    return out


# ----------------------------------------------------------------------------- aggregation

def _mean_sd(values: list[float]) -> tuple[float, float]:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=np.float64)
    if v.size == 0:
        return float("nan"), float("nan")
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0


def _per_image_means(by_seed: dict[str, Any], name: str, align: str, metric: str,
                     seeds: list[str]) -> dict[str, float]:
    """``{image key: metric averaged over seeds}`` for the images every given seed evaluated."""
    tables = []
    for s in seeds:
        ev = by_seed[s]["evals"].get(name)
        if ev is None:
            return {}
        per = ev["by_align"][align]["per_image"]
        tables.append({k: v[metric] for k, v in per.items() if v is not None and v.get(metric) is not None})
    if not tables:
        return {}
    keys = set(tables[0]).intersection(*tables[1:])
    return {k: float(np.mean([t[k] for t in tables])) for k in sorted(keys)}


def _eval_names(runs: dict[str, dict[str, Any]]) -> list[str]:
    names: list[str] = []
    for by_seed in runs.values():
        for rec in by_seed.values():
            for n in rec["evals"]:
                if n not in names:
                    names.append(n)
    order = {"eval": 0, "zeroshot": 1}
    return sorted(names, key=lambda n: (order.get(n, 2), n.startswith("pre_"), n))


def aggregate(plan: Plan, runs: dict[str, dict[str, Any]], summary: dict[str, Any]) -> dict[str, Any]:
    """Per arm and evaluation: mean / s.d. over seeds, bootstrap CIs over images; paired comparisons to (a)."""
    from ..eval.metrics import bootstrap_ci

    nb = plan.n_bootstrap
    arms: dict[str, Any] = {}
    names = _eval_names(runs)
    for arm in plan.arms:
        by_seed = runs.get(arm)
        if not by_seed:
            continue
        seeds = [str(s) for s in plan.seeds if str(s) in by_seed]
        recs = [by_seed[s] for s in seeds]
        entry: dict[str, Any] = {"label": ARMS[arm]["label"], "n_seeds": len(seeds), "seeds": [int(s) for s in seeds],
                                 "mean": {}, "sd": {}, "per_seed": {s: by_seed[s]["metrics"] for s in seeds},
                                 "time_s": {k: float(np.mean([r.get(k, 0.0) for r in recs]))
                                            for k in ("pretrain_s", "finetune_s", "eval_s", "total_s")},
                                 "evals": {}, "people": {}}
        for name in names:
            have = [s for s in seeds if name in by_seed[s]["evals"]]
            if not have:
                continue
            ev_entry: dict[str, Any] = {"n_seeds": len(have), "seeds": [int(s) for s in have]}
            for align in ALIGNS:
                a_entry: dict[str, Any] = {"mean": {}, "sd": {}, "ci95": {}, "per_seed": {}}
                for s in have:
                    a_entry["per_seed"][s] = by_seed[s]["evals"][name]["by_align"][align]["metrics"]
                for k in TABLE_METRICS:
                    a_entry["mean"][k], a_entry["sd"][k] = _mean_sd([a_entry["per_seed"][s][k] for s in have])
                for k in CI_METRICS:
                    per_img = _per_image_means(by_seed, name, align, k, have)
                    _, lo, hi = bootstrap_ci(np.asarray(list(per_img.values())), nb, seed=BOOTSTRAP_SEED)
                    a_entry["ci95"][k] = [lo, hi]
                a_entry["n_images"] = len(_per_image_means(by_seed, name, align, "abs_rel", have))
                ev_entry[align] = a_entry
            entry["evals"][name] = ev_entry
            if "people_by_align" in by_seed[have[0]]["evals"][name]:
                entry["people"][name] = _people_aggregate([by_seed[s]["evals"][name] for s in have])
        ev = entry["evals"]["eval"]["none"]
        entry["mean"], entry["sd"], entry["ci95"] = ev["mean"], ev["sd"], ev["ci95"]
        if "zeroshot" in entry["evals"]:
            zs = entry["evals"]["zeroshot"]["none"]
            entry["zeroshot_mean"], entry["zeroshot_sd"] = zs["mean"], zs["sd"]
        arms[arm] = entry
    paired: dict[str, Any] = {}
    contrasts: dict[str, Any] = {}
    comparisons: dict[str, Any] = {}
    people_evals = [n for n in names if "people_by_align" in _first_eval(runs, n)]
    for name in [n for n in names if n not in people_evals]:
        # against (a): the fine-tuned evaluations only ((a) has no pre-trained generator)
        if "a" in arms and not name.startswith("pre_") and name != "zeroshot":
            paired[name] = {align: {arm: cmp for arm in arms if arm != "a"
                                    for cmp in [_paired(runs, arms, arm, "a", name, align, nb)] if cmp}
                            for align in ALIGNS}
        # one change at a time: fine-tuned and pre-trained alike
        for align in ALIGNS:
            for cid, (refs, change, *named) in CONTRASTS.items():
                arm = named[0] if named else cid
                ref = next((r for r in refs if r in arms), None)
                cmp = _paired(runs, arms, arm, ref, name, align, nb) if arm in arms and ref else None
                if cmp:
                    contrasts.setdefault(name, {}).setdefault(align, {})[cid] = {"arm": arm, "ref": ref,
                                                                                 "change": change, **cmp}
    for arm, c in paired.get("eval", {}).get("none", {}).items():
        comparisons[arm] = {k: c[k] for k in KEY_METRICS}
    d = {"synthetic": plan.synth_paths, "real": str(plan.real), "real_kind": plan.real_kind,
         "real_test_path": str(plan.real_test_path or plan.real),
         "real_train": _keys_or_count(plan.real_train), "real_test": _keys_or_count(plan.real_test),
         "synthetic_frames": {k: len(v) for k, v in plan.synth_sources.items()},
         "zero_shot": {k: {"path": plan.zero_shot_paths[k], "n_images": len(v),
                           "max_depth": float(getattr(v, "default_max_depth", REAL_MAX_DEPTH))}
                       for k, v in plan.zero_shot.items()},
         "people_test": None if plan.people_test is None else {"path": str(plan.people_test_path),
                                                                "frames": len(plan.people_test),
                                                                "limit": plan.people_limit,
                                                                **_held_out(plan)}}
    return {"experiment": "transfer", "budget": plan.budget, "budget_settings": summary, "seeds": plan.seeds,
            "arms_run": plan.arms, "arms_finished": {a: e["seeds"] for a, e in arms.items()},
            "skipped": plan.skipped, "command": plan.command, "data": d,
            "evaluation": {"mask": "ones", "min_depth": 1e-3, "max_depth": plan.real_max_depth,
                           "eigen_crop": plan.eigen_crop, "resolution": "native (prediction resized back)",
                           "aligns": list(ALIGNS), "bootstrap": {"resamples": plan.n_bootstrap,
                                                                 "seed": BOOTSTRAP_SEED, "level": 0.95},
                           "eval_version": EVAL_VERSION},
            "pretrain_encoding": PRETRAIN_ENCODING, "views": plan.views,
            "hold_out": plan.hold_out, "arms": arms, "comparisons_vs_a": comparisons,
            "paired_vs_a": paired, "contrasts": contrasts}


def _views_text(views: dict[str, Any] | None) -> str:
    if not views:
        return "all views of the pre-training set"
    return (f"{views['n']} views per pre-training set, by whole builds "
            f"({', '.join(f'{k}: {v} groups' for k, v in views['groups'].items())})")


def _hold_out_text(hold_out: dict[str, Any] | None) -> str:
    if not hold_out:
        return ""
    removed = ", ".join(f"{k}: {v} frames" for k, v in hold_out["removed"].items())
    return f", preset `{hold_out['preset']}` left out ({removed})"


def _paired(runs: dict[str, dict[str, Any]], arms: dict[str, Any], arm: str, ref: str, name: str, align: str,
            nb: int) -> dict[str, Any] | None:
    """Arm ``arm`` against arm ``ref`` on evaluation ``name``: the paired bootstrap of the per-image
    differences, per-image metrics averaged over the seeds both have; None when they share none."""
    from ..eval.metrics import bootstrap_ci

    common = [str(s) for s in arms[arm]["seeds"] if s in arms[ref]["seeds"]
              and name in runs[arm][str(s)]["evals"] and name in runs[ref][str(s)]["evals"]]
    if not common:
        return None
    cmp: dict[str, Any] = {"n_seeds": len(common)}
    for k in CI_METRICS:
        x = _per_image_means(runs[arm], name, align, k, common)
        r = _per_image_means(runs[ref], name, align, k, common)
        keys = sorted(set(x) & set(r))
        diff, lo, hi = bootstrap_ci(np.asarray([x[q] - r[q] for q in keys]), nb, seed=BOOTSTRAP_SEED)
        better = diff > 0 if k.startswith("delta") else diff < 0
        beyond = bool(np.isfinite(lo) and (lo > 0 or hi < 0))
        spread = arms[arm]["evals"][name][align]["sd"][k] + arms[ref]["evals"][name][align]["sd"][k]
        cmp[k] = {"diff": diff, "ci95": [lo, hi], "n_images": len(keys),
                  "verdict": ("better" if better else "worse") if beyond else "within CI",
                  "spread": spread, "beyond_seed_spread": bool(len(common) >= 2 and abs(diff) > spread)}
    return cmp


def _render_configs(source: Any) -> list[dict[str, Any]]:
    """The render configs (``dataset.json["config"]``) of a synthgen source or mix (or a subset of one)."""
    subs = getattr(source, "sources", None) or [source]
    out = []
    for s in subs:
        ds = getattr(s, "dataset", None)
        out.append(dict(getattr(ds, "header", {}).get("config", {}) or {}) if ds is not None else {})
    return out


def _presets_of(config: dict[str, Any]) -> list[str]:
    """The presets a render config drew from: its ``--scene``, or each preset of a mix."""
    if config.get("scene_weights"):
        return list(config["scene_weights"])
    if config.get("scene") == "mix":   # a header without weights (synthgen always writes them): every shipped preset
        from synthgen.scene.catalog import available_presets

        return list(available_presets())
    return [str(config.get("scene"))]


def _held_out(plan: Plan) -> dict[str, Any]:
    """Preset and seed of the people test set, and whether they differ from every pre-training dataset's."""
    test = _render_configs(plan.people_test)[0]
    pre = [c for src in plan.synth_sources.values() for c in _render_configs(src)]
    left_out = None if plan.hold_out is None else plan.hold_out["preset"]   # --hold-out-preset
    presets = sorted({name for c in pre for name in _presets_of(c)} - {left_out})
    seeds = sorted({c.get("seed") for c in pre if c.get("seed") is not None})
    return {"preset": test.get("scene"), "seed": test.get("seed"), "pretrain_presets": presets,
            "pretrain_seeds": seeds, "preset_held_out": str(test.get("scene")) not in presets,
            "seed_held_out": test.get("seed") not in seeds}


def _first_eval(runs: dict[str, dict[str, Any]], name: str) -> dict[str, Any]:
    for by_seed in runs.values():
        for rec in by_seed.values():
            if name in rec["evals"]:
                return rec["evals"][name]
    return {}


def _keys_or_count(source: Any) -> Any:
    if len(source) > 20:
        return len(source)
    return [source.load(i).key for i in range(len(source))]


def _people_aggregate(evs: list[dict[str, Any]]) -> dict[str, Any]:
    """People-level summaries over seeds: mean ± s.d. of each seed's median / p90."""
    from ..eval.people import ERROR_KEYS

    out: dict[str, Any] = {}
    for align in evs[0]["people_by_align"]:
        sums = [e["people_by_align"][align] for e in evs]

        def agg(groups: list[dict[str, Any]]) -> dict[str, Any]:
            g: dict[str, Any] = {"count": int(np.mean([x["count"] for x in groups]))}
            for k in ERROR_KEYS:
                for stat in ("median", "p90"):
                    g[f"{k}_{stat}"] = _mean_sd([x[k][stat] for x in groups])
            g["spearman"] = _mean_sd([x.get("spearman") for x in groups])
            return g

        entry = agg(sums)
        entry["by_distance"] = {b: agg([x["by_distance"][b] for x in sums]) for b in sums[0]["by_distance"]}
        entry["by_visibility"] = {b: agg([x["by_visibility"][b] for x in sums])
                                  for b in sums[0]["by_visibility"] if all(b in x["by_visibility"] for x in sums)}
        out[align] = entry
    return out


def _cell(mean: float | None, sd: float | None, n: int, metric: str, ci: list | None = None) -> str:
    digits = 3 if metric != "silog" else 2
    if mean is None or not np.isfinite(mean):
        return "n/a"
    s = f"{mean:.{digits}f} ± {sd:.{digits}f}" if n > 1 else f"{mean:.{digits}f}"
    if ci is not None and ci[0] is not None and np.isfinite(ci[0]):
        s += f" [{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"
    return s


def results_table(results: dict[str, Any], zeroshot: bool = False, name: str | None = None, align: str = "none",
                  metrics: tuple[str, ...] = TABLE_METRICS, ci: bool = False) -> str:
    """Markdown table: one row per arm, mean ± s.d. over seeds (``ci``: and the 95 % bootstrap CI)."""
    name = name or ("zeroshot" if zeroshot else "eval")
    heads = [f"{k} {'↑' if k.startswith('delta') else '↓'}" for k in metrics]
    lines = ["| arm | " + " | ".join(heads) + " |", "|---|" + "---|" * len(heads)]
    for arm, e in results["arms"].items():
        ev = e.get("evals", {}).get(name)
        if ev is None:
            continue
        a = ev[align]
        cells = [_cell(a["mean"][k], a["sd"][k], ev["n_seeds"], k, a["ci95"].get(k) if ci else None) for k in metrics]
        lines.append(f"| ({arm}) {e['label']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


ALIGN_TEXT = {"none": "metric (no alignment)", "median": "per-image median scaling",
              "lsq": "per-image least-squares scale and shift in disparity (MiDaS protocol)"}


def _eval_title(name: str, results: dict[str, Any]) -> str:
    d = results["data"]
    if name == "eval":
        return f"Fine-tuned on real, tested on the held-out real images ({d['real_kind']})"
    if name == "zeroshot":
        return "Pre-trained only, zero-shot on the held-out real images (before fine-tuning)"
    pre = name.startswith("pre_")
    base = name[4:] if pre else name
    if base.startswith("zs_"):
        return (f"Zero-shot on {base[3:]} ({'pre-trained generators, before fine-tuning' if pre else 'the fine-tuned models'})")
    return name


def _paired_table(results: dict[str, Any], name: str, align: str, key: str = "paired_vs_a") -> list[str]:
    """Rows of one paired table: ``key`` is ``paired_vs_a`` (every arm against (a)) or ``contrasts``."""
    comp = results.get(key, {}).get(name, {}).get(align, {})
    if not comp:
        return []
    lines = ["| arm | " + " | ".join(f"Δ{k}" for k in KEY_METRICS) + " |", "|---|" + "---|" * len(KEY_METRICS)]
    for arm, c in comp.items():
        cells = []
        for k in KEY_METRICS:
            x = c[k]
            lo, hi = x["ci95"]
            ci = f" [{lo:+.3f}, {hi:+.3f}]" if lo is not None and np.isfinite(lo) else ""
            cells.append(f"{x['diff']:+.3f}{ci} **{x['verdict']}**" if x["verdict"] != "within CI"
                         else f"{x['diff']:+.3f}{ci} within CI")
        change = f" ({c['change']})" if "change" in c else ""
        seeds = f"{c['n_seeds']} seed{'s' if c['n_seeds'] != 1 else ''}"
        lines.append(f"| ({c.get('arm', arm)}) vs ({c.get('ref', 'a')}){change}, {seeds} | " + " | ".join(cells)
                     + " |")
    return lines


def _beyond_sentences(results: dict[str, Any], key: str = "paired_vs_a") -> list[str]:
    out = []
    for name, by_align in results.get(key, {}).items():
        for align, comp in by_align.items():
            for arm, c in comp.items():
                for k in KEY_METRICS:
                    if c[k]["verdict"] != "within CI":
                        out.append(f"({c.get('arm', arm)}) {c[k]['verdict']} than ({c.get('ref', 'a')}) in {k} on {name} "
                                   f"({align}): {c[k]['diff']:+.3f}, 95 % CI [{c[k]['ci95'][0]:+.3f}, "
                                   f"{c[k]['ci95'][1]:+.3f}]"
                                   f"{'; also beyond the seed spread' if c[k]['beyond_seed_spread'] else ''}")
    return out


def _paired_section(results: dict[str, Any], key: str, title: str, intro: str) -> list[str]:
    """A ``results.md`` section of paired tables (``key``: ``paired_vs_a`` or ``contrasts``)."""
    paired = results.get(key) or {}
    if not paired:
        return []
    lines = [f"## {title}", "", intro, ""]
    for name in paired:
        for align in paired[name]:
            t = _paired_table(results, name, align, key=key)
            if t:
                lines += [f"{_eval_title(name, results)}, {ALIGN_TEXT[align]}:", ""] + t + [""]
    beyond = _beyond_sentences(results, key=key)
    lines += ["Differences beyond the 95 % intervals:", ""]
    lines += [f"* {s}" for s in beyond] if beyond else ["* none"]
    return lines + [""]


def people_markdown(results: dict[str, Any]) -> list[str]:
    rows = []
    for arm, e in results["arms"].items():
        for name, by_align in e.get("people", {}).items():
            for align, p in by_align.items():
                rows.append((arm, e, name, align, p))
    if not rows:
        return []
    pt = results["data"].get("people_test") or {}
    held = (f"preset `{pt.get('preset')}` ({'not' if pt.get('preset_held_out') else '**also**'} used in "
            f"pre-training: {', '.join(pt.get('pretrain_presets') or []) or '-'}), seed {pt.get('seed')} "
            f"({'differs from' if pt.get('seed_held_out') else '**equals one of**'} the pre-training seeds)")
    lines = ["## People-level errors on the held-out synthgen crowd test set", "",
             f"Data: `{pt.get('path')}` ({pt.get('frames')} frames{', first ' + str(pt['limit']) if pt.get('limit') else ''}; "
             f"{held}); "
             "gate fed the ROI. Per visible person: the median depth error over its instance pixels, and the "
             "ground-plane position error: the mask's pixels back-projected with the predicted depth (undistorted "
             "with the lens `dist` when present), projected to z = 0, per-axis median, distance to the true "
             "`position` (*foot*: only the lowest 10 % of the mask's rows). *Oracle*: the same estimator with the "
             "true depth (its floor). *ρ*: Spearman's rank correlation of the predicted and true person depths "
             "(medians over the instance pixels). Cells: mean ± s.d. over seeds of each seed's median (p90).", "",
             "| arm | model | align | people | ground m median | ground m p90 | foot m median | depth abs m median "
             "| depth rel median | oracle ground m | Spearman ρ |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for arm, e, name, align, p in rows:
        c = lambda k: _cell(*p[k], e["n_seeds"], "x")  # noqa: E731
        lines.append(f"| ({arm}) | {'pre-trained' if name.startswith('pre_') else 'fine-tuned'} | {align} | "
                     f"{p['count']} | {c('ground_error_m_median')} | {c('ground_error_m_p90')} | "
                     f"{c('foot_error_m_median')} | {c('depth_abs_m_median')} | {c('depth_rel_median')} | "
                     f"{c('oracle_ground_error_m_median')} | {c('spearman')} |")
    lines += ["", "Ground-plane error (median, metres) by true distance, metric depth:", ""]
    bins = list(rows[0][4]["by_distance"])
    lines += ["| arm | model | " + " | ".join(bins) + " |", "|---|---|" + "---|" * len(bins)]
    for arm, e, name, align, p in rows:
        if align != "none":
            continue
        cells = [f"{_cell(*p['by_distance'][b]['ground_error_m_median'], e['n_seeds'], 'x')} "
                 f"(n={p['by_distance'][b]['count']})" for b in bins]
        lines.append(f"| ({arm}) | {'pre-trained' if name.startswith('pre_') else 'fine-tuned'} | "
                     + " | ".join(cells) + " |")
    vbins = list(rows[0][4]["by_visibility"])
    if vbins:
        lines += ["", "Ground-plane error (median, metres) by visible fraction, metric depth:", "",
                  "| arm | model | " + " | ".join(vbins) + " |", "|---|---|" + "---|" * len(vbins)]
        for arm, e, name, align, p in rows:
            if align != "none":
                continue
            cells = [f"{_cell(*p['by_visibility'][b]['ground_error_m_median'], e['n_seeds'], 'x')} "
                     f"(n={p['by_visibility'][b]['count']})" if b in p["by_visibility"] else "n/a" for b in vbins]
            lines.append(f"| ({arm}) | {'pre-trained' if name.startswith('pre_') else 'fine-tuned'} | "
                         + " | ".join(cells) + " |")
    return lines + [""]


def results_markdown(results: dict[str, Any]) -> str:
    """The ``results.md`` report."""
    b = results["budget_settings"]
    ev = results["evaluation"]
    d = results["data"]
    n_seeds = len(results["seeds"])
    boot = ev["bootstrap"]
    lines = [f"# Transfer experiment ({results['budget']} budget)", "",
             f"Command: `{results['command']}`", "",
             f"Wall time of the last invocation: {_fmt_s(results.get('wall_time_s', float('nan')))}.", "",
             f"Seeds: {', '.join(map(str, results['seeds']))} (the same seed for pre-training and fine-tuning, "
             f"and across arms). Finished runs: "
             + ", ".join(f"({a}) {len(s)}/{n_seeds}" for a, s in results["arms_finished"].items()) + ".", "",
             f"Held-out real images ({d['real_kind']}, `{d['real_test_path']}`): {d['real_test']}; fine-tuning "
             f"images: {d['real_train']}.",
             f"Metrics per image at native resolution, then averaged; gate input all ones (`--mask ones`), depth "
             f"cap {ev['max_depth']:g} m, min {ev['min_depth']:g} m, Eigen crop {'on' if ev['eigen_crop'] else 'off'}.",
             "",
             f"Cells: mean ± sample s.d. over seeds (the seed spread) [95 % bootstrap interval over the test "
             f"images: per-image metrics averaged over the seeds, {boot['resamples']} resamples, rng seed "
             f"{boot['seed']}]. Alignments: " + "; ".join(f"`{a}` = {ALIGN_TEXT[a]}" for a in ev["aligns"]) +
             ". `lsq` fits s, t minimising sum((s/pred + t - 1/gt)^2) over the valid pixels, then evaluates "
             "1 / max(s/pred + t, 1/cap) in depth.", ""]
    names: list[str] = []
    for e in results["arms"].values():
        for n in e.get("evals", {}):
            if n not in names and not n.endswith("people"):
                names.append(n)
    order = {"eval": 0, "zeroshot": 1}
    names.sort(key=lambda n: (order.get(n, 2), n.startswith("pre_"), n))
    for name in names:
        lines += [f"## {_eval_title(name, results)}", ""]
        for align in ev["aligns"]:
            lines += [f"{ALIGN_TEXT[align][0].upper() + ALIGN_TEXT[align][1:]}:", "",
                      results_table(results, name=name, align=align, metrics=KEY_METRICS, ci=True), ""]
        lines += ["All metrics, metric depth (mean ± s.d. over seeds):", "",
                  results_table(results, name=name, align="none"), ""]
    lines += _paired_section(results, "paired_vs_a", "Paired differences to arm (a) (same images)",
                             "Δ = mean over images of (arm − (a)), per-image metrics averaged over the seeds both "
                             "have, [95 % paired bootstrap interval]. **better** / **worse**: the interval excludes "
                             "0 (beyond the interval); *within CI*: it does not.")
    lines += _paired_section(results, "contrasts", "One change at a time (paired, same images)",
                             "Each arm against the arm it differs from in one thing (the change in brackets), "
                             "computed like the comparisons to (a); the pre-trained generators are compared too. "
                             "(b) stands in for (g) anny people and (i) the cctv camera when those are not run.")
    lines += people_markdown(results)
    lines += people_v1_markdown(results)
    if results["skipped"]:
        lines += ["## Skipped", ""] + [f"* ({a}) {ARMS[a]['label']}: {why}" for a, why in results["skipped"].items()]
        lines.append("")
    lines += ["## Budget", "",
              f"* model: {json.dumps(b['model'])}; temporal arm (d): k = {b['temporal_frames (arm d)']} previous frames",
              f"* pre-training: {b['pretrain']['steps']} steps (batch {b['pretrain']['batch_size']}, "
              f"{b['pretrain']['epochs']} epochs of {b['pretrain']['samples_per_epoch'] or 'all'} samples), "
              f"{_views_text(results.get('views'))}{_hold_out_text(results.get('hold_out'))}; "
              f"encodings by recipe {json.dumps(results['pretrain_encoding'])}",
              f"* fine-tuning: {b['finetune']['steps']} steps (batch {b['finetune']['batch_size']}, "
              f"{b['finetune']['epochs']} epochs of {b['finetune']['samples_per_epoch'] or 'all'} samples), max depth "
              f"{ev['max_depth']:g} m, encoder frozen for the first {b['finetune']['freeze_encoder_epochs']} "
              f"epoch(s) in the pre-trained arms, new optimizers, discriminator re-initialised, "
              f"output remap `auto` (affine for linear -> linear, the exact output map for log -> linear)",
              "", "Mean wall time per arm and seed:", "",
              "| arm | pre-training | fine-tuning | evaluation | total |", "|---|---|---|---|---|"]
    for arm, e in results["arms"].items():
        t = e["time_s"]
        lines.append(f"| ({arm}) | {_fmt_s(t['pretrain_s']) if t['pretrain_s'] else '-'} | "
                     f"{_fmt_s(t['finetune_s'])} | {_fmt_s(t['eval_s'])} | {_fmt_s(t['total_s'])} |")
    lines += ["", "![curves](curves.png)", "", "![samples](samples.png)", ""]
    return "\n".join(lines)


# ----------------------------------------------------------------------------- plots

def _read_l1(csv_path: Path) -> tuple[np.ndarray, np.ndarray]:
    if not csv_path.is_file():
        return np.zeros(0), np.zeros(0)
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    return np.array([float(r["step"]) for r in rows]), np.array([float(r["G_L1"]) for r in rows])


def _smooth(y: np.ndarray, n: int = 9) -> np.ndarray:
    if y.size < n:
        return y
    k = np.ones(n) / n
    return np.convolve(np.pad(y, (n // 2, n - 1 - n // 2), mode="edge"), k, mode="valid")


def write_plots(plan: Plan, runs: dict[str, dict[str, Any]]) -> None:
    """``curves.png`` (ROI L1 per arm, mean over seeds) and ``samples.png`` (first finished seed's predictions
    on the first :data:`N_SAMPLE_IMAGES` held-out images)."""
    from synthgen.dataset.format import write_png

    from ..viz import colourize_depth, make_grid, save_figure

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for arm in [a for a in plan.arms if a in runs]:
            for ax, phase in zip(axes, ("pretrain", "finetune")):
                curves = [_read_l1(plan.out / "arms" / arm / f"seed{s}" / phase / "losses.csv") for s in runs[arm]]
                curves = [c for c in curves if c[0].size]
                if not curves:
                    continue
                n = min(c[0].size for c in curves)
                y = np.mean([c[1][:n] for c in curves], axis=0)
                ax.plot(curves[0][0][:n], _smooth(y), label=f"({arm}) {ARMS[arm]['label']}", linewidth=1.2)
        axes[0].set_title("pre-training on synthgen: ROI L1 x lambda (mean over seeds)")
        axes[1].set_title("fine-tuning on real: L1 x lambda (mean over seeds)")
        for ax in axes:
            ax.set_xlabel("step")
            ax.grid(alpha=0.3)
            if ax.lines:
                ax.legend(fontsize=7)
        fig.tight_layout()
        save_figure(fig, plan.out / "curves.png", dpi=80)
    except ImportError:  # pragma: no cover - matplotlib is a training extra
        pass
    # samples: rows = held-out images, columns = RGB | GT | each arm (first seed)
    import cv2

    w, h = 160, 120
    arms = [a for a in plan.arms if a in runs]
    preds = {}
    for arm in arms:
        seed = min(runs[arm], key=int)
        preds[arm] = _predictions(plan.out / "arms" / arm / f"seed{seed}" / "finetune" / "checkpoints" / "latest.pt",
                                  plan.real_test, plan.device, (w, h), N_SAMPLE_IMAGES)
    rows = []
    for i in range(min(N_SAMPLE_IMAGES, len(plan.real_test))):
        s = plan.real_test.load(i)
        rgb = cv2.resize(s.rgb, (w, h), interpolation=cv2.INTER_AREA)
        gt = cv2.resize(np.where(s.valid, s.depth, np.nan).astype(np.float32), (w, h),
                        interpolation=cv2.INTER_NEAREST_EXACT)
        rows.append([rgb, colourize_depth(gt, REAL_MAX_DEPTH, np.isfinite(gt))] +
                    [colourize_depth(preds[a][i], REAL_MAX_DEPTH) for a in arms])
    labels = ["RGB", "GT"] + [f"({a})" for a in arms]
    for j, lab in enumerate(labels):
        tile = rows[0][j] = rows[0][j].copy()
        cv2.putText(tile, lab, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(tile, lab, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)
    write_png(plan.out / "samples.png", make_grid(rows, min_tile=120))
