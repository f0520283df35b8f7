"""Hostile JSON is refused in one line, not with a RecursionError (designer.jsontext).

Seen when tried: a spec nested 100 000 arrays deep ended with ``error: unexpected
RecursionError ...`` and exit 1; an integer of 5 000 digits with Python's own message, which
names neither the file nor the field.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from designer import jsontext
from designer.gui.files import read_state_file
from designer.spec import SpecError, load_spec, parse_spec

DEEP = 100_000


@pytest.mark.parametrize(
    ("text", "line", "column"),
    [
        ("[" * DEEP + "]" * DEEP, 1, jsontext.MAX_DEPTH + 1),
        ('{"a":' * DEEP + "1" + "}" * DEEP, 1, 5 * jsontext.MAX_DEPTH + 1),
        ('{\n "regions": [\n' + "[" * 70 + "]" * 70 + "]}", 3, jsontext.MAX_DEPTH - 1),
    ],
)
def test_deep_nesting_is_refused_with_its_place(text: str, line: int, column: int) -> None:
    with pytest.raises(jsontext.JSONLimitError) as caught:
        jsontext.loads(text)
    assert (caught.value.lineno, caught.value.colno) == (line, column)
    assert "nested deeper than 64 levels (allowed: at most 64)" in str(caught.value)
    assert isinstance(caught.value, ValueError)


def test_brackets_in_strings_and_escapes_do_not_count() -> None:
    text = json.dumps({"a": "[" * 500 + '\\"{{' + "]" * 3, "b": [[["x\\\\"]]]})
    assert jsontext.nesting_error(text) is None
    assert jsontext.loads(text) == json.loads(text)
    exactly = "[" * jsontext.MAX_DEPTH + "]" * jsontext.MAX_DEPTH
    assert jsontext.loads(exactly) is not None  # the bound itself is allowed
    assert jsontext.nesting_error("[" + exactly + "]") is not None


def test_long_integers_are_refused_with_their_place() -> None:
    text = '{"seed": ' + "7" * 5000 + "}"
    with pytest.raises(jsontext.JSONLimitError, match=r"more than 4300 digits.*column 10"):
        jsontext.loads(text)
    assert jsontext.loads('{"seed": ' + "7" * 4300 + "}")["seed"] > 0


def test_a_spec_file_nested_too_deep_is_one_spec_error(tmp_path: Path) -> None:
    path = tmp_path / "deep.json"
    path.write_text("[" * DEEP + "]" * DEEP)
    with pytest.raises(SpecError, match=r"deep\.json: invalid JSON at line 1 column 65: nested"):
        load_spec(path)
    nested: dict[str, object] = {"format": "gabor-noise-spec"}
    inner = nested
    for _ in range(DEEP):  # a Python dict as deep, through the API
        inner["regions"] = {}
        inner = inner["regions"]  # type: ignore[assignment]
    with pytest.raises(SpecError, match="regions: nested deeper than 64 levels"):
        parse_spec(nested)


@pytest.mark.parametrize(
    "text", ["[" * DEEP + "]" * DEEP, '{"format": "gabor-noise-spec", "seed": ' + "9" * 9000 + "}"]
)
def test_cli_refuses_in_one_line_with_exit_2(tmp_path: Path, text: str) -> None:
    path = tmp_path / "hostile.json"
    path.write_text(text)
    for command in (["validate", str(path)], ["render", str(path), "-o", str(tmp_path / "x.png")]):
        result = subprocess.run(
            [sys.executable, "-m", "designer", *command], capture_output=True, text=True
        )
        assert result.returncode == 2, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"error: {path}: invalid JSON at line 1")
        assert "RecursionError" not in result.stderr and "unexpected" not in result.stderr
    assert not (tmp_path / "x.png").exists()


def test_gui_state_file_nested_too_deep_is_ignored(tmp_path: Path) -> None:
    path = tmp_path / "recent.json"
    path.write_text('{"format": "x", "items": ' + "[" * DEEP + "]" * DEEP + "}")
    assert read_state_file(path, "x") is None
