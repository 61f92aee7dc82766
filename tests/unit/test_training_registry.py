"""The data-kind registry of training/ (numpy only: no torch needed)."""

from __future__ import annotations

import pytest

pytest.importorskip("cv2")

from synthgen.errors import UsageError  # noqa: E402
from training.data import registry  # noqa: E402
from training.data.checks import SPLITS  # noqa: E402


def test_every_kind_resolves_to_a_source_class():
    for kind in registry.SOURCES:
        cls = registry.source_class(kind)
        assert cls.kind == kind, (kind, cls)
        assert set(cls.splits) <= set(SPLITS) and "all" in cls.splits, kind
        assert callable(cls.detect) and callable(cls.open), kind
        assert cls.splits != ("all",) or cls.no_split, kind   # a kind without splits says why it refuses one
        assert not cls.split_by_default or registry.has_split(kind), kind
    assert registry.DATA_KINDS == ("auto", *registry.SOURCES)


def test_detection_and_refusals(tmp_path):
    (tmp_path / "empty").mkdir()
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(UsageError, match="no such file or directory"):
        registry.detect_kind(tmp_path / "missing")
    with pytest.raises(UsageError, match="a file that is not a .mat"):
        registry.detect_kind(tmp_path / "notes.txt")
    with pytest.raises(UsageError, match="not a synthgen dataset"):
        registry.detect_kind(tmp_path / "empty")
    (tmp_path / "x.mat").write_bytes(b"")
    assert registry.detect_kind(tmp_path / "x.mat") == "nyu-mat"
    with pytest.raises(UsageError, match="data kind 'kinect'"):
        registry.open_source(tmp_path / "empty", "kinect")
    with pytest.raises(UsageError, match="split 'val'"):
        registry.open_source(tmp_path / "empty", "pairs", "val")
    with pytest.raises(UsageError, match="a pairs folder has no split"):
        registry.open_source(tmp_path / "empty", "pairs", "train")
