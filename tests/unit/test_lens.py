"""The Brown–Conrady lens model and the pinhole-to-distorted resampling of ``--camera cctv``."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from synthgen.core import lens as lensmath
from synthgen.core.camera import Camera
from synthgen.render.cameras.lens import LensWarp, corner_radius, needed_pad, render_size, wide_camera

W, H = 64, 48
DISTS = [
    [-0.08, 0.0, 0.0, 0.0, 0.0],
    [-0.12, 0.02, 0.0008, -0.0005, 0.0],
    [0.05, 0.0, -0.0003, 0.0002, 0.0],      # pincushion
]


def camera(hfov: float = 80.0, width: int = W, height: int = H) -> Camera:
    return Camera(width, height, hfov, np.array([0.0, 0.0, 5.0]), 30.0, 25.0, 1.0)


@pytest.mark.parametrize("dist", DISTS)
def test_distortion_round_trips_on_a_grid(dist):
    # synthetic grid through the mapping and back, and agreement with OpenCV both ways
    K = camera().K
    u, v = np.meshgrid(np.linspace(-0.5, W - 0.5, 33), np.linspace(-0.5, H - 0.5, 25))
    distorted = np.stack([u.ravel(), v.ravel()], axis=1)
    pinhole = lensmath.undistort_pixels(distorted, K, dist)
    np.testing.assert_allclose(lensmath.distort_pixels(pinhole, K, dist), distorted, atol=1e-8)
    ocv = cv2.undistortPoints(distorted[:, None], K, np.array(dist), P=K)[:, 0]
    np.testing.assert_allclose(pinhole, ocv, atol=1e-2)      # OpenCV's default stops after 5 iterations
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-14)
    ocv = cv2.undistortPointsIter(distorted[:, None], K, np.array(dist), None, K, criteria)[:, 0]
    np.testing.assert_allclose(pinhole, ocv, atol=1e-6)
    # a camera-space point projects where cv2.projectPoints puts it
    cam = np.column_stack([(pinhole - K[:2, 2]) / K[0, 0], np.ones(len(pinhole))]) * 7.5
    ocv_uv = cv2.projectPoints(cam, np.zeros(3), np.zeros(3), K, np.array(dist))[0][:, 0]
    np.testing.assert_allclose(lensmath.project_distorted(cam, K, dist), ocv_uv, atol=1e-9)
    np.testing.assert_allclose(ocv_uv, distorted, atol=1e-7)


def test_barrel_pulls_the_corner_in_by_its_fraction():
    cam = camera()
    rc = corner_radius(W, H, cam.focal_px)
    for barrel in (0.02, 0.06, 0.2, -0.1):
        k1 = lensmath.k1_for_barrel(barrel, rc)
        r_u = rc / (1.0 - barrel)       # the pinhole ray the image corner sees
        r_d = np.hypot(*lensmath.distort_normalized(np.array([r_u, 0.0]), [k1, 0, 0, 0, 0]))
        assert r_d == pytest.approx(rc, rel=1e-12)
        assert lensmath.monotonic_radius([k1, 0, 0, 0, 0]) > r_u


def test_render_size_is_centred_and_covers_every_ray():
    assert render_size(W, H, (0.0, 0.0), (0.0, 0.0)) == (W, H)
    cw, ch = render_size(W, H, (0.0, 0.06), (-0.0005, 0.0005), max_hfov_deg=90.0)
    assert (cw - W) % 2 == 0 and (ch - H) % 2 == 0 and cw > W and ch > H
    rng = np.random.default_rng(0)
    for _ in range(20):
        hfov = rng.uniform(40.0, 90.0)
        cam = camera(hfov)
        k1 = lensmath.k1_for_barrel(rng.uniform(0.0, 0.06), corner_radius(W, H, cam.focal_px))
        dist = [k1, 0.0, rng.uniform(-5e-4, 5e-4), rng.uniform(-5e-4, 5e-4), 0.0]
        px, py = needed_pad(W, H, cam.K, dist)
        assert px <= (cw - W) / 2 - 1 and py <= (ch - H) / 2 - 1
        LensWarp(cam, dist, (cw, ch))     # raises if a ray falls outside the canvas


def test_wide_camera_keeps_pose_focal_and_principal_point():
    cam = camera()
    wide = wide_camera(cam, (W + 20, H + 14))
    assert wide.focal_px == pytest.approx(cam.focal_px, rel=1e-12)
    np.testing.assert_allclose(wide.K[:2, 2], cam.K[:2, 2] + [10, 7])
    np.testing.assert_array_equal(wide.world_to_camera, cam.world_to_camera)


def test_nearest_map_matches_opencv_and_labels_are_never_blended():
    cam = camera()
    dist = DISTS[1]
    canvas = render_size(W, H, (0.0, 0.08), (-0.001, 0.001))
    warp = LensWarp(cam, dist, canvas)
    rng = np.random.default_rng(1)
    ids = rng.integers(0, 40, (canvas[1], canvas[0])).astype(np.uint16)
    depth = rng.uniform(1.0, 90.0, (canvas[1], canvas[0])).astype(np.float32)
    depth[rng.random(depth.shape) < 0.2] = np.inf
    out_ids, out_depth = warp.warp_labels(ids), warp.warp_labels(depth)
    assert out_ids.shape == (H, W) and out_ids.dtype == np.uint16 and out_depth.dtype == np.float32
    assert set(np.unique(out_ids)) <= set(np.unique(ids))
    assert set(np.unique(out_depth)) <= set(np.unique(depth))        # every value is a rendered one
    assert np.isposinf(out_depth).any()
    # the pixel each output pixel takes is the nearest one to cv2.undistortPoints(pixel, K, dist, P=K)
    u, v = np.meshgrid(np.arange(W, dtype=np.float64), np.arange(H, dtype=np.float64))
    seen = cv2.undistortPointsIter(np.stack([u.ravel(), v.ravel()], 1)[:, None], cam.K, np.array(dist), None,
                                   cam.K, (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12))[:, 0]
    col = np.floor(seen[:, 0] + warp.offset[0] + 0.5).astype(int)
    row = np.floor(seen[:, 1] + warp.offset[1] + 0.5).astype(int)
    assert (ids[row, col].reshape(H, W) == out_ids).mean() > 0.999
    assert warp.hits.sum() == W * H


def test_zero_distortion_is_the_identity():
    cam = camera()
    warp = LensWarp(cam, lensmath.NO_DISTORTION, (W, H))
    assert warp.identity
    ids = np.arange(W * H, dtype=np.uint16).reshape(H, W)
    np.testing.assert_array_equal(warp.warp_labels(ids), ids)
    # zero distortion on a larger canvas is an exact crop
    big = LensWarp(cam, lensmath.NO_DISTORTION, (W + 8, H + 6))
    canvas = np.arange((W + 8) * (H + 6), dtype=np.int64).reshape(H + 6, W + 8)
    np.testing.assert_array_equal(big.warp_labels(canvas), canvas[3:3 + H, 4:4 + W])
    np.testing.assert_array_equal(big.crop_pinhole(canvas), canvas[3:3 + H, 4:4 + W])


def test_points_beyond_the_fold_are_not_in_view():
    cam = camera(hfov=90.0)
    k1 = lensmath.k1_for_barrel(0.25, corner_radius(W, H, cam.focal_px))
    warp = LensWarp(cam, [k1, 0.0, 0.0, 0.0, 0.0], render_size(W, H, (0.0, 0.25), (0.0, 0.0)))
    # far off-axis, the polynomial folds back into the image: such a point is not seen
    x = np.sqrt(1.0 / -k1) * 1.1          # r (1 + k1 r^2) < 0 beyond 1/sqrt(-k1): folded back into the image
    far = np.array([[x, 0.0, 1.0]])
    uv = warp.project(far)[0]
    assert 0 <= uv[0] < W and 0 <= uv[1] < H
    assert not warp.in_view(far)[0]
    assert warp.in_view(np.array([[0.1, 0.05, 1.0]]))[0]
    assert not warp.in_view(np.array([[0.1, 0.05, -1.0]]))[0]


def test_rgb_is_resampled_bilinearly_with_chromatic_aberration():
    cam = camera()
    canvas = render_size(W, H, (0.0, 0.06), (0.0, 0.0))
    flat = np.full((canvas[1], canvas[0], 3), 0.25, dtype=np.float32)
    warp = LensWarp(cam, DISTS[0], canvas, chromatic_aberration_px=1.0)
    np.testing.assert_allclose(warp.warp_rgb(flat), 0.25, atol=1e-6)
    ramp = np.tile(np.linspace(0.0, 1.0, canvas[0], dtype=np.float32)[None, :, None], (canvas[1], 1, 3))
    out = warp.warp_rgb(ramp)
    # red is sampled further out than green, blue further in: on the right edge red > green > blue
    assert out[H // 2, -1, 0] > out[H // 2, -1, 1] > out[H // 2, -1, 2]
