"""``python -m training localize``: the anonymous ground-plane record of a video with person boxes."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from synthgen.errors import UsageError


def add_localize_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``localize``."""
    parser.add_argument("input", help="frames: a folder of images (sorted by name) or a video OpenCV or PyAV reads")
    parser.add_argument("--boxes", required=True, metavar="MOT_TXT",
                        help="person boxes, MOTChallenge gt.txt (tracked ids) or det.txt (ids -1)")
    src = parser.add_mutually_exclusive_group(required=True)
    src.add_argument("--checkpoint", default=None, help="depth checkpoint .pt")
    src.add_argument("--depth", nargs=2, default=None, metavar=("oracle", "DIR"),
                     help="'oracle DIR': true depth maps instead of a model, the k-th file (sorted) for the k-th "
                          "frame (.exr / .npy metres, uint16 .png 1/256 m) -- for testing")
    parser.add_argument("--hfov", type=float, default=None, help="horizontal field of view, degrees")
    parser.add_argument("--K", default=None, help="intrinsics: fx,fy,cx,cy, 9 numbers, or a JSON file (3x3)")
    parser.add_argument("--dist", default=None,
                        help="lens distortion k1,k2,p1,p2,k3 (OpenCV); --dist=-0.1,... when k1 is negative")
    parser.add_argument("--pose", default=None,
                        help="JSON world_from_camera 4x4 (world z up, ground z = 0); default: fit the ground plane")
    parser.add_argument("--fps", type=float, default=None,
                        help="frame rate (default: seqinfo.ini's frameRate next to the boxes' folder, else 10)")
    parser.add_argument("--min-conf", type=float, default=None, help="det.txt: keep boxes with conf >= this")
    parser.add_argument("--surface-offset", type=float, default=0.1, metavar="M",
                        help="metres from the visible surface to the body centre (default 0.1)")
    parser.add_argument("--scale", choices=("none", "heights"), default="none",
                        help="'heights': one factor for every depth, so that the whole people stand "
                             "--person-height tall (the metric scale from the people seen; default: none, the "
                             "depth as given)")
    parser.add_argument("--fuse-heights", action="store_true",
                        help="with --scale heights: each person at the depth its box height gives, unless that is "
                             "over 10%% farther than the depth map's (an occluded or cut box)")
    parser.add_argument("--person-height", type=float, default=1.70, metavar="M",
                        help="standing height for --scale heights (default 1.70 m)")
    parser.add_argument("--truth", default=None, metavar="PEOPLE_JSON",
                        help="people-v1 truth (e.g. synthgen export people): print the position and camera errors")
    parser.add_argument("--out", required=True, help="output folder (new or empty)")
    parser.add_argument("--device", default=None, choices=("cpu", "cuda", "auto"), help="override the device")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    return parser


def _fps(args: argparse.Namespace) -> float:
    import configparser

    if args.fps is not None:
        if not args.fps > 0:
            raise UsageError(f"--fps {args.fps}: must be positive")
        return float(args.fps)
    ini = Path(args.boxes).resolve().parent.parent / "seqinfo.ini"
    if ini.is_file():
        cfg = configparser.ConfigParser()
        cfg.read(ini)
        try:
            return float(cfg["Sequence"]["frameRate"])
        except (KeyError, ValueError):
            pass
    return 10.0


def _dist(text: str | None) -> np.ndarray | None:
    if text is None:
        return None
    try:
        d = np.asarray([float(v) for v in text.split(",")], dtype=np.float64)
    except ValueError:
        raise UsageError(f"--dist {text}: expected 5 numbers k1,k2,p1,p2,k3") from None
    if d.shape != (5,) or not np.all(np.isfinite(d)):
        raise UsageError(f"--dist {text}: expected 5 numbers k1,k2,p1,p2,k3")
    return d


class _ModelDepth:
    """Depth of frame ``f`` from the checkpoint, decoding the frames in order (works for videos)."""

    def __init__(self, frames: Any, checkpoint: str, device: str | None, K: np.ndarray) -> None:
        import inspect

        from training.eval.inference import Predictor

        self.predictor = Predictor(checkpoint, device=device)
        self.takes_k = "K" in inspect.signature(self.predictor.predict).parameters
        self.K, self.it = K, iter(frames)

    def __call__(self, f: int) -> np.ndarray:
        for i, rgb in self.it:
            if i == f:
                return self.predictor.predict(rgb, K=self.K) if self.takes_k else self.predictor.predict(rgb)
        raise UsageError(f"--boxes: frame {f + 1} is past the end of the input")


