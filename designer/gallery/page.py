"""The gallery's web page, rendered from ``designer/templates/gallery.html.j2``."""

from __future__ import annotations

import functools
import urllib.parse
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .plan import CONTACT_SHEET, MAPS_FOLDER, RELIABLE_SIZE, RENDERER_ID, gallery_maps, is_animated

if TYPE_CHECKING:
    import jinja2

    from ..spec import NoiseSpec
    from .results import PresetResult

TEMPLATE = "gallery.html.j2"
"""The page template, in the package ``designer.templates``."""

_DISPLAY_WIDTH = 192
"""Width of a card's noise image on the page (the longer side when the render is tall)."""


def _href(*parts: str) -> str:
    return "/".join(urllib.parse.quote(part) for part in parts)


def _number(value: float) -> str:
    return f"{value:g}"


def _range(values: Sequence[float], unit: str = "") -> str:
    lo, hi = values
    text = _number(lo) if lo == hi else f"{_number(lo)}–{_number(hi)}"
    return f"{text}{unit}"


def regions_summary(spec: NoiseSpec) -> list[str]:
    """One line per region: frequency band, orientations (and elevations), share of impulses.

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    list of str
        e.g. ``"F 24–32 cycles/unit, θ 0–360°, 100 %"``.
    """
    lines = []
    for region, probability in zip(spec.regions, spec.region_probabilities, strict=True):
        parts = [
            f"F {_range(region.frequency)} cycles/unit",
            f"θ {_range(region.orientation, '°')}",
        ]
        if spec.dims == 3:
            parts.append(f"φ {_range(region.elevation, '°')}")
        parts.append(f"{100.0 * probability:.3g} %")
        lines.append(", ".join(parts))
    return lines


@dataclass(frozen=True)
class _Card:
    """What the template shows of one rendered preset (plain text; the template escapes)."""

    name: str
    title: str
    description: str
    rows: tuple[tuple[str, tuple[str, ...]], ...]
    fidelity: float
    matches: bool
    width: int
    height: int
    display_width: int
    display_height: int
    png: str
    spectrum: str
    json: str
    exr: str
    material: str | None
    mapping: str
    period: str | None = None
    """``"P_x × P_y"`` of a periodic preset (its image is then shown tiled 2 x 2), else None."""
    baked: tuple[tuple[str, str], ...] = ()
    """(label, link) of a periodic preset's baked glTF and maps."""
    phasor: bool = False
    """A phasor output: the images show its profile, the fidelity is that of ``Re Z``."""
    loop: str | None = None
    """Link of an animated preset's short loop (MP4), shown beside the still; else None."""
    motion: str | None = None
    """The animation in words (phase speed, drift, loop), or None."""
    varied: bool = False
    """The design varies across the plane (version 4 fields): the fidelity is of the whole
    render against the design without variation, which no varied preset follows."""
    maps: tuple[tuple[str, str], ...] = ()
    """(field path, link) of each image map, copied beside the preset's files."""
    local: tuple[str, ...] | None = None
    """A varied preset's local check, one line per calm window (``[x0, y0, x1, y1]: score``);
    the card's fidelity is then the worst window's. None: no local check."""
    boxes: tuple[tuple[str, str, str, str], ...] = ()
    """CSS ``left, top, width, height`` (percent of the noise image) of each local window,
    drawn over the image (not on a periodic preset's 2 x 2 tiles)."""


def _card(preset: PresetResult) -> _Card:
    spec = preset.spec
    assert spec is not None and preset.fidelity is not None
    name = preset.name
    kernel = spec.kernel
    x0, y0, x1, y1 = spec.view.window
    rows: list[tuple[str, tuple[str, ...]]] = [
        ("dimension", (spec.dimension,)),
        ("bandwidth", (f"a = {_number(kernel.bandwidth)} per unit",)),
        ("impulses per kernel", (_number(kernel.impulses_per_kernel),)),
        ("truncation", (_number(kernel.truncation),)),
        ("seed", (str(spec.seed),)),
        ("window", (f"[{_number(x0)}, {_number(y0)}, {_number(x1)}, {_number(y1)}]",)),
        (f"regions ({len(spec.regions)})", tuple(regions_summary(spec))),
    ]
    if spec.dims == 3:
        rows.insert(5, ("slice", (f"z = {_number(spec.view.z)}",)))
    if spec.output.phasor:
        rows.insert(1, ("output", (f"phasor, {spec.output.profile} profile of arg Z",)))
    if spec.has_variation:
        rows.append(("variation", tuple(_field_lines(spec))))
    if preset.width >= preset.height:
        display_w = _DISPLAY_WIDTH
    else:
        display_w = round(_DISPLAY_WIDTH * preset.width / preset.height)
    display_h = round(display_w * preset.height / max(preset.width, 1))
    periodic = spec.view.periodic
    period: str | None = None
    baked: tuple[tuple[str, str], ...] = ()
    if periodic:
        from ..baking import bake_file_names, file_stem

        files = bake_file_names(file_stem(name))
        period = f"{_number(spec.view.period[0])} × {_number(spec.view.period[1])}"
        maps = ["height", "albedo", "normal", "roughness", "metalness"]
        baked = (
            ("glTF", _href(name, "bake", files["gltf"])),
            *((files[kind].split("_")[-1], _href(name, "bake", files[kind])) for kind in maps),
        )
    shown = name + ("-tiled.png" if periodic else ".png")
    return _Card(
        name=name,
        title=spec.name,
        description=spec.description,
        rows=tuple(rows),
        fidelity=preset.fidelity,
        matches=preset.matches,
        phasor=spec.output.phasor,
        width=preset.width,
        height=preset.height,
        display_width=display_w,
        display_height=display_h,
        png=_href(name, shown),
        spectrum=_href(name, name + "-spectrum.png"),
        json=_href(name, name + ".json"),
        exr=_href(name, name + ".exr"),
        material=_href(name, name + "-material.png") if spec.dims == 3 else None,
        mapping=spec.material.mapping,
        period=period,
        baked=baked,
        loop=_href(name, name + "-loop.mp4") if is_animated(spec) else None,
        motion=_motion_text(spec) if is_animated(spec) else None,
        varied=spec.has_variation,
        maps=tuple((where, _href(name, MAPS_FOLDER, file)) for where, file in gallery_maps(spec)),
        local=_local_lines(preset),
        boxes=() if periodic else _local_boxes(preset),
    )


