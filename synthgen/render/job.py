"""A render job and the work unit every executor runs: one scene build and its views.

:class:`RenderJob` is everything a worker needs to render sequences of one
dataset, and it pickles, so the local, process and Ray executors all receive
the same object and call the same :func:`render_build`.  Executors import
this module, never the pipeline that chooses between them.

Under ``--views N`` build ``b`` is stored as sequences ``b*N .. b*N + N-1`` (one per
view, :mod:`synthgen.scene.views`); with ``--views 1`` (the default) build and
sequence are one.  The build is sampled and built in the backend once; each further
view only moves the camera (``backend.set_camera``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from synthgen.backends.truth_process import drop_blender_script_paths
from synthgen.dataset import format as fmt
from synthgen.errors import UsageError
from synthgen.render.annotate import frame_metadata, people_annotations
from synthgen.render.cameras import get_camera_model
from synthgen.render.cameras.base import ProcessedFrame, SequenceCamera
from synthgen.render.cameras.motion_blur import vertex_velocities
from synthgen.render.config import RenderConfig
from synthgen.render.flow import FlowStage
from synthgen.render.passes import backend_passes
from synthgen.scene.crowd import PlacementError
from synthgen.scene.model import Scene, people_geometry
from synthgen.scene.presets import load_scene, pick_preset, preset_crowd
from synthgen.scene.schema import Preset
from synthgen.scene.sampling import sample_scene, sequence_seed
from synthgen.scene.views import build_views
from synthgen.scene.weather import sample_weather

#: ``report(sequence, frame, visible_people)``, called after each completed frame
#: (frame is -1 where an executor only learns of whole sequences).
Report = Callable[[int, int, int], None]


@dataclass(frozen=True)
class RenderJob:
    """The resolved work of one ``render_dataset`` call (picklable).

    Attributes
    ----------
    out : Path
        Dataset folder.
    config : RenderConfig
        The validated configuration.
    preset : Preset
        The loaded preset (see :mod:`synthgen.scene.presets`); under a mix, its first.
    crowd : int or None
        People per sequence; None (a mix without ``--crowd``) takes each preset's default.
    hours : tuple of float
        Local hour range sampled per sequence.
    done : frozenset of str
        Manifest keys (``SSSS/FFFFFF``) already complete.
    presets : dict of str to Preset, optional
        Under ``--scene mix``: every preset of the mix by name.
    weights : dict of str to float, optional
        Under ``--scene mix``: the mix weights; each sequence draws its preset
        (:func:`synthgen.scene.presets.pick_preset`, its own random stream).
    """

    out: Path
    config: RenderConfig
    preset: Preset
    crowd: int | None
    hours: tuple[float, float]
    done: frozenset[str]
    presets: dict | None = None
    weights: dict | None = None

    def preset_of(self, build: int) -> Preset:
        """Build ``build``'s preset: the one preset, or the one drawn from the mix."""
        if not self.weights:
            return self.preset
        return self.presets[pick_preset(self.weights, self.config.seed, build)]

    @property
    def builds(self) -> int:
        """Scene builds of the dataset (``--sequences``)."""
        return self.config.sequences

    @property
    def sequences(self) -> int:
        """Sequences of the dataset: ``--sequences`` builds x ``--views``."""
        return self.config.sequences * self.config.views

    def build_of(self, seq: int) -> int:
        """The build sequence ``seq`` is a view of."""
        return seq // self.config.views

    def sequences_of(self, build: int) -> list[int]:
        """The sequences (one per view, in view order) of build ``build``."""
        views = self.config.views
        return list(range(build * views, (build + 1) * views))

    def crowd_of(self, preset: Preset) -> int:
        """People per sequence of ``preset``: ``--crowd``, else the preset's default; under a mix
        capped at the preset's ``[crowd] max`` (a room holds fewer people than a square)."""
        crowd = preset_crowd(preset, self.crowd)
        cap = preset.crowd.max
        return min(crowd, int(cap)) if self.weights and cap is not None else crowd

    def all_presets(self) -> list[Preset]:
        """Every preset a sequence can draw."""
        return list(self.presets.values()) if self.weights else [self.preset]

    def canvas(self) -> tuple[int, int]:
        """The size the backend renders every sequence at (:func:`backend_size`)."""
        return backend_size(self.config, self.all_presets())

    def scene(self, build: int) -> Scene:
        """Sample build ``build``'s scene (its view 0); a crowd that cannot fit is a :class:`UsageError`.

        The weather is drawn from its own stream (``--weather``), so the scene is the same
        under any weather but for ``Scene.weather``."""
        width, height = self.config.resolution
        preset = self.preset_of(build)
        crowd = self.crowd_of(preset)
        weather = sample_weather(self.config.weather, self.config.seed, build, indoor=preset.indoor)
        try:
            return sample_scene(preset, seed=sequence_seed(self.config.seed, build), crowd=crowd,
                                hours=self.hours, width=width, height=height, frames=self.config.frames,
                                fps=self.config.fps, site=self.config.site, people=self.config.people,
                                weather=weather)
        except PlacementError as exc:
            raise UsageError(f"--crowd {crowd}: {exc} in preset {preset.name}") from None

    def refreshed(self) -> "RenderJob":
        """This job with ``done`` re-read from the manifest (what other workers finished since)."""
        return replace(self, done=frozenset(fmt.frame_key(s, f) for s, f in fmt.iter_frame_keys(self.out)))

    def todo(self, seq: int) -> list[int]:
        """Frames of sequence ``seq`` that the manifest lacks."""
        return [f for f in range(self.config.frames) if fmt.frame_key(seq, f) not in self.done]

    def build_todo(self, build: int) -> bool:
        """Whether some view of build ``build`` lacks frames."""
        return any(self.todo(s) for s in self.sequences_of(build))

    def views(self, build: int, scene: Scene | None = None) -> list[Scene]:
        """The view scenes of build ``build``, saved as each view's ``scene.json``.

        A build none of whose frames is complete is sampled afresh (``scene``: its view 0,
        already sampled) and every view's ``scene.json`` is written before anything renders.
        A build with complete frames continues the saved scenes (view 0's crowd, each view's
        camera; a view without one is drawn), so new frames match the finished ones even if
        the sampling code changed in between.
        """
        seqs = self.sequences_of(build)
        saved = [fmt.sequence_dir(self.out, s) / fmt.SCENE_FILE for s in seqs]
        started = any(len(self.todo(s)) < self.config.frames for s in seqs)
        if started and saved[0].exists():
            base = Scene.from_dict(fmt.read_json(saved[0]))
            cameras = {v: Scene.from_dict(fmt.read_json(p)).camera for v, p in enumerate(saved) if p.exists()}
            views = build_views(base, self.config.views, build, cameras, fresh=False)
            missing = [(p, v) for p, v in zip(saved, views) if not p.exists()]
        else:
            views = build_views(scene if scene is not None else self.scene(build), self.config.views, build)
            missing = list(zip(saved, views))
        for path, text in zip((p for p, _ in missing), _scene_texts([v for _, v in missing])):
            fmt.write_text(path, text)
        return views


