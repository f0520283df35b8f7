"""The Exemplar panel: the image a design was fitted to (File > Import from image).

Docked beside the preview (the FFT estimate's space), hidden until the first import; it shows
the exemplar as analysed (resampled, alpha dropped), the fit's figures, and toggles the
exemplar's spectrum as the canvas heat map.
"""

from __future__ import annotations

from designer.gui.session import Session


def exemplar_lines(session: Session) -> list[str]:
    """The panel's text about the imported exemplar (empty when there is none)."""
    fitted = session.exemplar
    if fitted is None:
        return []
    exemplar = fitted.exemplar
    height, width = exemplar.source_shape
    analysed_h, analysed_w = exemplar.shape
    size = f"{width}x{height}"
    if (analysed_h, analysed_w) != (height, width):
        size += f", analysed at {analysed_w}x{analysed_h}"
    window = ", ".join(f"{v:g}" for v in exemplar.window)
    return [
        f"{exemplar.source} ({size}), window [{window}]",
        f"spectrum TV {fitted.fidelity:.3f} (best isotropic band {fitted.baseline_fidelity:.3f})",
        f"{len(fitted.spec.regions)} regions, bandwidth {fitted.spec.kernel.bandwidth:g}, "
        f"Welch {fitted.segment}^2 segments, {fitted.seconds:.1f} s",
    ]


def gui_exemplar(session: Session) -> None:
    """The exemplar image beside the preview, with the fit's figures."""
    from imgui_bundle import imgui

    fitted = session.exemplar
    if fitted is None:
        imgui.text_wrapped(
            "No exemplar yet: File > Import from image... fits a design (regions, bandwidth "
            "and colormap) to a photo and shows it here."
        )
        return
    for line in exemplar_lines(session):
        imgui.text_wrapped(line)
    flags = session.state.flags
    changed, flags.heatmap_exemplar = imgui.checkbox(
        "Its spectrum on the canvas", flags.heatmap_exemplar
    )
    if changed and flags.heatmap_exemplar:
        flags.heatmap_measured = False
        flags.show_heatmap = True
    ref = session.gl.ref("exemplar")
    avail = imgui.get_content_region_avail()
    height, width = fitted.exemplar.shape
    scale = max(1e-6, min(avail.x / width, avail.y / height))
    size = imgui.ImVec2(max(16.0, width * scale), max(16.0, height * scale))
    if ref is not None:
        imgui.image(ref, size)
    else:
        imgui.dummy(size)
