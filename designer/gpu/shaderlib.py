"""GLSL sources as package data: loading, ``#include`` expansion and compile-error mapping.

Shader files live in the top-level ``shaders/`` folder, installed as the package
``designer.shaders`` (see ``pyproject.toml``). A program file holds all its stages, selected
by ``#if defined VERTEX_SHADER`` / ``FRAGMENT_SHADER`` / ``COMPUTE_SHADER`` guards; library
snippets under ``shaders/lib/`` are pulled in with ``#include "lib/name.glsl"``.

:func:`preprocess` turns a program name into one compilable source string:

- a ``#version 430`` header and the requested ``#define`` lines are injected (the files carry
  no ``#version`` of their own);
- every ``#include "path"`` (relative to the ``shaders/`` root) is replaced by the file's
  text wrapped in a generated include guard (``#ifndef GN_INCLUDED_LIB_HASH_GLSL`` ...), so
  each file is compiled at most once per stage even when several files include it, and the
  GLSL preprocessor still honours the stage guards around the includes; a file that includes
  itself, directly or through others, raises :class:`ShaderIncludeError` naming the chain;
- ``#line`` markers give every file its own *source-string number* k (0 is the generated
  header, 1 the program file, 2... the included files in order of first inclusion), so the
  driver's ``source:line`` in an error message maps back to a file and line;
  :func:`compile_program` does this mapping and raises :class:`ShaderError`. Because Mesa
  reports source-string 0 for semantic (non-syntax) errors, the line numbers carry the file
  too: line ``l`` of file ``k`` is numbered ``k * LINE_STRIDE + l`` (``#line 10001 1`` starts
  the program file). Either part alone identifies the file.

The text part needs no OpenGL; only :func:`compile_program` touches a context.
"""

from __future__ import annotations

import functools
import math
import posixpath
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib.resources.abc import Traversable
from typing import TYPE_CHECKING, Literal

from designer.resources import shaders_folder

if TYPE_CHECKING:
    import moderngl

__all__ = [
    "GLSL_VERSION",
    "LINE_STRIDE",
    "DefineValue",
    "ShaderError",
    "ShaderIncludeError",
    "ShaderSource",
    "compile_program",
    "flatten",
    "library_defines",
    "list_shaders",
    "preprocess",
    "read_shader",
    "shader_root",
]

GLSL_VERSION = "430"
"""GLSL version of every program (OpenGL 4.3: compute shaders, SSBOs, explicit bindings)."""

DefineValue = str | int | float | bool | None
"""Value of an injected ``#define``: None gives a bare ``#define NAME``, bools give 1/0, floats
their shortest round-trip literal, strings are inserted verbatim (e.g. ``"747796405u"``)."""

Reader = Callable[[str], str]
"""Returns the text of a shader file given its root-relative path, or raises FileNotFoundError."""

LINE_STRIDE = 10000
"""Line numbers of source-string k start at ``k * LINE_STRIDE + 1``; files must be shorter."""

HEADER_SOURCE = "<header>"
"""Name of source-string 0, the generated ``#version``/``#define`` header."""

_INCLUDE = re.compile(r'^\s*#\s*include\s+(?:"([^"]*)"|<([^>]*)>)\s*(?://.*)?$')
_VERSION = re.compile(r"^\s*#\s*version\b")
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_STAGES = ("VERTEX_SHADER", "FRAGMENT_SHADER", "COMPUTE_SHADER")
# Driver log locations: Mesa "0:12(5):", AMD/others "ERROR: 0:12:", NVIDIA "0(12) :".
_LOG_LOCATIONS = (
    re.compile(r"(?P<src>\d+):(?P<line>\d+)\((?P<col>\d+)\)"),
    re.compile(r"(?:ERROR|WARNING): (?P<src>\d+):(?P<line>\d+):"),
    re.compile(r"^(?P<src>\d+)\((?P<line>\d+)\)\s*:", re.MULTILINE),
)


class ShaderIncludeError(ValueError):
    """An ``#include`` that cannot be expanded: missing file, cycle or stray ``#version``."""


class ShaderError(RuntimeError):
    """A shader that failed to compile or link, with driver locations mapped to files.

    Attributes
    ----------
    program : str
        The program file name, e.g. ``"noise2d.glsl"``.
    log : str
        The driver's message with every ``source:line`` replaced by ``file:line``.
    locations : list of (str, int)
        ``(file, line)`` of each location in the log, in order (1-based lines).
    """

    def __init__(self, program: str, log: str, locations: list[tuple[str, int]]) -> None:
        self.program = program
        self.log = log
        self.locations = locations
        where = f" at {locations[0][0]}:{locations[0][1]}" if locations else ""
        super().__init__(f"{program}: shader compilation failed{where}\n{log}")


