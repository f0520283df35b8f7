"""JSON text from outside (spec files, GUI state files, image metadata), decoded with bounds.

Python's :func:`json.loads` raises :class:`RecursionError` on arrays or objects nested about a
thousand deep and a bare :class:`ValueError` on integers of more than 4300 digits; neither says
where. :func:`loads` refuses both as :class:`JSONLimitError` (a :class:`ValueError`, so callers
that already treat bad JSON as a :class:`json.JSONDecodeError` or a ``ValueError`` refuse these
the same way), with the line and column, before Python's decoder sees the text.
"""

from __future__ import annotations

import gc
import json
import re
import sys
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["MAX_DEPTH", "SCAN_CHUNK", "JSONLimitError", "loads", "nesting_error"]

MAX_DEPTH = 64
"""Deepest nesting of arrays and objects accepted. A spec needs 4 (``regions[0].frequency``);
the GUI's state files about 6."""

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


SCAN_CHUNK = 1 << 18
"""Characters :func:`nesting_error` scans at a time: its working memory is about 30 bytes a
character of one chunk (8 MiB), whatever the length of the text (a whole 55 MB text at once
took 3 GB of int64 index arrays)."""


def nesting_error(text: str, max_depth: int = MAX_DEPTH) -> JSONLimitError | None:
    """The first place ``text`` nests arrays and objects deeper than ``max_depth``, if any.

    A few vectorised passes (numpy) over each chunk of :data:`SCAN_CHUNK` characters, so it is
    fast on hostile input of any nesting and its memory is bounded on input of any size: a
    quote preceded by an odd run of backslashes is escaped, the others open and close strings,
    and brackets outside strings are counted. Between chunks it carries the depth, whether a
    string is open and the parity of a run of backslashes the chunk ended in. (A backslash
    outside a string is invalid JSON: the decoder stops there, so the count before it is what
    matters, and is exact.)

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
    depth, in_string, odd_backslashes = 0, 0, 0
    for start in range(0, len(text), SCAN_CHUNK):
        chunk = text[start : start + SCAN_CHUNK].encode("utf-32-le", "surrogatepass")
        codes = np.frombuffer(chunk, dtype="<u4")
        index = np.arange(len(codes), dtype=np.int32)
        backslash = codes == 92
        # the last position <= i that is not a backslash (before the first: -1, or -2 when the
        # previous chunk ended in an odd run, so the run counts one longer): a quote at i is
        # escaped when the run of backslashes just before it is odd
        last_other = np.maximum.accumulate(np.where(backslash, -1 - odd_backslashes, index))
        run_before = np.empty(len(codes), dtype=np.int32)
        run_before[0] = odd_backslashes
        run_before[1:] = index[:-1] - last_other[:-1]
        quote = (codes == 34) & (run_before % 2 == 0)
        quotes = np.cumsum(quote, dtype=np.int32)
        inside = ((quotes + in_string) % 2 == 1) & ~quote
        opening = ((codes == 91) | (codes == 123)) & ~inside
        closing = ((codes == 93) | (codes == 125)) & ~inside
        steps = opening.astype(np.int8) - closing.astype(np.int8)
        depths = np.cumsum(steps, dtype=np.int64) + depth
        too_deep = np.flatnonzero(depths > max_depth)
        if too_deep.size:
            message = f"nested deeper than {max_depth} levels (allowed: at most {max_depth})"
            return JSONLimitError(message, text, start + int(too_deep[0]))
        depth = int(depths[-1])
        in_string = int(quotes[-1] + in_string) % 2
        odd_backslashes = int(len(codes) - 1 - last_other[-1]) % 2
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
    collecting = gc.isenabled()
    gc.disable()  # decoded JSON holds no cycles: a collection while it is built is wasted work
    try:  # (a state file of many small arrays took 3.5 times as long with it)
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
    finally:
        if collecting:
            gc.enable()
