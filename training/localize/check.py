"""Errors of a ``localize`` run against a people-v1 truth file (e.g. ``synthgen export people``).

The k-th frame of the truth file is the k-th input frame (0-based) and people are matched by id
(MOTChallenge ids = synthgen ids).  The true body centres (``centre_cam``) are mapped into the
run's world with the run's own ``world_from_camera``, so the fitted ground plane's frame needs no
alignment; the camera height and pitch are compared with the truth file's ``world_from_camera``.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np


def compare(rows: Sequence[Mapping[str, Any]], world_from_camera: np.ndarray, fit: Mapping[str, Any],
            truth: Any) -> dict[str, Any]:
    """Ground-position and camera errors (metres, degrees) of ``rows`` against ``truth`` (a PeopleFile)."""
    from synthgen.core.ground import height_and_pitch

    T = np.asarray(world_from_camera, dtype=np.float64)
    by_key = {(k, p.id): p for k, fr in enumerate(truth.frames) for p in fr.people}
    errs, height_errs = [], []
    for r in rows:
        p = by_key.get((r["frame"], str(r["id"])))
        if p is None:
            continue
        c = T[:3, :3] @ p.centre_cam + T[:3, 3]
        errs.append(float(np.hypot(r["x"] - c[0], r["y"] - c[1])))
        if "height_m" in p.extra:
            height_errs.append(abs(r["height"] - float(p.extra["height_m"])))
    out: dict[str, Any] = {"matched": len(errs), "rows": len(rows)}
    if errs:
        e = np.asarray(errs)
        out |= {"position_median_m": float(np.median(e)), "position_p90_m": float(np.percentile(e, 90))}
    if height_errs:
        out["person_height_median_abs_m"] = float(np.median(height_errs))
    poses = [f.world_from_camera for f in truth.frames if f.world_from_camera is not None]
    if poses:
        h, pitch = height_and_pitch(poses[0])
        out |= {"camera_height_true_m": h, "camera_height_m": fit["camera_height_m"],
                "camera_height_rel_error": abs(fit["camera_height_m"] - h) / h,
                "pitch_true_deg": pitch, "pitch_deg": fit["pitch_deg"],
                "pitch_error_deg": abs(fit["pitch_deg"] - pitch)}
    return out
