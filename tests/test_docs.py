"""The documentation site: it builds without a warning, and every page works in a browser.

One build of the whole site (``sphinx-build -W --keep-going``, as ``make docs``) into a
temporary directory, with a fresh cache (``GABOR_DOCS_CACHE``): the notebooks are executed and
the gallery rendered from scratch, so this is what a clean clone's ``make docs`` does. Then
headless Chromium (Debian's ``chromium`` driven by Playwright, as in
``test_gallery_browser.py``) opens every HTML page from ``file://`` with every other request
refused, and the tests fail on

- a console error or an uncaught exception on any page,
- a request that fails or leaves the machine (the site must work offline),
- an image that does not load (``naturalWidth`` 0),
- an internal link to a missing file, or to a missing ``#fragment`` of an existing page;

and check the generated pages against their sources, walked here independently of the
extensions that made them: the spec reference names every field of the newest JSON Schema
(with a description and the right "since" version), the CLI page every command and option of
the typer app, the API pages every public name, the guide a page per GUI panel, the notebook
pages their figures, the gallery a section per preset with its images, the benchmarks page a
table per machine and date with every figure of ``docs/benchmarks/results.jsonl``.

The README is the front page (no build needed for these checks): at most 250 lines, a first
screen with the picture and exactly two commands (``make run``, ``make test``), a section per
main use, and every relative link resolving on GitHub, to a file that exists and, for a
``#fragment``, to a heading of that file.

The build (about 4 minutes on the 2-core machine, most of it the gallery's renders and the
notebooks) makes this a slow test; its time is written to
``out/test-artifacts/docs-build.txt``.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from html import unescape
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit

import pytest
import typer
from test_bench_records import record
from test_gallery_browser import CHROMIUM_ARGS, _artifacts, _chromium

import designer
import designer.cli

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
SCHEMA_DIR = ROOT / "designer" / "schema"
PUBLIC_MODULES = (
    "designer.spec",
    "designer.spectrum",
    "designer.normalization",
    "designer.fields",
    "designer.params",
    "designer.reference",
    "designer.gpu",
    "designer.export",
    "designer.baking",
    "designer.tiling",
    "designer.gallery",
    "designer.material",
    "designer.colormap",
    "designer.imageio",
    "designer.prng",
    "designer.atomic",
)
"""The modules of the API reference (docs/api/index.md says why these)."""

pytestmark = pytest.mark.slow


def sphinx_build(source: Path, out: Path, cache: Path) -> subprocess.CompletedProcess[str]:
    """``sphinx-build -W --keep-going -b html`` of ``source`` into ``out``, in a subprocess."""
    env = dict(os.environ, GABOR_DOCS_CACHE=str(cache))
    command = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html"]
    command += ["-d", str(cache / "doctrees"), str(source), str(out)]
    return subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, check=False)


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The whole site, built once from scratch; fails with sphinx's output on any warning."""
    work = tmp_path_factory.mktemp("docs")
    start = time.perf_counter()
    proc = sphinx_build(DOCS, work / "site", work / "cache")
    seconds = time.perf_counter() - start
    load = os.getloadavg()
    (_artifacts() / "docs-build.txt").write_text(
        f"full docs build: {seconds:.1f} s (load average {load[0]:.1f} {load[1]:.1f})\n",
        encoding="utf-8",
    )
    assert proc.returncode == 0, f"sphinx-build failed:\n{proc.stdout[-6000:]}\n{proc.stderr}"
    # the repository is left as it was: no outputs beside the notebooks or in the sources
    assert not (ROOT / "jupyter_execute").exists()
    return work / "site"


# --------------------------------------------------------------------------------------------
# Every page in a browser


@dataclass
class Page:
    """What the browser saw of one page."""

    url: str
    ids: set[str] = field(default_factory=set)
    links: list[str] = field(default_factory=list)
    images: list[dict[str, Any]] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    formulas: int = 0
    typeset: int = 0


@dataclass
class Crawl:
    """Every page of the site, and the requests that failed or were refused."""

    pages: dict[Path, Page]
    refused: list[str]
    failed: list[str]


