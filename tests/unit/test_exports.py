"""synthgen export: coco, kitti-depth, webdataset, mot on fake datasets (no Blender)."""

import configparser
import json
import os

import cv2
import numpy as np
import pytest

from synthgen.dataset import format as fmt
from synthgen.cli import main
from synthgen.dataset import open_dataset
from synthgen.tools.exports import ExportError, export
from synthgen.testing import write_fake_dataset, write_frame, write_header


@pytest.fixture
def dataset(tmp_path):
    return write_fake_dataset(tmp_path / "ds", sequences=2, frames=3, width=32, height=24, people=2,
                              visible_fraction=True, joints=True)


# --------------------------------------------------------------------------- coco

def test_coco_masks_boxes_and_keypoints(dataset, tmp_path):
    from pycocotools import mask as mask_utils
    from pycocotools.coco import COCO

    from synthgen.core.labels import JOINT_NAMES

    result = export("coco", dataset, tmp_path / "coco")
    assert result.frames == 6 and result.details["annotations"] == 12
    coco = COCO(str(tmp_path / "coco" / "annotations" / "instances.json"))
    (cat,) = coco.loadCats(coco.getCatIds())
    assert cat["name"] == "person" and cat["keypoints"] == list(JOINT_NAMES)
    assert all(1 <= a <= len(JOINT_NAMES) and 1 <= b <= len(JOINT_NAMES) for a, b in cat["skeleton"])
    ds = open_dataset(dataset)
    frames = {(f.sequence, f.index): f for f in ds}
    for img in coco.loadImgs(coco.getImgIds()):
        frame = frames[img["sequence"], img["frame"]]
        assert (tmp_path / "coco" / "images" / img["file_name"]).read_bytes() == frame.path("rgb").read_bytes()
        rebuilt = np.zeros((img["height"], img["width"]), np.uint16)
        people = {p["id"]: p for p in frame.meta["people"]}
        anns = coco.loadAnns(coco.getAnnIds(imgIds=img["id"]))
        assert sorted(a["track_id"] for a in anns) == [1, 2]          # the invisible person 3 has none
        for ann in anns:
            mask = coco.annToMask(ann)
            rebuilt[mask > 0] = ann["track_id"]
            p = people[ann["track_id"]]
            x0, y0, x1, y1 = p["bbox"]
            assert ann["bbox"] == [x0, y0, x1 - x0, y1 - y0]
            assert list(mask_utils.toBbox(ann["segmentation"])) == ann["bbox"]
            assert ann["area"] == p["visible_pixels"] == int(mask.sum()) and ann["iscrowd"] == 0
            kp = np.asarray(ann["keypoints"], float).reshape(-1, 3)
            codes = {"visible": 2, "occluded": 1, "outside": 0}
            want_v = [codes[j[2]] for j in p["joints_2d"]]
            assert kp[:, 2].tolist() == want_v and ann["num_keypoints"] == sum(v > 0 for v in want_v)
            j0 = p["joints_2d"][0]                                   # visible: pixel centre -> +0.5
            assert kp[0, :2].tolist() == pytest.approx([j0[0] + 0.5, j0[1] + 0.5])
            assert kp[2, :2].tolist() == [0, 0]                      # outside
        np.testing.assert_array_equal(rebuilt, frame.instance)


def test_coco_symlinks_and_output_checks(dataset, tmp_path):
    export("coco", dataset, tmp_path / "c", images="symlink")
    link = tmp_path / "c" / "images" / "0000_000000.png"
    assert link.is_symlink() and not os.path.isabs(os.readlink(link))
    assert link.resolve() == fmt.pass_path(dataset, 0, 0, "rgb").resolve()
    with pytest.raises(ExportError, match="not empty"):
        export("coco", dataset, tmp_path / "c")
    with pytest.raises(ExportError, match="contains\\) the dataset"):
        export("mot", dataset, dataset)
    assert main(["export", "mot", str(dataset), "--out", str(tmp_path / "c"), "--quiet"]) == 2


# --------------------------------------------------------------------------- kitti

def test_kitti_depth_values_and_intrinsics(tmp_path):
    root = tmp_path / "ds"
    write_header(root, 4, 3)
    depth = np.array([[np.inf, 1.0, 1 / 3, 0.001],
                      [255.99, 255.997, 255.999, 256.0],
                      [300.0, 12.3456, 199.9, 0.0019]], np.float32)
    meta = write_frame(root, 0, 0, depth, np.zeros((3, 4), np.uint16))
    export("kitti-depth", root, tmp_path / "k")
    drive = tmp_path / "k" / "synthgen_0000_sync"
    png = cv2.imread(str(drive / "proj_depth" / "groundtruth" / "image_02" / "0000000000.png"), cv2.IMREAD_UNCHANGED)
    assert png.dtype == np.uint16
    d64 = depth.astype(np.float64)
    want = [[0, 256, round(256 / 3), 0],                           # 0.001 m * 256 rounds to 0
            [int(np.rint(d64[1, 0] * 256)), 65535, 0, 0],          # >= 255.998 m: clipped to 0
            [0, int(np.rint(d64[2, 1] * 256)), int(np.rint(d64[2, 2] * 256)), 0]]
    np.testing.assert_array_equal(png, np.array(want, np.uint16))
    back = np.where(png > 0, png / 256.0, np.nan)
    ok = png > 0
    assert np.all(np.abs(back[ok] - d64[ok]) <= 1 / 512 + 1e-9)
    K = np.loadtxt(drive / "intrinsics" / "0000000000.txt").reshape(3, 3)
    np.testing.assert_allclose(K, meta["K"])
    calib = dict(line.split(": ", 1) for line in (drive / "calib_cam_to_cam.txt").read_text().splitlines())
    np.testing.assert_allclose(np.array(calib["P_rect_02"].split(), float).reshape(3, 4)[:, :3], meta["K"])
    assert (drive / "image_02" / "data" / "0000000000.png").read_bytes() == \
        fmt.pass_path(root, 0, 0, "rgb").read_bytes()


