"""Per-frame work before the panels draw: collect worker results, upload textures, ask for the
next preview, heat map, FFT estimate and thumbnails (``callbacks.pre_new_frame``).
"""

from __future__ import annotations

import ctypes
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from designer.gui import files
from designer.gui.animation import frame_time
from designer.gui.jobs import (
    FFT_SEGMENT,
    THUMB_SIZE,
    HeatJob,
    MeasuredHeatJob,
    MeasureJob,
    PreviewJob,
    measured_heat_segment,
)
from designer.gui.preview import PreviewRequest, aliases, rgba8, spectrum_rgba
from designer.gui.session import HEAT_GRID, HEAT_GRID_DRAG, Session, Window
from designer.gui.variation import local_probe
from designer.gui.view import DesignView, pixel_spacing
from designer.gui.worker import LatestWorker
from designer.spec import NoiseSpec


def _preview_key(session: Session) -> tuple[NoiseSpec, Window, float]:
    """What the preview shows: the design, the window and the frame time (0 when still)."""
    state = session.state
    return state.spec, state.shown_window, frame_time(state.spec, session.playback)


def _filtered(session: Session, spec: NoiseSpec, window: Window) -> bool:
    """Render the preview anti-aliased: ``flags.antialias`` and the *full* render would alias
    (the view is zoomed out). Drafts follow the full render's choice, so a drag looks like its
    result, and a draft of a view that is fine at full size stays the cheap exact samples."""
    return session.state.flags.antialias and aliases(spec, window, session.a.scheduler.full)


def show_image(
    session: Session,
    view: DesignView,
    spec: NoiseSpec,
    window: Window,
    image: Any,
    antialiased: bool = False,
) -> None:
    """Show ``image`` (``spec`` rendered over ``window``) in ``view``, A's or B's: coloured
    with the spec's colormap into the view's preview texture; :func:`update_view` then asks
    for its measured spectrum."""
    from designer.colormap import apply_colormap

    array = np.asarray(image, dtype=np.float32)
    if antialiased:
        spacing = pixel_spacing(array, window)
        view.filter = (spacing[0] / 2.0, spacing[1] / 2.0)
    else:
        view.filter = None
    rgb = apply_colormap(array, spec.colormap.resolved_stops(), spec.output.display_span)
    session.gl.upload(view.texture("preview"), array.shape[1], array.shape[0], rgba8(rgb))
    view.image = array
    view.serial += 1
    view.spec = spec
    view.window = window
    view.key = (spec, window, array.shape[0], antialiased)
    view.error = None
    view.measure_pending = True  # submitted by update_view (A: throttled while dragging)


def _show_preview(
    session: Session,
    request: PreviewRequest,
    spec: NoiseSpec,
    window: Window,
    image: Any,
    antialiased: bool = False,
) -> None:
    """Show A's render of ``request``."""
    show_image(session, session.a.view, spec, window, image, antialiased)
    if session.state.drag is not None:
        session.metrics.drag_preview_updates += 1
    session.a.scheduler.shown(request)


def update_preview(session: Session) -> None:
    state = session.state
    session.playback.tick(time.perf_counter(), state.spec.animation.loop)
    key = _preview_key(session)
    worker = session.workers.preview
    if worker is not None:
        result = worker.take()
        if result is not None:
            job = result.key
            if result.value is not None:
                _show_preview(
                    session, job.request, job.spec, job.window, result.value, job.antialias
                )
                session.a.view.seconds = result.seconds
            else:
                session.a.view.error = result.error
                session.a.scheduler.shown(job.request)  # do not retry a failing design
    dragging = state.drag is not None or session.painting.is_painting  # a stroke: a drag too
    finished = session.a.was_dragging and not dragging  # released: the design is final
    session.a.was_dragging = dragging
    if session.gl.gpu is not None:
        session.a.scheduler.draft = session.a.draft_sizer.side
    request = session.a.scheduler.want(key, dragging=dragging, finished=finished)
    if session.gl.gpu is not None:
        if request is not None and dragging and request.size < session.a.scheduler.full:
            if session.metrics.frame - session.a.last_draft_frame < session.a.draft_sizer.interval:
                session.a.scheduler.forget()  # asked again next frame, for the design then
                return
            session.a.last_draft_frame = session.metrics.frame
        _update_preview_gpu(session, request)
    elif request is not None and worker is not None:
        spec, window, moment = key
        filtered = _filtered(session, spec, window)
        worker.submit(PreviewJob(request, spec, window, filtered, moment))


