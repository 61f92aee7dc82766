"""COCO instance segmentation (and keypoints) export.

Layout::

    OUT/annotations/instances.json     COCO "instances" file (one category: person)
    OUT/images/SSSS_FFFFFF.png         the RGB frames (copies, or links with --images)

* one annotation per person with a ``bbox`` (visible in the frame); ``segmentation``
  is the compressed RLE of ``instance == id`` (pycocotools), ``area`` its pixel count,
  ``bbox`` ``[x0, y0, x1 - x0, y1 - y0]`` (our boxes have exclusive x1, y1, so the width
  is exactly the number of covered columns, as pycocotools' ``toBbox`` computes it),
  ``iscrowd`` 0; extra fields ``track_id`` (the person id, stable within a sequence) and
  ``visible_fraction`` when the metadata has it;
* images carry extra fields ``sequence``, ``frame``, ``time_of_day``, ``period``;
* when people entries have ``joints_2d`` (``[u, v, visibility]`` per joint of
  :data:`synthgen.core.labels.JOINT_NAMES`), annotations get ``keypoints``
  (``visible`` -> v=2, ``occluded`` and ``self_occluded`` -> 1, ``outside`` -> 0 with x = y = 0)
  and ``num_keypoints``, and the category gets ``keypoints`` and ``skeleton``; datasets of
  skinned (``--people anny``) people get the 17 COCO keypoints in COCO order instead.  COCO
  puts pixel centres at half-integers, synthgen at integers, so x = u + 0.5, y = v + 0.5.

The annotations are streamed to a temporary file while the frames are read, so
memory does not grow with the dataset.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from pycocotools import mask as mask_utils

from synthgen.core.labels import COCO_KEYPOINTS, JOINT_NAMES
from synthgen.dataset import format as fmt
from synthgen.tools.exports import ExportError, ExportOptions, ExportResult, frame_stem, iter_frames, place_file

CATEGORY_ID = 1
VISIBILITY_CODE = {"visible": 2, "occluded": 1, "self_occluded": 1, "outside": 0}

#: Skeleton edges by joint name (converted to 1-based COCO indices of JOINT_NAMES).
SKELETON_NAMES: tuple[tuple[str, str], ...] = (
    ("head_top", "head"), ("head", "neck"),
    ("neck", "left_shoulder"), ("left_shoulder", "left_elbow"), ("left_elbow", "left_wrist"),
    ("left_wrist", "left_hand"),
    ("neck", "right_shoulder"), ("right_shoulder", "right_elbow"), ("right_elbow", "right_wrist"),
    ("right_wrist", "right_hand"),
    ("neck", "pelvis"), ("pelvis", "left_hip"), ("pelvis", "right_hip"),
    ("left_hip", "left_knee"), ("left_knee", "left_ankle"), ("left_ankle", "left_heel"),
    ("left_ankle", "left_toe"),
    ("right_hip", "right_knee"), ("right_knee", "right_ankle"), ("right_ankle", "right_heel"),
    ("right_ankle", "right_toe"),
)


#: The COCO person skeleton by keypoint name.
COCO_SKELETON_NAMES: tuple[tuple[str, str], ...] = (
    ("left_ankle", "left_knee"), ("left_knee", "left_hip"), ("right_ankle", "right_knee"),
    ("right_knee", "right_hip"), ("left_hip", "right_hip"), ("left_shoulder", "left_hip"),
    ("right_shoulder", "right_hip"), ("left_shoulder", "right_shoulder"), ("left_shoulder", "left_elbow"),
    ("right_shoulder", "right_elbow"), ("left_elbow", "left_wrist"), ("right_elbow", "right_wrist"),
    ("left_eye", "right_eye"), ("nose", "left_eye"), ("nose", "right_eye"), ("left_eye", "left_ear"),
    ("right_eye", "right_ear"), ("left_ear", "left_shoulder"), ("right_ear", "right_shoulder"),
)


def skeleton(names: tuple[str, ...]) -> list[list[int]]:
    """COCO ``skeleton``: 1-based index pairs of the edges whose both joints exist."""
    index = {n: i + 1 for i, n in enumerate(names)}
    edges = COCO_SKELETON_NAMES if tuple(names) == COCO_KEYPOINTS else SKELETON_NAMES
    return [[index[a], index[b]] for a, b in edges if a in index and b in index]


def keypoint_names(joints: Any) -> tuple[str, ...]:
    """The 17 COCO keypoints in COCO order when ``joints_2d`` has them all (skinned people), else
    :data:`JOINT_NAMES`."""
    if isinstance(joints, dict) and all(n in joints for n in COCO_KEYPOINTS):
        return COCO_KEYPOINTS
    return tuple(JOINT_NAMES)


def encode_mask(mask: np.ndarray) -> dict[str, Any]:
    """Compressed COCO RLE of a boolean (H, W) mask, JSON-ready (``counts`` as str)."""
    rle = mask_utils.encode(np.asfortranarray(mask.astype(np.uint8)))
    rle["counts"] = rle["counts"].decode("ascii")
    return rle


def coco_keypoints(joints: Any, names: tuple[str, ...], where: str) -> tuple[list[float], int]:
    """Flat COCO ``keypoints`` ``[x, y, v, ...]`` and ``num_keypoints`` from ``joints_2d``."""
    if isinstance(joints, dict):
        missing = [n for n in names if n not in joints]
        if missing:
            raise ExportError(f"{where}: joints_2d lacks {missing[:5]}")
        joints = [joints[n] for n in names]
    if len(joints) != len(names):
        raise ExportError(f"{where}: joints_2d has {len(joints)} joints, synthgen.core.labels.JOINT_NAMES "
                          f"{len(names)}")
    flat: list[float] = []
    labelled = 0
    for j in joints:
        u, v, vis = j
        if vis not in VISIBILITY_CODE:
            raise ExportError(f"{where}: joint visibility {vis!r} is not one of {sorted(VISIBILITY_CODE)}")
        code = VISIBILITY_CODE[vis]
        if code == 0:
            flat += [0.0, 0.0, 0]
        else:
            flat += [round(float(u) + 0.5, 3), round(float(v) + 0.5, 3), code]
            labelled += 1
    return flat, labelled


def export(ds, out: Path, options: ExportOptions) -> ExportResult:
    """Write ``OUT/annotations/instances.json`` and ``OUT/images``; see the module docstring."""
    images_dir, ann_path = out / "images", out / "annotations" / "instances.json"
    ann_path.parent.mkdir(parents=True, exist_ok=True)
    images: list[dict[str, Any]] = []
    n_ann, n_kp = 0, 0
    names: tuple[str, ...] | None = None
    # annotations go to a spool file next to the output, then into the final JSON
    spool = tempfile.NamedTemporaryFile("w+", dir=ann_path.parent, prefix=".annotations.", suffix=".tmp",
                                        delete=True)
    with spool:
        for image_id, frame in enumerate(iter_frames(ds, options.progress, "coco"), start=1):
            meta = frame.meta
            stem = frame_stem(frame)
            place_file(frame.path("rgb"), images_dir / f"{stem}.png", options.images)
            images.append({"id": image_id, "file_name": f"{stem}.png", "width": int(meta["width"]),
                           "height": int(meta["height"]), "sequence": frame.sequence, "frame": frame.index,
                           "time_of_day": meta.get("time_of_day"), "period": meta.get("period")})
            people = [p for p in meta["people"] if p.get("bbox") is not None]
            if not people:
                continue
            instance = frame.instance
            for p in people:
                pid = int(p["id"])
                mask = instance == pid
                area = int(mask.sum())
                if area == 0:
                    raise fmt.FormatError(f"{frame.path('meta')}: person {pid} has a bbox but no instance pixels")
                x0, y0, x1, y1 = (int(c) for c in p["bbox"])
                n_ann += 1
                ann: dict[str, Any] = {
                    "id": n_ann, "image_id": image_id, "category_id": CATEGORY_ID,
                    "segmentation": encode_mask(mask), "area": area,
                    "bbox": [x0, y0, x1 - x0, y1 - y0], "iscrowd": 0, "track_id": pid,
                }
                if "visible_fraction" in p:
                    ann["visible_fraction"] = p["visible_fraction"]
                if p.get("joints_2d") is not None:
                    names = names or keypoint_names(p["joints_2d"])
                    ann["keypoints"], ann["num_keypoints"] = coco_keypoints(
                        p["joints_2d"], names, f"{frame.path('meta')} person {pid}")
                    n_kp += 1
                spool.write(("," if n_ann > 1 else "") + json.dumps(ann, separators=(",", ":")))
        category: dict[str, Any] = {"id": CATEGORY_ID, "name": "person", "supercategory": "person"}
        if names is not None:
            category["keypoints"] = list(names)
            category["skeleton"] = skeleton(names)
        head = {
            "info": {"description": f"synthgen dataset {ds.root.name}", "version": ds.header.get("format_version"),
                     "synthgen_version": ds.header.get("synthgen_version"), "contributor": "synthgen"},
            "licenses": [],
            "categories": [category],
            "images": images,
        }
        spool.flush()

        def write(tmp: str) -> None:
            with open(tmp, "w") as f:
                text = json.dumps(head, separators=(",", ":"), allow_nan=False)
                f.write(text[:-1] + ',"annotations":[')
                spool.seek(0)
                while chunk := spool.read(1 << 20):
                    f.write(chunk)
                f.write("]}\n")

        fmt.atomic_write(ann_path, write)
    return ExportResult("coco", out, len(images), {"annotations": n_ann, "with keypoints": n_kp,
                                                   "file": str(ann_path)})
