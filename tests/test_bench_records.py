"""Benchmark records: the writer the bench scripts call, the reader, and the page's tables.

``bench/record.py`` appends one JSON line per run to a results file; the documentation's
benchmarks page renders that file as one table per machine and date (``docs/_ext/
gabor_benchmarks.py``). Checked here: a record appended is read back as written and shows up
as a row of the right machine's and date's table (in Python, and in the HTML of a small Sphinx
project using the extension); a malformed line is an error naming the file and the line; the
committed results file is valid and every bench script writes a record.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "bench"
EXTENSIONS = ROOT / "docs" / "_ext"


def _load(name: str, path: Path) -> ModuleType:
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


record = _load("gabor_bench_record", BENCH / "record.py")  # the name the extension uses


def _figures() -> list[tuple[str, Any, str]]:
    return [
        ("isotropic 512², GPU", 8.123456, "Msamples/s"),
        ("drag frame time, runs", [31.3, 29.0], "ms"),
        ("empty window", {"low": 4.5, "high": 6.4}, "ms"),
    ]


def test_an_appended_record_reads_back_as_written(tmp_path: Path) -> None:
    results = tmp_path / "results.jsonl"
    record.append_record("bench/bench_x.py", _figures(), gl_renderer="llvmpipe", path=results)
    record.append_record("bench_y.py", [("t", 1.5, "s")], notes="quiet", path=results)
    lines = results.read_text(encoding="utf-8").splitlines()
    assert len(lines) == 2  # appended, one line each
    first, second = record.read_records(results)
    assert (first.script, second.script) == ("bench_x.py", "bench_y.py")
    assert first.line == 1 and second.line == 2
    assert re.fullmatch(r"\d{4}-\d{2}-\d{2}", first.date)
    assert re.fullmatch(r"\d{2}:\d{2}:\d{2}Z", first.time)
    assert first.machine["cores"] == os.cpu_count()
    assert first.machine["cpu"] == record.cpu_model()
    assert first.gl_renderer == "llvmpipe" and second.gl_renderer is None
    assert second.notes == "quiet"
    assert [(f.name, f.value, f.unit) for f in first.figures] == [
        ("isotropic 512², GPU", 8.123, "Msamples/s"),  # 4 significant digits kept
        ("drag frame time, runs", [31.3, 29.0], "ms"),
        ("empty window", {"low": 4.5, "high": 6.4}, "ms"),
    ]
    assert [f.shown() for f in first.figures] == ["8.123", "31.3 / 29", "4.5-6.4"]


def test_the_environment_variable_redirects_records(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    scratch = tmp_path / "scratch" / "results.jsonl"
    monkeypatch.setenv(record.RESULTS_VARIABLE, str(scratch))
    assert record.append_record("bench_z.py", [("t", 2.0, "s")]) == scratch
    assert [r.script for r in record.read_records()] == ["bench_z.py"]


def _line(script: str, date: str, cpu: str, figures: list[dict[str, Any]]) -> str:
    data = {"script": script, "date": date, "machine": {"cpu": cpu, "cores": 4}}
    return json.dumps({**data, "figures": figures})


def test_a_record_is_a_row_of_its_machine_and_date_table(tmp_path: Path) -> None:
    results = tmp_path / "results.jsonl"
    figure = [{"name": "old", "value": 1.0, "unit": "s"}]
    results.write_text(
        _line("bench_a.py", "2026-12-12", "CPU A", figure)
        + "\n\n"  # a blank line is skipped
        + _line("bench_a.py", "2026-12-15", "CPU A", figure)
        + "\n"
        + _line("bench_b.py", "2026-12-15", "CPU B", figure)
        + "\n",
        encoding="utf-8",
    )
    record.append_record("bench_c.py", [("fresh figure", 3.25, "Msamples/s")], path=results)
    tables = record.benchmark_tables(record.read_records(results))
    today = record.read_records(results)[-1].date
    here = record.machine_label(record.this_machine())
    keys = [(table.date, table.machine) for table in tables]
    assert len(keys) == len(set(keys))  # one table per machine and date
    assert ("2026-12-15", "CPU A, 4 cores") in keys and ("2026-12-15", "CPU B, 4 cores") in keys
    assert keys[0] == (today, here)  # newest date first
    fresh = tables[0]
    assert ("bench_c.py", "fresh figure", "3.25", "Msamples/s") in [r[:4] for r in fresh.rows()]
    for table in tables[1:]:
        assert "fresh figure" not in [row[1] for row in table.rows()]
    older = next(t for t in tables if (t.date, t.machine) == ("2026-12-12", "CPU A, 4 cores"))
    assert [row[:4] for row in older.rows()] == [("bench_a.py", "old", "1", "s")]


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("{not json", "not JSON"),
        ("[1, 2]", "a record is a JSON object"),
        ('{"script": "b.py", "date": "2026-12-15", "machine": {}}', "missing key 'figures'"),
        (_line("b.py", "15.12.2026", "c", [{"name": "x", "value": 1, "unit": "s"}]), "date"),
        (_line("b.py", "2026-12-15", "c", []), "at least one figure"),
        (_line("b.py", "2026-12-15", "c", [{"name": "x", "value": "fast", "unit": ""}]), "value"),
        (_line("b.py", "2026-12-15", "c", [{"name": "x", "value": 1}]), "figures[0]"),
    ],
    ids=["not-json", "not-object", "no-figures", "bad-date", "empty", "bad-value", "no-unit"],
)
def test_a_malformed_line_names_the_file_and_line(tmp_path: Path, text: str, reason: str) -> None:
    results = tmp_path / "results.jsonl"
    good = _line("ok.py", "2026-12-15", "c", [{"name": "x", "value": 1, "unit": "s"}])
    results.write_text(f"{good}\n{text}\n{good}\n", encoding="utf-8")
    with pytest.raises(record.RecordError) as caught:
        record.read_records(results)
    message = str(caught.value)
    assert message.startswith(f"{results}:2: "), message
    assert reason in message, message


def test_the_committed_results_file_is_valid() -> None:
    records = record.read_records(record.RESULTS)
    assert record.RESULTS == ROOT / "docs" / "benchmarks" / "results.jsonl"
    transcribed = [r for r in records if r.source]
    assert len(transcribed) >= 20  # the README's historical figures, transcribed once
    assert {r.date for r in transcribed} == {"2026-12-12", "2026-12-15"}
    scripts = {r.script for r in records}
    expected = {p.name for p in BENCH.glob("bench_*.py")}
    assert scripts == expected, "a bench script without a record of its figures"


def test_every_bench_script_appends_a_record() -> None:
    for path in sorted(BENCH.glob("bench_*.py")):
        text = path.read_text(encoding="utf-8")
        assert re.search(r"^from record import .*\bappend_record\b", text, re.M), path.name
        assert re.search(r"\bappend_record\(\s*__file__,", text), path.name


# --------------------------------------------------------------------------------------------
# The extension, in a small Sphinx project


def _project(work: Path, results: Path) -> tuple[Path, Path]:
    source = work / "src"
    source.mkdir()
    (source / "conf.py").write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(EXTENSIONS)!r})\n"
        "extensions = ['myst_parser', 'gabor_benchmarks']\n"
        f"gabor_bench_results = {str(results)!r}\n",
        encoding="utf-8",
    )
    (source / "index.md").write_text(
        "# Benchmarks\n\n## Figures\n\n```{benchmark-tables}\n```\n", encoding="utf-8"
    )
    return source, work / "out"


def _build(source: Path, out: Path) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "-q"]
    command += ["-d", str(out / ".doctrees"), str(source), str(out)]
    return subprocess.run(command, capture_output=True, text=True, check=False, cwd=ROOT)


def _tables(html: str) -> dict[str, list[list[str]]]:
    """Section id -> cell texts of each body row of its benchmark table (a run's row has one
    cell: the script and its conditions; a figure's row three: figure, value, unit)."""
    found = {}
    for section_id, body in re.findall(
        r'<section id="(bench-[^"]+)">(.*?)</section>', html, flags=re.S
    ):
        rows = re.findall(r"<tr[^>]*>(.*?)</tr>", body.split("<tbody>", 1)[1], flags=re.S)
        found[section_id] = [
            [
                " ".join(re.sub(r"<[^>]+>", " ", cell).split())
                for cell in re.findall(r"<td[^>]*>(.*?)</td>", row, flags=re.S)
            ]
            for row in rows
        ]
    return found


def test_the_page_shows_an_appended_record_in_its_table(tmp_path: Path) -> None:
    results = tmp_path / "results.jsonl"
    figure = [{"name": "old", "value": 1.0, "unit": "s"}]
    results.write_text(_line("bench_a.py", "2026-12-12", "CPU A", figure) + "\n", "utf-8")
    record.append_record("bench_c.py", [("fresh figure", 3.25, "Msamples/s")], path=results)
    source, out = _project(tmp_path, results)
    proc = _build(source, out)
    assert proc.returncode == 0, proc.stderr
    tables = _tables((out / "index.html").read_text(encoding="utf-8"))
    assert set(tables) == {f"bench-{t.key}" for t in record.benchmark_tables(
        record.read_records(results))}
    old = tables["bench-2026-12-12-cpu-a-4-cores"]
    assert old == [["bench_a.py"], ["old", "1", "s"]]
    (fresh,) = (rows for key, rows in tables.items() if "2026-12-12" not in key)
    assert fresh[0][0].startswith("bench_c.py : ") and " UTC; load " in fresh[0][0]
    assert fresh[1] == ["fresh figure", "3.25", "Msamples/s"]


def test_a_malformed_results_file_fails_the_build_naming_the_line(tmp_path: Path) -> None:
    results = tmp_path / "results.jsonl"
    good = _line("ok.py", "2026-12-15", "c", [{"name": "x", "value": 1, "unit": "s"}])
    results.write_text(f"{good}\n{good}\n{{broken\n", encoding="utf-8")
    source, out = _project(tmp_path, results)
    proc = _build(source, out)
    assert proc.returncode != 0
    assert f"{results}:3: not JSON" in proc.stderr, proc.stderr
