"""The people-v1 evaluator: the box estimator, the oracle and constant checks, malformed files, street_people."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from training.cli import main
from training.eval.people_boxes import Estimator, fuse_heights, height_depths, height_scales, people_truth, \
    person_depth, spearman

STREET = Path(__file__).resolve().parents[2].parent / "shared" / "real-samples" / "street_people"


def test_person_depth_band_and_sparse_holes():
    depth = np.full((30, 30), 50.0, np.float32)  # background
    depth[6:24, 9:21] = 10.0                   # the person fills the box [8.5, 5.5, 20.5, 23.5]
    depth[12:18, 13:17] = 9.0                  # its central third, nearer
    box = [8.5, 5.5, 20.5, 23.5]
    assert person_depth(depth, box, Estimator(offset_m=0.0)) == pytest.approx(9.0)
    assert person_depth(depth, box, Estimator()) == pytest.approx(9.1)  # + the surface-to-centre offset
    assert person_depth(depth, box, Estimator("box-median", offset_m=0.0)) == pytest.approx(10.0)
    sparse = np.full_like(depth, np.nan)
    sparse[20, 10] = 11.0  # LiDAR: one point, outside the band -> the whole box is used
    assert person_depth(sparse, box, Estimator(offset_m=0.0)) == pytest.approx(11.0)
    assert math.isnan(person_depth(np.full_like(depth, np.nan), box))
    assert spearman(np.array([1.0, 2, 3, 4]), np.array([10.0, 20, 30, 25])) == pytest.approx(0.8)


def _standing_frame(pitch_deg: float, people_xyz, height_m: float = 1.7, image_h: int = 480):
    """A frame whose people are ``height_m`` tall, seen by a camera 10 m up pitched down by ``pitch_deg``."""
    from types import SimpleNamespace

    K = np.array([[600.0, 0, 320], [0, 600.0, 240], [0, 0, 1]])
    p = math.radians(pitch_deg)
    # camera axes in the world (z up): x right, y down, z forward (looking along +y, pitched down)
    fwd, right = np.array([0.0, math.cos(p), -math.sin(p)]), np.array([1.0, 0, 0])
    R = np.stack([right, np.cross(fwd, right), fwd], axis=1)        # world_from_camera rotation
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [0, 0, 10.0]
    people = []
    for i, (x, y) in enumerate(people_xyz):   # a 0.15 m deep block, 0.4 m wide, square to the world axes
        corners = [R.T @ (np.array([x + dx, y + dy, z]) - T[:3, 3])
                   for z in (height_m, 0.0) for dy in (-0.075, 0.075) for dx in (-0.2, 0.2)]
        v = [(K @ c)[1] / c[2] for c in corners]
        centre = R.T @ (np.array([x, y, height_m / 2]) - T[:3, 3])
        u = (K @ centre)[0] / centre[2]
        people.append(SimpleNamespace(id=str(i), bbox=np.array([u - 10, min(v), u + 10, max(v)]),
                                      centre_cam=centre, ground_xy=None, extra={}))
    return SimpleNamespace(world_from_camera=T, people=people, K=K, dist=None, camera="cam", height=image_h)


@pytest.mark.parametrize("pitch", [0.0, 30.0, 55.0])
def test_height_depth_recovers_standing_people_under_any_pitch(pitch):
    frame = _standing_frame(pitch, [(0.0, 25.0), (-6.0, 40.0), (5.0, 14.0)])
    truth = people_truth([frame])
    assert np.allclose(height_depths(truth, 1.7), truth.z, rtol=0.01)   # the box centre is near the body centre
    z_est = truth.z * 3.0    # a depth map at three times the scale: the heights alignment takes it back
    assert np.allclose(z_est * height_scales(truth, z_est, 1.7), truth.z, rtol=0.01)
    if pitch:   # ignoring the pitch (the image's up) misreads a pitched camera's people: the refinement matters
        truth.up[:] = [0.0, -1.0, 0.0]
        assert not np.allclose(height_depths(truth, 1.7), truth.z, rtol=0.03)


def test_height_scale_skips_cut_and_occluded_boxes():
    frame = _standing_frame(20.0, [(0.0, 25.0), (2.0, 30.0), (1.0, 8.0), (-2.0, 20.0), (3.0, 22.0)], image_h=480)
    frame.people[2].bbox[3] = 480.0     # the near person's feet leave the image: a shorter box, a wrong depth
    for p in frame.people[3:]:          # two people half hidden, their visible boxes half as tall
        p.bbox[3] = (p.bbox[1] + p.bbox[3]) / 2
        p.extra["visible_fraction"] = 0.5
    truth = people_truth([frame])
    assert list(truth.cut) == [False, False, True, False, False] and np.isnan(truth.visible[0])
    s = height_scales(truth, truth.z.copy(), 1.7)
    assert np.allclose(s, 1.0, atol=0.02)   # from the two whole people only


def test_fuse_heights_keeps_the_geometry_unless_the_box_is_short():
    z_map = np.array([10.0, 10.0, 10.0, 10.0, 10.0])
    z_height = np.array([9.0, 10.9, 11.2, 30.0, np.nan])   # nearer, within 10 %, farther, an occluded box, none
    assert fuse_heights(z_map, z_height).tolist() == [9.0, 10.9, 10.0, 10.0, 10.0]


@pytest.fixture(scope="module")
def crowd_people(tmp_path_factory):
    """A people-v1 export of an analytic crowd (flat people: the surface is the centre)."""
    from synthgen.tools.exports import export
    from training.testing import write_crowd_dataset

    tmp = tmp_path_factory.mktemp("ppl")
    root = write_crowd_dataset(tmp / "data", n_frames=3, height=240, width=320, seed=3, n_people=8)
    export("people", root, tmp / "people", images="symlink")
    return tmp / "people" / "people.json"


def _evaluate(tmp_path, *args):
    js = tmp_path / "res.json"
    assert main(["evaluate", *args, "--out", str(js), "--bootstrap", "50", "--no-progress"]) == 0
    return json.loads(js.read_text())


def test_oracle_prediction_places_people_within_a_decimetre(crowd_people, tmp_path, capsys):
    res = _evaluate(tmp_path, "--data", str(crowd_people), "--prediction", "oracle", "--surface-offset", "0")
    out = capsys.readouterr().out
    assert "prediction=oracle" in out and "constant" in out and "ground m median [CI]" in out
    m = res["methods"]["prediction=oracle"]
    assert res["primary"] == "ground_error_m" and res["people"] >= 15
    for a in ("metric", "camera", "frame"):
        assert m[a]["ground_median"] <= 0.1 and m[a]["depth_abs_rel"] < 0.02, (a, m[a])
        assert m[a]["ground_median_ci"][0] <= m[a]["ground_median"] <= m[a]["ground_median_ci"][1]
    assert m["metric"] == res["methods"]["oracle"]["metric"]  # the oracle baseline is the same estimator
    ph = res["methods"]["people-height"]
    assert ph["heights"] == ph["metric"] and ph["metric"]["count"] == res["people"]   # its own scale is 1
    assert not any(f.startswith("prediction=oracle") for f in res["flags"])


def test_constant_prediction_gives_the_constant_baseline(crowd_people, tmp_path):
    res = _evaluate(tmp_path, "--data", str(crowd_people), "--prediction", "constant")
    assert res["methods"]["prediction=constant"] == res["methods"]["constant"]
    z = [p["z_true"] for p in res["persons"]]
    assert res["constant_depth_m"] == pytest.approx(float(np.median(z)))
    assert res["persons"][0]["constant/metric"]["z"] == pytest.approx(res["constant_depth_m"])


def test_truncated_or_malformed_file_exit_2_one_line(crowd_people, tmp_path, capsys):
    text = crowd_people.read_text()
    bad = tmp_path / "people.json"
    for content in (text[: len(text) // 3], text.replace('"centre_cam"', '"centre"', 1)):
        bad.write_text(content)
        assert main(["evaluate", "--data", str(bad), "--prediction", "oracle"]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "people-v1" in err and str(bad) in err, err
    assert main(["evaluate", "--data", str(crowd_people)]) == 2  # --prediction model needs a checkpoint
    assert "--checkpoint is needed" in capsys.readouterr().err
    assert main(["evaluate", "--data", str(crowd_people), "--prediction", "oracle", "--align", "median"]) == 2
    capsys.readouterr()
    assert main(["evaluate", "--data", str(crowd_people), "--prediction", "oracle", "--person-height", "3"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines() == [err] and "--person-height 3.0: must be 1.0-2.3 metres" in err, err


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory):
    pytest.importorskip("torch")
    from training.testing import write_fake_dataset

    tmp = tmp_path_factory.mktemp("tinyck")
    data = write_fake_dataset(tmp / "data", n_frames=4, height=64, width=64)
    assert main(["train", "--data", str(data), "--out", str(tmp / "run"), "--config", "tiny", "--epochs", "1",
                 "--epochs-decay", "0", "--no-progress"]) == 0
    return tmp / "run" / "checkpoints" / "latest.pt"


def test_street_people_table_with_a_checkpoint(tiny_checkpoint, tmp_path, capsys):
    if not (STREET / "people.json").is_file():
        pytest.skip(f"real samples not found at {STREET}")
    ck = str(tiny_checkpoint)
    res = _evaluate(tmp_path, "--checkpoint", ck, "--data", str(STREET), "--compare", ck)
    out = capsys.readouterr().out
    assert res["people"] == 22 and res["primary"] == "error_3d_m" and len(res["cameras"]) == 3
    rows = [line.split() for line in out.splitlines()]
    for method in ("run/latest", "constant", "oracle", "people-height"):
        for a in ("metric", "heights", "camera", "frame"):
            assert any(r[:2] == [method, a] and "[" in " ".join(r) for r in rows), (method, a)
    assert res["methods"]["oracle"]["camera"]["error_3d_median"] < 1.0  # the LiDAR through the estimator
    assert {"run/latest+heights", "run/latest'+heights"} <= set(res["methods"])
    assert res["methods"]["run/latest+heights"]["metric"]["count"] == 22
    p = res["paired"]["by_align"]["camera"]
    assert p["median_diff"] == 0.0 and not p["significant"]  # a checkpoint against itself
