"""Outputs of ``localize``: tracks (CSV, JSON), the scene record (JSON, no pixels), a top-down map (PNG, GIF).

The map is anonymous by construction: it is drawn from the ground positions only, never from
the images.  World axes: metres, z up, ground z = 0 (the fitted plane's world when no pose was
given: origin under the camera, y along the optical axis projected on the ground).
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from synthgen.dataset import format as fmt

CSV_COLUMNS = ("frame", "id", "x", "y", "z", "height", "depth")
MAP_SIZE = 640


def write_tracks(out: Path, rows: Sequence[Mapping[str, Any]]) -> list[Path]:
    """``tracks.csv`` and ``tracks.json`` (frame 0-based, id -1 = untracked, metres)."""
    lines = [",".join(CSV_COLUMNS)]
    for r in rows:
        lines.append(f"{r['frame']},{r['id']}," + ",".join(f"{r[k]:.3f}" for k in CSV_COLUMNS[2:]))
    fmt.write_text(out / "tracks.csv", "\n".join(lines) + "\n")
    fmt.write_json(out / "tracks.json", {"columns": list(CSV_COLUMNS), "units": "metres, frames 0-based",
                                         "rows": [{k: r[k] for k in CSV_COLUMNS} for r in rows]})
    return [out / "tracks.csv", out / "tracks.json"]


def scene_record(rows: Sequence[Mapping[str, Any]], heads: Mapping[tuple[int, int], float | None],
                 world_from_camera: np.ndarray, fit: Mapping[str, Any], fps: float, K: np.ndarray) -> dict[str, Any]:
    """The archive record: the camera, and per person its path (time, x, y, heading) and height; no pixels."""
    people: dict[int, dict[str, Any]] = {}
    loose = []
    for r in sorted(rows, key=lambda r: (r["id"], r["frame"])):
        h = heads.get((r["frame"], r["id"]))
        point = {"t": round(r["frame"] / fps, 4), "frame": r["frame"], "x": round(r["x"], 3), "y": round(r["y"], 3),
                 "heading": None if h is None else round(h, 4)}
        if r["id"] < 0:
            loose.append(point)
            continue
        people.setdefault(r["id"], {"id": r["id"], "heights": [], "path": []})
        people[r["id"]]["heights"].append(r["height"])
        people[r["id"]]["path"].append(point)
    tracks = [{"id": p["id"], "height_m": round(float(np.median(p["heights"])), 3), "path": p["path"]}
              for p in people.values()]
    T = np.asarray(world_from_camera, dtype=np.float64)
    return {"format": "synthgen-localize-scene-v1", "units": "metres, seconds; headings radians CCW from +x",
            "world": "z up, ground z = 0" + (" (fitted ground plane: origin under the camera, y = the view "
                                              "direction on the ground)" if fit.get("source") == "ransac" else ""),
            "fps": fps, "camera": {"world_from_camera": T.tolist(), "K": np.asarray(K).tolist(),
                                   "height_m": fit["camera_height_m"], "pitch_deg": fit["pitch_deg"],
                                   "ground": dict(fit)},
            "people": tracks, "untracked": loose}


def _colour(tid: int) -> tuple[int, int, int]:
    import colorsys

    if tid < 0:
        return (140, 140, 140)
    r, g, b = colorsys.hsv_to_rgb((tid * 0.61803) % 1.0, 0.8, 0.85)
    return int(255 * r), int(255 * g), int(255 * b)


class MapCanvas:
    """World metres -> map pixels, fitted to the positions and the camera."""

    def __init__(self, rows: Sequence[Mapping[str, Any]], world_from_camera: np.ndarray, size: int = MAP_SIZE,
                 half_fov: float = 0.5):
        T = np.asarray(world_from_camera, dtype=np.float64)
        self.half_fov = half_fov
        self.cam = T[:2, 3]
        fwd = (T[:3, :3] @ np.array([0.0, 0.0, 1.0]))[:2]
        self.fwd = fwd / max(np.linalg.norm(fwd), 1e-9)
        xy = np.array([[r["x"], r["y"]] for r in rows] + [list(self.cam)], dtype=np.float64)
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        span = max(float((hi - lo).max()), 5.0) * 1.1
        self.centre, self.scale, self.size = (lo + hi) / 2.0, (size - 60) / span, size

    def px(self, x: float, y: float) -> tuple[int, int]:
        u = self.size / 2 + (x - self.centre[0]) * self.scale
        v = self.size / 2 - (y - self.centre[1]) * self.scale
        return int(round(u)), int(round(v))

    def background(self, title: str) -> np.ndarray:
        import cv2

        img = np.full((self.size, self.size, 3), 250, np.uint8)
        want = self.size / self.scale / 8  # about 8 grid lines across
        step = min(m * 10.0 ** e for e in range(-1, 4) for m in (1, 2, 5) if m * 10.0 ** e >= want)
        half = self.size / 2 / self.scale
        for axis in (0, 1):
            start = math.floor((self.centre[axis] - half) / step) * step
            for k in range(int(2 * half / step) + 3):
                w = start + k * step
                a = self.px(w, self.centre[1] - half) if axis == 0 else self.px(self.centre[0] - half, w)
                b = self.px(w, self.centre[1] + half) if axis == 0 else self.px(self.centre[0] + half, w)
                cv2.line(img, a, b, (228, 228, 228), 1)
        c = self.px(*self.cam)
        a = self.half_fov
        left = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]) @ self.fwd
        right = np.array([[math.cos(-a), -math.sin(-a)], [math.sin(-a), math.cos(-a)]]) @ self.fwd
        reach = 0.12 * self.size / self.scale
        pts = np.array([c, self.px(*(self.cam + reach * left)), self.px(*(self.cam + reach * right))], np.int32)
        cv2.fillPoly(img, [pts], (200, 215, 240))
        cv2.circle(img, c, 5, (40, 70, 160), -1)
        bar = self.px(self.centre[0] - half + step * 0.3, self.centre[1] - half + step * 0.3)
        cv2.line(img, bar, (bar[0] + int(step * self.scale), bar[1]), (60, 60, 60), 2)
        cv2.putText(img, f"{step:g} m", (bar[0], bar[1] - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (60, 60, 60), 1)
        cv2.putText(img, title, (10, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (40, 40, 40), 1)
        return img

    def draw(self, img: np.ndarray, rows: Sequence[Mapping[str, Any]], upto: int | None = None,
             trail: int | None = None) -> np.ndarray:
        """Trajectories of ``rows`` (only frames ``<= upto``, the last ``trail`` frames), a dot at each end."""
        import cv2

        tracks: dict[int, list[Mapping[str, Any]]] = {}
        for r in rows:
            if upto is not None and (r["frame"] > upto or (trail is not None and r["frame"] < upto - trail)):
                continue
            tracks.setdefault(r["id"], []).append(r)
        for tid, rs in tracks.items():
            rs = sorted(rs, key=lambda r: r["frame"])
            col = _colour(tid)
            if tid < 0:
                for r in rs:
                    if upto is None or r["frame"] == upto:
                        cv2.circle(img, self.px(r["x"], r["y"]), 3, col, -1)
                continue
            pts = np.array([self.px(r["x"], r["y"]) for r in rs], np.int32)
            if len(pts) > 1:
                cv2.polylines(img, [pts], False, col, 2, cv2.LINE_AA)
            if upto is None or rs[-1]["frame"] == upto:
                cv2.circle(img, tuple(int(v) for v in pts[-1]), 5, col, -1, cv2.LINE_AA)
        return img


def write_map_png(path: Path, rows: Sequence[Mapping[str, Any]], world_from_camera: np.ndarray, title: str,
                  half_fov: float = 0.5) -> Path:
    """The top-down map with every trajectory; the camera's wedge spans ``+-half_fov`` radians."""
    canvas = MapCanvas(rows, world_from_camera, half_fov=half_fov)
    fmt.write_png(path, canvas.draw(canvas.background(title), rows))
    return path


def write_map_gif(path: Path, rows: Sequence[Mapping[str, Any]], world_from_camera: np.ndarray, fps: float,
                  progress: bool = True, trail: int = 20, half_fov: float = 0.5) -> Path:
    """An animated top-down map, one GIF frame per video frame (a tqdm bar while it renders)."""
    from PIL import Image
    from tqdm import tqdm

    canvas = MapCanvas(rows, world_from_camera, half_fov=half_fov)
    frames = sorted({r["frame"] for r in rows})
    images = []
    for f in tqdm(range(frames[0], frames[-1] + 1), desc="map.gif", unit="frame", disable=not progress):
        img = canvas.draw(canvas.background(f"frame {f}  t = {f / fps:.1f} s"), rows, upto=f, trail=trail)
        images.append(Image.fromarray(img).quantize(colors=64))
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], loop=0,
                   duration=max(int(round(1000.0 / fps)), 20))
    fmt.write_bytes(path, buf.getvalue())
    return path
