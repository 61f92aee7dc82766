"""``experiment transfer --people-v1 PATH``: every arm on people-v1 files, beside the constant and oracle.

Each model of each run (the fine-tuned generator, and the pre-trained one of a pre-trained arm)
goes through :func:`training.eval.people_eval.evaluate_people` on every ``--people-v1`` file
(e.g. ``../shared/real-samples/street_people``, or a ``synthgen export people`` of the held-out
synthgen crowd), with the evaluator's defaults (band median, 0.1 m surface offset) and the
experiment's bootstrap resamples.  The constant baseline is also passed as a second model, so the
evaluator's paired comparison gives *model - constant* on the same people with its 95 % interval
over frames.  One file per model and dataset: ``RUN/arms/X/seedN/evals/[pre_]pv1_NAME.json``,
stamped with what it evaluated (recomputed when stale or with ``--reevaluate``, never retrained).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from .plan import ARMS, _fmt_s

#: Bumped when what a people-v1 evaluation file holds changes: older files are recomputed.
PV1_VERSION = 2
#: The alignments of :mod:`training.eval.people_boxes`, in table order.
PV1_ALIGNS = ("metric", "heights", "camera", "frame")
_CONSTANT_MODEL = "constant (paired)"


def _tasks(plan: Any, arm: str, base: Path) -> list[dict[str, Any]]:
    phases = ("finetune", "pretrain") if ARMS[arm]["pretrain"] is not None else ("finetune",)
    return [{"name": f"{'pre_' if ph == 'pretrain' else ''}pv1_{name}", "dataset": name, "phase": ph,
             "file": base / "evals" / f"{'pre_' if ph == 'pretrain' else ''}pv1_{name}.json"}
            for name in plan.people_v1 for ph in phases]


def _signature(plan: Any, task: dict[str, Any]) -> dict[str, Any]:
    people = plan.people_v1[task["dataset"]]
    return {"version": PV1_VERSION, "phase": task["phase"], "data": plan.people_v1_paths[task["dataset"]],
            "frames": len(people.frames), "bootstrap": plan.n_bootstrap}


def _evaluate(ckpt: Path, people: Any, arm: str, n_boot: int, device: str | None) -> dict[str, Any]:
    from ..eval.inference import Predictor
    from ..eval.people_boxes import Estimator
    from ..eval.people_eval import constant_depth, constant_method, evaluate_people, model_method

    est = Estimator()
    models = [model_method(f"({arm})", Predictor(ckpt, device=device)),
              constant_method(constant_depth(people, est) - est.offset_m, _CONSTANT_MODEL)]
    res = evaluate_people(people, models, estimator=est, n_boot=n_boot)
    res.pop("persons", None)  # per-person rows: not aggregated, and the largest part
    return res


def run_people_v1(plan: Any, arm: str, base: Path, log: Any) -> dict[str, dict[str, Any]]:
    """Load or (re)compute every people-v1 evaluation of one run from its saved checkpoints."""
    from synthgen.dataset.format import write_json

    from ..eval.metrics import json_safe
    from ..model.checkpoints import latest_checkpoint

    out: dict[str, dict[str, Any]] = {}
    for task in _tasks(plan, arm, base):
        sig = json.loads(json.dumps(_signature(plan, task)))
        old = _read(task["file"])
        if old is not None and old.get("signature") == sig and not plan.reevaluate:
            out[task["name"]] = old
            continue
        t0 = time.time()
        ev = _evaluate(latest_checkpoint(base / task["phase"]), plan.people_v1[task["dataset"]], arm,
                       plan.n_bootstrap, plan.device)
        ev["signature"], ev["elapsed_s"] = sig, time.time() - t0
        task["file"].parent.mkdir(parents=True, exist_ok=True)
        write_json(task["file"], json_safe(ev))
        out[task["name"]] = json.loads(json.dumps(json_safe(ev)))
        m = ev["methods"][f"({arm})"]["camera"]
        log(f"    {task['name']}: {ev['people']} people, one scale per camera: {ev['primary']} median "
            f"{_num(m[_primary_key(ev)])} m, "
            f"depth abs_rel {_num(m['depth_abs_rel'], 3)} [{_fmt_s(ev['elapsed_s'])}]")
    return out


def _read(path: Path) -> dict[str, Any] | None:
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def collect_people_v1(plan: Any, arm: str, base: Path) -> dict[str, dict[str, Any]]:
    """The up-to-date people-v1 evaluations of a finished run, by task name (stale ones left out)."""
    out = {}
    for task in _tasks(plan, arm, base):
        ev = _read(task["file"])
        if ev is not None and ev.get("signature") == json.loads(json.dumps(_signature(plan, task))):
            out[task["name"]] = ev
    return out


def _primary_key(ev: dict[str, Any]) -> str:
    return "ground_median" if ev["primary"] == "ground_error_m" else "error_3d_median"


def aggregate_people_v1(plan: Any, runs: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """``{dataset: {path, people, frames, primary, constant_depth_m, baselines, models}}`` for the report.

    ``baselines``: the constant and oracle rows (``{align: summary}``; the same for every model);
    ``models``: ``[{arm, phase, seed, by_align: {align: summary + vs_constant}}]``.
    """
    out: dict[str, Any] = {}
    for name in plan.people_v1:
        entry: dict[str, Any] = {"path": plan.people_v1_paths[name], "models": [], "baselines": {}}
        for arm in plan.arms:
            for seed, rec in sorted(runs.get(arm, {}).items()):
                for phase in ("pretrain", "finetune"):
                    ev = rec.get("people_v1", {}).get(f"{'pre_' if phase == 'pretrain' else ''}pv1_{name}")
                    if ev is None:
                        continue
                    if not entry["baselines"]:
                        entry.update(people=ev["people"], frames=ev["frames"], primary=ev["primary"],
                                     constant_depth_m=ev["constant_depth_m"])
                        entry["baselines"] = {m: ev["methods"][m] for m in ("constant", "oracle", "people-height")
                                              if m in ev["methods"]}
                    mine = ev["methods"][f"({arm})"]
                    vs = (ev.get("paired") or {}).get("by_align", {})
                    entry["models"].append({"arm": arm, "phase": phase, "seed": int(seed),
                                            "by_align": {a: dict(mine[a], vs_constant=vs.get(a))
                                                         for a in PV1_ALIGNS if a in mine}})
                    fused = ev["methods"].get(f"({arm})+heights")
                    if fused is not None:   # the model with the people's heights: metric only, no pairing
                        entry["models"].append({"arm": arm, "phase": f"{phase}+heights", "seed": int(seed),
                                                "by_align": {"metric": dict(fused["metric"], vs_constant=None)}})
        if entry["baselines"]:
            out[name] = entry
    return out


def _num(v: Any, digits: int = 2) -> str:
    return "-" if v is None or (isinstance(v, float) and v != v) else f"{v:.{digits}f}"


def _ci(s: dict[str, Any], key: str, digits: int = 2) -> str:
    lo, hi = s.get(f"{key}_ci") or (None, None)
    return f"{_num(s.get(key), digits)} [{_num(lo, digits)}, {_num(hi, digits)}]"


def _row(label: str, s: dict[str, Any], ground: bool, vs: dict[str, Any] | None) -> str:
    cells = [label, str(s["count"]), _ci(s, "depth_abs_rel", 3), _ci(s, "error_3d_median"), _num(s["error_3d_p90"])]
    if ground:
        cells += [_ci(s, "ground_median"), _num(s["ground_p90"])]
    cells.append(_num(s["spearman"], 3))
    if vs is None:
        cells.append("")
    else:
        lo, hi = vs.get("ci") or (None, None)
        verdict = ("**better**" if vs["median_diff"] < 0 else "**worse**") if vs.get("significant") else "within CI"
        cells.append(f"{_num(vs.get('median_diff'))} [{_num(lo)}, {_num(hi)}] {verdict}")
    return "| " + " | ".join(cells) + " |"


def people_v1_markdown(results: dict[str, Any]) -> list[str]:
    """The people-v1 section of ``results.md``: per dataset and alignment, constant, oracle and every model."""
    pv = results.get("people_v1") or {}
    if not pv:
        return []
    lines = ["## People on people-v1 files (person boxes with metric centres)", "",
             "`training.eval.people_eval.evaluate_people` with its defaults (person depth = median of the box's "
             "central third, + 0.1 m to the body centre; position = the box-centre ray at that depth; K from the "
             "file). Alignments: *metric*; *heights* = one scale per camera from its people's box heights (a "
             "1.70 m standing height; no ground truth); *camera* = one scale per camera fitted over all its "
             "frames; *frame* = per-frame median scale. *constant* = every person at the median true depth; "
             "*oracle* = the true depth map through the same estimator; *people-height* = no depth map, each "
             "person where a 1.70 m person spans the box's height; *+ heights* (metric rows) = the model under "
             "the heights scale, each person at its height depth unless that is over 10 % farther (a short "
             "box). Cells: value [95 % bootstrap CI over frames], one row per model and seed. *vs constant*: "
             "median(model error) - median(constant error) on the same people (the primary error), [95 % "
             "paired bootstrap CI over frames]; **better** / **worse** when it excludes 0.", ""]
    for name, d in pv.items():
        ground = d["primary"] == "ground_error_m"
        head = ["model", "people", "depth abs_rel [CI]", "3D m median [CI]", "3D m p90"]
        head += ["ground m median [CI]", "ground m p90"] if ground else []
        head += ["Spearman ρ", f"vs constant ({'ground' if ground else '3D'} m median)"]
        lines += [f"### `{name}`: {d['people']} people in {d['frames']} frames", "",
                  f"Data: `{d['path']}`; constant = {d['constant_depth_m']:.2f} m.", ""]
        for align in PV1_ALIGNS:
            lines += [f"Alignment **{align}**:", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            for base, by in d["baselines"].items():
                lines.append(_row(f"*{base}*", by[align], ground, None))
            for m in d["models"]:
                label = (f"({m['arm']}) {'pre-trained' if m['phase'].startswith('pretrain') else 'fine-tuned'}"
                         f"{' + heights' if m['phase'].endswith('+heights') else ''}, seed {m['seed']}")
                if align in m["by_align"]:
                    lines.append(_row(label, m["by_align"][align], ground, m["by_align"][align]["vs_constant"]))
            lines.append("")
    return lines
