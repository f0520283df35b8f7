"""The designer's panels: one module per dockable window, each with one ``gui_*`` function.

A panel function takes the :class:`~designer.gui.session.Session`, draws its widgets with imgui
and returns an :class:`~designer.gui.state.Edit` (a new spec and an undo label) or None; the app
applies the edit (undo history, preview, autosave). A panel never writes the spec itself. Its
logic belongs in the pure modules of :mod:`designer.gui` (``state``, ``interaction``,
``canvas``, ``history``, ``preview``), which are tested without a window.

:data:`PANELS` is the table the app builds its docking layout from (once, at start-up).

A new panel: a module here with ``gui_<name>(session) -> Edit | None`` and its private helpers,
one row in :data:`PANELS` (its window label and dock space, the spaces are made in
:func:`designer.gui.app.build_runner_params`). It may import the pure modules, ``session``,
``widgets`` and ``actions`` of :mod:`designer.gui`, and the layers below the GUI
(``designer.spec``, ``designer.spectrum``, ...); never ``app`` or another panel.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from designer.gui.panels.animation import gui_animation
from designer.gui.panels.colormap import gui_colormap
from designer.gui.panels.compare import gui_compare
from designer.gui.panels.exemplar import gui_exemplar
from designer.gui.panels.fft import gui_fft
from designer.gui.panels.kernel import gui_kernel
from designer.gui.panels.material import gui_material
from designer.gui.panels.presets import gui_presets
from designer.gui.panels.preview import gui_preview
from designer.gui.panels.regions import gui_regions
from designer.gui.panels.spectrum_canvas import gui_spectrum_canvas

if TYPE_CHECKING:
    from designer.gui.session import Session
    from designer.gui.state import Edit

__all__ = [
    "PANELS",
    "Panel",
    "gui_animation",
    "gui_colormap",
    "gui_compare",
    "gui_exemplar",
    "gui_fft",
    "gui_kernel",
    "gui_material",
    "gui_presets",
    "gui_preview",
    "gui_regions",
    "gui_spectrum_canvas",
]


@dataclass(frozen=True)
class Panel:
    """One dockable window of the app.

    Attributes
    ----------
    label : str
        Window title (also its imgui ID, used by the tests).
    dock_space : str
        Dock space it starts in (see the splits in ``build_runner_params``).
    gui : callable
        ``gui(session) -> Edit | None``, called once a frame while the window is visible.
    visible : bool
        Whether it is shown at start-up (the Material window opens from the View button).
    """

    label: str
    dock_space: str
    gui: Callable[[Session], Edit | None]
    visible: bool = True


PANELS: tuple[Panel, ...] = (
    Panel("Spectrum", "MainDockSpace", gui_spectrum_canvas),
    Panel("Regions", "RegionsSpace", gui_regions),
    Panel("Preview", "RightSpace", gui_preview),
    Panel("FFT estimate", "FftSpace", gui_fft),
    Panel("Kernel", "KernelSpace", gui_kernel),
    Panel("Colormap", "ColormapSpace", gui_colormap),
    # Noise in time (spec animation): a tab behind the Kernel panel.
    Panel("Animation", "KernelSpace", gui_animation),
    Panel("Presets", "PresetsSpace", gui_presets),
    # A/B compare (Hold as B): behind the presets until a design is held.
    Panel("Compare", "PresetsSpace", gui_compare),
    # The material preview is heavy on llvmpipe: hidden until opened (Preview: Material...).
    Panel("Material", "RightSpace", gui_material, visible=False),
    # The image a design was fitted to (File > Import from image), beside the preview.
    Panel("Exemplar", "FftSpace", gui_exemplar, visible=False),
)
"""The app's panels, in docking order (the first one in a space is its front tab)."""
