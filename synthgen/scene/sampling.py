"""Drawing a :class:`~synthgen.scene.model.Scene` from a preset: camera, hour, crowd and motion.

Everything here is deterministic in the sequence seed, so a dataset seed gives
the same scenes whatever the number of workers.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from synthgen.assets import humans, props
from synthgen.core.camera import (MOUNTS, Camera, draw_hfov, mount_height_range, project, sample_cctv_camera,
                                  sample_handheld_camera, sample_mount_camera, to_camera)
from synthgen.core.polygons import points_in_polygon, sample_in_polygon
from synthgen.core.timeofday import Site, sample_hour, sun_position
from synthgen.scene.crowd import FreeSpace, PlacementError, place_crowd
from synthgen.scene.motion import simulate
from synthgen.scene.model import Person, PersonState, Scene, build_environment
from synthgen.scene.schema import CameraRanges, Preset
from synthgen.scene.weather import Weather

PLACEMENT_ATTEMPTS = 4


def sequence_seed(dataset_seed: int, sequence: int) -> int:
    """Seed of one sequence, independent of how many workers render the dataset."""
    return int(np.random.SeedSequence([int(dataset_seed), int(sequence)]).generate_state(1)[0])


def expand_preset(preset: Preset, rng: np.random.Generator) -> Preset:
    """Copy of ``preset`` with its ``[[scatter]]`` tables expanded into concrete ``props``."""
    scattered = []
    for table in copy.deepcopy(preset.scatter):
        scattered.extend(props.scatter_specs(table, rng))
    return preset.with_props(tuple(copy.deepcopy(preset.props)) + tuple(scattered))


def sample_scene(preset: Preset, *, seed: int, crowd: int, hours: tuple[float, float], width: int, height: int,
                 frames: int = 1, fps: float = 10.0, site: Site = Site(), people: str = "primitive",
                 weather: Weather | None = None) -> Scene:
    """Draw one sequence's scene from a preset.

    Parameters
    ----------
    preset : Preset
        From :func:`synthgen.scene.presets.load_preset`.
    seed : int
        Sequence seed; the same seed gives the same scene.
    crowd : int
        Number of people.
    hours : (float, float)
        Range of local hours to sample the time of day from.
    width, height : int
        Image size in pixels.
    frames : int
        Number of frames; with more than one the crowd walks
        (:func:`animate`, :mod:`synthgen.scene.motion`).
    fps : float
        Frame rate of the sequence.
    site : Site
        Where and when, for the sun.
    people : str
        Body model (:mod:`synthgen.assets.bodies`): ``primitive`` or ``anny`` (phenotypes
        from the preset's ``[people]`` age mix, drawn from their own random stream, so the
        primitive crowd's draws are unchanged).
    weather : Weather, optional
        The sequence's weather (:func:`synthgen.scene.weather.sample_weather`, drawn by the
        caller from its own stream); it is only stored: nothing else depends on it.
    """
    rng = np.random.default_rng(seed)
    preset = expand_preset(preset, np.random.default_rng([seed, 1]))
    environment = build_environment(preset, seed)

    hour = sample_hour(hours, rng)
    elevation, azimuth = sun_position(hour, site)

    walkable = [np.asarray(w.polygon, dtype=float) for w in preset.walkable]

    crowd_cfg = preset.crowd
    people_model, people, states = people, [], []
    radii = np.empty(crowd)
    for i in range(crowd):
        appearance = humans.sample_appearance(rng)
        people.append(Person(i + 1, appearance))
    poses = [humans.sample_pose(rng) for _ in range(crowd)]
    footprint = _anny_bodies(people, preset, seed) if people_model == "anny" else None
    for i in range(crowd):
        radii[i] = (humans.build_person(people[i].appearance, poses[i]).footprint_radius if footprint is None
                    else footprint(people[i], poses[i]))
    for attempt in range(PLACEMENT_ATTEMPTS):
        # random placement can jam in small areas (rooms): retry with new positions, and after
        # the first failure with everybody standing (the smallest footprint)
        free = FreeSpace(walkable, environment.footprints, tuple(preset.ground.size))
        try:
            slots = place_crowd(radii, free, preset.goals, rng, queue_fraction=crowd_cfg.queue_fraction,
                                cluster_fraction=crowd_cfg.cluster_fraction, packed_fraction=crowd_cfg.packed_fraction)
            break
        except PlacementError:
            if attempt == PLACEMENT_ATTEMPTS - 1:
                raise
            poses = [p if p.kind == "stand" else humans.Pose("stand") for p in poses]
            radii = np.array([humans.build_person(people[i].appearance, poses[i]).footprint_radius
                              if footprint is None else footprint(people[i], poses[i]) for i in range(crowd)])
    for i, slot in enumerate(slots):
        people[i].group = slot.group
        pose = poses[i]
        if slot.group == "queue" and pose.kind == "arms_raised":
            pose = humans.Pose("stand")
        states.append(PersonState(slot.position, slot.heading, pose))
    camera = draw_camera(preset, environment, states, width, height, rng)
    if frames == 1:
        tracks = [states]
    else:
        tracks = animate(people, states, radii, preset, free, frames, fps, np.random.default_rng([seed, 4]))
    if footprint is not None:
        choose_detail(people, tracks, [camera])
    return Scene(preset=preset, seed=seed, camera=camera, hour=hour, sun_elevation=elevation,
                 sun_azimuth=azimuth, site=site, people=people, frames=tracks, fps=fps,
                 weather=weather if weather is not None else Weather(), environment=environment)


def draw_camera(preset: Preset, environment, states: list[PersonState], width: int, height: int,
                rng: np.random.Generator) -> Camera:
    """:func:`choose_camera` for a scene of ``preset``: the crowd at ``states`` (one frame), the
    built ``environment``'s props, footprints, corners and walls (what every view of a build sees)."""
    props_points = [np.asarray(part.mesh.vertices) for part in environment.parts if part.semantic != "ground"]
    return choose_camera(preset.camera, width, height, np.array([s.position for s in states]).reshape(-1, 2),
                         environment.footprints, rng,
                         np.concatenate(props_points) if props_points else np.empty((0, 3)),
                         corners=environment.corners, extent=tuple(preset.ground.size),
                         walls=environment.walls)


