"""Material preview: Gabor noise on 3D objects (uv, surface and solid mappings), PBR-shaded.

- :mod:`designer.material.meshes`: procedural sphere, torus, plane and an OBJ loader;
- :mod:`designer.material.camera`: the orbit camera (numpy);
- :mod:`designer.material.preview`: :class:`MaterialPreviewRenderer` (offscreen, moderngl)
  and the CPU description of the mappings; bump-only, tessellated and per-pixel displacement
  (:data:`DISPLACEMENT_METHODS`);
- :mod:`designer.material.relief`: the per-pixel displacement's geometry (numpy);
- :mod:`designer.material.command`: ``gabor-designer preview``.

Importing this package needs no OpenGL.
"""

from .camera import OrbitCamera, orbit_drag, zoom
from .meshes import BUILTIN_MESHES, Mesh, MeshError, load_mesh, load_obj
from .preview import (
    DISPLACEMENT_METHODS,
    MappingSetup,
    MaterialPreviewRenderer,
    MeshSamples,
    PreviewFrame,
    TessellatedVertices,
    mapping_setup,
)

__all__ = [
    "BUILTIN_MESHES",
    "DISPLACEMENT_METHODS",
    "MappingSetup",
    "MaterialPreviewRenderer",
    "Mesh",
    "MeshError",
    "MeshSamples",
    "OrbitCamera",
    "PreviewFrame",
    "TessellatedVertices",
    "load_mesh",
    "load_obj",
    "mapping_setup",
    "orbit_drag",
    "zoom",
]
