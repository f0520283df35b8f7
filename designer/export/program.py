"""The program every target shares: the library and export templates, flattened and baked.

1. :func:`designer.gpu.shaderlib.flatten` inlines the includes, each file once, without
   include guards or ``#line`` markers.
2. Portability: backslash-continued macro lines are joined (GLSL 3.30 has no line
   continuation) and ``precise`` (GLSL 4.00 / ES 3.20) becomes ``GN_PRECISE``.
3. :func:`designer.export.uniforms.uniforms_to_constants` bakes every uniform and uniform
   block with :func:`~designer.export.uniforms.uniform_values`.
4. ``program.glsl.j2`` adds the definition of ``GN_PRECISE`` and only the ``#define`` lines
   the text uses, with the renderer's compile-time switches for the spec.

Fields across the plane (spec version 4, ``lib/fields.glsl``): the ``GnFields`` block is
baked like the others, so procedural fields (constant, linear, radial, vortex) are code
reading constants. Image fields stay one texture input, the field atlas ``u_field_atlas``
(``lib/field_images.glsl``, :mod:`designer.export.maps`), with ``GN_FIELD_ATLAS_WIDTH`` its
texels per row (:func:`~designer.export.maps.field_texture_width`); a design without image
fields leaves that file out and defines ``GN_PROCEDURAL_FIELDS``: no sampler is declared.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from ..gpu.blocks import program_switches
from ..gpu.shaderlib import DefineValue, flatten, library_defines, read_shader
from .maps import FIELD_TEXTURE_INPUT, field_texture_width
from .templates import render
from .uniforms import LINE_COMMENT, in_code, uniform_values, uniforms_to_constants

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = [
    "ANIMATED_TEMPLATES",
    "GRADIENT_TEMPLATES",
    "NOISE_TEMPLATES",
    "animation_defines",
    "program",
]

NOISE_TEMPLATES = {
    "2d": "export/noise2d.glsl",
    "solid": "export/noise_solid.glsl",
    "surface": "export/noise_surface.glsl",
}
"""The GLSL template (``shaders/export``) of the public noise functions per spec dimension."""

ANIMATED_TEMPLATES = {
    "2d": "export/animated2d.glsl",
    "solid": "export/animated_solid.glsl",
    "surface": "export/animated_surface.glsl",
}
"""The time forms of the public functions (``gn_noise(..., float t)``) of an animated spec,
included right after its :data:`NOISE_TEMPLATES` file (``export/animation.glsl`` first)."""

GRADIENT_TEMPLATES = {
    "2d": "export/gradient2d.glsl",
    "solid": "export/gradient_solid.glsl",
    "surface": "export/gradient_surface.glsl",
}
"""``gn_noise_gradient`` per spec dimension (with its time forms for an animated spec), for a
program compiled with ``GN_GRADIENT``; listed after the :data:`NOISE_TEMPLATES` file."""

_ROOT = "<export>"  # name of the in-memory root file that includes the templates
_DEFINE_USE = re.compile(r"\b(GN_[A-Z0-9_]+)\b")


def _portable(text: str) -> str:
    """Join continued lines and spell ``precise`` as ``GN_PRECISE`` (see the module notes)."""
    text = re.sub(r"[ \t]*\\\n[ \t]*", " ", text)
    return in_code(r"\bprecise\b", "GN_PRECISE", text)


def _used_defines(defines: Mapping[str, DefineValue], body: str) -> list[tuple[str, DefineValue]]:
    """The defines that ``body`` refers to (in the given order)."""
    used = set(_DEFINE_USE.findall(LINE_COMMENT.sub("", body)))
    return [(name, value) for name, value in defines.items() if name in used]


def animation_defines(params: NoiseParams) -> dict[str, None]:
    """The switches of an animated export (spec version 4, ``animation``).

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    defines : dict
        Empty for a still spec; else ``GN_EXPORT_TIMED`` (the time forms exist, the views
        call them), with ``GN_ANIMATED`` (and ``GN_ANIM_LOOP``) when the phase moves, and
        ``GN_ANIM_LOOP_DRIFT`` when a loop drifts (the drift then moves by ``t mod T``).
    """
    motion = params.motion
    if motion is None:
        return {}
    defines: dict[str, None] = {"GN_EXPORT_TIMED": None}
    if motion.phase_speed != 0.0:
        defines["GN_ANIMATED"] = None
        if motion.loop is not None:
            defines["GN_ANIM_LOOP"] = None
    if motion.loop is not None and motion.drift != (0.0, 0.0):
        defines["GN_ANIM_LOOP_DRIFT"] = None
    return defines


def _with_animation(params: NoiseParams, files: Sequence[str]) -> list[str]:
    """``files`` with an animated spec's time forms after its noise template."""
    if params.motion is None:
        return list(files)
    listed = ["export/animation.glsl"]
    for name in files:
        listed.append(name)
        for dimension, template in NOISE_TEMPLATES.items():
            if name == template:
                listed.append(ANIMATED_TEMPLATES[dimension])
    return listed


def program(
    spec: NoiseSpec,
    params: NoiseParams,
    files: Sequence[str],
    keep: frozenset[str] = frozenset(),
    switches: Mapping[str, DefineValue] | None = None,
) -> str:
    """Flatten ``files`` (included in this order) and bake them: defines + body, no header.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.
    files : sequence of str
        Shader files (root-relative), e.g. ``["export/noise2d.glsl", "export/view.glsl"]``.
    keep : frozenset of str
        Uniforms to leave as uniforms (the WebGL page's view); the field atlas
        (:data:`~designer.export.maps.FIELD_TEXTURE_INPUT`) is always kept when the spec has
        image fields.
    switches : mapping of str to define value, optional
        More compile-time switches, e.g. ``{"GN_GRADIENT": None}``: the library sums the
        value and its gradient and the noise templates define ``gn_noise_gradient``.

    Returns
    -------
    text : str
        The program, ending with a line end.

    Raises
    ------
    ValueError
        If a uniform has no value (:func:`~designer.export.uniforms.uniforms_to_constants`).
    """
    root = "\n".join(f'#include "{name}"' for name in _with_animation(params, files)) + "\n"
    atlas_width = field_texture_width(params)

    def read(name: str) -> str:
        if name == _ROOT:
            return root
        if name == "lib/fields.glsl" and params.variation is None:
            return ""  # no field varies across the plane
        if name == "lib/field_images.glsl" and atlas_width == 0:
            return ""  # no image field: no texture input (GN_PROCEDURAL_FIELDS)
        return read_shader(name)

    field_switches: dict[str, DefineValue] = {}
    if params.variation is not None:
        if atlas_width > 0:
            field_switches["GN_FIELD_ATLAS_WIDTH"] = atlas_width
            keep = keep | {FIELD_TEXTURE_INPUT}
        else:
            field_switches["GN_PROCEDURAL_FIELDS"] = None

    body = _portable(flatten(_ROOT, read=read))
    body = uniforms_to_constants(body, uniform_values(spec, params), keep)
    body = re.sub(r"\n{3,}", "\n\n", body).strip("\n")
    defines = {
        **library_defines(),
        **program_switches(params),
        **animation_defines(params),
        **field_switches,
        **(switches or {}),
    }
    return render(
        "program.glsl.j2",
        defines=_used_defines(defines, body),
        body=body,
        kept=sorted(name for name in keep if re.search(rf"\buniform\s+\w+\s+{name}\b", body)),
        field_texture=FIELD_TEXTURE_INPUT if atlas_width > 0 else None,
    )
