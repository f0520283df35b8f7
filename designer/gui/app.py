"""The Gabor Designer GUI: hello_imgui docking app around :class:`~designer.gui.state.AppState`.

Layout (built once, at start-up): the spectrum canvas (left, with the region list below it),
the preview and the FFT estimate (top right), the kernel/spec panel and the colormap editor,
and the preset browser (bottom right). Each panel is one ``gui_*`` function that reads the
state and returns an :class:`~designer.gui.state.Edit` (or None); :func:`_apply` applies it
through :func:`~designer.gui.state.apply_edit`, which records undo history.

GL resources (textures, the GPU renderer) live in :class:`GlResources`, made in
``callbacks.post_init`` (moderngl attaches to imgui's GL context) and released in
``callbacks.before_exit``. Slow work runs on :class:`~designer.gui.worker.LatestWorker`
threads: the analytic spectrum heat map, the measured (Welch) spectrum of the preview and its
expectation, preset thumbnails, and the preview itself when it is rendered with the CPU
reference.

Preview backend: ``$GABOR_DESIGNER_GUI_BACKEND`` = ``auto`` (default: the GPU renderer on
imgui's context when ``designer.gpu`` provides one that works, else the CPU reference on a
worker thread), ``gpu`` or ``cpu``.
"""

from __future__ import annotations

import ctypes
import itertools
import os
import random
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from designer.gui import files
from designer.gui.canvas import (
    Sector,
    fit_scale,
    from_polar,
    hit_test,
    nice_ticks,
    sector_outline,
    to_polar,
)
from designer.gui.interaction import PointerInput, canvas_step, sectors_of
from designer.gui.jobs import (
    FFT_SEGMENT,
    THUMB_SIZE,
    HeatJob,
    MeasuredHeatJob,
    MeasureJob,
    PreviewJob,
    expected_spectrum,
    heat_map,
    measure,
    measured_heat,
    measured_heat_segment,
    render_preview,
    spec_params,
    thumbnails,
    watch_parent,
)
from designer.gui.preview import (
    PreviewRequest,
    PreviewScheduler,
    Throttle,
    frame_stats,
    rgba8,
    spectrum_rgba,
    zoom_window,
)
from designer.gui.state import (
    AppState,
    Edit,
    apply_edit,
    duplicate_region,
    move_region,
    redo,
    remap_after_move,
    remap_after_remove,
    remove_region,
    set_region_enabled,
    set_region_field,
    undo,
)
from designer.gui.worker import LatestWorker
from designer.spec import (
    NAMED_COLORMAPS,
    UINT32_MAX,
    NoiseSpec,
    SpecError,
    load_spec,
    parse_spec,
    replace,
    save_spec,
    spec_to_dict,
)

__all__ = ["GlResources", "Options", "Session", "build_runner_params", "make_session", "run_gui"]

Window = tuple[float, float, float, float]

BACKEND_ENV = "GABOR_DESIGNER_GUI_BACKEND"
_SINGLE_THREAD_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
PRESETS_ENV = "GABOR_DESIGNER_PRESETS_DIR"
HEAT_GRID = 96
HEAT_GRID_DRAG = 48
# While dragging, the heat map and the measured spectrum follow at these rates (seconds between
# updates), which leaves the CPU to llvmpipe for the frame itself (the issue asks >= 5 FFT/s).
HEAT_INTERVAL_DRAG = 1 / 15
MEASURE_INTERVAL_DRAG = 1 / 10
WINDOW_SIZE = (1500, 950)
# Window background, drawn by one glClear instead of per window (see _setup_style).
BACKGROUND = (0.06, 0.06, 0.06, 1.0)

# Colours (RGBA floats).
_REGION_COLOURS = [
    (0.30, 0.75, 1.00),
    (1.00, 0.60, 0.20),
    (0.45, 0.95, 0.45),
    (0.95, 0.40, 0.75),
    (0.95, 0.90, 0.30),
    (0.60, 0.55, 1.00),
]


def _u32(r: float, g: float, b: float, a: float = 1.0) -> int:
    from imgui_bundle import imgui

    return int(imgui.color_convert_float4_to_u32(imgui.ImVec4(r, g, b, a)))


# --------------------------------------------------------------------------------------------
# GL resources


@dataclass
class GlResources:
    """Everything tied to the GL context (separate from :class:`AppState`).

    Attributes
    ----------
    ctx : moderngl.Context or None
        moderngl attached to imgui's context (made in post_init).
    textures : dict of str to moderngl.Texture
        RGBA8 textures by name ("preview", "heat", "fft_measured", "fft_analytic", thumbnails).
    gpu : object or None
        A ``designer.gpu.GpuRenderer`` on ``ctx``, if one could be made and is wanted.
    gpu_note : str
        Why the GPU renderer is or is not used (shown in the preview panel).
    """

    ctx: Any = None
    textures: dict[str, Any] = field(default_factory=dict)
    gpu: Any = None
    gpu_note: str = ""
    material: Any = None
    """The material preview panel (designer.gui_material.MaterialPanel), made in post_init."""

    def upload(self, name: str, width: int, height: int, data: bytes) -> None:
        """Create or update texture ``name`` with RGBA8 ``data`` (rows top to bottom)."""
        if self.ctx is None:
            return
        import moderngl

        texture = self.textures.get(name)
        if texture is None or texture.size != (width, height):
            if texture is not None:
                texture.release()
            texture = self.ctx.texture((width, height), 4, data)
            texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
            texture.repeat_x = texture.repeat_y = False
            self.textures[name] = texture
        else:
            texture.write(data)

    def ref(self, name: str) -> Any:
        """``imgui.ImTextureRef`` of texture ``name``, or None."""
        from imgui_bundle import imgui

        texture = self.textures.get(name)
        return None if texture is None else imgui.ImTextureRef(texture.glo)

    def release(self) -> None:
        """Free every texture and the GPU renderer (before_exit)."""
        if self.material is not None:
            self.material.release()
            self.material = None
        for texture in self.textures.values():
            texture.release()
        self.textures.clear()
        release = getattr(self.gpu, "release", None)
        if callable(release):
            release()
        self.gpu = None


# --------------------------------------------------------------------------------------------
# Background jobs


# --------------------------------------------------------------------------------------------
# Session: state + GL + workers + automation


@dataclass
class Options:
    """Automation flags (``--frames``, ``--screenshot``, ``--replay-drag``)."""

    frames: int | None = None
    screenshot: str | None = None
    replay_drag: bool = False
    metrics_path: str | None = None


@dataclass
class DialogState:
    """The path prompt of File > Open / Save As / Export."""

    mode: str = ""
    text: str = ""
    open_requested: bool = False


@dataclass
class Session:
    """The running app: the :class:`AppState` plus what is not design state.

    Attributes
    ----------
    state : AppState
    gl : GlResources
    options : Options
    """

    state: AppState
    gl: GlResources = field(default_factory=GlResources)
    options: Options = field(default_factory=Options)
    scheduler: PreviewScheduler = field(default_factory=PreviewScheduler)
    preview_worker: LatestWorker[PreviewJob, NDArray[np.float32]] | None = None
    heat_worker: LatestWorker[HeatJob, bytes] | None = None
    measured_heat_worker: LatestWorker[MeasuredHeatJob, tuple[bytes, int, int, Window]] | None = (
        None
    )
    measure_worker: LatestWorker[MeasureJob, NDArray[np.float64]] | None = None
    expected_worker: (
        LatestWorker[tuple[NoiseSpec, tuple[float, float]], NDArray[np.float64]] | None
    ) = None
    thumb_worker: LatestWorker[tuple[files.Preset, ...], dict[str, bytes]] | None = None
    preview_image: NDArray[np.float32] | None = None
    preview_serial: int = 0
    """Counts the images shown in the preview (what the measured heat map was made from)."""
    preview_spec: NoiseSpec | None = None
    preview_window: Window | None = None
    preview_error: str | None = None
    preview_seconds: float = 0.0
    heat_bounds: Window | None = None
    heat_key: tuple[Any, ...] | None = None
    measured: tuple[NoiseSpec, tuple[float, float], NDArray[np.float64]] | None = None
    expected: tuple[NoiseSpec, tuple[float, float], NDArray[np.float64]] | None = None
    expected_requested: tuple[NoiseSpec, tuple[float, float]] | None = None
    fidelity: float | None = None
    fft_stamps: list[float] = field(default_factory=list)
    autosaver: files.Autosaver = field(default_factory=files.Autosaver)
    dialog: DialogState = field(default_factory=DialogState)
    presets_dir: Path = field(default_factory=files.default_presets_dir)
    presets: list[files.Preset] = field(default_factory=list)
    presets_requested: bool = False
    frame: int = 0
    last_frame_at: float | None = None
    frame_times: list[float] = field(default_factory=list)
    drag_frame_times: list[float] = field(default_factory=list)
    replay: ReplayDrag | None = None
    metrics: dict[str, float] = field(default_factory=dict)
    title_shown: str = ""
    error_open_requested: bool = False
    pools: list[Any] = field(default_factory=list)
    preview_rect: tuple[float, float, float, float] | None = None
    widget_ids: dict[str, int] = field(default_factory=dict)
    python_seconds: float = 0.0
    menu_window: str = ""
    seed_text: str | None = None
    params_worker: LatestWorker[NoiseSpec, Any] | None = None
    params_cache: dict[NoiseSpec, Any] = field(default_factory=dict)
    params_requested: NoiseSpec | None = None
    gpu_pending: PreviewRequest | None = None
    measured_pending_expected: tuple[NoiseSpec, tuple[float, float]] | None = None
    drag_fft_updates: int = 0
    python_times: list[float] = field(default_factory=list)
    heat_throttle: Throttle = field(default_factory=lambda: Throttle(HEAT_INTERVAL_DRAG))
    measure_throttle: Throttle = field(default_factory=lambda: Throttle(MEASURE_INTERVAL_DRAG))
    measure_pending: bool = False
    was_dragging: bool = False

    def start_workers(self) -> None:
        """Start the background threads and their two worker processes.

        The preview (when rendered on the CPU) has a process of its own so that a slow heat
        map never delays it; the heat map, the expected spectrum and the thumbnails share the
        other. The measured spectrum (one FFT, numpy releases the GIL) runs on its thread.
        """
        from concurrent.futures import ProcessPoolExecutor
        from multiprocessing import get_context

        # The jobs are small numpy computations. OpenBLAS's threads spin for a while after each
        # call (numpy's leggauss calls LAPACK), and with a job every frame two idle-spinning
        # workers took a whole core from llvmpipe while dragging (frame 38 -> 21 ms when
        # fixed). Spawned workers inherit the environment: one BLAS thread each.
        for variable in _SINGLE_THREAD_ENV:
            os.environ.setdefault(variable, "1")
        context = get_context("spawn")  # never fork a process holding a GL context
        parent = (os.getpid(),)
        preview_pool = ProcessPoolExecutor(
            1, mp_context=context, initializer=watch_parent, initargs=parent
        )
        aux_pool = ProcessPoolExecutor(
            1, mp_context=context, initializer=watch_parent, initargs=parent
        )
        self.pools = [preview_pool, aux_pool]
        self.preview_worker = LatestWorker(render_preview, "gui-preview", preview_pool)
        self.params_worker = LatestWorker(spec_params, "gui-params", preview_pool)
        self.heat_worker = LatestWorker(heat_map, "gui-heat", aux_pool)
        self.measure_worker = LatestWorker(measure, "gui-measure")
        self.measured_heat_worker = LatestWorker(measured_heat, "gui-measured-heat")
        self.expected_worker = LatestWorker(expected_spectrum, "gui-expected", aux_pool)
        self.thumb_worker = LatestWorker(thumbnails, "gui-thumbs", aux_pool)

    def heat_worker_idle(self) -> bool:
        """Whether both heat-map workers (analytic and measured) are idle."""
        workers = (self.heat_worker, self.measured_heat_worker)
        return all(worker is None or worker.idle for worker in workers)

    def workers(self) -> tuple[LatestWorker[Any, Any] | None, ...]:
        """Every background worker (None where not started)."""
        return (
            self.params_worker,
            self.preview_worker,
            self.heat_worker,
            self.measured_heat_worker,
            self.measure_worker,
            self.expected_worker,
            self.thumb_worker,
        )

    def workers_idle(self) -> bool:
        """Whether no background job is running or waiting."""
        return all(worker is None or worker.idle for worker in self.workers())

    def stop_workers(self) -> None:
        """Stop the background threads and worker processes."""
        for pool in self.pools:
            pool.shutdown(wait=False, cancel_futures=True)
        self.pools = []
        for worker in self.workers():
            if worker is not None:
                worker.stop(timeout=2.0)

    def show_error(self, message: str) -> None:
        """Open the error popup with ``message`` (the app keeps running)."""
        self.state.error = message
        self.error_open_requested = True


