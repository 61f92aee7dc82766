"""Raster backend tests: skipped, with the reason, where pyrender or a headless GL context is missing."""

from __future__ import annotations

import pytest

from synthgen.testing import gl_unavailable


def pytest_collection_modifyitems(config, items):
    for item in items:
        if "tests/raster" in str(item.fspath).replace("\\", "/"):
            item.add_marker(pytest.mark.raster)


@pytest.fixture(scope="session", autouse=True)
def _needs_gl():
    # session scope: runs before the module-scoped render fixtures of the agreement test
    reason = gl_unavailable()
    if reason:
        pytest.skip(reason)
