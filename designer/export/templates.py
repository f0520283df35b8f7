"""The export templates (``shaders/export/*.j2``, ``shaders/export/webgl.html``) and their filters.

Every target's text comes from a Jinja2 template next to the GLSL templates it includes
(package data ``designer.shaders.export``, read through :func:`designer.gpu.shaderlib.read_shader`):

- ``program.glsl.j2``: the part every target shares (``GN_PRECISE``, the ``#define`` lines,
  the library note, the baked text; :mod:`designer.export.program`);
- ``glsl.glsl.j2``, ``shadertoy.glsl.j2``: a target's header comment and framing;
  ``parameters.j2``: the header's "Parameters:" lines, included by both;
- ``webgl_stage.glsl.j2``, ``webgl.html``: the WebGL page's shader stages and the page.

Conventions: no autoescaping (GLSL; the HTML fields are escaped by :mod:`designer.export.webgl`
before they are filled in), undefined names are errors, block tags leave no blank lines
(``trim_blocks``, ``lstrip_blocks``), and a template line ending in a backslash continues on
the next line (the backslash, the line end and the next line's indentation are removed
before Jinja reads the template), so long prose lines stay readable in the file. Filters:
``number`` (``6g``), ``comment`` (:func:`comment`), ``xml_comment`` (:func:`xml_comment`).
"""

from __future__ import annotations

import functools
import re
import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from ..gpu.shaderlib import read_shader

if TYPE_CHECKING:
    import jinja2

__all__ = ["comment", "number", "render", "software", "xml_comment"]

FOLDER = "export"
"""Folder of the templates under the shaders root."""

_CONTINUATION = re.compile(r"\\\n[ \t]*")


def number(value: float) -> str:
    """A number for prose: 6 significant digits (``f"{value:.6g}"``).

    Parameters
    ----------
    value : float

    Returns
    -------
    str
    """
    return f"{value:.6g}"


def comment(text: str, width: int = 97) -> str:
    """``//`` comment lines of ``text``, long ones wrapped with a hanging indent.

    The text is made safe for any GLSL version: ASCII only (other characters as ``&#N;``;
    GLSL 3.30 allows no others, even in comments) and no line ending in a backslash (a line
    continuation would swallow the next line into the comment).

    Parameters
    ----------
    text : str
        One comment line per line (a final line end is dropped).
    width : int
        Columns of text after ``// `` at most (a longer word stays whole).

    Returns
    -------
    str
        The comment, lines joined by ``\\n``, no final line end.
    """
    return _comment_lines(text.removesuffix("\n").split("\n"), width)


def xml_comment(text: str, width: int = 97) -> str:
    """The body of an XML comment (``<!-- ... -->``): :func:`comment`'s wrapping and ASCII,
    each line indented by two spaces instead of ``//``, and ``--`` (not allowed inside an XML
    comment) written ``- -``.

    Parameters
    ----------
    text : str
    width : int

    Returns
    -------
    str
    """
    lines = text.removesuffix("\n").split("\n")
    return _comment_lines(lines, width, prefix="  ").replace("--", "- -")


def _comment_lines(lines: Sequence[str], width: int, prefix: str = "// ") -> str:
    out: list[str] = []
    for line in lines:
        text = str(line).encode("ascii", "xmlcharrefreplace").decode("ascii")
        for part in text.splitlines() or [""]:
            indent = " " * (len(part) - len(part.lstrip()))
            wrapped = textwrap.wrap(
                part, width, subsequent_indent=indent + "    ", break_on_hyphens=False
            ) or [""]
            for piece in wrapped:
                piece = (prefix + piece).rstrip()
                out.append(piece + "." if piece.endswith("\\") else piece)
    return "\n".join(out)


def software() -> str:
    """``"Gabor Designer <version>"``, the exporter named in every header.

    Returns
    -------
    str
    """
    from ..version import __version__

    return f"Gabor Designer {__version__}"


def _load(name: str) -> str:
    return _CONTINUATION.sub("", read_shader(f"{FOLDER}/{name}"))


@functools.cache
def _environment() -> jinja2.Environment:
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(_load),
        autoescape=False,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.filters["number"] = number
    env.filters["comment"] = comment
    env.filters["xml_comment"] = xml_comment
    return env


def render(name: str, **context: Any) -> str:
    """Render the export template ``name`` (``shaders/export/<name>``).

    Parameters
    ----------
    name : str
        e.g. ``"glsl.glsl.j2"``.
    **context
        The template's variables.

    Returns
    -------
    str
        The text (with the template's final line end).

    Raises
    ------
    jinja2.UndefinedError
        If the template uses a variable that ``context`` lacks.
    """
    return _environment().get_template(name).render(**context)
