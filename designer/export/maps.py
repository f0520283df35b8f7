"""Field maps of exported shaders: a design's image fields as one texture input.

Contract: "More export targets" (image fields are declared as texture inputs of the exported
code and written beside it; procedural fields become code). Every target that reads fields does
it the way the renderer does (``shaders/lib/fields.glsl``): all image fields of a spec live in
one two-channel float texture, the *field atlas*, each image's texels row-major from its offset
(rotation images as ``(cos 2 phi, sin 2 phi)``, the others as ``(value, 0)``; the values
:func:`designer.gpu.blocks.field_atlas` uploads), read texel by texel and interpolated in the
shader (bilinear between pixel centres, clamp or repeat), so an export matches
:func:`designer.evaluate` to float32 rounding, whatever the host's texture filtering does.

A target says how it carries the atlas (:attr:`designer.export.ExportTarget.fields`):

``"none"``
    Refuses fields that vary across the plane (one line naming the field).
``"procedural"``
    Procedural fields only (constant, linear, radial, vortex) become code; an image field is
    refused (a ShaderToy pass cannot load a file).
``"embedded"``
    The atlas travels inside the exported file (the WebGL page).
``"texture"``
    The atlas is written beside the exported file as ``<stem>_fields.exr``
    (:func:`field_texture_name`; float32 channels ``R`` and ``G``, lossless), and the code
    declares it as a texture input named :data:`FIELD_TEXTURE_INPUT`.

Public names
------------
FIELD_TEXTURE_INPUT, FIELD_KINDS
field_texture, field_texture_name, field_texture_width, image_field_paths, write_field_texture
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..baking import file_stem
from ..gpu.blocks import FIELD_ATLAS_WIDTH, field_atlas, field_images

if TYPE_CHECKING:
    from ..params import NoiseParams
    from ..spec import NoiseSpec

__all__ = [
    "FIELD_KINDS",
    "FIELD_TEXTURE_INPUT",
    "field_texture",
    "field_texture_name",
    "field_texture_width",
    "image_field_paths",
    "write_field_texture",
]

FIELD_TEXTURE_INPUT = "u_field_atlas"
"""The texture input's name in exported code (the renderer's ``lib/fields.glsl`` uniform)."""

FIELD_KINDS: tuple[str, ...] = ("none", "procedural", "embedded", "texture")
"""How a target carries a design's fields (module docstring)."""


def image_field_paths(spec: NoiseSpec) -> list[str]:
    """The spec paths of the image fields that vary (``"variation.rotation"``, ...).

    Parameters
    ----------
    spec : NoiseSpec

    Returns
    -------
    list of str
        In the atlas's order (rotation, frequency scale, then the masks by region); empty when
        the spec has no image field.
    """
    if not getattr(spec, "has_variation", False):
        return []
    return [path for path, field in spec.fields if field.kind == "image"]


def field_texture_name(spec: NoiseSpec) -> str:
    """The file name of a spec's field atlas beside its export: ``<stem>_fields.exr``.

    Parameters
    ----------
    spec : NoiseSpec
        Its ``name`` gives the stem (:func:`designer.baking.file_stem`).

    Returns
    -------
    str
        A bare file name; the exported code names it in its header.
    """
    return file_stem(spec.name) + "_fields.exr"


def field_texture(params: NoiseParams) -> NDArray[np.float32] | None:
    """The field atlas an export reads, trimmed to the texels it holds.

    Parameters
    ----------
    params : NoiseParams
        ``noise_params(spec)``.

    Returns
    -------
    atlas : ndarray of float32, shape (rows, width, 2), or None
        ``width`` is :func:`field_texture_width`; the texels are those of
        :func:`designer.gpu.blocks.field_atlas` at the same linear offsets (so the offsets of
        :func:`designer.gpu.blocks.fields_members` hold). None when no field is an image.
    """
    width = field_texture_width(params)
    if width == 0:
        return None
    flat = field_atlas(params).reshape(-1, 2)
    total = _atlas_texels(params)
    rows = -(-total // width)
    atlas = np.zeros((rows * width, 2), dtype=np.float32)
    atlas[:total] = flat[:total]
    return atlas.reshape(rows, width, 2)


def _atlas_texels(params: NoiseParams) -> int:
    return sum(int(pixels.shape[0] * pixels.shape[1]) for _, pixels in field_images(params))


def field_texture_width(params: NoiseParams) -> int:
    """Texels per row of an export's field atlas (``GN_FIELD_ATLAS_WIDTH`` in its code).

    Parameters
    ----------
    params : NoiseParams

    Returns
    -------
    int
        ``min(FIELD_ATLAS_WIDTH, texels)`` (a small map is one row), 0 without image fields.
    """
    return min(FIELD_ATLAS_WIDTH, _atlas_texels(params))


def write_field_texture(
    path: str | os.PathLike[str], atlas: NDArray[np.float32], spec: NoiseSpec
) -> None:
    """Write a field atlas as a float32 EXR (channels ``R``, ``G``), atomically.

    Parameters
    ----------
    path : str or path-like
        ``.exr``; its directory must exist.
    atlas : ndarray of float32, shape (rows, width, 2)
        From :func:`field_texture`.
    spec : NoiseSpec
        Embedded as the file's metadata, as every EXR the tool writes.

    Raises
    ------
    designer.imageio.ImageIOError
        If the file cannot be written; ``path`` is then unchanged.
    """
    from ..imageio import write_images

    write_images([path], atlas, spec, channels=("R", "G"))