#: The keys of ``Scene.to_dict`` in which the views of one build differ.
_VIEW_KEYS = frozenset({"camera", "build", "view", "near_duplicate_of"})


def _scene_texts(views: list[Scene]) -> list[str]:
    """``scene.json`` of each view: the bytes :func:`synthgen.dataset.format.write_json` writes,
    with the keys the views share (preset, crowd, motion) encoded once for all of them.

    ``json.dumps`` with an indent runs Python's slow encoder; a 200-person crowd takes a
    noticeable share of a view's time, so its text is reused.  A value's text at the top
    level is its own indented dump with every line after the first indented once more.
    """
    shared: dict[str, str] = {}

    def encode(value) -> str:
        text = json.dumps(value, indent=1, allow_nan=False, default=fmt.json_default)
        return text.replace("\n", "\n ")

    texts = []
    for view in views:
        data = view.to_dict()
        items = []
        for key, value in data.items():
            if key in _VIEW_KEYS:
                text = encode(value)
            elif key not in shared:
                text = shared[key] = encode(value)
            else:
                text = shared[key]
            items.append(f" {json.dumps(key)}: {text}")
        texts.append("{\n" + ",\n".join(items) + "\n}\n")
    return texts


def render_build(job: RenderJob, build: int, backend, scene: Scene | None = None,
                 report: Report | None = None) -> tuple[int, int]:
    """Render the missing frames of every view of build ``build`` with ``backend``, through the
    ``--camera`` model.

    The scene is built in the backend once (with the first view's pinhole camera and the
    motion blur its camera model asks for); each later view only moves the camera
    (``backend.set_camera``), and frames only move the people.  ``scene`` is the build's
    view 0, already sampled.  Returns (frames rendered, visible people summed over them).
    """
    todo = [(s, job.todo(s)) for s in job.sequences_of(build)]
    if not any(frames for _, frames in todo):
        return 0, 0
    views = job.views(build, scene)
    posed = _posed_frames(views[0], len(views))
    rendered = visible_sum = 0
    built = False
    for (seq, frames), view in zip(todo, views):
        if not frames:
            continue
        camera = get_camera_model(job.config.camera).sequence(view, job.canvas(), job.config.frames)
        render_camera = camera.render_camera(view.camera)
        target = view if render_camera is view.camera else replace(view, camera=render_camera)
        if built and hasattr(backend, "set_camera"):
            backend.set_camera(target)
        else:
            backend.build(target, view.geometry(), posed(frames[0]))
            built = True
        n, visible = _render_view(job, view, seq, frames, backend, camera, posed, report)
        rendered += n
        visible_sum += visible
    return rendered, visible_sum


