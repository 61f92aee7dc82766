"""People-level evaluation: the oracle (true depth through the same code) gives ~0 error; CLI ``--people``."""

import json

import numpy as np
import pytest

from training.data.synthgen import synthgen_frame_labels
from training.eval.people import person_errors, people_table, scale_intrinsics, summarize_people

CCTV_DIST = (-0.22, 0.05, 0.001, -0.0015, 0.0)


@pytest.fixture(scope="module", params=[None, CCTV_DIST], ids=["clean", "cctv"])
def crowd(request, tmp_path_factory):
    from training.testing import write_crowd_dataset

    return write_crowd_dataset(tmp_path_factory.mktemp("crowd") / "data", n_frames=3, height=240, width=320,
                               seed=3, n_people=8, dist=request.param), request.param


def _oracle_rows(root, align="none", scale=1.0):
    from training.data.synthgen import SynthgenSource

    src = SynthgenSource(root)
    rows = []
    for i in range(len(src)):
        s = src.load(i)
        instance, meta = synthgen_frame_labels(src, i)
        pred = np.where(np.isfinite(s.depth), s.depth * scale, 1000.0).astype(np.float32)
        rows += person_errors(pred, s.depth, instance, meta, valid=s.valid, align=align, key=s.key)
    return rows, meta


def test_oracle_true_depth_near_zero(crowd):
    root, dist = crowd
    rows, meta = _oracle_rows(root)
    assert ("dist" in meta) == (dist is not None)
    s = summarize_people(rows)
    assert s["count"] >= 15
    assert s["depth_abs_m"]["median"] == 0.0 and s["depth_rel"]["p90"] == 0.0
    # pixel quantisation only (a far person is 2-3 px wide): centimetres
    assert s["ground_error_m"]["median"] < 0.03 and s["ground_error_m"]["p90"] < 0.12, s["ground_error_m"]
    assert s["foot_error_m"]["median"] < 0.06
    assert s["oracle_ground_error_m"] == s["ground_error_m"]
    assert sum(b["count"] for b in s["by_distance"].values()) == s["count"]
    assert sum(b["count"] for b in s["by_visibility"].values()) == s["count"]
    assert s["by_distance"]["0-10 m"]["count"] + s["by_distance"]["10-25 m"]["count"] > 0
    assert s["by_distance"]["50+ m"]["count"] > 0
    assert s["spearman"] == pytest.approx(1.0)  # the true depth orders people exactly
    table = people_table(s)
    assert "distance 25-50 m" in table and "visible 0.75-1" in table and "Spearman" in table


def test_spearman_sees_a_reversed_order(crowd):
    """A map whose person depths run backwards (far people predicted near) gets rho = -1."""
    rows = [dict(r) for r in _oracle_rows(crowd[0])[0]]
    for r in rows:
        r["depth_pred_m"] = 1000.0 / r["depth_true_m"]
    assert summarize_people(rows)["spearman"] == pytest.approx(-1.0)
    assert summarize_people(rows[:2])["spearman"] is None  # too few people for a rank correlation


def test_wrong_scale_is_seen_and_median_alignment_recovers(crowd):
    root, _ = crowd
    wrong = summarize_people(_oracle_rows(root, scale=1.2)[0])
    assert wrong["depth_rel"]["median"] == pytest.approx(0.2, abs=1e-4)
    assert wrong["spearman"] == pytest.approx(1.0)  # one scale keeps the order
    assert wrong["ground_error_m"]["median"] > 1.0  # 20 % too far: metres off on the ground
    fixed = summarize_people(_oracle_rows(root, "median", scale=1.2)[0])
    assert fixed["ground_error_m"]["median"] < 0.03
    lsq = summarize_people(_oracle_rows(root, "lsq", scale=1.2)[0])
    assert lsq["ground_error_m"]["median"] < 0.05


def test_without_distortion_correction_cctv_is_off(crowd):
    """Dropping ``dist`` from a cctv frame's metadata must hurt (the undistortion is used)."""
    root, dist = crowd
    if dist is None:
        pytest.skip("clean camera")
    from training.data.synthgen import SynthgenSource

    src = SynthgenSource(root)
    rows = []
    for i in range(len(src)):
        s = src.load(i)
        instance, meta = synthgen_frame_labels(src, i)
        meta = {k: v for k, v in meta.items() if k != "dist"}
        rows += person_errors(s.depth, s.depth, instance, meta)
    assert summarize_people(rows)["ground_error_m"]["p90"] > 0.2