def choose_camera(ranges: CameraRanges, width: int, height: int, people_xy: np.ndarray, footprints: list[np.ndarray],
                  rng: np.random.Generator, prop_points: np.ndarray | None = None,
                  candidates: int = 12, corners: np.ndarray | None = None,
                  extent: tuple[float, float] | None = None, walls: list[np.ndarray] | None = None) -> Camera:
    """Sample a camera that watches the crowd.

    The mount (:data:`synthgen.core.camera.MOUNTS`) is drawn first from ``[camera] mounts``
    (``mast`` alone when the table is absent), so the mix follows the preset's weights; then
    the lens (:func:`synthgen.core.camera.draw_hfov`) and the mount height, once, so their
    distributions are the preset's whatever the candidates show.
    Candidates of that mount then aim at a point of the preset's target polygon, or
    (half the time) at the crowd: a 2 m cell drawn with probability proportional to the
    square of its head count, so dense groups are framed most.  The first candidate that
    sees a good share of the crowd (:func:`_good_enough`) is taken, so heights, pitches and
    fields of view keep their full ranges; otherwise the one that sees most.  Candidates
    standing inside a prop's footprint, off the ground, within 0.7 m of a person (``pole``,
    ``handheld``), or with a prop right in front of the lens (a tree crown, a tent roof:
    ``prop_points`` within 4 m over more than 15% of the view; indoors within 0.8 m), or
    looking into a building's wall (``walls``) within 12 m (:func:`_faces_wall`), are skipped.
    ``corners`` are the building corners of ``corner`` cameras; when no candidate suits the
    view (no corner qualifies, every one stands in a prop) a fresh ``mast`` camera is taken.
    """
    if ranges.mode == "handheld":
        # indoors a candidate is skipped when furniture fills the view within arm's length
        for _ in range(candidates):
            camera = sample_handheld_camera(width, height, ranges, rng)
            if prop_points is None or _blocked_fraction(camera, prop_points, near=0.8) <= 0.15:
                break
        return camera
    mount = "mast"
    weights = ranges.mounts
    if weights is not None:
        p = np.array([float(getattr(weights, m)) for m in MOUNTS])
        mount = MOUNTS[int(rng.choice(len(MOUNTS), p=p / p.sum()))]
    # the lens and the mount height are chosen once, before the candidates search where to aim:
    # scoring candidates by the people they show would otherwise favour middling lenses and heights
    hfov = draw_hfov(ranges, rng)
    mount_height = float(rng.uniform(*mount_height_range(ranges, mount)))
    target_poly = np.asarray(ranges.target, dtype=float)
    dense = _dense_cells(people_xy)
    half = None if extent is None else np.asarray(extent, dtype=float) / 2.0 - 0.5
    stands_in = _footprint_test(footprints)
    best, best_score = None, -1.0
    # level mounts and big crowds get more tries: a dense crowd in view is worth the search
    tries = candidates + (8 if mount != "mast" else 0) + (20 if len(people_xy) >= 500 else 0)
    for _ in range(tries):
        if len(people_xy) and rng.uniform() < 0.5:
            centres, p = dense
            target = centres[rng.choice(len(centres), p=p)] + rng.normal(0, 1.0, 2)
        else:
            target = sample_in_polygon(target_poly, 1, rng)[0]
        camera = sample_mount_camera(mount, width, height, ranges, target, rng, corners, hfov, mount_height)
        if camera is None:
            continue
        if half is not None and np.any(np.abs(camera.position[:2]) > half):
            continue
        if stands_in(camera.position[:2]):
            continue
        if mount in ("pole", "handheld") and len(people_xy) and \
                np.min(np.hypot(*(people_xy - camera.position[:2]).T)) < 0.7:
            continue
        score = _people_in_view(camera, people_xy)
        if score <= best_score:
            continue
        if walls and _faces_wall(camera, walls):
            continue
        if prop_points is not None and _blocked_fraction(camera, prop_points) > 0.15:
            continue
        best, best_score = camera, score
        if _good_enough(score, len(people_xy)):
            break
    if best is None:   # every candidate stood in a prop: take a fresh mast camera anyway
        best = sample_cctv_camera(width, height, ranges, sample_in_polygon(target_poly, 1, rng)[0], rng, hfov)
    return best


