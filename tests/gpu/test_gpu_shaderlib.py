"""The shader preprocessor as pure text (no GL), and compile-error mapping (GL)."""

from __future__ import annotations

import re

import moderngl
import pytest

from designer.gpu.shaderlib import (
    HEADER_SOURCE,
    LINE_STRIDE,
    ShaderError,
    ShaderIncludeError,
    compile_program,
    library_defines,
    list_shaders,
    preprocess,
    read_shader,
    shader_root,
)
from designer.params import CELLS_PER_RADIUS
from designer.prng import lcg_jump_constants


def reader(files: dict[str, str]):  # type: ignore[no-untyped-def]
    """An in-memory shader reader."""

    def read(name: str) -> str:
        if name not in files:
            raise FileNotFoundError(name)
        return files[name]

    return read


def body_lines(text: str) -> list[str]:
    return text.splitlines()


def test_header_version_and_defines_come_first() -> None:
    source = preprocess(
        "main.glsl",
        {"FRAGMENT_SHADER": None, "GN_BINS": 4, "GN_FLAG": True, "GN_RATE": 0.5, "GN_U": "3u"},
        read=reader({"main.glsl": "void main() {}\n"}),
    )
    lines = body_lines(source.text)
    assert lines[:6] == [
        "#version 430",
        "#define FRAGMENT_SHADER",
        "#define GN_BINS 4",
        "#define GN_FLAG 1",
        "#define GN_RATE 0.5",
        "#define GN_U 3u",
    ]
    assert source.files == (HEADER_SOURCE, "main.glsl")


def test_float_defines_are_glsl_literals() -> None:
    source = preprocess("m.glsl", {"A": 2.0, "B": 1e-5}, read=reader({"m.glsl": ""}))
    assert "#define A 2.0" in source.text
    assert "#define B 1e-05" in source.text
    with pytest.raises(ValueError, match="finite"):
        preprocess("m.glsl", {"C": float("nan")}, read=reader({"m.glsl": ""}))
    with pytest.raises(ValueError, match="identifier"):
        preprocess("m.glsl", {"1BAD": 1}, read=reader({"m.glsl": ""}))


def test_include_is_expanded_with_line_markers() -> None:
    files = {
        "main.glsl": '// main\n#include "lib/a.glsl"\nfloat after;\n',
        "lib/a.glsl": "float a;\nfloat b;\n",
    }
    source = preprocess("main.glsl", read=reader(files))
    lines = body_lines(source.text)
    start = lines.index("// main")
    assert lines[start - 1] == f"#line {1 * LINE_STRIDE + 1} 1"
    expanded = lines[start + 1 :]
    assert expanded[:6] == [
        "#ifndef GN_INCLUDED_LIB_A_GLSL",
        "#define GN_INCLUDED_LIB_A_GLSL",
        f"#line {2 * LINE_STRIDE + 1} 2",
        "float a;",
        "float b;",
        "#endif // GN_INCLUDED_LIB_A_GLSL",
    ]
    # back in main.glsl: the line after the include is line 3 of source-string 1
    assert expanded[6:8] == [f"#line {1 * LINE_STRIDE + 3} 1", "float after;"]
    assert source.files == (HEADER_SOURCE, "main.glsl", "lib/a.glsl")
    assert source.locate(2, 2 * LINE_STRIDE + 2) == ("lib/a.glsl", 2)
    assert source.locate(0, 2 * LINE_STRIDE + 2) == ("lib/a.glsl", 2)  # Mesa reports source 0
    assert source.locate(0, 3) == (HEADER_SOURCE, 3)


def test_repeated_include_keeps_one_source_number_and_a_guard() -> None:
    files = {
        "main.glsl": '#include "lib/b.glsl"\n#include "lib/c.glsl"\n',
        "lib/b.glsl": '#include "lib/c.glsl"\nfloat b;\n',
        "lib/c.glsl": "float c;\n",
    }
    source = preprocess("main.glsl", read=reader(files))
    assert source.files == (HEADER_SOURCE, "main.glsl", "lib/b.glsl", "lib/c.glsl")
    assert source.text.count("#ifndef GN_INCLUDED_LIB_C_GLSL") == 2
    assert source.text.count(f"#line {3 * LINE_STRIDE + 1} 3") == 2


