"""The one-line error machinery of spec validation.

:class:`SpecError` and :class:`SpecProblem` are what callers see; the private helpers are the
"before" validators' checks (they raise :class:`Invalid` with a final message naming the value
and what is allowed) and the translation of pydantic's ``ValidationError`` into problems with
field paths (``regions[2].frequency``).
"""

from __future__ import annotations

import math
import numbers
import operator
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, BeforeValidator, ValidationError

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


UNSET: Any = object()


class Invalid(ValueError):
    """Raised by validators: ``message`` is final; ``at`` extends the field path."""

    def __init__(self, message: str, value: object = UNSET, at: tuple[int | str, ...] = ()):
        super().__init__(message)
        self.value = value
        self.at = at


def one_line(text: object) -> str:
    """``text`` as one line: every run of whitespace (newlines included) becomes one space.

    The CLI's refusals and the gallery's failure notes are one line each, whatever an
    underlying error (OpenImageIO, OSError, pydantic) put in its message.
    """
    return " ".join(str(text).split())


def short_repr(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _describe(value: object) -> str:
    """``str ('16')`` for a wrong-type message; ``null`` for None."""
    if value is None:
        return "null"
    return f"{type(value).__name__} ({short_repr(value)})"


def _join(label: str, text: str) -> str:
    return f"{label} {text}" if label else text


def wrong_type(value: object, expected: str, label: str = "") -> Invalid:
    if label:
        return Invalid(f"{label} has wrong type {_describe(value)}; expected {expected}", value)
    return Invalid(f"wrong type {_describe(value)}; expected {expected}", value)


# --------------------------------------------------------------------------------------------
# Field checks (run as "before" validators on the raw values, so messages show the value as
# written: 40 stays 40, -1.0 stays -1.0).


@dataclass(frozen=True)
class Range:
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


def real_value(value: object, label: str = "", allowed: Range | None = None) -> float:
    """Check a finite real (bool excluded) in ``allowed``; return it as a float."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise wrong_type(value, "a number", label)
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        raise Invalid(_join(label, f"{short_repr(value)} is not allowed; expected a finite number"))
    if allowed is not None and x not in allowed:
        raise Invalid(_join(label, f"{short_repr(value)} is out of range; allowed: {allowed}"))
    return x


def whole_number(value: object) -> int | None:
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


def integer_value(value: object, allowed: Range | None = None) -> int:
    """Check an integer (bool excluded; a float with no fractional part is accepted)."""
    n = whole_number(value)
    if n is None:
        raise wrong_type(value, "an integer")
    if allowed is not None and n not in allowed:
        raise Invalid(f"{short_repr(value)} is out of range; allowed: {allowed}")
    return n


def number_field(allowed: Range | None = None) -> BeforeValidator:
    return BeforeValidator(lambda value: real_value(value, allowed=allowed))


def list_items(value: object, names: Sequence[str]) -> Sequence[object]:
    """Check a JSON array with one item per name."""
    expected = f"[{', '.join(names)}]"
    if not isinstance(value, list | tuple):
        raise wrong_type(value, f"a list {expected}")
    if len(value) != len(names):
        raise Invalid(
            f"{short_repr(value)} has {len(value)} item{'s' if len(value) != 1 else ''}; "
            f"expected {len(names)}: {expected}"
        )
    return value


def _difference(raw_lo: object, raw_hi: object, lo: float, hi: float) -> str:
    """``hi - lo`` as written: exact for integers, 10 significant digits otherwise."""
    if isinstance(raw_lo, int) and isinstance(raw_hi, int):
        return str(raw_hi - raw_lo)
    return f"{hi - lo:.10g}"


def ordered_pair(
    names: tuple[str, str], allowed: Range | None = None, max_span: float | None = None
) -> BeforeValidator:
    def check(value: object) -> tuple[float, float]:
        raw = list_items(value, names)
        lo, hi = (real_value(v, name, allowed) for v, name in zip(raw, names, strict=True))
        if lo > hi:
            raise Invalid(f"{names[0]} {short_repr(raw[0])} > {names[1]} {short_repr(raw[1])}")
        if max_span is not None and hi - lo > max_span:
            raise Invalid(
                f"span {_difference(raw[0], raw[1], lo, hi)} degrees > {max_span:g} "
                f"({names[0]} {short_repr(raw[0])}, {names[1]} {short_repr(raw[1])})"
            )
        return lo, hi

    return BeforeValidator(check)


def string_value(value: object) -> str:
    if not isinstance(value, str):
        raise wrong_type(value, "a string")
    return value


# --------------------------------------------------------------------------------------------
# Validation errors -> SpecProblems


def field_path(loc: Sequence[int | str]) -> str:
    """A field's path as problems name it.

    Parameters
    ----------
    loc : sequence of int or str
        Keys and list indices from the top level, e.g. ``("regions", 1, "frequency")``.

    Returns
    -------
    str
        ``kernel.bandwidth``, ``regions[1].frequency``; a name that is not printable (a
        newline, a control or unassigned character, a lone surrogate: an unknown field in a
        hostile file) is shown as its repr, so that the problem stays one line and names the
        field exactly.
    """
    path = ""
    for part in loc:
        if isinstance(part, int):
            path += f"[{part}]"
        else:
            name = str(part) if str(part).isprintable() else repr(str(part))
            path += f".{name}" if path else name
    return path


def _models_in(annotation: object) -> list[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found: list[type[BaseModel]] = []
    for arg in typing.get_args(annotation):
        found.extend(_models_in(arg))
    return found


def _model_at(root: type[BaseModel], loc: Sequence[int | str]) -> type[BaseModel] | None:
    """The model class holding the object at ``loc`` under ``root`` (list indices skipped)."""
    model: type[BaseModel] = root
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


def _problem(error: Mapping[str, Any], root: type[BaseModel]) -> SpecProblem:
    loc: tuple[int | str, ...] = tuple(error["loc"])
    kind: str = error["type"]
    value = error.get("input")
    ctx = error.get("ctx") or {}
    cause = ctx.get("error")
    if isinstance(cause, Invalid):
        loc += cause.at
        message = str(cause)
        if cause.value is not UNSET:
            value = cause.value
    elif kind == "value_error":
        message = str(cause) if cause is not None else error["msg"].removeprefix("Value error, ")
    elif kind == "missing":
        value = None
        message = "missing required field"
    elif kind == "extra_forbidden":
        model = _model_at(root, loc[:-1])
        allowed = ", ".join(model.model_fields) if model is not None else "?"
        message = f"unknown field; allowed fields: {allowed}"
    elif kind == "literal_error":
        message = f"{short_repr(value)} is not allowed; expected {ctx.get('expected')}"
    elif kind in _TYPE_NAMES:
        message = f"wrong type {_describe(value)}; expected {_TYPE_NAMES[kind]}"
    else:
        message = f"{short_repr(value)}: {error['msg']}"
    return SpecProblem(field_path(loc), value, message)


def from_validation_error(exc: ValidationError, source: str, root: type[BaseModel]) -> SpecError:
    """pydantic's errors for a document of model ``root`` as one :class:`SpecError`.

    Parameters
    ----------
    exc : pydantic.ValidationError
    source : str
        File path or ``"<spec>"``.
    root : type of BaseModel
        The model the document was validated against (to list allowed fields).

    Returns
    -------
    SpecError
        One :class:`SpecProblem` per pydantic error, with field paths and final messages.
    """
    return SpecError(source, [_problem(error, root) for error in exc.errors()])
