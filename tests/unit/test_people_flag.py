"""--people: the body-model registry and its flag (no anny needed)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from synthgen.errors import UsageError
from synthgen.render.config import RenderConfig


def test_unknown_body_model_is_a_one_line_usage_error(tmp_path):
    r = subprocess.run([sys.executable, "-m", "synthgen", "render", "--people", "nope", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "--people 'nope'" in r.stderr


def test_anny_is_the_default_and_primitive_is_not_recorded(tmp_path):
    assert RenderConfig(out=str(tmp_path / "o")).people == "anny"
    config = RenderConfig(out=str(tmp_path / "o"), people="primitive")
    config.validate()
    assert "people" not in config.to_dict()
    with pytest.raises(UsageError, match="--people"):
        RenderConfig(out=str(tmp_path / "o"), people="smplx").validate()


def test_importing_the_registry_does_not_import_torch():
    code = "import synthgen, synthgen.assets.bodies, synthgen.render.config, sys; print('torch' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "False"
