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
    from training.testing import fake_frame, write_fake_dataset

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
    lidar = root / "outdoor_lidar"  # an outdoor_lidar look-alike: sparse uint16 1/256 m, 0 = none
    lidar.mkdir()
    intr = {}
    for name in ("ddad_s01_cam01_0", "ddad_s02_cam01_0", "kitti_0000000005"):
        rgb, d, _ = fake_frame(48, 64, rng)
        raw = np.where(np.isfinite(d) & (rng.random(d.shape) < 0.3), np.clip(d, 0, 200) * 256, 0).astype(np.uint16)
        cv2.imwrite(str(lidar / f"{name}_rgb.{'png' if name.startswith('kitti') else 'jpg'}"), rgb[..., ::-1])
        cv2.imwrite(str(lidar / f"{name}_depth.png"), raw)
        intr[name] = [50.0, 50.0, 31.5, 23.5]
    (lidar / "intrinsics.json").write_text(json.dumps(intr))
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
    assert "| (a) real only" in md and "±" in md
    assert any(w in md for w in ("within CI", "**better**", "**worse**"))
    assert "Differences beyond the 95 % intervals" in md and "MiDaS" in md
    assert set(res["comparisons_vs_a"]) == set("bcde")
    for arm, e in res["arms"].items():  # three alignments, bootstrap intervals around the mean
        for align in ("none", "median", "lsq"):
            a = e["evals"]["eval"][align]
            lo, hi = a["ci95"]["abs_rel"]
            assert lo <= a["mean"]["abs_rel"] <= hi and a["n_images"] == 4
    c = res["paired_vs_a"]["eval"]["none"]["b"]["abs_rel"]
    assert c["ci95"][0] <= c["diff"] <= c["ci95"][1] and c["verdict"] in ("better", "worse", "within CI")
    # one change at a time: (c), (d), (e) against (b), fine-tuned and pre-trained
    for name in ("eval", "zeroshot"):
        one = res["contrasts"][name]["lsq"]
        assert set(one) == set("cde") and {v["ref"] for v in one.values()} == {"b"}
        assert one["c"]["change"] == "the ROI gate" and one["c"]["abs_rel"]["n_images"] == 4
    assert "## One change at a time" in md and "| (c) vs (b) (the ROI gate), 2 seeds |" in md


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
        (_argv(exp_data, out, "--first-seed", "-1"), "--first-seed -1"),
        (_argv(exp_data, out, "--no-train"), "--no-train: needs --resume"),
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


def _fake_nyu_labeled(root, n=30, test=(0, 1, 8, 13, 14, 15, 16, 17, 20, 27)):
    """An nyu_v2_labeled look-alike: image_i.jpg, depth_i.png (mm), train.txt / test.txt (0-based)."""
    from training.testing import fake_frame

    root.mkdir()
    rng = np.random.default_rng(3)
    for i in range(n):
        rgb, d, _ = fake_frame(48, 64, rng)
        mm = np.where(np.isfinite(d), np.clip(d / 4, 0.8, 9.5) * 1000, 0).astype(np.uint16)
        cv2.imwrite(str(root / f"image_{i}.jpg"), rgb[..., ::-1])
        cv2.imwrite(str(root / f"depth_{i}.png"), mm)
    (root / "test.txt").write_text("".join(f"{i}\n" for i in test))
    (root / "train.txt").write_text("".join(f"{i}\n" for i in range(n) if i not in test))
    return root


def _mtimes(folder):
    return {p.relative_to(folder).as_posix(): p.stat().st_mtime_ns for p in folder.rglob("*") if p.is_file()}


