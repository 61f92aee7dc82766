"""The cameras of a dataset: how many views and builds, and the spread of lens, height and tilt.

``synthgen inspect`` (:mod:`synthgen.tools.inspect`) adds one camera per sequence (the
``camera`` of its first frame's metadata, which is static over the sequence) and writes
:func:`camera_figure` as ``cameras.png``: histograms of the horizontal field of view,
the camera height above the ground and the downward pitch, by mount.  The summary table
gets the number of views and of distinct builds (``meta["build"]``; a dataset rendered
before ``--views`` counts each sequence as its own build) and each quantity's range and
percentiles.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: The histograms: key, axis label, bin edges.
QUANTITIES = (
    ("hfov_deg", "horizontal field of view (deg)", np.arange(0.0, 125.0, 5.0)),
    ("height_m", "camera height (m)", np.arange(0.0, 31.0, 1.0)),
    ("pitch_deg", "pitch, down (deg)", np.arange(-10.0, 95.0, 5.0)),
)
MOUNT_COLORS = {"mast": "#3a7dc9", "corner": "#e08a2c", "pole": "#54a24b", "handheld": "#b279a2"}


@dataclass
class CameraStats:
    """One camera per sequence (view), gathered by :meth:`add`."""

    builds: set = field(default_factory=set)
    mounts: list[str] = field(default_factory=list)
    values: dict[str, list[float]] = field(default_factory=lambda: {k: [] for k, _, _ in QUANTITIES})

    def add(self, meta: dict[str, Any]) -> None:
        """Count the camera of one sequence's first frame ``meta`` (``meta["camera"]``)."""
        camera = meta.get("camera") or {}
        if not camera:
            return
        self.builds.add(int(meta.get("build", meta.get("sequence", len(self.mounts)))))
        self.mounts.append(str(camera.get("mount", "mast")))
        self.values["hfov_deg"].append(float(camera["hfov_deg"]))
        self.values["height_m"].append(float(camera["position"][2]))
        self.values["pitch_deg"].append(float(camera["pitch_deg"]))

    @property
    def views(self) -> int:
        return len(self.mounts)

    def span(self, key: str) -> tuple[float, float]:
        """(min, max) of ``key`` over the views (nan, nan without any)."""
        v = np.asarray(self.values[key], dtype=float)
        return (float(v.min()), float(v.max())) if v.size else (float("nan"), float("nan"))

    def table_rows(self) -> list[tuple[str, str]]:
        """Rows of the inspect summary table."""
        if not self.views:
            return []
        mounts = {m: self.mounts.count(m) for m in sorted(set(self.mounts))}
        rows = [("views", f"{self.views} from {len(self.builds)} builds; mounts "
                          + ", ".join(f"{m} {n}" for m, n in mounts.items()))]
        for key, label, _ in QUANTITIES:
            v = np.asarray(self.values[key], dtype=float)
            p10, p50, p90 = np.percentile(v, [10, 50, 90])
            rows.append((f"  {key}", f"{v.min():.1f}..{v.max():.1f} (p10 {p10:.1f}, median {p50:.1f}, "
                                     f"p90 {p90:.1f})"))
        return rows

    def to_dict(self) -> dict[str, Any]:
        return {"views": self.views, "builds": len(self.builds), "mounts": list(self.mounts),
                **{k: list(v) for k, v in self.values.items()}}


def camera_figure(stats: CameraStats):
    """``cameras.png``: stacked histograms (by mount) of field of view, height and pitch.

    Returns
    -------
    matplotlib.figure.Figure
        A 12 x 3.4 inch figure at 100 dpi (with an Agg canvas).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 3.4), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(QUANTITIES))
    mounts = [m for m in MOUNT_COLORS if m in stats.mounts] + sorted(set(stats.mounts) - set(MOUNT_COLORS))
    kinds = np.asarray(stats.mounts)
    for ax, (key, label, edges) in zip(axes, QUANTITIES):
        values = np.asarray(stats.values[key], dtype=float)
        data = [values[kinds == m] for m in mounts]
        if values.size:
            ax.hist(data, bins=edges, stacked=True, label=mounts,
                    color=[MOUNT_COLORS.get(m, "#888888") for m in mounts])
        ax.set_xlabel(label)
        ax.set_ylabel("views")
        lo, hi = stats.span(key)
        ax.set_title(f"{lo:.1f} .. {hi:.1f}" if values.size else "no cameras", fontsize=10)
    axes[0].legend(fontsize=8, title="mount", title_fontsize=8)
    fig.suptitle(f"{stats.views} views from {len(stats.builds)} builds", fontsize=11)
    return fig
