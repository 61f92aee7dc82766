"""people-v1 export (``people``): every visible person as a box with its metric centre.

Layout::

    OUT/people.json                      people-v1 (docs/format.md), paths relative to OUT
    OUT/images/SSSS_FFFFFF.png           RGB (copies or links, ``--images``)
    OUT/depth/SSSS_FFFFFF.exr            true planar depth, metres (for oracle evaluations)

Per frame: ``K``, ``dist`` (``--camera cctv``), ``world_from_camera`` (the inverse of the
metadata's ``world_to_camera``), ``camera`` = ``synthgen-SSSS`` (a sequence is one static
camera), ``sequence``, ``frame``, ``timestamp_s``.  Per person with a ``bbox`` (visible in
the frame):

* ``id``: the synthgen person id (stable within the sequence, so it is a track);
* ``bbox``: the visible instance mask's extent as continuous pixel coordinates, the metadata's
  ``[x0, y0, x1, y1]`` (x1, y1 exclusive pixel indices) minus 0.5: pixel ``i`` covers
  ``[i - 0.5, i + 0.5]`` (pixel centres at integers), so the box centre is the mask extent's
  centre -- boxes only, no masks, as a detector would give;
* ``centre_cam``: the centre of the body's 3D box, ``position + [0, 0, height / 2]`` in world
  coordinates mapped to the camera, i.e. the same point as ``street_people``'s centre of the 3D
  label box;
* ``ground_xy``: ``position[:2]``, the ground point between the feet (under the centre);
* extras ``height_m``, ``heading``, ``visible_fraction`` (when the metadata has it), ``visible_pixels``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from synthgen.dataset import people_v1
from synthgen.tools.exports import ExportOptions, ExportResult, frame_stem, iter_frames, place_file


def person_records(meta: dict) -> list[dict]:
    """The people-v1 ``people`` entries of one frame's metadata (visible people, sorted by id)."""
    T = np.asarray(meta["world_to_camera"], dtype=np.float64)
    out = []
    for p in sorted(meta["people"], key=lambda p: int(p["id"])):
        if p.get("bbox") is None:
            continue
        pos = np.asarray(p["position"], dtype=np.float64)
        height = float(p.get("height", 1.75))
        centre = T[:3, :3] @ (pos + np.array([0.0, 0.0, height / 2.0])) + T[:3, 3]
        if centre[2] <= 0:  # a box of a person whose centre is behind the camera cannot be placed
            continue
        extra = {"height_m": round(height, 4), "heading": round(float(p.get("heading", 0.0)), 4),
                 "visible_pixels": int(p.get("visible_pixels", 0))}
        if p.get("visible_fraction") is not None:
            extra["visible_fraction"] = float(p["visible_fraction"])
        edges = np.asarray(p["bbox"], dtype=np.float64) - 0.5
        out.append(people_v1.person_record(int(p["id"]), edges, centre, pos[:2], **extra))
    return out


def export(ds, out: Path, options: ExportOptions) -> ExportResult:
    """Write ``OUT/people.json`` with images and depth maps; see the module docstring."""
    frames, people, cameras = [], 0, set()
    for frame in iter_frames(ds, options.progress, "people"):
        meta = frame.meta
        stem = frame_stem(frame)
        place_file(frame.path("rgb"), out / "images" / f"{stem}.png", options.images)
        place_file(frame.path("depth"), out / "depth" / f"{stem}.exr", options.images)
        records = person_records(meta)
        camera = f"synthgen-{frame.sequence:04d}"
        cameras.add(camera)
        frames.append(people_v1.frame_record(
            stem, f"images/{stem}.png", meta["width"], meta["height"], np.asarray(meta["K"]), records,
            dist=meta.get("dist"), world_from_camera=np.linalg.inv(np.asarray(meta["world_to_camera"])),
            depth=f"depth/{stem}.exr", camera=camera, sequence=int(frame.sequence), frame=int(frame.index),
            timestamp_s=float(meta.get("timestamp_s", 0.0))))
        people += len(records)
    doc = people_v1.people_document(frames, source=f"synthgen export people {ds.root}", depth_scale=1.0)
    people_v1.write_people(out / "people.json", doc)
    return ExportResult("people", out, len(frames), {"people": people, "cameras": len(cameras)})
