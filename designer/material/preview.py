"""Offscreen material preview: a spec's noise on a mesh, shaded as a PBR material.

:class:`MaterialPreviewRenderer` draws a :class:`~designer.material.meshes.Mesh` with
``shaders/material.glsl`` into an offscreen framebuffer (4x MSAA where available) and reads
it back as an sRGB ``uint8`` image. The noise is mapped onto the object in one of three ways
(:data:`designer.spec.MAPPINGS`): ``"uv"`` (the spec's 2D noise through texture
coordinates), ``"surface"`` (setup-free surface noise) and ``"solid"`` (solid noise); see
:class:`designer.spec.Material` for the geometry (object centre at the centre of the view
window, at ``view.z``; ``k = scale * (x1 - x0) / 2`` noise units per object unit).

The pure functions :func:`mapping_setup`, :func:`noise_points` and :func:`reference_values`
describe the same mapping on the CPU (numpy reference) for checking the GPU values.

Displacement (``material.displacement``, contract *Displacement*): besides the bump-only
shading (``method="bump"``) the preview moves the geometry to ``p + A (n(p) - midlevel) nu``
(``shaders/material_displaced.glsl``, :data:`DISPLACEMENT_METHODS`): ``"tessellated"`` by
GPU tessellation (the level from each edge's screen length, :attr:`MaterialPreviewRenderer.
pixels_per_edge`), ``"per-pixel"`` by relief mapping on the undivided mesh
(:mod:`designer.material.relief`). Both shade with the analytic gradient of the noise and are
point-sampled (4x MSAA, no footprint filtering). :meth:`MaterialPreviewRenderer.
tessellated_vertices` reads the tessellated vertices back and :meth:`~MaterialPreviewRenderer.
tessellated_primitives` counts the triangles, for tests.

Periodic designs (``view.periodic``) in the ``"uv"`` mapping use the baked texture set's
mapping (:mod:`designer.baking`): texture coordinate ``(u, v)`` (OpenGL / OBJ convention, v up;
glTF's ``TEXCOORD_0`` is ``(u, 1 - v)``) is the noise point
``(x0, y0) + uv_scale * (u P_x, v P_y)``, one period ``P`` of the window per UV unit
(``uv_scale`` repeats), evaluated with the exact periodic noise. So the noise is continuous
across every UV seam where u (or v) jumps by a whole number of UV units (the torus at u = 0 / 1
and v = 0 / 1, the sphere's back meridian) when ``uv_scale`` is a whole number; a fractional
``uv_scale`` shows a seam there, as a baked texture repeated a fractional number of times
would. The ``"surface"`` and ``"solid"`` mappings and non-periodic designs are unchanged (3D
points have no window to repeat).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..colormap import lookup, srgb_to_linear
from ..fields import local_design
from ..gpu.context import in_own_context
from ..params import NoiseParams, noise_params, split_axis, split_coordinates
from ..reference import evaluate_points
from ..spec import CURRENT_VERSION, MAPPINGS, NoiseSpec, replace
from .camera import OrbitCamera
from .meshes import Mesh
from .relief import RELIEF_SIGMAS, relief_layer, vertex_shape_tensors

if TYPE_CHECKING:
    import moderngl

__all__ = [
    "BACKGROUND",
    "DISPLACEMENT_METHODS",
    "Lighting",
    "MappingSetup",
    "MaterialPreviewRenderer",
    "MeshSamples",
    "PreviewFrame",
    "TessellatedVertices",
    "mapping_setup",
    "mapping_spec",
    "noise_points",
    "reference_values",
    "shader_cells",
]

BACKGROUND = (0.16, 0.17, 0.19)
"""Background colour of previews, sRGB in [0, 1]."""

_PROGRAM = "material.glsl"
_DISPLACED_PROGRAM = "material_displaced.glsl"
DISPLACEMENT_METHODS = ("bump", "tessellated", "per-pixel")
"""How the preview shows ``material.displacement``: ``"bump"`` only shades (the silhouette
stays), ``"tessellated"`` and ``"per-pixel"`` move the surface (module docstring)."""
_METHOD_DEFINES = {"tessellated": "DISPLACE_TESSELLATED", "per-pixel": "DISPLACE_PER_PIXEL"}
_BINDING_RECORD_COUNT = 4  # GnDisplacedCount of shaders/material_displaced.glsl
_BINDING_RECORDS = 5  # GnDisplacedRecords
_BINDING_POISSON = 0  # GN_BINDING_POISSON of shaders/lib/poisson.glsl
_BINDING_REGIONS = 1  # GN_BINDING_REGIONS of shaders/lib/regions.glsl
_COLORMAP_BINDING = 2
_FD_FRACTION = 0.05  # finite-difference step: this fraction of the shortest period
_MAX_FD_STEP = 0.01  # object units


@dataclass(frozen=True)
class Lighting:
    """Lights of the preview (linear RGB radiance, directions towards the lights, world).

    Attributes
    ----------
    directions : ((float, float, float), (float, float, float))
        Unit vectors towards the key and fill lights.
    colours : ((float, float, float), (float, float, float))
        Their radiance (irradiance at normal incidence), linear RGB.
    sky, ground : (float, float, float)
        Hemisphere ambient radiance above and below, linear RGB.
    """

    directions: tuple[tuple[float, float, float], tuple[float, float, float]] = (
        (0.48, 0.64, 0.6),
        (-0.8, 0.1, 0.59),
    )
    colours: tuple[tuple[float, float, float], tuple[float, float, float]] = (
        (2.6, 2.45, 2.25),
        (0.35, 0.42, 0.55),
    )
    sky: tuple[float, float, float] = (0.30, 0.33, 0.38)
    ground: tuple[float, float, float] = (0.08, 0.07, 0.06)


# --------------------------------------------------------------------------------------------
# The mapping (pure numpy)


def mapping_spec(spec: NoiseSpec, mapping: str) -> NoiseSpec:
    """The spec whose noise a mapping evaluates.

    ``"uv"`` evaluates 2D noise (a solid or surface spec's regions used as 2D, elevation
    ignored); ``"surface"`` and ``"solid"`` evaluate 3D noise of that dimension (a 2D spec's
    regions with elevation 0; a 2D spec that varies across the plane, version 4, shows its
    design frozen at the centre of ``view.window``, since 3D noise takes no variation).

    Raises
    ------
    ValueError
        For a mapping not in :data:`designer.spec.MAPPINGS`.
    """
    if mapping not in MAPPINGS:
        raise ValueError(f"mapping: {mapping!r} is not allowed; expected {', '.join(MAPPINGS)}")
    dimension = "2d" if mapping == "uv" else mapping
    if spec.dimension == dimension:
        return spec
    if dimension != "2d" and spec.has_variation:
        x0, y0, x1, y1 = spec.view.window
        frozen = local_design(spec, (0.5 * (x0 + x1), 0.5 * (y0 + y1)))
        spec = (
            frozen
            if frozen is not None
            else replace(
                spec,
                variation=None,
                regions=[
                    {**region.model_dump(mode="json"), "mask": None} for region in spec.regions
                ],
            )
        )
    return replace(spec, dimension=dimension)


@dataclass(frozen=True)
class MappingSetup:
    """How a spec's noise is placed on a mesh for one mapping.

    Attributes
    ----------
    mapping : str
        ``"uv"``, ``"surface"`` or ``"solid"``.
    spec : NoiseSpec
        The spec evaluated (:func:`mapping_spec`).
    params : NoiseParams
        Its evaluation parameters.
    center : ndarray of float64, shape (D,)
        Noise point of the object's centre (D = 3), noise units; for ``"uv"`` (D = 2) the
        noise point at ``uv = (uv_origin, uv_origin)``: the window's centre, or for a
        periodic design its corner ``(x0, y0)``.
    object_scale : float
        ``k``, noise units per object unit.
    uv_scale : ndarray of float64, shape (2,)
        Noise units per UV unit along u and v (``"uv"``): ``uv_scale * k * mesh.uv_extent``,
        or for a periodic design ``uv_scale * P`` (one period per UV unit).
    fd_step : float
        Finite-difference step of the bump gradient, object units.
    uv_origin : float
        The UV coordinate (along u and v) of ``center`` for ``"uv"``: 0.5, or 0.0 for a
        periodic design (the bake's mapping: uv (0, 0) is the window's corner).
    """

    mapping: str
    spec: NoiseSpec
    params: NoiseParams
    center: NDArray[np.float64]
    object_scale: float
    uv_scale: NDArray[np.float64]
    fd_step: float
    uv_origin: float = 0.5

    @property
    def periodic_uv(self) -> bool:
        """True when the ``"uv"`` mapping evaluates the periodic noise (a periodic design)."""
        return self.mapping == "uv" and self.params.periodic


def mapping_setup(spec: NoiseSpec, mesh: Mesh, mapping: str) -> MappingSetup:
    """Derive the placement of ``spec``'s noise on ``mesh`` (see the module docstring).

    Parameters
    ----------
    spec : NoiseSpec
    mesh : Mesh
    mapping : {"uv", "surface", "solid"}

    Returns
    -------
    MappingSetup

    Notes
    -----
    A periodic design in the ``"uv"`` mapping gets the periodic parameters and the bake's
    mapping (module docstring); every other case evaluates the non-periodic noise (the 3D
    mappings have no window to repeat).
    """
    evaluated = mapping_spec(spec, mapping)
    x0, y0, x1, y1 = spec.view.window
    material = spec.material
    k = material.scale * (x1 - x0) / 2.0
    top = max(region.frequency[1] for region in evaluated.regions) + evaluated.kernel.bandwidth
    if mapping == "uv" and spec.view.periodic:  # the bake's mapping, the exact periodic noise
        uv_period = material.uv_scale * np.asarray(spec.view.period, dtype=np.float64)
        extent = np.asarray(mesh.uv_extent, dtype=np.float64)
        # cycles per object unit: cycles per UV unit over object units per UV unit
        per_uv_object = top * float(np.max(uv_period / extent))
        return MappingSetup(
            mapping=mapping,
            spec=evaluated,
            params=noise_params(evaluated, periodic=True),
            center=np.array([x0, y0], dtype=np.float64),
            object_scale=k,
            uv_scale=uv_period,
            fd_step=min(_MAX_FD_STEP, _FD_FRACTION / per_uv_object),
            uv_origin=0.0,
        )
    params = noise_params(evaluated, periodic=False)  # 3D points, or a non-periodic design
    center3 = np.array([(x0 + x1) / 2.0, (y0 + y1) / 2.0, spec.view.z])
    center = center3[:2] if mapping == "uv" else center3
    uv_scale = material.uv_scale * k * np.asarray(mesh.uv_extent, dtype=np.float64)
    per_object = top * k * (material.uv_scale if mapping == "uv" else 1.0)
    fd_step = min(_MAX_FD_STEP, _FD_FRACTION / per_object)
    return MappingSetup(
        mapping=mapping,
        spec=evaluated,
        params=params,
        center=center,
        object_scale=k,
        uv_scale=uv_scale,
        fd_step=fd_step,
    )


def noise_points(
    setup: MappingSetup, positions: ArrayLike, uvs: ArrayLike | None = None
) -> NDArray[np.float64]:
    """Noise-unit points of object points (3D mappings) or texture coordinates (``"uv"``).

    Parameters
    ----------
    setup : MappingSetup
    positions : array_like of float, shape (N, 3)
        Object-space points, object units.
    uvs : array_like of float, shape (N, 2), optional
        Texture coordinates; required for ``"uv"``.

    Returns
    -------
    points : ndarray of float64, shape (N, 3) or (N, 2) for ``"uv"``
        ``c + k x``, or ``center + (uv - uv_origin) * uv_scale`` for ``"uv"``: the window's
        centre at uv 0.5, or for a periodic design ``(x0, y0) + uv * material.uv_scale * P``.
    """
    if setup.mapping == "uv":
        if uvs is None:
            raise ValueError("uvs: required for the 'uv' mapping")
        uv = np.asarray(uvs, dtype=np.float64)
        return setup.center + (uv - setup.uv_origin) * setup.uv_scale
    return setup.center + setup.object_scale * np.asarray(positions, dtype=np.float64)


def reference_values(
    setup: MappingSetup,
    positions: ArrayLike,
    normals: ArrayLike | None = None,
    uvs: ArrayLike | None = None,
) -> NDArray[np.float32]:
    """The numpy reference's noise at mesh points, for checking :meth:`render_values`.

    Parameters
    ----------
    setup : MappingSetup
    positions : array_like of float, shape (N, 3)
        Object-space points.
    normals : array_like of float, shape (N, 3), optional
        Unit normals (``"surface"``; default +z).
    uvs : array_like of float, shape (N, 2), optional
        Texture coordinates (``"uv"``).

    Returns
    -------
    values : ndarray of float32, shape (N,)
    """
    points = noise_points(setup, positions, uvs)
    return evaluate_points(setup.params, points, normals if setup.params.surface else None)


def shader_cells(
    setup: MappingSetup,
) -> tuple[NDArray[np.int64], NDArray[np.float32], NDArray[np.float64]]:
    """The cell-unit form of the mapping that ``shaders/material.glsl`` receives.

    Parameters
    ----------
    setup : MappingSetup

    Returns
    -------
    cells : ndarray of int64, shape (D,)
        Cell of ``setup.center`` (``u_center_cell``); for the periodic ``"uv"`` mapping the
        periodic cell (side ``P / k``) taken modulo ``k``, in ``0 .. k - 1``.
    fractions : ndarray of float32, shape (D,)
        Its position in that cell, cell units in [0, 1) (``u_center_frac``).
    uv_to_cells : ndarray of float64, shape (2,)
        Cells per UV unit (``u_uv_to_cells``): ``uv_scale / s``, or for the periodic
        ``"uv"`` mapping ``material.uv_scale * k`` periodic cells (a whole number of cells
        per period exactly, so that u and u + 1 land on the same cell and fraction).
    """
    params = setup.params
    if setup.periodic_uv:
        assert params.period_cells is not None
        splits = [split_axis(params, axis, setup.center[axis : axis + 1]) for axis in (0, 1)]
        period_cells = np.asarray(params.period_cells, dtype=np.int64)
        cells = np.concatenate([c for c, _ in splits]) % period_cells
        fractions = np.concatenate([f for _, f in splits]).astype(np.float32)
        uv_scale = setup.spec.material.uv_scale
        return cells, fractions, uv_scale * period_cells.astype(np.float64)
    cells, fractions = split_coordinates(setup.center, params.cell_size)
    return cells, fractions, setup.uv_scale / params.cell_size


# --------------------------------------------------------------------------------------------
# Rendering


# (mapping, values output, library switches, displacement method)
_ProgramKey = tuple[str, bool, tuple[str, ...], str]
FOOTPRINT_REACH = {"uv": 6, "3d": 3}
"""Cells per axis the footprint-filtered kernels may reach (``lib/footprint.glsl``): beyond
that (far or grazing views) they are cut at the envelope level that fits."""
_PROBE_PARAMS = noise_params(
    NoiseSpec.model_validate(
        {
            "format": "gabor-noise-spec",
            "version": CURRENT_VERSION,
            "name": "probe",
            "regions": [{"frequency": [1, 1]}],
        }
    )
)  # sizes the uniform buffers (the blocks have a fixed size)


@dataclass(frozen=True)
class MeshSamples:
    """Per-pixel noise values of a mesh (:meth:`MaterialPreviewRenderer.render_values`).

    Attributes
    ----------
    noise : ndarray of float32, shape (H, W)
        The GPU noise ``n`` (0 off the mesh).
    position : ndarray of float32, shape (H, W, 3)
        Object-space point of each pixel centre.
    normal : ndarray of float32, shape (H, W, 3)
        Unit normal used there.
    mask : ndarray of bool, shape (H, W)
        True on the mesh.
    uv : ndarray of float32, shape (H, W, 2)
        Interpolated texture coordinate of each pixel centre (what the ``"uv"`` mapping
        evaluates; 0 off the mesh).

    Rows are top first, as an image is shown.
    """

    noise: NDArray[np.float32]
    position: NDArray[np.float32]
    normal: NDArray[np.float32]
    mask: NDArray[np.bool_]
    uv: NDArray[np.float32]


@dataclass(frozen=True)
class PreviewFrame:
    """A shaded preview and its coverage (:meth:`MaterialPreviewRenderer.render_frame`).

    Attributes
    ----------
    image : ndarray of uint8, shape (H, W, 3)
        sRGB, row 0 at the top; :data:`BACKGROUND` off the object.
    coverage : ndarray of float32, shape (H, W)
        Fraction of each pixel's samples on the object (0 to 1, in steps of 1/255).
    """

    image: NDArray[np.uint8]
    coverage: NDArray[np.float32]


@dataclass(frozen=True)
class TessellatedVertices:
    """The vertices the tessellation made (:meth:`MaterialPreviewRenderer.tessellated_vertices`).

    Attributes
    ----------
    base : ndarray of float32, shape (N, 3)
        The interpolated (undisplaced) point ``p`` of each, object units.
    normal : ndarray of float32, shape (N, 3)
        Its interpolated unit normal ``nu``.
    uv : ndarray of float32, shape (N, 2)
        Its interpolated texture coordinate.
    noise : ndarray of float32, shape (N,)
        The GPU's ``n(p)`` in the mapping.
    displaced : ndarray of float32, shape (N, 3)
        Where it was drawn: ``p + A (n - midlevel) nu``.
    total : int
        Vertices evaluated (more than ``N`` when the buffer was full).
    """

    base: NDArray[np.float32]
    normal: NDArray[np.float32]
    uv: NDArray[np.float32]
    noise: NDArray[np.float32]
    displaced: NDArray[np.float32]
    total: int


def _size(size: int | tuple[int, int]) -> tuple[int, int]:
    width, height = (size, size) if isinstance(size, int | np.integer) else size
    for label, value in (("width", width), ("height", height)):
        if (
            isinstance(value, bool)
            or not isinstance(value, int | np.integer)
            or not 1 <= value <= 8192
        ):
            raise ValueError(f"size: {label} {value!r} is out of range; allowed: 1 to 8192")
    return int(width), int(height)


def _set(program: moderngl.Program, name: str, value: Any) -> None:
    """Set a uniform if the program uses it (the linker drops unused ones)."""
    if name in program:
        program[name].value = value  # type: ignore[union-attr]


class MaterialPreviewRenderer:
    """Renders material previews offscreen with a moderngl context (OpenGL 4.3+).

    Parameters
    ----------
    ctx : moderngl.Context
        Headless (EGL) or a window's context; its bound framebuffer and flags are restored
        after every render.
    lighting : Lighting, optional
    pixels_per_edge : float
        Tessellated displacement: the screen length of one tessellated segment, pixels
        (each mesh edge gets ``length / pixels_per_edge`` segments, 1 to the GL maximum).
    relief_steps, relief_refine : int
        Per-pixel displacement: linear-search steps along the view ray at normal incidence
        (up to 2.5 times more at grazing incidence), then regula falsi steps. Keep their sum
        under about 40 on llvmpipe: it cuts every fragment's loops after 65535 iterations
        in all, and one noise evaluation takes a few hundred.

    Notes
    -----
    Programs (one per mapping, output and method) are compiled on first use and cached; the
    vertex buffers of the last few meshes are cached by identity. Call :meth:`release` when
    done.
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        lighting: Lighting | None = None,
        pixels_per_edge: float = 4.0,
        relief_steps: int = 14,
        relief_refine: int = 4,
    ) -> None:
        self.ctx = ctx
        ctx.__enter__()  # its buffers and textures below belong to the current context
        self.lighting = lighting if lighting is not None else Lighting()
        self.pixels_per_edge = float(pixels_per_edge)
        self.relief_steps = int(relief_steps)
        self.relief_refine = int(relief_refine)
        self._programs: dict[_ProgramKey, moderngl.Program] = {}
        self._meshes: dict[int, tuple[Mesh, moderngl.Buffer, moderngl.Buffer]] = {}
        self._curvatures: dict[int, moderngl.Buffer] = {}
        self._arrays: dict[tuple[int, _ProgramKey], moderngl.VertexArray] = {}
        from ..gpu.blocks import poisson_block, regions_block

        self._poisson = ctx.buffer(reserve=len(poisson_block(_PROBE_PARAMS)))
        self._regions = ctx.buffer(reserve=len(regions_block(_PROBE_PARAMS)))
        self._colormap = ctx.texture((256, 1), 4, dtype="f4")
        self._colormap.filter = (ctx.LINEAR, ctx.LINEAR)
        self._colormap.repeat_x = False
        self._colormap.repeat_y = False

    # -- resources ----------------------------------------------------------------------------

    def _program(self, key: _ProgramKey) -> moderngl.Program:
        if key not in self._programs:
            from ..gpu.shaderlib import compile_program

            mapping, values, switches, method = key
            defines: dict[str, Any] = {f"MAPPING_{mapping.upper()}": None}
            if values:
                defines["OUTPUT_VALUES"] = None
            if method != "bump":
                defines.update({"GN_GRADIENT": None, _METHOD_DEFINES[method]: None})
                defines["GN_RELIEF_SIGMAS"] = RELIEF_SIGMAS
            defines.update(dict.fromkeys(switches))
            if method == "bump":
                program = compile_program(self.ctx, _PROGRAM, defines, kind="render")
            else:
                program = compile_program(
                    self.ctx,
                    _DISPLACED_PROGRAM,
                    defines,
                    kind="tessellation" if method == "tessellated" else "render",
                )
            self._programs[key] = program  # type: ignore[assignment]
        return self._programs[key]

    def _vertex_array(self, mesh: Mesh, key: _ProgramKey) -> moderngl.VertexArray:
        mesh_key = id(mesh)
        if mesh_key not in self._meshes or self._meshes[mesh_key][0] is not mesh:
            if len(self._meshes) >= 4:
                self._forget_meshes()
            vbo = self.ctx.buffer(mesh.interleaved().tobytes())
            ibo = self.ctx.buffer(np.ascontiguousarray(mesh.indices, dtype=np.uint32).tobytes())
            self._meshes[mesh_key] = (mesh, vbo, ibo)
        array_key = (mesh_key, key)
        if array_key not in self._arrays:
            _, vbo, ibo = self._meshes[mesh_key]
            content: list[Any] = [
                (vbo, "3f 3f 2f 3f 3f", "in_position", "in_normal", "in_uv", "in_dpdu", "in_dpdv")
            ]
            if key[3] == "per-pixel":
                if mesh_key not in self._curvatures:
                    shape = vertex_shape_tensors(mesh.positions, mesh.normals, mesh.indices)
                    self._curvatures[mesh_key] = self.ctx.buffer(shape.tobytes())
                content.append(
                    (
                        self._curvatures[mesh_key],
                        "3f 3f",
                        "in_shape_diagonal",
                        "in_shape_off_diagonal",
                    )
                )
            self._arrays[array_key] = self.ctx.vertex_array(
                self._program(key), content, ibo, index_element_size=4, skip_errors=True
            )
        return self._arrays[array_key]

    def _forget_meshes(self) -> None:
        for array in self._arrays.values():
            array.release()
        self._arrays.clear()
        for _, vbo, ibo in self._meshes.values():
            vbo.release()
            ibo.release()
        self._meshes.clear()
        for buffer in self._curvatures.values():
            buffer.release()
        self._curvatures.clear()

    def release(self) -> None:
        """Free every GL object this renderer made."""
        self._forget_meshes()
        for program in self._programs.values():
            program.release()
        self._programs.clear()
        self._poisson.release()
        self._regions.release()
        self._colormap.release()

    # -- uniforms -----------------------------------------------------------------------------

    def _prepare(
        self,
        spec: NoiseSpec,
        mesh: Mesh,
        mapping: str,
        values: bool,
        camera: OrbitCamera,
        aspect: float,
        antialias: bool = False,
        footprint: ArrayLike | None = None,
        method: str = "bump",
        viewport: tuple[int, int] = (256, 256),
        record_capacity: int = 0,
    ) -> moderngl.VertexArray:
        from ..gpu.blocks import poisson_block, program_switches, regions_block, scalar_uniforms

        if method not in DISPLACEMENT_METHODS:
            raise ValueError(
                f"method: {method!r} is not allowed; expected {', '.join(DISPLACEMENT_METHODS)}"
            )
        setup = mapping_setup(spec, mesh, mapping)
        params = setup.params
        switches = set(program_switches(params))
        if antialias and method == "bump":
            switches.add("GN_FOOTPRINT")
        if record_capacity > 0:
            switches.add("DEBUG_VERTICES")
        key: _ProgramKey = (mapping, values, tuple(sorted(switches)), method)
        array = self._vertex_array(mesh, key)
        program = self._program(key)
        self._poisson.write(poisson_block(params))
        self._regions.write(regions_block(params))
        self._poisson.bind_to_uniform_block(_BINDING_POISSON)
        self._regions.bind_to_uniform_block(_BINDING_REGIONS)
        for name, value in scalar_uniforms(params).items():
            _set(program, name, value)
        cells, fracs, uv_to_cells = shader_cells(setup)
        cell3 = [int(c) for c in cells] + [0] * (3 - len(cells))
        frac3 = [float(f) for f in fracs] + [0.0] * (3 - len(fracs))
        _set(program, "u_center_cell", tuple(cell3))
        _set(program, "u_center_frac", tuple(frac3))
        _set(program, "u_object_to_cells", setup.object_scale / params.cell_size)
        _set(program, "u_uv_to_cells", tuple(float(v) for v in uv_to_cells))
        _set(program, "u_fd_step", setup.fd_step)
        if antialias:
            reach = FOOTPRINT_REACH["uv" if mapping == "uv" else "3d"]
            _set(program, "u_footprint_max_reach", reach)
            _set(program, "u_footprint_fixed", 0 if footprint is None else 1)
            fixed = np.zeros((3, 3))
            if footprint is not None:
                given = np.asarray(footprint, dtype=np.float64)
                dims = 2 if mapping == "uv" else 3
                if given.shape != (dims, dims):
                    raise ValueError(
                        f"footprint: expected shape ({dims}, {dims}), got {given.shape}"
                    )
                fixed[:dims, :dims] = given / params.cell_size**2  # nominal cell units^2
            _set(program, "u_footprint_covariance", tuple(fixed.T.astype(np.float32).ravel()))
        view_projection = camera.view_projection(aspect)
        _set(program, "u_view_projection", tuple(view_projection.T.astype(np.float32).ravel()))
        if method != "bump":
            displacement = spec.material.displacement
            low, high = relief_layer(displacement)
            _set(program, "u_amplitude", float(displacement.amplitude))
            _set(program, "u_midlevel", float(displacement.midlevel))
            _set(program, "u_viewport", (float(viewport[0]), float(viewport[1])))
            _set(program, "u_pixels_per_edge", self.pixels_per_edge)
            _set(program, "u_height_low", low)
            _set(program, "u_height_high", high)
            _set(program, "u_relief_steps", self.relief_steps)
            _set(program, "u_relief_refine", self.relief_refine)
            _set(program, "u_record_capacity", int(record_capacity))
        if not values:
            material = spec.material
            stops = spec.colormap.resolved_stops()
            lut = np.ones((256, 4), dtype=np.float32)
            lut[:, :3] = lookup(np.linspace(0.0, 1.0, 256), stops)
            self._colormap.write(lut.tobytes())
            self._colormap.use(location=_COLORMAP_BINDING)
            albedo = material.albedo_rgb
            _set(program, "u_use_colormap", 1 if albedo is None else 0)
            linear = tuple(float(c) for c in srgb_to_linear(albedo or (1.0, 1.0, 1.0)))
            _set(program, "u_albedo", linear)
            _set(program, "u_roughness", material.roughness)
            _set(program, "u_metalness", material.metalness)
            _set(program, "u_height", material.height)
            _set(program, "u_eye", tuple(float(v) for v in camera.eye))
            light = self.lighting
            directions = [tuple(float(v) for v in _unit(d)) for d in light.directions]
            _set(program, "u_light_direction", directions)
            _set(program, "u_light_color", [tuple(c) for c in light.colours])
            _set(program, "u_sky", light.sky)
            _set(program, "u_ground", light.ground)
        return array

    # -- public -------------------------------------------------------------------------------

    @in_own_context
    def render(
        self,
        spec: NoiseSpec,
        mesh: Mesh,
        mapping: str | None = None,
        size: int | tuple[int, int] = 256,
        camera: OrbitCamera | None = None,
        antialias: bool = True,
        method: str = "bump",
    ) -> NDArray[np.uint8]:
        """Render a shaded preview.

        Parameters
        ----------
        spec : NoiseSpec
        mesh : Mesh
        mapping : {"uv", "surface", "solid"}, optional
            Default ``spec.material.mapping``.
        size : int or (int, int)
            ``N`` for N x N pixels, or ``(width, height)``.
        camera : OrbitCamera, optional
            Default ``OrbitCamera()``.
        antialias : bool
            Filter every kernel with the shaded point's screen-space footprint
            (``shaders/lib/footprint.glsl``), so distant and grazing parts of the mesh show
            the noise's mean instead of moire (default); False: point samples. Only the
            ``"bump"`` method filters.
        method : {"bump", "tessellated", "per-pixel"}
            How ``material.displacement`` shows (:data:`DISPLACEMENT_METHODS`).

        Returns
        -------
        image : ndarray of uint8, shape (H, W, 3)
            sRGB, row 0 at the top; :data:`BACKGROUND` off the object.
        """
        return self.render_frame(spec, mesh, mapping, size, camera, antialias, method).image

    @in_own_context
    def render_frame(
        self,
        spec: NoiseSpec,
        mesh: Mesh,
        mapping: str | None = None,
        size: int | tuple[int, int] = 256,
        camera: OrbitCamera | None = None,
        antialias: bool = True,
        method: str = "bump",
    ) -> PreviewFrame:
        """:meth:`render`, with the object's coverage of each pixel.

        Parameters
        ----------
        spec, mesh, mapping, size, camera, antialias, method
            As for :meth:`render`.

        Returns
        -------
        PreviewFrame
        """
        import moderngl

        width, height = _size(size)
        chosen = spec.material.mapping if mapping is None else mapping
        array = self._prepare(
            spec,
            mesh,
            chosen,
            False,
            camera or OrbitCamera(),
            width / height,
            antialias,
            method=method,
            viewport=(width, height),
        )
        samples = min(4, int(self.ctx.info.get("GL_MAX_SAMPLES", 4) or 0))
        colour_ms = self.ctx.renderbuffer((width, height), 4, samples=samples)
        depth_ms = self.ctx.depth_renderbuffer((width, height), samples=samples)
        target = self.ctx.framebuffer([colour_ms], depth_ms)
        colour = self.ctx.renderbuffer((width, height), 4)
        resolved = self.ctx.framebuffer([colour])
        try:
            with self.ctx.scope(target, enable_only=moderngl.DEPTH_TEST):
                target.viewport = (0, 0, width, height)
                target.clear(*BACKGROUND, 0.0, depth=1.0)
                self._draw(array, method)
            self.ctx.copy_framebuffer(resolved, target)
            data = resolved.read(components=4, dtype="f1", alignment=1)
        finally:
            for item in (target, resolved, colour_ms, depth_ms, colour):
                item.release()
        pixels = np.frombuffer(data, dtype=np.uint8).reshape(height, width, 4)[::-1]
        return PreviewFrame(
            image=np.ascontiguousarray(pixels[..., :3]),
            coverage=np.ascontiguousarray(pixels[..., 3], dtype=np.float32) / 255.0,
        )

    def _draw(self, array: moderngl.VertexArray, method: str) -> None:
        import moderngl

        if method == "tessellated":
            array.patch_vertices = 3  # type: ignore[attr-defined]
            array.render(moderngl.PATCHES)
        else:
            array.render(moderngl.TRIANGLES)

    @in_own_context
    def tessellated_primitives(
        self,
        spec: NoiseSpec,
        mesh: Mesh,
        mapping: str | None = None,
        size: int | tuple[int, int] = 128,
        camera: OrbitCamera | None = None,
    ) -> int:
        """Triangles the tessellated preview draws (a ``GL_PRIMITIVES_GENERATED`` query).

        Parameters
        ----------
        spec, mesh, mapping, size, camera
            As for :meth:`render`.

        Returns
        -------
        int
        """
        import moderngl

        width, height = _size(size)
        chosen = spec.material.mapping if mapping is None else mapping
        array = self._prepare(
            spec,
            mesh,
            chosen,
            False,
            camera or OrbitCamera(),
            width / height,
            method="tessellated",
            viewport=(width, height),
        )
        colour = self.ctx.renderbuffer((width, height), 4)
        depth = self.ctx.depth_renderbuffer((width, height))
        target = self.ctx.framebuffer([colour], depth)
        query = self.ctx.query(primitives=True)
        try:
            with self.ctx.scope(target, enable_only=moderngl.DEPTH_TEST):
                target.viewport = (0, 0, width, height)
                target.clear(*BACKGROUND, 0.0, depth=1.0)
                with query:
                    self._draw(array, "tessellated")
            count = int(query.primitives)
        finally:
            for item in (target, colour, depth):
                item.release()
        return count

    @in_own_context
    def tessellated_vertices(
        self,
        spec: NoiseSpec,
        mesh: Mesh,
        mapping: str | None = None,
        size: int | tuple[int, int] = 128,
        camera: OrbitCamera | None = None,
        capacity: int = 1 << 18,
    ) -> TessellatedVertices:
        """The vertices the tessellation evaluates, read back from a storage buffer.

        Parameters
        ----------
        spec, mesh, mapping, size, camera
            As for :meth:`render` (the size and camera set the tessellation levels).
        capacity : int
            Most vertices kept (the rest are counted in ``total``).

        Returns
        -------
        TessellatedVertices
            Vertices shared by neighbouring patches appear once per patch.
        """
        import moderngl

        width, height = _size(size)
        chosen = spec.material.mapping if mapping is None else mapping
        array = self._prepare(
            spec,
            mesh,
            chosen,
            False,
            camera or OrbitCamera(),
            width / height,
            method="tessellated",
            viewport=(width, height),
            record_capacity=int(capacity),
        )
        counter = self.ctx.buffer(np.zeros(1, dtype=np.uint32).tobytes())
        records = self.ctx.buffer(reserve=int(capacity) * 64)
        colour = self.ctx.renderbuffer((width, height), 4)
        depth = self.ctx.depth_renderbuffer((width, height))
        target = self.ctx.framebuffer([colour], depth)
        try:
            counter.bind_to_storage_buffer(_BINDING_RECORD_COUNT)
            records.bind_to_storage_buffer(_BINDING_RECORDS)
            with self.ctx.scope(target, enable_only=moderngl.DEPTH_TEST):
                target.viewport = (0, 0, width, height)
                target.clear(*BACKGROUND, 0.0, depth=1.0)
                self._draw(array, "tessellated")
            total = int(np.frombuffer(counter.read(), dtype=np.uint32)[0])
            kept = min(total, int(capacity))
            data = np.frombuffer(records.read(size=max(kept, 1) * 64), dtype=np.float32)
        finally:
            for item in (target, colour, depth, counter, records):
                item.release()
        rows = data[: kept * 16].reshape(kept, 4, 4)
        return TessellatedVertices(
            base=np.ascontiguousarray(rows[:, 0, :3]),
            normal=np.ascontiguousarray(rows[:, 1, :3]),
            uv=np.ascontiguousarray(rows[:, 3, :2]),
            noise=np.ascontiguousarray(rows[:, 0, 3]),
            displaced=np.ascontiguousarray(rows[:, 2, :3]),
            total=total,
        )

    @in_own_context
    def render_values(
        self,
        spec: NoiseSpec,
        mesh: Mesh,
        mapping: str,
        size: int | tuple[int, int] = 128,
        camera: OrbitCamera | None = None,
        antialias: bool = False,
        footprint: ArrayLike | None = None,
    ) -> MeshSamples:
        """Render the raw noise of a mapping (not shaded), with the points, normals and UVs.

        Parameters
        ----------
        spec, mesh, mapping, size, camera
            As for :meth:`render`; no multisampling (one sample at each pixel centre).
        antialias : bool
            Filter with the screen-space footprint, as :meth:`render` does by default
            (default False here: the point samples the reference checks).
        footprint : array_like of float, shape (2, 2) ("uv") or (3, 3), optional
            With ``antialias``: this covariance (noise units^2) at every pixel instead of the
            screen-space one (to compare with :func:`designer.reference.evaluate_filtered`).

        Returns
        -------
        MeshSamples
        """
        import moderngl

        width, height = _size(size)
        array = self._prepare(
            spec,
            mesh,
            mapping,
            True,
            camera or OrbitCamera(),
            width / height,
            antialias,
            footprint,
        )
        noise = self.ctx.renderbuffer((width, height), 1, dtype="f4")
        position = self.ctx.renderbuffer((width, height), 4, dtype="f4")
        normal = self.ctx.renderbuffer((width, height), 4, dtype="f4")
        uv = self.ctx.renderbuffer((width, height), 2, dtype="f4")
        depth = self.ctx.depth_renderbuffer((width, height))
        target = self.ctx.framebuffer([noise, position, normal, uv], depth)
        try:
            with self.ctx.scope(target, enable_only=moderngl.DEPTH_TEST):
                target.viewport = (0, 0, width, height)
                target.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
                array.render(moderngl.TRIANGLES)
            reads = [
                target.read(components=c, attachment=i, dtype="f4", alignment=1)
                for i, c in ((0, 1), (1, 4), (2, 4), (3, 2))
            ]
        finally:
            for item in (target, noise, position, normal, uv, depth):
                item.release()
        n = np.frombuffer(reads[0], dtype=np.float32).reshape(height, width)[::-1]
        p = np.frombuffer(reads[1], dtype=np.float32).reshape(height, width, 4)[::-1]
        q = np.frombuffer(reads[2], dtype=np.float32).reshape(height, width, 4)[::-1]
        t = np.frombuffer(reads[3], dtype=np.float32).reshape(height, width, 2)[::-1]
        return MeshSamples(
            noise=np.ascontiguousarray(n),
            position=np.ascontiguousarray(p[..., :3]),
            normal=np.ascontiguousarray(q[..., :3]),
            mask=np.ascontiguousarray(p[..., 3] > 0.5),
            uv=np.ascontiguousarray(t),
        )

    @in_own_context
    def render_comparison(
        self,
        spec: NoiseSpec,
        mesh: Mesh,
        size: int = 256,
        camera: OrbitCamera | None = None,
    ) -> NDArray[np.uint8]:
        """The three mappings side by side: uv, surface, solid (the paper's comparison).

        Parameters
        ----------
        spec : NoiseSpec
        mesh : Mesh
        size : int
            Side of each square panel, pixels.
        camera : OrbitCamera, optional

        Returns
        -------
        image : ndarray of uint8, shape (size, 3 * size, 3)
        """
        panels = [self.render(spec, mesh, mapping, size, camera) for mapping in MAPPINGS]
        return np.concatenate(panels, axis=1)

    @in_own_context
    def render_displacement_comparison(
        self,
        spec: NoiseSpec,
        mesh: Mesh,
        size: int = 256,
        camera: OrbitCamera | None = None,
        mapping: str | None = None,
    ) -> NDArray[np.uint8]:
        """Tessellated and per-pixel displacement side by side (left, right).

        Parameters
        ----------
        spec : NoiseSpec
        mesh : Mesh
        size : int
            Side of each square panel, pixels.
        camera : OrbitCamera, optional
        mapping : {"uv", "surface", "solid"}, optional
            Default ``spec.material.mapping``.

        Returns
        -------
        image : ndarray of uint8, shape (size, 2 * size, 3)
        """
        panels = [
            self.render(spec, mesh, mapping, size, camera, method=method)
            for method in ("tessellated", "per-pixel")
        ]
        return np.concatenate(panels, axis=1)


def _unit(vector: ArrayLike) -> NDArray[np.float64]:
    array = np.asarray(vector, dtype=np.float64)
    return array / np.linalg.norm(array)