def test_transfer_resume_skips_finished_runs(exp_data, tmp_path, capsys):
    """Interrupt (a fine-tuning without done.json), then --resume: finished runs are not retrained."""
    from training.testing import write_crowd_dataset

    people = write_crowd_dataset(tmp_path / "crowd_test", n_frames=2, height=48, width=64, seed=5, n_people=4)
    out = tmp_path / "run"
    extra = ("--zero-shot", str(exp_data / "outdoor_lidar"), "--people-test", str(people), "--arms", "ab")
    assert main(_argv(exp_data, out, "--seeds", "1", *extra)) == 0
    capsys.readouterr()
    a0, b0 = out / "arms" / "a" / "seed0", out / "arms" / "b" / "seed0"
    assert (a0 / "finetune" / "done.json").is_file() and (b0 / "pretrain" / "done.json").is_file()
    assert (a0 / "evals" / "people.json").is_file() and (b0 / "evals" / "pre_people.json").is_file()
    ev = json.loads((a0 / "evals" / "people.json").read_text())
    assert ev["people"]["count"] > 0 and "ground_error_m" in ev["people"]
    assert (a0 / "evals" / "zs_outdoor_lidar.json").is_file() and (b0 / "evals" / "pre_zs_outdoor_lidar.json").is_file()
    zs = json.loads((a0 / "evals" / "zs_outdoor_lidar.json").read_text())
    assert zs["settings"]["max_depth"] == 80.0 and set(zs["by_align"]) == {"none", "median", "lsq"}
    # simulate an interruption of b's fine-tuning (no done.json, no eval) and an outdated people evaluation
    (b0 / "finetune" / "done.json").unlink()
    (b0 / "eval.json").unlink()
    stale = json.loads((a0 / "evals" / "people.json").read_text())
    stale["signature"]["version"] = -1
    (a0 / "evals" / "people.json").write_text(json.dumps(stale))
    a_before, b_pre_before = _mtimes(a0 / "finetune"), _mtimes(b0 / "pretrain")
    assert main(_argv(exp_data, out, "--seeds", "2", "--resume", *extra)) == 0
    log = capsys.readouterr().out
    assert "arm a seed 0: finished earlier, training skipped" in log
    assert "arm b seed 0: pre-training finished earlier, reused" in log
    assert "arm b seed 1: pre-training on outdoor" in log
    assert _mtimes(a0 / "finetune") == a_before  # not retrained
    assert _mtimes(b0 / "pretrain") == b_pre_before
    assert (b0 / "finetune" / "done.json").is_file() and (b0 / "eval.json").is_file()
    assert json.loads((a0 / "evals" / "people.json").read_text())["signature"]["version"] != -1  # recomputed
    res = json.loads((out / "results.json").read_text())
    assert res["arms_finished"] == {"a": [0, 1], "b": [0, 1]}
    assert res["arms"]["a"]["people"]["people"]["none"]["count"] > 0
    md = (out / "results.md").read_text()
    assert "People-level errors" in md and "Zero-shot on outdoor_lidar" in md
    # a third resume with nothing to do trains nothing
    before = _mtimes(out / "arms")
    assert main(_argv(exp_data, out, "--seeds", "2", "--resume", *extra)) == 0
    assert "pre-training on" not in capsys.readouterr().out
    after = _mtimes(out / "arms")
    assert {k: v for k, v in after.items() if "/evals/" not in k and not k.endswith("eval.json")
            and not k.endswith("zeroshot.json")} == \
        {k: v for k, v in before.items() if "/evals/" not in k and not k.endswith("eval.json")
         and not k.endswith("zeroshot.json")}
    # another budget on the same folder is refused, nothing written
    assert main(_argv(exp_data, out, "--seeds", "2", "--resume", "--budget", "small", *extra)) == 2
    assert "--resume: budget differs" in capsys.readouterr().err
    assert _mtimes(out / "arms") == after


def test_transfer_seeds_run_apart_then_merge(exp_data, tmp_path, capsys):
    """--first-seed trains seed 1 in its own folder; copied in, --resume aggregates seeds 0 and 1 untrained."""
    import shutil

    out, apart = tmp_path / "run", tmp_path / "seed1"
    assert main(_argv(exp_data, apart, "--seeds", "1", "--first-seed", "1", "--arms", "a")) == 0
    assert "seeds [1]" in capsys.readouterr().out
    assert json.loads((apart / "results.json").read_text())["arms_finished"] == {"a": [1]}
    cfg = json.loads((apart / "arms" / "a" / "seed1" / "finetune" / "done.json").read_text())["config"]
    assert cfg["seed"] == 1  # the same seed a 2-seed run would give its second run
    assert main(_argv(exp_data, out, "--seeds", "1", "--arms", "a")) == 0
    shutil.copytree(apart / "arms" / "a" / "seed1", out / "arms" / "a" / "seed1")
    capsys.readouterr()
    assert main(_argv(exp_data, out, "--seeds", "2", "--arms", "a", "--resume")) == 0
    log = capsys.readouterr().out
    assert "arm a seed 1: finished earlier, training skipped" in log and "fine-tuning on real" not in log
    res = json.loads((out / "results.json").read_text())
    assert res["arms_finished"] == {"a": [0, 1]} and res["arms"]["a"]["n_seeds"] == 2
    # --no-train aggregates what is trained and trains nothing: arm b and seed 2 stay untrained
    before = _mtimes(out / "arms")
    assert main(_argv(exp_data, out, "--seeds", "3", "--arms", "ab", "--resume", "--no-train")) == 0
    log = capsys.readouterr().out
    assert "arm b seed 0: not trained, skipped (--no-train)" in log and "arm a seed 2: not trained" in log
    assert "pre-training on" not in log and "fine-tuning on real" not in log
    assert not (out / "arms" / "b").exists() and not (out / "arms" / "a" / "seed2").exists()
    assert {k: v for k, v in _mtimes(out / "arms").items() if "/finetune/" in k} == \
        {k: v for k, v in before.items() if "/finetune/" in k}
    assert json.loads((out / "results.json").read_text())["arms_finished"] == {"a": [0, 1]}


