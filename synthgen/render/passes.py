"""``--passes``: the extra ground-truth passes a render writes besides the default ones.

``normal`` (surface normals) and ``flow`` (forward and backward optical flow with validity
masks); the files are :data:`synthgen.dataset.format.EXTRA_PASSES`.  None by default, so a
render without ``--passes`` writes what it always wrote.
"""

from __future__ import annotations

from synthgen.dataset.format import PASS_GROUPS
from synthgen.errors import UsageError

#: ``--passes`` values in their canonical order (the order ``config["passes"]`` records).
PASS_NAMES: tuple[str, ...] = tuple(PASS_GROUPS)


def parse_passes(text: str | None) -> tuple[str, ...]:
    """``"flow,normal"`` -> ``("normal", "flow")`` (canonical order, no repeats); ``""``/``"none"`` -> ().

    Raises
    ------
    UsageError
        One line naming ``--passes`` and the value.
    """
    if text is None or str(text).strip().lower() in ("", "none"):
        return ()
    names = [n.strip().lower() for n in str(text).split(",")]
    unknown = [n for n in names if n not in PASS_GROUPS]
    if unknown:
        raise UsageError(f"--passes {text}: unknown pass {unknown[0]!r} (known: {', '.join(PASS_NAMES)})")
    return tuple(n for n in PASS_NAMES if n in names)


def check_passes(passes: tuple[str, ...], frames: int) -> None:
    """Refuse passes that are unknown, or ``flow`` for single-frame sequences (nothing moves)."""
    for name in passes:
        if name not in PASS_GROUPS:
            raise UsageError(f"--passes {','.join(passes)}: unknown pass {name!r} (known: {', '.join(PASS_NAMES)})")
    if "flow" in passes and frames < 2:
        raise UsageError(f"--passes {','.join(passes)}: flow needs sequences of 2 or more frames (--frames {frames})")


def backend_passes(passes: tuple[str, ...]) -> frozenset[str]:
    """What the backend renders for ``passes`` (:data:`synthgen.backends.EXTRA_PASSES`)."""
    return frozenset({"normal": "normal", "flow": "motion"}[p] for p in passes)
