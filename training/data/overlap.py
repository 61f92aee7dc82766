"""The train/test leak check: no NYU labeled frame in both the training and the test data."""

from __future__ import annotations

from typing import Any

from synthgen.errors import UsageError


def nyu_labeled_indices(source: Any) -> frozenset[int]:
    """0-based NYU labeled indices a source holds (its ``nyu_indices``; empty for non-NYU data)."""
    return frozenset(getattr(source, "nyu_indices", frozenset()))


def check_no_overlap(train: Any, test: Any, what: str = "training") -> None:
    """:class:`UsageError` when ``train`` and ``test`` share NYU labeled frames.

    nyu2_mini holds the first 10 official NYU *test* frames (indices 0, 1, 8, ...),
    so training on it and testing on the NYU test split (labeled folder or .mat) is refused.
    """
    common = nyu_labeled_indices(train) & nyu_labeled_indices(test)
    if common:
        kinds = f"{getattr(train, 'kind', '?')} {what} data and {getattr(test, 'kind', '?')} test data"
        raise UsageError(f"{kinds} share {len(common)} NYU frame(s) (0-based {', '.join(map(str, sorted(common)[:10]))}"
                         f"{', ...' if len(common) > 10 else ''}): nyu2_mini is the first 10 NYU test frames; "
                         f"never train on it when testing on the NYU test split")
