"""``synthgen evaluate`` on a people-v1 file: depth models against the constant, oracle and people-height baselines.

Every method gives a depth map per frame and goes through the same estimator
(:mod:`training.eval.people_boxes`):

``model`` rows
    A checkpoint's prediction at the image's native size (the gate gets all ones, as for any
    photo); a camera-aware predictor whose ``predict`` takes ``K`` gets the frame's ``K``.
    ``--prediction oracle|constant`` puts the oracle's or the constant's map in the model's
    place (for checks of the evaluator itself).
``constant``
    Every pixel at one depth, so that every person's depth (after the estimator's ``offset_m``) is
    the median of the true person depths (``centre_cam`` z) over the whole file: the trivial
    baseline a model has to beat.
``oracle``
    The frame's true depth file through the same estimator (sparse LiDAR: only its valid
    pixels), so it shows the estimator's own error; absent for frames without a depth file.
``people-height``
    No depth map: each person at the depth where a standing person of the estimator's
    ``person_height_m`` spans the box's height (:func:`training.eval.people_boxes.height_depths`).
    The geometry baseline a depth model must beat to be worth its pixels; it needs boxes that
    hold the whole person.
``MODEL+heights``
    Per model, the two combined without ground truth: the model's depths under the ``heights``
    scale, and per person the height depth unless it reads more than 10 % farther than that
    (:func:`training.eval.people_boxes.fuse_heights`).

Each is reported under the four alignments (``metric``, ``heights``, ``camera``, ``frame``); a model whose
primary error (ground error when every frame has a pose, else 3D error) under an alignment is
worse than the constant's is flagged.  With two checkpoints, a paired comparison on the same
people is added.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from .people_boxes import ALIGNMENTS, Estimator, PeopleTruth, fuse_heights, height_depths, height_scales, \
    person_depth, person_errors, people_truth, scales_for
from .people_stats import paired, summarize

#: A depth provider: ``(rgb (H, W, 3) uint8 or None, frame, true depth or None) -> (H, W) metres``.
DepthFn = Callable[[Any, Any, Any], np.ndarray]


@dataclass
class Method:
    """A named depth provider; ``needs_rgb`` false for the baselines (the image is not read).

    ``people_depth``, when given, replaces the depth map: it returns every person's depth (N,)
    from the boxes and cameras (:class:`PeopleTruth`) directly.
    """

    name: str
    depth: DepthFn | None
    needs_rgb: bool = True
    needs_truth: bool = False
    people_depth: Callable[[PeopleTruth], np.ndarray] | None = None


def model_method(name: str, predictor: Any) -> Method:
    """A :class:`Method` of a predictor with ``predict(rgb[, K=...])``."""
    takes_k = "K" in inspect.signature(predictor.predict).parameters

    def depth(rgb, frame, _gt):
        return predictor.predict(rgb, K=frame.K) if takes_k else predictor.predict(rgb)

    return Method(name, depth)


def constant_method(value: float, name: str = "constant") -> Method:
    return Method(name, lambda _rgb, frame, _gt: np.full((frame.height, frame.width), value, np.float32), False)


def oracle_method(name: str = "oracle") -> Method:
    return Method(name, lambda _rgb, _frame, gt: gt, False, True)


def height_method(person_height_m: float, name: str = "people-height") -> Method:
    return Method(name, None, False, people_depth=lambda truth: height_depths(truth, person_height_m))


def constant_depth(people: Any, estimator: Estimator = Estimator(), limit: int | None = None) -> float:
    """The constant baseline's person depth: the median true depth of the (first ``limit`` frames') people."""
    z = [p.centre_cam[2] for f in (people.frames[:limit] if limit else people.frames) for p in f.people]
    return float(np.median(z)) if z else float("nan")


def _read_rgb(path) -> np.ndarray:
    import cv2

    from synthgen.errors import DataError

    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise DataError(f"people-v1 image {path}: missing or not readable")
    return np.ascontiguousarray(img[..., ::-1])


def _frame_scale(gt: np.ndarray | None, pred: np.ndarray) -> float | None:
    """``median(gt) / median(pred)`` over the valid true-depth pixels, or None without depth."""
    if gt is None:
        return None
    ok = np.isfinite(gt) & (gt > 0) & np.isfinite(pred) & (pred > 0)
    if not ok.any():
        return None
    return float(np.median(gt[ok]) / np.median(pred[ok]))


def collect_depths(frames: Sequence[Any], methods: Sequence[Method], estimator: Estimator,
                   progress: bool = False) -> tuple[dict[str, np.ndarray], dict[str, dict[int, float]]]:
    """Per method, (N,) person depths over all frames' people, and its per-frame median scales."""
    from tqdm import tqdm

    from synthgen.dataset.people_v1 import read_depth

    z = {m.name: [] for m in methods}
    fscale: dict[str, dict[int, float]] = {m.name: {} for m in methods}
    any_rgb = any(m.needs_rgb for m in methods)
    for i, frame in enumerate(tqdm(frames, desc="people", disable=not progress, leave=False)):
        if not frame.people:
            continue
        rgb = _read_rgb(frame.image) if any_rgb else None
        if rgb is not None and rgb.shape[:2] != (frame.height, frame.width):
            from synthgen.errors import DataError

            raise DataError(f"people-v1 image {frame.image}: {rgb.shape[1]}x{rgb.shape[0]}, the file says "
                            f"{frame.width}x{frame.height}")
        gt = read_depth(frame) if frame.depth is not None else None
        for m in methods:
            if m.needs_truth and gt is None:
                z[m.name] += [math.nan] * len(frame.people)
                continue
            pred = np.asarray(m.depth(rgb, frame, gt), dtype=np.float32)
            z[m.name] += [person_depth(pred, p.bbox, estimator) for p in frame.people]
            s = _frame_scale(gt, pred)
            if s is not None:
                fscale[m.name][i] = s
    return {k: np.asarray(v, dtype=np.float64) for k, v in z.items()}, fscale


