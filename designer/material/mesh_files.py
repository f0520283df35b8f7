"""Write a (displaced) mesh with the spec's material: glTF 2.0 (``.glb``, ``.gltf``) or OBJ.

The material follows the mapping (``material.mapping``):

- ``"uv"``: the noise is a texture, so it is baked: ``albedo`` (sRGB, the colormap or the fixed
  colour) and an occlusion-roughness-metalness map (R = 1, G = roughness, B = metalness, glTF's
  layout) are rendered over the UV window of the mapping, with texture coordinates written so the
  texture lands where the preview puts the noise. A periodic spec renders one period and repeats
  it ``uv_scale`` times per UV unit (sampler ``REPEAT``); otherwise the window the mesh's UV square
  covers, clamped.
- ``"surface"`` and ``"solid"``: the noise lives in space, not in a texture; the albedo becomes
  per-vertex colours (glTF ``COLOR_0``, linear; OBJ's ``v x y z r g b``), and roughness and
  metalness, which glTF cannot vary per vertex, are the material's ramps at the mean of ``t`` over
  the vertices (``t = clamp(0.5 + n / 6, 0, 1)``).

No normal map is written: the displaced geometry carries the relief, with its recomputed normals.
Every file is staged beside its destination and renamed into place only when all are written.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..atomic import commit, staged
from ..colormap import apply_colormap, lookup, quantize, srgb_to_linear, to_display_unit
from ..spec import NoiseSpec
from .meshes import Mesh
from .preview import mapping_setup

__all__ = ["MESH_SUFFIXES", "MeshMaterial", "gltf_document", "mesh_material", "write_mesh"]

MESH_SUFFIXES = (".glb", ".gltf", ".obj")
"""File types :func:`write_mesh` writes, by suffix."""

_GL_FLOAT = 5126
_GL_UNSIGNED_INT = 5125
_GL_ARRAY_BUFFER = 34962
_GL_ELEMENT_ARRAY_BUFFER = 34963
_GL_LINEAR = 9729
_GL_LINEAR_MIPMAP_LINEAR = 9987
_GL_REPEAT = 10497
_GL_CLAMP_TO_EDGE = 33071


@dataclass(frozen=True, eq=False)
class MeshMaterial:
    """The material written with a mesh (see the module docstring).

    Attributes
    ----------
    texcoords : ndarray of float32, shape (V, 2)
        glTF texture coordinates (origin at the image's top left).
    albedo_map : ndarray of uint8, shape (H, W, 3), or None
        Baked sRGB albedo (``"uv"`` mapping only); row 0 is the top of the UV window.
    roughness_map, metalness_map : ndarray of uint8, shape (H, W), or None
        Baked linear roughness and metalness (``"uv"`` mapping only).
    repeat : bool
        Sampler wrap: repeat (a periodic spec) or clamp.
    vertex_colours : ndarray of float32, shape (V, 3), or None
        Linear albedo per vertex (3D mappings only).
    roughness, metalness : float
        Factors: 1 with maps (the maps hold the values), else the ramps at the mean ``t``.
    """

    texcoords: NDArray[np.float32]
    albedo_map: NDArray[np.uint8] | None
    roughness_map: NDArray[np.uint8] | None
    metalness_map: NDArray[np.uint8] | None
    repeat: bool
    vertex_colours: NDArray[np.float32] | None
    roughness: float
    metalness: float


def _ramps(spec: NoiseSpec, unit: NDArray[np.floating]) -> tuple[NDArray[np.float64], ...]:
    (r_min, r_max), (m_min, m_max) = spec.material.roughness, spec.material.metalness
    t = np.asarray(unit, dtype=np.float64)
    return r_min + (r_max - r_min) * t, m_min + (m_max - m_min) * t


def mesh_material(
    spec: NoiseSpec,
    mesh: Mesh,
    values: NDArray[np.float32],
    texture_size: int = 1024,
    backend: str = "auto",
) -> MeshMaterial:
    """Derive the written material of ``mesh`` (module docstring).

    Parameters
    ----------
    spec : NoiseSpec
    mesh : Mesh
        The mesh as written (its UVs are the mapping's).
    values : ndarray of float32, shape (V,)
        ``n`` at the vertices (the 3D mappings' colours).
    texture_size : int
        Width in pixels of the baked maps (``"uv"``), >= 2; the height follows the UV window's
        aspect.
    backend : {"auto", "gpu", "cpu"}
        Renderer of the baked maps.

    Returns
    -------
    MeshMaterial
    """
    material = spec.material
    span = spec.output.display_span
    uv = mesh.uvs.astype(np.float64)
    if material.mapping != "uv":
        unit = to_display_unit(values, span)
        fixed = material.albedo_rgb
        if fixed is None:
            srgb = lookup(unit, spec.colormap.resolved_stops())
        else:
            srgb = np.broadcast_to(np.asarray(fixed, dtype=np.float64), (len(values), 3))
        roughness, metalness = _ramps(spec, np.array([float(np.mean(unit))]))
        return MeshMaterial(
            texcoords=np.column_stack([uv[:, 0], 1.0 - uv[:, 1]]).astype(np.float32),
            albedo_map=None,
            roughness_map=None,
            metalness_map=None,
            repeat=False,
            vertex_colours=srgb_to_linear(srgb).astype(np.float32),
            roughness=float(roughness[0]),
            metalness=float(metalness[0]),
        )
    from ..api import render

    setup = mapping_setup(spec, mesh, "uv")
    scale = setup.uv_scale  # noise units per UV unit
    if setup.periodic_uv:  # one period, uv_scale periods per UV unit
        window = spec.view.window
        repeats = material.uv_scale
        texcoords = np.column_stack([uv[:, 0] * repeats, 1.0 - uv[:, 1] * repeats])
    else:
        x0, y0 = setup.center - 0.5 * scale
        x1, y1 = setup.center + 0.5 * scale
        window = (float(x0), float(y0), float(x1), float(y1))
        texcoords = np.column_stack([uv[:, 0], 1.0 - uv[:, 1]])
    width = max(2, int(texture_size))
    height = max(2, round(width * (window[3] - window[1]) / (window[2] - window[0])))
    noise = render(setup.spec, width, height, window=window, backend=backend)  # type: ignore[arg-type]
    unit = to_display_unit(noise, span)
    fixed = material.albedo_rgb
    if fixed is None:
        albedo = apply_colormap(noise, spec.colormap.resolved_stops(), span)
    else:
        albedo = np.broadcast_to(np.asarray(fixed, dtype=np.float32), (height, width, 3))
    roughness, metalness = _ramps(spec, unit)
    return MeshMaterial(
        texcoords=texcoords.astype(np.float32),
        albedo_map=quantize(albedo, 8),
        roughness_map=quantize(roughness, 8),
        metalness_map=quantize(metalness, 8),
        repeat=setup.periodic_uv,
        vertex_colours=None,
        roughness=1.0,
        metalness=1.0,
    )


def _png_bytes(pixels: NDArray[np.uint8], spec: NoiseSpec, directory: Path) -> bytes:
    """An 8-bit PNG of ``pixels`` through OpenImageIO (staged in ``directory``, then read)."""
    from ..imageio import write_display_image

    with staged(directory / "texture.png") as temp:
        write_display_image(temp, pixels, spec, 8)
        return Path(temp).read_bytes()


def gltf_document(
    name: str,
    positions: NDArray[np.float32],
    normals: NDArray[np.float32],
    indices: NDArray[np.uint32],
    look: MeshMaterial,
    images: Sequence[bytes | str],
    binary: bool,
) -> tuple[Any, bytes]:
    """A glTF 2.0 document of one triangle mesh with a PBR metallic-roughness material.

    Parameters
    ----------
    name : str
        Node, mesh and material name.
    positions, normals : ndarray of float32, shape (V, 3)
    indices : ndarray of uint32, shape (T, 3)
        Counter-clockwise triangles.
    look : MeshMaterial
        Texture coordinates, sampler wrap, vertex colours and factors (its maps are not read:
        ``images`` are).
    images : sequence of bytes or str
        None, or the base colour and the occlusion-roughness-metalness image: PNG bytes (put in
        the buffer) or relative URIs (referenced).
    binary : bool
        True: the buffer is left for a GLB's binary chunk; False: embedded as a data URI.

    Returns
    -------
    document : pygltflib.GLTF2
    blob : bytes
        The buffer's contents.
    """
    import pygltflib as gltf

    vertex_count, triangle_count = len(positions), len(indices)

    arrays: list[tuple[bytes, str, int, int | None]] = [
        (positions.astype(np.float32).tobytes(), "VEC3", _GL_FLOAT, _GL_ARRAY_BUFFER),
        (normals.astype(np.float32).tobytes(), "VEC3", _GL_FLOAT, _GL_ARRAY_BUFFER),
        (look.texcoords.tobytes(), "VEC2", _GL_FLOAT, _GL_ARRAY_BUFFER),
    ]
    if look.vertex_colours is not None:
        arrays.append((look.vertex_colours.tobytes(), "VEC3", _GL_FLOAT, _GL_ARRAY_BUFFER))
    arrays.append((indices.astype(np.uint32).tobytes(), "SCALAR", _GL_UNSIGNED_INT, None))
    blob = bytearray()
    views, accessors = [], []
    for data, kind, component, target in arrays:
        views.append(
            gltf.BufferView(
                buffer=0,
                byteOffset=len(blob),
                byteLength=len(data),
                target=_GL_ELEMENT_ARRAY_BUFFER if target is None else target,
            )
        )
        count = triangle_count * 3 if target is None else vertex_count
        accessors.append(
            gltf.Accessor(
                bufferView=len(views) - 1, componentType=component, count=count, type=kind
            )
        )
        blob += data + b"\0" * (-len(data) % 4)
    accessors[0].min = [float(v) for v in positions.min(axis=0)]
    accessors[0].max = [float(v) for v in positions.max(axis=0)]
    gltf_images = []
    for image in images:
        if isinstance(image, str):
            gltf_images.append(gltf.Image(uri=image, mimeType="image/png"))
            continue
        views.append(gltf.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(image)))
        gltf_images.append(gltf.Image(bufferView=len(views) - 1, mimeType="image/png"))
        blob += image + b"\0" * (-len(image) % 4)
    attributes = gltf.Attributes(POSITION=0, NORMAL=1, TEXCOORD_0=2)
    if look.vertex_colours is not None:
        attributes.COLOR_0 = 3
    wrap = _GL_REPEAT if look.repeat else _GL_CLAMP_TO_EDGE
    pbr = gltf.PbrMetallicRoughness(metallicFactor=look.metalness, roughnessFactor=look.roughness)
    if images:
        pbr.baseColorTexture = gltf.TextureInfo(index=0)
        pbr.metallicRoughnessTexture = gltf.TextureInfo(index=1)
    buffer = gltf.Buffer(byteLength=len(blob))
    if not binary:
        import base64

        buffer.uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    document = gltf.GLTF2(
        asset=gltf.Asset(version="2.0", generator="Gabor Designer displace"),
        scene=0,
        scenes=[gltf.Scene(nodes=[0])],
        nodes=[gltf.Node(mesh=0, name=name)],
        meshes=[
            gltf.Mesh(
                name=name,
                primitives=[
                    gltf.Primitive(attributes=attributes, indices=len(arrays) - 1, material=0)
                ],
            )
        ],
        materials=[gltf.Material(name=name, pbrMetallicRoughness=pbr)],
        samplers=[
            gltf.Sampler(
                magFilter=_GL_LINEAR, minFilter=_GL_LINEAR_MIPMAP_LINEAR, wrapS=wrap, wrapT=wrap
            )
        ]
        if images
        else [],
        textures=[gltf.Texture(sampler=0, source=i) for i in range(len(images))],
        images=gltf_images,
        accessors=accessors,
        bufferViews=views,
        buffers=[buffer],
    )
    return document, bytes(blob)


def _obj_text(
    name: str, mesh: Mesh, look: MeshMaterial, mtl_name: str, maps: dict[str, str] | None
) -> tuple[str, str]:
    """The OBJ and MTL texts (OBJ texture coordinates have their origin at the bottom left)."""
    lines = [f"# Gabor Designer displace: {name}", f"mtllib {mtl_name}", f"o {name}"]
    positions = mesh.positions.astype(np.float64)
    if look.vertex_colours is not None:
        srgb = np.where(
            look.vertex_colours <= 0.0031308,
            12.92 * look.vertex_colours,
            1.055 * np.power(np.maximum(look.vertex_colours, 0), 1 / 2.4) - 0.055,
        )
        rows = np.hstack([positions, srgb])
        lines += [
            f"v {p[0]:.9g} {p[1]:.9g} {p[2]:.9g} {p[3]:.6g} {p[4]:.6g} {p[5]:.6g}" for p in rows
        ]
    else:
        lines += [f"v {p[0]:.9g} {p[1]:.9g} {p[2]:.9g}" for p in positions]
    obj_uv = np.column_stack([look.texcoords[:, 0], 1.0 - look.texcoords[:, 1]])
    lines += [f"vt {t[0]:.9g} {t[1]:.9g}" for t in obj_uv]
    lines += [f"vn {n[0]:.7g} {n[1]:.7g} {n[2]:.7g}" for n in mesh.normals]
    lines.append(f"usemtl {name}")
    faces = mesh.indices.astype(np.int64) + 1
    lines += [f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}" for a, b, c in faces]
    mtl = [f"# Gabor Designer displace: {name}", f"newmtl {name}", "Kd 1 1 1"]
    if maps is None:
        mtl += [f"Pr {look.roughness:.6g}", f"Pm {look.metalness:.6g}"]
    else:  # the PBR extension of MTL (Blender, three.js): one map per channel
        mtl += [f"map_Kd {maps['albedo']}", f"map_Pr {maps['roughness']}"]
        mtl += [f"map_Pm {maps['metalness']}"]
    return "\n".join(lines) + "\n", "\n".join(mtl) + "\n"


def write_mesh(
    path: str | os.PathLike[str],
    spec: NoiseSpec,
    mesh: Mesh,
    values: NDArray[np.float32],
    texture_size: int = 1024,
    backend: str = "auto",
) -> list[Path]:
    """Write ``mesh`` with ``spec``'s material to ``path`` (``.glb``, ``.gltf`` or ``.obj``).

    Parameters
    ----------
    path : str or path-like
        Destination; ``.glb`` is one binary file with its textures inside, ``.gltf`` one JSON
        file with its buffer (textures inside) as a data URI, ``.obj`` an OBJ with an MTL beside
        it (``NAME.mtl``) and, for the ``"uv"`` mapping, ``NAME_albedo.png``,
        ``NAME_roughness.png`` and ``NAME_metalness.png``.
    spec : NoiseSpec
    mesh : Mesh
    values : ndarray of float32, shape (V,)
        ``n`` at the vertices.
    texture_size : int
        Width of the baked maps (``"uv"`` mapping).
    backend : {"auto", "gpu", "cpu"}

    Returns
    -------
    list of Path
        Every file written (all or none: staged, then renamed together).

    Raises
    ------
    ValueError
        For a suffix not in :data:`MESH_SUFFIXES`.
    OSError
        When the folder cannot be written; nothing is then left behind.
    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise ValueError(
            f"output: {target.name!r} has no mesh suffix; "
            f"expected one of {', '.join(MESH_SUFFIXES)}"
        )
    look = mesh_material(spec, mesh, values, texture_size, backend)
    name = target.stem
    folder = target.parent
    with contextlib.ExitStack() as stack:
        outputs: dict[Path, bytes] = {}
        if suffix in (".glb", ".gltf"):
            images = []
            if look.albedo_map is not None:
                assert look.roughness_map is not None and look.metalness_map is not None
                orm = np.stack(
                    [np.full_like(look.roughness_map, 255), look.roughness_map, look.metalness_map],
                    axis=-1,
                )
                images = [_png_bytes(m, spec, folder) for m in (look.albedo_map, orm)]
            document, blob = gltf_document(
                name, mesh.positions, mesh.normals, mesh.indices, look, images, suffix == ".glb"
            )
            if suffix == ".glb":
                document.set_binary_blob(blob)
                outputs[target] = b"".join(document.save_to_bytes())
            else:
                text = document.to_json(indent=1)
                outputs[target] = (text + "\n").encode()
        else:
            mtl = folder / f"{name}.mtl"
            maps = None
            if look.albedo_map is not None:
                channels = {
                    "albedo": look.albedo_map,
                    "roughness": look.roughness_map,
                    "metalness": look.metalness_map,
                }
                maps = {role: f"{name}_{role}.png" for role in channels}
                for role, pixels in channels.items():
                    assert pixels is not None
                    outputs[folder / maps[role]] = _png_bytes(pixels, spec, folder)
            obj, mtl_text = _obj_text(name, mesh, look, mtl.name, maps)
            outputs = {target: obj.encode(), mtl: mtl_text.encode(), **outputs}
        temps = {}
        for destination, data in outputs.items():
            temp = stack.enter_context(staged(destination))
            Path(temp).write_bytes(data)
            temps[destination] = temp
        for destination, temp in temps.items():
            commit(temp, destination)
    return list(outputs)