def test_transfer_refuses_nyu_mini_with_nyu_test(exp_data, tmp_path, capsys):
    labeled = _fake_nyu_labeled(tmp_path / "nyu_v2_labeled")
    out = tmp_path / "run"
    assert main(_argv(exp_data, out, "--real-test", str(labeled))) == 2
    err = capsys.readouterr().err
    assert "share" in err and "nyu2_mini" in err and "\n" not in err.strip()
    assert not out.exists()
    # NYU labeled train -> NYU labeled test is fine, and so is nyu2_mini (test frames) as a zero-shot set
    argv = ["experiment", "transfer", "--synthetic", str(exp_data / "outdoor"), "--real", str(labeled),
            "--out", str(out), "--budget", "tiny", "--seeds", "1", "--arms", "a",
            "--zero-shot", str(exp_data / "nyu2_mini")]
    assert main(argv) == 0
    res = json.loads((out / "results.json").read_text())
    assert res["data"]["real_kind"] == "nyu-labeled" and len(res["data"]["real_test"]) == 10
    assert res["data"]["real_test"][:3] == ["nyu/0001", "nyu/0002", "nyu/0009"]


def test_transfer_ablation_arms(exp_data, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(_argv(exp_data, out, "--seeds", "1", "--arms", "afgh",
                      "--synthetic-ablation", f"primitive={exp_data / 'indoor'}")) == 0
    res = json.loads((out / "results.json").read_text())
    assert list(res["arms"]) == ["a", "f"] and set(res["skipped"]) == {"g", "h"}
    assert "anny" in res["skipped"]["g"]
    for bad, msg in ((["--synthetic-ablation", "people=x"], "--synthetic-ablation"),
                     (["--synthetic-ablation", f"anny={tmp_path / 'nope'}"], "no such file")):
        assert main(_argv(exp_data, tmp_path / "run2", *bad)) == 2
        assert msg in capsys.readouterr().err
    assert not (tmp_path / "run2").exists()


def test_held_out_presets_expand_a_mix():
    # a mix pre-training set holds every preset it drew from: station_square inside a mix is not held out
    from training.experiment.report import _presets_of

    assert _presets_of({"scene": "mix", "scene_weights": {"plaza": 1.0, "station_square": 0.5}}) == \
        ["plaza", "station_square"]
    assert "station_square" in _presets_of({"scene": "mix"})
    assert _presets_of({"scene": "indoor_room"}) == ["indoor_room"]


def test_transfer_recipe_arms_and_views(exp_data, tmp_path, capsys):
    """The old recipe (j), the new one (k) and the new one without the camera (l), with b, on 4 views."""
    out = tmp_path / "run"
    assert main(_argv(exp_data, out, "--seeds", "1", "--arms", "bjkl", "--views", "4",
                      "--zero-shot", str(exp_data / "outdoor_lidar"))) == 0
    res = json.loads((out / "results.json").read_text())
    assert list(res["arms"]) == list("bjkl")
    assert res["views"] == {"n": 4, "groups": {"outdoor": 1}}  # 8 frames in 2 sequences: one whole sequence

    def cfg(arm, phase):
        return json.loads((out / "arms" / arm / "seed0" / phase / "config.json").read_text())

    assert cfg("j", "pretrain")["encoding"] == {"kind": "linear", "max_depth": 20.0, "min_depth": 0.1}
    for arm in "bkl":
        assert cfg(arm, "pretrain")["encoding"] == {"kind": "log", "max_depth": 250.0, "min_depth": 0.3}
        assert cfg(arm, "pretrain")["n_samples"] == 4
    assert cfg("k", "pretrain")["config"]["camera_aware"] and not cfg("l", "pretrain")["config"]["camera_aware"]
    assert cfg("k", "finetune")["config"]["camera_aware"]
    assert cfg("k", "pretrain")["config"]["losses"] == "l1+gan+silog+grad"
    assert cfg("j", "finetune")["config"]["losses"] == "l1+gan"
    # log 250 m -> NYU's linear 10 m through the exact output map; linear 20 m -> 10 m stays affine
    assert cfg("b", "finetune")["finetune"]["remap_output"] == "map"
    assert cfg("j", "finetune")["finetune"]["remap_output"] == "affine"
    one = res["contrasts"]["eval"]["none"]
    assert one["k"]["ref"] == "l" and one["l"]["ref"] == "b" and one["j"]["ref"] == "b"
    assert one["k-j"]["arm"] == "k" and one["k-j"]["ref"] == "j"
    md = (out / "results.md").read_text()
    assert "| (k) vs (j) (the new recipe against the old one, on the same data)" in md
    assert "4 views per pre-training set, by whole builds (outdoor: 1 groups)" in md
    zs = json.loads((out / "arms" / "k" / "seed0" / "evals" / "pre_zs_outdoor_lidar.json").read_text())
    assert zs["settings"]["camera"]["aware"] is True
    assert main(_argv(exp_data, tmp_path / "bad", "--views", "99")) == 2
    assert "--views 99: the pre-training set" in capsys.readouterr().err


def test_transfer_people_v1_every_arm(exp_data, tmp_path, capsys):
    """--people-v1: every model on a people-v1 file, beside the constant and oracle rows; recomputed when stale."""
    from synthgen.tools.exports import export
    from training.testing import write_crowd_dataset

    crowd = write_crowd_dataset(tmp_path / "crowd_test", n_frames=2, height=48, width=64, seed=5, n_people=4)
    export("people", crowd, tmp_path / "crowd_people", images="symlink")
    out = tmp_path / "run"
    extra = ("--people-v1", str(tmp_path / "crowd_people"), "--arms", "ab", "--seeds", "1", "--bootstrap", "100")
    assert main(_argv(exp_data, out, *extra)) == 0
    assert "pv1_crowd_people:" in capsys.readouterr().out
    a0, b0 = out / "arms" / "a" / "seed0", out / "arms" / "b" / "seed0"
    assert (a0 / "evals" / "pv1_crowd_people.json").is_file()
    assert not (a0 / "evals" / "pre_pv1_crowd_people.json").exists()  # (a) has no pre-trained generator
    ev = json.loads((b0 / "evals" / "pre_pv1_crowd_people.json").read_text())
    assert {"(b)", "constant", "oracle"} <= set(ev["methods"]) and ev["paired"]["b"] == "constant (paired)"
    res = json.loads((out / "results.json").read_text())
    pv = res["people_v1"]["crowd_people"]
    assert set(pv["baselines"]) == {"constant", "oracle", "people-height"} and pv["people"] > 0
    assert [(m["arm"], m["phase"]) for m in pv["models"]] == [
        ("a", "finetune"), ("a", "finetune+heights"), ("b", "pretrain"), ("b", "pretrain+heights"),
        ("b", "finetune"), ("b", "finetune+heights")]
    assert set(pv["models"][0]["by_align"]) == {"metric", "heights", "camera", "frame"}
    md = (out / "results.md").read_text()
    assert "### `crowd_people`" in md and "| *constant* |" in md and "| *oracle* |" in md
    assert "| *people-height* |" in md and "| (b) pre-trained + heights, seed 0 |" in md
    assert "| (b) pre-trained, seed 0 |" in md and "Alignment **camera**" in md and "Alignment **heights**" in md
    # an outdated evaluation is recomputed on --resume, nothing retrained
    stale = json.loads((a0 / "evals" / "pv1_crowd_people.json").read_text())
    stale["signature"]["version"] = -1
    (a0 / "evals" / "pv1_crowd_people.json").write_text(json.dumps(stale))
    assert main(_argv(exp_data, out, "--resume", *extra)) == 0
    log = capsys.readouterr().out
    assert "training skipped" in log and "pv1_crowd_people:" in log
    assert json.loads((a0 / "evals" / "pv1_crowd_people.json").read_text())["signature"]["version"] != -1


def test_transfer_refuses_bad_people_v1(exp_data, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(_argv(exp_data, out, "--people-v1", str(exp_data / "outdoor"))) == 2
    err = capsys.readouterr().err
    assert "--people-v1" in err and "\n" not in err.strip() and not out.exists()
