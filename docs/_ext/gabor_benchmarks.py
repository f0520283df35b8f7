"""Sphinx extension: the benchmark figures, one table per machine and date, from the records.

The directive ``benchmark-tables`` (no arguments) reads the results file
``gabor_bench_results`` (default ``docs/benchmarks/results.jsonl``), which the scripts of
``bench/`` append to (``bench/record.py``), and writes one section per machine and date,
newest date first: a table of every figure of that day's runs on that machine, run by run: a
row naming the script and the run's conditions (time, GL renderer, load average, notes,
source), then a row per figure (figure, value, unit).

The records are read by ``bench/record.py`` itself, loaded from its file, so the page and the
scripts share one definition of the format. A line that is not a valid record is a build
warning (an error with ``-W``) that names the file and the line. The page depends on the
results file: a record appended is shown by the next build.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)

ROOT = Path(__file__).resolve().parents[2]
RECORD_MODULE = ROOT / "bench" / "record.py"
COLUMNS = ("figure", "value", "unit")
WIDTHS = (60, 16, 14)


def record_module() -> ModuleType:
    """``bench/record.py``, loaded from its file as ``gabor_bench_record`` (once)."""
    name = "gabor_bench_record"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, RECORD_MODULE)
        assert spec is not None and spec.loader is not None, RECORD_MODULE
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # before exec: its dataclasses look their module up
        spec.loader.exec_module(module)
    return sys.modules[name]


def _cell(text: str) -> nodes.entry:
    entry = nodes.entry()
    entry += nodes.paragraph(text=text)
    return entry


def _run_row(entry: Any, row_id: str, conditions: str) -> nodes.row:
    """The row that opens a run: the script in bold, then its conditions, across the table."""
    cell = nodes.entry(morecols=len(COLUMNS) - 1)
    text = nodes.paragraph()
    text += nodes.strong(text=entry.script)
    if conditions:
        text += nodes.Text(f": {conditions}")
    cell += text
    row = nodes.row(ids=[row_id], classes=["gabor-bench-run"])
    row += cell
    return row


def _table(table: Any, conditions: Any) -> nodes.table:
    """The docutils table of one ``BenchmarkTable``: per run a row ``bench-<key>-run-<i>``,
    then its figures, rows ``bench-<key>-<n>`` (numbered through the table)."""
    node = nodes.table(classes=["gabor-bench-table"])
    group = nodes.tgroup(cols=len(COLUMNS))
    node += group
    for width in WIDTHS:
        group += nodes.colspec(colwidth=width)
    head = nodes.thead()
    group += head
    header = nodes.row()
    for name in COLUMNS:
        header += _cell(name)
    head += header
    body = nodes.tbody()
    group += body
    number = 0
    for run, entry in enumerate(table.records, start=1):
        body += _run_row(entry, f"bench-{table.key}-run-{run}", conditions(entry))
        for figure in entry.figures:
            number += 1
            row = nodes.row(ids=[f"bench-{table.key}-{number}"])
            for text in (figure.name, figure.shown(), figure.unit):
                row += _cell(text)
            body += row
    return node


class BenchmarkTables(SphinxDirective):
    """``.. benchmark-tables::``: a section and a table per machine and date."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        self.env.note_dependency(__file__)
        self.env.note_dependency(str(RECORD_MODULE))
        record = record_module()
        path = Path(self.config.gabor_bench_results or record.RESULTS)
        self.env.note_dependency(str(path))
        try:
            records = record.read_records(path)
        except (OSError, record.RecordError) as error:
            logger.warning("benchmark records: %s", error, location=self.get_location())
            return []
        result: list[nodes.Node] = []
        for table in record.benchmark_tables(records):
            section = nodes.section(ids=[f"bench-{table.key}"])
            section += nodes.title(text=f"{table.date}: {table.machine}")
            scripts = sorted({entry.script for entry in table.records})
            runs = len(table.records)
            section += nodes.paragraph(
                text=f"{runs} run{'s' if runs > 1 else ''} of {', '.join(scripts)}."
            )
            section += _table(table, record.conditions)
            result.append(section)
        return result


def setup(app: Sphinx) -> dict[str, Any]:
    """Register the ``benchmark-tables`` directive and its ``gabor_bench_results`` setting."""
    app.add_config_value("gabor_bench_results", "", "env")
    app.add_directive("benchmark-tables", BenchmarkTables)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
