"""Per-frame annotations computed from the rendered passes and the scene model."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import ndimage

#: Fraction of a person's height at which the torso centre sits (chest/belly).
TORSO_CENTRE_HEIGHT = 0.62


def instance_boxes(instance: np.ndarray) -> dict[int, tuple[list[int], int]]:
    """Bounding boxes and pixel counts of every id in an instance pass.

    Returns
    -------
    dict
        ``id -> ([x0, y0, x1, y1], pixels)`` with x1, y1 exclusive, for each id > 0 present.
    """
    instance = np.asarray(instance)
    if not instance.any():
        return {}
    counts = np.bincount(instance.ravel().astype(np.int64))
    out = {}
    for i, sl in enumerate(ndimage.find_objects(instance.astype(np.int64)), start=1):
        if sl is None:
            continue
        rows, cols = sl
        out[i] = ([int(cols.start), int(rows.start), int(cols.stop), int(rows.stop)], int(counts[i]))
    return out


def people_annotations(scene, frame: int, instance: np.ndarray) -> list[dict[str, Any]]:
    """One entry per person in the scene (visible or not) for ``frame``.

    Each entry: ``id``, ``position`` (world xyz of the centre between the feet,
    z = 0), ``height`` (m), ``heading`` (radians CCW from +x), ``velocity``
    (world xy m/s), ``group``, ``bbox`` ([x0, y0, x1, y1] of the visible mask,
    exclusive upper bounds, or None) and ``visible_pixels``.
    """
    boxes = instance_boxes(instance)
    out = []
    for person, state in zip(scene.people, scene.frames[frame]):
        bbox, pixels = boxes.get(person.id, (None, 0))
        out.append({
            "id": person.id,
            "position": [float(state.position[0]), float(state.position[1]), 0.0],
            "height": float(person.appearance.height),
            "heading": float(state.heading),
            "velocity": [float(state.velocity[0]), float(state.velocity[1]), 0.0],
            "group": person.group,
            "pose": state.pose.kind,
            "bbox": bbox,
            "visible_pixels": pixels,
        })
    return out


def frame_metadata(scene, sequence: int, frame: int, people: list[dict[str, Any]]) -> dict[str, Any]:
    """The ``meta/FFFFFF.json`` content of one frame."""
    camera = scene.camera
    return {
        "sequence": sequence,
        "frame": frame,
        "timestamp_s": frame / scene.fps,
        "width": camera.width,
        "height": camera.height,
        "K": camera.K.tolist(),
        "world_to_camera": camera.world_to_camera.tolist(),
        "camera": camera.to_dict(),
        "time_of_day": scene.hour,
        "period": scene.period,
        "sun": {"elevation": scene.sun_elevation, "azimuth": scene.sun_azimuth},
        "seed": scene.seed,
        "scene": scene.preset.get("name"),
        "people": people,
    }
