"""Fine-tuning (--init-from), the output remap, encoder freezing, and the temporal generator."""

import cv2
import numpy as np
import pytest

torch = pytest.importorskip("torch")

from synthgen.errors import UsageError  # noqa: E402
from training.model.checkpoints import read_checkpoint  # noqa: E402
from training.cli import main  # noqa: E402
from training.config import load_config  # noqa: E402
from training.data.dataset import DepthDataset  # noqa: E402
from training.data.synthgen import SynthgenSource  # noqa: E402
from training.encoding import DepthEncoding  # noqa: E402
from training.model.finetune import finetune_config, load_pretrained, output_affine  # noqa: E402
from training.eval.inference import Predictor  # noqa: E402
from training.model.pix2pix import Pix2PixModel  # noqa: E402
from training.data.registry import open_source  # noqa: E402
from training.train import train  # noqa: E402


def _cfg(**over):
    base = dict(size=32, ngf=4, ndf=4, n_layers_d=2, batch_size=2, n_epochs=1, n_epochs_decay=0, save_epoch_freq=0,
                n_grid_samples=1)
    return load_config("tiny", **(base | over))


@pytest.fixture(scope="module")
def real_pairs(tmp_path_factory):
    """6 NYU-like pairs (uint16 mm, 48 x 64), a few invalid zeros."""
    from training.testing import fake_frame

    root = tmp_path_factory.mktemp("pairs")
    rng = np.random.default_rng(5)
    for i in range(6):
        rgb, d, _ = fake_frame(48, 64, rng)
        mm = np.where(np.isfinite(d), np.minimum(d / 4, 9.5) * 1000, 0).astype(np.uint16)
        cv2.imwrite(str(root / f"image_{i}.png"), rgb[..., ::-1])
        cv2.imwrite(str(root / f"depth_{i}.png"), mm)
    return root


@pytest.fixture(scope="module")
def pretrained(fake_data8, tmp_path_factory):
    run = tmp_path_factory.mktemp("pre") / "run"
    return train(_cfg(max_depth=20.0), open_source(fake_data8), run, progress=False).checkpoint


@pytest.mark.parametrize("src,dst", [(("linear", 20.0, 0.1), ("linear", 10.0, 0.1)),
                                     (("log", 40.0, 0.5), ("log", 10.0, 0.2))])
def test_output_affine_is_exact(src, dst):
    s, d = DepthEncoding(*src), DepthEncoding(*dst)
    a, b = output_affine(s, d)
    depth = np.linspace(max(s.lower, d.lower) + 0.01, min(s.max_depth, d.max_depth), 50)
    np.testing.assert_allclose(a * s.encode(depth) + b, d.encode(depth), atol=1e-5)
    assert output_affine(DepthEncoding("linear", 10.0), DepthEncoding("log", 10.0)) is None


def test_remapped_generator_predicts_the_same_metres(pretrained):
    ckpt = read_checkpoint(pretrained)
    old, _ = Pix2PixModel.load(pretrained)
    enc = DepthEncoding("linear", 10.0)
    cfg, info = finetune_config(_cfg(max_depth=10.0), ckpt, enc, "affine")
    assert (info["output_scale"], info["output_shift"]) == (2.0, 1.0)
    new = Pix2PixModel(cfg, enc)
    load_pretrained(new, ckpt)
    x = torch.rand(2, 3, 32, 32) * 2 - 1
    a = old.encoding.decode(old.predict_encoded(x)).clamp(max=10.0)
    torch.testing.assert_close(enc.decode(new.predict_encoded(x)), a, atol=1e-4, rtol=0)
    keep, info = finetune_config(_cfg(max_depth=10.0), ckpt, enc, "keep")
    assert (keep.output_scale, keep.output_shift) == (1.0, 0.0)
    with pytest.raises(UsageError, match="architecture differs in ngf"):
        finetune_config(_cfg(ngf=8), ckpt, enc)
    with pytest.raises(UsageError, match="not affine"):
        finetune_config(_cfg(depth_encoding="log"), ckpt, DepthEncoding("log", 10.0))


