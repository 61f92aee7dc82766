"""Sequence previews: RGB beside colourized depth, as an animated GIF or an MP4."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from synthgen.errors import UsageError
from synthgen.tools.colorize import colorize_depth, depth_range
from synthgen.dataset import open_dataset


#: Frame rates a preview may play at (GIF frame durations are whole milliseconds).
PREVIEW_FPS = (0.1, 100.0)


class PreviewError(UsageError):
    """The preview cannot be made (no such sequence, unknown file type)."""


def preview_frames(root: str | Path, sequence: int, max_frames: int | None = None) -> list[np.ndarray]:
    """(H, 2W, 3) uint8 images: RGB | depth, with one depth colour scale for the whole sequence."""
    ds = open_dataset(root)
    frames = ds.frames(sequence=sequence)
    if not frames:
        raise PreviewError(f"{root}: sequence {sequence} has no completed frames (has {ds.sequences})")
    frames = frames[:max_frames] if max_frames else frames
    lo, hi = depth_range(frames[0].depth[np.isfinite(frames[0].depth)])
    out = []
    for frame in frames:
        out.append(np.concatenate([frame.rgb, colorize_depth(frame.depth, lo, hi)], axis=1))
        frame.release()
    return out


def write_preview(root: str | Path, out: str | Path, sequence: int = 0, fps: float | None = None,
                  max_frames: int | None = None) -> Path:
    """Write a ``.gif`` (Pillow) or ``.mp4`` (OpenCV, mp4v) preview of one sequence; returns ``out``."""
    out = Path(out)
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise PreviewError(f"--out {out}: the preview is a .gif or an .mp4")
    if fps is None:
        fps = open_dataset(root).header["config"].get("fps", 10.0)
        if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not PREVIEW_FPS[0] <= fps <= PREVIEW_FPS[1]:
            fps = 10.0   # a dataset.json fps a preview cannot play: the default rate
    elif not (isinstance(fps, (int, float)) and PREVIEW_FPS[0] <= fps <= PREVIEW_FPS[1]):   # also NaN
        raise PreviewError(f"--fps {fps}: must be a number in {PREVIEW_FPS[0]:g}..{PREVIEW_FPS[1]:g}")
    fps = float(fps)
    images = preview_frames(root, sequence, max_frames)
    out.parent.mkdir(parents=True, exist_ok=True)
    from synthgen.dataset import format as fmt

    if out.suffix.lower() == ".gif":
        from PIL import Image

        def write(tmp: str) -> None:
            pil = [Image.fromarray(im) for im in images]
            pil[0].save(tmp, format="GIF", save_all=True, append_images=pil[1:], loop=0,
                        duration=int(round(1000.0 / fps)), optimize=True)
    else:
        import cv2

        def write(tmp: str) -> None:
            h, w = images[0].shape[:2]
            writer = cv2.VideoWriter(tmp, cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))
            if not writer.isOpened():
                raise PreviewError("OpenCV could not open an MP4 writer (mp4v)")
            for im in images:
                writer.write(np.ascontiguousarray(im[..., ::-1]))
            writer.release()

    fmt.atomic_write(out, write)
    return out
