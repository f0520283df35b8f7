"""Texture-set bake: height, albedo, roughness, metalness and normal maps plus a glTF 2.0 plane
(CONTRACT.md, "Texture-set bake").

:func:`bake` renders the noise over ``view.window`` (periodic by default, so every map tiles)
and derives the maps from it with the material's ramps (docs/spec-reference.md, "The
``material`` section"), with ``t = clamp(0.5 + n / 6, 0, 1)`` (a phasor output,
``spec.output.mode == "phasor"``: its value ``v = profile(arg Z)`` in [-1, 1] in place of
``n``, ``t = 0.5 + 0.5 v``):

==========================  ==================================================================
``NAME_height.exr``         float32 ``n`` itself (one channel ``Y``), the spec embedded
``NAME_albedo.png``         8-bit sRGB: ``colormap(t)``, or the material's fixed albedo colour
``NAME_roughness.png``      8-bit linear grey: ``r_min + (r_max - r_min) t``
``NAME_metalness.png``      8-bit linear grey: ``m_min + (m_max - m_min) t``
``NAME_orm.png``            8-bit linear RGB for glTF: R = 1 (no occlusion), G = roughness,
                            B = metalness (glTF packs them in one ``metallicRoughnessTexture``)
``NAME_normal.png``         8-bit tangent-space normal, ``0.5 + 0.5 n``; OpenGL (+Y up) by
                            default, DirectX (``normal="directx"``) flips G
``NAME_normal_opengl.png``  only with ``normal="directx"``: the OpenGL map the glTF needs
``NAME.gltf``               glTF 2.0: a plane with a PBR metallic-roughness material
``NAME.json``               the effective spec (``view.periodic`` as baked)
``NAME_displaced.gltf``     only with ``displace``: the plane subdivided and displaced by
                            ``material.displacement`` (see below), with the same maps
==========================  ==================================================================

Scale (the material preview's object space): one object unit is
``k = material.scale * (x1 - x0) / 2`` noise units, so the plane is ``(x1 - x0) / k`` by
``(y1 - y0) / k`` object units (2 x 2 * aspect for the default scale) and the surface height
is ``material.height * t`` object units. The normal is that of the height field
``h(X, Y) = material.height * t`` over the plane: ``normalise(-dh/dX, -dh/dY, 1)`` with X to
the right of the image and Y up it, the derivatives the central differences of the texels
(spacing ``plane / pixels``), wrapping across the edges of a tileable bake (``np.roll``: exact
for a periodic tile) and one-sided at the edges of a non-tileable one.

The glTF plane lies in the XZ plane (glTF is Y up) with normal +Y, centred at the origin,
TEXCOORD_0 ``(0, 0)`` at the image's top-left corner at ``-Z``; tangents ``(1, 0, 0, 1)``.
Core glTF has no displacement, so the height map is not referenced by the glTF (it is there
for engines and DCC tools: Blender's displacement, Godot's heightmap, ...). Samplers repeat for
a tileable bake and clamp otherwise. The vertex buffer is embedded as a data URI; images are
referenced by their relative file names.

With ``displace=N`` the bake also writes ``NAME_displaced.gltf``: the same plane as a grid of
``8 * 2**N`` quads per side whose vertex at texture coordinate ``(u, v)`` (v down the image) is
the noise point ``(x0 + u P_x, y1 - v P_y)`` moved up (+Y) by ``A (n - midlevel)`` object units
(``material.displacement``; ``n`` evaluated by the numpy reference, so the edges of a tileable
bake match exactly and displaced tiles join), with normals recomputed from the displaced faces
and the bake's albedo and ORM maps (no normal map: the geometry carries the relief).

Everything is written to temporary files first and renamed into place only when all maps are
complete, so a failure leaves the directory as it was.
"""

from __future__ import annotations

import base64
import contextlib
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .api import Backend
from .atomic import commit, staged
from .colormap import apply_colormap, quantize, to_display_unit
from .spec import NoiseSpec, relocate_maps, replace, save_spec

__all__ = [
    "BakeResult",
    "BakedMaps",
    "NormalConvention",
    "bake",
    "bake_file_names",
    "bake_maps",
    "file_stem",
    "normal_map",
]

NormalConvention = Literal["opengl", "directx"]
"""Normal-map conventions: ``"opengl"`` (+Y up, what glTF uses) or ``"directx"`` (G flipped)."""

