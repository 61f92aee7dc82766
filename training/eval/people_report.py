"""Text tables of a people-v1 evaluation (:func:`training.eval.people_eval.evaluate_people`)."""

from __future__ import annotations

import math
from typing import Any, Mapping

from .people_boxes import ALIGNMENTS, DISTANCE_BINS


def _num(v: Any, digits: int = 2) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}f}"


def _ci(s: Mapping[str, Any], name: str, digits: int = 2) -> str:
    lo, hi = s.get(f"{name}_ci") or (None, None)
    return f"{_num(s[name], digits)} [{_num(lo, digits)}, {_num(hi, digits)}]"


def _grid(rows: list[list[str]]) -> str:
    w = [max(len(r[j]) for r in rows) for j in range(len(rows[0]))]
    return "\n".join("  ".join(c.ljust(w[j]) if j < 2 else c.rjust(w[j]) for j, c in enumerate(r)) for r in rows)


def main_table(result: Mapping[str, Any]) -> str:
    """One row per method and alignment: depth abs_rel, 3D and ground errors (median [95 % CI], p90), rho."""
    rows = [["method", "align", "n", "depth abs_rel [CI]", "3D m median [CI]", "3D p90", "ground m median [CI]",
             "ground p90", "rho"]]
    ground = result["primary"] == "ground_error_m"
    for a in ALIGNMENTS:
        for name, by in result["methods"].items():
            s = by[a]
            rows.append([name, a, str(s["count"]), _ci(s, "depth_abs_rel", 3), _ci(s, "error_3d_median"),
                         _num(s["error_3d_p90"]), _ci(s, "ground_median") if ground else "-",
                         _num(s["ground_p90"]) if ground else "-", _num(s["spearman"], 3)])
    return _grid(rows)


def distance_table(result: Mapping[str, Any], align: str = "camera") -> str:
    """The primary error's median (count) per distance bin, one row per method, under ``align``."""
    key = "ground_median" if result["primary"] == "ground_error_m" else "error_3d_median"
    rows = [["method", "align"] + [name for name, _, _ in DISTANCE_BINS]]
    for name, by in result["methods"].items():
        bins = by[align]["by_distance"]
        rows.append([name, align] + [f"{_num(bins[b][key])} ({bins[b]['count']})" for b, _, _ in DISTANCE_BINS])
    return _grid(rows)


def paired_table(result: Mapping[str, Any]) -> str:
    p = result.get("paired") or {}
    if not p:
        return ""
    rows = [["a - b", "align", "n", "median a", "median b", "diff [CI]", "a better", "significant"]]
    for a, s in p["by_align"].items():
        lo, hi = s.get("ci") or (None, None)
        rows.append([f"{p['a']} - {p['b']}", a, str(s["count"]), _num(s["median_a"]), _num(s["median_b"]),
                     f"{_num(s['median_diff'])} [{_num(lo)}, {_num(hi)}]", _num(s["a_better_fraction"]),
                     "yes" if s["significant"] else "no"])
    return _grid(rows)


def report(result: Mapping[str, Any]) -> str:
    """The whole printed report: header, main table, distance bins, flags, paired comparison."""
    err = "ground-plane" if result["primary"] == "ground_error_m" else "3D"
    lines = [f"people-v1: {result['people']} people in {result['frames']} frames, {len(result['cameras'])} "
             f"camera(s); person depth = {result['settings']['statistic']} (band "
             f"{result['settings']['band']:.3g}, + {result['settings']['offset_m']:g} m to the centre); "
             f"people-height = {result['settings'].get('person_height_m', 1.7):g} m; "
             f"constant = {result['constant_depth_m']:.2f} m; "
             f"95% CIs: {result['settings']['bootstrap']} bootstrap resamples of frames; primary error: {err}",
             main_table(result), "", f"{err} error median (count) by distance |centre_cam|:",
             distance_table(result, "metric"), distance_table(result, "heights"), distance_table(result, "camera")]
    for flag in result["flags"]:
        lines.append(f"FLAG: {flag}")
    pt = paired_table(result)
    if pt:
        lines += ["", f"paired comparison on the same people ({result['paired']['error']}, negative = a better):", pt]
    return "\n".join(lines)
