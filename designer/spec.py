"""The noise spec: a validated, immutable description of one Gabor noise (format version 3).

A spec is a JSON document (see ``docs`` and the contract) that :func:`load_spec` reads into a
frozen :class:`NoiseSpec`. Specs are values: they compare by content, hash, and are never
changed in place; use :func:`replace` to get a re-validated copy with some fields changed.

Units
-----
- Positions, windows and ``view.z`` are in **noise units**.
- ``kernel.bandwidth`` (``a``) is per noise unit; region frequencies are in **cycles per noise
  unit**.
- Orientations (``theta``, counter-clockwise from +x) and elevations (``phi``) are in
  **degrees**.

Validation is strict: unknown fields, wrong types (the string ``"16"`` is not a number, nor is
``true``; an integer is accepted wherever a number is expected), NaN/infinity and out-of-range
values are all rejected. Integers such as ``seed`` also accept a float with no fractional part
(``1.0``), as JSON Schema's ``"integer"`` does.

Errors
------
Every problem with a spec raises :class:`SpecError` (a :class:`ValueError`). It carries
``source`` (the file path as given, or ``"<spec>"``) and ``problems``, a list of
:class:`SpecProblem` with

- ``field``: the path of the offending field, dotted names and ``[i]`` indices, e.g.
  ``kernel.bandwidth``, ``regions[1].frequency``, ``colormap.stops[0]``; ``""`` for a problem
  with the whole document (bad JSON, a top level that is not an object);
- ``value``: the offending value (``None`` where there is none, e.g. a missing field);
- ``message``: what is wrong, naming the value and what is allowed.

``str(error)`` is a single line: the first problem as ``{source}: {field}: {message}`` (or
``{source}: {message}`` when ``field`` is empty), followed by ``(and N more problems)`` when
there are more. :meth:`SpecError.lines` gives one such line per problem. Examples::

    presets/wood.json: regions[1].frequency: F_min 40 > F_max 20
    x.json: kernel.bandwidth: -1.0 is out of range; allowed: > 0
    x.json: regions: 17 regions; allowed: 1 to 16
    x.json: kernel.bandwdith: unknown field; allowed fields: bandwidth, truncation, ...
    x.json: name: missing required field
    x.json: kernel.bandwidth: wrong type str ('16'); expected a number
    x.json: invalid JSON at line 3 column 5: Expecting ',' delimiter
    x.json: version: 3 is newer than this tool supports (2)
    x.json: material.roughness: r_max 1.5 is out of range; allowed: 0 to 1

Versions
--------
``version`` is required. Older files are upgraded before validation by :func:`migrate`, which
applies ``MIGRATIONS[v]`` (raw dict of version ``v`` -> raw dict of version ``v + 1``) until
:data:`CURRENT_VERSION` is reached; a newer version, or an older one with no migration path, is
an error.

Version history:

- **1**: the contract's format (``CONTRACT.md``).
- **2**: adds the optional ``material`` section (:class:`Material`: how the noise drives a
  physically based material on a 3D object, for the material preview). A version 1 file is
  migrated by giving it the default material; version 1 files load unchanged otherwise.
- **3**: adds ``view.periodic`` (tileable noise, periodic over ``view.window``; default false).
  Version 1 and 2 files are migrated unchanged (they are not periodic); saving writes version 3.

The JSON Schema of the format is :func:`json_schema`; the committed copy lives at
``designer/schema/noise-spec-v3.schema.json`` (the older versions' schemas are kept beside
it) and is regenerated with
``python -m designer.spec --write-schema``.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import numbers
import operator
import os
import re
import sys
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    ValidationError,
    model_serializer,
    model_validator,
)

from designer.atomic import write_text

__all__ = [
    "ALBEDO_COLORMAP",
    "CURRENT_VERSION",
    "DEFAULT_COLORMAP",
    "DEFAULT_MATERIAL",
    "FORMAT",
    "MAPPINGS",
    "MAX_REGIONS",
    "MIGRATIONS",
    "NAMED_COLORMAPS",
    "SCHEMA_ID",
    "SCHEMA_PATH",
    "UINT32_MAX",
    "Colormap",
    "Kernel",
    "Material",
    "MigrationProblem",
    "NoiseSpec",
    "Region",
    "SpecError",
    "SpecProblem",
    "View",
    "dumps_spec",
    "json_schema",
    "load_spec",
    "migrate",
    "parse_spec",
    "replace",
    "save_spec",
    "spec_to_dict",
    "write_schema",
]

FORMAT = "gabor-noise-spec"
"""The required value of a spec's ``format`` field."""

CURRENT_VERSION = 3
"""The spec format version this module reads and writes."""

MAX_REGIONS = 16
"""Most frequency regions a spec may have."""

UINT32_MAX = 2**32 - 1
"""Largest ``seed``."""

SCHEMA_ID = "urn:gabor-designer:schema:noise-spec-v3"
"""``$id`` of the JSON Schema written by :func:`write_schema`."""

SCHEMA_PATH = Path(__file__).resolve().parent / "schema" / "noise-spec-v3.schema.json"
"""Where the committed JSON Schema lives."""

MIGRATIONS: dict[int, Callable[[dict[str, Any]], dict[str, Any]]] = {}
"""Upgrades of raw spec dicts: ``MIGRATIONS[v]`` turns a version ``v`` dict into version
``v + 1``. It receives a private deep copy it may modify and return; :func:`migrate` sets
``"version"`` of the result to ``v + 1`` itself. A step may raise :class:`MigrationProblem`.
Registered: ``1 -> 2`` (adds the default ``material``), ``2 -> 3`` (``view.periodic``
appears, false)."""

