"""People on a camera, end to end on a rendered walking sequence (raster backend: ~10 s).

``synthgen export people`` + ``evaluate`` with the true depth as the prediction: ground error
<= 0.1 m median.  ``python -m training localize`` with MOT boxes from the truth and oracle
depth, no pose: positions within 0.2 m median, the fitted camera height within 5 %, every output.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from synthgen.cli import main as synthgen_main


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """30 frames at 10 fps, 20 walkers, 160x120, seed 1 (a mast camera 6.9 m up, 36 deg down)."""
    tmp = tmp_path_factory.mktemp("walk")
    data = tmp / "data"
    assert synthgen_main(["render", "--frames", "30", "--fps", "10", "--crowd", "20", "--resolution", "160x120",
                          "--backend", "raster", "--people", "primitive", "--sequences", "1", "--hours", "day",
                          "--seed", "1", "--out", str(data), "--quiet"]) == 0
    assert synthgen_main(["export", "mot", str(data), "--out", str(tmp / "mot"), "--images", "symlink",
                          "--quiet"]) == 0
    assert synthgen_main(["export", "people", str(data), "--out", str(tmp / "people"), "--images", "symlink",
                          "--quiet"]) == 0
    return tmp


def test_evaluate_export_with_true_depth(walk, capsys):
    pytest.importorskip("torch")
    from training.cli import main

    out = walk / "eval.json"
    assert main(["evaluate", "--data", str(walk / "people" / "people.json"), "--prediction", "oracle",
                 "--bootstrap", "100", "--out", str(out), "--no-progress"]) == 0
    res = json.loads(out.read_text())
    assert res["people"] > 100 and res["primary"] == "ground_error_m"
    assert res["methods"]["prediction=oracle"]["metric"]["ground_median"] <= 0.1
    assert res["methods"]["constant"]["metric"]["ground_median"] > 0.3  # the baseline is far worse
    assert "FLAG" not in capsys.readouterr().out


def _hfov(walk) -> float:
    meta = json.loads(next((walk / "data" / "sequences" / "0000" / "meta").glob("*.json")).read_text())
    return float(meta["camera"]["hfov_deg"])


def test_localize_oracle_without_pose(walk, capsys):
    from training.cli import main

    out = walk / "loc"
    seq = walk / "mot" / "synthgen-0000"
    assert main(["localize", str(seq / "img1"), "--boxes", str(seq / "gt" / "gt.txt"), "--depth", "oracle",
                 str(walk / "data" / "sequences" / "0000" / "depth"), "--hfov", str(_hfov(walk)),
                 "--truth", str(walk / "people" / "people.json"), "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "ground: ransac, camera height" in printed
    err = json.loads((out / "errors.json").read_text())
    assert err["matched"] == err["rows"] > 100
    assert err["position_median_m"] <= 0.2, err
    assert err["camera_height_rel_error"] <= 0.05 and err["pitch_error_deg"] < 2.0, err
    for name in ("tracks.csv", "tracks.json", "scene.json", "map.png", "map.gif"):
        assert (out / name).stat().st_size > 0, name
    header = (out / "tracks.csv").read_text().splitlines()[0]
    assert header == "frame,id,x,y,z,height,depth"
    scene = json.loads((out / "scene.json").read_text())
    assert scene["people"] and "bbox" not in json.dumps(scene) and "image" not in json.dumps(scene)
    assert all(p["height_m"] > 1.0 for p in scene["people"])
    from PIL import Image

    with Image.open(out / "map.gif") as gif:
        assert gif.n_frames == 30


def test_localize_with_the_true_pose_and_bad_input(walk, capsys, tmp_path):
    from training.cli import main

    people = json.loads((walk / "people" / "people.json").read_text())
    pose = tmp_path / "pose.json"
    pose.write_text(json.dumps({"world_from_camera": people["frames"][0]["world_from_camera"]}))
    seq = walk / "mot" / "synthgen-0000"
    base = ["localize", str(seq / "img1"), "--boxes", str(seq / "gt" / "gt.txt"), "--depth", "oracle",
            str(walk / "data" / "sequences" / "0000" / "depth"), "--hfov", str(_hfov(walk))]
    assert main(base + ["--pose", str(pose), "--out", str(tmp_path / "a"), "--no-progress"]) == 0
    rows = json.loads((tmp_path / "a" / "tracks.json").read_text())["rows"]
    truth = {(f["frame"], p["id"]): p["ground_xy"] for f in people["frames"] for p in f["people"]}
    err = [np.hypot(r["x"] - truth[(r["frame"], r["id"])][0], r["y"] - truth[(r["frame"], r["id"])][1])
           for r in rows]
    assert np.median(err) <= 0.2  # in the dataset's own world
    capsys.readouterr()
    assert main(base[:-2] + ["--out", str(tmp_path / "b")]) == 2  # neither --hfov nor --K
    assert "--hfov" in capsys.readouterr().err and not (tmp_path / "b").exists()


def test_localize_scale_from_peoples_heights(walk, capsys, tmp_path):
    """A depth map at 2.5 times the scale, as a model on an unknown lens gives: --scale heights takes it back."""
    from synthgen.dataset.people_v1 import read_depth_file
    from training.cli import main

    far = tmp_path / "far"
    far.mkdir()
    for f in sorted((walk / "data" / "sequences" / "0000" / "depth").glob("*.exr")):
        np.save(far / f"{f.stem}.npy", read_depth_file(f, 1.0, (120, 160)) * 2.5)
    seq = walk / "mot" / "synthgen-0000"
    base = ["localize", str(seq / "img1"), "--boxes", str(seq / "gt" / "gt.txt"), "--depth", "oracle", str(far),
            "--hfov", str(_hfov(walk)), "--truth", str(walk / "people" / "people.json"), "--no-progress"]
    people = json.loads((walk / "people" / "people.json").read_text())
    tall = float(np.median([p["height_m"] for f in people["frames"] for p in f["people"]]))
    assert main(base + ["--out", str(tmp_path / "as_given")]) == 0
    assert main(base + ["--scale", "heights", "--out", str(tmp_path / "heights")]) == 0
    assert main(base + ["--scale", "heights", "--person-height", f"{tall:.3f}", "--out", str(tmp_path / "tall")]) == 0
    scales = [float(line.split(" x")[1].split()[0]) for line in capsys.readouterr().out.splitlines()
              if line.startswith("depth scale from people's heights:")]
    given, fixed = (json.loads((tmp_path / d / "errors.json").read_text()) for d in ("as_given", "heights"))
    assert given["camera_height_rel_error"] > 1.0 and given["position_median_m"] > 5.0, given
    # the 1.70 m prior against these people's median height is the only error left
    assert scales[0] == pytest.approx(0.4 * 1.70 / tall, rel=0.02) and scales[1] == pytest.approx(0.4, rel=0.02)
    assert fixed["camera_height_rel_error"] <= 0.1 and fixed["position_median_m"] <= 1.0, fixed
    scene = json.loads((tmp_path / "heights" / "scene.json").read_text())
    assert scene["camera"]["ground"]["depth_scale"]["source"] == "heights"
    assert main(base + ["--scale", "heights", "--fuse-heights", "--out", str(tmp_path / "fused")]) == 0
    assert "boxes at their height depth" in capsys.readouterr().out
    fused = json.loads((tmp_path / "fused" / "errors.json").read_text())
    assert fused["position_median_m"] <= 1.0 and fused["camera_height_rel_error"] <= 0.1, fused
    for bad, flag in ((["--scale", "heights", "--person-height", "0.5"], "--person-height 0.5"),
                      (["--fuse-heights"], "--fuse-heights: needs --scale heights")):
        assert main(base + bad + ["--out", str(tmp_path / "bad")]) == 2
        assert flag in capsys.readouterr().err and not (tmp_path / "bad").exists()
