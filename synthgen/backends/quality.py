"""``--quality``: the Cycles RGB settings that go together, declared once.

==========  =======  ==========================  ============  ============  ==========
quality     samples  denoising (OIDN)            max bounces   diffuse/      adaptive
                                                               glossy        threshold
==========  =======  ==========================  ============  ============  ==========
draft       1        albedo+normal, fast         2             1 / 1         off
                     prefilter, balanced
standard    4        albedo+normal, fast         2             1 / 1         off
                     prefilter, high
final       256      albedo+normal, accurate     8             4 / 4         0.005
                     prefilter, high
==========  =======  ==========================  ============  ============  ==========

``standard`` is the default.  ``--samples N`` replaces only the samples of the
chosen quality.  ``final`` is the reference the others are measured against
(``benchmarks/render_quality.py``, ``docs/performance.md``): at 256x256 with 200
people, ``standard`` is within about 30 dB PSNR of it at a 20th of the time.

Why these values: below about 8 samples the noise OpenImageDenoise leaves is
far larger than the bias of stopping after two bounces, so ``draft`` and
``standard`` trace short paths (measured: 4 spp with 2 bounces and with 4
bounces give the same PSNR against a 1024-spp reference with 8 bounces, and the
short paths take 40% less time).  The fast prefilter denoises the albedo and
normal guides with the colour in one pass; the accurate one filters each guide
first, which costs about as much again as the main filter.  Adaptive sampling
only helps at tens of samples and more.

Ground truth is never affected: it is one unfiltered sample per pixel with no
bounces, whatever the quality.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

from synthgen.errors import UsageError


@dataclass(frozen=True)
class Quality:
    """Cycles settings of the RGB render.

    Attributes
    ----------
    samples : int
        Samples per pixel.
    denoise : bool
        Run OpenImageDenoise on the result.
    denoising_input_passes : str
        Guides OIDN uses: ``RGB_ALBEDO_NORMAL`` (albedo and normal) throughout.
    denoising_prefilter : str
        ``FAST`` (guides filtered with the colour) or ``ACCURATE`` (each guide denoised first).
    denoising_quality : str
        OIDN's model: ``BALANCED`` or ``HIGH``.
    max_bounces, diffuse_bounces, glossy_bounces : int
        Path length limits (total, diffuse, glossy).
    adaptive_threshold : float
        Noise level at which adaptive sampling stops a pixel; 0 = adaptive sampling off.
    """

    samples: int
    denoise: bool
    denoising_input_passes: str
    denoising_prefilter: str
    denoising_quality: str
    max_bounces: int
    diffuse_bounces: int
    glossy_bounces: int
    adaptive_threshold: float

    def with_samples(self, samples: int | None) -> "Quality":
        """This quality with ``samples`` replaced (``None`` keeps the quality's own)."""
        return self if samples is None else replace(self, samples=int(samples))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


#: The ``--quality`` table (see the module docstring); the one place these values live.
QUALITIES: dict[str, Quality] = {
    "draft": Quality(samples=1, denoise=True, denoising_input_passes="RGB_ALBEDO_NORMAL",
                     denoising_prefilter="FAST", denoising_quality="BALANCED",
                     max_bounces=2, diffuse_bounces=1, glossy_bounces=1, adaptive_threshold=0.0),
    "standard": Quality(samples=4, denoise=True, denoising_input_passes="RGB_ALBEDO_NORMAL",
                        denoising_prefilter="FAST", denoising_quality="HIGH",
                        max_bounces=2, diffuse_bounces=1, glossy_bounces=1, adaptive_threshold=0.0),
    "final": Quality(samples=256, denoise=True, denoising_input_passes="RGB_ALBEDO_NORMAL",
                     denoising_prefilter="ACCURATE", denoising_quality="HIGH",
                     max_bounces=8, diffuse_bounces=4, glossy_bounces=4, adaptive_threshold=0.005),
}
#: ``--quality`` when none is given.
DEFAULT_QUALITY = "standard"


def get_quality(name: str, samples: int | None = None) -> Quality:
    """The settings of quality ``name``, with ``samples`` overriding its samples when given.

    Raises
    ------
    UsageError
        ``name`` is not in :data:`QUALITIES`.
    """
    try:
        quality = QUALITIES[name]
    except KeyError:
        raise UsageError(f"--quality {name!r}: expected one of {', '.join(QUALITIES)}") from None
    return quality.with_samples(samples)
