"""The semantic class map written to ``dataset.json`` and used by every pass."""

from __future__ import annotations

#: Semantic class ids.  0 is the sky (no surface hit).  Accessories a person
#: wears (caps, backpacks, bags) are labelled ``person``.
CLASS_NAMES: tuple[str, ...] = (
    "sky",         # 0: no surface; depth is +inf
    "ground",      # 1
    "person",      # 2
    "building",    # 3
    "vegetation",  # 4
    "fence",       # 5: crowd barriers, fences, gates
    "tent",        # 6: tents, marquees, stall canopies
    "stage",       # 7
    "pole",        # 8: lamp posts, flag poles, truss
    "prop",        # 9: everything else (bins, crates, benches, signs, stall counters)
)

CLASS_IDS: dict[str, int] = {name: i for i, name in enumerate(CLASS_NAMES)}


def class_id(name: str) -> int:
    """Return the id of semantic class ``name``; raise ``KeyError`` naming the known ones."""
    try:
        return CLASS_IDS[name]
    except KeyError:
        raise KeyError(f"unknown semantic class {name!r}; known: {', '.join(CLASS_NAMES)}") from None
