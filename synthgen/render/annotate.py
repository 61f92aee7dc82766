"""Per-frame annotations computed from the rendered passes and the scene model."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import ndimage

from synthgen.core.camera import pixel_index, project
from synthgen.render.silhouette import silhouette_counts

#: Fraction of a person's height at which the torso centre sits (chest/belly).
TORSO_CENTRE_HEIGHT = 0.62
#: A joint is visible when its pixel shows its own person no further than this
#: in front of the joint (joints sit inside the body; limbs and torso are thinner).
JOINT_DEPTH_TOLERANCE = 0.35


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


def joint_annotations(joints: dict[str, np.ndarray], person_id: int, K: np.ndarray, world_to_camera: np.ndarray,
                      instance: np.ndarray, depth: np.ndarray) -> tuple[dict, dict]:
    """World and image joints with visibility flags.

    Returns
    -------
    joints_3d : dict
        ``name -> [x, y, z]`` world metres.
    joints_2d : dict
        ``name -> [u, v, visibility]``: pixel coordinates (OpenCV) and one of
        ``"visible"`` (the joint's pixel shows this person's body at most
        :data:`JOINT_DEPTH_TOLERANCE` in front of the joint), ``"occluded"`` (in
        the image but covered by something else) or ``"outside"`` (outside the
        image or behind the camera).
    """
    names = list(joints)
    points = np.array([joints[n] for n in names], dtype=np.float64).reshape(-1, 3)
    uv, z = project(points, K, world_to_camera)
    h, w = instance.shape
    j3, j2 = {}, {}
    for name, p, (u, v), zz in zip(names, points, uv, z):
        j3[name] = [round(float(c), 5) for c in p]
        col, row = pixel_index(np.array([u, v])) if np.isfinite([u, v]).all() else (-1, -1)
        if zz <= 0 or not (0 <= col < w and 0 <= row < h):
            flag = "outside"
        elif instance[row, col] == person_id and depth[row, col] >= zz - JOINT_DEPTH_TOLERANCE:
            flag = "visible"
        else:
            flag = "occluded"
        j2[name] = [float(u), float(v), flag]   # unrounded: rounding could move a joint across a pixel border
    return j3, j2


def people_annotations(scene, frame: int, instance: np.ndarray, depth: np.ndarray,
                       geometry: list | None = None) -> list[dict[str, Any]]:
    """One entry per person in the scene (visible or not) for ``frame``.

    Each entry: ``id``, ``position`` (world xyz of the centre between the feet,
    z = 0), ``height`` (m), ``heading`` (radians CCW from +x), ``velocity``
    (world xyz m/s), ``group``, ``pose``, ``bbox`` ([x0, y0, x1, y1] of the
    visible mask, exclusive upper bounds, or None), ``visible_pixels``; and when
    the posed ``geometry`` (list of :class:`synthgen.scene.model.PersonGeometry`, same
    order as ``scene.people``) is given: ``unoccluded_pixels``,
    ``visible_fraction``, ``truncated``, ``joints_3d`` and ``joints_2d``.
    """
    boxes = instance_boxes(instance)
    camera = scene.camera
    K, T = camera.K, camera.world_to_camera
    silhouettes = silhouette_counts(geometry, K, T, camera.width, camera.height) if geometry else {}
    out = []
    for k, (person, state) in enumerate(zip(scene.people, scene.frames[frame])):
        bbox, pixels = boxes.get(person.id, (None, 0))
        entry = {
            "id": person.id,
            "position": [float(state.position[0]), float(state.position[1]), 0.0],
            "height": float(person.appearance.height),
            "heading": float(state.heading),
            "velocity": [float(state.velocity[0]), float(state.velocity[1]), 0.0],
            "group": person.group,
            "pose": state.pose.kind,
            "bbox": bbox,
            "visible_pixels": pixels,
        }
        if geometry:
            inside, truncated = silhouettes.get(person.id, (0, False))
            entry["unoccluded_pixels"] = inside
            # both counts sample pixel centres, so visible <= unoccluded up to ties on triangle
            # edges (and 1/16 px rounding of large triangles); clip the ratio
            entry["visible_fraction"] = round(min(1.0, pixels / inside), 4) if inside else 0.0
            entry["truncated"] = truncated
            j3, j2 = joint_annotations(geometry[k].joints, person.id, K, T, instance, depth)
            entry["joints_3d"] = j3
            entry["joints_2d"] = j2
        out.append(entry)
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