_GL_FLOAT = 5126
_GL_UNSIGNED_SHORT = 5123
_GL_ARRAY_BUFFER = 34962
_GL_ELEMENT_ARRAY_BUFFER = 34963
_GL_LINEAR = 9729
_GL_LINEAR_MIPMAP_LINEAR = 9987
_GL_REPEAT = 10497
_GL_CLAMP_TO_EDGE = 33071


@dataclass(frozen=True)
class BakedMaps:
    """The maps of one bake, in memory (see the module docstring).

    Attributes
    ----------
    spec : NoiseSpec
        The effective spec (``view.periodic`` true for a tileable bake).
    height : ndarray of float32, shape (H, W)
        ``n``.
    albedo : ndarray of float32, shape (H, W, 3)
        sRGB-encoded in [0, 1].
    roughness, metalness : ndarray of float32, shape (H, W)
        Linear, in [0, 1].
    normal : ndarray of float32, shape (H, W, 3)
        Unit tangent-space normals (x right, y up the image, z out), OpenGL convention.
    plane_size : (float, float)
        Plane width and depth, object units.
    tileable : bool
    """

    spec: NoiseSpec
    height: NDArray[np.float32]
    albedo: NDArray[np.float32]
    roughness: NDArray[np.float32]
    metalness: NDArray[np.float32]
    normal: NDArray[np.float32]
    plane_size: tuple[float, float]
    tileable: bool


@dataclass(frozen=True)
class BakeResult:
    """What :func:`bake` wrote.

    Attributes
    ----------
    files : dict of str to Path
        Role (``"height"``, ``"albedo"``, ``"roughness"``, ``"metalness"``, ``"orm"``,
        ``"normal"``, [``"normal_opengl"``,] ``"gltf"``, ``"spec"``) to path.
    maps : BakedMaps
    """

    files: dict[str, Path]
    maps: BakedMaps


def _size_pair(size: int | Sequence[int]) -> tuple[int, int]:
    pair = (size, size) if isinstance(size, int | np.integer) else tuple(size)
    if len(pair) != 2 or not all(
        isinstance(side, int | np.integer) and not isinstance(side, bool) and side >= 2
        for side in pair
    ):
        raise ValueError(f"size: {size!r} is out of range; allowed: integer >= 2 (or W, H)")
    return int(pair[0]), int(pair[1])


def normal_map(
    height: NDArray[np.floating], spacing: tuple[float, float], wrap: bool
) -> NDArray[np.float32]:
    """Tangent-space normals of a height field sampled on an image grid.

    Parameters
    ----------
    height : ndarray of float, shape (H, W)
        Heights, the same length unit as ``spacing``; row 0 is the top of the image.
    spacing : (float, float)
        Texel spacing along x (columns, to the right) and y (rows, up the image).
    wrap : bool
        Central differences wrapping across the edges (a periodic tile); otherwise
        ``numpy.gradient`` (one-sided at the edges).

    Returns
    -------
    normal : ndarray of float32, shape (H, W, 3)
        ``normalise(-dh/dx, -dh/dy, 1)`` with y up the image (OpenGL convention).
    """
    values = np.asarray(height, dtype=np.float64)
    hx, hy = (float(v) for v in spacing)
    if wrap:
        d_dx = (np.roll(values, -1, axis=1) - np.roll(values, 1, axis=1)) / (2.0 * hx)
        # up the image = towards row - 1
        d_dy = (np.roll(values, 1, axis=0) - np.roll(values, -1, axis=0)) / (2.0 * hy)
    else:
        d_rows, d_cols = (np.asarray(d, dtype=np.float64) for d in np.gradient(values))
        d_dx, d_dy = d_cols / hx, -d_rows / hy
    vector = np.stack([-d_dx, -d_dy, np.ones_like(values)], axis=-1)
    vector /= np.linalg.norm(vector, axis=-1, keepdims=True)
    return vector.astype(np.float32)