def _apply(session: Session, edit: Edit | None) -> None:
    if edit is not None:
        apply_edit(session.state, edit.spec, edit.label, edit.coalesce)


# --------------------------------------------------------------------------------------------
# Per-frame work (pre_new_frame): timing, workers, textures, autosave, automation


def _frame_tick(session: Session) -> None:
    now = time.perf_counter()
    if session.frame > 0:
        session.python_times.append(session.python_seconds)
    session.python_seconds = 0.0
    if session.last_frame_at is not None:
        interval = now - session.last_frame_at
        session.frame_times.append(interval)
        if session.state.drag is not None:
            session.drag_frame_times.append(interval)
    session.last_frame_at = now
    session.frame += 1
    state = session.state
    _update_preview(session)
    _update_heat(session)
    _update_fft(session)
    _update_thumbnails(session)
    session.autosaver.update(state.spec, state.path, state.dirty)
    _update_title(session)
    if session.replay is not None:
        session.replay.step(session)
    if session.options.frames is not None and session.frame >= session.options.frames:
        _request_exit()


def _request_exit() -> None:
    from imgui_bundle import hello_imgui

    hello_imgui.get_runner_params().app_shall_exit = True


def _preview_key(state: AppState) -> tuple[NoiseSpec, Window]:
    return state.spec, state.shown_window


def _show_preview(
    session: Session, request: PreviewRequest, spec: NoiseSpec, window: Window, image: Any
) -> None:
    from designer.colormap import apply_colormap

    array = np.asarray(image, dtype=np.float32)
    rgb = apply_colormap(array, spec.colormap.resolved_stops())
    session.gl.upload("preview", array.shape[1], array.shape[0], rgba8(rgb))
    session.preview_image = array
    session.preview_serial += 1
    session.preview_spec = spec
    session.preview_window = window
    session.preview_error = None
    session.scheduler.shown(request)
    session.measure_pending = True  # submitted by _update_fft (throttled while dragging)


def _update_preview(session: Session) -> None:
    state = session.state
    key = _preview_key(state)
    worker = session.preview_worker
    if worker is not None:
        result = worker.take()
        if result is not None:
            job = result.key
            if result.value is not None:
                _show_preview(session, job.request, job.spec, job.window, result.value)
                session.preview_seconds = result.seconds
            else:
                session.preview_error = result.error
                session.scheduler.shown(job.request)  # do not retry a failing design
    dragging = state.drag is not None
    finished = session.was_dragging and not dragging  # released: the design is final
    session.was_dragging = dragging
    request = session.scheduler.want(key, dragging=dragging, finished=finished)
    if session.gl.gpu is not None:
        _update_preview_gpu(session, request)
    elif request is not None and worker is not None:
        spec, window = key
        worker.submit(PreviewJob(request, spec, window))


def _update_preview_gpu(session: Session, request: PreviewRequest | None) -> None:
    """GPU preview: ``noise_params`` (~0.1 s of quadrature) comes from a worker process, the
    render itself (milliseconds) runs here on imgui's context. While the parameters of the
    newest design are on their way, the newest design that has them is shown as a draft."""
    if request is not None:
        session.gpu_pending = request
    cache = session.params_cache
    worker = session.params_worker
    arrived: NoiseSpec | None = None
    if worker is not None:
        result = worker.take()
        if result is not None:
            if result.value is not None:
                cache[result.key] = result.value
                arrived = result.key
                while len(cache) > 16:
                    cache.pop(next(iter(cache)))
            else:
                session.preview_error = result.error
    pending = session.gpu_pending
    if pending is None:
        return
    spec: NoiseSpec = pending.key[0]  # type: ignore[index]
    window: Window = pending.key[1]  # type: ignore[index]
    params = _cached_params(session, spec)
    if params is None:
        if session.params_requested != spec and worker is not None:
            session.params_requested = spec
            worker.submit(spec)
        if arrived is not None and arrived != spec:  # interim feedback while dragging
            interim = PreviewRequest((arrived, window), session.scheduler.draft)
            _render_gpu(session, interim, arrived, window, cache[arrived])
        return
    session.gpu_pending = None
    _render_gpu(session, pending, spec, window, params)


def _cached_params(session: Session, spec: NoiseSpec) -> Any:
    try:
        return session.params_cache.get(spec)
    except TypeError:  # an unhashable spec: compute here
        from designer.params import noise_params

        return noise_params(spec)


def _render_gpu(
    session: Session, request: PreviewRequest, spec: NoiseSpec, window: Window, params: Any
) -> None:
    from designer.params import pixel_centers

    start = time.perf_counter()
    try:
        size = request.size
        x_centers, y_centers = pixel_centers(window, size, size)
        depth = float(spec.view.z) if params.dims == 3 else None
        image = session.gl.gpu.render_grid(params, x_centers, y_centers, depth)
    except Exception as error:  # shown in the panel; the app keeps running
        session.preview_error = f"{type(error).__name__}: {error}"
        session.scheduler.shown(request)
    else:
        _show_preview(session, request, spec, window, image)
        session.preview_seconds = time.perf_counter() - start
    finally:
        if session.gl.ctx is not None:
            session.gl.ctx.screen.use()


def _update_heat(session: Session) -> None:
    """The canvas heat map: the analytic spectrum of the design, or the measured one of the
    preview (``flags.heatmap_measured``), each from its worker, throttled while dragging."""
    state = session.state
    measured = state.flags.heatmap_measured
    analytic_result = session.heat_worker.take() if session.heat_worker else None
    measured_result = session.measured_heat_worker.take() if session.measured_heat_worker else None
    if not measured and analytic_result is not None and analytic_result.value is not None:
        job = analytic_result.key
        session.gl.upload("heat", job.grid, job.grid, analytic_result.value)
        session.heat_bounds = job.bounds
    if measured and measured_result is not None and measured_result.value is not None:
        data, width, height, bounds = measured_result.value
        session.gl.upload("heat", width, height, data)
        session.heat_bounds = bounds
    if not state.flags.show_heatmap or state.canvas.width < 2:
        return
    busy = state.drag is not None
    decades = state.flags.log_floor_decades
    if measured:
        image, window = session.preview_image, session.preview_window
        worker = session.measured_heat_worker
        if image is None or window is None or worker is None:
            return
        key: tuple[Any, ...] = ("measured", session.preview_serial, decades)
        if key != session.heat_key and session.heat_throttle.go(busy):
            session.heat_key = key
            segment = measured_heat_segment(min(image.shape))
            worker.submit(MeasuredHeatJob(image, _spacing(image, window), segment, decades))
        return
    if session.heat_worker is None:
        return
    fx0, fy0, fx1, fy1 = (round(v, 6) for v in state.canvas.bounds())
    visible = (fx0, fy0, fx1, fy1)
    # A coarse grid while dragging (the job is ~grid^2): the heat map keeps up, CPU is spared.
    grid = HEAT_GRID_DRAG if busy else HEAT_GRID
    key = ("analytic", state.spec, visible, decades, grid)
    if key != session.heat_key and session.heat_throttle.go(busy):
        session.heat_key = key
        session.heat_worker.submit(HeatJob(state.spec, visible, grid, decades))