def _footprint_test(footprints: list[np.ndarray]):
    """A function telling whether an (x, y) point stands inside any of ``footprints``.

    Only the footprints whose closed bounding box holds the point are tested (a scene has
    hundreds of props, and each candidate camera was tested against all of them); the answer
    is the same as testing every footprint.
    """
    if not footprints:
        return lambda xy: False
    footprints = [np.asarray(fp, dtype=float) for fp in footprints]
    boxes = np.array([[fp[:, 0].min(), fp[:, 1].min(), fp[:, 0].max(), fp[:, 1].max()] for fp in footprints])

    def stands_in(xy: np.ndarray) -> bool:
        x, y = float(xy[0]), float(xy[1])
        near = np.flatnonzero((boxes[:, 0] <= x) & (x <= boxes[:, 2]) & (boxes[:, 1] <= y) & (y <= boxes[:, 3]))
        point = np.array([[x, y]])
        return any(points_in_polygon(point, footprints[i])[0] for i in near)
    return stands_in


def _faces_wall(camera: Camera, walls: list[np.ndarray], reach: float = 12.0) -> bool:
    """Whether two or more of five horizontal rays across the view (centre, edges and between)
    run into a building footprint within ``reach`` metres while still below the roof line
    of the camera's height (an alley, the camera's own wall)."""
    half = np.radians(camera.hfov_deg) / 2.0 * 0.9
    yaw = np.radians(camera.yaw_deg)
    steps = np.arange(0.5, reach, 0.5)
    blocked = 0
    for a in yaw + np.linspace(-half, half, 5):
        pts = camera.position[:2] + steps[:, None] * np.array([np.cos(a), np.sin(a)])
        if any(points_in_polygon(pts, wall).any() for wall in walls):
            blocked += 1
    return blocked >= 2


