"""The one log-depth histogram of the dataset tools (inspect, world statistics).

Finite depth is counted on :data:`DEPTH_EDGES`, 800 log-spaced bins from 0.1 m to
100 km (each 1.7 % wide); percentiles are log-interpolated within a bin, and plots
merge 8 bins into one (16 per decade).
"""

from __future__ import annotations

import numpy as np

#: Log-spaced depth bin edges (metres): 800 bins, 1.7 % wide.
DEPTH_EDGES = np.geomspace(0.1, 1e5, 801)
#: Fine bins merged into one bar of a plot (16 bars per decade, about 14 % wide).
PLOT_BINS = 8


def empty_counts() -> np.ndarray:
    """(800,) int64 zeros: a histogram on :data:`DEPTH_EDGES`."""
    return np.zeros(len(DEPTH_EDGES) - 1, np.int64)


def add_depths(counts: np.ndarray, finite: np.ndarray) -> None:
    """Count finite depths (metres; clipped to the edges) into ``counts`` in place."""
    idx = np.searchsorted(DEPTH_EDGES, np.clip(finite, DEPTH_EDGES[0], DEPTH_EDGES[-1] * 0.999999),
                          side="right") - 1
    counts += np.bincount(idx, minlength=len(counts))[: len(counts)]


def depth_percentiles(counts: np.ndarray, qs) -> dict[int, float]:
    """Percentiles ``qs`` (0-100) of the counted depths, metres (log-interpolated in a bin; nan when empty)."""
    total = counts.sum()
    if total == 0:
        return {q: float("nan") for q in qs}
    cum = np.concatenate([[0], np.cumsum(counts)]) / total
    logs = np.log(DEPTH_EDGES)
    return {q: float(np.exp(np.interp(q / 100.0, cum, logs))) for q in qs}


def per_decade(counts: np.ndarray, pixels: int) -> tuple[np.ndarray, np.ndarray]:
    """The histogram in plot bars: (edges (B + 1,), share of ``pixels`` per decade (B,))."""
    k = PLOT_BINS
    merged = counts[: (len(counts) // k) * k].reshape(-1, k).sum(axis=1)
    edges = DEPTH_EDGES[::k][: len(merged) + 1]
    return edges, merged / max(pixels, 1) / np.diff(np.log10(edges))


def plot_limits(counts: np.ndarray, roi_max_depth: float) -> tuple[float, float]:
    """The depth axis of a plot, metres: the counted range with a margin, at least 0.3 m to 4x the ROI limit."""
    nz = np.flatnonzero(counts)
    if not nz.size:
        return 0.5, roi_max_depth * 4
    return max(0.3, DEPTH_EDGES[nz[0]] / 1.5), max(roi_max_depth * 4, DEPTH_EDGES[nz[-1] + 1] * 1.5)