def render_sequence(job: RenderJob, seq: int, backend, scene: Scene | None = None,
                    report: Report | None = None) -> tuple[int, int]:
    """Render the missing frames of sequence ``seq`` alone (``--views 1``: one build).

    ``scene`` is its scene, already sampled.  See :func:`render_build`.
    """
    if job.config.views != 1:
        raise ValueError("render_sequence renders --views 1 datasets; use render_build")
    return render_build(job, seq, backend, scene, report)


def _posed_frames(scene: Scene, views: int) -> Callable[[int], list]:
    """``posed(frame)``: the people of ``scene`` posed at ``frame``; with several views the poses
    of short sequences (up to :data:`POSE_CACHE_FRAMES` frames) are kept for every view."""
    if views == 1 or len(scene.frames) > POSE_CACHE_FRAMES:
        return lambda f: people_geometry(scene, f)
    cache: dict[int, list] = {}

    def posed(f: int) -> list:
        if f not in cache:
            cache[f] = people_geometry(scene, f)
        return cache[f]
    return posed


#: Frames per sequence up to which the posed people are kept for all views of a build.
POSE_CACHE_FRAMES = 8


def _render_view(job: RenderJob, scene: Scene, seq: int, frames: list[int], backend, camera: SequenceCamera,
                 posed: Callable[[int], list], report: Report | None) -> tuple[int, int]:
    """Render ``frames`` of one view (sequence ``seq``) whose camera the backend has."""
    blur = _motion_blur(backend, scene, camera)
    flow = FlowStage(job.out, seq, frames, len(scene.frames), scene.camera.K,
                     lambda f: scene.camera.world_to_camera) if "flow" in job.config.passes else None
    try:
        geometry = posed(frames[0])
        if not camera.stateful and not blur and flow is None:
            return _render_overlapped(job, scene, seq, frames, backend, geometry, posed, camera, report)
        poses = _Poses(posed, len(scene.frames), scene.fps, blur, first=(frames[0], geometry), motion=flow is not None)
        return _render_in_order(job, scene, seq, frames, backend, camera, poses, report, flow)
    finally:
        camera.close()


def _render_in_order(job: RenderJob, scene: Scene, seq: int, frames: list[int], backend, camera: SequenceCamera,
                     poses: "_Poses", report: Report | None, flow: FlowStage | None = None) -> tuple[int, int]:
    """Render ``frames`` one after the other (a stateful or motion-blurred camera): each frame is
    processed by the camera before the next is rendered, after catching the camera up to it."""
    def read_meta(frame: int) -> dict | None:
        path = fmt.pass_path(job.out, seq, frame, "meta")
        try:
            return fmt.read_json(path) if path.exists() else None
        except fmt.FormatError:
            return None

    rendered = visible_sum = 0
    for f in frames:
        for w in camera.frames_before(f, read_meta):   # --resume: rebuild the state, unwritten
            camera.feed(poses.render(backend, w)[0].rgb, w)
        result, geometry = poses.render(backend, f)
        visible = _write_processed(job, scene, seq, f, camera.process(result, f), geometry, flow)
        rendered += 1
        visible_sum += visible
        if report is not None:
            report(seq, f, visible)
    return rendered, visible_sum