def test_finetune_freezes_encoder_then_trains_it(pretrained, real_pairs, tmp_path):
    pre = read_checkpoint(pretrained)
    seen = {}

    def grab(step, model):
        seen[step] = {k: v.clone() for k, v in model.netG.state_dict().items()}

    # 6 images, batch 2: 3 steps per epoch; encoder frozen in epoch 1 only
    cfg = _cfg(n_epochs=1, n_epochs_decay=1, freeze_encoder_epochs=1)
    r = train(cfg, open_source(real_pairs), tmp_path / "ft", init_from=pretrained, on_step=grab, progress=False)
    assert r.steps == 6
    ck = read_checkpoint(r.checkpoint)
    assert ck["finetune"]["output_scale"] == 2.0 and ck["config"]["max_depth"] is None
    assert ck["encoding"]["max_depth"] == 10.0  # the pairs' default (NYU convention), not 20 m
    enc_keys = [k for k in pre["netG"] if k.startswith(("first.", "downs."))]
    dec_keys = [k for k in pre["netG"] if k.startswith(("ups.", "final."))]
    for k in enc_keys:
        assert torch.equal(seen[3][k], pre["netG"][k]), k  # frozen through epoch 1
    assert any(not torch.equal(seen[3][k], pre["netG"][k]) for k in dec_keys)
    assert any(not torch.equal(seen[6][k], pre["netG"][k]) for k in enc_keys)  # trained in epoch 2
    # new optimizers: the Adam step count is this run's, not the pre-training's
    assert max(int(s["step"]) for s in ck["optimizer_G"]["state"].values()) == 6
    # D re-initialised by default, loaded with init_discriminator
    assert not all(torch.equal(ck["netD"][k], pre["netD"][k]) for k in pre["netD"])
    r2 = train(_cfg(n_epochs=1, lr_d=0.0), open_source(real_pairs), tmp_path / "ftD", init_from=pretrained,
               init_discriminator=True, progress=False)
    d2 = read_checkpoint(r2.checkpoint)["netD"]
    assert all(torch.equal(d2[k], pre["netD"][k]) for k in pre["netD"])  # lr_d 0: still the loaded D
    # a fine-tuned run resumes with its output map
    r3 = train(cfg.replace(n_epochs=2), open_source(real_pairs), tmp_path / "ft", resume=True, progress=False)
    assert r3.epochs == 3