def _collect(page: Any) -> dict[str, Any]:
    result: dict[str, Any] = page.evaluate(
        """() => ({
            ids: Array.from(document.querySelectorAll('[id]')).map(e => e.id),
            names: Array.from(document.querySelectorAll('a[name]')).map(e => e.name),
            links: Array.from(document.querySelectorAll('a[href]')).map(a => a.href),
            images: Array.from(document.images).map(i => ({
                src: i.getAttribute('src'), width: i.naturalWidth, complete: i.complete})),
        })"""
    )
    return result


@pytest.fixture(scope="module")
def crawl(site: Path) -> Crawl:
    """Open every HTML page of ``site`` in headless Chromium, offline."""
    from playwright import sync_api

    executable = _chromium()
    assert executable is not None, "no Chromium (Debian package 'chromium'; .ci/system-deps.sh)"
    pages: dict[Path, Page] = {}
    refused: list[str] = []
    failed: list[str] = []

    def route(request_route: Any) -> None:
        if request_route.request.url.startswith("file://"):
            request_route.continue_()
        else:
            refused.append(request_route.request.url)
            request_route.abort()

    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        try:
            context = browser.new_context(viewport={"width": 1280, "height": 900})
            context.route("**/*", route)
            page = context.new_page()
            current: list[Page] = []
            page.on(
                "console",
                lambda message: (
                    current[-1].errors.append(f"console: {message.text}")
                    if message.type == "error"
                    else None
                ),
            )
            page.on("pageerror", lambda error: current[-1].errors.append(f"exception: {error}"))
            page.on("requestfailed", lambda request: failed.append(request.url))
            for path in sorted(site.rglob("*.html")):
                record = Page(url=path.resolve().as_uri())
                current.append(record)
                page.goto(record.url, wait_until="load")
                page.wait_for_function(
                    "Array.from(document.images).every(image => image.complete)",
                    timeout=30_000,
                )
                record.formulas = page.evaluate("document.querySelectorAll('.math').length")
                if record.formulas:  # MathJax typesets them asynchronously
                    record.typeset = page.evaluate(
                        """() => window.MathJax.startup.promise.then(
                            () => document.querySelectorAll('.math mjx-container').length)"""
                    )
                data = _collect(page)
                record.ids = set(data["ids"]) | set(data["names"])
                record.links = data["links"]
                record.images = data["images"]
                pages[path.resolve()] = record
            context.close()
        finally:
            browser.close()
    return Crawl(pages, refused, failed)


def test_every_page_loads_offline_without_errors(site: Path, crawl: Crawl) -> None:
    assert len(crawl.pages) >= 30  # every source page (and the index pages) was built
    assert crawl.refused == [], "the site asked for something beyond file://"
    assert crawl.failed == []
    errors = {str(path.relative_to(site)): p.errors for path, p in crawl.pages.items() if p.errors}
    assert errors == {}


def test_formulas_are_typeset_offline(site: Path, crawl: Crawl) -> None:
    pages = {str(path.relative_to(site)): p for path, p in crawl.pages.items() if p.formulas}
    assert "api/spectrum.html" in pages  # its docstrings have ``.. math::`` blocks
    untypeset = {
        name: (p.formulas, p.typeset) for name, p in pages.items() if p.typeset < p.formulas
    }
    assert untypeset == {}


def test_every_image_loads(site: Path, crawl: Crawl) -> None:
    broken = [
        (str(path.relative_to(site)), image["src"])
        for path, page in crawl.pages.items()
        for image in page.images
        if not image["complete"] or image["width"] == 0
    ]
    assert broken == []
    assert sum(len(page.images) for page in crawl.pages.values()) >= 60


def test_no_broken_internal_link(site: Path, crawl: Crawl) -> None:
    broken = []
    checked = 0
    for path, page in crawl.pages.items():
        for link in page.links:
            parts = urlsplit(link)
            if parts.scheme != "file":
                continue  # external links are not followed (the site only points at them)
            target = Path(unquote(parts.path)).resolve()
            checked += 1
            if not target.exists():
                broken.append((str(path.relative_to(site)), link))
            elif parts.fragment and target.suffix == ".html":
                ids = crawl.pages[target].ids if target in crawl.pages else set()
                if unquote(parts.fragment) not in ids:
                    broken.append((str(path.relative_to(site)), link))
    assert broken == []
    assert checked > 500