def _good_enough(score: float, people: int) -> bool:
    """Whether a candidate showing ``score`` people (of ``people``) is taken at once: a third of
    the crowd, at most 300 (so 1000 people fill a view), and at least 25 or a fifth."""
    return score >= min(max(min(0.2 * people, 25.0), people / 3.0), 300.0)


def _dense_cells(people_xy: np.ndarray, cell: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """Centres of the 2 m cells holding people, and aiming probabilities proportional to count^2."""
    if len(people_xy) == 0:
        return np.zeros((1, 2)), np.ones(1)
    keys, counts = np.unique(np.floor(people_xy / cell).astype(np.int64), axis=0, return_counts=True)
    p = counts.astype(float) ** 2
    return (keys + 0.5) * cell, p / p.sum()


def _blocked_fraction(camera: Camera, points: np.ndarray, near: float = 4.0, grid: tuple[int, int] = (8, 6)) -> float:
    """Share of a coarse grid over the image in which some prop vertex lies within ``near`` metres."""
    if len(points) == 0:
        return 0.0
    cam = to_camera(points, camera.world_to_camera)
    close = (cam[:, 2] > 0.05) & (cam[:, 2] < near)
    if not close.any():
        return 0.0
    cam = cam[close]
    uv = cam[:, :2] / cam[:, 2:3] * camera.focal_px + np.array([camera.K[0, 2], camera.K[1, 2]])
    gx = np.floor(uv[:, 0] / camera.width * grid[0]).astype(int)
    gy = np.floor(uv[:, 1] / camera.height * grid[1]).astype(int)
    inside = (gx >= 0) & (gx < grid[0]) & (gy >= 0) & (gy < grid[1])
    cells = np.unique(gy[inside] * grid[0] + gx[inside])
    return len(cells) / float(grid[0] * grid[1])


def _people_in_view(camera: Camera, people_xy: np.ndarray, grid: tuple[int, int] = (64, 48)) -> float:
    """How many people the camera shows at a usable size, people hiding people included.

    A person counts when the torso is in front of the camera and inside the image, the
    projected body is at least 4% of the image height, and some of the person's box (0.5 m
    wide, feet to head) is not covered by nearer people's boxes on a coarse image grid.
    Props are ignored.
    """
    if len(people_xy) == 0:
        return 0.0
    n = len(people_xy)
    feet = np.concatenate([people_xy, np.zeros((n, 1))], axis=1)
    torso = feet + [0.0, 0.0, 1.1]
    head = feet + [0.0, 0.0, 1.75]
    uv, z = project(np.concatenate([feet, torso, head]), camera.K, camera.world_to_camera)
    uv_feet, uv_torso, uv_head = uv[:n], uv[n:2 * n], uv[2 * n:]
    zt = z[n:2 * n]
    inside = (zt > 0.5) & (uv_torso[:, 0] >= 0) & (uv_torso[:, 0] < camera.width) \
        & (uv_torso[:, 1] >= 0) & (uv_torso[:, 1] < camera.height)
    tall = np.abs(uv_feet[:, 1] - uv_head[:, 1]) >= 0.04 * camera.height
    ok = np.nonzero(inside & tall & (z[:n] > 0.05) & (z[2 * n:] > 0.05))[0]
    if len(ok) == 0:
        return 0.0
    gx, gy = grid[0] / camera.width, grid[1] / camera.height
    half = 0.25 * camera.focal_px / zt[ok] * gx
    x0 = np.clip(np.floor(uv_torso[ok, 0] * gx - half), 0, grid[0] - 1).astype(int)
    x1 = np.clip(np.ceil(uv_torso[ok, 0] * gx + half), 1, grid[0]).astype(int)
    y0 = np.clip(np.floor(uv_head[ok, 1] * gy), 0, grid[1] - 1).astype(int)
    y1 = np.clip(np.ceil(uv_feet[ok, 1] * gy), 1, grid[1]).astype(int)
    covered = np.zeros((grid[1], grid[0]), dtype=bool)
    seen = 0
    for k in np.argsort(zt[ok]):
        cells = covered[y0[k]:max(y1[k], y0[k] + 1), x0[k]:max(x1[k], x0[k] + 1)]
        if not cells.all():
            seen += 1
            cells[...] = True
    return float(seen)


def animate(people: list[Person], start: list[PersonState], radii: np.ndarray, preset: Preset, free: FreeSpace,
            frames: int, fps: float, rng: np.random.Generator) -> list[list[PersonState]]:
    """Walk the crowd for ``frames`` frames with :func:`synthgen.scene.motion.simulate`.

    Moving people get a walk pose whose gait phase follows the distance walked
    and whose stride grows with speed; people who stand keep their pose.
    """
    track = simulate(np.array([s.position for s in start]), np.array([s.heading for s in start]),
                     radii, np.array([p.height for p in people]), [p.group for p in people],
                     preset.goals, free, frames, fps, rng)
    # idling: standing people turn a little (a few degrees, every few seconds) and cheering
    # people wave; their feet stay where they are
    idle_phase = rng.uniform(0, 2 * np.pi, len(start))
    idle_period = rng.uniform(3.0, 7.0, len(start))
    out = []
    for f in range(frames):
        states = []
        t = f / fps
        for i, s0 in enumerate(start):
            speed = float(track.speeds_smooth[f, i])
            heading = float(track.headings[f, i])
            if speed > 0.2:
                pose = humans.Pose("walk", phase=float(track.phases[f, i]),
                                   stride=float(np.clip(speed / 1.3, 0.3, 1.0)))
            else:
                wave = np.sin(2 * np.pi * t / idle_period[i] + idle_phase[i])
                heading += 0.06 * wave
                if s0.pose.kind == "arms_raised":
                    pose = humans.Pose("arms_raised", arm_raise=float(np.clip(0.8 + 0.2 * wave, 0.0, 1.0)),
                                       arms=s0.pose.arms)
                else:
                    pose = s0.pose if s0.pose.kind != "walk" else humans.Pose("stand")
            states.append(PersonState(track.positions[f, i].copy(), heading, pose, track.velocities[f, i].copy()))
        out.append(states)
    return out




def _anny_bodies(people: list[Person], preset: Preset, seed: int):
    """Give every person an anny body (phenotype from the preset's ``[people]`` mix, its own random
    stream); returns ``footprint(person, pose) -> radius`` for placement."""
    from synthgen.assets.bodies import anny_model

    bodies = anny_model.sample_bodies(np.random.default_rng([seed, 5]), len(people), dataclasses.asdict(preset.people))
    heights, _ = anny_model.measure(bodies)
    for person, body, h in zip(people, bodies, heights):
        person.body = {**body, "topology": anny_model.TOPOLOGIES[0], "stature_m": round(float(h), 4)}

    def footprint(person: Person, pose: humans.Pose) -> float:
        # horizontal reach of the body about its axis: shoulders and hanging arms, a step when walking
        h, w = person.body["stature_m"], person.body["weight"]
        return h * (0.16 + 0.06 * w + (0.08 * pose.stride if pose.kind == "walk" else 0.0))

    return footprint


def choose_detail(people: list[Person], tracks: list[list[PersonState]], cameras: list[Camera]) -> None:
    """Level of detail of each anny body: from its largest projected height over the sequence
    and over ``cameras`` (every view of a build: the bodies are built once for all of them)."""
    from synthgen.assets.bodies import anny_model

    for i, person in enumerate(people):
        xy = np.array([states[i].position for states in tracks])
        feet = np.concatenate([xy, np.zeros((len(xy), 1))], axis=1)
        n = len(xy)
        span = 0.0
        for camera in cameras:
            uv, z = project(np.concatenate([feet, feet + [0.0, 0.0, person.height]]), camera.K,
                            camera.world_to_camera)
            ahead = (z[:n] > 0.05) & (z[n:] > 0.05)
            span = max(span, float(np.abs(uv[:n, 1] - uv[n:, 1])[ahead].max()) if ahead.any() else 0.0)
        person.body["topology"] = anny_model.select_topology(float(span))
