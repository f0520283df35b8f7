"""Sphinx extension: the preset gallery, rendered at build time.

The directive ``preset-gallery`` (no arguments) renders every preset of ``gabor_presets_dir``
with :func:`designer.gallery.build_gallery` into ``gabor_gallery_dir`` (``size`` =
``gabor_gallery_size`` pixels, backend ``"auto"``: the GPU where a context can be made, else
the CPU reference), and writes one section per preset: the noise (and its 2 x 2 tiling for a
periodic preset, the material preview for solid and surface ones), the measured beside the
analytic spectrum, and a table of its parameters with the fidelity score. The gallery's cache
makes a rebuild with unchanged presets fast; the page depends on every preset file, so an
edited preset is rendered and shown again.

A preset that fails to build is a build warning (an error with ``-W``).
"""

from __future__ import annotations

import os
import time
import warnings
from pathlib import Path
from typing import Any

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)


def _table(rows: list[tuple[str, nodes.Node | str]]) -> nodes.table:
    table = nodes.table(classes=["gabor-preset-table"])
    group = nodes.tgroup(cols=2)
    table += group
    group += nodes.colspec(colwidth=14)
    group += nodes.colspec(colwidth=50)
    body = nodes.tbody()
    group += body
    for name, value in rows:
        row = nodes.row()
        for content in (name, value):
            entry = nodes.entry()
            if isinstance(content, str):
                entry += nodes.paragraph(text=content)
            else:
                entry += content
            row += entry
        body += row
    return table


def _number(value: float) -> str:
    return f"{value:g}"


class PresetGallery(SphinxDirective):
    """``.. preset-gallery::``: a section per preset with its images and parameters."""

    has_content = False

    def _image(self, path: Path, alt: str) -> nodes.image:
        """An image node for a file outside the source tree (relative to this document)."""
        here = Path(self.env.doc2path(self.env.docname)).parent
        uri = os.path.relpath(path, here).replace(os.sep, "/")
        return nodes.image(uri=uri, alt=alt, candidates={"*": uri})

    def run(self) -> list[nodes.Node]:
        self.env.note_dependency(__file__)  # a changed extension re-renders its page
        from designer.gallery import RELIABLE_SIZE, build_gallery, regions_summary
        from designer.gallery.plan import MAPS_FOLDER, gallery_maps
        from designer.spectrum import FIDELITY_THRESHOLD

        presets = sorted(Path(self.config.gabor_presets_dir).glob("*.json"))
        out = Path(self.config.gabor_gallery_dir)
        for preset in presets:
            self.env.note_dependency(str(preset))
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # "auto" without a GPU: the CPU
            result = build_gallery(
                presets, out, size=self.config.gabor_gallery_size, backend="auto", progress=False
            )
        rendered = len(result.by_status("rendered"))
        logger.info(
            "preset gallery: %d presets (%d rendered, %d cached) on %s in %.1f s",
            len(result.presets),
            rendered,
            len(result.by_status("cached")),
            result.backend,
            time.perf_counter() - start,
        )

        nodes_out: list[nodes.Node] = []
        size = self.config.gabor_gallery_size
        caveat = (
            f" At {size} pixels the score is noisier than from {RELIABLE_SIZE} pixels up, where"
            " the verdict is reliable."
            if size < RELIABLE_SIZE
            else ""
        )
        intro = nodes.paragraph(
            text=(
                f"{len(result.presets)} presets, each rendered at {size} pixels (the longer "
                f"side) over its view.window by the {result.backend.upper()} backend when this "
                f"site was built. A fidelity score below {FIDELITY_THRESHOLD:g} means that the "
                f"measured spectrum matches theory.{caveat}"
            )
        )
        nodes_out.append(intro)
        for preset in result.presets:
            if not preset.ok or preset.spec is None:
                logger.warning(
                    "preset gallery: %s failed: %s",
                    preset.source,
                    preset.error,
                    location=(self.env.docname, self.lineno),
                )
                continue
            spec = preset.spec
            files = preset.files(out)
            section = nodes.section(ids=[f"preset-{preset.name}"])
            title = nodes.title(text=spec.name)
            section += title
            if spec.description:
                section += nodes.paragraph(text=spec.description)
            figures = nodes.container(classes=["gabor-preset-images"])
            noise = files["tiled"] if "tiled" in files else files["png"]
            figures += self._image(noise, f"{spec.name}: the noise")
            if "material" in files:
                figures += self._image(files["material"], f"{spec.name} on a sphere")
            figures += self._image(files["spectrum"], f"{spec.name}: spectra")
            section += figures
            for path in (noise, files["spectrum"], files.get("material")):
                if path is not None:
                    self.env.note_dependency(str(path))
            maps = gallery_maps(spec)
            if maps:  # a varied preset's image maps, as the gallery copied them
                strip = nodes.container(classes=["gabor-preset-maps"])
                for where, name in maps:
                    path = out / preset.name / MAPS_FOLDER / name
                    image = self._image(path, f"{spec.name}: the {where} map")
                    image["width"] = "96px"
                    strip += image
                    self.env.note_dependency(str(path))
                section += strip

            kernel = spec.kernel
            regions = nodes.bullet_list()
            for line in regions_summary(spec):
                item = nodes.list_item()
                item += nodes.paragraph(text=line)
                regions += item
            x0, y0, x1, y1 = spec.view.window
            verdict = "matches theory" if preset.matches else "above the threshold"
            if spec.has_variation:
                verdict += "; the design varies, this is against it without variation"
            fidelity = "-" if preset.fidelity is None else f"{preset.fidelity:.3f} ({verdict})"
            source = nodes.paragraph()
            source += nodes.literal(text=f"presets/{preset.source.name}")
            rows: list[tuple[str, nodes.Node | str]] = [
                ("file", source),
                ("dimension", spec.dimension),
                ("seed", str(spec.seed)),
                (
                    "kernel",
                    f"bandwidth a = {_number(kernel.bandwidth)} per unit, truncation "
                    f"{_number(kernel.truncation)}, {_number(kernel.impulses_per_kernel)} "
                    "impulses per kernel",
                ),
                ("regions", regions),
                (
                    "view",
                    f"window [{_number(x0)}, {_number(y0)}, {_number(x1)}, {_number(y1)}] "
                    f"noise units"
                    + (f", z = {_number(spec.view.z)}" if spec.dims == 3 else "")
                    + (", periodic" if spec.view.periodic else ""),
                ),
                ("image", f"{preset.width} x {preset.height} pixels"),
                *(
                    [
                        (
                            "variation",
                            "; ".join(f"{where}: {found.kind}" for where, found in spec.fields),
                        )
                    ]
                    if spec.has_variation
                    else []
                ),
                ("fidelity", fidelity),
            ]
            section += _table(rows)
            nodes_out.append(section)
        return nodes_out


def setup(app: Sphinx) -> dict[str, Any]:
    """Register ``preset-gallery`` and its settings (presets, output folder, size)."""
    app.add_config_value("gabor_presets_dir", "", "env")
    app.add_config_value("gabor_gallery_dir", "", "env")
    app.add_config_value("gabor_gallery_size", 128, "env")
    app.add_directive("preset-gallery", PresetGallery)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
