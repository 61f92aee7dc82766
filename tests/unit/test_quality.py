"""``--quality``: the presets resolve to the documented settings; ``--samples`` overrides."""

from __future__ import annotations

import re

import pytest

from synthgen.backends import RenderSettings
from synthgen.backends import quality as quality_module
from synthgen.backends.quality import DEFAULT_QUALITY, QUALITIES, get_quality
from synthgen.cli import build_parser
from synthgen.errors import UsageError
from synthgen.render.config import RenderConfig

#: What docs/performance.md and the module docstring promise.
DOCUMENTED = {
    "draft": dict(samples=1, denoise=True, denoising_input_passes="RGB_ALBEDO_NORMAL", denoising_prefilter="FAST",
                  denoising_quality="BALANCED", max_bounces=2, diffuse_bounces=1, glossy_bounces=1,
                  adaptive_threshold=0.0),
    "standard": dict(samples=4, denoise=True, denoising_input_passes="RGB_ALBEDO_NORMAL",
                     denoising_prefilter="FAST", denoising_quality="HIGH", max_bounces=2, diffuse_bounces=1,
                     glossy_bounces=1, adaptive_threshold=0.0),
    "final": dict(samples=256, denoise=True, denoising_input_passes="RGB_ALBEDO_NORMAL",
                  denoising_prefilter="ACCURATE", denoising_quality="HIGH", max_bounces=8, diffuse_bounces=4,
                  glossy_bounces=4, adaptive_threshold=0.005),
}


@pytest.mark.parametrize("name", list(DOCUMENTED))
def test_presets_resolve_to_the_documented_settings(name):
    assert get_quality(name).to_dict() == DOCUMENTED[name]


def test_docstring_table_matches_the_presets():
    rows = {m.group(1): m.groups()[1:] for m in re.finditer(
        r"^(draft|standard|final)\s+(\d+)\s+albedo\+normal, (\w+)\s+(\d+)\s+(\d+) / (\d+)\s+(\S+)",
        quality_module.__doc__, re.M)}
    assert set(rows) == set(QUALITIES)
    for name, (samples, prefilter, bounces, diffuse, glossy, threshold) in rows.items():
        q = QUALITIES[name]
        assert (int(samples), prefilter.upper(), int(bounces), int(diffuse), int(glossy)) == (
            q.samples, q.denoising_prefilter, q.max_bounces, q.diffuse_bounces, q.glossy_bounces)
        assert (0.0 if threshold == "off" else float(threshold)) == q.adaptive_threshold


def test_standard_is_the_default_everywhere():
    assert DEFAULT_QUALITY == "standard"
    assert RenderConfig().quality == "standard" and RenderConfig().samples is None
    assert RenderSettings(64, 48).rgb_quality() == QUALITIES["standard"]
    args = build_parser().parse_args(["render"])
    assert args.quality == "standard" and args.samples is None and args.device == "auto"


def test_samples_override_only_the_samples():
    q = get_quality("final", 8)
    assert q.samples == 8 and q.denoising_prefilter == "ACCURATE" and q.max_bounces == 8
    assert RenderSettings(64, 48, 2, quality="draft").rgb_quality().samples == 2
    assert RenderSettings(64, 48, quality=QUALITIES["final"]).rgb_quality() == QUALITIES["final"]


def test_dataset_json_records_quality_and_resolved_samples(tmp_path):
    d = RenderConfig(out=str(tmp_path / "o"), quality="draft").to_dict()
    assert d["quality"] == "draft" and d["samples"] == 1
    assert RenderConfig(out=str(tmp_path / "o"), samples=16).to_dict()["samples"] == 16


def test_unknown_quality_is_refused(tmp_path):
    with pytest.raises(UsageError, match="--quality 'ultra'"):
        RenderConfig(out=str(tmp_path / "o"), quality="ultra").validate()
    with pytest.raises(UsageError, match="--samples 0"):
        RenderConfig(out=str(tmp_path / "o"), samples=0).validate()
