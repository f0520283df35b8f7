"""The noise, once, as IR: the algorithm of ``shaders/lib`` for the HLSL, WGSL, OSL (and a
check's GLSL) exports, baked for one spec.

This is the exported twin of the library's GLSL (``lib/hash.glsl``, ``prng.glsl``,
``poisson.glsl``, ``regions.glsl``, ``kernel.glsl``, ``gabor.glsl``, ``surface.glsl``,
``colormap_lookup.glsl`` and ``shaders/export/split.glsl`` / ``noise*.glsl``), step for step:
the same hash, random stream and jumps, Poisson guide table, region draw, float32 truncation
test (``precise`` where the language has it), cell culling and periodic wrap; the tables and
constants are the renderer's own (:func:`designer.export.uniforms.uniform_values`). Only the
shape differs: everything below the public functions is scalar (a frequency vector is its
components), since OSL has no 2-vectors and no integer vectors, and nothing returns through
a parameter (WGSL has no ``out``).

Where a later feature adds a per-impulse term (a phase speed ``nu_i`` for animation, a field
read at ``x_i``), it is added once, in ``_Noise.impulse_term`` (2D and 3D), and every
language gets it.

Variation across the plane (spec version 4 ``variation``, region masks; 2D only) is
``lib/fields.glsl`` written once here (``_Noise.fields``, ``_Noise.varied_frequency``): each
field that varies becomes one function ``_gn_field_<name>(x, y)`` of the impulse's position,
specialised to its kind with the renderer's block values
(:func:`designer.gpu.blocks.fields_members`) as float32 literals (a linear, radial or
vortex field is a few lines of arithmetic); an image field reads the *field atlas*
(:mod:`designer.export.maps`) texel by texel through the IR's ``texture`` parameter
``field_atlas`` and interpolates by hand (bilinear between pixel centres, clamp or repeat,
rotation as doubled angles), so no host's texture filtering is involved. The region draw
under masks, the frequency scale and the closed-form sigma ratio follow
``_gn_varied_frequency2`` (the per-region loops unrolled: the IR has no local arrays). With
an image field every 2D public function takes the atlas as its last argument where the
language cannot read a global resource (OSL: a ``string`` file name; GLSL: a ``sampler2D``);
HLSL and WGSL read their global ``u_field_atlas`` (the emitters drop the parameter).

Public functions (the user's API; ``name`` where a language has no overloads, overload name
in parentheses where it has):

- 2D: ``gn_noise(vec2 p)``, ``gn_noise_cell(ivec2 cell, vec2 frac)`` (``gn_noise``),
  ``gn_noise_colormap(vec2 p)``, ``gn_noise_colormap_cell(ivec2, vec2)``
  (``gn_noise_colormap``), ``gn_noise_plane(ivec2 cell, vec2 frac)``;
- solid: the same with ``vec3`` / ``ivec3``;
- surface: ``gn_noise(vec3 p, vec3 surface_normal)``, ``gn_noise_cell(ivec3, vec3, vec3)``,
  the colour forms likewise, ``gn_noise_plane``;
- every dimension: ``gn_display_unit(float n)``, ``gn_colormap(float u) -> color``;
- animated specs (spec version 4): each form above but the last two again with a last
  argument ``float t`` (seconds), ``gn_noise_t`` ... ``gn_noise_plane_t`` (overload names
  ``gn_noise`` ... ``gn_noise_plane``): the drift moves the point (or the cell form's fraction,
  export/animated.glsl), the four time numbers of ``designer.animation.time_uniform`` are
  computed from ``t`` and passed down to the cell sums, whose impulses add ``nu_i t``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ...animation import SPEED_SALT
from ...gpu.blocks import fields_members, program_switches, scalar_uniforms
from ...params import CELLS_PER_RADIUS
from ...prng import lcg_jump_constants
from ..maps import field_texture
from ..uniforms import uniform_values
from .nodes import (
    Construct,
    Expr,
    Function,
    FunctionBuilder,
    Module,
    Texel,
    Var,
    builtin,
    cast,
    literal,
    select,
)

if TYPE_CHECKING:
    from ...fields import FieldSampler
    from ...params import NoiseParams
    from ...spec import NoiseSpec

__all__ = ["PUBLIC_NAMES", "noise_module"]

PUBLIC_NAMES: dict[str, tuple[str, ...]] = {
    "2d": (
        "gn_noise",
        "gn_noise_cell",
        "gn_noise_colormap",
        "gn_noise_colormap_cell",
        "gn_noise_plane",
        "gn_display_unit",
        "gn_colormap",
    ),
    "solid": (
        "gn_noise",
        "gn_noise_cell",
        "gn_noise_colormap",
        "gn_noise_colormap_cell",
        "gn_noise_plane",
        "gn_display_unit",
        "gn_colormap",
    ),
    "surface": (
        "gn_noise",
        "gn_noise_cell",
        "gn_noise_colormap",
        "gn_noise_colormap_cell",
        "gn_noise_plane",
        "gn_display_unit",
        "gn_colormap",
    ),
}
"""The unique names of the public functions per dimension."""

_FIELD_LABELS = {1: "constant", 2: "linear", 3: "radial", 4: "vortex", 5: "image"}
_LOG2E = 1.4426950408889634
_CULL_MARGIN2 = 1.0e-2
_CULL_MARGIN = 1.0e-3
# cos(2 pi t) = sin(2 pi s), s = 1/4 - |t - round(t)|: lib/trig.glsl's odd minimax polynomial
_COS_POLY = (
    39.536808013916016,
    -76.54979705810547,
    81.60100555419922,
    -41.34165573120117,
    6.283185005187988,
)


def _number(value: object) -> float:
    if not isinstance(value, (int, float)):
        raise TypeError(f"{value!r} is not a number")
    return float(value)


def _vector(value: object) -> tuple[float, ...]:
    if not isinstance(value, tuple):
        raise TypeError(f"{value!r} is not a vector")
    return tuple(float(v) for v in value)


def _rows(value: object) -> list[tuple[float, ...]]:
    """An array of scalars or vectors as rows of floats."""
    if not isinstance(value, list):
        raise TypeError(f"{value!r} is not an array")
    return [_vector(item) if isinstance(item, tuple) else (_number(item),) for item in value]


@dataclass(frozen=True)
class _CellTerm:
    """``(part * factor mod modulus) * scale`` of an int ``part`` (exact in int32): one
    piece of ``cell * k mod N`` (``_Noise.cell_pixel``)."""

    factor: int
    modulus: int
    scale: float


@dataclass(frozen=True)
class _RepeatImage:
    """The constants of a repeating image field's exact pixel coordinates.

    ``step``: pixels per cell along x and y (``k = side * W / (x1 - x0)``, float64);
    ``start``: ``(-x0 W / (x1 - x0) - 0.5, y1 H / (y1 - y0) - 0.5)``; ``size``: ``(W, H)``;
    ``terms``: per axis, the exact pieces of ``(cell >> 16) * (2^16 k mod N)`` and of
    ``(cell & 0xffff) * (k mod N)`` (8 significant bits each), ``remainders``: per axis, what
    those pieces leave of ``2^16 k mod N`` and ``k mod N``, multiplied in float32.
    """

    step: tuple[float, float]
    start: tuple[float, float]
    size: tuple[int, int]
    terms: tuple[tuple[tuple[_CellTerm, ...], tuple[_CellTerm, ...]], ...]
    remainders: tuple[tuple[float, float], ...]


def _cell_terms(value: float, period: int) -> tuple[tuple[_CellTerm, ...], float]:
    """Two pieces of ``value`` in [0, period) with 8 significant bits each (a 16-bit part
    times one is exact in int32) and the float remainder."""
    terms: list[_CellTerm] = []
    rest = value
    for _ in range(2):
        if rest <= 0.0:
            break
        exponent = math.floor(math.log2(rest)) - 7
        mantissa = math.floor(rest / 2.0**exponent)
        modulus = period * 2 ** max(-exponent, 0)
        factor = mantissa * 2 ** max(exponent, 0)
        if modulus >= 2**31 or factor * 2**16 >= 2**31:
            break  # a tiny piece: left to the float remainder
        terms.append(_CellTerm(factor, modulus, 2.0 ** min(exponent, 0)))
        rest -= mantissa * 2.0**exponent
    return tuple(terms), rest


def _repeat_image(sampler: FieldSampler, sides: tuple[float, float]) -> _RepeatImage:
    """The exact-coordinate constants of a repeating image field (:class:`_RepeatImage`)."""
    assert sampler.pixels is not None
    height, width = sampler.pixels.shape[:2]
    x0, y0, x1, y1 = sampler.window
    per = (width / (x1 - x0), height / (y1 - y0))
    step = (sides[0] * per[0], sides[1] * per[1])
    terms = []
    remainders = []
    for axis, period in enumerate((width, height)):
        reduced = math.fmod(step[axis], period)
        high, high_rest = _cell_terms(math.fmod(65536.0 * reduced, period), period)
        low, low_rest = _cell_terms(reduced, period)
        terms.append((high, low))
        remainders.append((high_rest, low_rest))
    return _RepeatImage(
        step,
        (-x0 * per[0] - 0.5, y1 * per[1] - 0.5),
        (width, height),
        tuple(terms),
        tuple(remainders),
    )


class _Noise:
    """Builds the module for one spec (see the module notes)."""

    def __init__(self, spec: NoiseSpec, params: NoiseParams) -> None:
        self.spec = spec
        self.params = params
        self.values = uniform_values(spec, params)
        self.switches = program_switches(params)
        self.periodic = params.period is not None
        # phasor outputs sum the complex Z = (Re, Im) (lib/kernel.glsl's GN_COMPLEX)
        self.profile = params.output_profile
        self.sum_type = "float" if self.profile is None else "vec2"
        self.module = Module()
        self.c: dict[str, Var] = {}
        # animation (spec version 4): the phase term needs the four time numbers of
        # designer.animation.time_uniform as parameters of the sums (timed_phase)
        self.motion = params.motion
        self.timed_phase = self.motion is not None and self.motion.phase_speed != 0.0
        self.time_params: list[tuple[str, str]] = (
            [(f"time_{name}", "float") for name in "xyzw"] if self.timed_phase else []
        )
        # variation across the plane (spec version 4, 2D): the renderer's block values, and
        # the field atlas's size when a field is an image (designer.export.maps)
        self.variation = params.variation
        self.field_values = fields_members(params) if self.variation is not None else {}
        atlas = field_texture(params) if self.variation is not None else None
        self.atlas_size = (0, 0) if atlas is None else (atlas.shape[1], atlas.shape[0])
        self.atlas_params: list[tuple[str, str]] = (
            [("field_atlas", "texture")] if atlas is not None else []
        )
        self.field_functions: dict[int, Function] = {}
        # repeating image fields read at exact pixel coordinates (_Noise.cell_pixel): the
        # float32 position (cell + p) side of lib/fields.glsl resolves only ~1e-2 units at
        # x ~ 1e5, where a repeating image still varies
        self.repeat_fields: dict[int, _RepeatImage] = {}
        if self.variation is not None:
            samplers = [
                self.variation.rotation,
                self.variation.frequency_scale,
                *(self.variation.masks or ()),
            ]
            sides = (params.axis_cell_size(0), params.axis_cell_size(1))
            for index, sampler in enumerate(samplers):
                if sampler is not None and sampler.kind == "image" and sampler.wrap == "repeat":
                    self.repeat_fields[index] = _repeat_image(sampler, sides)

    def zero(self) -> Expr:
        """0 of the sums' type."""
        if self.sum_type == "float":
            return literal(0.0, "float")
        return Construct("vec2", (literal(0.0, "float"), literal(0.0, "float")))

    # ---- constants and tables

    def constants(self) -> None:
        m, v, c = self.module, self.values, self.c
        c["lcg_mul"] = m.constant("GN_LCG_MUL", "uint", 747796405)
        c["lcg_add"] = m.constant("GN_LCG_ADD", "uint", 2891336453)
        c["pcg_out_mul"] = m.constant("GN_PCG_OUT_MUL", "uint", 277803737)
        for steps in range(1, 9):
            multiplier, increment = lcg_jump_constants(steps)
            c[f"jump{steps}_mul"] = m.constant(f"GN_JUMP{steps}_MUL", "uint", multiplier)
            c[f"jump{steps}_add"] = m.constant(f"GN_JUMP{steps}_ADD", "uint", increment)
        c["seed_hash"] = m.constant(
            "GN_SEED_HASH", "uint", int(_number(v["u_seed_hash"])), "pcg(seed)"
        )
        c["inv_sigma"] = m.constant("GN_INV_SIGMA", "float", _number(v["u_inv_sigma"]), "1 / sigma")
        c["cell_size"] = m.constant(
            "GN_CELL_SIZE", "float", _number(v["u_cell_size"]), "cell side s, noise units"
        )
        c["inv_cell_size"] = m.constant(
            "GN_INV_CELL_SIZE", "float", _number(v["u_inv_cell_size"]), "1 / s"
        )
        rate = _number(v["u_envelope_rate"])
        c["envelope"] = m.constant(
            "GN_ENVELOPE_EXP2",
            "float",
            float(np.float32(-_LOG2E) * np.float32(rate)),
            "-log2(e) q: exp(-q d2) = exp2(GN_ENVELOPE_EXP2 d2)",
        )
        c["r"] = m.constant("GN_R", "int", CELLS_PER_RADIUS, "kernel radius, cells")
        c["radius2"] = m.constant("GN_RADIUS2", "float", float(CELLS_PER_RADIUS**2))
        c["cull2"] = m.constant(
            "GN_CULL_REACH2",
            "float",
            float(np.float32(CELLS_PER_RADIUS**2) + np.float32(_CULL_MARGIN2)),
            "R^2 + the culling margin",
        )
        c["cull"] = m.constant("GN_CULL_MARGIN", "float", _CULL_MARGIN)
        if self.periodic:
            k = _vector(v["u_period_cells"])
            scale = _vector(v["u_cell_scale"])
            period = _vector(v["u_period"])
            inverse = _vector(v["u_inv_periodic_cell_size"])
            reach = 2 * CELLS_PER_RADIUS + 1
            for axis, name in enumerate("xy"):
                kk = int(k[axis])
                c[f"k_{name}"] = m.constant(
                    f"GN_PERIOD_CELLS_{name.upper()}", "int", kk, "cells per period"
                )
                c[f"shift_{name}"] = m.constant(
                    f"GN_PERIOD_SHIFT_{name.upper()}",
                    "int",
                    kk * (-(-reach // kk)),
                    "k ceil((2R + 1) / k): wrapped cells and their neighbours are >= 0",
                )
                c[f"scale_{name}"] = m.constant(
                    f"GN_CELL_SCALE_{name.upper()}", "float", scale[axis], "periodic side / s"
                )
                c[f"period_{name}"] = m.constant(
                    f"GN_PERIOD_{name.upper()}", "float", period[axis], "period P, noise units"
                )
                c[f"inv_pcell_{name}"] = m.constant(
                    f"GN_INV_PERIODIC_CELL_SIZE_{name.upper()}", "float", inverse[axis], "k / P"
                )
        if self.motion is not None:
            self.animation_constants()
        if self.params.dims == 3:
            c["depth_cell"] = m.constant(
                "GN_VIEW_DEPTH_CELL", "int", int(_number(v["u_view_depth_cell"])), "cell of view.z"
            )
            c["depth_frac"] = m.constant(
                "GN_VIEW_DEPTH_FRAC", "float", _number(v["u_view_depth_frac"]), "fraction of view.z"
            )

    def animation_constants(self) -> None:
        """The constants of an animated spec (shaders/export/animation.glsl's uniforms)."""
        m, v, c = self.module, self.values, self.c
        c["speed_salt"] = m.constant("GN_SPEED_SALT", "uint", SPEED_SALT, "speed draw salt")
        c["phase_speed"] = m.constant(
            "GN_PHASE_SPEED", "float", _number(v["u_phase_speed"]), "v, cycles per second"
        )
        drift = _vector(v["u_drift"])
        for axis, name in enumerate("xy"):
            c[f"drift_{name}"] = m.constant(
                f"GN_DRIFT_{name.upper()}", "float", drift[axis], "noise units per second"
            )
        c["loop"] = m.constant("GN_LOOP", "float", _number(v["u_loop"]), "loop T, seconds")
        c["loop_cycles"] = m.constant(
            "GN_LOOP_CYCLES", "float", _number(v["u_loop_cycles"]), "float32(v T)"
        )
        sides = (
            _vector(v["u_periodic_cell_size"])
            if self.periodic
            else (_number(v["u_cell_size"]),) * 2
        )
        for axis, name in enumerate("xy"):
            c[f"drift_side_{name}"] = m.constant(
                f"GN_DRIFT_CELL_SIDE_{name.upper()}",
                "float",
                sides[axis],
                "cell side along the axis, noise units",
            )
        # the drift in cells per second, D = drift / side (float64), as three float32 pieces
        # of 12, 12 and the remaining significant bits (uniforms.drift_cell_pieces: D t exact
        # to ~1e-7 cells)
        for axis, name in enumerate("xy"):
            for piece in ("hi", "mid", "lo"):
                c[f"drift_cells_{piece}_{name}"] = m.constant(
                    f"GN_DRIFT_CELLS_{piece.upper()}_{name.upper()}",
                    "float",
                    _vector(v[f"u_drift_cells_{piece}"])[axis],
                    f"drift / side, cells per second: piece {piece}",
                )
            c[f"drift_cells_{name}"] = m.constant(
                f"GN_DRIFT_CELLS_{name.upper()}",
                "float",
                _vector(v["u_drift_cells"])[axis],
                "drift / side, cells per second",
            )

    def tables(self) -> None:
        m, v = self.module, self.values
        self.cdf = m.array(
            "GN_POISSON_CDF", "float", [row[0] for row in _rows(v["_gn_poisson_cdf"])], "P(N <= j)"
        )
        self.guide = m.array(
            "GN_POISSON_GUIDE",
            "int",
            [int(x) for row in _rows(v["_gn_poisson_guide"]) for x in row],
            "#{j : cdf[j] <= m / 64}",
        )
        count = int(_vector(v["_gn_region_info"])[0])
        self.region_count = count
        cumulative = [x for row in _rows(v["_gn_region_cumulative"]) for x in row][:count]
        frequency = _rows(v["_gn_region_frequency"])
        direction = _rows(v["_gn_region_direction"])
        self.cumulative = m.array("GN_REGION_CUMULATIVE", "float", cumulative)
        names = (
            "GN_REGION_FC2_MIN",
            "GN_REGION_FC2_SPAN",
            "GN_REGION_TURNS_MIN",
            "GN_REGION_TURNS_SPAN",
        )
        self.frequency = [
            m.array(n, "float", [row[i] for row in frequency]) for i, n in enumerate(names)
        ]
        names = (
            "GN_REGION_COS",
            "GN_REGION_SIN",
            "GN_REGION_SIN_PHI_MIN",
            "GN_REGION_SIN_PHI_SPAN",
        )
        self.direction = [
            m.array(n, "float", [row[i] for row in direction]) for i, n in enumerate(names)
        ]
        stops = _rows(v["u_colormap_stops"])
        self.stops = [
            m.array(f"GN_COLORMAP_{n}", "float", [s[i] for s in stops])
            for i, n in enumerate(("R", "G", "B", "POSITION"))
        ]
        self.stop_count = m.constant("GN_COLORMAP_SIZE", "int", len(stops))

    # ---- hash and stream (lib/hash.glsl, lib/prng.glsl)

    def hash(self) -> None:
        m, c = self.module, self.c
        with m.function("_gn_pcg_output", "uint", [("state", "uint")]) as f:
            (state,) = f.params
            word = f.let("word", ((state >> ((state >> 28) + 4)) ^ state) * c["pcg_out_mul"])
            f.ret((word >> 22) ^ word)
        pcg_output = m.lookup("_gn_pcg_output")
        with m.function("_gn_pcg", "uint", [("value", "uint")]) as f:
            f.ret(pcg_output(f.params[0] * c["lcg_mul"] + c["lcg_add"]))
        with m.function("_gn_unit_float", "float", [("bits", "uint")]) as f:
            f.ret(cast("float", f.params[0] >> 8) * (1.0 / 16777216.0))
        unit = m.lookup("_gn_unit_float")
        with m.function(
            "_gn_stream_float_at",
            "float",
            [("state", "uint"), ("multiplier", "uint"), ("increment", "uint")],
            doc="the m-th next draw after `state` as a float in [0, 1), "
            "(multiplier, increment) = the m-step LCG jump",
        ) as f:
            state, multiplier, increment = f.params
            f.ret(unit(pcg_output(state * multiplier + increment)))
        pcg = m.lookup("_gn_pcg")
        if self.periodic:
            with m.function(
                "_gn_wrap_cell",
                "int",
                [("cell", "int"), ("k", "int")],
                doc="cell mod k in [0, k) for every int32 cell",
            ) as f:
                cell, k = f.params
                with f.if_(cell >= 0):
                    f.ret(cell % k)
                f.ret(k - 1 - (-(cell + 1)) % k)
        with m.function(
            "_gn_cell_seed2",
            "uint",
            [("cell_x", "int"), ("cell_y", "int")],
            doc="stream seed of a 2D cell (periodic: of its cell mod k; the cell is >= 0 there)",
        ) as f:
            cx, cy = f.params
            if self.periodic:
                hx: Expr = cast("uint", cx % c["k_x"])
                hy: Expr = cast("uint", cy % c["k_y"])
            else:
                hx, hy = cast("uint", cx), cast("uint", cy)
            f.ret(pcg(pcg(c["seed_hash"] + hx) + hy))
        seed2 = m.lookup("_gn_cell_seed2")
        if self.params.dims == 3:
            with m.function(
                "_gn_cell_seed3", "uint", [("cell_x", "int"), ("cell_y", "int"), ("cell_z", "int")]
            ) as f:
                cx, cy, cz = f.params
                f.ret(pcg(seed2(cx, cy) + cast("uint", cz)))

    def time_phase(self) -> None:
        """``_gn_time_phase``: nu_i t mod 1 of an impulse (lib/animation.glsl)."""
        if not self.timed_phase:
            return
        m, c = self.module, self.c
        assert self.motion is not None
        with m.function(
            "_gn_time_phase",
            "float",
            [("state", "uint"), *self.time_params],
            doc="nu_i t mod 1 (cycles) of the impulse of base state `state` "
            "(lib/animation.glsl; time = designer.animation.time_uniform)",
        ) as f:
            state, tx, ty, tz, tw = f.params
            draw = f.let("draw", m.lookup("_gn_pcg")(state ^ c["speed_salt"]))
            if self.motion.loop is not None:
                signed = f.let(
                    "signed_speed", 2.0 * m.lookup("_gn_unit_float")(draw) - 1.0, precise=True
                )
                cycles = f.let("cycles", builtin("floor", tx * signed + 0.5), precise=True)
                turns = f.let("turns", cycles * ty, precise=True)
                f.ret(turns - builtin("floor", turns))
            else:
                # the 24 bits of U = draw >> 8 as bytes, by shifts only (OSL's uint is an int)
                high = f.let("high", cast("float", draw >> 24) * tx, precise=True)
                middle = f.let("middle", cast("float", (draw << 8) >> 24) * ty, precise=True)
                low = f.let("low", cast("float", (draw << 16) >> 24) * tz, precise=True)
                total = f.let(
                    "total",
                    (high - builtin("floor", high))
                    + (middle - builtin("floor", middle))
                    + (low - builtin("floor", low)),
                    precise=True,
                )
                f.assign(total, total - tw)
                f.ret(total - builtin("floor", total))

    def time_values(self, f: FunctionBuilder, t: Expr) -> list[Expr]:
        """The four time numbers of the frame ``t`` (export/animation.glsl's
        ``_gn_export_set_time``, float32), as locals of ``f``; empty when the phase is still."""
        if not self.timed_phase:
            return []
        c = self.c
        assert self.motion is not None
        if self.motion.loop is not None:
            turns = f.let("turns", t / c["loop"])
            zero = literal(0.0, "float")
            return [c["loop_cycles"], turns - builtin("floor", turns), zero, zero]
        s = f.let("cycles", c["phase_speed"] * t)
        values: list[Expr] = []
        for name, scale in (("x", 1.0 / 128.0), ("y", 1.0 / 32768.0), ("z", 1.0 / 8388608.0)):
            scaled = f.let(f"scaled_{name}", s * scale)
            values.append(scaled - builtin("floor", scaled))
        values.append(s - builtin("floor", s))
        return values

    def still_time(self) -> list[Expr]:
        """The time numbers of frame 0 (the still noise: the phase term is 0 exactly)."""
        return [literal(0.0, "float") for _ in self.time_params]

    def elapsed(self, f: FunctionBuilder, t: Expr) -> Expr:
        """The time the drift moves by: ``t``, or with a drifting loop ``t mod T``."""
        assert self.motion is not None
        if self.motion.loop is not None and self.motion.drift != (0.0, 0.0):
            loop = self.c["loop"]
            return f.let("elapsed", t - loop * builtin("floor", t / loop))
        return t

    def draw_float(self, f: FunctionBuilder, state: Var) -> Expr:
        """Advance ``state`` one LCG step (an assignment) and read that draw as a float."""
        c = self.c
        f.assign(state, state * c["lcg_mul"] + c["lcg_add"])
        return self.module.lookup("_gn_unit_float")(self.module.lookup("_gn_pcg_output")(state))

    def draw_at(self, state: Var, steps: int) -> Expr:
        return self.module.lookup("_gn_stream_float_at")(
            state, self.c[f"jump{steps}_mul"], self.c[f"jump{steps}_add"]
        )

    def jump(self, f: FunctionBuilder, state: Var, steps: int) -> None:
        f.assign(state, state * self.c[f"jump{steps}_mul"] + self.c[f"jump{steps}_add"])

    # ---- tables: Poisson count, regions (lib/poisson.glsl, lib/regions.glsl)

    def sampling(self) -> None:
        m = self.module
        with m.function(
            "_gn_poisson_count",
            "int",
            [("draw", "float")],
            doc="impulse count of a cell: #{j : cdf[j] <= draw}, draw in [0, 1)",
        ) as f:
            (u,) = f.params
            count = f.let("count", self.guide[cast("int", u * 64.0)])
            with f.while_(self.cdf[count] <= u):
                f.assign(count, count + 1)
            f.ret(count)
        with m.function(
            "_gn_region_choose",
            "int",
            [("draw", "float")],
            doc="first region i with draw < cumulative[i]",
        ) as f:
            (u,) = f.params
            if "GN_SINGLE_REGION" in self.switches:
                f.ret(0)
            else:
                region = f.let("region", 0, "int")
                with f.while_((region < self.region_count - 1).and_(u >= self.cumulative[region])):
                    f.assign(region, region + 1)
                f.ret(region)
        with m.function(
            "_gn_region_magnitude",
            "float",
            [("region", "int"), ("u_f", "float")],
            doc="Fc = sqrt(Fc_min^2 + u_f (Fc_max^2 - Fc_min^2)), cycles per cell",
        ) as f:
            region, u_f = f.params
            fc2_min, fc2_span = self.frequency[0][region], self.frequency[1][region]
            if "GN_FIXED_FREQUENCY" in self.switches:
                f.ret(builtin("sqrt", fc2_min))
            else:
                f.ret(builtin("sqrt", fc2_min + u_f * fc2_span))
        cos_cycles = self.trig()
        for axis, name in enumerate(("cos", "sin")):
            with m.function(
                f"_gn_region_{name}",
                "float",
                [("region", "int"), ("u_theta", "float")],
                doc=f"{name} theta of an orientation draw",
            ) as f:
                region, u_theta = f.params
                if "GN_FIXED_ORIENTATION" in self.switches:
                    f.ret(self.direction[axis][region])
                else:
                    turns = self.frequency[2][region] + u_theta * self.frequency[3][region]
                    f.ret(cos_cycles(turns if axis == 0 else turns - 0.25))
        if self.params.dims == 3:
            with m.function(
                "_gn_region_sin_phi",
                "float",
                [("region", "int"), ("u_phi", "float")],
                doc="sin phi of an elevation draw",
            ) as f:
                region, u_phi = f.params
                if "GN_FIXED_ELEVATION" in self.switches:
                    f.ret(self.direction[2][region])
                else:
                    f.ret(self.direction[2][region] + u_phi * self.direction[3][region])

    def trig(self) -> Function:
        m = self.module
        with m.function(
            "_gn_cos_cycles",
            "float",
            [("turns", "float")],
            doc="cos(2 pi turns) by polynomial (lib/trig.glsl), error 2e-7",
        ) as f:
            (t,) = f.params
            s = f.let("s", 0.25 - builtin("abs", t - builtin("floor", t + 0.5)))
            s2 = f.let("s2", s * s)
            p = f.let("p", _COS_POLY[0], "float")
            for coefficient in _COS_POLY[1:]:
                f.assign(p, p * s2 + coefficient)
            f.ret(p * s)
        return m.lookup("_gn_cos_cycles")

    # ---- kernel and cells (lib/kernel.glsl)

    def kernel(self) -> None:
        m, c = self.module, self.c
        with m.function(
            "_gn_kernel",
            self.sum_type,
            [("d2", "float"), ("phase", "float")],
            doc="exp(-q d2) cos(2 pi phase): d2 in cell units^2, phase in cycles",
        ) as f:
            d2, phase = f.params
            envelope = builtin("exp2", c["envelope"] * d2)
            cos_cycles = m.lookup("_gn_cos_cycles")
            if self.profile is None:
                f.ret(envelope * cos_cycles(phase))
            else:  # exp(-q d2) exp(i 2 pi phase)
                f.ret(envelope * Construct("vec2", (cos_cycles(phase), cos_cycles(phase - 0.25))))
        with m.function(
            "_gn_axis_gap",
            "float",
            [("frac", "float"), ("offset", "int")],
            doc="distance from frac in [0, 1) to the cell [offset, offset + 1)",
        ) as f:
            frac, offset = f.params
            low = cast("float", offset)
            f.ret(builtin("max", builtin("max", low - frac, frac - (low + 1.0)), 0.0))
        for end in ("lo", "hi"):
            with m.function(
                f"_gn_cell_range_{end}",
                "int",
                [("frac", "float"), ("reach2", "float")],
                doc=f"{'first' if end == 'lo' else 'last'} cell offset in [-R, R] "
                "whose gap is below sqrt(reach2) + margin",
            ) as f:
                frac, reach2 = f.params
                with f.if_(reach2 < 0.0):
                    f.ret(1 if end == "lo" else 0)
                reach = f.let("reach", builtin("sqrt", reach2) + c["cull"])
                if end == "lo":
                    f.ret(
                        builtin(
                            "max", -c["r"], cast("int", builtin("floor", frac - 1.0 - reach)) + 1
                        )
                    )
                else:
                    f.ret(builtin("min", c["r"], cast("int", builtin("ceil", frac + reach)) - 1))

    def impulse_term(
        self,
        f: FunctionBuilder,
        weight: Expr,
        d2: Expr,
        phase: Expr,
        state: Expr,
        time: Sequence[Expr],
    ) -> Expr:
        """One impulse's term ``w exp(-q d2) cos(2 pi (phase + nu_i t))``: the one place where
        a per-impulse term joins the phase (animation's ``nu_i t`` of the impulse of base
        state ``state``, from the sum's time parameters ``time``; none for a still phase)."""
        if self.timed_phase:
            phase = f.let(
                "timed_phase",
                phase + self.module.lookup("_gn_time_phase")(state, *time),
                precise=True,
            )
        return weight * self.module.lookup("_gn_kernel")(d2, phase)


    # ---- variation across the plane (lib/fields.glsl; spec version 4, 2D)

    def fields(self) -> None:
        """One function per varying field, ``_gn_field_<name>(x, y[, field_atlas])``: its
        value at the noise-unit position (radians for rotation), the kind's code with the
        renderer's block values (lib/fields.glsl's ``_gn_field_value``)."""
        if self.variation is None:
            return
        m = self.module
        values = self.field_values
        info, ramp, shape = (
            values["_gn_field_info"],
            values["_gn_field_ramp"],
            values["_gn_field_shape"],
        )
        extent = values["_gn_field_extent"]
        kinds = [int(info[index, 0]) for index in range(2 + self.region_count)]
        if 5 in kinds:
            self.field_texel()
        if self.repeat_fields:
            with m.function(
                "_gn_field_cell_term",
                "float",
                [("part", "int"), ("factor", "int"), ("modulus", "int"), ("scale", "float")],
                doc="(part factor mod modulus) scale: one exact piece of cell k mod N",
            ) as f:
                part, factor, modulus, scale = f.params
                f.ret(cast("float", m.lookup("_gn_field_wrap")(part * factor, modulus)) * scale)
        for index, kind in enumerate(kinds):
            if kind == 0:
                continue
            name = "rotation" if index == 0 else "scale" if index == 1 else f"mask{index - 2}"
            repeat_params = (
                [("px", "float"), ("py", "float")] if index in self.repeat_fields else []
            )
            with m.function(
                f"_gn_field_{name}",
                "float",
                [("x", "float"), ("y", "float"), *repeat_params, *self.atlas_params],
                doc=f"the {_FIELD_LABELS[kind]} field "
                + ("rotation (radians)" if index == 0 else "frequency scale" if index == 1
                   else f"mask of region {index - 2}")
                + (
                    " at the impulse (px, py) of the cell whose origin is at pixel (x, y) of the"
                    " repeating image (mod its size)"
                    if repeat_params
                    else " at (x, y), noise units"
                ),
            ) as f:
                x, y = f.params[:2]
                atlas = f.params[2:]
                v0, v1, start_x, start_y = (float(v) for v in ramp[index])
                if kind == 1:
                    f.ret(v0)
                elif kind == 5:
                    x0, y1, per_x, per_y = (float(v) for v in shape[index])
                    repeat = int(info[index, 1]) == 1
                    if repeat:  # (x, y) = the cell's pixel (u, v) offsets, then px, py
                        exact = self.repeat_fields[index]
                        px, py = f.params[2:4]
                        atlas = f.params[4:]
                        u = f.let("u", x + px * exact.step[0] + exact.start[0])
                        v = f.let("v", literal(exact.start[1], "float") - (y + py * exact.step[1]))
                    else:
                        u = f.let("u", (x - x0) * per_x - 0.5)
                        v = f.let("v", (literal(y1, "float") - y) * per_y - 0.5)
                    texel = self.field_image(
                        f,
                        (u, v),
                        (repeat, int(info[index, 2]), int(info[index, 3]), int(extent[index, 0])),
                        atlas[0],
                    )
                    if index == 0:  # doubled-angle texels
                        f.ret(0.5 * builtin("atan2", texel[1], texel[0]))
                    else:
                        f.ret(texel[0])
                else:
                    dx = f.let("dx", x - start_x)
                    dy = f.let("dy", y - start_y)
                    if kind == 4:
                        f.ret(builtin("atan2", dy, dx))
                    else:
                        along = f.let(
                            "along",
                            dx * float(shape[index, 0]) + dy * float(shape[index, 1])
                            if kind == 2
                            else builtin("sqrt", dx * dx + dy * dy) * float(shape[index, 0]),
                        )
                        f.ret(
                            literal(v0, "float")
                            + builtin("clamp", along, 0.0, 1.0)
                            * (literal(v1, "float") - literal(v0, "float"))
                        )
            self.field_functions[index] = m.lookup(f"_gn_field_{name}")

    def field_texel(self) -> None:
        """``_gn_field_wrap`` and ``_gn_field_texel``: atlas texels by linear index."""
        m = self.module
        width, rows = self.atlas_size
        with m.function(
            "_gn_field_wrap",
            "int",
            [("index", "int"), ("size", "int")],
            doc="index mod size in [0, size)",
        ) as f:
            index, size = f.params
            with f.if_(index >= 0):
                f.ret(index % size)
            f.ret(size - 1 - (-(index + 1)) % size)
        with m.function(
            "_gn_field_texel",
            "vec2",
            [("index", "int"), *self.atlas_params],
            doc=f"texel `index` of the field atlas ({width} texels per row, row-major)",
        ) as f:
            index, atlas = f.params
            f.ret(Texel(atlas, index % width, index / width, width, rows))

    def field_image(
        self,
        f: FunctionBuilder,
        pixel: tuple[Var, Var],
        layout: tuple[bool, int, int, int],
        atlas: Expr,
    ) -> Var:
        """An image field's texels interpolated at the pixel coordinates ``(u, v)`` (pixel
        centres at integers + 0.5 - 0.5: lib/fields.glsl's ``_gn_field_image``, bilinear
        between pixel centres, clamp or repeat); a vec2 local."""
        m = self.module
        repeat, offset, width, height = layout
        u, v = pixel
        column = f.let("column", builtin("floor", u))
        row = f.let("row", builtin("floor", v))
        fu = f.let("fu", u - column)
        fv = f.let("fv", v - row)
        c0 = f.let("c0", cast("int", column))
        r0 = f.let("r0", cast("int", row))
        if repeat:
            wrap = m.lookup("_gn_field_wrap")
            f.assign(c0, wrap(c0, width))
            f.assign(r0, wrap(r0, height))
            c1 = f.let("c1", select((c0 + 1).eq(width), 0, c0 + 1))
            r1 = f.let("r1", select((r0 + 1).eq(height), 0, r0 + 1))
        else:
            def clamp(index: Expr, size: int) -> Expr:  # int clamp (OSL has none)
                return builtin("max", builtin("min", index, size - 1), 0)

            c1 = f.let("c1", clamp(c0 + 1, width))
            r1 = f.let("r1", clamp(r0 + 1, height))
            f.assign(c0, clamp(c0, width))
            f.assign(r0, clamp(r0, height))
        texel = m.lookup("_gn_field_texel")

        def at_texel(name: str, c: Expr, r: Expr) -> Var:
            return f.let(name, texel(offset + r * width + c, atlas))

        t00 = at_texel("t00", c0, r0)
        t10 = at_texel("t10", c1, r0)
        t01 = at_texel("t01", c0, r1)
        t11 = at_texel("t11", c1, r1)
        top = f.let("top", t00 * (1.0 - fu) + t10 * fu)
        bottom = f.let("bottom", t01 * (1.0 - fu) + t11 * fu)
        return f.let("texel", top * (1.0 - fv) + bottom * fv)

    def cell_pixel(
        self, f: FunctionBuilder, cell: tuple[Expr, Expr]
    ) -> dict[int, tuple[Var, Var]]:
        """Each repeating image's pixel coordinates of the cell's origin, modulo its size,
        exact to float32 rounding at any int32 cell: ``cell k mod N`` as int32 products of
        16-bit halves of the cell with 8-bit pieces of ``k`` (:class:`_RepeatImage`)."""
        if not self.repeat_fields:
            return {}
        term = self.module.lookup("_gn_field_cell_term")
        halves = []
        for axis, name in enumerate("xy"):
            high = f.let(f"cell_high_{name}", cell[axis] >> 16)
            low = f.let(f"cell_low_{name}", cell[axis] & 65535)
            halves.append((high, low))
        pixels: dict[int, tuple[Var, Var]] = {}
        for index, exact in self.repeat_fields.items():
            found = []
            for axis, name in enumerate("uv"):
                total: Expr = literal(0.0, "float")
                for half, terms, rest in zip(
                    halves[axis], exact.terms[axis], exact.remainders[axis], strict=True
                ):
                    for piece in terms:
                        total = total + term(half, piece.factor, piece.modulus, piece.scale)
                    total = total + cast("float", half) * rest
                value = f.let(f"pixel_{name}{index}", total)
                period = float(exact.size[axis])
                f.assign(value, value - period * builtin("floor", value * (1.0 / period)))
                found.append(value)
            pixels[index] = (found[0], found[1])
        return pixels

    def band_oscillation(self) -> None:
        """``_gn_band_oscillation(region, rate)``: X = E[exp(-r Fc^2)] over the band
        (designer.fields.band_oscillation; lib/fields.glsl)."""
        needed = {"GN_VARY_SCALE", "GN_VARY_MASKS"} & set(self.switches)
        if self.variation is None or not needed:
            return
        with self.module.function(
            "_gn_band_oscillation",
            "float",
            [("region", "int"), ("rate", "float")],
            doc="E[exp(-rate Fc^2)] over a region's band Fc^2 in [min, min + span]",
        ) as f:
            region, rate = f.params
            low = f.let("low", rate * self.frequency[0][region])
            width = f.let("width", rate * self.frequency[1][region])
            spread = f.let(
                "spread",
                select(
                    width < 1.0e-2,
                    1.0 - width * (0.5 - width * (1.0 / 6.0 - width * (1.0 / 24.0))),
                    (1.0 - builtin("exp", -width)) / builtin("max", width, 1.0e-30),
                ),
            )
            f.ret(builtin("exp", -low) * spread)

    def varied_frequency(
        self,
        f: FunctionBuilder,
        cell: tuple[Expr, Expr],
        position: tuple[Expr, Expr],
        state: Var,
        weight: Var,
        atlas: Sequence[Expr],
        pixels: dict[int, tuple[Var, Var]],
    ) -> tuple[Var, Var]:
        """The frequency (wave_x, wave_y) of a 2D impulse under variation, ``weight``
        multiplied by sigma / sigma(x_i) (lib/fields.glsl's ``_gn_varied_frequency2``)."""
        m, c = self.module, self.c
        values = self.field_values
        variation_info = [float(v) for v in values["_gn_variation_info"]]
        weights = [float(v) for v in values["_gn_variation_weight"].ravel()]
        sides = scalar_uniforms(self.params)["u_field_cell_side"]
        assert isinstance(sides, tuple)
        u_region = f.let("u_region", self.draw_at(state, 4))
        u_f = f.let("u_f", self.draw_at(state, 5))
        u_theta = f.let("u_theta", self.draw_at(state, 6))
        # the impulse's position in noise units (lib/fields.glsl's _gn_impulse_position)
        coordinates: list[Var] = []
        for axis, name in enumerate("xy"):
            whole: Expr = cell[axis]
            if self.periodic:
                whole = whole % c[f"k_{name}"]  # the cells are >= 0 here (wrapped + shift)
            coordinates.append(
                f.let(f"at_{name}", (cast("float", whole) + position[axis]) * float(sides[axis]))
            )
        at = (coordinates[0], coordinates[1])

        def field(index: int) -> Expr | None:
            function = self.field_functions.get(index)
            if function is None:
                return None
            if index in pixels:  # a repeating image: the cell's exact pixel offsets
                return function(*pixels[index], *position, *atlas)
            return function(*at, *atlas)

        turn = field(0)
        scale_value = field(1)
        scale = f.let("scale", 1.0 if scale_value is None else scale_value, "float")
        rate = f.let("rate", variation_info[0] * scale * scale)
        count = self.region_count
        vary_scale = "GN_VARY_SCALE" in self.switches
        vary_masks = "GN_VARY_MASKS" in self.switches
        energy = f.let("energy", 0.0, "float")
        if vary_masks:
            band = m.lookup("_gn_band_oscillation")
            total = f.let("total", 0.0, "float")
            last = f.let("last", 0, "int")
            masked: list[Var] = []
            for j in range(count):
                mask = field(2 + j)
                share = f.let(
                    f"masked{j}",
                    (literal(1.0, "float") if mask is None else mask) * weights[j],
                )
                f.assign(total, total + share)
                f.assign(last, select(share > 0.0, j, last))
                masked.append(share)
            threshold = f.let("threshold", u_region * total)
            running = f.let("running", 0.0, "float")
            region = f.let("region", 0, "int")
            for j in range(count):
                f.assign(running, running + masked[j])
                f.assign(region, region + select(running <= threshold, literal(1, "int"), 0))
                f.assign(energy, energy + masked[j] * (1.0 + band(j, rate)))
            f.assign(region, builtin("min", region, last))
            f.assign(energy, select(total > 0.0, energy / builtin("max", total, 1.0e-30), 0.0))
        else:
            region = f.let("region", m.lookup("_gn_region_choose")(u_region))
            if vary_scale:
                band = m.lookup("_gn_band_oscillation")
                for j in range(count):
                    probability = literal(weights[j], "float") * variation_info[2]
                    f.assign(energy, energy + probability * (1.0 + band(j, rate)))
        if vary_scale or vary_masks:
            gain = select(
                energy > 0.0,
                variation_info[1] * (1.0 / builtin("sqrt", builtin("max", energy, 1.0e-30))),
                0.0,
            )
            f.assign(weight, weight * gain)
        else:
            f.assign(weight, weight * variation_info[3])  # a rotation alone: a constant gain
        magnitude = f.let(
            "magnitude",
            scale * builtin("sqrt", self.frequency[0][region] + u_f * self.frequency[1][region]),
        )
        turns = self.frequency[2][region] + u_theta * self.frequency[3][region]
        if turn is not None:
            turns = turns + turn * (1.0 / 6.283185307179586)
        turns_var = f.let("turns", turns)
        cos_cycles = m.lookup("_gn_cos_cycles")
        wave_x = f.let("wave_x", magnitude * cos_cycles(turns_var))
        wave_y = f.let("wave_y", magnitude * cos_cycles(turns_var - 0.25))
        return wave_x, wave_y

    # ---- 2D (lib/gabor.glsl)

    def gabor2d(self) -> None:
        m, c = self.module, self.c
        varied = self.variation is not None
        cell_params = [("cell_x", "int"), ("cell_y", "int")] if varied else []
        cell_params += [
            (f"pixel_{name}{index}", "float") for index in self.repeat_fields for name in "uv"
        ]
        with m.function(
            "_gn_gabor2d_cell_sum",
            self.sum_type,
            [
                ("seed", "uint"),
                ("fx", "float"),
                ("fy", "float"),
                *cell_params,
                *self.time_params,
                *self.atlas_params,
            ],
            doc="un-normalised sum over one cell's impulses; (fx, fy) the point "
            "relative to the cell's origin, cell units"
            + ("; (cell_x, cell_y) the cell, where its impulses read the fields" if varied else ""),
        ) as f:
            seed, fx, fy = f.params[:3]
            cell = f.params[3 : 3 + len(cell_params)]
            time = f.params[3 + len(cell_params) : 3 + len(cell_params) + len(self.time_params)]
            atlas = f.params[len(f.params) - len(self.atlas_params) :]
            state = f.let("state", seed)
            total = f.let("total", self.zero())
            count = f.let("count", m.lookup("_gn_poisson_count")(self.draw_float(f, state)))
            with f.for_("j", 0, count):
                if varied:
                    px = f.let("px", self.draw_at(state, 1))
                    py = f.let("py", self.draw_at(state, 2))
                    dx = f.let("dx", fx - px, precise=True)
                    dy = f.let("dy", fy - py, precise=True)
                else:
                    dx = f.let("dx", fx - self.draw_at(state, 1), precise=True)
                    dy = f.let("dy", fy - self.draw_at(state, 2), precise=True)
                if self.periodic:
                    f.assign(dx, dx * c["scale_x"])
                    f.assign(dy, dy * c["scale_y"])
                d2 = f.let("d2", dx * dx + dy * dy, precise=True)
                with f.if_(d2 < c["radius2"]):
                    weight = f.let("weight", 2.0 * self.draw_at(state, 3) - 1.0)
                    if varied:
                        pixels = {
                            index: (cell[2 + 2 * k], cell[3 + 2 * k])
                            for k, index in enumerate(self.repeat_fields)
                        }
                        wave_x, wave_y = self.varied_frequency(
                            f, (cell[0], cell[1]), (px, py), state, weight, atlas, pixels
                        )
                    else:
                        region = f.let(
                            "region", m.lookup("_gn_region_choose")(self.draw_at(state, 4))
                        )
                        magnitude = f.let(
                            "magnitude",
                            m.lookup("_gn_region_magnitude")(region, self.draw_at(state, 5)),
                        )
                        u_theta = f.let("u_theta", self.draw_at(state, 6))
                        wave_x = f.let(
                            "wave_x", magnitude * m.lookup("_gn_region_cos")(region, u_theta)
                        )
                        wave_y = f.let(
                            "wave_y", magnitude * m.lookup("_gn_region_sin")(region, u_theta)
                        )
                    f.assign(
                        total,
                        total
                        + self.impulse_term(f, weight, d2, wave_x * dx + wave_y * dy, state, time),
                    )
                self.jump(f, state, 6)
            f.ret(total)
        with m.function(
            "_gn_gabor2d_cell",
            self.sum_type,
            [
                ("cell_x", "int"),
                ("cell_y", "int"),
                ("frac_x", "float"),
                ("frac_y", "float"),
                *self.time_params,
                *self.atlas_params,
            ],
            doc="n at the point cell + frac (cell units, frac in [0, 1)): the near "
            "cells' impulses, whole cells beyond the radius culled",
        ) as f:
            cx, cy, frac_x, frac_y = f.params[:4]
            time = f.params[4 : 4 + len(self.time_params)]
            atlas = f.params[4 + len(self.time_params) :]
            total = f.let("total", self.zero())
            origin_pixels = self.cell_pixel(f, (cx, cy))
            with f.for_("oy", -c["r"], c["r"], inclusive=True) as oy:
                gap_y = f.let("gap_y", m.lookup("_gn_axis_gap")(frac_y, oy))
                rest = f.let("rest", c["cull2"] - gap_y * gap_y)
                low = f.let("low", m.lookup("_gn_cell_range_lo")(frac_x, rest))
                high = f.let("high", m.lookup("_gn_cell_range_hi")(frac_x, rest))
                fy = f.let("fy", frac_y - cast("float", oy), precise=True)
                with f.for_("ox", low, high, inclusive=True) as ox:
                    fx = f.let("fx", frac_x - cast("float", ox), precise=True)
                    cell_seed = m.lookup("_gn_cell_seed2")(cx + ox, cy + oy)
                    impulse_cell: list[Expr] = [cx + ox, cy + oy] if varied else []
                    for index, (pixel_u, pixel_v) in origin_pixels.items():
                        step = self.repeat_fields[index].step
                        impulse_cell += [
                            pixel_u + cast("float", ox) * step[0],
                            pixel_v + cast("float", oy) * step[1],
                        ]
                    term = m.lookup("_gn_gabor2d_cell_sum")(
                        cell_seed, fx, fy, *impulse_cell, *time, *atlas
                    )
                    f.assign(total, total + term)
            f.ret(total * c["inv_sigma"])

    # ---- 3D: solid (lib/gabor.glsl) and surface (lib/surface.glsl)

    def gabor3d(self) -> None:
        m, c = self.module, self.c
        surface = self.params.surface
        params = [("seed", "uint"), ("fx", "float"), ("fy", "float"), ("fz", "float")]
        if surface:
            params += [("nx", "float"), ("ny", "float"), ("nz", "float")]
        params += self.time_params
        with m.function(
            "_gn_gabor3d_cell_sum",
            self.sum_type,
            params,
            doc="un-normalised sum over one 3D cell's impulses"
            + (
                " (surface: frequencies projected on the tangent plane of the unit normal n)"
                if surface
                else ""
            ),
        ) as f:
            seed, fx, fy, fz = f.params[:4]
            time = f.params[len(f.params) - len(self.time_params) :]
            state = f.let("state", seed)
            total = f.let("total", self.zero())
            count = f.let("count", m.lookup("_gn_poisson_count")(self.draw_float(f, state)))
            with f.for_("j", 0, count):
                dx = f.let("dx", fx - self.draw_at(state, 1), precise=True)
                dy = f.let("dy", fy - self.draw_at(state, 2), precise=True)
                dz = f.let("dz", fz - self.draw_at(state, 3), precise=True)
                if self.periodic:
                    f.assign(dx, dx * c["scale_x"])
                    f.assign(dy, dy * c["scale_y"])
                d2 = f.let("d2", dx * dx + dy * dy + dz * dz, precise=True)
                with f.if_(d2 < c["radius2"]):
                    weight = f.let("weight", 2.0 * self.draw_at(state, 4) - 1.0)
                    region = f.let("region", m.lookup("_gn_region_choose")(self.draw_at(state, 5)))
                    magnitude = f.let(
                        "magnitude",
                        m.lookup("_gn_region_magnitude")(region, self.draw_at(state, 6)),
                    )
                    u_theta = f.let("u_theta", self.draw_at(state, 7))
                    sin_phi = f.let(
                        "sin_phi", m.lookup("_gn_region_sin_phi")(region, self.draw_at(state, 8))
                    )
                    cos_phi = f.let(
                        "cos_phi", builtin("sqrt", builtin("max", 0.0, 1.0 - sin_phi * sin_phi))
                    )
                    wave_x = f.let(
                        "wave_x", magnitude * cos_phi * m.lookup("_gn_region_cos")(region, u_theta)
                    )
                    wave_y = f.let(
                        "wave_y", magnitude * cos_phi * m.lookup("_gn_region_sin")(region, u_theta)
                    )
                    wave_z = f.let("wave_z", magnitude * sin_phi)
                    if surface:
                        self.project(f, (wave_x, wave_y, wave_z), f.params[4:7])
                    phase = wave_x * dx + wave_y * dy + wave_z * dz
                    f.assign(total, total + self.impulse_term(f, weight, d2, phase, state, time))
                self.jump(f, state, 8)
            f.ret(total)
        params = [
            ("cell_x", "int"),
            ("cell_y", "int"),
            ("cell_z", "int"),
            ("frac_x", "float"),
            ("frac_y", "float"),
            ("frac_z", "float"),
        ]
        if surface:
            params += [("nx", "float"), ("ny", "float"), ("nz", "float")]
        params += self.time_params
        with m.function(
            "_gn_gabor3d_cell",
            self.sum_type,
            params,
            doc="n at the point cell + frac (cell units, frac in [0, 1))",
        ) as f:
            cx, cy, cz, frac_x, frac_y, frac_z = f.params[:6]
            normal = f.params[6:9] if surface else ()
            time = f.params[len(f.params) - len(self.time_params) :]
            total = f.let("total", self.zero())
            with f.for_("oz", -c["r"], c["r"], inclusive=True) as oz:
                gap_z = f.let("gap_z", m.lookup("_gn_axis_gap")(frac_z, oz))
                reach_z = f.let("reach_z", c["cull2"] - gap_z * gap_z)
                low_y = f.let("low_y", m.lookup("_gn_cell_range_lo")(frac_y, reach_z))
                high_y = f.let("high_y", m.lookup("_gn_cell_range_hi")(frac_y, reach_z))
                fz = f.let("fz", frac_z - cast("float", oz), precise=True)
                with f.for_("oy", low_y, high_y, inclusive=True) as oy:
                    gap_y = f.let("gap_y", m.lookup("_gn_axis_gap")(frac_y, oy))
                    rest = f.let("rest", reach_z - gap_y * gap_y)
                    low = f.let("low", m.lookup("_gn_cell_range_lo")(frac_x, rest))
                    high = f.let("high", m.lookup("_gn_cell_range_hi")(frac_x, rest))
                    fy = f.let("fy", frac_y - cast("float", oy), precise=True)
                    with f.for_("ox", low, high, inclusive=True) as ox:
                        fx = f.let("fx", frac_x - cast("float", ox), precise=True)
                        cell_seed = m.lookup("_gn_cell_seed3")(cx + ox, cy + oy, cz + oz)
                        term = m.lookup("_gn_gabor3d_cell_sum")(
                            cell_seed, fx, fy, fz, *normal, *time
                        )
                        f.assign(total, total + term)
            f.ret(total * c["inv_sigma"])

    def project(
        self, f: FunctionBuilder, wave: tuple[Var, Var, Var], normal: tuple[Var, ...]
    ) -> None:
        """Surface noise: f -> |f| normalise(f - <f, n> n), zero when f is parallel to n
        (lib/surface.glsl, _gn_project_frequency)."""
        wx, wy, wz = wave
        nx, ny, nz = normal
        along = f.let("along", wx * nx + wy * ny + wz * nz)
        tx = f.let("tx", wx - along * nx)
        ty = f.let("ty", wy - along * ny)
        tz = f.let("tz", wz - along * nz)
        tangent = f.let("tangent", builtin("sqrt", tx * tx + ty * ty + tz * tz))
        magnitude = f.let("wave_length", builtin("sqrt", wx * wx + wy * wy + wz * wz))
        parallel = (tangent <= magnitude * 1.0e-7).or_(tangent.eq(0.0))
        ratio = f.let("ratio", select(parallel, 0.0, magnitude / builtin("max", tangent, 1e-30)))
        f.assign(wx, tx * ratio)
        f.assign(wy, ty * ratio)
        f.assign(wz, tz * ratio)

    # ---- colour (lib/colormap_lookup.glsl)

    def colormap(self) -> None:
        m = self.module
        with m.function(
            "gn_display_unit",
            "float",
            [("n", "float")],
            public=True,
            doc="clamp(0.5 + n / 6, 0, 1) (phasor: 0.5 + n / 2); NaN -> 0",
        ) as f:
            (n,) = f.params
            width = 6.0 if self.profile is None else 2.0  # phasor values are in [-1, 1]
            f.ret(select(builtin("isnan", n), 0.0, builtin("clamp", 0.5 + n / width, 0.0, 1.0)))
        r, g, b, position = self.stops
        size = self.stop_count
        with m.function(
            "gn_colormap",
            "color",
            [("unit", "float")],
            public=True,
            doc="the spec's colour at unit in [0, 1] (sRGB-encoded values)",
        ) as f:
            (u,) = f.params
            low = f.let("low", 0, "int")
            high = f.let("high", size)
            with f.while_(low < high):
                middle = f.let("middle", (low + high) / 2)
                with f.if_(position[middle] <= u):
                    f.assign(low, middle + 1)
                with f.else_():
                    f.assign(high, middle)
            last = size - 1
            a = f.let("a", builtin("clamp", low - 1, 0, last))
            b_index = f.let("b", builtin("clamp", low, 0, last))
            span = f.let("span", position[b_index] - position[a])
            t = f.let(
                "t",
                select(
                    span > 0.0,
                    builtin("clamp", (u - position[a]) / builtin("max", span, 1e-30), 0.0, 1.0),
                    0.0,
                ),
            )
            f.ret(
                Construct(
                    "color",
                    tuple(
                        channel[a] + t * (channel[b_index] - channel[a]) for channel in (r, g, b)
                    ),
                )
            )

    # ---- phasor outputs (lib/phasor.glsl)

    def phasor(self) -> None:
        if self.profile is None:
            return
        with self.module.function(
            "_gn_phasor_value",
            "float",
            [("z", "vec2")],
            doc=f"the {self.profile} profile of arg z in [-1, 1] (z = Z / sigma)",
        ) as f:
            (z,) = f.params
            re, im = z[0], z[1]
            at_zero = re.eq(0.0).and_(im.eq(0.0))
            if self.profile == "sine":
                modulus = f.let("modulus", builtin("sqrt", re * re + im * im))
                f.ret(
                    select(
                        modulus > 0.0,
                        builtin("clamp", im / builtin("max", modulus, 1e-30), -1.0, 1.0),
                        0.0,
                    )
                )
            elif self.profile == "square":
                f.ret(select(im >= 0.0, 1.0, -1.0))
            elif self.profile == "triangle":
                angle = f.let(
                    "angle", select(at_zero, 0.0, builtin("atan2", im, builtin("abs", re)))
                )
                f.ret(builtin("clamp", angle * (2.0 / math.pi), -1.0, 1.0))
            else:  # sawtooth
                angle = f.let("angle", select(at_zero, 0.0, builtin("atan2", im, re)))
                f.ret(builtin("clamp", angle * (1.0 / math.pi), -1.0, 1.0))

    # ---- public functions (shaders/export/noise*.glsl, split.glsl)

    def split(self, f: FunctionBuilder, p: Expr, axis: int) -> tuple[Var, Var]:
        """The point form's float32 split of one coordinate into (cell, frac)."""
        c = self.c
        name = "xyz"[axis]
        if self.periodic and axis < 2:
            period = c[f"period_{name}"]
            reduced = f.let(f"reduced_{name}", p - period * builtin("floor", p / period))
            scaled = f.let(f"scaled_{name}", reduced * c[f"inv_pcell_{name}"])
        else:
            scaled = f.let(f"scaled_{name}", p * c["inv_cell_size"])
        base = f.let(f"base_{name}", builtin("floor", scaled))
        frac = f.let(f"frac_{name}", scaled - base)
        cell = f.let(f"cell_{name}", cast("int", base))
        with f.if_(frac >= 1.0):
            f.assign(cell, cell + 1)
            f.assign(frac, 0.0)
        return cell, frac

    def wrapped(self, f: FunctionBuilder, cell: Expr, axis: int) -> Expr:
        if not self.periodic or axis == 2:
            return cell
        name = "xy"[axis]
        return f.let(
            f"wrapped_{name}",
            self.module.lookup("_gn_wrap_cell")(cell, self.c[f"k_{name}"])
            + self.c[f"shift_{name}"],
        )

    def public(self) -> None:
        m, c = self.module, self.c
        dims = self.params.dims
        surface = self.params.surface
        vector, ivector = ("vec2", "ivec2") if dims == 2 else ("vec3", "ivec3")
        normal_param = [("surface_normal", "vec3")] if surface else []
        atlas_param = self.atlas_params  # 2D with an image field: the field atlas, last
        core = m.lookup("_gn_gabor2d_cell" if dims == 2 else "_gn_gabor3d_cell")

        def atlas_args(f: FunctionBuilder) -> list[Expr]:
            return list(f.params[len(f.params) - len(atlas_param) :])

        def normal_args(f: FunctionBuilder) -> list[Expr]:
            if not surface:
                return []
            n = f.params[-1]
            length = f.let(
                "normal_length", builtin("sqrt", n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
            )
            return [n[i] / length for i in range(3)]

        with m.function(
            "gn_noise_cell",
            "float",
            [("cell", ivector), ("frac", vector), *normal_param, *atlas_param],
            overload="gn_noise",
            public=True,
            doc="n at (cell + frac) * cell side, frac in [0, 1): exact at any distance",
        ) as f:
            cell, frac = f.params[:2]
            cells = [self.wrapped(f, cell[i], i) for i in range(dims)]
            total = core(
                *cells,
                *(frac[i] for i in range(dims)),
                *normal_args(f),
                *self.still_time(),
                *atlas_args(f),
            )
            if self.profile is not None:
                total = m.lookup("_gn_phasor_value")(total)
            f.ret(total)
        cell_form = m.lookup("gn_noise_cell")
        with m.function(
            "gn_noise",
            "float",
            [("p", vector), *normal_param, *atlas_param],
            public=True,
            doc="n at p (noise units), split in float32",
        ) as f:
            p = f.params[0]
            pieces = [self.split(f, p[i], i) for i in range(dims)]
            args: list[Expr] = [
                Construct(ivector, tuple(cell for cell, _ in pieces)),
                Construct(vector, tuple(frac for _, frac in pieces)),
            ]
            f.ret(cell_form(*args, *f.params[1:]))
        point_form = m.lookup("gn_noise")
        display, colormap = m.lookup("gn_display_unit"), m.lookup("gn_colormap")
        with m.function(
            "gn_noise_colormap_cell",
            "color",
            [("cell", ivector), ("frac", vector), *normal_param, *atlas_param],
            overload="gn_noise_colormap",
            public=True,
            doc="the spec's colour of n (sRGB-encoded, [0, 1])",
        ) as f:
            f.ret(colormap(display(cell_form(*f.params))))
        with m.function(
            "gn_noise_colormap",
            "color",
            [("p", vector), *normal_param, *atlas_param],
            public=True,
            doc="the spec's colour of n at p",
        ) as f:
            f.ret(colormap(display(point_form(*f.params))))
        with m.function(
            "gn_noise_plane",
            "float",
            [("cell", "ivec2"), ("frac", "vec2"), *atlas_param],
            public=True,
            doc="n on the view plane" + (" z = view.z" if dims == 3 else ""),
        ) as f:
            cell, frac = f.params[:2]
            if dims == 2:
                f.ret(cell_form(cell, frac, *atlas_args(f)))
            else:
                extra: list[Expr] = (
                    [
                        Construct(
                            "vec3",
                            (literal(0.0, "float"), literal(0.0, "float"), literal(1.0, "float")),
                        )
                    ]
                    if surface
                    else []
                )
                f.ret(
                    cell_form(
                        Construct("ivec3", (cell[0], cell[1], c["depth_cell"])),
                        Construct("vec3", (frac[0], frac[1], c["depth_frac"])),
                        *extra,
                    )
                )

    def drift_cell(
        self, f: FunctionBuilder, cells: list[Expr], fracs: list[Expr], t: Expr
    ) -> tuple[list[Expr], list[Expr]]:
        """(cells, fracs) of x and y moved by ``-drift t`` in cell units; unchanged without a
        drift. The shift ``D t`` (``D = drift / side``) is split exactly: ``t`` into whole
        seconds ``4096 a + b`` and a fraction, ``D`` into pieces of 12 significant bits, so
        each product ``D_piece b``, ``D_piece a`` is exact in float32 and its whole cells are
        taken out before anything is rounded: the shift is exact to ~1e-7 cells for
        |t| < 2^24 s and |D t| < 2^24 cells (export/animated.glsl's ``_gn_export_drift``
        rounds ``drift t / side`` to float32 instead)."""
        c = self.c
        assert self.motion is not None
        cells, fracs = list(cells), list(fracs)
        if self.motion.drift == (0.0, 0.0):
            return cells, fracs
        elapsed = self.elapsed(f, t)
        seconds = f.let("seconds", builtin("floor", elapsed), precise=True)
        fraction = f.let("fraction", elapsed - seconds, precise=True)
        blocks = f.let("blocks", builtin("floor", seconds * (1.0 / 4096.0)), precise=True)
        rest = f.let("rest", seconds - blocks * 4096.0, precise=True)
        for axis, name in enumerate("xy"):
            if self.motion.drift[axis] == 0.0:
                continue
            whole: Expr = literal(0.0, "float")
            part: Expr = literal(0.0, "float")
            for piece in ("hi", "mid"):
                rate = c[f"drift_cells_{piece}_{name}"]
                for label, product in (("rest", rate * rest), ("blocks", rate * blocks * 4096.0)):
                    exact = f.let(f"shift_{piece}_{label}_{name}", product, precise=True)
                    floor_value = f.let(
                        f"shift_{piece}_{label}_whole_{name}", builtin("floor", exact)
                    )
                    whole = whole + floor_value
                    part = part + (exact - floor_value)
            part = (
                part
                + c[f"drift_cells_lo_{name}"] * seconds
                + c[f"drift_cells_{name}"] * fraction
            )
            shift_whole = f.let(f"shift_whole_{name}", whole, precise=True)
            shift_part = f.let(f"shift_part_{name}", part, precise=True)
            moved = f.let(f"moved_{name}", fracs[axis] - shift_part)
            moved_whole = f.let(f"whole_{name}", builtin("floor", moved))
            moved_frac = f.let(f"moved_frac_{name}", moved - moved_whole)
            with f.if_(moved_frac >= 1.0):  # a tiny negative rounds to 1.0
                f.assign(moved_whole, moved_whole + 1.0)
                f.assign(moved_frac, 0.0)
            cells[axis] = f.let(
                f"moved_cell_{name}",
                cells[axis] - cast("int", shift_whole) + cast("int", moved_whole),
            )
            fracs[axis] = moved_frac
        return cells, fracs

    def timed_public(self) -> None:
        """The time forms of an animated spec: the still forms with a last argument ``t``
        (seconds), unique names ``gn_*_t`` (overloads where the language has them)."""
        if self.motion is None:
            return
        m, c = self.module, self.c
        dims = self.params.dims
        surface = self.params.surface
        vector, ivector = ("vec2", "ivec2") if dims == 2 else ("vec3", "ivec3")
        normal_param = [("surface_normal", "vec3")] if surface else []
        time_param = [("t", "float")]
        atlas_param = self.atlas_params  # after t (2D with an image field)

        def atlas_args(f: FunctionBuilder) -> list[Expr]:
            return list(f.params[len(f.params) - len(atlas_param) :])

        def time_arg(f: FunctionBuilder) -> Var:
            return f.params[len(f.params) - 1 - len(atlas_param)]

        core = m.lookup("_gn_gabor2d_cell" if dims == 2 else "_gn_gabor3d_cell")
        display, colormap = m.lookup("gn_display_unit"), m.lookup("gn_colormap")

        def evaluate(
            f: FunctionBuilder, cells: Sequence[Expr], fracs: Sequence[Expr], t: Expr
        ) -> Expr:
            wrapped = [self.wrapped(f, cells[i], i) for i in range(dims)]
            normal: list[Expr] = []
            if surface:
                n = f.params[-2]  # (3D: no atlas)
                length = f.let(
                    "normal_length", builtin("sqrt", n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
                )
                normal = [n[i] / length for i in range(3)]
            total: Expr = core(
                *wrapped, *fracs, *normal, *self.time_values(f, t), *atlas_args(f)
            )
            if self.profile is not None:
                total = m.lookup("_gn_phasor_value")(total)
            return total

        with m.function(
            "gn_noise_cell_t",
            "float",
            [("cell", ivector), ("frac", vector), *normal_param, *time_param, *atlas_param],
            overload="gn_noise",
            public=True,
            doc="n at (cell + frac) * cell side and time t (seconds): exact at any distance",
        ) as f:
            cell, frac = f.params[:2]
            t = time_arg(f)
            cells, fracs = self.drift_cell(
                f, [cell[i] for i in range(dims)], [frac[i] for i in range(dims)], t
            )
            f.ret(evaluate(f, cells, fracs, t))
        cell_form = m.lookup("gn_noise_cell_t")
        with m.function(
            "gn_noise_t",
            "float",
            [("p", vector), *normal_param, *time_param, *atlas_param],
            overload="gn_noise",
            public=True,
            doc="n at p (noise units) and time t (seconds): p split in float32, then moved "
            "by -drift t in cells (exact)",
        ) as f:
            p = f.params[0]
            t = time_arg(f)
            pieces = [self.split(f, p[i], i) for i in range(dims)]
            cells, fracs = self.drift_cell(
                f, [cell for cell, _ in pieces], [frac for _, frac in pieces], t
            )
            f.ret(evaluate(f, cells, fracs, t))
        point_form = m.lookup("gn_noise_t")
        with m.function(
            "gn_noise_colormap_cell_t",
            "color",
            [("cell", ivector), ("frac", vector), *normal_param, *time_param, *atlas_param],
            overload="gn_noise_colormap",
            public=True,
            doc="the spec's colour of n at time t (sRGB-encoded, [0, 1])",
        ) as f:
            f.ret(colormap(display(cell_form(*f.params))))
        with m.function(
            "gn_noise_colormap_t",
            "color",
            [("p", vector), *normal_param, *time_param, *atlas_param],
            overload="gn_noise_colormap",
            public=True,
            doc="the spec's colour of n at p and time t",
        ) as f:
            f.ret(colormap(display(point_form(*f.params))))
        with m.function(
            "gn_noise_plane_t",
            "float",
            [("cell", "ivec2"), ("frac", "vec2"), *time_param, *atlas_param],
            overload="gn_noise_plane",
            public=True,
            doc="n on the view plane" + (" z = view.z" if dims == 3 else "") + " at time t",
        ) as f:
            cell, frac, t = f.params[:3]
            if dims == 2:
                f.ret(cell_form(cell, frac, t, *atlas_args(f)))
            else:
                extra: list[Expr] = (
                    [
                        Construct(
                            "vec3",
                            (literal(0.0, "float"), literal(0.0, "float"), literal(1.0, "float")),
                        )
                    ]
                    if surface
                    else []
                )
                f.ret(
                    cell_form(
                        Construct("ivec3", (cell[0], cell[1], c["depth_cell"])),
                        Construct("vec3", (frac[0], frac[1], c["depth_frac"])),
                        *extra,
                        t,
                    )
                )

    def build(self) -> Module:
        self.constants()
        self.tables()
        self.hash()
        self.time_phase()
        self.sampling()
        self.kernel()
        self.fields()
        self.band_oscillation()
        if self.params.dims == 2:
            self.gabor2d()
        else:
            self.gabor3d()
        self.colormap()
        self.phasor()
        self.public()
        self.timed_public()
        return self.module


def noise_module(spec: NoiseSpec, params: NoiseParams) -> Module:
    """The IR of a spec's exported noise, baked (see the module notes).

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.

    Returns
    -------
    Module

    Raises
    ------
    ValueError
        For a view too far out for 32-bit cell indices (naming the field).
    """
    if not math.isfinite(params.sigma) or params.sigma <= 0:
        raise ValueError(f"sigma: {params.sigma} must be positive and finite")
    return _Noise(spec, params).build()
