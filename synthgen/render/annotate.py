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


def joint_annotations(people_joints: list[dict[str, np.ndarray]], person_ids: list[int], K: np.ndarray,
                      world_to_camera: np.ndarray, instance: np.ndarray, depth: np.ndarray, lens=None,
                      self_tolerances: list[float | None] | None = None) -> list[tuple[dict, dict]]:
    """World and image joints with visibility flags, for several people at once.

    The joints of all people go through one projection and one set of pass
    lookups (per person they cost mostly call overhead); every joint's values
    are the ones it would get on its own.  With a ``lens``
    (:class:`synthgen.render.cameras.lens.LensWarp`) the joints are projected
    through its distortion (``cv2.projectPoints`` with ``dist``), and a joint
    beyond the lens's monotonic radius counts as outside.

    Parameters
    ----------
    people_joints : list of dict
        Per person, ``name -> (3,)`` world joint positions.
    person_ids : list of int
        Per person, the id its pixels carry in ``instance``.
    self_tolerances : list of (float or None), optional
        Per person; default None for everyone.  See ``joints_2d`` below.

    Returns
    -------
    list of (joints_3d, joints_2d)
        Per person: ``joints_3d`` ``name -> [x, y, z]`` world metres;
        ``joints_2d`` ``name -> [u, v, visibility]``: pixel coordinates (OpenCV) and one of
        ``"visible"`` (the joint's pixel shows this person's body at most
        :data:`JOINT_DEPTH_TOLERANCE` in front of the joint), ``"occluded"`` (in
        the image but covered by something else) or ``"outside"`` (outside the
        image or behind the camera).  With a self tolerance (metres; skinned
        bodies) a joint whose pixel shows its own person more than that in front of
        it is ``"self_occluded"``, and ``"visible"`` needs the surface within it.
    """
    if self_tolerances is None:
        self_tolerances = [None] * len(people_joints)
    names = [list(joints) for joints in people_joints]
    points = [np.array([joints[n] for n in person_names], dtype=np.float64).reshape(-1, 3)
              for joints, person_names in zip(people_joints, names)]
    counts = [len(p) for p in points]
    if lens is None:
        # per person, as project() of one person's joints: a matrix product's rounding may depend on its shape
        projected = [project(p, K, world_to_camera) for p in points]
        uv = np.concatenate([u for u, _ in projected]).reshape(-1, 2)
        z = np.concatenate([z for _, z in projected])
        shown = np.ones(len(z), dtype=bool)
    else:
        # camera points per person (same reason); the lens math after them is elementwise, so batched
        cam = np.concatenate([to_camera(p, world_to_camera) for p in points]).reshape(-1, 3)
        uv, z = lens.project(cam), cam[:, 2]
        shown = lens.in_view(cam)
    ids = np.repeat(np.asarray(person_ids, dtype=np.int64), counts)
    skinned = np.repeat(np.array([t is not None for t in self_tolerances], dtype=bool), counts)
    tolerance = np.repeat(np.array([JOINT_DEPTH_TOLERANCE if t is None else t for t in self_tolerances],
                                   dtype=np.float64), counts)
    h, w = instance.shape
    finite = np.isfinite(uv).all(axis=1)
    # joints near the camera plane project to huge coordinates: clip before the integer cast
    cells = pixel_index(np.clip(np.where(finite[:, None], uv, 0.0), -1e9, 1e9))
    col, row = cells[:, 0], cells[:, 1]
    # all joints at once (a numpy lookup per joint is slow); the flags follow the rules above
    inside = finite & ~(z <= 0) & shown & (col >= 0) & (col < w) & (row >= 0) & (row < h)
    rr, cc = np.where(inside, row, 0), np.where(inside, col, 0)
    own = inside & (instance[rr, cc] == ids)
    seen = depth[rr, cc] >= z - tolerance
    flags = np.where(own & seen, "visible",
                     np.where(own & skinned, "self_occluded", np.where(inside, "occluded", "outside"))).tolist()
    uv_list = uv.tolist()
    out = []
    first = 0
    for person_names, p, n in zip(names, points, counts):
        j3 = {name: [round(c, 5) for c in q] for name, q in zip(person_names, p.tolist())}
        # unrounded: rounding could move a joint across a pixel border
        j2 = {name: [u, v, flag] for name, (u, v), flag in
              zip(person_names, uv_list[first:first + n], flags[first:first + n])}
        out.append((j3, j2))
        first += n
    return out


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
        silhouettes, joints, amodal = {}, [], {}
    else:
        # each person's camera-space vertices once per view, shared by the silhouette and the amodal box
        cams = [to_camera(g.vertices, T) for g in geometry]
        if lens is None:
            silhouettes = silhouette_counts(geometry, K, T, camera.width, camera.height, camera_points=cams)
        else:
            silhouettes = silhouette_counts(geometry, lens.canvas_K, T, lens.canvas[0], lens.canvas[1],
                                            weights=lens.hits, in_view=lens.in_view, camera_points=cams)
        skinned = [g.body_model != "primitive" for g in geometry]
        joints = joint_annotations([g.joints for g in geometry], [person.id for person in scene.people], K, T,
                                   instance, depth, lens,
                                   [SELF_OCCLUSION_TOLERANCE if s else None for s in skinned])
        which = [k for k, s in enumerate(skinned) if s]
        amodal = dict(zip(which, amodal_boxes([cams[k] for k in which], K, instance.shape, lens)))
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
            j3, j2 = joints[k]
            entry["joints_3d"] = j3
            entry["joints_2d"] = j2
            entry["head"] = j2[HEAD_JOINT]   # the crowd-counting head point: [u, v, visibility]
            if k in amodal:
                entry["bbox_amodal"] = amodal[k]
        if person.body:
            entry["body"] = dict(person.body)
        out.append(entry)
    return out


