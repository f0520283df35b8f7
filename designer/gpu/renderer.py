"""Headless GPU renderer: GLSL Gabor noise through moderngl, into R32F tiles, read back.

Two ways to evaluate the same noise (both take the bit-exact truncation decision of
``docs/ALGORITHM.md``), chosen per render by :attr:`GpuRenderer.method`:

``"binned"`` (two passes; "auto" picks it unless cells are much smaller than pixels)
    Compute kernels (``shaders/impulse_bins.glsl``) generate the impulses of every cell of
    the tile's grid once, as packed records (``shaders/lib/impulse_record.glsl``), sorted
    into bins (1/8 cell wide along x for cells of 16+ pixels, one cell along y); a fragment
    pass (``shaders/noise_binned.glsl``) then sums, per pixel, the records of the bins
    within the kernel radius: five contiguous ranges, one per neighbour cell row. No random
    draws, region lookups or direction trigonometry per pixel. The record keeps the weight
    to 2^-17, so results match the reference to about 5e-5 (in units of sigma).
``"direct"`` (one pass)
    Every pixel evaluates the library function ``_gn_gabor2d_cell`` / ``_gn_gabor3d_cell``
    alone (``shaders/noise2d.glsl``, ``shaders/solid_slice.glsl``): the 5x5(x5) neighbour
    cells, their impulses re-derived from the hash (matches the reference to ~2e-6). Used
    when cells are much smaller than pixels (binning would generate more impulses than the
    pixels read) or when asked for.

Pixel positions come from CPU tables (:func:`designer.gpu.blocks.pixel_table`), never from
float32 arithmetic in the shader, so the GPU sees the reference's fractions bit for bit, and
every pixel's value is independent of the tiling.
"""

from __future__ import annotations

import math
import time
from collections.abc import Generator, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import moderngl
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..animation import drift_shift
from ..colormap import Stops, stop_arrays
from ..params import (
    CELLS_PER_RADIUS,
    NoiseParams,
    PixelFilter,
    SampleGrid,
    noise_params,
    split_axis,
)
from ..phasor import CHANNELS, check_channels, needs_complex, profile_index
from .blocks import (
    POISSON_BLOCK_BYTES,
    REGIONS_BLOCK_BYTES,
    animation_switches,
    animation_uniforms,
    axis_table,
    field_atlas,
    fields_block,
    filter_uniforms,
    poisson_block,
    program_switches,
    regions_block,
    scalar_uniforms,
)
from .context import in_own_context
from .shaderlib import DefineValue, compile_program

if TYPE_CHECKING:
    from ..spec import NoiseSpec

__all__ = ["GpuRenderer", "Method", "PendingRender", "create_headless_context"]

Method = Literal["auto", "binned", "direct"]

MAX_TILE = 4096
"""Largest tile side in pixels (also bounded by GL_MAX_TEXTURE_SIZE and the memory budget)."""

IMPULSE_WIDTH = 4096
"""Width of the impulse record textures of the binned method (records per texture row)."""

_GROUP_SIZE = 64
_PARAMS_CACHE = 8  # specs whose NoiseParams are kept (deriving sigma takes tens of ms)
_BINDING_POISSON = 0
_BINDING_REGIONS = 1
_BINDING_FIELDS = 2  # lib/fields.glsl
_UNIT_FIELD_ATLAS = 2  # lib/fields.glsl
_UNIT_COLUMNS, _UNIT_ROWS = 0, 1  # lib/pixel.glsl
_UNIT_DISPLAY_NOISE, _UNIT_DISPLAY_STOPS = 0, 5  # display.glsl, lib/colormap.glsl
_RECORD_BYTES = 24  # an RGBA32UI record (+ an RG32F depth record for solid noise)
# Binned method: impulses generated per pixel above which the direct method is cheaper
# (measured on llvmpipe at the Lagae parameters: binned wins up to about 20).
_BINNED_MAX_IMPULSES_PER_PIXEL = 16.0
# With fields across the plane the direct method reads them per pixel and impulse, the binned
# one once per impulse: binned measured 4x faster at 21 impulses per pixel (llvmpipe,
# bench/bench_variation.py's design over 16 x 16 units at 256^2), so the bound is raised.
_BINNED_MAX_IMPULSES_PER_PIXEL_VARIED = 8 * _BINNED_MAX_IMPULSES_PER_PIXEL


def create_headless_context() -> moderngl.Context:
    """A standalone OpenGL 4.3+ context through EGL (no window, no display server).

    Returns
    -------
    ctx : moderngl.Context

    Raises
    ------
    RuntimeError
        If no EGL context with OpenGL 4.3 can be created (the message says why and what to
        install).
    """
    options: dict[str, Any] = {"backend": "egl", "require": 430}
    try:
        return moderngl.create_standalone_context(**options)
    except Exception as error:  # moderngl raises plain Exception subclasses from glcontext
        raise RuntimeError(
            "cannot create a headless OpenGL 4.3 context through EGL "
            f"({type(error).__name__}: {error}); a GPU driver or Mesa's llvmpipe "
            "(libegl1 + libgl1-mesa-dri) is needed"
        ) from error


