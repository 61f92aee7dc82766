"""Skip the anny tests, with the reason, when anny or its built cache is absent."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# the researcher's prebuilt cache, when the default one is missing (CI builds ~/.cache/anny in setup.sh)
if "ANNY_CACHE_DIR" not in os.environ and not (Path.home() / ".cache/anny/synthgen-ready.json").exists() \
        and Path("/tmp/anny_cache/synthgen-ready.json").exists():
    os.environ["ANNY_CACHE_DIR"] = "/tmp/anny_cache"


@pytest.fixture(scope="session")
def anny_ready():
    pytest.importorskip("anny", reason="anny is not installed (pip install -e .[people])")
    from synthgen.assets.bodies import anny_model

    if not (anny_model.cache_dir() / "synthgen-ready.json").exists():
        pytest.skip(f"anny cache not built in {anny_model.cache_dir()}: run {anny_model.BUILD_COMMAND}")
    return anny_model
