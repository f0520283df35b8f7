"""Uniform blocks as data: the std140 packer against the rules and the driver, and the Python
descriptions against the library's GLSL declarations."""

from __future__ import annotations

import re
from fractions import Fraction

import moderngl
import numpy as np
import pytest

from designer.gpu.blocks import (
    POISSON_BLOCK,
    POISSON_BLOCK_BYTES,
    REGIONS_BLOCK,
    REGIONS_BLOCK_BYTES,
    BlockMember,
    UniformBlock,
    cell_pixel_terms,
    poisson_block,
    poisson_members,
    regions_block,
    regions_members,
    std140_layout,
)
from designer.gpu.shaderlib import library_defines, read_shader
from designer.params import MAX_POISSON_TABLE, noise_params
from designer.spec import parse_spec

# float a; vec3 b; float c (fills b's last 4 bytes); vec2 d; float e[3]; int f (after an
# array: 16-aligned); ivec3 g[2]; uint h; bvec2 k; vec4 m
MIXED = UniformBlock(
    "GnTest",
    "<test>",
    (
        BlockMember("a", "float"),
        BlockMember("b", "vec3"),
        BlockMember("c", "float"),
        BlockMember("d", "vec2"),
        BlockMember("e", "float", 3),
        BlockMember("f", "int"),
        BlockMember("g", "ivec3", 2),
        BlockMember("h", "uint"),
        BlockMember("k", "bvec2"),
        BlockMember("m", "vec4"),
    ),
)
MIXED_OFFSETS = {"a": 0, "b": 16, "c": 28, "d": 32, "e": 48, "f": 96, "g": 112, "h": 144,
                 "k": 152, "m": 160}
"""The offsets the std140 rules give (OpenGL 4.6, section 7.6.2.2), worked by hand."""


def _mixed_values() -> dict[str, object]:
    return {
        "a": 1.5, "b": [2.0, 3.0, 4.0], "c": 5.0, "d": [6.0, 7.0], "e": [8.0, 9.0, 10.0],
        "f": -11, "g": [[12, 13, 14], [15, 16, -17]], "h": 2**32 - 18, "k": [True, False],
        "m": [19.0, 20.0, 21.0, 22.0],
    }


def test_std140_offsets_strides_and_size() -> None:
    layout = MIXED.layout
    assert {name: place.offset for name, place in layout.items()} == MIXED_OFFSETS
    assert layout["e"].stride == 16 and layout["e"].size == 48  # float array: stride 16
    assert layout["g"].stride == 16 and layout["g"].size == 32  # ivec3 array: stride 16
    assert layout["b"].size == 12 and layout["d"].stride == 8
    assert MIXED.size == 176  # the end of m (176), a multiple of 16
    _, size = std140_layout((BlockMember("x", "float"),))
    assert size == 16  # rounded up to a vec4


def test_pack_puts_each_value_at_its_offset_and_unpack_inverts_it() -> None:
    values = _mixed_values()
    data = MIXED.pack(values)  # type: ignore[arg-type]
    assert len(data) == MIXED.size

    def at(offset: int, dtype: str, count: int = 1) -> list[float]:
        return np.frombuffer(data, dtype=dtype, count=count, offset=offset).tolist()

    assert at(0, "f4") == [1.5] and at(16, "f4", 3) == [2.0, 3.0, 4.0] and at(28, "f4") == [5.0]
    assert at(32, "f4", 2) == [6.0, 7.0]
    assert [at(48 + 16 * i, "f4")[0] for i in range(3)] == [8.0, 9.0, 10.0]
    assert at(52, "f4", 3) == [0.0, 0.0, 0.0]  # padding of the array stride is zero
    assert at(96, "i4") == [-11] and at(112, "i4", 3) == [12, 13, 14]
    assert at(128, "i4", 3) == [15, 16, -17] and at(144, "u4") == [2**32 - 18]
    assert at(152, "u4", 2) == [1, 0] and at(160, "f4", 4) == [19.0, 20.0, 21.0, 22.0]
    back = MIXED.unpack(data)
    for name, value in values.items():
        np.testing.assert_array_equal(back[name], np.asarray(value).astype(back[name].dtype))


