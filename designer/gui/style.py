"""The GUI's look: a flat theme with see-through docked windows (cheap on a software
rasteriser), the window background drawn by one clear."""

from __future__ import annotations

from designer.gui.widgets import u32

__all__ = ["BACKGROUND", "floating_background", "setup_style"]

BACKGROUND = (0.06, 0.06, 0.06, 1.0)
"""Window background, drawn by one glClear instead of per window (see :func:`setup_style`)."""


def setup_style() -> None:
    """hello_imgui's theme, flat and with see-through window backgrounds.

    On llvmpipe every blended full-window quad costs several milliseconds at this window size,
    and docked windows tile the whole screen on top of the cleared framebuffer. With
    ``WindowBg`` transparent (ImGui skips shapes of alpha 0) the clear colour is the background
    of every docked window; floating windows get theirs from :func:`floating_background`.
    Popups, menus and tooltips keep their own (``PopupBg``) background.
    """
    from imgui_bundle import imgui

    style = imgui.get_style()
    for colour in (imgui.Col_.window_bg, imgui.Col_.docking_empty_bg, imgui.Col_.child_bg):
        style.set_color_(colour, imgui.ImVec4(*BACKGROUND[:3], 0.0))
    # Square corners and no frame outlines: a rounded, outlined frame is ~40 anti-aliased
    # triangles against 2 for a square one (the default design's frame: ~4700 -> ~2500), and
    # on llvmpipe thin fringes and outlines cost more per pixel than solid fills.
    for name in (
        "window_rounding",
        "child_rounding",
        "frame_rounding",
        "popup_rounding",
        "scrollbar_rounding",
        "grab_rounding",
        "tab_rounding",
    ):
        setattr(style, name, 0.0)
    style.frame_border_size = 0.0


def floating_background() -> None:
    """Fill the current window's body when it is not docked (its WindowBg is transparent)."""
    from imgui_bundle import imgui

    if imgui.is_window_docked():
        return
    pos, size = imgui.get_window_pos(), imgui.get_window_size()
    top = pos.y + imgui.get_frame_height()  # below the title bar
    imgui.get_window_draw_list().add_rect_filled(
        imgui.ImVec2(pos.x, top), imgui.ImVec2(pos.x + size.x, pos.y + size.y), u32(*BACKGROUND)
    )
