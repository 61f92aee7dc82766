"""Crowd motion: a vectorised social-force model (Helbing & Molnar 1995) in numpy.

Each agent has a role given by how the crowd placed it:

* ``queue``: walks slowly towards its gate and stops behind the person ahead,
  so queues advance when their head moves through the gate;
* ``cluster``: stands still (talking, watching the stage), a few drift;
* ``sparse``: walks to a goal of the preset (gate, stage, stall, exit) or a
  random free point, at 0.8-1.6 m/s, some in small groups that keep together.

Forces: driving (relax to the desired velocity in ``TAU`` s), exponential
repulsion from other agents and from obstacles (the occupancy grid's
clearance), and group cohesion.  After each sub-step hard constraints keep
agents apart (centre distance >= ``SEPARATION`` x the sum of footprint radii,
never below 0.3 m), off obstacles and below ``MAX_SPEED``.  Deterministic for
a given seed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np
from scipy.spatial import cKDTree

from synthgen.scene.crowd import CELL, FreeSpace

if TYPE_CHECKING:
    from synthgen.scene.schema import Goal

TAU = 0.5             # s, relaxation time of the driving force
A_AGENT = 2.0         # m/s^2, agent repulsion strength
B_AGENT = 0.3         # m, agent repulsion range
A_WALL = 5.0          # m/s^2, obstacle repulsion strength
B_WALL = 0.2          # m, obstacle repulsion range
MAX_SPEED = 2.0       # m/s, hard cap (the walking-crowd contract allows 2.5)
SEPARATION = 0.92     # hard minimum centre distance, as a fraction of r_i + r_j
MIN_DISTANCE = 0.32   # m, absolute hard minimum centre distance
SUBSTEP = 0.05        # s
STEP_LENGTH = 0.41    # step length / body height; a gait cycle is two steps


@dataclass
class AgentTrack:
    """Per-frame state of all agents.

    Attributes
    ----------
    positions : (F, N, 2) float64
        World xy in metres.
    velocities : (F, N, 2) float64
        m/s.
    headings : (F, N) float64
        Radians CCW from +x.
    phases : (F, N) float64
        Gait phase in [0, 1).
    speeds_smooth : (F, N) float64
        Low-pass speed (m/s) that sets the stride amplitude.
    """

    positions: np.ndarray
    velocities: np.ndarray
    headings: np.ndarray
    phases: np.ndarray
    speeds_smooth: np.ndarray


def simulate(positions: np.ndarray, headings: np.ndarray, radii: np.ndarray, heights: np.ndarray,
             groups: list[str], goals: "Sequence[Goal]", free: FreeSpace, frames: int, fps: float,
             rng: np.random.Generator) -> AgentTrack:
    """Simulate ``frames`` frames at ``fps`` starting from the placed crowd.

    Parameters
    ----------
    positions : (N, 2) float
        Start positions (metres); frame 0 is exactly these.
    headings : (N,) float
        Start headings (radians).
    radii : (N,) float
        Footprint radii (metres).
    heights : (N,) float
        Body heights (metres), for step length.
    groups : list[str]
        Placement group per agent (``queue``, ``cluster``, ``sparse``).
    goals : sequence of Goal
        The preset's ``[[goals]]``.
    free : FreeSpace
        Walkable occupancy (obstacles) from placement.
    """
    n = len(positions)
    pos = np.array(positions, dtype=float).reshape(n, 2)
    vel = np.zeros((n, 2))
    heading = np.array(headings, dtype=float).reshape(n)
    radii = np.asarray(radii, dtype=float).reshape(n)
    heights = np.asarray(heights, dtype=float).reshape(n)
    phase = rng.uniform(0, 1, n)
    speed_smooth = np.zeros(n)

    role = np.array(groups)
    speed0 = rng.uniform(0.8, 1.6, n)
    walking = role == "sparse"
    walking &= rng.uniform(size=n) < 0.85
    drifting = (role == "cluster") & (rng.uniform(size=n) < 0.08)
    walking |= drifting
    queue = role == "queue"
    speed0[queue] = rng.uniform(0.4, 0.7, queue.sum())
    targets = _initial_targets(pos, heading, role, walking, goals, free, rng)
    group_id = _walking_groups(pos, walking, rng)
    # walkers in a group share one target and a speed
    for g in np.unique(group_id[group_id >= 0]):
        members = np.nonzero(group_id == g)[0]
        targets[members] = targets[members[0]] + rng.normal(0, 0.6, (len(members), 2))
        speed0[members] = speed0[members[0]]
    active = walking | queue
    # walkers are already under way at frame 0, facing where they go
    to = targets - pos
    dist = np.linalg.norm(to, axis=1)
    going = walking & (dist > 1.0)
    direction = to[going] / dist[going, None]
    vel[going] = direction * speed0[going, None]
    heading[going] = np.arctan2(direction[:, 1], direction[:, 0])
    speed_smooth[going] = speed0[going]

    dt = 1.0 / fps
    substeps = max(1, int(np.ceil(dt / SUBSTEP)))
    h = dt / substeps
    out_pos = np.empty((frames, n, 2))
    out_vel = np.empty((frames, n, 2))
    out_heading = np.empty((frames, n))
    out_phase = np.empty((frames, n))
    out_speed = np.empty((frames, n))
    for f in range(frames):
        out_pos[f], out_vel[f], out_heading[f], out_phase[f], out_speed[f] = pos, vel, heading, phase, speed_smooth
        if f == frames - 1:
            break
        start = pos.copy()
        for _ in range(substeps):
            acc = _driving(pos, vel, targets, speed0)
            acc += _agent_repulsion(pos, radii)
            acc += _obstacle_repulsion(pos, radii, free)
            acc += _cohesion(pos, group_id)
            acc[~active] = 0.0
            vel = vel + h * acc
            vel[~active] = 0.0
            speed = np.linalg.norm(vel, axis=1)
            over = speed > MAX_SPEED
            vel[over] *= (MAX_SPEED / speed[over])[:, None]
            new = pos + h * vel
            new = _keep_on_free_ground(pos, new, radii, free)
            new = _separate(new, radii, active)
            vel = (new - pos) / h
            pos = new
        # frame-level bookkeeping
        moved = pos - start
        frame_speed = np.linalg.norm(moved, axis=1) / dt
        speed_smooth = 0.6 * speed_smooth + 0.4 * frame_speed
        vel = moved / dt
        moving = frame_speed > 0.15
        target_heading = np.arctan2(moved[:, 1], moved[:, 0])
        turn = np.angle(np.exp(1j * (target_heading - heading)))
        # bodies turn towards their velocity at up to ~230 deg/s
        heading = np.where(moving, heading + np.clip(turn, -4.0 * dt, 4.0 * dt), heading)
        cycle = 2.0 * STEP_LENGTH * heights
        phase = (phase + np.linalg.norm(moved, axis=1) / cycle) % 1.0
        targets = _retarget(pos, heading, targets, walking, goals, free, rng)
    return AgentTrack(out_pos, out_vel, out_heading, out_phase, out_speed)


def _initial_targets(pos, heading, role, walking, goals, free, rng) -> np.ndarray:
    targets = pos.copy()
    goal_xy = np.array([g.position for g in goals], dtype=float) if goals else np.empty((0, 2))
    gates = [g for g in goals if g.kind == "gate"]
    for i in np.nonzero(role == "queue")[0]:
        if gates:
            gate = min(gates, key=lambda g: np.hypot(*(np.asarray(g.position) - pos[i])))
            targets[i] = _through_gate(gate, pos[i])
    for i in np.nonzero(walking)[0]:
        targets[i] = _pick_target(pos[i], heading[i], goal_xy, free, rng)
    return targets


def _through_gate(gate: dict, p: np.ndarray) -> np.ndarray:
    """A point past the gate (opposite the queue direction), in the agent's lane."""
    g = np.asarray(gate.position, dtype=float)
    ang = np.radians(gate.queue_direction_deg)
    away = np.array([np.cos(ang), np.sin(ang)])
    side = np.array([-away[1], away[0]])
    lateral = float(np.dot(p - g, side))
    return g + side * lateral - away * 6.0