def _spacing(image: NDArray[np.float32], window: Window) -> tuple[float, float]:
    x0, y0, x1, y1 = window
    return (x1 - x0) / image.shape[1], (y1 - y0) / image.shape[0]


def _request_measure(session: Session) -> None:
    image, spec, window = session.preview_image, session.preview_spec, session.preview_window
    if image is None or spec is None or window is None or session.measure_worker is None:
        return
    if min(image.shape) < FFT_SEGMENT:
        return
    session.measure_worker.submit(MeasureJob(spec, image, _spacing(image, window)))


def _update_fft(session: Session) -> None:
    if session.measure_worker is None or session.expected_worker is None:
        return
    if session.measure_pending and session.measure_throttle.go(session.state.drag is not None):
        session.measure_pending = False
        _request_measure(session)
    result = session.measure_worker.take()
    decades = session.state.flags.log_floor_decades
    if result is not None and result.value is not None:
        job = result.key
        session.measured = (job.spec, job.spacing, result.value)
        session.gl.upload(
            "fft_measured", FFT_SEGMENT, FFT_SEGMENT, spectrum_rgba(result.value, decades)
        )
        session.fft_stamps.append(time.perf_counter())
        del session.fft_stamps[:-20]
        if session.state.drag is not None:
            session.drag_fft_updates += 1
        session.measured_pending_expected = (job.spec, job.spacing)
    wanted = session.measured_pending_expected
    # The expectation (~1 s) is asked for once the design is still, not for every drag step.
    if wanted is not None and session.state.drag is None and session.scheduler.is_final:
        if session.expected_requested != wanted:
            session.expected_requested = wanted
            session.expected_worker.submit(wanted)
    expected = session.expected_worker.take()
    if expected is not None and expected.value is not None:
        spec, spacing = expected.key
        session.expected = (spec, spacing, expected.value)
        session.gl.upload(
            "fft_analytic", FFT_SEGMENT, FFT_SEGMENT, spectrum_rgba(expected.value, decades)
        )
    session.fidelity = None
    if session.measured is not None and session.expected is not None:
        m_spec, m_spacing, m_values = session.measured
        e_spec, e_spacing, e_values = session.expected
        if m_spec == e_spec and m_spacing == e_spacing and m_values.shape == e_values.shape:
            from designer.spectrum import fidelity

            try:
                session.fidelity = fidelity(m_values, e_values)
            except ValueError:
                session.fidelity = None


def _update_thumbnails(session: Session) -> None:
    worker = session.thumb_worker
    if worker is None:
        return
    if not session.presets_requested and session.scheduler.is_final:
        session.presets_requested = True
        session.presets = files.list_presets(session.presets_dir)
        worker.submit(tuple(session.presets))
    result = worker.take()
    if result is not None and result.value is not None:
        for path, data in result.value.items():
            session.gl.upload(f"thumb:{path}", THUMB_SIZE, THUMB_SIZE, data)


def _update_title(session: Session) -> None:
    title = session.state.title
    if title == session.title_shown:
        return
    session.title_shown = title
    _set_window_title(title)


def _set_window_title(title: str) -> None:
    """Set the OS window title through GLFW (best effort; the menu bar shows it too).

    hello_imgui has no call for this after start-up, so the GLFW library it is linked with
    (``imgui_bundle/libglfw.so.3``, loaded by the same path so it is the same instance) is
    called directly with the window handle from ``backend_pointers`` (a capsule). Linux only.
    """
    try:
        import imgui_bundle
        from imgui_bundle import hello_imgui

        library = Path(imgui_bundle.__file__).parent / "libglfw.so.3"
        if not sys.platform.startswith("linux") or not library.is_file():
            return
        capsule = hello_imgui.get_runner_params().backend_pointers.glfw_window
        if capsule is None:
            return
        api = ctypes.pythonapi
        api.PyCapsule_GetName.restype = ctypes.c_char_p
        api.PyCapsule_GetName.argtypes = [ctypes.py_object]
        api.PyCapsule_GetPointer.restype = ctypes.c_void_p
        api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
        window = api.PyCapsule_GetPointer(capsule, api.PyCapsule_GetName(capsule))
        if not window:
            return
        glfw = ctypes.CDLL(str(library))
        glfw.glfwSetWindowTitle.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
        glfw.glfwSetWindowTitle.restype = None
        glfw.glfwSetWindowTitle(window, title.encode("utf-8"))
    except Exception:  # another backend or build: the menu bar still shows the title
        return


# --------------------------------------------------------------------------------------------
# Scripted drag (--replay-drag)


@dataclass
class ReplayDrag:
    """A scripted drag of region 1's body through :func:`canvas_step`, for benchmarks.

    Waits until the app has settled (the full-resolution preview of the starting design on
    screen, the preset thumbnails and the expected spectrum done, every worker idle), as a user
    who opens the app and then drags would find it; then drags for ``steps`` frames
    (F up by a quarter, theta round by 40 degrees), releases, and measures the time from the
    release until the full-resolution preview of the final design is on screen.
    """

    steps: int = 90
    phase: str = "warmup"
    step_index: int = 0
    released_at: float = 0.0
    warmup_frames: int = 10
    start: tuple[float, float] = (0.0, 0.0)

    def _pos(self, session: Session, frequency: float, theta: float) -> tuple[float, float]:
        return session.state.canvas.to_screen(*from_polar(frequency, theta))

    def step(self, session: Session) -> None:
        """Advance the script by one frame."""
        state = session.state
        if self.phase == "warmup":
            self.warmup_frames -= 1
            if self.warmup_frames > 0 or not session.scheduler.is_final:
                return
            if not session.presets_requested or not session.workers_idle():
                return
            region = state.spec.regions[0]
            f_mid = 0.5 * (region.frequency[0] + region.frequency[1])
            t_mid = 45.0 if region.is_isotropic else 0.5 * sum(region.orientation)
            self.start = (f_mid, t_mid)
            pointer = PointerInput(self._pos(session, f_mid, t_mid), pressed=True, down=True)
            _apply(session, canvas_step(state, pointer))
            self.phase = "drag"
            return
        if self.phase == "drag":
            self.step_index += 1
            fraction = self.step_index / self.steps
            f = self.start[0] * (1.0 + 0.25 * fraction)
            theta = self.start[1] + 40.0 * fraction
            last = self.step_index >= self.steps
            pointer = PointerInput(self._pos(session, f, theta), down=not last, released=last)
            _apply(session, canvas_step(state, pointer))
            if last:
                self.phase = "settle"
                self.released_at = time.perf_counter()
            return
        if self.phase == "settle" and session.scheduler.is_final:
            session.metrics["full_preview_after_drag_s"] = time.perf_counter() - self.released_at
            self.phase = "done"
            _request_exit()


# --------------------------------------------------------------------------------------------
# Panels


def gui_spectrum_canvas(session: Session) -> Edit | None:
    """The frequency plane: heat map, axes, regions; paint, move and edit regions by mouse."""
    from imgui_bundle import imgui

    state = session.state
    flags = state.flags
    _, flags.snap = imgui.checkbox("Snap", flags.snap)
    imgui.same_line()
    _, flags.show_twins = imgui.checkbox("Twins", flags.show_twins)
    imgui.same_line()
    _, flags.show_heatmap = imgui.checkbox("Spectrum", flags.show_heatmap)
    imgui.same_line()
    imgui.begin_disabled(not flags.show_heatmap)
    _, flags.heatmap_measured = imgui.checkbox("Measured", flags.heatmap_measured)
    imgui.end_disabled()
    if imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
        imgui.set_tooltip(
            "Heat map: the measured (Welch) spectrum of the preview image instead of the\n"
            "analytic spectrum of the design"
        )
    imgui.same_line()
    if imgui.button("Fit"):
        state.fit_canvas = True
    imgui.same_line()
    imgui.text_disabled("drag: paint (Shift: ring)  wheel: zoom  middle: pan  Ctrl: snap")

    pos = imgui.get_cursor_screen_pos()
    avail = imgui.get_content_region_avail()
    width, height = max(avail.x, 64.0), max(avail.y, 64.0)
    imgui.invisible_button(
        "canvas",
        imgui.ImVec2(width, height),
        imgui.ButtonFlags_.mouse_button_left | imgui.ButtonFlags_.mouse_button_middle,
    )
    hovered = imgui.is_item_hovered()
    state.canvas = state.canvas.with_rect(pos.x, pos.y, width, height)
    if state.fit_canvas:
        state.fit_canvas = session.frame < 4  # the docked size settles in the first frames
        f_max = max(r.frequency[1] for r in state.spec.regions)
        state.canvas = type(state.canvas)(
            pos.x, pos.y, width, height, (0.0, 0.0), fit_scale(width, height, f_max, 1.3)
        )

    io = imgui.get_io()
    mouse = (io.mouse_pos.x, io.mouse_pos.y)
    pan = (0.0, 0.0)
    if imgui.is_item_active() and imgui.is_mouse_down(imgui.MouseButton_.middle):
        pan = (io.mouse_delta.x, io.mouse_delta.y)
    pointer = PointerInput(
        mouse,
        hovered=hovered,
        pressed=hovered and imgui.is_mouse_clicked(imgui.MouseButton_.left),
        down=imgui.is_mouse_down(imgui.MouseButton_.left),
        released=imgui.is_mouse_released(imgui.MouseButton_.left),
        wheel=io.mouse_wheel if hovered else 0.0,
        pan=pan,
        shift=io.key_shift,
        ctrl=io.key_ctrl,
    )
    scripted = session.replay is not None and session.replay.phase in ("drag", "settle")
    edit = None if scripted else canvas_step(state, pointer)  # --replay-drag owns the mouse

    _draw_canvas(session)

    if hovered and state.drag is None:
        _canvas_tooltip(state, mouse)
    if hovered and imgui.is_mouse_clicked(imgui.MouseButton_.right):
        hit = hit_test(sectors_of(state), state.canvas, *mouse, prefer=state.selection)
        if hit.index >= 0:
            state.selection = hit.index
        imgui.open_popup("canvas-menu")
    if imgui.begin_popup("canvas-menu"):
        index = state.selection
        if index is not None and index < len(state.spec.regions):
            if imgui.menu_item_simple(f"Delete region {index + 1}", "Delete"):
                edit = _remove(session, index) or edit
            if imgui.menu_item_simple(f"Duplicate region {index + 1}"):
                edit = _try(session, lambda: duplicate_region(state.spec, index), "duplicate")
        if imgui.menu_item_simple("Fit view"):
            state.fit_canvas = True
        imgui.end_popup()
    return edit