def _write_processed(job: RenderJob, scene: Scene, seq: int, f: int, frame: ProcessedFrame,
                     geometry: list, flow: FlowStage | None = None) -> int:
    """Write a frame the camera processed (and its pinhole preview); returns its visible people.

    With ``--passes flow`` the frame goes through ``flow``, which writes it once the next frame
    is rendered (the count returned is then that of the frames written now)."""
    if frame.pinhole is not None:
        fmt.write_png(fmt.pinhole_preview_path(job.out, seq, f), frame.pinhole)

    def write(f: int, frame: ProcessedFrame, geometry: list, extra: dict) -> int:
        passes = {**{k: frame.extra[k] for k in ("normal",) if k in frame.extra}, **extra}
        return write_frame(job.out, scene, seq, f, frame, job.config.roi_max_depth, geometry,
                           lens=frame.lens, dist=frame.dist, camera_effects=frame.meta, extra=passes)

    return write(f, frame, geometry, {}) if flow is None else flow.push(f, frame, geometry, write)


def _render_overlapped(job: RenderJob, scene: Scene, seq: int, frames: list[int], backend, geometry: list,
                       posed: Callable[[int], list], camera: SequenceCamera,
                       report: Report | None) -> tuple[int, int]:
    """Render ``frames`` in order, overlapping the CPU work around each render with the render
    (a camera without state or blur, whose frames ``camera`` processes independently).

    Cycles releases the GIL while it renders, so one helper thread poses frame ``f + 1``'s
    people and annotates and writes frame ``f - 1`` meanwhile: the render no longer waits for
    Python (the whole frame on a GPU; Cycles' serial phases on the CPU).  The thread runs its
    tasks in submission order, so frames are written and appended to the manifest in order;
    a write error surfaces one frame later, and frames already rendered are still written
    when a later render fails.
    """
    from concurrent.futures import ThreadPoolExecutor

    rendered = visible_sum = 0

    def collect(write, f: int) -> None:
        nonlocal rendered, visible_sum
        visible = write.result()
        rendered += 1
        visible_sum += visible
        if report is not None:
            report(seq, f, visible)

    with ThreadPoolExecutor(1, thread_name_prefix="synthgen-frame") as helper:
        pending = None   # (future of _process_and_write, frame)
        for k, f in enumerate(frames):
            following = helper.submit(posed, frames[k + 1]) if k + 1 < len(frames) else None
            result = backend.render(geometry)
            if pending is not None:
                collect(*pending)
            pending = (helper.submit(_process_and_write, job, scene, seq, f, camera, result, geometry), f)
            geometry = following.result() if following is not None else None
        if pending is not None:
            collect(*pending)
    return rendered, visible_sum


def _process_and_write(job: RenderJob, scene: Scene, seq: int, f: int, camera: SequenceCamera, result,
                       geometry: list) -> int:
    """The helper thread's task: frame ``f`` through ``camera``, then written."""
    return _write_processed(job, scene, seq, f, camera.process(result, f), geometry)


def _motion_blur(backend, scene: Scene, camera: SequenceCamera) -> bool:
    """Turn on ``backend``'s motion blur over the camera's shutter where the backend renders it
    (``renders_motion_blur``: Cycles), people move (a sequence of 2+ frames) and the camera has
    a shutter (``shutter_s > 0``); tell the camera, which records it in meta."""
    blur = bool(getattr(backend, "renders_motion_blur", False)) and len(scene.frames) > 1 \
        and camera.shutter_s > 0
    if blur:
        backend.set_motion_blur(camera.shutter_s, scene.fps)
    elif scene.build is not None and hasattr(backend, "set_motion_blur"):
        backend.set_motion_blur(None, scene.fps)   # a later view of a build: sharp again
    camera.record_motion_blur(blur)
    return blur


class _Poses:
    """A sequence's posed people, each frame posed once while frames are rendered in order; under
    motion blur each render also gets the vertex velocities at the frame instant, from the
    neighbouring frames (a central difference; one-sided at the sequence's ends).

    ``first`` is a frame already posed, ``(frame, geometry)``.
    """

    def __init__(self, posed: Callable[[int], list], count: int, fps: float, blur: bool,
                 first: tuple[int, list] | None = None, motion: bool = False) -> None:
        self._posed, self._count, self._fps, self.blur = posed, int(count), float(fps), blur
        self.motion = motion   # --passes flow: each render gets the vertices' moves to the neighbouring frames
        self._cache: dict[int, list] = dict([first]) if first is not None else {}

    def __call__(self, f: int) -> list:
        if f not in self._cache:
            self._cache[f] = self._posed(f)
        return self._cache[f]

    def render(self, backend, f: int):
        """``backend.render`` of frame ``f``, blurred under motion blur; returns (result, geometry)."""
        geometry = self(f)
        velocities = None
        if self.blur:
            lo, hi = max(f - 1, 0), min(f + 1, self._count - 1)
            velocities = vertex_velocities(self(lo), self(hi), (hi - lo) / self._fps)
        kwargs = {"velocities": velocities} if velocities is not None else {}
        if self.motion:
            kwargs["motion"] = self._motion(f, geometry)
        for k in [k for k in self._cache if k < f]:   # frame f is the next frame's "before"
            del self._cache[k]
        return backend.render(geometry, **kwargs), geometry

    def _motion(self, f: int, geometry: list) -> list:
        """Per person, (V, 3) world moves of each vertex to frame ``f + 1`` and ``f - 1`` (zero
        beyond the sequence's ends); the backends keep each person's topology across frames."""
        def moves(other: int) -> list:
            if not 0 <= other < self._count:
                return [np.zeros_like(p.vertices) for p in geometry]
            return [np.asarray(o.vertices, dtype=np.float64) - p.vertices for o, p in zip(self(other), geometry)]

        return list(zip(moves(f + 1), moves(f - 1)))


