"""Metric values against hand computations on tiny arrays (numpy only)."""

import math

import numpy as np
import pytest

from training.eval.metrics import (METRIC_NAMES, MetricAccumulator, compute_metrics, eigen_crop_box, eigen_crop_mask,
                              format_table)

GT = np.array([[1.0, 2.0], [4.0, 8.0]])
PRED = np.array([[1.1, 1.5], [4.0, 15.0]])


def test_values_by_hand():
    m = compute_metrics(PRED, GT)
    # ratios max(p/g, g/p): 1.1, 1.333, 1.0, 1.875
    assert m["delta1"] == 0.5          # 1.1, 1.0 < 1.25
    assert m["delta2"] == 0.75         # + 1.333 < 1.5625
    assert m["delta3"] == 1.0          # + 1.875 < 1.953
    assert m["abs_rel"] == pytest.approx((0.1 / 1 + 0.5 / 2 + 0 + 7 / 8) / 4)
    assert m["sq_rel"] == pytest.approx((0.01 / 1 + 0.25 / 2 + 0 + 49 / 8) / 4)
    assert m["rmse"] == pytest.approx(math.sqrt((0.01 + 0.25 + 0 + 49) / 4))
    d = [math.log(1.1), math.log(0.75), 0.0, math.log(1.875)]
    assert m["rmse_log"] == pytest.approx(math.sqrt(sum(x * x for x in d) / 4))
    assert m["log10"] == pytest.approx(sum(abs(x) for x in d) / math.log(10) / 4)
    mean_d = sum(d) / 4
    assert m["silog"] == pytest.approx(math.sqrt(sum(x * x for x in d) / 4 - mean_d ** 2) * 100)
    assert m["n_pixels"] == 4


def test_perfect_prediction_and_constant_scale():
    m = compute_metrics(GT, GT)
    assert m["delta1"] == 1.0 and m["abs_rel"] == 0.0 and m["rmse"] == 0.0 and m["silog"] == 0.0
    # SILog is scale invariant: a constant factor leaves it 0 while abs_rel is 1
    m2 = compute_metrics(2 * GT, GT)
    assert m2["silog"] == pytest.approx(0.0, abs=1e-6) and m2["abs_rel"] == pytest.approx(1.0)
    assert m2["delta1"] == 0.0 and m2["delta3"] == 0.0  # ratio 2 > 1.25**3


def test_median_scaling():
    m = compute_metrics(3 * GT, GT, median_scaling=True)
    assert m["abs_rel"] == pytest.approx(0.0, abs=1e-12) and m["delta1"] == 1.0


def test_valid_mask_and_missing_gt_are_ignored():
    gt = np.array([[1.0, 2.0, np.inf], [4.0, 8.0, np.nan], [0.0, 5.0, 5.0]])
    pred = np.array([[1.1, 1.5, 7.0], [4.0, 15.0, 7.0], [7.0, 100.0, 7.0]])
    valid = np.ones((3, 3), bool)
    valid[2, 1:] = False
    m = compute_metrics(pred, gt, valid)
    ref = compute_metrics(PRED, GT)
    assert {k: m[k] for k in METRIC_NAMES} == pytest.approx({k: ref[k] for k in METRIC_NAMES})


def test_depth_caps():
    gt = np.array([[1.0, 2.0, 30.0]])
    pred = np.array([[1.0, 50.0, 30.0]])
    m = compute_metrics(pred, gt, max_depth=10.0)  # gt 30 dropped, pred 50 clipped to 10
    assert m["n_pixels"] == 2
    assert m["rmse"] == pytest.approx(math.sqrt((0 + 8.0 ** 2) / 2))
    m = compute_metrics(np.array([[0.0, 2.0]]), np.array([[0.5, 2.0]]), min_depth=0.25)
    assert m["abs_rel"] == pytest.approx((0.25 / 0.5) / 2)  # pred 0 clipped up to min_depth


def test_eigen_crop():
    assert eigen_crop_box(480, 640) == (45, 471, 41, 601)
    assert eigen_crop_box(240, 320) == (23, 236, 21, 301)
    assert eigen_crop_mask(480, 640).sum() == (471 - 45) * (601 - 41)
    gt = np.full((480, 640), 2.0)
    pred = gt.copy()
    pred[:45] = 20.0  # error outside the crop only
    assert compute_metrics(pred, gt, eigen_crop=True)["rmse"] == 0.0
    assert compute_metrics(pred, gt)["rmse"] > 0.0


def test_per_image_average_and_empty_images():
    acc = MetricAccumulator()
    acc.add(np.full((2, 2), 3.0), np.full((2, 2), 2.0))   # rmse 1
    acc.add(np.full((2, 2), 5.0), np.full((2, 2), 2.0))   # rmse 3
    assert acc.add(np.ones((2, 2)), np.full((2, 2), np.inf)) is None
    s = acc.summary()
    assert s["rmse"] == pytest.approx(2.0)  # mean of per-image values, not pooled sqrt(5)
    assert s["n_images"] == 2 and s["n_skipped"] == 1
    assert "rmse" in format_table(s)


def test_alignments_recover_scale_and_shift():
    from training.eval.metrics import align_prediction, bootstrap_ci

    rng = np.random.default_rng(0)
    g = rng.uniform(1.0, 9.0, 500)
    m = compute_metrics(g * 1.7, g, align="median")
    assert m["abs_rel"] == pytest.approx(0.0, abs=1e-12)
    assert compute_metrics(g * 1.7, g, median_scaling=True) == m
    # affine in disparity (what MiDaS-style models output up to): lsq recovers it exactly
    p = 1.0 / (0.5 / g + 0.1)
    assert compute_metrics(p, g, align="lsq")["abs_rel"] == pytest.approx(0.0, abs=1e-9)
    assert compute_metrics(p, g, align="median")["abs_rel"] > 0.05
    aligned, ab = align_prediction(p, g, "lsq", max_depth=10.0)
    assert ab["scale"] == pytest.approx(2.0) and ab["shift"] == pytest.approx(-0.2)
    # a negative fitted disparity is clamped at 1 / cap
    a2, _ = align_prediction(np.array([1.0, 2.0, 3.0]), np.array([3.0, 2.0, 1.0]), "lsq", max_depth=10.0)
    assert np.all(a2 <= 10.0) and np.all(a2 > 0)
    with pytest.raises(ValueError):
        compute_metrics(p, g, align="scale")
    mean, lo, hi = bootstrap_ci(g, 2000, seed=0)
    assert lo < mean < hi and (lo, hi) == bootstrap_ci(g, 2000, seed=0)[1:]  # fixed rng: reproducible
    se = g.std(ddof=1) / np.sqrt(g.size)
    assert hi - lo == pytest.approx(2 * 1.96 * se, rel=0.15)
    assert np.isnan(bootstrap_ci(np.array([np.nan]))[0])
