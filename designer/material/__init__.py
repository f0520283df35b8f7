"""Material preview: Gabor noise on 3D objects (uv, surface and solid mappings), PBR-shaded.

- :mod:`designer.material.meshes`: procedural sphere, torus, plane and an OBJ loader;
- :mod:`designer.material.camera`: the orbit camera (numpy);
- :mod:`designer.material.preview`: :class:`MaterialPreviewRenderer` (offscreen, moderngl)
  and the CPU description of the mappings;
- :mod:`designer.material.command`: ``gabor-designer preview``.

Importing this package needs no OpenGL.
"""

from .camera import OrbitCamera, orbit_drag, zoom
from .meshes import BUILTIN_MESHES, Mesh, MeshError, load_mesh, load_obj
from .preview import MappingSetup, MaterialPreviewRenderer, MeshSamples, mapping_setup

__all__ = [
    "BUILTIN_MESHES",
    "MappingSetup",
    "MaterialPreviewRenderer",
    "Mesh",
    "MeshError",
    "MeshSamples",
    "OrbitCamera",
    "load_mesh",
    "load_obj",
    "mapping_setup",
    "orbit_drag",
    "zoom",
]