# --------------------------------------------------------------------------- webdataset

def test_webdataset_round_trip(dataset, tmp_path):
    import webdataset as wds

    result = export("webdataset", dataset, tmp_path / "w", shard_size=4)
    assert result.details["shards"] == 2
    shards = sorted((tmp_path / "w").glob("shard-*.tar"))
    assert [s.name for s in shards] == ["shard-000000.tar", "shard-000001.tar"]
    assert not list((tmp_path / "w").glob("*.partial"))
    index = json.loads((tmp_path / "w" / "index.json").read_text())
    assert [s["samples"] for s in index["shards"]] == [4, 2]
    samples = list(wds.WebDataset([str(s) for s in shards], shardshuffle=False))
    assert [s["__key__"] for s in samples] == ["0000_000000", "0000_000001", "0000_000002",
                                               "0001_000000", "0001_000001", "0001_000002"]
    names = {"rgb.png": "rgb", "depth.exr": "depth", "instance.png": "instance", "semantic.png": "semantic",
             "roi.png": "roi", "meta.json": "meta"}
    for s in samples:
        seq, frame = map(int, s["__key__"].split("_"))
        for ext, name in names.items():
            assert s[ext] == fmt.pass_path(dataset, seq, frame, name).read_bytes(), (s["__key__"], ext)


# --------------------------------------------------------------------------- mot

def test_mot_rows_seqinfo_and_images(tmp_path):
    root = tmp_path / "ds"
    write_header(root, 12, 8, fps=25.0)
    depth = np.full((8, 12), 10.0, np.float32)
    # frame 0: person 4 at columns 1..3, rows 2..6 (bbox [1, 2, 4, 7]); person 9 a single pixel at (10, 0)
    i0 = np.zeros((8, 12), np.uint16)
    i0[2:7, 1:4] = 4
    i0[0, 10] = 9
    # frame 1: person 4 moved right by 2 and is partly hidden; person 9 left the image
    i1 = np.zeros((8, 12), np.uint16)
    i1[3:7, 3:6] = 4
    write_frame(root, 0, 0, depth, i0, people=[{"id": 4, "visible_fraction": 0.8}, {"id": 9}])
    write_frame(root, 0, 1, depth, i1, people=[{"id": 4, "visible_fraction": 0.5}, {"id": 9}])
    result = export("mot", root, tmp_path / "m")
    seq = tmp_path / "m" / "synthgen-0000"
    # frame, id, bb_left, bb_top, bb_width, bb_height, conf, class, visibility (1-based frame and box)
    assert (seq / "gt" / "gt.txt").read_text().splitlines() == [
        "1,4,2,3,3,5,1,1,0.8",
        "1,9,11,1,1,1,1,1,1",
        "2,4,4,4,3,4,1,1,0.5",
    ]
    ini = configparser.ConfigParser()
    ini.optionxform = str
    ini.read(seq / "seqinfo.ini")
    assert dict(ini["Sequence"]) == {"name": "synthgen-0000", "imDir": "img1", "frameRate": "25",
                                     "seqLength": "2", "imWidth": "12", "imHeight": "8", "imExt": ".png"}
    for f in (0, 1):
        assert (seq / "img1" / f"{f + 1:06d}.png").read_bytes() == fmt.pass_path(root, 0, f, "rgb").read_bytes()
    assert result.details == {"sequences": 1, "boxes": 3}


def test_mot_cli_on_fake_dataset(dataset, tmp_path, capsys):
    assert main(["export", "mot", str(dataset), "--out", str(tmp_path / "m"), "--images", "hardlink",
                 "--quiet"]) == 0
    assert "exported 6 frames as mot" in capsys.readouterr().out
    for s in (0, 1):
        rows = (tmp_path / "m" / f"synthgen-{s:04d}" / "gt" / "gt.txt").read_text().splitlines()
        assert len(rows) == 6 and all(len(r.split(",")) == 9 for r in rows)
        assert os.stat(tmp_path / "m" / f"synthgen-{s:04d}" / "img1" / "000001.png").st_nlink == 2


def test_kitti_calibration_carries_the_lens_distortion():
    from synthgen.tools.exports.kitti import calib_text

    K = np.array([[100.0, 0, 79.5], [0, 100.0, 59.5], [0, 0, 1]])
    def d02(text):
        line = [row for row in text.splitlines() if row.startswith("D_02")][0]
        return [float(x) for x in line.split()[1:]]

    assert d02(calib_text(K, 160, 120)) == [0.0] * 5
    assert d02(calib_text(K, 160, 120, [-0.07, 0.0, 1e-4, -2e-4, 0.0])) == pytest.approx([-0.07, 0.0, 1e-4, -2e-4, 0.0])
