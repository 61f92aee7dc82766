"""Shared fixtures; tests are split by what they need: unit/, blender/, raster/, training/."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
NYU_MINI = REPO.parent / "shared" / "real-samples" / "nyu2_mini"


@pytest.fixture
def nyu_mini() -> Path:
    """The 10 real NYU Depth v2 pairs shipped in ../shared (skips when absent)."""
    if not NYU_MINI.is_dir():
        pytest.skip(f"real samples not found at {NYU_MINI} (../shared/real-samples/nyu2_mini)")
    return NYU_MINI
