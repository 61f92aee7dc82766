"""A local Ray cluster renders the same bytes as one local process."""

from __future__ import annotations

import pytest

from synthgen.dataset import format as fmt
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset

ray = pytest.importorskip("ray", reason="Ray is optional: pip install -e .[ray]")


def test_local_ray_cluster_matches_single_process(tmp_path):
    base = dict(crowd=8, hours="day", sequences=2, frames=2, resolution=(48, 36), samples=1, seed=21)
    render_dataset(RenderConfig(out=str(tmp_path / "one"), **base), progress=False)
    summary = render_dataset(RenderConfig(out=str(tmp_path / "ray"), ray="local", **base), progress=False)
    assert summary.rendered == 4
    for name in ("depth", "instance", "meta"):
        for s in range(2):
            for f in range(2):
                assert fmt.pass_path(tmp_path / "one", s, f, name).read_bytes() == \
                    fmt.pass_path(tmp_path / "ray", s, f, name).read_bytes()
    keys = sorted((e["sequence"], e["frame"]) for e in fmt.read_manifest(tmp_path / "ray"))
    assert keys == [(0, 0), (0, 1), (1, 0), (1, 1)]
