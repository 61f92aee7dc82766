"""What the world gave a dataset: sky, ROI and far field, depth, preset and weather mix.

The statistics behind issue #13's targets, streamed one frame at a time by
``synthgen inspect`` (:mod:`synthgen.tools.inspect`), which also writes
:func:`world_figure` as ``world.png`` and :meth:`WorldStats.to_dict` as ``world.json``.

Per frame it counts three disjoint pixel classes, which sum to the frame:

* **sky**: non-finite depth (the ``sky`` pass; semantic class 0);
* **ROI**: the stored ``roi`` mask (finite depth ``<= roi_max_depth``);
* **beyond the ROI**: finite depth ``> roi_max_depth`` (the far field).

and it keeps the share of frames with at least :data:`FRAME_SHARE_THRESHOLD` (1 %)
of their pixels sky, and with at least 1 % finite beyond the ROI (issue #13 asks for
>= 40 % and >= 20 % of frames: :data:`TARGETS`), a log histogram of finite depth
(bins 1.7 % wide) for the percentiles, and the preset mix (``meta["scene"]``, the
preset's name) and weather mix (``meta["weather"]["kind"]``; absent weather is clear,
as in datasets rendered before weather existed), in frames.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from synthgen.tools.depth_histogram import add_depths, depth_percentiles, empty_counts, per_decade, plot_limits

#: Depth percentiles reported.
WORLD_PERCENTILES = (5, 25, 50, 75, 95)
#: A frame "has" sky / far field when at least this fraction of its pixels is.
FRAME_SHARE_THRESHOLD = 0.01
#: Issue #13's targets: shares of frames with >= 1 % sky and with >= 1 % finite beyond the ROI.
TARGETS = {"sky": 0.40, "beyond_roi": 0.20}


def frame_preset(meta: dict[str, Any]) -> str:
    """The preset a frame was drawn from.

    Parameters
    ----------
    meta : dict
        A frame's metadata.

    Returns
    -------
    str
        ``meta["scene"]`` (the preset's name, as the renderer writes it), else ``meta["preset"]``
        (a name, or a table with a ``name``), else ``"?"``.
    """
    for value in (meta.get("scene"), meta.get("preset")):
        if isinstance(value, dict):
            value = value.get("name")
        if isinstance(value, str) and value:
            return value
    return "?"


def frame_weather(meta: dict[str, Any]) -> str:
    """The weather kind of a frame.

    Parameters
    ----------
    meta : dict
        A frame's metadata.

    Returns
    -------
    str
        ``meta["weather"]["kind"]`` (or ``meta["weather"]`` when it is a string); ``"clear"`` when
        absent, as in datasets rendered before ``--weather`` existed.
    """
    weather = meta.get("weather")
    if isinstance(weather, dict):
        return str(weather.get("kind") or "clear")
    return str(weather) if isinstance(weather, str) and weather else "clear"


@dataclass
class WorldStats:
    """Streaming world statistics of a dataset (see the module docstring).

    Attributes
    ----------
    roi_max_depth : float
        Metres (``dataset.json``).
    frames, pixels : int
        Frames and pixels added.
    sky, roi, beyond_roi : int
        Pixels that are sky, in the ROI mask, and finite beyond ``roi_max_depth``.
    frames_with_sky, frames_with_beyond : int
        Frames with at least :data:`FRAME_SHARE_THRESHOLD` of their pixels sky / beyond the ROI.
    counts : (800,) int64
        Finite-depth histogram (:mod:`synthgen.tools.depth_histogram`).
    sky_per_frame, beyond_per_frame : list of float
        Each frame's sky and beyond-ROI fraction, in the order added.
    presets, weather : dict of str to int
        Frames per preset name and per weather kind.
    """

    roi_max_depth: float
    frames: int = 0
    pixels: int = 0
    sky: int = 0
    roi: int = 0
    beyond_roi: int = 0
    frames_with_sky: int = 0
    frames_with_beyond: int = 0
    counts: np.ndarray = field(default_factory=empty_counts)
    sky_per_frame: list[float] = field(default_factory=list)
    beyond_per_frame: list[float] = field(default_factory=list)
    presets: dict[str, int] = field(default_factory=dict)
    weather: dict[str, int] = field(default_factory=dict)

    def add(self, depth: np.ndarray, roi: np.ndarray | None, meta: dict[str, Any]) -> None:
        """Count one frame.

        Parameters
        ----------
        depth : (H, W) float32
            Planar depth in metres, non-finite for sky.
        roi : (H, W) uint8, optional
            The stored ROI mask (non-zero = in the ROI); None counts finite depth
            ``<= roi_max_depth`` instead (what the mask is by the format).
        meta : dict
            The frame's metadata (``scene``, ``weather``).
        """
        depth = np.asarray(depth)
        finite_mask = np.isfinite(depth)
        finite = depth[finite_mask]
        n = depth.size
        sky = n - finite.size
        beyond = int(np.count_nonzero(finite > self.roi_max_depth))
        in_roi = finite.size - beyond if roi is None else int(np.count_nonzero(roi))
        self.frames += 1
        self.pixels += n
        self.sky += sky
        self.roi += in_roi
        self.beyond_roi += beyond
        sky_f, beyond_f = sky / max(n, 1), beyond / max(n, 1)
        self.sky_per_frame.append(sky_f)
        self.beyond_per_frame.append(beyond_f)
        self.frames_with_sky += sky_f >= FRAME_SHARE_THRESHOLD
        self.frames_with_beyond += beyond_f >= FRAME_SHARE_THRESHOLD
        add_depths(self.counts, finite)
        preset, weather = frame_preset(meta), frame_weather(meta)
        self.presets[preset] = self.presets.get(preset, 0) + 1
        self.weather[weather] = self.weather.get(weather, 0) + 1

    def fraction(self, name: str) -> float:
        """Share of all pixels that are ``"sky"``, ``"roi"`` or ``"beyond_roi"`` (nan without frames)."""
        return getattr(self, name) / self.pixels if self.pixels else float("nan")

    def frame_share(self, name: str) -> float:
        """Share of frames with >= 1 % ``"sky"`` or ``"beyond_roi"`` pixels (nan without frames)."""
        count = {"sky": self.frames_with_sky, "beyond_roi": self.frames_with_beyond}[name]
        return count / self.frames if self.frames else float("nan")

    def percentiles(self, qs=WORLD_PERCENTILES) -> dict[int, float]:
        """Percentiles ``qs`` of the finite depth, metres (log-interpolated in a bin; nan when none)."""
        return depth_percentiles(self.counts, qs)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: fractions (0..1), frame shares against :data:`TARGETS`, percentiles (m), mixes.

        Undefined numbers (no frames, no finite depth) are None.
        """
        def num(v: float) -> float | None:
            return float(v) if np.isfinite(v) else None

        return {
            "frames": self.frames,
            "pixels": self.pixels,
            "roi_max_depth": self.roi_max_depth,
            "fractions": {k: num(self.fraction(k)) for k in ("sky", "roi", "beyond_roi")},
            "frame_shares": {k: {"share": num(self.frame_share(k)), "frames": c, "target": TARGETS[k]}
                             for k, c in (("sky", self.frames_with_sky), ("beyond_roi", self.frames_with_beyond))},
            "frame_share_threshold": FRAME_SHARE_THRESHOLD,
            "depth_percentiles_m": {f"p{q}": num(v) for q, v in self.percentiles().items()},
            "presets": dict(self.presets),
            "weather": dict(self.weather),
        }

    def table_rows(self) -> list[tuple[str, str]]:
        """Rows of the ``synthgen inspect`` summary table."""
        if not self.frames:
            return []
        roi = self.roi_max_depth

        def share(name: str) -> str:
            got, target = self.frame_share(name), TARGETS[name]
            count = self.frames_with_sky if name == "sky" else self.frames_with_beyond
            what = "sky" if name == "sky" else f"finite depth > {roi:g} m"
            return (f"{100 * got:.1f}% of frames ({count}/{self.frames}) have >= 1% {what} "
                    f"(issue #13 target >= {100 * target:.0f}%)")

        def mix(counts: dict[str, int]) -> str:
            return ", ".join(f"{k} {v} ({100 * v / self.frames:.0f}%)"
                             for k, v in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))

        # the depth percentiles are the table's "depth (finite)" row (p1..p99, the same histogram bins)
        return [
            ("world pixels", f"sky {100 * self.fraction('sky'):.2f}%, ROI {100 * self.fraction('roi'):.2f}%, "
                              f"finite beyond {roi:g} m {100 * self.fraction('beyond_roi'):.2f}%"),
            ("  sky frames", share("sky")),
            ("  far frames", share("beyond_roi")),
            ("  presets", mix(self.presets)),
            ("  weather", mix(self.weather)),
        ]


