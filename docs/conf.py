"""Sphinx configuration of the Gabor Designer documentation site (``make docs``).

The site is built offline into ``site/`` with warnings as errors::

    sphinx-build -W --keep-going -b html -d build/docs/doctrees docs site

- Markdown pages through MyST (myst-nb), the notebooks of ``notebooks/`` (``docs/notebooks``
  is a link to it) executed at build time, cached by jupyter-cache;
- the API reference from the numpydoc docstrings (autodoc + numpydoc), public names only;
- math by MathJax 3, copied from the npm package in ``docs/node`` into the site (no CDN);
- four generated pages, each from a small extension in ``docs/_ext``: the spec reference
  (from the JSON Schemas), the CLI reference (from the typer app), the preset gallery
  (rendered at build time through :func:`designer.gallery.build_gallery`) and the benchmark
  tables (from the records the ``bench/`` scripts append to ``docs/benchmarks/results.jsonl``).

``GABOR_DOCS_CACHE`` (default ``build/docs``) is where the notebook cache, the gallery renders
and the private Jupyter kernel spec are kept between builds.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path
from typing import Any

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))

import designer  # noqa: E402

CACHE = Path(os.environ.get("GABOR_DOCS_CACHE", ROOT / "build" / "docs")).resolve()
CACHE.mkdir(parents=True, exist_ok=True)

project = "Gabor Designer"
author = "Gabor Designer developers"
copyright = "the Gabor Designer developers"
release = designer.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "numpydoc",
    "myst_nb",
    "gabor_spec_reference",
    "gabor_cli_reference",
    "gabor_gallery",
    "gabor_api",
    "gabor_benchmarks",
]

root_doc = "index"
# ALGORITHM.md is included by algorithm.md (with the README's normalisation), not a page itself.
exclude_patterns = ["_ext", "_static", "node", "ALGORITHM.md", "**/.ipynb_checkpoints"]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb", ".rst": "restructuredtext"}
nitpicky = False
smartquotes = False  # quotes in field values and code-like text stay as typed
suppress_warnings: list[str] = []

# --- HTML (furo; every asset is local: no CDN, no fonts from the network) -------------------
html_theme = "furo"
html_title = f"Gabor Designer {release}"
html_static_path = ["_static"]
html_css_files = ["gabor.css"]
html_show_sourcelink = False
html_copy_source = False
html_last_updated_fmt = None

# --- Math: MathJax 3 from the site itself (npm package in docs/node, `make docs` installs it) --
MATHJAX = DOCS / "node" / "node_modules" / "mathjax" / "es5"
if not (MATHJAX / "tex-chtml.js").is_file():
    raise FileNotFoundError(
        f"{MATHJAX / 'tex-chtml.js'} is missing: run `make docs` (or `npm ci` in docs/node)"
    )
_mathjax_static = CACHE / "mathjax-static"
_fonts = Path("output") / "chtml" / "fonts" / "woff-v2"
(_mathjax_static / "mathjax" / _fonts).mkdir(parents=True, exist_ok=True)
shutil.copyfile(MATHJAX / "tex-chtml.js", _mathjax_static / "mathjax" / "tex-chtml.js")
for _font in (MATHJAX / _fonts).glob("*.woff"):
    shutil.copyfile(_font, _mathjax_static / "mathjax" / _fonts / _font.name)
html_static_path.append(str(_mathjax_static))
mathjax_path = "mathjax/tex-chtml.js"

# --- MyST -----------------------------------------------------------------------------------
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

# --- Notebooks (myst-nb): executed with a private kernel on this interpreter, cached ---------
KERNEL = "gabor-designer-docs"
_kernel_dir = CACHE / "jupyter" / "kernels" / KERNEL
_kernel_dir.mkdir(parents=True, exist_ok=True)
(_kernel_dir / "kernel.json").write_text(
    json.dumps(
        {
            "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
            "display_name": "gabor-designer (docs)",
            "language": "python",
            "env": {
                "MPLBACKEND": "module://matplotlib_inline.backend_inline",
                "PYDEVD_DISABLE_FILE_VALIDATION": "1",
            },
        }
    ),
    encoding="utf-8",
)
os.environ["JUPYTER_PATH"] = os.pathsep.join(
    filter(None, [str(CACHE / "jupyter"), os.environ.get("JUPYTER_PATH")])
)
nb_execution_mode = "cache"
nb_execution_cache_path = str(CACHE / "jupyter-cache")
nb_execution_timeout = 300
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_kernel_rgx_aliases = {".*": KERNEL}
nb_merge_streams = True

# --- autodoc + numpydoc ---------------------------------------------------------------------
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"  # numpydoc's Parameters sections give the types
autodoc_class_signature = "separated"
add_module_names = False
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
numpydoc_class_members_toctree = False

# --- our extensions -------------------------------------------------------------------------
gabor_schema_dir = str(ROOT / "designer" / "schema")
gabor_presets_dir = str(ROOT / "presets")
gabor_gallery_dir = str(CACHE / "gallery")
gabor_gallery_size = 256
gabor_bench_results = str(DOCS / "benchmarks" / "results.jsonl")


def _module_headings_to_rubrics(
    app: Any, what: str, name: str, obj: object, options: object, lines: list[str]
) -> None:
    """Turn the underlined headings of a module docstring into rubrics, in place.

    Module docstrings use headings (``Units``, ``Errors``, ``Public names``, ...) to structure
    their text; as sections inside autodoc's output they would become document sections with
    clashing labels. Runs after numpydoc (which has already made its own sections rubrics).
    """
    if what != "module":
        return
    out: list[str] = []
    index = 0
    while index < len(lines):
        line = lines[index]
        following = lines[index + 1] if index + 1 < len(lines) else ""
        underline = following.strip()
        if (
            line.strip()
            and not line.startswith(" ")
            and len(underline) >= len(line.strip())
            and set(underline) <= set("-=~^")
            and len(set(underline)) == 1
        ):
            out.extend([f".. rubric:: {line.strip()}", ""])
            index += 2
            continue
        out.append(line)
        index += 1
    lines[:] = out


def _notebook_outputs_in_cache(app: Any) -> None:
    """Write myst-nb's notebook outputs under CACHE, not beside ``site/`` (the repository root).

    myst-nb puts them in ``<outdir>/../jupyter_execute`` and has no setting for it; this runs
    after its own ``builder-inited`` handler and moves the folder.
    """
    app.env.mystnb_config = app.env.mystnb_config.copy(output_folder=str(CACHE / "jupyter_execute"))


def setup(app: Any) -> None:
    """Project hooks, run after the extensions' own (priority 600)."""
    app.connect("autodoc-process-docstring", _module_headings_to_rubrics, priority=600)
    app.connect("builder-inited", _notebook_outputs_in_cache, priority=600)


