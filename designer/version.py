"""Versions: the package's (``__version__``) and the renderer's (which noise a spec renders to).

Bottom layer: importable from anywhere in ``designer``.

An artist's preset must render the same image after an upgrade, and exported shaders must
reproduce the tool's pixels, so the values that a spec renders to are versioned by one
constant, :data:`RENDERER_VERSION`.

The test goldens (``tests/data/goldens/``: ``pcg`` and cell-seed vectors, the impulses of a
few cells, a 32 x 32 float32 render of every shipped preset) are compared with it on every
test run, bit for bit on the CPU. A change of the hash, the random stream, the Poisson table,
the region sampling, the kernel or the normalisation that alters any of those values fails
the tests; a *deliberate* one bumps :data:`RENDERER_VERSION` and regenerates the goldens with
``make goldens``, which refuses to change existing golden values while the version is the
one they were made with. The gallery's cache key contains it, so a bump also re-renders
every gallery.
"""

from __future__ import annotations

__all__ = ["RENDERER_VERSION", "__version__"]

__version__ = "0.1.0"
"""The version of the gabor-designer package (``pyproject.toml`` has the same)."""

RENDERER_VERSION = 3
"""Version of the rendered output; bump it on every deliberate change of the values that any
spec renders to (CPU or GPU) or of the gallery's outputs, and run ``make goldens``.

History: 1, the first gallery; 2, material previews of 3D presets in the gallery (the version
the goldens were first made with); 3, the material preview's uv mapping of periodic specs is
the bake's (the uv panel of a periodic 3D preset's gallery preview changes; no golden value
changed)."""
