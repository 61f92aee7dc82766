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
  day, people and visible people counts);
* ``--camera cctv`` frames: ``dist`` is five finite numbers and ``camera_effects``
  an object (boxes, counts and masks are checked on the distorted passes as stored,
  so they hold for any lens).

And for the whole dataset: duplicate or invalid manifest lines are problems;
frames on disk with a complete ``meta`` that the manifest does not list are
*warnings* ("unlisted": ``render --resume`` re-renders them).

``verify_dataset`` streams: workers read one frame at a time and send back
only the problems found.  ``repair`` rewrites the manifest without the bad
frames so that ``synthgen render --resume`` renders them again.

Small contract-conforming datasets without Blender (for tests and benchmarks) are
written by :mod:`synthgen.testing`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from synthgen.dataset import format as fmt

#: Visibility values of a ``joints_2d`` entry.
from synthgen.core.labels import JOINT_VISIBILITY  # noqa: E402  (re-exported for callers of verify)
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
    relisted: list[str] = field(default_factory=list)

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
    :func:`synthgen.render.annotate.instance_boxes` computes, so verify does not trust the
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


#: ``add(pass_name, message)``: record a problem of one frame's pass (or ``"meta"``).
_Add = Callable[[str, str], None]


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

    meta, shape, people = _check_meta(data.get("meta"), sequence, frame, context, add)
    if shape is None:  # fall back on any decoded pass for the shape checks
        shape = next((data[n].shape[:2] for n in fmt.PASSES if n in data), None)
    _check_shapes(data, shape, add)
    _check_depth_masks(data, context, add)
    if data.get("instance") is not None and people is not None:
        _check_people(data["instance"], people, add)
    if data.get("semantic") is not None:
        _check_semantic(data["semantic"], data.get("instance"), data.get("depth"), context, add)
    if entry is not None and meta is not None:
        mismatch = _manifest_mismatch(entry, meta, people)
        if mismatch:
            problems.append(Problem(key, fmt.MANIFEST_FILE, "manifest line disagrees with the metadata: "
                                    + ", ".join(mismatch)))
    return problems


def _check_meta(meta: Any, sequence: int, frame: int, context: dict[str, Any],
                add: _Add) -> tuple[dict[str, Any] | None, tuple[int, int] | None, list[dict[str, Any]] | None]:
    """The metadata's own checks; returns (meta or None, its (H, W) or None, its people or None)."""
    if meta is None:
        return None, None, None
    if not isinstance(meta, dict):
        add("meta", "not a JSON object")
        return None, None, None
    shape = None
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
        if not _finite_array(meta.get(name), dims):
            add("meta", f"{name} is not a finite {dims[0]}x{dims[1]} matrix")
    if "dist" in meta and not _finite_array(meta["dist"], (5,)):   # a lens: OpenCV [k1, k2, p1, p2, k3] of K
        add("meta", "dist is not 5 finite numbers [k1, k2, p1, p2, k3]")
    if "camera_effects" in meta and not isinstance(meta["camera_effects"], dict):
        add("meta", "camera_effects is not an object")
    people = meta.get("people")
    if not isinstance(people, list) or not all(isinstance(p, dict) and "id" in p for p in people):
        add("meta", "people is not a list of objects with an id")
        people = None
    return meta, shape, people