def test_cli_finetune_and_errors(pretrained, real_pairs, tmp_path, capsys):
    out = tmp_path / "cli"
    assert main(["train", "--data", str(real_pairs), "--data-kind", "pairs", "--out", str(out), "--init-from",
                 str(pretrained), "--freeze-encoder-epochs", "1", "--epochs", "1", "--no-progress"]) == 0
    ck = read_checkpoint(out / "checkpoints" / "latest.pt")
    assert ck["config"]["ngf"] == 4 and ck["config"]["freeze_encoder_epochs"] == 1  # the checkpoint's config
    assert main(["evaluate", "--checkpoint", str(out / "checkpoints" / "latest.pt"), "--data", str(real_pairs),
                 "--mask", "ones", "--no-progress"]) == 0
    capsys.readouterr()
    for argv, msg in ((["--init-from", str(tmp_path / "nope.pt")], "no such file"),
                      (["--init-from", str(pretrained), "--resume"], "--resume"),
                      (["--init-from", str(pretrained), "--config", "tiny", "--set", "ngf=8"], "architecture")):
        assert main(["train", "--data", str(real_pairs), "--out", str(tmp_path / "bad"), *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("python -m training train: error: ") and msg in err and "\n" not in err
    assert not (tmp_path / "bad").exists()


def test_temporal_inputs_and_model(fake_data8, real_pairs, tmp_path):
    src = SynthgenSource(fake_data8)  # 2 sequences x 4 frames
    enc = DepthEncoding("linear", 20.0)
    ds = DepthDataset(src, 32, enc, temporal_frames=2)
    keys = [f.key for f in src.frames]
    i2 = keys.index("0000/000002")
    item = ds[i2]
    assert item["rgb_in"].shape == (9, 32, 32)
    torch.testing.assert_close(item["rgb_in"][:3], item["rgb"])
    torch.testing.assert_close(item["rgb_in"][3:6], ds[keys.index("0000/000001")]["rgb"])
    torch.testing.assert_close(item["rgb_in"][6:9], ds[keys.index("0000/000000")]["rgb"])
    first = ds[keys.index("0001/000000")]  # start of a sequence: the frame itself is repeated
    torch.testing.assert_close(first["rgb_in"], first["rgb"].repeat(3, 1, 1))
    aug = DepthDataset(src, 32, enc, flip_horizontal=True, augment=True, seed=1, temporal_frames=2)
    for e in range(6):  # flips apply to the whole stack
        it, plain = aug[(e, i2)], item
        if not torch.equal(it["rgb"], plain["rgb"]):
            torch.testing.assert_close(it["rgb_in"], plain["rgb_in"].flip(-1))
    from training.data.pairs import PairSource

    real = DepthDataset(PairSource(real_pairs), 32, DepthEncoding("linear", 10.0), temporal_frames=2)[0]
    torch.testing.assert_close(real["rgb_in"], real["rgb"].repeat(3, 1, 1))  # no sequences: repeated

    r = train(_cfg(temporal_frames=2), open_source(fake_data8), tmp_path / "temporal", progress=False)
    pred = Predictor(r.checkpoint)
    assert pred.model.netG.first.conv.in_channels == 9
    rgb = src.load(i2).rgb
    single = pred.predict(rgb)
    assert single.shape == rgb.shape[:2] and np.isfinite(single).all()
    np.testing.assert_allclose(pred.predict(rgb, previous=[rgb, rgb]), single, atol=1e-6)
    assert pred.predict(rgb, previous=[src.load(i2 - 1).rgb]).shape == single.shape


def test_evaluate_feeds_the_gate_the_training_mask(fake_data, tmp_path):
    """max_depth (10 m) < roi_max_depth (20 m): the gate gets valid & <= 10 m, as in training."""
    from training.eval.inference import evaluate

    r = train(_cfg(max_depth=10.0), open_source(fake_data), tmp_path / "run", progress=False)
    pred, seen = Predictor(r.checkpoint), []
    orig = pred.predict
    pred.predict = lambda rgb, mask=None, previous=None: (seen.append(mask), orig(rgb, mask))[1]
    src = SynthgenSource(fake_data)
    evaluate(pred, src, "roi", progress=False, limit=1)
    s = src.load(0)
    np.testing.assert_array_equal(seen[0], s.valid & (s.depth <= 10.0))
    assert 0 < seen[0].sum() < s.valid.sum()
    evaluate(pred, src, "ones", progress=False, limit=1)
    assert seen[1] is None


def test_inverse_encodings_are_affine_in_each_other():
    s, d = DepthEncoding("inverse", 250.0, 0.3), DepthEncoding("inverse", 10.0, 0.5)
    a, b = output_affine(s, d)
    depth = np.linspace(0.5, 10.0, 40)
    np.testing.assert_allclose(a * s.encode(depth) + b, d.encode(depth), atol=1e-5)


def test_map_remap_log_250_to_linear_10_predicts_the_same_metres(fake_data8, tmp_path):
    """Any encoding to any other: log 0.3-250 m pre-training, NYU's linear 10 m fine-tuning."""
    pre = train(_cfg(depth_encoding="log", min_depth=0.3, max_depth=250.0), open_source(fake_data8),
                tmp_path / "pre", progress=False).checkpoint
    ckpt = read_checkpoint(pre)
    old, _ = Pix2PixModel.load(pre)
    enc = DepthEncoding("linear", 10.0)
    with pytest.raises(UsageError, match="not affine; use --remap-output map"):
        finetune_config(_cfg(max_depth=10.0), ckpt, enc, "affine")
    cfg, info = finetune_config(_cfg(max_depth=10.0), ckpt, enc, "auto")
    assert info["remap_output"] == "map" and cfg.output_map_kind == "log"
    assert (cfg.output_map_min_depth, cfg.output_map_max_depth) == (0.3, 250.0)
    new = Pix2PixModel(cfg, enc)
    load_pretrained(new, ckpt)
    x = torch.rand(2, 3, 32, 32) * 2 - 1
    want = old.encoding.decode(old.predict_encoded(x))
    raw = new.predict_encoded(x)  # unclipped: beyond 10 m it exceeds +1, so the loss can pull it back
    torch.testing.assert_close(enc.decode(raw), want.clamp(max=10.0), atol=1e-4, rtol=1e-5)
    torch.testing.assert_close((raw + 1) * 5.0, want, atol=1e-3, rtol=1e-5)
    # fine-tuning through the map trains, and the map survives in the checkpoint
    r = train(_cfg(max_depth=10.0), open_source(fake_data8), tmp_path / "ft", init_from=pre,
              remap_output="auto", progress=False)
    assert read_checkpoint(r.checkpoint)["config"]["output_map_kind"] == "log"
