"""``synthgen export FORMAT DIR --out OUTDIR``: convert a dataset to other layouts.

Exporters are registered by name in :data:`EXPORTERS` and imported only when
chosen (``coco`` needs pycocotools, ``webdataset`` the webdataset package).
Each exporter module has ``export(ds, out, options) -> ExportResult``; this
package holds the shared plumbing: output-folder checks, frame iteration with a
progress bar (releasing each frame's arrays), atomic file writes and image
placement (copy / symlink / hardlink), all through :mod:`synthgen.dataset.format`.

An export is written into a hidden staging folder beside ``--out`` and moved into place
only when it succeeded, so an export that stops (a corrupt frame, Ctrl-C) leaves no
partial ``--out`` and its rerun needs no ``--overwrite``.
"""

from __future__ import annotations

import importlib
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

from synthgen.dataset import format as fmt
from synthgen.dataset.paths import check_output_path
from synthgen.errors import UsageError
from synthgen.dataset import Dataset, Frame, open_dataset


class ExportError(UsageError):
    """The export cannot run (bad output folder, missing package, unsupported data)."""


@dataclass(frozen=True)
class Exporter:
    """A registered export format: module (imported lazily), one-line help, extra packages."""

    name: str
    module: str
    help: str
    requires: tuple[str, ...] = ()


EXPORTERS: dict[str, Exporter] = {e.name: e for e in (
    Exporter("coco", "synthgen.tools.exports.coco", "COCO instances JSON with RLE masks (and keypoints)",
             ("pycocotools",)),
    Exporter("kitti-depth", "synthgen.tools.exports.kitti", "KITTI depth-completion style uint16 depth PNGs"),
    Exporter("webdataset", "synthgen.tools.exports.webdataset", "WebDataset tar shards of all passes",
             ("webdataset",)),
    Exporter("mot", "synthgen.tools.exports.mot", "MOTChallenge gt.txt + seqinfo.ini per sequence"),
    Exporter("people", "synthgen.tools.exports.people",
             "people-v1 JSON: person boxes with metric centres, images and depth (docs/format.md)"),
)}


@dataclass(frozen=True)
class ExportOptions:
    """Options shared by the exporters (each uses the ones it needs)."""

    images: str = "copy"        # coco, kitti-depth, mot, people: copy | symlink | hardlink
    shard_size: int = 1000      # webdataset: samples per shard
    progress: bool = False


@dataclass
class ExportResult:
    """What an export wrote."""

    format: str
    out: Path
    frames: int
    details: dict[str, Any] = field(default_factory=dict)

    def __str__(self) -> str:
        extra = ", ".join(f"{k} {v}" for k, v in self.details.items())
        return f"exported {self.frames} frames as {self.format} -> {self.out}" + (f" ({extra})" if extra else "")