def _draw_canvas(session: Session) -> None:
    from imgui_bundle import imgui

    state = session.state
    view = state.canvas
    draw = imgui.get_window_draw_list()
    p0 = imgui.ImVec2(view.x, view.y)
    p1 = imgui.ImVec2(view.x + view.width, view.y + view.height)
    draw.push_clip_rect(p0, p1, True)
    try:
        _draw_canvas_content(session, draw)
    finally:
        draw.pop_clip_rect()


def _draw_canvas_content(session: Session, draw: Any) -> None:
    from imgui_bundle import imgui

    state = session.state
    view = state.canvas
    # No background rectangle: the window background (the cleared framebuffer) is the canvas's.
    heat = session.gl.ref("heat")
    if state.flags.show_heatmap and heat is not None and session.heat_bounds is not None:
        fx0, fy0, fx1, fy1 = session.heat_bounds
        a = view.to_screen(fx0, fy1)
        b = view.to_screen(fx1, fy0)
        draw.add_image(heat, imgui.ImVec2(*a), imgui.ImVec2(*b))

    # Grid, axes and tick labels.
    fx0, fy0, fx1, fy1 = view.bounds()
    target = max(2, int(min(view.width, view.height) / 70))
    grid, axis, label = _u32(1, 1, 1, 0.07), _u32(1, 1, 1, 0.35), _u32(0.8, 0.8, 0.85, 0.8)
    ticks_x = nice_ticks(fx0, fx1, target)
    ticks_y = nice_ticks(fy0, fy1, target)
    step = ticks_x[1] - ticks_x[0] if len(ticks_x) > 1 else 1.0
    ticks_y = [
        t for t in nice_ticks(fy0, fy1, target * 4) if abs(t / step - round(t / step)) < 1e-6
    ]
    ox, oy = view.to_screen(0.0, 0.0)
    ax_y = min(max(oy, view.y + 2), view.y + view.height - 16)
    ax_x = min(max(ox, view.x + 2), view.x + view.width - 40)
    for t in ticks_x:
        sx, _ = view.to_screen(t, 0.0)
        draw.add_line(imgui.ImVec2(sx, view.y), imgui.ImVec2(sx, view.y + view.height), grid)
        draw.add_text(imgui.ImVec2(sx + 2, ax_y + 1), label, f"{t:g}")
    for t in ticks_y or ticks_x[:0]:
        _, sy = view.to_screen(0.0, t)
        draw.add_line(imgui.ImVec2(view.x, sy), imgui.ImVec2(view.x + view.width, sy), grid)
        if t != 0.0:
            draw.add_text(imgui.ImVec2(ax_x + 3, sy - 14), label, f"{t:g}")
    draw.add_line(imgui.ImVec2(view.x, oy), imgui.ImVec2(view.x + view.width, oy), axis)
    draw.add_line(imgui.ImVec2(ox, view.y), imgui.ImVec2(ox, view.y + view.height), axis)
    draw.add_text(imgui.ImVec2(view.x + view.width - 70, ax_y - 16), label, "f_x (c/u)")
    draw.add_text(imgui.ImVec2(ax_x + 6, view.y + 4), label, "f_y (c/u)")

    # Regions: twins first (fainter), then the regions, the selection on top.
    order = [i for i in range(len(state.spec.regions)) if i != state.selection]
    if state.selection is not None and state.selection < len(state.spec.regions):
        order.append(state.selection)
    sectors = sectors_of(state)
    if state.flags.show_twins:
        for i in order:
            if not sectors[i].is_ring:
                _draw_sector(draw, view, sectors[i].mirrored(), i, state, twin=True)
    for i in order:
        _draw_sector(draw, view, sectors[i], i, state, twin=False)


def _draw_sector(
    draw: Any, view: Any, sector: Sector, index: int, state: AppState, twin: bool
) -> None:
    from imgui_bundle import imgui

    r, g, b = _REGION_COLOURS[index % len(_REGION_COLOURS)]
    enabled = state.region_enabled(index)
    selected = index == state.selection
    if not enabled:
        r, g, b = 0.55, 0.55, 0.55
    fill_alpha = (0.07 if twin else 0.16) * (1.6 if selected else 1.0)
    line_alpha = 0.45 if twin else (1.0 if selected else 0.8)
    fill = _u32(r, g, b, fill_alpha)
    line = _u32(r, g, b, line_alpha)
    thickness = 2.5 if selected and not twin else 1.2
    to_screen = view.to_screen
    point = not sector.is_ring and sector.frequency[0] == sector.frequency[1]
    point = point and sector.orientation[0] == sector.orientation[1]
    if sector.is_ring:
        # A thick circle fills the annulus without the seams of a quad strip.
        centre = imgui.ImVec2(*to_screen(0.0, 0.0))
        f_lo, f_hi = sector.frequency
        width = (f_hi - f_lo) * view.scale
        if width > 0.5:
            draw.add_circle(centre, 0.5 * (f_lo + f_hi) * view.scale, fill, 128, width)
        for radius in sector.frequency:
            if radius > 0:
                draw.add_circle(centre, radius * view.scale, line, 128, thickness)
    elif point:
        # A single frequency and direction (a line pattern): a point, drawn as a ring marker.
        centre = imgui.ImVec2(*to_screen(*from_polar(sector.frequency[0], sector.orientation[0])))
        draw.add_circle_filled(centre, 5.0, fill)
        draw.add_circle(centre, 5.0, line, 16, thickness)
    else:
        points = [imgui.ImVec2(*to_screen(*p)) for p in sector_outline(sector, 96)]
        if len(points) >= 3:
            draw.add_concave_poly_filled(points, fill)
        draw.add_polyline(points, line, thickness, imgui.ImDrawFlags_.closed)
    if not twin:
        f_mid = 0.5 * (sector.frequency[0] + sector.frequency[1])
        t_mid = 90.0 if sector.is_ring else 0.5 * sum(sector.orientation)
        sx, sy = to_screen(*from_polar(f_mid, t_mid))
        if point:  # beside the marker, not on it
            sx, sy = sx + 11, sy - 8
        draw.add_text(imgui.ImVec2(sx - 4, sy - 7), _u32(1, 1, 1, 0.9), str(index + 1))


def _canvas_tooltip(state: AppState, mouse: tuple[float, float]) -> None:
    from imgui_bundle import imgui

    fx, fy = state.canvas.to_freq(*mouse)
    radius, theta = to_polar(fx, fy)
    inside = []
    for i, sector in enumerate(sectors_of(state)):
        if sector.contains(radius, theta):
            inside.append(str(i + 1))
        elif sector.mirrored().contains(radius, theta):
            inside.append(f"{i + 1} (twin)")
    hit = hit_test(sectors_of(state), state.canvas, *mouse, prefer=state.selection)
    lines = [f"f = ({fx:.3g}, {fy:.3g}) cycles/unit", f"F = {radius:.3g}, theta = {theta:.1f} deg"]
    lines.append("regions: " + (", ".join(inside) if inside else "none"))
    if hit.kind.is_edge:
        lines.append(f"edge: {hit.kind.value} of region {hit.index + 1}")
    imgui.set_tooltip("\n".join(lines))


def _try(session: Session, make: Callable[[], NoiseSpec], label: str) -> Edit | None:
    """Run an edit; a refusal (SpecError) goes to the status line, not a crash."""
    try:
        return Edit(make(), label)
    except SpecError as error:
        session.state.status = str(error)
        return None


def _remove(session: Session, index: int) -> Edit | None:
    state = session.state
    edit = _try(session, lambda: remove_region(state.spec, index), f"remove region {index + 1}")
    if edit is not None:
        remap_after_remove(state, index)
    return edit


def _field(
    session: Session, key: str, make: Callable[[], NoiseSpec], label: str, active: bool
) -> Edit | None:
    """An edit from a widget: refused values record the reason under ``key``."""
    state = session.state
    try:
        spec = make()
    except SpecError as error:
        state.field_errors[key] = str(error)
        return None
    state.field_errors.pop(key, None)
    return Edit(spec, label, key if active else None)


def _end_widget_gesture(session: Session) -> None:
    from imgui_bundle import imgui

    if imgui.is_item_deactivated():
        session.state.history.seal()


