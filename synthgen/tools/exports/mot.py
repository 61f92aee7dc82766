"""MOTChallenge export (``mot``): one MOT sequence per synthgen sequence.

Layout::

    OUT/synthgen-SSSS/seqinfo.ini
    OUT/synthgen-SSSS/gt/gt.txt
    OUT/synthgen-SSSS/img1/000001.png ...     RGB (copies or links), frame f -> f + 1

``gt.txt`` rows (MOT17/MOT20 ground-truth columns)::

    frame, id, bb_left, bb_top, bb_width, bb_height, conf, class, visibility

* ``frame``: 1-based (synthgen frame + 1); ``id``: the person id (>= 1, stable);
* the box: MOTChallenge coordinates are **1-based** like its frame numbers, so
  ``bb_left = x0 + 1``, ``bb_top = y0 + 1``, ``bb_width = x1 - x0``,
  ``bb_height = y1 - y0`` for a synthgen bbox ``[x0, y0, x1, y1]`` (x1, y1 exclusive);
* ``conf`` 1 (the "consider this entry" flag), ``class`` 1 (pedestrian);
* ``visibility``: the person's ``visible_fraction`` when the metadata has it, else 1.0;
* only people with a bbox (visible in that frame); rows sorted by frame, then id.

The box is the *visible* mask's extent (synthgen has no amodal boxes), unlike
MOT17's ground truth, which boxes the whole (partly occluded) body.
"""

from __future__ import annotations

import configparser
import io
from pathlib import Path

from synthgen.dataset import format as fmt
from synthgen.tools.exports import ExportOptions, ExportResult, iter_frames, place_file

PEDESTRIAN = 1


def sequence_name(sequence: int) -> str:
    """``synthgen-SSSS``."""
    return f"synthgen-{sequence:04d}"


def gt_rows(meta: dict) -> list[tuple]:
    """The ``gt.txt`` rows of one frame's metadata, sorted by id."""
    rows = []
    for p in sorted(meta["people"], key=lambda p: int(p["id"])):
        if p.get("bbox") is None:
            continue
        x0, y0, x1, y1 = (int(c) for c in p["bbox"])
        vis = float(p["visible_fraction"]) if p.get("visible_fraction") is not None else 1.0
        rows.append((int(meta["frame"]) + 1, int(p["id"]), x0 + 1, y0 + 1, x1 - x0, y1 - y0, 1, PEDESTRIAN, vis))
    return rows


def format_row(row: tuple) -> str:
    """One ``gt.txt`` line."""
    *ints, vis = row
    return ",".join(str(v) for v in ints) + f",{vis:.6g}"


def seqinfo(name: str, fps: float, length: int, width: int, height: int) -> str:
    """The ``seqinfo.ini`` text."""
    cfg = configparser.ConfigParser()
    cfg.optionxform = str  # keep the camelCase keys
    rate = int(fps) if float(fps).is_integer() else fps
    cfg["Sequence"] = {"name": name, "imDir": "img1", "frameRate": str(rate), "seqLength": str(length),
                       "imWidth": str(width), "imHeight": str(height), "imExt": ".png"}
    buf = io.StringIO()
    cfg.write(buf, space_around_delimiters=False)
    return buf.getvalue()


def export(ds, out: Path, options: ExportOptions) -> ExportResult:
    """Write one MOT sequence folder per synthgen sequence; see the module docstring."""
    fps = float((ds.header.get("config") or {}).get("fps", 10.0))
    seqs: dict[int, dict] = {}
    frames = rows_total = 0

    def finish(seq: int) -> None:
        info = seqs[seq]
        d = out / sequence_name(seq)
        fmt.write_text(d / "gt" / "gt.txt", "".join(format_row(r) + "\n" for r in info["rows"]))
        fmt.write_text(d / "seqinfo.ini", seqinfo(sequence_name(seq), fps, info["last"] + 1, info["w"], info["h"]))

    current = None
    for frame in iter_frames(ds, options.progress, "mot"):
        if frame.sequence != current:
            if current is not None:
                finish(current)
                seqs[current]["rows"] = []  # keep memory flat: only the current sequence's rows
            current = frame.sequence
        meta = frame.meta
        info = seqs.setdefault(frame.sequence, {"rows": [], "last": -1, "frames": 0,
                                                "w": int(meta["width"]), "h": int(meta["height"])})
        place_file(frame.path("rgb"), out / sequence_name(frame.sequence) / "img1" / f"{frame.index + 1:06d}.png",
                   options.images)
        rows = gt_rows(meta)
        info["rows"].extend(rows)
        info["last"] = max(info["last"], frame.index)
        info["frames"] += 1
        rows_total += len(rows)
        frames += 1
    if current is not None:
        finish(current)
    gaps = [sequence_name(s) for s, i in seqs.items() if i["frames"] != i["last"] + 1]
    details: dict = {"sequences": len(seqs), "boxes": rows_total}
    if gaps:
        details["incomplete sequences (missing frames)"] = ", ".join(gaps)
    return ExportResult("mot", out, frames, details)