@dataclass(frozen=True)
class ShaderSource:
    """A preprocessed program, ready for the driver.

    Attributes
    ----------
    name : str
        Program file name (root-relative).
    text : str
        Complete GLSL source, starting with ``#version``.
    files : tuple of str
        ``files[k]`` is the file of source-string number ``k`` (``files[0]`` is the header).
    """

    name: str
    text: str
    files: tuple[str, ...]

    def locate(self, source: int, line: int) -> tuple[str, int]:
        """Map a driver ``(source-string number, line)`` to ``(file, line)``.

        Parameters
        ----------
        source, line : int
            The source-string number and line of a driver message (``#line`` numbering).

        Returns
        -------
        tuple of (str, int)
            The shader file and its line number.
        """
        if line > LINE_STRIDE:
            source, line = divmod(line, LINE_STRIDE)
        if 0 <= source < len(self.files):
            return self.files[source], line
        return f"<source {source}>", line


def shader_root() -> Traversable:
    """Folder of the shader files: the installed ``designer.shaders`` package, else the
    repository's ``shaders/`` folder (a source checkout, where that package does not exist).

    Returns
    -------
    root : importlib.resources.abc.Traversable
        A :class:`pathlib.Path` for files on disk.
    """
    return shaders_folder()


def list_shaders() -> list[str]:
    """Root-relative names of every shader file (``*.glsl``), sorted.

    Returns
    -------
    names : list of str
        e.g. ``["display.glsl", ..., "lib/gabor.glsl", ...]``.
    """
    names: list[str] = []

    def walk(folder: Traversable, prefix: str) -> None:
        for entry in folder.iterdir():
            if entry.is_dir():
                walk(entry, f"{prefix}{entry.name}/")
            elif entry.name.endswith(".glsl"):
                names.append(prefix + entry.name)

    walk(shader_root(), "")
    return sorted(names)


def _normalize(name: str) -> str:
    path = posixpath.normpath(name.replace("\\", "/"))
    if path.startswith("../") or path == ".." or path.startswith("/"):
        raise ShaderIncludeError(f"{name!r}: shader paths must stay inside the shaders folder")
    return path


@functools.lru_cache(maxsize=128)
def read_shader(name: str) -> str:
    """Text of a shader file, cached.

    Parameters
    ----------
    name : str
        Path relative to the shaders root, e.g. ``"lib/hash.glsl"``.

    Returns
    -------
    text : str

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    """
    resource = shader_root().joinpath(*_normalize(name).split("/"))
    if not resource.is_file():
        raise FileNotFoundError(f"no shader file {name!r} in {shader_root()}")
    return resource.read_text(encoding="utf-8")


def _define_line(name: str, value: DefineValue) -> str:
    if not _IDENTIFIER.match(name):
        raise ValueError(f"defines: {name!r} is not a valid GLSL identifier")
    if value is None:
        return f"#define {name}"
    if isinstance(value, bool):
        text = "1" if value else "0"
    elif isinstance(value, int):
        text = str(value)
    elif isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"defines: {name} = {value!r} is not a finite number")
        text = repr(value)
        if "." not in text and "e" not in text:
            text += ".0"
    else:
        text = str(value)
        if "\n" in text:
            raise ValueError(f"defines: {name} must be a single line")
    return f"#define {name} {text}"


def library_defines() -> dict[str, DefineValue]:
    """Defines every program of the library needs, derived from :mod:`designer.params`.

    Returns
    -------
    defines : dict
        ``GN_CELLS_PER_RADIUS``, ``GN_MAX_POISSON``, ``GN_MAX_REGIONS`` and the LCG jump
        constants ``GN_JUMP<m>_MUL`` / ``GN_JUMP<m>_ADD`` (m = 1..8) from
        :func:`designer.prng.lcg_jump_constants`, as ``uint`` literals.
    """
    from ..params import CELLS_PER_RADIUS, MAX_POISSON_TABLE
    from ..prng import lcg_jump_constants

    defines: dict[str, DefineValue] = {
        "GN_CELLS_PER_RADIUS": CELLS_PER_RADIUS,
        "GN_MAX_POISSON": MAX_POISSON_TABLE,
        "GN_MAX_REGIONS": 16,
    }
    for steps in range(1, 9):
        multiplier, increment = lcg_jump_constants(steps)
        defines[f"GN_JUMP{steps}_MUL"] = f"{multiplier}u"
        defines[f"GN_JUMP{steps}_ADD"] = f"{increment}u"
    return defines


