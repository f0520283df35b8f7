"""Public entry points: ``render`` and ``evaluate`` (contract: Public entry points)."""

from __future__ import annotations

import threading
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .animation import check_time
from .params import SampleGrid, check_image_size, check_window, noise_params
from .phasor import check_channels
from .reference import evaluate_points, render_slice

if TYPE_CHECKING:
    from .gpu import GpuRenderer
    from .spec import NoiseSpec

__all__ = ["Backend", "BackendUnavailable", "evaluate", "render", "render_cpu"]

Backend = Literal["auto", "gpu", "cpu"]


class BackendUnavailable(RuntimeError):
    """The requested GPU backend cannot be used (no OpenGL 4.3 context)."""


_gpu_lock = threading.Lock()
_gpu_renderer: GpuRenderer | None = None
_gpu_failure: str | None = None
_fallback_warned = False


def render_cpu(
    spec: NoiseSpec,
    width: int,
    height: int,
    window: ArrayLike | None = None,
    antialias: bool = False,
    channels: Sequence[str] | None = None,
    time: float | None = None,
) -> NDArray[np.float32]:
    """Render with the numpy reference (see :func:`render`)."""
    check_image_size(width, height)
    names = None if channels is None else check_channels(channels)
    grid = SampleGrid.of(spec, width, height, window, antialias, time=time)
    return render_slice(
        grid.params, grid.x_centers, grid.y_centers, grid.depth, grid.pixel_filter, channels=names
    )


def shared_gpu_renderer() -> GpuRenderer:
    """The process's one headless GPU renderer, created on first use (thread-safe).

    Everything in a process that renders on the GPU without a GL context of its own (``render``
    with ``backend="gpu"`` or ``"auto"``, the gallery, bake and tile workers) shares it, so its
    compiled programs and buffers are made once.

    Returns
    -------
    renderer : designer.gpu.GpuRenderer
        On its own headless EGL context.

    Raises
    ------
    BackendUnavailable
        No OpenGL 4.3 context can be made in this process (the first failure is kept and
        raised again without retrying).
    """
    global _gpu_renderer, _gpu_failure
    with _gpu_lock:
        if _gpu_renderer is None and _gpu_failure is None:
            try:
                from .gpu import GpuRenderer, create_headless_context

                _gpu_renderer = GpuRenderer(create_headless_context())
            except Exception as error:  # no EGL, no GL 4.3, driver failure
                _gpu_failure = f"{type(error).__name__}: {error}"
        if _gpu_renderer is None:
            raise BackendUnavailable(f"GPU backend unavailable ({_gpu_failure})")
        return _gpu_renderer


