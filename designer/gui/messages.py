"""Refusals in the GUI's own words: spec errors as the panels name things.

The spec names fields by their JSON path and zero-based index (``regions[0].frequency: F_min
99.0 > F_max 43.661420158``); the Regions table numbers its rows from 1 and heads its columns
*F min*, *theta max*, ... :func:`refusal` rewrites an error in those terms and rounds what it
prints to :data:`DIGITS` significant digits, e.g. ``region #1 frequency: F min 99 > F max
43.66``. Pure: no imgui.
"""

from __future__ import annotations

import re

from designer.spec import SpecError

__all__ = ["DIGITS", "field_label", "refusal", "round_numbers"]

DIGITS = 4
"""Significant digits of the numbers a refusal shows."""

_FIELD_LABELS = {
    "kernel.bandwidth": "bandwidth a",
    "kernel.truncation": "truncation t",
    "kernel.impulses_per_kernel": "impulses / kernel",
    "view.window": "view window",
    "view.z": "view z",
    "colormap.name": "colormap",
}

_REGION_FIELDS = {
    "frequency": "frequency",
    "orientation": "theta",
    "elevation": "elevation",
    "weight": "weight",
}

_BOUND_NAMES = {
    "F_min": "F min",
    "F_max": "F max",
    "theta_min": "theta min",
    "theta_max": "theta max",
    "phi_min": "elevation min",
    "phi_max": "elevation max",
    "r_min": "roughness min",
    "r_max": "roughness max",
    "m_min": "metalness min",
    "m_max": "metalness max",
}

_REGION = re.compile(r"^regions\[(\d+)\](?:\.(\w+))?(.*)$")
_STOP = re.compile(r"^colormap\.stops\[(\d+)\](.*)$")
_NUMBER = re.compile(
    r"(?<![\w.#])-?\d+\.\d+(?:[eE][-+]?\d+)?(?![\w.])|(?<![\w.#])-?\d+[eE][-+]?\d+"
)


def field_label(path: str) -> str:
    """The panel's name of a spec field path.

    Parameters
    ----------
    path : str
        A :class:`~designer.spec.SpecProblem` field path, e.g. ``regions[2].orientation``.

    Returns
    -------
    str
        e.g. ``region #3 theta``, ``colormap stop 2``, ``bandwidth a``; other paths unchanged.

    Examples
    --------
    >>> field_label("regions[0].frequency")
    'region #1 frequency'
    >>> field_label("kernel.bandwidth")
    'bandwidth a'
    """
    match = _REGION.match(path)
    if match is not None:
        number = int(match.group(1)) + 1
        name = match.group(2)
        label = f"region #{number}"
        if name is not None:
            label += f" {_REGION_FIELDS.get(name, name)}"
        return label + match.group(3)
    match = _STOP.match(path)
    if match is not None:
        return f"colormap stop {int(match.group(1)) + 1}{match.group(2)}"
    return _FIELD_LABELS.get(path, path)


def round_numbers(text: str, digits: int = DIGITS) -> str:
    """``text`` with every decimal number rounded to ``digits`` significant digits.

    Integers without a fraction are kept as written (a seed stays exact); ``99.0`` becomes
    ``99``, ``43.661420158`` becomes ``43.66``.

    Examples
    --------
    >>> round_numbers("F_min 99.0 > F_max 43.661420158")
    'F_min 99 > F_max 43.66'
    """

    def short(match: re.Match[str]) -> str:
        return f"{float(match.group(0)):.{digits}g}"

    return _NUMBER.sub(short, text)


def _bounds(text: str) -> str:
    for name, label in _BOUND_NAMES.items():
        text = re.sub(rf"\b{name}\b", label, text)
    return text


def refusal(error: SpecError) -> str:
    """One line saying why an edit was refused, in the panels' terms.

    Parameters
    ----------
    error : SpecError
        The error :func:`designer.spec.replace` raised for the edited spec.

    Returns
    -------
    str
        ``"{field label}: {message}"`` of the first problem (numbers rounded, bounds named as
        the table's columns), plus ``" (and N more)"`` when there are more.

    Examples
    --------
    >>> from designer.spec import SpecError, SpecProblem
    >>> problem = SpecProblem("regions[0].frequency", None, "F_min 99.0 > F_max 43.661420158")
    >>> refusal(SpecError("<spec>", [problem]))
    'region #1 frequency: F min 99 > F max 43.66'
    """
    first = error.problems[0]
    message = _bounds(round_numbers(first.message))
    line = f"{field_label(first.field)}: {message}" if first.field else message
    more = len(error.problems) - 1
    return line + (f" (and {more} more)" if more else "")