def _guard_name(name: str) -> str:
    """Include-guard macro of a file: ``lib/hash.glsl`` -> ``GN_INCLUDED_LIB_HASH_GLSL``."""
    return "GN_INCLUDED_" + re.sub(r"[^A-Za-z0-9]", "_", name).upper()


def _line_marker(line: int, source: int) -> str:
    """``#line`` directive making the next line ``line`` of source-string ``source``."""
    return f"#line {source * LINE_STRIDE + line} {source}"


class _Expander:
    """One run of include expansion (include-once set, cycle stack, file numbering).

    ``flat=True`` expands every file once, at its first inclusion, with no include guards and
    no ``#line`` markers (:func:`flatten`).
    """

    def __init__(self, read: Reader, *, flat: bool = False) -> None:
        self.read = read
        self.flat = flat
        self.files: list[str] = [HEADER_SOURCE]
        self.stack: list[str] = []

    def expand(self, name: str, included_from: tuple[str, int] | None) -> list[str]:
        if name in self.stack:
            chain = " -> ".join([*self.stack, name])
            raise ShaderIncludeError(f"include cycle: {chain}")
        try:
            text = self.read(name)
        except FileNotFoundError as error:
            if included_from is None:
                raise
            where = f"{included_from[0]}:{included_from[1]}"
            chain = " -> ".join(self.stack)
            raise ShaderIncludeError(
                f'{where}: cannot find included file "{name}" (include chain: {chain})'
            ) from error
        if name in self.files:
            if self.flat:
                return []
            number = self.files.index(name)
        else:
            number = len(self.files)
            self.files.append(name)
        self.stack.append(name)
        lines = text.splitlines()
        if len(lines) >= LINE_STRIDE:
            raise ShaderIncludeError(f"{name}: files must have fewer than {LINE_STRIDE} lines")
        guard = _guard_name(name)
        out = [] if self.flat else [f"#ifndef {guard}", f"#define {guard}", _line_marker(1, number)]
        for line_number, line in enumerate(lines, start=1):
            if _VERSION.match(line):
                raise ShaderIncludeError(
                    f"{name}:{line_number}: remove the #version line; the loader injects "
                    f"#version {GLSL_VERSION}"
                )
            match = _INCLUDE.match(line)
            if match is None:
                out.append(line)
                continue
            target = match.group(1) if match.group(1) is not None else match.group(2)
            try:
                target = _normalize(target)
            except ShaderIncludeError as error:
                raise ShaderIncludeError(f"{name}:{line_number}: {error}") from None
            out.extend(self.expand(target, (name, line_number)))
            if not self.flat:
                out.append(_line_marker(line_number + 1, number))
        self.stack.pop()
        if not self.flat:
            out.append(f"#endif // {guard}")
        return out


def preprocess(
    name: str,
    defines: Mapping[str, DefineValue] | None = None,
    *,
    read: Reader | None = None,
) -> ShaderSource:
    """Expand a program file into one GLSL source string.

    Parameters
    ----------
    name : str
        Program file, relative to the shaders root (e.g. ``"noise2d.glsl"``).
    defines : mapping of str to DefineValue, optional
        ``#define`` lines inserted after ``#version``, in the given order (e.g. the stage,
        ``{"FRAGMENT_SHADER": None}``).
    read : callable, optional
        Reads a file by root-relative path; default :func:`read_shader`. Tests pass an
        in-memory reader.

    Returns
    -------
    source : ShaderSource

    Raises
    ------
    ShaderIncludeError
        For an include cycle (the message names the chain, e.g. ``a.glsl -> lib/b.glsl ->
        a.glsl``), a missing include (names the including file and line) or a ``#version``
        line in a file.
    FileNotFoundError
        If the program file itself does not exist.
    """
    expander = _Expander(read if read is not None else read_shader)
    body = expander.expand(_normalize(name), None)
    header = [f"#version {GLSL_VERSION}"]
    header.extend(_define_line(key, value) for key, value in (defines or {}).items())
    return ShaderSource(
        name=_normalize(name), text="\n".join([*header, *body, ""]), files=tuple(expander.files)
    )