def _pick_target(p, heading, goal_xy, free, rng) -> np.ndarray:
    if len(goal_xy) and rng.uniform() < 0.6:
        target = goal_xy[rng.integers(len(goal_xy))] + rng.normal(0, 2.0, 2)
    else:
        # a free point roughly ahead, so walkers keep the direction they face
        cands = free.sample_free(rng, 24)
        ahead = np.array([np.cos(heading), np.sin(heading)])
        score = (cands - p) @ ahead - 0.002 * np.linalg.norm(cands - p, axis=1) ** 2
        target = cands[np.argmax(score)]
    return target


def _walking_groups(pos, walking, rng) -> np.ndarray:
    """Group ids (>= 0) for walkers within 2.5 m of each other, 2-4 people; -1 alone."""
    n = len(pos)
    group = np.full(n, -1)
    idx = np.nonzero(walking)[0]
    if len(idx) < 2:
        return group
    tree = cKDTree(pos[idx])
    next_id = 0
    for k in rng.permutation(len(idx)):
        i = idx[k]
        if group[i] >= 0 or rng.uniform() > 0.35:
            continue
        near = [idx[j] for j in tree.query_ball_point(pos[i], 2.5) if group[idx[j]] < 0 and idx[j] != i]
        if not near:
            continue
        members = [i] + list(rng.permutation(near)[: rng.integers(1, 4)])
        group[members] = next_id
        next_id += 1
    return group


