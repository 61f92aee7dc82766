"""WebDataset export: tar shards of every frame's files, byte for byte.

Layout::

    OUT/shard-000000.tar, shard-000001.tar, ...   ``shard_size`` samples each
    OUT/dataset.json                              copy of the dataset header (class map, units, ...)
    OUT/index.json                                shards, their sample counts, the sample extensions

Each sample's key is ``SSSS_FFFFFF`` and it holds the dataset's files unchanged:
``rgb.png``, ``depth.exr``, ``instance.png``, ``semantic.png``, ``roi.png``,
``meta.json``, and the ``--passes`` files the dataset has (``normal.exr``, ``flow_fw.exr``,
``flow_fw_valid.png``, ``flow_bw.exr``, ``flow_bw_valid.png``).  Read with::

    import webdataset as wds
    for sample in wds.WebDataset("OUT/shard-{000000..000003}.tar"):
        sample["__key__"], sample["depth.exr"]            # bytes

Shards are written as ``shard-NNNNNN.tar.partial`` and renamed when complete.
"""

from __future__ import annotations

import os
from pathlib import Path

from synthgen.dataset import format as fmt
from synthgen.tools.exports import ExportOptions, ExportResult, frame_stem, iter_frames

#: Sample extension -> dataset file (pass name).
MEMBERS: dict[str, str] = {
    "rgb.png": "rgb",
    "depth.exr": "depth",
    "instance.png": "instance",
    "semantic.png": "semantic",
    "roi.png": "roi",
    "meta.json": "meta",
}
PARTIAL = ".partial"


def _read(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise fmt.FormatError(f"{path}: missing") from None


def export(ds, out: Path, options: ExportOptions) -> ExportResult:
    """Write the shards; see the module docstring."""
    import webdataset as wds

    shards: list[dict[str, int | str]] = []
    counts: dict[str, int] = {}

    def finished(fname: str) -> None:
        final = fname[: -len(PARTIAL)]
        os.replace(fname, final)
        shards.append({"name": Path(final).name, "samples": counts.pop(fname, 0)})

    members = {**MEMBERS, **{f"{name}.{fmt.EXTRA_PASSES[name][1]}": name
                             for name in fmt.extra_passes(ds.header.get("config") or {})}}
    pattern = str(out / f"shard-%06d.tar{PARTIAL}")
    frames = 0
    with wds.ShardWriter(pattern, maxcount=options.shard_size, maxsize=float("inf"), post=finished,
                         verbose=0) as sink:
        for frame in iter_frames(ds, options.progress, "webdataset"):
            sample = {"__key__": frame_stem(frame)}
            for ext, name in members.items():
                sample[ext] = _read(frame.path(name))
            sink.write(sample)
            counts[sink.fname] = counts.get(sink.fname, 0) + 1
            frames += 1
    fmt.write_json(out / "dataset.json", ds.header)
    fmt.write_json(out / "index.json", {"samples": frames, "shard_size": options.shard_size,
                                        "members": list(members), "shards": shards})
    return ExportResult("webdataset", out, frames, {"shards": len(shards)})
