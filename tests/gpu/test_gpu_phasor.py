"""Phasor outputs and extra channels on the GPU against the numpy reference.

Parity rule. The GPU sums ``Z`` in float32 (the binned records keep the weight to 2^-17), so
``Z / sigma`` agrees with the reference to an absolute ``EPS`` per component (measured on
llvmpipe over these specs: 4.8e-5 binned, 2.6e-6 direct; the bounds below are 2x and 10x
that). An error ``EPS`` in ``Z`` moves ``arg Z`` by at most ``EPS / |Z|``, so:

- intensity ``|Z| / sigma`` agrees within ``EPS``;
- phase agrees on the circle within ``EPS / (2 pi |Z / sigma|)`` turns, i.e. the circular
  difference times ``2 pi`` times the intensity is below ``EPS`` (low-intensity points, where
  the angle is ill-defined, are held to the same bound on ``Z``, not excused);
- the value of a continuous profile (sine, triangle) moves by at most its slope (1, 2 / pi)
  times that angle; square and sawtooth are discontinuous where ``arg Z`` crosses a jump
  (``+-pi``, and 0 for square), so their value is compared only where the reference's
  ``arg Z`` is farther than twice that angle from every jump (elsewhere the two may fall on
  either side), and must then agree to rounding; the excluded points are checked to be rare
  (``tests/phasor_helpers.py`` holds this rule; the GPU goldens test of the phasor presets
  uses it too).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray
from phasor_helpers import check_value_parity

import designer
from designer.gpu import GpuRenderer
from designer.phasor import PROFILES
from designer.spec import NoiseSpec, parse_spec, replace

pytestmark = pytest.mark.gl

ALL = ("value", "phase", "intensity")
EPS = {"binned": 1e-4, "direct": 3e-5}

SPECS: dict[str, dict[str, Any]] = {
    "ring": {
        "seed": 4,
        "kernel": {"bandwidth": 6, "impulses_per_kernel": 64},
        "regions": [{"frequency": [16, 22], "orientation": [0, 360]}],
    },
    "lagae": {  # the contract's demo, anisotropic (45 degrees), in pixel units
        "seed": 1,
        "kernel": {"bandwidth": 0.05, "impulses_per_kernel": 64},
        "regions": [{"frequency": [0.0625, 0.0625], "orientation": [45, 45]}],
        "view": {"window": [0, 0, 96, 80]},
    },
    "periodic": {
        "seed": 9,
        "kernel": {"bandwidth": 8, "impulses_per_kernel": 48},
        "regions": [{"frequency": [12, 12], "orientation": [20, 20]}],
        "view": {"window": [0, 0, 1, 1], "periodic": True},
    },
    "solid": {
        "seed": 2,
        "dimension": "solid",
        "kernel": {"bandwidth": 10, "impulses_per_kernel": 64},
        "regions": [{"frequency": [10, 14], "orientation": [0, 360], "elevation": [-90, 90]}],
        "view": {"z": 0.37},
    },
    "surface": {
        "seed": 6,
        "dimension": "surface",
        "kernel": {"bandwidth": 10, "impulses_per_kernel": 64},
        "regions": [{"frequency": [10, 14], "orientation": [0, 120], "elevation": [-40, 40]}],
        "view": {"z": -0.2},
    },
}


def _spec(name: str, profile: str | None = None) -> NoiseSpec:
    data = {"format": "gabor-noise-spec", "version": 3, "name": name, **SPECS[name]}
    spec = parse_spec(data)
    if profile is not None:
        spec = replace(spec, output={"mode": "phasor", "profile": profile})
    return spec


@pytest.mark.parametrize("method", ["binned", "direct"])
@pytest.mark.parametrize("name", list(SPECS))
def test_channels_match_the_reference(gl_context: Any, name: str, method: str) -> None:
    renderer = GpuRenderer(gl_context, method=method)  # type: ignore[arg-type]
    try:
        for profile in PROFILES:
            spec = _spec(name, profile)
            gpu = renderer.render(spec, 96, 80, channels=ALL)
            cpu = designer.render(spec, 96, 80, backend="cpu", channels=ALL)
            assert gpu.shape == cpu.shape == (80, 96, 3) and gpu.dtype == np.float32
            assert renderer.last_method == method
            _check_parity(gpu, cpu, profile, EPS[method])
    finally:
        renderer.release()


def _check_parity(
    gpu: NDArray[np.float32], cpu: NDArray[np.float32], profile: str, eps: float
) -> None:
    intensity = cpu[..., 2].astype(np.float64)
    assert np.max(np.abs(gpu[..., 2] - cpu[..., 2])) < eps
    turns = (gpu[..., 1] - cpu[..., 1]).astype(np.float64)
    circular = np.abs(turns - np.round(turns))
    assert np.max(2 * math.pi * circular * intensity) < eps
    compared = check_value_parity(
        gpu[..., 0], cpu[..., 0], cpu[..., 1], cpu[..., 2], profile, eps
    )
    assert compared > 0.99, f"{profile}: too many points near a jump ({1 - compared:.2%})"
    values = gpu[..., 0]
    assert values.min() >= -1.0 and values.max() <= 1.0
    if profile == "square":
        assert set(np.unique(values).tolist()) == {-1.0, 1.0}


def test_gabor_value_is_unchanged_and_channels_come_from_one_pass(renderer: GpuRenderer) -> None:
    spec = _spec("ring")
    plain = renderer.render(spec, 64, 48)
    assert plain.shape == (48, 64)
    out = renderer.render(spec, 64, 48, channels=("phase", "value", "intensity"))
    assert out.shape == (48, 64, 3)
    # the complex program's Re Z is the plain program's sum, operation for operation
    assert np.array_equal(out[..., 1], plain)
    # Re Z from the phase and intensity channels is the Gabor noise (float32 rounding)
    real = out[..., 2] * np.cos(2 * math.pi * (out[..., 0].astype(np.float64) - 0.5))
    assert np.max(np.abs(real - plain)) < 1e-4
    single = renderer.render(spec, 64, 48, channels=("value",))
    assert single.shape == (48, 64, 1) and np.array_equal(single[..., 0], plain)


def test_phasor_value_alone_and_tiles(gl_context: Any) -> None:
    spec = _spec("ring", "sawtooth")
    whole = GpuRenderer(gl_context)
    tiled = GpuRenderer(gl_context, tile_size=(40, 24))
    try:
        value = whole.render(spec, 100, 70)
        assert value.shape == (70, 100)
        assert np.array_equal(tiled.render(spec, 100, 70), value)  # seamless tiles
        channels = tiled.render(spec, 100, 70, channels=("intensity", "value"))
        assert np.array_equal(channels[..., 1], value)
        assert np.array_equal(channels[..., 0], whole.render(spec, 100, 70, channels=ALL)[..., 2])
    finally:
        whole.release()
        tiled.release()


def test_api_render_passes_channels_to_the_gpu() -> None:
    spec = _spec("lagae", "square")
    out = designer.render(spec, 32, 32, backend="gpu", channels=("value", "phase"))
    assert out.shape == (32, 32, 2)
    assert set(np.unique(out[..., 0]).tolist()) <= {-1.0, 1.0}
    with pytest.raises(ValueError, match="channels: 'hue' is not allowed"):
        designer.render(spec, 8, 8, backend="gpu", channels=("hue",))