def test_pack_refuses_missing_unknown_and_misshapen_values() -> None:
    values = _mixed_values()
    with pytest.raises(ValueError, match="uniform block GnTest: no value for m"):
        MIXED.pack({k: v for k, v in values.items() if k != "m"})  # type: ignore[misc]
    with pytest.raises(ValueError, match="uniform block GnTest: no member z"):
        MIXED.pack({**values, "z": 1.0})  # type: ignore[dict-item]
    with pytest.raises(ValueError, match=r"e has shape \(2,\); expected \(3,\) \(float\[3\]\)"):
        MIXED.pack({**values, "e": [1.0, 2.0]})  # type: ignore[dict-item]
    with pytest.raises(ValueError, match="GLSL type 'mat4'"):
        BlockMember("x", "mat4")
    with pytest.raises(KeyError, match="no member 'z'"):
        MIXED.member("z")


def _params(regions: list[dict[str, object]]) -> object:
    data = {"format": "gabor-noise-spec", "version": 1, "name": "blocks",
            "kernel": {"bandwidth": 4.0, "impulses_per_kernel": 64}, "regions": regions}
    return noise_params(parse_spec(data))


def test_library_blocks_pack_their_members() -> None:
    """The renderer's bytes are the packer's of the members the exporter reads by name; the
    sizes are those of the historical hand-made layouts."""
    params = _params([{"frequency": [2, 3], "weight": 1}, {"frequency": [4, 4], "weight": 3}])
    assert POISSON_BLOCK_BYTES == 16 + 16 * MAX_POISSON_TABLE + 4 * 64
    assert REGIONS_BLOCK_BYTES == 16 + 4 * 16 + 2 * 16 * 16
    poisson = poisson_members(params)  # type: ignore[arg-type]
    assert poisson_block(params) == POISSON_BLOCK.pack(poisson)  # type: ignore[arg-type]
    regions = regions_members(params)  # type: ignore[arg-type]
    assert regions_block(params) == REGIONS_BLOCK.pack(regions)  # type: ignore[arg-type]
    unpacked = REGIONS_BLOCK.unpack(regions_block(params))  # type: ignore[arg-type]
    assert unpacked["_gn_region_info"].tolist() == [2, 0, 0, 0]
    np.testing.assert_array_equal(unpacked["_gn_region_cumulative"][0], [0.25, 2.0, 2.0, 2.0])
    assert POISSON_BLOCK.layout["_gn_poisson_guide"].offset == 16 + 16 * MAX_POISSON_TABLE


_DECLARATION = r"uniform\s+{name}\s*\{{(?P<body>[^}}]*)\}}\s*;"
_MEMBER = re.compile(r"(?P<type>\w+)\s+(?P<name>\w+)\s*(?:\[(?P<length>[^\]]*)\])?\s*;")


def _constant(expression: str, defines: dict[str, str]) -> int:
    """An integer GLSL constant expression of macros and literals (``GN_MAX / 4``)."""
    text = re.sub(r"\b[A-Z_][A-Z0-9_]*\b", lambda match: defines[match.group(0)], expression)
    assert re.fullmatch(r"[\d\s+*/()-]+", text), text
    return int(eval(text.replace("/", "//")))  # digits and operators only (checked above)


