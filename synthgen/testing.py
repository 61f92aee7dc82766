"""Hand-made scenes and datasets for tests, benchmarks and checking things by hand.

* Geometry whose ground truth is known analytically: axis-aligned quads (walls, ground) and
  box "people", plus a bare :class:`synthgen.scene.model.Scene` around a given camera.
* Small contract-conforming datasets written without Blender through the format writers
  (:func:`write_header`, :func:`write_frame`, :func:`write_fake_dataset`).

numpy/trimesh only (OpenCV/OpenEXR through :mod:`synthgen.dataset.format` when writing).
"""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import trimesh

from synthgen.dataset import format as fmt
from synthgen.core.camera import Camera
from synthgen.core.labels import JOINT_NAMES, JOINT_VISIBILITY
from synthgen.core.geometry import MeshPart, color_mesh
from synthgen.scene.model import PersonGeometry, Scene
from synthgen.scene.schema import CameraRanges, Ground, Preset
from synthgen.core.timeofday import Site


def bare_scene(camera: Camera, sun_elevation: float = 40.0) -> Scene:
    """A scene with only a camera and a sun (no preset geometry, no people)."""
    preset = Preset(name="test", ground=Ground(), walkable=(), camera=CameraRanges(target=()), table={"name": "test"})
    return Scene(preset=preset, seed=0, camera=camera, hour=12.0, sun_elevation=sun_elevation,
                 sun_azimuth=180.0, site=Site(), people=[], frames=[[]])


def quad(corners, semantic: str = "building", color=(0.5, 0.5, 0.5)) -> MeshPart:
    """A two-triangle quad through four (x, y, z) ``corners`` in order."""
    mesh = trimesh.Trimesh(np.asarray(corners, dtype=float), [[0, 1, 2], [0, 2, 3]], process=False)
    return MeshPart(color_mesh(mesh, color), semantic, "matte")


def wall(x: float, half: float = 50.0) -> MeshPart:
    """A wall in the plane world x = ``x``, facing a camera on the -x side."""
    return quad([[x, -half, -half], [x, half, -half], [x, half, half], [x, -half, half]])


def ground(size: float = 400.0) -> MeshPart:
    """A square of ground at z = 0 centred on the origin."""
    s = size / 2
    return quad([[-s, -s, 0], [s, -s, 0], [s, s, 0], [-s, s, 0]], "ground", (0.3, 0.4, 0.2))


def box_person(pid: int, centre, size) -> PersonGeometry:
    """An axis-aligned box standing in for person ``pid`` (instance id)."""
    box = trimesh.creation.box(extents=size)
    box.apply_translation(centre)
    color_mesh(box, (0.8, 0.2, 0.2))
    return PersonGeometry(pid, np.asarray(box.vertices), np.asarray(box.faces),
                          np.asarray(box.visual.vertex_colors), np.zeros(len(box.faces), dtype=np.int64),
                          ["matte"], {})


# --------------------------------------------------------------------------- fake datasets (no Blender)

def write_header(root: str | os.PathLike, width: int, height: int, fps: float = 10.0,
                 roi_max_depth: float = 200.0, **config: Any) -> dict[str, Any]:
    """Write ``dataset.json`` of a fake dataset (resolution, fps, roi_max_depth) and return it."""
    cfg = {"scene": "fake", "fps": float(fps), "resolution": [int(width), int(height)],
           "roi_max_depth": float(roi_max_depth), "backend": "fake", **config}
    header = fmt.dataset_header(cfg, roi_max_depth)
    Path(root).mkdir(parents=True, exist_ok=True)
    fmt.write_json(Path(root) / fmt.DATASET_FILE, header)
    return header