def test_include_cycle_names_the_chain() -> None:
    files = {
        "main.glsl": '#include "lib/a.glsl"\n',
        "lib/a.glsl": '#include "lib/b.glsl"\n',
        "lib/b.glsl": '#include "lib/a.glsl"\n',
    }
    with pytest.raises(
        ShaderIncludeError, match=r"main\.glsl -> lib/a\.glsl -> lib/b\.glsl -> lib/a\.glsl"
    ):
        preprocess("main.glsl", read=reader(files))


def test_self_include_is_a_cycle() -> None:
    with pytest.raises(ShaderIncludeError, match=r"include cycle: x\.glsl -> x\.glsl"):
        preprocess("x.glsl", read=reader({"x.glsl": '#include "x.glsl"\n'}))


def test_missing_include_names_file_and_line() -> None:
    files = {"main.glsl": 'float a;\n\n#include "lib/nope.glsl"\n'}
    with pytest.raises(
        ShaderIncludeError, match=r'main\.glsl:3: cannot find included file "lib/nope\.glsl"'
    ):
        preprocess("main.glsl", read=reader(files))


def test_missing_program_file() -> None:
    with pytest.raises(FileNotFoundError):
        preprocess("nope.glsl", read=reader({}))
    with pytest.raises(FileNotFoundError):
        read_shader("no-such-program.glsl")


def test_version_lines_and_escaping_paths_are_refused() -> None:
    with pytest.raises(ShaderIncludeError, match="#version"):
        preprocess("v.glsl", read=reader({"v.glsl": "#version 330\n"}))
    with pytest.raises(ShaderIncludeError, match="inside the shaders folder"):
        preprocess("p.glsl", read=reader({"p.glsl": '#include "../secret.glsl"\n'}))


def test_library_defines_come_from_python() -> None:
    defines = library_defines()
    assert defines["GN_CELLS_PER_RADIUS"] == CELLS_PER_RADIUS
    for steps in range(1, 9):
        multiplier, increment = lcg_jump_constants(steps)
        assert defines[f"GN_JUMP{steps}_MUL"] == f"{multiplier}u"
        assert defines[f"GN_JUMP{steps}_ADD"] == f"{increment}u"


GPU_FILES = [
    "display.glsl",
    "impulse_bins.glsl",
    "noise2d.glsl",
    "noise_binned.glsl",
    "solid_slice.glsl",
    "lib/colormap.glsl",
    "lib/colormap_lookup.glsl",
    "lib/fullscreen.glsl",
    "lib/gabor.glsl",
    "lib/hash.glsl",
    "lib/impulse_record.glsl",
    "lib/kernel.glsl",
    "lib/pixel.glsl",
    "lib/poisson.glsl",
    "lib/prng.glsl",
    "lib/regions.glsl",
    "lib/trig.glsl",
]


def test_renderer_files_are_shipped_and_preprocess() -> None:
    assert set(GPU_FILES) <= set(list_shaders())
    assert shader_root().joinpath("lib", "hash.glsl").is_file()
    for name in GPU_FILES:
        source = preprocess(name, library_defines())
        assert source.text.startswith("#version 430\n")
        assert re.search(r"^\s*#\s*include", source.text, re.MULTILINE) is None


PUBLIC_FUNCTIONS = {"gn_noise", "gn_noise_colormap", "gn_noise_plane", "gn_colormap",
                    "gn_display_unit"}
"""The functions an exported shader offers its user (designer.export.PUBLIC_FUNCTIONS)."""
GRADIENT_FUNCTIONS = {"gn_noise_gradient"}
"""Those a gradient export adds (designer.export.GRADIENT_FUNCTIONS; export/gradient*.glsl)."""
PRIVATE_MARKER = "// ---- Private from here"
# a function definition or prototype at column 0: `type name(...`, the rest of its line
_FUNCTION = re.compile(r"^(?:[A-Za-z_]\w*[ \t]+)+(?P<name>[A-Za-z_]\w*)\s*\((?P<rest>.*)$",
                       re.MULTILINE)


