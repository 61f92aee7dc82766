"""``synthgen verify``: check every frame of a dataset against the format contract.

The contract is ``docs/format.md``; the checks, per manifest frame:

* every file (rgb, depth, instance, semantic, sky, roi, meta) is present and
  decodes with the documented dtype, and every pass has the frame's
  ``height x width`` (``meta``; which must match the dataset's resolution);
* depth has no NaN and no finite value <= 0; ``sky`` is exactly the non-finite
  depth, ``roi`` exactly ``finite & depth <= roi_max_depth`` (masks are 0/255);
* the instance ids are people ids of the metadata; each person's ``bbox`` is
  the extent of their mask (x1, y1 exclusive) and ``visible_pixels`` its pixel
  count (``bbox`` is None exactly when the person is absent from the mask);
* the semantic ids are in the class map, pixels of a person are ``person`` and
  the ``sky`` class is exactly the non-finite depth;
* the metadata agrees with its manifest line (sequence/frame, period, time of
  day, people and visible people counts).

And for the whole dataset: duplicate or invalid manifest lines are problems;
frames on disk with a complete ``meta`` that the manifest does not list are
*warnings* ("unlisted": ``render --resume`` re-renders them).

``verify_dataset`` streams: workers read one frame at a time and send back
only the problems found.  ``repair`` rewrites the manifest without the bad
frames so that ``synthgen render --resume`` renders them again.

:func:`write_frame` / :func:`write_fake_dataset` write small contract-conforming
datasets without Blender (tests, benchmarks, examples).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from . import format as fmt

#: Visibility values of a ``joints_2d`` entry.
JOINT_VISIBILITY = ("visible", "occluded", "outside")
_DETAIL = 4  # how many offending people to name in one message


@dataclass(frozen=True)
class Problem:
    """One violation: the frame (``"SSSS/FFFFFF"``, or ``""`` for the dataset), the file
    (relative to the dataset root) and what is wrong."""

    frame_key: str
    path: str
    message: str

    def __str__(self) -> str:
        return f"{self.frame_key or '-':<12} {self.path}: {self.message}"


@dataclass
class VerifyReport:
    """Result of :func:`verify_dataset`.

    ``problems`` fail the check (exit 1); ``warnings`` (unlisted frames) do not.
    ``bad_frames`` are the manifest frames with at least one problem in their files:
    :func:`repair` drops exactly these from the manifest.
    """

    root: Path
    frames_checked: int = 0
    problems: list[Problem] = field(default_factory=list)
    warnings: list[Problem] = field(default_factory=list)
    bad_frames: list[str] = field(default_factory=list)
    manifest_needs_rewrite: bool = False

    @property
    def ok(self) -> bool:
        """True when no problem was found (warnings allowed)."""
        return not self.problems

    def summary(self) -> str:
        """One line: frames checked, problems, bad frames, warnings."""
        state = "OK" if self.ok else "FAILED"
        return (f"{state}: {self.frames_checked} frames checked, {len(self.problems)} problems in "
                f"{len(self.bad_frames)} frames, {len(self.warnings)} warnings")

    def format(self) -> str:
        """The full report: one line per problem and warning, then the summary."""
        lines = [str(p) for p in self.problems]
        lines += [f"{str(w)} (warning)" for w in self.warnings]
        return "\n".join(lines + [self.summary()])


# --------------------------------------------------------------------------- per-frame checks

def _rel(root: Path, path: Path) -> str:
    try:
        return str(path.relative_to(root))
    except ValueError:
        return str(path)


def _strip(message: str, path: Path) -> str:
    """FormatError messages start with the path; the report shows it in its own column."""
    prefix = f"{path}: "
    return message[len(prefix):] if message.startswith(prefix) else message


def _ids(values: Iterable[int], limit: int = 8) -> str:
    values = sorted(int(v) for v in values)
    more = f", ... ({len(values)} in all)" if len(values) > limit else ""
    return "[" + ", ".join(map(str, values[:limit])) + more + "]"


def mask_extents(instance: np.ndarray) -> dict[int, tuple[list[int], int]]:
    """``id -> ([x0, y0, x1, y1], pixels)`` (x1, y1 exclusive) of every id > 0 in ``instance``.

    An independent implementation (sorting the person pixels) of what
    :func:`synthgen.annotate.instance_boxes` computes, so verify does not trust the
    code that wrote the metadata.
    """
    instance = np.asarray(instance)
    width = instance.shape[1]
    flat = instance.ravel()
    idx = np.flatnonzero(flat)
    if idx.size == 0:
        return {}
    vals = flat[idx]
    order = np.argsort(vals, kind="stable")
    vals, idx = vals[order], idx[order]
    starts = np.flatnonzero(np.r_[True, vals[1:] != vals[:-1]])
    counts = np.diff(np.r_[starts, vals.size])
    rows, cols = idx // width, idx % width
    x0, x1 = np.minimum.reduceat(cols, starts), np.maximum.reduceat(cols, starts) + 1
    y0, y1 = np.minimum.reduceat(rows, starts), np.maximum.reduceat(rows, starts) + 1
    return {int(vals[s]): ([int(a), int(b), int(c), int(d)], int(n))
            for s, a, b, c, d, n in zip(starts, x0, y0, x1, y1, counts)}


def check_frame(root: str | os.PathLike, sequence: int, frame: int, context: dict[str, Any],
                entry: dict[str, Any] | None = None) -> list[Problem]:
    """All contract violations of one frame.

    ``context``: ``roi_max_depth``, ``class_ids`` (set of ints), ``person_class`` and
    ``sky_class`` (int or None) and ``resolution`` ((W, H) or None), see :func:`frame_context`.
    ``entry`` is the frame's manifest line (checked against the metadata).
    """
    root = Path(root)
    key = fmt.frame_key(sequence, frame)
    problems: list[Problem] = []

    def add(name: str, message: str) -> None:
        problems.append(Problem(key, _rel(root, fmt.pass_path(root, sequence, frame, name)), message))

    data: dict[str, Any] = {}
    for name in ("meta", *fmt.PASSES):
        path = fmt.pass_path(root, sequence, frame, name)
        try:
            data[name] = fmt.read_pass(root, sequence, frame, name)
        except fmt.FormatError as exc:
            add(name, _strip(str(exc), path))

    # ---- metadata
    meta = data.get("meta")
    shape = None
    people: list[dict[str, Any]] | None = None
    if meta is not None:
        if not isinstance(meta, dict):
            add("meta", "not a JSON object")
            meta = None
        else:
            if meta.get("sequence") != sequence or meta.get("frame") != frame:
                add("meta", f"names sequence {meta.get('sequence')!r} frame {meta.get('frame')!r}")
            w, h = meta.get("width"), meta.get("height")
            if isinstance(w, int) and isinstance(h, int) and w > 0 and h > 0:
                shape = (h, w)
                res = context.get("resolution")
                if res is not None and (w, h) != tuple(res):
                    add("meta", f"width x height {w}x{h} differs from the dataset resolution {res[0]}x{res[1]}")
            else:
                add("meta", f"bad width/height {w!r}/{h!r}")
            for name, dims in (("K", (3, 3)), ("world_to_camera", (4, 4))):
                try:
                    arr = np.asarray(meta.get(name), dtype=np.float64)
                    good = arr.shape == dims and bool(np.isfinite(arr).all())
                except (TypeError, ValueError):
                    good = False
                if not good:
                    add("meta", f"{name} is not a finite {dims[0]}x{dims[1]} matrix")
            people = meta.get("people")
            if not isinstance(people, list) or not all(isinstance(p, dict) and "id" in p for p in people):
                add("meta", "people is not a list of objects with an id")
                people = None
    if shape is None:  # fall back on any decoded pass for the shape checks
        shape = next((data[n].shape[:2] for n in fmt.PASSES if n in data), None)

    # ---- shapes and dtypes (dtype is checked by the reader)
    for name in fmt.PASSES:
        if name not in data or shape is None:
            continue
        want = shape + (3,) if name == "rgb" else shape
        if data[name].shape != want:
            add(name, f"shape {data[name].shape}, expected {want}")
            del data[name]

    # ---- depth, sky, roi
    depth = data.get("depth")
    if depth is not None:
        nan = np.isnan(depth)
        if nan.any():
            add("depth", f"{int(nan.sum())} NaN pixels")
        finite = np.isfinite(depth)
        with np.errstate(invalid="ignore"):
            nonpos = finite & (depth <= 0)
        if nonpos.any():
            add("depth", f"{int(nonpos.sum())} pixels with finite depth <= 0")
        for name, want in (("sky", ~finite), ("roi", finite & (depth <= context["roi_max_depth"]))):
            mask = data.get(name)
            if mask is None:
                continue
            odd = (mask != 0) & (mask != 255)
            if odd.any():
                add(name, f"{int(odd.sum())} pixels neither 0 nor 255")
            wrong = (mask == 255) != want
            if wrong.any():
                rule = ("non-finite depth" if name == "sky"
                        else f"finite depth <= roi_max_depth ({context['roi_max_depth']:g} m)")
                add(name, f"differs from {rule} at {int(wrong.sum())} pixels")

    # ---- instance vs people
    instance = data.get("instance")
    if instance is not None and people is not None:
        by_id: dict[int, dict[str, Any]] = {}
        dup = set()
        for p in people:
            pid = int(p["id"])
            if pid in by_id:
                dup.add(pid)
            by_id[pid] = p
        if dup:
            add("meta", f"duplicate people ids {_ids(dup)}")
        if 0 in by_id:
            add("meta", "a person has id 0 (reserved for 'no person')")
        extents = mask_extents(instance)
        unknown = set(extents) - set(by_id)
        if unknown:
            add("instance", f"instance ids {_ids(unknown)} are not people in the metadata")
        bad_box, bad_count, bad_none, bad_vf, bad_joints = [], [], [], [], []
        for pid, p in by_id.items():
            box, count = extents.get(pid, (None, 0))
            meta_box = p.get("bbox")
            if (meta_box is None) != (box is None):
                bad_none.append(f"id {pid}: bbox {meta_box}, mask {'absent' if box is None else box}")
            elif box is not None and list(meta_box) != box:
                bad_box.append(f"id {pid}: meta {list(meta_box)}, mask {box}")
            if p.get("visible_pixels") != count:
                bad_count.append(f"id {pid}: meta {p.get('visible_pixels')}, mask {count}")
            vf = p.get("visible_fraction")
            if vf is not None and not (isinstance(vf, (int, float)) and 0.0 <= vf <= 1.0):
                bad_vf.append(f"id {pid}: {vf!r}")
            joints = p.get("joints_2d")
            if joints is not None and not _joints_ok(joints):
                bad_joints.append(f"id {pid}")
        for items, what in ((bad_none, "bbox None iff absent from the mask, violated"),
                            (bad_box, "bbox differs from the mask extent"),
                            (bad_count, "visible_pixels differs from the mask count"),
                            (bad_vf, "visible_fraction outside [0, 1]"),
                            (bad_joints, "joints_2d is not a list of [u, v, visible|occluded|outside]")):
            if items:
                detail = "; ".join(items[:_DETAIL]) + ("; ..." if len(items) > _DETAIL else "")
                add("meta", f"{what} for {len(items)} people ({detail})")

    # ---- semantic
    semantic = data.get("semantic")
    if semantic is not None:
        present = np.flatnonzero(np.bincount(semantic.ravel(), minlength=256))
        unknown = set(present.tolist()) - context["class_ids"]
        if unknown:
            add("semantic", f"class ids {_ids(unknown)} are not in the class map")
        if instance is not None and context.get("person_class") is not None:
            wrong = (instance > 0) & (semantic != context["person_class"])
            if wrong.any():
                add("semantic", f"{int(wrong.sum())} pixels of people (instance > 0) are not class 'person'")
        if depth is not None and context.get("sky_class") is not None:
            wrong = (semantic == context["sky_class"]) != ~np.isfinite(depth)
            if wrong.any():
                add("semantic", f"class 'sky' differs from non-finite depth at {int(wrong.sum())} pixels")

    # ---- manifest line vs metadata
    if entry is not None and meta is not None:
        mismatch = []
        if people is not None:
            visible = sum(1 for p in people if p.get("bbox") is not None)
            if "people" in entry and entry["people"] != len(people):
                mismatch.append(f"people {entry['people']} (meta {len(people)})")
            if "visible_people" in entry and entry["visible_people"] != visible:
                mismatch.append(f"visible_people {entry['visible_people']} (meta {visible})")
        if "period" in entry and "period" in meta and entry["period"] != meta["period"]:
            mismatch.append(f"period {entry['period']!r} (meta {meta['period']!r})")
        t_m, t_f = entry.get("time_of_day"), meta.get("time_of_day")
        if isinstance(t_m, (int, float)) and isinstance(t_f, (int, float)) and abs(t_m - t_f) > 1e-3:
            mismatch.append(f"time_of_day {t_m} (meta {t_f})")
        if mismatch:
            problems.append(Problem(key, fmt.MANIFEST_FILE, "manifest line disagrees with the metadata: "
                                    + ", ".join(mismatch)))
    return problems


def _joints_ok(joints: Any) -> bool:
    items = joints.values() if isinstance(joints, dict) else joints
    try:
        return all(len(j) == 3 and j[2] in JOINT_VISIBILITY and all(isinstance(c, (int, float)) for c in j[:2])
                   for j in items)
    except TypeError:
        return False


def frame_context(header: dict[str, Any]) -> dict[str, Any]:
    """The dataset-wide values :func:`check_frame` needs, from ``dataset.json``."""
    class_map = {int(k): v for k, v in header.get("class_map", {}).items()}
    person = [k for k, v in class_map.items() if v == "person"]
    sky = [k for k, v in class_map.items() if v == "sky"]
    res = (header.get("config") or {}).get("resolution")
    return {
        "roi_max_depth": float(header["roi_max_depth"]),
        "class_ids": set(class_map),
        "person_class": person[0] if person else None,
        "sky_class": sky[0] if sky else None,
        "resolution": tuple(res) if isinstance(res, (list, tuple)) and len(res) == 2 else None,
    }


# --------------------------------------------------------------------------- dataset

def _check_task(task: tuple[str, int, int, dict[str, Any], dict[str, Any]]) -> tuple[str, list[Problem]]:
    root, seq, frame, context, entry = task
    return fmt.frame_key(seq, frame), check_frame(root, seq, frame, context, entry)


def _scan_manifest(root: Path) -> tuple[list[dict[str, Any]], list[Problem]]:
    """Manifest entries (deduplicated, as readers see them) and line-level problems."""
    path = root / fmt.MANIFEST_FILE
    problems: list[Problem] = []
    if not path.exists():
        problems.append(Problem("", fmt.MANIFEST_FILE, "missing"))
        return [], problems
    lines = path.read_text(errors="replace").splitlines()
    seen: dict[str, int] = {}
    for n, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            entry = json.loads(line)
            key = fmt.frame_key(int(entry["sequence"]), int(entry["frame"]))
        except (json.JSONDecodeError, KeyError, TypeError, ValueError):
            torn = " (a torn last line: an interrupted append)" if n == len(lines) else ""
            problems.append(Problem("", fmt.MANIFEST_FILE, f"line {n} is not a valid manifest entry{torn}"))
            continue
        if key in seen:
            problems.append(Problem(key, fmt.MANIFEST_FILE, f"duplicate manifest line {n} (first on line {seen[key]})"))
        else:
            seen[key] = n
    return fmt.read_manifest(root), problems


def _unlisted(root: Path, listed: set[str]) -> list[Problem]:
    """Frames with a complete (decodable) meta on disk that the manifest lacks."""
    out = []
    seq_root = root / "sequences"
    if not seq_root.is_dir():
        return out
    for seq_dir in sorted(p for p in seq_root.iterdir() if p.is_dir() and p.name.isdigit()):
        meta_dir = seq_dir / "meta"
        if not meta_dir.is_dir():
            continue
        for meta in sorted(meta_dir.glob("[0-9]*.json")):
            if not meta.stem.isdigit():
                continue
            key = fmt.frame_key(int(seq_dir.name), int(meta.stem))
            if key in listed:
                continue
            try:
                fmt.read_json(meta)
            except fmt.FormatError:
                continue  # an incomplete frame: nothing to say, render --resume redoes it
            out.append(Problem(key, _rel(root, meta), "unlisted: complete metadata but not in the manifest "
                                                      "(render --resume re-renders it)"))
    return out


def verify_dataset(path: str | os.PathLike, workers: int | None = None, progress: bool = False,
                   chunksize: int | None = None) -> VerifyReport:
    """Check every manifest frame of the dataset at ``path`` (see the module docstring).

    Parameters
    ----------
    workers : int, optional
        Processes (default ``os.cpu_count()``); 1 checks in this process.
    progress : bool
        tqdm progress bar on stderr.

    Raises
    ------
    synthgen.format.FormatError
        When ``path`` is not a dataset (no readable ``dataset.json``).
    """
    from tqdm import tqdm

    root = Path(path)
    if not root.is_dir():
        raise fmt.FormatError(f"{root}: not a directory")
    header = fmt.read_header(root)
    context = frame_context(header)
    entries, manifest_problems = _scan_manifest(root)
    report = VerifyReport(root=root)
    report.manifest_needs_rewrite = bool(manifest_problems) and (root / fmt.MANIFEST_FILE).exists()
    keys = sorted((int(e["sequence"]), int(e["frame"])) for e in entries)
    by_key = {fmt.frame_key(int(e["sequence"]), int(e["frame"])): e for e in entries}
    tasks = ((str(root), s, f, context, by_key[fmt.frame_key(s, f)]) for s, f in keys)
    workers = max(1, int(workers or os.cpu_count() or 1))
    results: dict[str, list[Problem]] = {}
    bar = tqdm(total=len(keys), unit="frame", desc="verifying", disable=not progress, dynamic_ncols=True)
    try:
        if workers == 1 or len(keys) <= 1:
            for task in tasks:
                key, found = _check_task(task)
                if found:
                    results[key] = found
                bar.update(1)
        else:
            from concurrent.futures import ProcessPoolExecutor

            chunk = chunksize or max(1, min(32, len(keys) // (workers * 8) or 1))
            with ProcessPoolExecutor(max_workers=min(workers, len(keys))) as pool:
                for key, found in pool.map(_check_task, tasks, chunksize=chunk):
                    if found:
                        results[key] = found
                    bar.update(1)
    finally:
        bar.close()
    report.frames_checked = len(keys)
    for s, f in keys:
        report.problems.extend(results.get(fmt.frame_key(s, f), []))
    report.bad_frames = sorted(k for k, found in results.items()
                               if any(p.path != fmt.MANIFEST_FILE for p in found))
    report.problems.extend(manifest_problems)
    report.warnings = _unlisted(root, set(by_key))
    return report


def repair(report: VerifyReport) -> list[str]:
    """Rewrite the manifest without ``report.bad_frames`` (and without duplicate or torn lines).

    Returns the frame keys dropped.  ``synthgen render ... --resume`` then re-renders them.
    """
    root = report.root
    bad = set(report.bad_frames)
    if not bad and not report.manifest_needs_rewrite:
        return []
    entries = fmt.read_manifest(root)
    keep = [e for e in entries if fmt.frame_key(int(e["sequence"]), int(e["frame"])) not in bad]
    fmt.rewrite_manifest(root, keep)
    return sorted(bad)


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
    fmt.write_png(fmt.pass_path(root, sequence, frame, "rgb"), np.asarray(rgb, np.uint8))
    fmt.write_depth_exr(fmt.pass_path(root, sequence, frame, "depth"), depth)
    fmt.write_png(fmt.pass_path(root, sequence, frame, "instance"), instance)
    fmt.write_png(fmt.pass_path(root, sequence, frame, "semantic"), np.asarray(semantic, np.uint8))
    fmt.write_png(fmt.pass_path(root, sequence, frame, "sky"), fmt.sky_mask(depth))
    fmt.write_png(fmt.pass_path(root, sequence, frame, "roi"), fmt.roi_mask(depth, roi_max_depth))
    fmt.write_json(fmt.pass_path(root, sequence, frame, "meta"), meta)
    if manifest:
        fmt.append_manifest(root, {"sequence": sequence, "frame": frame, "time_of_day": round(time_of_day, 4),
                                   "period": period, "people": len(entries),
                                   "visible_people": sum(1 for e in entries if e["bbox"] is not None)})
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
    ``joints_2d`` for :data:`synthgen.humans.JOINT_NAMES` (visible / occluded / outside in
    turn; all outside for the invisible person).
    """
    root = Path(root)
    write_header(root, width, height, fps=fps, roi_max_depth=roi_max_depth, crowd=people + 1,
                 sequences=sequences, frames=frames)
    periods = {12.0: "day", 20.5: "twilight", 23.0: "night"}
    n_joints = 0
    if joints:
        from .humans import JOINT_NAMES

        n_joints = len(JOINT_NAMES)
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
