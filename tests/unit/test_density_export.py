"""synthgen export density: head points and density maps that sum to the visible-head count."""

import json

import numpy as np
import pytest

from synthgen.cli import main
from synthgen.dataset import open_dataset
from synthgen.render.annotate import visible_heads
from synthgen.testing import write_fake_dataset, write_frame, write_header
from synthgen.tools.exports import export
from synthgen.tools.exports.density import adaptive_sigmas, density_map, head_points


def test_border_gaussians_are_normalised_over_the_image():
    points = np.array([[0.0, 0.0], [31.0, 23.0], [-2.0, 10.0], [15.3, 11.7], [16.0, 12.2]])
    for sigmas in (4.0, adaptive_sigmas(points), 15.0):
        d = density_map(points, sigmas, (24, 32))
        assert d.dtype == np.float32 and d.shape == (24, 32)
        assert abs(float(d.sum(dtype=np.float64)) - len(points)) < 1e-4
    # far outside (beyond 4 sigma): contributes nothing
    assert density_map(np.array([[-100.0, 5.0]]), 4.0, (24, 32)).sum() == 0


def test_adaptive_sigma_is_beta_times_the_mean_neighbour_distance():
    points = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]])
    s = adaptive_sigmas(points)
    np.testing.assert_allclose(s, 0.3 * (10 + 10 + np.sqrt(200)) / 3)
    assert adaptive_sigmas(points[:1]).tolist() == [4.0]


def _heads_frame(root, seq, frame, heads):
    depth = np.full((24, 32), 10.0, np.float32)
    instance = np.zeros((24, 32), np.uint16)
    people = []
    for pid, (u, v, flag) in enumerate(heads, start=1):
        if flag == "visible":
            instance[int(round(v)), int(round(u))] = pid
        people.append({"id": pid, "head": [u, v, flag]})
    meta = write_frame(root, seq, frame, depth, instance, people=people)
    return meta


def test_export_density_writes_points_and_maps_summing_to_the_count(tmp_path):
    root = tmp_path / "ds"
    write_header(root, 32, 24)
    heads = [(0.2, 0.4, "visible"), (31.0, 23.0, "visible"), (12.5, 8.0, "visible"), (13.0, 9.0, "occluded"),
             (-40.0, 3.0, "outside"), (20.0, 12.0, "visible")]
    _heads_frame(root, 0, 0, heads)
    _heads_frame(root, 0, 1, [(5.0, 5.0, "occluded")])
    assert main(["export", "density", str(root), "--out", str(tmp_path / "d"), "--quiet"]) == 0
    out = tmp_path / "d"
    meta = open_dataset(root).frames()[0].meta
    want = 4
    assert len(head_points(meta)) == want
    for folder in ("density_fixed", "density_adaptive"):
        d = np.load(out / folder / "0000_000000.npy")
        assert d.shape == (24, 32) and d.dtype == np.float32
        assert abs(float(d.sum(dtype=np.float64)) - want) <= 0.01 * want
        assert np.load(out / folder / "0000_000001.npy").sum() == 0
    pts = np.loadtxt(out / "ground_truth" / "0000_000000.txt").reshape(-1, 2)
    np.testing.assert_allclose(pts, [[0.2, 0.4], [31.0, 23.0], [12.5, 8.0], [20.0, 12.0]], atol=1e-3)
    from scipy.io import loadmat

    mat = loadmat(out / "ground_truth" / "GT_0000_000000.mat")
    np.testing.assert_allclose(mat["image_info"][0, 0][0, 0][0], pts, atol=1e-3)   # the ShanghaiTech reader's path
    assert int(mat["image_info"][0, 0][0, 0][1][0, 0]) == want
    index = json.loads((out / "density.json").read_text())
    assert [f["count"] for f in index["frames"]] == [want, 0]
    assert (out / "images" / "0000_000000.png").is_file()
    if index["h5"]:
        import h5py

        with h5py.File(out / "density_adaptive" / "0000_000000.h5") as f:
            np.testing.assert_array_equal(f["density"][...], np.load(out / "density_adaptive" / "0000_000000.npy"))


def test_older_datasets_fall_back_to_the_head_joint(tmp_path):
    root = write_fake_dataset(tmp_path / "ds", sequences=1, frames=1, joints=True)
    meta = open_dataset(root).frames()[0].meta
    flags = [p["joints_2d"][1][2] for p in meta["people"]]
    assert len(head_points(meta)) == flags.count("visible")
    export("density", root, tmp_path / "d")


def test_visible_heads_counts_visible_head_points():
    people = [{"head": [1, 2, "visible"]}, {"head": [1, 2, "occluded"]}, {"head": [1, 2, "self_occluded"]}, {}]
    assert visible_heads(people) == 1


def test_verify_checks_the_head_count(tmp_path):
    from synthgen.dataset.verify import verify_dataset

    root = tmp_path / "ds"
    write_header(root, 32, 24)
    meta = _heads_frame(root, 0, 0, [(3.0, 4.0, "visible"), (9.0, 9.0, "occluded")])
    meta["visible_heads"] = 1
    from synthgen.dataset import format as fmt

    fmt.write_json(fmt.pass_path(root, 0, 0, "meta"), meta)
    assert not [p for p in verify_dataset(root).problems if "head" in str(p)]
    meta["visible_heads"] = 2
    fmt.write_json(fmt.pass_path(root, 0, 0, "meta"), meta)
    assert [p for p in verify_dataset(root).problems if "visible_heads 2" in str(p)]
