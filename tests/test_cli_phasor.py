"""Phasor outputs through the files: EXR channels, PNG mapping, ``render --channels``."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import designer
from designer import api
from designer.cli import app
from designer.colormap import apply_colormap, quantize
from designer.imageio import (
    UnsupportedFormatError,
    read_channels,
    read_image,
    read_render_info,
    read_spec_from_image,
    write_images,
)
from designer.spec import NoiseSpec, parse_spec
from designer.spectrum import PHASOR_NOTE, spectrum_report

SPEC: dict[str, Any] = {
    "format": "gabor-noise-spec",
    "version": 3,
    "name": "phasor-cli",
    "seed": 3,
    "kernel": {"bandwidth": 6.0, "impulses_per_kernel": 32},
    "regions": [{"frequency": [14, 18], "orientation": [10, 40]}],
    "colormap": {"name": "viridis"},
    "output": {"mode": "phasor", "profile": "square"},
}
ALL = ("value", "phase", "intensity")


def _spec(**changes: Any) -> NoiseSpec:
    return parse_spec({**SPEC, **changes})


@pytest.fixture
def spec_file(tmp_path: Path) -> Path:
    path = tmp_path / "phasor.json"
    path.write_text(json.dumps(SPEC))
    return path


def _invoke(*args: str | os.PathLike[str]) -> Any:
    return CliRunner().invoke(app, [os.fspath(arg) for arg in args])


def _files(directory: Path) -> set[str]:
    return {str(path.relative_to(directory)) for path in directory.rglob("*")}


def test_exr_channels_are_written_and_read_back(spec_file: Path, tmp_path: Path) -> None:
    exr, png = tmp_path / "out" / "p.exr", tmp_path / "out" / "p.png"
    result = _invoke(
        "render", spec_file, "-o", exr, "-o", png, "-s", "48x32",
        "--channels", "value,phase,intensity", "--backend", "cpu",
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "channels value, phase, intensity" in result.stdout
    expected = api.render(_spec(), 48, 32, backend="cpu", channels=ALL)
    channels = read_channels(exr)
    assert sorted(channels) == sorted(ALL)
    for index, name in enumerate(ALL):
        np.testing.assert_array_equal(channels[name], expected[:, :, index])
    assert set(np.unique(channels["value"]).tolist()) == {-1.0, 1.0}
    info = read_render_info(exr)
    assert info["channels"] == list(ALL) and info["backend"] == "cpu"
    assert read_spec_from_image(exr) == _spec()
    # the PNG shows the value mapped as 0.5 + 0.5 * value: the ends of the colormap
    pixels, _ = read_image(png)
    stops = _spec().colormap.resolved_stops()
    colours = quantize(apply_colormap(expected[:, :, 0], stops, span=2.0), 8)
    np.testing.assert_array_equal(np.rint(pixels * 255), colours)
    ends = quantize(np.array([stops[0][1], stops[-1][1]]), 8)
    assert {tuple(c) for c in np.rint(pixels * 255).reshape(-1, 3).astype(int)} == {
        tuple(c) for c in ends.tolist()
    }


def test_channels_without_value_still_colour_the_png(spec_file: Path, tmp_path: Path) -> None:
    exr, png = tmp_path / "i.exr", tmp_path / "i.png"
    result = _invoke(
        "render", spec_file, "-o", exr, "-o", png, "-s", "24", "--channels", "intensity",
        "--backend", "cpu",
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    channels = read_channels(exr)
    assert list(channels) == ["intensity"]
    expected = api.render(_spec(), 24, 24, backend="cpu", channels=("intensity", "value"))
    np.testing.assert_array_equal(channels["intensity"], expected[:, :, 0])
    stops = _spec().colormap.resolved_stops()
    colours = quantize(apply_colormap(expected[:, :, 1], stops, span=2.0), 8)
    np.testing.assert_array_equal(np.rint(read_image(png)[0] * 255), colours)


def test_from_image_keeps_the_channels(spec_file: Path, tmp_path: Path) -> None:
    first, again = tmp_path / "a.exr", tmp_path / "b.exr"
    args = ("-s", "20x12", "--backend", "cpu")
    assert (
        _invoke("render", spec_file, "-o", first, "--channels", "phase,value", *args).exit_code == 0
    )
    result = _invoke("render", "--from", first, "-o", again, "--backend", "cpu")
    assert result.exit_code == 0, result.output
    a, b = read_channels(first), read_channels(again)
    assert sorted(b) == ["phase", "value"]
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])


def test_phasor_value_alone_is_the_y_channel(spec_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "v.exr"
    assert _invoke("render", spec_file, "-o", out, "-s", "16", "--backend", "cpu").exit_code == 0
    channels = read_channels(out)
    assert list(channels) == ["Y"]
    np.testing.assert_array_equal(channels["Y"], api.render(_spec(), 16, 16, backend="cpu"))


@pytest.mark.parametrize(
    ("outputs", "channels", "needle"),
    [
        (["n.exr"], "value,hue", "'--channels': 'hue' is not allowed; allowed: value, phase"),
        (["n.exr"], "phase,phase", "'--channels': ['phase', 'phase'] names a channel twice"),
        (["n.exr"], "", "'--channels': "),
        (["n.exr", "n.tif"], "value,phase", "n.tif: a TIFF holds one float channel"),
    ],
)
def test_bad_channels_exit_2_with_one_line_and_write_nothing(
    spec_file: Path, tmp_path: Path, outputs: list[str], channels: str, needle: str
) -> None:
    before = _files(tmp_path)
    args = [x for name in outputs for x in ("-o", tmp_path / "new" / name)]
    result = _invoke("render", spec_file, *args, "-s", "8", "--channels", channels)
    assert result.exit_code == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    assert needle in lines[0]
    assert _files(tmp_path) == before


def test_write_images_checks_channels_before_writing(tmp_path: Path) -> None:
    spec = _spec()
    data = np.zeros((4, 5, 2), dtype=np.float32)
    with pytest.raises(UnsupportedFormatError, match="a TIFF holds one float channel"):
        write_images([tmp_path / "a.exr", tmp_path / "a.tiff"], data, spec, channels=("a", "b"))
    with pytest.raises(ValueError, match=r"expected shape \(H, W, 3\)"):
        write_images([tmp_path / "a.exr"], data, spec, channels=ALL)
    with pytest.raises(ValueError, match="a PNG shows the value"):
        write_images([tmp_path / "a.png"], data, spec, channels=("phase", "intensity"))
    assert _files(tmp_path) == set()


def test_spectrum_of_a_phasor_output_gives_no_verdict(spec_file: Path, tmp_path: Path) -> None:
    plot = tmp_path / "s.png"
    result = _invoke("spectrum", spec_file, "-o", plot, "-s", "128", "--backend", "cpu")
    assert result.exit_code == 0, result.output
    assert PHASOR_NOTE in result.stdout
    assert "match theory" not in result.stdout and plot.is_file()
    image = api.render(_spec(), 128, 128, backend="cpu")
    report = spectrum_report(_spec(), image, 1 / 128)
    assert not report.comparable and not report.matches and report.verdict == PHASOR_NOTE
    gabor = spectrum_report(_spec(output={"mode": "gabor"}), image, 1 / 128)
    assert gabor.comparable and gabor.verdict in ("matches theory", "does not match theory")


@pytest.mark.parametrize("target", ["glsl", "shadertoy", "webgl"])
def test_export_refuses_a_phasor_spec(spec_file: Path, tmp_path: Path, target: str) -> None:
    with pytest.raises(ValueError, match=r"^output\.mode: 'phasor' is not supported"):
        designer.export_shader(_spec(), target)
    out = tmp_path / "new" / "noise.txt"
    result = _invoke("export", spec_file, "-o", out, "--target", target)
    assert result.exit_code == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert lines == [
        f"error: {spec_file}: output.mode: 'phasor' is not supported by exported shaders "
        "(they compute the Gabor noise n); allowed: 'gabor'"
    ]
    assert not (tmp_path / "new").exists()
    # the same design in mode "gabor" exports
    assert "gn_noise" in designer.export_shader(_spec(output={"mode": "gabor"}), target)
