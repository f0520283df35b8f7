"""Uniforms as constants: every value an export template declares, and the text rewrite.

:func:`uniform_values` gives the value of each uniform (by its ``u_`` name) and each
uniform-block member (by its member name, read from :func:`designer.gpu.blocks.poisson_members`,
:func:`~designer.gpu.blocks.regions_members` and, for fields that vary across the plane,
:func:`~designer.gpu.blocks.fields_members`: the values the renderer packs, sized to the
spec); :func:`uniforms_to_constants` turns the declarations of a GLSL text into ``const``
declarations of those values, written as exact float32 literals.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from ..colormap import stop_arrays
from ..gpu.blocks import (
    FIELDS_BLOCK,
    POISSON_BLOCK,
    REGIONS_BLOCK,
    UniformBlock,
    fields_members,
    poisson_members,
    regions_members,
    scalar_uniforms,
)
from ..params import CELLS_PER_RADIUS, NoiseParams, split_axis

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from ..spec import NoiseSpec

__all__ = [
    "DRIFT_PIECE_BITS",
    "Value",
    "cell_sides",
    "drift_cell_pieces",
    "uniform_values",
    "uniforms_to_constants",
]

Scalar = int | float
Item = Scalar | tuple[Scalar, ...]
Value = Item | list[Item]
"""A value to bake: a scalar, a vector (tuple) or an array (list) of either."""

# GLSL text patterns of the rewrite.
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
LINE_COMMENT = re.compile(r"//[^\n]*")
"""A ``//`` comment to the end of its line."""


# --------------------------------------------------------------------------------------------
# Values


def _item(value: ArrayLike) -> Item:
    """A block member's item (numpy scalar or vector) as Python numbers: scalar or tuple."""
    array = np.asarray(value)
    kind = float if array.dtype.kind == "f" else int
    if array.ndim == 0:
        return kind(array)
    return tuple(kind(v) for v in array)


def _block_values(
    block: UniformBlock, members: Mapping[str, NDArray[np.generic]], used: Mapping[str, int]
) -> dict[str, Value]:
    """A block's member values by name, the arrays cut to the items this spec uses.

    ``used[name]`` is the number of items of the array member ``name`` to keep; an array
    becomes a list of its items (scalars for ``float cdf[N]``, tuples for a vector array).
    """
    values: dict[str, Value] = {}
    for member in block.members:
        value = members[member.name]
        if member.length is None:
            values[member.name] = _item(value)
        else:
            values[member.name] = [_item(item) for item in value[: used[member.name]]]
    return values


def _split_one(params: NoiseParams, axis: int, value: float, field: str) -> tuple[int, float]:
    """Cell and fraction of one coordinate on ``params``' grid (periodic axes included)."""
    try:
        cells, fractions = split_axis(params, axis, np.array([value]))
    except ValueError as error:
        raise ValueError(f"{field}: {error}") from None
    return int(cells[0]), float(fractions[0])


def cell_sides(params: NoiseParams) -> tuple[float, float]:
    """Cell side along x and y, noise units: ``P / k`` per periodic axis, else ``s``.

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    tuple of float
    """
    return params.axis_cell_size(0), params.axis_cell_size(1)


DRIFT_PIECE_BITS = 12
"""Significant bits of the two leading pieces of ``drift / side`` (:func:`drift_cell_pieces`):
a piece times a whole number of seconds below 2^12 is exact in float32."""


def _significant(value: float, bits: int) -> float:
    """``value`` rounded to ``bits`` significant bits (0 stays 0)."""
    if value == 0.0:
        return 0.0
    exponent = math.floor(math.log2(abs(value))) - (bits - 1)
    return float(round(value / 2.0**exponent) * 2.0**exponent)


def drift_cell_pieces(params: NoiseParams) -> dict[str, tuple[float, float]]:
    """The drift in cells per second, ``D = drift / side`` per axis x, y (float64), and its
    pieces for an exact shift ``D t`` in float32 (the exports' drift without a loop).

    ``hi`` and ``mid`` have :data:`DRIFT_PIECE_BITS` significant bits each and ``lo`` is the
    rest (``hi + mid + lo = D``): with ``t`` split into whole seconds ``4096 a + b`` and a
    fraction ``f``, every product ``hi b``, ``hi a``, ``mid b``, ``mid a`` is exact in float32,
    so its whole cells can be taken out before anything rounds, and only ``lo (4096 a + b)
    + D f`` (a few cells at most) is rounded: ``D t`` exact to ~1e-7 cells for ``|t| < 2^24``
    seconds and ``|D t| < 2^24`` cells. The side is the periodic cell side ``P / k`` on a
    periodic axis.

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    dict of str to (float, float)
        ``"rate"``: D; ``"hi"``, ``"mid"``, ``"lo"``: its pieces; each (x, y), cells per
        second (all 0 without a drift).
    """
    drift = (0.0, 0.0) if params.motion is None else params.motion.drift
    pieces: dict[str, list[float]] = {"rate": [], "hi": [], "mid": [], "lo": []}
    for axis in range(2):
        rate = drift[axis] / params.axis_cell_size(axis)
        high = _significant(rate, DRIFT_PIECE_BITS)
        middle = _significant(rate - high, DRIFT_PIECE_BITS)
        for name, value in (("rate", rate), ("hi", high), ("mid", middle)):
            pieces[name].append(value)
        pieces["lo"].append(rate - high - middle)
    return {name: (values[0], values[1]) for name, values in pieces.items()}


