import numpy as np
import pytest

from synthgen.core.camera import Camera, pixel_index, project, sample_cctv_camera, to_camera, unproject


def make(**kw):
    d = dict(width=320, height=240, hfov_deg=60.0, position=np.array([1.0, 2.0, 8.0]), yaw_deg=35.0,
             pitch_deg=30.0, roll_deg=2.0)
    d.update(kw)
    return Camera(**d)


def test_K_opencv_convention():
    cam = make()
    K = cam.K
    assert K[0, 2] == pytest.approx(159.5) and K[1, 2] == pytest.approx(119.5)
    assert K[0, 0] == pytest.approx(160 / np.tan(np.radians(30)))
    assert K[0, 0] == K[1, 1]


def test_rotation_is_proper_and_axes_follow_opencv():
    cam = make(roll_deg=0.0)
    R = cam.rotation
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    # z forward: points ahead along the optical axis have positive camera z and project to the centre
    forward = R[2]
    uv, z = project(cam.position + 10 * forward, cam.K, cam.world_to_camera)
    np.testing.assert_allclose(uv[0], [159.5, 119.5], atol=1e-9)
    assert z[0] == pytest.approx(10.0)
    # y down: a point above the axis projects to a smaller row
    uv_up, _ = project(cam.position + 10 * forward + np.array([0, 0, 1.0]), cam.K, cam.world_to_camera)
    assert uv_up[0, 1] < 119.5
    # pitch down: the optical axis descends
    assert forward[2] == pytest.approx(-np.sin(np.radians(30)))


def test_project_unproject_round_trip():
    cam = make()
    rng = np.random.default_rng(0)
    pts = cam.position + rng.uniform(-20, 20, size=(200, 3)) + 30 * cam.rotation[2]
    uv, z = project(pts, cam.K, cam.world_to_camera)
    back = unproject(uv, z, cam.K, cam.world_to_camera)
    np.testing.assert_allclose(back, pts, atol=1e-9)
    np.testing.assert_allclose(to_camera(pts, cam.world_to_camera)[:, 2], z)
    np.testing.assert_allclose(cam.camera_to_world @ cam.world_to_camera, np.eye(4), atol=1e-12)


def test_pixel_index_rounds_to_centres():
    np.testing.assert_array_equal(pixel_index(np.array([[0.49, -0.49], [0.5, 1.51]])), [[0, 0], [1, 2]])


def test_sampled_cctv_camera_aims_at_target_within_ranges():
    ranges = {"height_m": [3, 12], "pitch_deg": [15, 60], "hfov_deg": [40, 90], "roll_deg": [-3, 3],
              "azimuth_deg": [0, 360]}
    rng = np.random.default_rng(1)
    for _ in range(50):
        target = rng.uniform(-10, 10, 2)
        cam = sample_cctv_camera(320, 240, ranges, target, rng)
        assert 3 <= cam.position[2] <= 12 and 15 <= cam.pitch_deg <= 60 and 40 <= cam.hfov_deg <= 90
        uv, z = project(np.array([[*target, 0.0]]), cam.K, cam.world_to_camera)
        # roll turns about the axis, so the target stays at the image centre
        np.testing.assert_allclose(uv[0], [159.5, 119.5], atol=1e-6)
        assert z[0] > 0


def test_dict_round_trip():
    cam = make()
    again = Camera.from_dict(cam.to_dict())
    np.testing.assert_allclose(again.world_to_camera, cam.world_to_camera)
    np.testing.assert_allclose(again.K, cam.K)
