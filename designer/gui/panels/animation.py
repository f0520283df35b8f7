"""The Animation panel: the design's ``animation`` fields (phase speed, drift, loop), the
playback clock (play/pause, time slider) the preview renders at, and a check of the measured
temporal correlation against its theory. Logic: :mod:`designer.gui.animation`."""

from __future__ import annotations

from functools import partial

import numpy as np

from designer.gui.animation import (
    CorrelationCheck,
    correlation_check,
    frame_time,
    slider_range,
    with_animation,
)
from designer.gui.session import Session
from designer.gui.state import Edit
from designer.gui.widgets import end_gesture, field_edit, number, show_field_errors

_CHECK_SIZE = 96  # pixels of each frame of the correlation check


def _check(session: Session) -> CorrelationCheck:
    """Render small frames over a wide window (CPU reference) and measure."""
    from designer.api import render

    spec = session.state.spec
    side = 24.0 * spec.kernel.radius  # ~ 24 x 24 kernel radii: some thousand kernel areas

    def frame(t: float) -> np.ndarray:
        return render(spec, _CHECK_SIZE, _CHECK_SIZE, (0.0, 0.0, side, side), backend="cpu", time=t)

    return correlation_check(spec, frame, frame_time(spec, session.playback))


def gui_animation(session: Session) -> Edit | None:
    """Phase speed, drift and loop fields; play/pause and the time; the correlation check."""
    from imgui_bundle import imgui

    state = session.state
    spec = state.spec
    animation = spec.animation
    edit: Edit | None = None
    playback = session.playback  # advanced every frame by designer.gui.frame.update_preview

    changed, speed = number(
        "animation.phase_speed",
        imgui.drag_float,
        "phase speed",
        float(animation.phase_speed),
        0.01,
        0.0,
        100.0,
        "%.3g cycles/s",
    )
    if changed:
        edit = field_edit(
            session,
            "animation.phase_speed",
            partial(with_animation, spec, phase_speed=max(0.0, speed)),
            "phase speed",
            imgui.is_item_active(),
        )
    end_gesture(session)
    changed, drift = number(
        "animation.drift",
        imgui.drag_float2,
        "drift",
        [float(v) for v in animation.drift],
        0.005,
        -100.0,
        100.0,
        "%.3g",
    )
    if changed:
        edit = (
            field_edit(
                session,
                "animation.drift",
                partial(with_animation, spec, drift=drift),
                "drift",
                imgui.is_item_active(),
            )
            or edit
        )
    end_gesture(session)
    looping = animation.loop is not None
    toggled, looping_now = imgui.checkbox("loop", looping)
    if toggled:
        edit = (
            field_edit(
                session,
                "animation.loop",
                partial(with_animation, spec, looping=looping_now),
                "loop",
                False,
            )
            or edit
        )
    if looping:
        imgui.same_line()
        changed, length = number(
            "animation.loop",
            imgui.drag_float,
            "length",
            float(animation.loop or 4.0),
            0.05,
            0.05,
            600.0,
            "%.3g s",
        )
        if changed and length > 0:
            edit = (
                field_edit(
                    session,
                    "animation.loop",
                    partial(with_animation, spec, loop=length),
                    "loop length",
                    imgui.is_item_active(),
                )
                or edit
            )
        end_gesture(session)
    show_field_errors(state, "animation.")

    imgui.separator()
    if imgui.button("pause" if playback.playing else "play"):
        playback.toggle()
    imgui.same_line()
    changed, moment = number(
        "animation.time",
        imgui.slider_float,
        "time",
        float(playback.time),
        0.0,
        slider_range(spec),
        "%.2f s",
    )
    if changed:
        playback.time = float(moment)
    if not animation.moves:
        imgui.text_disabled("still design: set a phase speed or a drift to animate")

    imgui.separator()
    if animation.moves and imgui.button("Measure temporal correlation"):
        session.animation_check = _check(session)
    check: CorrelationCheck | None = session.animation_check
    if check is not None:
        measured = np.asarray(check.measured, dtype=np.float32)
        theory = np.asarray(check.theory, dtype=np.float32)
        imgui.plot_lines(
            "measured", measured, scale_min=-1.0, scale_max=1.0, graph_size=imgui.ImVec2(0, 60)
        )
        imgui.plot_lines(
            "theory", theory, scale_min=-1.0, scale_max=1.0, graph_size=imgui.ImVec2(0, 60)
        )
        for lag, seen, expected in zip(check.lags, check.measured, check.theory, strict=True):
            imgui.text(f"tau {lag:6.3f} s   measured {seen:+.3f}   theory {expected:+.3f}")
    return edit
