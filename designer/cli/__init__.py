"""The ``gabor-designer`` command line (also ``python -m designer``).

Commands
--------
``render SPEC -o OUT [-o OUT2 ...]``
    Render a spec to images; the type comes from each OUT's extension (``.png`` colormapped
    8/16-bit, ``.exr`` / ``.tif`` / ``.tiff`` float32 ``n``). ``--from IMAGE`` re-renders from
    the spec embedded in an image written by this tool. ``--channels value,phase,intensity``
    writes those float channels (named so) into the EXR outputs.
``validate SPEC...``
    Check spec files (or images with an embedded spec); every problem is reported.
``spectrum SPEC -o plot.png``
    Render and plot the noise, its measured spectrum and the analytic spectrum, with the
    fidelity score.
``schema [-o FILE]``
    Print or write the JSON Schema of the spec format.
``preview SPEC -o OUT.png [--mesh sphere|torus|plane|FILE.obj] [--mapping uv|surface|solid|all]``
    Render the material preview of a spec on a mesh, offscreen.
``gui [SPEC] [--frames N] [--screenshot PATH] [--replay-drag]``
    The interactive designer (needs a display; says so in one line without one).
``bake SPEC -o DIR [--size N] [--no-tile] [--normal opengl|directx]``
    Bake a tileable texture set (height EXR, albedo, roughness, metalness, normal PNGs) and a
    glTF 2.0 plane using it (``designer.bake``).
``gallery PRESETS... -o OUT_DIR``
    Batch-render presets (EXR, PNG, spectrum thumbnail), a contact sheet and a web page;
    incremental unless ``--force``.
``export SPEC -o FILE [--target glsl|shadertoy|webgl]``
    Export the design as a self-contained shader: a GLSL library, a ShaderToy image pass or
    a standalone WebGL2 page (target from FILE's suffix when omitted).
``fit IMAGE -o SPEC.json [--regions N] [--window X0 Y0 X1 Y1] [--size N]``
    Fit a spec (regions, bandwidth, colormap) to an exemplar image (``designer.fit``) and print
    the fit quality beside the best single isotropic band's.

Exit status and errors
----------------------
0 on success; 2 on bad input (an invalid spec, a bad option value or option syntax, an
unreadable file, an unsupported extension); 1 otherwise (a GPU backend that was asked for and
cannot be used, or an unexpected error). Every error is **one line** on stderr,
``error: <message>``; an invalid spec names the file, the field and the allowed range. Nothing
is half-written: outputs go through temporary files that are renamed into place only when
complete, and are removed on failure. Set ``GABOR_DESIGNER_DEBUG=1`` to get a traceback for
unexpected errors.

The embedded spec
-----------------
An image's embedded spec is the *effective* one: ``--seed`` and ``--window`` are folded into it
(``seed``, ``view.window``), so the image's spec alone reproduces the image at its pixel size
(and ``render --from IMAGE`` does exactly that). For a periodic spec the window is the period,
so ``--window`` is not folded in: the image shows the same periodic noise over the requested
window, which is recorded in the image's render info (and ``--from`` uses it).

The package: :mod:`~designer.cli.base` (the app, its one-line errors, the shared options and
helpers) and one module per command group (:mod:`~designer.cli.render`,
:mod:`~designer.cli.spectrum`, :mod:`~designer.cli.gallery`, :mod:`~designer.cli.bake`,
:mod:`~designer.cli.fit`, :mod:`~designer.cli.gui`), imported here in the order the commands
are listed.
"""

from __future__ import annotations

# The command modules register their commands on ``app`` when imported, in this order (the
# order of ``--help`` and of the CLI reference).
# isort: off
from . import render as _render_commands  # noqa: F401
from . import spectrum as _spectrum_commands  # noqa: F401
from . import gallery as _gallery_commands  # noqa: F401
from . import bake as _bake_commands  # noqa: F401
from . import displace as _displace_commands  # noqa: F401
from . import fit as _fit_commands  # noqa: F401
from . import gui as _gui_commands  # noqa: F401

# isort: on
from .base import MAX_SIDE, app, main, parse_size, parse_window
from .spectrum import spectrum_figure

__all__ = ["MAX_SIDE", "app", "main", "parse_size", "parse_window", "spectrum_figure"]