def gui_regions(session: Session) -> Edit | None:
    """The region list: numbers, enable, reorder, duplicate, remove, add."""
    from imgui_bundle import imgui

    state = session.state
    spec = state.spec
    edit: Edit | None = None
    solid = spec.dimension != "2d"
    columns = 10 if solid else 9
    table_flags = imgui.TableFlags_.borders_inner_h | imgui.TableFlags_.row_bg
    if imgui.begin_table("regions", columns, table_flags):
        for name, width in (
            [
                ("#", 22),
                ("on", 24),
                ("F min", 0),
                ("F max", 0),
                ("theta min", 0),
                ("theta max", 0),
                ("weight", 0),
            ]
            + ([("elevation", 0)] if solid else [])
            + [("", 150)]
        ):
            if width:
                imgui.table_setup_column(name, imgui.TableColumnFlags_.width_fixed, width)
            else:
                imgui.table_setup_column(name, imgui.TableColumnFlags_.width_stretch)
        imgui.table_headers_row()
        for i, region in enumerate(spec.regions):
            imgui.push_id(i)
            imgui.table_next_row()
            imgui.table_next_column()
            if imgui.selectable(str(i + 1), state.selection == i)[0]:
                state.selection = i
            imgui.table_next_column()
            changed, on = imgui.checkbox("##on", region.weight > 0)
            if changed:
                try:
                    new = set_region_enabled(state, i, on)
                except SpecError as error:
                    state.field_errors["regions"] = str(error)
                else:
                    state.field_errors.pop("regions", None)
                    if new is not None:
                        edit = Edit(new, f"{'enable' if on else 'disable'} region {i + 1}")
            pairs = [
                ("fmin", "frequency", 0, region.frequency, 0.1),
                ("fmax", "frequency", 1, region.frequency, 0.1),
                ("tmin", "orientation", 0, region.orientation, 0.5),
                ("tmax", "orientation", 1, region.orientation, 0.5),
            ]
            for wid, name, slot, pair, speed in pairs:
                imgui.table_next_column()
                imgui.set_next_item_width(-1)
                changed, value = imgui.drag_float(
                    f"##{wid}{i}", float(pair[slot]), speed, 0, 0, "%.4g"
                )
                session.widget_ids[f"{wid}{i}"] = imgui.get_item_id()
                active = imgui.is_item_active()
                if changed:
                    new_pair = [float(pair[0]), float(pair[1])]
                    new_pair[slot] = value
                    edit = (
                        _field(
                            session,
                            f"regions[{i}].{name}",
                            partial(set_region_field, state.spec, i, name, new_pair),
                            f"region {i + 1} {name}",
                            active,
                        )
                        or edit
                    )
                _end_widget_gesture(session)
            imgui.table_next_column()
            imgui.set_next_item_width(-1)
            changed, weight = imgui.drag_float(f"##w{i}", float(region.weight), 0.01, 0, 0, "%.3g")
            active = imgui.is_item_active()
            if changed:
                edit = (
                    _field(
                        session,
                        f"regions[{i}].weight",
                        partial(set_region_field, state.spec, i, "weight", weight),
                        f"region {i + 1} weight",
                        active,
                    )
                    or edit
                )
            _end_widget_gesture(session)
            if solid:
                imgui.table_next_column()
                imgui.set_next_item_width(-1)
                changed, values = imgui.drag_float2(
                    f"##el{i}", [float(v) for v in region.elevation], 0.5, -90, 90, "%.3g"
                )
                active = imgui.is_item_active()
                if changed:
                    edit = (
                        _field(
                            session,
                            f"regions[{i}].elevation",
                            partial(set_region_field, state.spec, i, "elevation", list(values)),
                            f"region {i + 1} elevation",
                            active,
                        )
                        or edit
                    )
                _end_widget_gesture(session)
            imgui.table_next_column()
            if imgui.small_button("up") and i > 0:
                edit = _try(session, partial(move_region, state.spec, i, -1), "reorder")
                if edit is not None:
                    remap_after_move(state, i, i - 1)
            imgui.same_line()
            if imgui.small_button("down") and i < len(spec.regions) - 1:
                edit = _try(session, partial(move_region, state.spec, i, 1), "reorder")
                if edit is not None:
                    remap_after_move(state, i, i + 1)
            imgui.same_line()
            if imgui.small_button("dup"):
                edit = _try(session, partial(duplicate_region, state.spec, i), "duplicate")
            imgui.same_line()
            if imgui.small_button("del"):
                edit = _remove(session, i) or edit
            imgui.pop_id()
        imgui.end_table()
    if imgui.button("Add region"):
        from designer.gui.state import add_region

        f_hi = max(r.frequency[1] for r in spec.regions)
        edit = _try(
            session,
            lambda: add_region(state.spec, Sector((f_hi * 0.5, f_hi * 0.75), (0.0, 45.0))),
            "add region",
        )
    _show_field_errors(state, "regions")
    return edit


def _show_field_errors(state: AppState, prefix: str) -> None:
    from imgui_bundle import imgui

    for key, message in list(state.field_errors.items()):
        if key.startswith(prefix):
            imgui.text_colored(imgui.ImVec4(1.0, 0.45, 0.4, 1.0), f"refused: {message}")


def _with_seed(spec: NoiseSpec, text: str) -> NoiseSpec:
    """``spec`` with the seed typed as ``text`` (validated by the spec)."""
    try:
        value: object = int(text.strip())
    except ValueError:
        value = text
    return replace(spec, seed=value)


def gui_kernel(session: Session) -> Edit | None:
    """Kernel and spec fields: bandwidth, truncation, impulses, seed, dimension, name, text."""
    from imgui_bundle import imgui

    state = session.state
    spec = state.spec
    edit: Edit | None = None
    kernel = spec_to_dict(spec)["kernel"]
    for key, label, speed in (
        ("bandwidth", "bandwidth a", 0.05),
        ("truncation", "truncation t", 0.002),
        ("impulses_per_kernel", "impulses / kernel", 0.5),
    ):
        changed, value = imgui.drag_float(label, float(kernel[key]), speed, 0, 0, "%.4g")
        active = imgui.is_item_active()
        if changed:
            new_kernel = dict(kernel, **{key: value})
            edit = (
                _field(
                    session,
                    f"kernel.{key}",
                    partial(replace, state.spec, kernel=new_kernel),
                    key,
                    active,
                )
                or edit
            )
        _end_widget_gesture(session)
    # A text field: seeds go up to 2**32 - 1, past imgui's int widgets.
    imgui.set_next_item_width(imgui.calc_item_width() - 90)
    entered, seed_text = imgui.input_text(
        "seed",
        session.seed_text if session.seed_text is not None else str(spec.seed),
        imgui.InputTextFlags_.chars_decimal | imgui.InputTextFlags_.enter_returns_true,
    )
    session.widget_ids["seed"] = imgui.get_item_id()
    if imgui.is_item_active():
        session.seed_text = seed_text
    if entered or imgui.is_item_deactivated():
        session.seed_text = None
        edit = (
            _field(session, "seed", partial(_with_seed, state.spec, seed_text), "seed", False)
            or edit
        )
    imgui.same_line()
    if imgui.button("Randomise"):
        edit = Edit(replace(spec, seed=random.randint(0, UINT32_MAX)), "randomise seed")
    dims = ["2d", "solid", "surface"]
    changed, which = imgui.combo("dimension", dims.index(spec.dimension), dims)
    if changed:
        edit = (
            _field(
                session,
                "dimension",
                lambda: replace(state.spec, dimension=dims[which]),
                "dimension",
                False,
            )
            or edit
        )
    changed, name = imgui.input_text("name", spec.name)
    if changed:
        edit = _field(session, "name", lambda: replace(state.spec, name=name), "name", True) or edit
    _end_widget_gesture(session)
    changed, text = imgui.input_text_multiline(
        "description", spec.description, imgui.ImVec2(-1, 50)
    )
    if changed:
        edit = (
            _field(
                session,
                "description",
                lambda: replace(state.spec, description=text),
                "description",
                True,
            )
            or edit
        )
    _end_widget_gesture(session)
    view = spec_to_dict(spec)["view"]
    changed, window = imgui.input_float4("view window", [float(v) for v in view["window"]])
    if changed:
        edit = (
            _field(
                session,
                "view",
                lambda: replace(state.spec, view=dict(view, window=list(window))),
                "view window",
                False,
            )
            or edit
        )
    if spec.dimension != "2d":
        changed, z = imgui.drag_float("view z", float(view["z"]), 0.01)
        active = imgui.is_item_active()
        if changed:
            edit = (
                _field(
                    session,
                    "view",
                    lambda: replace(state.spec, view=dict(view, z=z)),
                    "view z",
                    active,
                )
                or edit
            )
        _end_widget_gesture(session)
    for prefix in ("kernel", "seed", "dimension", "name", "description", "view"):
        _show_field_errors(state, prefix)
    return edit


def gui_preview(session: Session) -> None:
    """The rendered noise (colormapped); wheel zooms and left drag pans its window."""
    from imgui_bundle import imgui

    state = session.state
    shown = session.scheduler.current_shown
    size_text = f"{shown.size}^2" if shown is not None else "-"
    final = "final" if session.scheduler.is_final else "draft"
    backend = "GPU" if session.gl.gpu is not None else "CPU"
    imgui.text(f"{backend} {size_text} ({final}) {session.preview_seconds * 1000:.0f} ms")
    imgui.same_line()
    if imgui.small_button("Reset view"):
        state.preview_window = None
    imgui.same_line()
    if imgui.small_button("Use as spec window"):
        _apply(
            session,
            _field(
                session,
                "view",
                lambda: replace(
                    state.spec,
                    view=dict(spec_to_dict(state.spec)["view"], window=list(state.shown_window)),
                ),
                "view window",
                False,
            ),
        )
    imgui.same_line()
    if imgui.small_button("Material..."):
        open_material_panel()
    if session.preview_error:
        imgui.text_colored(imgui.ImVec4(1, 0.45, 0.4, 1), session.preview_error)
    avail = imgui.get_content_region_avail()
    side = max(32.0, min(avail.x, avail.y))
    pos = imgui.get_cursor_screen_pos()
    session.preview_rect = (pos.x, pos.y, side, side)
    ref = session.gl.ref("preview")
    if ref is not None:
        imgui.image(ref, imgui.ImVec2(side, side))
    else:
        imgui.dummy(imgui.ImVec2(side, side))
    if imgui.is_item_hovered():
        io = imgui.get_io()
        u = (io.mouse_pos.x - pos.x) / side
        v = 1.0 - (io.mouse_pos.y - pos.y) / side
        window = state.shown_window
        if io.mouse_wheel:
            state.preview_window = zoom_window(window, 1.15**io.mouse_wheel, (u, v))
        if imgui.is_mouse_dragging(imgui.MouseButton_.left):
            x0, y0, x1, y1 = window
            dx = -io.mouse_delta.x / side * (x1 - x0)
            dy = io.mouse_delta.y / side * (y1 - y0)
            state.preview_window = (x0 + dx, y0 + dy, x1 + dx, y1 + dy)


