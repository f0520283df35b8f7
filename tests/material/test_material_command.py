"""``gabor-designer preview``: exit status, one-line errors, atomic PNG output."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from designer.material.command import preview_command

ROOT = Path(__file__).resolve().parents[2]
STRIPES = str(ROOT / "presets" / "stripes.json")


def run(capsys: pytest.CaptureFixture[str], *args: object, **kwargs: object) -> tuple[int, str]:
    status = preview_command(*args, **kwargs)  # type: ignore[arg-type]
    captured = capsys.readouterr()
    return status, captured.err


def test_bad_inputs_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("broken.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", encoding="utf-8")
    Path("bad.json").write_text('{"format": "gabor-noise-spec", "version": 1}', encoding="utf-8")
    out = "out.png"
    cases = {
        ("missing.json", out): "error: missing.json: cannot read file: No such file or directory",
        ("bad.json", out): "error: bad.json: name: missing required field (and 1 more problem)",
    }
    for (spec, target), expected in cases.items():
        status, err = run(capsys, spec, target)
        assert (status, err) == (2, expected + "\n")
    checks: list[tuple[dict[str, Any], str]] = [
        ({"mesh": "broken.obj"}, "error: broken.obj:4: face index 9 out of range (3 vertices)"),
        ({"mesh": "cube"}, "error: cube: not a mesh; expected sphere, torus, plane or a .obj file"),
        (
            {"mapping": "box"},
            "error: --mapping: 'box' is not allowed; expected uv, surface, solid or all",
        ),
        ({"size": 2}, "error: --size: 2 is out of range; allowed: 8 to 4096"),
    ]
    for kwargs, expected in checks:
        status, err = run(capsys, STRIPES, out, **kwargs)
        assert (status, err) == (2, expected + "\n")
    status, err = run(capsys, STRIPES, "out.jpg")
    assert (status, err) == (2, "error: out.jpg: not a PNG file name; expected a .png output\n")
    status, err = run(capsys, STRIPES, "nowhere/out.png")
    assert status == 2 and err.startswith("error: nowhere/out.png: cannot write: directory")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json", "broken.obj"]


@pytest.mark.gl
def test_preview_writes_png_with_spec(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from designer.imageio import read_image, read_spec_from_image
    from designer.spec import load_spec

    out = tmp_path / "all.png"
    status = preview_command(STRIPES, str(out), mesh="torus", mapping="all", size=32)
    assert status == 0, capsys.readouterr().err
    assert "wrote" in capsys.readouterr().out
    pixels, metadata = read_image(out)
    assert pixels.shape == (32, 96, 3)
    assert metadata["format"] == "uint8"
    assert read_spec_from_image(out) == load_spec(STRIPES)
    info = json.loads(metadata["gabor:render"])
    assert info["mesh"] == "torus" and info["mapping"] == "all"
    assert float(np.std(pixels)) > 0.05
    assert sorted(p.name for p in tmp_path.iterdir()) == ["all.png"]  # no temporary file left

    obj = ROOT / "tests" / "material" / "data" / "octahedron.obj"
    single = tmp_path / "one.png"
    assert preview_command(STRIPES, str(single), mesh=str(obj), size=24) == 0
    assert read_image(single)[0].shape == (24, 24, 3)
