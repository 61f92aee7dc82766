"""Raster backend tests: skipped, with the reason, where pyrender or a headless GL context is missing."""

from __future__ import annotations

import functools

import pytest


@functools.lru_cache(maxsize=1)
def gl_unavailable() -> str | None:
    """Why the raster backend cannot run here, or None when it can."""
    try:
        import pyrender  # noqa: F401
    except Exception as exc:
        return f"pyrender is not installed ({exc}); pip install pyrender==0.1.45 && pip install --no-deps PyOpenGL==3.1.7"
    try:
        from synthgen.backends import RenderSettings
        from synthgen.backends.raster import RasterBackend

        RasterBackend(RenderSettings(8, 8)).close()
    except Exception as exc:
        return (f"no headless OpenGL context ({type(exc).__name__}: {exc}); "
                f"apt-get install libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri (or libosmesa6 with PYOPENGL_PLATFORM=osmesa)")
    return None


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
