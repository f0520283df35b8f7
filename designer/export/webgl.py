"""The ``webgl`` target: one standalone HTML page drawing the noise live with WebGL2.

``shaders/export/webgl.html`` with the spec and the page's configuration embedded as JSON:
the fragment stage (``shaders/export/webgl.glsl`` on the library, baked except the view
uniforms the page's script sets for pan and zoom) and the vertex stage
(``lib/fullscreen.glsl``), both GLSL ES 3.00 (``shaders/export/webgl_stage.glsl.j2``).

A design with image fields (spec version 4) embeds its field atlas
(:func:`designer.export.maps.field_texture`) in the page as base64 of its little-endian
float32 texels (``script#gn-fields``); the script uploads it as an RG32F texture, nearest, and
binds it to ``u_field_atlas``, which the shader reads texel by texel (so the page matches
:func:`designer.evaluate` whatever the browser's filtering). Procedural fields are code.
"""

from __future__ import annotations

import base64
import html
import json
from typing import TYPE_CHECKING

import numpy as np

from ..gpu.shaderlib import flatten
from .header import spec_json
from .maps import FIELD_TEXTURE_INPUT, field_texture
from .program import NOISE_TEMPLATES, program
from .templates import render, software
from .uniforms import cell_sides

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = ["VIEW_UNIFORMS", "export_webgl"]

VIEW_UNIFORMS = frozenset(
    {"u_view_center_cell", "u_view_center_frac", "u_resolution", "u_cells_per_pixel"}
)
"""The uniforms the page keeps (its script sets them); every other one is baked."""


def _kept_uniforms(params: NoiseParams) -> frozenset[str]:
    """:data:`VIEW_UNIFORMS`, and for an animated spec ``u_time`` (the play/pause clock)."""
    return VIEW_UNIFORMS | {"u_time"} if params.motion is not None else VIEW_UNIFORMS


def _script_json(value: object) -> str:
    """JSON safe inside an HTML ``<script>`` element (no ``</``, no ``<!--``)."""
    text = json.dumps(value, ensure_ascii=False, allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def export_webgl(spec: NoiseSpec, params: NoiseParams) -> str:
    """The ``webgl`` target's text (an HTML page).

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams
        ``noise_params(spec)``.

    Returns
    -------
    str
    """
    files = [NOISE_TEMPLATES[spec.dimension], "export/view.glsl", "export/webgl.glsl"]
    fragment = render(
        "webgl_stage.glsl.j2",
        stage="fragment",
        body=program(spec, params, files, _kept_uniforms(params)),
    )
    vertex = render("webgl_stage.glsl.j2", stage="vertex", body=flatten("lib/fullscreen.glsl"))
    atlas = field_texture(params)
    atlas_base64 = ""
    atlas_config = None
    if atlas is not None:
        atlas_bytes = np.ascontiguousarray(atlas, dtype="<f4").tobytes()
        atlas_base64 = base64.b64encode(atlas_bytes).decode("ascii")
        atlas_config = {
            "width": int(atlas.shape[1]),
            "height": int(atlas.shape[0]),
            "uniform": FIELD_TEXTURE_INPUT,
        }
    config = {
        "name": spec.name,
        "window": [float(v) for v in spec.view.window],
        "cellSize": float(params.cell_size),
        "cellSides": [float(side) for side in cell_sides(params)],
        "period": None if params.period is None else [float(v) for v in params.period],
        "periodCells": None if params.period_cells is None else list(params.period_cells),
        "animated": params.motion is not None,
        "loop": None if params.motion is None else params.motion.loop,
        "fieldAtlas": atlas_config,
        "vertex": vertex,
        "fragment": fragment,
    }
    title = f"{spec.name} — Gabor noise"
    return render(
        "webgl.html",
        NAME_COMMENT=html.escape(spec.name).replace("--", "- -"),
        SOFTWARE=html.escape(software()),
        TITLE=html.escape(title),
        SPEC_JSON=_script_json(json.loads(spec_json(spec))),
        CONFIG_JSON=_script_json(config),
        FIELDS_BASE64=atlas_base64,
    )
