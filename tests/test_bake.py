"""Texture-set bake: the maps, their tiling, the normal convention, the glTF (validated by the
Khronos glTF validator), the CLI and atomicity (CONTRACT.md, "Texture-set bake")."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pygltflib
import pytest
from typer.testing import CliRunner

import designer
import designer.baking as bake_module
from designer.baking import BakeResult, bake, bake_maps, file_stem, normal_map
from designer.cli import app
from designer.colormap import apply_colormap
from designer.imageio import read_image
from designer.spec import NoiseSpec, SpecError, load_spec, parse_spec, replace

NODE_DIR = Path(__file__).resolve().parent / "node"

SPEC: dict[str, Any] = {
    "format": "gabor-noise-spec",
    "version": 3,
    "name": "bake test",
    "seed": 9,
    "kernel": {"bandwidth": 12, "truncation": 0.05, "impulses_per_kernel": 48},
    "regions": [{"frequency": [8, 14], "orientation": [0, 360]}],
    "colormap": {"name": "wood"},
    "view": {"window": [0, 0, 1, 0.75]},  # not periodic itself: the bake makes it so
    "material": {"roughness": [0.2, 0.9], "metalness": [0.1, 0.6], "height": 0.05},
}
SIZE = (96, 72)


def the_spec(**changes: Any) -> NoiseSpec:
    return replace(parse_spec(SPEC), **changes) if changes else parse_spec(SPEC)


@pytest.fixture(scope="module")
def baked(tmp_path_factory: pytest.TempPathFactory) -> BakeResult:
    directory = tmp_path_factory.mktemp("bake")
    return bake(the_spec(), directory, SIZE, backend="cpu")


def pixels(path: Path) -> np.ndarray:
    image, _ = read_image(path)
    return image


def test_files_and_contents(baked: Any) -> None:
    files = baked.files
    stem = "bake-test"  # baking.file_stem: one rule with export (was "bake_test")
    assert {role: path.name for role, path in files.items()} == {
        "height": f"{stem}_height.exr",
        "albedo": f"{stem}_albedo.png",
        "roughness": f"{stem}_roughness.png",
        "metalness": f"{stem}_metalness.png",
        "orm": f"{stem}_orm.png",
        "normal": f"{stem}_normal.png",
        "gltf": f"{stem}.gltf",
        "spec": f"{stem}.json",
    }
    assert sorted(os.listdir(files["gltf"].parent)) == sorted(p.name for p in files.values())
    effective = load_spec(files["spec"])
    assert effective.view.periodic and effective.view.window == (0.0, 0.0, 1.0, 0.75)
    height = pixels(files["height"])[:, :, 0]
    assert height.shape == (72, 96)
    np.testing.assert_array_equal(height, designer.render(effective, 96, 72, backend="cpu"))
    unit = np.clip(0.5 + height.astype(np.float64) / 6, 0, 1)
    albedo = pixels(files["albedo"])
    expected_albedo = apply_colormap(height, effective.colormap.resolved_stops())
    assert np.max(np.abs(albedo - expected_albedo)) <= 0.5 / 255 + 1e-6
    roughness = pixels(files["roughness"])[:, :, 0]
    metalness = pixels(files["metalness"])[:, :, 0]
    assert np.max(np.abs(roughness - (0.2 + 0.7 * unit))) <= 0.5 / 255 + 1e-6
    assert np.max(np.abs(metalness - (0.1 + 0.5 * unit))) <= 0.5 / 255 + 1e-6
    orm = pixels(files["orm"])
    assert np.all(orm[:, :, 0] == 1.0)
    np.testing.assert_array_equal(orm[:, :, 1], roughness)
    np.testing.assert_array_equal(orm[:, :, 2], metalness)


def test_normal_map_agrees_with_finite_differences_of_the_height(baked: Any) -> None:
    """Decode the normal PNG and compare with normals computed here from the height EXR with
    the scale of docs/tileable.md: plane (x1 - x0) / k by (y1 - y0) / k object units,
    k = scale (x1 - x0) / 2, height material.height * t. Central differences on the 3 x 3
    tiled height (np.gradient, another code path than the bake's np.roll). Tolerance: 8-bit
    quantisation, 0.5 / 255 of the [-1, 1] range per component = 1 / 255, plus rounding."""
    height = pixels(baked.files["height"])[:, :, 0].astype(np.float64)
    surface = 0.05 * np.clip(0.5 + height / 6, 0, 1)
    plane_x, plane_y = 1.0 / 0.5, 0.75 / 0.5  # k = 0.5 noise units per object unit
    hx, hy = plane_x / 96, plane_y / 72
    tiled = np.tile(surface, (3, 3))
    d_rows, d_cols = np.gradient(tiled, hy, hx)
    d_dx, d_dy = d_cols[72:144, 96:192], -d_rows[72:144, 96:192]  # y up = rows decreasing
    expected = np.stack([-d_dx, -d_dy, np.ones_like(d_dx)], axis=-1)
    expected /= np.linalg.norm(expected, axis=-1, keepdims=True)
    decoded = pixels(baked.files["normal"]) * 2.0 - 1.0
    assert float(np.std(expected[..., 0])) > 0.05  # real bumps, not a flat map
    assert float(np.max(np.abs(decoded - expected))) <= 1.0 / 255 + 1e-4
    assert baked.maps.plane_size == pytest.approx((plane_x, plane_y))


def test_normal_map_of_a_ramp_points_against_the_slope() -> None:
    """A height rising to the right and up the image tilts normals to -x and -y (OpenGL)."""
    ys, xs = np.mgrid[0:8, 0:8].astype(np.float64)
    ramp = 0.1 * xs - 0.2 * ys  # rises with x and towards row 0 (up)
    normal = normal_map(ramp, (1.0, 1.0), wrap=False)
    slope = np.array([-0.1, -0.2, 1.0]) / np.linalg.norm([0.1, 0.2, 1.0])
    np.testing.assert_allclose(normal, np.broadcast_to(slope, normal.shape), atol=1e-6)


def test_directx_flips_green_and_keeps_an_opengl_map_for_gltf(tmp_path: Path) -> None:
    opengl = bake(the_spec(), tmp_path / "gl", (32, 24), backend="cpu")
    directx = bake(the_spec(), tmp_path / "dx", (32, 24), normal="directx", backend="cpu")
    gl_pixels = np.round(pixels(opengl.files["normal"]) * 255).astype(int)
    dx_pixels = np.round(pixels(directx.files["normal"]) * 255).astype(int)
    np.testing.assert_array_equal(dx_pixels[..., [0, 2]], gl_pixels[..., [0, 2]])
    assert np.max(np.abs(dx_pixels[..., 1] - (255 - gl_pixels[..., 1]))) <= 1  # rounding
    np.testing.assert_array_equal(
        pixels(directx.files["normal_opengl"]), pixels(opengl.files["normal"])
    )
    document = pygltflib.GLTF2().load(str(directx.files["gltf"]))
    assert document.images[2].uri == directx.files["normal_opengl"].name


def test_baked_maps_tile(tmp_path: Path) -> None:
    """Every baked map tiles: the bake of the window moved by half a period (the same
    periodic noise) is each map rolled by half its size, bit for bit, normals included
    (they are computed across the edge exactly as inside)."""
    spec = the_spec(view={"window": [0, 0, 1, 0.75]})
    moved = the_spec(view={"window": [0.5, 0.375, 1.5, 1.125]})
    first = bake(spec, tmp_path / "a", (64, 48), backend="cpu")
    second = bake(moved, tmp_path / "b", (64, 48), backend="cpu")
    for role in ("height", "albedo", "roughness", "metalness", "orm", "normal"):
        a, b = pixels(first.files[role]), pixels(second.files[role])
        # x + P/2: columns roll left by 32; y + P/2: the top moves up, rows roll down by 24
        np.testing.assert_array_equal(b, np.roll(np.roll(a, -32, axis=1), 24, axis=0), role)


def test_no_tile_bakes_the_spec_as_it_is(tmp_path: Path) -> None:
    result = bake(the_spec(), tmp_path, (192, 144), tile=False, backend="cpu")
    assert not load_spec(result.files["spec"]).view.periodic
    np.testing.assert_array_equal(
        pixels(result.files["height"])[:, :, 0],
        designer.render(the_spec(), 192, 144, backend="cpu"),
    )
    document = pygltflib.GLTF2().load(str(result.files["gltf"]))
    assert document.samplers[0].wrapS == document.samplers[0].wrapT == 33071  # clamp
    height = pixels(result.files["height"])[:, :, 0]
    across = float(np.sqrt(np.mean((height[:, 0] - height[:, -1]) ** 2)))
    inside = float(np.sqrt(np.mean((height[:, 1:] - height[:, :-1]) ** 2)))
    assert across > 2 * inside  # a seam: this one does not tile


def test_gltf_structure(baked: Any) -> None:
    document = pygltflib.GLTF2().load(str(baked.files["gltf"]))
    assert document.asset.version == "2.0"
    primitive = document.meshes[0].primitives[0]
    assert primitive.attributes.TANGENT is not None and primitive.attributes.TEXCOORD_0 is not None
    data = document.binary_blob() or document.decode_data_uri(document.buffers[0].uri)

    def accessor(index: int, width: int) -> np.ndarray:
        view = document.bufferViews[document.accessors[index].bufferView]
        raw = data[view.byteOffset : view.byteOffset + view.byteLength]
        return np.frombuffer(raw, dtype=np.float32).reshape(-1, width)

    positions = accessor(primitive.attributes.POSITION, 3)
    assert np.allclose(positions[:, 1], 0.0)
    assert np.ptp(positions[:, 0]) == pytest.approx(2.0)
    assert np.ptp(positions[:, 2]) == pytest.approx(1.5)
    assert np.allclose(accessor(primitive.attributes.NORMAL, 3), [0, 1, 0])
    assert np.allclose(accessor(primitive.attributes.TANGENT, 4), [1, 0, 0, 1])
    material = document.materials[0]
    textures = document.textures
    uri = [image.uri for image in document.images]
    assert uri[textures[material.pbrMetallicRoughness.baseColorTexture.index].source] == (
        baked.files["albedo"].name
    )
    assert uri[textures[material.pbrMetallicRoughness.metallicRoughnessTexture.index].source] == (
        baked.files["orm"].name
    )
    assert uri[textures[material.normalTexture.index].source] == baked.files["normal"].name
    assert document.samplers[0].wrapS == document.samplers[0].wrapT == 10497  # repeat


def _node() -> str | None:
    """The node executable with the validator installed; else a skip, which the CI guard
    (tests/ci_guard.py) turns into a failure: CI must validate glTF files."""
    node = shutil.which("node")
    missing = None
    if node is None:
        missing = "node is not installed"
    elif not (NODE_DIR / "node_modules" / "gltf-validator").is_dir():
        missing = f"gltf-validator is not installed (run: npm ci --prefix {NODE_DIR})"
    if missing is None:
        return node
    pytest.skip(f"{missing}; CI must validate glTF files")
    return None


def validate(path: Path) -> dict[str, Any]:
    node = _node()
    assert node is not None
    completed = subprocess.run(
        [node, str(NODE_DIR / "validate.mjs"), str(path)],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    report: dict[str, Any] = json.loads(completed.stdout)
    return report


@pytest.mark.parametrize("options", [{}, {"tile": False, "normal": "directx"}])
def test_gltf_passes_the_khronos_validator(tmp_path: Path, options: dict[str, Any]) -> None:
    result = bake(the_spec(), tmp_path, (32, 32), backend="cpu", **options)
    report = validate(result.files["gltf"])
    issues = report["issues"]
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]
    loaded = [item["uri"] for item in report["info"]["resources"] if item.get("uri")]
    assert len(loaded) == 3 and all(item.get("image") for item in report["info"]["resources"][1:])


def test_validator_reports_a_broken_file(tmp_path: Path) -> None:
    """The validator run can fail: a glTF pointing at a missing image has errors."""
    result = bake(the_spec(), tmp_path, (16, 16), backend="cpu")
    result.files["albedo"].unlink()
    assert validate(result.files["gltf"])["issues"]["numErrors"] > 0


def test_period_too_small_is_refused(tmp_path: Path) -> None:
    small = the_spec(view={"window": [0, 0, 0.05, 1]})  # r = 0.081 for a = 12
    with pytest.raises(SpecError, match=r"view\.window: period 0\.05 x 1 is too small"):
        bake_maps(small, 16)
    assert not (tmp_path / "x").exists()


def test_failed_bake_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(*args: Any, **kwargs: Any) -> str:
        raise OSError("disk full")

    monkeypatch.setattr(bake_module, "_gltf_text", broken)
    with pytest.raises(OSError, match="disk full"):
        bake(the_spec(), tmp_path, (16, 16), backend="cpu")
    assert os.listdir(tmp_path) == []


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="size"):
        bake_maps(the_spec(), 1)
    with pytest.raises(ValueError, match="normal"):
        bake(the_spec(), "/nonexistent/never", 16, normal="vulkan")  # type: ignore[arg-type]


def test_cli_bake(tmp_path: Path) -> None:
    spec_path = tmp_path / "spec.json"
    spec_path.write_text(json.dumps(SPEC))
    runner = CliRunner()
    out = tmp_path / "out" / "set"
    result = runner.invoke(
        app, ["bake", str(spec_path), "-o", str(out), "--size", "24", "--backend", "cpu"]
    )
    assert result.exit_code == 0, result.output
    assert (out / "bake-test.gltf").exists() and (out / "bake-test_normal.png").exists()
    assert "baked 'bake test' 24x24 (tileable" in result.stdout
    # a window too small to be a period: one line naming the file and field, exit 2
    small = dict(SPEC, view={"window": [0, 0, 0.05, 1]})
    spec_path.write_text(json.dumps(small))
    bad = runner.invoke(app, ["bake", str(spec_path), "-o", str(tmp_path / "bad")])
    assert bad.exit_code == 2
    lines = [line for line in bad.stderr.splitlines() if line.strip()]
    assert lines == [
        f"error: {spec_path}: view.window: period 0.05 x 1 is too small for the kernel; "
        "allowed: >= 0.0814 per axis (2 cells of r/2) (or bake with --no-tile)"
    ]
    assert not (tmp_path / "bad").exists()
    wrong = runner.invoke(app, ["bake", str(spec_path), "-o", str(tmp_path / "w"), "--normal", "x"])
    assert wrong.exit_code == 2 and not (tmp_path / "w").exists()


@pytest.mark.parametrize(
    ("name", "stem"),
    [
        ("wood-grain", "wood-grain"),
        ("my wood / grain", "my-wood-grain"),
        ("Stone_floor.v2", "Stone_floor.v2"),
        ("../../etc/passwd", "etc-passwd"),
        ("..", "noise"),
        ("  \t", "noise"),
        ("bois flotté", "bois-flott"),
    ],
)
def test_file_stem_is_one_safe_rule(name: str, stem: str) -> None:
    """One rule names every file we write (bake, gallery, GUI, export): safe on every OS."""
    assert file_stem(name) == stem
    assert "/" not in stem and not stem.startswith(".")


def test_gltf_uv_samples_a_marked_texture_the_right_way_round(tmp_path: Path) -> None:
    """The baked plane's albedo replaced by a marked texture (quadrants red, green / blue,
    white from the top-left): sampled at each vertex's TEXCOORD_0 with glTF's convention
    (uv (0, 0) is the image's top-left texel, v down), the vertex at the image's top-left,
    -X and -Z (glTF is Y up; the noise's y runs to -Z seen from above, module docstring of
    designer.baking) is red, its right neighbour (+X) green, the one below it (+Z) blue.
    A uv with v up (OpenGL's) or the plane mirrored fails this."""
    import OpenImageIO as oiio

    result = bake(the_spec(), tmp_path, SIZE, backend="cpu")
    document = pygltflib.GLTF2().load(str(result.files["gltf"]))
    material = document.materials[0]
    texture = document.textures[material.pbrMetallicRoughness.baseColorTexture.index]
    albedo = tmp_path / document.images[texture.source].uri
    assert albedo == result.files["albedo"]
    width, height = SIZE
    marked = np.zeros((height, width, 3), dtype=np.uint8)
    top, left = slice(0, height // 2), slice(0, width // 2)
    bottom, right = slice(height // 2, height), slice(width // 2, width)
    colours = {"red": (255, 0, 0), "green": (0, 255, 0), "blue": (0, 0, 255), "white": (255,) * 3}
    for (rows, columns), colour in zip(
        [(top, left), (top, right), (bottom, left), (bottom, right)], colours.values(), strict=True
    ):
        marked[rows, columns] = colour
    output = oiio.ImageOutput.create(str(albedo))
    assert output.open(str(albedo), oiio.ImageSpec(width, height, 3, oiio.UINT8))
    assert output.write_image(marked)
    output.close()

    primitive = document.meshes[0].primitives[0]
    data = document.binary_blob() or document.decode_data_uri(document.buffers[0].uri)

    def accessor(index: int, size: int) -> np.ndarray:
        view = document.bufferViews[document.accessors[index].bufferView]
        raw = data[view.byteOffset : view.byteOffset + view.byteLength]
        return np.frombuffer(raw, dtype=np.float32).reshape(-1, size)

    positions = accessor(primitive.attributes.POSITION, 3)
    uvs = accessor(primitive.attributes.TEXCOORD_0, 2)
    texels, _ = read_image(albedo)
    sampled = {}
    for (x, _, z), (u, v) in zip(positions, uvs, strict=True):
        column = min(int(u * width), width - 1)  # glTF: u right, v down from the top-left
        row = min(int(v * height), height - 1)
        colour = tuple(int(c) for c in np.round(texels[row, column, :3] * 255))
        sampled[("-X" if x < 0 else "+X", "-Z" if z < 0 else "+Z")] = colour
    assert sampled == {
        ("-X", "-Z"): colours["red"],
        ("+X", "-Z"): colours["green"],
        ("-X", "+Z"): colours["blue"],
        ("+X", "+Z"): colours["white"],
    }
    # and the face is seen from +Y: counter-clockwise there, so its normal is +Y
    first, second, third = positions[[0, 2, 1]]
    assert np.cross(second - first, third - first)[1] > 0


# --------------------------------------------------------------------------------------------
# The displaced-plane variant (issue 27): bake --displace


def _displaced(amplitude: float = 0.03, midlevel: float = 0.5) -> NoiseSpec:
    spec = the_spec()
    material = spec.material.model_dump(mode="json")
    material["displacement"] = {"amplitude": amplitude, "midlevel": midlevel}
    return replace(spec, material=material)


def _accessor(document: Any, index: int) -> np.ndarray:
    import base64

    blob = base64.b64decode(document.buffers[0].uri.split(",", 1)[1])
    accessor = document.accessors[index]
    view = document.bufferViews[accessor.bufferView]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[accessor.type]
    dtype = np.uint32 if accessor.componentType == 5125 else np.float32
    data = np.frombuffer(blob[view.byteOffset : view.byteOffset + view.byteLength], dtype)
    return data.reshape(-1, width)


def test_displaced_plane_is_the_noise_and_its_tiles_join(tmp_path: Path) -> None:
    spec = _displaced()
    result = bake(spec, tmp_path, (32, 32), backend="cpu", displace=1)
    path = result.files["displaced"]
    assert path.name == "bake-test_displaced.gltf"
    report = validate(path)
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0
    document = pygltflib.GLTF2().load(str(path))
    attributes = document.meshes[0].primitives[0].attributes
    positions = _accessor(document, attributes.POSITION)
    texcoords = _accessor(document, attributes.TEXCOORD_0)
    quads = 16
    assert len(positions) == (quads + 1) ** 2
    # each vertex is the noise point of its texture coordinate, moved up by A (n - midlevel)
    x0, y0, x1, y1 = result.maps.spec.view.window
    points = np.column_stack([x0 + texcoords[:, 0] * (x1 - x0), y1 - texcoords[:, 1] * (y1 - y0)])
    n = designer.evaluate(result.maps.spec, points).astype(np.float64)
    assert np.abs(positions[:, 1] - 0.03 * (n - 0.5)).max() < 1e-6
    assert np.std(positions[:, 1]) > 0.01  # displaced, not flat
    # a tileable bake: the right edge is the left one, the bottom the top, exactly
    grid = positions[:, 1].reshape(quads + 1, quads + 1)
    assert np.array_equal(grid[:, 0], grid[:, -1]) and np.array_equal(grid[0], grid[-1])
    # the same maps as the flat plane, and the plane's size
    images = [image.uri for image in document.images]
    assert images == [result.files["albedo"].name, result.files["orm"].name]
    assert np.allclose(np.ptp(positions[:, [0, 2]], axis=0), result.maps.plane_size)
    # normals lean away from the slope: up overall, tilted where the height changes
    normals = _accessor(document, attributes.NORMAL)
    assert np.all(normals[:, 1] > 0) and np.percentile(np.abs(normals[:, 0]), 90) > 0.02


def test_displace_needs_an_amplitude_and_refuses_out_of_range_levels(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="amplitude is 0, so the plane would be flat"):
        bake(the_spec(), tmp_path / "flat", (16, 16), backend="cpu", displace=0)
    with pytest.raises(ValueError, match=r"displace: 11 is out of range; allowed: 0 to 10"):
        bake(_displaced(), tmp_path / "big", (16, 16), backend="cpu", displace=11)
    assert not (tmp_path / "flat").exists() and not (tmp_path / "big").exists()


def test_bake_command_displace_and_amplitude(tmp_path: Path) -> None:
    spec_path = tmp_path / "spec.json"
    designer.save_spec(the_spec(), spec_path)
    runner = CliRunner()
    out = tmp_path / "out"
    args = ["bake", str(spec_path), "-o", str(out), "--size", "16", "--backend", "cpu"]
    flat = runner.invoke(app, [*args, "--displace", "0"])
    assert flat.exit_code == 2
    assert flat.stderr.strip().endswith(
        "amplitude is 0, so the plane would be flat; set it in the spec or give --amplitude"
    )
    assert not out.exists()
    lonely = runner.invoke(app, [*args, "--amplitude", "0.1"])
    assert lonely.exit_code == 2 and "'--amplitude': needs --displace" in lonely.stderr
    done = runner.invoke(app, [*args, "--displace", "0", "--amplitude", "0.1"])
    assert done.exit_code == 0, done.output
    assert (out / "bake-test_displaced.gltf").is_file()
    effective = load_spec(out / "bake-test.json")
    assert effective.material.displacement.amplitude == 0.1  # the option is in the record
