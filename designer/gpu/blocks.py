"""Byte layouts of the shader library's uniform blocks and pixel tables (no OpenGL needed).

The uniform blocks are data: a :class:`UniformBlock` lists its members (name, GLSL type,
array length) as ``shaders/lib/*.glsl`` declares them, and one std140 packer
(:meth:`UniformBlock.pack`, :func:`std140_layout`) turns member values into the bytes the
renderer uploads. :func:`poisson_members` and :func:`regions_members` give the members'
values for a :class:`designer.params.NoiseParams`, by name; the renderer packs them
(:func:`poisson_block`, :func:`regions_block`), the exporter bakes them into constants
(:mod:`designer.export`). So the packing is testable without a context, and both read the
same values.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..animation import time_uniform
from ..params import (
    CELLS_PER_RADIUS,
    MAX_POISSON_TABLE,
    NoiseParams,
    PixelFilter,
    split_axis,
    split_coordinates,
)
from ..prng import pcg

__all__ = [
    "FIELDS_BLOCK",
    "FIELD_ATLAS_WIDTH",
    "MAX_REGIONS",
    "POISSON_BLOCK",
    "POISSON_BLOCK_BYTES",
    "POISSON_GUIDE",
    "REGIONS_BLOCK",
    "REGIONS_BLOCK_BYTES",
    "BlockMember",
    "MemberLayout",
    "UniformBlock",
    "animation_switches",
    "animation_uniforms",
    "axis_table",
    "cell_pixel_terms",
    "field_atlas",
    "field_images",
    "fields_block",
    "fields_members",
    "filter_uniforms",
    "pixel_table",
    "poisson_block",
    "poisson_members",
    "program_switches",
    "regions_block",
    "regions_members",
    "scalar_uniforms",
    "std140_layout",
]


# --------------------------------------------------------------------------------------------
# std140


_COMPONENT_TYPES: dict[str, tuple[str, int]] = {}
"""GLSL scalar or vector type -> (component dtype, component count)."""
for _prefix, _dtype in (("", "float32"), ("i", "int32"), ("u", "uint32"), ("b", "uint32")):
    _scalar = {"": "float", "i": "int", "u": "uint", "b": "bool"}[_prefix]
    _COMPONENT_TYPES[_scalar] = (_dtype, 1)
    for _size in (2, 3, 4):
        _COMPONENT_TYPES[f"{_prefix}vec{_size}"] = (_dtype, _size)


@dataclass(frozen=True)
class BlockMember:
    """One member of a uniform block, as the GLSL declaration spells it.

    Attributes
    ----------
    name : str
        The GLSL name, e.g. ``"_gn_poisson_cdf"``.
    glsl_type : str
        A scalar or vector type: ``float``, ``int``, ``uint``, ``bool``, ``vecN``,
        ``ivecN``, ``uvecN`` or ``bvecN`` (N = 2, 3, 4).
    length : int or None
        Array length; None for a member that is not an array.
    """

    name: str
    glsl_type: str
    length: int | None = None

    def __post_init__(self) -> None:
        if self.glsl_type not in _COMPONENT_TYPES:
            allowed = ", ".join(sorted(_COMPONENT_TYPES))
            raise ValueError(f"{self.name}: GLSL type {self.glsl_type!r}; allowed: {allowed}")
        if self.length is not None and self.length < 1:
            raise ValueError(f"{self.name}: array length {self.length}; allowed: >= 1")

    @property
    def dtype(self) -> np.dtype:
        """The component type as numpy stores it (bool as a uint32 0 or 1)."""
        return np.dtype(_COMPONENT_TYPES[self.glsl_type][0])

    @property
    def components(self) -> int:
        """Components per item: 1 for a scalar, N for a vecN."""
        return _COMPONENT_TYPES[self.glsl_type][1]

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of the member's value: ``()``, ``(N,)``, ``(L,)`` or ``(L, N)``."""
        item = (self.components,) if self.components > 1 else ()
        return item if self.length is None else (self.length, *item)


@dataclass(frozen=True)
class MemberLayout:
    """Where std140 puts a member in the block's bytes.

    Attributes
    ----------
    offset : int
        Byte offset of the member (of its first item, for an array).
    stride : int
        Bytes from one array item to the next (std140: the item's size rounded up to 16);
        for a member that is not an array, its size.
    size : int
        Bytes the member spans, ``stride * length`` for an array (padding included).
    """

    offset: int
    stride: int
    size: int