def bake_maps(
    spec: NoiseSpec,
    size: int | Sequence[int] = 1024,
    *,
    tile: bool = True,
    backend: Backend = "auto",
    antialias: bool = False,
) -> BakedMaps:
    """Render the noise and derive the texture maps (no files written).

    Parameters
    ----------
    spec : NoiseSpec
        Any dimension (solid and surface specs bake the slice / plane ``z = view.z``).
    size : int or (int, int)
        Texture width and height in pixels (``N`` means N x N), each >= 2.
    tile : bool
        Bake periodic over ``view.window`` (the maps tile without a seam); False bakes the
        spec as it is with ``view.periodic`` false.
    backend : {"auto", "gpu", "cpu"}
        Renderer, as in :func:`designer.render`.
    antialias : bool
        Filter the height analytically (:func:`designer.render`'s ``antialias``); normals
        are then the exact differences of the filtered height.

    Returns
    -------
    maps : BakedMaps

    Raises
    ------
    SpecError
        When ``tile`` and the window is too small a period for the kernel.
    """
    from .api import render

    width, height = _size_pair(size)
    view = {**spec.view.model_dump(mode="json"), "periodic": bool(tile)}
    effective = replace(spec, view=view)
    noise = render(effective, width, height, backend=backend, antialias=antialias)
    span = effective.output.display_span
    unit = to_display_unit(noise, span)
    material = effective.material
    fixed = material.albedo_rgb
    if fixed is None:
        albedo = apply_colormap(noise, effective.colormap.resolved_stops(), span)
    else:
        albedo = np.broadcast_to(np.asarray(fixed, dtype=np.float32), (height, width, 3)).copy()
    r_min, r_max = material.roughness
    m_min, m_max = material.metalness
    x0, y0, x1, y1 = effective.view.window
    object_unit = material.scale * (x1 - x0) / 2.0  # noise units per object unit
    plane = ((x1 - x0) / object_unit, (y1 - y0) / object_unit)
    surface = material.height * unit.astype(np.float64)
    normal = normal_map(surface, (plane[0] / width, plane[1] / height), wrap=tile)
    return BakedMaps(
        spec=effective,
        height=noise,
        albedo=albedo.astype(np.float32),
        roughness=(r_min + (r_max - r_min) * unit).astype(np.float32),
        metalness=(m_min + (m_max - m_min) * unit).astype(np.float32),
        normal=normal,
        plane_size=plane,
        tileable=bool(tile),
    )


def _encode_normal(normal: NDArray[np.float32], convention: NormalConvention) -> NDArray[np.uint8]:
    encoded = normal.copy()
    if convention == "directx":
        encoded[..., 1] = -encoded[..., 1]
    return np.clip(np.round((0.5 + 0.5 * encoded) * 255.0), 0, 255).astype(np.uint8)


