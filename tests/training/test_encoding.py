"""Depth encoding round trips, sky handling and remap."""

import numpy as np
import pytest

from training.encoding import DepthEncoding, decode, encode, remap


@pytest.mark.parametrize("kind", ["linear", "log"])
def test_round_trip_numpy(kind):
    enc = DepthEncoding(kind, max_depth=20.0, min_depth=0.5)
    d = np.linspace(enc.lower, 20.0, 101, dtype=np.float32)
    e = encode(d, enc)
    assert e.dtype == np.float32 and e.min() == pytest.approx(-1.0) and e.max() == pytest.approx(1.0)
    assert np.all(np.diff(e) > 0)
    np.testing.assert_allclose(decode(e, enc), d, rtol=1e-5, atol=1e-5)


def test_linear_values_and_sky():
    enc = DepthEncoding("linear", max_depth=10.0)
    np.testing.assert_allclose(enc.encode(np.array([0.0, 5.0, 10.0, 25.0, np.inf, np.nan])),
                               [-1.0, 0.0, 1.0, 1.0, 1.0, 1.0])
    assert enc.decode(np.array([1.0, 3.0]))[1] == pytest.approx(10.0)  # decode clips input to [-1, 1]
    assert not enc.valid(np.array([np.inf, 12.0, 0.0])).any() and enc.valid(np.array([10.0]))[0]


def test_log_values():
    enc = DepthEncoding("log", max_depth=10.0, min_depth=0.1)
    np.testing.assert_allclose(enc.encode(np.array([0.1, 1.0, 10.0, 0.01])), [-1.0, 0.0, 1.0, -1.0], atol=1e-6)


@pytest.mark.parametrize("kind", ["linear", "log"])
def test_round_trip_torch(kind):
    torch = pytest.importorskip("torch")
    enc = DepthEncoding(kind, max_depth=40.0, min_depth=0.2)
    d = torch.linspace(enc.lower, 40.0, 50)
    torch.testing.assert_close(enc.decode(enc.encode(d)), d, rtol=1e-5, atol=1e-4)
    assert enc.encode(torch.tensor([float("inf")])).item() == 1.0
    np.testing.assert_allclose(enc.encode(d).numpy(), enc.encode(d.numpy()), atol=1e-6)


def test_remap_to_another_max_depth():
    src, dst = DepthEncoding("linear", 20.0), DepthEncoding("linear", 10.0)
    d = np.array([0.0, 5.0, 10.0, 15.0])
    e = remap(src.encode(d), src, dst)
    np.testing.assert_allclose(dst.decode(e), [0.0, 5.0, 10.0, 10.0], atol=1e-5)  # 15 m saturates
    np.testing.assert_allclose(remap(e, dst, dst), e)


def test_dict_round_trip_and_validation():
    enc = DepthEncoding("log", 12.5, 0.3)
    assert DepthEncoding.from_dict(enc.to_dict()) == enc
    with pytest.raises(ValueError):
        DepthEncoding("cubic", 10.0)
    with pytest.raises(ValueError):
        DepthEncoding("log", 10.0, min_depth=0.0)
