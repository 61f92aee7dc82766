"""Skinned MakeHuman bodies from ``anny`` (NAVER LABS, Apache-2.0 code, CC0 assets): ``--people anny``.

The only module that imports torch, roma and anny for people, and only when
``--people anny`` is chosen.  Never uses anny's SMPL bridge.

* :func:`sample_bodies` draws phenotypes (gender, age, weight, muscle, height,
  proportions) with anny's WHO-calibrated age-conditioned Beta distributions, from an
  age-group mix and a numpy generator (deterministic in the sequence seed).
* :class:`AnnyCrowd` builds every person's rest shape once, batched (per topology),
  dresses it (:mod:`.anny_clothing`) and then poses the whole crowd per frame with one
  batched rig pass per topology (:mod:`.anny_pose`); only vertex positions change.
* Level of detail: :func:`select_topology` picks anny's full mesh or its reduced
  topologies from the projected height in pixels.

anny's frame: metres, ``+z`` up, facing ``-y``, left at ``+x``, origin near the pelvis.
Returned geometry is in the world: feet on ``z = 0``, facing ``heading`` (radians CCW
from ``+x``), the local origin at ``position``.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from synthgen.assets.bodies import DEFAULT_MIX
from synthgen.core.console import native_output_silenced
from synthgen.errors import UsageError

#: Full mesh first, then anny's reduced topologies (13718 / 1229 / 615 / 369 vertices).
TOPOLOGIES: tuple[str, ...] = ("anny", "notoes_collapse10pc", "notoes_collapse5pc", "notoes_collapse3pc")
#: Lowest projected body height (pixels) that gets each topology.
LOD_PIXELS: tuple[float, ...] = (160.0, 60.0, 25.0, 0.0)
PHENOTYPES: tuple[str, ...] = ("gender", "age", "muscle", "weight", "height", "proportions")
#: Age groups of a ``[people]`` mix: name -> years (uniform within).
AGE_GROUPS: dict[str, tuple[float, float]] = {"children": (3.0, 12.0), "teens": (13.0, 17.0),
                                              "adults": (18.0, 59.0), "elderly": (60.0, 88.0)}
#: Existing joint names taken from anny's COCO keypoint regressor (same meaning, COCO placement).
_COCO_SHARED = ("left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist",
                "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle")
_CACHE_MARKER = "synthgen-ready.json"
BUILD_COMMAND = ".venv/bin/python -m synthgen.assets.bodies.build_cache"
_CHUNK = 128



def one_thread(fn=None):
    """Run torch on one thread (a context manager, or a decorator).

    float32 reductions split over threads sum in another order, so the same body posed in
    a Ray or worker process (one torch thread) and in the main process (one per core)
    differed in the last bits.  On one thread every process gives the same bytes.
    """
    if fn is not None:
        @functools.wraps(fn)
        def wrapped(*args, **kwargs):
            with one_thread():
                return fn(*args, **kwargs)
        return wrapped
    return _one_thread()


@contextlib.contextmanager
def _one_thread():
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def cache_dir() -> Path:
    """Where anny keeps its built model data: ``$ANNY_CACHE_DIR`` or ``~/.cache/anny``."""
    return Path(os.environ.get("ANNY_CACHE_DIR", str(Path.home() / ".cache" / "anny")))


def check_cache() -> None:
    """Refuse to render when anny's cache was not built (building it takes a minute and ~1.4 GB),
    or cannot be read: the message names the real cause (missing, permission denied, ...)."""
    marker = cache_dir() / _CACHE_MARKER
    try:
        with open(marker, "rb"):
            pass
    except FileNotFoundError:
        raise UsageError(f"--people anny: anny's model cache is missing in {cache_dir()}; build it once with "
                         f"`{BUILD_COMMAND}` (or set ANNY_CACHE_DIR)") from None
    except OSError as exc:
        raise UsageError(f"--people anny: anny's model cache in {cache_dir()} cannot be read "
                         f"({marker}: {exc.strerror or exc}); fix its permissions or set ANNY_CACHE_DIR") from None


def build_cache(progress=print) -> Path:
    """Build anny's cache for every topology synthgen uses and mark it ready; returns the folder."""
    for topology in TOPOLOGIES:
        progress(f"building anny body model cache: topology {topology} (first time ~1 min) in {cache_dir()}")
        _model(topology, checked=True)
    (cache_dir() / _CACHE_MARKER).write_text(json.dumps({"topologies": list(TOPOLOGIES)}))
    return cache_dir()


