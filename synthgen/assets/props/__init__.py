"""Procedural festival / urban / indoor props built from numpy + trimesh primitives.

No downloaded assets: every prop is assembled from boxes, open tubes, lathed
surfaces, thin slabs and displaced icospheres with per-vertex sRGB colours,
sized like the real thing (Heras fence panels, bike-rack barriers, marquees,
food trucks, truss stages, street lamps, rooms and furniture, ...).

Each kind is declared once, in its topic module, with
:func:`~synthgen.assets.props.registry.register_prop`, together with the keys
it accepts; :data:`PROP_KINDS` and the other tuples are derived from that
registry.  :func:`validate_prop` / :func:`validate_scatter` check a preset's
tables without building anything, and :func:`build_prop` /
:func:`scatter_specs` run the same check first.

=================  ===============================================================
module             topic
=================  ===============================================================
``base``           PropGeometry, the mesh-part builder, mesh primitives, transforms
``params``         declaring, checking and reading a prop's keys
``registry``       the registry, ``validate_prop`` and ``build_prop``
``barriers``       crowd barriers, fences, the box truss
``festival``       gate, tent, food stall, stage, flag, portable toilet
``street``         lamp post, tree, building, bin, bench
``room``           rooms with doors, windows and ceiling lights
``indoor_parts``   palettes and small parts shared by furniture
``furniture``      table, chair, sofa, bed, desk
``storage``        shelf, cabinet, tv
``decor``          floor lamp, rug, plant
``scatter``        ``[[scatter]]`` tables
``farfield``       the far field (``[far_field]``): terrain ring, tree lines, buildings, town skyline
=================  ===============================================================

Conventions
-----------
* World metres, z up, ground at z = 0.  Props stand on the ground.
* Point props are modelled in a local frame whose origin is the centre of the
  footprint on the ground; the *front* (open side of a tent, counter of a
  stall, audience side of a stage, arm of a lamp post) faces local ``-y``.
  ``yaw_deg`` rotates the local frame counter-clockwise about +z, so the
  front faces world direction ``yaw_deg + 270``.
* The gate's local ``+y`` points *into* the venue; its queue lanes extend
  along local ``-y`` (world direction ``yaw_deg + 270``), matching a
  ``[[goals]]`` entry with ``queue_direction_deg = yaw_deg + 270``.
* Segment props (``crowd_barrier``, ``fence``) run along ``start``→``end``
  (or the polyline ``points``).
* Indoor props (:data:`INDOOR_KINDS`: ``room`` and furniture) are point
  props too.  Furniture that stands against a wall has its back at local
  ``+y`` (so ``yaw_deg = 0`` puts the back on a wall at larger world y).  A
  ``room`` is a closed box whose interior ``size`` is centred on
  ``position``; the floor is the ground, its footprints are the wall strips
  only, and its ceiling lights (like the floor lamp's) are on day and night
  (``night_only = False``).  A ``rug`` has no footprint.

Every prop's pieces are merged into one mesh per (semantic, material) with
:func:`synthgen.core.geometry.concatenate`, so a prop has only a handful of parts.
"""

from __future__ import annotations

# importing the topic modules registers their kinds; the order fixes the order of PROP_KINDS
from . import barriers, festival, street, room, furniture, storage, decor, park  # noqa: F401
from .base import PropGeometry
from .farfield import build_far_field
from .registry import PropKind, build_prop, kinds, prop_kind, register_prop, validate_prop
from .scatter import scatter_specs, validate_scatter

__all__ = [
    "PROP_KINDS",
    "POINT_KINDS",
    "INDOOR_KINDS",
    "SEGMENT_KINDS",
    "PropGeometry",
    "build_far_field",
    "PropKind",
    "build_prop",
    "validate_prop",
    "scatter_specs",
    "validate_scatter",
    "register_prop",
    "prop_kind",
    "kinds",
]

#: Every registered kind, segment kinds first.
PROP_KINDS: tuple[str, ...] = kinds(placement="segment") + kinds(placement="point")
#: Kinds placed at ``position`` / ``yaw_deg`` (the ones ``[[scatter]]`` accepts).
POINT_KINDS: tuple[str, ...] = kinds(placement="point")
#: Kinds laid along ``start``/``end`` or ``points``.
SEGMENT_KINDS: tuple[str, ...] = kinds(placement="segment")
#: Rooms and furniture (point kinds of the indoor preset).
INDOOR_KINDS: tuple[str, ...] = kinds(indoor=True)