# Every public function and method documented here has a docstring (GL08), a Returns section
# when it returns something (RT01) and every parameter described (PR01). Classes whose fields
# are their parameters (dataclasses, pydantic models) describe them under Attributes instead.
numpydoc_validation_checks = {"GL08", "RT01", "PR01"}
numpydoc_validation_exclude = {
    r"\.__init__$",  # dataclass and pydantic constructors: the class documents its fields
    r"\.model_post_init$",  # pydantic's hook that sets private attributes (NoiseSpec.source)
    r"\.NormalConvention$",  # a typing.Literal alias (its doc comment is shown)
    # classes whose constructor parameters are their fields, listed under Attributes
    r"^designer\.spec\.(NoiseSpec|Animation|Colormap|Displacement|Kernel|Material|Output|Region"
    r"|View|SpecProblem)$",
    r"^designer\.animation\.Motion$",
    r"^designer\.spectrum\.(SpectrumReport|LocalCheck)$",
    r"^designer\.params\.(NoiseParams|PixelFilter|RegionTable|SampleGrid)$",
    r"^designer\.reference\.Impulses$",
    r"^designer\.fields\.(FieldSampler|VariationTables)$",
    r"^designer\.spec\.(FieldSpec|Variation)$",
    r"^designer\.gpu\.(ShaderError|ShaderSource)$",
    r"^designer\.export\.ExportTarget$",
    r"^designer\.baking\.(BakeResult|BakedMaps)$",
    r"^designer\.gallery\.(GalleryResult|PresetResult|SheetLayout)$",
    r"^designer\.material\.(MappingSetup|Mesh|MeshSamples|OrbitCamera|PreviewFrame"
    r"|TessellatedVertices)$",
}