@dataclass
class _Topology:
    model: object
    bone_index: dict[str, int]
    faces: np.ndarray          # (F, 3) int64
    dominant: np.ndarray       # (V,) int64 dominant bone per vertex
    head_vertices: np.ndarray  # vertices whose dominant bone is the head


_MODELS: dict[str, _Topology] = {}
_KEYPOINTS: dict[str, object] = {}


def _import_anny():
    """Import anny; its Warp kernels print a banner and a CUDA probe from C on first import."""
    with native_output_silenced():
        import warp

        warp.config.log_level = warp.LOG_WARNING   # no "module ... load on device" line per kernel
        import anny
        import anny.skinning.warp_skinning  # noqa: F401  (its wp.init() probes for CUDA and says so)
    return anny


def _model(topology: str, checked: bool = False) -> _Topology:
    if topology not in _MODELS:
        if not checked:
            check_cache()
        _load_model(topology)
    return _MODELS[topology]


@one_thread   # only on a cache miss: _model is called per group on every pose
def _load_model(topology: str) -> None:
    anny = _import_anny()
    import torch

    m = anny.Anny(topology=topology).to(torch.float32)
    dense = torch.zeros(m.template_vertices.shape[0], m.bone_count).scatter_add_(
        1, m.vertex_bone_indices, m.vertex_bone_weights.to(torch.float32))
    dominant = dense.argmax(1).numpy().astype(np.int64)
    index = {n: i for i, n in enumerate(m.bone_labels)}
    _MODELS[topology] = _Topology(m, index, m.faces.numpy().astype(np.int64), dominant,
                                  np.flatnonzero(dominant == index["head"]))
    if topology == "anny":
        # COCO keypoints as skinned points: each keypoint takes the blended skinning weights of its
        # nearest template vertices, so it follows the rig on every topology
        kp = anny.KeypointsRegressor.coco(m)
        with torch.no_grad():
            pts = kp({"vertices": m.template_vertices[None].to(torch.float32)})[0]
        near = torch.cdist(pts, m.template_vertices.to(torch.float32)).topk(12, largest=False).indices
        _KEYPOINTS.update(regressor=kp, labels=list(kp.labels), weights=dense[near].mean(1))


def select_topology(pixels: float) -> str:
    """The topology for a person whose body spans ``pixels`` image rows at most."""
    for topology, low in zip(TOPOLOGIES, LOD_PIXELS):
        if pixels >= low:
            return topology
    return TOPOLOGIES[-1]


@one_thread
def sample_bodies(rng: np.random.Generator, n: int, mix: dict[str, float] | None = None) -> list[dict]:
    """Draw ``n`` phenotypes from an age-group mix.

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
    mix : dict of str to float, optional
        Weights of :data:`AGE_GROUPS` (``children``, ``teens``, ``adults``, ``elderly``);
        missing groups keep their :data:`synthgen.assets.bodies.DEFAULT_MIX` weight.

    Returns
    -------
    list of dict
        ``{"model": "anny", "gender", "age", "muscle", "weight", "height", "proportions",
        "years"}``: anny's phenotype parameters (floats; gender 0 male .. 1 female, age in
        anny's [-1/3, 1] scale, the others in [0, 1]) and the age in years.  Height,
        weight, muscle and proportions follow anny's WHO-fitted distributions given the age.
    """
    import torch

    _import_anny()
    from anny.shape_distribution import SimpleShapeDistribution

    mix = {**DEFAULT_MIX, **(mix or {})}
    names = [g for g in AGE_GROUPS if mix.get(g, 0.0) > 0]
    if not names:
        raise UsageError(f"[people]: every age-group weight is 0 ({mix})")
    p = np.array([mix[g] for g in names], dtype=float)
    group = rng.choice(len(names), size=n, p=p / p.sum())
    years = np.array([rng.uniform(*AGE_GROUPS[names[g]]) for g in group])
    female = rng.random(n) < 0.5
    gender = np.where(female, 1.0 - rng.beta(1.2, 12.0, n), rng.beta(1.2, 12.0, n))
    sd = _shape_distribution(SimpleShapeDistribution)
    with torch.no_grad():
        age = sd.morphological_age_mapping.morphological_to_anny_age(torch.tensor(years, dtype=torch.float32))
        draws = {}
        for key in ("height", "weight", "muscle", "proportions"):
            ab = [getattr(sd, f"{sex}_conditional_{key}_distribution").get_distribution_params(age)
                  for sex in ("boys", "girls")]
            alpha = np.where(female, ab[1][0].numpy(), ab[0][0].numpy())
            beta = np.where(female, ab[1][1].numpy(), ab[0][1].numpy())
            draws[key] = rng.beta(np.maximum(alpha, 1e-3), np.maximum(beta, 1e-3))
    age = age.numpy().astype(float)
    return [{"model": "anny", "gender": round(float(gender[i]), 5), "age": round(float(age[i]), 5),
             **{k: round(float(draws[k][i]), 5) for k in ("muscle", "weight", "height", "proportions")},
             "years": round(float(years[i]), 2)} for i in range(n)]