def _driving(pos, vel, targets, speed0) -> np.ndarray:
    to = targets - pos
    dist = np.linalg.norm(to, axis=1)
    direction = np.divide(to, dist[:, None], out=np.zeros_like(to), where=dist[:, None] > 1e-6)
    # slow down on arrival
    desired_speed = speed0 * np.clip(dist / 1.5, 0.0, 1.0)
    desired = direction * desired_speed[:, None]
    return (desired - vel) / TAU


def _agent_repulsion(pos, radii) -> np.ndarray:
    acc = np.zeros_like(pos)
    pairs = cKDTree(pos).query_pairs(2.0, output_type="ndarray")
    if len(pairs) == 0:
        return acc
    i, j = pairs[:, 0], pairs[:, 1]
    d = pos[i] - pos[j]
    dist = np.maximum(np.linalg.norm(d, axis=1), 1e-6)
    n = d / dist[:, None]
    mag = A_AGENT * np.exp((radii[i] + radii[j] - dist) / B_AGENT)
    np.add.at(acc, i, n * mag[:, None])
    np.add.at(acc, j, -n * mag[:, None])
    return acc


def _clearance_at(free: FreeSpace, p: np.ndarray) -> np.ndarray:
    ij = np.floor((p - free.origin) / CELL).astype(int)
    inside = (ij[:, 0] >= 0) & (ij[:, 0] < free.shape[0]) & (ij[:, 1] >= 0) & (ij[:, 1] < free.shape[1])
    out = np.zeros(len(p))
    out[inside] = free.clearance[ij[inside, 0], ij[inside, 1]]
    return out


def _obstacle_repulsion(pos, radii, free) -> np.ndarray:
    c = _clearance_at(free, pos)
    near = c < 1.0
    if not near.any():
        return np.zeros_like(pos)
    e = np.array([[CELL, 0.0], [0.0, CELL]])
    grad = np.stack([_clearance_at(free, pos + e[0]) - _clearance_at(free, pos - e[0]),
                     _clearance_at(free, pos + e[1]) - _clearance_at(free, pos - e[1])], axis=1)
    norm = np.linalg.norm(grad, axis=1)
    grad = np.divide(grad, norm[:, None], out=np.zeros_like(grad), where=norm[:, None] > 0)
    mag = A_WALL * np.exp((np.minimum(radii, 0.2) - c) / B_WALL) * near
    return grad * mag[:, None]


def _cohesion(pos, group_id) -> np.ndarray:
    acc = np.zeros_like(pos)
    for g in np.unique(group_id[group_id >= 0]):
        members = group_id == g
        centre = pos[members].mean(axis=0)
        off = centre - pos[members]
        dist = np.linalg.norm(off, axis=1, keepdims=True)
        acc[members] = 0.6 * off * (dist > 1.0)
    return acc


def _keep_on_free_ground(old, new, radii, free) -> np.ndarray:
    """Undo moves that would put an agent's centre too close to an obstacle or off walkable ground."""
    c_new = _clearance_at(free, new)
    c_old = _clearance_at(free, old)
    bad = (c_new < np.minimum(radii, 0.15) + CELL) & (c_new < c_old)
    out = new.copy()
    out[bad] = old[bad]
    return out


def _separate(pos, radii, active) -> np.ndarray:
    """Push apart overlapping pairs (position-based constraint, a few iterations)."""
    pos = pos.copy()
    for _ in range(4):
        pairs = cKDTree(pos).query_pairs(1.2, output_type="ndarray")
        if len(pairs) == 0:
            break
        i, j = pairs[:, 0], pairs[:, 1]
        d = pos[i] - pos[j]
        dist = np.maximum(np.linalg.norm(d, axis=1), 1e-9)
        need = np.maximum(SEPARATION * (radii[i] + radii[j]), MIN_DISTANCE)
        overlap = need - dist
        hit = overlap > 0
        if not hit.any():
            break
        i, j, d, dist, overlap = i[hit], j[hit], d[hit], dist[hit], overlap[hit]
        n = d / dist[:, None]
        # only active agents move; a standing agent is an obstacle
        wi = active[i].astype(float)
        wj = active[j].astype(float)
        total = np.maximum(wi + wj, 1e-9)
        shift = (overlap * 1.01)[:, None] * n
        delta = np.zeros_like(pos)
        np.add.at(delta, i, shift * (wi / total)[:, None])
        np.add.at(delta, j, -shift * (wj / total)[:, None])
        pos += delta
    return pos


def _retarget(pos, heading, targets, walking, goals, free, rng) -> np.ndarray:
    """Walkers that arrived pick a new target."""
    arrived = walking & (np.linalg.norm(targets - pos, axis=1) < 1.0)
    if arrived.any():
        goal_xy = np.array([g.position for g in goals], dtype=float) if goals else np.empty((0, 2))
        for i in np.nonzero(arrived)[0]:
            targets[i] = _pick_target(pos[i], heading[i], goal_xy, free, rng)
    return targets
