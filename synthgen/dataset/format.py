"""The synthgen dataset layout: the one module that both the writer and the reader use.

Layout (see ``docs/format.md``)::

    OUT/dataset.json                        format_version, synthgen version, resolved config,
                                            class map, roi_max_depth, units
    OUT/manifest.jsonl                      one line per completed frame, appended only after
                                            all its files are in place
    OUT/sequences/SSSS/scene.json           the sequence's scene model (re-renders identically)
    OUT/sequences/SSSS/rgb/FFFFFF.png       (H, W, 3) uint8 sRGB
    OUT/sequences/SSSS/depth/FFFFFF.exr     (H, W) float32 channel "Z": planar camera-z depth in
                                            metres; +inf where no surface (sky)
    OUT/sequences/SSSS/instance/FFFFFF.png  (H, W) uint16: 0 = no person, else the person id
    OUT/sequences/SSSS/semantic/FFFFFF.png  (H, W) uint8 class ids (class map in dataset.json)
    OUT/sequences/SSSS/sky/FFFFFF.png       (H, W) uint8, 255 = sky = exactly the non-finite depth
    OUT/sequences/SSSS/roi/FFFFFF.png       (H, W) uint8, 255 = finite depth <= roi_max_depth
    OUT/sequences/SSSS/meta/FFFFFF.json     per-frame metadata
    OUT/sequences/SSSS/pinhole_preview/000000.png  --camera cctv only: frame 0 before the camera model

Every file is written atomically (a temporary file in the same folder, then
``os.replace``), so a crash never leaves a half-written file under its final
name, and a frame enters the manifest only after all its files exist.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from synthgen._version import __version__
from synthgen.core.labels import CLASS_NAMES
from synthgen.errors import DataError, OutputError

FORMAT_VERSION = "1.0"

#: Image passes: name -> (folder, file extension, dtype, description).
PASSES: dict[str, tuple[str, str, str, str]] = {
    "rgb": ("rgb", "png", "uint8", "(H, W, 3) 8-bit sRGB colour"),
    "depth": ("depth", "exr", "float32", "(H, W) planar camera-z depth in metres, +inf for sky"),
    "instance": ("instance", "png", "uint16", "(H, W) person id, 0 = no person"),
    "semantic": ("semantic", "png", "uint8", "(H, W) semantic class id"),
    "sky": ("sky", "png", "uint8", "(H, W) 255 where depth is not finite, else 0"),
    "roi": ("roi", "png", "uint8", "(H, W) 255 where depth is finite and <= roi_max_depth"),
}

#: Extra passes that ``--passes`` turns on (recorded in ``config["passes"]``), same layout as
#: :data:`PASSES`; EXR passes list their channels in :data:`EXR_CHANNELS`.
EXTRA_PASSES: dict[str, tuple[str, str, str, str]] = {
    "normal": ("normal", "exr", "float32", "(H, W, 3) unit surface normal in OpenCV camera axes (X right, "
                                           "Y down, Z forward), facing the camera; 0 for sky"),
    "flow_fw": ("flow_fw", "exr", "float32", "(H, W, 2) optical flow to the next frame in pixels (u right, v down)"),
    "flow_fw_valid": ("flow_fw_valid", "png", "uint8", "(H, W) 255 where flow_fw is valid (visible in the next "
                                                       "frame, inside the image), else 0"),
    "flow_bw": ("flow_bw", "exr", "float32", "(H, W, 2) optical flow to the previous frame in pixels"),
    "flow_bw_valid": ("flow_bw_valid", "png", "uint8", "(H, W) 255 where flow_bw is valid, else 0"),
}
#: The channels of the EXR extra passes, in array order.
EXR_CHANNELS: dict[str, tuple[str, ...]] = {"normal": ("X", "Y", "Z"), "flow_fw": ("u", "v"), "flow_bw": ("u", "v")}
#: ``--passes`` names -> the extra passes each writes.
PASS_GROUPS: dict[str, tuple[str, ...]] = {"normal": ("normal",),
                                           "flow": ("flow_fw", "flow_fw_valid", "flow_bw", "flow_bw_valid")}


def extra_passes(config: dict[str, Any]) -> tuple[str, ...]:
    """The extra passes a dataset of resolved ``config`` stores (``config["passes"]``, none if absent)."""
    return tuple(name for group in config.get("passes", ()) for name in PASS_GROUPS[group])


DATASET_FILE = "dataset.json"
MANIFEST_FILE = "manifest.jsonl"
SCENE_FILE = "scene.json"
LOCK_FILE = ".synthgen.lock"   # held (flock) by the one process writing the dataset; holds its pid
UNITS = {"depth": "metres", "position": "metres", "K": "pixels", "time_of_day": "hours (local)",
         "sun": "degrees", "velocity": "metres/second"}


class FormatError(DataError):
    """A dataset file is missing, corrupt or violates the format; the message names the file."""


# --------------------------------------------------------------------------- paths

def sequence_dir(root: str | os.PathLike, sequence: int) -> Path:
    """``root/sequences/SSSS``."""
    return Path(root) / "sequences" / f"{sequence:04d}"


def pass_path(root: str | os.PathLike, sequence: int, frame: int, name: str) -> Path:
    """Path of pass ``name`` (a key of :data:`PASSES` or ``"meta"``) of one frame."""
    if name == "meta":
        folder, ext = "meta", "json"
    else:
        folder, ext = (PASSES.get(name) or EXTRA_PASSES[name])[:2]
    return sequence_dir(root, sequence) / folder / f"{frame:06d}.{ext}"


#: ``--camera cctv`` only: the first frame of each sequence as the pinhole camera saw it, before
#: the camera model (the centre of the wider render); an inspection aid, not a pass.
PINHOLE_PREVIEW_DIR = "pinhole_preview"


def pinhole_preview_path(root: str | os.PathLike, sequence: int, frame: int) -> Path:
    """``root/sequences/SSSS/pinhole_preview/FFFFFF.png`` (see :data:`PINHOLE_PREVIEW_DIR`)."""
    return sequence_dir(root, sequence) / PINHOLE_PREVIEW_DIR / f"{frame:06d}.png"


def frame_key(sequence: int, frame: int) -> str:
    """The manifest key ``"SSSS/FFFFFF"`` of a frame."""
    return f"{sequence:04d}/{frame:06d}"


# --------------------------------------------------------------------------- atomic writes

def _default_file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


_FILE_MODE = _default_file_mode()   # mkstemp creates 0600 files; datasets are meant to be shared


def atomic_write(path: str | os.PathLike, write: Any, suffix: str | None = None) -> None:
    """Call ``write(tmp_path)`` then rename onto ``path`` (same directory, so atomic).

    The temporary file gets the usual permissions (0666 minus the umask), and is
    removed if ``write`` fails.
    """
    path = Path(path)
    suffix = path.suffix if suffix is None else suffix
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".tmp{suffix}", dir=path.parent)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write ({exc.strerror or exc})") from exc
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, path)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        # OpenEXR reports a full disk as RuntimeError, the rest as OSError
        if isinstance(exc, (OSError, RuntimeError)) and not isinstance(exc, OutputError):
            raise OutputError(f"{path}: cannot write ({getattr(exc, 'strerror', None) or exc})") from exc
        raise


def write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            f.write(data)

    atomic_write(path, write)


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    write_bytes(path, text.encode("utf-8"))


def write_json(path: str | os.PathLike, data: Any, *, compact: bool = False) -> None:
    """Write ``data`` as JSON, atomically: indented for people to read, or ``compact``.

    ``compact`` (no indentation or spaces) is for the per-frame metadata: with 200 people it is
    ~1 MB indented, and only an unindented dump uses the json module's C encoder (3x faster here).
    """
    if compact:
        text = json.dumps(data, separators=(",", ":"), allow_nan=False, default=_json_default)
    else:
        text = json.dumps(data, indent=1, allow_nan=False, default=_json_default)
    write_text(path, text + "\n")


def json_default(obj: Any) -> Any:
    """``json.dumps(default=...)`` of every JSON file synthgen writes: numpy arrays and scalars."""
    return _json_default(obj)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """Write a uint8 (H, W), (H, W, 3) RGB or uint16 (H, W) array as PNG, atomically."""
    import cv2

    image = np.ascontiguousarray(image)
    if image.dtype not in (np.uint8, np.uint16):
        raise TypeError(f"PNG passes are uint8 or uint16, got {image.dtype}")
    if image.ndim == 3:
        image = np.ascontiguousarray(image[..., ::-1])  # cv2 wants BGR

    def write(tmp: str) -> None:
        if not cv2.imwrite(tmp, image, [cv2.IMWRITE_PNG_COMPRESSION, 3]):
            raise OSError(f"could not write {path}")

    atomic_write(Path(path), write, ".png")


def write_depth_exr(path: str | os.PathLike, depth: np.ndarray) -> None:
    """Write (H, W) float32 metres as a single-channel ``Z`` EXR (ZIP compressed), atomically."""
    import OpenEXR

    # OpenEXR silently writes garbage for strided views: always pass a C-contiguous copy.
    depth = np.ascontiguousarray(depth, dtype=np.float32)
    if depth.ndim != 2:
        raise ValueError(f"depth must be (H, W), got shape {depth.shape}")
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}

    def write(tmp: str) -> None:
        with OpenEXR.File(header, {"Z": depth}) as f:
            f.write(tmp)

    atomic_write(Path(path), write, ".exr")


# --------------------------------------------------------------------------- reading

def read_png(path: str | os.PathLike, dtype: str) -> np.ndarray:
    """Read a PNG pass; RGB comes back as (H, W, 3) RGB.  Raises :class:`FormatError`."""
    import cv2

    path = Path(path)
    if not path.is_file():
        raise FormatError(f"{path}: missing")
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise FormatError(f"{path}: not a decodable PNG")
    if image.dtype != np.dtype(dtype):
        raise FormatError(f"{path}: expected {dtype}, found {image.dtype}")
    if image.ndim == 3 and image.shape[2] in (3, 4):
        # cvtColor is ~10x faster than a reversed-channel copy (ascontiguousarray(image[..., 2::-1]))
        image = cv2.cvtColor(image, cv2.COLOR_BGR2RGB if image.shape[2] == 3 else cv2.COLOR_BGRA2RGB)
    elif image.ndim == 3:
        image = np.ascontiguousarray(image[..., 2::-1])
    return image


def read_depth_exr(path: str | os.PathLike) -> np.ndarray:
    """Read the ``Z`` channel of a depth EXR as (H, W) float32 metres.  Raises :class:`FormatError`."""
    import OpenEXR

    path = Path(path)
    if not path.is_file():
        raise FormatError(f"{path}: missing")
    try:
        with OpenEXR.File(str(path)) as f:
            channels = f.channels()
            if "Z" not in channels:
                raise FormatError(f"{path}: no 'Z' channel (has {sorted(channels)})")
            return np.asarray(channels["Z"].pixels, dtype=np.float32)
    except FormatError:
        raise
    except Exception as exc:  # OpenEXR raises plain RuntimeError/OSError on truncation
        raise FormatError(f"{path}: not a readable EXR ({exc})") from None


def write_exr(path: str | os.PathLike, image: np.ndarray, channels: tuple[str, ...]) -> None:
    """Write (H, W, C) float32 as an EXR with the named ``channels`` (ZIP compressed), atomically."""
    import OpenEXR

    image = np.asarray(image, dtype=np.float32)
    if image.ndim != 3 or image.shape[2] != len(channels):
        raise ValueError(f"expected (H, W, {len(channels)}), got shape {image.shape}")
    data = {c: np.ascontiguousarray(image[..., k]) for k, c in enumerate(channels)}   # contiguous copies
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}

    def write(tmp: str) -> None:
        with OpenEXR.File(header, data) as f:
            f.write(tmp)

    atomic_write(Path(path), write, ".exr")


def read_exr(path: str | os.PathLike, channels: tuple[str, ...]) -> np.ndarray:
    """Read the named ``channels`` of an EXR as (H, W, C) float32.  Raises :class:`FormatError`."""
    import OpenEXR

    path = Path(path)
    if not path.is_file():
        raise FormatError(f"{path}: missing")
    try:
        with OpenEXR.File(str(path), separate_channels=True) as f:
            found = f.channels()
            missing = [c for c in channels if c not in found]
            if missing:
                raise FormatError(f"{path}: no {', '.join(map(repr, missing))} channel (has {sorted(found)})")
            return np.stack([np.asarray(found[c].pixels, dtype=np.float32) for c in channels], axis=-1)
    except FormatError:
        raise
    except Exception as exc:  # OpenEXR raises plain RuntimeError/OSError on truncation
        raise FormatError(f"{path}: not a readable EXR ({exc})") from None


def read_pass(root: str | os.PathLike, sequence: int, frame: int, name: str) -> Any:
    """Read one pass (a key of :data:`PASSES` or :data:`EXTRA_PASSES`, or ``"meta"``) of one frame."""
    path = pass_path(root, sequence, frame, name)
    if name == "meta":
        return read_json(path)
    if name == "depth":
        return read_depth_exr(path)
    if name in EXR_CHANNELS:
        return read_exr(path, EXR_CHANNELS[name])
    return read_png(path, (PASSES.get(name) or EXTRA_PASSES[name])[2])


def read_json(path: str | os.PathLike) -> Any:
    """Read a JSON file, raising :class:`FormatError` naming it when missing or invalid."""
    path = Path(path)
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        raise FormatError(f"{path}: missing") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise FormatError(f"{path}: invalid JSON ({exc})") from None


_ORIGIN_TAIL = re.compile(r',\s*"build"\s*:\s*(-?\d+|null)\s*,\s*"view"\s*:\s*(-?\d+|null)\s*\}\s*\Z')
_HEAD_BYTES = 65536
_WS = re.compile(r"\s*")


def read_frame_origin(path: str | os.PathLike) -> dict[str, Any]:
    """``scene`` (the preset), ``camera``, ``build`` and ``view`` of a per-frame meta file, without its people.

    A 200-person meta is ~0.65 MB of floats; reading a set's presets, cameras and builds
    with :func:`read_json` costs ~30 ms per frame (5 minutes for 10,000 views).  The writer
    (:func:`synthgen.render.job.write_frame`, key order in ``docs/format.md``) puts ``camera``
    (absent under ``--camera clean``) and then ``scene`` before ``people``, and ``build``,
    ``view`` last.  So this decodes the top-level keys from the start until ``scene`` and
    matches the last two at the end.  The tail match is exact: the file must end with
    ``"view": N}``, so that closing brace is the top-level object's.  Any other layout (older
    sets, hand-written meta) falls back to a full parse.  Missing keys are None.
    :class:`FormatError` naming the file when it is missing or invalid.
    """
    path = Path(path)
    try:
        with open(path, "rb") as f:
            head = f.read(_HEAD_BYTES).decode("utf-8", errors="ignore")
            f.seek(max(0, f.seek(0, os.SEEK_END) - 256))
            tail = f.read().decode("utf-8", errors="ignore")
    except FileNotFoundError:
        raise FormatError(f"{path}: missing") from None
    before = _keys_before(head, "scene", stop="people")
    m = _ORIGIN_TAIL.search(tail)
    if before is None or m is None:
        meta = read_json(path)
        if not isinstance(meta, dict):
            raise FormatError(f"{path}: not a JSON object")
        return {k: meta.get(k) for k in ("scene", "camera", "build", "view")}
    build, view = (None if g == "null" else int(g) for g in m.groups())
    return {"scene": before["scene"], "camera": before.get("camera"), "build": build, "view": view}


def _keys_before(text: str, key: str, stop: str) -> dict[str, Any] | None:
    """Every top-level key of the JSON object starting ``text`` up to and including ``key``.

    Decoded in order; None when ``stop`` (a key not worth decoding) or the end of ``text``
    comes first, or ``text`` is not a JSON object.
    """
    decoder = json.JSONDecoder()
    i = _WS.match(text, 0).end()
    if text[i:i + 1] != "{":
        return None
    i += 1
    found: dict[str, Any] = {}
    try:
        while True:
            i = _WS.match(text, i).end()
            name, i = decoder.raw_decode(text, i)
            i = _WS.match(text, i).end()
            if not isinstance(name, str) or text[i:i + 1] != ":" or name == stop:
                return None
            i = _WS.match(text, i + 1).end()
            found[name], i = decoder.raw_decode(text, i)
            if name == key:
                return found
            i = _WS.match(text, i).end()
            if text[i:i + 1] != ",":
                return None
            i += 1
    except (json.JSONDecodeError, ValueError):  # cut off at the head's end, or not JSON
        return None


# --------------------------------------------------------------------------- derived masks

def sky_mask(depth: np.ndarray) -> np.ndarray:
    """(H, W) uint8: 255 exactly where ``depth`` is not finite."""
    return np.where(np.isfinite(depth), 0, 255).astype(np.uint8)


def roi_mask(depth: np.ndarray, roi_max_depth: float) -> np.ndarray:
    """(H, W) uint8: 255 where depth is finite and <= ``roi_max_depth`` metres."""
    with np.errstate(invalid="ignore"):
        return np.where(np.isfinite(depth) & (depth <= roi_max_depth), 255, 0).astype(np.uint8)


# --------------------------------------------------------------------------- one frame

def write_frame_files(root: str | os.PathLike, sequence: int, frame: int, *, rgb: np.ndarray, depth: np.ndarray,
                      instance: np.ndarray, semantic: np.ndarray, meta: dict[str, Any], roi_max_depth: float,
                      manifest: bool = True, extra: dict[str, np.ndarray] | None = None) -> None:
    """Write every pass of one frame atomically, then (``manifest``) append it to the manifest.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
    depth : (H, W) float32
        Planar camera-z in metres, +inf for sky.
    instance : (H, W) uint16
        Person instance ids (see :data:`PASSES`); 0 = no person.
    semantic : (H, W) uint8
        Class id (``class_map`` in ``dataset.json``).
    meta : dict
        The frame's metadata; its ``people`` give the manifest's counts.
    roi_max_depth : float
        Metres; the ROI pass marks finite depth at or below it.
    extra : dict, optional
        Extra passes by name (:data:`EXTRA_PASSES`): EXR ones (H, W, C) float32, masks (H, W) uint8.

    The sky and ROI passes are derived from ``depth`` here, so they always agree with it.
    The manifest line comes last: a frame listed there is complete.
    """
    write_png(pass_path(root, sequence, frame, "rgb"), np.asarray(rgb, np.uint8))
    write_depth_exr(pass_path(root, sequence, frame, "depth"), depth)
    write_png(pass_path(root, sequence, frame, "instance"), np.asarray(instance).astype(np.uint16))
    write_png(pass_path(root, sequence, frame, "semantic"), np.asarray(semantic).astype(np.uint8))
    write_png(pass_path(root, sequence, frame, "sky"), sky_mask(depth))
    write_png(pass_path(root, sequence, frame, "roi"), roi_mask(depth, roi_max_depth))
    for name, image in (extra or {}).items():
        if name in EXR_CHANNELS:
            write_exr(pass_path(root, sequence, frame, name), image, EXR_CHANNELS[name])
        else:
            write_png(pass_path(root, sequence, frame, name), np.asarray(image, np.uint8))
    write_json(pass_path(root, sequence, frame, "meta"), meta, compact=True)
    if manifest:
        append_manifest(root, manifest_entry(sequence, frame, meta))


# --------------------------------------------------------------------------- dataset.json and manifest

def dataset_header(config: dict[str, Any], roi_max_depth: float) -> dict[str, Any]:
    """The content of ``dataset.json`` for a resolved render ``config``."""
    return {
        "format_version": FORMAT_VERSION,
        "synthgen_version": __version__,
        "config": config,
        "class_map": {str(i): name for i, name in enumerate(CLASS_NAMES)},
        "roi_max_depth": float(roi_max_depth),
        "units": UNITS,
        "passes": {name: {"path": f"sequences/SSSS/{folder}/FFFFFF.{ext}", "dtype": dtype, "description": desc}
                   for name, (folder, ext, dtype, desc) in
                   [*PASSES.items(), *((n, EXTRA_PASSES[n]) for n in extra_passes(config))]},
    }


def read_header(root: str | os.PathLike) -> dict[str, Any]:
    """Read and sanity-check ``dataset.json``."""
    path = Path(root) / DATASET_FILE
    header = read_json(path)
    if not isinstance(header, dict) or "format_version" not in header:
        raise FormatError(f"{path}: not a synthgen dataset header (no format_version)")
    major = str(header["format_version"]).split(".")[0]
    if major != FORMAT_VERSION.split(".")[0]:
        raise FormatError(f"{path}: format_version {header['format_version']} is not supported "
                          f"(this synthgen reads {FORMAT_VERSION})")
    return header


def append_manifest(root: str | os.PathLike, entry: dict[str, Any]) -> None:
    """Append one completed frame to ``manifest.jsonl`` (one ``write`` call, then fsync).

    A line is appended only once all the frame's files have been renamed into
    place, so every manifest line names a complete frame.
    """
    import fcntl

    line = json.dumps(entry, separators=(",", ":"), default=_json_default) + "\n"
    path = Path(root) / MANIFEST_FILE
    try:
        with open(path, "a") as f:
            # parallel workers append to one manifest: lock so lines never interleave
            fcntl.flock(f.fileno(), fcntl.LOCK_EX)
            try:
                f.write(line)
                f.flush()
                os.fsync(f.fileno())
            finally:
                fcntl.flock(f.fileno(), fcntl.LOCK_UN)
    except OSError as exc:
        # a torn line is ignored by read_manifest, so the frame simply counts as not done
        raise OutputError(f"{path}: cannot append ({exc.strerror or exc})") from exc


def scan_manifest(root: str | os.PathLike) -> Iterator[tuple[int, dict[str, Any] | None, str]]:
    """Every non-blank line of ``manifest.jsonl``: (line number, entry or None, why not).

    A line is an entry when it is UTF-8, a JSON object, and names an integer ``sequence``
    and ``frame``; otherwise the entry is None and the reason says what it is (undecodable
    bytes are one more corrupt line, never an exception).  Nothing when there is no manifest.
    """
    path = Path(root) / MANIFEST_FILE
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except FileNotFoundError:
        return
    except OSError as exc:
        raise FormatError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    for n, line in enumerate(raw.split(b"\n"), start=1):
        if not line.strip():
            continue
        try:
            text = line.decode("utf-8")
        except UnicodeDecodeError:
            yield n, None, "not UTF-8 text"
            continue
        try:
            entry = json.loads(text)
            int(entry["sequence"]), int(entry["frame"])
        except (json.JSONDecodeError, KeyError, TypeError, ValueError, OverflowError):
            yield n, None, "not a valid manifest entry"
            continue
        if not isinstance(entry, dict) or isinstance(entry["sequence"], bool) or isinstance(entry["frame"], bool):
            yield n, None, "not a valid manifest entry"
            continue
        yield n, entry, ""


def read_manifest(root: str | os.PathLike) -> list[dict[str, Any]]:
    """Completed frames, in the order they were finished.

    Lines that are not entries (a torn last line from a crash in the middle of an append,
    undecodable bytes) are ignored: those frames count as not done; duplicate keys keep
    their last entry.  ``synthgen verify`` reports such lines, ``--repair`` rewrites them.
    """
    entries: dict[str, dict[str, Any]] = {}
    for _, entry, _ in scan_manifest(root):
        if entry is not None:
            entries[frame_key(int(entry["sequence"]), int(entry["frame"]))] = entry
    return list(entries.values())


def manifest_entry(sequence: int, frame: int, meta: dict[str, Any]) -> dict[str, Any]:
    """The manifest line of a complete frame, from its metadata (the writer's and ``--repair``'s)."""
    people = meta.get("people", [])
    return {"sequence": sequence, "frame": frame, "time_of_day": round(meta["time_of_day"], 4),
            "period": meta["period"], "people": len(people),
            "visible_people": sum(1 for p in people if p.get("bbox") is not None)}


def rewrite_manifest(root: str | os.PathLike, entries: list[dict[str, Any]]) -> None:
    """Replace ``manifest.jsonl`` atomically with ``entries``."""
    write_text(Path(root) / MANIFEST_FILE,
               "".join(json.dumps(e, separators=(",", ":"), default=_json_default) + "\n" for e in entries))


def iter_frame_keys(root: str | os.PathLike) -> Iterator[tuple[int, int]]:
    """(sequence, frame) of every frame listed in the manifest."""
    for entry in read_manifest(root):
        yield int(entry["sequence"]), int(entry["frame"])
