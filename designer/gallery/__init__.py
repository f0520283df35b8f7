"""Batch-rendered galleries: every preset to images, spectra, a contact sheet and a web page.

:func:`build_gallery` renders a set of preset files (or directories of them) into an output
directory::

    <out>/index.html              static page: images, spectra, parameters, fidelity, links
    <out>/contact-sheet.png       all presets in a grid, names under the tiles
    <out>/<name>/<name>.exr       float32 noise ``n`` (unmapped)
    <out>/<name>/<name>.png       8-bit colormapped image
    <out>/<name>/<name>-spectrum.png   measured beside analytic spectrum, log-scaled, fidelity
    <out>/<name>/<name>.json      the spec as :func:`designer.spec.dumps_spec` writes it
    <out>/<name>/.key             cache key and render summary (JSON)

``<name>`` is the spec's ``name`` made safe for a file name (letters, digits, ``.``, ``_``,
``-``; anything else becomes ``-``), with ``-2``, ``-3``, ... added when two presets share it.
A preset that cannot be read gets its file's stem instead.

Render size
-----------
The longer side of each image is ``size`` pixels; the other follows the aspect of the spec's
``view.window`` (square pixels). The spectrum is the Welch estimate of
:mod:`designer.spectrum` (64-pixel segments), which is reliable from 256 x 256 pixels up; at
smaller sizes the fidelity score is shown but noisier.

Incremental builds
------------------
A preset is rendered again only when its cache key changed: the SHA-256 of the spec's
canonical JSON (sorted keys, no whitespace), :data:`RENDERER_ID` (package version and
:data:`RENDER_VERSION`) and ``size``. The key is stored in ``<out>/<name>/.key``, written last,
so an interrupted render is redone. The backend is not part of the key (CPU and GPU agree to
floating-point rounding). ``force=True`` renders everything again. The contact sheet and the
page are always rebuilt from all presets given. Outputs of presets no longer given are left
alone (and not shown).

Failures
--------
A preset that is not valid input (missing or unreadable file, invalid JSON, invalid spec) or
that fails to render (e.g. a dimension the renderer does not support) is reported, listed on
the page with its error, and skipped; the others are still rendered. :attr:`GalleryResult.
exit_status` (and :func:`gallery_command`) is then 2 when any preset is invalid input, else 1
when any failed to render, and 0 when all succeeded.

Parallel rendering
------------------
``jobs > 1`` renders presets in a pool of worker processes (started with ``spawn``: GL contexts
and forked threads do not survive ``fork``; each worker makes its own context when the GPU is
used). ``jobs = 0`` uses one worker per CPU core available to the process. Per preset, the
render, the spectrum, the plot and the writes are serial, mostly single-threaded numpy and
matplotlib, so extra jobs pay off with free cores. ``bench/bench_gallery.py`` measures it; on a
2-core machine shared with other work (18 presets, 512 px) the CPU backend took 54 s with 1 or
2 jobs (no free core), the GPU backend on Mesa llvmpipe 46 s with 1 job and 35 s with 2. The
default stays 1 job: predictable, and no process start-up cost for small galleries.

Atomic outputs
--------------
Every file goes through a temporary file in its directory (``.<stem>.*.tmp<ext>``) that is
renamed over the destination when complete and removed on failure, so a reader (or a browser
reloading the page) never sees a half-written file.

Modules
-------
:mod:`~designer.gallery.plan` (inputs, names, cache keys), :mod:`~designer.gallery.tasks`
(rendering one preset, in this process or a worker), :mod:`~designer.gallery.sheet` (the contact
sheet), :mod:`~designer.gallery.page` (the web page, from the template
``designer/templates/gallery.html.j2``), :mod:`~designer.gallery.results` and
:mod:`~designer.gallery.build` (the whole build and the command).
"""

from __future__ import annotations

from .build import build_gallery, gallery_command
from .page import regions_summary, render_index
from .plan import (
    CONTACT_SHEET,
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_RENDER_FAILED,
    INDEX_HTML,
    KEY_FILE,
    RELIABLE_SIZE,
    RENDER_VERSION,
    RENDERER_ID,
    SPECTRUM_DPI,
    cache_key,
    canonical_json,
    image_size,
    preset_files,
)
from .results import GalleryResult, PresetResult
from .sheet import SheetLayout, contact_sheet_layout, write_contact_sheet
from .tasks import material_preview, spectrum_thumbnail

__all__ = [
    "CONTACT_SHEET",
    "EXIT_BAD_INPUT",
    "EXIT_OK",
    "EXIT_RENDER_FAILED",
    "INDEX_HTML",
    "KEY_FILE",
    "RELIABLE_SIZE",
    "RENDERER_ID",
    "RENDER_VERSION",
    "SPECTRUM_DPI",
    "GalleryResult",
    "PresetResult",
    "SheetLayout",
    "build_gallery",
    "cache_key",
    "canonical_json",
    "contact_sheet_layout",
    "gallery_command",
    "image_size",
    "material_preview",
    "preset_files",
    "regions_summary",
    "render_index",
    "spectrum_thumbnail",
    "write_contact_sheet",
]