def render(
    spec: NoiseSpec,
    width: int,
    height: int,
    window: ArrayLike | None = None,
    backend: Backend = "auto",
    antialias: bool = False,
    channels: Sequence[str] | None = None,
    time: float | None = None,
) -> NDArray[np.float32]:
    """Render unit-variance noise ``n`` (or a phasor output) on a W x H pixel grid.

    Parameters
    ----------
    spec : NoiseSpec
    width, height : int
        Image size in pixels.
    window : (x0, y0, x1, y1), optional
        Region shown, noise units; default ``spec.view.window``. Pixel (row r, column c)
        samples ``x = x0 + (c + 0.5)(x1 - x0)/W``, ``y = y1 - (r + 0.5)(y1 - y0)/H``.
    backend : {"auto", "gpu", "cpu"}
        "cpu" is the numpy reference, "gpu" the GLSL renderer through a headless moderngl
        context, "auto" the GPU when a context can be made, else the CPU with one warning.
    antialias : bool
        Return the noise convolved with the contract's Gaussian pixel filter (standard
        deviation half the pixel spacing along each axis), computed analytically per kernel
        (no supersampling): content far above the Nyquist frequency fades to 0 instead of
        aliasing. Still divided by the unfiltered sigma. Default: exact point samples.
        Phasor outputs filter the complex sum ``Z``.
    channels : sequence of str, optional
        Any of ``"value"``, ``"phase"``, ``"intensity"`` (:mod:`designer.phasor`), in the
        order wanted: the value (below), ``arg Z / (2 pi) + 0.5`` in [0, 1] and ``|Z| /
        sigma``, all from one render. Default: the value alone, shape (H, W).
    time : float, optional
        The frame of an animated spec (``spec.animation``, version 4), seconds: each kernel's
        phase advances by ``2 pi nu_i t`` and the noise drifts by ``drift t``. Default 0,
        the still noise bit for bit (a spec without animation is the same at every time).

    Returns
    -------
    image : ndarray of float32, shape (H, W), or (H, W, C) when ``channels`` is given
        Row 0 is the top of the window. Solid noise shows the slice ``z = spec.view.z``. The
        value is ``n`` for ``spec.output.mode == "gabor"`` and ``profile(arg Z)`` in
        [-1, 1] for ``"phasor"``.
    """
    check_image_size(width, height)
    names = None if channels is None else check_channels(channels)
    if time is not None:
        time = check_time(time)
    if backend == "cpu":
        return render_cpu(spec, width, height, window, antialias, names, time)
    if backend not in ("gpu", "auto"):
        raise ValueError(f"backend: {backend!r} is not allowed; expected 'auto', 'gpu' or 'cpu'")
    try:
        renderer = shared_gpu_renderer()
    except BackendUnavailable as error:
        if backend == "gpu":
            raise
        global _fallback_warned
        if not _fallback_warned:
            _fallback_warned = True
            warnings.warn(f"{error}; using the CPU reference", RuntimeWarning, stacklevel=2)
        return render_cpu(spec, width, height, window, antialias, names, time)
    result: NDArray[np.float32] = renderer.render(
        spec,
        width,
        height,
        check_window(spec, window),
        antialias=antialias,
        channels=names,
        time=time,
    )
    return result


def evaluate(
    spec: NoiseSpec,
    points: ArrayLike,
    normals: ArrayLike | None = None,
    channels: Sequence[str] | None = None,
    time: float | None = None,
    gradient: bool = False,
) -> NDArray[np.float32]:
    """Evaluate unit-variance noise (or a phasor output) at arbitrary points (numpy reference).

    Parameters
    ----------
    spec : NoiseSpec
    points : array_like of float, shape (N, 2) or (N, 3)
        Noise-unit coordinates: (N, 2) for 2D noise, (N, 3) for solid and surface noise. For
        those, (N, 2) points are taken on the plane ``z = spec.view.z``.
    normals : array_like of float, shape (N, 3) or (3,), optional
        Surface noise only: the surface normal at each point (default +z, the plane).
    channels : sequence of str, optional
        As for :func:`render`; default the value alone.
    time : float, optional
        As for :func:`render`: the frame of an animated spec, seconds (default 0). The drift
        moves x and y (solid and surface points keep their z).
    gradient : bool, optional
        Also return the value's gradient, analytic (contract: Displacement); not together
        with ``channels``. ``D`` is the noise's dimension (3 for solid and surface noise, also
        when (N, 2) points are given); surface noise's gradient holds the normals fixed. It is
        the spatial gradient at ``time`` (a drift only translates the noise).

    Returns
    -------
    values : ndarray of float32, shape (N,), (N, C) when ``channels`` is given, or (N, 1 + D)
        The value: ``n``, or ``profile(arg Z)`` for ``spec.output.mode == "phasor"``; with
        ``gradient``, its gradient per noise unit in columns 1 .. D.
    """
    names = None if channels is None else check_channels(channels)
    params = noise_params(spec).at_time(time)
    array = np.asarray(points, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] not in (2, 3):
        raise ValueError(f"points: expected shape (N, 2) or (N, 3), got {array.shape}")
    if params.dims == 3 and array.shape[1] == 2:
        array = np.column_stack([array, np.full(len(array), spec.view.z)])
    if normals is not None and not params.surface:
        raise ValueError("normals: only surface noise takes normals")
    return evaluate_points(params, array, normals, names, gradient=gradient)
