"""The Material panel of the designer GUI: the spec's noise on a 3D object, PBR-shaded.

:class:`MaterialPanel` is one imgui panel (imgui-bundle) to be placed in the app's docking
layout:

- ``post_init(ctx)`` once the GL context exists (``callbacks.post_init``; ``ctx`` is the
  moderngl context attached to imgui's), ``release()`` before it goes (``before_exit``);
- ``gui(spec)`` each frame inside the panel's window: it draws the controls and the preview
  and returns a new :class:`~designer.spec.NoiseSpec` when the user edited the material
  (mapping, albedo, roughness, metalness, height, scales, displacement amplitude and
  midlevel), else None.

The preview shows the spec on a sphere, torus, plane or an OBJ file, with the spec's mapping
or the three mappings side by side (uv, surface, solid); dragging on the image orbits the
camera, the mouse wheel zooms. The *Displacement* mode (:data:`PREVIEW_MODES`) picks how
``material.displacement`` shows: ``bump`` (shading only), ``tessellated`` (GPU tessellation),
``per-pixel`` (relief mapping on the undivided mesh) or ``side by side`` (tessellated and
per-pixel next to each other, the spec's mapping). Rendering is progressive: while the view
changes, small draft images are rendered, one image per frame; once it has been still for a
moment, full-size ones.

The logic is in pure functions with tests (no window): :func:`drag_camera`,
:func:`wheel_camera`, :func:`material_edit`, :func:`displacement_edit`,
:func:`preview_views`, :func:`view_caption`, :func:`resolve_mesh` and :class:`RenderQueue`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from designer.gui.state import Edit
from designer.gui.widgets import number
from designer.material.camera import OrbitCamera, orbit_drag, zoom
from designer.material.meshes import BUILTIN_MESHES, Mesh, MeshError, builtin_mesh, load_obj
from designer.spec import MAPPINGS, NoiseSpec, SpecError, replace, spec_to_dict

if TYPE_CHECKING:
    import moderngl

    from designer.gui.session import Session
    from designer.material.preview import MaterialPreviewRenderer

__all__ = [
    "MESH_CHOICES",
    "OBJ_CHOICE",
    "PREVIEW_MODES",
    "MaterialPanel",
    "RenderQueue",
    "displacement_edit",
    "drag_camera",
    "material_edit",
    "preview_views",
    "resolve_mesh",
    "view_caption",
    "wheel_camera",
]

OBJ_CHOICE = "Open OBJ..."
"""The mesh-combo entry that shows the OBJ path input."""

MESH_CHOICES = (*BUILTIN_MESHES, OBJ_CHOICE)
"""Entries of the mesh combo."""

DEGREES_PER_PIXEL = 0.4
"""Orbit rotation per pixel of mouse drag."""

PREVIEW_MODES = ("bump", "tessellated", "per-pixel", "side by side")
"""Entries of the *Displacement* combo: how ``material.displacement`` shows in the preview."""

AMPLITUDE_LIMIT = 0.2
"""The amplitude slider's range, +-object units per unit of n (the spec allows -1 to 1; type
a value with Ctrl+click for more)."""


# --------------------------------------------------------------------------------------------
# Pure logic


def drag_camera(camera: OrbitCamera, delta: tuple[float, float]) -> OrbitCamera:
    """The camera after dragging ``delta = (dx, dy)`` pixels on the preview (y down).

    Dragging right turns the object right, dragging down tilts it towards the viewer; see
    :func:`designer.material.camera.orbit_drag`. A zero drag returns ``camera`` itself.
    """
    dx, dy = delta
    if dx == 0.0 and dy == 0.0:
        return camera
    return orbit_drag(camera, dx, dy, DEGREES_PER_PIXEL)


def wheel_camera(camera: OrbitCamera, wheel: float) -> OrbitCamera:
    """The camera after ``wheel`` mouse-wheel notches (positive: closer)."""
    return camera if wheel == 0.0 else zoom(camera, wheel)


def material_edit(spec: NoiseSpec, **changes: Any) -> NoiseSpec:
    """``spec`` with some material fields changed, validated like a loaded file.

    Parameters
    ----------
    spec : NoiseSpec
    **changes
        Material fields (``mapping``, ``albedo``, ``roughness``, ``metalness``, ``height``,
        ``scale``, ``uv_scale``) as JSON-like values.

    Returns
    -------
    NoiseSpec
        ``spec`` itself when nothing changes.

    Raises
    ------
    SpecError
        When the result is invalid (e.g. ``material.roughness: r_min 0.9 > r_max 0.1``).
    """
    material = spec_to_dict(spec)["material"]
    updated = {**material, **{key: _jsonable(value) for key, value in changes.items()}}
    if updated == material:
        return spec
    return replace(spec, material=updated)


def displacement_edit(
    spec: NoiseSpec, amplitude: float | None = None, midlevel: float | None = None
) -> NoiseSpec:
    """``spec`` with ``material.displacement`` changed, validated like a loaded file.

    Parameters
    ----------
    spec : NoiseSpec
    amplitude : float, optional
        ``A``, object units per unit of ``n``; default unchanged.
    midlevel : float, optional
        The ``n`` that stays in place; default unchanged.

    Returns
    -------
    NoiseSpec
        ``spec`` itself when nothing changes.

    Raises
    ------
    SpecError
        When a value is out of range (e.g. ``material.displacement.amplitude``).
    """
    current = spec.material.displacement
    changed = {
        "amplitude": float(current.amplitude if amplitude is None else amplitude),
        "midlevel": float(current.midlevel if midlevel is None else midlevel),
    }
    if changed == {"amplitude": current.amplitude, "midlevel": current.midlevel}:
        return spec
    return material_edit(spec, displacement=changed)


def preview_views(mode: str, mapping: str, compare: bool) -> list[tuple[str, str]]:
    """The images the preview shows, left to right, as ``(mapping, method)`` pairs.

    Parameters
    ----------
    mode : str
        One of :data:`PREVIEW_MODES`.
    mapping : str
        The spec's ``material.mapping``.
    compare : bool
        *All three side by side*: every mapping, in the mode's method (ignored by
        ``"side by side"``, which shows the spec's mapping tessellated and per pixel).

    Returns
    -------
    list of (str, str)
        Methods are those of :data:`designer.material.preview.DISPLACEMENT_METHODS`.

    Raises
    ------
    ValueError
        For a mode not in :data:`PREVIEW_MODES`.
    """
    if mode not in PREVIEW_MODES:
        raise ValueError(f"mode: {mode!r} is not one of {', '.join(PREVIEW_MODES)}")
    if mode == "side by side":
        return [(mapping, "tessellated"), (mapping, "per-pixel")]
    return [(each, mode) for each in (MAPPINGS if compare else (mapping,))]


def view_caption(mapping: str, method: str) -> str:
    """The caption above one preview image: what it shows.

    Parameters
    ----------
    mapping : str
        The image's mapping (one of :data:`designer.spec.MAPPINGS`).
    method : str
        How the displacement shows (``"bump"``, ``"tessellated"`` or ``"per-pixel"``).

    Returns
    -------
    str
        ``"<method>, <mapping> mapping"``, e.g. ``"tessellated, solid mapping"``.
    """
    return f"{method}, {mapping} mapping"


def _jsonable(value: Any) -> Any:
    if isinstance(value, tuple | list):
        return [float(v) for v in value]
    return value


def resolve_mesh(
    choice: str, obj_path: str, cache: dict[str, Mesh | str] | None = None
) -> tuple[Mesh | None, str | None]:
    """The mesh for a combo choice, and an error line when it cannot be made.

    Parameters
    ----------
    choice : str
        One of :data:`MESH_CHOICES`.
    obj_path : str
        OBJ file for :data:`OBJ_CHOICE`.
    cache : dict, optional
        Meshes (or error lines) by choice or path, filled in: an OBJ file is read once per
        path until its entry is removed.

    Returns
    -------
    mesh : Mesh or None
    error : str or None
        One line (e.g. ``model.obj:12: face index 40 out of range (30 vertices)``).
    """
    store = cache if cache is not None else {}
    key = obj_path if choice == OBJ_CHOICE else choice
    if key in store:
        cached = store[key]
        return (cached, None) if isinstance(cached, Mesh) else (None, cached)
    if choice == OBJ_CHOICE:
        if not obj_path.strip():
            return None, "enter the path of an .obj file and press Enter"
        try:
            mesh = load_obj(obj_path.strip())
        except MeshError as error:
            store[key] = str(error)  # not read again every frame
            return None, str(error)
    elif choice in BUILTIN_MESHES:
        mesh = builtin_mesh(choice)
    else:
        return None, f"mesh: {choice!r} is not one of {', '.join(MESH_CHOICES)}"
    store[key] = mesh
    return mesh, None


@dataclass
class RenderQueue:
    """Which preview image to render next: drafts while the view changes, then full size.

    Each frame the panel calls :meth:`next` with the wanted view (a hashable key and the
    mappings shown); it gets one ``(mapping, size)`` to render, or None when everything on
    screen is current, and reports a finished render with :meth:`done`.

    Attributes
    ----------
    draft : int
        Side of draft images, pixels.
    full : int
        Side of final images, pixels.
    settle : float
        Seconds the key must stay unchanged before full-size renders start.
    clock : callable
        Time in seconds.
    """

    draft: int = 96
    full: int = 256
    settle: float = 0.3
    clock: Callable[[], float] = time.perf_counter
    _key: Hashable = None
    _changed_at: float = 0.0
    _shown: dict[str, tuple[Hashable, int]] = field(default_factory=dict)

    def next(
        self, key: Hashable, mappings: Sequence[str], busy: bool = False
    ) -> tuple[str, int] | None:
        """The next render wanted, or None.

        Parameters
        ----------
        key : hashable
            Everything the images depend on (spec, mesh, camera).
        mappings : sequence of str
            Mappings on screen, in order.
        busy : bool
            True while the user drags: only drafts.
        """
        now = self.clock()
        if key != self._key:
            self._key = key
            self._changed_at = now
        settled = not busy and now - self._changed_at >= self.settle
        for size in (self.draft, self.full) if settled else (self.draft,):
            for mapping in mappings:
                shown = self._shown.get(mapping)
                if shown is None or shown[0] != key or shown[1] < size:
                    return mapping, size
        return None

    def done(self, mapping: str, key: Hashable, size: int) -> None:
        """Record that ``mapping`` is on screen for ``key`` at ``size`` pixels."""
        self._shown[mapping] = (key, size)

    def reset(self) -> None:
        """Forget what is on screen (e.g. after the GL context changed)."""
        self._shown.clear()


# --------------------------------------------------------------------------------------------
# The panel


class MaterialPanel:
    """The material preview panel (see the module docstring).

    Parameters
    ----------
    draft, full : int
        Sides of the draft and final images, pixels.

    Attributes
    ----------
    camera : OrbitCamera
        The orbit camera (changed by dragging on the preview).
    compare : bool
        Show the three mappings side by side (else only the spec's mapping).
    mode : int
        Index in :data:`PREVIEW_MODES` of the displacement view.
    error : str or None
        The last problem shown in the panel (bad edit, no GL, render failure).
    up_to_date : bool
        True when every image on screen is current and full size.
    """

    def __init__(self, draft: int = 96, full: int = 256) -> None:
        self.camera = OrbitCamera()
        self.mesh_choice = 0
        self.obj_path = ""
        self.obj_path_input = ""
        self.compare = True
        self.mode = 0
        self.error: str | None = None
        self.queue = RenderQueue(draft=draft, full=full)
        self._meshes: dict[str, Mesh | str] = {}
        self._ctx: moderngl.Context | None = None
        self._renderer: MaterialPreviewRenderer | None = None
        self._textures: dict[str, Any] = {}
        self.render_failures = 0
        self.up_to_date = False

    # -- lifetime -----------------------------------------------------------------------------

    def post_init(self, ctx: moderngl.Context) -> None:
        """Make the GL resources (call once the moderngl context exists)."""
        from designer.material.preview import MaterialPreviewRenderer

        self._ctx = ctx
        try:
            self._renderer = MaterialPreviewRenderer(ctx)
        except Exception as error:  # no GL 4.3: the panel shows the reason
            self._renderer = None
            self.error = f"material preview unavailable ({type(error).__name__}: {error})"
        self.queue.reset()

    def release(self) -> None:
        """Free the GL resources (before the context goes)."""
        for texture in self._textures.values():
            texture.release()
        self._textures.clear()
        if self._renderer is not None:
            self._renderer.release()
            self._renderer = None
        self._ctx = None

    # -- frame --------------------------------------------------------------------------------

    def gui(self, spec: NoiseSpec) -> NoiseSpec | None:
        """Draw the panel; return the edited spec when the material changed, else None."""
        from imgui_bundle import imgui

        edited = self._controls(spec)
        current = edited if edited is not None else spec
        mesh, mesh_error = resolve_mesh(MESH_CHOICES[self.mesh_choice], self.obj_path, self._meshes)
        if mesh_error is not None:
            imgui.text_colored(imgui.ImVec4(1.0, 0.45, 0.4, 1.0), mesh_error)
        if self.error is not None:
            imgui.text_wrapped(self.error)
        if mesh is not None:
            self._preview(current, mesh)
        return edited

    def _controls(self, spec: NoiseSpec) -> NoiseSpec | None:
        from imgui_bundle import imgui

        material = spec.material
        changes: dict[str, Any] = {}
        imgui.set_next_item_width(140)
        _, self.mesh_choice = imgui.combo("Mesh", self.mesh_choice, list(MESH_CHOICES))
        if MESH_CHOICES[self.mesh_choice] == OBJ_CHOICE:
            imgui.set_next_item_width(260)
            entered, self.obj_path_input = imgui.input_text(
                "OBJ file", self.obj_path_input, imgui.InputTextFlags_.enter_returns_true
            )
            imgui.same_line()
            if imgui.button("Load") or entered:
                self.obj_path = self.obj_path_input.strip()
                self._meshes.pop(self.obj_path, None)  # read the file again
        imgui.set_next_item_width(140)
        index = MAPPINGS.index(material.mapping)
        changed, index = imgui.combo("Mapping", index, list(MAPPINGS))
        if changed:
            changes["mapping"] = MAPPINGS[index]
        imgui.same_line()
        # side by side shows the spec's mapping, tessellated and per pixel: the box does nothing
        imgui.begin_disabled(PREVIEW_MODES[self.mode] == "side by side")
        _, self.compare = imgui.checkbox("All three side by side", self.compare)
        imgui.end_disabled()

        use_colormap = material.albedo_rgb is None
        changed, use_colormap = imgui.checkbox("Albedo from colormap", use_colormap)
        if changed:
            changes["albedo"] = "colormap" if use_colormap else "#b3b3b3"
        if not use_colormap and "albedo" not in changes:
            rgb = list(material.albedo_rgb or (0.7, 0.7, 0.7))
            imgui.same_line()
            changed, rgb = imgui.color_edit3("Albedo", rgb, imgui.ColorEditFlags_.no_inputs)
            if changed:
                changes["albedo"] = _hex(rgb)
        for label, name, pair in (
            ("Roughness", "roughness", material.roughness),
            ("Metalness", "metalness", material.metalness),
        ):
            imgui.set_next_item_width(220)
            changed, low, high = number(
                f"material.{name}",
                imgui.drag_float_range2,
                label,
                pair[0],
                pair[1],
                0.005,
                0.0,
                1.0,
                "%.3f",
                None,
                imgui.SliderFlags_.always_clamp,
            )
            if changed:
                changes[name] = (min(low, high), max(low, high))
        imgui.set_next_item_width(220)
        changed, height = number(
            "material.height", imgui.slider_float, "Height", material.height, 0.0, 0.1, "%.4f"
        )
        if changed:
            changes["height"] = height
        imgui.set_next_item_width(140)
        _, self.mode = imgui.combo("Displacement", self.mode, list(PREVIEW_MODES))
        displacement = material.displacement
        imgui.set_next_item_width(220)
        changed, amplitude = number(
            "material.displacement.amplitude",
            imgui.slider_float,
            "Amplitude",
            displacement.amplitude,
            -AMPLITUDE_LIMIT,
            AMPLITUDE_LIMIT,
            "%.4f",
        )
        if changed:
            changes["displacement"] = {"amplitude": amplitude, "midlevel": displacement.midlevel}
        imgui.set_next_item_width(220)
        changed, midlevel = number(
            "material.displacement.midlevel",
            imgui.slider_float,
            "Midlevel",
            displacement.midlevel,
            -3.0,
            3.0,
            "%.3f",
        )
        if changed:
            amplitude = changes.get("displacement", {}).get("amplitude", displacement.amplitude)
            changes["displacement"] = {"amplitude": amplitude, "midlevel": midlevel}
        for label, name, value in (
            ("Scale", "scale", material.scale),
            ("UV scale", "uv_scale", material.uv_scale),
        ):
            imgui.set_next_item_width(220)
            changed, value = number(
                f"material.{name}",
                imgui.slider_float,
                label,
                value,
                0.05,
                20.0,
                "%.3f",
                imgui.SliderFlags_.logarithmic,
            )
            if changed and value > 0:
                changes[name] = value
        if not changes:
            return None
        try:
            edited = material_edit(spec, **changes)
        except SpecError as error:
            self.error = str(error)
            return None
        self.error = None
        return None if edited == spec else edited

    def _preview(self, spec: NoiseSpec, mesh: Mesh) -> None:
        from imgui_bundle import imgui

        views = preview_views(PREVIEW_MODES[self.mode], spec.material.mapping, self.compare)
        # image labels: the mapping (bump, as before), else "method:mapping"
        mappings = [
            mapping if method == "bump" else f"{method}:{mapping}" for mapping, method in views
        ]
        spacing = imgui.get_style().item_spacing.x
        available = imgui.get_content_region_avail()
        caption_height = imgui.get_text_line_height_with_spacing()
        side = max(
            64.0,
            min(available.x / len(mappings) - spacing, available.y - caption_height - 4.0),
        )
        left = imgui.get_cursor_pos_x()
        for position, (mapping, method) in enumerate(views):  # which image is which
            if position:
                imgui.same_line(left + position * (side + spacing))
            imgui.text(view_caption(mapping, method))
        origin = imgui.get_cursor_pos()
        for position, mapping in enumerate(mappings):
            if position:
                imgui.same_line()
            texture = self._textures.get(mapping)
            if texture is None:
                imgui.dummy(imgui.ImVec2(side, side))
            else:
                imgui.image(imgui.ImTextureRef(texture.glo), imgui.ImVec2(side, side))
        imgui.set_cursor_pos(origin)
        width = side * len(mappings) + spacing * (len(mappings) - 1)
        imgui.invisible_button("##orbit", imgui.ImVec2(width, side))
        io = imgui.get_io()
        dragging = imgui.is_item_active()
        if dragging:
            self.camera = drag_camera(self.camera, (io.mouse_delta.x, io.mouse_delta.y))
        if imgui.is_item_hovered() and io.mouse_wheel != 0.0:
            self.camera = wheel_camera(self.camera, io.mouse_wheel)
        if imgui.is_item_hovered() and not dragging:
            imgui.set_tooltip("drag to orbit, wheel to zoom")
        self._render_next(spec, mesh, mappings, dragging)

    def _render_next(self, spec: NoiseSpec, mesh: Mesh, mappings: list[str], busy: bool) -> None:
        if self._renderer is None or self._ctx is None:
            return
        key = (spec, id(mesh), self.camera)
        job = self.queue.next(key, mappings, busy)
        self.up_to_date = job is None
        if job is None:
            return
        label, size = job
        method, mapping = label.split(":", 1) if ":" in label else ("bump", label)
        try:
            # drafts (shown enlarged while the view moves) are point-sampled, for speed; the
            # full-size image is filtered with each pixel's footprint
            filtered = size >= self.queue.full
            image = self._renderer.render(
                spec, mesh, mapping, size, self.camera, filtered, method=method
            )
        except Exception as error:  # a driver or shader failure: show it, keep the app alive
            self.render_failures += 1
            self.error = f"material preview failed ({type(error).__name__}: {error})"
            self.queue.done(label, key, self.queue.full)
            return
        rgba = np.concatenate([image, np.full((*image.shape[:2], 1), 255, np.uint8)], axis=2)
        texture = self._textures.get(label)
        if texture is None or texture.size != (size, size):
            if texture is not None:
                texture.release()
            texture = self._ctx.texture((size, size), 4, rgba.tobytes())
            texture.filter = (self._ctx.LINEAR, self._ctx.LINEAR)
            self._textures[label] = texture
        else:
            texture.write(rgba.tobytes())
        self.queue.done(label, key, size)


def _hex(rgb: Sequence[float]) -> str:
    r, g, b = (round(min(1.0, max(0.0, float(c))) * 255) for c in rgb[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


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
