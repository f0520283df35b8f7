"""Pure helpers for tileable textures (no GL, no GUI): repeat an image to show its seams.

The GUI's *Tile* toggle and the gallery's thumbnails of periodic presets show ``tile_image``
of a render over one period (``view.window`` of a spec with ``view.periodic``): a periodic
noise repeats without a seam, any other image shows its edges.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["tile_image"]


def tile_image(image: ArrayLike, copies: tuple[int, int] = (2, 2)) -> NDArray[np.generic]:
    """Repeat an image ``copies`` times across and down.

    Parameters
    ----------
    image : array_like, shape (H, W) or (H, W, C)
        Any dtype (float noise, 8-bit RGB, ...), row 0 at the top.
    copies : (int, int)
        Copies along x (columns) and y (rows), each >= 1; default 2 x 2.

    Returns
    -------
    tiled : ndarray, shape (copies[1] * H, copies[0] * W[, C])
        Same dtype; ``tiled[i * H + r, j * W + c] == image[r, c]``.

    Examples
    --------
    >>> tile_image(np.array([[1, 2]]), (2, 1)).tolist()
    [[1, 2, 1, 2]]
    """
    array = np.asarray(image)
    if array.ndim not in (2, 3):
        raise ValueError(f"image: expected shape (H, W) or (H, W, C), got {array.shape}")
    across, down = (int(value) for value in copies)
    if across < 1 or down < 1:
        raise ValueError(f"copies: {copies!r} is out of range; allowed: integers >= 1")
    reps = (down, across) if array.ndim == 2 else (down, across, 1)
    return np.tile(array, reps)
