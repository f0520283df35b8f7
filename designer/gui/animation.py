"""The Animation panel's logic, as pure functions (no window): the playback clock, the frame
the preview shows, the edits of ``spec.animation`` and the temporal-correlation check.

The preview renders the design at :func:`frame_time` (0 for a still design, so playing never
re-renders one); the FFT panel then measures the current frame, whose spectrum is the
design's at every time. :func:`correlation_check` renders a few small frames at lags and
compares their measured correlation with :func:`designer.spectrum.frame_correlation`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from designer.spec import NoiseSpec, replace, spec_to_dict

__all__ = [
    "CORRELATION_LAGS",
    "CorrelationCheck",
    "Playback",
    "correlation_check",
    "frame_time",
    "measured_correlation",
    "slider_range",
    "with_animation",
]

CORRELATION_LAGS = (0.0, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5)
"""Lags of the correlation check, in units of ``1 / phase_speed`` seconds (or of 1 s)."""


@dataclass
class Playback:
    """The panel's clock: the time shown, and whether it runs.

    Attributes
    ----------
    time : float
        Seconds.
    playing : bool
        Whether :meth:`advance` moves the time.
    rate : float
        Seconds of animation per second of wall time (1: real time).
    """

    time: float = 0.0
    playing: bool = False
    rate: float = 1.0
    last_tick: float | None = None
    """Wall-clock time of the last :meth:`tick` (``time.perf_counter``), None before one."""

    def tick(self, now: float, loop: float | None = None) -> float:
        """Advance by the wall time since the last tick (the app calls this every frame,
        whichever panels are visible).

        Parameters
        ----------
        now : float
            Wall-clock seconds (``time.perf_counter()``).
        loop : float, optional
            The design's loop length (see :meth:`advance`).

        Returns
        -------
        float
            The new time.
        """
        elapsed = 0.0 if self.last_tick is None else max(0.0, now - self.last_tick)
        self.last_tick = now
        return self.advance(elapsed, loop)

    def advance(self, seconds: float, loop: float | None = None) -> float:
        """Move the clock on by ``seconds`` of wall time (when playing); wrap at a loop.

        Parameters
        ----------
        seconds : float
            Wall time since the last frame (imgui's ``delta_time``), >= 0.
        loop : float, optional
            The design's loop length: the time then stays in ``[0, loop)``.

        Returns
        -------
        float
            The new time.
        """
        if self.playing and math.isfinite(seconds) and seconds > 0:
            self.time += seconds * self.rate
        if loop is not None and loop > 0:
            self.time = math.fmod(self.time, loop)
            if self.time < 0:
                self.time += loop
        return self.time

    def toggle(self) -> bool:
        """Play or pause; the new state.

        Returns
        -------
        bool
            True when now playing.
        """
        self.playing = not self.playing
        return self.playing


def frame_time(spec: NoiseSpec, playback: Playback) -> float:
    """The time the preview renders: the clock for a design that moves, else 0.

    Parameters
    ----------
    spec : NoiseSpec
    playback : Playback

    Returns
    -------
    float
        Seconds; 0.0 for a still design (so its preview is never re-rendered by the clock).
    """
    return float(playback.time) if spec.animation.moves else 0.0


def slider_range(spec: NoiseSpec) -> float:
    """Upper end of the time slider: the loop, else 10 periods of the fastest speed (10 s at
    most, 1 s at least).

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    float
        Seconds.
    """
    animation = spec.animation
    if animation.loop is not None:
        return float(animation.loop)
    if animation.phase_speed > 0:
        return float(min(10.0, max(1.0, 10.0 / animation.phase_speed)))
    return 10.0


def with_animation(
    spec: NoiseSpec,
    phase_speed: float | None = None,
    drift: Sequence[float] | None = None,
    loop: float | None = None,
    looping: bool | None = None,
) -> NoiseSpec:
    """``spec`` with fields of its ``animation`` replaced, validated like a loaded file.

    Parameters
    ----------
    spec : NoiseSpec
    phase_speed : float, optional
        Cycles per second.
    drift : (float, float), optional
        Noise units per second.
    loop : float, optional
        Seconds (when ``looping``, or when the spec already loops).
    looping : bool, optional
        Turn the loop on (with ``loop``, else 4 s or the previous length) or off.

    Returns
    -------
    NoiseSpec

    Raises
    ------
    designer.spec.SpecError
        A value out of range, or a looping drift on a view that is not periodic (the message
        names the field).
    """
    animation = dict(spec_to_dict(spec)["animation"])
    if phase_speed is not None:
        animation["phase_speed"] = phase_speed
    if drift is not None:
        animation["drift"] = [float(drift[0]), float(drift[1])]
    if looping is False:
        animation.pop("loop", None)
    elif looping is True:
        animation["loop"] = loop if loop is not None else animation.get("loop", 4.0)
    elif loop is not None and "loop" in animation:
        animation["loop"] = loop
    return replace(spec, animation=animation)


def measured_correlation(first: NDArray[np.floating], second: NDArray[np.floating]) -> float:
    """The mean product of two frames of unit-variance noise: ``E[n(x, t) n(x, t + tau)]``.

    Parameters
    ----------
    first, second : ndarray of float, same shape
        The noise at the same points at two times.

    Returns
    -------
    float
    """
    a = np.asarray(first, dtype=np.float64).ravel()
    b = np.asarray(second, dtype=np.float64).ravel()
    if a.shape != b.shape or a.size == 0:
        raise ValueError(f"frames: shapes {a.shape} and {b.shape} differ or are empty")
    return float(np.mean(a * b))


@dataclass(frozen=True)
class CorrelationCheck:
    """Measured temporal correlation of a design beside its theory.

    Attributes
    ----------
    lags : tuple of float
        Seconds.
    measured : tuple of float
        Mean product of frames ``t`` and ``t + lag`` over the rendered pixels.
    theory : tuple of float
        :func:`designer.spectrum.frame_correlation` at the lags.
    """

    lags: tuple[float, ...]
    measured: tuple[float, ...]
    theory: tuple[float, ...]


def correlation_check(
    spec: NoiseSpec,
    render_frame: Callable[[float], NDArray[np.floating]],
    start: float = 0.0,
) -> CorrelationCheck:
    """Measure the temporal correlation of ``spec`` at :data:`CORRELATION_LAGS`.

    Parameters
    ----------
    spec : NoiseSpec
        An animated design.
    render_frame : callable
        ``render_frame(t)``: the noise at time ``t`` on a fixed grid (e.g. a 96 x 96 render
        over a window of many kernels), float array.
    start : float
        The first frame's time, seconds.

    Returns
    -------
    CorrelationCheck
    """
    from designer.spectrum import frame_correlation

    speed = spec.animation.phase_speed
    unit = 1.0 / speed if speed > 0 else 1.0
    lags = tuple(lag * unit for lag in CORRELATION_LAGS)
    first = render_frame(start)
    measured = tuple(measured_correlation(first, render_frame(start + lag)) for lag in lags)
    theory = tuple(float(value) for value in frame_correlation(spec, lags))
    return CorrelationCheck(lags, measured, theory)