NAMED_COLORMAPS: dict[str, tuple[tuple[float, str], ...]] = {
    "grey": ((0.0, "#000000"), (1.0, "#ffffff")),
    # viridis and magma: matplotlib's maps sampled at 9 evenly spaced positions.
    "viridis": (
        (0.0, "#440154"),
        (0.125, "#472d7b"),
        (0.25, "#3b528b"),
        (0.375, "#2c728e"),
        (0.5, "#21918c"),
        (0.625, "#28ae80"),
        (0.75, "#5ec962"),
        (0.875, "#addc30"),
        (1.0, "#fde725"),
    ),
    "magma": (
        (0.0, "#000004"),
        (0.125, "#1d1147"),
        (0.25, "#51127c"),
        (0.375, "#832681"),
        (0.5, "#b73779"),
        (0.625, "#e75263"),
        (0.75, "#fc8961"),
        (0.875, "#fec488"),
        (1.0, "#fcfdbf"),
    ),
    "wood": ((0.0, "#4a2512"), (0.35, "#6e3b1e"), (0.65, "#a0652f"), (1.0, "#d9a66b")),
    "marble": ((0.0, "#2e2b28"), (0.2, "#7d7870"), (0.45, "#cfcac0"), (1.0, "#f8f6f1")),
    "ocean": (
        (0.0, "#03045e"),
        (0.3, "#023e8a"),
        (0.6, "#0096c7"),
        (0.85, "#48cae4"),
        (1.0, "#caf0f8"),
    ),
    # terrain: matplotlib's piecewise-linear "terrain" map, water to snow.
    "terrain": (
        (0.0, "#333399"),
        (0.15, "#0099ff"),
        (0.25, "#00cc66"),
        (0.5, "#ffff99"),
        (0.75, "#805c54"),
        (1.0, "#ffffff"),
    ),
}
"""Colormaps usable as ``{"name": ...}``: name -> stops ``(position, "#rrggbb")``."""

_HEX_COLOUR = re.compile(r"^#(?:[0-9a-fA-F]{3}|[0-9a-fA-F]{6})$")
_HEX_PATTERN = _HEX_COLOUR.pattern


# --------------------------------------------------------------------------------------------
# Errors


@dataclass(frozen=True)
class SpecProblem:
    """One problem found in a spec.

    Attributes
    ----------
    field : str
        Path of the offending field (``regions[2].frequency``); ``""`` for the whole document.
    value : object
        The offending value as read (``None`` when there is none, e.g. a missing field).
    message : str
        What is wrong, naming the value and what is allowed.
    """

    field: str
    value: object
    message: str

    def format(self, source: str) -> str:
        """The problem as one line: ``{source}: {field}: {message}``.

        Parameters
        ----------
        source : str
            File path or ``"<spec>"``.

        Returns
        -------
        str
            ``{source}: {message}`` when ``field`` is empty.
        """
        if self.field:
            return f"{source}: {self.field}: {self.message}"
        return f"{source}: {self.message}"


class SpecError(ValueError):
    """A spec could not be read: bad JSON, or a document that is not a valid spec.

    Parameters
    ----------
    source : str
        File path as given, or ``"<spec>"`` for a spec that did not come from a file.
    problems : sequence of SpecProblem
        Everything found wrong, at least one.

    Notes
    -----
    ``str(error)`` is one line: the first problem, formatted by :meth:`SpecProblem.format`,
    plus ``" (and N more problems)"`` when there are more. :meth:`lines` lists them all.
    """

    source: str
    problems: list[SpecProblem]

    def __init__(self, source: str, problems: Sequence[SpecProblem]) -> None:
        self.source = source
        self.problems = list(problems) or [SpecProblem("", None, "invalid spec")]
        super().__init__(self._summary())

    def _summary(self) -> str:
        line = self.problems[0].format(self.source)
        more = len(self.problems) - 1
        if more:
            line += f" (and {more} more problem{'s' if more > 1 else ''})"
        return line

    def __str__(self) -> str:
        return self._summary()

    def lines(self) -> list[str]:
        """One formatted line per problem, in document order of the checks.

        Returns
        -------
        list of str
            ``{source}: {field}: {message}`` for each problem.
        """
        return [problem.format(self.source) for problem in self.problems]


class MigrationProblem(ValueError):
    """Raised by a :data:`MIGRATIONS` step for a field it cannot upgrade.

    Parameters
    ----------
    field : str
        Path of the field (``material``).
    value : object
        Its value.
    message : str
        What is wrong; :func:`migrate` turns it into a one-line :class:`SpecError`.
    """

    def __init__(self, field: str, value: object, message: str) -> None:
        super().__init__(message)
        self.field = field
        self.value = value


_UNSET: Any = object()


class _Invalid(ValueError):
    """Raised by validators: ``message`` is final; ``at`` extends the field path."""

    def __init__(self, message: str, value: object = _UNSET, at: tuple[int | str, ...] = ()):
        super().__init__(message)
        self.value = value
        self.at = at