def backend_size(config: RenderConfig, presets: list | None = None) -> tuple[int, int]:
    """The image size the backend renders: the ``--camera`` model's canvas for the output size and
    ``presets`` (default: every preset ``config.scene`` can draw; one backend serves a whole mix)."""
    if presets is None:
        presets = list(load_scene(config.scene)[0].values())
    width, height = config.resolution
    return get_camera_model(config.camera).canvas(presets, width, height)


def write_frame(out: Path, scene: Scene, seq: int, frame: int, result, roi_max_depth: float,
                geometry: list | None = None, lens=None, dist=None, camera_effects: dict | None = None,
                extra: dict | None = None) -> int:
    """Annotate one rendered frame and write it (see :func:`synthgen.dataset.format.write_frame_files`).

    ``result`` holds the recorded passes (a camera's
    :class:`~synthgen.render.cameras.base.ProcessedFrame`, or a backend's pinhole render).
    ``geometry`` (the frame's posed people) adds joints, visible fractions and
    truncation to the annotations.  ``lens`` (a distorting
    :class:`synthgen.render.cameras.lens.LensWarp`), ``dist`` and ``camera_effects`` are
    what the camera model recorded (``ProcessedFrame.lens``, ``dist``, ``meta``); ``extra`` the
    ``--passes`` files by name (:data:`synthgen.dataset.format.EXTRA_PASSES`).
    Returns the number of visible people.
    """
    people = people_annotations(scene, frame, result.instance, result.depth, geometry, lens=lens)
    meta = frame_metadata(scene, seq, frame, people, dist=dist, camera_effects=camera_effects)
    meta["weather"] = scene.weather.to_dict()
    meta["build"] = scene.build if scene.build is not None else seq
    meta["view"] = scene.view
    fmt.write_frame_files(out, seq, frame, rgb=result.rgb, depth=result.depth, instance=result.instance,
                          semantic=result.semantic, meta=meta, roi_max_depth=roi_max_depth, extra=extra)
    return sum(1 for p in people if p["bbox"] is not None)


def make_backend(config: RenderConfig, threads: int = 0, worker: int | None = None):
    """A new backend of ``config.backend`` at the configured size, quality and device.

    ``worker`` (0-based, ``--workers`` only) pins that worker to one GPU of several,
    round robin; without it every GPU of the device kind renders together.
    """
    from synthgen.backends import RenderSettings, get_backend, resolve_device

    width, height = backend_size(config)
    device = resolve_device(config.backend, config.device)   # probed in this process: its own GPUs
    if device is not None and worker is not None:
        device = device.pinned(worker)
    return get_backend(config.backend)(RenderSettings(width, height, config.samples, threads,
                                                      quality=config.quality, device=device,
                                                      passes=backend_passes(config.passes)))


_worker_backend = None


def worker_backend(config: RenderConfig, threads: int = 0, worker: int | None = None):
    """The backend of a worker process (``--workers``, Ray): built on first use, then reused.

    ``worker`` is the process's slot (``--workers``), which picks its GPU (:func:`make_backend`).

    Spawned and Ray worker processes may inherit the parent's ``sys.path``, which holds
    Blender's script folders once bpy was imported there; their internal ``bpy`` package
    would shadow the real module, so they are dropped before the import.
    """
    global _worker_backend
    if _worker_backend is None:
        drop_blender_script_paths()
        _worker_backend = make_backend(config, threads, worker)
    return _worker_backend
