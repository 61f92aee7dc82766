"""The ``people-v1`` annotation format: people as boxes with metric positions (reader and writer).

One JSON file lists frames; each frame names its image, its intrinsics and the
people in it (a 2D box and the metric body centre).  The same file describes
real footage (``../shared/real-samples/street_people``) and a synthgen dataset
(``synthgen export people``), so one evaluator runs on both.  The schema is
documented in ``docs/format.md`` (section *people-v1*); this module is its one
definition: :func:`load_people` refuses anything else with one line (a
:class:`~synthgen.errors.DataError`, exit 2), :func:`write_people` writes it.

Conventions: metres; camera axes OpenCV (x right, y down, z forward); pixel
centres at integer coordinates; ``world_from_camera`` maps camera points to a
world with z up and the ground at z = 0.  Paths in the file are relative to the
file's folder.  numpy only (images and depth maps are read lazily by
:func:`read_depth`).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from synthgen.errors import DataError

FORMAT = "people-v1"

#: Top-level keys besides ``format`` and ``frames`` that a file may carry.
TOP_EXTRAS = frozenset({"units", "axes", "dropped", "source", "dataset", "depth_scale"})
#: Optional frame keys read by :class:`PeopleFrame`.
FRAME_OPTIONAL = frozenset({"name", "dist", "world_from_camera", "depth", "depth_scale", "camera"})
#: Frame keys kept as ``extra`` (documented, not interpreted).
FRAME_EXTRAS = frozenset({"source", "label_to_cam_offset_m", "sequence", "frame", "timestamp_s"})
#: Person keys kept as ``extra``.
PERSON_EXTRAS = frozenset({"height_m", "lidar_z", "lidar_n", "occluded", "visible_fraction", "heading",
                           "visible_pixels", "source_id"})
#: Metres per unit of an integer depth PNG when neither the frame nor the file says (KITTI: 1/256 m).
DEFAULT_PNG_DEPTH_SCALE = 1.0 / 256.0


@dataclass(frozen=True)
class Person:
    """One annotated person.

    Attributes
    ----------
    id : str
        Unique within its frame; the same id in several frames is the same person (a track).
    bbox : (4,) float64
        ``[x0, y0, x1, y1]`` in pixels of the frame's image.
    centre_cam : (3,) float64
        Body centre (the centre of the person's 3D box) in camera coordinates, metres.
    ground_xy : (2,) float64 or None
        The point on the ground under the body centre, world metres (needs the frame's pose).
    extra : dict
        Documented extra fields (:data:`PERSON_EXTRAS`), as read.
    """

    id: str
    bbox: np.ndarray
    centre_cam: np.ndarray
    ground_xy: np.ndarray | None = None
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class PeopleFrame:
    """One frame of a people-v1 file.

    Attributes
    ----------
    name : str
        Unique frame name (default: the image path).
    image : Path
        Absolute path of the image.
    width, height : int
        Image size in pixels.
    K : (3, 3) float64
        Intrinsics (OpenCV).
    dist : (5,) float64 or None
        ``[k1, k2, p1, p2, k3]`` (OpenCV); None = pinhole.
    world_from_camera : (4, 4) float64 or None
        Camera-to-world pose, world z up, ground z = 0.
    depth : Path or None
        Per-frame depth map (true depth): a float EXR (channel ``Z``) or ``.npy`` in metres,
        or an integer PNG times :attr:`depth_scale`; 0, non-finite = no measurement.
    depth_scale : float
        Metres per unit of an integer depth PNG.
    camera : str
        Camera identity: the ``camera`` field, else derived from the size, ``K`` and ``dist``
        (:func:`camera_identity`); frames of one camera share one scale in the evaluation.
    people : tuple of Person
    extra : dict
        Documented extra fields (:data:`FRAME_EXTRAS`).
    """

    name: str
    image: Path
    width: int
    height: int
    K: np.ndarray
    dist: np.ndarray | None
    world_from_camera: np.ndarray | None
    depth: Path | None
    depth_scale: float
    camera: str
    people: tuple[Person, ...]
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class PeopleFile:
    """A loaded people-v1 file: its ``path``, ``frames`` and top-level ``extra`` fields."""

    path: Path
    frames: tuple[PeopleFrame, ...]
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def n_people(self) -> int:
        return sum(len(f.people) for f in self.frames)


# --------------------------------------------------------------------------- validation helpers

class _Where:
    """Builds the one-line error naming the file and the key path."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, where: str, what: str) -> DataError:
        return DataError(f"people-v1 {self.path}: {where}: {what}")


def _array(w: _Where, where: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise w.fail(where, f"expected numbers of shape {list(shape)}, got {str(value)[:40]}") from None
    if a.shape != shape:
        raise w.fail(where, f"expected shape {list(shape)}, got {list(a.shape)}")
    if not np.all(np.isfinite(a)):
        raise w.fail(where, "contains a non-finite number")
    return a


def _check_keys(w: _Where, where: str, d: Any, required: Iterable[str], allowed: Iterable[str]) -> None:
    if not isinstance(d, dict):
        raise w.fail(where, f"expected an object, got {type(d).__name__}")
    required = list(required)
    missing = [k for k in required if k not in d]
    if missing:
        raise w.fail(where, f"missing key {missing[0]!r}")
    known = set(required) | set(allowed)
    unknown = sorted(k for k in d if k not in known)
    if unknown:
        raise w.fail(where, f"unknown key {unknown[0]!r} (see docs/format.md, people-v1)")


def _pose(w: _Where, where: str, value: Any) -> np.ndarray:
    T = _array(w, where, value, (4, 4))
    if not np.allclose(T[3], [0, 0, 0, 1], atol=1e-9):
        raise w.fail(where, f"last row must be [0, 0, 0, 1], got {T[3].tolist()}")
    R = T[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-4) or np.linalg.det(R) < 0:
        raise w.fail(where, "the 3x3 block is not a rotation")
    return T


def camera_identity(width: int, height: int, K: np.ndarray, dist: np.ndarray | None) -> str:
    """A camera name from its image size, intrinsics (to 0.01 px) and distortion (to 1e-6)."""
    k = ",".join(f"{v:.2f}" for v in (K[0, 0], K[1, 1], K[0, 2], K[1, 2], K[0, 1]))
    d = "" if dist is None or not np.any(dist) else " dist " + ",".join(f"{v:.6g}" for v in dist)
    return f"{width}x{height} K {k}{d}"


def _person(w: _Where, where: str, d: Any, width: int, height: int) -> Person:
    _check_keys(w, where, d, ("id", "bbox", "centre_cam"), {"ground_xy"} | PERSON_EXTRAS)
    pid = d["id"]
    if isinstance(pid, bool) or not isinstance(pid, (str, int)) or str(pid) == "":
        raise w.fail(f"{where}.id", f"expected a non-empty string or integer, got {pid!r}")
    bbox = _array(w, f"{where}.bbox", d["bbox"], (4,))
    if not (bbox[2] > bbox[0] and bbox[3] > bbox[1]):
        raise w.fail(f"{where}.bbox", f"needs x1 > x0 and y1 > y0, got {bbox.tolist()}")
    if bbox[2] <= 0 or bbox[3] <= 0 or bbox[0] >= width or bbox[1] >= height:
        raise w.fail(f"{where}.bbox", f"{bbox.tolist()} lies outside the {width}x{height} image")
    centre = _array(w, f"{where}.centre_cam", d["centre_cam"], (3,))
    if not centre[2] > 0:
        raise w.fail(f"{where}.centre_cam", f"z must be > 0 (in front of the camera), got {centre[2]}")
    ground = None if d.get("ground_xy") is None else _array(w, f"{where}.ground_xy", d["ground_xy"], (2,))
    extra = {k: d[k] for k in PERSON_EXTRAS if k in d}
    return Person(str(pid), bbox, centre, ground, extra)


def _frame(w: _Where, where: str, d: Any, root: Path, default_scale: float) -> PeopleFrame:
    _check_keys(w, where, d, ("image", "width", "height", "K", "people"), FRAME_OPTIONAL | FRAME_EXTRAS)
    for key in ("width", "height"):
        if isinstance(d[key], bool) or not isinstance(d[key], int) or d[key] < 1:
            raise w.fail(f"{where}.{key}", f"expected a positive integer, got {d[key]!r}")
    width, height = int(d["width"]), int(d["height"])
    if not isinstance(d["image"], str) or not d["image"]:
        raise w.fail(f"{where}.image", f"expected a path, got {d['image']!r}")
    K = _array(w, f"{where}.K", d["K"], (3, 3))
    if not (K[0, 0] > 0 and K[1, 1] > 0 and np.allclose(K[2], [0, 0, 1]) and K[1, 0] == 0):
        raise w.fail(f"{where}.K", f"not an intrinsic matrix (fx, fy > 0, last row [0, 0, 1]): {K.tolist()}")
    dist = None if d.get("dist") is None else _array(w, f"{where}.dist", d["dist"], (5,))
    pose = None if d.get("world_from_camera") is None else _pose(w, f"{where}.world_from_camera",
                                                                 d["world_from_camera"])
    depth = d.get("depth")
    if depth is not None and (not isinstance(depth, str) or not depth):
        raise w.fail(f"{where}.depth", f"expected a path, got {depth!r}")
    scale = d.get("depth_scale", default_scale)
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not scale > 0:
        raise w.fail(f"{where}.depth_scale", f"expected a positive number, got {scale!r}")
    people_raw = d["people"]
    if not isinstance(people_raw, list):
        raise w.fail(f"{where}.people", f"expected a list, got {type(people_raw).__name__}")
    people = tuple(_person(w, f"{where}.people[{j}]", p, width, height) for j, p in enumerate(people_raw))
    ids = [p.id for p in people]
    if len(set(ids)) != len(ids):
        dup = next(i for i in ids if ids.count(i) > 1)
        raise w.fail(f"{where}.people", f"id {dup!r} appears twice")
    camera = d.get("camera")
    if camera is not None and (not isinstance(camera, str) or not camera):
        raise w.fail(f"{where}.camera", f"expected a non-empty string, got {camera!r}")
    name = d.get("name", d["image"])
    if not isinstance(name, str) or not name:
        raise w.fail(f"{where}.name", f"expected a non-empty string, got {name!r}")
    return PeopleFrame(name=name, image=(root / d["image"]).absolute(), width=width, height=height, K=K, dist=dist,
                       world_from_camera=pose, depth=None if depth is None else (root / depth).absolute(),
                       depth_scale=float(scale), camera=camera or camera_identity(width, height, K, dist),
                       people=people, extra={k: d[k] for k in FRAME_EXTRAS if k in d})


# --------------------------------------------------------------------------- reading

def resolve_people_path(path: str | os.PathLike) -> Path:
    """The people-v1 file of ``path``: the file itself, or ``people.json`` in a folder."""
    p = Path(path)
    return p / "people.json" if p.is_dir() else p


def is_people_file(path: str | os.PathLike) -> bool:
    """True when ``path`` (a file, or a folder with ``people.json``) declares ``"format": "people-v1"``.

    Only the first 4 KiB are read, so a truncated file is still recognised (and then refused by
    :func:`load_people`).
    """
    p = resolve_people_path(path)
    if not p.is_file() or p.suffix.lower() != ".json":
        return False
    with open(p, "rb") as f:
        head = f.read(4096).decode("utf-8", errors="replace")
    return f'"{FORMAT}"' in head.replace("'", '"')


def load_people(path: str | os.PathLike) -> PeopleFile:
    """Read and check a people-v1 file (or a folder holding ``people.json``).

    Raises
    ------
    synthgen.errors.DataError
        One line naming the file and the first problem: not JSON (e.g. truncated), another
        format, a missing or unknown key, a wrong shape, a non-finite number, a box outside
        the image, a duplicate id or frame name.  Image and depth files are not opened.
    """
    p = resolve_people_path(path)
    w = _Where(p)
    if not p.is_file():
        raise DataError(f"people-v1 {p}: no such file")
    try:
        with open(p, encoding="utf-8") as f:
            doc = json.load(f)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DataError(f"people-v1 {p}: not valid JSON (truncated?): {exc}") from None
    _check_keys(w, "top level", doc, ("format", "frames"), TOP_EXTRAS)
    if doc["format"] != FORMAT:
        raise w.fail("format", f"expected {FORMAT!r}, got {doc['format']!r}")
    if not isinstance(doc["frames"], list) or not doc["frames"]:
        raise w.fail("frames", "expected a non-empty list")
    scale = doc.get("depth_scale", DEFAULT_PNG_DEPTH_SCALE)
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not scale > 0:
        raise w.fail("depth_scale", f"expected a positive number, got {scale!r}")
    frames = tuple(_frame(w, f"frames[{i}]", fr, p.parent, float(scale)) for i, fr in enumerate(doc["frames"]))
    names = [f.name for f in frames]
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise w.fail("frames", f"frame name {dup!r} appears twice")
    return PeopleFile(p.absolute(), frames, {k: doc[k] for k in TOP_EXTRAS if k in doc})


def read_depth(frame: PeopleFrame) -> np.ndarray:
    """The frame's true depth as (H, W) float32 metres, NaN where there is no measurement
    (:func:`read_depth_file` of its ``depth`` with its ``depth_scale``)."""
    if frame.depth is None:
        raise DataError(f"people-v1 frame {frame.name}: has no 'depth' file")
    return read_depth_file(frame.depth, frame.depth_scale, (frame.height, frame.width))


def read_depth_file(path: str | os.PathLike, depth_scale: float = DEFAULT_PNG_DEPTH_SCALE,
                    shape: tuple[int, int] | None = None) -> np.ndarray:
    """A depth map file as (H, W) float32 metres, NaN where there is no measurement.

    ``.exr`` (channel ``Z``, inf = sky), ``.npy`` (float metres) or an integer PNG times
    ``depth_scale`` (0 = no measurement).  Raises :class:`DataError` when the file is missing,
    unreadable or not of ``shape`` (H, W).
    """
    from synthgen.dataset import format as fmt

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".exr":
        depth = fmt.read_depth_exr(path).astype(np.float32)
    elif suffix == ".npy":
        if not path.is_file():
            raise DataError(f"{path}: missing")
        depth = np.load(path).astype(np.float32)
    elif suffix == ".png":
        import cv2

        raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED) if path.is_file() else None
        if raw is None or raw.ndim != 2:
            raise DataError(f"{path}: missing or not a single-channel PNG")
        depth = raw.astype(np.float32) * np.float32(depth_scale)
        depth[raw == 0] = np.nan
    else:
        raise DataError(f"{path}: depth must be .exr, .npy or .png, got {suffix or 'no suffix'}")
    if shape is not None and depth.shape != tuple(shape):
        raise DataError(f"{path}: size {depth.shape[1]}x{depth.shape[0]}, expected {shape[1]}x{shape[0]}")
    depth[~np.isfinite(depth) | (depth <= 0)] = np.nan
    return depth


# --------------------------------------------------------------------------- writing

def person_record(pid: str | int, bbox: Iterable[float], centre_cam: Iterable[float],
                  ground_xy: Iterable[float] | None = None, **extra: Any) -> dict[str, Any]:
    """One ``people[]`` entry (floats rounded to 0.1 mm / 0.01 px); ``extra`` must be documented extras."""
    unknown = set(extra) - PERSON_EXTRAS
    if unknown:
        raise ValueError(f"undocumented person fields {sorted(unknown)}")
    rec: dict[str, Any] = {"id": pid, "bbox": [round(float(v), 2) for v in bbox],
                           "centre_cam": [round(float(v), 4) for v in centre_cam]}
    if ground_xy is not None:
        rec["ground_xy"] = [round(float(v), 4) for v in ground_xy]
    return rec | extra


def frame_record(name: str, image: str, width: int, height: int, K: np.ndarray, people: list[dict[str, Any]], *,
                 dist: Iterable[float] | None = None, world_from_camera: np.ndarray | None = None,
                 depth: str | None = None, camera: str | None = None, **extra: Any) -> dict[str, Any]:
    """One ``frames[]`` entry; ``image`` and ``depth`` are paths relative to the file's folder."""
    unknown = set(extra) - FRAME_EXTRAS
    if unknown:
        raise ValueError(f"undocumented frame fields {sorted(unknown)}")
    rec: dict[str, Any] = {"name": name, "image": image, "width": int(width), "height": int(height),
                           "K": np.asarray(K, dtype=np.float64).tolist()}
    if dist is not None:
        rec["dist"] = [float(v) for v in dist]
    if world_from_camera is not None:
        rec["world_from_camera"] = np.asarray(world_from_camera, dtype=np.float64).tolist()
    if depth is not None:
        rec["depth"] = depth
    if camera is not None:
        rec["camera"] = camera
    return rec | extra | {"people": people}


def people_document(frames: list[dict[str, Any]], **extra: Any) -> dict[str, Any]:
    """The whole file's content: ``format``, units, axes, ``frames`` and top-level ``extra``."""
    unknown = set(extra) - TOP_EXTRAS
    if unknown:
        raise ValueError(f"undocumented top-level fields {sorted(unknown)}")
    return {"format": FORMAT, "units": "metres", "axes": "OpenCV camera: x right, y down, z forward",
            **extra, "frames": frames}


def write_people(path: str | os.PathLike, document: Mapping[str, Any]) -> Path:
    """Write ``document`` (from :func:`people_document`) atomically and check it reads back."""
    from synthgen.dataset import format as fmt

    path = Path(path)
    fmt.write_json(path, dict(document))
    load_people(path)
    return path
