"""Write the image maps of the varied presets: ``presets/<name>_maps/*.png``, reproducibly.

Usage: ``python presets/make_maps.py [--check]`` (from the checkout; ``--check`` writes nothing
and exits 1 when a committed map differs from what this script computes).

Every map is a 16-bit grey PNG of :data:`SIDE` x :data:`SIDE` pixels over its preset's
``view.window`` (pixel centres as in the contract's *Images*: row 0 at the top, y up), read by
the preset's image field with a ``range`` (an integer image maps [0, 1] to it). The fields
themselves are closed-form functions of the plane, below:

- ``wood-around-a-knot``: the grain follows the streamlines of a uniform flow around an
  elliptical knot (the potential flow past a cylinder, stretched): the rotation turns the
  stripes along the streamlines, and the frequency scale is the streamlines' density
  (``|grad psi|``), so the grain bunches up beside the knot and opens out before and after it;
  inside the knot, tight elliptical rings.
- ``fingerprint-loop``: the ridge flow of a loop (Sherlock and Monro's orientation model, one
  core and one delta: half the difference of their polar angles) over a gentle arch.
- ``fabric-following-a-fold``: a fold runs across the cloth along a curve; near it the weave
  turns to follow the fold and bunches up (rotation and frequency scale), fading out at the
  fold's ends and away from it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

HERE = Path(__file__).resolve().parent
SIDE = 256
"""Pixels per side of every map."""

Array = NDArray[np.float64]
Window = tuple[float, float, float, float]


def pixel_grid(window: Window, side: int = SIDE) -> tuple[Array, Array]:
    """The noise-space ``(x, y)`` of every pixel centre of a map over ``window``.

    Parameters
    ----------
    window : (x0, y0, x1, y1)
        Noise units.
    side : int
        Pixels per side.

    Returns
    -------
    x, y : ndarray of float64, shape (side, side)
        Row 0 at the top (largest y).
    """
    x0, y0, x1, y1 = window
    xs = x0 + (np.arange(side) + 0.5) * (x1 - x0) / side
    ys = y1 - (np.arange(side) + 0.5) * (y1 - y0) / side
    grid_x, grid_y = np.meshgrid(xs, ys)
    return grid_x, grid_y


def gradient(function: Callable[[Array, Array], Array], x: Array, y: Array) -> tuple[Array, Array]:
    """Central differences of a scalar function of the plane (step 1e-5 noise units).

    Parameters
    ----------
    function : callable
        ``f(x, y)`` on arrays.
    x, y : ndarray of float64
        Where.

    Returns
    -------
    fx, fy : ndarray of float64
        The partial derivatives.
    """
    h = 1e-5
    fx = (function(x + h, y) - function(x - h, y)) / (2 * h)
    fy = (function(x, y + h) - function(x, y - h)) / (2 * h)
    return fx, fy


def orientation_degrees(gx: Array, gy: Array) -> Array:
    """The angle of vectors, degrees in [0, 180) (an orientation: modulo 180)."""
    return np.mod(np.degrees(np.arctan2(gy, gx)), 180.0)


# ---- wood around a knot -----------------------------------------------------------------------

WOOD_WINDOW: Window = (0.0, 0.0, 2.0, 2.0)
KNOT_CENTRE = (0.92, 1.06)
KNOT_AXES = (0.42, 0.24)
"""Semi-axes of the knot's ellipse along x and y, noise units."""
WOOD_SCALE_RANGE = (0.25, 2.25)
KNOT_RING_SCALE = 1.5
"""Frequency scale of the knot's own rings (tighter than the grain)."""