def amodal_boxes(camera_points: list[np.ndarray], K: np.ndarray, shape: tuple[int, int],
                 lens=None) -> list[list[int] | None]:
    """Per mesh, ``[x0, y0, x1, y1]`` (x1, y1 exclusive) of the pixel centres the whole mesh would cover
    with no occluder, clipped to the image; None when it covers none.

    ``camera_points`` holds each mesh's (V, 3) vertices in camera space
    (:func:`synthgen.core.camera.to_camera`); a box is the projected vertices'
    extent, the silhouette's extent for a mesh whose edges are short against a pixel.
    Vertices within 5 cm of the camera plane or behind it are left out.
    """
    fronts = [cam[cam[:, 2] > 0.05] for cam in camera_points]
    if lens is None:
        # mesh by mesh, as project() does: a matrix product's rounding may depend on its shape
        K = np.asarray(K, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            uvs = []
            for cam in fronts:
                uvw = cam @ K.T
                uvs.append(uvw[:, :2] / uvw[:, 2:3])
        uv = np.concatenate(uvs).reshape(-1, 2) if uvs else np.zeros((0, 2))
    else:
        # the lens math is elementwise: all meshes in one projection
        uv = lens.project(np.concatenate(fronts).reshape(-1, 3)) if fronts else np.zeros((0, 2))
    counts = np.array([len(cam) for cam in fronts], dtype=np.int64)
    out: list[list[int] | None] = [None] * len(fronts)
    present = np.flatnonzero(counts)
    if not len(present):
        return out
    # per-mesh extents of the finite pixels; reduceat needs non-empty segments, hence only present meshes
    starts = (np.cumsum(counts) - counts)[present]
    finite = np.isfinite(uv).all(axis=1)
    lo = np.minimum.reduceat(np.where(finite[:, None], uv, np.inf), starts)
    hi = np.maximum.reduceat(np.where(finite[:, None], uv, -np.inf), starts)
    has_finite = np.add.reduceat(finite, starts) > 0
    h, w = shape
    first = np.maximum(np.ceil(lo), 0)
    last = np.minimum(np.floor(hi) + 1, [w, h])
    for k, ok, (x0, y0), (x1, y1) in zip(present.tolist(), has_finite.tolist(), first.tolist(), last.tolist()):
        if ok and x1 > x0 and y1 > y0:
            out[k] = [int(x0), int(y0), int(x1), int(y1)]
    return out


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