def export(name: str, dataset: str | os.PathLike, out: str | os.PathLike, *, images: str = "copy",
           shard_size: int = 1000, overwrite: bool = False, progress: bool = False) -> ExportResult:
    """Export the dataset at ``dataset`` as format ``name`` into ``out``.

    ``out`` must not exist or be empty (``overwrite=True`` writes into it anyway), and
    may not be the dataset folder or contain it.

    Raises
    ------
    ExportError
        Unknown format, bad ``out``, missing package, empty dataset.
    synthgen.dataset.format.FormatError
        A dataset file is missing or corrupt (run ``synthgen verify``).
    """
    if name not in EXPORTERS:
        raise ExportError(f"unknown export format {name!r}; known: {', '.join(sorted(EXPORTERS))}")
    if images not in ("copy", "symlink", "hardlink"):
        raise ExportError(f"images={images!r}: expected copy, symlink or hardlink")
    if shard_size < 1:
        raise ExportError(f"shard_size {shard_size}: must be >= 1")
    exporter = EXPORTERS[name]
    try:
        module = importlib.import_module(exporter.module)
    except ImportError as exc:
        raise ExportError(f"export {name} needs {', '.join(exporter.requires) or 'a missing package'} ({exc}); "
                          f"pip install {' '.join(exporter.requires)}") from None
    ds = open_dataset(dataset)
    if len(ds) == 0:
        raise ExportError(f"{ds.root}: the manifest lists no completed frames")
    out_path = prepare_output(out, ds.root, overwrite)
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".{out_path.name}.", suffix=".tmp", dir=out_path.parent))
    except OSError as exc:
        raise ExportError(f"--out {out_path}: cannot write beside it ({exc.strerror or exc})") from None
    try:
        os.chmod(staging, 0o777 & ~_umask())   # mkdtemp makes it 0700; an export is meant to be shared
        result = module.export(ds, staging, ExportOptions(images=images, shard_size=shard_size, progress=progress))
        _publish(staging, out_path)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    result.out = out_path
    result.details = {k: v.replace(str(staging), str(out_path)) if isinstance(v, str) else v
                      for k, v in result.details.items()}
    return result


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _publish(staging: Path, out: Path) -> None:
    """Move the finished export from ``staging`` to ``out``: a rename where ``out`` is absent or
    empty; under ``--overwrite`` each top-level entry replaces the one of the same name."""
    if not out.exists() or not any(out.iterdir()):
        if out.exists():
            out.rmdir()
        os.replace(staging, out)
        return
    for entry in staging.iterdir():
        target = out / entry.name
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        os.replace(entry, target)
    staging.rmdir()


# --------------------------------------------------------------------------- plumbing

def prepare_output(out: str | os.PathLike, dataset_root: str | os.PathLike, overwrite: bool = False) -> Path:
    """Check the output folder and create its parent; returns it (absolute)."""
    out = Path(out).absolute()
    root = Path(dataset_root).absolute()
    if out == root or root.is_relative_to(out):
        raise ExportError(f"--out {out}: is (or contains) the dataset folder {root}")
    check_output_path(out)
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise ExportError(f"--out {out}: not empty (use --overwrite to write into it)")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ExportError(f"--out {out}: cannot create {out.parent} ({exc.strerror or exc})") from None
    return out


def iter_frames(ds: Dataset, progress: bool = False, desc: str = "exporting") -> Iterator[Frame]:
    """The dataset's frames in (sequence, frame) order with a progress bar; each frame's
    cached arrays are released once the caller is done with it (memory stays flat)."""
    from tqdm import tqdm

    frames = ds.frames()
    with tqdm(total=len(frames), unit="frame", desc=desc, disable=not progress, dynamic_ncols=True) as bar:
        for frame in frames:
            try:
                yield frame
            finally:
                frame.release()
            bar.update(1)


def place_file(src: str | os.PathLike, dst: str | os.PathLike, mode: str = "copy") -> None:
    """Put ``src`` at ``dst`` by ``copy``, relative ``symlink`` or ``hardlink``, atomically
    (replacing what is there)."""
    src, dst = Path(src).absolute(), Path(dst)
    if not src.is_file():
        raise fmt.FormatError(f"{src}: missing")
    dst.parent.mkdir(parents=True, exist_ok=True)
    if mode == "copy":
        fmt.atomic_write(dst, lambda tmp: shutil.copyfile(src, tmp))
        return
    tmp = dst.parent / f".{dst.name}.{os.getpid()}.tmplink"
    if tmp.exists() or tmp.is_symlink():
        tmp.unlink()
    try:
        if mode == "symlink":
            os.symlink(os.path.relpath(src, dst.parent.absolute()), tmp)
        elif mode == "hardlink":
            os.link(src, tmp)
        else:
            raise ExportError(f"unknown image mode {mode!r}")
        os.replace(tmp, dst)
    except OSError as exc:
        if tmp.is_symlink() or tmp.exists():
            tmp.unlink()
        raise ExportError(f"cannot {mode} {src} -> {dst}: {exc}") from None


def frame_stem(frame: Frame) -> str:
    """``SSSS_FFFFFF``: a flat, unique file stem / sample key for a frame."""
    return f"{frame.sequence:04d}_{frame.index:06d}"
