"""Noise in time (spec version 4, ``animation``): per-impulse phase speeds and a drift.

The animated noise is (contract: Animation; ``docs/ALGORITHM.md``, "Animation")::

    n(x, t) = (1 / sigma) sum_i w_i g_i(y - x_i) cos(2 pi <f_i, y - x_i> + 2 pi nu_i t),
    y = x - drift * t

with ``nu_i = v u_i``, ``u_i = 2 U - 1`` and ``U = to_unit_float(pcg(h_i XOR SPEED_SALT))``,
``h_i`` the impulse's base state in its cell's stream (the state its first draw is read from).
That draw is independent of every version-1 draw (which read ``pcg(LCG^k(h))``), so the static
noise is unchanged. With ``loop = T``, ``nu_i`` is rounded to ``k_i / T`` with the integer
``k_i = floor(float32(v T) u_i + 0.5)`` (float32), so frame ``t + T`` equals frame ``t``.

The phase term ``nu_i t`` (cycles) is reduced modulo 1 the same way on the CPU and in the
shaders (``shaders/lib/animation.glsl``), from four float32 numbers the host computes in
float64 (:func:`time_uniform`), so it stays exact to about 1e-5 cycles at any time:

- with a loop: ``(float32(v T), float32(fmod(t, T) / T))`` and the phase is
  ``fract(k_i * tau)``;
- without: ``U``'s 24 bits ``m = (m2, m1, m0)`` (bytes) give
  ``nu_i t = 2 s U - s = m2 s / 2^7 + m1 s / 2^15 + m0 s / 2^23 - s`` with ``s = v t``, and the
  phase is ``fract(fract(m2 e2) + fract(m1 e1) + fract(m0 e0) - e)`` with
  ``(e2, e1, e0, e) = fract(s / 2^7, s / 2^15, s / 2^23, s)``.

At ``t = 0`` (or with ``v = 0`` and no drift) nothing is added at all, so the frame is the
static noise bit for bit. Core module: imports no GL.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .prng import pcg, to_unit_float

__all__ = [
    "SPEED_SALT",
    "Motion",
    "check_time",
    "drift_shift",
    "motion_of",
    "time_phases",
    "time_uniform",
]

SPEED_SALT = 0x68E31DA4
"""XORed into an impulse's base stream state before hashing its speed draw."""

_F32 = np.float32


@dataclass(frozen=True)
class Motion:
    """The animation of a spec, as evaluated.

    Attributes
    ----------
    phase_speed : float
        ``v``, cycles per second (>= 0): ``nu_i = v u_i``, ``u_i ~ U[-1, 1]``.
    drift : (float, float)
        Noise units per second along x and y: the noise at ``x`` and time ``t`` is the
        still noise at ``x - drift t`` (with ``loop`` on a periodic view, rounded so that
        ``drift * loop`` is a whole number of periods per axis).
    loop : float or None
        ``T``, seconds, or None: frame ``t + T`` equals frame ``t``.
    """

    phase_speed: float = 0.0
    drift: tuple[float, float] = (0.0, 0.0)
    loop: float | None = None

    @property
    def moves(self) -> bool:
        """True when some frame differs from the still noise."""
        return self.phase_speed != 0.0 or self.drift != (0.0, 0.0)

    def phase_moves(self, time: float) -> bool:
        """True when the phase term is not zero for every impulse at ``time``.

        Parameters
        ----------
        time : float
            Seconds.

        Returns
        -------
        bool
        """
        return self.phase_speed != 0.0 and time != 0.0

    def loop_cycles(self) -> float:
        """``float32(v T)``: the largest ``|k_i|`` (rounded), for a loop; 0 without one.

        Returns
        -------
        float
        """
        if self.loop is None:
            return 0.0
        return float(_F32(self.phase_speed * self.loop))


def check_time(time: float) -> float:
    """A frame time, checked.

    Parameters
    ----------
    time : float
        Seconds; any finite value.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        ``time: ... is out of range; allowed: finite seconds``.
    """
    value = float(time)
    if not math.isfinite(value):
        raise ValueError(f"time: {time!r} is out of range; allowed: finite seconds")
    return value


def motion_of(spec: object, period: tuple[float, float] | None = None) -> Motion | None:
    """The motion of a spec's ``animation`` section, or None when it has none (or it is still).

    Parameters
    ----------
    spec : NoiseSpec
        Any object; one without an ``animation`` attribute (or with None) has no motion.
    period : (float, float), optional
        The period of a periodic view, noise units: with a loop, the drift is rounded to a
        whole number of periods per loop along each axis.

    Returns
    -------
    Motion or None
    """
    animation = getattr(spec, "animation", None)
    if animation is None:
        return None
    speed = float(getattr(animation, "phase_speed", 0.0) or 0.0)
    drift_x, drift_y = (float(value) for value in getattr(animation, "drift", (0.0, 0.0)))
    loop = getattr(animation, "loop", None)
    loop = None if loop is None else float(loop)
    if loop is not None and period is not None:
        drift_x, drift_y = (
            round(value * loop / side) * side / loop
            for value, side in ((drift_x, period[0]), (drift_y, period[1]))
        )
    motion = Motion(speed, (drift_x, drift_y), loop)
    return motion if motion.moves else None


