"""The Animation panel's logic (designer.gui.animation), without a window."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from designer import render
from designer.gui.animation import (
    CORRELATION_LAGS,
    Playback,
    correlation_check,
    frame_time,
    measured_correlation,
    slider_range,
    with_animation,
)
from designer.spec import SpecError, load_spec, replace

PRESETS = Path(__file__).resolve().parent.parent.parent / "presets"


def test_playback_advances_only_when_playing_and_wraps_at_the_loop() -> None:
    clock = Playback()
    assert clock.advance(0.5) == 0.0
    assert clock.toggle() is True
    assert clock.advance(0.5) == 0.5
    assert clock.advance(3.75, loop=4.0) == pytest.approx(0.25)
    clock.rate = 2.0
    assert clock.advance(0.25, loop=4.0) == pytest.approx(0.75)
    assert clock.advance(float("nan")) == pytest.approx(0.75)
    assert clock.toggle() is False and clock.advance(1.0) == pytest.approx(0.75)


def test_tick_advances_by_the_wall_time_between_frames() -> None:
    clock = Playback(playing=True)
    assert clock.tick(100.0) == 0.0  # the first tick only starts the clock
    assert clock.tick(100.25) == pytest.approx(0.25)
    assert clock.tick(100.0) == pytest.approx(0.25)  # a clock going back moves nothing
    assert clock.tick(103.0, loop=2.0) == pytest.approx(1.25)  # 0.25 + 3, modulo 2


def test_frame_time_is_zero_for_a_still_design() -> None:
    still = load_spec(PRESETS / "default.json")
    moving = load_spec(PRESETS / "animated-lava-boil.json")
    clock = Playback(time=1.5)
    assert frame_time(still, clock) == 0.0
    assert frame_time(moving, clock) == 1.5
    assert slider_range(moving) == 4.0
    assert slider_range(still) == 10.0
    assert slider_range(replace(still, animation={"phase_speed": 2.0})) == 5.0


def test_with_animation_edits_fields_and_refuses_bad_values() -> None:
    spec = load_spec(PRESETS / "default.json")
    faster = with_animation(spec, phase_speed=1.5)
    assert faster.animation.phase_speed == 1.5 and faster.animation.loop is None
    looped = with_animation(faster, looping=True)
    assert looped.animation.loop == 4.0
    assert with_animation(looped, loop=2.5).animation.loop == 2.5
    assert with_animation(looped, looping=False).animation.loop is None
    assert with_animation(spec, drift=(0.1, -0.2)).animation.drift == (0.1, -0.2)
    with pytest.raises(SpecError, match=r"animation\.phase_speed"):
        with_animation(spec, phase_speed=-1.0)
    with pytest.raises(SpecError, match=r"animation\.drift: a drift cannot loop"):
        with_animation(looped, drift=(0.1, 0.0))


def test_correlation_check_measures_against_the_theory() -> None:
    spec = replace(load_spec(PRESETS / "default.json"), animation={"phase_speed": 1.0})
    side = 24.0 * spec.kernel.radius

    def frame(t: float) -> np.ndarray:
        return render(spec, 64, 64, (0.0, 0.0, side, side), backend="cpu", time=t)

    check = correlation_check(spec, frame, start=0.2)
    assert len(check.lags) == len(CORRELATION_LAGS) == len(check.measured)
    assert check.theory[0] == pytest.approx(1.0)
    assert abs(check.measured[0] - 1.0) < 0.1
    assert np.max(np.abs(np.subtract(check.measured, check.theory))) < 0.2
    assert measured_correlation(np.ones(4), np.full(4, 0.5)) == 0.5
    with pytest.raises(ValueError, match="frames"):
        measured_correlation(np.ones(3), np.ones(4))
