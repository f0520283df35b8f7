"""The ``shadertoy`` target: a ShaderToy image pass (GLSL ES 3.00 ``mainImage``).

The colormapped noise over the spec's view window, fitted to ``iResolution``
(``shaders/export/view.glsl``, ``shaders/export/shadertoy.glsl``); the view centre is split
into cell and fraction on the CPU and baked. Header: ``shaders/export/shadertoy.glsl.j2``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .header import header_context
from .program import NOISE_TEMPLATES, program
from .templates import render

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["export_shadertoy"]


def export_shadertoy(spec: NoiseSpec, params: NoiseParams) -> str:
    """The ``shadertoy`` target's text.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.

    Returns
    -------
    str
    """
    files = [NOISE_TEMPLATES[spec.dimension], "export/view.glsl", "export/shadertoy.glsl"]
    return render(
        "shadertoy.glsl.j2", **header_context(spec, params), program=program(spec, params, files)
    )
