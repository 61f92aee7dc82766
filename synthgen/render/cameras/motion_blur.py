"""Motion blur built into the scene: the per-vertex velocities a backend blurs the RGB along.

With a backend that renders it (Cycles, ``renders_motion_blur``) and people that move
(sequences of 2+ frames), the RGB is integrated over a camera's exposure ``shutter_s``
centred on the frame instant, each vertex moving with its velocity at that instant
(:func:`vertex_velocities`: deformation blur, the limbs' swing included).  The labels are
rendered sharp at the shutter's mid-time, the frame instant, the same bytes as without blur.
"""

from __future__ import annotations

import numpy as np


#: What the motion blur models, recorded as ``camera_effects.motion_blur_kind``: every vertex moves
#: along its own velocity (translation, turning and the limbs' swing), not the body as one rigid piece.
BLUR_KIND = "deformation"


def vertex_velocities(before: list, after: list, seconds: float) -> list[np.ndarray]:
    """Per-vertex world velocities (m/s) of each person at a frame instant, from the same people
    posed ``seconds`` apart around it (:class:`synthgen.scene.model.PersonGeometry` lists in the
    same order, same topology): ``(after - before) / seconds``, one (V, 3) float32 array each.

    ``before`` and ``after`` are frames ``f - 1`` and ``f + 1`` (a central difference, 2 frame
    intervals), or ``f`` and a neighbour at a sequence's ends (one interval).
    """
    if seconds <= 0:
        raise ValueError(f"seconds must be positive, got {seconds}")
    out = []
    for b, a in zip(before, after):
        if a.id != b.id or a.vertices.shape != b.vertices.shape:
            raise ValueError(f"person {a.id} changed topology between frames")
        out.append(((np.asarray(a.vertices, dtype=np.float64) - b.vertices) / seconds).astype(np.float32))
    return out


