"""What the targets' header templates share: the spec as JSON and the template context."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

from .maps import FIELD_TEXTURE_INPUT, field_texture, field_texture_name, image_field_paths
from .templates import software
from .uniforms import cell_sides

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import FieldSpec, NoiseSpec

__all__ = ["fields_context", "header_context", "spec_json"]


def spec_json(spec: NoiseSpec, indent: int | None = 2) -> str:
    """The spec as gabor-noise-spec JSON (UTF-8 text, no NaN).

    Parameters
    ----------
    spec : NoiseSpec
    indent : int or None
        JSON indentation; None: one line.

    Returns
    -------
    str
    """
    from ..spec import spec_to_dict

    return json.dumps(spec_to_dict(spec), indent=indent, ensure_ascii=False, allow_nan=False)


def _field_line(path: str, field: FieldSpec) -> str:
    """One field for the header: ``"regions[0].mask: image maps/mask.png (clamp)"``."""
    if field.image is not None:
        return f"{path}: image {field.image} ({field.image_wrap})"
    return f"{path}: {field.kind}"


def fields_context(spec: NoiseSpec, params: NoiseParams) -> dict[str, object]:
    """What the headers say about fields that vary across the plane (spec version 4).

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams

    Returns
    -------
    dict
        ``fields``: one line per field that is not a constant (path, kind; an image's file
        and wrap), empty when nothing varies; ``field_texture``: None without image fields,
        else a dict with the atlas file's ``name``
        (:func:`~designer.export.maps.field_texture_name`), its ``width`` and ``height`` in
        texels, the ``uniform`` it binds to and the image fields' ``paths``.
    """
    fields = spec.fields if getattr(spec, "has_variation", False) else []
    lines = [_field_line(path, field) for path, field in fields if field.constant is None]
    texture: dict[str, object] | None = None
    atlas = field_texture(params) if lines else None
    if atlas is not None:
        texture = {
            "name": field_texture_name(spec),
            "width": int(atlas.shape[1]),
            "height": int(atlas.shape[0]),
            "uniform": FIELD_TEXTURE_INPUT,
            "paths": image_field_paths(spec),
        }
    return {"fields": lines, "field_texture": texture}


def header_context(spec: NoiseSpec, params: NoiseParams) -> dict[str, object]:
    """What every header template reads: the spec, its parameters, the software, the
    description's lines, the cell sides (``parameters.j2``) and the fields
    (:func:`fields_context`).

    Parameters
    ----------
    spec : NoiseSpec
    params : NoiseParams

    Returns
    -------
    dict
    """
    return {
        "spec": spec,
        "params": params,
        "software": software(),
        "description": spec.description.splitlines() if spec.description else [],
        "cell_sides": cell_sides(params),
        **fields_context(spec, params),
    }
