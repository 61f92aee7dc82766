"""Shared fixtures; tests are split by what they need: unit/, blender/, raster/, training/.

Each test is marked after its folder (see ``markers`` in ``pyproject.toml``):
``tests/blender`` -> ``blender``, ``tests/raster`` -> ``raster``, ``tests/training`` ->
``training``, ``tests/bodies`` -> ``bodies`` (anny bodies: torch and anny's cache),
everything else (``tests/unit``, ``tests/test_*.py``) -> ``unit``.  So
``pytest -m unit`` (or ``-m "not blender and not raster and not training"``) runs the
fast tests and ``pytest -m blender`` the Blender ones.
"""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
NYU_MINI = REPO.parent / "shared" / "real-samples" / "nyu2_mini"
TESTS = Path(__file__).resolve().parent
#: The marker of each test folder; tests anywhere else are marked ``unit``.
FOLDER_MARKERS = {"blender": "blender", "raster": "raster", "training": "training", "bodies": "bodies"}


def pytest_collection_modifyitems(config, items):
    """Mark every collected test after the folder it lives in."""
    for item in items:
        try:
            parts = Path(item.path).resolve().relative_to(TESTS).parts
        except ValueError:  # a test outside tests/ (e.g. a path given on the command line)
            continue
        folder = parts[0] if len(parts) > 1 else ""
        item.add_marker(getattr(pytest.mark, FOLDER_MARKERS.get(folder, "unit")))


@pytest.fixture
def nyu_mini() -> Path:
    """The 10 real NYU Depth v2 pairs shipped in ../shared (skips when absent)."""
    if not NYU_MINI.is_dir():
        pytest.skip(f"real samples not found at {NYU_MINI} (../shared/real-samples/nyu2_mini)")
    return NYU_MINI