_SD: list = []


def _shape_distribution(cls):
    if not _SD:
        _SD.append(cls(_model("anny").model))
    return _SD[0]


def _phenotype_tensor(bodies: list[dict]):
    import torch

    return torch.tensor([[float(b[k]) for k in PHENOTYPES] for b in bodies], dtype=torch.float32)


def _rest_chunks(topology: str, bodies: list[dict]):
    """Yield batched rest models, ``_CHUNK`` people at a time: (rest_vertices (n,V,3), rest_bone_poses
    (n,104,4,4)) torch float32."""
    import torch

    m = _model(topology).model
    with torch.no_grad():
        for a in range(0, len(bodies), _CHUNK):
            ph = _phenotype_tensor(bodies[a:a + _CHUNK])
            c = m._get_phenotype_blendshape_coefficients(ph, torch.zeros(len(ph), 0), torch.zeros(len(ph), 0))
            r = m.get_rest_model(c)
            yield r["rest_vertices"], r["rest_bone_poses"]


#: The last :func:`measure` result, keyed by the phenotypes (scene sampling measures a crowd, then
#: :class:`.anny_crowd.AnnyCrowd` measures the same bodies again: one full-mesh pass serves both).
_MEASURED: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}


def _measure_key(bodies: list[dict]) -> bytes:
    return _phenotype_tensor(bodies).numpy().tobytes()


def measured(bodies: list[dict]) -> bool:
    """Whether :func:`measure` of these phenotypes is cached (a call would build nothing)."""
    return bool(bodies) and _measure_key(bodies) in _MEASURED


@one_thread
def measure(bodies: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """Standing heights and rest-pose COCO keypoints of ``bodies`` from the full mesh.

    The rest shapes depend on the phenotypes alone, so the last result is kept (one entry,
    N x 24 numbers) and a second call with the same phenotypes does not rebuild them.

    Returns
    -------
    heights : (N,) float64
        Metres, soles to the top of the head.
    keypoints : (N, 23, 3) float32
        anny's 23 keypoints (17 COCO + toes and heels) in the rest pose, anny frame.
    """
    heights, points, _ = measure_and_keep(bodies)
    return heights, points


@one_thread
def measure_and_keep(bodies: list[dict], keep: np.ndarray | None = None):
    """:func:`measure`, and the full-mesh rest models of the people ``keep`` from the same pass.

    Parameters
    ----------
    bodies : list of dict
        Phenotypes.
    keep : (K,) int, optional
        Sorted indices into ``bodies`` whose rest models to return.

    Returns
    -------
    heights : (N,) float64
    keypoints : (N, 23, 3) float32
    kept : tuple of torch tensors or None
        ``(rest_vertices (K, V, 3), rest_bone_poses (K, 104, 4, 4))`` float32 of the full mesh,
        the rows :func:`_rest_chunks` gives those people (rows do not depend on the batch); None
        without ``keep``, or when the measurements came from the cache (then nothing was built).
    """
    if not bodies:
        return np.zeros(0), np.zeros((0, 23, 3), np.float32), None
    key = _measure_key(bodies)
    if key in _MEASURED and keep is None:
        heights, points = _MEASURED[key]
        return heights.copy(), points.copy(), None
    import torch

    kp = _model("anny") and _KEYPOINTS["regressor"]
    heights, points, kept_v, kept_p = [], [], [], []
    keep = None if keep is None else np.asarray(keep, dtype=np.int64)
    start = 0
    for verts, poses in _rest_chunks("anny", bodies):
        z = verts[..., 2]
        heights.append((z.max(1).values - z.min(1).values).numpy().astype(np.float64))
        points.append(kp({"vertices": verts}).numpy())
        if keep is not None:
            rows = torch.as_tensor(keep[(keep >= start) & (keep < start + len(verts))] - start)
            kept_v.append(verts[rows])
            kept_p.append(poses[rows])
        start += len(verts)
    result = (np.concatenate(heights), np.concatenate(points))
    _MEASURED.clear()
    _MEASURED[key] = result
    kept = None if keep is None else (torch.cat(kept_v), torch.cat(kept_p))
    return result[0].copy(), result[1].copy(), kept
