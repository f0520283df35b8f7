"""Colormap stops that give the noise an exemplar's colour distribution (step 7 of
:mod:`designer.fit`)."""

from __future__ import annotations

import math

import numpy as np
from scipy import special

from .exemplar import Exemplar

COLORMAP_STOPS = 9
"""Stops of a fitted colormap, evenly spaced in [0, 1] (one per 0.75 sigma of the noise)."""


def exemplar_colormap(
    exemplar: Exemplar, stops: int = COLORMAP_STOPS
) -> tuple[tuple[float, str], ...]:
    """Colormap stops that give the noise the exemplar's colour distribution.

    An 8-bit render shows ``colormap(clamp(0.5 + n / 6, 0, 1))`` (contract: Images) and ``n``
    is close to standard normal, so position ``u`` is reached by the fraction
    ``Phi(6 (u - 0.5))`` of the pixels. The stop at ``u`` gets the mean colour of the
    exemplar's pixels whose rank along the principal component (:attr:`Exemplar.grey`) lies
    within ``Phi(6 (u - 0.5) +- 0.25)``: the conditional mean colour at that quantile.

    Parameters
    ----------
    exemplar : Exemplar
    stops : int
        Number of stops, evenly spaced over [0, 1] (>= 2).

    Returns
    -------
    tuple of (float, str)
        ``(position, "#rrggbb")`` stops, positions increasing from 0 to 1.
    """
    if stops < 2:
        raise ValueError(f"stops: {stops} is out of range; allowed: >= 2")
    order = np.argsort(exemplar.grey.ravel(), kind="stable")
    colours = exemplar.colours.reshape(-1, 3).astype(np.float64)[order]
    count = len(order)
    result = []
    for position in np.linspace(0.0, 1.0, stops):
        centre = 6.0 * (position - 0.5)
        low, high = special.ndtr([centre - 0.25, centre + 0.25])
        first = min(math.floor(low * count), count - 1)
        last = max(math.ceil(high * count), first + 1)
        colour = colours[first:last].mean(axis=0)
        digits = np.floor(np.clip(colour, 0.0, 1.0) * 255.0 + 0.5).astype(int)
        result.append((round(float(position), 4), "#" + "".join(f"{v:02x}" for v in digits)))
    return tuple(result)