def time_uniform(motion: Motion, time: float) -> tuple[float, float, float, float]:
    """The four float32 numbers the phase term is reduced from (``u_anim_time``).

    Parameters
    ----------
    motion : Motion
    time : float
        Seconds.

    Returns
    -------
    (float, float, float, float)
        Loop: ``(float32(v T), float32(fmod(t, T) / T), 0, 0)``; else
        ``fract(s / 2^7), fract(s / 2^15), fract(s / 2^23), fract(s)`` with ``s = v t``,
        each rounded to float32 (a float32 that rounds up to 1.0 is taken as 0).
    """
    if motion.loop is not None:
        period = motion.loop
        tau = math.fmod(time, period)
        if tau < 0.0:
            tau += period
        fraction = float(_F32(tau / period))
        return (motion.loop_cycles(), 0.0 if fraction >= 1.0 else fraction, 0.0, 0.0)
    cycles = motion.phase_speed * time
    values = []
    for scale in (2.0**-7, 2.0**-15, 2.0**-23, 1.0):
        scaled = cycles * scale
        fraction = float(_F32(scaled - math.floor(scaled)))
        values.append(0.0 if fraction >= 1.0 else fraction)
    return (values[0], values[1], values[2], values[3])


def _fract(values: NDArray[np.float32]) -> NDArray[np.float32]:
    """``x - floor(x)`` in float32, as GLSL's ``fract``."""
    return (values - np.floor(values)).astype(np.float32)


def time_phases(
    motion: Motion | None, time: float, base_states: ArrayLike
) -> NDArray[np.float32] | None:
    """The phase term ``nu_i t mod 1`` (cycles) of impulses, float32 as the shaders compute it.

    Parameters
    ----------
    motion : Motion or None
    time : float
        Seconds.
    base_states : array_like of uint32, shape (K,)
        Each impulse's base state in its cell's stream (``LCG^(1 + j D)(h)`` for impulse ``j``
        of a cell of seed ``h`` with ``D`` draws per impulse).

    Returns
    -------
    phases : ndarray of float32, shape (K,), in [0, 1), or None
        None when the phase term is zero for every impulse (no motion, ``v = 0`` or
        ``t = 0``): then the caller adds nothing, and the frame is the still noise bit for bit.
    """
    if motion is None or not motion.phase_moves(time):
        return None
    draws = pcg(np.bitwise_xor(np.asarray(base_states, dtype=np.uint32), np.uint32(SPEED_SALT)))
    first, second, third, fourth = (_F32(value) for value in time_uniform(motion, time))
    if motion.loop is not None:
        signed = _F32(2.0) * to_unit_float(draws) - _F32(1.0)
        cycles = np.floor(first * signed + _F32(0.5)).astype(np.float32)
        return _fract((cycles * second).astype(np.float32))
    mantissa = draws >> np.uint32(8)
    high = (mantissa >> np.uint32(16)).astype(np.float32)
    middle = ((mantissa >> np.uint32(8)) & np.uint32(255)).astype(np.float32)
    low = (mantissa & np.uint32(255)).astype(np.float32)
    total = (
        _fract((high * first).astype(np.float32))
        + _fract((middle * second).astype(np.float32))
        + _fract((low * third).astype(np.float32))
    ).astype(np.float32) - fourth
    return _fract(total.astype(np.float32))


def drift_shift(motion: Motion | None, time: float) -> tuple[float, float] | None:
    """How far the noise has drifted at ``time``: ``drift * t`` (noise units), or None if 0.

    With a loop (only allowed with drift on periodic views, whose drift is rounded to whole
    periods per loop) the time is first reduced to ``fmod(t, T)``: the same noise, and frames
    ``t`` and ``t + T`` get the same shift bit for bit.

    Parameters
    ----------
    motion : Motion or None
    time : float
        Seconds.

    Returns
    -------
    (float, float) or None
        Subtract from the sample coordinates x and y.
    """
    if motion is None or motion.drift == (0.0, 0.0) or time == 0.0:
        return None
    elapsed = time
    if motion.loop is not None:
        elapsed = math.fmod(time, motion.loop)
    return (motion.drift[0] * elapsed, motion.drift[1] * elapsed)