@pytest.mark.parametrize("block", [POISSON_BLOCK, REGIONS_BLOCK], ids=lambda b: b.name)
def test_block_description_matches_the_glsl_declaration(block: UniformBlock) -> None:
    """Member names, types and array lengths of the Python description are those the
    library file declares (array sizes evaluated with the library's defines and the file's
    own ``#define`` lines); a std140 layout qualifier is on the block."""
    text = re.sub(r"//[^\n]*", "", read_shader(block.source))
    match = re.search(_DECLARATION.format(name=block.name), text)
    assert match is not None, f"{block.source} declares no uniform block {block.name}"
    layout = text[: match.start()].rsplit("\n", 1)[-1]
    assert re.search(r"layout\s*\(\s*std140\b", layout), layout
    defines = {name: str(value) for name, value in library_defines().items()}
    defines.update(re.findall(r"^\s*#define\s+(\w+)\s+(\d+)\s*$", text, re.M))
    declared = [
        (m["name"], m["type"], None if m["length"] is None else _constant(m["length"], defines))
        for m in _MEMBER.finditer(match["body"])
    ]
    described = [(member.name, member.glsl_type, member.length) for member in block.members]
    assert declared == described


_READBACK = """
#version 430
layout(local_size_x = 1) in;
layout(std140, binding = 0) uniform GnTest {
    float a; vec3 b; float c; vec2 d; float e[3]; int f; ivec3 g[2]; uint h; bvec2 k; vec4 m;
};
layout(std430, binding = 1) buffer Out { float b_out[]; };
void main() {
    float values[24] = float[24](a, b.x, b.y, b.z, c, d.x, d.y, e[0], e[1], e[2], float(f),
        float(g[0].x), float(g[0].y), float(g[0].z), float(g[1].x), float(g[1].y),
        float(g[1].z), float(h - 4294967000u), float(k.x), float(k.y), m.x, m.y, m.z, m.w);
    for (int i = 0; i < 24; ++i) {
        b_out[i] = values[i];
    }
}
"""


@pytest.mark.gl
def test_the_driver_reads_the_packed_block(gl_context: moderngl.Context) -> None:
    """A compute shader declaring the mixed block reads back every packed value (the driver's
    std140 layout is the packer's)."""
    program = gl_context.compute_shader(_READBACK)
    block = gl_context.buffer(MIXED.pack(_mixed_values()))  # type: ignore[arg-type]
    out = gl_context.buffer(reserve=24 * 4)
    try:
        block.bind_to_uniform_block(0)
        out.bind_to_storage_buffer(1)
        program.run(1)
        got = np.frombuffer(out.read(), dtype=np.float32).tolist()
    finally:
        for item in (block, out, program):
            item.release()
    expected = [1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, -11.0, 12.0, 13.0, 14.0,
                15.0, 16.0, -17.0, float(2**32 - 18 - 4294967000), 1.0, 0.0, 19.0, 20.0, 21.0,
                22.0]
    assert got == expected


def test_cell_pixel_terms_give_cell_times_step_mod_size_at_any_int32_cell() -> None:
    """``_gn_field_cell_pixel`` emulated (int32 pieces exact, the rest and the sum in float32)
    against exact rationals: within 1e-6 of the image size for steps from 1e-3 to 3e3 pixels
    per cell and cells up to +-2^31 (measured 2.7e-7); every int32 product stays in range."""
    rng = np.random.default_rng(1)
    cells = [0, 1, -1, 65535, 65536, -65537, 98765, -123456, 2**31 - 1, -(2**31)]
    for _ in range(60):
        size = int(rng.integers(2, 4097))
        step = float(rng.uniform(0.01, 300.0)) * 10.0 ** float(rng.integers(-1, 2))
        terms = cell_pixel_terms(step, size)
        for cell in cells:
            total = np.float32(0.0)
            for half, (factor, modulus, scale, rest) in zip(
                (cell >> 16, cell & 0xFFFF), terms, strict=True
            ):
                assert abs(half * factor) < 2**31 and 0 < modulus < 2**30
                assert abs(half * factor / modulus) < 2**20  # _gn_field_mod's bound
                total += np.float32(half * factor % modulus) * np.float32(scale)
                total += np.float32(half) * np.float32(rest)
            found = float(total) % size
            exact = float(Fraction(cell) * Fraction(step) % size)
            error = abs(found - exact)
            assert min(error, size - error) <= 1e-6 * size, (size, step, cell)
