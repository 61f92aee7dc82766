"""Several cameras of one scene build (``synthgen render --views N``).

A *build* is one sampled scene: preset, props, crowd, motion, hour and weather.
Its N *views* are N cameras drawn from the preset's ``[camera]`` model (mount,
height, pitch, azimuth, field of view) looking at the crowd at the same instant;
each view is stored as its own sequence.  View 0 is the camera
:func:`synthgen.scene.sampling.sample_scene` drew, so ``--views 1`` is the dataset
it always was; view ``v > 0`` is drawn from its own stream
``default_rng([seed, VIEW_STREAM, v])``.

Near-duplicates: a view is redrawn when it is a near-duplicate of an earlier view
of its build (:func:`near_duplicate`: camera centres closer than
:data:`MIN_CENTRE_DISTANCE_M` *and* optical axes within :data:`MIN_AXIS_ANGLE_DEG`),
at most :data:`VIEW_TRIES` times; the last draw is then kept and the scene records
``near_duplicate_of`` (seen only in tiny presets with one possible camera spot).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from synthgen.core.camera import Camera
from synthgen.scene.model import VIEW_STREAM, Scene
from synthgen.scene.sampling import choose_detail, draw_camera

#: Two views are near-duplicates when their centres are closer than this (metres) ...
MIN_CENTRE_DISTANCE_M = 2.0
#: ... and their optical axes are within this angle (degrees).
MIN_AXIS_ANGLE_DEG = 10.0
#: Draws of one view before a near-duplicate is accepted.
VIEW_TRIES = 20


def axis(camera: Camera) -> np.ndarray:
    """(3,) unit optical axis (the camera's +z) in world coordinates."""
    return np.asarray(camera.rotation, dtype=float)[2]


def near_duplicate(a: Camera, b: Camera) -> bool:
    """Whether cameras ``a`` and ``b`` see nearly the same view (see the module docstring)."""
    close = float(np.linalg.norm(np.asarray(a.position) - np.asarray(b.position))) < MIN_CENTRE_DISTANCE_M
    cos = float(np.clip(np.dot(axis(a), axis(b)), -1.0, 1.0))
    return close and np.degrees(np.arccos(cos)) < MIN_AXIS_ANGLE_DEG


def draw_view(scene: Scene, view: int, earlier: list[Camera]) -> tuple[Camera, int | None]:
    """Draw view ``view``'s camera of the build ``scene``, redrawn while it is a near-duplicate of
    one of ``earlier``; returns (camera, index of the view it duplicates or None)."""
    rng = np.random.default_rng([int(scene.seed), VIEW_STREAM, int(view)])
    width, height = scene.camera.width, scene.camera.height
    duplicate = None
    for _ in range(VIEW_TRIES):
        camera = draw_camera(scene.preset, scene.geometry(), scene.frames[0], width, height, rng)
        duplicate = next((k for k, c in enumerate(earlier) if near_duplicate(camera, c)), None)
        if duplicate is None:
            break
    return camera, duplicate


def build_views(scene: Scene, views: int, build: int, cameras: dict[int, Camera] | None = None,
                fresh: bool = True) -> list[Scene]:
    """The ``views`` view scenes of build ``build``, whose scene (view 0's camera) is ``scene``.

    Parameters
    ----------
    cameras : dict of int to Camera, optional
        Cameras already chosen (a resumed build: what each view's ``scene.json`` recorded);
        the others are drawn (:func:`draw_view`).
    fresh : bool
        The build was just sampled: anny bodies take the level of detail the closest of all
        views needs (they are built once for every view).  False for a build read back from
        ``scene.json``, whose bodies are recorded.

    With ``views == 1`` the scene is returned as it is (``build`` None: ``scene.json`` unchanged).
    """
    if views == 1:
        return [scene]
    cameras = dict(cameras or {})
    chosen, notes = [cameras.get(0, scene.camera)], {}
    for v in range(1, views):
        if v in cameras:
            chosen.append(cameras[v])
            continue
        camera, duplicate = draw_view(scene, v, chosen)
        chosen.append(camera)
        if duplicate is not None:
            notes[v] = duplicate
    if fresh and any(p.body for p in scene.people):
        choose_detail(scene.people, scene.frames, chosen)
    return [dataclasses.replace(scene, camera=c, build=int(build), view=v, near_duplicate_of=notes.get(v))
            for v, c in enumerate(chosen)]
