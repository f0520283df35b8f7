"""Export a design as a self-contained shader: a GLSL library, a ShaderToy pass, a WebGL page.

Contract: "Exported shaders". Every target is generated from the project's own GLSL library
(``shaders/lib``) and the export templates (``shaders/export``), so the exported noise uses the
same hash, random stream, Poisson table, region sampling and truncation test as the renderer:

1. :func:`designer.gpu.shaderlib.flatten` inlines the includes, each file once, without
   include guards or ``#line`` markers.
2. *Baking*: every ``uniform`` the text declares becomes a ``const`` with the spec's value
   (``uniform float u_inv_sigma;`` -> ``const float GN_INV_SIGMA = ...;`` and every use of
   ``u_inv_sigma`` renamed), every uniform block becomes ``const`` declarations of its members
   (``gn_poisson_cdf``, ``gn_region_frequency``, ...), sized to the spec. The values are the
   renderer's own (decoded from :func:`designer.gpu.blocks.poisson_block` and
   :func:`~designer.gpu.blocks.regions_block`, :func:`~designer.gpu.blocks.scalar_uniforms`),
   written as exact float32 literals. A uniform without a value is an error, so a new uniform
   in the library cannot silently stay unset. Only the WebGL page keeps its view uniforms.
3. Portability: ``precise`` (GLSL 4.00 / ES 3.20) becomes ``GN_PRECISE``, defined as
   ``precise`` where the version has it and empty elsewhere; backslash-continued macro lines
   are joined (GLSL 3.30 has no line continuation); only the ``#define`` lines the text uses
   are emitted, with the renderer's compile-time switches for the spec.

Periodic noise (spec v3 ``view.periodic``) exports with ``GN_PERIODIC`` defined (the
renderer's switch): the library's hash then takes cells modulo ``GN_PERIOD_CELLS`` and scales
offsets by ``GN_CELL_SCALE``, as in the renderer. What the renderer's pixel tables do on the
CPU the export does in ``shaders/export/split.glsl``: the point form reduces ``p.xy`` modulo
``GN_PERIOD`` in float32 and splits it with the periodic cell sides
(``GN_PERIODIC_CELL_SIZE = P / k``, :func:`designer.params.split_periodic` in float32), and
every cell form wraps its cells to ``cell mod k`` plus ``k * ceil((2R + 1) / k)`` (so the
hash's ``uvec2(cell) % k`` sees no negative cell). The ShaderToy and WebGL views use the
per-axis cell sides and split their centre with :func:`designer.params.split_axis`.

Public names
------------
TARGETS, ExportTarget
    The targets (``glsl``, ``shadertoy``, ``webgl``) with their default file suffixes.
export_shader(spec, target) -> str
    The exported text.
write_shader(spec, path, target=None)
    Write it atomically (target from the file name when omitted).
target_for_path, default_filename
    File-name helpers (for the CLI and the GUI's *Export shader...*).
"""

from __future__ import annotations

import html
import json
import math
import os
import re
import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .atomic import write_text
from .colormap import stop_arrays
from .gpu.blocks import (
    MAX_REGIONS,
    POISSON_GUIDE,
    poisson_block,
    program_switches,
    regions_block,
    scalar_uniforms,
)
from .gpu.shaderlib import DefineValue, flatten, library_defines, read_shader
from .params import CELLS_PER_RADIUS, MAX_POISSON_TABLE, NoiseParams, noise_params, split_axis

if TYPE_CHECKING:
    from .spec import NoiseSpec

__all__ = [
    "TARGETS",
    "TARGET_NAMES",
    "ExportTarget",
    "default_filename",
    "export_shader",
    "target_for_path",
    "write_shader",
]


@dataclass(frozen=True)
class ExportTarget:
    """One kind of exported shader.

    Attributes
    ----------
    name : str
        ``"glsl"``, ``"shadertoy"`` or ``"webgl"`` (the CLI's ``--target``).
    suffix : str
        Default file-name suffix, e.g. ``".shadertoy.glsl"``; :func:`target_for_path` picks
        the target of a file name by it.
    extension : str
        The file type (last extension, ``".glsl"`` or ``".html"``), for file dialogs.
    label : str
        One line for menus and ``--help``.
    """

    name: str
    suffix: str
    extension: str
    label: str


TARGETS: tuple[ExportTarget, ...] = (
    ExportTarget("glsl", ".glsl", ".glsl", "GLSL library (#version 330+): gn_noise, no uniforms"),
    ExportTarget(
        "shadertoy", ".shadertoy.glsl", ".glsl", "ShaderToy image pass (GLSL ES 3.00 mainImage)"
    ),
    ExportTarget("webgl", ".html", ".html", "Standalone WebGL2 page with pan and zoom"),
)
"""The export targets, in menu order."""

TARGET_NAMES: tuple[str, ...] = tuple(target.name for target in TARGETS)
"""``("glsl", "shadertoy", "webgl")``."""