def _gltf_text(name: str, maps: BakedMaps, images: dict[str, str]) -> str:
    """The glTF 2.0 JSON of the textured plane (buffer embedded as a data URI)."""
    import pygltflib as gltf

    half_x, half_z = maps.plane_size[0] / 2.0, maps.plane_size[1] / 2.0
    corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]  # (u, v), v down the image
    positions = np.array(
        [[(u - 0.5) * 2 * half_x, 0.0, (v - 0.5) * 2 * half_z] for u, v in corners],
        dtype=np.float32,
    )
    normals = np.tile(np.array([0.0, 1.0, 0.0], dtype=np.float32), (4, 1))
    tangents = np.tile(np.array([1.0, 0.0, 0.0, 1.0], dtype=np.float32), (4, 1))
    uvs = np.array(corners, dtype=np.float32)
    indices = np.array([0, 2, 1, 1, 2, 3], dtype=np.uint16)  # counter-clockwise seen from +Y
    blobs = [positions.tobytes(), normals.tobytes(), tangents.tobytes(), uvs.tobytes()]
    index_blob = indices.tobytes() + b"\0\0"  # pad to 4 bytes
    data = b"".join(blobs) + index_blob
    views, accessors, offset = [], [], 0
    layouts = [("VEC3", 3), ("VEC3", 3), ("VEC4", 4), ("VEC2", 2)]
    for blob, (kind, _) in zip(blobs, layouts, strict=True):
        views.append(
            gltf.BufferView(
                buffer=0, byteOffset=offset, byteLength=len(blob), target=_GL_ARRAY_BUFFER
            )
        )
        accessors.append(
            gltf.Accessor(bufferView=len(views) - 1, componentType=_GL_FLOAT, count=4, type=kind)
        )
        offset += len(blob)
    accessors[0].min = [float(v) for v in positions.min(axis=0)]
    accessors[0].max = [float(v) for v in positions.max(axis=0)]
    views.append(
        gltf.BufferView(
            buffer=0, byteOffset=offset, byteLength=indices.nbytes, target=_GL_ELEMENT_ARRAY_BUFFER
        )
    )
    accessors.append(
        gltf.Accessor(
            bufferView=len(views) - 1, componentType=_GL_UNSIGNED_SHORT, count=6, type="SCALAR"
        )
    )
    wrap = _GL_REPEAT if maps.tileable else _GL_CLAMP_TO_EDGE
    roles = ["albedo", "orm", "normal"]
    document = gltf.GLTF2(
        asset=gltf.Asset(version="2.0", generator="Gabor Designer bake"),
        scene=0,
        scenes=[gltf.Scene(nodes=[0])],
        nodes=[gltf.Node(mesh=0, name=name)],
        meshes=[
            gltf.Mesh(
                name=name,
                primitives=[
                    gltf.Primitive(
                        attributes=gltf.Attributes(POSITION=0, NORMAL=1, TANGENT=2, TEXCOORD_0=3),
                        indices=4,
                        material=0,
                    )
                ],
            )
        ],
        materials=[
            gltf.Material(
                name=name,
                pbrMetallicRoughness=gltf.PbrMetallicRoughness(
                    baseColorTexture=gltf.TextureInfo(index=0),
                    metallicRoughnessTexture=gltf.TextureInfo(index=1),
                    metallicFactor=1.0,
                    roughnessFactor=1.0,
                ),
                normalTexture=gltf.NormalMaterialTexture(index=2, scale=1.0),
            )
        ],
        samplers=[
            gltf.Sampler(
                magFilter=_GL_LINEAR, minFilter=_GL_LINEAR_MIPMAP_LINEAR, wrapS=wrap, wrapT=wrap
            )
        ],
        textures=[gltf.Texture(sampler=0, source=index) for index in range(len(roles))],
        images=[gltf.Image(uri=images[role], mimeType="image/png") for role in roles],
        accessors=accessors,
        bufferViews=views,
        buffers=[
            gltf.Buffer(
                byteLength=len(data),
                uri="data:application/octet-stream;base64," + base64.b64encode(data).decode(),
            )
        ],
    )
    text: str = document.to_json(indent=2)
    return text + "\n"


def bake_file_names(
    stem: str, normal: NormalConvention = "opengl", displaced: bool = False
) -> dict[str, str]:
    """The file names a bake writes, by kind.

    Parameters
    ----------
    stem : str
        File stem (see :func:`bake`'s ``name``).
    normal : {"opengl", "directx"}
        A DirectX bake also writes ``normal_opengl`` (glTF's convention).
    displaced : bool
        A bake with ``displace`` also writes ``displaced`` (``NAME_displaced.gltf``).

    Returns
    -------
    dict of str to str
        ``height`` (EXR), ``albedo``, ``roughness``, ``metalness``, ``orm``, ``normal``
        (PNG), ``gltf`` and ``spec`` (JSON), in that order, then ``normal_opengl`` and
        ``displaced`` when written.
    """
    names = {
        "height": f"{stem}_height.exr",
        "albedo": f"{stem}_albedo.png",
        "roughness": f"{stem}_roughness.png",
        "metalness": f"{stem}_metalness.png",
        "orm": f"{stem}_orm.png",
        "normal": f"{stem}_normal.png",
        "gltf": f"{stem}.gltf",
        "spec": f"{stem}.json",
    }
    if normal == "directx":
        names["normal_opengl"] = f"{stem}_normal_opengl.png"
    if displaced:
        names["displaced"] = f"{stem}_displaced.gltf"
    return names