def gui_fft(session: Session) -> None:
    """Measured (Welch) spectrum of the preview beside its expectation, with the fidelity."""
    from imgui_bundle import imgui

    from designer.spectrum import FIDELITY_THRESHOLD

    now = time.perf_counter()
    recent = [t for t in session.fft_stamps if now - t <= 2.0]
    rate = len(recent) / 2.0  # updates come with new preview images, i.e. while editing
    if session.fidelity is None:
        imgui.text("fidelity: computing...")
    else:
        ok = session.fidelity < FIDELITY_THRESHOLD
        colour = imgui.ImVec4(0.5, 1, 0.5, 1) if ok else imgui.ImVec4(1, 0.55, 0.4, 1)
        imgui.text_colored(
            colour,
            f"fidelity (TV distance) {session.fidelity:.3f} "
            f"{'<' if ok else '>='} {FIDELITY_THRESHOLD}",
        )
    imgui.text_disabled(f"{FFT_SEGMENT}^2 Welch segments, log scale, {rate:.1f} updates/s (2 s)")
    # Show |f| up to 1.4 x the largest region frequency (or the Nyquist limit if lower).
    half = 0.5
    if session.measured is not None:
        spacing = max(session.measured[1])
        f_show = 1.4 * max(r.frequency[1] for r in session.state.spec.regions)
        half = min(0.5, max(f_show * spacing, 2.0 / FFT_SEGMENT))
        imgui.text_disabled(f"|f_x|, |f_y| <= {half / spacing:.3g} cycles/unit")
    avail = imgui.get_content_region_avail()
    side = max(32.0, min(avail.x * 0.5 - 8, avail.y - 24))
    uv0, uv1 = imgui.ImVec2(0.5 - half, 0.5 - half), imgui.ImVec2(0.5 + half, 0.5 + half)
    for name, title in (("fft_measured", "measured"), ("fft_analytic", "analytic")):
        imgui.begin_group()
        imgui.text(title)
        ref = session.gl.ref(name)
        if ref is not None:
            imgui.image(ref, imgui.ImVec2(side, side), uv0, uv1)
        else:
            imgui.dummy(imgui.ImVec2(side, side))
        imgui.end_group()
        imgui.same_line()
    imgui.new_line()


def gui_colormap(session: Session) -> Edit | None:
    """Colormap: gradient bar, named maps, stops with colour pickers."""
    from imgui_bundle import imgui

    state = session.state
    spec = state.spec
    stops = [(float(p), [float(c) for c in rgb]) for p, rgb in spec.colormap.resolved_stops()]
    draw = imgui.get_window_draw_list()
    pos = imgui.get_cursor_screen_pos()
    width = max(imgui.get_content_region_avail().x, 32.0)
    height = 18.0
    for (pa, ca), (pb, cb) in itertools.pairwise(stops):
        xa, xb = pos.x + pa * width, pos.x + pb * width
        if xb > xa:
            draw.add_rect_filled_multi_color(
                imgui.ImVec2(xa, pos.y),
                imgui.ImVec2(xb, pos.y + height),
                _u32(*ca),
                _u32(*cb),
                _u32(*cb),
                _u32(*ca),
            )
    if stops[0][0] > 0:
        draw.add_rect_filled(
            imgui.ImVec2(pos.x, pos.y),
            imgui.ImVec2(pos.x + stops[0][0] * width, pos.y + height),
            _u32(*stops[0][1]),
        )
    if stops[-1][0] < 1:
        draw.add_rect_filled(
            imgui.ImVec2(pos.x + stops[-1][0] * width, pos.y),
            imgui.ImVec2(pos.x + width, pos.y + height),
            _u32(*stops[-1][1]),
        )
    imgui.dummy(imgui.ImVec2(width, height))

    edit: Edit | None = None
    names = list(NAMED_COLORMAPS)
    current = spec.colormap.name
    preview = current if current is not None else "(custom stops)"
    if imgui.begin_combo("named", preview):
        for name in names:
            if imgui.selectable(name, name == current)[0]:
                edit = _field(
                    session,
                    "colormap",
                    partial(replace, state.spec, colormap={"name": name}),
                    f"colormap {name}",
                    False,
                )
        imgui.end_combo()

    def with_stops(new: list[tuple[float, list[float]]]) -> NoiseSpec:
        hexes = [
            [p, "#{:02x}{:02x}{:02x}".format(*(round(c * 255) for c in rgb))] for p, rgb in new
        ]
        return replace(state.spec, colormap={"stops": hexes})

    for i, (position, rgb) in enumerate(stops):
        imgui.push_id(i)
        imgui.set_next_item_width(70)
        changed, p = imgui.drag_float("##pos", position, 0.005, 0.0, 1.0, "%.3f")
        active = imgui.is_item_active()
        if changed:
            new = list(stops)
            new[i] = (p, rgb)
            edit = (
                _field(session, "colormap.stops", partial(with_stops, new), "colormap stop", active)
                or edit
            )
        _end_widget_gesture(session)
        imgui.same_line()
        changed, colour = imgui.color_edit3("##col", rgb, imgui.ColorEditFlags_.no_inputs)
        if changed:
            new = list(stops)
            new[i] = (position, [float(c) for c in colour])
            edit = (
                _field(
                    session,
                    "colormap.stops",
                    partial(with_stops, new),
                    "colormap colour",
                    imgui.is_item_active(),
                )
                or edit
            )
        imgui.same_line()
        if imgui.small_button("x") and len(stops) > 2:
            new = stops[:i] + stops[i + 1 :]
            edit = (
                _field(session, "colormap.stops", partial(with_stops, new), "remove stop", False)
                or edit
            )
        imgui.pop_id()
    if imgui.button("Add stop"):
        widest = max(range(len(stops) - 1), key=lambda k: stops[k + 1][0] - stops[k][0])
        (pa, ca), (pb, cb) = stops[widest], stops[widest + 1]
        mid = (0.5 * (pa + pb), [0.5 * (a + b) for a, b in zip(ca, cb, strict=True)])
        new = [*stops[: widest + 1], mid, *stops[widest + 1 :]]
        edit = _field(session, "colormap.stops", lambda: with_stops(new), "add stop", False) or edit
    _show_field_errors(state, "colormap")
    return edit


def gui_presets(session: Session) -> Edit | None:
    """Preset browser over the presets folder, with thumbnails."""
    from imgui_bundle import imgui

    state = session.state
    imgui.text_disabled(str(session.presets_dir))
    imgui.same_line()
    if imgui.small_button("Rescan"):
        session.presets_requested = False
    edit: Edit | None = None
    for preset in session.presets:
        imgui.push_id(str(preset.path))
        ref = session.gl.ref(f"thumb:{preset.path}")
        if ref is not None:
            imgui.image(ref, imgui.ImVec2(THUMB_SIZE, THUMB_SIZE))
        else:
            imgui.dummy(imgui.ImVec2(THUMB_SIZE, THUMB_SIZE))
        imgui.same_line()
        imgui.begin_group()
        if imgui.button(f"Load {preset.path.name}"):
            edit = _load_preset(session, preset.path) or edit
        if preset.error is not None:
            imgui.text_colored(imgui.ImVec4(1, 0.45, 0.4, 1), "invalid")
        else:
            imgui.text_disabled(preset.name)
        imgui.end_group()
        imgui.pop_id()
    _ = state
    return edit


def _load_preset(session: Session, path: Path) -> Edit | None:
    """Load a preset as an undoable edit; a bad file shows the error popup."""
    try:
        spec = load_spec(path)
    except SpecError as error:
        session.show_error(str(error))
        return None
    session.state.fit_canvas = True
    session.state.selection = 0
    return Edit(spec, f"load preset {path.name}")


# --------------------------------------------------------------------------------------------
# Menus, shortcuts, popups, files


def open_file(session: Session, path: str) -> bool:
    """Open a spec file; on failure show the error and keep the current design."""
    try:
        spec = load_spec(path)
    except SpecError as error:
        session.show_error(str(error))
        return False
    state = session.state
    state.spec = spec
    state.history.reset(spec, saved=True)
    state.path = path
    state.selection = 0
    state.disabled_weights.clear()
    state.field_errors.clear()
    state.preview_window = None
    state.fit_canvas = True
    return True


def save_file(session: Session, path: str | None = None, export: bool = False) -> bool:
    """Save the design (atomically) to ``path`` or its own file.

    Parameters
    ----------
    session : Session
    path : str, optional
        Destination; default the design's file.
    export : bool
        Export a copy: the design's file and unsaved mark are left alone.
    """
    state = session.state
    target = path or state.path
    if target is None:
        session.dialog = DialogState("save_as", "", True)
        return False
    try:
        save_spec(state.spec, target)
    except OSError as error:
        session.show_error(f"{target}: cannot write: {error.strerror or error}")
        return False
    if not export:
        state.path = target
        state.history.mark_saved()
        files.clear_recovery()
    state.status = f"saved {target}"
    return True


def export_image(session: Session, path: str, size: int = 512) -> bool:
    """Render the design at ``size`` pixels and write it (PNG/EXR/TIFF by extension)."""
    from designer.api import render
    from designer.imageio import write_image

    state = session.state
    try:
        n = render(state.spec, size, size, state.shown_window, backend="cpu")
        write_image(path, n, state.spec)
    except Exception as error:  # unsupported extension, I/O or renderer failure
        session.show_error(f"{path}: {error}")
        return False
    state.status = f"exported {path}"
    return True


def _do_undo(session: Session) -> None:
    if not undo(session.state):
        session.state.status = "nothing to undo"


def _do_redo(session: Session) -> None:
    if not redo(session.state):
        session.state.status = "nothing to redo"