# Template programs (shaders/export) per spec dimension.
_NOISE_TEMPLATES = {
    "2d": "export/noise2d.glsl",
    "solid": "export/noise_solid.glsl",
    "surface": "export/noise_surface.glsl",
}
_WEBGL_UNIFORMS = frozenset(
    {"u_view_center_cell", "u_view_center_frac", "u_resolution", "u_cells_per_pixel"}
)
_ROOT = "<export>"  # name of the in-memory root file that includes the templates

# GLSL text patterns of the baking step.
_BLOCK = re.compile(
    r"^[ \t]*layout\s*\([^)]*\)\s*uniform\s+(?P<block>\w+)\s*\{(?P<body>[^}]*)\}\s*;[ \t]*\n",
    re.MULTILINE,
)
_UNIFORM = re.compile(
    r"^[ \t]*(?:layout\s*\([^)]*\)\s*)?uniform\s+(?P<type>\w+)\s+(?P<name>\w+)\s*"
    r"(?P<array>\[[^\]]*\])?\s*;[ \t]*(?P<comment>//[^\n]*)?\n",
    re.MULTILINE,
)
_MEMBER = re.compile(r"(?P<type>\w+)\s+(?P<name>\w+)\s*(?P<array>\[[^\]]*\])?\s*;")
_LINE_COMMENT = re.compile(r"//[^\n]*")
_DEFINE_USE = re.compile(r"\b(GN_[A-Z0-9_]+)\b")

_PRECISE_DEFINE = """\
// `precise` (GLSL 4.00, GLSL ES 3.20) keeps the truncation test d2 < R^2 bit-exact (no fused
// multiply-add); without it a kernel whose edge lies within ~1e-7 cells of a point may be cut
// differently from the designer (a rare step of at most t * |w| / sigma).
#if (defined(GL_ES) && __VERSION__ >= 320) || (!defined(GL_ES) && __VERSION__ >= 400)
#define GN_PRECISE precise
#else
#define GN_PRECISE
#endif"""

_LIBRARY_NOTE = """\
// What follows is the designer's shader library (shaders/lib) and export templates, inlined.
// Their comments describe the renderer, where the baked numbers are uniforms: a uniform
// u_name there is the constant GN_NAME here, and the uniform blocks GnPoisson and GnRegions
// are the const arrays of the same member names, sized to this spec."""

# --------------------------------------------------------------------------------------------
# Targets and file names


def _target(target: str | ExportTarget) -> ExportTarget:
    name = target.name if isinstance(target, ExportTarget) else target
    for candidate in TARGETS:
        if candidate.name == name:
            return candidate
    allowed = ", ".join(TARGET_NAMES)
    raise ValueError(f"target: {name!r} is not allowed; expected one of {allowed}")


def target_for_path(path: str | os.PathLike[str]) -> ExportTarget:
    """The target a file name asks for, by its suffix (the longest that matches).

    Parameters
    ----------
    path : str or path-like
        e.g. ``"wood.shadertoy.glsl"`` (shadertoy), ``"wood.html"`` (webgl), ``"wood.glsl"``
        (glsl); ``.htm`` counts as ``.html``, ``.frag`` as ``.glsl``.

    Returns
    -------
    ExportTarget

    Raises
    ------
    ValueError
        If the suffix names no target.
    """
    name = os.path.basename(os.fspath(path)).lower()
    if name.endswith(".htm"):
        name += "l"
    if name.endswith(".frag"):
        name = name[: -len(".frag")] + ".glsl"
    for target in sorted(TARGETS, key=lambda t: -len(t.suffix)):
        if name.endswith(target.suffix):
            return target
    suffixes = ", ".join(t.suffix for t in TARGETS)
    raise ValueError(
        f"{os.fspath(path)}: cannot tell the export target from the file name; use one of "
        f"{suffixes} or give the target (--target {'|'.join(TARGET_NAMES)})"
    )


def default_filename(spec: NoiseSpec, target: str | ExportTarget) -> str:
    """A file name for an export: the spec's name made file-safe, plus the target's suffix.

    Parameters
    ----------
    spec : NoiseSpec
        The design (its ``name`` is used).
    target : str or ExportTarget
        ``"glsl"``, ``"shadertoy"`` or ``"webgl"`` (see :data:`TARGETS`).

    Returns
    -------
    str
        A bare file name, e.g. ``"wood-grain.glsl"``.

    Examples
    --------
    >>> default_filename(spec, "shadertoy")  # doctest: +SKIP
    'wood-grain.shadertoy.glsl'
    """
    stem = re.sub(r"[^A-Za-z0-9._-]+", "-", spec.name).strip("-.") or "noise"
    return stem + _target(target).suffix


# --------------------------------------------------------------------------------------------
# Baked values


Scalar = int | float
Item = Scalar | tuple[Scalar, ...]
Value = Item | list[Item]
"""A baked value: a scalar, a vector (tuple) or an array (list) of either."""


def _rows(table: np.ndarray, kind: type[int] | type[float]) -> list[Item]:
    """Rows of a 2D array as tuples of Python numbers (vec4 / ivec4 array items)."""
    return [tuple(kind(v) for v in row) for row in table]


