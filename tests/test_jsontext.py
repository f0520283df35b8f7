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
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from designer import jsontext
from designer.gui.files import read_state_file
from designer.spec import SpecError, load_spec, parse_spec

DEEP = 100_000


def _fuzz_harness() -> Any:
    import importlib.util

    root = Path(__file__).resolve().parent.parent
    spec = importlib.util.spec_from_file_location("gabor_bench_fuzz", root / "bench" / "fuzz.py")
    assert spec is not None and spec.loader is not None
    if "gabor_bench_fuzz" in sys.modules:
        return sys.modules["gabor_bench_fuzz"]
    module = importlib.util.module_from_spec(spec)
    sys.modules["gabor_bench_fuzz"] = module
    spec.loader.exec_module(module)
    return module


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


def _sequential_nesting_error(text: str, max_depth: int) -> int | None:
    """The scan :func:`jsontext.nesting_error` replaced (one Python loop over the structural
    characters), kept as the oracle: the position of the first bracket too deep, or None."""
    import re

    depth, in_string, escaped_at = 0, False, -1
    for match in re.finditer(r'[\\"\[\]{}]', text):
        position, character = match.start(), match.group()
        if position == escaped_at:
            continue
        if in_string:
            if character == "\\":
                escaped_at = position + 1
            elif character == '"':
                in_string = False
        elif character == '"':
            in_string = True
        elif character in "[{":
            depth += 1
            if depth > max_depth:
                return position
        elif character in "]}":
            depth -= 1
    return None


def _position(error: jsontext.JSONLimitError | None, text: str) -> int | None:
    if error is None:
        return None
    lines = text.split("\n")
    return sum(len(line) + 1 for line in lines[: error.lineno - 1]) + error.colno - 1


@settings(max_examples=400, derandomize=True, deadline=None)
@given(
    st.lists(
        st.sampled_from(['"', "\\", "[", "]", "{", "}", "a", "\n", ",", ":", "é"]), max_size=120
    ),
    st.integers(1, 6),
)
def test_the_vectorised_scan_is_the_sequential_one_inside_strings(
    characters: list[str], max_depth: int
) -> None:
    # outside strings a backslash is invalid JSON and the two scans may differ after it (the
    # decoder stops there); up to the first such backslash they must agree
    text = "".join(characters)
    cut, in_string, escaped = len(text), False, False
    for i, character in enumerate(text):
        if escaped:
            escaped = False
        elif in_string and character == "\\":
            escaped = True
        elif character == '"':
            in_string = not in_string
        elif character == "\\":
            cut = i
            break
    text = text[:cut]
    expected = _sequential_nesting_error(text, max_depth)
    assert _position(jsontext.nesting_error(text, max_depth), text) == expected


def test_a_large_deeply_nested_state_file_stays_within_the_fuzz_bound(tmp_path: Path) -> None:
    # fuzz state, seed 1104 (bench/fuzz.py --kind state --cases 10000 --seed 1104): a 709 kB
    # browser.json of many 19-deep arrays held the readers over 2 s of CPU time: the nesting
    # scan was a Python loop over every bracket, run on each of the reads the GUI makes. Now
    # it is vectorised; the same kind of file, twice the size, passes the fuzzer's own bound.
    fuzz = _fuzz_harness()
    item = "[" * 19 + "0" + "]" * 19
    text = '{"format": "gabor-designer-browser", "version": 1, "folders": [' + ", ".join(
        [item] * 36_000
    ) + "]}"
    case = fuzz.Case("browser.json", text.encode("utf-8"), "browser")
    assert len(case.data) > 1_400_000
    assert fuzz.check_case(fuzz.Targets(tmp_path), "state", case, 2.0) is None


@settings(max_examples=300, derandomize=True, deadline=None)
@given(
    st.lists(st.sampled_from(['"', "\\", "[", "]", "{", "a"]), max_size=80),
    st.integers(1, 5),
    st.integers(1, 9),
)
def test_the_scan_carries_its_state_across_chunks(
    characters: list[str], max_depth: int, chunk: int
) -> None:
    # the scan goes chunk by chunk (bounded memory); a chunk of a few characters puts chunk
    # edges inside strings, inside runs of backslashes and between a backslash and its quote:
    # the answer is the one-chunk scan's
    text = "".join(characters)
    whole = jsontext.nesting_error(text, max_depth)
    original = jsontext.SCAN_CHUNK
    jsontext.SCAN_CHUNK = chunk
    try:
        chunked = jsontext.nesting_error(text, max_depth)
    finally:
        jsontext.SCAN_CHUNK = original
    assert _position(chunked, text) == _position(whole, text)


def test_the_scan_of_a_long_text_stays_within_a_memory_bound() -> None:
    # fuzz metadata, seed 1301: a 55 MB gabor:render text took the scan past the fuzzer's
    # 2 GiB address space (int64 index arrays, 8 bytes a character, several at once); chunk by
    # chunk it needs a few MiB. Here 8 M characters under a 512 MiB address-space limit (the
    # whole-text scan ran out of memory on it): jsontext.py alone, in a subprocess, so the
    # limit holds numpy and the text, not the whole package
    module = Path(jsontext.__file__)
    code = (
        "import resource; resource.setrlimit(resource.RLIMIT_AS, (1 << 29, 1 << 29))\n"
        "import importlib.util\n"
        f"spec = importlib.util.spec_from_file_location('jsontext', {str(module)!r})\n"
        "jsontext = importlib.util.module_from_spec(spec); spec.loader.exec_module(jsontext)\n"
        "text = '[' * 64 + '\"' + 'x' * 8_000_000 + '\"' + '[' + ']' * 65\n"
        "error = jsontext.nesting_error(text)\n"
        "assert error is not None and error.colno == 64 + 8_000_000 + 2 + 1, error\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