def bake(
    spec: NoiseSpec,
    directory: str | os.PathLike[str],
    size: int | Sequence[int] = 1024,
    *,
    tile: bool = True,
    normal: NormalConvention = "opengl",
    backend: Backend = "auto",
    name: str | None = None,
    antialias: bool = False,
    displace: int | None = None,
) -> BakeResult:
    """Bake a spec's texture set and glTF plane into ``directory`` (created if missing).

    Parameters
    ----------
    spec : NoiseSpec
    directory : str or path-like
        Output folder; files are named ``NAME_*`` (see the module docstring).
    size : int or (int, int)
        Texture size in pixels, ``N`` for N x N (each side >= 2).
    tile : bool
        Tileable (periodic over ``view.window``, the default) or the spec as it is.
    normal : {"opengl", "directx"}
        Convention of ``NAME_normal.png``: OpenGL (+Y up, glTF's) or DirectX (G flipped).
    backend : {"auto", "gpu", "cpu"}
    name : str, optional
        File name stem; default the spec's name with characters other than letters, digits,
        ``-``, ``_`` and ``.`` replaced by ``_``.
    antialias : bool
        Bake the height with the analytic pixel filter (as :func:`designer.render`); the other
        maps follow from it.
    displace : int, optional
        Also write ``NAME_displaced.gltf``, the plane subdivided into ``8 * 2**displace``
        quads per side and displaced by ``material.displacement`` (module docstring); 0 to
        10, and the amplitude must not be 0.

    Returns
    -------
    result : BakeResult

    Raises
    ------
    SpecError
        A period too small for the kernel (tileable bake).
    ValueError
        A bad ``size``, ``normal`` or ``displace``, or ``displace`` with amplitude 0.
    OSError
        The directory cannot be created or written; nothing is then changed in it.
    """
    from .imageio import write_display_image, write_float_image

    if normal not in ("opengl", "directx"):
        raise ValueError(f"normal: {normal!r} is not allowed; expected opengl or directx")
    if displace is not None:
        check_displace(spec, displace)
    maps = bake_maps(spec, size, tile=tile, backend=backend, antialias=antialias)
    stem = name if name is not None else file_stem(spec.name)
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    names = bake_file_names(stem, normal, displaced=displace is not None)
    glb_images = {
        "albedo": names["albedo"],
        "orm": names["orm"],
        "normal": names.get("normal_opengl", names["normal"]),
    }
    effective = maps.spec
    info = {"bake": True, "tileable": maps.tileable, "normal": normal}
    roughness8, metalness8 = quantize(maps.roughness, 8), quantize(maps.metalness, 8)
    displays = {
        "albedo": quantize(maps.albedo, 8),
        "roughness": roughness8,
        "metalness": metalness8,
        "orm": np.stack([np.full_like(roughness8, 255), roughness8, metalness8], axis=-1),
        "normal": _encode_normal(maps.normal, normal),
    }
    if normal == "directx":
        displays["normal_opengl"] = _encode_normal(maps.normal, "opengl")
    with contextlib.ExitStack() as stack:
        temps: dict[str, str] = {
            role: stack.enter_context(staged(folder / names[role])) for role in names
        }
        write_float_image(temps["height"], maps.height, effective, render_info=info)
        for role, pixels in displays.items():
            write_display_image(temps[role], pixels, effective, 8, render_info=info)
        Path(temps["gltf"]).write_text(_gltf_text(stem, maps, glb_images), encoding="utf-8")
        if displace is not None:
            text = displaced_plane_gltf(f"{stem}_displaced", maps, displace, glb_images)
            Path(temps["displaced"]).write_text(text, encoding="utf-8")
        save_spec(relocate_maps(effective, folder / names["spec"]), temps["spec"])
        for role, temp in temps.items():
            commit(temp, folder / names[role])
    return BakeResult(files={role: folder / file for role, file in names.items()}, maps=maps)


MAX_DISPLACE_LEVELS = 10
"""Most subdivision levels of a bake's displaced plane (8192 quads per side)."""


def check_displace(spec: NoiseSpec, levels: int) -> None:
    """Refuse a displaced-plane bake that cannot be made, before anything is rendered.

    Parameters
    ----------
    spec : NoiseSpec
    levels : int
        Subdivision levels asked for.

    Raises
    ------
    ValueError
        Levels outside 0 to :data:`MAX_DISPLACE_LEVELS`, or ``material.displacement.amplitude``
        0 (the plane would be flat).
    """
    if not 0 <= levels <= MAX_DISPLACE_LEVELS:
        raise ValueError(
            f"displace: {levels} is out of range; allowed: 0 to {MAX_DISPLACE_LEVELS}"
        )
    if spec.material.displacement.amplitude == 0.0:
        raise ValueError(
            "displace: material.displacement.amplitude is 0, so the plane would be flat; "
            "set it in the spec or give --amplitude"
        )


