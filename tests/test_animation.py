"""Noise in time (spec version 4, ``animation``) on the CPU reference: the spec section, the
still frame, exact loops, the phase term's precision, drift, the temporal correlation against
its theory, each frame's spectrum, and ``render --time / --frames`` (videos, sequences).

GPU parity lives in ``tests/gpu/test_gpu_animation.py``.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from spec_helpers import make_spec
from typer.testing import CliRunner

from designer import evaluate, render
from designer import spectrum as sp
from designer.animation import Motion, motion_of, time_phases, time_uniform
from designer.cli import app
from designer.params import noise_params, pixel_centers
from designer.prng import cell_seed, lcg_jump, pcg, to_unit_float
from designer.reference import generate_impulses, render_slice
from designer.spec import NoiseSpec, SpecError, dumps_spec, load_spec, parse_spec, replace

PRESETS = Path(__file__).resolve().parent.parent / "presets"


def animated(spec: NoiseSpec, **animation: Any) -> NoiseSpec:
    """``spec`` with an ``animation`` section."""
    return replace(spec, animation=animation)


def periodic(spec: NoiseSpec, side: float = 1.0) -> NoiseSpec:
    """``spec`` made periodic over ``[0, side]^2``."""
    return replace(spec, view={"window": [0.0, 0.0, side, side], "periodic": True})


# --------------------------------------------------------------------------------------------
# the spec section


def test_animation_section_is_written_and_round_trips() -> None:
    spec = load_spec(PRESETS / "default.json")
    assert json.loads(dumps_spec(spec))["animation"] == {"phase_speed": 0.0, "drift": [0.0, 0.0]}
    moving = animated(spec, phase_speed=1.5, drift=[0.25, -0.5], loop=None)
    data = json.loads(dumps_spec(moving))
    assert data["animation"] == {"phase_speed": 1.5, "drift": [0.25, -0.5]}
    assert parse_spec(dumps_spec(moving)) == moving
    assert motion_of(spec) is None


@pytest.mark.parametrize(
    ("animation", "message"),
    [
        ({"phase_speed": -1}, "animation.phase_speed: -1 is out of range; allowed: >= 0"),
        ({"loop": 0}, "animation.loop: 0 is out of range; allowed: > 0"),
        ({"loop": -2.5}, "animation.loop: -2.5 is out of range; allowed: > 0"),
        ({"drift": [1]}, "animation.drift: [1] has 1 item; expected 2: [vx, vy]"),
        ({"spin": 1}, "animation.spin: "),
        ({"loop": 2, "drift": [1, 0]}, "animation.drift: a drift cannot loop on a view that"),
    ],
)
def test_bad_animation_is_one_line_naming_the_field(
    animation: dict[str, Any], message: str
) -> None:
    spec = load_spec(PRESETS / "default.json")
    with pytest.raises(SpecError) as caught:
        replace(spec, animation=animation)
    lines = caught.value.lines()
    assert len(lines) == 1
    assert lines[0].startswith(f"<spec>: {message}"), lines


def test_periodic_loop_rounds_the_drift_to_whole_periods() -> None:
    spec = periodic(load_spec(PRESETS / "default.json"), 2.0)
    moving = animated(spec, drift=[0.3, -0.9], loop=5.0)
    motion = motion_of(moving, spec.view.period)
    assert motion is not None
    assert motion.drift == pytest.approx((0.4, -0.8))  # 1.5 -> 2 and -4.5 -> -4 periods (of 2)


# --------------------------------------------------------------------------------------------
# the still frame and the draws


@pytest.mark.parametrize("preset", ["default", "solid-marble", "surface-plaster", "stone"])
def test_time_zero_is_the_still_noise_bit_for_bit(preset: str) -> None:
    spec = load_spec(PRESETS / f"{preset}.json")
    moving = animated(spec, phase_speed=2.0, drift=[0.5, 0.25])
    still = render(spec, 48, 40, backend="cpu")
    assert np.array_equal(render(moving, 48, 40, backend="cpu", time=0.0), still)
    assert np.array_equal(render(moving, 48, 40, backend="cpu"), still)
    filtered = render(spec, 48, 40, backend="cpu", antialias=True)
    assert np.array_equal(render(moving, 48, 40, backend="cpu", antialias=True), filtered)
    points = np.random.default_rng(1).uniform(0, 1, (50, 2))
    assert np.array_equal(evaluate(moving, points, time=0.0), evaluate(spec, points))
    assert not np.array_equal(render(moving, 48, 40, backend="cpu", time=0.5), still)


def test_time_zero_phasor_channels_bit_for_bit() -> None:
    spec = load_spec(PRESETS / "phasor-sine-labyrinth.json")
    moving = animated(spec, phase_speed=1.0)
    names = ["value", "phase", "intensity"]
    still = render(spec, 32, 32, backend="cpu", channels=names)
    assert np.array_equal(render(moving, 32, 32, backend="cpu", channels=names, time=0), still)


def test_animation_leaves_every_version_3_draw_unchanged() -> None:
    spec = load_spec(PRESETS / "default.json")
    moving = animated(spec, phase_speed=3.0)
    cells = np.array([[0, 0], [5, -3], [-40, 17]])
    still = generate_impulses(noise_params(spec), cells)
    frame = generate_impulses(noise_params(moving).at_time(1.25), cells)
    for field in ("cell_count", "position", "weight", "frequency"):
        assert np.array_equal(getattr(still, field), getattr(frame, field)), field
    assert still.time_phase is None
    assert frame.time_phase is not None and frame.time_phase.shape == still.weight.shape


def test_speed_draws_are_uniform_and_independent_of_the_weights() -> None:
    spec = make_spec([((16, 16), (0, 360), 1.0)], impulses=256.0)
    params = noise_params(spec)
    cells = np.stack(np.meshgrid(np.arange(60), np.arange(60)), axis=-1).reshape(-1, 2)
    impulses = generate_impulses(params, cells)
    # the base states as generate_impulses forms them (designer.animation documents them)
    owner = np.repeat(np.arange(len(cells)), impulses.cell_count)
    index = np.arange(len(owner)) - impulses.cell_start[owner]
    states = lcg_jump(cell_seed(params.seed, cells)[owner], 1 + index * params.draws_per_impulse)
    speed = 2.0 * to_unit_float(pcg(states ^ np.uint32(0x68E31DA4))).astype(np.float64) - 1.0
    assert len(speed) > 50_000
    assert abs(speed.mean()) < 0.01 and abs(np.var(speed) - 1 / 3) < 0.005
    assert abs(np.corrcoef(speed, impulses.weight)[0, 1]) < 0.015


# --------------------------------------------------------------------------------------------
# loops, precision, drift


def test_loop_frame_t_plus_T_equals_frame_t_bit_for_bit() -> None:
    spec = animated(load_spec(PRESETS / "default.json"), phase_speed=1.7, loop=2.0)
    for t in (0.25, 1.5, 7.75):
        frame = render(spec, 40, 32, backend="cpu", time=t)
        assert np.array_equal(render(spec, 40, 32, backend="cpu", time=t + 2.0), frame)
        assert np.array_equal(render(spec, 40, 32, backend="cpu", time=t - 4.0), frame)


def test_periodic_loop_with_drift_closes_and_tiles() -> None:
    spec = animated(
        periodic(load_spec(PRESETS / "default.json")), phase_speed=0.5, drift=[0.3, 0.1], loop=4.0
    )
    frame = render(spec, 32, 32, backend="cpu", time=0.75)
    assert np.array_equal(render(spec, 32, 32, backend="cpu", time=4.75), frame)
    # still tileable in every frame: the window's period repeats exactly
    shifted = render(spec, 32, 32, window=(1.0, 0.0, 2.0, 1.0), backend="cpu", time=0.75)
    assert np.abs(shifted - frame).max() < 1e-5


@pytest.mark.parametrize("loop", [None, 3.0])
@pytest.mark.parametrize("t", [0.37, 123.456, 98765.4321])
def test_phase_term_is_exact_far_out_in_time(loop: float | None, t: float) -> None:
    motion = Motion(2.5, (0.0, 0.0), loop)
    states = np.random.default_rng(7).integers(0, 2**32, 20000, dtype=np.uint64).astype(np.uint32)
    phases = time_phases(motion, t, states)
    assert phases is not None and phases.dtype == np.float32
    assert np.all((phases >= 0) & (phases < 1))
    u = 2.0 * to_unit_float(pcg(states ^ np.uint32(0x68E31DA4))).astype(np.float64) - 1.0
    nu = 2.5 * u
    if loop is not None:
        cycles = np.floor(np.float32(2.5 * loop) * u.astype(np.float32) + np.float32(0.5))
        nu = cycles.astype(np.float64) / loop
    truth = np.mod(nu * t, 1.0)
    error = np.abs(phases - truth)
    assert np.minimum(error, 1 - error).max() < 2e-5


def test_time_uniform_of_a_loop_is_the_fraction_of_the_loop() -> None:
    motion = Motion(1.0, (0.0, 0.0), 2.0)
    assert time_uniform(motion, 0.5) == (2.0, 0.25, 0.0, 0.0)
    assert time_uniform(motion, -1.5) == (2.0, 0.25, 0.0, 0.0)


def test_drift_is_the_still_noise_moved() -> None:
    spec = load_spec(PRESETS / "default.json")
    moving = animated(spec, drift=[0.3, -0.2])
    points = np.random.default_rng(2).uniform(-1, 1, (400, 2))
    t = 2.5
    moved = points - np.array([0.3, -0.2]) * t
    assert np.abs(evaluate(moving, points, time=t) - evaluate(spec, moved)).max() < 1e-6
    solid = load_spec(PRESETS / "solid-marble.json")
    points3 = np.random.default_rng(3).uniform(-1, 1, (200, 3))
    moved3 = points3 - np.array([0.3, -0.2, 0.0]) * t
    moving3 = animated(solid, drift=[0.3, -0.2])
    assert np.abs(evaluate(moving3, points3, time=t) - evaluate(solid, moved3)).max() < 1e-6


def test_render_at_time_agrees_with_evaluate_at_time() -> None:
    spec = animated(load_spec(PRESETS / "default.json"), phase_speed=1.3, drift=[0.1, 0.05])
    xs, ys = pixel_centers(spec.view.window, 24, 20)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    for t in (0.4, 5000.25):
        image = render(spec, 24, 20, backend="cpu", time=t)
        assert np.abs(image.ravel() - evaluate(spec, grid, time=t)).max() < 1e-5


# --------------------------------------------------------------------------------------------
# statistics against the theory

# F / a = 20 / 8: the exp(-2 pi F^2 / a^2) term the theory leaves out is 1e-17.
_DESIGN = [((18, 22), (0, 360), 1.0)]
_WINDOW = (0.0, 0.0, 12.0, 12.0)
_SIZE = 192  # pixels of 1/16 unit; the window spans 12 / 0.122 ~ 100 kernel radii per side


def _measured_correlation(spec: NoiseSpec, start: float, lag: float, seeds: range) -> float:
    """Pixel-averaged ``n(x, t) n(x, t + lag)`` over several seeds."""
    products = []
    for seed in seeds:
        seeded = replace(spec, seed=seed)
        first = render(seeded, _SIZE, _SIZE, window=_WINDOW, backend="cpu", time=start)
        second = render(seeded, _SIZE, _SIZE, window=_WINDOW, backend="cpu", time=start + lag)
        products.append(float(np.mean(first.astype(np.float64) * second)))
    return float(np.mean(products))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("animation", "lags"),
    [
        ({"phase_speed": 1.0}, [0.1, 0.25, 0.5, 0.8]),
        ({"phase_speed": 1.0, "loop": 2.0}, [0.25, 0.5, 1.0]),
        ({"drift": [0.2, 0.1]}, [0.1, 0.3]),
    ],
)
def test_temporal_correlation_matches_theory(animation: dict[str, Any], lags: list[float]) -> None:
    """4 seeds x 192^2 pixels over ~10^4 kernel areas each: the estimate's standard error is
    about 0.01 (the pixels are correlated over a kernel); tolerance 0.05 absolute."""
    spec = animated(make_spec(_DESIGN, bandwidth=8.0), **animation)
    theory = sp.frame_correlation(spec, lags)
    for lag, expected in zip(lags, theory, strict=True):
        measured = _measured_correlation(spec, 0.3, lag, range(4))
        assert abs(measured - expected) < 0.05, (lag, measured, expected)


def test_phase_correlation_theory() -> None:
    tau = np.array([0.0, 0.1, 0.25, 0.5])
    assert sp.phase_correlation(1.0, tau) == pytest.approx(np.sinc(2 * tau))
    k, probability = sp.loop_speed_distribution(1.0, 2.0)
    assert k.tolist() == [-2, -1, 0, 1, 2]
    assert probability == pytest.approx([0.125, 0.25, 0.25, 0.25, 0.125])
    loop = sp.phase_correlation(1.0, [0.0, 0.25, 2.25], loop=2.0)
    assert loop[0] == pytest.approx(1.0) and loop[1] == pytest.approx(loop[2])
    # the rounded speeds tend to the continuous ones for long loops
    assert sp.phase_correlation(1.0, tau, loop=400.0) == pytest.approx(np.sinc(2 * tau), abs=2e-3)
    # Monte Carlo of the rounding itself
    u = np.random.default_rng(0).uniform(-1, 1, 400_000)
    k_sampled = np.floor(np.float32(3.0) * u + 0.5)
    assert np.mean(np.cos(2 * np.pi * k_sampled * 0.3 / 2.0)) == pytest.approx(
        sp.phase_correlation(1.5, [0.3], loop=2.0)[0], abs=5e-3
    )


@pytest.mark.parametrize("t", [0.0, 0.77, 31.4])
def test_every_frame_has_the_design_spectrum(t: float) -> None:
    spec = animated(make_spec(_DESIGN, bandwidth=8.0), phase_speed=2.0, drift=[0.5, 0.2])
    image = render(spec, 256, 256, window=(0.0, 0.0, 8.0, 8.0), backend="cpu", time=t)
    report = sp.spectrum_report(spec, image, 8.0 / 256)
    assert report.fidelity < sp.FIDELITY_THRESHOLD, report.fidelity
    assert abs(float(np.var(image)) - 1.0) < 0.15


# --------------------------------------------------------------------------------------------
# the CLI


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture
def animated_file(tmp_path: Path) -> Path:
    spec = animated(load_spec(PRESETS / "default.json"), phase_speed=1.0, loop=1.0)
    path = tmp_path / "moving.json"
    path.write_text(dumps_spec(spec))
    return path


def _invoke(runner: CliRunner, *args: str | os.PathLike[str]) -> Any:
    return runner.invoke(app, ["render", *(os.fspath(a) for a in args), "--backend", "cpu"])


def test_cli_time_renders_that_frame(
    runner: CliRunner, animated_file: Path, tmp_path: Path
) -> None:
    from designer.imageio import read_image, read_render_info

    out = tmp_path / "t.exr"
    result = _invoke(runner, animated_file, "-o", out, "--size", "24x16", "--time", "0.3")
    assert result.exit_code == 0, result.output
    image, _ = read_image(out)
    expected = render(load_spec(animated_file), 24, 16, backend="cpu", time=0.3)
    assert np.array_equal(image[:, :, 0], expected)
    assert read_render_info(out)["time"] == 0.3


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_cli_video_decodes_to_n_frames_of_the_size(
    runner: CliRunner, animated_file: Path, tmp_path: Path, suffix: str
) -> None:
    import av

    out = tmp_path / f"loop{suffix}"
    result = _invoke(runner, animated_file, "-o", out, "--size", "48x32", "--frames", "7")
    assert result.exit_code == 0, result.output
    with av.open(os.fspath(out)) as container:
        frames = [frame.to_ndarray(format="rgb24") for frame in container.decode(video=0)]
    assert len(frames) == 7
    assert all(frame.shape == (32, 48, 3) for frame in frames)
    assert sorted(os.listdir(tmp_path)) == sorted(["moving.json", out.name])


def test_cli_sequence_writes_every_frame(
    runner: CliRunner, animated_file: Path, tmp_path: Path
) -> None:
    from designer.imageio import read_image, read_render_info

    out = tmp_path / "seq" / "f_%03d.exr"
    args = ("-o", out, "-o", tmp_path / "seq" / "p.png", "--size", "16", "--frames", "3")
    result = _invoke(runner, animated_file, *args, "--fps", "4", "--time", "1")
    assert result.exit_code == 0, result.output
    names = sorted(os.listdir(tmp_path / "seq"))
    assert names == [
        "f_000.exr",
        "f_001.exr",
        "f_002.exr",
        "p_0000.png",
        "p_0001.png",
        "p_0002.png",
    ]
    image, _ = read_image(tmp_path / "seq" / "f_002.exr")
    expected = render(load_spec(animated_file), 16, 16, backend="cpu", time=1.5)
    assert np.array_equal(image[:, :, 0], expected)
    assert read_render_info(tmp_path / "seq" / "f_002.exr")["time"] == 1.5


@pytest.mark.parametrize(
    ("options", "hint"),
    [
        (["--frames", "0"], "'--frames': 0 is out of range"),
        (["--frames", "3", "--fps", "-2"], "'--fps': -2 is out of range"),
        (["--frames", "3", "--fps", "0"], "'--fps': 0 is out of range"),
        (["--time", "inf"], "'--time': inf is out of range"),
        (["--frames", "2", "--size", "15"], "'-o': "),
    ],
)
def test_cli_bad_animation_options_are_one_line_and_write_nothing(
    runner: CliRunner, animated_file: Path, tmp_path: Path, options: list[str], hint: str
) -> None:
    out = tmp_path / "out" / "v.mp4"
    result = _invoke(runner, animated_file, "-o", out, *options)
    assert result.exit_code == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and hint in lines[0], lines
    assert not (tmp_path / "out").exists() or not os.listdir(tmp_path / "out")


def test_cli_interrupted_sequence_leaves_nothing(
    runner: CliRunner, animated_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import designer.api

    calls = []
    real = designer.api.render

    def interrupted(*args: Any, **kwargs: Any) -> Any:
        calls.append(kwargs.get("time"))
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(designer.api, "render", interrupted)
    out = tmp_path / "seq" / "f.png"
    (tmp_path / "seq").mkdir()
    result = _invoke(runner, animated_file, "-o", out, "--size", "16", "--frames", "5")
    assert result.exit_code != 0
    assert os.listdir(tmp_path / "seq") == []


def test_params_at_time_keeps_the_rest() -> None:
    params = noise_params(animated(load_spec(PRESETS / "default.json"), phase_speed=1.0))
    later = params.at_time(2.0)
    assert later.time == 2.0 and params.time == 0.0
    assert later.sigma == params.sigma and later.motion == params.motion
    assert params.at_time(0.0) is params and later.at_time(None) is later
    with pytest.raises(ValueError, match="time: nan"):
        params.at_time(math.nan)
    assert render_slice(params, [0.5], [0.5]).shape == (1, 1)


def test_cli_from_image_renders_the_frame_it_shows(
    runner: CliRunner, animated_file: Path, tmp_path: Path
) -> None:
    from designer.imageio import read_image

    first, again = tmp_path / "t.exr", tmp_path / "again.exr"
    result = _invoke(runner, animated_file, "-o", first, "--size", "20", "--time", "0.7")
    assert result.exit_code == 0, result.output
    result = runner.invoke(
        app, ["render", "--from", str(first), "-o", str(again), "--backend", "cpu"]
    )
    assert result.exit_code == 0, result.output
    assert np.array_equal(read_image(again)[0], read_image(first)[0])


def test_cli_time_with_tiles_is_refused(
    runner: CliRunner, animated_file: Path, tmp_path: Path
) -> None:
    result = _invoke(runner, animated_file, "-o", tmp_path / "t.exr", "--time", "1", "--tile", "64")
    assert result.exit_code == 2
    assert "'--time'" in result.stderr and not (tmp_path / "t.exr").exists()


def test_cli_channels_go_to_exr_frames_and_the_value_to_png_and_video(
    runner: CliRunner, tmp_path: Path
) -> None:
    """--channels without the value: EXR frames hold them, PNG frames and videos show the
    value (rendered as an extra channel), as for a still render."""
    from designer.imageio import read_channels

    spec_path = PRESETS / "animated-water-ripples.json"
    out = tmp_path / "out"
    out.mkdir()
    args = ("-o", out / "f.exr", "-o", out / "p.png", "-o", out / "v.gif", "--size", "16")
    result = _invoke(runner, spec_path, *args, "--frames", "2", "--channels", "phase,intensity")
    assert result.exit_code == 0, result.output
    names = sorted(os.listdir(out))
    assert names == ["f_0000.exr", "f_0001.exr", "p_0000.png", "p_0001.png", "v.gif"]
    channels = read_channels(out / "f_0001.exr")
    assert sorted(channels) == ["intensity", "phase"]
    expected = render(load_spec(spec_path), 16, 16, backend="cpu", channels=["phase"], time=1 / 24)[
        :, :, 0
    ]
    assert np.array_equal(channels["phase"], expected)


def test_cli_outputs_are_written_together_or_not_at_all(
    runner: CliRunner, animated_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A failure while the second output is written leaves the first one unwritten too."""
    import designer.video

    real = designer.video.write_images
    calls = []

    def failing(*args: Any, **kwargs: Any) -> Any:
        calls.append(1)
        if len(calls) == 4:  # the second output's second frame
            raise OSError(28, "No space left on device (simulated)")
        return real(*args, **kwargs)

    monkeypatch.setattr(designer.video, "write_images", failing)
    out = tmp_path / "out"
    out.mkdir()
    args = ("-o", out / "a.exr", "-o", out / "b.png", "--size", "16", "--frames", "3")
    result = _invoke(runner, animated_file, *args)
    assert result.exit_code != 0
    assert os.listdir(out) == []