def wood_fields(x: Array, y: Array) -> tuple[Array, Array]:
    """Rotation (degrees) and frequency scale of the wood preset at points.

    The grain is along x with its wave vector along y (the preset's orientation is 90
    degrees). Outside the knot the stripes follow the level sets of the stream function
    ``psi = b v (1 - 1 / (u^2 + v^2))`` of a flow past the unit circle in the knot's stretched
    coordinates ``u = (x - cx) / a``, ``v = (y - cy) / b`` (far away ``psi`` is ``y - cy``);
    the wave vector is ``grad psi`` (rotation: its angle less 90 degrees) and the frequency
    scales with ``|grad psi|`` (clamped into the map's range). Inside, rings: the level sets of
    ``u^2 + v^2`` at :data:`KNOT_RING_SCALE`. A slow waviness of a few degrees runs along the
    grain.
    """
    (cx, cy), (a, b) = KNOT_CENTRE, KNOT_AXES

    def stream(px: Array, py: Array) -> Array:
        u, v = (px - cx) / a, (py - cy) / b
        r2 = np.maximum(u * u + v * v, 1e-12)
        return b * v * (1.0 - 1.0 / r2)

    def rings(px: Array, py: Array) -> Array:
        u, v = (px - cx) / a, (py - cy) / b
        return u * u + v * v

    gx, gy = gradient(stream, x, y)
    rx, ry = gradient(rings, x, y)
    inside = rings(x, y) < 1.0
    angle = np.where(inside, orientation_degrees(rx, ry), orientation_degrees(gx, gy))
    wave = 4.0 * np.sin(2 * np.pi * (0.55 * x + 0.2 * y) + 0.7)
    rotation = np.mod(angle - 90.0 + np.where(inside, 0.0, wave), 180.0)
    lo, hi = WOOD_SCALE_RANGE
    scale = np.where(inside, KNOT_RING_SCALE, np.clip(np.hypot(gx, gy), lo + 0.2, hi))
    return rotation, scale


# ---- a fingerprint's loop ---------------------------------------------------------------------

PRINT_WINDOW: Window = (0.0, 0.0, 1.0, 1.0)
CORE = (0.47, 0.56)
DELTA = (0.72, 0.24)


def fingerprint_rotation(x: Array, y: Array) -> Array:
    """The ridge direction of a loop, degrees in [0, 180).

    Sherlock and Monro's model: the ridges at ``z`` run at ``(arg(z - core) - arg(z - delta))
    / 2``; with the preset's orientation of 90 degrees (stripes along x before rotation) the
    rotation is that angle itself. A slight arch (up to 12 degrees) bends the ridges far below
    and above the singular points the way the crease and the tip of a finger do.
    """
    core = np.arctan2(y - CORE[1], x - CORE[0])
    delta = np.arctan2(y - DELTA[1], x - DELTA[0])
    arch = 12.0 * np.sin(np.pi * (x - 0.5)) * np.tanh(3.0 * (y - 0.4))
    return np.mod(np.degrees(0.5 * (core - delta)) + arch, 180.0)


# ---- fabric following a fold ------------------------------------------------------------------

FABRIC_WINDOW: Window = (0.0, 0.0, 2.0, 2.0)
FOLD_START, FOLD_END, FOLD_BOW = (0.15, 1.55), (1.85, 0.45), 0.22
"""The fold: a quadratic curve from start to end, bowed sideways by ``FOLD_BOW`` units."""
FOLD_WIDTH = 0.2
"""The fold's half width (the Gaussian's scale across it), noise units."""
FOLD_TURN = 1.0
"""Of the way the weave turns to follow the fold at its middle (0: not at all, 1: fully)."""
FOLD_BUNCH = 0.6
"""Extra frequency scale at the fold's middle (the cloth gathers there)."""
FABRIC_SCALE_RANGE = (0.5, 2.0)


def fold_curve(samples: int = 2001) -> tuple[Array, Array, Array]:
    """Points of the fold, their tangent angle (radians) and their curve parameter in [0, 1]."""
    t = np.linspace(0.0, 1.0, samples)
    start, end = np.array(FOLD_START), np.array(FOLD_END)
    chord = end - start
    normal = np.array([-chord[1], chord[0]]) / np.hypot(*chord)
    points = start + t[:, None] * chord + (4 * FOLD_BOW * t * (1 - t))[:, None] * normal
    tangent = chord + ((4 * FOLD_BOW * (1 - 2 * t))[:, None] * normal)
    return points, np.arctan2(tangent[:, 1], tangent[:, 0]), t


def fabric_fields(x: Array, y: Array) -> tuple[Array, Array]:
    """Rotation (degrees) and frequency scale of the fabric preset at points.

    ``g = exp(-(d / w)^2) sin(pi t)``: ``d`` the distance to the nearest point of the fold,
    ``t`` that point's parameter (so the fold fades at both ends). The weave (threads at 0 and
    90 degrees) turns by ``FOLD_TURN * g`` of the angle that lines its nearest thread
    direction up with the fold's tangent, and its frequency scales by ``1 + FOLD_BUNCH * g``.
    """
    points, tangent, t = fold_curve()
    flat = np.stack([x.ravel(), y.ravel()], axis=-1)
    nearest = np.empty(len(flat), dtype=np.int64)
    distance = np.empty(len(flat))
    step = 256  # pixels per chunk: a (256, samples) distance table stays in the cache
    for start in range(0, len(flat), step):
        chunk = flat[start : start + step]
        dx = chunk[:, 0:1] - points[None, :, 0]
        dy = chunk[:, 1:2] - points[None, :, 1]
        d2 = dx * dx + dy * dy
        nearest[start : start + step] = np.argmin(d2, axis=1)
        distance[start : start + step] = np.sqrt(np.min(d2, axis=1))
    weight = np.exp(-((distance / FOLD_WIDTH) ** 2)) * np.sin(np.pi * t[nearest])
    # the turn that brings the nearest of the threads (every 90 degrees) along the fold
    turn = np.degrees(tangent[nearest])
    turn = (turn + 45.0) % 90.0 - 45.0
    rotation = np.mod(FOLD_TURN * weight * turn, 180.0).reshape(x.shape)
    scale = (1.0 + FOLD_BUNCH * weight).reshape(x.shape)
    return rotation, scale


