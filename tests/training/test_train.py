"""The training loop: run folder contents and exact resume after an interruption."""

import csv

import pytest

torch = pytest.importorskip("torch")

from training.config import load_config  # noqa: E402
from synthgen.errors import UsageError  # noqa: E402
from training.model.checkpoints import latest_checkpoint  # noqa: E402
from training.data.registry import open_source  # noqa: E402
from training.train import train  # noqa: E402


class Interrupt(Exception):
    pass


def _cfg(**over):
    # 8 frames / batch 2 = 4 steps per epoch, 3 epochs (the last with LR decay), a mid-epoch
    # checkpoint every 3 steps; dropout, label smoothing and flips exercise every RNG.
    return load_config("tiny", batch_size=2, n_epochs=2, n_epochs_decay=1, checkpoint_every=3,
                       dropout=0.5, real_label_smoothing=True, flip_horizontal=True, flip_vertical=True,
                       save_epoch_freq=0, resize_mode="crop", **over)


def _state(run):
    return torch.load(latest_checkpoint(run), weights_only=True)


def test_resume_after_interruption_is_exact(fake_data8, tmp_path):
    full = train(_cfg(), open_source(fake_data8), tmp_path / "full", progress=False)
    assert (full.epochs, full.steps) == (3, 12)

    def stop(step, model):
        if step == 7:  # dies after step 7; the last checkpoint is the mid-epoch one of step 6
            raise Interrupt

    with pytest.raises(Interrupt):
        train(_cfg(), open_source(fake_data8), tmp_path / "cut", on_step=stop, progress=False)
    part = _state(tmp_path / "cut")
    assert (part["step"], part["epoch"], part["batch"]) == (6, 1, 2)
    resumed = train(_cfg(), open_source(fake_data8), tmp_path / "cut", resume=True, progress=False)
    assert resumed.steps == 12

    a, b = _state(tmp_path / "full"), _state(tmp_path / "cut")
    for net in ("netG", "netD"):
        for k, v in a[net].items():
            assert torch.equal(v, b[net][k]), f"{net}.{k} differs"
    for opt in ("optimizer_G", "optimizer_D"):
        for pid, st in a[opt]["state"].items():
            for k, v in st.items():
                assert torch.equal(torch.as_tensor(v), torch.as_tensor(b[opt]["state"][pid][k]))
    assert a["scheduler_G"]["last_epoch"] == b["scheduler_G"]["last_epoch"] == 3
    assert torch.equal(a["rng"]["torch"], b["rng"]["torch"])
    # the log of the resumed run has each step once, and the same values
    rows = lambda run: list(csv.DictReader(open(run / "losses.csv")))  # noqa: E731
    assert [r["step"] for r in rows(tmp_path / "cut")] == [str(i) for i in range(1, 13)]
    assert rows(tmp_path / "cut") == rows(tmp_path / "full")


def test_run_folder_and_refusals(fake_data, tmp_path):
    run = tmp_path / "run"
    cfg = load_config("tiny", n_epochs=1, n_epochs_decay=0)
    train(cfg, open_source(fake_data), run, progress=False)
    for f in ("losses.csv", "losses.png", "config.json", "samples/epoch_0001.png", "checkpoints/latest.pt",
              "checkpoints/epoch_0001.pt"):
        assert (run / f).is_file(), f
    with pytest.raises(UsageError, match="already holds a run"):
        train(cfg, open_source(fake_data), run, progress=False)
    with pytest.raises(UsageError, match="differs from the checkpoint in ngf"):
        train(cfg.replace(ngf=8), open_source(fake_data), run, resume=True, progress=False)
    with pytest.raises(UsageError, match="nothing to resume"):
        train(cfg, open_source(fake_data), tmp_path / "other", resume=True, progress=False)
    assert not (tmp_path / "other").exists()
    # extending a finished run: one more epoch
    more = train(cfg.replace(n_epochs=2), open_source(fake_data), run, resume=True, progress=False)
    assert more.epochs == 2 and (run / "samples/epoch_0002.png").is_file()