# --------------------------------------------------------------------------------------------
# The generated pages against their sources


def _resolve(schema: dict[str, Any], root: dict[str, Any]) -> dict[str, Any]:
    while "$ref" in schema:
        target: Any = root
        for part in schema["$ref"].removeprefix("#/").split("/"):
            target = target[part]
        schema = {**target, **{k: v for k, v in schema.items() if k != "$ref"}}
    return schema


def schema_fields(root: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Every field path of a schema (``kernel.bandwidth``, ``regions[].frequency``)."""
    found: dict[str, dict[str, Any]] = {}
    stack: list[tuple[str, dict[str, Any]]] = [("", root)]
    while stack:
        prefix, obj = stack.pop()
        for name, sub in obj.get("properties", {}).items():
            path = f"{prefix}.{name}" if prefix else name
            resolved = _resolve(sub, root)
            found[path] = resolved
            if "properties" in resolved:
                stack.append((path, resolved))
            items = resolved.get("items")
            if isinstance(items, dict) and "properties" in _resolve(items, root):
                stack.append((f"{path}[]", _resolve(items, root)))
    return found


def schemas() -> dict[int, dict[str, Any]]:
    found = {}
    for path in SCHEMA_DIR.glob("noise-spec-v*.schema.json"):
        version = int(re.search(r"v(\d+)\.schema", path.name).group(1))  # type: ignore[union-attr]
        found[version] = json.loads(path.read_text(encoding="utf-8"))
    return found


def _page(site: Path, name: str) -> str:
    """The built HTML of one page (read with regexes keyed on the ids the extensions set)."""
    return (site / name).read_text(encoding="utf-8")


def _text(html: str) -> str:
    """The text of an HTML fragment, whitespace collapsed, heading permalinks removed."""
    html = re.sub(r'<a class="headerlink".*?</a>', "", html, flags=re.S)
    return " ".join(unescape(re.sub(r"<[^>]+>", " ", html)).split())


def _rows(html: str, table_class: str) -> list[tuple[str, list[str]]]:
    """(row id, cell texts) of every body row of the tables with ``table_class``."""
    rows = []
    for table in re.findall(
        rf'<table class="[^"]*{table_class}[^"]*".*?</table>', html, flags=re.S
    ):
        for row_id, body in re.findall(r'<tr[^>]*id="([^"]*)"[^>]*>(.*?)</tr>', table, re.S):
            cells = [_text(cell) for cell in re.findall(r"<td[^>]*>(.*?)</td>", body, re.S)]
            rows.append((row_id, cells))
    return rows


def test_spec_reference_names_every_field_of_the_current_schema(site: Path) -> None:
    versions = schemas()
    newest = max(versions)
    fields = schema_fields(versions[newest])
    assert {"kernel.bandwidth", "regions[].frequency", "view.periodic"} <= set(fields)
    page = _page(site, "spec-reference.html")
    rows = {cells[0]: cells for _, cells in _rows(page, "gabor-spec-table")}
    assert set(rows) == set(fields), "the page's fields are not the schema's"
    for path, schema in fields.items():
        cells = rows[path]
        since = min(v for v, s in versions.items() if path in schema_fields(s))
        assert cells[5] == f"v{since}", path
        assert cells[6] == " ".join(schema["description"].split()), path
        if "default" in schema and not isinstance(schema["default"], dict):
            assert cells[3] == json.dumps(schema["default"]), path
    # spot checks of what the columns mean, for fields whose facts are known
    assert rows["view.periodic"][5] == "v3"
    assert rows["material"][5] == "v2"
    assert rows["kernel.truncation"][4] == "> 0, <= 0.5"
    assert rows["regions[].frequency"][2] == "cycles / noise unit"
    assert rows["regions"][4] == "1 to 16 items"


def _commands() -> dict[str, Any]:
    group: Any = typer.main.get_command(designer.cli.app)
    context = group.context_class(group, info_name="gabor-designer")
    return {name: group.get_command(context, name) for name in group.list_commands(context)}


def test_cli_page_names_every_command_and_option(site: Path) -> None:
    html = _page(site, "cli.html")
    commands = _commands()
    assert {"render", "validate", "gallery", "gui", "bake", "export"} <= set(commands)
    for name, command in commands.items():
        match = re.search(
            rf'<section id="cli-{name}">(.*?)(?=<section id="cli-|</article>)', html, re.S
        )
        assert match, f"no section for command {name}"
        section = match.group(1)
        heading = re.search(r"<h2>(.*?)</h2>", section, re.S)
        assert heading and f"gabor-designer {name}" in _text(heading.group(1))
        shown = " ".join(
            _text(cell)
            for cell in re.findall(
                r'<code class="[^"]*gabor-cli-param[^"]*">(.*?)</code>', section, re.S
            )
        )
        for parameter in command.params:
            names = parameter.opts + parameter.secondary_opts
            if parameter.param_type_name == "argument":
                record = parameter.get_help_record(command.context_class(command))
                label = record[0].split()[0]  # "SPEC", "SPEC...", "[SPEC]"
                assert label in shown, f"{name}: argument {label} is not on the page"
            else:
                for option in names:
                    assert option in shown, f"{name}: {option} is not on the page"
            if getattr(parameter, "help", None):
                words = " ".join(parameter.help.split())[:40]
                assert words in _text(section), f"{name}: help of {names}"


def test_api_pages_document_every_public_name(site: Path) -> None:
    import importlib

    documented: set[str] = set()
    for path in (site / "api").glob("*.html"):
        html = _page(site, f"api/{path.name}")
        documented |= set(re.findall(r'<dt class="sig[^"]*" id="([^"]+)"', html))
    expected = {f"designer.{name}" for name in designer.__all__} - {
        "designer.NoiseSpec",  # documented once, in designer.spec
        "designer.SpecError",
    }
    for module_name in PUBLIC_MODULES:
        module = importlib.import_module(module_name)
        assert (site / "api" / f"{module_name.removeprefix('designer.')}.html").exists()
        expected |= {f"{module_name}.{name}" for name in module.__all__}
    missing = sorted(expected - documented)
    assert missing == []
    private = sorted(name for name in documented if re.search(r"\._(?!_)", name))
    assert private == []


def test_guide_has_a_page_per_panel(site: Path) -> None:
    panels = sorted(
        path.stem
        for path in (ROOT / "designer" / "gui" / "panels").glob("*.py")
        if path.stem != "__init__"
    )
    assert "spectrum_canvas" in panels
    missing = [name for name in panels if not (site / "guide" / "panels" / f"{name}.html").exists()]
    assert missing == [], "a panel without a page in docs/guide/panels/"
    index = _page(site, "guide/index.html")
    for name in panels:
        assert f'href="panels/{name}.html"' in index, f"guide index does not link {name}"


def test_notebook_pages_show_their_figures(site: Path, crawl: Crawl) -> None:
    notebooks = sorted((ROOT / "notebooks").glob("*.ipynb"))
    assert len(notebooks) == 3
    for notebook in notebooks:
        page = crawl.pages[(site / "notebooks" / f"{notebook.stem}.html").resolve()]
        figures = [image for image in page.images if image["src"].startswith("../_images/")]
        assert figures, f"{notebook.name}: no executed figure on its page"
        assert all(image["width"] > 100 for image in figures)


def test_gallery_shows_every_preset(site: Path, crawl: Crawl) -> None:
    presets = sorted((ROOT / "presets").glob("*.json"))
    html = _page(site, "gallery.html")
    sections = re.findall(r'<section id="preset-([^"]+)">(.*?)</section>', html, re.S)
    assert len(sections) == len(presets)
    names = {designer.load_spec(path).name for path in presets}
    headings = [re.search(r"<h2>(.*?)</h2>", body, re.S) for _, body in sections]
    assert {_text(h.group(1)) for h in headings if h} == names
    for _, body in sections:
        images = re.findall(r'<img[^>]*src="([^"]+)"', body)
        assert len(images) >= 2  # the noise and its spectra
    page = crawl.pages[(site / "gallery.html").resolve()]
    assert len(page.images) >= 2 * len(presets)


def test_benchmarks_page_has_a_table_per_machine_and_date(site: Path) -> None:
    tables = record.benchmark_tables(record.read_records(record.RESULTS))
    html = _page(site, "benchmarks.html")
    sections = dict(re.findall(r'<section id="(bench-[^"]+)">(.*?)</section>', html, re.S))
    assert list(sections) == [f"bench-{table.key}" for table in tables]  # newest first
    for table in tables:
        body = sections[f"bench-{table.key}"]
        heading = re.search(r"<h3>(.*?)</h3>", body, re.S)
        assert heading and _text(heading.group(1)) == f"{table.date}: {table.machine}"
        rows = _rows(body, "gabor-bench-table")
        runs = [cells for row_id, cells in rows if "-run-" in row_id]
        assert [cells[0].split(":")[0].strip() for cells in runs] == [
            entry.script for entry in table.records
        ]
        shown = [cells for row_id, cells in rows if "-run-" not in row_id]
        assert shown == [
            [figure.name, figure.shown(), figure.unit]
            for entry in table.records
            for figure in entry.figures
        ]
    figures = sum(len(entry.figures) for entry in record.read_records(record.RESULTS))
    assert sum(len(table.rows()) for table in tables) == figures


# --------------------------------------------------------------------------------------------
# The README: the front page, its links valid on GitHub

README = ROOT / "README.md"
MAIN_USES = (
    "Design in the GUI",
    "Render, check and build galleries on the command line",
    "Export shaders",
    "Bake texture sets",
    "Python API",
    "Scale-out",
)
"""The README's sections, one screen each, one per main use of the tool."""


def _markdown_headings(text: str) -> list[tuple[int, str]]:
    """(level, title) of every ATX heading outside code fences."""
    headings, fenced = [], False
    for line in text.splitlines():
        if line.lstrip().startswith(("```", "~~~", ":::")):
            fenced = not fenced
        elif not fenced and (match := re.match(r"^(#{1,6}) (.+)$", line)):
            headings.append((len(match.group(1)), match.group(2).strip()))
    return headings


def github_slug(title: str) -> str:
    """The anchor GitHub gives a heading: lower case, punctuation dropped, spaces as hyphens."""
    return re.sub(r"[^\w\- ]", "", title.lower()).replace(" ", "-")


def _links(text: str) -> list[str]:
    """The targets of every Markdown link and image outside code (fenced, indented, inline)."""
    text = re.sub(r"(?ms)^```.*?^```", "", text)
    text = re.sub(r"(?m)^    .*$", "", text)
    text = re.sub(r"`[^`\n]*`", "", text.replace("[`", "[").replace("`](", "]("))
    return re.findall(r"\]\(([^)\s]+)\)", text)


def test_readme_is_a_front_page() -> None:
    text = README.read_text(encoding="utf-8")
    lines = text.splitlines()
    assert len(lines) <= 250
    first_heading = next(i for i, line in enumerate(lines) if line.startswith("## "))
    first_screen = lines[:first_heading]
    commands = [line.split("#")[0].strip() for line in first_screen if line.startswith("    ")]
    assert commands == ["make run", "make test"]
    assert not any("`make " in line for line in first_screen), "a third command"
    assert "![the designer window](docs/images/gui.png)" in first_screen
    sections = re.split(r"(?m)^## ", text)[1:]
    titles = [section.splitlines()[0] for section in sections]
    assert set(MAIN_USES) <= set(titles)
    for section in sections:
        if section.splitlines()[0] in MAIN_USES:
            assert len(section.splitlines()) <= 50, section.splitlines()[0]  # one screen
            assert "](docs/" in section, f"{section.splitlines()[0]}: no link to its docs page"


def test_readme_links_resolve_on_github() -> None:
    text = README.read_text(encoding="utf-8")
    own = {github_slug(title) for _, title in _markdown_headings(text)}
    checked, broken = 0, []
    for target in _links(text):
        if re.match(r"^[a-z]+:", target):
            continue  # https://, mailto:: not followed
        path, _, fragment = target.partition("#")
        checked += 1
        if not path:
            if fragment not in own:
                broken.append(target)
            continue
        file = (ROOT / path).resolve()
        if not file.exists():
            broken.append(target)
        elif fragment:
            headings = _markdown_headings(file.read_text(encoding="utf-8"))
            if fragment not in {github_slug(title) for _, title in headings}:
                broken.append(target)
    assert broken == []
    assert checked >= 30


def test_readme_sections_moved_to_pages_that_exist() -> None:
    """Each section the README had before it became a front page lives on a docs page."""
    pages = {
        "the designer": "guide/index.md",
        "noise specs": "spec-reference.md",
        "what the numbers mean": "algorithm.md",
        "command line": "cli.md",
        "scale-out": "scale-out.md",
        "tileable noise and texture sets": "tileable.md",
        "anti-aliasing": "antialiasing.md",
        "phasor outputs": "phasor.md",
        "noise by example": "noise-by-example.md",
        "python api": "getting-started.md",
        "exported shaders": "export.md",
        "how to read the figures": "algorithm.md",
        "normalisation": "algorithm.md",
        "noise on 3d objects": "materials.md",
        "benchmarks": "benchmarks.md",
        "layout and development": "development.md",
        "same spec, same pixels": "development.md",
    }
    index = (DOCS / "index.md").read_text(encoding="utf-8")
    for topic, page in pages.items():
        assert (DOCS / page).is_file(), topic
        if "/" not in page:
            assert f"\n{page.removesuffix('.md')}\n" in index, f"{page} is not in the toctree"


# --------------------------------------------------------------------------------------------
# The spec reference's extension on a schema with a field added later


def _schema_project(work: Path, description: str | None) -> tuple[Path, Path]:
    """A minimal Sphinx project whose only page is the spec reference of a schema v(N+1).

    v(N+1) is the newest committed schema with a field ``kernel.sharpness`` added (with
    ``description``, or none).
    """
    schema_dir = work / "schema"
    schema_dir.mkdir()
    versions = schemas()
    for version, schema in versions.items():
        (schema_dir / f"noise-spec-v{version}.schema.json").write_text(json.dumps(schema))
    newest = max(versions)
    added = json.loads(json.dumps(versions[newest]))
    sharpness: dict[str, Any] = {"type": "number", "default": 1.0, "minimum": 0}
    if description is not None:
        sharpness["description"] = description
    added["$defs"]["Kernel"]["properties"]["sharpness"] = sharpness
    (schema_dir / f"noise-spec-v{newest + 1}.schema.json").write_text(json.dumps(added))
    source = work / "src"
    source.mkdir()
    (source / "conf.py").write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(DOCS / '_ext')!r})\n"
        "extensions = ['myst_parser', 'gabor_spec_reference']\n"
        f"gabor_schema_dir = {str(schema_dir)!r}\n",
        encoding="utf-8",
    )
    (source / "index.md").write_text("# Spec\n\n```{spec-reference}\n```\n", encoding="utf-8")
    return source, work / "out"


@pytest.mark.parametrize("described", [True, False], ids=["described", "undocumented"])
def test_a_field_added_later_appears_or_fails_the_build(tmp_path: Path, described: bool) -> None:
    description = "Edge sharpness, per noise unit." if described else None
    source, out = _schema_project(tmp_path, description)
    proc = sphinx_build(source, out, tmp_path / "cache")
    newest = max(schemas()) + 1
    if described:
        assert proc.returncode == 0, proc.stderr
        rows = {cells[0]: cells for _, cells in _rows(_page(out, "index.html"), "gabor-spec-table")}
        assert rows["kernel.sharpness"][5] == f"v{newest}"
        assert rows["kernel.sharpness"][2] == "1 / noise unit"
        assert rows["kernel.bandwidth"][5] == "v1"
    else:
        assert proc.returncode != 0
        assert "kernel.sharpness" in proc.stderr and "no description" in proc.stderr
