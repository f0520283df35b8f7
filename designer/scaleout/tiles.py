"""One image rendered in tiles (here, on a local process pool or a Dask cluster) into EXRs.

Each tile is rendered on the grid of pixel centres of the *whole* image
(:func:`designer.params.pixel_centers` of the full window, sliced), so a tile's pixels are the
samples the whole render takes: with the CPU reference a tiled render equals
``designer.render(..., backend="cpu")`` bit for bit, and on either backend the same tiles give
the same pixels wherever they run. The tiles come back to this process in order, with at most
:func:`pending_tiles` in flight, and go straight into tiled, zip-compressed EXRs
(:func:`designer.imageio.tiled_float_output`), so the image is never held whole anywhere.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .executor import run_tasks, worker_count

if TYPE_CHECKING:
    from distributed import Client

    from ..spec import NoiseSpec

__all__ = [
    "DEFAULT_TILE",
    "EXR_TILE",
    "TileRequest",
    "TiledRender",
    "check_tile",
    "pending_tiles",
    "render_tile",
    "render_tiled",
    "tile_grid",
]

DEFAULT_TILE = 1024
"""Side of a render tile when ``--tile`` is not given, pixels (4 MiB of float32)."""

EXR_TILE = 64
"""The EXR's own tile side, pixels: render tiles are whole multiples of it."""


@dataclass(frozen=True)
class TileRequest:
    """One tile to render (picklable: it travels to the worker).

    Attributes
    ----------
    spec_json : str
        The spec, as :func:`designer.spec.dumps_spec` writes it.
    width, height : int
        The whole image's size, pixels.
    window : (x0, y0, x1, y1)
        The whole image's window, noise units.
    x, y, columns, rows : int
        The tile: top-left pixel (column ``x``, row ``y``) and size.
    backend : {"auto", "gpu", "cpu"}
        "auto" is resolved by the process that renders it (GPU if it can make a context).
    antialias : bool
    channels : tuple of str or None
    """

    spec_json: str
    width: int
    height: int
    window: tuple[float, float, float, float]
    x: int
    y: int
    columns: int
    rows: int
    backend: str = "auto"
    antialias: bool = False
    channels: tuple[str, ...] | None = None


_specs: dict[str, NoiseSpec] = {}


def render_tile(request: TileRequest) -> tuple[NDArray[np.float32], str]:
    """Render one tile in this process.

    Parameters
    ----------
    request : TileRequest

    Returns
    -------
    pixels : ndarray of float32, shape (rows, columns) or (rows, columns, C)
    backend : {"gpu", "cpu"}
        The backend that rendered it.

    Raises
    ------
    designer.BackendUnavailable
        If ``backend="gpu"`` and this process cannot make a GL 4.3 context.
    """
    from .. import api
    from ..params import SampleGrid
    from ..reference import render_slice
    from ..spec import parse_spec

    spec = _specs.get(request.spec_json)
    if spec is None:
        spec = parse_spec(request.spec_json, source="<tile request>")
        _specs.clear()
        _specs[request.spec_json] = spec
    renderer = None
    if request.backend in ("gpu", "auto"):
        try:
            renderer = api.shared_gpu_renderer()
        except api.BackendUnavailable:
            if request.backend == "gpu":
                raise
    params = renderer.params_of(spec) if renderer is not None else None
    whole = SampleGrid.of(
        spec, request.width, request.height, request.window, request.antialias, params
    )
    tile = whole.crop(request.x, request.y, request.columns, request.rows)
    samples = (tile.params, tile.x_centers, tile.y_centers, tile.depth)
    if renderer is not None:
        pixels = renderer.render_grid(
            *samples, antialias=tile.pixel_filter, channels=request.channels
        )
        return np.asarray(pixels, dtype=np.float32), "gpu"
    pixels = render_slice(*samples, tile.pixel_filter, channels=request.channels)
    return np.asarray(pixels, dtype=np.float32), "cpu"


def tile_grid(width: int, height: int, tile: int) -> list[tuple[int, int, int, int]]:
    """The tiles of a W x H image, row by row: ``(x, y, columns, rows)``.

    Parameters
    ----------
    width, height : int
        Image size, pixels.
    tile : int
        Tile side, pixels (edge tiles are cut at the image's edge).

    Returns
    -------
    list of (int, int, int, int)
    """
    return [
        (x, y, min(tile, width - x), min(tile, height - y))
        for y in range(0, height, tile)
        for x in range(0, width, tile)
    ]


def pending_tiles(workers: int) -> int:
    """Tiles in flight at most (submitted and not yet written): two per worker, plus two."""
    return 2 * max(1, workers) + 2