def _update_preview_gpu(session: Session, request: PreviewRequest | None) -> None:
    """GPU preview: the render runs here, on imgui's context, for the design now shown.

    ``GpuRenderer.render`` computes the spec's parameters (``noise_params``: ~1 ms of
    quadrature) and caches them per spec, so every draft is of the current design (no stale
    interim frames, no round trip to a worker process competing with the rasteriser for the
    cores). Drafts are sized by :class:`~designer.gui.preview.DraftSizer` to fit the frame
    budget; one that fits the preview texture is started now and shown before imgui renders
    (:func:`start_render_gpu`, :func:`finish_preview`), the others are rendered here.
    """
    if request is not None:
        spec: NoiseSpec = request.key[0]  # type: ignore[index]
        window: Window = request.key[1]  # type: ignore[index]
        moment: float = request.key[2]  # type: ignore[index]
        if _deferrable(session, request):
            start_render_gpu(session, request, spec, window, moment)
        else:
            render_gpu(session, request, spec, window, moment)


@dataclass
class PendingPreview:
    """A draft preview whose render was started this frame (:func:`start_render_gpu`)."""

    request: PreviewRequest
    spec: NoiseSpec
    window: Window
    antialiased: bool
    render: Any  # designer.gpu.renderer.PendingRender
    seconds: float  # spent in starting it


def _deferrable(session: Session, request: PreviewRequest) -> bool:
    """Whether ``request`` is a draft that fits the preview texture as it is, so that it can be
    shown later this frame (the panels have already referenced that texture)."""
    texture = session.gl.textures.get("preview")
    size = request.size
    return size < session.a.scheduler.full and texture is not None and texture.size == (size, size)


def start_render_gpu(
    session: Session, request: PreviewRequest, spec: NoiseSpec, window: Window, moment: float = 0.0
) -> None:
    """Start the draft ``request`` on the GUI's renderer; :func:`finish_preview` shows it.

    The renderer queues the draw and flushes it (``GpuRenderer.render_later``), so a software
    rasteriser renders it while this frame's panels run in Python; the pixels are read back,
    coloured and uploaded just before imgui renders the frame, which then shows the draft of
    the design drawn in the same frame, as a synchronous render would.
    """
    start = time.perf_counter()
    filtered = _filtered(session, spec, window)
    try:
        pending = session.gl.gpu.render_later(
            spec, request.size, request.size, window, antialias=filtered, time=moment
        )
    except Exception as error:  # shown in the panel; the app keeps running
        session.a.view.error = f"{type(error).__name__}: {error}"
        session.a.scheduler.shown(request)
        return
    finally:
        if session.gl.ctx is not None:
            session.gl.ctx.screen.use()
    seconds = time.perf_counter() - start
    session.a.pending = PendingPreview(request, spec, window, filtered, pending, seconds)


def finish_preview(session: Session) -> None:
    """Show the draft started by :func:`start_render_gpu` this frame, if any (hello_imgui's
    ``before_imgui_render``). The draft sizer is told the time the two halves took in the
    frame (the start and the read-back), not the time the rasteriser worked meanwhile."""
    pending: PendingPreview | None = session.a.pending
    if pending is None:
        return
    session.a.pending = None
    start = time.perf_counter()
    try:
        image = pending.render.result()
    except Exception as error:  # shown in the panel; the app keeps running
        session.a.view.error = f"{type(error).__name__}: {error}"
        session.a.scheduler.shown(pending.request)
    else:
        _show_preview(
            session, pending.request, pending.spec, pending.window, image, pending.antialiased
        )
        session.a.view.seconds = pending.seconds + time.perf_counter() - start
        session.a.draft_sizer.measured(pending.request.size, session.a.view.seconds)
    finally:
        if session.gl.ctx is not None:
            session.gl.ctx.screen.use()


def render_gpu(
    session: Session, request: PreviewRequest, spec: NoiseSpec, window: Window, moment: float = 0.0
) -> None:
    """Render ``request`` of ``spec`` over ``window`` on the GUI's renderer and show it; a
    failure (an invalid design, a GL error) is shown in the panel and not retried."""
    start = time.perf_counter()
    size = request.size
    filtered = _filtered(session, spec, window)
    try:
        image = session.gl.gpu.render(spec, size, size, window, antialias=filtered, time=moment)
    except Exception as error:  # shown in the panel; the app keeps running
        session.a.view.error = f"{type(error).__name__}: {error}"
        session.a.scheduler.shown(request)
    else:
        _show_preview(session, request, spec, window, image, filtered)
        session.a.view.seconds = time.perf_counter() - start
        if size < session.a.scheduler.full:
            session.a.draft_sizer.measured(size, session.a.view.seconds)
    finally:
        if session.gl.ctx is not None:
            session.gl.ctx.screen.use()