def gui_menus(session: Session) -> None:
    """File and Edit menus."""
    from imgui_bundle import imgui

    state = session.state
    session.menu_window = imgui.internal.get_current_window().name  # for scripted tests
    if imgui.begin_menu("File"):
        if imgui.menu_item_simple("Open...", "Ctrl+O"):
            session.dialog = DialogState("open", state.path or "", True)
        if imgui.menu_item_simple("Save", "Ctrl+S"):
            save_file(session)
        if imgui.menu_item_simple("Save As...", "Ctrl+Shift+S"):
            session.dialog = DialogState("save_as", state.path or "", True)
        imgui.separator()
        if imgui.menu_item_simple("Export JSON..."):
            session.dialog = DialogState("export_json", "", True)
        if imgui.menu_item_simple("Export Image..."):
            session.dialog = DialogState("export_image", "noise.png", True)
        imgui.separator()
        if imgui.menu_item_simple("Quit"):
            _request_exit()
        imgui.end_menu()
    if imgui.begin_menu("Edit"):
        undo_label = state.history.undo_label
        redo_label = state.history.redo_label
        if imgui.menu_item_simple(
            f"Undo {undo_label or ''}".strip(), "Ctrl+Z", False, undo_label is not None
        ):
            _do_undo(session)
        if imgui.menu_item_simple(
            f"Redo {redo_label or ''}".strip(), "Ctrl+Shift+Z", False, redo_label is not None
        ):
            _do_redo(session)
        imgui.separator()
        selected = state.selection is not None
        if imgui.menu_item_simple("Delete region", "Delete", False, selected):
            _apply(session, _remove(session, state.selection or 0))
        imgui.end_menu()
    if imgui.begin_menu("Canvas"):
        _, state.flags.snap = imgui.menu_item("Snap", "", state.flags.snap)
        _, state.flags.show_twins = imgui.menu_item("Show twins", "", state.flags.show_twins)
        _, state.flags.show_heatmap = imgui.menu_item("Show spectrum", "", state.flags.show_heatmap)
        if imgui.menu_item_simple("Fit view"):
            state.fit_canvas = True
        imgui.end_menu()
    imgui.text_disabled(f"   {state.title}")


def _shortcuts(session: Session) -> None:
    from imgui_bundle import imgui

    io = imgui.get_io()
    if io.want_text_input:
        return
    ctrl, shift = imgui.Key.mod_ctrl, imgui.Key.mod_shift
    if imgui.is_key_chord_pressed(ctrl | imgui.Key.z):
        _do_undo(session)
    elif imgui.is_key_chord_pressed(ctrl | shift | imgui.Key.z) or imgui.is_key_chord_pressed(
        ctrl | imgui.Key.y
    ):
        _do_redo(session)
    elif imgui.is_key_chord_pressed(ctrl | imgui.Key.s):
        save_file(session)
    elif imgui.is_key_chord_pressed(ctrl | shift | imgui.Key.s):
        session.dialog = DialogState("save_as", session.state.path or "", True)
    elif imgui.is_key_chord_pressed(ctrl | imgui.Key.o):
        session.dialog = DialogState("open", session.state.path or "", True)
    elif imgui.is_key_pressed(imgui.Key.delete) and session.state.selection is not None:
        _apply(session, _remove(session, session.state.selection))


_DIALOG_TITLES = {
    "open": "Open spec",
    "save_as": "Save spec as",
    "export_json": "Export JSON",
    "export_image": "Export image",
}


def gui_popups(session: Session) -> None:
    """Shortcuts and the modal popups (path prompt, error, recovery offer)."""
    from imgui_bundle import imgui

    _shortcuts(session)
    state = session.state
    dialog = session.dialog
    if dialog.open_requested:
        dialog.open_requested = False
        imgui.open_popup("File path")
    if imgui.begin_popup_modal("File path", None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text(_DIALOG_TITLES.get(dialog.mode, dialog.mode))
        if dialog.mode == "open" and state.dirty:
            imgui.text_colored(
                imgui.ImVec4(1, 0.75, 0.4, 1), "The current design has unsaved changes."
            )
        imgui.set_next_item_width(520)
        if imgui.is_window_appearing():
            imgui.set_keyboard_focus_here()
        entered, dialog.text = imgui.input_text(
            "##path", dialog.text, imgui.InputTextFlags_.enter_returns_true
        )
        ok = imgui.button("OK") or entered
        imgui.same_line()
        if imgui.button("Cancel"):
            imgui.close_current_popup()
        elif ok and dialog.text.strip():
            imgui.close_current_popup()
            path = os.path.expanduser(dialog.text.strip())
            if dialog.mode == "open":
                open_file(session, path)
            elif dialog.mode == "save_as":
                save_file(session, path)
            elif dialog.mode == "export_json":
                save_file(session, path, export=True)
            elif dialog.mode == "export_image":
                export_image(session, path)
        imgui.end_popup()

    if session.error_open_requested:
        session.error_open_requested = False
        imgui.open_popup("Error")
    if imgui.begin_popup_modal("Error", None, imgui.WindowFlags_.always_auto_resize)[0]:
        imgui.text_colored(imgui.ImVec4(1, 0.5, 0.45, 1), state.error or "")
        imgui.text("The current design is unchanged.")
        if imgui.button("OK"):
            state.error = None
            imgui.close_current_popup()
        imgui.end_popup()

    offer = state.recovery_offer
    if offer is not None and not imgui.is_popup_open("Restore unsaved design?"):
        imgui.open_popup("Restore unsaved design?")
    if imgui.begin_popup_modal(
        "Restore unsaved design?", None, imgui.WindowFlags_.always_auto_resize
    )[0]:
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(offer.written_at)) if offer else ""
        imgui.text(f"An unsaved design '{offer.spec.name if offer else ''}' from {when} was found.")
        if imgui.button("Restore"):
            _apply(session, Edit(offer.spec, "restore unsaved design"))
            state.recovery_offer = None
            state.fit_canvas = True
            imgui.close_current_popup()
        imgui.same_line()
        if imgui.button("Discard"):
            files.clear_recovery()
            state.recovery_offer = None
            imgui.close_current_popup()
        imgui.end_popup()


def open_material_panel() -> None:
    """Show and focus the (initially hidden) Material window from the next frame on."""
    from imgui_bundle import hello_imgui

    window = hello_imgui.get_runner_params().docking_params.dockable_window_of_name("Material")
    if window is not None:
        window.focus_window_at_next_frame = True


def gui_material(session: Session) -> Edit | None:
    """The material preview: the noise driving a PBR material on a mesh (three mappings)."""
    from imgui_bundle import imgui

    panel = session.gl.material
    if panel is None:
        imgui.text_disabled("material preview unavailable (needs OpenGL 4.3)")
        return None
    try:
        new_spec = panel.gui(session.state.spec)
    finally:
        session.gl.ctx.screen.use()  # the panel renders offscreen; give imgui its target back
    return None if new_spec is None else Edit(new_spec, "material", coalesce="material")


def gui_status(session: Session) -> None:
    """Status bar: message, frame time, worker state."""
    from imgui_bundle import imgui

    times = session.frame_times[-60:]
    mean = sum(times) / len(times) if times else 0.0
    imgui.text(f"{mean * 1000:.1f} ms/frame | {session.state.status}")


# --------------------------------------------------------------------------------------------
# Runner


def make_session(spec_path: str | None, options: Options | None = None) -> Session:
    """The session for a start-up with ``spec_path`` (or the default preset).

    A bad ``spec_path`` does not stop the app: it starts with the default design and shows
    the error. A recovery file newer than the file is offered.
    """
    default_path = files.default_presets_dir() / "default.json"
    error: str | None = None
    spec: NoiseSpec | None = None
    path: str | None = None
    if spec_path is not None:
        try:
            spec = load_spec(spec_path)
            path = spec_path
        except SpecError as exc:
            error = str(exc)
    if spec is None:
        try:
            spec = load_spec(default_path)
        except SpecError:
            spec = parse_spec(
                {
                    "format": "gabor-noise-spec",
                    "version": 1,
                    "name": "untitled",
                    "regions": [{"frequency": [24, 32], "orientation": [0, 360]}],
                }
            )
    state = AppState.new(spec, path=path, saved=True)
    session = Session(state=state, options=options or Options())
    presets_override = os.environ.get(PRESETS_ENV)
    if presets_override:
        session.presets_dir = Path(presets_override)
    if error is not None:
        session.show_error(error)
    recovery = files.find_recovery(path)
    if recovery is not None and recovery.spec != spec:
        state.recovery_offer = recovery
    if session.options.replay_drag:
        session.replay = ReplayDrag()
    return session


def _post_init(session: Session) -> None:
    import moderngl

    gl = session.gl
    gl.ctx = moderngl.create_context()
    wanted = os.environ.get(BACKEND_ENV, "auto")
    gl.gpu_note = "CPU reference (worker thread)"
    if wanted in ("auto", "gpu"):
        try:
            from designer import gpu as gpu_module

            renderer = gpu_module.GpuRenderer(gl.ctx)
            renderer.render(session.state.spec, 16, 16, session.state.shown_window)
            gl.gpu = renderer
            gl.gpu_note = "GPU renderer on imgui's context"
        except Exception as error:  # no designer.gpu yet, no GL 4.3, shader failure
            gl.gpu_note = f"CPU reference (GPU unavailable: {type(error).__name__}: {error})"
            if wanted == "gpu":
                session.show_error(f"GPU preview unavailable: {error}")
        finally:
            gl.ctx.screen.use()
    try:
        from designer.gui_material import MaterialPanel

        panel = MaterialPanel()
        panel.post_init(gl.ctx)
        gl.material = panel
    except Exception as error:  # no GL 4.3: the rest of the app still works
        session.state.status = f"material preview unavailable: {type(error).__name__}: {error}"
    finally:
        gl.ctx.screen.use()
    session.start_workers()


def _before_exit(session: Session) -> None:
    session.stop_workers()
    session.gl.release()
    state = session.state
    if state.dirty:  # keep the very last design for the next start (crash-proof: atomic)
        try:
            files.write_recovery(state.spec, state.path)
        except OSError:
            pass
    else:
        files.clear_recovery()