@dataclass(frozen=True)
class _Tile:
    """One tile of the output: rows ``y0:y0 + height``, columns ``x0:x0 + width``."""

    x0: int
    y0: int
    width: int
    height: int


def _output_defines(params: NoiseParams, complex_sum: bool) -> dict[str, DefineValue]:
    """Defines of the noise programs' output: none for the plain noise (R32F), else
    ``GN_COMPLEX`` (sum Z, write lib/phasor.glsl's channels to RGBA32F) and ``GN_PROFILE``."""
    if not complex_sum:
        return {}
    return {"GN_COMPLEX": None, "GN_PROFILE": profile_index(params.output_profile)}


def _tiles(width: int, height: int, tile: tuple[int, int]) -> Iterator[_Tile]:
    tile_w, tile_h = tile
    for y0 in range(0, height, tile_h):
        for x0 in range(0, width, tile_w):
            yield _Tile(x0, y0, min(tile_w, width - x0), min(tile_h, height - y0))


class PendingRender:
    """A render started by :meth:`GpuRenderer.render_later`; :meth:`result` finishes it."""

    def __init__(
        self,
        renderer: GpuRenderer,
        steps: Generator[None, None, NDArray[np.float32]] | None,
        image: NDArray[np.float32] | None,
    ) -> None:
        self._renderer = renderer
        self._steps = steps
        self._image = image

    def result(self) -> NDArray[np.float32]:
        """The image (float32, shape (H, W)), read back now (waiting for the driver if it has
        not finished); the renderer's context is made current."""
        if self._image is None:
            assert self._steps is not None
            self._image = self._renderer._finish(self._steps)
            self._steps = None
        return self._image


_GL_FLUSH: list[Any] = []  # [glFlush or None], looked up once


def _flush() -> None:
    """``glFlush`` on the current context: start the queued commands without waiting.

    moderngl has ``finish`` (which waits) but no flush, so the function is taken from the
    system's GL dispatch library (GLVND's ``libGL.so.1`` or ``libOpenGL.so.0``, which route
    it to the current context). Best effort: without it the work starts at the read-back.
    """
    if not _GL_FLUSH:
        import ctypes

        function = None
        for name in ("libGL.so.1", "libOpenGL.so.0"):
            try:
                function = ctypes.CDLL(name).glFlush
            except (OSError, AttributeError):
                continue
            function.restype = None
            function.argtypes = []
            break
        _GL_FLUSH.append(function)
    if _GL_FLUSH[0] is not None:
        _GL_FLUSH[0]()


