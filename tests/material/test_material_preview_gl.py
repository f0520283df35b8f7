"""The material preview on the GPU: CPU/GPU parity of the mapped noise, and rendered images.

Parity: ``render_values`` draws the raw noise of a mapping into an R32F target together with
the object-space point and the normal of every pixel (RGBA32F targets); the numpy reference
evaluates the same noise at those points (:func:`designer.material.preview.reference_values`).
The GPU forms the noise point in float32 cell units (``c_frac + x k / s``) where the CPU uses
float64, so fractions differ by ~1e-6 cells; values agree to ~3e-5. A pixel differs by up to
the kernel's value at the cut (t = 5 % of one impulse, ~0.03 in n) when an impulse lies
within ~1e-6 cells of the truncation radius: about 1 pixel in 10 000 at 128 x 128 on the
stripes and Lagae presets; the test allows 0.1 % such pixels. Evaluated at the point the
shader actually formed (:func:`gpu_points`), the reference agrees at every pixel.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.ndimage import binary_erosion

from designer.material.camera import OrbitCamera
from designer.material.meshes import Mesh, builtin_mesh, load_obj, plane
from designer.material.preview import (
    BACKGROUND,
    MappingSetup,
    MaterialPreviewRenderer,
    mapping_setup,
    reference_values,
    shader_cells,
)
from designer.params import split_coordinates
from designer.reference import evaluate_points
from designer.spec import MAPPINGS, NoiseSpec, load_spec, replace

pytestmark = pytest.mark.gl

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).parent / "data"
TOLERANCE = 1e-3
MAX_OUTLIER_FRACTION = 1e-3


def preset(name: str) -> NoiseSpec:
    return load_spec(ROOT / "presets" / f"{name}.json")


def band_surface() -> NoiseSpec:
    return replace(
        preset("solid-isotropic"),
        dimension="surface",
        seed=11,
        regions=[{"frequency": [6, 12], "orientation": [20, 160], "elevation": [-40, 60]}],
    )


MESHES: dict[str, Any] = {
    "sphere": lambda: builtin_mesh("sphere"),
    "torus": lambda: builtin_mesh("torus"),
    "plane": lambda: builtin_mesh("plane"),
    "octahedron.obj": lambda: load_obj(DATA / "octahedron.obj"),
}


def gpu_points(setup: MappingSetup, positions: np.ndarray) -> np.ndarray:
    """Noise points as ``shaders/material.glsl`` computes them: ``q = c_frac + x * (k / s)``
    in float32 cell units, then split into cell and frac."""
    cells, fracs = split_coordinates(setup.center, setup.params.cell_size)
    scale = np.float32(setup.object_scale / setup.params.cell_size)
    q = fracs.astype(np.float32) + positions.astype(np.float32) * scale
    base = np.floor(q)
    return (cells + base.astype(np.float64) + (q - base).astype(np.float64)) * (
        setup.params.cell_size
    )


def gpu_uv_points(setup: MappingSetup, uvs: np.ndarray) -> np.ndarray:
    """Noise points of the periodic uv mapping as ``shaders/material.glsl`` forms them:
    ``q = c_frac + uv * (uv_scale * k)`` in float32 periodic cell units, split into cell and
    frac (the point up to whole periods, which the periodic noise does not see)."""
    cells, fracs, uv_to_cells = shader_cells(setup)
    q = fracs.astype(np.float32) + uvs.astype(np.float32) * uv_to_cells.astype(np.float32)
    base = np.floor(q)
    sides = np.array([setup.params.axis_cell_size(axis) for axis in (0, 1)])
    return (cells + base.astype(np.float64) + (q - base).astype(np.float64)) * sides


def compare(gpu: np.ndarray, cpu: np.ndarray) -> tuple[float, float]:
    difference = np.abs(gpu.astype(np.float64) - cpu.astype(np.float64))
    outliers = float(np.mean(difference > TOLERANCE))
    inliers = difference[difference <= TOLERANCE]
    return float(inliers.max(initial=0.0)), outliers


@pytest.mark.parametrize(
    ("spec_name", "mapping", "mesh_name"),
    [
        ("solid-isotropic", "solid", "sphere"),
        ("solid-isotropic", "surface", "sphere"),
        ("band-surface", "surface", "torus"),
        ("stripes", "surface", "sphere"),
        ("stripes", "solid", "torus"),
        ("lagae-demo", "surface", "sphere"),  # window centre (128, 128): offsets in cells
    ],
)
def test_gpu_matches_reference_on_mesh_points(
    preview_renderer: MaterialPreviewRenderer, spec_name: str, mapping: str, mesh_name: str
) -> None:
    spec = band_surface() if spec_name == "band-surface" else preset(spec_name)
    mesh = MESHES[mesh_name]()
    samples = preview_renderer.render_values(spec, mesh, mapping, 80, OrbitCamera(yaw=40.0))
    assert samples.mask.mean() > 0.3
    rows, cols = np.nonzero(samples.mask)
    pick = np.arange(0, len(rows), 3)  # a third of the object pixels
    rows, cols = rows[pick], cols[pick]
    setup = mapping_setup(spec, mesh, mapping)
    cpu = reference_values(
        setup,
        samples.position[rows, cols].astype(np.float64),
        samples.normal[rows, cols].astype(np.float64),
    )
    assert np.std(cpu) > 0.3  # a real pattern, not a constant
    worst, outliers = compare(samples.noise[rows, cols], cpu)
    assert worst < TOLERANCE
    assert outliers <= MAX_OUTLIER_FRACTION
    # With the noise point formed as the shader forms it (float32 cell units), even the
    # truncation-boundary pixels agree: every pixel within the tolerance.
    exact = evaluate_points(
        setup.params,
        gpu_points(setup, samples.position[rows, cols]),
        samples.normal[rows, cols].astype(np.float64) if setup.params.surface else None,
    )
    assert np.abs(samples.noise[rows, cols] - exact).max() < TOLERANCE
    assert np.all(samples.noise[~samples.mask] == 0.0)
    lengths = np.linalg.norm(samples.normal[samples.mask], axis=1)
    assert np.allclose(lengths, 1.0, atol=1e-5)


def test_uv_mapping_matches_reference_on_the_plane(
    preview_renderer: MaterialPreviewRenderer,
) -> None:
    spec = preset("wood-grain")
    mesh = plane()
    samples = preview_renderer.render_values(spec, mesh, "uv", 80, OrbitCamera(yaw=0, pitch=0))
    rows, cols = np.nonzero(samples.mask)
    position = samples.position[rows, cols].astype(np.float64)
    half = float(np.abs(mesh.positions).max())
    uvs = position[:, :2] / (2.0 * half) + 0.5  # the plane's parametrisation
    cpu = reference_values(mapping_setup(spec, mesh, "uv"), position, uvs=uvs)
    worst, outliers = compare(samples.noise[rows, cols], cpu)
    assert worst < TOLERANCE
    assert outliers <= MAX_OUTLIER_FRACTION


@pytest.mark.parametrize(
    ("spec_name", "mesh_name"),
    [
        ("tileable-stone-floor", "torus"),
        ("tileable-wood-planks", "sphere"),
        ("tileable-fabric", "plane"),
        ("tileable-brushed-metal", "octahedron.obj"),
    ],
)
def test_periodic_uv_mapping_matches_reference(
    preview_renderer: MaterialPreviewRenderer, spec_name: str, mesh_name: str
) -> None:
    """CPU/GPU parity of a periodic design's uv mapping (the bake's mapping, the periodic
    noise), at the texture coordinates the GPU interpolated: as for the other mappings,
    within the tolerance but for 0.1 % truncation-edge pixels, and at every pixel for the
    noise point formed as the shader forms it (float32 periodic cell units)."""
    spec = preset(spec_name)
    assert spec.view.periodic
    mesh = MESHES[mesh_name]()
    samples = preview_renderer.render_values(spec, mesh, "uv", 80, OrbitCamera(yaw=-20.0))
    assert samples.mask.mean() > 0.2
    rows, cols = np.nonzero(samples.mask)
    uvs = samples.uv[rows, cols].astype(np.float64)
    setup = mapping_setup(spec, mesh, "uv")
    assert setup.params.periodic
    cpu = reference_values(setup, samples.position[rows, cols].astype(np.float64), uvs=uvs)
    assert np.std(cpu) > 0.3
    worst, outliers = compare(samples.noise[rows, cols], cpu)
    assert worst < TOLERANCE
    assert outliers <= MAX_OUTLIER_FRACTION
    exact = evaluate_points(setup.params, gpu_uv_points(setup, samples.uv[rows, cols]))
    assert np.abs(samples.noise[rows, cols] - exact).max() < TOLERANCE


def test_whole_uv_shifts_change_nothing_for_a_periodic_design(
    preview_renderer: MaterialPreviewRenderer,
) -> None:
    """The torus with its texture coordinates moved by whole UV units, (u + 1, v - 2), shows
    a periodic design as before: the same noise up to the float32 rounding of the larger
    interpolated uv (up to 4e-6 UV units at |uv| ~ 2, i.e. 1e-5 noise units, times the
    noise's gradient, ~400 per noise unit for the preset's finest band of 64 cycles: within
    1e-2 everywhere, 1e-3 at 99 % of the pixels; measured 0.008 and 99.95 %), and the same
    shaded image, bump normals included (within 1 level at 99.9 % of the pixels, 2
    everywhere; measured 1 level at most). So the finite-difference normals at u -> 1 are
    those at u -> 0 continued: nothing changes at the seam. A non-periodic design changes
    everywhere (the check can fail)."""
    spec = preset("tileable-stone-floor")
    mesh = builtin_mesh("torus")
    moved = dataclasses.replace(mesh, uvs=mesh.uvs + np.array([1.0, -2.0], dtype=np.float32))
    camera = OrbitCamera(yaw=10.0, pitch=25.0, distance=3.0)
    before = preview_renderer.render_values(spec, mesh, "uv", 96, camera)
    after = preview_renderer.render_values(spec, moved, "uv", 96, camera)
    np.testing.assert_array_equal(before.mask, after.mask)
    noise_change = np.abs(after.noise - before.noise)[before.mask]
    assert float(noise_change.max()) <= 1e-2 and float(np.mean(noise_change <= 1e-3)) >= 0.99
    shaded = preview_renderer.render(spec, mesh, "uv", 96, camera).astype(int)
    difference = np.abs(preview_renderer.render(spec, moved, "uv", 96, camera) - shaded)
    assert float(np.mean(difference <= 1)) >= 0.999 and int(difference.max()) <= 2
    plain = replace(spec, view={**spec.view.model_dump(mode="json"), "periodic": False})
    changed = preview_renderer.render(plain, moved, "uv", 96, camera).astype(int)
    unchanged = preview_renderer.render(plain, mesh, "uv", 96, camera)
    assert float(np.abs(changed - unchanged)[before.mask].mean()) > 5.0


# --------------------------------------------------------------------------------------------
# The torus's UV seams (periodic designs)
#
# The torus (segments 128, rings 48) has its u seam on the meridian facing +z (u = 0 / 1) and
# its v seam on the outer equator (v = 0 / 1). A pixel pair straddling a seam is compared with
# pairs straddling the neighbouring mesh lines u = j / 128 (v = j / 48), j = +-1 .. +-4: the
# seam is itself such a line, and the tessellation's kink makes a pair across any of them
# differ a little more than a pair inside a quad, so lines, not arbitrary pairs, are the fair
# controls. Statistic: the mean squared difference (msd) of the pairs across each line
# (pixel neighbours along image rows for the u seam, columns for the v seam; both pixels at
# least 2 pixels inside the silhouette; pooled over 4 fixed seeds), whose log varies smoothly
# with the view angle across the lines: a straight line is fitted to log msd of the 8
# neighbours, and the score is the seam's residual in units of the neighbours' residual
# spread (6 degrees of freedom). Seamless, the seam is one more line: |score| < 4 (a t_6
# variable exceeds 4 with probability 0.007; measured -1.35 .. -0.08 over the four tileable
# presets, both seams, noise and shading). With a seam the two sides are independent noise:
# the same renders with ``periodic: false`` score 54 (u) and 26 (v) on the noise of the
# stone-floor preset used here (isotropic, so both seams cut across its features) and 12 on
# the shading. (The other presets' v seam scores only 2.6 - 5.3 without periodicity: their
# msd varies much more from line to line along their stripes; hence the stone floor here.)


SEAM_CAMERAS = {
    0: OrbitCamera(yaw=4.0, pitch=20.0, distance=2.6),  # the u seam near the image's centre
    1: OrbitCamera(yaw=30.0, pitch=6.0, distance=2.0),  # the v seam across the middle
}
SEAM_LINES = (128, 48)  # the torus's segments and rings: mesh lines in u and v
SEAM_SIZES = {0: (144, 256), 1: (256, 256)}  # (width, height): the seam and its neighbours
SEAM_SEEDS = range(4)
SEAM_NEIGHBOURS = np.array([j for j in range(-4, 5) if j != 0])


def line_differences(
    values: np.ndarray, uv: np.ndarray, mask: np.ndarray, axis: int, lines: np.ndarray
) -> list[np.ndarray]:
    """Squared differences of neighbour pixels whose uv[axis] straddles each line (mod 1).

    Pairs are along image rows for axis 0 and columns for axis 1; both pixels 2 pixels inside
    the mesh; pairs whose uv changes by more than 0.02 (a silhouette, or the other seam) are
    left out.
    """
    inner = binary_erosion(mask, iterations=2)
    values, coordinate, other = values, uv[..., axis], uv[..., 1 - axis]
    if axis == 1:
        values, coordinate, other, inner = values.T, coordinate.T, other.T, inner.T
    both = inner[:, :-1] & inner[:, 1:]
    first = coordinate[:, :-1][both].astype(np.float64)
    step = (coordinate[:, 1:][both] - first + 0.5) % 1.0 - 0.5  # wrapped across the seam
    close = (np.abs(step) < 0.02) & (np.abs(other[:, 1:] - other[:, :-1])[both] < 0.02)
    low, high = np.minimum(first, first + step), np.maximum(first, first + step)
    squared = (values[:, :-1][both].astype(np.float64) - values[:, 1:][both]) ** 2
    result = []
    for line in lines:
        image = line + np.ceil(low - line)  # the line's image mod 1 at or above `low`
        result.append(squared[close & (image > low) & (image <= high)])
    return result


def seam_score(msd: np.ndarray) -> float:
    """Residual of log msd at the seam (index 4) from the line through its 8 neighbours, in
    units of their residual standard deviation."""
    logs = np.log(msd)
    neighbours = np.delete(logs, 4)
    fit = np.polyfit(SEAM_NEIGHBOURS, neighbours, 1)
    spread = np.std(neighbours - np.polyval(fit, SEAM_NEIGHBOURS), ddof=2)
    return float((logs[4] - np.polyval(fit, 0.0)) / spread)


@pytest.fixture(scope="module")
def seam_scores(preview_renderer: MaterialPreviewRenderer) -> dict[tuple[str, bool, int], float]:
    """Scores of the stone-floor preset's torus seams: (quantity, periodic, axis) -> score,
    quantity "noise" (render_values) or "shading" (the shaded image's luminance with a
    constant albedo and roughness, so only the bump normals from the finite differences of
    lib/noise_fd.glsl vary; u seam only)."""
    base = preset("tileable-stone-floor")
    mesh = builtin_mesh("torus")
    scores = {}
    for periodic in (True, False):
        spec = replace(
            base,
            view={**base.view.model_dump(mode="json"), "periodic": periodic},
            material={
                **base.material.model_dump(mode="json"),
                "albedo": "#a0a0a0",
                "roughness": [0.6, 0.6],
                "metalness": [0.0, 0.0],
            },
        )
        for axis, camera in SEAM_CAMERAS.items():
            lines = np.arange(-4, 5) / SEAM_LINES[axis]
            pooled: dict[str, list[list[np.ndarray]]] = {"noise": [], "shading": []}
            for seed in SEAM_SEEDS:
                seeded = replace(spec, seed=seed)
                size = SEAM_SIZES[axis]
                samples = preview_renderer.render_values(seeded, mesh, "uv", size, camera)
                pooled["noise"].append(
                    line_differences(samples.noise, samples.uv, samples.mask, axis, lines)
                )
                if axis == 0:
                    # point samples: the footprint filter (on by default) also blurs the
                    # non-periodic design's seam (score 5 instead of 12), blunting the check
                    image = preview_renderer.render(
                        seeded, mesh, "uv", size, camera, antialias=False
                    )
                    luminance = image.astype(np.float64).mean(axis=2) / 255.0
                    pooled["shading"].append(
                        line_differences(luminance, samples.uv, samples.mask, axis, lines)
                    )
            for quantity, per_seed in pooled.items():
                if not per_seed:
                    continue
                counts = [sum(len(d[index]) for d in per_seed) for index in range(len(lines))]
                assert min(counts) >= 200, counts  # every line well sampled
                msd = np.array(
                    [np.mean(np.concatenate([d[i] for d in per_seed])) for i in range(len(lines))]
                )
                scores[(quantity, periodic, axis)] = seam_score(msd)
    return scores


@pytest.mark.slow
@pytest.mark.parametrize("axis", [0, 1])
def test_periodic_design_has_no_uv_seam_on_the_torus(
    seam_scores: dict[tuple[str, bool, int], float], axis: int
) -> None:
    """The noise across the torus's u (v) seam differs like the noise across its neighbouring
    mesh lines for a periodic design, and by far more with ``periodic: false`` (see above)."""
    assert abs(seam_scores[("noise", True, axis)]) < 4.0, seam_scores
    assert seam_scores[("noise", False, axis)] > 12.0, seam_scores  # measured 54, 26


@pytest.mark.slow
def test_periodic_design_has_no_uv_seam_in_the_shading(
    seam_scores: dict[tuple[str, bool, int], float],
) -> None:
    """The same check on the shaded image with only the bump varying: the finite-difference
    normals are seamless too (the non-periodic noise's normals jump: score 12)."""
    assert abs(seam_scores[("shading", True, 0)]) < 4.0, seam_scores
    assert seam_scores[("shading", False, 0)] > 8.0, seam_scores  # measured 12


def test_plane_surface_noise_is_the_designer_surface_view(
    preview_renderer: MaterialPreviewRenderer,
) -> None:
    """On the plane facing +z, surface noise is the spec's surface slice z = view.z."""
    spec = band_surface()
    samples = preview_renderer.render_values(spec, plane(), "surface", 48, OrbitCamera(0, 0))
    rows, cols = np.nonzero(samples.mask)
    setup = mapping_setup(spec, plane(), "surface")
    points = setup.center + setup.object_scale * samples.position[rows, cols].astype(np.float64)
    from designer.api import evaluate

    expected = evaluate(spec, points[:, :2])  # (N, 2) points: the plane z = view.z, normal +z
    assert np.abs(samples.noise[rows, cols] - expected).max() < TOLERANCE


# --------------------------------------------------------------------------------------------
# Shaded images


@pytest.fixture(scope="module")
def images(preview_renderer: MaterialPreviewRenderer) -> dict[tuple[str, str], np.ndarray]:
    spec = band_surface()  # directions off the xy plane: surface differs from solid on a plane
    return {
        (mesh_name, mapping): preview_renderer.render(spec, make(), mapping, 64)
        for mesh_name, make in MESHES.items()
        for mapping in MAPPINGS
    }


@pytest.mark.parametrize("mesh_name", list(MESHES))
@pytest.mark.parametrize("mapping", MAPPINGS)
def test_preview_is_not_degenerate(
    images: dict[tuple[str, str], np.ndarray], mesh_name: str, mapping: str
) -> None:
    image = images[(mesh_name, mapping)]
    assert image.shape == (64, 64, 3) and image.dtype == np.uint8
    background = np.round(np.array(BACKGROUND) * 255).astype(np.uint8)
    assert np.array_equal(image[0, 0], background)  # a corner is background
    on_object = np.any(np.abs(image.astype(int) - background) > 2, axis=2)
    assert 0.1 < on_object.mean() < 0.95
    assert image[on_object].std() > 10.0  # a pattern, not a flat colour


@pytest.mark.parametrize("mesh_name", list(MESHES))
def test_the_three_mappings_differ(
    images: dict[tuple[str, str], np.ndarray], mesh_name: str
) -> None:
    shown = [images[(mesh_name, mapping)].astype(np.float64) for mapping in MAPPINGS]
    for first in range(3):
        for second in range(first + 1, 3):
            assert np.abs(shown[first] - shown[second]).mean() > 2.0


def test_surface_equals_solid_on_the_plane_for_planar_directions(
    preview_renderer: MaterialPreviewRenderer,
) -> None:
    """A 2D spec's directions lie in the xy plane, so on the plane z = 0 projecting them into
    the tangent plane changes nothing: surface and solid noise are the same image there
    (and differ from UV-mapped 2D noise, a different impulse process)."""
    spec, mesh = preset("stripes"), builtin_mesh("plane")
    uv, surface, solid = (preview_renderer.render(spec, mesh, m, 48) for m in MAPPINGS)
    assert np.array_equal(surface, solid)
    assert np.abs(uv.astype(int) - surface.astype(int)).mean() > 2.0


def test_comparison_is_the_three_renders_side_by_side(
    preview_renderer: MaterialPreviewRenderer, checked_gl: Any
) -> None:
    spec, mesh = preset("wood-grain"), builtin_mesh("sphere")
    framebuffer = checked_gl.fbo
    strip = preview_renderer.render_comparison(spec, mesh, 40)
    assert checked_gl.fbo == framebuffer  # the bound framebuffer is restored
    assert strip.shape == (40, 120, 3)
    for index, mapping in enumerate(MAPPINGS):
        panel = preview_renderer.render(spec, mesh, mapping, 40)
        assert np.array_equal(strip[:, 40 * index : 40 * (index + 1)], panel)


def test_material_channels_change_the_image(preview_renderer: MaterialPreviewRenderer) -> None:
    spec, mesh = preset("stripes"), builtin_mesh("sphere")
    # point samples: at 48 pixels the footprint filter (on by default) fades these fine
    # stripes, and with them the bump, to their mean
    base = preview_renderer.render(spec, mesh, "surface", 48, antialias=False).astype(np.float64)

    def changed(**material: Any) -> float:
        edited = replace(spec, material={**spec.material.model_dump(mode="json"), **material})
        image = preview_renderer.render(edited, mesh, "surface", 48, antialias=False)
        image = image.astype(np.float64)
        return float(np.abs(image - base).mean())

    assert changed(height=0.0) > 0.3  # the bump shading
    assert changed(metalness=[1.0, 1.0]) > 2.0
    assert changed(roughness=[0.05, 0.05]) > 0.5
    flat = replace(spec, material={"albedo": "#808080", "height": 0.0})
    grey = preview_renderer.render(flat, mesh, "surface", 48)
    assert np.ptp(grey[24, 20:28, 0].astype(int) - grey[24, 20:28, 2].astype(int)) < 8


def test_render_size_and_camera(preview_renderer: MaterialPreviewRenderer) -> None:
    spec, mesh = preset("stripes"), builtin_mesh("torus")
    wide = preview_renderer.render(spec, mesh, "solid", (80, 40))
    assert wide.shape == (40, 80, 3)
    front = preview_renderer.render(spec, mesh, "solid", 40, OrbitCamera(yaw=0, pitch=0))
    top = preview_renderer.render(spec, mesh, "solid", 40, OrbitCamera(yaw=0, pitch=80))
    assert np.abs(front.astype(int) - top.astype(int)).mean() > 5.0
    with pytest.raises(ValueError, match="size"):
        preview_renderer.render(spec, mesh, "solid", 0)
    with pytest.raises(ValueError, match="mapping"):
        preview_renderer.render(spec, mesh, "cube", 16)


def test_mesh_buffers_are_cached_and_released(gl_context: Any) -> None:
    renderer = MaterialPreviewRenderer(gl_context)
    spec = preset("stripes")
    meshes: list[Mesh] = [builtin_mesh("plane") for _ in range(6)]
    for mesh in meshes:
        renderer.render(spec, mesh, "uv", 8)
    assert len(renderer._meshes) <= 4
    renderer.release()
    assert gl_context.error == "GL_NO_ERROR"
