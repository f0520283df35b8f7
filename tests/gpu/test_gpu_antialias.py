"""Anti-aliased renders on the GPU: parity with the reference's filtered kernels, statistics."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from spec_helpers import make_spec

from designer.gpu import GpuRenderer
from designer.params import noise_params, pixel_centers, pixel_filter
from designer.reference import render_slice
from designer.spec import parse_spec
from designer.spectrum import filtered_variance

pytestmark = pytest.mark.gl

# The filtered kernels take the same float32 truncation decision on both sides; the values
# differ by float32 vs float64 arithmetic of the envelopes and cosines (measured <= 9e-7).
PARITY_TOLERANCE = 1e-5


def _periodic_spec() -> Any:
    return parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 3,
            "name": "tile",
            "kernel": {"bandwidth": 8.0, "impulses_per_kernel": 32},
            "regions": [{"frequency": [10, 30], "orientation": [0, 360], "weight": 1.0}],
            "view": {"window": [0, 0, 1, 0.75], "periodic": True},
        }
    )


CASES = {
    "isotropic": (make_spec([((16, 16), (0, 360), 1.0)], seed=3), (0, 0, 4, 4), (128, 128)),
    "sector-mixture": (
        make_spec([((10, 20), (30, 60), 2.0), ((40, 60), (0, 360), 1.0)], seed=4),
        (-2, 1, 2, 5),
        (96, 40),  # pixels 2.4 times as tall as wide: an anisotropic filter
    ),
    "solid": (
        make_spec([((10, 20), (0, 360), 1.0, (-90, 90))], dimension="solid", z=0.3, seed=5),
        (0, 0, 4, 4),
        (128, 64),
    ),
    "surface": (
        make_spec([((10, 20), (0, 360), 1.0, (-30, 30))], dimension="surface", seed=6),
        (0, 0, 4, 4),
        (64, 128),
    ),
    "periodic": (_periodic_spec(), (0, 0, 3, 2.25), (120, 90)),
    "far-zoomed-out": (make_spec([((4, 8), (0, 360), 1.0)], seed=7), (0, 0, 40, 40), (64, 64)),
}


@pytest.mark.parametrize("name", list(CASES))
def test_parity_with_reference(renderer: GpuRenderer, name: str) -> None:
    spec, window, (width, height) = CASES[name]
    params = noise_params(spec)
    spacing = ((window[2] - window[0]) / width, (window[3] - window[1]) / height)
    pixel = pixel_filter(params, spacing)
    xs, ys = pixel_centers(window, width, height)
    depth = spec.view.z if params.dims == 3 else None
    cpu = render_slice(params, xs, ys, depth, pixel)
    gpu = renderer.render(spec, width, height, window, antialias=True)
    assert renderer.last_method == "direct"
    assert np.abs(cpu - gpu).max() <= PARITY_TOLERANCE
    plain = renderer.render(spec, width, height, window)
    assert np.abs(plain - gpu).max() > 0.05  # the filter changed the image
    if name == "far-zoomed-out":  # 10 nominal cells per pixel: a reach far beyond 2 cells
        assert min(pixel.reach) >= 6


def test_filtered_variance_matches_renders(renderer: GpuRenderer) -> None:
    # 8 seeds of 512^2 pixels over 8 x 8 units (F at half the Nyquist frequency): one render's
    # variance scatters by 1.1 % (measured), the 8-seed mean by 0.4 %; the truncated kernels
    # lower the variance by ~0.3 %. 2 % is beyond 4 standard errors.
    for regions in ([((16, 16), (0, 360), 1.0)], [((12, 20), (20, 50), 1.0)]):
        expected = filtered_variance(make_spec(regions), (1 / 128, 1 / 128))
        variances = [
            renderer.render(make_spec(regions, seed=seed), 512, 512, (0, 0, 8, 8), antialias=True)
            .astype(np.float64)
            .var()
            for seed in range(8)
        ]
        assert 0.4 < expected < 0.7
        assert float(np.mean(variances)) == pytest.approx(expected, rel=0.02)


def test_far_above_nyquist_fades(renderer: GpuRenderer) -> None:
    spec = make_spec([((100, 120), (0, 360), 1.0)], seed=9)
    window = (0, 0, 8, 8)  # 32 pixels per unit: Nyquist 16, the band 6-7 times above it
    aliased = renderer.render(spec, 256, 256, window)
    filtered = renderer.render(spec, 256, 256, window, antialias=True)
    assert 0.8 < aliased.var() < 1.2
    assert filtered.var() <= 0.01


def test_filtered_phasor_channels_match_reference(renderer: GpuRenderer) -> None:
    """The filter acts on the complex kernel, so phasor outputs filter too: the intensity
    (|Z| / sigma) of both backends agrees as the Gabor value does, and it is lower than the
    unfiltered intensity on average (the filter removes energy)."""
    from pathlib import Path

    from designer.spec import load_spec

    presets = Path(__file__).resolve().parents[2] / "presets"
    spec = load_spec(presets / "phasor-square-stripes.json")
    x0, y0, x1, y1 = spec.view.window
    window = (x0, y0, x0 + 8 * (x1 - x0), y0 + 8 * (y1 - y0))  # zoomed out 8 times
    params = noise_params(spec)
    pixel = pixel_filter(params, ((window[2] - window[0]) / 64, (window[3] - window[1]) / 64))
    xs, ys = pixel_centers(window, 64, 64)
    channels = ("intensity", "phase")
    cpu = render_slice(params, xs, ys, None, pixel, channels=channels)
    gpu = renderer.render(spec, 64, 64, window, antialias=True, channels=channels)
    assert np.abs(cpu[..., 0] - gpu[..., 0]).max() <= PARITY_TOLERANCE
    plain = renderer.render(spec, 64, 64, window, channels=channels)
    assert gpu[..., 0].mean() < 0.7 * plain[..., 0].mean()
