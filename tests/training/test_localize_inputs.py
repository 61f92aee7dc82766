"""localize inputs: MOTChallenge gt/det rows, frames from a folder or a video, intrinsics, bad input."""

import numpy as np
import pytest

from synthgen.errors import DataError, UsageError
from training.localize.inputs import FrameSource, intrinsics_from, read_mot


def test_read_mot_gt_and_det(tmp_path):
    gt = tmp_path / "gt.txt"
    gt.write_text("1,3,11,21,5,10,1,1,1.0\n1,4,30,5,4,8,0,1,1.0\n2,3,12,21,5,10,1,2,0.5\n")
    (b,) = read_mot(gt)  # conf 0 (ignore) and class 2 (not a pedestrian) are dropped
    assert (b.frame, b.id) == (0, 3) and b.bbox == (9.5, 19.5, 14.5, 29.5)
    det = tmp_path / "det.txt"
    det.write_text("1,-1,11,21,5,10,0.9,-1,-1,-1\n1,-1,40,21,5,10,0.2,-1,-1,-1\n")
    assert [b.id for b in read_mot(det)] == [-1, -1]
    assert len(read_mot(det, min_conf=0.5)) == 1
    det.write_text("1,-1,11,21,abc,10,0.9\n")
    with pytest.raises(DataError, match="det.txt:1"):
        read_mot(det)
    with pytest.raises(UsageError, match="no such file"):
        read_mot(tmp_path / "nope.txt")


def test_frames_from_a_folder_and_a_video(tmp_path):
    import cv2

    frames = [np.full((48, 64, 3), 20 * k, np.uint8) for k in range(5)]
    folder = tmp_path / "img1"
    folder.mkdir()
    for k, f in enumerate(frames):
        cv2.imwrite(str(folder / f"{k + 1:06d}.png"), f)
    src = FrameSource(folder)
    assert src.size == (64, 48) and [i for i, _ in src] == [0, 1, 2, 3, 4]
    video = tmp_path / "v.mp4"
    w = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), 10, (64, 48))
    for f in frames:
        w.write(f)
    w.release()
    vs = FrameSource(video)
    got = list(vs)
    assert vs.size == (64, 48) and len(got) == 5 and abs(float(got[3][1].mean()) - 60) < 5
    with pytest.raises(UsageError, match="no such file"):
        FrameSource(tmp_path / "missing.mp4")


def test_intrinsics_from_hfov_or_K():
    K = intrinsics_from(160, 120, 90.0, None)
    assert K[0, 0] == pytest.approx(80.0) and K[0, 2] == 79.5 and K[1, 2] == 59.5
    assert np.allclose(intrinsics_from(160, 120, None, "100,101,80,60"), [[100, 0, 80], [0, 101, 60], [0, 0, 1]])
    with pytest.raises(UsageError, match="exactly one"):
        intrinsics_from(160, 120, 90.0, "100,100,80,60")
    with pytest.raises(UsageError, match="--K"):
        intrinsics_from(160, 120, None, "1,2,3")
