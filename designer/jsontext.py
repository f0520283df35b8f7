"""JSON text from outside (spec files, GUI state files, image metadata), decoded with bounds.

Python's :func:`json.loads` raises :class:`RecursionError` on arrays or objects nested about a
thousand deep and a bare :class:`ValueError` on integers of more than 4300 digits; neither says
where. :func:`loads` refuses both as :class:`JSONLimitError` (a :class:`ValueError`, so callers
that already treat bad JSON as a :class:`json.JSONDecodeError` or a ``ValueError`` refuse these
the same way), with the line and column, before Python's decoder sees the text.
"""

from __future__ import annotations

import json
import re
import sys
from collections.abc import Callable
from typing import Any

__all__ = ["MAX_DEPTH", "JSONLimitError", "loads", "nesting_error"]

MAX_DEPTH = 64
"""Deepest nesting of arrays and objects accepted. A spec needs 4 (``regions[0].frequency``);
the GUI's state files about 6."""

_STRUCTURE = re.compile(r'[\\"\[\]{}]')


class JSONLimitError(ValueError):
    """JSON text beyond a bound: nested too deep, or a number too long to convert.

    Attributes
    ----------
    message : str
        What was refused and the bound, e.g. ``"nested deeper than 64 levels (allowed: at
        most 64)"``.
    lineno, colno : int
        Where, 1-based (as :class:`json.JSONDecodeError` has them).
    """

    def __init__(self, message: str, text: str, position: int) -> None:
        self.message = message
        self.lineno = text.count("\n", 0, position) + 1
        self.colno = position - (text.rfind("\n", 0, position) + 1) + 1
        super().__init__(f"{message} at line {self.lineno} column {self.colno}")


def nesting_error(text: str, max_depth: int = MAX_DEPTH) -> JSONLimitError | None:
    """The first place ``text`` nests arrays and objects deeper than ``max_depth``, if any.

    One linear pass over the structural characters (string contents and escapes skipped), so
    it is safe on hostile input of any size and nesting.

    Parameters
    ----------
    text : str
        JSON text (need not be valid: the decoder reports other errors).
    max_depth : int
        Deepest nesting allowed (1 is a flat array or object).

    Returns
    -------
    JSONLimitError or None
    """
    depth = 0
    in_string = False
    escaped_at = -1
    for match in _STRUCTURE.finditer(text):
        position = match.start()
        if position == escaped_at:
            continue
        character = match.group()
        if in_string:
            if character == "\\":
                escaped_at = position + 1
            elif character == '"':
                in_string = False
        elif character == '"':
            in_string = True
        elif character in "[{":
            depth += 1
            if depth > max_depth:
                message = f"nested deeper than {max_depth} levels (allowed: at most {max_depth})"
                return JSONLimitError(message, text, position)
        elif character in "]}":
            depth -= 1
    return None


def loads(
    text: str,
    max_depth: int = MAX_DEPTH,
    object_pairs_hook: Callable[[list[tuple[str, Any]]], Any] | None = None,
) -> Any:
    """:func:`json.loads` with the nesting bounded and every failure a ``ValueError``.

    Parameters
    ----------
    text : str
        JSON text.
    max_depth : int
        Deepest nesting of arrays and objects allowed.
    object_pairs_hook : callable, optional
        As for :func:`json.loads`.

    Returns
    -------
    object
        The decoded value.

    Raises
    ------
    json.JSONDecodeError
        Not JSON.
    JSONLimitError
        Nested deeper than ``max_depth``, or an integer longer than Python converts.
    """
    error = nesting_error(text, max_depth)
    if error is not None:
        raise error
    try:
        return json.loads(text, object_pairs_hook=object_pairs_hook)
    except json.JSONDecodeError:
        raise
    except RecursionError as exc:  # a max_depth beyond the interpreter's stack
        raise JSONLimitError("nested too deep for this interpreter", text, 0) from exc
    except ValueError as exc:
        if "integer string conversion" not in str(exc):
            raise
        limit = sys.get_int_max_str_digits()
        long_number = re.search(rf"\d{{{limit + 1},}}", text)
        message = f"a number with more than {limit} digits (allowed: at most {limit})"
        raise JSONLimitError(message, text, long_number.start() if long_number else 0) from exc
