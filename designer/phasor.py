"""Phasor outputs (Tricard et al. 2019): profiles of ``arg Z`` and the extra float channels.

The complex sum ``Z(x) = sum_i w_i exp(-pi a^2 |x - x_i|^2) exp(i 2 pi F_i <x - x_i, omega_i>)``
has ``Re Z = N``, the Gabor noise. This module turns ``Z`` (as its real and imaginary parts,
un-normalised) into the output channels of a render; the numpy reference
(:mod:`designer.reference`) calls it, and ``shaders/lib/phasor.glsl`` is its float32 twin.

With ``phi = atan2(Im Z, Re Z)`` in ``[-pi, pi]`` (0 where ``Z = 0``):

==============  ============================================================================
channel         value
==============  ============================================================================
``value``       mode "gabor": ``Re Z / sigma`` (the noise ``n``); mode "phasor":
                ``profile(phi)`` in ``[-1, 1]``
``phase``       ``phi / (2 pi) + 0.5`` in ``[0, 1]``
``intensity``   ``|Z| / sigma``
==============  ============================================================================

Profiles, all 2 pi-periodic, rising through 0 at ``phi = 0`` with the sign of ``sin(phi)``:

- ``sine``: ``sin(phi) = Im Z / |Z|`` (0 where ``Z = 0``);
- ``square``: ``+1`` where ``Im Z >= 0`` (``phi`` in ``[0, pi]``), else ``-1``: the values +-1
  only (``sign(0) = +1``);
- ``triangle``: ``(2 / pi) asin(sin(phi)) = (2 / pi) atan2(Im Z, |Re Z|)``;
- ``sawtooth``: ``phi / pi``.

No GL is imported here.

References
----------
.. [1] T. Tricard, S. Efremov, C. Zanni, F. Neyret, J. Martinez, S. Lefebvre, "Procedural
   Phasor Noise", ACM Transactions on Graphics 38(4), 2019.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "CHANNELS",
    "PROFILES",
    "check_channels",
    "needs_complex",
    "output_channels",
    "profile_index",
    "profile_wave",
    "real_part",
]

CHANNELS = ("value", "phase", "intensity")
"""Channels a render can return (``render(..., channels=...)``)."""

PROFILES = ("sine", "square", "triangle", "sawtooth")
"""Phasor profiles, in the order of ``GN_PROFILE`` 1..4 of ``shaders/lib/phasor.glsl``."""


def check_channels(channels: Sequence[str] | str) -> tuple[str, ...]:
    """Validate a channel list.

    Parameters
    ----------
    channels : sequence of str, or str
        Names from :data:`CHANNELS`, at least one, none twice; a string is one comma-separated
        list (``"value,phase"``).

    Returns
    -------
    tuple of str

    Raises
    ------
    ValueError
        One line naming the bad entry and the allowed names.
    """
    names = (
        tuple(part.strip() for part in channels.split(","))
        if isinstance(channels, str)
        else tuple(channels)
    )
    allowed = ", ".join(CHANNELS)
    if not names:
        raise ValueError(f"channels: none given; allowed: {allowed}")
    for name in names:
        if name not in CHANNELS:
            raise ValueError(f"channels: {name!r} is not allowed; allowed: {allowed}")
    if len(set(names)) != len(names):
        raise ValueError(f"channels: {list(names)} names a channel twice")
    return names


def needs_complex(profile: str | None, channels: Sequence[str]) -> bool:
    """Whether ``Im Z`` is needed: a phasor output, or a phase or intensity channel.

    Parameters
    ----------
    profile : str or None
        The phasor profile, None for mode "gabor".
    channels : sequence of str
        The channels asked for.
    """
    return profile is not None or any(name != "value" for name in channels)


def profile_index(profile: str | None) -> int:
    """``GN_PROFILE`` of ``shaders/lib/phasor.glsl``: 0 for mode "gabor", 1..4 for
    :data:`PROFILES`."""
    if profile is None:
        return 0
    if profile not in PROFILES:
        raise ValueError(f"profile: {profile!r} is not allowed; allowed: {', '.join(PROFILES)}")
    return 1 + PROFILES.index(profile)


def profile_wave(real: ArrayLike, imag: ArrayLike, profile: str) -> NDArray[np.float64]:
    """A phasor profile of ``arg Z`` (see the module docstring).

    Parameters
    ----------
    real, imag : array_like of float, same shape
        ``Re Z`` and ``Im Z`` (any positive scale: only the angle matters).
    profile : {"sine", "square", "triangle", "sawtooth"}

    Returns
    -------
    values : ndarray of float64, same shape
        In ``[-1, 1]``.

    Examples
    --------
    >>> profile_wave([1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, -1.0], "triangle").tolist()
    [0.0, 1.0, 0.0, -1.0]
    """
    re = np.asarray(real, dtype=np.float64)
    im = np.asarray(imag, dtype=np.float64)
    if profile == "sine":
        modulus = np.hypot(re, im)
        safe = np.where(modulus > 0.0, modulus, 1.0)
        return np.where(modulus > 0.0, im / safe, 0.0)
    if profile == "square":
        return np.where(im >= 0.0, 1.0, -1.0)
    if profile == "triangle":
        return np.arctan2(im, np.abs(re)) * (2.0 / math.pi)
    if profile == "sawtooth":
        return np.arctan2(im, re) * (1.0 / math.pi)
    raise ValueError(f"profile: {profile!r} is not allowed; allowed: {', '.join(PROFILES)}")


def real_part(phase: ArrayLike, intensity: ArrayLike) -> NDArray[np.float32]:
    """``Re Z / sigma`` (the Gabor noise ``n``) from the phase and intensity channels.

    Parameters
    ----------
    phase, intensity : array_like of float, same shape
        The ``phase`` (``arg Z / (2 pi) + 0.5``) and ``intensity`` (``|Z| / sigma``) channels.

    Returns
    -------
    n : ndarray of float32, same shape
        ``intensity * cos(2 pi (phase - 0.5))``: the noise to float32 rounding of the channels
        (~1e-6 relative), e.g. to check a phasor render's spectrum against the Gabor theory.
    """
    angle = 2.0 * math.pi * (np.asarray(phase, dtype=np.float64) - 0.5)
    return (np.asarray(intensity, dtype=np.float64) * np.cos(angle)).astype(np.float32)


def output_channels(
    real: ArrayLike,
    imag: ArrayLike | None,
    sigma: float,
    profile: str | None,
    channels: Sequence[str],
) -> NDArray[np.float32]:
    """The output channels of un-normalised sums ``Z``.

    Parameters
    ----------
    real : array_like of float, shape (...)
        ``Re Z = N``, un-normalised.
    imag : array_like of float, shape (...), or None
        ``Im Z``; may be None only when :func:`needs_complex` is false.
    sigma : float
        Analytic standard deviation of ``N``.
    profile : str or None
        The phasor profile, None for mode "gabor".
    channels : sequence of str
        From :data:`CHANNELS`.

    Returns
    -------
    out : ndarray of float32, shape (..., C)
        One channel per name, in order. ``value`` of mode "gabor" is
        ``float32(real / sigma)``, bit for bit the noise ``n``.
    """
    re = np.asarray(real, dtype=np.float64)
    if imag is None:
        if needs_complex(profile, channels):
            raise ValueError("imag: needed for a phasor output or a phase/intensity channel")
        im = np.zeros_like(re)
    else:
        im = np.asarray(imag, dtype=np.float64)
    out = np.empty((*re.shape, len(channels)), dtype=np.float32)
    for index, name in enumerate(channels):
        if name == "value":
            if profile is None:
                out[..., index] = (re / sigma).astype(np.float32)
            else:
                out[..., index] = profile_wave(re, im, profile)
        elif name == "phase":
            out[..., index] = np.arctan2(im, re) * (0.5 / math.pi) + 0.5
        elif name == "intensity":
            out[..., index] = np.hypot(re, im) / sigma
        else:
            raise ValueError(f"channels: {name!r} is not allowed; allowed: {', '.join(CHANNELS)}")
    return out
