"""A crowd of anny people: rest shapes built once, the whole crowd posed per frame in batches.

Topology, faces, colours and materials of each person are fixed when the crowd is
built (its level of detail is chosen once per sequence), so animating a sequence only
rewrites vertex positions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from synthgen.assets.humans.appearance import Appearance
from synthgen.assets.humans.pose import Pose

from . import anny_model as am
from .anny_clothing import MATERIALS, dress
from .anny_pose import batch_rotvecs, relaxed_abduction


@dataclass
class AnnyPerson:
    """The fixed part of one person (see :class:`AnnyCrowd`).

    Attributes
    ----------
    topology : str
    faces : (F, 3) int64
    colors : (V, 4) uint8
    face_materials : (F,) int64
        Index into :data:`.anny_clothing.MATERIALS`.
    region : (V,) int8
        Clothing region per vertex (:data:`.anny_clothing.REGIONS`).
    head_top : int
        Vertex index of the top of the head.
    """

    topology: str
    faces: np.ndarray
    colors: np.ndarray
    face_materials: np.ndarray
    region: np.ndarray
    head_top: int


class AnnyCrowd:
    """Rest shapes, clothing and rig of a list of people.

    Parameters
    ----------
    bodies : list of dict
        Phenotypes (:func:`.anny_model.sample_bodies`), each with a ``topology``
        (one of :data:`.anny_model.TOPOLOGIES`; default the full mesh).
    appearances : list of Appearance
        Colours and garment cuts, same order.
    seeds : list of int, optional
        Per-person seeds of the small standing variations (head turn, weight shift).
    """

    @am.one_thread
    def __init__(self, bodies: list[dict], appearances: list[Appearance], seeds: list[int] | None = None):
        import torch

        self.bodies = bodies
        self.n = len(bodies)
        seeds = list(range(self.n)) if seeds is None else seeds
        self.variation = np.array([np.random.default_rng([int(s), 77]).uniform(-1, 1, 4) for s in seeds]
                                  ).reshape(self.n, 4)
        self.abd = np.array([relaxed_abduction(b["weight"], b["muscle"]) for b in bodies])
        self.groups: dict[str, np.ndarray] = {}
        topo = [b.get("topology", am.TOPOLOGIES[0]) for b in bodies]
        for t in am.TOPOLOGIES:
            idx = np.flatnonzero(np.array(topo, dtype=object) == t)
            if len(idx):
                self.groups[t] = idx
        # one full-mesh pass measures everybody and gives the full-topology group its rest models;
        # when scene sampling measured the same bodies, the measurements come from its cache and
        # only the full-topology group's rest models are built
        keep = None if am.measured(bodies) else self.groups.get(am.TOPOLOGIES[0])
        self.heights, kp_rest, full = am.measure_and_keep(bodies, keep)
        self._kp_rest = torch.as_tensor(kp_rest)
        self.people: list[AnnyPerson | None] = [None] * self.n
        self._rest: dict[str, tuple] = {}
        for t, idx in self.groups.items():
            model = am._model(t)
            if t == am.TOPOLOGIES[0] and full is not None:
                verts, poses = full
            else:
                chunks = list(am._rest_chunks(t, [bodies[i] for i in idx]))
                verts = torch.cat([c[0] for c in chunks])
                poses = torch.cat([c[1] for c in chunks])
            self._rest[t] = (verts, poses)
            labels = list(model.model.bone_labels)
            heads = poses[:, :, :3, 3].numpy()
            for k, i in enumerate(idx):
                v = verts[k].numpy()
                d = dress(appearances[i], v, model.faces, model.dominant, labels, heads[k])
                top = int(model.head_vertices[np.argmax(v[model.head_vertices, 2])])
                self.people[i] = AnnyPerson(t, model.faces, d.colors, d.face_materials, d.region, top)

    @property
    def materials(self) -> list[str]:
        return list(MATERIALS)

    @am.one_thread
    def pose(self, poses: list[Pose], positions: np.ndarray, headings: np.ndarray
             ) -> list[tuple[np.ndarray, dict[str, np.ndarray]]]:
        """Pose everybody.

        Parameters
        ----------
        poses : list of Pose
        positions : (N, 2) float
            World xy of each person's local origin (between the feet), metres.
        headings : (N,) float
            Facing directions, radians CCW from +x.

        Returns
        -------
        list of (vertices, joints)
            ``vertices`` (V_i, 3) float64 world metres (the lowest vertex on ``z = 0``);
            ``joints`` name -> (3,) float64 world metres: the existing
            :data:`synthgen.core.labels.JOINT_NAMES` and the 17 COCO keypoints by their
            COCO names (shared names take the COCO keypoint).
        """
        import roma
        import torch

        out: list = [None] * self.n
        for t, idx in self.groups.items():
            model = am._model(t)
            m = model.model
            verts_rest, bone_rest = self._rest[t]
            rv = batch_rotvecs([poses[i] for i in idx], self.abd[idx], self.variation[idx],
                               model.bone_index, m.bone_count)
            with torch.no_grad():
                R = roma.rotvec_to_rotmat(torch.as_tensor(rv, dtype=torch.float32))   # (n, B, 3, 3)
                P = torch.eye(4).repeat(len(idx), m.bone_count, 1, 1)
                P[:, :, :3, :3] = R
                root = bone_rest[:, 0].clone()
                root[:, :3, :3] = R[:, 0] @ root[:, :3, :3]
                P[:, 0] = root
                T, bone_poses = m.get_bone_transforms(P, bone_rest)
                verts = m.get_skinned_vertices(verts_rest, T).numpy().astype(np.float64)
                T = T if torch.is_tensor(T) else torch.stack(list(T), 1)
                w = _KP_W()
                # keypoints as skinned points: blend of their bones' transforms
                blend = torch.einsum("kb,nbij->nkij", w, T.reshape(len(idx), m.bone_count, 4, 4))
                kp_rest = self._kp_rest[idx]
                kp = (blend[..., :3, :3] @ kp_rest[..., None])[..., 0] + blend[..., :3, 3]
                heads = bone_poses[:, :, :3, 3].numpy().astype(np.float64)
                kp = kp.numpy().astype(np.float64)
            for k, i in enumerate(idx):
                dz = -float(verts[k, :, 2].min())
                c, s = math.cos(headings[i] + math.pi / 2), math.sin(headings[i] + math.pi / 2)
                rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
                x, y = float(positions[i][0]), float(positions[i][1])
                world = lambda p: (p + [0.0, 0.0, dz]) @ rot.T + [x, y, 0.0]  # noqa: E731
                joints = _joints(model.bone_index, heads[k], kp[k], verts[k, self.people[i].head_top])
                out[i] = (world(verts[k]), {n: world(p) for n, p in joints.items()})
        return out


def _KP_W():
    am._model("anny")
    return am._KEYPOINTS["weights"]


def _joints(J: dict[str, int], heads: np.ndarray, kp: np.ndarray, head_top: np.ndarray) -> dict[str, np.ndarray]:
    """Named joints in anny's frame from bone heads (B,3), the 23 keypoints (23,3) and the head-top vertex."""
    labels = am._KEYPOINTS["labels"]
    key = {n: kp[i] for i, n in enumerate(labels)}
    head = heads[J["head"]]
    joints = {
        "head_top": head_top,
        "head": 0.5 * (head + head_top),
        "neck": heads[J["neck01"]],
        **{n: key[n] for n in _COCO_SHARED[:6]},
        **{n: key[n] for n in _COCO_SHARED[6:]},
        "pelvis": 0.5 * (heads[J["upperleg01.L"]] + heads[J["upperleg01.R"]]),
        "left_toe": key["left_big_toe"], "right_toe": key["right_big_toe"],
        "left_hand": heads[J["finger3-1.L"]], "right_hand": heads[J["finger3-1.R"]],
        "left_heel": key["left_heel"], "right_heel": key["right_heel"],
    }
    for n in ("nose", "left_eye", "right_eye", "left_ear", "right_ear"):
        joints[n] = key[n]
    return joints


_COCO_SHARED = am._COCO_SHARED
