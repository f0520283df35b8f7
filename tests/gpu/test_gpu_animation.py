"""Animated noise on the GPU (spec version 4, ``animation``): parity with the CPU reference at
any time, on both methods and every dimension, with phasor channels, anti-aliasing and
periodic views; the still frame and loops bit for bit."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import pytest

from designer.gpu import GpuRenderer
from designer.params import SampleGrid
from designer.reference import render_slice
from designer.spec import NoiseSpec, load_spec, replace

pytestmark = pytest.mark.gl

PRESETS = Path(__file__).resolve().parent.parent.parent / "presets"
MOTIONS = {
    "free": {"phase_speed": 1.5, "drift": [0.3, -0.2]},
    "loop": {"phase_speed": 2.5, "loop": 2.0},
}
TIMES = (0.37, 1234.5, 98765.4321)


def animated(name: str, motion: str) -> NoiseSpec:
    return replace(load_spec(PRESETS / f"{name}.json"), animation=MOTIONS[motion])


def cpu(spec: NoiseSpec, size: tuple[int, int], t: float, **options: Any) -> np.ndarray:
    antialias = bool(options.pop("antialias", False))
    grid = SampleGrid.of(spec, *size, antialias=antialias, time=t)
    return render_slice(
        grid.params, grid.x_centers, grid.y_centers, grid.depth, grid.pixel_filter, **options
    )


@pytest.fixture(scope="module", params=["binned", "direct"])
def method_renderer(request: pytest.FixtureRequest, gl_context: moderngl.Context) -> Any:
    instance = GpuRenderer(gl_context, method=request.param)
    yield instance
    instance.release()


@pytest.mark.parametrize("motion", sorted(MOTIONS))
@pytest.mark.parametrize(
    "name", ["default", "solid-marble", "surface-plaster", "tileable-stone-floor"]
)
def test_gpu_matches_cpu_at_any_time(method_renderer: GpuRenderer, name: str, motion: str) -> None:
    spec = animated(name, motion)
    if motion == "loop" and spec.view.periodic:
        spec = replace(spec, animation={**MOTIONS[motion], "drift": [0.3, 0.1]})
    size = (72, 56)
    still = method_renderer.render(load_spec(PRESETS / f"{name}.json"), *size)
    assert np.array_equal(method_renderer.render(spec, *size, time=0.0), still)
    tolerance = 1e-3 if method_renderer.last_method == "binned" else 2e-5
    for t in TIMES:
        frame = method_renderer.render(spec, *size, time=t)
        assert np.abs(frame - cpu(spec, size, t)).max() < tolerance, t


@pytest.mark.parametrize("motion", sorted(MOTIONS))
def test_gpu_loop_and_phasor_channels(method_renderer: GpuRenderer, motion: str) -> None:
    spec = animated("phasor-sine-labyrinth", motion)
    names = ("value", "phase", "intensity")
    size = (64, 48)
    for t in (0.25, 77.125):
        frame = method_renderer.render(spec, *size, channels=names, time=t)
        expected = cpu(spec, size, t, channels=names)
        error = np.abs(frame - expected)
        error[..., 1] = np.minimum(error[..., 1], 1.0 - error[..., 1])  # phase wraps at 0/1
        intensity = expected[..., 2]
        # the phase and the profile are ill-defined where |Z| ~ 0: compare where it is not
        clear = intensity > 0.05
        assert error[..., 2].max() < 1e-3
        assert error[..., 1][clear].max() < 2e-3 and error[..., 0][clear].max() < 2e-2
        if motion == "loop":
            later = method_renderer.render(spec, *size, channels=names, time=t + 2.0)
            assert np.array_equal(later, frame)


def test_gpu_antialiased_frame_matches_cpu(renderer: GpuRenderer) -> None:
    spec = animated("default", "free")
    size = (48, 40)
    for t in (0.5, 4321.0):
        frame = renderer.render(spec, *size, antialias=True, time=t)
        assert np.abs(frame - cpu(spec, size, t, antialias=True)).max() < 2e-5


def test_gpu_periodic_loop_with_drift_is_exact(renderer: GpuRenderer) -> None:
    spec = replace(
        load_spec(PRESETS / "tileable-stone-floor.json"),
        animation={"phase_speed": 0.75, "drift": [0.4, -0.1], "loop": 3.0},
    )
    frame = renderer.render(spec, 64, 64, time=1.25)
    assert np.array_equal(renderer.render(spec, 64, 64, time=4.25), frame)