def _poisson_members(params: NoiseParams) -> dict[str, Value]:
    """The ``GnPoisson`` block's members, decoded from the renderer's std140 bytes."""
    data = poisson_block(params)
    info = np.frombuffer(data, dtype=np.int32, count=4)
    size = int(info[0])
    cdf = np.frombuffer(data, dtype=np.float32, count=4 * MAX_POISSON_TABLE, offset=16)
    guide = np.frombuffer(
        data, dtype=np.int32, count=POISSON_GUIDE, offset=16 + 16 * MAX_POISSON_TABLE
    )
    return {
        "gn_poisson_info": (size, 0, 0, 0),
        "gn_poisson_cdf": [float(v) for v in cdf.reshape(-1, 4)[:size, 0]],
        "gn_poisson_guide": _rows(guide.reshape(-1, 4), int),
    }


def _regions_members(params: NoiseParams) -> dict[str, Value]:
    """The ``GnRegions`` block's members (sized to the spec's regions), from the std140 bytes."""
    data = regions_block(params)
    count = int(np.frombuffer(data, dtype=np.int32, count=4)[0])
    cumulative = np.frombuffer(data, dtype=np.float32, count=MAX_REGIONS, offset=16)
    tables = np.frombuffer(
        data, dtype=np.float32, count=2 * 4 * MAX_REGIONS, offset=16 + 4 * MAX_REGIONS
    ).reshape(2, MAX_REGIONS, 4)
    groups = -(-count // 4)
    return {
        "gn_region_info": (count, 0, 0, 0),
        "gn_region_cumulative": _rows(cumulative.reshape(-1, 4)[:groups], float),
        "gn_region_frequency": _rows(tables[0, :count], float),
        "gn_region_direction": _rows(tables[1, :count], float),
    }


def _split_one(params: NoiseParams, axis: int, value: float, field: str) -> tuple[int, float]:
    """Cell and fraction of one coordinate on ``params``' grid (periodic axes included)."""
    try:
        cells, fractions = split_axis(params, axis, np.array([value]))
    except ValueError as error:
        raise ValueError(f"{field}: {error}") from None
    return int(cells[0]), float(fractions[0])


def _cell_sides(params: NoiseParams) -> tuple[float, float]:
    """Cell side along x and y, noise units: ``P / k`` per periodic axis, else ``s``."""
    return params.axis_cell_size(0), params.axis_cell_size(1)


def _baked_values(spec: NoiseSpec, params: NoiseParams) -> dict[str, Value]:
    """Every value an export template may declare as a uniform (or block member)."""
    values: dict[str, Value] = {}
    values.update(_poisson_members(params))
    values.update(_regions_members(params))
    values.update(scalar_uniforms(params))
    sides = _cell_sides(params)
    if params.period is not None:
        values["u_period"] = params.period
        values["u_periodic_cell_size"] = sides
        values["u_inv_periodic_cell_size"] = (1.0 / sides[0], 1.0 / sides[1])
    # The periodic uniforms are declared under GN_PERIODIC only; the baker sees every
    # declaration, so a non-periodic export bakes inert values that no code reads.
    values.setdefault("u_period_cells", (1, 1))
    values.setdefault("u_cell_scale", (1.0, 1.0))
    values.setdefault("u_period", (1.0, 1.0))
    values.setdefault("u_periodic_cell_size", (1.0, 1.0))
    values.setdefault("u_inv_periodic_cell_size", (1.0, 1.0))
    # Likewise the anti-aliasing filter's uniforms (GN_ANTIALIAS, never defined in an export:
    # exported functions evaluate points, which have no pixel footprint): the identity filter.
    values.setdefault("u_filter_shrink", (1.0, 1.0))
    values.setdefault("u_filter_reach", (CELLS_PER_RADIUS, CELLS_PER_RADIUS))
    values.setdefault("u_filter_damping", (0.0, 0.0))
    values.setdefault("u_filter_gain", 1.0)
    values["u_cell_size"] = float(params.cell_size)
    positions, colours = stop_arrays(spec.colormap.resolved_stops())
    values["u_colormap_size"] = len(positions)
    values["u_colormap_stops"] = _rows(np.column_stack([colours, positions]), float)
    x0, y0, x1, y1 = (float(v) for v in spec.view.window)
    center = (
        _split_one(params, 0, 0.5 * (x0 + x1), "view.window"),
        _split_one(params, 1, 0.5 * (y0 + y1), "view.window"),
    )
    if params.period_cells is not None:  # the shader wraps cells: keep the centre's small
        k_x, k_y = params.period_cells
        center = ((center[0][0] % k_x, center[0][1]), (center[1][0] % k_y, center[1][1]))
    values["u_view_center_cell"] = (center[0][0], center[1][0])
    values["u_view_center_frac"] = (center[0][1], center[1][1])
    values["u_view_span"] = ((x1 - x0) / sides[0], (y1 - y0) / sides[1])
    values["u_view_cell_aspect"] = sides[1] / sides[0]
    depth_cell, depth_frac = _split_one(params, 2, float(spec.view.z), "view.z")
    values["u_view_depth_cell"] = depth_cell
    values["u_view_depth_frac"] = depth_frac
    return values


# --------------------------------------------------------------------------------------------
# GLSL literals


_COMPONENTS = {"float": "float", "int": "int", "uint": "uint", "bool": "bool"}
for _size in (2, 3, 4):
    _COMPONENTS[f"vec{_size}"] = "float"
    _COMPONENTS[f"ivec{_size}"] = "int"
    _COMPONENTS[f"uvec{_size}"] = "uint"


def _float_literal(value: float) -> str:
    """An exact GLSL literal of ``float32(value)``.

    The float64 repr of the float32 value parses back to exactly that float32, whether the
    compiler rounds decimal to float32 directly or through float64 (the tables, e.g. the
    Poisson CDF thresholds, must be bit-exact).
    """
    single = float(np.float32(value))
    if not math.isfinite(single):
        raise ValueError(f"{value!r} is not a finite float32")
    text = repr(single)
    return text if ("." in text or "e" in text) else text + ".0"


def _scalar_literal(kind: str, value: Scalar) -> str:
    if kind == "float":
        return _float_literal(float(value))
    if kind == "bool":
        return "true" if value else "false"
    number = int(value)
    if number != value:
        raise ValueError(f"{value!r} is not an integer")
    if kind == "uint":
        if not 0 <= number < 2**32:
            raise ValueError(f"{number} is not a uint32")
        return f"{number}u"
    if not -(2**31) <= number < 2**31:
        raise ValueError(f"{number} is not an int32")
    return str(number)


def _literal(glsl_type: str, value: Scalar | tuple[Scalar, ...]) -> str:
    kind = _COMPONENTS.get(glsl_type)
    if kind is None:
        raise ValueError(f"cannot bake a value of GLSL type {glsl_type}")
    if glsl_type == kind:
        if isinstance(value, tuple):
            raise ValueError(f"expected a {glsl_type}, got {value!r}")
        return _scalar_literal(kind, value)
    components = int(glsl_type[-1])
    if not isinstance(value, tuple) or len(value) != components:
        raise ValueError(f"expected {components} components for {glsl_type}, got {value!r}")
    return f"{glsl_type}({', '.join(_scalar_literal(kind, v) for v in value)})"


def _const(glsl_type: str, name: str, value: Value, array: bool, indent: str = "") -> str:
    """A ``const`` declaration of a baked value, wrapped at 100 columns."""
    if not array:
        if isinstance(value, list):
            raise ValueError(f"{name}: expected one value, got an array")
        return f"{indent}const {glsl_type} {name} = {_literal(glsl_type, value)};"
    if not isinstance(value, list) or not value:
        raise ValueError(f"{name}: expected a non-empty array")
    items = [_literal(glsl_type, item) for item in value]
    head = f"{indent}const {glsl_type} {name}[{len(items)}] = {glsl_type}[{len(items)}]("
    lines = [head]
    for index, item in enumerate(items):
        piece = item + (", " if index < len(items) - 1 else ");")
        if len(lines[-1]) + len(piece.rstrip()) > 100:
            lines[-1] = lines[-1].rstrip()
            lines.append(indent + "    ")
        lines[-1] += piece
    return "\n".join(line.rstrip() for line in lines)


# --------------------------------------------------------------------------------------------
# Baking a flattened program


def _in_code(pattern: str, replacement: str, text: str) -> str:
    """``re.sub`` on the code of each line only, not on its ``//`` comment (library comments
    keep describing the renderer's uniforms and keywords)."""
    compiled = re.compile(pattern)
    lines = []
    for line in text.split("\n"):
        code, mark, comment = line.partition("//")
        lines.append(compiled.sub(replacement, code) + mark + comment)
    return "\n".join(lines)


def _constant_name(uniform: str) -> str:
    """``u_inv_sigma`` -> ``GN_INV_SIGMA``."""
    if not uniform.startswith("u_"):
        raise ValueError(f"uniform {uniform}: library uniforms are named u_*")
    return "GN_" + uniform[2:].upper()


def bake(text: str, values: Mapping[str, Value], keep: frozenset[str] = frozenset()) -> str:
    """Turn the uniforms and uniform blocks of a GLSL text into constants.

    Parameters
    ----------
    text : str
        A flattened program (:func:`designer.gpu.shaderlib.flatten`).
    values : mapping of str to Value
        Value of each uniform (by its ``u_`` name) and each block member (by its name).
    keep : frozenset of str
        Uniforms to leave as uniforms (the WebGL page's view).

    Returns
    -------
    text : str
        Each ``uniform T u_name;`` replaced in place by ``const T GN_NAME = value;`` (every
        use of ``u_name`` renamed), each uniform block by ``const`` declarations of its
        members; arrays sized to their values.

    Raises
    ------
    ValueError
        If a uniform or member has no value (or a value of the wrong shape), or a renamed
        constant would clash with a name already in the text.
    """

    def block(match: re.Match[str]) -> str:
        body = _LINE_COMMENT.sub("", match.group("body"))
        declarations = [f"// uniform block {match.group('block')}, baked:"]
        for member in _MEMBER.finditer(body):
            name = member.group("name")
            if name not in values:
                raise ValueError(f"uniform block {match.group('block')}: no value for {name}")
            declarations.append(
                _const(member.group("type"), name, values[name], member.group("array") is not None)
            )
        return "\n".join(declarations) + "\n"

    baked = _BLOCK.sub(block, text)
    renames: dict[str, str] = {}

    def uniform(match: re.Match[str]) -> str:
        name = match.group("name")
        if name in keep:
            return match.group(0)
        if name not in values:
            raise ValueError(f"uniform {match.group('type')} {name}: no value to bake")
        constant = _constant_name(name)
        renames[name] = constant
        comment = match.group("comment")
        declaration = _const(
            match.group("type"), constant, values[name], match.group("array") is not None
        )
        return declaration + (f"  {comment}" if comment else "") + "\n"

    baked = _UNIFORM.sub(uniform, baked)
    code = _LINE_COMMENT.sub("", text)  # comments may name the constants they document
    for name, constant in renames.items():
        if re.search(rf"\b{constant}\b", code):
            raise ValueError(f"uniform {name}: its constant name {constant} is already taken")
        baked = _in_code(rf"\b{name}\b", constant, baked)
    return baked


def _portable(text: str) -> str:
    """Join continued lines and spell ``precise`` as ``GN_PRECISE`` (see the module notes)."""
    text = re.sub(r"[ \t]*\\\n[ \t]*", " ", text)
    return _in_code(r"\bprecise\b", "GN_PRECISE", text)


def _library_defines(params: NoiseParams) -> dict[str, DefineValue]:
    """The renderer's defines for this spec: library constants and region switches."""
    return {**library_defines(), **program_switches(params)}


def _define_lines(defines: Mapping[str, DefineValue], body: str) -> list[str]:
    """``#define`` lines of the defines that ``body`` refers to (in the given order)."""
    used = set(_DEFINE_USE.findall(_LINE_COMMENT.sub("", body)))
    lines = []
    for name, value in defines.items():
        if name in used:
            lines.append(f"#define {name}" if value is None else f"#define {name} {value}")
    return lines


def _program(
    spec: NoiseSpec, params: NoiseParams, files: Sequence[str], keep: frozenset[str]
) -> str:
    """Flatten ``files`` (included in order) and bake them: defines + body, no header."""
    root = "\n".join(f'#include "{name}"' for name in files) + "\n"

    def read(name: str) -> str:
        return root if name == _ROOT else read_shader(name)

    body = _portable(flatten(_ROOT, read=read))
    body = bake(body, _baked_values(spec, params), keep)
    body = re.sub(r"\n{3,}", "\n\n", body).strip("\n") + "\n"
    lines = [_PRECISE_DEFINE, "", "// library constants and this spec's switches"]
    lines += _define_lines(_library_defines(params), body)
    lines += ["", _LIBRARY_NOTE]
    return "\n".join(lines) + "\n\n" + body


# --------------------------------------------------------------------------------------------
# Header comments


def _software() -> str:
    from .version import __version__

    return f"Gabor Designer {__version__}"


def _number(value: float) -> str:
    return f"{value:.6g}"


def _comment(lines: Sequence[str], width: int = 97) -> str:
    """``//`` comment lines, long ones wrapped with a hanging indent.

    The text is made safe for any GLSL version: ASCII only (other characters as ``&#N;``;
    GLSL 3.30 allows no others, even in comments) and no line ending in a backslash (a line
    continuation would swallow the next line into the comment).
    """
    out: list[str] = []
    for line in lines:
        text = str(line).encode("ascii", "xmlcharrefreplace").decode("ascii")
        for part in text.splitlines() or [""]:
            indent = " " * (len(part) - len(part.lstrip()))
            wrapped = textwrap.wrap(
                part, width, subsequent_indent=indent + "    ", break_on_hyphens=False
            ) or [""]
            for piece in wrapped:
                piece = ("// " + piece).rstrip()
                out.append(piece + "." if piece.endswith("\\") else piece)
    return "\n".join(out)


def _signature(dimension: str) -> tuple[str, str, str]:
    """(point form, exact cell form, a sample call) of gn_noise for a dimension."""
    if dimension == "2d":
        return "gn_noise(vec2 p)", "gn_noise(ivec2 cell, vec2 frac)", "gn_noise(uv * 4.0)"
    if dimension == "solid":
        return "gn_noise(vec3 p)", "gn_noise(ivec3 cell, vec3 frac)", "gn_noise(position)"
    return (
        "gn_noise(vec3 p, vec3 normal)",
        "gn_noise(ivec3 cell, vec3 frac, vec3 normal)",
        "gn_noise(position, normal)",
    )


def _parameter_lines(spec: NoiseSpec, params: NoiseParams) -> list[str]:
    kernel = spec.kernel
    lines = [
        f"seed {spec.seed}, dimension {spec.dimension}",
        f"kernel: bandwidth a = {_number(kernel.bandwidth)} per unit, truncation t = "
        f"{_number(kernel.truncation)}, {_number(kernel.impulses_per_kernel)} impulses per kernel",
        f"regions ({len(spec.regions)}): frequency [F_min, F_max] cycles/unit, orientation "
        "[theta_min, theta_max] degrees, weight"
        + (", elevation [phi_min, phi_max] degrees" if spec.dimension != "2d" else ""),
    ]
    for index, region in enumerate(spec.regions):
        text = (
            f"  {index:2d}: [{_number(region.frequency[0])}, {_number(region.frequency[1])}] x "
            f"[{_number(region.orientation[0])}, {_number(region.orientation[1])}], "
            f"weight {_number(region.weight)}"
        )
        if spec.dimension != "2d":
            text += f", elevation [{_number(region.elevation[0])}, {_number(region.elevation[1])}]"
        lines.append(text)
    window = ", ".join(_number(v) for v in spec.view.window)
    depth = f", z = {_number(spec.view.z)}" if spec.dims == 3 else ""
    lines.append(f"view: window [{window}]{depth}" + (", periodic" if params.periodic else ""))
    lines += [
        f"derived: kernel radius r = {_number(params.radius)} units, cell size s = r / 2 = "
        f"{_number(params.cell_size)} units (GN_CELL_SIZE), {_number(params.mean_per_cell)} "
        f"impulses per cell on average, sigma = {_number(params.sigma)}",
    ]
    if params.period is not None and params.period_cells is not None:
        sides = _cell_sides(params)
        lines.append(
            f"periodic: period P = ({_number(params.period[0])}, {_number(params.period[1])}) "
            f"units (GN_PERIOD), k = ({params.period_cells[0]}, {params.period_cells[1]}) cells "
            f"per period (GN_PERIOD_CELLS) of side P / k = ({_number(sides[0])}, "
            f"{_number(sides[1])}) units (GN_PERIODIC_CELL_SIZE)"
        )
    return lines


def _exact_reduction_reach(params: NoiseParams) -> float:
    """|p| (noise units) below which the point form's float32 ``mod(p, P)`` is exact: ``P``
    a float32 of ``b`` significant bits makes ``n P`` exact for ``|n| < 2^(24 - b)`` (and the
    subtraction ``p - n P`` is exact by Sterbenz's lemma); 0 when a period is no float32."""
    assert params.period is not None
    reach = math.inf
    for period in params.period:
        single = np.float32(period)
        if float(single) != period:
            return 0.0
        mantissa = int(np.frexp(single)[0] * 2**24)  # the 24-bit significand
        bits = 24 - (mantissa & -mantissa).bit_length() + 1
        reach = min(reach, 2.0 ** (24 - bits) * period)
    return reach


def _periodic_precision_lines(spec: NoiseSpec, params: NoiseParams) -> list[str]:
    """The header's Precision paragraphs for a periodic spec (one string per paragraph)."""
    assert params.period is not None
    reach = _exact_reduction_reach(params)
    depth = " (z: GN_CELL_SIZE)" if spec.dims == 3 else ""
    if reach > 0:
        exact = (
            f"The reduction is exact for |p| < {_number(reach)} units with this period (so "
            "gn_noise(p + vec2(i, j) * GN_PERIOD) == gn_noise(p) to the bit wherever both "
            "points are float32); for a period that is not a float32 of few significant bits "
            "(and beyond that |p|) it rounds by up to ~|p| * 6e-8 units, the float32 "
            "resolution of p itself."
        )
    else:
        exact = (
            "This period is not exactly a float32, so the reduction rounds by up to "
            "~|p| * 6e-8 units, the float32 resolution of p itself (periods such as 1, 2 or "
            "0.75 reduce exactly)."
        )
    return [
        "Periodic. n(p + (i P_x, j P_y)) = n(p) for all integers i, j: the same impulses wrap "
        "around. The cell form takes (cell, frac) as designer.params.split_periodic gives "
        "them, in units of the periodic cell sides GN_PERIODIC_CELL_SIZE = P / k along x and "
        f"y{depth}: x mod P in double precision, split into cells of side P / k, so the "
        "point is (cell + frac) * GN_PERIODIC_CELL_SIZE up to whole periods. Any int32 "
        "cell.xy is taken modulo GN_PERIOD_CELLS (k), so the unwrapped cells q k + c of "
        "split_periodic and the cells 0 .. k - 1 of one period give the same n, bit for bit; "
        "it matches designer.evaluate to ~1e-5 at any distance.",
        "",
        "Precision. The point form first reduces p.xy modulo GN_PERIOD in float32 (mod), then "
        "splits the remainder m in [0, P) with GN_PERIODIC_CELL_SIZE: after the reduction the "
        f"precision depends on P, not on |p| (m resolves {_number(max(params.period) * 6e-8)} "
        "units), so the point form matches designer.evaluate at the float32 p as closely far "
        "out as near the origin (~1e-5), except where a kernel's truncation edge passes within "
        "that rounding of the point, where the kernel may be cut differently: a step of at "
        f"most t / sigma (here {_number(spec.kernel.truncation / params.sigma)}), at up to a "
        "few points in 10^3. " + exact,
    ]


def _precision_bound(spec: NoiseSpec) -> float:
    """|p| (noise units) where 99 % of the float32 point form's errors are within 5e-4:
    ``max(F_max, a) * |p| = 1000`` (measured, tested; README, "Exported shaders")."""
    f_max = max(region.frequency[1] for region in spec.regions)
    return 1000.0 / max(f_max, spec.kernel.bandwidth)


def _glsl_header(spec: NoiseSpec, params: NoiseParams) -> str:
    point, cell, example = _signature(spec.dimension)
    colormap_call = example.replace("gn_noise(", "gn_noise_colormap(")
    bound = _precision_bound(spec)
    lines = [
        f"{spec.name}: sparse Gabor noise (Lagae et al. 2009), exported by {_software()}",
        "(target glsl).",
    ]
    if spec.description:
        lines += ["", *spec.description.splitlines()]
    lines += [
        "",
        "A self-contained GLSL library for #version 330 and later (also GLSL ES 3.00): no",
        "#include, no uniforms, buffers or textures; the Poisson table, the frequency regions,",
        "sigma and every derived number are baked as constants. Put it after your #version line",
        "(and precision statements) in any shader stage, then call",
        "",
        f"    float {point}",
        "        n at the noise-unit position p: zero mean, unit variance",
        f"    vec3 {point.replace('gn_noise', 'gn_noise_colormap')}",
        "        the spec's colour of n",
        f"    float {cell}",
        "        n at the point (cell + frac) * "
        + ("GN_PERIODIC_CELL_SIZE (Periodic)" if params.periodic else "GN_CELL_SIZE")
        + ", exact at any distance (Precision)",
        f"    vec3 {cell.replace('gn_noise', 'gn_noise_colormap')}",
        "",
        f"e.g.  float n = {example};   vec3 rgb = {colormap_call};",
        "",
        "n is the value designer.evaluate returns, to about 1e-5. The colour is",
        "colormap(clamp(0.5 + n / 6, 0, 1)), sRGB-encoded in [0, 1] like the designer's PNGs.",
        "",
    ]
    lines += _periodic_precision_lines(spec, params) if params.periodic else [
        "Precision. The cell form takes cell = floor(x / GN_CELL_SIZE) and frac =",
        "x / GN_CELL_SIZE - cell computed in double precision (on the CPU, per object, tile or",
        "camera origin; add small offsets to frac in the shader and re-split with floor), as",
        "the designer's renderer does: it cuts every kernel exactly as the designer and matches",
        "it to ~1e-5 at any distance (|cell| < 2^31). The point form splits p in float32, which",
        "resolves |p| * 6e-8 units: its error grows in proportion to |p|, from ~1e-5 near the",
        "origin to 99 % of points within 5e-4 at max(F_max, a) * |p| = 1000 (here |p| =",
        f"{_number(bound)} units); and where a kernel's truncation edge passes within that",
        "rounding of the point, the kernel may be cut differently: a step of at most t / sigma",
        f"(here {_number(spec.kernel.truncation / params.sigma)}), at up to a few points in 10^3",
        "(more in 3D, where more kernels reach a point, and farther out).",
    ]
    lines += [
        "",
        "Names: functions gn_*, macros and constants GN_*; one exported noise per program.",
        "",
        "Parameters:",
        *[f"  {line}" for line in _parameter_lines(spec, params)],
        "",
        "The spec (gabor-noise-spec JSON):",
        f"  {_spec_json(spec, indent=None)}",
    ]
    return _comment(lines)


def _spec_json(spec: NoiseSpec, indent: int | None = 2) -> str:
    from .spec import spec_to_dict

    return json.dumps(spec_to_dict(spec), indent=indent, ensure_ascii=False, allow_nan=False)


# --------------------------------------------------------------------------------------------
# Targets


def _export_glsl(spec: NoiseSpec, params: NoiseParams) -> str:
    body = _program(spec, params, [_NOISE_TEMPLATES[spec.dimension]], frozenset())
    return (
        _glsl_header(spec, params)
        + "\n\n#ifndef GN_EXPORTED_NOISE\n#define GN_EXPORTED_NOISE\n\n"
        + body
        + "\n#endif // GN_EXPORTED_NOISE\n"
    )


def _export_shadertoy(spec: NoiseSpec, params: NoiseParams) -> str:
    files = [_NOISE_TEMPLATES[spec.dimension], "export/view.glsl", "export/shadertoy.glsl"]
    body = _program(spec, params, files, frozenset())
    window = ", ".join(_number(v) for v in spec.view.window)
    lines = [
        f"{spec.name}: sparse Gabor noise (Lagae et al. 2009), exported by {_software()}",
        "(target shadertoy).",
    ]
    if spec.description:
        lines += ["", *spec.description.splitlines()]
    lines += [
        "",
        "A ShaderToy image pass (GLSL ES 3.00): paste it as is into the Image tab. It shows the",
        f"spec's colormapped noise over its view window [{window}] (noise units), fitted to",
        "iResolution: the whole window, centred, aspect kept. Set GN_PAN_SPEED (below, view",
        "widths per second) for a slow pan with iTime. The noise functions are those of the",
        "glsl target (gn_noise, gn_noise_colormap); the view centre is split into cell +",
        "fraction in double precision beforehand, so a far window is as exact as a near one.",
        "",
        "Parameters:",
        *[f"  {line}" for line in _parameter_lines(spec, params)],
    ]
    return (
        _comment(lines)
        + "\n\n// ShaderToy's prelude declares `precision highp float`; so does this, for int.\n"
        + "precision highp float;\nprecision highp int;\n\n"
        + body
    )


def _script_json(value: object) -> str:
    """JSON safe inside an HTML ``<script>`` element (no ``</``, no ``<!--``)."""
    text = json.dumps(value, ensure_ascii=False, allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _fill(template: str, fields: Mapping[str, str]) -> str:
    """Replace every ``{{NAME}}`` of ``template``; each must be given, none may be left."""
    names = set(re.findall(r"\{\{([A-Z_]+)\}\}", template))
    if names != set(fields):
        raise ValueError(f"webgl template: placeholders {sorted(names)} != {sorted(fields)}")
    return re.sub(r"\{\{([A-Z_]+)\}\}", lambda match: fields[match.group(1)], template)


def _export_webgl(spec: NoiseSpec, params: NoiseParams) -> str:
    files = [_NOISE_TEMPLATES[spec.dimension], "export/view.glsl", "export/webgl.glsl"]
    precision = "precision highp float;\nprecision highp int;\n"
    fragment = (
        "#version 300 es\n" + precision + "\n" + _program(spec, params, files, _WEBGL_UNIFORMS)
    )
    vertex = "#version 300 es\n" + flatten("lib/fullscreen.glsl")
    config = {
        "name": spec.name,
        "window": [float(v) for v in spec.view.window],
        "cellSize": float(params.cell_size),
        "cellSides": [float(side) for side in _cell_sides(params)],
        "period": None if params.period is None else [float(v) for v in params.period],
        "periodCells": None if params.period_cells is None else list(params.period_cells),
        "vertex": vertex,
        "fragment": fragment,
    }
    title = f"{spec.name} — Gabor noise"
    fields = {
        "NAME_COMMENT": html.escape(spec.name).replace("--", "- -"),
        "SOFTWARE": html.escape(_software()),
        "TITLE": html.escape(title),
        "SPEC_JSON": _script_json(json.loads(_spec_json(spec))),
        "CONFIG_JSON": _script_json(config),
    }
    return _fill(read_shader("export/webgl.html"), fields)


def export_shader(spec: NoiseSpec, target: str | ExportTarget = "glsl") -> str:
    """A design as a self-contained shader (contract: "Exported shaders").

    Parameters
    ----------
    spec : NoiseSpec
    target : {"glsl", "shadertoy", "webgl"} or ExportTarget
        ``"glsl"``: a GLSL library (#version 330+, also ES 3.00) defining ``gn_noise`` for the
        spec's dimension (``float gn_noise(vec2 p)``, ``gn_noise(vec3 p)`` or
        ``gn_noise(vec3 p, vec3 normal)``, plus exact ``(ivec cell, vec frac)`` forms) and
        ``gn_noise_colormap``; ``"shadertoy"``: a GLSL ES 3.00 ``mainImage`` showing the
        colormapped noise over ``view.window``; ``"webgl"``: a standalone HTML page that draws
        it live with WebGL2, with pan and zoom. A periodic spec (``view.periodic``) exports
        its periodic noise (periodic in x and y; the cell forms then take the cells of
        :func:`designer.params.split_periodic`, of side ``P / k``).

    Returns
    -------
    text : str
        The file's contents (UTF-8 text, ``\\n`` line ends).

    Raises
    ------
    ValueError
        For an unknown target, a view too far out for 32-bit cell indices, or a phasor
        output (``output.mode == "phasor"``: exported shaders compute the Gabor noise only);
        one line, naming the field.

    Examples
    --------
    >>> import designer
    >>> spec = designer.load_spec("presets/wood-grain.json")  # doctest: +SKIP
    >>> glsl = designer.export_shader(spec, "glsl")  # doctest: +SKIP
    """
    chosen = _target(target)
    if spec.output.phasor:
        raise ValueError(
            "output.mode: 'phasor' is not supported by exported shaders (they compute the "
            "Gabor noise n); allowed: 'gabor'"
        )
    params = noise_params(spec)
    if chosen.name == "glsl":
        return _export_glsl(spec, params)
    if chosen.name == "shadertoy":
        return _export_shadertoy(spec, params)
    return _export_webgl(spec, params)


def write_shader(
    spec: NoiseSpec,
    path: str | os.PathLike[str],
    target: str | ExportTarget | None = None,
) -> ExportTarget:
    """Export ``spec`` to ``path`` atomically (the old file or the new one, never half).

    Parameters
    ----------
    spec : NoiseSpec
    path : str or path-like
        Destination file; its directory must exist.
    target : {"glsl", "shadertoy", "webgl"}, optional
        Default: from the file name (:func:`target_for_path`).

    Returns
    -------
    ExportTarget
        The target written.

    Raises
    ------
    ValueError
        Unknown target or a file name that names none; nothing is written.
    OSError
        If the file cannot be written; nothing is left behind.
    """
    chosen = target_for_path(path) if target is None else _target(target)
    text = export_shader(spec, chosen)
    write_text(path, text)
    return chosen
