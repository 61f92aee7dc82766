"""CLI: bad input gives one line `<prog> <command>: error: ...` and exit 2 before writing; a smoke run."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from training.cli import main

ROOT = Path(__file__).resolve().parents[2]


def _err(capsys, argv, entry=main, prog="python -m training"):
    assert entry(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{prog} {argv[0]}: error: ") and "\n" not in err, err
    return err


def test_bad_inputs(tmp_path, capsys, fake_data):
    out = tmp_path / "out"
    assert "no such directory" in _err(capsys, ["train", "--data", str(tmp_path / "nope"), "--out", str(out)])
    (tmp_path / "empty").mkdir()
    assert "not a synthgen dataset" in _err(capsys, ["train", "--data", str(tmp_path / "empty"), "--out", str(out)])
    assert "unknown config key" in _err(capsys, ["train", "--data", str(fake_data), "--out", str(out),
                                                 "--config", "tiny", "--set", "bogus=1"])
    assert "nothing to resume" in _err(capsys, ["train", "--data", str(fake_data), "--out", str(out), "--resume"])
    assert "no such file" in _err(capsys, ["train", "--data", str(fake_data), "--out", str(out),
                                           "--config", str(tmp_path / "x.toml")])
    ck = str(tmp_path / "missing.pt")
    assert "no such file" in _err(capsys, ["evaluate", "--checkpoint", ck, "--data", str(fake_data)])
    assert "no such file" in _err(capsys, ["predict", "--checkpoint", ck, "a.png", "--out", str(out)])
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a checkpoint")
    pytest.importorskip("torch")
    assert "not a readable checkpoint" in _err(capsys, ["evaluate", "--checkpoint", str(junk),
                                                        "--data", str(fake_data), "--out", str(out / "m.json")])
    assert not out.exists()


def test_module_entry_point_exit_status(tmp_path):
    r = subprocess.run([sys.executable, "-m", "training", "train", "--data", str(tmp_path / "nope"),
                        "--out", str(tmp_path / "o")], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and not (tmp_path / "o").exists()
    assert r.stderr.startswith("python -m training train: error: data ") and r.stderr.count("\n") == 1, r.stderr


def test_synthgen_cli_errors(tmp_path, capsys, fake_data):
    """``synthgen train|evaluate|predict``: the same one line, prefixed ``synthgen <command>``, exit 2."""
    from synthgen.cli import main as synthgen_main

    out = tmp_path / "out"
    assert "no such directory" in _err(capsys, ["train", "--data", str(tmp_path / "nope"), "--out", str(out)],
                                       synthgen_main, "synthgen")
    assert "nothing to resume" in _err(capsys, ["train", "--data", str(fake_data), "--out", str(out), "--resume"],
                                       synthgen_main, "synthgen")
    assert "no such file" in _err(capsys, ["predict", "--checkpoint", str(tmp_path / "x.pt"), "a.png",
                                           "--out", str(out)], synthgen_main, "synthgen")
    pytest.importorskip("torch")
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a checkpoint")  # a DataError (a file that breaks its format): also exit 2
    assert "not a readable checkpoint" in _err(capsys, ["evaluate", "--checkpoint", str(junk), "--data",
                                                        str(fake_data)], synthgen_main, "synthgen")
    assert not out.exists()


def test_errors_are_synthgen_errors(tmp_path):
    """Library code raises synthgen.errors classes (never SystemExit); checkpoints exit 2 as DataError."""
    from synthgen.errors import DataError, UsageError
    from training.config import load_config

    with pytest.raises(UsageError) as e:
        load_config("tiny", bogus=1)
    assert not isinstance(e.value, SystemExit) and e.value.exit_code == 2
    pytest.importorskip("torch")
    from training.model.checkpoints import peek_config, read_checkpoint

    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a checkpoint")
    for fn in (read_checkpoint, peek_config):
        with pytest.raises(DataError, match="not a readable checkpoint"):
            fn(junk)
        with pytest.raises(UsageError, match="no such file"):
            fn(tmp_path / "missing.pt")


def test_torch_free_imports():
    code = ("import sys, synthgen, training, training.cli, training.config, training.eval.metrics, training.encoding,"
            " training.eval.people, training.model.checkpoints, training.model.finetune, training.data.registry,"
            " training.data.checks, training.data.decode, training.data.overlap, training.data.resize,"
            " training.data.sample;"
            "[training.data.registry.source_class(k) for k in training.data.registry.SOURCES];"
            "import argparse; training.cli.build_parser(); assert 'torch' not in sys.modules, 'torch imported'")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_train_evaluate_predict(tmp_path, capsys, fake_data):
    pytest.importorskip("torch")
    from synthgen.dataset.format import read_depth_exr, write_png

    run = tmp_path / "run"
    assert main(["train", "--data", str(fake_data), "--out", str(run), "--config", "tiny", "--epochs", "1",
                 "--epochs-decay", "0", "--no-progress"]) == 0
    ckpt = run / "checkpoints" / "latest.pt"
    assert ckpt.is_file() and (run / "losses.png").is_file() and (run / "samples" / "epoch_0001.png").is_file()
    # bad image: nothing written
    bad = tmp_path / "bad.png"
    bad.write_text("nope")
    assert "not a readable image" in _err(capsys, ["predict", "--checkpoint", str(ckpt), str(bad),
                                                   "--out", str(tmp_path / "pred")])
    assert not (tmp_path / "pred").exists()

    js = tmp_path / "metrics.json"
    assert main(["evaluate", "--checkpoint", str(ckpt), "--data", str(fake_data), "--out", str(js),
                 "--no-progress"]) == 0
    assert "abs_rel" in capsys.readouterr().out
    res = json.loads(js.read_text())
    assert res["metrics"]["n_images"] == 4 and 0 <= res["metrics"]["delta1"] <= 1

    img = (np.random.default_rng(0).random((50, 90, 3)) * 255).astype(np.uint8)  # any size
    write_png(tmp_path / "photo.png", img)
    assert main(["predict", "--checkpoint", str(ckpt), str(tmp_path / "photo.png"), "--out",
                 str(tmp_path / "pred")]) == 0
    depth = read_depth_exr(tmp_path / "pred" / "photo.exr")
    assert depth.shape == (50, 90) and np.isfinite(depth).all() and 0 <= depth.min() <= depth.max() <= 20.0
    assert (tmp_path / "pred" / "photo.png").is_file()