def write_frame(root: str | os.PathLike, sequence: int, frame: int, depth: np.ndarray, instance: np.ndarray,
                semantic: np.ndarray | None = None, rgb: np.ndarray | None = None, *,
                people: Sequence[dict[str, Any]] = (), time_of_day: float = 12.0, period: str = "day",
                roi_max_depth: float = 200.0, fps: float = 10.0, manifest: bool = True) -> dict[str, Any]:
    """Write one contract-conforming frame with the format writers; returns its metadata.

    ``people`` are extra per-person fields keyed by ``id`` (e.g. ``visible_fraction``,
    ``joints_2d``); every id found in ``instance`` gets an entry, and people listed in
    ``people`` but absent from ``instance`` become invisible entries (``bbox`` None).
    ``bbox`` and ``visible_pixels`` are computed from ``instance``; ``sky`` and ``roi`` from
    ``depth``; ``semantic`` defaults to sky / ground / person.
    """
    depth = np.asarray(depth, np.float32)
    instance = np.asarray(instance, np.uint16)
    h, w = depth.shape
    finite = np.isfinite(depth)
    if semantic is None:
        semantic = np.where(finite, 1, 0).astype(np.uint8)
        semantic[instance > 0] = 2
    if rgb is None:
        rng = np.random.default_rng(sequence * 100003 + frame)
        rgb = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    extra = {int(p["id"]): dict(p) for p in people}
    ids = sorted(set(np.unique(instance[instance > 0]).tolist()) | set(extra))
    entries = []
    for pid in ids:
        ys, xs = np.nonzero(instance == pid)
        bbox = [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1] if xs.size else None
        entry = {"id": pid, "position": [float(pid), 5.0, 0.0], "height": 1.75, "heading": 0.0,
                 "velocity": [0.0, 0.0, 0.0], "group": "sparse", "pose": "stand",
                 "bbox": bbox, "visible_pixels": int(xs.size)}
        entry.update({k: v for k, v in extra.get(pid, {}).items() if k != "id"})
        entries.append(entry)
    f = 0.8 * w
    meta = {
        "sequence": sequence, "frame": frame, "timestamp_s": frame / fps, "width": w, "height": h,
        "K": [[f, 0.0, (w - 1) / 2], [0.0, f, (h - 1) / 2], [0.0, 0.0, 1.0]],
        "world_to_camera": np.eye(4).tolist(),
        "camera": {"width": w, "height": h, "hfov_deg": 64.0, "position": [0.0, 0.0, 5.0],
                   "yaw_deg": 0.0, "pitch_deg": 20.0, "roll_deg": 0.0},
        "time_of_day": float(time_of_day), "period": period,
        "sun": {"elevation": 30.0, "azimuth": 180.0}, "seed": sequence, "scene": "fake",
        "people": entries,
    }
    fmt.write_frame_files(root, sequence, frame, rgb=rgb, depth=depth, instance=instance, semantic=semantic,
                          meta=meta, roi_max_depth=roi_max_depth, manifest=manifest)
    return meta