def test_prediction_at_model_resolution_is_resized():
    """A (constant) prediction at another size is brought to the label size; K scaling matches cv2.resize."""
    import cv2

    from training.testing import crowd_frame

    rgb, depth, instance, meta = crowd_frame(120, 160, np.random.default_rng(1), n_people=4)
    small = np.full((32, 32), 7.0, np.float32)
    rows = person_errors(small, depth, instance, meta)
    assert rows and all(r["n_pixels"] >= 4 for r in rows)
    K = np.asarray(meta["K"])
    K2 = scale_intrinsics(K, 0.5, 0.25)
    img = np.zeros((120, 160), np.float32)
    img[60, 100] = 1.0
    r = cv2.resize(img, (80, 30), interpolation=cv2.INTER_AREA)
    v, u = np.unravel_index(np.argmax(r), r.shape)
    # the scaled principal point keeps pixel centres: (100 + 0.5) * 0.5 - 0.5 = 49.75 -> pixel 49 or 50
    assert abs(u - ((100 + 0.5) * 0.5 - 0.5)) <= 0.5 and K2[0, 0] == K[0, 0] * 0.5
    assert K2[0, 2] == pytest.approx((K[0, 2] + 0.5) * 0.5 - 0.5) and K2[1, 2] == pytest.approx((K[1, 2] + 0.5) * 0.25 - 0.5)


def test_evaluate_people_cli(crowd, tmp_path, capsys):
    pytest.importorskip("torch")
    from training.cli import main

    root, _ = crowd
    run = tmp_path / "run"
    assert main(["train", "--data", str(root), "--out", str(run), "--config", "tiny", "--epochs", "1",
                 "--epochs-decay", "0", "--size", "32", "--no-progress", "--set", "ngf=4", "--set", "ndf=4"]) == 0
    capsys.readouterr()
    out = tmp_path / "m.json"
    ck = run / "checkpoints" / "latest.pt"
    assert main(["evaluate", "--checkpoint", str(ck), "--data", str(root), "--people", "--align", "all",
                 "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "people (" in text and "ground m (med/p90)" in text and "align lsq:" in text
    res = json.loads(out.read_text())
    p = res["people"]
    assert p["count"] >= 15 and p["ground_error_m"]["median"] is not None and "p90" in p["ground_error_m"]
    assert set(p["by_distance"]) == {"0-10 m", "10-25 m", "25-50 m", "50+ m"}
    assert set(res["by_align"]) == {"none", "median", "lsq"}
    # bad input: --people on data without people labels, a bad --limit: one line, exit 2, nothing written
    bad = tmp_path / "bad.json"
    nyu = tmp_path / "pairs"
    nyu.mkdir()
    import cv2

    cv2.imwrite(str(nyu / "image_0.png"), np.zeros((8, 8, 3), np.uint8))
    cv2.imwrite(str(nyu / "depth_0.png"), np.full((8, 8), 1000, np.uint16))
    for argv, msg in ((["--data", str(nyu), "--people"], "--people"), (["--data", str(root), "--limit", "0"],
                                                                       "--limit 0"),
                      (["--data", str(root), "--median-scaling", "--align", "lsq"], "--median-scaling")):
        assert main(["evaluate", "--checkpoint", str(ck), "--out", str(bad), *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("python -m training evaluate: error: ") and msg in err and "\n" not in err
    assert not bad.exists()


def test_back_project_inverts_the_renderer_lens():
    """Pixels of world points seen through synthgen's lens model (core.lens) come back to those points."""
    from synthgen.core.camera import to_camera
    from synthgen.core.lens import project_distorted
    from training.eval.people import back_project

    rng = np.random.default_rng(0)
    K = np.array([[300.0, 0.0, 159.5], [0.0, 300.0, 119.5], [0.0, 0.0, 1.0]])
    T = np.eye(4)
    T[:3, 3] = [0.5, -1.0, 2.0]
    world = np.stack([rng.uniform(-6, 6, 200), rng.uniform(-4, 4, 200), rng.uniform(4, 40, 200)], axis=1)
    cam = to_camera(world, T)
    uv = project_distorted(cam, K, CCTV_DIST)
    back = back_project(uv[:, 0], uv[:, 1], cam[:, 2], K, T, np.asarray(CCTV_DIST))
    np.testing.assert_allclose(back, world, atol=1e-6)