def _finite_array(value: Any, shape: tuple[int, ...]) -> bool:
    """Whether ``value`` is an array of ``shape`` of finite numbers."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        return False
    return arr.shape == shape and bool(np.isfinite(arr).all())


def _check_shapes(data: dict[str, Any], shape: tuple[int, int] | None, add: _Add) -> None:
    """Every pass is (H, W) ((H, W, 3) for RGB); a pass of the wrong shape is dropped from ``data``
    (its dtype is checked by the reader)."""
    for name in fmt.PASSES:
        if name not in data or shape is None:
            continue
        want = shape + (3,) if name == "rgb" else shape
        if data[name].shape != want:
            add(name, f"shape {data[name].shape}, expected {want}")
            del data[name]


def _check_depth_masks(data: dict[str, Any], context: dict[str, Any], add: _Add) -> None:
    """Depth is positive or +inf (never NaN); the sky and ROI masks are 0/255 and follow it."""
    depth = data.get("depth")
    if depth is None:
        return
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


def _check_people(instance: np.ndarray, people: list[dict[str, Any]], add: _Add) -> None:
    """The people of the metadata against the instance mask: ids, boxes, pixel counts, fractions, joints."""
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


def _check_semantic(semantic: np.ndarray, instance: np.ndarray | None, depth: np.ndarray | None,
                    context: dict[str, Any], add: _Add) -> None:
    """Semantic ids are in the class map; people pixels are 'person', sky pixels are non-finite depth."""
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


def _manifest_mismatch(entry: dict[str, Any], meta: dict[str, Any],
                       people: list[dict[str, Any]] | None) -> list[str]:
    """Where the frame's manifest line disagrees with its metadata (people, visible people, period, hour)."""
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
    return mismatch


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
    last = max((n for n, _, _ in fmt.scan_manifest(root)), default=0)
    seen: dict[str, int] = {}
    for n, entry, why in fmt.scan_manifest(root):
        if entry is None:
            torn = " (a torn last line: an interrupted append)" if n == last and why != "not UTF-8 text" else ""
            problems.append(Problem("", fmt.MANIFEST_FILE, f"line {n} is {why}{torn}"))
            continue
        key = fmt.frame_key(int(entry["sequence"]), int(entry["frame"]))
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
    synthgen.dataset.format.FormatError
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
    """Rewrite the manifest from the frames on disk: without ``report.bad_frames`` (and without
    duplicate, torn or undecodable lines), and with every unlisted frame that is complete
    and passes :func:`check_frame` listed again.

    Takes the dataset's writer lock (:class:`~synthgen.dataset.lock.DatasetLock`), so it
    never rewrites a manifest a render is appending to (:class:`~synthgen.errors.BusyError`).
    Returns the frame keys dropped; ``report.relisted`` gets the keys listed again.
    ``synthgen render ... --resume`` then re-renders the dropped ones.
    """
    from synthgen.dataset.lock import DatasetLock

    root = report.root
    bad = set(report.bad_frames)
    with DatasetLock(root, flag="verify --repair"):
        entries = fmt.read_manifest(root)
        keep = [e for e in entries if fmt.frame_key(int(e["sequence"]), int(e["frame"])) not in bad]
        relisted = _relist(root, {fmt.frame_key(int(e["sequence"]), int(e["frame"])) for e in entries})
        report.relisted = [fmt.frame_key(s, f) for s, f, _ in relisted]
        if not bad and not report.manifest_needs_rewrite and not relisted:
            return []
        fmt.rewrite_manifest(root, keep + [fmt.manifest_entry(s, f, meta) for s, f, meta in relisted])
    return sorted(bad)


def _below(index: int, count: Any) -> bool:
    return isinstance(count, int) and not isinstance(count, bool) and 0 <= index < count


def _relist(root: Path, listed: set[str]) -> list[tuple[int, int, dict[str, Any]]]:
    """(sequence, frame, meta) of every frame on disk that the manifest lacks and that is
    complete and valid, within the dataset's sequences and frames: what a lost or undecodable
    manifest line no longer lists."""
    header = fmt.read_header(root)
    context = frame_context(header)
    config = header.get("config") or {}
    found = []
    for warning in _unlisted(root, listed):
        seq, frame = (int(part) for part in warning.frame_key.split("/"))
        if not (_below(seq, config.get("sequences")) and _below(frame, config.get("frames"))):
            continue   # not a frame of this dataset's config
        if check_frame(root, seq, frame, context):
            continue
        try:
            meta = fmt.read_json(fmt.pass_path(root, seq, frame, "meta"))
            fmt.manifest_entry(seq, frame, meta)
        except (fmt.FormatError, KeyError, TypeError, ValueError):
            continue
        found.append((seq, frame, meta))
    return sorted(found, key=lambda t: (t[0], t[1]))