@dataclass(frozen=True)
class TiledRender:
    """What :func:`render_tiled` did.

    Attributes
    ----------
    tiles : int
        Tiles rendered.
    backends : tuple of str
        The backends that rendered them, sorted ("cpu", "gpu").
    seconds : float
        Wall time, rendering and writing.
    workers : int
        Tasks that could run at once (pool processes or cluster threads; 1: here).
    """

    tiles: int
    backends: tuple[str, ...]
    seconds: float
    workers: int


def check_tile(tile: int) -> int:
    """``tile`` if it is a whole multiple of :data:`EXR_TILE` from 64 to 8192, else ValueError."""
    if isinstance(tile, bool) or not isinstance(tile, int) or not 64 <= tile <= 8192:
        raise ValueError(f"tile: {tile!r} is out of range; allowed: 64 to 8192, a multiple of 64")
    if tile % EXR_TILE:
        raise ValueError(f"tile: {tile} is not a multiple of {EXR_TILE}; allowed: 64 to 8192")
    return tile


def render_tiled(
    spec: NoiseSpec,
    width: int,
    height: int,
    window: Sequence[float],
    outputs: Sequence[str | os.PathLike[str]],
    *,
    tile: int = DEFAULT_TILE,
    backend: str = "auto",
    antialias: bool = False,
    channels: Sequence[str] | None = None,
    render_info: dict[str, Any] | None = None,
    jobs: int = 1,
    client: Client | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> TiledRender:
    """Render ``spec`` in tiles into every EXR of ``outputs``, never holding the whole image.

    Parameters
    ----------
    spec : NoiseSpec
    width, height : int
        Image size, pixels.
    window : (x0, y0, x1, y1)
        Noise units (the render's window).
    outputs : sequence of path-like
        ``.exr`` files (directories must exist); each is written atomically.
    tile : int
        Render tile side, pixels (:func:`check_tile`).
    backend : {"auto", "gpu", "cpu"}
        Resolved per process for "auto" (each worker uses its GPU when it can make a context).
    antialias : bool
    channels : sequence of str, optional
        Float channels (:func:`designer.render`'s ``channels``), else the value alone.
    render_info : dict, optional
        Extra entries of the EXRs' ``gabor:render``; ``"backend"`` is set to the backend of
        the first tile (the header is written before the others are rendered; when workers
        differ, :attr:`TiledRender.backends` says so).
    jobs : int
        Local process pool size without ``client`` (1: here; 0: one per core).
    client : distributed.Client, optional
        Render the tiles on this Dask cluster.
    progress : callable ``(done, total) -> None``, optional
        Called after each tile is written.

    Returns
    -------
    TiledRender

    Raises
    ------
    RuntimeError
        A tile failed (after the cluster's retries); no output is written.
    """
    from ..imageio import tiled_float_output
    from ..spec import dumps_spec

    check_tile(tile)
    start = time.perf_counter()
    x0, y0, x1, y1 = (float(v) for v in window)
    bounds = (x0, y0, x1, y1)
    names = None if channels is None else tuple(channels)
    grid = tile_grid(width, height, tile)
    text = dumps_spec(spec)
    requests = [
        (TileRequest(text, width, height, bounds, x, y, w, h, backend, antialias, names),)
        for x, y, w, h in grid
    ]
    workers = worker_count(client, jobs)
    backends: set[str] = set()
    exr_tile = (min(tile, EXR_TILE), min(tile, EXR_TILE))
    with contextlib.ExitStack() as stack:
        writers: list[Callable[[int, int, NDArray[np.float32]], None]] = []
        done = 0
        for index, result, error in run_tasks(
            render_tile,
            requests,
            jobs=jobs,
            client=client,
            ordered=True,
            max_pending=pending_tiles(workers),
            names=[f"tile-{spec.name}"] * len(requests),
        ):
            x, y, _, _ = grid[index]
            if error is not None:
                raise RuntimeError(
                    f"tile at column {x}, row {y}: {type(error).__name__}: {error}"
                ) from None
            pixels, used = result
            if not writers:  # the header records the backend of the first tile
                info = {**(render_info or {}), "backend": used}
                writers = [
                    stack.enter_context(
                        tiled_float_output(
                            path, width, height, exr_tile, spec, render_info=info, channels=names
                        )
                    )
                    for path in outputs
                ]
            backends.add(used)
            for write in writers:
                write(x, y, pixels)
            done += 1
            if progress is not None:
                progress(done, len(grid))
    return TiledRender(
        tiles=len(grid),
        backends=tuple(sorted(backends)),
        seconds=time.perf_counter() - start,
        workers=workers if client is not None or jobs != 1 else 1,
    )