def update_fit(session: Session) -> None:
    """Apply a finished File > Import from image: the fitted design as one undoable edit, the
    exemplar shown in its panel (and its spectrum on the canvas with *Exemplar*)."""
    from designer.gui.actions import open_window
    from designer.gui.state import Edit

    worker = session.workers.fit
    result = worker.take() if worker is not None else None
    if result is None:
        return
    fitted = result.value
    if fitted is None:
        session.refuse(f"{result.key.path}: import failed: {result.error}")
        return
    state = session.state
    session.apply(Edit(fitted.spec, "import from image"))
    state.selection = 0
    state.preview_window = None
    state.fit_canvas = True
    state.disabled_weights.clear()
    state.field_errors.clear()
    session.exemplar = fitted
    session.exemplar_serial += 1
    flags = state.flags  # the fitted regions over the spectrum they were fitted to
    flags.show_heatmap, flags.heatmap_exemplar, flags.heatmap_measured = True, True, False
    colours = fitted.exemplar.colours
    session.gl.upload("exemplar", colours.shape[1], colours.shape[0], rgba8(colours))
    session.notify(
        f"imported {result.key.path}: {len(fitted.spec.regions)} regions, spectrum TV "
        f"{fitted.fidelity:.3f} (isotropic band {fitted.baseline_fidelity:.3f}), "
        f"{result.seconds:.1f} s",
        "done",
    )
    open_window("Exemplar")


def _exemplar_heat(session: Session) -> None:
    """The exemplar's measured spectrum as the canvas heat map (computed here: 128^2 bins)."""
    from designer.spectrum import display_extent

    fitted = session.exemplar
    if fitted is None:
        return
    decades = session.state.flags.log_floor_decades
    key = ("exemplar", session.exemplar_serial, decades)
    if key == session.a.view.heat_key:
        return
    session.a.view.heat_key = key
    spectrum = fitted.exemplar_spectrum
    session.gl.upload(
        "heat", spectrum.shape[1], spectrum.shape[0], spectrum_rgba(spectrum, decades)
    )
    left, right, bottom, top = display_extent(fitted.fx, fitted.fy)
    session.a.view.heat_bounds = (left, bottom, right, top)


def update_heat(session: Session) -> None:
    """The canvas heat map: the analytic spectrum of the design, the measured one of the
    preview (``flags.heatmap_measured``) or that of the imported exemplar
    (``flags.heatmap_exemplar``), the first two from their workers, throttled while dragging."""
    state = session.state
    if state.flags.heatmap_exemplar and session.exemplar is None:
        state.flags.heatmap_exemplar = False
    exemplar = state.flags.heatmap_exemplar
    measured = state.flags.heatmap_measured and not exemplar
    analytic_result = session.workers.heat.take() if session.workers.heat else None
    measured_result = (
        session.workers.measured_heat.take() if session.workers.measured_heat else None
    )
    if exemplar:
        if state.flags.show_heatmap:
            _exemplar_heat(session)
        return
    if not measured:
        _show_heat(session, session.a.view, state.spec, analytic_result)
    if measured and measured_result is not None and measured_result.value is not None:
        data, width, height, bounds = measured_result.value
        session.gl.upload("heat", width, height, data)
        session.a.view.heat_bounds = bounds
    if not state.flags.show_heatmap or state.canvas.width < 2:
        return
    busy = state.drag is not None or session.painting.is_painting
    decades = state.flags.log_floor_decades
    if measured:
        image, window = session.a.view.image, session.a.view.window
        worker = session.workers.measured_heat
        if image is None or window is None or worker is None:
            return
        key: tuple[Any, ...] = ("measured", session.a.view.serial, decades)
        if key != session.a.view.heat_key and session.a.heat_throttle.go(busy):
            session.a.view.heat_key = key
            segment = measured_heat_segment(min(image.shape))
            worker.submit(MeasuredHeatJob(image, pixel_spacing(image, window), segment, decades))
        return
    # A coarse grid while dragging (the job is ~grid^2): the heat map keeps up, CPU is spared.
    grid = HEAT_GRID_DRAG if busy else HEAT_GRID
    # Over the preview, a varying design's canvas shows the local expected spectrum there.
    probe = local_probe(state.spec, session.painting.hover, None, None)
    shown = probe.spec if probe is not None else state.spec
    _ask_heat(session, session.a.view, shown, session.workers.heat, grid, busy)


