"""Flow from the motion pass (synthgen.render.flow): static and moving cameras, sky, occlusion."""

import numpy as np

from synthgen.core.camera import Camera, project, to_camera
from synthgen.render.flow import FlowCamera, flow_to

W, H = 40, 30


def _scene():
    camera = Camera(W, H, 60.0, np.array([0.0, 0.0, 1.6]), yaw_deg=0.0, pitch_deg=0.0)
    K, T = camera.K, camera.world_to_camera
    fc = FlowCamera.of(K, W, H)
    depth = np.full((H, W), 12.0, np.float32)   # a wall 12 m ahead (planar z), sky above row 8
    depth[:8] = np.inf
    return camera, fc, depth, np.zeros((H, W), np.uint16)


def test_static_camera_static_world_gives_exactly_zero():
    camera, fc, depth, inst = _scene()
    T = camera.world_to_camera
    flow, valid = flow_to(fc, depth, inst, np.zeros((H, W, 3)), T, T, depth, inst)
    assert flow.dtype == np.float32 and flow.shape == (H, W, 2)
    assert np.all(flow == 0) and np.all(valid == 255)


def test_moving_camera_matches_reprojection_and_the_sky_rotation():
    camera, fc, depth, inst = _scene()
    moved = Camera(W, H, 60.0, np.array([0.1, 0.3, 1.6]), yaw_deg=2.0, pitch_deg=1.0)
    T1, T2 = camera.world_to_camera, moved.world_to_camera
    flow, valid = flow_to(fc, depth, inst, np.zeros((H, W, 3)), T1, T2, depth, inst)
    v, u = np.mgrid[0:H, 0:W]
    pix = np.stack([u, v], -1).reshape(-1, 2).astype(float)
    rays = np.hstack([pix, np.ones((len(pix), 1))]) @ np.linalg.inv(camera.K).T
    # surfaces: back-project to world, project with the moved camera
    wall = np.isfinite(depth.ravel())
    world = (rays[wall] * 12.0 - T1[:3, 3]) @ T1[:3, :3]
    uv, _ = project(world, moved.K, T2)
    np.testing.assert_allclose(flow.reshape(-1, 2)[wall], uv - pix[wall], atol=1e-4)
    # sky: points at infinity move only with the rotation: K R2 R1^T K^-1 p
    Hm = moved.K @ T2[:3, :3] @ T1[:3, :3].T @ np.linalg.inv(camera.K)
    q = np.hstack([pix[~wall], np.ones(((~wall).sum(), 1))]) @ Hm.T
    np.testing.assert_allclose(flow.reshape(-1, 2)[~wall], q[:, :2] / q[:, 2:] - pix[~wall], atol=1e-4)
    assert np.abs(flow).max() > 1.0
    # a pixel whose point leaves the image is invalid
    end = pix + flow.reshape(-1, 2)
    out = (end[:, 0] < -0.5) | (end[:, 0] > W - 0.5) | (end[:, 1] < -0.5) | (end[:, 1] > H - 0.5)
    assert out.any() and not valid.ravel()[out].any()


def test_a_moving_person_and_occlusion():
    camera, fc, depth, inst = _scene()
    T = camera.world_to_camera
    depth[15:20, 10:14] = 6.0
    inst[15:20, 10:14] = 3
    move = np.zeros((H, W, 3))
    move[inst == 3] = [0.0, -0.5, 0.0]   # 0.5 m to the camera's right (world -y = camera +x)
    nxt_depth, nxt_inst = depth.copy(), inst.copy()
    nxt_depth[15:20, 10:14], nxt_inst[15:20, 10:14] = 12.0, 0
    shift = camera.K[0, 0] * 0.5 / 6.0
    lo = int(np.floor(10 + shift + 0.5))
    nxt_depth[15:20, lo:lo + 4], nxt_inst[15:20, lo:lo + 4] = 6.0, 3
    nxt_depth[15:17, lo:lo + 4] = 2.0                  # something in front of the person's top rows
    nxt_inst[15:17, lo:lo + 4] = 0
    flow, valid = flow_to(fc, depth, inst, move, T, T, nxt_depth, nxt_inst)
    np.testing.assert_allclose(flow[inst == 3][:, 0], shift, atol=1e-4)
    np.testing.assert_allclose(flow[inst == 3][:, 1], 0.0, atol=1e-4)
    assert not valid[15:17, 10:14].any() and valid[17:20, 10:14].all()
    assert np.all(flow[inst == 0] == 0)
    # wall pixels the person covers at t+1 are occluded; the rest of the wall row is not
    assert lo + 3 >= 14 and not valid[17:20, 14:lo + 4].any() and valid[17:20, lo + 4:].all()


def test_kitti_flow_png_encoding(tmp_path):
    import cv2

    from synthgen.dataset import format as fmt
    from synthgen.tools.exports.kitti import decode_flow, encode_flow

    flow = np.array([[[1.5, -2.25], [0.0, 0.0], [600.0, 0.0]]], np.float32)
    valid = np.array([[True, False, True]])
    png = encode_flow(flow, valid)
    assert png.dtype == np.uint16
    assert png[0, 0].tolist() == [1.5 * 64 + 32768, -2.25 * 64 + 32768, 1]
    assert png[0, 1].tolist() == [0, 0, 0] and png[0, 2].tolist() == [0, 0, 0]   # 600 px does not fit
    fmt.write_png(tmp_path / "f.png", png)
    back = cv2.imread(str(tmp_path / "f.png"), cv2.IMREAD_UNCHANGED)   # BGR on disk order: B = valid
    assert back[0, 0].tolist() == [1, -2.25 * 64 + 32768, 1.5 * 64 + 32768]
    f, v = decode_flow(back[..., ::-1])
    assert v.tolist() == [[True, False, False]] and f[0, 0].tolist() == [1.5, -2.25]
