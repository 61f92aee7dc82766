"""Summaries of per-person errors: medians, p90, distance bins, bootstrap CIs over frames, paired tests.

Confidence intervals are 95 % percentile bootstrap intervals that resample **frames** with
replacement (the people of a frame share its image, so they are not independent); the
alignment scales are fitted once on all the data, not refitted per resample.  The generator
is seeded (``seed``), so a report is reproducible.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping

import numpy as np

from .people_boxes import DISTANCE_BINS, PeopleTruth, spearman

#: (name, error key, statistic) of every number that gets a CI.
CI_STATS: tuple[tuple[str, str, str], ...] = (
    ("depth_abs_rel", "depth_rel", "mean"), ("error_3d_median", "error_3d_m", "median"),
    ("error_3d_p90", "error_3d_m", "p90"), ("ground_median", "ground_error_m", "median"),
    ("ground_p90", "ground_error_m", "p90"))


def _stat(values: np.ndarray, how: str) -> float:
    v = values[np.isfinite(values)]
    if not v.size:
        return math.nan
    if how == "mean":
        return float(v.mean())
    return float(np.median(v)) if how == "median" else float(np.percentile(v, 90))


def frame_groups(frame: np.ndarray) -> list[np.ndarray]:
    """Person indices of each frame that has people."""
    return [np.flatnonzero(frame == f) for f in np.unique(frame)]


def bootstrap(groups: list[np.ndarray], statistic: Callable[[np.ndarray], np.ndarray], n: int = 1000,
              seed: int = 0) -> np.ndarray:
    """(n, K) values of ``statistic(person_indices) -> (K,)`` over ``n`` resamples of the frame ``groups``."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        pick = rng.integers(len(groups), size=len(groups))
        out.append(statistic(np.concatenate([groups[i] for i in pick])))
    return np.asarray(out, dtype=np.float64)


def _interval(samples: np.ndarray) -> list[float | None]:
    ok = samples[np.isfinite(samples)]
    if ok.size < 2:
        return [None, None]
    lo, hi = np.percentile(ok, [2.5, 97.5])
    return [float(lo), float(hi)]


def _bins(truth: PeopleTruth, errors: Mapping[str, np.ndarray]) -> dict[str, Any]:
    d = truth.distance
    out = {}
    for name, lo, hi in DISTANCE_BINS:
        sel = (d >= lo) & (d < hi) & np.isfinite(errors["z_est"])
        out[name] = {"count": int(sel.sum()),
                     "error_3d_median": _stat(errors["error_3d_m"][sel], "median"),
                     "error_3d_p90": _stat(errors["error_3d_m"][sel], "p90"),
                     "ground_median": _stat(errors["ground_error_m"][sel], "median"),
                     "ground_p90": _stat(errors["ground_error_m"][sel], "p90")}
    return out


def summarize(truth: PeopleTruth, errors: Mapping[str, np.ndarray], n_boot: int = 1000,
              seed: int = 0) -> dict[str, Any]:
    """The numbers of one method under one alignment.

    Returns
    -------
    dict: ``count`` (people with an estimate), ``missing``, ``frames``, each of :data:`CI_STATS`
    with ``<name>_ci`` ([lo, hi] or None), ``depth_rel_median``, ``spearman``, ``by_distance``.
    """
    est = np.isfinite(errors["z_est"])
    out: dict[str, Any] = {"count": int(est.sum()), "missing": int((~est).sum()),
                           "frames": int(len(np.unique(truth.frame[est])))}
    for name, key, how in CI_STATS:
        out[name] = _stat(errors[key][est], how)
    out["depth_rel_median"] = _stat(errors["depth_rel"][est], "median")
    out["spearman"] = spearman(errors["z_est"][est], truth.z[est])
    groups = [g[est[g]] for g in frame_groups(truth.frame)]
    groups = [g for g in groups if g.size]
    if groups and n_boot > 0:
        samples = bootstrap(groups, lambda idx: np.asarray([_stat(errors[k][idx], h) for _, k, h in CI_STATS]),
                            n_boot, seed)
        for j, (name, _, _) in enumerate(CI_STATS):
            out[f"{name}_ci"] = _interval(samples[:, j])
    else:
        for name, _, _ in CI_STATS:
            out[f"{name}_ci"] = [None, None]
    out["by_distance"] = _bins(truth, errors)
    return out


def paired(truth: PeopleTruth, a: np.ndarray, b: np.ndarray, n_boot: int = 1000, seed: int = 0) -> dict[str, Any]:
    """Paired comparison of two per-person errors ``a``, ``b`` (N,) on the same people.

    Returns ``count`` (people where both have an error), ``median_a``, ``median_b``,
    ``median_diff`` (``median(a) - median(b)``, negative = a better) with its bootstrap ``ci``
    over frames, ``a_better_fraction`` (share of people with ``a < b``) and ``significant``
    (the CI excludes 0).
    """
    ok = np.isfinite(a) & np.isfinite(b)
    out: dict[str, Any] = {"count": int(ok.sum())}
    if not ok.any():
        return out | {"median_a": None, "median_b": None, "median_diff": None, "ci": [None, None],
                      "a_better_fraction": None, "significant": False}
    out["median_a"], out["median_b"] = float(np.median(a[ok])), float(np.median(b[ok]))
    out["median_diff"] = out["median_a"] - out["median_b"]
    groups = [g[ok[g]] for g in frame_groups(truth.frame)]
    groups = [g for g in groups if g.size]
    samples = bootstrap(groups, lambda idx: np.asarray([np.median(a[idx]) - np.median(b[idx])]), n_boot, seed)
    out["ci"] = _interval(samples[:, 0]) if n_boot > 0 else [None, None]
    out["a_better_fraction"] = float(np.mean(a[ok] < b[ok]))
    lo, hi = out["ci"]
    out["significant"] = bool(lo is not None and (lo > 0 or hi < 0))
    return out