def _show_heat(session: Session, view: DesignView, spec: NoiseSpec, result: Any) -> None:
    """Upload a finished analytic heat map of ``spec`` into the view's heat texture (a map
    of another design, asked for before the view changed, is dropped)."""
    if result is None or result.value is None:
        return
    job: HeatJob = result.key
    if view is not session.a.view and job.spec != spec:
        return  # A's maps lag its drag on purpose; B's must be of the design held
    session.gl.upload(view.texture("heat"), job.grid, job.grid, result.value)
    view.heat_bounds = job.bounds


def _ask_heat(
    session: Session,
    view: DesignView,
    spec: NoiseSpec,
    worker: LatestWorker[HeatJob, bytes] | None,
    grid: int,
    busy: bool,
) -> None:
    """Ask for the analytic heat map of ``spec`` over the canvas's view, when that differs
    from the view's last one (A's throttled while dragging)."""
    state = session.state
    if worker is None or not state.flags.show_heatmap or state.canvas.width < 2:
        return
    fx0, fy0, fx1, fy1 = (round(v, 6) for v in state.canvas.bounds())
    visible = (fx0, fy0, fx1, fy1)
    decades = state.flags.log_floor_decades
    key = ("analytic", spec, visible, decades, grid)
    if key == view.heat_key:
        return
    if view is session.a.view and not session.a.heat_throttle.go(busy):
        return
    view.heat_key = key
    worker.submit(HeatJob(spec, visible, grid, decades))


def update_view(session: Session, view: DesignView, spec: NoiseSpec) -> None:
    """The FFT estimate of one view, A's or B's (the same steps for both): the Welch spectrum
    of a new image (worker process; A's throttled while dragging), the spectrum expected for
    its spec, spacing and pixel filter (asked for once A is still: ~1 s of quadrature), both
    coloured into the view's textures, and their fidelity when one of them is new.

    Parameters
    ----------
    session : Session
    view : DesignView
        ``session.a.view`` or ``session.compare.view``.
    spec : NoiseSpec
        The design the view shows (A's current design, or the one held as B).
    """
    workers = session.workers
    measure_worker, expected_worker = workers.for_view(view is session.a.view)
    if measure_worker is None or expected_worker is None:
        return
    state = session.state
    dragging = state.drag is not None or session.painting.is_painting
    still = not dragging and session.a.scheduler.is_final
    is_a = view is session.a.view
    decades = state.flags.log_floor_decades
    # Over the preview, a varying design is measured in a window around the cursor, against
    # the local design there (its theory and fidelity follow from the job's spec).
    probe = None
    if is_a and view.spec is not None and view.image is not None:
        shape = (int(view.image.shape[0]), int(view.image.shape[1]))
        probe = local_probe(view.spec, session.painting.hover, shape, view.window)
    probe_key = None if probe is None else (probe.spec, probe.rows, probe.cols, view.serial)
    if is_a and probe_key != session.painting.measured_at:
        session.painting.measured_at = probe_key
        view.measure_pending = True
    if view.measure_pending and (session.a.measure_throttle.go(dragging) if is_a else still):
        view.measure_pending = False
        image, window = view.image, view.window
        if image is not None and view.spec is not None and window is not None:
            spacing = pixel_spacing(image, window) if min(image.shape) else (1.0, 1.0)
            measured_spec = view.spec
            if probe is not None:
                (r0, r1), (c0, c1) = probe.rows, probe.cols
                image, measured_spec = image[r0:r1, c0:c1].copy(), probe.spec
            if min(image.shape) >= FFT_SEGMENT:
                measure_worker.submit(
                    MeasureJob(measured_spec, image, spacing, view.filter, decades)
                )
    result = measure_worker.take()
    changed = False
    if result is not None and result.value is not None and (is_a or result.key.spec == spec):
        job = result.key
        spectrum, rgba = result.value
        if job.decades != decades:  # the range was changed meanwhile
            rgba = spectrum_rgba(spectrum, decades)
        view.measured = (job.spec, job.spacing, job.pixel_filter, spectrum)
        session.gl.upload(view.texture("fft_measured"), FFT_SEGMENT, FFT_SEGMENT, rgba)
        changed = True
        view.stamps.append(time.perf_counter())
        del view.stamps[:-20]
        if dragging:
            session.metrics.drag_fft_updates += 1
        view.expected_wanted = (job.spec, job.spacing, job.pixel_filter)
    wanted = view.expected_wanted
    # The expectation (~1 s) is asked for once A is still, not for every drag step.
    if wanted is not None and still and view.expected_requested != wanted:
        view.expected_requested = wanted
        expected_worker.submit(wanted)
    expected = expected_worker.take()
    if expected is not None and expected.value is not None and (is_a or expected.key[0] == spec):
        e_spec, spacing, pixel_filter = expected.key
        view.expected = (e_spec, spacing, pixel_filter, expected.value)
        session.gl.upload(
            view.texture("fft_analytic"),
            FFT_SEGMENT,
            FFT_SEGMENT,
            spectrum_rgba(expected.value, decades),
        )
        changed = True
    if changed:  # the score of the pair shown, computed when one of them is new
        view.fidelity = view.score()