def flatten(name: str, *, read: Reader | None = None) -> str:
    """Expand a file's includes into one self-contained text, each file once.

    Unlike :func:`preprocess` there is no ``#version`` header, no include guard and no
    ``#line`` marker: every file is inlined at its first ``#include`` and later includes of
    it are dropped. Made for exported shaders (:mod:`designer.export`) that others paste into
    their own programs. Because no guard is left, an ``#include`` must not sit inside an
    ``#if`` whose branches differ between uses (the library's files include at top level).

    Parameters
    ----------
    name : str
        File relative to the shaders root, e.g. ``"export/noise2d.glsl"``.
    read : callable, optional
        File reader (see :func:`preprocess`).

    Returns
    -------
    text : str
        The expanded source, ending with a newline.

    Raises
    ------
    ShaderIncludeError
        As :func:`preprocess` (cycle, missing include, ``#version`` line).
    FileNotFoundError
        If ``name`` itself does not exist.
    """
    expander = _Expander(read if read is not None else read_shader, flat=True)
    return "\n".join([*expander.expand(_normalize(name), None), ""])


def _map_log(source: ShaderSource, log: str) -> tuple[str, list[tuple[str, int]]]:
    """Rewrite driver locations in ``log`` as ``file:line`` and collect them."""
    locations: list[tuple[str, int]] = []
    for pattern in _LOG_LOCATIONS:
        if not pattern.search(log):
            continue

        def replace(match: re.Match[str]) -> str:
            file, line = source.locate(int(match.group("src")), int(match.group("line")))
            locations.append((file, line))
            column = match.groupdict().get("col")
            text = f"{file}:{line}" + (f":{column}" if column else "")
            prefix = match.group(0)[: match.start("src") - match.start(0)]
            return prefix + text + (":" if match.group(0).rstrip().endswith(":") else "")

        return pattern.sub(replace, log), locations
    return log, locations


ProgramKind = Literal["render", "compute", "tessellation"]
_KIND_STAGES: dict[str, tuple[str, ...]] = {
    "render": ("VERTEX_SHADER", "FRAGMENT_SHADER"),
    "compute": ("COMPUTE_SHADER",),
    "tessellation": (
        "VERTEX_SHADER",
        "TESS_CONTROL_SHADER",
        "TESS_EVALUATION_SHADER",
        "FRAGMENT_SHADER",
    ),
}


def compile_program(
    ctx: moderngl.Context,
    name: str,
    defines: Mapping[str, DefineValue] | None = None,
    *,
    kind: ProgramKind = "render",
    read: Reader | None = None,
) -> moderngl.Program | moderngl.ComputeShader:
    """Compile a program file: vertex + fragment stages (and tessellation), or one compute stage.

    Parameters
    ----------
    ctx : moderngl.Context
    name : str
        Program file, relative to the shaders root.
    defines : mapping, optional
        Extra ``#define`` lines (after the library defines of :func:`library_defines`).
    kind : {"render", "compute", "tessellation"}
        "render" compiles the file twice with ``VERTEX_SHADER`` and ``FRAGMENT_SHADER``
        defined; "compute" once with ``COMPUTE_SHADER``; "tessellation" four times, with
        ``VERTEX_SHADER``, ``TESS_CONTROL_SHADER``, ``TESS_EVALUATION_SHADER`` and
        ``FRAGMENT_SHADER`` (OpenGL 4.0 tessellation; drawn as patches).
    read : callable, optional
        File reader (see :func:`preprocess`).

    Returns
    -------
    program : moderngl.Program or moderngl.ComputeShader

    Raises
    ------
    ShaderError
        If a stage fails to compile or the program fails to link; the message names the
        original file and line.
    """
    import moderngl

    base = {**library_defines(), **(defines or {})}
    stages = _KIND_STAGES[kind]
    sources = {stage: preprocess(name, {stage: None, **base}, read=read) for stage in stages}
    try:
        if kind == "compute":
            return ctx.compute_shader(sources["COMPUTE_SHADER"].text)
        if kind == "tessellation":
            return ctx.program(
                vertex_shader=sources["VERTEX_SHADER"].text,
                tess_control_shader=sources["TESS_CONTROL_SHADER"].text,
                tess_evaluation_shader=sources["TESS_EVALUATION_SHADER"].text,
                fragment_shader=sources["FRAGMENT_SHADER"].text,
            )
        return ctx.program(
            vertex_shader=sources["VERTEX_SHADER"].text,
            fragment_shader=sources["FRAGMENT_SHADER"].text,
        )
    except moderngl.Error as error:
        message = str(error)
        # moderngl names the failing stage ("fragment_shader" / "compute_shader") in its message.
        stage = next(
            (s for s in stages if s.lower() in message.lower().replace(" ", "_")), stages[-1]
        )
        log, locations = _map_log(sources[stage], message)
        raise ShaderError(sources[stage].name, log, locations) from None
