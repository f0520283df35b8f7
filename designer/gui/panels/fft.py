"""The FFT estimate panel: the preview's Welch spectrum beside its expectation."""

from __future__ import annotations

import time

from designer.gui.jobs import FFT_SEGMENT
from designer.gui.output import fft_verdict
from designer.gui.session import Session
from designer.gui.variation import LOCAL_WINDOW


def gui_fft(session: Session) -> None:
    """Measured (Welch) spectrum of the preview beside its expectation, with the fidelity.

    With a design held as B (A/B compare), the panel shows B's instead when B is shown, and
    both (A above B) in the split; the fidelity of both is on top whenever B is held.
    """
    from imgui_bundle import imgui

    from designer.spectrum import FIDELITY_THRESHOLD

    now = time.perf_counter()
    recent = [t for t in session.a.view.stamps if now - t <= 2.0]
    rate = len(recent) / 2.0  # updates come with new preview images, i.e. while editing
    compare = session.compare
    rows: list[tuple[str, str]] = [("fft_measured", "fft_analytic")]
    if compare.held is not None:
        b_fid = compare.view.fidelity
        a_text = "-" if session.a.view.fidelity is None else f"{session.a.view.fidelity:.3f}"
        b_text = "-" if b_fid is None else f"{b_fid:.3f}"
        imgui.text(f"fidelity (TV distance): A {a_text} | B {b_text}")
        if compare.mode == "b":
            rows = [("fft_measured_b", "fft_analytic_b")]
            verdict = fft_verdict(compare.held, b_fid, FIDELITY_THRESHOLD)
            imgui.text("B (held):")
            imgui.same_line()
            _verdict(verdict.tone, verdict.text)
        elif compare.mode == "split":
            rows.append(("fft_measured_b", "fft_analytic_b"))
    if compare.held is None or compare.mode != "b":
        verdict = fft_verdict(session.state.spec, session.a.view.fidelity, FIDELITY_THRESHOLD)
        _verdict(verdict.tone, verdict.text)
    imgui.text_disabled(f"{FFT_SEGMENT}^2 Welch segments, log scale, {rate:.1f} updates/s (2 s)")
    hover = session.painting.hover
    if session.painting.measured_at is not None and hover is not None:
        imgui.text_disabled(
            f"local: {LOCAL_WINDOW}^2 pixels around ({hover[0]:.3g}, {hover[1]:.3g}) "
            "against the design frozen there"
        )
    if session.a.view.measured is not None and session.a.view.measured[2] is not None:
        imgui.text_disabled("anti-aliased preview: theory with the same pixel filter")
    # Show |f| up to 1.4 x the largest region frequency (or the Nyquist limit if lower).
    half = 0.5
    if session.a.view.measured is not None:
        spacing = max(session.a.view.measured[1])
        f_show = 1.4 * max(r.frequency[1] for r in session.state.spec.regions)
        half = min(0.5, max(f_show * spacing, 2.0 / FFT_SEGMENT))
        imgui.text_disabled(f"|f_x|, |f_y| <= {half / spacing:.3g} cycles/unit")
    avail = imgui.get_content_region_avail()
    side = max(32.0, min(avail.x * 0.5 - 8, avail.y / len(rows) - 24))
    uv0, uv1 = imgui.ImVec2(0.5 - half, 0.5 - half), imgui.ImVec2(0.5 + half, 0.5 + half)
    for row, names in enumerate(rows):
        prefix = ("A " if row == 0 else "B ") if len(rows) > 1 else ""
        if compare.mode == "b" and compare.held is not None:
            prefix = "B "
        for name, title in zip(names, ("measured", "analytic"), strict=True):
            imgui.begin_group()
            imgui.text(prefix + title)
            ref = session.gl.ref(name)
            if ref is not None:
                imgui.image(ref, imgui.ImVec2(side, side), uv0, uv1)
            else:
                imgui.dummy(imgui.ImVec2(side, side))
            imgui.end_group()
            imgui.same_line()
        imgui.new_line()


def _verdict(tone: str, text: str) -> None:
    from imgui_bundle import imgui

    if tone in ("ok", "bad"):
        ok = tone == "ok"
        colour = imgui.ImVec4(0.5, 1, 0.5, 1) if ok else imgui.ImVec4(1, 0.55, 0.4, 1)
        imgui.text_colored(colour, text)
    elif tone == "note":
        imgui.text_wrapped(text)
    else:
        imgui.text(text)