def fake_frame_arrays(width: int, height: int, sequence: int, frame: int,
                      people: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(depth, instance, semantic) of a simple street view: sky on top, a far band beyond
    200 m, ground getting nearer towards the bottom, a building block and ``people``
    rectangles (ids 1..people) that walk one pixel right per frame."""
    rows = np.arange(height, dtype=np.float32)[:, None]
    horizon = max(2, height // 5)
    ground = 4.0 + 400.0 * (1.0 - (rows - horizon) / max(1, height - horizon)) ** 3
    depth = np.broadcast_to(ground, (height, width)).astype(np.float32).copy()
    depth[:horizon] = np.inf
    depth[horizon: horizon + max(1, height // 12)] = 350.0  # far hills, beyond the ROI
    semantic = np.where(np.isfinite(depth), 1, 0).astype(np.uint8)
    bx0, bx1, by0 = int(width * 0.7), int(width * 0.9), horizon
    by1 = int(height * 0.55)
    depth[by0:by1, bx0:bx1] = 60.0 + sequence
    semantic[by0:by1, bx0:bx1] = 3
    instance = np.zeros((height, width), np.uint16)
    pw, ph = max(2, width // 10), max(3, height // 3)
    for k in range(people):
        x0 = (2 + k * (pw + 3) + frame + sequence) % max(1, width - pw)
        y0 = min(height - ph, int(height * 0.45) + k)
        instance[y0:y0 + ph, x0:x0 + pw] = k + 1
        depth[y0:y0 + ph, x0:x0 + pw] = 8.0 + 2.0 * k + 0.1 * frame
    semantic[instance > 0] = 2
    return depth, instance, semantic


def write_fake_dataset(root: str | os.PathLike, sequences: int = 2, frames: int = 3, width: int = 32,
                       height: int = 24, people: int = 2, fps: float = 10.0, roi_max_depth: float = 200.0,
                       hours: Sequence[float] = (12.0, 20.5, 23.0), visible_fraction: bool = False,
                       joints: bool = False) -> Path:
    """A small contract-conforming dataset written without Blender.

    Sequence ``s`` is at hour ``hours[s % len(hours)]`` (periods day/twilight/night for the
    default hours).  Each frame has ``people`` visible people plus one invisible person
    (id ``people + 1``).  ``visible_fraction`` adds that field; ``joints`` adds
    ``joints_2d`` for :data:`synthgen.core.labels.JOINT_NAMES` (visible / occluded / outside in
    turn; all outside for the invisible person).
    """
    root = Path(root)
    write_header(root, width, height, fps=fps, roi_max_depth=roi_max_depth, crowd=people + 1,
                 sequences=sequences, frames=frames)
    periods = {12.0: "day", 20.5: "twilight", 23.0: "night"}
    n_joints = len(JOINT_NAMES) if joints else 0
    for s in range(sequences):
        hour = float(hours[s % len(hours)])
        for f in range(frames):
            depth, instance, semantic = fake_frame_arrays(width, height, s, f, people)
            extra = []
            for pid in range(1, people + 2):
                p: dict[str, Any] = {"id": pid}
                if visible_fraction:
                    p["visible_fraction"] = 0.0 if pid > people else round(max(0.1, 1.0 - 0.25 * (pid - 1)), 3)
                if joints:
                    ys, xs = np.nonzero(instance == pid)
                    cx = float(xs.mean()) if xs.size else -5.0
                    cy = float(ys.mean()) if ys.size else -5.0
                    p["joints_2d"] = [[cx + j * 0.5, cy + j, JOINT_VISIBILITY[j % 3] if xs.size else "outside"]
                                      for j in range(n_joints)]
                extra.append(p)
            period = periods.get(hour, "day")
            write_frame(root, s, f, depth, instance, semantic, people=extra, time_of_day=hour,
                        period=period, roi_max_depth=roi_max_depth, fps=fps)
    return root


def render_once(backend: str, camera: Camera, parts: list[MeshPart], people: list[PersonGeometry] | None = None,
                samples: int = 1, **options: Any):
    """Render ``parts`` and ``people`` once with the named backend and return its RenderResult."""
    from synthgen.backends import RenderSettings, get_backend
    from synthgen.scene.model import Environment

    people = people or []
    renderer = get_backend(backend)(RenderSettings(camera.width, camera.height, samples), **options)
    try:
        renderer.build(bare_scene(camera), Environment(parts, [], []), people)
        return renderer.render(people)
    finally:
        renderer.close()


@functools.lru_cache(maxsize=1)
def gl_unavailable() -> str | None:
    """Why the raster backend cannot run here (one line, with the fix), or None when it can."""
    from synthgen.backends import BackendError, RenderSettings, get_backend

    try:
        backend = get_backend("raster")
    except BackendError as exc:
        return f"{exc}; pip install pyrender==0.1.45 && pip install --no-deps PyOpenGL==3.1.7"
    try:
        backend(RenderSettings(8, 8)).close()
    except Exception as exc:
        return (f"no headless OpenGL context ({type(exc).__name__}: {exc}); "
                f"apt-get install libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri (or libosmesa6 with PYOPENGL_PLATFORM=osmesa)")
    return None