def _check_out(out: Path) -> None:
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise UsageError(f"--out {out}: exists and is not an empty folder")


def run_localize(args: argparse.Namespace) -> int:
    """Run ``localize``; prints the ground fit (and errors with ``--truth``); returns 0."""
    from synthgen.dataset.format import write_json

    from training.eval.people_boxes import Estimator

    from . import outputs
    from .inputs import FrameSource, OracleDepth, intrinsics_from, read_mot, read_pose
    from .pipeline import fuse_located, ground_pose, headings, height_scale, locate_all, place, rescale

    out = Path(args.out)
    _check_out(out)
    if args.depth is not None and args.depth[0] != "oracle":
        raise UsageError(f"--depth {args.depth[0]}: the only depth source is 'oracle DIR'")
    if args.checkpoint is not None and not Path(args.checkpoint).is_file():
        raise UsageError(f"--checkpoint {args.checkpoint}: no such file")
    if not abs(args.surface_offset) < 2.0:
        raise UsageError(f"--surface-offset {args.surface_offset}: must be a number of metres, |offset| < 2")
    if args.fuse_heights and args.scale != "heights":
        raise UsageError("--fuse-heights: needs --scale heights (the map and the heights must share a scale)")
    if not 1.0 <= args.person_height <= 2.3:
        raise UsageError(f"--person-height {args.person_height}: must be 1.0-2.3 metres")
    boxes = read_mot(args.boxes, args.min_conf)
    frames = FrameSource(args.input)
    width, height = frames.size
    K = intrinsics_from(width, height, args.hfov, args.K)
    dist = _dist(args.dist)
    pose = read_pose(args.pose) if args.pose else None
    truth = None
    if args.truth is not None:
        from synthgen.dataset.people_v1 import load_people

        truth = load_people(args.truth)
    fps = _fps(args)
    if args.depth is not None:
        oracle = OracleDepth(args.depth[1])
        depth_of = lambda f: oracle.depth(f, (height, width))  # noqa: E731
    else:
        depth_of = _ModelDepth(frames, args.checkpoint, args.device, K)
    located = locate_all(boxes, depth_of, K, dist, Estimator(offset_m=args.surface_offset), not args.no_progress)
    T, fit = ground_pose(located, pose)
    if args.scale == "heights":
        scale, used = height_scale(located, K, dist, T, height, args.person_height)
        located = rescale(located, scale)
        T, fit = ground_pose(located, pose)
        fit["depth_scale"] = {"source": "heights", "scale": scale, "boxes": used, "person_height_m": args.person_height}
        print(f"depth scale from people's heights: x{scale:.3f} ({used} whole boxes, {args.person_height:g} m)")
        if args.fuse_heights:
            located, moved = fuse_located(located, K, dist, T, args.person_height)
            fit["depth_scale"]["fused_boxes"] = moved
            print(f"--fuse-heights: {moved} of {len(located)} boxes at their height depth")
    rows = place(located, T)
    heads = headings(rows, fps)
    out.mkdir(parents=True, exist_ok=True)
    written = outputs.write_tracks(out, rows)
    write_json(out / "scene.json", outputs.scene_record(rows, heads, T, fit, fps, K))
    title = f"{len({r['id'] for r in rows if r['id'] >= 0})} tracks, camera {fit['camera_height_m']:.1f} m"
    half_fov = float(np.arctan(width / 2.0 / K[0, 0]))
    written += [out / "scene.json", outputs.write_map_png(out / "map.png", rows, T, title, half_fov),
                outputs.write_map_gif(out / "map.gif", rows, T, fps, not args.no_progress, half_fov=half_fov)]
    print(f"{len(rows)} of {len(boxes)} boxes placed; ground: {fit['source']}, camera height "
          f"{fit['camera_height_m']:.2f} m, tilt {fit['pitch_deg']:.1f} deg down"
          + (f", roll {fit['roll_deg']:.1f} deg ({fit['inliers']}/{fit['foot_points']} foot points inliers)"
             if fit["source"] == "ransac" else ""))
    if truth is not None:
        from .check import compare

        errors = compare(rows, T, fit, truth)
        write_json(out / "errors.json", errors)
        written.append(out / "errors.json")
        print("errors vs truth: " + json.dumps({k: round(v, 3) if isinstance(v, float) else v
                                                for k, v in errors.items()}))
    for p in written:
        print(f"wrote {p}")
    return 0
