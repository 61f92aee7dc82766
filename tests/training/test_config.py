"""TrainConfig: bundled TOML files, unknown keys and type errors."""

import pytest

from training.config import CONFIG_DIR, TrainConfig, load_config, parse_override
from synthgen.errors import UsageError


def test_bundled_configs_load():
    d = load_config()
    assert d == load_config(CONFIG_DIR / "default.toml")
    assert (d.size, d.ngf, d.ndf, d.lambda_l1, d.d_optimizer, d.lr_g) == (256, 64, 64, 100.0, "sgd", 2e-4)
    t = load_config("tiny")
    assert t.size in (64, 128) and t.total_epochs >= 1


def test_default_toml_matches_dataclass_defaults_except_documented():
    d, base = load_config(), TrainConfig()
    diff = {k for k, v in d.to_dict().items() if v != base.to_dict()[k]}
    assert diff <= {"save_epoch_freq", "log_every"}


def test_unknown_key_rejected(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("size = 64\nlamda_l1 = 10\n")
    with pytest.raises(UsageError, match="unknown config key.*'lamda_l1'") as e:
        load_config(p)
    assert str(p) in str(e.value) and e.value.exit_code == 2


def test_wrong_type_and_value_rejected(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('[model]\nngf = "wide"\n')
    with pytest.raises(UsageError, match="'ngf' must be int"):
        load_config(p)
    p.write_text("size = 100\n")
    with pytest.raises(UsageError, match="power of two"):
        load_config(p)
    p.write_text("norm = 'group'\n")
    with pytest.raises(UsageError, match="norm"):
        load_config(p)
    with pytest.raises(UsageError, match="no such file"):
        load_config(tmp_path / "missing.toml")


def test_overrides_and_replace():
    c = load_config("tiny", lambda_l1=10, use_roi_mask=False)
    assert c.lambda_l1 == 10.0 and isinstance(c.lambda_l1, float) and not c.use_roi_mask
    assert parse_override("use_roi_mask=false") == ("use_roi_mask", False)
    assert parse_override("norm=batch") == ("norm", "batch")
    assert parse_override("lr_d=1e-3") == ("lr_d", 1e-3)
    with pytest.raises(UsageError, match="unknown"):
        c.replace(bogus=1)
    assert TrainConfig.from_dict(c.to_dict()) == c
