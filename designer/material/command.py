"""``gabor-designer preview``: render a spec's material preview on a mesh to a PNG.

    gabor-designer preview SPEC -o out.png [--mesh sphere|torus|plane|FILE.obj]
                           [--mapping uv|surface|solid|all] [--size N]

:func:`preview_command` does the work and returns the exit status (0 success, 1 no OpenGL
4.3 context, 2 bad input); every error is one line on stderr. ``--mapping all`` writes the
three mappings side by side (uv, surface, solid), each N x N.
"""

from __future__ import annotations

import os
import sys
import tempfile
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..spec import MAPPINGS, SpecError, load_spec
from .meshes import MeshError, load_mesh

if TYPE_CHECKING:
    from ..spec import NoiseSpec

__all__ = ["MAX_SIZE", "MIN_SIZE", "preview_command", "write_png"]

MIN_SIZE = 8
"""Smallest ``--size``, pixels."""

MAX_SIZE = 4096
"""Largest ``--size``, pixels."""


def _fail(message: str, status: int = 2) -> int:
    print(f"error: {' '.join(message.split())}", file=sys.stderr)
    return status


def write_png(path: str, rgb: NDArray[np.uint8], spec: NoiseSpec, info: dict[str, object]) -> None:
    """Write an 8-bit sRGB image atomically, with the spec embedded when possible.

    Uses :func:`designer.imageio.write_display_image`; without that module, OpenImageIO
    through a temporary file and :func:`os.replace`.

    Parameters
    ----------
    path : str
        ``.png`` destination; its directory must exist.
    rgb : ndarray of uint8, shape (H, W, 3)
    spec : NoiseSpec
    info : dict
        JSON-ready render details (``gabor:render``).
    """
    pixels = np.ascontiguousarray(rgb, dtype=np.uint8)
    try:
        from .. import imageio
    except ImportError:  # pragma: no cover - the module ships with the package
        imageio = None  # type: ignore[assignment]
    if imageio is not None:
        imageio.write_display_image(path, pixels, spec, bits=8, render_info=info)
        return
    import OpenImageIO as oiio  # pragma: no cover

    target = os.path.realpath(path)  # pragma: no cover
    fd, temp = tempfile.mkstemp(suffix=".png", dir=os.path.dirname(target))  # pragma: no cover
    os.close(fd)  # pragma: no cover
    try:  # pragma: no cover
        height, width, channels = pixels.shape
        output = oiio.ImageOutput.create(temp)
        if output is None or not output.open(
            temp, oiio.ImageSpec(width, height, channels, "uint8")
        ):
            raise OSError(f"cannot write {path}: {oiio.geterror()}")
        output.write_image(pixels)
        output.close()
        os.replace(temp, target)
    except BaseException:  # pragma: no cover
        if os.path.exists(temp):
            os.unlink(temp)
        raise


def preview_command(
    spec_path: str,
    out: str,
    mesh: str = "sphere",
    mapping: str | None = None,
    size: int = 512,
) -> int:
    """Render ``spec_path``'s material preview on ``mesh`` and write it to ``out``.

    Parameters
    ----------
    spec_path : str
        The spec file.
    out : str
        Output ``.png``; written atomically (nothing half-written on failure).
    mesh : str
        ``"sphere"``, ``"torus"``, ``"plane"`` or an OBJ file.
    mapping : {"uv", "surface", "solid", "all"}, optional
        Default: the spec's ``material.mapping``. ``"all"``: the three side by side.
    size : int
        Side of the (each) square image, :data:`MIN_SIZE` to :data:`MAX_SIZE` pixels.

    Returns
    -------
    status : int
        0 on success, 2 on bad input (spec, mesh, mapping, size, output path), 1 when no
        OpenGL 4.3 context can be made or rendering fails.
    """
    try:
        spec = load_spec(spec_path)
    except SpecError as error:
        return _fail(str(error))
    try:
        loaded = load_mesh(mesh)
    except (MeshError, ValueError) as error:
        return _fail(str(error))
    chosen = spec.material.mapping if mapping is None else mapping
    if chosen not in (*MAPPINGS, "all"):
        return _fail(f"--mapping: {chosen!r} is not allowed; expected uv, surface, solid or all")
    if isinstance(size, bool) or not isinstance(size, int) or not MIN_SIZE <= size <= MAX_SIZE:
        return _fail(f"--size: {size!r} is out of range; allowed: {MIN_SIZE} to {MAX_SIZE}")
    if not out.lower().endswith(".png"):
        return _fail(f"{out}: not a PNG file name; expected a .png output")
    directory = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(directory):
        return _fail(f"{out}: cannot write: directory {directory} does not exist")
    try:
        from ..gpu import create_headless_context
        from .preview import MaterialPreviewRenderer

        ctx = create_headless_context()
    except Exception as error:  # no EGL / GL 4.3
        return _fail(f"no OpenGL 4.3 context ({type(error).__name__}: {error})", 1)
    try:
        renderer = MaterialPreviewRenderer(ctx)
        try:
            if chosen == "all":
                image = renderer.render_comparison(spec, loaded, size)
            else:
                image = renderer.render(spec, loaded, chosen, size)
        finally:
            renderer.release()
        info: dict[str, object] = {"mesh": loaded.name, "mapping": chosen, "preview": True}
        write_png(out, image, spec, info)
    except OSError as error:
        return _fail(str(error))
    except Exception as error:
        return _fail(f"rendering failed ({type(error).__name__}: {error})", 1)
    finally:
        ctx.release()
    print(f"wrote {out} ({image.shape[1]} x {image.shape[0]}, {loaded.name}, {chosen})")
    return 0
