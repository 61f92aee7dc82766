"""people-v1: the strict loader (street_people as is, malformed files refused), the writer, the exporter;
the RANSAC ground plane."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from synthgen.core.ground import fit_ground_plane, height_and_pitch, world_from_camera_on_ground
from synthgen.dataset import people_v1
from synthgen.errors import DataError

STREET = Path(__file__).resolve().parents[2].parent / "shared" / "real-samples" / "street_people" / "people.json"


def _doc(**frame_extra):
    person = people_v1.person_record("a", [10, 20, 30, 80], [0.5, 0.2, 12.0], [1.0, 2.0], height_m=1.7)
    frame = people_v1.frame_record("f0", "images/f0.png", 64, 96, np.array([[50, 0, 31.5], [0, 50, 47.5], [0, 0, 1]]),
                                   [person], world_from_camera=np.eye(4), depth="depth/f0.exr", camera="cam",
                                   **frame_extra)
    return people_v1.people_document([frame])


def test_street_people_loads_as_is():
    if not STREET.is_file():
        pytest.skip(f"real samples not found at {STREET}")
    f = people_v1.load_people(STREET.parent)  # a folder means its people.json
    assert len(f.frames) == 9 and f.n_people == 22
    assert len({fr.camera for fr in f.frames}) == 3  # KITTI 2011_09_26, 2011_09_28, Argoverse
    argo = f.frames[6]
    assert argo.name == "argo_000000" and argo.image.is_file() and argo.depth.is_file()
    assert argo.world_from_camera is None and argo.dist is None
    p = argo.people[0]
    assert p.extra["lidar_n"] >= 1 and "height_m" in p.extra and p.ground_xy is None
    assert "dropped" in f.extra
    depth = people_v1.read_depth(argo)
    assert depth.shape == (514, 616) and np.isnan(depth).mean() > 0.9  # sparse LiDAR: holes are NaN
    assert 6.0 < np.nanmin(depth) and np.nanmax(depth) < 217.0


def test_write_and_read_back(tmp_path):
    path = people_v1.write_people(tmp_path / "people.json", _doc(sequence=0, frame=3))
    f = people_v1.load_people(path)
    (fr,) = f.frames
    assert fr.camera == "cam" and fr.extra == {"sequence": 0, "frame": 3}
    assert fr.image == (tmp_path / "images" / "f0.png").absolute()
    assert np.allclose(fr.people[0].centre_cam, [0.5, 0.2, 12.0]) and np.allclose(fr.people[0].ground_xy, [1, 2])
    assert people_v1.is_people_file(tmp_path) and not people_v1.is_people_file(tmp_path / "nope.json")
    with pytest.raises(ValueError, match="undocumented"):
        people_v1.person_record(1, [0, 0, 1, 1], [0, 0, 1], colour="red")


def _broken(doc):
    fr = doc["frames"][0]
    p = fr["people"][0]
    yield "missing key 'frames'", {k: v for k, v in doc.items() if k != "frames"}
    yield "expected 'people-v1'", doc | {"format": "people-v2"}
    yield "unknown key 'colour'", doc | {"frames": [fr | {"people": [p | {"colour": 1}]}]}
    yield "x1 > x0", doc | {"frames": [fr | {"people": [p | {"bbox": [30, 20, 10, 80]}]}]}
    yield "outside the 64x96 image", doc | {"frames": [fr | {"people": [p | {"bbox": [70, 20, 90, 80]}]}]}
    yield "z must be > 0", doc | {"frames": [fr | {"people": [p | {"centre_cam": [0, 0, -1]}]}]}
    yield "expected shape [3, 3]", doc | {"frames": [fr | {"K": [[1, 0], [0, 1]]}]}
    yield "not a rotation", doc | {"frames": [fr | {"world_from_camera": np.diag([2.0, 2, 2, 1]).tolist()}]}
    yield "appears twice", doc | {"frames": [fr | {"people": [p, p]}]}
    yield "non-empty list", doc | {"frames": []}
    yield "non-finite", json.loads(json.dumps(doc).replace("12.0", "NaN"))


def test_malformed_files_are_refused_with_one_line(tmp_path):
    good = _doc()
    path = tmp_path / "p.json"
    for needle, doc in _broken(good):
        path.write_text(json.dumps(doc))
        with pytest.raises(DataError) as exc:
            people_v1.load_people(path)
        msg = str(exc.value)
        assert needle in msg and "\n" not in msg and str(path) in msg, msg
    text = json.dumps(good)
    path.write_text(text[: len(text) // 2])  # truncated
    with pytest.raises(DataError, match="not valid JSON"):
        people_v1.load_people(path)
    assert people_v1.is_people_file(path)  # recognised (and then refused), not mistaken for another format


def test_export_people_boxes_and_centres(tmp_path):
    from synthgen.dataset import open_dataset
    from synthgen.testing import write_fake_dataset
    from synthgen.tools.exports import export

    root = write_fake_dataset(tmp_path / "ds", sequences=2, frames=2, width=32, height=24, people=2,
                              visible_fraction=True)
    result = export("people", root, tmp_path / "out", images="symlink")
    assert result.frames == 4 and result.details["cameras"] == 2
    f = people_v1.load_people(tmp_path / "out" / "people.json")
    metas = {(fr.sequence, fr.index): fr.meta for fr in open_dataset(root)}
    for fr in f.frames:
        meta = metas[(fr.extra["sequence"], fr.extra["frame"])]
        assert fr.camera == f"synthgen-{fr.extra['sequence']:04d}" and fr.image.exists() and fr.depth.exists()
        T = np.linalg.inv(fr.world_from_camera)
        assert np.allclose(T, meta["world_to_camera"])
        visible = {p["id"]: p for p in meta["people"] if p.get("bbox") is not None}
        assert sorted(int(p.id) for p in fr.people) == sorted(visible)
        for p in fr.people:
            m = visible[int(p.id)]
            assert np.allclose(p.bbox, np.asarray(m["bbox"]) - 0.5)  # continuous edges, pixel centres at integers
            assert np.allclose(p.ground_xy, m["position"][:2], atol=1e-4)
            centre = np.asarray(m["position"]) + [0, 0, m["height"] / 2]
            world = fr.world_from_camera[:3, :3] @ p.centre_cam + fr.world_from_camera[:3, 3]
            assert np.allclose(world, centre, atol=1e-3)


def test_ransac_ground_plane_recovers_height_and_tilt():
    rng = np.random.default_rng(0)
    pitch, h = math.radians(30.0), 6.0
    up = np.array([0.0, -math.cos(pitch), -math.sin(pitch)])  # world up in camera axes
    e1 = np.array([1.0, 0.0, 0.0])
    e2 = np.cross(up, e1)
    pts = -h * up + rng.uniform(-10, 10, (200, 1)) * e1 + rng.uniform(-20, 20, (200, 1)) * e2
    pts = pts[pts[:, 2] > 1.0] + rng.normal(0, 0.03, (int((pts[:, 2] > 1.0).sum()), 3))
    outliers = pts[:20] + up * rng.uniform(0.8, 1.5, (20, 1))  # e.g. feet hidden behind a car: read too high
    fit = fit_ground_plane(np.vstack([pts, outliers]))
    assert abs(fit.camera_height - h) < 0.05 and abs(fit.pitch_deg - 30.0) < 0.5 and abs(fit.roll_deg) < 0.5
    assert not fit.inliers[-20:].any()
    T = world_from_camera_on_ground(fit.normal, fit.offset)
    hh, pp = height_and_pitch(T)
    assert hh == pytest.approx(fit.camera_height) and pp == pytest.approx(fit.pitch_deg)
    ground = pts @ T[:3, :3].T + T[:3, 3]
    assert np.median(np.abs(ground[:, 2])) < 0.05
    with pytest.raises(ValueError, match="at least 3"):
        fit_ground_plane(pts[:2])