def displaced_plane(
    maps: BakedMaps, levels: int
) -> tuple[
    NDArray[np.float32], NDArray[np.float32], NDArray[np.float32], NDArray[np.uint32],
    NDArray[np.float32],
]:  # fmt: skip
    """The bake's plane as a displaced grid (module docstring).

    Parameters
    ----------
    maps : BakedMaps
        The bake (its effective spec, plane size and tiling).
    levels : int
        ``8 * 2**levels`` quads per side.

    Returns
    -------
    positions, normals : ndarray of float32, shape (V, 3)
        Object units, Y up; ``V = (8 * 2**levels + 1)**2``, row-major from the texture's
        top-left corner.
    texcoords : ndarray of float32, shape (V, 2)
        glTF texture coordinates (v down the image).
    indices : ndarray of uint32, shape (T, 3)
        Counter-clockwise seen from +Y.
    values : ndarray of float32, shape (V,)
        ``n`` at the vertices.
    """
    from .api import evaluate
    from .material.meshes import recomputed_normals

    spec = maps.spec
    quads = 8 << levels
    steps = np.linspace(0.0, 1.0, quads + 1)
    u, v = (grid.ravel() for grid in np.meshgrid(steps, steps, indexing="xy"))
    x0, y0, x1, y1 = spec.view.window
    points = np.column_stack([x0 + u * (x1 - x0), y1 - v * (y1 - y0)])
    if spec.view.periodic:  # the far edges are the near ones, exactly: the tiles join
        points[u == 1.0, 0] = x0
        points[v == 1.0, 1] = y0
    values = evaluate(replace(spec, dimension="2d") if spec.dimension != "2d" else spec, points)
    displacement = spec.material.displacement
    height = displacement.amplitude * (values.astype(np.float64) - displacement.midlevel)
    positions = np.column_stack(
        [(u - 0.5) * maps.plane_size[0], height, (v - 0.5) * maps.plane_size[1]]
    ).astype(np.float32)
    i, j = np.meshgrid(np.arange(quads), np.arange(quads), indexing="xy")
    a = (j * (quads + 1) + i).ravel()
    b, c, d = a + 1, a + quads + 1, a + quads + 2  # right, below, below-right
    indices = np.concatenate([np.stack([a, c, b], 1), np.stack([b, c, d], 1)]).astype(np.uint32)
    normals = recomputed_normals(positions, indices)
    texcoords = np.column_stack([u, v]).astype(np.float32)
    return positions, normals, texcoords, indices, values


def displaced_plane_gltf(name: str, maps: BakedMaps, levels: int, images: dict[str, str]) -> str:
    """The glTF 2.0 JSON of the displaced plane, using the bake's albedo and ORM images.

    Parameters
    ----------
    name : str
        Node, mesh and material name.
    maps : BakedMaps
    levels : int
        As for :func:`displaced_plane`.
    images : dict of str to str
        Relative URIs of the ``"albedo"`` and ``"orm"`` images.

    Returns
    -------
    str
        The document (buffer embedded as a data URI), with a trailing newline.
    """
    from .material.mesh_files import MeshMaterial, gltf_document

    positions, normals, texcoords, indices, _ = displaced_plane(maps, levels)
    look = MeshMaterial(
        texcoords=texcoords,
        albedo_map=None,
        roughness_map=None,
        metalness_map=None,
        repeat=maps.tileable,
        vertex_colours=None,
        roughness=1.0,
        metalness=1.0,
    )
    document, _ = gltf_document(
        name, positions, normals, indices, look, [images["albedo"], images["orm"]], binary=False
    )
    text: str = document.to_json(indent=1)
    return text + "\n"


def file_stem(text: str) -> str:
    """A design's name made into a file-name stem, the one rule of every file we name.

    Bake (``<stem>_albedo.png``, ``<stem>.gltf``), the gallery's bake folder, the GUI's default
    file names and shader export (``<stem>.glsl``) all name their files with this.

    Parameters
    ----------
    text : str
        Usually ``spec.name``.

    Returns
    -------
    str
        Every run of characters other than ASCII letters, digits, ``.``, ``_`` and ``-``
        replaced by one ``-``, then ``-`` and ``.`` stripped from both ends (no hidden files,
        no ``..``); ``"noise"`` when nothing is left.

    Examples
    --------
    >>> file_stem("my wood / grain")
    'my-wood-grain'
    >>> file_stem("../..")
    'noise'
    """
    return re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-.") or "noise"
