"""Format constants shared by every pass: the semantic class map written to ``dataset.json``
and the joint names and visibility values of ``joints_2d`` (``self_occluded``: hidden by the
person's own body, skinned people only)."""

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


#: Named body joints, in the order of ``PersonMesh.joints`` and of every ``joints_2d``
#: list in a dataset (the COCO export numbers keypoints in this order).  Extras go at the
#: end so that existing indices keep their meaning.
JOINT_NAMES: tuple[str, ...] = (
    "head_top",
    "head",
    "neck",
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
    "left_hip",
    "right_hip",
    "left_knee",
    "right_knee",
    "left_ankle",
    "right_ankle",
    "pelvis",
    "left_toe",
    "right_toe",
    # appended extras
    "left_hand",
    "right_hand",
    "left_heel",
    "right_heel",
)

#: Visibility values of a ``joints_2d`` entry ``[x, y, visibility]``.
JOINT_VISIBILITY: tuple[str, ...] = ("visible", "occluded", "outside", "self_occluded")

#: The 17 COCO keypoints, in COCO order.  Skinned (``--people anny``) people carry them in
#: ``joints_2d`` / ``joints_3d`` besides :data:`JOINT_NAMES` (the names they share take the
#: COCO placement); the COCO export writes these when every person has them.
COCO_KEYPOINTS: tuple[str, ...] = (
    "nose", "left_eye", "right_eye", "left_ear", "right_ear", "left_shoulder", "right_shoulder",
    "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip", "right_hip",
    "left_knee", "right_knee", "left_ankle", "right_ankle",
)