def update_compare(session: Session) -> None:
    """B of the A/B compare: its render, then the same FFT estimate as A's
    (:func:`update_view`) and its canvas heat map (textures ``preview_b``, ``fft_measured_b``,
    ``fft_analytic_b``, ``heat_b``).

    B is rendered once when held and again when the view (window, anti-aliasing) changes, at
    the full preview size, and only while A is still (no drag, A's full preview on screen), so
    B never slows A's drag frames; on the GPU the render runs here (one frame), with the CPU
    fallback in a worker process. The heat map of B is made while B is on screen, for the
    canvas's view, when not dragging.
    """
    compare = session.compare
    held = compare.held
    view = compare.view
    workers = session.workers
    result = workers.compare.take() if workers.compare is not None else None
    heat_result = workers.compare_heat.take() if workers.compare_heat is not None else None
    if held is None:
        for worker in workers.for_view(False):  # results for a B released meanwhile
            if worker is not None:
                worker.take()
        return
    if result is not None and result.key.request.key == compare.requested:
        job = result.key
        if result.value is None:  # kept as requested: a failing design is not retried
            view.error = result.error
            session.notify(f"B: render failed: {result.error}", "error")
        else:
            compare.requested = None
            show_image(session, view, job.spec, job.window, result.value, job.antialias)
    update_view(session, view, held)
    _show_heat(session, view, held, heat_result)
    state = session.state
    if state.drag is not None or session.painting.is_painting or not session.a.scheduler.is_final:
        return  # A first: B waits until A is still
    window = state.shown_window
    filtered = _filtered(session, held, window)
    size = session.a.scheduler.full
    key = (held, window, size, filtered)
    if workers.compare is not None and key not in (view.key, compare.requested):
        if session.gl.gpu is not None:
            try:
                rendered = session.gl.gpu.render(held, size, size, window, antialias=filtered)
            except Exception as error:  # shown on the status line; the CPU worker tries
                session.notify(f"B: GPU render failed ({type(error).__name__}: {error})", "error")
            else:
                show_image(session, view, held, window, rendered, filtered)
            finally:
                if session.gl.ctx is not None:
                    session.gl.ctx.screen.use()
        if view.key != key:  # the CPU reference renders it (no GPU, or it failed)
            compare.requested = key
            workers.compare.submit(PreviewJob(PreviewRequest(key, size), held, window, filtered))
    if compare.shows_b:
        _ask_heat(session, view, held, workers.compare_heat, HEAT_GRID, False)


def update_thumbnails(session: Session) -> None:
    worker = session.workers.thumbs
    if worker is None:
        return
    if not session.presets_requested and session.a.scheduler.is_final:
        session.presets_requested = True
        session.presets = files.list_presets(session.presets_dir)
        worker.submit(tuple(session.presets))
    result = worker.take()
    if result is not None and result.value is not None:
        for path, data in result.value.items():
            session.gl.upload(f"thumb:{path}", THUMB_SIZE, THUMB_SIZE, data)


def update_bake(session: Session) -> None:
    """Report a finished texture-set bake (File > Export Texture Set) on the status line."""
    worker = session.workers.bake
    result = worker.take() if worker is not None else None
    if result is None:
        return
    if result.value is not None:
        session.notify(
            f"exported texture set to {result.key.directory} ({len(result.value)} files, "
            f"{result.seconds:.1f} s)",
            "done",
        )
    else:
        session.refuse(f"{result.key.directory}: texture-set export failed: {result.error}")


def update_title(session: Session) -> None:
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
