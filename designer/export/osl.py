"""The ``osl`` target: one Open Shading Language source (Blender Cycles, RenderMan, Arnold)
with the shader ``gabor_designer``, the noise emitted from its one description
(:mod:`designer.export.ir`) inside ``shaders/export/osl.osl.j2``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..baking import file_stem
from .shading import shading_context
from .templates import render

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["SHADER_MARKER", "export_osl"]

SHADER_MARKER = "// ---- The shader\n"
"""The line before the ``shader gabor_designer`` block (everything above it is functions)."""


def export_osl(spec: NoiseSpec, params: NoiseParams) -> str:
    """The ``osl`` target's text.

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.

    Returns
    -------
    str
    """
    return render("osl.osl.j2", **shading_context(spec, params, "osl"), stem=file_stem(spec.name))