# --------------------------------------------------------------------------- the picture

def world_figure(stats: WorldStats):
    """``world.png``: the finite-depth distribution (log depth, ROI limit marked), the per-frame
    sky and beyond-ROI fractions against the 1 % threshold, and bars of the preset and weather mix.

    Returns
    -------
    matplotlib.figure.Figure
        A 14 x 4.2 inch figure at 100 dpi (with an Agg canvas).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(14, 4.2), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    ax, fx, px, wx = fig.subplots(1, 4, gridspec_kw={"width_ratios": [2.4, 1.6, 1.1, 1.1]})
    roi = stats.roi_max_depth
    # depth: fraction of all pixels per decade, 16 bins per decade
    edges, density = per_decade(stats.counts, stats.pixels)
    near = edges[:-1] < roi
    ax.stairs(np.where(near, density, 0), edges, fill=True, color="#5b9bd5", alpha=0.8,
              label=f"ROI (<= {roi:g} m) {100 * stats.fraction('roi'):.1f}% of pixels")
    ax.stairs(np.where(near, 0, density), edges, fill=True, color="#f4a259", alpha=0.9,
              label=f"beyond {roi:g} m {100 * stats.fraction('beyond_roi'):.1f}%")
    ax.plot([], [], " ", label=f"sky (no depth) {100 * stats.fraction('sky'):.1f}%")
    ax.axvline(roi, color="crimson", ls="--", lw=1.4)
    ax.text(roi * 1.08, 0.5, f"roi_max_depth = {roi:g} m", transform=ax.get_xaxis_transform(), color="crimson",
            va="center", ha="left", rotation=90, fontsize=9)
    pct = stats.percentiles()
    for q, v in pct.items():
        if np.isfinite(v):
            ax.axvline(v, color="#333", lw=0.8, ls=":")
            ax.text(v, 0.98, f"p{q}", transform=ax.get_xaxis_transform(), fontsize=7, ha="center", va="top")
    ax.set_xscale("log")
    ax.set_xlim(*plot_limits(stats.counts, roi))
    ax.set_ylim(0, None)
    ax.set_xlabel("finite depth (m, log scale)")
    ax.set_ylabel("fraction of all pixels per decade")
    ax.set_title(f"depth over {stats.frames} frames (dotted: percentiles)", fontsize=10)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8, loc="upper right", bbox_to_anchor=(1.0, 0.93))
    # per frame: the share of frames with at least x % sky / far field, against the targets at 1 %
    x = np.geomspace(0.01, 100.0, 200)
    for values, color, name, key in ((stats.sky_per_frame, "#222222", "sky", "sky"),
                                     (stats.beyond_per_frame, "#f4a259", f"> {roi:g} m", "beyond_roi")):
        v = np.asarray(values, float) * 100
        share = [(v >= t).mean() * 100 if v.size else 0.0 for t in x]
        fx.plot(x, share, color=color, lw=1.8,
                label=f"{name}: {100 * stats.frame_share(key):.0f}% of frames >= 1% "
                      f"(target {100 * TARGETS[key]:.0f}%)")
        fx.plot([100 * FRAME_SHARE_THRESHOLD], [100 * TARGETS[key]], marker="_", ms=14, mew=2.5, color=color)
    fx.axvline(100 * FRAME_SHARE_THRESHOLD, color="crimson", ls="--", lw=1.2)
    fx.set_xscale("log")
    fx.set_xlim(x[0], x[-1])
    fx.set_ylim(0, 105)
    fx.set_xlabel("x: % of a frame's pixels (log)")
    fx.set_ylabel("% of frames with at least x")
    fx.set_title("sky and far field per frame (bars: targets)", fontsize=10)
    fx.grid(True, which="both", alpha=0.25)
    fx.legend(fontsize=7.5, loc="upper right")
    for axis, counts_, title, color in ((px, stats.presets, "preset mix", "#70ad47"),
                                        (wx, stats.weather, "weather mix", "#8e5bc2")):
        items = sorted(counts_.items(), key=lambda kv: (-kv[1], kv[0]))
        y = np.arange(len(items))
        shares = np.array([100 * c / max(stats.frames, 1) for _, c in items])
        axis.barh(y, shares, color=color)
        for i, (_, c) in enumerate(items):
            axis.text(shares[i] + 1, y[i], f"{c} ({shares[i]:.0f}%)", va="center", fontsize=8)
        axis.set_yticks(y, [name for name, _ in items], fontsize=8)
        axis.set_ylim(max(len(items), 4) - 0.5, -0.5)
        axis.set_xlim(0, 125)
        axis.set_xlabel("% of frames")
        axis.set_title(title, fontsize=10)
        axis.grid(True, axis="x", alpha=0.25)
    return fig
