import numpy as np

from synthgen.core.camera import Camera, to_camera
from synthgen.scene.model import PersonGeometry
from synthgen.render.silhouette import silhouette_counts


def _quad(pid, corners):
    v = np.asarray(corners, dtype=float)
    return PersonGeometry(pid, v, np.array([[0, 1, 2], [0, 2, 3]]), np.full((4, 4), 255, np.uint8),
                          np.zeros(2, dtype=np.int64), ["matte"], {})


#: The cameras of these tests: 64x48 at the origin, looking along +x (y left, z up).
CAM = Camera(64, 48, 60.0, np.array([0.0, 0.0, 0.0]), yaw_deg=0.0, pitch_deg=0.0)
K, T = CAM.K, CAM.world_to_camera


def _rect(pid, u0, u1, v0, v1, dist=10.0):
    """A person quad covering pixels u0..u1, v0..v1 at ``dist`` metres in front of CAM."""
    f = K[0, 0]

    def w(u, v):
        return [dist, -(u - K[0, 2]) * dist / f, -(v - K[1, 2]) * dist / f]
    return _quad(pid, [w(u0, v0), w(u1, v0), w(u1, v1), w(u0, v1)])


def test_counts_pixel_centres_of_a_facing_rectangle_small_and_large():
    def rect(pid, dist, u0, u1, v0, v1):
        return _rect(pid, u0, u1, v0, v1, dist)

    small = rect(1, 10.0, 10.2, 14.8, 5.3, 8.7)      # covers columns 11..14, rows 6..8 -> 12 px
    large = rect(2, 2.0, -20.5, 30.5, 3.5, 40.5)     # columns 0..30, rows 4..40, past the left border
    counts = silhouette_counts([small, large], K, T, 64, 48)
    assert counts[1] == (12, False)
    pixels, truncated = counts[2]
    assert abs(pixels - 31 * 37) <= 37 and truncated      # large triangles: exact up to 1/16 px rounding


def test_people_off_the_image_count_nothing_and_are_not_truncated():
    rect = _rect
    people = [rect(1, -30.0, -0.6, 5.0, 20.0),        # left of the image, right edge short of column 0
              rect(2, 63.4, 90.0, 5.0, 20.0),         # right of the last column centre (63)
              rect(3, 10.0, 20.0, -40.0, -0.2),       # above
              rect(4, 10.0, 20.0, 47.3, 80.0),        # below the last row centre (47)
              rect(5, -30.0, 0.0, 5.0, 7.5),          # touches column 0's centres: rows 5..7
              _quad(6, [[-5.0, 1.0, 1.0], [-5.0, -1.0, 1.0], [-5.0, -1.0, -1.0], [-5.0, 1.0, -1.0]])]  # behind
    counts = silhouette_counts(people, K, T, 64, 48)
    assert counts[1] == counts[2] == counts[3] == counts[4] == counts[6] == (0, False)
    assert counts[5] == (3, True)


def test_lens_truncation_tested_for_all_people_at_once_is_each_persons_own():
    rect, f = _rect, K[0, 0]

    def in_view(points, near):   # a stand-in lens that shows only the left half of the image
        uv = points[:, :2] / points[:, 2:3] * f + K[:2, 2]
        return (points[:, 2] > near) & (uv[:, 0] <= 31.5)

    people = [rect(1, 5.0, 20.0, 5.0, 20.0), rect(2, 25.0, 40.0, 5.0, 20.0), rect(3, -30.0, -0.6, 5.0, 20.0),
              rect(4, 2.0, 9.0, 30.0, 40.0)]
    counts = silhouette_counts(people, K, T, 64, 48, in_view=in_view)
    assert counts == {p.id: silhouette_counts([p], K, T, 64, 48, in_view=in_view)[p.id] for p in people}
    assert [counts[i][1] for i in (1, 2, 3, 4)] == [False, True, False, False]
    cams = [to_camera(p.vertices, T) for p in people]
    assert silhouette_counts(people, K, T, 64, 48, in_view=in_view, camera_points=cams) == counts