# ---- the files --------------------------------------------------------------------------------


def encode(values: Array, value_range: tuple[float, float]) -> NDArray[np.uint16]:
    """Values as 16-bit pixels of an image field with ``range`` (``lo + p / 65535 (hi - lo)``).

    Parameters
    ----------
    values : ndarray of float64
        Inside ``value_range`` (checked).
    value_range : (lo, hi)

    Returns
    -------
    ndarray of uint16
    """
    lo, hi = value_range
    if values.min() < lo - 1e-9 or values.max() > hi + 1e-9:
        raise ValueError(f"map values {values.min()}..{values.max()} outside {value_range}")
    return np.round((values - lo) / (hi - lo) * 65535.0).astype(np.uint16)


def all_maps() -> dict[str, tuple[NDArray[np.uint16], tuple[float, float]]]:
    """Every map, by its path relative to ``presets/``: the pixels and the field's range."""
    maps: dict[str, tuple[NDArray[np.uint16], tuple[float, float]]] = {}
    wood_rotation, wood_scale = wood_fields(*pixel_grid(WOOD_WINDOW))
    maps["wood-around-a-knot_maps/rotation.png"] = (encode(wood_rotation, (0, 180)), (0, 180))
    maps["wood-around-a-knot_maps/frequency_scale.png"] = (
        encode(wood_scale, WOOD_SCALE_RANGE),
        WOOD_SCALE_RANGE,
    )
    print_rotation = fingerprint_rotation(*pixel_grid(PRINT_WINDOW))
    maps["fingerprint-loop_maps/rotation.png"] = (encode(print_rotation, (0, 180)), (0, 180))
    fabric_rotation, fabric_scale = fabric_fields(*pixel_grid(FABRIC_WINDOW))
    maps["fabric-following-a-fold_maps/rotation.png"] = (
        encode(fabric_rotation, (0, 180)),
        (0, 180),
    )
    maps["fabric-following-a-fold_maps/frequency_scale.png"] = (
        encode(fabric_scale, FABRIC_SCALE_RANGE),
        FABRIC_SCALE_RANGE,
    )
    return maps


def write_png16(path: Path, pixels: NDArray[np.uint16]) -> None:
    """Write a one-channel 16-bit PNG."""
    import OpenImageIO as oiio

    path.parent.mkdir(parents=True, exist_ok=True)
    output = oiio.ImageOutput.create(str(path))
    if output is None:
        raise OSError(f"cannot write {path}: {oiio.geterror()}")
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], 1, oiio.UINT16)
    ok = output.open(str(path), spec) and output.write_image(pixels[:, :, None])
    message = output.geterror()
    output.close()
    if not ok:
        raise OSError(f"cannot write {path}: {message}")


def read_png16(path: Path) -> NDArray[np.uint16] | None:
    """A map as committed, or None when it is missing."""
    import OpenImageIO as oiio

    if not path.is_file():
        return None
    buf = oiio.ImageBuf(str(path))
    pixels = buf.get_pixels(oiio.UINT16)
    if pixels is None:
        return None
    return np.asarray(pixels)[:, :, 0]


def main(argv: list[str] | None = None) -> int:
    """Write (or ``--check``) every map."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare, write nothing")
    args = parser.parse_args(argv)
    stale = []
    for relative, (pixels, _) in all_maps().items():
        path = HERE / relative
        if args.check:
            committed = read_png16(path)
            if committed is None or not np.array_equal(committed, pixels):
                stale.append(relative)
        else:
            write_png16(path, pixels)
            print(f"wrote {path.relative_to(HERE.parent)}")
    for relative in stale:
        print(f"stale: {relative} (run python presets/make_maps.py)", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    raise SystemExit(main())
