"""``synthgen inspect``: pictures and statistics of a dataset.

Writes into ``OUT`` (default ``DIR/inspect``):

* ``contact_sheet.png``: sampled frames (spread over the time of day), one per row:
  RGB, depth (turbo on log depth, one scale for the sheet, sky black), instance
  (a fixed random colour per id), semantic (fixed palette, legend below) and the
  ROI overlay (outside the ROI tinted orange, sky blue, people boxes green);
* ``depth_histogram.png``: the distribution of finite depth per period
  (day / twilight / night from the manifest), log depth axis, a line at
  ``roi_max_depth``, and per period the share of sky / beyond-ROI / in-ROI pixels;
* ``people.png``: people per frame, the visible fraction (``visible_fraction``
  of the people entries, else visible pixels) and box heights of visible people;
* ``camera_effects.png`` (``--camera cctv`` datasets only): for a few sequences,
  frame 0 as the pinhole camera saw it (``pinhole_preview/000000.png``, the
  centre of the wider render the lens is resampled from, i.e. the view of
  ``--camera clean``), the stored CCTV frame, and its instance pass, with the
  sampled effects written under each row;
* ``world.png`` and ``world.json``: what the world gave (:mod:`synthgen.tools.world_stats`):
  sky / ROI / beyond-ROI fractions, the share of frames with >= 1 % sky and with
  >= 1 % finite depth beyond ``roi_max_depth``, depth percentiles, and the preset
  and weather mix;
* ``cameras.png``: one camera per sequence (:mod:`synthgen.tools.camera_stats`): histograms of
  the horizontal field of view, the camera height and the pitch, by mount, and the number
  of views and distinct scene builds (``--views``);

and returns the numbers for the summary table (:meth:`InspectResult.table`).

Statistics stream over the frames (depth, roi and meta only, one frame at a time);
depth percentiles come from a fine log histogram (bins 1.7 % wide).
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from synthgen.tools import colorize
from synthgen.tools.depth_histogram import add_depths, depth_percentiles, empty_counts, per_decade, plot_limits
from synthgen.tools.camera_stats import CameraStats, camera_figure
from synthgen.tools.world_stats import WorldStats, world_figure
from synthgen.dataset import format as fmt
from synthgen.dataset import Dataset, Frame, open_dataset

PERIODS = ("day", "twilight", "night")
PERIOD_COLORS = {"day": "#e8a33c", "twilight": "#8e5bc2", "night": "#1f3b73", "other": "#777777"}
PERCENTILES = (1, 5, 25, 50, 75, 95, 99)


@dataclass
class DepthStats:
    """Streaming depth statistics of one period (histogram: :mod:`synthgen.tools.depth_histogram`)."""

    counts: np.ndarray = field(default_factory=empty_counts)
    pixels: int = 0
    sky: int = 0
    beyond_roi: int = 0
    frames: int = 0

    def add(self, depth: np.ndarray, roi_max_depth: float) -> None:
        finite = depth[np.isfinite(depth)]
        self.pixels += depth.size
        self.sky += depth.size - finite.size
        self.beyond_roi += int(np.count_nonzero(finite > roi_max_depth))
        add_depths(self.counts, finite)
        self.frames += 1

    def merge(self, other: "DepthStats") -> None:
        self.counts += other.counts
        self.pixels += other.pixels
        self.sky += other.sky
        self.beyond_roi += other.beyond_roi
        self.frames += other.frames

    @property
    def finite(self) -> int:
        return self.pixels - self.sky

    def percentiles(self, qs=PERCENTILES) -> dict[int, float]:
        """Depth percentiles of the finite pixels (log-interpolated within a bin)."""
        return depth_percentiles(self.counts, qs)


@dataclass
class InspectResult:
    """What :func:`inspect_dataset` found and wrote."""

    root: Path
    out: Path
    files: list[Path]
    frames: int
    frames_with_stats: int
    sequences: int
    resolution: tuple[int, int] | None
    periods: dict[str, int]
    roi_max_depth: float
    depth: dict[str, DepthStats]
    people_per_frame: np.ndarray
    visible_per_frame: np.ndarray
    visible_measure: str
    visible_values: np.ndarray
    box_heights: np.ndarray
    world: WorldStats | None = None
    cameras: CameraStats | None = None

    @property
    def all_depth(self) -> DepthStats:
        total = DepthStats()
        for s in self.depth.values():
            total.merge(s)
        return total

    def table(self) -> str:
        """The summary table (plain text)."""
        d = self.all_depth
        pct = d.percentiles()
        res = f"{self.resolution[0]}x{self.resolution[1]}" if self.resolution else "?"
        rows = [
            ("dataset", str(self.root)),
            ("frames", f"{self.frames} in {self.sequences} sequences"
                       + (f" (statistics on {self.frames_with_stats})" if self.frames_with_stats != self.frames else "")),
            ("resolution", res),
            ("periods", ", ".join(f"{p} {n}" for p, n in self.periods.items()) or "-"),
        ]
        if self.people_per_frame.size:
            rows.append(("people/frame", f"{self.people_per_frame.mean():.1f} in the scene, "
                                         f"{self.visible_per_frame.mean():.1f} visible "
                                         f"(min {self.visible_per_frame.min()}, max {self.visible_per_frame.max()})"))
        if self.visible_values.size:
            unit = "" if self.visible_measure == "visible_fraction" else " px"
            med = np.median(self.visible_values)
            rows.append((self.visible_measure, f"median {med:.3g}{unit} over {self.visible_values.size} visible people"))
        if self.box_heights.size:
            rows.append(("box height", f"median {np.median(self.box_heights):.0f} px "
                                       f"(p5 {np.percentile(self.box_heights, 5):.0f}, "
                                       f"p95 {np.percentile(self.box_heights, 95):.0f})"))
        rows.append(("depth (finite)", "  ".join(f"p{q} {v:.3g} m" for q, v in pct.items())))
        for name, s in self.depth.items():
            if s.pixels:
                rows.append((f"  {name}", f"sky {100 * s.sky / s.pixels:.1f}%, beyond ROI "
                                          f"{100 * s.beyond_roi / s.pixels:.1f}%, median depth "
                                          f"{s.percentiles((50,))[50]:.3g} m ({s.frames} frames)"))
        if d.pixels:
            rows.append(("sky fraction", f"{100 * d.sky / d.pixels:.2f}% of pixels"))
            rows.append((f"ROI <= {self.roi_max_depth:g} m",
                         f"{100 * (d.finite - d.beyond_roi) / d.pixels:.2f}% of pixels, "
                         f"{100 * (d.finite - d.beyond_roi) / max(d.finite, 1):.2f}% of finite depth"))
        if self.world is not None:
            rows.extend(self.world.table_rows())
        if self.cameras is not None:
            rows.extend(self.cameras.table_rows())
        width = max(len(k) for k, _ in rows)
        return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


# --------------------------------------------------------------------------- main entry

def inspect_dataset(path: str | os.PathLike, out: str | os.PathLike | None = None, samples: int = 8,
                    max_frames: int | None = None, progress: bool = False,
                    tile_width: int | None = None) -> InspectResult:
    """Write the inspection pictures of the dataset at ``path`` into ``out`` and return the statistics.

    Parameters
    ----------
    samples : int
        Frames (rows) on the contact sheet.
    max_frames : int, optional
        Compute the statistics on at most this many frames, evenly spread (default: all).
    tile_width : int, optional
        Width of one contact-sheet tile (default: the frame width, brought into 240-320 px).
    """
    from tqdm import tqdm

    ds = open_dataset(path)
    frames = ds.frames()
    if not frames:
        raise fmt.FormatError(f"{ds.root}: the manifest lists no completed frames")
    out = Path(out) if out is not None else ds.root / "inspect"
    out.mkdir(parents=True, exist_ok=True)
    entries = {fmt.frame_key(int(e["sequence"]), int(e["frame"])): e for e in ds.entries}
    periods: dict[str, int] = {}
    for e in entries.values():
        p = e.get("period", "other")
        periods[p] = periods.get(p, 0) + 1
    periods = dict(sorted(periods.items(), key=lambda kv: (PERIODS + (kv[0],)).index(kv[0])))

    stat_frames = frames if max_frames is None or max_frames >= len(frames) else \
        [frames[i] for i in np.unique(np.linspace(0, len(frames) - 1, max_frames).round().astype(int))]
    depth_stats: dict[str, DepthStats] = {}
    world = WorldStats(ds.roi_max_depth)
    people, visible, vis_fraction, vis_pixels, box_h = [], [], [], [], []
    has_fraction = False
    resolution = None
    res_cfg = (ds.header.get("config") or {}).get("resolution")
    if isinstance(res_cfg, (list, tuple)) and len(res_cfg) == 2:
        resolution = (int(res_cfg[0]), int(res_cfg[1]))
    for frame in tqdm(stat_frames, unit="frame", desc="inspecting", disable=not progress, dynamic_ncols=True):
        meta = frame.meta
        period = entries.get(frame.key, {}).get("period") or meta.get("period") or "other"
        depth_stats.setdefault(period, DepthStats()).add(frame.depth, ds.roi_max_depth)
        world.add(frame.depth, frame.roi, meta)
        if resolution is None:
            resolution = (int(meta["width"]), int(meta["height"]))
        ppl = meta.get("people", [])
        people.append(len(ppl))
        vis = [p for p in ppl if p.get("bbox") is not None]
        visible.append(len(vis))
        for p in vis:
            vis_pixels.append(int(p.get("visible_pixels", 0)))
            if p.get("visible_fraction") is not None:
                has_fraction = True
                vis_fraction.append(float(p["visible_fraction"]))
            box_h.append(int(p["bbox"][3]) - int(p["bbox"][1]))
        frame.release()
    depth_stats = dict(sorted(depth_stats.items(), key=lambda kv: (PERIODS + (kv[0],)).index(kv[0])))
    measure = "visible_fraction" if has_fraction else "visible_pixels"
    result = InspectResult(
        root=ds.root, out=out, files=[], frames=len(frames), frames_with_stats=len(stat_frames),
        sequences=len(ds.sequences), resolution=resolution, periods=periods, roi_max_depth=ds.roi_max_depth,
        depth=depth_stats, people_per_frame=np.asarray(people, int), visible_per_frame=np.asarray(visible, int),
        visible_measure=measure, visible_values=np.asarray(vis_fraction if has_fraction else vis_pixels, float),
        box_heights=np.asarray(box_h, int), world=world, cameras=sequence_cameras(frames))

    sample_frames = pick_samples(ds, frames, samples)
    pct = result.all_depth.percentiles((1, 99))
    vmin, vmax = (pct[1], pct[99]) if np.isfinite(pct[1]) else (1.0, 100.0)
    vmin, vmax = max(vmin, 0.1), max(vmax, vmin * 1.5)
    sheet = contact_sheet(ds, sample_frames, entries, vmin, vmax, tile_width)
    fmt.write_png(out / "contact_sheet.png", sheet)
    result.files.append(out / "contact_sheet.png")
    _save(depth_histogram_figure(result), out / "depth_histogram.png")
    result.files.append(out / "depth_histogram.png")
    _save(people_figure(result), out / "people.png")
    result.files.append(out / "people.png")
    _save(world_figure(world), out / "world.png")
    fmt.write_json(out / "world.json", world.to_dict())
    result.files.extend([out / "world.png", out / "world.json"])
    _save(camera_figure(result.cameras), out / "cameras.png")
    result.files.append(out / "cameras.png")
    if (ds.header.get("config") or {}).get("camera") == "cctv":
        sheet = camera_effects_sheet(ds, frames, min(samples, 4), tile_width)
        if sheet is not None:
            fmt.write_png(out / "camera_effects.png", sheet)
            result.files.append(out / "camera_effects.png")
    return result


def sequence_cameras(frames: list[Frame]) -> CameraStats:
    """The camera of every sequence (its first listed frame's metadata; the camera is static).

    Read without the people (:func:`synthgen.dataset.format.read_frame_origin`): seconds for
    10,000 views instead of minutes, and nothing cached.
    """
    stats, seen = CameraStats(), set()
    for frame in sorted(frames, key=lambda f: (f.sequence, f.index)):
        if frame.sequence not in seen:
            seen.add(frame.sequence)
            origin = fmt.read_frame_origin(frame.path("meta"))
            stats.add({"sequence": frame.sequence, **{k: v for k, v in origin.items() if v is not None}})
    return stats


def camera_effects_sheet(ds: Dataset, frames: list[Frame], rows: int = 4,
                         tile_width: int | None = None) -> np.ndarray | None:
    """Clean (pinhole) beside CCTV for the first frame of up to ``rows`` sequences (RGB), or None
    when no sequence has a pinhole preview."""
    import cv2

    firsts = [f for f in frames if f.index == 0 and fmt.pinhole_preview_path(ds.root, f.sequence, 0).exists()]
    if not firsts:
        return None
    picks = [firsts[i] for i in np.unique(np.linspace(0, len(firsts) - 1, rows).round().astype(int))]
    meta0 = picks[0].meta
    tw, th = _tile_size(int(meta0["width"]), int(meta0["height"]), tile_width)
    gap, cols = 4, 3
    width = cols * tw + (cols + 1) * gap
    font = cv2.FONT_HERSHEY_SIMPLEX
    title = np.full((26, width, 3), 255, np.uint8)
    for c, text in enumerate(("pinhole (the clean camera's view)", "cctv: as stored", "cctv: instance pass")):
        cv2.putText(title, text, (gap + c * (tw + gap), 18), font, 0.42, (0, 0, 0), 1, cv2.LINE_AA)
    parts = [title]
    for frame in picks:
        meta = frame.meta
        fx = meta.get("camera_effects") or {}
        clean = fmt.read_png(fmt.pinhole_preview_path(ds.root, frame.sequence, 0), "uint8")
        tiles = [_resize(clean, (tw, th), labels=False), _resize(frame.rgb, (tw, th), labels=False),
                 _resize(colorize.colorize_instance(frame.instance), (tw, th), labels=True)]
        tiles[0] = colorize.label(tiles[0], f"{frame.key} {_hours(meta.get('time_of_day'))} {meta.get('period', '')}",
                                  scale=0.36)
        row = np.full((th + gap, width, 3), 255, np.uint8)
        for c, t in enumerate(tiles):
            row[:th, gap + c * (tw + gap):gap + c * (tw + gap) + tw] = t
        parts.append(row)
        parts.append(_effects_caption(fx, width, gap))
        frame.release()
    return np.ascontiguousarray(np.concatenate(parts, axis=0))


def _effects_caption(fx: dict[str, Any], width: int, gap: int) -> np.ndarray:
    """One line of text: the main sampled effects of a frame's ``camera_effects``."""
    import cv2

    lens, comp = fx.get("lens") or {}, fx.get("compression") or {}
    state = fx.get("frame") or {}
    codec = (f"H.264 qp {comp.get('qp')}" if comp.get("codec") == "h264" else f"JPEG q{comp.get('quality')}")
    stream = (fx.get("resample") or {}).get("stream_size") or ["?", "?"]
    text = (f"barrel {100 * float(lens.get('barrel', 0.0)):.1f}%  k1 {float((lens.get('dist') or [0])[0]):+.3f}  "
            f"vignetting {100 * float(fx.get('vignetting', 0.0)):.0f}%  "
            f"sensor gain {float((state.get('sensor') or {}).get('gain', 0.0)):.1f}  "
            f"{codec} at {stream[0]}x{stream[1]}")
    strip = np.full((20, width, 3), 255, np.uint8)
    cv2.putText(strip, text, (gap, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.38, (40, 40, 40), 1, cv2.LINE_AA)
    return strip


def pick_samples(ds: Dataset, frames: list[Frame], samples: int) -> list[Frame]:
    """``samples`` frames evenly spread over the time of day (then sequence, frame)."""
    entries = {fmt.frame_key(int(e["sequence"]), int(e["frame"])): e for e in ds.entries}
    ordered = sorted(frames, key=lambda f: (float(entries.get(f.key, {}).get("time_of_day", 0.0)),
                                            f.sequence, f.index))
    if samples >= len(ordered):
        return ordered
    idx = np.unique(np.linspace(0, len(ordered) - 1, samples).round().astype(int))
    return [ordered[i] for i in idx]


def _save(fig, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi)
    fmt.write_bytes(path, buf.getvalue())


def _hours(t: float | None) -> str:
    if t is None:
        return "?"
    minutes = int(round(float(t) * 60)) % (24 * 60)
    return f"{minutes // 60:02d}:{minutes % 60:02d}"


# --------------------------------------------------------------------------- contact sheet

def _tile_size(width: int, height: int, tile_width: int | None) -> tuple[int, int]:
    if tile_width is None:
        tile_width = width
        while tile_width < 240:
            tile_width *= 2
        tile_width = min(tile_width, 320)
    return int(tile_width), max(1, int(round(height * tile_width / width)))


def _resize(image: np.ndarray, size: tuple[int, int], labels: bool) -> np.ndarray:
    import cv2

    if image.shape[1] == size[0] and image.shape[0] == size[1]:
        return image
    shrink = size[0] < image.shape[1]
    interp = cv2.INTER_NEAREST if labels or not shrink else cv2.INTER_AREA
    return cv2.resize(image, size, interpolation=interp)


def frame_tiles(frame: Frame, vmin: float, vmax: float, size: tuple[int, int]) -> list[np.ndarray]:
    """The five RGB tiles of one contact-sheet row."""
    meta = frame.meta
    sx, sy = size[0] / meta["width"], size[1] / meta["height"]
    boxes = [[b[0] * sx, b[1] * sy, b[2] * sx, b[3] * sy] for b in
             (p["bbox"] for p in meta.get("people", []) if p.get("bbox") is not None)]
    rgb = _resize(frame.rgb, size, labels=False)
    tiles = [
        rgb,
        _resize(colorize.colorize_depth(frame.depth, vmin, vmax), size, labels=True),
        _resize(colorize.colorize_instance(frame.instance), size, labels=True),
        _resize(colorize.colorize_semantic(frame.semantic), size, labels=True),
        colorize.roi_overlay(rgb, _resize(frame.roi, size, labels=True), _resize(frame.sky, size, labels=True),
                             [[int(round(v)) for v in b] for b in boxes]),
    ]
    frame.release()
    return tiles


def contact_sheet(ds: Dataset, frames: list[Frame], entries: dict[str, dict[str, Any]], vmin: float,
                  vmax: float, tile_width: int | None = None) -> np.ndarray:
    """The contact sheet (RGB) of ``frames`` with titles, row labels and legends."""
    import cv2

    meta0 = frames[0].meta
    size = _tile_size(int(meta0["width"]), int(meta0["height"]), tile_width)
    tw, th = size
    gap, cols = 4, 5
    width = cols * tw + (cols + 1) * gap
    font = cv2.FONT_HERSHEY_SIMPLEX

    def text_strip(texts: list[str], height: int, scale: float = 0.5, bold: int = 1) -> np.ndarray:
        strip = np.full((height, width, 3), 255, np.uint8)
        for c, t in enumerate(texts):
            (w, _), _ = cv2.getTextSize(t, font, scale, bold)
            x = gap + c * (tw + gap) + max(0, (tw - w) // 2)
            cv2.putText(strip, t, (x, height - 7), font, scale, (20, 20, 20), bold, cv2.LINE_AA)
        return strip

    res = f"{meta0['width']}x{meta0['height']}"
    title = np.full((30, width, 3), 255, np.uint8)
    cv2.putText(title, f"{ds.root.name}: {len(ds)} frames, {len(ds.sequences)} sequences, {res}; "
                       f"{len(frames)} samples by time of day", (gap, 21), font, 0.55, (0, 0, 0), 1, cv2.LINE_AA)
    roi_txt = f"ROI <= {ds.roi_max_depth:g} m + boxes"
    headers = text_strip(["RGB", "depth (log)", "instance", "semantic", roi_txt], 24, 0.5)
    parts = [title, headers]
    for frame in frames:
        e = entries.get(frame.key, {})
        tiles = frame_tiles(frame, vmin, vmax, size)
        scale = 0.4 if tw >= 300 else 0.36
        tiles[0] = colorize.label(tiles[0], f"{frame.key} {_hours(e.get('time_of_day'))} {e.get('period', '')}",
                                  scale=scale)
        if "visible_people" in e:
            tiles[2] = colorize.label(tiles[2], f"{e['visible_people']} visible / {e.get('people', '?')}",
                                      scale=scale)
        row = np.full((th + gap, width, 3), 255, np.uint8)
        for c, t in enumerate(tiles):
            x = gap + c * (tw + gap)
            row[:th, x:x + tw] = t
        parts.append(row)
    # footer: depth colour bar under the depth column, ROI swatches under the ROI column, semantic legend
    footer = np.full((34, width, 3), 255, np.uint8)
    bar = colorize.depth_colorbar(tw, 30, vmin, vmax)
    x = gap + 1 * (tw + gap)
    footer[2:32, x:x + tw] = bar
    cv2.putText(footer, "sky = black", (gap, 20), font, 0.4, (20, 20, 20), 1, cv2.LINE_AA)
    x = gap + 4 * (tw + gap)
    for i, (color, name) in enumerate((((255, 120, 0), f"> {ds.roi_max_depth:g} m"), ((40, 90, 255), "sky"),
                                       ((0, 255, 0), "person box"))):
        xx = x + i * (tw // 3)
        cv2.rectangle(footer, (xx, 8), (xx + 12, 20), color, -1)
        cv2.putText(footer, name, (xx + 16, 19), font, 0.36, (20, 20, 20), 1, cv2.LINE_AA)
    parts.append(footer)
    parts.append(colorize.semantic_legend(width, ds.class_map, height=22))
    sheet = np.concatenate(parts, axis=0)
    return np.ascontiguousarray(sheet)


# --------------------------------------------------------------------------- figures

def _figure(width: float, height: float, ncols: int, width_ratios=None):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, ncols, gridspec_kw={"width_ratios": width_ratios} if width_ratios else None)
    return fig, np.atleast_1d(axes)


def depth_histogram_figure(result: InspectResult):
    """Finite-depth distribution per period (log x), ROI line, and sky / beyond-ROI / in-ROI shares."""
    fig, (ax, bx) = _figure(11, 4.4, 2, width_ratios=[3, 1.2])
    roi = result.roi_max_depth
    shown = [name for name, s in result.depth.items() if s.pixels]
    for name in shown:
        s = result.depth[name]
        edges, density = per_decade(s.counts, s.pixels)
        in_roi = 100 * (s.finite - s.beyond_roi) / max(s.finite, 1)
        ax.stairs(density, edges, color=PERIOD_COLORS.get(name, "#777"), lw=1.8,
                  label=f"{name} ({s.frames} frames; {in_roi:.1f}% of finite depth <= {roi:g} m)")
    ax.axvline(roi, color="crimson", ls="--", lw=1.4)
    ax.text(roi * 1.08, 0.5, f"roi_max_depth = {roi:g} m", transform=ax.get_xaxis_transform(), color="crimson",
            va="center", ha="left", rotation=90, fontsize=9)
    ax.set_xscale("log")
    ax.set_xlim(*plot_limits(result.all_depth.counts, roi))
    ax.set_ylim(0, None)
    ax.set_xlabel("depth (m, log scale)")
    ax.set_ylabel("fraction of the period's pixels per decade")
    ax.set_title("finite depth by time-of-day period (sky excluded; its share is on the right)", fontsize=10)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8, loc="upper right", title="period", title_fontsize=8)
    # shares
    x = np.arange(len(shown))
    sky = np.array([100 * result.depth[n].sky / result.depth[n].pixels for n in shown])
    beyond = np.array([100 * result.depth[n].beyond_roi / result.depth[n].pixels for n in shown])
    inside = 100 - sky - beyond
    bx.bar(x, inside, color="#5b9bd5", label=f"depth <= {roi:g} m (ROI)")
    bx.bar(x, beyond, bottom=inside, color="#f4a259", label=f"depth > {roi:g} m")
    bx.bar(x, sky, bottom=inside + beyond, color="#222222", label="sky (no depth)")
    for i in range(len(shown)):
        bx.text(x[i], 101, f"sky {sky[i]:.1f}%\n>{roi:g} m {beyond[i]:.1f}%", ha="center", va="bottom", fontsize=8)
    bx.set_xticks(x, shown)
    bx.set_ylim(0, 122)
    bx.set_yticks([0, 25, 50, 75, 100])
    bx.set_ylabel("% of pixels")
    bx.set_title("pixel shares", fontsize=10)
    bx.legend(fontsize=7.5, loc="lower center", framealpha=0.9)
    return fig


def _log_count_hist(ax, values: np.ndarray, color: str) -> None:
    """Histogram of pixel counts on a log axis, with the median marked (nothing if empty)."""
    if not values.size:
        return
    v = np.maximum(values, 1)
    ax.hist(v, bins=_int_log_bins(v.max()), color=color)
    ax.set_xscale("log")
    ax.axvline(np.median(v), color="k", ls="--", lw=1, label=f"median {np.median(v):.0f} px")
    ax.legend(fontsize=8)


def _int_log_bins(top: float, n: int = 30) -> np.ndarray:
    """Log-spaced bin edges at half-integers (no empty bins between small integer values)."""
    edges = np.unique(np.round(np.geomspace(1, max(float(top), 2.0) * 1.15, n)))
    return np.concatenate([[0.5], edges + 0.5])


def people_figure(result: InspectResult):
    """People per frame, visible fraction (or visible pixels) and box heights of visible people."""
    fig, (a, b, c) = _figure(12, 3.8, 3)
    vis, tot = result.visible_per_frame, result.people_per_frame
    if vis.size:
        hi = max(int(tot.max()), 1)
        bins = np.linspace(0, hi + 1, min(40, hi + 2))
        a.hist(vis, bins=bins, color="#5b9bd5", label=f"visible (mean {vis.mean():.1f})")
        a.hist(tot, bins=bins, histtype="step", color="#333", lw=1.5, label=f"in the scene (mean {tot.mean():.1f})")
        a.legend(fontsize=8)
    a.set_xlabel("people per frame")
    a.set_ylabel("frames")
    a.set_title(f"people per frame ({vis.size} frames)", fontsize=10)
    values = result.visible_values
    if result.visible_measure == "visible_fraction":
        if values.size:
            b.hist(values, bins=np.linspace(0, 1, 21), color="#70ad47")
            b.axvline(np.median(values), color="k", ls="--", lw=1, label=f"median {np.median(values):.2f}")
            b.legend(fontsize=8)
        b.set_xlabel("visible fraction of a visible person")
    else:
        _log_count_hist(b, values, "#70ad47")
        b.set_xlabel("visible pixels of a visible person (log)")
    b.set_ylabel("people")
    b.set_title(f"{result.visible_measure} ({values.size} visible people)", fontsize=10)
    _log_count_hist(c, result.box_heights, "#ed7d31")
    c.set_xlabel("box height (px, log)")
    c.set_ylabel("people")
    c.set_title("visible box heights", fontsize=10)
    for ax in (a, b, c):
        ax.grid(True, alpha=0.25)
    return fig