def evaluate_people(people: Any, models: Sequence[Method], *, estimator: Estimator = Estimator(),
                    n_boot: int = 1000, seed: int = 0, limit: int | None = None,
                    progress: bool = False) -> dict[str, Any]:
    """Evaluate ``models`` (and the constant, oracle and people-height baselines) on a loaded people-v1 file.

    Parameters
    ----------
    people : synthgen.dataset.people_v1.PeopleFile
    models : sequence of Method
        The rows to compare (checkpoints, or a baseline standing in for a prediction).
    estimator : Estimator
        The person-depth statistic.
    n_boot : int
        Bootstrap resamples for the 95 % CIs (0: no CIs).
    limit : int, optional
        Only the first ``limit`` frames.

    Returns
    -------
    dict: ``settings``, ``people`` (count), ``frames``, ``cameras``, ``constant_depth_m``,
    ``primary`` (the error key the flags use), ``methods`` (``{name: {align: summary}}``),
    ``flags`` (a line per model and alignment worse than the constant), ``paired`` (models 1 vs 2),
    ``persons`` (per-person rows of every method under every alignment).
    """
    from synthgen.errors import UsageError

    frames = list(people.frames[:limit] if limit else people.frames)
    truth = people_truth(frames)
    if len(truth.z) == 0:
        raise UsageError(f"{people.path}: no people to evaluate in {len(frames)} frames")
    constant = constant_depth(people, estimator, limit)
    has_depth = any(f.depth is not None for f in frames)
    H = estimator.person_height_m
    methods = list(models) + [constant_method(constant - estimator.offset_m)] + \
        ([oracle_method()] if has_depth else []) + [height_method(H)]
    _distinct(methods)
    z, fscale = collect_depths(frames, [m for m in methods if m.people_depth is None], estimator, progress)

    def fused(name: str) -> Callable[[PeopleTruth], np.ndarray]:
        return lambda t: fuse_heights(z[name] * height_scales(t, z[name], H), height_depths(t, H))

    methods += [Method(f"{m.name}+heights", None, False, people_depth=fused(m.name))
                for m in models if m.needs_rgb]
    _distinct(methods)
    for m in methods:
        if m.people_depth is not None:
            z[m.name], fscale[m.name] = np.asarray(m.people_depth(truth), dtype=np.float64), {}
    primary = "ground_error_m" if truth.has_ground else "error_3d_m"
    out: dict[str, Any] = {"settings": {"statistic": estimator.statistic, "band": estimator.band,
                                        "offset_m": estimator.offset_m, "person_height_m": estimator.person_height_m,
                                        "bootstrap": n_boot, "seed": seed, "alignments": list(ALIGNMENTS)},
                           "people": int(len(truth.z)), "frames": len(frames),
                           "cameras": sorted(set(truth.camera.tolist())), "constant_depth_m": constant,
                           "primary": primary, "methods": {}, "flags": [], "paired": {}, "persons": []}
    errors: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    for m in methods:
        errors[m.name] = {}
        for a in ALIGNMENTS:
            e = person_errors(truth, z[m.name] * scales_for(truth, z[m.name], a, fscale[m.name],
                                                            estimator.person_height_m))
            errors[m.name][a] = e
            out["methods"][m.name] = out["methods"].get(m.name, {}) | {a: summarize(truth, e, n_boot, seed)}
    key = "ground_median" if primary == "ground_error_m" else "error_3d_median"
    for m in models:
        for a in ALIGNMENTS:
            mine, const = out["methods"][m.name][a][key], out["methods"]["constant"][a][key]
            if math.isfinite(mine) and math.isfinite(const) and mine > const:
                out["flags"].append(f"{m.name} is worse than the constant depth under the {a} alignment "
                                    f"({key} {mine:.2f} m > {const:.2f} m)")
    if len(models) >= 2:
        a_name, b_name = models[0].name, models[1].name
        out["paired"] = {"a": a_name, "b": b_name, "error": primary,
                         "by_align": {a: paired(truth, errors[a_name][a][primary], errors[b_name][a][primary],
                                                n_boot, seed) for a in ALIGNMENTS}}
    out["persons"] = _person_rows(truth, frames, errors)
    return out


def _distinct(methods: Sequence[Method]) -> None:
    from synthgen.errors import UsageError

    names = [m.name for m in methods]
    if len(set(names)) != len(names):
        raise UsageError(f"method names must differ, got {names}")


def _person_rows(truth: PeopleTruth, frames: Sequence[Any], errors: dict) -> list[dict[str, Any]]:
    rows = []
    for j in range(len(truth.z)):
        row: dict[str, Any] = {"frame": frames[int(truth.frame[j])].name, "id": truth.ids[j],
                               "camera": truth.camera[j], "distance_m": float(truth.distance[j]),
                               "z_true": float(truth.z[j])}
        for name, by in errors.items():
            for a, e in by.items():
                row[f"{name}/{a}"] = {"z": float(e["z_est"][j]), "error_3d_m": float(e["error_3d_m"][j]),
                                      "ground_error_m": float(e["ground_error_m"][j])}
        rows.append(row)
    return rows