def _window(label: str, space: str, gui: Callable[[], None]) -> Any:
    from imgui_bundle import hello_imgui

    window = hello_imgui.DockableWindow()
    window.label = label
    window.dock_space_name = space

    def body() -> None:
        _floating_background()
        gui()

    window.gui_function = body
    return window


def _split(initial: str, new: str, direction: Any, ratio: float) -> Any:
    from imgui_bundle import hello_imgui

    split = hello_imgui.DockingSplit()
    split.initial_dock = initial
    split.new_dock = new
    split.direction = direction
    split.ratio = ratio
    return split


def _setup_style() -> None:
    """hello_imgui's theme with see-through window backgrounds.

    On llvmpipe every blended full-window quad costs several milliseconds at this window size,
    and docked windows tile the whole screen on top of the cleared framebuffer. With
    ``WindowBg`` transparent (ImGui skips shapes of alpha 0) the clear colour is the background
    of every docked window; floating windows get theirs from :func:`_floating_background`.
    Popups, menus and tooltips keep their own (``PopupBg``) background.
    """
    from imgui_bundle import imgui

    style = imgui.get_style()
    for colour in (imgui.Col_.window_bg, imgui.Col_.docking_empty_bg, imgui.Col_.child_bg):
        style.set_color_(colour, imgui.ImVec4(*BACKGROUND[:3], 0.0))


def _floating_background() -> None:
    """Fill the current window's body when it is not docked (its WindowBg is transparent)."""
    from imgui_bundle import imgui

    if imgui.is_window_docked():
        return
    pos, size = imgui.get_window_pos(), imgui.get_window_size()
    top = pos.y + imgui.get_frame_height()  # below the title bar
    imgui.get_window_draw_list().add_rect_filled(
        imgui.ImVec2(pos.x, top), imgui.ImVec2(pos.x + size.x, pos.y + size.y), _u32(*BACKGROUND)
    )


def _guarded(session: Session, gui: Callable[[], None]) -> Callable[[], None]:
    """``gui`` with exceptions reported (stderr and status line) instead of ending the app."""

    def run() -> None:
        start = time.perf_counter()
        try:
            gui()
        except Exception as error:
            traceback.print_exc()
            session.state.status = f"internal error: {type(error).__name__}: {error}"
        finally:
            session.python_seconds += time.perf_counter() - start

    return run


def build_runner_params(session: Session) -> Any:
    """hello_imgui RunnerParams for ``session``: docking layout, menus, callbacks."""
    from imgui_bundle import hello_imgui, imgui

    params = hello_imgui.RunnerParams()
    params.app_window_params.window_title = session.state.title
    params.app_window_params.window_geometry.size = WINDOW_SIZE
    params.app_window_params.restore_previous_geometry = False
    params.imgui_window_params.default_imgui_window_type = (
        hello_imgui.DefaultImGuiWindowType.provide_full_screen_dock_space
    )
    params.imgui_window_params.show_menu_bar = True
    params.imgui_window_params.show_menu_app = False
    params.imgui_window_params.show_status_bar = True
    params.imgui_window_params.show_status_fps = False
    params.ini_disable = True
    # An interactive session idles (hello_imgui: 9 frames a second after 3 s without input,
    # woken by any event) instead of keeping both cores busy redrawing a still window; the
    # automation flags measure frames, so they keep the full rate.
    automated = session.options.frames is not None or session.options.replay_drag
    params.fps_idling.enable_idling = not automated
    # hello_imgui asks GLFW for 8x MSAA by default. ImGui anti-aliases its own shapes and text,
    # so multisampling adds nothing visible, but on llvmpipe it multiplies the cost of every
    # pixel: 8x MSAA took the frame from ~14 ms to ~40 ms at this window size.
    params.renderer_backend_options.open_gl_options.anti_aliasing_samples = 0
    params.imgui_window_params.background_color = imgui.ImVec4(*BACKGROUND)
    theme_style = params.callbacks.setup_imgui_style

    def setup_style() -> None:
        theme_style()
        _setup_style()

    params.callbacks.setup_imgui_style = setup_style

    def apply(panel: Callable[[Session], Edit | None]) -> Callable[[], None]:
        return _guarded(session, lambda: _apply(session, panel(session)))

    def plain(panel: Callable[[Session], None]) -> Callable[[], None]:
        return _guarded(session, lambda: panel(session))

    params.docking_params.docking_splits = [
        _split("MainDockSpace", "RightSpace", imgui.Dir.right, 0.46),
        _split("MainDockSpace", "RegionsSpace", imgui.Dir.down, 0.34),
        _split("RightSpace", "PresetsSpace", imgui.Dir.down, 0.26),
        _split("RightSpace", "KernelSpace", imgui.Dir.down, 0.42),
        _split("RightSpace", "FftSpace", imgui.Dir.right, 0.5),
        _split("KernelSpace", "ColormapSpace", imgui.Dir.right, 0.5),
    ]
    params.docking_params.dockable_windows = [
        _window("Spectrum", "MainDockSpace", apply(gui_spectrum_canvas)),
        _window("Regions", "RegionsSpace", apply(gui_regions)),
        _window("Preview", "RightSpace", plain(gui_preview)),
        _window("FFT estimate", "FftSpace", plain(gui_fft)),
        _window("Kernel", "KernelSpace", apply(gui_kernel)),
        _window("Colormap", "ColormapSpace", apply(gui_colormap)),
        _window("Presets", "PresetsSpace", apply(gui_presets)),
        _window("Material", "RightSpace", apply(gui_material)),
    ]
    # The material preview is heavy on llvmpipe: hidden until opened from the View menu.
    params.docking_params.dockable_windows[-1].is_visible = False
    params.docking_params.layout_condition = hello_imgui.DockingLayoutCondition.application_start
    params.callbacks.show_menus = plain(gui_menus)
    params.callbacks.show_gui = plain(gui_popups)
    params.callbacks.show_status = plain(gui_status)
    params.callbacks.post_init = lambda: _post_init(session)
    params.callbacks.before_exit = lambda: _before_exit(session)
    params.callbacks.pre_new_frame = _guarded(session, lambda: _frame_tick(session))
    return params


def report(session: Session) -> dict[str, float]:
    """Frame-time figures of a run (also printed by :func:`run_gui`)."""
    mean, p95 = frame_stats(session.frame_times[1:])  # the first frame includes start-up
    metrics = {
        "frames": float(session.frame),
        "frame_mean_ms": mean * 1e3,
        "frame_p95_ms": p95 * 1e3,
    }
    if session.drag_frame_times:
        d_mean, d_p95 = frame_stats(session.drag_frame_times)
        metrics["drag_frame_mean_ms"] = d_mean * 1e3
        metrics["drag_frame_p95_ms"] = d_p95 * 1e3
        metrics["drag_fft_updates_per_s"] = session.drag_fft_updates / sum(session.drag_frame_times)
    py_mean, py_p95 = frame_stats(session.python_times[1:])
    metrics["python_mean_ms"] = py_mean * 1e3
    metrics["python_p95_ms"] = py_p95 * 1e3
    if "full_preview_after_drag_s" in session.metrics:
        metrics["full_preview_after_drag_ms"] = session.metrics["full_preview_after_drag_s"] * 1e3
    return metrics


def _save_screenshot(path: str) -> bool:
    from imgui_bundle import hello_imgui
    from PIL import Image

    pixels = hello_imgui.final_app_window_screenshot()
    if pixels is None or pixels.size == 0:
        return False
    Image.fromarray(np.ascontiguousarray(pixels)).save(path)
    return True


def run_session(session: Session, params: Any) -> int:
    """Run the app until it exits; print the frame-time report; write the screenshot."""
    from imgui_bundle import hello_imgui

    hello_imgui.run(params)
    status = 0
    options = session.options
    if options.screenshot:
        if _save_screenshot(options.screenshot):
            print(f"screenshot: {options.screenshot}")
        else:
            print("screenshot: no frame to save", file=sys.stderr)
            status = 1
    metrics = report(session)
    print(
        f"frame time: mean {metrics['frame_mean_ms']:.1f} ms, "
        f"p95 {metrics['frame_p95_ms']:.1f} ms over {int(metrics['frames'])} frames"
    )
    print(
        f"python time per frame (panels, workers polling, uploads): "
        f"mean {metrics['python_mean_ms']:.1f} ms, p95 {metrics['python_p95_ms']:.1f} ms"
    )
    if "drag_frame_mean_ms" in metrics:
        print(
            f"drag frame time: mean {metrics['drag_frame_mean_ms']:.1f} ms, "
            f"p95 {metrics['drag_frame_p95_ms']:.1f} ms; "
            f"FFT estimate {metrics['drag_fft_updates_per_s']:.1f} updates/s"
        )
    if "full_preview_after_drag_ms" in metrics:
        print(f"full preview after drag: {metrics['full_preview_after_drag_ms']:.0f} ms")
    if options.metrics_path:
        import json

        Path(options.metrics_path).write_text(json.dumps(metrics, indent=2) + "\n")
    return status


def run_gui(
    spec_path: str | None,
    frames: int | None = None,
    screenshot: str | None = None,
    replay_drag: bool = False,
    metrics_path: str | None = None,
) -> int:
    """Run the designer GUI.

    Parameters
    ----------
    spec_path : str or None
        Spec file to open; None starts from the default preset.
    frames : int, optional
        Exit after this many frames.
    screenshot : str, optional
        Write the final frame as PNG to this path.
    replay_drag : bool
        Replay a scripted drag of region 1 and exit once the full-resolution preview of the
        result is shown (prints drag frame times and the time to the full preview).
    metrics_path : str, optional
        Also write the frame-time figures as JSON here.

    Returns
    -------
    int
        Exit status: 0, or 1 when the screenshot could not be written.
    """
    options = Options(frames, screenshot, replay_drag, metrics_path)
    session = make_session(spec_path, options)
    return run_session(session, build_runner_params(session))
