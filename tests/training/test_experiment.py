"""``experiment transfer`` on tiny fake data with the test-only ``tiny`` budget (seconds)."""

import json

import cv2
import numpy as np
import pytest

torch = pytest.importorskip("torch")

from training.cli import main  # noqa: E402


@pytest.fixture(scope="module")
def exp_data(tmp_path_factory):
    """Outdoor and indoor fake synthgen datasets, and a 10-pair nyu2_mini look-alike (uint16 mm)."""
    from training.fake import fake_frame, write_fake_dataset

    root = tmp_path_factory.mktemp("exp")
    write_fake_dataset(root / "outdoor", n_frames=8, height=48, width=64, n_sequences=2, seed=1)
    write_fake_dataset(root / "indoor", n_frames=4, height=48, width=64, roi_max_depth=10.0, seed=2)
    real = root / "nyu2_mini"
    real.mkdir()
    rng = np.random.default_rng(0)
    for i in range(10):
        rgb, d, _ = fake_frame(48, 64, rng)
        mm = np.where(np.isfinite(d), np.clip(d / 4, 0.8, 9.5) * 1000, 0).astype(np.uint16)
        cv2.imwrite(str(real / f"image_{i}.png"), rgb[..., ::-1])
        cv2.imwrite(str(real / f"depth_{i}.png"), mm)
    (real / "nyu2_mini_test.csv").write_text("pairs\n")
    return root


def _argv(d, out, *extra):
    return ["experiment", "transfer", "--synthetic", str(d / "outdoor"), "--real", str(d / "nyu2_mini"),
            "--out", str(out), "--budget", "tiny", *extra]


def test_transfer_tiny(exp_data, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(_argv(exp_data, out, "--synthetic-indoor", str(exp_data / "indoor"), "--seeds", "2")) == 0
    log = capsys.readouterr().out
    assert "arm e seed 1" in log and "fine-tuned in" in log  # progress per arm
    for f in ("results.md", "results.json", "curves.png", "samples.png"):
        assert (out / f).is_file(), f
    res = json.loads((out / "results.json").read_text())
    assert list(res["arms"]) == list("abcde") and res["seeds"] == [0, 1]
    assert res["data"]["real_test"] == ["6", "7", "8", "9"] and len(res["data"]["real_train"]) == 6
    for arm, e in res["arms"].items():
        assert e["n_seeds"] == 2 and 0 <= e["mean"]["delta1"] <= 1 and e["sd"]["rmse"] >= 0
        assert set(e["per_seed"]) == {"0", "1"}
        assert ("zeroshot_mean" in e) == (arm != "a")
    # identical seeds: every arm saw the same fine-tuning budget
    steps = {json.loads((out / "arms" / a / "seed0" / "finetune" / "config.json").read_text())["config"]["seed"]
             for a in "abcde"}
    assert steps == {0}
    assert json.loads((out / "arms" / "d" / "seed0" / "pretrain" / "config.json").read_text()
                      )["config"]["temporal_frames"] == 1
    assert json.loads((out / "arms" / "c" / "seed1" / "finetune" / "config.json").read_text()
                      )["config"]["use_roi_mask"] is True
    md = (out / "results.md").read_text()
    assert "| (a) real only" in md and "±" in md and "within spread" in md
    assert set(res["comparisons_vs_a"]) == set("bcde")


def test_transfer_without_indoor_skips_e(exp_data, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(_argv(exp_data, out, "--seeds", "1", "--arms", "ae")) == 0
    res = json.loads((out / "results.json").read_text())
    assert list(res["arms"]) == ["a"] and "e" in res["skipped"]
    assert "Skipped" in (out / "results.md").read_text()


def test_transfer_bad_input(exp_data, tmp_path, capsys):
    out = tmp_path / "run"
    cases = [
        (["experiment", "transfer", "--synthetic", str(tmp_path / "nope"), "--real", str(exp_data / "nyu2_mini"),
          "--out", str(out)], "no such file"),
        (_argv(exp_data, out, "--seeds", "0"), "--seeds"),
        (_argv(exp_data, out, "--arms", "xz"), "--arms"),
        (["experiment", "transfer", "--synthetic", str(exp_data / "nyu2_mini"), "--real", str(exp_data / "nyu2_mini"),
          "--out", str(out)], "not a synthgen dataset"),
        (["experiment", "transfer", "--synthetic", str(exp_data / "outdoor"), "--real", str(exp_data / "outdoor"),
          "--out", str(out)], "real RGB-D"),
    ]
    for argv, msg in cases:
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("python -m training experiment: error: ") and msg in err and "\n" not in err, err
    assert not out.exists()
    out.mkdir()
    (out / "x").write_text("taken")
    assert main(_argv(exp_data, out)) == 2
    assert "already exists" in capsys.readouterr().err and sorted(p.name for p in out.iterdir()) == ["x"]