class GpuRenderer:
    """Renders noise specs on an existing moderngl context (creates no window).

    Parameters
    ----------
    ctx : moderngl.Context
        An OpenGL 4.3+ context (compute shaders, image load/store).
    tile_size : int or (int, int), optional
        Tile width and height in pixels; default the largest allowed by
        ``min(GL_MAX_TEXTURE_SIZE, 4096)`` and ``memory_budget``. Tiles are seamless: every
        pixel's value is independent of the tiling, bit for bit.
    memory_budget : int
        Upper bound, in bytes, of the GPU memory one tile uses (framebuffer, tables, bins and
        impulse records); tiles shrink to fit.
    method : {"auto", "binned", "direct"}
        Evaluation strategy (see the module docstring); "auto" picks per render.
    bins : (int, int), optional
        Bins per cell along x and y for the binned method (powers of two, 1 to 8); default
        chosen from the cell size in pixels.

    Examples
    --------
    >>> from designer.gpu import GpuRenderer, create_headless_context
    >>> renderer = GpuRenderer(create_headless_context())  # doctest: +SKIP
    >>> image = renderer.render(spec, 512, 512)  # doctest: +SKIP
    >>> image.shape, image.dtype  # doctest: +SKIP
    ((512, 512), dtype('float32'))

    Notes
    -----
    A render changes the context's bound framebuffer and viewport, texture units 0-1 and 5,
    image units 0-3, uniform-block bindings 0-1 and storage-buffer bindings 0-1; a GUI sharing
    the context binds its own state again before drawing.

    Compiled programs are cached per (program file, defines); call :meth:`release` to free
    every GL object this renderer made. Not thread-safe (neither is the context).
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        *,
        tile_size: int | tuple[int, int] | None = None,
        memory_budget: int = 512 * 2**20,
        method: Method = "auto",
        bins: tuple[int, int] | None = None,
    ) -> None:
        if method not in ("auto", "binned", "direct"):
            raise ValueError(f"method: {method!r} is not allowed; expected auto, binned, direct")
        if bins is not None and (len(bins) != 2 or any(b not in (1, 2, 4, 8) for b in bins)):
            raise ValueError(f"bins: {bins!r} is not allowed; expected two of 1, 2, 4, 8")
        if memory_budget < 2**20:
            raise ValueError(f"memory_budget: {memory_budget} bytes; allowed: >= 1 MiB")
        self.ctx = ctx
        # The buffers below belong to the context current when they are made: make ours
        # current (as every rendering method does; another context, or a released one, may be
        # current now).
        ctx.__enter__()
        self.method: Method = method
        self.bins = None if bins is None else (int(bins[0]), int(bins[1]))
        self.memory_budget = int(memory_budget)
        self.max_texture = int(ctx.info["GL_MAX_TEXTURE_SIZE"])
        limit = min(self.max_texture, MAX_TILE)
        if tile_size is None:
            self.tile_size = (limit, limit)
        else:
            pair = (tile_size, tile_size) if isinstance(tile_size, int) else tuple(tile_size)
            if len(pair) != 2 or not all(1 <= int(side) <= limit for side in pair):
                raise ValueError(f"tile_size: {tile_size!r}; allowed: 1 to {limit} per side")
            self.tile_size = (int(pair[0]), int(pair[1]))
        self._programs: dict[tuple[str, str, tuple[tuple[str, DefineValue], ...]], object] = {}
        self._vaos: dict[int, moderngl.VertexArray] = {}
        self._poisson = ctx.buffer(reserve=POISSON_BLOCK_BYTES)
        self._regions = ctx.buffer(reserve=REGIONS_BLOCK_BYTES)
        self._framebuffers: dict[tuple[str, tuple[int, int], int], moderngl.Framebuffer] = {}
        self._textures: dict[str, moderngl.Texture] = {}
        self._buffers: dict[str, moderngl.Buffer] = {}
        self._params: dict[NoiseSpec, NoiseParams] = {}
        self.last_tile: tuple[int, int] = (0, 0)
        """Tile size (width, height) of the last render, pixels."""
        self.last_method: Method = method
        """Method ("binned" or "direct") of the last render."""
        self.profile: dict[str, float] | None = None
        """Set to a dict to collect seconds per stage (each stage then ends with a finish)."""

    # ---------------------------------------------------------------------------------------
    # public

    @in_own_context
    def render(
        self,
        spec: NoiseSpec,
        width: int,
        height: int,
        window: ArrayLike | None = None,
        *,
        antialias: bool = False,
        channels: Sequence[str] | None = None,
        time: float | None = None,
    ) -> NDArray[np.float32]:
        """Render unit-variance noise (or a phasor output) on a W x H pixel grid.

        Parameters
        ----------
        spec : NoiseSpec
        width, height : int
            Image size in pixels (any size; large images are rendered in tiles).
        window : (x0, y0, x1, y1), optional
            Region shown, noise units; default ``spec.view.window``. Pixel (row r, column c)
            samples ``x = x0 + (c + 0.5)(x1 - x0)/W``, ``y = y1 - (r + 0.5)(y1 - y0)/H``.
        antialias : bool
            Return the noise filtered by the contract's Gaussian pixel filter (standard
            deviation half the pixel spacing per axis), each kernel filtered analytically
            (:class:`designer.params.PixelFilter`); always the direct method.
        channels : sequence of str, optional
            Names from :data:`designer.phasor.CHANNELS` (see :func:`designer.render`); all
            come from one pass into an RGBA32F target. Default: the value alone.
        time : float, optional
            The frame of an animated spec, seconds (default 0, the still noise).

        Returns
        -------
        image : ndarray of float32, shape (H, W), or (H, W, C) when ``channels`` is given
            The value (``n``, or ``profile(arg Z)`` for a phasor output), row 0 at the top.
            Solid noise shows the slice ``z = spec.view.z``.

            Surface noise shows the plane ``z = spec.view.z`` with normal +z.
        """
        grid = SampleGrid.of(
            spec, width, height, window, antialias, self.params_of(spec), time=time
        )
        return self.render_grid(
            grid.params,
            grid.x_centers,
            grid.y_centers,
            grid.depth,
            antialias=grid.pixel_filter,
            channels=channels,
        )

    @in_own_context
    def render_later(
        self,
        spec: NoiseSpec,
        width: int,
        height: int,
        window: ArrayLike | None = None,
        *,
        antialias: bool = False,
        time: float | None = None,
    ) -> PendingRender:
        """Start :meth:`render` and return before reading the pixels back.

        The draw of the first tile is queued and flushed (``glFlush``), so that the driver
        renders it while the caller does other work (on a software rasteriser such as Mesa's
        llvmpipe its threads render it meanwhile; a read right after the draw would wait for
        them instead). :meth:`PendingRender.result` reads it back and renders any further
        tiles; until then nothing else may be drawn with this renderer.

        Parameters
        ----------
        spec, width, height, window, antialias, time
            As for :meth:`render`.

        Returns
        -------
        PendingRender
            ``result()`` gives the image of :meth:`render`, bit for bit.
        """
        grid = SampleGrid.of(
            spec, width, height, window, antialias, self.params_of(spec), time=time
        )
        steps = self._render_steps(
            grid.params, grid.x_centers, grid.y_centers, grid.depth, None, grid.pixel_filter, None
        )
        try:
            next(steps)
        except StopIteration as done:  # nothing was deferred
            return PendingRender(self, None, done.value)
        _flush()
        return PendingRender(self, steps, None)

    @in_own_context
    def _finish(self, steps: Generator[None, None, NDArray[np.float32]]) -> NDArray[np.float32]:
        """Run a :meth:`_render_steps` generator to its end; its image."""
        while True:
            try:
                next(steps)
            except StopIteration as done:
                image: NDArray[np.float32] = done.value
                return image

    def params_of(self, spec: NoiseSpec) -> NoiseParams:
        """``noise_params(spec)``, cached for the last few specs (specs are immutable).

        Parameters
        ----------
        spec : NoiseSpec

        Returns
        -------
        NoiseParams
            The same object for the same spec while it stays in the cache.
        """
        try:
            params = self._params.pop(spec)
        except (KeyError, TypeError):  # TypeError: an unhashable stand-in spec
            params = noise_params(spec)
        try:
            self._params[spec] = params
        except TypeError:
            return params
        while len(self._params) > _PARAMS_CACHE:
            self._params.pop(next(iter(self._params)))
        return params

    @in_own_context
    def render_grid(
        self,
        params: NoiseParams,
        x_centers: ArrayLike,
        y_centers: ArrayLike,
        z: float | None = None,
        *,
        out: NDArray[np.float32] | None = None,
        antialias: PixelFilter | None = None,
        channels: Sequence[str] | None = None,
    ) -> NDArray[np.float32]:
        """Render on an arbitrary grid of sample centres (the GPU twin of ``render_slice``).

        Parameters
        ----------
        params : NoiseParams
        x_centers : array_like of float, shape (W,)
            Column centres, noise units.
        y_centers : array_like of float, shape (H,)
            Row centres, noise units (row 0 first).
        z : float, optional
            Slice depth, required for 3D noise.
        out : ndarray of float32, shape (H, W) or (H, W, C), optional
            C-contiguous array to fill (e.g. a memory map); allocated when omitted.
        antialias : PixelFilter, optional
            Filter every kernel with this pixel filter (``render_slice``'s twin); the binned
            method has no filtered variant, so such renders always use the direct one.
        channels : sequence of str, optional
            Names from :data:`designer.phasor.CHANNELS`; default the value alone.

        Returns
        -------
        image : ndarray of float32, shape (H, W), or (H, W, C) when ``channels`` is given
        """
        steps = self._render_steps(params, x_centers, y_centers, z, out, antialias, channels)
        while True:
            try:
                next(steps)
            except StopIteration as done:
                image: NDArray[np.float32] = done.value
                return image

    def _render_steps(
        self,
        params: NoiseParams,
        x_centers: ArrayLike,
        y_centers: ArrayLike,
        z: float | None,
        out: NDArray[np.float32] | None,
        antialias: PixelFilter | None,
        channels: Sequence[str] | None,
    ) -> Generator[None, None, NDArray[np.float32]]:
        """:meth:`render_grid` as a generator: it pauses after queueing each tile's draw,
        before reading it back, and returns the image (see :meth:`render_later`)."""
        xs = np.asarray(x_centers, dtype=np.float64).ravel()
        ys = np.asarray(y_centers, dtype=np.float64).ravel()
        shift = drift_shift(params.motion, params.time)
        if shift is not None:  # the noise at time t is the still noise at x - drift t
            xs, ys = xs - shift[0], ys - shift[1]
        if params.dims == 3 and z is None:
            raise ValueError("z: a slice depth is required for 3D noise")
        names = ("value",) if channels is None else check_channels(channels)
        complex_sum = needs_complex(params.output_profile, names)
        shape: tuple[int, ...] = (len(ys), len(xs))
        if channels is not None:
            shape = (*shape, len(names))
        if out is None:
            out = np.empty(shape, dtype=np.float32)
        elif out.shape != shape or out.dtype != np.float32:
            raise ValueError(f"out: expected float32 {shape}, got {out.shape}")
        elif not out.flags.c_contiguous:
            raise ValueError("out: must be C-contiguous")
        columns = axis_table(params, 0, xs)
        rows = axis_table(params, 1, ys)
        depth: tuple[int, float] | None = None
        if params.dims == 3:
            depth_cells, depth_fracs = split_axis(params, 2, np.array([z]))
            depth = (int(depth_cells[0]), float(depth_fracs[0]))
        method, bins = self._choose(params, xs, ys)
        if antialias is not None:
            method = "direct"
        components = 4 if complex_sum else 1
        tile = self._tile_shape(params, method, bins, xs, ys, components)
        self.last_tile, self.last_method = tile, method
        self._poisson.write(poisson_block(params))
        self._regions.write(regions_block(params))
        fields = None
        if params.variation is not None:  # version 4: the fields' block and image atlas
            fields = self._buffer("fields", len(fields_block(params)))
            fields.write(fields_block(params))
            atlas = field_atlas(params)
            atlas_texture = self._texture("field_atlas", (atlas.shape[1], atlas.shape[0]), 2, "f4")
            atlas_texture.write(atlas.tobytes())
        output = _output_defines(params, complex_sum)
        picked = [CHANNELS.index(name) for name in names]  # RGBA32F: value, phase, intensity
        scratch: NDArray[np.float32] | None = None
        for part in _tiles(len(xs), len(ys), tile):
            # bound per tile: other GL work may run while the generator is paused
            self._poisson.bind_to_uniform_block(_BINDING_POISSON)
            self._regions.bind_to_uniform_block(_BINDING_REGIONS)
            if fields is not None:
                fields.bind_to_uniform_block(_BINDING_FIELDS)
                self._textures["field_atlas"].use(_UNIT_FIELD_ATLAS)
            self._upload_table("columns", columns[part.x0 : part.x0 + part.width], _UNIT_COLUMNS)
            self._upload_table("rows", rows[part.y0 : part.y0 + part.height], _UNIT_ROWS)
            fbo = self._framebuffer(tile, components, "channels" if complex_sum else "noise")
            if method == "binned":
                self._render_binned(params, bins, part, columns, rows, depth, fbo, output)
            else:
                self._render_direct(params, part, depth, fbo, output, antialias)
            yield
            viewport = (0, 0, part.width, part.height)
            if complex_sum:
                if scratch is None or scratch.size < 4 * part.width * part.height:
                    scratch = np.empty(4 * tile[0] * tile[1], dtype=np.float32)
                view = scratch[: 4 * part.width * part.height]
                fbo.read_into(view, viewport=viewport, components=4, dtype="f4")
                texels = view.reshape(part.height, part.width, 4)
                block = texels[:, :, picked] if channels is not None else texels[:, :, 0]
                out[part.y0 : part.y0 + part.height, part.x0 : part.x0 + part.width] = block
            elif part.width == len(xs) and channels is None:  # full-width strip, read in place
                target = out[part.y0 : part.y0 + part.height]
                fbo.read_into(target, viewport=viewport, components=1, dtype="f4")
            else:
                if scratch is None or scratch.size < part.width * part.height:
                    scratch = np.empty(tile[0] * tile[1], dtype=np.float32)
                view = scratch[: part.width * part.height]
                fbo.read_into(view, viewport=viewport, components=1, dtype="f4")
                block = view.reshape(part.height, part.width)
                target = out[part.y0 : part.y0 + part.height, part.x0 : part.x0 + part.width]
                if channels is None:
                    target[...] = block
                else:
                    target[...] = block[:, :, None]
        return out

    @in_own_context
    def colorize(self, values: ArrayLike, stops: Stops, span: float = 6.0) -> NDArray[np.float32]:
        """Colour noise on the GPU with ``shaders/display.glsl`` (what the GUI shows).

        Parameters
        ----------
        values : array_like of float, shape (H, W)
            Unit-variance noise ``n``, row 0 at the top.
        stops : sequence of (float, (float, float, float))
            Colormap stops, e.g. ``spec.colormap.resolved_stops()``.
        span : float
            Width of the value range spread over the colormap (``spec.output.display_span``):
            6 for the noise, 2 for a phasor output (values are scaled by ``6 / span`` before
            the shader's ``0.5 + n / 6``).

        Returns
        -------
        rgb : ndarray of float32, shape (H, W, 3)
            ``colormap(clamp(0.5 + n / 6, 0, 1))``, sRGB-encoded in [0, 1]; agrees with
            :func:`designer.colormap.apply_colormap` to float32 rounding.
        """
        image = np.ascontiguousarray(values, dtype=np.float32)
        if span != 6.0:
            image = (image * np.float32(6.0 / span)).astype(np.float32)
        if image.ndim != 2:
            raise ValueError(f"values: expected shape (H, W), got {image.shape}")
        height, width = image.shape
        if max(width, height) > self.max_texture:
            raise ValueError(f"values: {image.shape} exceeds GL_MAX_TEXTURE_SIZE")
        positions, colours = stop_arrays(stops)
        stop_texels = np.column_stack([colours, positions]).astype(np.float32)
        noise = self._texture("display_noise", (width, height), 1, "f4")
        noise.write(image.tobytes())
        colormap = self._texture("display_stops", (len(stop_texels), 1), 4, "f4")
        colormap.write(stop_texels.tobytes())
        program = self._program("display.glsl", {})
        assert isinstance(program, moderngl.Program)
        self._set(program, {"u_colormap_size": len(stop_texels)})
        noise.use(_UNIT_DISPLAY_NOISE)
        colormap.use(_UNIT_DISPLAY_STOPS)
        fbo = self._framebuffer((width, height), components=4, kind="display")
        fbo.use()
        fbo.viewport = (0, 0, width, height)
        self._vao(program).render(moderngl.TRIANGLES, vertices=3)
        rgba = np.empty((height, width, 4), dtype=np.float32)
        fbo.read_into(rgba, components=4, dtype="f4")
        # framebuffer row 0 is the bottom of the display, i.e. the last image row
        return np.ascontiguousarray(rgba[::-1, :, :3])

    def release(self) -> None:
        """Free every GL object made by this renderer (it cannot be used afterwards)."""
        if self._framebuffers:
            # leave the default framebuffer bound, not one about to be deleted (moderngl
            # rebinds the current framebuffer after creating one: a deleted name is an error)
            self.ctx.detect_framebuffer(0).use()
        for vao in self._vaos.values():
            vao.release()
        for program in self._programs.values():
            program.release()  # type: ignore[attr-defined]
        for fbo in self._framebuffers.values():
            for attachment in fbo.color_attachments:
                attachment.release()
            fbo.release()
        for texture in self._textures.values():
            texture.release()
        for buffer in (*self._buffers.values(), self._poisson, self._regions):
            buffer.release()
        self._vaos.clear()
        self._programs.clear()
        self._framebuffers.clear()
        self._textures.clear()
        self._buffers.clear()

    # ---------------------------------------------------------------------------------------
    # choices

    def _choose(
        self, params: NoiseParams, xs: NDArray[np.float64], ys: NDArray[np.float64]
    ) -> tuple[Method, tuple[int, int]]:
        """Method and bins per cell side for this grid."""
        # Cell side in pixels along each axis (a one-sample axis counts as one cell).
        per_axis = [
            params.axis_cell_size(index) * (len(axis) - 1) / abs(float(axis[-1] - axis[0]))
            if len(axis) > 1 and axis[-1] != axis[0]
            else math.inf
            for index, axis in enumerate((xs, ys))
        ]
        pixels_per_cell = min(per_axis)
        pixel_area = 1.0 / (min(per_axis[0], 1e9) * min(per_axis[1], 1e9))  # cells^2
        layers = 4.0 if params.dims == 3 else 1.0  # depth layers within the radius, about
        impulses_per_pixel = params.mean_per_cell * layers * pixel_area
        method = self.method
        if method == "auto":
            bound = (
                _BINNED_MAX_IMPULSES_PER_PIXEL
                if params.variation is None
                else _BINNED_MAX_IMPULSES_PER_PIXEL_VARIED
            )
            binned_ok = impulses_per_pixel <= bound
            method = "binned" if binned_ok else "direct"
        bins = self.bins
        if bins is None:
            # Finer bins along x cut the impulses read per pixel at no per-row cost; bins
            # narrower than a pixel gain nothing. Along y one bin per cell measured best (each
            # bin row costs a loop per pixel).
            bins_x = 1
            while bins_x < 8 and pixels_per_cell >= 2 * bins_x:
                bins_x *= 2
            bins = (bins_x, 1)
        return method, bins

    def _tile_shape(
        self,
        params: NoiseParams,
        method: Method,
        bins: tuple[int, int],
        xs: NDArray[np.float64],
        ys: NDArray[np.float64],
        components: int = 1,
    ) -> tuple[int, int]:
        """Tile size within the texture limit and the memory budget."""
        tile_w = min(self.tile_size[0], len(xs))
        tile_h = min(self.tile_size[1], len(ys))
        while (
            tile_w * tile_h > 1
            and self._tile_bytes(params, method, bins, xs, ys, (tile_w, tile_h), components)
            > self.memory_budget
        ):
            if tile_w >= tile_h:
                tile_w = max(1, tile_w // 2)
            else:
                tile_h = max(1, tile_h // 2)
        return tile_w, tile_h

    def _tile_bytes(
        self,
        params: NoiseParams,
        method: Method,
        bins: tuple[int, int],
        xs: NDArray[np.float64],
        ys: NDArray[np.float64],
        tile: tuple[int, int],
        components: int = 1,
    ) -> int:
        """Estimated GPU memory of one tile, bytes (a framebuffer of ``components`` floats)."""
        total = tile[0] * tile[1] * 4 * components + (tile[0] + tile[1]) * 8
        if method == "binned":
            cells_x, cells_y = (
                self._cells_across(axis, count, params.axis_cell_size(index))
                for index, (axis, count) in enumerate(((xs, tile[0]), (ys, tile[1])))
            )
            layers = 4.0 if params.dims == 3 else 1.0
            impulses = 1.5 * params.mean_per_cell * layers * cells_x * cells_y + 64
            bin_rows = cells_y * bins[1]
            total += int(impulses) * _RECORD_BYTES + 2 * (cells_x * bins[0] + 1) * bin_rows * 4
        return total

    @staticmethod
    def _cells_across(axis: NDArray[np.float64], count: int, cell_size: float) -> int:
        """Upper bound of the grid cells a tile of ``count`` samples along ``axis`` spans."""
        if len(axis) < 2:
            return 1 + 2 * CELLS_PER_RADIUS
        step = abs(float(axis[-1] - axis[0])) / (len(axis) - 1)
        return math.ceil(step * count / cell_size) + 2 + 2 * CELLS_PER_RADIUS

    # ---------------------------------------------------------------------------------------
    # GL resources

    def _program(
        self, name: str, defines: Mapping[str, DefineValue], kind: str = "render"
    ) -> moderngl.Program | moderngl.ComputeShader:
        key = (name, kind, tuple(sorted(defines.items())))
        program = self._programs.get(key)
        if program is None:
            program = compile_program(
                self.ctx, name, defines, kind="compute" if kind == "compute" else "render"
            )
            self._programs[key] = program
        assert isinstance(program, moderngl.Program | moderngl.ComputeShader)
        return program

    def _vao(self, program: moderngl.Program) -> moderngl.VertexArray:
        vao = self._vaos.get(id(program))
        if vao is None:
            vao = self.ctx.vertex_array(program, [])
            self._vaos[id(program)] = vao
        return vao

    def _framebuffer(
        self, size: tuple[int, int], components: int = 1, kind: str = "noise"
    ) -> moderngl.Framebuffer:
        """The cached float framebuffer of one kind, replaced when the size changes."""
        key = (kind, size, components)
        fbo = self._framebuffers.get(key)
        if fbo is None:
            target = self.ctx.renderbuffer(size, components=components, dtype="f4")
            fbo = self.ctx.framebuffer(color_attachments=[target])
            fbo.use()  # never leave a released framebuffer bound (GL_INVALID_OPERATION)
            for old_key in [k for k in self._framebuffers if k[0] == kind]:
                old = self._framebuffers.pop(old_key)
                for attachment in old.color_attachments:
                    attachment.release()
                old.release()
            self._framebuffers[key] = fbo
        return fbo

    def _texture(
        self, key: str, size: tuple[int, int], components: int, dtype: str, *, grow: bool = False
    ) -> moderngl.Texture:
        """A cached texture, replaced when the size differs (``grow``: only when too small)."""
        texture = self._textures.get(key)
        if texture is not None:
            fits = (
                texture.width >= size[0] and texture.height >= size[1]
                if grow
                else texture.size == size
            )
            if fits and texture.components == components and texture.dtype == dtype:
                return texture
            texture.release()
        texture = self.ctx.texture(size, components, dtype=dtype)
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._textures[key] = texture
        return texture

    def _buffer(self, key: str, size: int) -> moderngl.Buffer:
        """A cached buffer of at least ``size`` bytes."""
        buffer = self._buffers.get(key)
        if buffer is None or buffer.size < size:
            if buffer is not None:
                buffer.release()
            buffer = self.ctx.buffer(reserve=max(size, 16))
            self._buffers[key] = buffer
        return buffer

    def _upload_table(self, key: str, table: NDArray[np.int32], unit: int) -> None:
        texture = self._texture(key, (len(table), 1), 2, "i4")
        texture.write(np.ascontiguousarray(table).tobytes())
        texture.use(unit)

    def _stage(self, label: str, started: float) -> float:
        """Record the time of a stage when profiling; returns the new start time."""
        if self.profile is None:
            return started
        self.ctx.finish()
        now = time.perf_counter()
        self.profile[label] = self.profile.get(label, 0.0) + now - started
        return now

    @staticmethod
    def _set(
        program: moderngl.Program | moderngl.ComputeShader, values: Mapping[str, object]
    ) -> None:
        """Set the uniforms the program uses (unused ones are optimised away by the driver)."""
        for name, value in values.items():
            try:
                member = program[name]
            except KeyError:
                continue
            member.value = value  # type: ignore[union-attr]

    # ---------------------------------------------------------------------------------------
    # the two methods

    def _render_direct(
        self,
        params: NoiseParams,
        part: _Tile,
        depth: tuple[int, float] | None,
        fbo: moderngl.Framebuffer,
        output: Mapping[str, DefineValue],
        antialias: PixelFilter | None = None,
    ) -> None:
        name = "noise2d.glsl" if depth is None else "solid_slice.glsl"
        defines: dict[str, DefineValue] = {
            **program_switches(params),
            **animation_switches(params),
            **output,
        }
        if params.surface:
            defines["GN_SURFACE_PLANE"] = None
        if antialias is not None:
            defines["GN_ANTIALIAS"] = None
        program = self._program(name, defines)
        assert isinstance(program, moderngl.Program)
        values: dict[str, object] = {**scalar_uniforms(params), **animation_uniforms(params)}
        if params.variation is not None:
            values["u_field_atlas"] = _UNIT_FIELD_ATLAS
        if antialias is not None:
            values.update(filter_uniforms(params, antialias))
        if depth is not None:
            values["u_depth_cell"], values["u_depth_frac"] = depth
        self._set(program, values)
        fbo.use()
        fbo.viewport = (0, 0, part.width, part.height)
        started = time.perf_counter()
        self._vao(program).render(moderngl.TRIANGLES, vertices=3)
        self._stage("pixels", started)

    def _render_binned(
        self,
        params: NoiseParams,
        bins: tuple[int, int],
        part: _Tile,
        columns: NDArray[np.int32],
        rows: NDArray[np.int32],
        depth: tuple[int, float] | None,
        fbo: moderngl.Framebuffer,
        output: Mapping[str, DefineValue],
    ) -> None:
        ctx = self.ctx
        column_cells = columns[part.x0 : part.x0 + part.width, 0]
        row_cells = rows[part.y0 : part.y0 + part.height, 0]
        origin = (
            int(column_cells.min()) - CELLS_PER_RADIUS,
            int(row_cells.min()) - CELLS_PER_RADIUS,
        )
        grid = (
            int(column_cells.max()) + CELLS_PER_RADIUS + 1 - origin[0],
            int(row_cells.max()) + CELLS_PER_RADIUS + 1 - origin[1],
        )
        bin_columns, bin_rows = grid[0] * bins[0], grid[1] * bins[1]
        if bin_columns + 1 > self.max_texture or bin_rows > self.max_texture:
            raise RuntimeError(
                f"binned grid of {bin_columns} x {bin_rows} bins exceeds the texture limit; "
                "use a smaller tile_size or method='direct'"
            )
        defines: dict[str, DefineValue] = {
            **program_switches(params),
            **animation_switches(params),
            "GN_BINS_X": bins[0],
            "GN_BINS_Y": bins[1],
            "GN_GROUP_SIZE": _GROUP_SIZE,
            "GN_IMPULSE_WIDTH": IMPULSE_WIDTH,
        }
        if depth is not None:
            defines["GN_SLICE3D"] = None
            if params.surface:
                defines["GN_SURFACE_PLANE"] = None
        values: dict[str, object] = {
            **scalar_uniforms(params),
            **animation_uniforms(params),
            "u_grid_origin": origin,
            "u_grid_size": grid,
        }
        if params.variation is not None:  # records hold weight * gain / bound (fields.glsl)
            bound = params.variation.sigma_ratio
            values["u_field_atlas"] = _UNIT_FIELD_ATLAS
            values["u_record_gain_bound"] = bound
            values["u_inv_sigma"] = bound / float(params.sigma)
        if depth is not None:
            values["u_depth_cell"], values["u_depth_frac"] = depth
        # The kernels index by u_grid_size, so bigger (reused) textures are fine.
        counts = self._texture("counts", (bin_columns, bin_rows), 1, "u4", grow=True)
        offsets = self._texture("offsets", (bin_columns + 1, bin_rows), 1, "u4", grow=True)
        totals = self._buffer("row_totals", 4 * bin_rows)
        bases = self._buffer("row_bases", 4 * (bin_rows + 1))
        totals.bind_to_storage_buffer(0)
        bases.bind_to_storage_buffer(1)
        counts.bind_to_image(0, read=True, write=True)
        offsets.bind_to_image(1, read=True, write=True)

        def dispatch(kernel: str, invocations: int) -> None:
            program = self._program("impulse_bins.glsl", {**defines, kernel: None}, "compute")
            assert isinstance(program, moderngl.ComputeShader)
            self._set(program, values)
            started = time.perf_counter()
            program.run(group_x=max(1, -(-invocations // _GROUP_SIZE)))
            ctx.memory_barrier(moderngl.ALL_BARRIER_BITS)
            self._stage(kernel.removeprefix("GN_KERNEL_").lower(), started)

        dispatch("GN_KERNEL_COUNT", grid[0] * grid[1])
        dispatch("GN_KERNEL_ROWSUM", bin_rows)
        dispatch("GN_KERNEL_BASE", 1)
        dispatch("GN_KERNEL_OFFSETS", bin_rows)
        total = int(np.frombuffer(bases.read(4, offset=4 * bin_rows), dtype=np.uint32)[0])
        height = max(1, -(-total // IMPULSE_WIDTH))
        if height > self.max_texture:
            raise RuntimeError(
                f"{total} impulses in one tile exceed the record texture; use a smaller "
                "tile_size or memory_budget"
            )
        impulse_a = self._texture("impulse_a", (IMPULSE_WIDTH, height), 4, "u4", grow=True)
        impulse_a.bind_to_image(2, read=False, write=True)
        impulse_b = None
        if depth is not None or "GN_ANIMATED" in defines:
            impulse_b = self._texture("impulse_b", (IMPULSE_WIDTH, height), 2, "f4", grow=True)
            impulse_b.bind_to_image(3, read=False, write=True)
        dispatch("GN_KERNEL_SCATTER", grid[0] * grid[1])

        program = self._program("noise_binned.glsl", {**defines, **output})
        assert isinstance(program, moderngl.Program)
        self._set(program, values)
        offsets.bind_to_image(1, read=True, write=False)
        impulse_a.bind_to_image(2, read=True, write=False)
        if impulse_b is not None:
            impulse_b.bind_to_image(3, read=True, write=False)
        fbo.use()
        fbo.viewport = (0, 0, part.width, part.height)
        started = time.perf_counter()
        self._vao(program).render(moderngl.TRIANGLES, vertices=3)
        self._stage("pixels", started)
