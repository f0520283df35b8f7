"""The contact sheet: every preset's image in a grid, names under the tiles."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .plan import RENDERER_ID, atomic_path

_TILE_MIN = 96
_TILE_MAX = 192
_SHEET_PAD = 6
_SHEET_LABEL = 20
_SHEET_BACKGROUND = (0.13, 0.13, 0.14)
_SHEET_DPI = 100


@dataclass(frozen=True)
class SheetLayout:
    """Geometry of the contact sheet (pixels).

    Attributes
    ----------
    count : int
        Number of tiles.
    columns, rows : int
        ``columns = ceil(sqrt(count))``, ``rows = ceil(count / columns)``.
    tile : int
        Side of the square a tile's image is fitted into: ``size`` clamped to [96, 192].
    cell_width, cell_height : int
        ``tile + 2 * pad`` and ``tile + label + 2 * pad`` (6 px padding, 20 px label).
    width, height : int
        ``columns * cell_width`` and ``rows * cell_height``: the sheet's size.
    """

    count: int
    columns: int
    rows: int
    tile: int
    cell_width: int
    cell_height: int
    width: int
    height: int

    def tile_origin(self, index: int) -> tuple[int, int]:
        """Top-left pixel ``(x, y)`` of tile ``index``'s image square (row-major order).

        Parameters
        ----------
        index : int
            Tile number, 0 to ``count - 1``.

        Returns
        -------
        tuple of int
            ``(x, y)`` in pixels of the sheet, x to the right, y down.
        """
        row, column = divmod(index, self.columns)
        return column * self.cell_width + _SHEET_PAD, row * self.cell_height + _SHEET_PAD


def contact_sheet_layout(count: int, size: int) -> SheetLayout:
    """The contact sheet's grid for ``count`` presets rendered at ``size``.

    Parameters
    ----------
    count : int
        Number of presets shown (>= 1).
    size : int
        Render size of the gallery, pixels.

    Returns
    -------
    SheetLayout
    """
    if count < 1:
        raise ValueError(f"count: {count} is out of range; allowed: >= 1")
    columns = math.ceil(math.sqrt(count))
    rows = math.ceil(count / columns)
    tile = min(max(int(size), _TILE_MIN), _TILE_MAX)
    cell_width = tile + 2 * _SHEET_PAD
    cell_height = tile + _SHEET_LABEL + 2 * _SHEET_PAD
    return SheetLayout(
        count=count,
        columns=columns,
        rows=rows,
        tile=tile,
        cell_width=cell_width,
        cell_height=cell_height,
        width=columns * cell_width,
        height=rows * cell_height,
    )


# --------------------------------------------------------------------------------------------
# Contact sheet and page


def _fit_tile(rgb: NDArray[np.float32], tile: int) -> NDArray[np.float32]:
    """Resize an RGB image to fit a ``tile`` x ``tile`` square (area-averaged when shrinking)."""
    from skimage.transform import resize

    height, width = rgb.shape[:2]
    scale = tile / max(height, width)
    shape = (max(1, round(height * scale)), max(1, round(width * scale)))
    if shape == (height, width):
        return rgb
    resized = resize(rgb, (*shape, 3), order=1, anti_aliasing=scale < 1.0, preserve_range=True)
    return np.clip(resized, 0.0, 1.0).astype(np.float32)


def read_rgb(path: Path) -> NDArray[np.float32]:
    from ..imageio import read_image

    pixels, _ = read_image(path)
    if pixels.shape[2] == 1:
        pixels = np.repeat(pixels, 3, axis=2)
    return np.ascontiguousarray(pixels[:, :, :3], dtype=np.float32)


def write_contact_sheet(
    path: Path, tiles: Sequence[tuple[str, NDArray[np.float32]]], size: int
) -> SheetLayout:
    """Write the contact sheet: tiles in a grid, each name centred under its tile.

    Parameters
    ----------
    path : Path
        Destination ``.png`` (written atomically).
    tiles : sequence of (str, ndarray of float32, shape (H, W, 3))
        Name and colour image (sRGB in [0, 1]) of each preset, in order.
    size : int
        The gallery's render size (sets the tile size, :func:`contact_sheet_layout`).

    Returns
    -------
    SheetLayout
        The grid drawn; the PNG is ``layout.width`` x ``layout.height`` pixels.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    layout = contact_sheet_layout(len(tiles), size)
    sheet = np.empty((layout.height, layout.width, 3), dtype=np.float32)
    sheet[:] = _SHEET_BACKGROUND
    for index, (_, rgb) in enumerate(tiles):
        fitted = _fit_tile(rgb, layout.tile)
        x, y = layout.tile_origin(index)
        x += (layout.tile - fitted.shape[1]) // 2
        y += (layout.tile - fitted.shape[0]) // 2
        sheet[y : y + fitted.shape[0], x : x + fitted.shape[1]] = fitted

    dpi = _SHEET_DPI
    figure = Figure(figsize=(layout.width / dpi, layout.height / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(figure)
    figure.figimage(sheet, xo=0, yo=0, origin="upper")
    renderer = canvas.get_renderer()
    limit = layout.cell_width - 4
    for index, (name, _) in enumerate(tiles):
        x, y = layout.tile_origin(index)
        centre_x = x + layout.tile / 2
        baseline = y + layout.tile + (_SHEET_LABEL + _SHEET_PAD) / 2  # mid-gap below the tile
        text = figure.text(
            centre_x / layout.width,
            1.0 - baseline / layout.height,
            name,
            color="#f0f0f0",
            fontsize=9,
            ha="center",
            va="center",
        )
        # Shrink, then shorten with an ellipsis, until the name fits under its tile.
        label = name
        while text.get_window_extent(renderer).width > limit:
            fontsize = float(text.get_fontsize())
            if fontsize > 6.5:
                text.set_fontsize(fontsize - 0.5)
            elif len(label) > 2:
                label = label[:-1]
                text.set_text(label.rstrip() + "…")
            else:
                break
    with atomic_path(path) as temp:
        figure.savefig(temp, format="png", dpi=dpi, metadata={"Software": RENDERER_ID})
    return layout
