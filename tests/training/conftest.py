"""Fixtures: tiny fake synthgen datasets written with the format writers."""

from __future__ import annotations

import os

import pytest

try:
    import torch
except ImportError:  # torch-free tests still run; torch tests importorskip
    torch = None

if torch is not None:
    # The networks here are tiny; one thread avoids OpenMP spin-waiting, which makes
    # 2-thread runs 5-10x slower when the 2 cores are shared with other jobs.
    torch.set_num_threads(int(os.environ.get("TRAINING_TEST_THREADS", "1")))


@pytest.fixture(scope="session")
def fake_data(tmp_path_factory):
    """4 frames, 64 x 64, roi_max_depth 20 m (sky +inf at the top, far ground out of ROI)."""
    from training.testing import write_fake_dataset

    return write_fake_dataset(tmp_path_factory.mktemp("fake4") / "data", n_frames=4, height=64, width=64)


@pytest.fixture(scope="session")
def fake_data8(tmp_path_factory):
    """8 frames of 48 x 64 (4:3, like CCTV) over two sequences."""
    from training.testing import write_fake_dataset

    return write_fake_dataset(tmp_path_factory.mktemp("fake8") / "data", n_frames=8, height=48, width=64,
                              n_sequences=2, seed=1)