def _local_boxes(preset: PresetResult) -> tuple[tuple[str, str, str, str], ...]:
    """Each local window as CSS percentages of the view (row 0 at the top, y up)."""
    if preset.local is None or preset.spec is None:
        return ()
    x0, y0, x1, y1 = preset.spec.view.window
    boxes = []
    for wx0, wy0, wx1, wy1 in preset.local.windows:
        boxes.append(
            (
                f"{100 * (wx0 - x0) / (x1 - x0):.2f}%",
                f"{100 * (y1 - wy1) / (y1 - y0):.2f}%",
                f"{100 * (wx1 - wx0) / (x1 - x0):.2f}%",
                f"{100 * (wy1 - wy0) / (y1 - y0):.2f}%",
            )
        )
    return tuple(boxes)


def _local_lines(preset: PresetResult) -> tuple[str, ...] | None:
    """``[x0, y0, x1, y1]: 0.071`` for each window of a preset's local check, or None."""
    if preset.local is None:
        return None
    return tuple(
        f"[{', '.join(_number(value) for value in window)}]: {score:.3f}"
        for window, score in zip(preset.local.windows, preset.local.scores, strict=True)
    )


def _field_lines(spec: NoiseSpec) -> list[str]:
    """One line per field of a varied design: where, and its kind (an image: its file)."""
    lines = []
    for where, found in spec.fields:
        kind = found.kind
        if kind == "image":
            lines.append(f"{where}: image map {found.image}")
        else:
            lines.append(f"{where}: {kind}")
    return lines


def _motion_text(spec: NoiseSpec) -> str:
    """``phase speed 0.5 cycles/s, drift [0.25, 0], loop 8 s`` of an animated spec."""
    animation = spec.animation
    parts = [f"phase speed {_number(animation.phase_speed)} cycles/s"]
    if animation.drift != (0.0, 0.0):
        drift = ", ".join(_number(value) for value in animation.drift)
        parts.append(f"drift [{drift}] units/s")
    if animation.loop is not None:
        parts.append(f"loop {_number(animation.loop)} s")
    return ", ".join(parts)


@functools.cache
def environment() -> jinja2.Environment:
    """The Jinja2 environment of the tool's page templates (autoescaping, strict undefined).

    Returns
    -------
    jinja2.Environment
        Loads from the package ``designer.templates``; has the filter ``href`` (URL-quote
        the ``/``-separated parts of a relative link).
    """
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("designer", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.filters["href"] = lambda path: _href(*str(path).split("/"))
    return env


def render_index(presets: Sequence[PresetResult], size: int, has_sheet: bool, backend: str) -> str:
    """The gallery's web page: static HTML with inline CSS and relative links only.

    Parameters
    ----------
    presets : sequence of PresetResult
        All presets in order; failed ones are listed with their errors.
    size : int
        Render size, pixels.
    has_sheet : bool
        Whether to show ``contact-sheet.png``.
    backend : str
        Backend named on the page.

    Returns
    -------
    str
        The HTML document.
    """
    from ..spectrum import FIDELITY_THRESHOLD, LOCAL_POINTS

    good = [preset for preset in presets if preset.ok]
    bad = [preset for preset in presets if not preset.ok]
    return (
        environment()
        .get_template(TEMPLATE)
        .render(
            renderer_id=RENDERER_ID,
            good=good,
            bad=bad,
            cards=[_card(preset) for preset in good],
            matching=sum(1 for preset in good if preset.matches),
            size=size,
            reliable_size=RELIABLE_SIZE,
            has_sheet=has_sheet,
            contact_sheet=CONTACT_SHEET,
            backend=backend,
            threshold=f"{FIDELITY_THRESHOLD:g}",
            local_points=LOCAL_POINTS,
        )
    )