def test_library_functions_are_private_except_the_exported_api() -> None:
    """Every function the library files define is ``_gn_*`` (the library's internals), one of
    the exported shader's public functions, or an entry point (renderer programs may name
    their own helpers freely, but not ``gn_*``); no name is reserved by GLSL
    (``gl_*``, ``__``). A library file (``lib/``, ``export/``) defining ``_gn_`` functions marks
    where its private part starts, and defines its public functions above that line and its
    private ones below it."""
    from designer.export import GRADIENT_FUNCTIONS as gradient_functions
    from designer.export import PUBLIC_FUNCTIONS as exported

    assert set(exported) == PUBLIC_FUNCTIONS
    assert set(gradient_functions) == GRADIENT_FUNCTIONS
    offered = PUBLIC_FUNCTIONS | GRADIENT_FUNCTIONS
    seen_public: set[str] = set()
    for name in list_shaders():
        text = read_shader(name)
        code = re.sub(r"//[^\n]*", "", text)
        reserved = set(re.findall(r"\b\w*__\w*\b", code)) - {"__VERSION__", "__LINE__", "__FILE__"}
        assert not reserved, (name, reserved)
        # built-ins the programs read or write (the tessellation stages' and gl_FragDepth of
        # the displaced material preview among them); any other gl_ name is reserved
        assert not re.search(r"\bgl_(?!Position|FragCoord|VertexID|GlobalInvocationID|"
                             r"LocalInvocationID|WorkGroupID|WorkGroupSize|NumWorkGroups|"
                             r"LocalInvocationIndex|FrontFacing|InvocationID|TessCoord|"
                             r"TessLevelOuter|TessLevelInner|MaxTessGenLevel|FragDepth\b)\w+",
                             code), name
        lines = text.splitlines()
        markers = [n for n, line in enumerate(lines) if line.startswith(PRIVATE_MARKER)]
        assert len(markers) <= 1, name
        marker = markers[0] if markers else -1
        for match in _FUNCTION.finditer(code):  # comments removed: the same line numbers
            function = match["name"]
            line = code.count("\n", 0, match.start())
            definition = not match["rest"].rstrip().endswith(";")
            assert not function.startswith("gn_") or function in offered, function
            if "/" not in name:
                continue  # a renderer program (shaders/*.glsl): its own helpers, any name
            assert (function.startswith("_gn_") or function in offered
                    or function in {"main", "mainImage"}), (name, function)
            if not definition:
                continue
            if function.startswith("_gn_"):
                assert 0 <= marker < line, f"{name}: {function} above {PRIVATE_MARKER!r}"
            elif function in offered:
                seen_public.add(function)
                assert marker < 0 or line < marker, f"{name}: {function} below the marker"
    assert seen_public == offered


@pytest.mark.gl
def test_compile_error_reports_original_file_and_line(gl_context: moderngl.Context) -> None:
    files = {
        "prog.glsl": (
            "#if defined VERTEX_SHADER\n"
            "void main() { gl_Position = vec4(0.0); }\n"
            "#elif defined FRAGMENT_SHADER\n"
            '#include "lib/broken.glsl"\n'
            "out vec4 colour;\n"
            "void main() { colour = vec4(broken()); }\n"
            "#endif\n"
        ),
        "lib/broken.glsl": "// a helper\nfloat broken() {\n    return undeclared_name;\n}\n",
    }
    with pytest.raises(ShaderError) as caught:
        compile_program(gl_context, "prog.glsl", read=reader(files))
    error = caught.value
    assert error.locations[0] == ("lib/broken.glsl", 3)
    assert "lib/broken.glsl:3" in str(error)
    assert "undeclared_name" in str(error)


@pytest.mark.gl
def test_syntax_error_in_program_file(gl_context: moderngl.Context) -> None:
    files = {
        "prog.glsl": (
            "#if defined COMPUTE_SHADER\n"
            "layout(local_size_x = 1) in;\n"
            "void main() {\n"
            "    float x = 1.0 +;\n"
            "}\n"
            "#endif\n"
        ),
    }
    with pytest.raises(ShaderError) as caught:
        compile_program(gl_context, "prog.glsl", kind="compute", read=reader(files))
    assert caught.value.locations[0] == ("prog.glsl", 4)