def _animation_values(params: NoiseParams) -> dict[str, Value]:
    """The uniforms of ``export/animation.glsl`` (an animated spec's; inert ones otherwise,
    and ``u_anim_time``, the renderer's time uniform an export replaces by its argument)."""
    motion = params.motion
    values: dict[str, Value] = {"u_anim_time": (0.0, 0.0, 0.0, 0.0), "u_time": 0.0}
    values["u_phase_speed"] = 0.0 if motion is None else float(motion.phase_speed)
    values["u_drift"] = (0.0, 0.0) if motion is None else motion.drift
    loop = None if motion is None else motion.loop
    values["u_loop"] = 1.0 if loop is None else float(loop)
    values["u_loop_cycles"] = 0.0 if motion is None else motion.loop_cycles()
    for name, pair in drift_cell_pieces(params).items():
        values["u_drift_cells" if name == "rate" else f"u_drift_cells_{name}"] = pair
    return values


def uniform_values(spec: NoiseSpec, params: NoiseParams) -> dict[str, Value]:
    """Every value an export template may declare as a uniform (or block member).

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.

    Returns
    -------
    values : dict of str to Value
        By ``u_`` name (uniforms) or member name (the ``GnPoisson`` and ``GnRegions``
        members, their arrays cut to the spec's table size and region count; with fields
        that vary across the plane also the ``GnFields`` members, cut to ``2 + regions``
        fields, and ``u_field_cell_side``).

    Raises
    ------
    ValueError
        For a view too far out for 32-bit cell indices (naming the field).
    """
    poisson = poisson_members(params)
    regions = regions_members(params)
    count = int(regions["_gn_region_info"][0])
    values: dict[str, Value] = {}
    values.update(
        _block_values(
            POISSON_BLOCK,
            poisson,
            {
                "_gn_poisson_cdf": int(poisson["_gn_poisson_info"][0]),
                "_gn_poisson_guide": len(poisson["_gn_poisson_guide"]),
            },
        )
    )
    values.update(
        _block_values(
            REGIONS_BLOCK,
            regions,
            {
                "_gn_region_cumulative": -(-count // 4),
                "_gn_region_frequency": count,
                "_gn_region_direction": count,
            },
        )
    )
    if params.variation is not None:  # GnFields: rotation, frequency scale, a mask per region
        fields = 2 + count
        values.update(
            _block_values(
                FIELDS_BLOCK,
                fields_members(params),
                {
                    "_gn_field_info": fields,
                    "_gn_field_ramp": fields,
                    "_gn_field_shape": fields,
                    "_gn_field_extent": fields,
                    "_gn_field_step": fields,
                    "_gn_field_cell_factor": 2 * fields,
                    "_gn_field_cell_scale": 2 * fields,
                    "_gn_variation_weight": -(-count // 4),
                },
            )
        )
    values.update(scalar_uniforms(params))
    sides = cell_sides(params)
    if params.period is not None:
        values["u_period"] = params.period
        values["u_periodic_cell_size"] = sides
        values["u_inv_periodic_cell_size"] = (1.0 / sides[0], 1.0 / sides[1])
    # The periodic uniforms are declared under GN_PERIODIC only; the rewrite sees every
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
    values.update(_animation_values(params))
    positions, colours = stop_arrays(spec.colormap.resolved_stops())
    values["u_colormap_size"] = len(positions)
    values["u_colormap_stops"] = [
        tuple(float(v) for v in row) for row in np.column_stack([colours, positions])
    ]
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
# The rewrite


def in_code(pattern: str, replacement: str, text: str) -> str:
    """``re.sub`` on the code of each line only, not on its ``//`` comment (library comments
    keep describing the renderer's uniforms and keywords).

    Parameters
    ----------
    pattern, replacement : str
        As for :func:`re.sub`.
    text : str
        GLSL text.

    Returns
    -------
    str
    """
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


def uniforms_to_constants(
    text: str, values: Mapping[str, Value], keep: frozenset[str] = frozenset()
) -> str:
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
        body = LINE_COMMENT.sub("", match.group("body"))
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
    code = LINE_COMMENT.sub("", text)  # comments may name the constants they document
    for name, constant in renames.items():
        if re.search(rf"\b{constant}\b", code):
            raise ValueError(f"uniform {name}: its constant name {constant} is already taken")
        baked = in_code(rf"\b{name}\b", constant, baked)
    return baked
