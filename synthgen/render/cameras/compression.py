"""Compression of the CCTV stream: JPEG for single frames, H.264 (PyAV's libx264) for sequences."""

from __future__ import annotations

import numpy as np


def jpeg_roundtrip(rgb: np.ndarray, quality: int) -> np.ndarray:
    """(H, W, 3) uint8 RGB through a JPEG encode/decode at ``quality`` (1-100): 8x8 blocking, chroma loss."""
    import cv2

    ok, data = cv2.imencode(".jpg", np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:  # pragma: no cover - OpenCV always encodes JPEG
        raise RuntimeError("OpenCV could not encode a JPEG")
    return np.ascontiguousarray(cv2.imdecode(data, cv2.IMREAD_COLOR)[..., ::-1])


class H264Stream:
    """An H.264 encoder and decoder in lockstep: each frame goes in, its decoded picture comes out.

    libx264 (the FFmpeg that PyAV ships) at a constant quantiser ``qp``, no
    B-frames, zero latency, one thread, a keyframe every ``gop`` frames.  A
    constant quantiser (not CRF) carries no rate-control state across a
    keyframe, so a stream restarted at a keyframe decodes byte-identically to
    an uninterrupted one (what ``render --resume`` relies on).
    """

    def __init__(self, width: int, height: int, qp: int, gop: int, fps: float = 10.0) -> None:
        from fractions import Fraction

        try:
            import av
        except ImportError as exc:  # pragma: no cover - av is a dependency
            raise RuntimeError(f"H.264 compression needs PyAV (pip install av): {exc}") from exc
        self._av = av
        enc = av.CodecContext.create("libx264", "w")
        enc.width, enc.height = int(width), int(height)
        enc.pix_fmt = "yuv420p"
        rate = Fraction(fps).limit_denominator(1001)
        enc.time_base = 1 / rate
        enc.framerate = rate
        enc.gop_size = int(gop)
        enc.max_b_frames = 0
        enc.thread_count = 1
        enc.options = {"qp": str(int(qp)), "preset": "veryfast", "tune": "zerolatency",
                       "x264-params": f"keyint={gop}:min-keyint={gop}:scenecut=0:bframes=0:threads=1:"
                                      f"sliced-threads=0"}
        dec = av.CodecContext.create("h264", "r")
        dec.thread_count = 1
        self._enc, self._dec = enc, dec

    def roundtrip(self, rgb: np.ndarray, pts: int) -> tuple[np.ndarray, bool]:
        """Encode one (h, w, 3) uint8 RGB frame and decode it; returns (decoded RGB, keyframe)."""
        frame = self._av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb), format="rgb24")
        frame.pts = int(pts)
        packets = self._enc.encode(frame)
        pictures = [p for packet in packets for p in self._dec.decode(packet)]
        if len(pictures) != 1:  # pragma: no cover - zero latency: one packet, one picture
            raise RuntimeError(f"H.264 stream returned {len(pictures)} pictures for one frame")
        keyframe = any(packet.is_keyframe for packet in packets)
        return np.ascontiguousarray(pictures[0].to_ndarray(format="rgb24")), keyframe

    def close(self) -> None:
        """Drop the codec contexts."""
        self._enc = self._dec = None


