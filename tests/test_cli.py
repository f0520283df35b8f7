"""Tests of the ``gabor-designer`` command line (render, validate, spectrum, schema)."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio
import pytest
from typer.testing import CliRunner

from designer import api, imageio
from designer.cli import app, parse_size, spectrum_figure
from designer.colormap import apply_colormap, quantize
from designer.imageio import read_image, read_render_info, read_spec_from_image
from designer.spec import NoiseSpec, dumps_spec, json_schema, load_spec, parse_spec, replace
from designer.spectrum import FIDELITY_THRESHOLD, spectrum_report

ROOT = Path(__file__).resolve().parents[1]

SPEC: dict[str, Any] = {
    "format": "gabor-noise-spec",
    "version": 1,
    "name": "cli-test",
    "seed": 3,
    "kernel": {"bandwidth": 10.0, "impulses_per_kernel": 16},
    "regions": [{"frequency": [8, 12], "orientation": [0, 360], "weight": 1}],
    "colormap": {"name": "viridis"},
}

BAD_SPEC: dict[str, Any] = {
    **SPEC,
    "kernel": {"bandwidth": -1, "truncation": 0.9},
    "regions": [{"frequency": [40, 20], "orientation": [0, 360], "weight": 1}],
}


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture
def spec_file(tmp_path: Path) -> Path:
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(SPEC))
    return path


@pytest.fixture
def bad_spec_file(tmp_path: Path) -> Path:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(BAD_SPEC))
    return path


def invoke(runner: CliRunner, *args: str | os.PathLike[str]) -> Any:
    """Run the CLI in-process; render/spectrum use the CPU reference unless told otherwise."""
    argv = [os.fspath(arg) for arg in args]
    if argv[:1] in (["render"], ["spectrum"]) and "--backend" not in argv:
        argv += ["--backend", "cpu"]
    return runner.invoke(app, argv)


def invoke_ok(runner: CliRunner, *args: str | os.PathLike[str]) -> Any:
    """:func:`invoke`, asserting exit status 0 (a click ``Result`` itself is always truthy)."""
    result = invoke(runner, *args)
    assert result.exit_code == 0, result.output
    return result


def error_lines(result: Any) -> list[str]:
    return [line for line in result.stderr.splitlines() if line.strip()]


def files_in(directory: Path) -> list[str]:
    return sorted(os.listdir(directory))


def the_spec() -> NoiseSpec:
    return parse_spec(SPEC)


# --------------------------------------------------------------------------------------------
# render


@pytest.mark.parametrize("suffix", [".png", ".exr", ".tif"])
def test_render_writes_each_format_with_metadata(
    runner: CliRunner, spec_file: Path, tmp_path: Path, suffix: str
) -> None:
    out = tmp_path / f"noise{suffix}"
    result = invoke(runner, "render", spec_file, "-o", out, "--size", "40x24", "--backend", "cpu")
    assert result.exit_code == 0, result.output
    assert f"wrote {out}" in result.stdout
    assert "40x24" in result.stdout and " s" in result.stdout  # size and timing
    pixels, _ = read_image(out)
    assert pixels.shape == ((24, 40, 3) if suffix == ".png" else (24, 40, 1))
    assert read_spec_from_image(out) == the_spec()
    expected = api.render(the_spec(), 40, 24, backend="cpu")
    if suffix == ".png":
        colours = quantize(apply_colormap(expected, the_spec().colormap.resolved_stops()), 8)
        np.testing.assert_array_equal(np.rint(pixels * 255), colours)
    else:
        np.testing.assert_array_equal(pixels[:, :, 0], expected)
    if suffix != ".tif":
        info = read_render_info(out)
        assert (info["width"], info["height"], info["backend"]) == (40, 24, "cpu")
        assert info["window"] == [0.0, 0.0, 1.0, 1.0]


def test_render_default_size_and_square_size(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    invoke_ok(runner, "render", spec_file, "-o", tmp_path / "d.exr", "--backend", "cpu")
    assert read_image(tmp_path / "d.exr")[0].shape == (512, 512, 1)
    result = invoke(runner, "render", spec_file, "-o", tmp_path / "s.exr", "-s", "20")
    assert result.exit_code == 0, result.output
    assert read_image(tmp_path / "s.exr")[0].shape == (20, 20, 1)


def test_render_several_outputs_from_one_render(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    outs = [tmp_path / "a.exr", tmp_path / "a.png", tmp_path / "a.tiff"]
    args = [x for out in outs for x in ("-o", out)]
    result = invoke(runner, "render", spec_file, *args, "-s", "16x8", "--backend", "cpu")
    assert result.exit_code == 0, result.output
    floats = read_image(outs[0])[0]
    np.testing.assert_array_equal(read_image(outs[2])[0], floats)
    for out in outs:
        assert f"wrote {out}" in result.stdout


def test_window_matches_the_api_and_is_folded_into_the_embedded_spec(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "w.exr"
    window = ("-0.5", "2", "0.5", "2.5")
    result = invoke(
        runner,
        "render",
        spec_file,
        "-o",
        out,
        "-s",
        "32x16",
        "--window",
        *window,
        "--backend",
        "cpu",
    )
    assert result.exit_code == 0, result.output
    pixels = read_image(out)[0][:, :, 0]
    expected = api.render(the_spec(), 32, 16, window=(-0.5, 2, 0.5, 2.5), backend="cpu")
    np.testing.assert_array_equal(pixels, expected)
    default = api.render(the_spec(), 32, 16, backend="cpu")
    assert not np.array_equal(pixels, default)
    embedded = read_spec_from_image(out)
    assert embedded.view.window == (-0.5, 2.0, 0.5, 2.5)
    assert read_render_info(out)["window"] == [-0.5, 2.0, 0.5, 2.5]


def test_seed_override_changes_the_pixels_and_the_embedded_seed(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    base, other = tmp_path / "base.exr", tmp_path / "other.exr"
    invoke_ok(runner, "render", spec_file, "-o", base, "-s", "24", "--backend", "cpu")
    result = invoke(
        runner,
        "render",
        spec_file,
        "-o",
        other,
        "-s",
        "24",
        "--seed",
        "4294967295",
        "--backend",
        "cpu",
    )
    assert result.exit_code == 0, result.output
    a, b = read_image(base)[0], read_image(other)[0]
    assert not np.array_equal(a, b)
    reseeded = replace(the_spec(), seed=4294967295)
    np.testing.assert_array_equal(b[:, :, 0], api.render(reseeded, 24, 24, backend="cpu"))
    assert read_spec_from_image(other).seed == 4294967295


def test_bits_16_writes_a_16_bit_png(runner: CliRunner, spec_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "deep.png"
    result = invoke(runner, "render", spec_file, "-o", out, "-s", "20x10", "--bits", "16")
    assert result.exit_code == 0, result.output
    pixels, metadata = read_image(out)
    assert metadata["format"] == "uint16"
    noise = api.render(the_spec(), 20, 10, backend="cpu")
    expected = quantize(apply_colormap(noise, the_spec().colormap.resolved_stops()), 16)
    np.testing.assert_array_equal(np.rint(pixels.astype(np.float64) * 65535), expected)


@pytest.mark.parametrize("suffix", [".exr", ".png", ".tif"])
def test_from_image_reproduces_the_pixels(
    runner: CliRunner, spec_file: Path, tmp_path: Path, suffix: str
) -> None:
    first = tmp_path / f"first{suffix}"
    again = tmp_path / f"again{suffix}"
    result = invoke(
        runner,
        "render",
        spec_file,
        "-o",
        first,
        "-s",
        "30x20",
        "--window",
        "1",
        "1",
        "2",
        "3",
        "--seed",
        "99",
        "--backend",
        "cpu",
        "--bits",
        "16",
    )
    assert result.exit_code == 0, result.output
    result = invoke(
        runner, "render", "--from", first, "-o", again, "--backend", "cpu", "--bits", "16"
    )
    assert result.exit_code == 0, result.output
    a, b = read_image(first), read_image(again)
    assert a[0].shape == b[0].shape == ((20, 30, 3) if suffix == ".png" else (20, 30, 1))
    np.testing.assert_array_equal(a[0], b[0])
    assert read_spec_from_image(again) == read_spec_from_image(first)


def test_from_image_with_new_size_renders_the_same_window(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    first, second = tmp_path / "first.exr", tmp_path / "second.exr"
    invoke_ok(runner, "render", spec_file, "-o", first, "-s", "16", "--window", "0", "0", "2", "2")
    result = invoke(runner, "render", "--from", first, "-o", second, "-s", "8")
    assert result.exit_code == 0, result.output
    expected = api.render(the_spec(), 8, 8, window=(0, 0, 2, 2), backend="cpu")
    np.testing.assert_allclose(read_image(second)[0][:, :, 0], expected, atol=1e-4)


def test_spec_and_from_together_is_bad_input(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    first = tmp_path / "first.exr"
    invoke_ok(runner, "render", spec_file, "-o", first, "-s", "8", "--backend", "cpu")
    result = invoke(runner, "render", spec_file, "--from", first, "-o", tmp_path / "x.exr")
    assert result.exit_code == 2
    assert len(error_lines(result)) == 1 and "not both" in result.stderr
    result = invoke(runner, "render", "-o", tmp_path / "x.exr")
    assert result.exit_code == 2 and "missing SPEC" in result.stderr
    assert not (tmp_path / "x.exr").exists()


def test_from_an_image_without_spec_is_bad_input(runner: CliRunner, tmp_path: Path) -> None:
    plain = tmp_path / "plain.exr"
    output = oiio.ImageOutput.create(str(plain))
    output.open(str(plain), oiio.ImageSpec(2, 2, 1, oiio.FLOAT))
    output.write_image(np.zeros((2, 2, 1), np.float32))
    output.close()
    result = invoke(runner, "render", "--from", plain, "-o", tmp_path / "x.png")
    assert result.exit_code == 2
    lines = error_lines(result)
    assert len(lines) == 1 and lines[0].startswith(f"error: {plain}: no embedded noise spec")


def test_render_creates_the_output_directory(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "new" / "deeper" / "n.png"
    result = invoke(runner, "render", spec_file, "-o", out, "-s", "8", "--backend", "cpu")
    assert result.exit_code == 0, result.output
    assert out.is_file()


# --------------------------------------------------------------------------------------------
# render: bad input


def test_bad_spec_is_one_line_naming_file_and_field_and_writes_nothing(
    runner: CliRunner, bad_spec_file: Path, tmp_path: Path
) -> None:
    before = files_in(tmp_path)
    out = tmp_path / "sub" / "n.png"
    result = invoke(runner, "render", bad_spec_file, "-o", out, "-s", "8")
    assert result.exit_code == 2
    lines = error_lines(result)
    assert len(lines) == 1
    assert lines[0].startswith(f"error: {bad_spec_file}: kernel.bandwidth: ")
    assert "allowed: >= 1e-09" in lines[0] and "(and 2 more problems)" in lines[0]
    assert files_in(tmp_path) == before  # no output, no directory, no temporary file
    assert result.stdout == ""


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["-o", "n.jpg"], "supported: .exr, .tif, .tiff, .png"),
        (["-o", "n"], "supported: .exr, .tif, .tiff, .png"),
        (["-o", "n.png", "--bits", "12"], "'--bits': 12 is not allowed; expected 8 or 16"),
        (["-o", "n.png", "--bits", "x"], "'--bits'"),
        (["-o", "n.png", "--seed", "4294967296"], "allowed: 0 to 4294967295"),
        (["-o", "n.png", "--seed", "-1"], "allowed: 0 to 4294967295"),
        (["-o", "n.png", "--size", "0"], "'--size'"),
        (["-o", "n.png", "--size", "12y3"], "expected WxH or N"),
        (["-o", "n.png", "--size", "99999"], "allowed: 1 to 16384"),
        (["-o", "n.png", "--window", "1", "0", "0", "1"], "need x0 < x1 and y0 < y1"),
        (["-o", "n.png", "--window", "0", "0", "nan", "1"], "finite"),
        (["-o", "n.png", "--window", "0", "0"], "'--window'"),
        (["-o", "n.png", "--backend", "vulkan"], "'--backend'"),
        (["-o", "n.png", "--no-such-option"], "No such option"),
        ([], "Missing option '--output'"),
    ],
)
def test_bad_options_exit_2_with_one_line(
    runner: CliRunner,
    spec_file: Path,
    tmp_path: Path,
    args: list[str],
    needle: str,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    result = invoke(runner, "render", spec_file, *args)
    assert result.exit_code == 2, result.output
    lines = error_lines(result)
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ")
    assert needle in lines[0]
    assert files_in(tmp_path) == ["spec.json"]


def test_missing_spec_file_is_bad_input(runner: CliRunner, tmp_path: Path) -> None:
    result = invoke(runner, "render", tmp_path / "nope.json", "-o", tmp_path / "n.png")
    assert result.exit_code == 2
    assert error_lines(result) == [
        f"error: {tmp_path / 'nope.json'}: cannot read file: No such file or directory"
    ]


def test_output_that_is_a_directory_is_bad_input(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    folder = tmp_path / "folder.png"
    folder.mkdir()
    result = invoke(runner, "render", spec_file, "-o", folder, "-s", "4")
    assert result.exit_code == 2 and "is a directory" in result.stderr


def test_unsupported_second_output_writes_nothing(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    result = invoke(runner, "render", spec_file, "-o", tmp_path / "a.exr", "-o", tmp_path / "b.gif")
    assert result.exit_code == 2 and "b.gif" in result.stderr
    assert files_in(tmp_path) == ["spec.json"]


def test_write_failure_leaves_no_files_or_new_directories(
    runner: CliRunner, spec_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def fail(*args: Any, **kwargs: Any) -> None:
        raise imageio.ImageIOError("cannot write n.exr: disk full (simulated)")

    monkeypatch.setattr(imageio, "_write_oiio", fail)
    result = invoke(runner, "render", spec_file, "-o", tmp_path / "new" / "n.exr", "-s", "4")
    assert result.exit_code == 2
    assert error_lines(result) == ["error: cannot write n.exr: disk full (simulated)"]
    assert files_in(tmp_path) == ["spec.json"]


def test_unexpected_errors_exit_1_with_one_line(
    runner: CliRunner, spec_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(*args: Any, **kwargs: Any) -> None:
        raise TypeError("something\nbroke")

    monkeypatch.setattr(api, "render", broken)
    monkeypatch.delenv("GABOR_DESIGNER_DEBUG", raising=False)
    result = invoke(runner, "render", spec_file, "-o", tmp_path / "n.exr", "-s", "4")
    assert result.exit_code == 1
    lines = error_lines(result)
    assert len(lines) == 1 and lines[0].startswith("error: unexpected TypeError: something broke")
    assert files_in(tmp_path) == ["spec.json"]


def test_gpu_backend_unavailable_exits_1(
    runner: CliRunner, spec_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_gpu() -> None:
        raise api.BackendUnavailable("GPU backend unavailable (simulated)")

    monkeypatch.setattr(api, "shared_gpu_renderer", no_gpu)
    result = invoke(runner, "render", spec_file, "-o", tmp_path / "n.exr", "--backend", "gpu")
    assert result.exit_code == 1
    assert error_lines(result) == ["error: GPU backend unavailable (simulated)"]
    assert files_in(tmp_path) == ["spec.json"]


def test_auto_backend_renders_with_the_gpu_or_falls_back(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "auto.exr"
    result = invoke(runner, "render", spec_file, "-o", out, "-s", "16", "--backend", "auto")
    assert result.exit_code == 0, result.output
    for line in error_lines(result):  # at most the one fallback warning, as one line
        assert line.startswith("warning: ") and "CPU" in line
    expected = api.render(the_spec(), 16, 16, backend="cpu")
    np.testing.assert_allclose(read_image(out)[0][:, :, 0], expected, atol=1e-4)


def test_parse_size() -> None:
    assert parse_size("512") == (512, 512)
    assert parse_size("640x480") == (640, 480)
    assert parse_size(" 3X2 ") == (3, 2)


# --------------------------------------------------------------------------------------------
# validate


def test_validate_good_files(runner: CliRunner, spec_file: Path, tmp_path: Path) -> None:
    image = tmp_path / "n.png"
    invoke_ok(runner, "render", spec_file, "-o", image, "-s", "4", "--backend", "cpu")
    result = invoke(runner, "validate", spec_file, image)
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines() == [f"ok: {spec_file}", f"ok: {image}"]
    assert result.stderr == ""


def test_validate_reports_every_problem_one_line_each(
    runner: CliRunner, spec_file: Path, bad_spec_file: Path, tmp_path: Path
) -> None:
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": ')
    missing = tmp_path / "missing.json"
    result = invoke(runner, "validate", bad_spec_file, spec_file, broken, missing)
    assert result.exit_code == 2
    assert result.stdout.splitlines() == [f"ok: {spec_file}"]
    lines = error_lines(result)
    assert lines == [
        f"error: {bad_spec_file}: kernel.bandwidth: -1 is out of range; allowed: >= 1e-09",
        f"error: {bad_spec_file}: kernel.truncation: 0.9 is out of range; allowed: (0, 0.5]",
        f"error: {bad_spec_file}: regions[0].frequency: F_min 40 > F_max 20",
        f"error: {broken}: invalid JSON at line 1 column 12: Expecting value",
        f"error: {missing}: cannot read file: No such file or directory",
    ]


def test_validate_needs_a_file(runner: CliRunner) -> None:
    result = invoke(runner, "validate")
    assert result.exit_code == 2 and len(error_lines(result)) == 1


# --------------------------------------------------------------------------------------------
# spectrum


def test_spectrum_figure_has_three_labelled_panels() -> None:
    spec = the_spec()
    image = api.render(spec, 128, 128, backend="cpu")
    report = spectrum_report(spec, image, 1 / 128)
    figure = spectrum_figure(spec, image, report)
    panels = {axes.get_label(): axes for axes in figure.axes if axes.get_label() != "<colorbar>"}
    assert list(panels) == ["noise", "measured", "analytic"]
    for name in ("measured", "analytic"):
        assert panels[name].get_xlabel() == "f_x (cycles/unit)"
        assert panels[name].get_ylabel() == "f_y (cycles/unit)"
        (shown,) = panels[name].get_images()
        assert shown.norm.vmax == pytest.approx(max(report.measured.max(), report.analytic.max()))
        assert type(shown.norm).__name__ == "LogNorm"
        left, right, bottom, top = shown.get_extent()
        assert left < report.fx[0] < report.fx[-1] < right
        assert bottom < report.fy[0] < report.fy[-1] < top
    norms = [panels[name].get_images()[0].norm for name in ("measured", "analytic")]
    assert norms[0] is norms[1]  # one shared colour scale
    title = figure.get_suptitle()
    assert title.startswith(f"fidelity (TV distance) {report.fidelity:.3f} — ")
    verdict = "matches theory" if report.fidelity < FIDELITY_THRESHOLD else "does not match"
    assert verdict in title


def test_spectrum_title_verdict_follows_the_threshold() -> None:
    spec = the_spec()
    image = api.render(spec, 64, 64, backend="cpu")
    report = spectrum_report(spec, image, 1 / 64)
    good = spectrum_figure(spec, image, dataclasses.replace(report, fidelity=0.043))
    assert good.get_suptitle() == "fidelity (TV distance) 0.043 — matches theory"
    bad = spectrum_figure(spec, image, dataclasses.replace(report, fidelity=0.5))
    assert "0.500 — does not match theory" in bad.get_suptitle()


def test_spectrum_command_writes_a_png_plot(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "plots" / "spectrum.png"
    result = invoke(runner, "spectrum", spec_file, "-o", out, "--size", "128", "--backend", "cpu")
    assert result.exit_code == 0, result.output
    assert "fidelity (TV distance)" in result.stdout and f"wrote {out}" in result.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    pixels, metadata = read_image(out)
    assert pixels.shape[:2] == (520, 1500)
    assert read_spec_from_image(out) == the_spec()
    assert 0.0 <= float(metadata["gabor:fidelity"]) <= 1.0
    assert files_in(out.parent) == ["spectrum.png"]


def test_spectrum_bad_input(
    runner: CliRunner, spec_file: Path, bad_spec_file: Path, tmp_path: Path
) -> None:
    result = invoke(runner, "spectrum", spec_file, "-o", tmp_path / "plot.jpg")
    assert result.exit_code == 2 and "supported: .png" in result.stderr
    result = invoke(runner, "spectrum", bad_spec_file, "-o", tmp_path / "plot.png", "-s", "64")
    assert result.exit_code == 2 and len(error_lines(result)) == 1
    assert str(bad_spec_file) in result.stderr
    assert files_in(tmp_path) == ["bad.json", "spec.json"]


# --------------------------------------------------------------------------------------------
# schema and entry points


def test_schema_prints_the_json_schema(runner: CliRunner) -> None:
    result = invoke(runner, "schema")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout) == json_schema()


def test_schema_writes_a_file(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "schemas" / "noise.schema.json"
    result = invoke(runner, "schema", "-o", out)
    assert result.exit_code == 0, result.output
    assert json.loads(out.read_text()) == json_schema()
    assert files_in(out.parent) == ["noise.schema.json"]


def test_python_dash_m_designer(spec_file: Path, bad_spec_file: Path, tmp_path: Path) -> None:
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    command = [sys.executable, "-m", "designer"]
    done = subprocess.run([*command, "--help"], capture_output=True, text=True, env=env)
    assert done.returncode == 0
    for name in ("render", "validate", "spectrum", "schema"):
        assert name in done.stdout
    out = tmp_path / "n.png"
    done = subprocess.run(
        [*command, "render", bad_spec_file, "-o", out], capture_output=True, text=True, env=env
    )
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and done.stderr.startswith(f"error: {bad_spec_file}: ")
    assert not out.exists()
    done = subprocess.run([*command, "render", "-o"], capture_output=True, text=True, env=env)
    assert done.returncode == 2 and done.stderr.count("\n") == 1


def test_embedded_spec_text_is_dumps_spec(
    runner: CliRunner, spec_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "n.exr"
    invoke_ok(runner, "render", spec_file, "-o", out, "-s", "4", "--backend", "cpu")
    _, metadata = read_image(out)
    assert metadata[imageio.META_SPEC] == dumps_spec(load_spec(spec_file))