def _short(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _describe(value: object) -> str:
    """``str ('16')`` for a wrong-type message; ``null`` for None."""
    if value is None:
        return "null"
    return f"{type(value).__name__} ({_short(value)})"


def _join(label: str, text: str) -> str:
    return f"{label} {text}" if label else text


def _wrong_type(value: object, expected: str, label: str = "") -> _Invalid:
    if label:
        return _Invalid(f"{label} has wrong type {_describe(value)}; expected {expected}", value)
    return _Invalid(f"wrong type {_describe(value)}; expected {expected}", value)


# --------------------------------------------------------------------------------------------
# Field checks (run as "before" validators on the raw values, so messages show the value as
# written: 40 stays 40, -1.0 stays -1.0).


@dataclass(frozen=True)
class _Range:
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False

    def __contains__(self, x: float) -> bool:
        if self.lo is not None and (x <= self.lo if self.lo_open else x < self.lo):
            return False
        return not (self.hi is not None and (x >= self.hi if self.hi_open else x > self.hi))

    def __str__(self) -> str:
        def num(v: float) -> str:
            return str(int(v)) if float(v).is_integer() else repr(v)

        if self.lo is not None and self.hi is not None:
            if not self.lo_open and not self.hi_open:
                return f"{num(self.lo)} to {num(self.hi)}"
            left = "(" if self.lo_open else "["
            right = ")" if self.hi_open else "]"
            return f"{left}{num(self.lo)}, {num(self.hi)}{right}"
        if self.lo is not None:
            return f"{'>' if self.lo_open else '>='} {num(self.lo)}"
        if self.hi is not None:
            return f"{'<' if self.hi_open else '<='} {num(self.hi)}"
        return "any finite number"


def _real(value: object, label: str = "", allowed: _Range | None = None) -> float:
    """Check a finite real (bool excluded) in ``allowed``; return it as a float."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise _wrong_type(value, "a number", label)
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        raise _Invalid(_join(label, f"{_short(value)} is not allowed; expected a finite number"))
    if allowed is not None and x not in allowed:
        raise _Invalid(_join(label, f"{_short(value)} is out of range; allowed: {allowed}"))
    return x


def _whole(value: object) -> int | None:
    """``value`` as an int if it is an integer or a float with no fractional part (not bool)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return value
    if isinstance(value, numbers.Integral):
        return operator.index(value)
    if isinstance(value, numbers.Real):
        x = float(value)
        if math.isfinite(x) and x.is_integer():
            return int(x)
    return None


def _integer(value: object, allowed: _Range | None = None) -> int:
    """Check an integer (bool excluded; a float with no fractional part is accepted)."""
    n = _whole(value)
    if n is None:
        raise _wrong_type(value, "an integer")
    if allowed is not None and n not in allowed:
        raise _Invalid(f"{_short(value)} is out of range; allowed: {allowed}")
    return n


def _number(allowed: _Range | None = None) -> BeforeValidator:
    return BeforeValidator(lambda value: _real(value, allowed=allowed))


def _items(value: object, names: Sequence[str]) -> Sequence[object]:
    """Check a JSON array with one item per name."""
    expected = f"[{', '.join(names)}]"
    if not isinstance(value, list | tuple):
        raise _wrong_type(value, f"a list {expected}")
    if len(value) != len(names):
        raise _Invalid(
            f"{_short(value)} has {len(value)} item{'s' if len(value) != 1 else ''}; "
            f"expected {len(names)}: {expected}"
        )
    return value


def _difference(raw_lo: object, raw_hi: object, lo: float, hi: float) -> str:
    """``hi - lo`` as written: exact for integers, 10 significant digits otherwise."""
    if isinstance(raw_lo, int) and isinstance(raw_hi, int):
        return str(raw_hi - raw_lo)
    return f"{hi - lo:.10g}"


def _ordered_pair(
    names: tuple[str, str], allowed: _Range | None = None, max_span: float | None = None
) -> BeforeValidator:
    def check(value: object) -> tuple[float, float]:
        raw = _items(value, names)
        lo, hi = (_real(v, name, allowed) for v, name in zip(raw, names, strict=True))
        if lo > hi:
            raise _Invalid(f"{names[0]} {_short(raw[0])} > {names[1]} {_short(raw[1])}")
        if max_span is not None and hi - lo > max_span:
            raise _Invalid(
                f"span {_difference(raw[0], raw[1], lo, hi)} degrees > {max_span:g} "
                f"({names[0]} {_short(raw[0])}, {names[1]} {_short(raw[1])})"
            )
        return lo, hi

    return BeforeValidator(check)


def _string(value: object) -> str:
    if not isinstance(value, str):
        raise _wrong_type(value, "a string")
    return value


def _name(value: object) -> str:
    text = _string(value)
    if not text.strip():
        raise _Invalid(f"{_short(value)} is empty; expected a non-empty name")
    return text


def _seed(value: object) -> int:
    return _integer(value, _Range(0, UINT32_MAX))


def _version(value: object) -> int:
    n = _integer(value)
    if n > CURRENT_VERSION:
        raise _Invalid(f"{n} is newer than this tool supports ({CURRENT_VERSION})")
    if n != CURRENT_VERSION:
        raise _Invalid(f"{n} is not supported; expected {CURRENT_VERSION}")
    return n


def _regions(value: object) -> object:
    if not isinstance(value, list | tuple):
        raise _wrong_type(value, "a list of regions")
    if not 1 <= len(value) <= MAX_REGIONS:
        raise _Invalid(f"{len(value)} regions; allowed: 1 to {MAX_REGIONS}")
    return value


def _some_weight(regions: tuple[Region, ...]) -> tuple[Region, ...]:
    if not any(region.weight > 0 for region in regions):
        raise _Invalid(
            "all weights are 0; at least one region needs weight > 0",
            [region.weight for region in regions],
        )
    return regions


_UNIT = _Range(0.0, 1.0)


def _stop(value: object) -> tuple[float, str]:
    raw = _items(value, ("position", "colour"))
    position = _real(raw[0], "position", _UNIT)
    colour = raw[1]
    if not isinstance(colour, str) or not _HEX_COLOUR.fullmatch(colour):
        raise _Invalid(
            f"colour {_short(colour)} is not a hex colour; expected '#rgb' or '#rrggbb'", colour
        )
    return position, colour


def _stops(value: object) -> object:
    if not isinstance(value, list | tuple):
        raise _wrong_type(value, "a list of [position, colour] stops")
    if len(value) < 2:
        raise _Invalid(f"{len(value)} stop{'s' if len(value) != 1 else ''}; allowed: at least 2")
    # Order is checked here, on the raw values, once every stop is well formed (a malformed
    # stop is reported by _stop, with its index).
    positions: list[float] = []
    for item in value:
        try:
            positions.append(_stop(item)[0])
        except _Invalid:
            return value
    for index in range(1, len(positions)):
        if positions[index] < positions[index - 1]:
            raise _Invalid(
                f"position {_short(value[index][0])} < previous position "
                f"{_short(value[index - 1][0])}; positions must be non-decreasing",
                value[index],
                at=(index,),
            )
    return value


def _colormap_name(value: object) -> str:
    name = _string(value)
    if name not in NAMED_COLORMAPS:
        raise _Invalid(
            f"{_short(value)} is not a known colormap; allowed: {', '.join(NAMED_COLORMAPS)}"
        )
    return name


def _window(value: object) -> tuple[float, float, float, float]:
    names = ("x0", "y0", "x1", "y1")
    raw = _items(value, names)
    x0, y0, x1, y1 = (_real(v, name) for v, name in zip(raw, names, strict=True))
    if x0 >= x1:
        raise _Invalid(f"x0 {_short(raw[0])} >= x1 {_short(raw[2])}; need x0 < x1")
    if y0 >= y1:
        raise _Invalid(f"y0 {_short(raw[1])} >= y1 {_short(raw[3])}; need y0 < y1")
    return x0, y0, x1, y1


def _hex_to_rgb(colour: str) -> tuple[float, float, float]:
    digits = colour[1:]
    if len(digits) == 3:
        digits = "".join(c * 2 for c in digits)
    r, g, b = (int(digits[i : i + 2], 16) / 255.0 for i in (0, 2, 4))
    return r, g, b


# --------------------------------------------------------------------------------------------
# Models


def _describe_model(schema: dict[str, Any], cls: type) -> None:
    """JSON Schema description of a model: the first paragraph of its docstring."""
    doc = schema.get("description", "")
    schema["description"] = " ".join(doc.split("\n\n")[0].split())


_CONFIG = ConfigDict(
    extra="forbid",
    frozen=True,
    allow_inf_nan=False,
    json_schema_extra=_describe_model,
)

_Degrees = Annotated[float, Field(allow_inf_nan=False)]
_Frequency = Annotated[float, Field(ge=0)]
_Elevation = Annotated[float, Field(ge=-90, le=90)]


class Kernel(BaseModel):
    """The Gabor kernel shared by all impulses.

    Attributes
    ----------
    bandwidth : float
        ``a`` > 0, per noise unit: the Gaussian envelope is ``exp(-pi a^2 |x|^2)``.
    truncation : float
        ``t`` in (0, 0.5]: the envelope value at which the kernel is cut to zero, at radius
        ``sqrt(-ln t / pi) / a`` noise units.
    impulses_per_kernel : float
        ``n`` in (0, 256]: mean number of impulses within one kernel radius (area in 2D,
        volume in 3D).
    """

    model_config = _CONFIG

    bandwidth: Annotated[float, _number(_Range(0.0, lo_open=True))] = Field(
        16.0, gt=0, description="Gaussian bandwidth a, per noise unit."
    )
    truncation: Annotated[float, _number(_Range(0.0, 0.5, lo_open=True))] = Field(
        0.05, gt=0, le=0.5, description="Envelope value t at the cut-off radius."
    )
    impulses_per_kernel: Annotated[float, _number(_Range(0.0, 256.0, lo_open=True))] = Field(
        64.0, gt=0, le=256, description="Mean impulses per kernel area (2D) or volume (3D)."
    )

    @property
    def radius(self) -> float:
        """Kernel radius ``r = sqrt(-ln t / pi) / a``, in noise units."""
        return math.sqrt(-math.log(self.truncation) / math.pi) / self.bandwidth


class Region(BaseModel):
    """An annular sector of the frequency plane (a band of the sphere in 3D).

    Attributes
    ----------
    frequency : (float, float)
        ``(F_min, F_max)`` in cycles per noise unit, ``0 <= F_min <= F_max``.
    orientation : (float, float)
        ``(theta_min, theta_max)`` in degrees counter-clockwise from +x,
        ``theta_min <= theta_max <= theta_min + 360``; ``(0, 360)`` is isotropic.
    weight : float
        Relative probability (>= 0) that an impulse draws from this region.
    elevation : (float, float)
        ``(phi_min, phi_max)`` in degrees, ``-90 <= phi_min <= phi_max <= 90``; used by solid
        and surface noise only. Isotropic solid noise needs ``(-90, 90)``.
    """

    model_config = _CONFIG

    frequency: Annotated[
        tuple[_Frequency, _Frequency], _ordered_pair(("F_min", "F_max"), _Range(0.0))
    ] = Field(description="[F_min, F_max] in cycles per noise unit.")
    orientation: Annotated[
        tuple[_Degrees, _Degrees], _ordered_pair(("theta_min", "theta_max"), max_span=360.0)
    ] = Field((0.0, 360.0), description="[theta_min, theta_max] in degrees, span at most 360.")
    weight: Annotated[float, _number(_Range(0.0))] = Field(
        1.0, ge=0, description="Relative probability of the region."
    )
    elevation: Annotated[
        tuple[_Elevation, _Elevation], _ordered_pair(("phi_min", "phi_max"), _Range(-90.0, 90.0))
    ] = Field((0.0, 0.0), description="[phi_min, phi_max] in degrees (solid and surface).")

    @property
    def is_isotropic(self) -> bool:
        """True when the orientation covers the full circle (span 360 degrees)."""
        return self.orientation[1] - self.orientation[0] >= 360.0

    @property
    def is_spherically_isotropic(self) -> bool:
        """True when the directions cover the whole sphere (full circle, elevation -90..90)."""
        return self.is_isotropic and self.elevation == (-90.0, 90.0)


_Stop = Annotated[
    tuple[Annotated[float, Field(ge=0, le=1)], Annotated[str, Field(pattern=_HEX_PATTERN)]],
    BeforeValidator(_stop),
]


def _colormap_schema(schema: dict[str, Any], cls: type) -> None:
    _describe_model(schema, cls)
    for key in ("stops", "name"):
        prop = schema["properties"][key]
        (non_null,) = [s for s in prop.pop("anyOf") if s.get("type") != "null"]
        prop.pop("default", None)
        prop.update(non_null)
    schema["properties"]["stops"]["minItems"] = 2
    schema["properties"]["name"]["enum"] = list(NAMED_COLORMAPS)
    schema["oneOf"] = [{"required": ["stops"]}, {"required": ["name"]}]


class Colormap(BaseModel):
    """The map from normalised noise to colour for 8- and 16-bit outputs.

    Exactly one of ``stops`` and ``name`` is given.

    Attributes
    ----------
    stops : tuple of (float, str), optional
        At least two ``(position, "#rrggbb" or "#rgb")`` stops, positions in [0, 1] and
        non-decreasing; colours are interpolated linearly between stops and held constant
        beyond the first and last.
    name : str, optional
        One of :data:`NAMED_COLORMAPS`.
    """

    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, json_schema_extra=_colormap_schema
    )

    stops: Annotated[tuple[_Stop, ...], BeforeValidator(_stops)] | None = Field(
        None, description="[[position, colour], ...], positions in [0, 1] non-decreasing."
    )
    name: Annotated[str, BeforeValidator(_colormap_name)] | None = Field(
        None, description="A named colormap."
    )

    @model_validator(mode="before")
    @classmethod
    def _exactly_one(cls, data: Any) -> Any:
        if not isinstance(data, Mapping) or set(data) - {"stops", "name"}:
            return data  # not an object, or unknown fields: reported by pydantic
        if data.get("stops", _UNSET) is None:
            raise _Invalid(
                "wrong type null; expected a list of [position, colour] stops", None, at=("stops",)
            )
        if data.get("name", _UNSET) is None:
            raise _Invalid("wrong type null; expected a string", None, at=("name",))
        if "stops" in data and "name" in data:
            raise _Invalid("has both 'stops' and 'name'; expected exactly one", dict(data))
        if "stops" not in data and "name" not in data:
            raise _Invalid("has neither 'stops' nor 'name'; expected exactly one", dict(data))
        return data

    @model_serializer(mode="wrap")
    def _omit_unset(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data: dict[str, Any] = handler(self)
        return {key: value for key, value in data.items() if value is not None}

    def resolved_stops(self) -> tuple[tuple[float, tuple[float, float, float]], ...]:
        """The stops with colours as RGB.

        Returns
        -------
        tuple of (float, (float, float, float))
            ``(position, (r, g, b))`` with position in [0, 1] and r, g, b in [0, 1]
            (sRGB-encoded, as written in the hex colour).
        """
        if self.stops is not None:
            stops: Sequence[tuple[float, str]] = self.stops
        else:
            assert self.name is not None
            stops = NAMED_COLORMAPS[self.name]
        return tuple((float(position), _hex_to_rgb(colour)) for position, colour in stops)


DEFAULT_COLORMAP = Colormap(stops=NAMED_COLORMAPS["grey"])
"""The colormap of a spec that gives none: grey, black at 0 to white at 1."""


def _boolean(value: object) -> bool:
    if not isinstance(value, bool):
        raise _wrong_type(value, "a boolean (true or false)")
    return value


class View(BaseModel):
    """The default view of a spec.

    Attributes
    ----------
    window : (float, float, float, float)
        ``(x0, y0, x1, y1)`` in noise units with ``x0 < x1`` and ``y0 < y1``: the region a
        render covers when no window is given.
    z : float
        The slice (solid) or plane (surface) rendered, in noise units.
    periodic : bool
        Version 3. When true the noise is periodic in x and y with period
        ``P = (x1 - x0, y1 - y0)``, exactly: ``n(x + i P_x, y + j P_y) = n(x, y)`` (a texture
        rendered over the window tiles without a seam). Each period must span at least two
        nominal cells, i.e. ``P >= r`` per axis (``r`` the kernel radius). Default false.
    """

    model_config = _CONFIG

    window: Annotated[tuple[float, float, float, float], BeforeValidator(_window)] = Field(
        (0.0, 0.0, 1.0, 1.0), description="[x0, y0, x1, y1] in noise units."
    )
    z: Annotated[float, _number()] = Field(0.0, description="Slice height in noise units.")
    periodic: Annotated[bool, BeforeValidator(_boolean)] = Field(
        False, description="Periodic (tileable) over the window, period (x1 - x0, y1 - y0)."
    )

    @property
    def period(self) -> tuple[float, float]:
        """``(x1 - x0, y1 - y0)``: the period of periodic noise, noise units."""
        x0, y0, x1, y1 = self.window
        return x1 - x0, y1 - y0


MAPPINGS = ("uv", "surface", "solid")
"""Ways a material maps noise onto a 3D object (:attr:`Material.mapping`)."""

ALBEDO_COLORMAP = "colormap"
""":attr:`Material.albedo` value meaning "the spec's colormap of the noise"."""

_ALBEDO_PATTERN = r"^(?:colormap|#(?:[0-9a-fA-F]{3}|[0-9a-fA-F]{6}))$"


def _albedo(value: object) -> str:
    text = _string(value)
    if text != ALBEDO_COLORMAP and not _HEX_COLOUR.fullmatch(text):
        raise _Invalid(
            f"{_short(value)} is not allowed; expected 'colormap' or a hex colour "
            "'#rgb' or '#rrggbb'"
        )
    return text


_Unit = Annotated[float, Field(ge=0, le=1)]


class Material(BaseModel):
    """How the noise drives a physically based material on a 3D object (format version 2).

    The noise ``n`` at a shaded point is mapped to ``t = clamp(0.5 + n / 6, 0, 1)`` (the same
    +-3 sigma mapping as the colormap of 8-bit images); every channel is then a linear ramp in
    ``t``.

    The preview object is scaled to fit the unit sphere (radius 1 *object unit*) and placed
    with its centre at the centre of ``view.window``, at depth ``view.z``, so that the object
    spans the window's width: a point ``x`` of the object (object units) is the noise point
    ``c + k x`` with ``c = ((x0 + x1) / 2, (y0 + y1) / 2, z)`` and
    ``k = scale * (x1 - x0) / 2`` noise units per object unit.

    Attributes
    ----------
    mapping : {"uv", "surface", "solid"}
        ``"uv"``: the 2D noise of the spec (for a solid or surface spec, its regions' ``theta``
        ranges as a 2D spec) through the mesh's texture coordinates, at
        ``c_xy + uv_scale * k * e * (uv - 0.5)`` where ``e`` is the mesh's *UV extent* (object
        units per UV unit along u and v, e.g. ``(2 pi, pi)`` for the unit sphere);
        ``"surface"``: setup-free surface noise at the object point with its normal;
        ``"solid"``: solid noise at the object point. A 2D spec shown with ``"surface"`` or
        ``"solid"`` uses its regions with elevation 0. Default ``"surface"``.
    albedo : str
        ``"colormap"`` (default): the base colour is ``colormap(t)`` of the spec's colormap;
        or a fixed ``"#rrggbb"`` / ``"#rgb"`` colour. sRGB-encoded.
    roughness : (float, float)
        ``(r_min, r_max)``, perceptual roughness at ``t = 0`` and ``t = 1``,
        ``0 <= r_min <= r_max <= 1``; GGX ``alpha = roughness^2``. Default ``(0.35, 0.8)``.
    metalness : (float, float)
        ``(m_min, m_max)``, metalness at ``t = 0`` and ``t = 1``, ``0 <= m_min <= m_max <= 1``.
        Default ``(0, 0)`` (a dielectric).
    height : float
        Bump height in object units: the surface is displaced along its normal by
        ``height * t`` (shading only, bump mapping). ``0 <= height <= 0.1``; 0 turns bumps off.
        Default 0.004.
    scale : float
        Multiplier of the automatic object scale ``(x1 - x0) / 2`` noise units per object unit,
        > 0 (at most 1e6). Default 1: the object's diameter spans the view window's width.
    uv_scale : float
        Multiplier of the automatic UV scale of the ``"uv"`` mapping, > 0 (at most 1e6).
        Default 1: on the sphere's equator UV noise has the feature size of solid noise.
    """

    model_config = _CONFIG

    mapping: Literal["uv", "surface", "solid"] = Field(
        "surface", description="'uv' (2D noise through UVs), 'surface' or 'solid'."
    )
    albedo: Annotated[str, BeforeValidator(_albedo)] = Field(
        ALBEDO_COLORMAP,
        pattern=_ALBEDO_PATTERN,
        description="'colormap' (the spec's colormap of the noise) or a hex colour (sRGB).",
    )
    roughness: Annotated[tuple[_Unit, _Unit], _ordered_pair(("r_min", "r_max"), _UNIT)] = Field(
        (0.35, 0.8), description="[r_min, r_max]: perceptual roughness at t = 0 and 1."
    )
    metalness: Annotated[tuple[_Unit, _Unit], _ordered_pair(("m_min", "m_max"), _UNIT)] = Field(
        (0.0, 0.0), description="[m_min, m_max]: metalness at t = 0 and 1."
    )
    height: Annotated[float, _number(_Range(0.0, 0.1))] = Field(
        0.004, ge=0, le=0.1, description="Bump height in object units (displacement height * t)."
    )
    scale: Annotated[float, _number(_Range(0.0, 1e6, lo_open=True))] = Field(
        1.0, gt=0, le=1e6, description="Multiplier of the object scale (x1 - x0) / 2."
    )
    uv_scale: Annotated[float, _number(_Range(0.0, 1e6, lo_open=True))] = Field(
        1.0, gt=0, le=1e6, description="Multiplier of the automatic UV scale."
    )

    @property
    def albedo_rgb(self) -> tuple[float, float, float] | None:
        """The fixed albedo as sRGB ``(r, g, b)`` in [0, 1], or None for ``"colormap"``."""
        if self.albedo == ALBEDO_COLORMAP:
            return None
        return _hex_to_rgb(self.albedo)


DEFAULT_MATERIAL = Material()
"""The material of a spec that gives none (and of every migrated version 1 file)."""


def _period_fits_kernel(spec: NoiseSpec) -> NoiseSpec:
    """Refuse a periodic window smaller than two nominal cells (``r``) along x or y."""
    if not spec.view.periodic:
        return spec
    # The kernel radius r = sqrt(-ln t / pi) / a, as designer.params.kernel_radius computes it
    # (duplicated: this module is the bottom layer and imports nothing above it). The nominal
    # cell side is r / 2 (designer.params.CELLS_PER_RADIUS), so two cells are r.
    radius = math.sqrt(-math.log(spec.kernel.truncation) / math.pi) / spec.kernel.bandwidth
    period_x, period_y = spec.view.period
    if min(period_x, period_y) < radius:
        digits = max(0, 2 - math.floor(math.log10(radius)))
        smallest = math.ceil(radius * 10**digits) / 10**digits
        raise _Invalid(
            f"period {period_x:g} x {period_y:g} is too small for the kernel; allowed: "
            f">= {smallest:.{digits}f} per axis (2 cells of r/2)",
            list(spec.view.window),
            at=("view", "window"),
        )
    return spec


class NoiseSpec(BaseModel):
    """A Gabor noise spec, format version 3.

    Attributes
    ----------
    format : "gabor-noise-spec"
        Identifies the file type.
    version : 3
        Format version (version 1 and 2 files are migrated when read).
    name : str
        Non-empty name.
    description : str
        Free text.
    seed : int
        0 to 2**32 - 1; selects the impulses.
    dimension : {"2d", "solid", "surface"}
        Plane noise, solid (3D) noise, or surface noise.
    kernel : Kernel
        The Gabor kernel.
    regions : tuple of Region
        1 to 16 frequency regions, at least one with weight > 0.
    colormap : Colormap
        Colours for 8- and 16-bit outputs.
    view : View
        Default window and slice; ``view.periodic`` (version 3) makes the noise tileable.
    material : Material
        How the noise drives a material on 3D objects (version 2; defaults when absent).
    """

    model_config = _CONFIG

    format: Literal["gabor-noise-spec"] = Field(description="Exactly 'gabor-noise-spec'.")
    version: Annotated[Literal[3], BeforeValidator(_version)] = Field(
        description="Spec format version."
    )
    name: Annotated[str, BeforeValidator(_name)] = Field(
        min_length=1, pattern=r"\S", description="Non-empty name."
    )
    description: Annotated[str, BeforeValidator(_string)] = Field("", description="Free text.")
    seed: Annotated[int, BeforeValidator(_seed)] = Field(
        0, ge=0, le=UINT32_MAX, description="Random seed, uint32."
    )
    dimension: Literal["2d", "solid", "surface"] = Field(
        "2d", description="'2d' plane, 'solid' 3D, or 'surface' noise."
    )
    kernel: Kernel = Field(Kernel(), description="The Gabor kernel.")
    regions: Annotated[
        tuple[Region, ...], BeforeValidator(_regions), AfterValidator(_some_weight)
    ] = Field(
        description="1 to 16 frequency regions.",
        json_schema_extra={"minItems": 1, "maxItems": MAX_REGIONS},
    )
    colormap: Colormap = Field(DEFAULT_COLORMAP, description="Colours for 8/16-bit outputs.")
    view: View = Field(View(), description="Default window and slice.")
    material: Material = Field(
        DEFAULT_MATERIAL, description="Material preview on 3D objects (version 2)."
    )

    @model_validator(mode="after")
    def _period_fits(self) -> NoiseSpec:
        return _period_fits_kernel(self)

    @property
    def dims(self) -> int:
        """Number of spatial dimensions: 2 for ``"2d"``, 3 for ``"solid"`` and ``"surface"``."""
        return 2 if self.dimension == "2d" else 3

    @property
    def region_probabilities(self) -> tuple[float, ...]:
        """Probability of each region, ``weight / sum(weights)``."""
        total = math.fsum(region.weight for region in self.regions)
        return tuple(region.weight / total for region in self.regions)

    def with_changes(self, **changes: Any) -> NoiseSpec:
        """A re-validated copy with some top-level fields replaced; see :func:`replace`."""
        return replace(self, **changes)


# --------------------------------------------------------------------------------------------
# Validation errors -> SpecProblems


def _field_path(loc: Sequence[int | str]) -> str:
    path = ""
    for part in loc:
        if isinstance(part, int):
            path += f"[{part}]"
        else:
            path += f".{part}" if path else str(part)
    return path


def _models_in(annotation: object) -> list[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found: list[type[BaseModel]] = []
    for arg in typing.get_args(annotation):
        found.extend(_models_in(arg))
    return found


def _model_at(loc: Sequence[int | str]) -> type[BaseModel] | None:
    """The model class holding the object at ``loc`` (list indices skipped)."""
    model: type[BaseModel] = NoiseSpec
    for part in loc:
        if isinstance(part, int):
            continue
        info = model.model_fields.get(part)
        models = _models_in(info.annotation) if info is not None else []
        if not models:
            return None
        model = models[0]
    return model


_TYPE_NAMES = {
    "string_type": "a string",
    "int_type": "an integer",
    "float_type": "a number",
    "bool_type": "a boolean",
    "model_type": "an object",
    "model_attributes_type": "an object",
    "dict_type": "an object",
    "tuple_type": "a list",
    "list_type": "a list",
}


def _problem(error: Mapping[str, Any]) -> SpecProblem:
    loc: tuple[int | str, ...] = tuple(error["loc"])
    kind: str = error["type"]
    value = error.get("input")
    ctx = error.get("ctx") or {}
    cause = ctx.get("error")
    if isinstance(cause, _Invalid):
        loc += cause.at
        message = str(cause)
        if cause.value is not _UNSET:
            value = cause.value
    elif kind == "value_error":
        message = str(cause) if cause is not None else error["msg"].removeprefix("Value error, ")
    elif kind == "missing":
        value = None
        message = "missing required field"
    elif kind == "extra_forbidden":
        model = _model_at(loc[:-1])
        allowed = ", ".join(model.model_fields) if model is not None else "?"
        message = f"unknown field; allowed fields: {allowed}"
    elif kind == "literal_error":
        message = f"{_short(value)} is not allowed; expected {ctx.get('expected')}"
    elif kind in _TYPE_NAMES:
        message = f"wrong type {_describe(value)}; expected {_TYPE_NAMES[kind]}"
    else:
        message = f"{_short(value)}: {error['msg']}"
    return SpecProblem(_field_path(loc), value, message)


def _from_validation_error(exc: ValidationError, source: str) -> SpecError:
    return SpecError(source, [_problem(error) for error in exc.errors()])


# --------------------------------------------------------------------------------------------
# Reading


class _DuplicateKey(ValueError):
    pass


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    data: dict[str, Any] = {}
    for key, value in pairs:
        if key in data:
            raise _DuplicateKey(key)
        data[key] = value
    return data


def _json_type(value: object) -> str:
    if isinstance(value, list):
        return "a JSON array"
    if isinstance(value, str):
        return "a JSON string"
    if isinstance(value, bool):
        return "a JSON boolean"
    if isinstance(value, int | float):
        return "a JSON number"
    if value is None:
        return "JSON null"
    return f"a {type(value).__name__}"


def _decode(text: str, source: str) -> Any:
    try:
        return json.loads(text, object_pairs_hook=_unique_keys)
    except json.JSONDecodeError as exc:
        problem = SpecProblem(
            "", None, f"invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}"
        )
        raise SpecError(source, [problem]) from exc
    except _DuplicateKey as exc:
        key = exc.args[0]
        problem = SpecProblem("", key, f"invalid JSON: duplicate key {key!r} in an object")
        raise SpecError(source, [problem]) from exc


def migrate(raw: dict[str, Any], source: str = "<spec>") -> dict[str, Any]:
    """Upgrade a raw spec dict to :data:`CURRENT_VERSION`.

    Parameters
    ----------
    raw : dict
        The decoded JSON object; not modified.
    source : str
        File path or ``"<spec>"``, for error messages.

    Returns
    -------
    dict
        ``raw`` itself when its version is current, or missing or not an integer (validation
        then reports it); otherwise an upgraded copy.

    Raises
    ------
    SpecError
        When the version is newer than :data:`CURRENT_VERSION`, or older with no chain of
        :data:`MIGRATIONS` leading to it.
    """
    version = raw.get("version")
    whole = _whole(version)
    if whole is None:
        return raw
    current = whole
    if current == CURRENT_VERSION:
        return raw
    if current > CURRENT_VERSION:
        message = f"{version} is newer than this tool supports ({CURRENT_VERSION})"
        raise SpecError(source, [SpecProblem("version", version, message)])
    oldest = CURRENT_VERSION
    while oldest - 1 in MIGRATIONS:
        oldest -= 1
    if current < oldest:
        if oldest == CURRENT_VERSION:
            message = f"{version} is not supported; expected {CURRENT_VERSION}"
        else:
            message = f"{version} is not supported; allowed: {oldest} to {CURRENT_VERSION}"
        raise SpecError(source, [SpecProblem("version", version, message)])
    data = copy.deepcopy(raw)
    while current < CURRENT_VERSION:
        try:
            data = MIGRATIONS[current](data)
        except MigrationProblem as problem:
            raise SpecError(
                source, [SpecProblem(problem.field, problem.value, str(problem))]
            ) from None
        current += 1
        data["version"] = current
    return data


def _v1_to_v2(raw: dict[str, Any]) -> dict[str, Any]:
    """Version 1 -> 2: add the default ``material`` section."""
    if "material" in raw:
        raise MigrationProblem(
            "material", raw["material"], "unknown field in version 1; material needs version 2"
        )
    raw["material"] = DEFAULT_MATERIAL.model_dump(mode="json")
    return raw


MIGRATIONS[1] = _v1_to_v2


def _v2_to_v3(raw: dict[str, Any]) -> dict[str, Any]:
    """Version 2 -> 3: nothing changes (``view.periodic`` is new and defaults to false)."""
    view = raw.get("view")
    if isinstance(view, dict) and "periodic" in view:
        raise MigrationProblem(
            "view.periodic",
            view["periodic"],
            "unknown field in version 2; periodic needs version 3",
        )
    return raw


MIGRATIONS[2] = _v2_to_v3


def _validate(raw: object, source: str) -> NoiseSpec:
    if not isinstance(raw, dict):
        message = f"top level is {_json_type(raw)}; expected a JSON object"
        raise SpecError(source, [SpecProblem("", raw, message)])
    data = migrate(raw, source)
    try:
        return NoiseSpec.model_validate(data)
    except ValidationError as exc:
        raise _from_validation_error(exc, source) from None


def parse_spec(data: Mapping[str, Any] | str, source: str = "<spec>") -> NoiseSpec:
    """Validate a spec given as a decoded JSON object or as JSON text.

    Parameters
    ----------
    data : dict or str
        The spec as a dict (not modified) or JSON text.
    source : str
        Name used in error messages (a file path, or ``"<spec>"``).

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        Invalid JSON, a top level that is not an object, an unsupported version, or any
        validation problem (all of them, in ``problems``).
    """
    raw: object = _decode(data, source) if isinstance(data, str) else data
    if isinstance(raw, Mapping) and not isinstance(raw, dict):
        raw = dict(raw)
    return _validate(raw, source)


def load_spec(path: str | os.PathLike[str]) -> NoiseSpec:
    """Read and validate a spec file (UTF-8 JSON; a byte-order mark is allowed).

    Parameters
    ----------
    path : str or path-like
        The file. Error messages name it as given.

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        The file cannot be read, is not UTF-8, is not valid JSON, or is not a valid spec.
    """
    source = os.fspath(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise SpecError(source, [SpecProblem("", None, f"cannot read file: {reason}")]) from exc
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        message = f"not UTF-8 text: byte 0x{data[exc.start]:02x} at offset {exc.start}"
        raise SpecError(source, [SpecProblem("", None, message)]) from exc
    return _validate(_decode(text, source), source)


# --------------------------------------------------------------------------------------------
# Writing


def spec_to_dict(spec: NoiseSpec) -> dict[str, Any]:
    """The spec as a JSON-ready dict.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    dict
        Every field present (defaults filled in), tuples as lists, keys in contract order:
        format, version, name, description, seed, dimension, kernel, regions, colormap, view,
        material.
        The colormap holds only the one of ``stops`` / ``name`` that is set.
    """
    data: dict[str, Any] = spec.model_dump(mode="json")
    return data


def dumps_spec(spec: NoiseSpec) -> str:
    """The spec as JSON text: 2-space indent, non-ASCII kept, trailing newline.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    str
    """
    return json.dumps(spec_to_dict(spec), indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def save_spec(spec: NoiseSpec, path: str | os.PathLike[str]) -> None:
    """Write a spec as JSON (see :func:`dumps_spec`), atomically.

    The text goes to a temporary file in the same directory, is flushed to disk and then
    renamed over ``path``: a reader, or a crash, sees the old file or the new one, never half a
    file. On failure the temporary file is removed and the original is untouched. A symbolic
    link is followed (its target is replaced); an existing file keeps its permissions.

    Parameters
    ----------
    spec : NoiseSpec
    path : str or path-like
        Destination; its directory must exist.
    """
    write_text(path, dumps_spec(spec))


def replace(spec: NoiseSpec, **changes: Any) -> NoiseSpec:
    """A copy of ``spec`` with top-level fields replaced, validated again.

    Unlike ``model_copy(update=...)``, the result is checked like a loaded file.

    Parameters
    ----------
    spec : NoiseSpec
    **changes
        New values for top-level fields, as models or as JSON-like values (a nested field such
        as ``kernel`` is replaced as a whole: ``kernel={"bandwidth": 8}`` resets the others to
        their defaults).

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        When the result is not a valid spec (source ``"<spec>"``).
    """
    data = spec_to_dict(spec)
    data.update(changes)
    return _validate(data, "<spec>")


# --------------------------------------------------------------------------------------------
# JSON Schema


def json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of the current spec format version (3).

    Returns
    -------
    dict
        ``NoiseSpec.model_json_schema()`` with ``$schema``, ``$id`` and ``title`` set. Some
        rules are not expressible in it and are checked only by this module (``F_min <=
        F_max``, orientation span, at least one positive weight, window order, colour order).
    """
    schema = NoiseSpec.model_json_schema()
    schema.pop("title", None)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": f"Gabor noise spec, version {CURRENT_VERSION}",
        **schema,
    }


def _schema_text() -> str:
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


def write_schema(path: str | os.PathLike[str] = SCHEMA_PATH) -> None:
    """Write :func:`json_schema` as JSON (2-space indent, trailing newline), atomically.

    Parameters
    ----------
    path : str or path-like
        Destination; default the committed copy, :data:`SCHEMA_PATH`.
    """
    write_text(path, _schema_text())


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m designer.spec``: print the JSON Schema, or write it with --write-schema.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status.
    """
    parser = argparse.ArgumentParser(prog="python -m designer.spec", description=main.__doc__)
    parser.add_argument(
        "--write-schema",
        nargs="?",
        const=str(SCHEMA_PATH),
        metavar="PATH",
        help=f"write the JSON Schema to PATH (default {SCHEMA_PATH})",
    )
    args = parser.parse_args(argv)
    if args.write_schema is None:
        sys.stdout.write(_schema_text())
    else:
        write_schema(args.write_schema)
        print(f"wrote {args.write_schema}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
