"""Per-frame annotations computed from the rendered passes and the scene model."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import ndimage

from synthgen.core.camera import pixel_index, project, to_camera
from synthgen.render.silhouette import silhouette_counts

#: Fraction of a person's height at which the torso centre sits (chest/belly).
TORSO_CENTRE_HEIGHT = 0.62
#: A joint is visible when its pixel shows its own person no further than this
#: in front of the joint (joints sit inside the body; limbs and torso are thinner).
JOINT_DEPTH_TOLERANCE = 0.35
#: The joint whose pixel is a person's crowd-counting head point (``people[].head``).
HEAD_JOINT = "head"
#: Skinned (anny) bodies: a joint whose pixel shows its own person more than this in front of
#: it is hidden by the person's own body ("self_occluded"); closer is the surface over the joint.
SELF_OCCLUSION_TOLERANCE = 0.15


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
                      instance: np.ndarray, depth: np.ndarray, lens=None,
                      self_tolerance: float | None = None) -> tuple[dict, dict]:
    """World and image joints with visibility flags.

    With a ``lens`` (:class:`synthgen.render.cameras.lens.LensWarp`) the joints are
    projected through its distortion (``cv2.projectPoints`` with ``dist``), and
    a joint beyond the lens's monotonic radius counts as outside.

    Returns
    -------
    joints_3d : dict
        ``name -> [x, y, z]`` world metres.
    joints_2d : dict
        ``name -> [u, v, visibility]``: pixel coordinates (OpenCV) and one of
        ``"visible"`` (the joint's pixel shows this person's body at most
        :data:`JOINT_DEPTH_TOLERANCE` in front of the joint), ``"occluded"`` (in
        the image but covered by something else) or ``"outside"`` (outside the
        image or behind the camera).  With ``self_tolerance`` (metres; skinned
        bodies) a joint whose pixel shows its own person more than that in front of
        it is ``"self_occluded"``, and ``"visible"`` needs the surface within it.
    """
    names = list(joints)
    points = np.array([joints[n] for n in names], dtype=np.float64).reshape(-1, 3)
    if lens is None:
        uv, z = project(points, K, world_to_camera)
        shown = np.ones(len(points), dtype=bool)
    else:
        uv, z = lens.project_world(points, world_to_camera)
        shown = lens.in_view(to_camera(points, world_to_camera))
    h, w = instance.shape
    finite = np.isfinite(uv).all(axis=1)
    # joints near the camera plane project to huge coordinates: clip before the integer cast
    cells = pixel_index(np.clip(np.where(finite[:, None], uv, 0.0), -1e9, 1e9))
    col, row = cells[:, 0], cells[:, 1]
    # all joints at once (a numpy lookup per joint is slow); the flags follow the rules above
    inside = finite & ~(z <= 0) & shown & (col >= 0) & (col < w) & (row >= 0) & (row < h)
    rr, cc = np.where(inside, row, 0), np.where(inside, col, 0)
    own = inside & (instance[rr, cc] == person_id)
    surface = depth[rr, cc]
    if self_tolerance is not None:
        seen = np.where(surface >= z - self_tolerance, "visible", "self_occluded")
        flags = np.where(own, seen, np.where(inside, "occluded", "outside"))
    else:
        flags = np.where(own & (surface >= z - JOINT_DEPTH_TOLERANCE), "visible",
                         np.where(inside, "occluded", "outside"))
    j3 = {name: [round(c, 5) for c in p] for name, p in zip(names, points.tolist())}
    # unrounded: rounding could move a joint across a pixel border
    j2 = {name: [u, v, flag] for name, (u, v), flag in zip(names, uv.tolist(), flags.tolist())}
    return j3, j2


def people_annotations(scene, frame: int, instance: np.ndarray, depth: np.ndarray,
                       geometry: list | None = None, lens=None) -> list[dict[str, Any]]:
    """One entry per person in the scene (visible or not) for ``frame``.

    Each entry: ``id``, ``position`` (world xyz of the centre between the feet,
    z = 0), ``height`` (m), ``heading`` (radians CCW from +x), ``velocity``
    (world xyz m/s), ``group``, ``pose``, ``bbox`` ([x0, y0, x1, y1] of the
    visible mask, exclusive upper bounds, or None), ``visible_pixels``; and when
    the posed ``geometry`` (list of :class:`synthgen.scene.model.PersonGeometry`, same
    order as ``scene.people``) is given: ``unoccluded_pixels``,
    ``visible_fraction``, ``truncated``, ``joints_3d``, ``joints_2d`` and ``head``
    (``joints_2d["head"]``: the crowd-counting head point ``[u, v, visibility]``).

    ``instance`` and ``depth`` are the passes as stored.  With a ``lens``
    (:class:`synthgen.render.cameras.lens.LensWarp`, ``--camera cctv``) they are the
    distorted ones, joints are projected through the lens, and the unoccluded
    silhouettes are rasterised on the wider pinhole render and counted through
    the lens's nearest-neighbour map, so both counts are of distorted pixels.
    """
    boxes = instance_boxes(instance)
    camera = scene.camera
    K, T = camera.K, camera.world_to_camera
    if not geometry:
        silhouettes = {}
    elif lens is None:
        silhouettes = silhouette_counts(geometry, K, T, camera.width, camera.height)
    else:
        silhouettes = silhouette_counts(geometry, lens.canvas_K, T, lens.canvas[0], lens.canvas[1],
                                        weights=lens.hits, in_view=lens.in_view)
    out = []
    for k, (person, state) in enumerate(zip(scene.people, scene.frames[frame])):
        bbox, pixels = boxes.get(person.id, (None, 0))
        entry = {
            "id": person.id,
            "position": [float(state.position[0]), float(state.position[1]), 0.0],
            "height": float(person.height),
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
            skinned = geometry[k].body_model != "primitive"
            j3, j2 = joint_annotations(geometry[k].joints, person.id, K, T, instance, depth, lens,
                                       SELF_OCCLUSION_TOLERANCE if skinned else None)
            entry["joints_3d"] = j3
            entry["joints_2d"] = j2
            entry["head"] = j2[HEAD_JOINT]   # the crowd-counting head point: [u, v, visibility]
            if skinned:
                entry["bbox_amodal"] = amodal_box(geometry[k].vertices, K, T, instance.shape, lens)
        if person.body:
            entry["body"] = dict(person.body)
        out.append(entry)
    return out


def amodal_box(vertices: np.ndarray, K: np.ndarray, world_to_camera: np.ndarray, shape: tuple[int, int],
               lens=None) -> list[int] | None:
    """``[x0, y0, x1, y1]`` (x1, y1 exclusive) of the pixel centres the whole mesh would cover with no
    occluder, clipped to the image; None when it covers none.

    ``vertices`` (V, 3) world metres; the box is the projected vertices' extent, the
    silhouette's extent for a mesh whose edges are short against a pixel.
    """
    cam = to_camera(vertices, world_to_camera)
    front = cam[:, 2] > 0.05
    if not front.any():
        return None
    cam = cam[front]          # projected from the camera points already computed (as project() does)
    if lens is None:
        with np.errstate(divide="ignore", invalid="ignore"):
            uvw = cam @ np.asarray(K, dtype=np.float64).T
            uv = uvw[:, :2] / uvw[:, 2:3]
    else:
        uv = lens.project(cam)
    uv = uv[np.isfinite(uv).all(axis=1)]
    if not len(uv):
        return None
    h, w = shape
    x0, y0 = np.maximum(np.ceil(uv.min(axis=0)), 0)
    x1, y1 = np.minimum(np.floor(uv.max(axis=0)) + 1, [w, h])
    if x1 <= x0 or y1 <= y0:
        return None
    return [int(x0), int(y0), int(x1), int(y1)]


def visible_heads(people: list[dict[str, Any]]) -> int:
    """The crowd count of a frame: people whose head point (``head``) is ``"visible"``."""
    return sum(1 for p in people if p.get("head") is not None and p["head"][2] == "visible")


def frame_metadata(scene, sequence: int, frame: int, people: list[dict[str, Any]], dist=None,
                   camera_effects: dict[str, Any] | None = None) -> dict[str, Any]:
    """The ``meta/FFFFFF.json`` content of one frame.

    ``dist`` (``[k1, k2, p1, p2, k3]``) and ``camera_effects`` are recorded when
    given (``--camera cctv``); a clean frame's metadata has neither (``dist``
    absent means no distortion).
    """
    camera = scene.camera
    meta = {
        "sequence": sequence,
        "frame": frame,
        "timestamp_s": frame / scene.fps,
        "width": camera.width,
        "height": camera.height,
        "K": camera.K.tolist(),
    }
    if dist is not None:
        meta["dist"] = [float(c) for c in dist]
    meta.update({
        "world_to_camera": camera.world_to_camera.tolist(),
        "camera": camera.to_dict(),
        "time_of_day": scene.hour,
        "period": scene.period,
        "sun": {"elevation": scene.sun_elevation, "azimuth": scene.sun_azimuth},
        "seed": scene.seed,
        "scene": scene.preset.name,
        "people": people,
    })
    if any("head" in p for p in people):
        meta["visible_heads"] = visible_heads(people)
    if camera_effects is not None:
        meta["camera_effects"] = camera_effects
    return meta