def _round_up(value: int, alignment: int) -> int:
    return -(-value // alignment) * alignment


def std140_layout(members: tuple[BlockMember, ...]) -> tuple[tuple[MemberLayout, ...], int]:
    """Member offsets and the block size under the std140 rules (OpenGL 4.6, 7.6.2.2).

    A scalar is aligned to 4 bytes, a two-component vector to 8, a three- or four-component
    vector to 16 (a ``vec3`` takes 12 bytes, so a following scalar may fill its last 4).
    Array items are aligned and strided to 16 bytes whatever their type (``float a[4]``
    takes 64 bytes), and the member after an array starts at 16-byte alignment. The block's
    size is rounded up to 16.

    Parameters
    ----------
    members : tuple of BlockMember
        In declaration order.

    Returns
    -------
    layouts : tuple of MemberLayout
        One per member, in order.
    size : int
        The block's size, bytes.
    """
    layouts: list[MemberLayout] = []
    offset = 0
    for member in members:
        size = 4 * member.components
        alignment = 4 if member.components == 1 else 8 if member.components == 2 else 16
        if member.length is not None:
            alignment = _round_up(alignment, 16)
            stride = _round_up(size, 16)
            offset = _round_up(offset, alignment)
            layouts.append(MemberLayout(offset, stride, stride * member.length))
            offset += stride * member.length
        else:
            offset = _round_up(offset, alignment)
            layouts.append(MemberLayout(offset, size, size))
            offset += size
    return tuple(layouts), _round_up(offset, 16)


@dataclass(frozen=True)
class UniformBlock:
    """A uniform block of the shader library as data, with its std140 packer.

    Attributes
    ----------
    name : str
        The GLSL block name, e.g. ``"GnPoisson"``.
    source : str
        The library file that declares it (shaders root-relative), e.g.
        ``"lib/poisson.glsl"``; a test checks the declaration against :attr:`members`.
    members : tuple of BlockMember
        In declaration order.
    """

    name: str
    source: str
    members: tuple[BlockMember, ...]

    @property
    def layout(self) -> dict[str, MemberLayout]:
        """Each member's std140 place, by name."""
        layouts, _ = std140_layout(self.members)
        return {member.name: place for member, place in zip(self.members, layouts, strict=True)}

    @property
    def size(self) -> int:
        """The block's size in bytes (std140)."""
        return std140_layout(self.members)[1]

    def member(self, name: str) -> BlockMember:
        """The member called ``name``.

        Raises
        ------
        KeyError
            If the block has no such member.
        """
        for member in self.members:
            if member.name == name:
                return member
        raise KeyError(f"uniform block {self.name} has no member {name!r}")

    def _view(self, buffer: NDArray[np.uint8], member: BlockMember) -> NDArray[np.generic]:
        """A strided numpy view of ``member`` in the block's bytes (shape ``member.shape``)."""
        place = self.layout[member.name]
        strides: tuple[int, ...] = (member.dtype.itemsize,) if member.components > 1 else ()
        if member.length is not None:
            strides = (place.stride, *strides)
        return np.ndarray(
            member.shape, dtype=member.dtype, buffer=buffer, offset=place.offset, strides=strides
        )

    def pack(self, values: Mapping[str, ArrayLike]) -> bytes:
        """The block's std140 bytes from a value per member.

        Parameters
        ----------
        values : mapping of str to array_like
            Every member's value by name, of the member's :attr:`BlockMember.shape` (a
            ``vec4 a[16]`` takes shape (16, 4)); cast to the member's component type. Padding
            bytes are zero.

        Returns
        -------
        data : bytes
            :attr:`size` bytes.

        Raises
        ------
        ValueError
            For a missing or unknown member, or a value of the wrong shape.
        """
        unknown = sorted(set(values) - {member.name for member in self.members})
        if unknown:
            raise ValueError(f"uniform block {self.name}: no member {', '.join(unknown)}")
        buffer = np.zeros(self.size, dtype=np.uint8)
        for member in self.members:
            if member.name not in values:
                raise ValueError(f"uniform block {self.name}: no value for {member.name}")
            value = np.asarray(values[member.name])
            if value.shape != member.shape:
                raise ValueError(
                    f"uniform block {self.name}: {member.name} has shape {value.shape}; "
                    f"expected {member.shape} ({member.glsl_type}"
                    + (f"[{member.length}])" if member.length is not None else ")")
                )
            self._view(buffer, member)[...] = value.astype(member.dtype, casting="unsafe")
        return buffer.tobytes()

    def unpack(self, data: bytes) -> dict[str, NDArray[np.generic]]:
        """The member values of std140 bytes (the inverse of :meth:`pack`).

        Parameters
        ----------
        data : bytes
            :attr:`size` bytes.

        Returns
        -------
        values : dict of str to ndarray
            Each member's value by name, of the member's :attr:`BlockMember.shape`.
        """
        if len(data) != self.size:
            raise ValueError(f"uniform block {self.name}: {len(data)} bytes; expected {self.size}")
        buffer = np.frombuffer(data, dtype=np.uint8)
        return {member.name: self._view(buffer, member).copy() for member in self.members}


# --------------------------------------------------------------------------------------------
# The library's blocks


MAX_REGIONS = 16
"""Regions the ``GnRegions`` block holds (``GN_MAX_REGIONS``; the spec allows 1 to 16)."""

POISSON_GUIDE = 64
"""Entries of the Poisson guide table (``GN_POISSON_GUIDE`` in ``lib/poisson.glsl``)."""

POISSON_BLOCK = UniformBlock(
    "GnPoisson",
    "lib/poisson.glsl",
    (
        BlockMember("_gn_poisson_info", "ivec4"),
        BlockMember("_gn_poisson_cdf", "float", MAX_POISSON_TABLE),
        BlockMember("_gn_poisson_guide", "ivec4", POISSON_GUIDE // 4),
    ),
)
"""``GnPoisson`` (``lib/poisson.glsl``): ``ivec4 info`` (x = table size K),
``float cdf[GN_MAX_POISSON]`` (std140 array stride 16 bytes), ``ivec4 guide[16]``."""

REGIONS_BLOCK = UniformBlock(
    "GnRegions",
    "lib/regions.glsl",
    (
        BlockMember("_gn_region_info", "ivec4"),
        BlockMember("_gn_region_cumulative", "vec4", MAX_REGIONS // 4),
        BlockMember("_gn_region_frequency", "vec4", MAX_REGIONS),
        BlockMember("_gn_region_direction", "vec4", MAX_REGIONS),
    ),
)
"""``GnRegions`` (``lib/regions.glsl``): ``ivec4 info`` (x = region count),
``vec4 cumulative[4]``, ``vec4 frequency[16]``, ``vec4 direction[16]``."""

MAX_FIELDS = 2 + MAX_REGIONS
"""Fields the ``GnFields`` block describes: rotation, frequency scale, one mask per region."""

FIELDS_BLOCK = UniformBlock(
    "GnFields",
    "lib/fields.glsl",
    (
        BlockMember("_gn_field_info", "ivec4", MAX_FIELDS),
        BlockMember("_gn_field_ramp", "vec4", MAX_FIELDS),
        BlockMember("_gn_field_shape", "vec4", MAX_FIELDS),
        BlockMember("_gn_field_extent", "ivec4", MAX_FIELDS),
        BlockMember("_gn_field_step", "vec4", MAX_FIELDS),
        BlockMember("_gn_field_cell_factor", "ivec4", 2 * MAX_FIELDS),
        BlockMember("_gn_field_cell_scale", "vec4", 2 * MAX_FIELDS),
        BlockMember("_gn_variation_info", "vec4"),
        BlockMember("_gn_variation_weight", "vec4", MAX_REGIONS // 4),
    ),
)
"""``GnFields`` (``lib/fields.glsl``): per field ``ivec4 info`` (kind, wrap, atlas offset,
width), ``vec4 ramp``, ``vec4 shape``, ``ivec4 extent``, ``vec4 step``; per field and axis
``ivec4 cell_factor``, ``vec4 cell_scale`` (:func:`cell_pixel_terms`); ``vec4 variation_info``,
``vec4 weight[4]``."""

FIELD_ATLAS_WIDTH = 4096
"""Texels per row of the RG32F field atlas (``GN_FIELD_ATLAS_WIDTH``)."""

_FIELD_KINDS = {"constant": 1, "linear": 2, "radial": 3, "vortex": 4, "image": 5}

POISSON_BLOCK_BYTES = POISSON_BLOCK.size
"""Size of the ``GnPoisson`` block, bytes (``16 + 16 * MAX_POISSON_TABLE + 4 * POISSON_GUIDE``)."""

REGIONS_BLOCK_BYTES = REGIONS_BLOCK.size
"""Size of the ``GnRegions`` block, bytes (``16 + 4 * MAX_REGIONS + 2 * 16 * MAX_REGIONS``)."""

_POISSON_PADDING = 2.0  # > any unit draw


def poisson_members(params: NoiseParams) -> dict[str, NDArray[np.generic]]:
    """The ``GnPoisson`` block's member values (:data:`POISSON_BLOCK`), by name.

    ``_gn_poisson_info`` = ``(K, 0, 0, 0)`` with K the table size; ``_gn_poisson_cdf``
    (shape (``MAX_POISSON_TABLE``,), float32) the CDF table padded with 2.0;
    ``_gn_poisson_guide`` (shape (16, 4), int32) ``guide[m] = #{j : cdf[j] <= m /
    POISSON_GUIDE}`` (where the count search starts), 4 per ivec4.

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    values : dict of str to ndarray
    """
    table = params.poisson_cdf
    size = len(table)
    if not 1 <= size <= MAX_POISSON_TABLE:
        raise ValueError(f"poisson_cdf: {size} entries; allowed: 1 to {MAX_POISSON_TABLE}")
    cdf = np.full(MAX_POISSON_TABLE, _POISSON_PADDING, dtype=np.float32)
    cdf[:size] = table
    levels = np.arange(POISSON_GUIDE, dtype=np.float32) / np.float32(POISSON_GUIDE)
    guide = np.searchsorted(table, levels, side="right").astype(np.int32)
    return {
        "_gn_poisson_info": np.array([size, 0, 0, 0], dtype=np.int32),
        "_gn_poisson_cdf": cdf,
        "_gn_poisson_guide": guide.reshape(-1, 4),
    }


def poisson_block(params: NoiseParams) -> bytes:
    """The ``GnPoisson`` block's std140 bytes (:data:`POISSON_BLOCK_BYTES` bytes).

    Layout: ``ivec4 info`` (x = table size K), ``float cdf[GN_MAX_POISSON]`` with the std140
    array stride of 16 bytes, padded with 2.0, then ``ivec4 guide[POISSON_GUIDE / 4]``
    (:func:`poisson_members`).

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    data : bytes
    """
    return POISSON_BLOCK.pack(poisson_members(params))


def regions_members(params: NoiseParams) -> dict[str, NDArray[np.generic]]:
    """The ``GnRegions`` block's member values (:data:`REGIONS_BLOCK`), by name.

    ``_gn_region_info`` = ``(count, 0, 0, 0)``; ``_gn_region_cumulative`` (shape (4, 4)) the
    16 cumulative weights, 4 per vec4, unused entries 2.0; ``_gn_region_frequency`` (shape
    (16, 4)) = ``(Fc_min^2, Fc span^2, theta_min, theta span)`` with the angles in turns
    (radians / 2 pi); ``_gn_region_direction`` (shape (16, 4)) = ``(cos theta_min,
    sin theta_min, sin phi_min, sin phi span)``; frequencies in cycles per cell, unused rows 0,
    all float32.

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    values : dict of str to ndarray
    """
    table = params.regions
    count = len(table.cumulative)
    if not 1 <= count <= MAX_REGIONS:
        raise ValueError(f"regions: {count} regions; allowed: 1 to {MAX_REGIONS}")
    cumulative = np.full(MAX_REGIONS, 2.0, dtype=np.float32)
    cumulative[:count] = table.cumulative
    frequency = np.zeros((MAX_REGIONS, 4), dtype=np.float32)
    turn = 2.0 * math.pi
    frequency[:count] = np.stack(
        [table.fc2_min, table.fc2_span, table.theta_min / turn, table.theta_span / turn], axis=1
    )
    direction = np.zeros((MAX_REGIONS, 4), dtype=np.float32)
    direction[:count] = np.stack(
        [np.cos(table.theta_min), np.sin(table.theta_min), table.sin_phi_min, table.sin_phi_span],
        axis=1,
    )
    return {
        "_gn_region_info": np.array([count, 0, 0, 0], dtype=np.int32),
        "_gn_region_cumulative": cumulative.reshape(-1, 4),
        "_gn_region_frequency": frequency,
        "_gn_region_direction": direction,
    }


def regions_block(params: NoiseParams) -> bytes:
    """The ``GnRegions`` block's std140 bytes (:data:`REGIONS_BLOCK_BYTES` bytes).

    Layout: ``ivec4 info`` (x = region count), ``vec4 cumulative[4]`` (16 cumulative weights,
    4 per vec4, last used entry 2.0), ``vec4 frequency[16]`` and ``vec4 direction[16]``
    (:func:`regions_members`).

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    data : bytes
    """
    return REGIONS_BLOCK.pack(regions_members(params))


def field_images(params: NoiseParams) -> list[tuple[int, NDArray[np.float32]]]:
    """The image fields' texels, in the atlas's order.

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    list of (int, ndarray of float32, shape (H, W, 2))
        Field index (0 rotation, 1 frequency scale, ``2 + j`` the mask of region ``j``) and
        its RG texels, in block order; empty without image fields.
    """
    variation = params.variation
    if variation is None:
        return []
    samplers = [variation.rotation, variation.frequency_scale, *(variation.masks or ())]
    found = []
    for index, sampler in enumerate(samplers):
        if sampler is not None and sampler.pixels is not None:
            pixels = np.asarray(sampler.pixels, dtype=np.float32)
            if pixels.ndim == 2:
                pixels = np.stack([pixels, np.zeros_like(pixels)], axis=-1)
            found.append((index, pixels))
    return found


def cell_pixel_terms(step: float, size: int) -> tuple[tuple[int, int, float, float], ...]:
    """How ``lib/field_images.glsl`` (``_gn_field_cell_pixel``) computes ``cell * step mod
    size`` exactly to float32 rounding at any int32 cell.

    The cell is split into halves, ``cell = high * 2^16 + low`` (``high`` signed, ``low`` in
    [0, 2^16)); each half ``h`` multiplies ``Q = 2^16 step mod size`` (high) or ``step mod
    size`` (low), written ``Q = factor * scale + rest`` with ``factor`` a 15-bit integer and
    ``scale`` a power of two, so that ``(h * factor mod modulus) * scale`` (``modulus = size /
    scale < 2^30``) is exact in int32 and only ``h * rest`` (``|rest| < 2^-14 Q``) is rounded.

    Parameters
    ----------
    step : float
        Pixels per cell (``cell side * W / (x1 - x0)``), float64.
    size : int
        The image's size along the axis, pixels (the repeat period).

    Returns
    -------
    terms : tuple of (factor, modulus, scale, rest)
        For the high half, then the low half; a piece too small for int32 (``factor = 0``,
        ``modulus = 1``) is left in ``rest``.
    """
    terms = []
    for value in (math.fmod(65536.0 * math.fmod(step, size), size), math.fmod(step, size)):
        value = value + size if value < 0.0 else value
        factor, modulus, scale, rest = 0, 1, 0.0, value
        if value > 0.0:
            exponent = math.floor(math.log2(value)) - 14
            mantissa = math.floor(value / 2.0**exponent)
            candidate = (mantissa * 2 ** max(exponent, 0), size * 2 ** max(-exponent, 0))
            if candidate[1] < 2**30 and candidate[0] * 2**16 < 2**31:
                factor, modulus = candidate
                scale = 2.0 ** min(exponent, 0)
                rest = value - mantissa * 2.0**exponent
        terms.append((factor, modulus, scale, rest))
    return tuple(terms)


def fields_members(params: NoiseParams) -> dict[str, NDArray[np.generic]]:
    """The ``GnFields`` block's member values (:data:`FIELDS_BLOCK`), by name.

    Field 0 is the rotation (values in radians), 1 the frequency scale, ``2 + j`` the mask of
    region ``j``; a field that is absent (or the identity) has kind 0. Image fields point
    into :func:`field_atlas` (offsets in texels, in the same order).

    Parameters
    ----------
    params : NoiseParams
        With ``params.variation`` set.

    Returns
    -------
    values : dict of str to ndarray
    """
    variation = params.variation
    if variation is None:
        raise ValueError("variation: the spec varies nothing across the plane")
    info = np.zeros((MAX_FIELDS, 4), dtype=np.int32)
    ramp = np.zeros((MAX_FIELDS, 4), dtype=np.float32)
    shape = np.zeros((MAX_FIELDS, 4), dtype=np.float32)
    extent = np.zeros((MAX_FIELDS, 4), dtype=np.int32)
    step = np.zeros((MAX_FIELDS, 4), dtype=np.float32)
    cell_factor = np.zeros((2 * MAX_FIELDS, 4), dtype=np.int32)
    cell_factor[:, 1::2] = 1  # moduli (no piece: 0 mod 1)
    cell_scale = np.zeros((2 * MAX_FIELDS, 4), dtype=np.float32)
    sides = (params.axis_cell_size(0), params.axis_cell_size(1))
    samplers = [variation.rotation, variation.frequency_scale, *(variation.masks or ())]
    offset = 0
    for index, sampler in enumerate(samplers):
        if sampler is None:
            continue
        v0, v1 = sampler.values
        if sampler.rotation and sampler.kind in ("constant", "linear", "radial"):
            v0, v1 = math.radians(v0), math.radians(v1)
        info[index, 0] = _FIELD_KINDS[sampler.kind]
        ramp[index] = (v0, v1, *sampler.start)
        if sampler.kind == "linear":
            shape[index, :2] = sampler.direction
        elif sampler.kind == "radial":
            shape[index, 0] = sampler.direction[0]
        elif sampler.kind == "image":
            assert sampler.pixels is not None
            height, width = sampler.pixels.shape[:2]
            x0, y0, x1, y1 = sampler.window
            shape[index] = (x0, y1, width / (x1 - x0), height / (y1 - y0))
            info[index, 1:] = (1 if sampler.wrap == "repeat" else 0, offset, width)
            extent[index, 0] = height
            offset += width * height
            if sampler.wrap == "repeat":  # exact pixel coordinates (_gn_field_cell_pixel)
                per = (width / (x1 - x0), height / (y1 - y0))
                step[index] = (sides[0] * per[0], sides[1] * per[1], -x0 * per[0], y1 * per[1])
                for axis, size in enumerate((width, height)):
                    (f0, m0, s0, r0), (f1, m1, s1, r1) = cell_pixel_terms(
                        sides[axis] * per[axis], size
                    )
                    cell_factor[2 * index + axis] = (f0, m0, f1, m1)
                    cell_scale[2 * index + axis] = (s0, r0, s1, r1)
    weights = np.zeros(MAX_REGIONS, dtype=np.float32)
    weights[: len(variation.weights)] = variation.weights
    total = float(np.sum(variation.weights))
    return {
        "_gn_field_info": info,
        "_gn_field_ramp": ramp,
        "_gn_field_shape": shape,
        "_gn_field_extent": extent,
        "_gn_field_step": step,
        "_gn_field_cell_factor": cell_factor,
        "_gn_field_cell_scale": cell_scale,
        "_gn_variation_info": np.array(
            [
                variation.energy_rate,
                variation.sigma_ratio,
                1.0 / total,
                0.0 if variation.constant_gain is None else variation.constant_gain,
            ],
            dtype=np.float32,
        ),
        "_gn_variation_weight": weights.reshape(-1, 4),
    }


def fields_block(params: NoiseParams) -> bytes:
    """The ``GnFields`` block's std140 bytes (:func:`fields_members`).

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    data : bytes
    """
    return FIELDS_BLOCK.pack(fields_members(params))


def field_atlas(params: NoiseParams) -> NDArray[np.float32]:
    """Every image field's texels in one RG32F atlas (``u_field_atlas`` of ``lib/fields.glsl``).

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    atlas : ndarray of float32, shape (rows, FIELD_ATLAS_WIDTH, 2)
        The images row-major one after the other (rotation images as ``(cos 2 phi,
        sin 2 phi)``, others as ``(value, 0)``), at the offsets :func:`fields_members` gives;
        at least one row.
    """
    images = [pixels.reshape(-1, 2) for _, pixels in field_images(params)]
    flat = np.concatenate(images) if images else np.zeros((0, 2), dtype=np.float32)
    rows = max(1, -(-len(flat) // FIELD_ATLAS_WIDTH))
    atlas = np.zeros((rows * FIELD_ATLAS_WIDTH, 2), dtype=np.float32)
    atlas[: len(flat)] = flat
    return atlas.reshape(rows, FIELD_ATLAS_WIDTH, 2)


def program_switches(params: NoiseParams) -> dict[str, None]:
    """Compile-time switches of ``lib/regions.glsl`` that this spec allows.

    Returns
    -------
    defines : dict
        ``GN_SINGLE_REGION`` (one region), ``GN_FIXED_FREQUENCY`` (every region has
        ``F_min == F_max``), ``GN_FIXED_ORIENTATION`` (``theta_min == theta_max``),
        ``GN_FIXED_ELEVATION`` (3D, ``phi_min == phi_max``), each mapped to None (a bare
        ``#define``). The shader then skips the draw's arithmetic, not its place in the stream.
        ``GN_PERIODIC`` for periodic noise (cell hashes modulo ``u_period_cells``, offsets
        scaled by ``u_cell_scale``; absent otherwise, so non-periodic programs are unchanged).
        ``GN_VARIATION`` (and ``GN_VARY_ROTATION``, ``GN_VARY_SCALE``, ``GN_VARY_MASKS``) when
        fields vary the design across the plane (``lib/fields.glsl``); ``GN_FIELD_REPEAT``
        when one of them is a repeating image (read at exact pixel coordinates).
    """
    table = params.regions
    defines: dict[str, None] = {}
    if len(table.cumulative) == 1:
        defines["GN_SINGLE_REGION"] = None
    if np.all(table.fc2_span == 0.0):
        defines["GN_FIXED_FREQUENCY"] = None
    if np.all(table.theta_span == 0.0):
        defines["GN_FIXED_ORIENTATION"] = None
    if params.dims == 3 and np.all(table.sin_phi_span == 0.0):
        defines["GN_FIXED_ELEVATION"] = None
    if params.periodic:
        defines["GN_PERIODIC"] = None
    variation = params.variation
    if variation is not None:  # version 4: fields read at each impulse (lib/fields.glsl)
        defines["GN_VARIATION"] = None
        if variation.rotation is not None:
            defines["GN_VARY_ROTATION"] = None
        if variation.frequency_scale is not None:
            defines["GN_VARY_SCALE"] = None
        if variation.masks is not None:
            defines["GN_VARY_MASKS"] = None
        samplers = [variation.rotation, variation.frequency_scale, *(variation.masks or ())]
        if any(s is not None and s.kind == "image" and s.wrap == "repeat" for s in samplers):
            defines["GN_FIELD_REPEAT"] = None  # exact pixel coordinates (_gn_field_cell_pixel)
    return defines


def animation_switches(params: NoiseParams) -> dict[str, None]:
    """Switches of ``lib/animation.glsl`` for the frame ``params.time``.

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    defines : dict
        ``GN_ANIMATED`` when the phase term is not zero for every impulse (``v != 0`` and
        ``t != 0``), with ``GN_ANIM_LOOP`` for a looping animation; empty otherwise, so a
        still frame compiles the still program and is the still noise bit for bit.
    """
    motion = params.motion
    if motion is None or not motion.phase_moves(params.time):
        return {}
    defines: dict[str, None] = {"GN_ANIMATED": None}
    if motion.loop is not None:
        defines["GN_ANIM_LOOP"] = None
    return defines


def animation_uniforms(params: NoiseParams) -> dict[str, tuple[float, ...]]:
    """Uniforms of ``lib/animation.glsl``: ``u_anim_time`` (empty for a still frame).

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    values : dict
        ``u_anim_time`` = :func:`designer.animation.time_uniform` of ``params.time``.
    """
    if not animation_switches(params):
        return {}
    assert params.motion is not None
    return {"u_anim_time": time_uniform(params.motion, params.time)}


def scalar_uniforms(params: NoiseParams) -> dict[str, float | int | tuple[float, ...]]:
    """Plain uniforms of the library: ``u_seed_hash``, ``u_envelope_rate``, ``u_inv_sigma``,
    ``u_inv_cell_size`` (and for periodic noise ``u_period_cells``, ``u_cell_scale``).

    Returns
    -------
    values : dict
        ``u_seed_hash`` = ``pcg(seed)`` (uint), ``u_envelope_rate`` = q (per cell unit^2),
        ``u_inv_sigma`` = 1 / sigma, ``u_inv_cell_size`` = 1 / s (per noise unit);
        periodic: ``u_period_cells`` = ``(k_x, k_y)``, ``u_cell_scale`` = ``(c_x, c_y)``.
    """
    if not (params.sigma > 0 and math.isfinite(params.sigma)):
        raise ValueError(f"sigma: {params.sigma} must be positive and finite")
    values: dict[str, float | int | tuple[float, ...]] = {
        "u_seed_hash": int(pcg(params.seed)[0]),
        "u_envelope_rate": float(params.envelope_rate),
        "u_inv_sigma": 1.0 / float(params.sigma),
        "u_inv_cell_size": 1.0 / float(params.cell_size),
    }
    if params.period_cells is not None:
        values["u_period_cells"] = params.period_cells
        values["u_cell_scale"] = params.cell_scale
    if params.variation is not None:
        values["u_field_cell_side"] = (params.axis_cell_size(0), params.axis_cell_size(1))
    return values


def filter_uniforms(
    params: NoiseParams, pixel_filter: PixelFilter
) -> dict[str, float | tuple[float, ...] | tuple[int, ...]]:
    """Uniforms of ``GN_ANTIALIAS`` (``lib/kernel.glsl``) for an anti-aliased render.

    Returns
    -------
    values : dict
        ``u_filter_shrink`` = m (float32 bits of :class:`designer.params.PixelFilter`),
        ``u_filter_reach`` = cell offsets visited, ``u_filter_damping`` = ``pi^2 (1 - m) / q``,
        ``u_filter_gain`` = ``sqrt(m_x m_y)``.
    """
    m_x, m_y = pixel_filter.shrink
    rate = float(params.envelope_rate)
    return {
        "u_filter_shrink": (m_x, m_y),
        "u_filter_reach": pixel_filter.reach,
        "u_filter_damping": (math.pi**2 * (1.0 - m_x) / rate, math.pi**2 * (1.0 - m_y) / rate),
        "u_filter_gain": math.sqrt(m_x * m_y),
    }


def pixel_table(coordinates: ArrayLike, cell_size: float) -> NDArray[np.int32]:
    """The RG32I table of ``lib/pixel.glsl`` for sample coordinates along one axis.

    Parameters
    ----------
    coordinates : array_like of float, shape (N,)
        Noise-unit coordinates of the columns (or rows), float64.
    cell_size : float
        Cell side ``s``, noise units.

    Returns
    -------
    table : ndarray of int32, shape (N, 2)
        ``(cell, floatBitsToInt(frac))`` from :func:`designer.params.split_coordinates`, so
        the shader sees the CPU's float32 fractions bit for bit.
    """
    cells, fractions = split_coordinates(np.asarray(coordinates, dtype=np.float64), cell_size)
    return np.stack([cells.astype(np.int32), fractions.view(np.int32)], axis=1)


def axis_table(params: NoiseParams, axis: int, coordinates: ArrayLike) -> NDArray[np.int32]:
    """The pixel table of one axis of ``params``' cell grid (periodic axes included).

    Parameters
    ----------
    params : NoiseParams
    axis : int
        0 (columns, x) or 1 (rows, y).
    coordinates : array_like of float, shape (N,)
        Noise-unit sample coordinates along the axis, float64.

    Returns
    -------
    table : ndarray of int32, shape (N, 2)
        ``(cell, floatBitsToInt(frac))`` from :func:`designer.params.split_axis`. On a periodic
        axis the (unwrapped) cells are shifted by a multiple of ``k`` so that the smallest is
        at least ``2 * CELLS_PER_RADIUS + 1``: every cell a pixel reaches is then >= 0, as the
        shader's modulo needs, and the hash (cell mod k) is unchanged.
    """
    cells, fractions = split_axis(params, axis, np.asarray(coordinates, dtype=np.float64))
    if params.period_cells is not None and axis < 2 and len(cells):
        period = params.period_cells[axis]
        margin = 2 * CELLS_PER_RADIUS + 1
        cells = cells + period * (-(-(margin - int(cells.min())) // period))
        if int(cells.max()) > 2**31 - 1 - margin:
            raise ValueError("coordinates: the render spans too many periods for int32 cells")
    return np.stack([cells.astype(np.int32), fractions.view(np.int32)], axis=1)
