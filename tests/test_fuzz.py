"""Hostile input to the readers of outside files (issue 29): a fixed-seed fuzz sample of every
kind, and each failure ``bench/fuzz.py`` found, kept as a regression test.

The sample runs the harness in-process (``run_cases``: Hypothesis generation with a fixed seed,
every case under the time bound, warnings as errors); the full runs (10^4 to 10^5 cases per
kind, in bounded worker subprocesses) are ``python bench/fuzz.py``. A reproducer here is the
minimised input the harness wrote, inline, or rebuilt from a valid file by the same mutation.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from designer.fit import FitError, load_exemplar
from designer.imageio import MAX_READ_VALUES, ImageIOError, read_image

ROOT = Path(__file__).resolve().parent.parent


def _load_harness() -> ModuleType:
    name = "gabor_bench_fuzz"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, ROOT / "bench" / "fuzz.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


fuzz = _load_harness()


SAMPLE = {"spec": 300, "obj": 300, "exemplar": 300, "metadata": 200, "state": 300}
"""Cases per kind of the ``make test`` sample: 44 s in all on the shared 2-core machine (load
~7), 19 s of CPU."""


@pytest.mark.parametrize("kind", fuzz.KINDS)
def test_a_fixed_seed_sample_finds_no_failure(kind: str, tmp_path: Path) -> None:
    report = fuzz.run_cases(kind, SAMPLE[kind], seed=29, workdir=tmp_path)
    assert report.cases == SAMPLE[kind]
    found = {
        signature: f"{failure.message[:300]} (input {case.data[:200]!r})"
        for signature, (failure, case) in report.failures.items()
    }
    assert found == {}


def test_a_failure_reported_by_a_worker_that_did_not_finish_is_kept() -> None:
    # metadata seed 1301: a worker reported "new failure memory: MemoryError ..." and was
    # killed by the watchdog later, before it sent the failure's input; the summary showed
    # only the hang. Both are kept now, the first with its input unknown.
    result = fuzz.KindResult("metadata")
    result.failures["hang: worker stopped reporting"] = (
        fuzz.Failure("hang", "hang: worker stopped reporting", "", ""),
        fuzz.Case("case.exr", b"x"),
    )
    reported = {
        "memory: MemoryError at designer/jsontext.py:73": "Unable to allocate 421. MiB",
        "hang: worker stopped reporting": "",
    }
    fuzz.record_unfinished(result, reported)
    failure, case = result.failures["memory: MemoryError at designer/jsontext.py:73"]
    assert (failure.category, failure.message, case.data) == (
        "memory",
        "Unable to allocate 421. MiB",
        b"",
    )
    assert result.counts == {"memory": 1} and len(result.failures) == 2


class _Spinning:
    """A reader that computes for ``spin`` seconds of CPU time, or sleeps for ``sleep``."""

    def __init__(self, spin: float = 0.0, sleep: float = 0.0) -> None:
        self.spin, self.sleep = spin, sleep

    def run(self, kind: str, case: Any) -> None:
        import time

        time.sleep(self.sleep)
        start = time.process_time()
        while time.process_time() - start < self.spin:
            pass


def test_the_time_bound_is_cpu_time_not_wall_time() -> None:
    # The bound is the worker's CPU time (ITIMER_PROF), so a busy machine cannot make a case
    # "hang": 0.6 s asleep passes a 0.2 s bound, 0.6 s computing does not (re-run once, both
    # times over).
    case = fuzz.Case("case.json", b"{}", "load")
    assert fuzz.check_case(_Spinning(sleep=0.6), "spec", case, 0.2) is None
    failure = fuzz.check_case(_Spinning(spin=0.6), "spec", case, 0.2)
    assert failure is not None and failure.category == "hang"
    assert "CPU time" in failure.message


def _refusal(error: BaseException, path: Path) -> str:
    text = str(error)
    assert "\n" not in text and "\r" not in text, text
    assert str(path) in text, text
    return text


def _image(tmp_path: Path, name: str, pixels: Any, pixel_type: str, **attributes: Any) -> bytes:
    return bytes(fuzz.write_test_image(tmp_path / name, np.asarray(pixels), pixel_type, attributes))


# --------------------------------------------------------------------------------------------
# Spec files (designer.spec.load_spec)


def test_an_unknown_field_whose_name_holds_a_newline_is_refused_in_one_line(
    tmp_path: Path,
) -> None:
    # bench/fuzz.py --kind spec --seed 104 (spec-01): an unknown key "\U0010f867 ®E\nß..."
    # in "view" put a newline into str(SpecError), which promises one line per problem.
    from designer.spec import SpecError, load_spec

    preset = json.loads((ROOT / "presets" / "default.json").read_text(encoding="utf-8"))
    preset["view"]["a\nb"] = 1
    preset["kernel"]["\U0010f867"] = 2  # printable? no: a private-use character
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(preset), encoding="utf-8")
    with pytest.raises(SpecError) as caught:
        load_spec(path)
    _refusal(caught.value, path)
    lines = caught.value.lines()
    assert all("\n" not in line for line in lines), lines
    assert f"{path}: kernel.'\\U0010f867': unknown field; allowed fields: " in "\n".join(lines)
    assert f"{path}: view.'a\\nb': unknown field; allowed fields: " in "\n".join(lines)


def test_a_spec_over_256_kib_is_refused_before_decoding(tmp_path: Path) -> None:
    # bench/fuzz.py --kind spec --seed 404 (spec-01, a hang): a preset whose frequency became
    # copies of a list nested 50 deep, 952682 bytes, took 4.9 s to check (decode, the
    # depth walk, the migration's deep copy). A spec is a few kilobytes.
    from designer.spec import SpecError, load_spec, parse_spec
    from designer.spec.document import MAX_SPEC_SIZE

    preset = json.loads((ROOT / "presets" / "stripes.json").read_text(encoding="utf-8"))
    nested: Any = [20.0, 20.0]
    for _ in range(50):
        nested = [nested]
    preset["regions"][0]["frequency"] = [nested] * 3000  # 343 KB
    text = json.dumps(preset)
    path = tmp_path / "spec-01.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SpecError) as caught:
        load_spec(path)
    message = f"{path}: spec is {len(text)} bytes; allowed: at most {MAX_SPEC_SIZE}"
    assert _refusal(caught.value, path) == message
    with pytest.raises(SpecError, match=f"<spec>: spec is {len(text)} characters; allowed"):
        parse_spec(text)


# --------------------------------------------------------------------------------------------
# Exemplar images (designer.fit.load_exemplar, designer.imageio.read_image)


@pytest.mark.parametrize(
    ("extension", "pixel_type", "kept"),
    [
        (".jpg", "uint8", 150),
        (".tif", "uint8", 3000),
        (".png", "uint8", 500),
        (".exr", "half", 900),
    ],
)
def test_a_truncated_image_is_refused_in_one_line(
    tmp_path: Path, extension: str, pixel_type: str, kept: int
) -> None:
    # fuzz exemplar-01, -02: OpenImageIO's JPEG and TIFF errors span lines ("Premature end of
    # JPEG file ... \nBad JPEG header", one "TIFFReadEncodedStrip failed" line per strip).
    pixels = np.random.default_rng(1).random((130, 100, 3))
    data = _image(tmp_path, f"whole{extension}", pixels, pixel_type)
    path = tmp_path / f"cut{extension}"
    path.write_bytes(data[:kept])  # the first `kept` bytes
    with pytest.raises((ImageIOError, FitError)) as caught:
        load_exemplar(path)
    _refusal(caught.value, path)


def test_a_header_declaring_a_huge_image_is_refused_before_reading(tmp_path: Path) -> None:
    # 9000 x 9000 RGBA, 16-bit, in a 189-byte PNG: OpenImageIO's own limits let it through
    # (1.3 GB as float32); it is refused before any pixel memory is allocated.
    data = _image(tmp_path, "small.png", np.zeros((4, 4, 4)), "uint16")
    path = tmp_path / "huge.png"
    path.write_bytes(fuzz.declared_size(data, 9000, 9000))
    with pytest.raises(ImageIOError) as caught:
        read_image(path)
    text = _refusal(caught.value, path)
    assert "9000x9000 pixels" in text and f"allowed: at most {MAX_READ_VALUES} values" in text


def test_an_image_whose_reader_error_is_not_utf8_is_refused_in_one_line(tmp_path: Path) -> None:
    # fuzz exemplar: an EXR whose channel list's type name has a byte 0xf8 ("chli\xf8t"):
    # OpenEXR quotes it in its error, and OpenImageIO's binding raised UnicodeDecodeError
    # from geterror() out of read_image.
    data = _image(tmp_path, "whole.exr", np.zeros((8, 8, 3)), "half")
    assert data.count(b"chlist") == 1
    path = tmp_path / "damaged.exr"
    path.write_bytes(data.replace(b"chlist", b"chli\xf8t"))
    with pytest.raises(ImageIOError) as caught:
        load_exemplar(path)
    assert "not UTF-8" in _refusal(caught.value, path)


def test_the_minimised_non_utf8_reproducer_is_refused_in_one_line(tmp_path: Path) -> None:
    # bench/fuzz.py --kind exemplar --cases 10000 --seed 1, exemplar-01.exr as minimised: an
    # EXR magic number, version 2, then an attribute name starting with byte 0xdc.
    path = tmp_path / "exemplar-01.exr"
    path.write_bytes(bytes.fromhex("762f310102000000dc0000"))
    with pytest.raises(ImageIOError) as caught:
        load_exemplar(path)
    assert "not UTF-8" in _refusal(caught.value, path)


# --------------------------------------------------------------------------------------------
# render --from IMAGE (designer.imageio.read_render_info, designer/cli/render.py)


def _from_image(tmp_path: Path, render_info: Any, extension: str = ".png") -> Path:
    """A 4 x 4 image with the default preset embedded and ``render_info`` as its
    ``gabor:render`` (JSON text of it)."""
    spec = (ROOT / "presets" / "default.json").read_text(encoding="utf-8")
    pixel_type = "uint8" if extension == ".png" else "float"
    attributes = {"gabor:spec": spec, "gabor:render": json.dumps(render_info)}
    data = _image(tmp_path, f"w{extension}", np.full((4, 4, 3), 0.5), pixel_type, **attributes)
    path = tmp_path / f"from{extension}"
    path.write_bytes(data)
    return path


def _render_from(source: Path, out: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    from designer.cli import main

    with pytest.raises(SystemExit) as exited:
        main(["render", "--from", str(source), "-o", str(out), "--backend", "cpu"])
    return int(exited.value.code or 0), capsys.readouterr().err


@pytest.mark.parametrize(
    ("width", "shown"),
    [
        ({"a": 1}, "{'a': 1} is not an integer"),  # fuzz metadata-01: TypeError, exit 1
        ("4", "'4' is not an integer"),
        (4.5, "4.5 is not an integer"),
        (True, "True is not an integer"),
        (0, "0 is out of range"),
        (-4, "-4 is out of range"),
        (10**300, f"{10**300} is out of range"),  # fuzz metadata-02: would render 10^300 wide
        (16385, "16385 is out of range"),
    ],
    ids=["dict", "string", "fraction", "bool", "zero", "negative", "huge", "one-over"],
)
def test_render_from_an_image_with_a_bad_width_is_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], width: Any, shown: str
) -> None:
    from designer.imageio import MAX_RENDER_SIDE, RenderInfoError, read_render_info

    source = _from_image(tmp_path, {"width": width, "height": 4})
    with pytest.raises(RenderInfoError) as caught:
        read_render_info(source)
    text = _refusal(caught.value, source)
    assert text == f"{source}: gabor:render.width: {shown}; allowed: 1 to {MAX_RENDER_SIDE} pixels"
    out = tmp_path / "out.png"
    code, errors = _render_from(source, out, capsys)
    assert (code, errors) == (2, f"error: {text}\n")
    assert not out.exists()


def test_render_from_an_image_with_a_window_too_large_for_a_float_uses_the_spec_window(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Seen while fixing the width: "window": [10^400, ...] raised OverflowError out of
    # parse_window (exit 1, "unexpected"); a window that cannot be used is ignored, as a
    # malformed one already was.
    from designer.imageio import read_render_info

    source = _from_image(tmp_path, {"width": 4, "height": 4, "window": [10**400, 0, 1, 1]})
    out = tmp_path / "out.exr"
    code, errors = _render_from(source, out, capsys)
    assert (code, errors) == (0, "")
    assert read_render_info(out)["window"] == [0.0, 0.0, 1.0, 1.0]  # the preset's view.window


def test_render_from_an_image_with_a_render_info_longer_than_a_spec_is_refused_unread(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # fuzz metadata, seed 1301: the gabor:render text is refused by its length before it is
    # scanned or decoded (at most MAX_SPEC_SIZE characters, what a spec may be; this tool
    # writes about 150). Valid JSON here, with a good width and height: read whole before.
    from designer.imageio import RenderInfoError, read_render_info
    from designer.spec.document import MAX_SPEC_SIZE

    info = {"width": 4, "height": 4, "pad": "x" * MAX_SPEC_SIZE}
    source = _from_image(tmp_path, info, ".exr")
    length = len(json.dumps(info))
    with pytest.raises(RenderInfoError) as caught:
        read_render_info(source)
    text = _refusal(caught.value, source)
    expected = f"{source}: gabor:render: text of {length} characters; allowed: at most "
    assert text == expected + str(MAX_SPEC_SIZE)
    out = tmp_path / "out.png"
    assert _render_from(source, out, capsys) == (2, f"error: {text}\n")
    assert not out.exists()


@pytest.mark.parametrize("attribute", ["gabor:spec", "ImageDescription"])
def test_render_from_an_image_with_a_spec_longer_than_allowed_names_the_attribute(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], attribute: str
) -> None:
    # under the header's 1 MiB bound for text, over a spec's 256 KiB: refused by its length
    # before it is decoded, naming the attribute that holds it
    from designer.spec.document import MAX_SPEC_SIZE

    text = json.dumps({"format": "gabor-noise-spec", "description": "x" * MAX_SPEC_SIZE})
    data = _image(tmp_path, "w.png", np.full((4, 4, 3), 0.5), "uint8", **{attribute: text})
    source = tmp_path / "long.png"
    source.write_bytes(data)
    out = tmp_path / "out.png"
    code, errors = _render_from(source, out, capsys)
    shown = f"{attribute}: spec is {len(text)} characters; allowed: at most {MAX_SPEC_SIZE}"
    assert (code, errors) == (2, f"error: {source}: {shown}\n")
    assert not out.exists()


def test_the_69_mb_exr_of_metadata_seed_1301_is_refused_within_the_fuzz_bounds(
    tmp_path: Path,
) -> None:
    # bench/fuzz.py --kind metadata --cases 10000 --seed 1301 (metadata-01.exr): a 4 x 4 EXR
    # whose gabor:render was a 69 MB JSON text, its window's last number nested 32 deep and
    # repeated a million times (mutated_tree: nest, then repeat). Reading every attribute,
    # then scanning the text with int64 arrays, took the worker past its 2 GiB address space
    # (MemoryError; 3.9 s of CPU to get there; in-process, without the limit, this test's
    # check failed on over 2 s of CPU in the scan, and decoding it took 22 s). Rebuilt here the
    # same way; the header walk refuses the attribute before OpenImageIO opens the file: one
    # line naming the file and the attribute, exit 2 (0.1 s of CPU for the fuzzer's own file).
    nested = "[" * 32 + "1.0" + "]" * 32
    render = '{"width": 4, "height": 4, "window": [0.0, 0.0, ' + ", ".join([nested] * 1_000_000)
    render += "]}"
    assert len(render) > 69_000_000
    spec = (ROOT / "presets" / "default.json").read_text(encoding="utf-8")
    attributes = {"gabor:render": render, "gabor:spec": spec}
    data = _image(tmp_path, "w.exr", np.full((4, 4, 3), 0.5), "float", **attributes)
    case = fuzz.Case("case.exr", data)
    assert fuzz.check_case(fuzz.Targets(tmp_path), "metadata", case, 2.0) is None
    with pytest.raises(ImageIOError) as caught:
        read_image(tmp_path / "case.exr")
    assert "EXR attribute 'gabor:render' of type 'string' is" in str(caught.value)


def test_render_from_an_image_whose_spec_text_is_not_utf8_is_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # bench/fuzz.py --kind metadata --cases 10000 --seed 1313 (metadata-01.exr): a byte 0x80
    # in gabor:spec's description. OpenImageIO's binding decoded it as a lone surrogate
    # ('\\udc80'), the spec took it, and writing the output raised RuntimeError ("basic_string:
    # construction from null is not valid", exit 1). Text that is not UTF-8 is left out as
    # unreadable, so the image has no embedded spec: one line, exit 2, nothing written.
    text = (ROOT / "presets" / "default.json").read_text(encoding="utf-8")
    text = text.replace('"description": "', '"description": "@', 1)
    data = _image(tmp_path, "w.exr", np.full((4, 4, 3), 0.5), "float", **{"gabor:spec": text})
    assert data.count(b'"description": "@') == 1
    source = tmp_path / "bad-utf8.exr"
    source.write_bytes(data.replace(b'"description": "@', b'"description": "\x80'))
    out = tmp_path / "out.png"
    code, errors = _render_from(source, out, capsys)
    assert code == 2 and errors.count("\n") == 1, errors
    assert errors.startswith(f"error: {source}: no embedded noise spec")
    assert not out.exists()


def test_the_render_info_bound_is_the_command_lines(tmp_path: Path) -> None:
    from designer.cli import MAX_SIDE
    from designer.imageio import MAX_RENDER_SIDE

    assert MAX_RENDER_SIDE == MAX_SIDE


# --------------------------------------------------------------------------------------------
# OBJ meshes (designer.material.meshes.load_obj)


def test_an_obj_coordinate_beyond_float32_is_refused_naming_the_line(tmp_path: Path) -> None:
    # fuzz obj-01: "v 1e308 ..." overflowed in the bounding-sphere radius (RuntimeWarning:
    # overflow encountered in multiply; a mesh of NaNs without warnings as errors).
    from designer.material.meshes import MeshError, load_obj

    path = tmp_path / "huge.obj"
    path.write_text("v 1e308 0 0\nv -1e308 0 0\nv 0 1 0\nf 1 2 3\n", encoding="utf-8")
    with pytest.raises(MeshError) as caught:
        load_obj(path)
    text = _refusal(caught.value, path)
    assert text.startswith(f"{path}:1: vertex: '1e308' is out of range; allowed: -3.4")


@pytest.mark.parametrize(
    "text",
    [
        "v 3e38 0 0\nv -3e38 0 0\nv 0 3e38 0\nf 1 2 3\n",  # the largest float32 coordinates
        "v 1e-320 0 0\nv 0 1e-320 0\nv 0 0 1e-320\nf 1 2 3\n",  # subnormal: the norm underflowed
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 3e38 0\nvt -3e38 0\nvt 0 3e38\nf 1/1 2/2 3/3\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1e-170 0\nvt 0 1e-170\nf 1/1 2/2 3/3\n",
    ],
    ids=["huge", "subnormal", "huge-uv", "tiny-uv"],
)
def test_an_obj_at_the_edges_of_float_range_loads_within_the_unit_sphere(
    tmp_path: Path, text: str
) -> None:
    from designer.material.meshes import load_obj

    path = tmp_path / "edge.obj"
    path.write_text(text, encoding="utf-8")
    mesh = load_obj(path)  # warnings are errors here: no overflow, no underflow to 0 / 0
    for array in (mesh.positions, mesh.normals, mesh.uvs, mesh.dpdu, mesh.dpdv):
        assert np.all(np.isfinite(array))
    assert 0.99 < np.max(np.linalg.norm(mesh.positions, axis=1)) <= 1 + 1e-6
    assert all(0 < extent < np.inf for extent in mesh.uv_extent)


# --------------------------------------------------------------------------------------------
# The GUI's state files (designer.gui.files, recent, browser): a damaged one is ignored


@pytest.mark.parametrize("written_at", [10**400, float("inf"), float("nan"), True, "1.7e9"])
def test_a_recovery_file_with_a_bad_timestamp_is_read_as_of_unknown_age(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, written_at: Any
) -> None:
    # fuzz state-01: "written_at": 1000...0 (400 digits) raised OverflowError (int too large
    # to convert to float) out of read_recovery, and so out of the GUI's start-up.
    from designer.gui import files

    monkeypatch.setenv(files.STATE_DIR_ENV, str(tmp_path))
    preset = json.loads((ROOT / "presets" / "default.json").read_text(encoding="utf-8"))
    envelope = {"format": files.RECOVERY_FORMAT, "version": 1, "source": None, "spec": preset}
    text = json.dumps({**envelope, "written_at": written_at})
    (tmp_path / "recovery.json").write_text(text, encoding="utf-8")
    recovery = files.read_recovery()
    assert recovery is not None and recovery.written_at == 0.0
    assert files.find_recovery(str(ROOT / "presets" / "default.json")) is None  # stale


def test_a_huge_state_file_is_ignored_unread(tmp_path: Path) -> None:
    # fuzz state, seed 901 (bench/fuzz.py --kind state --cases 10000): a browser.json of
    # 524 MB (deep nesting, pretty-printed) kept the reader past the 2 s bound: reading,
    # decoding and scanning it all. Now anything over MAX_STATE_FILE_SIZE is damaged, unread.
    from designer.gui import files

    path = tmp_path / "browser.json"
    valid = b'{"format": "gabor-designer-browser", "folders": []}'
    path.write_bytes(valid + b" " * (files.MAX_STATE_FILE_SIZE + 1 - len(valid)))  # valid JSON
    assert files.read_state_file(path, "gabor-designer-browser") is None
    small = tmp_path / "ok.json"
    small.write_text('{"format": "gabor-designer-browser", "folders": []}', encoding="utf-8")
    assert files.read_state_file(small, "gabor-designer-browser") == {
        "format": "gabor-designer-browser",
        "folders": [],
    }


def test_a_bandwidth_too_small_to_have_a_radius_is_refused_in_one_line(tmp_path: Path) -> None:
    # bench/fuzz.py --kind spec --seed 1200 (once the harness got past its own slow case): a
    # periodic spec with bandwidth 1e-320 crashed validation (OverflowError: the kernel radius
    # was infinite); 1e-12 and 1e-4 crashed the renderer (MemoryError in the normalisation's
    # quadrature, 1e5 nodes per period count). Now bandwidths below 1e-9 are refused, and the
    # quadrature takes the closed form past 160 periods, so tiny legal bandwidths render.
    from designer.api import render
    from designer.spec import load_spec, parse_spec

    text = (
        '{"format":"gabor-noise-spec","version":4,"name":".","kernel":{"bandwidth":1e-320},'
        '"regions":[{"frequency":[0.5,3]}],"view":{"window":[0,0,2,2],"periodic":true}}'
    )
    path = tmp_path / "case.json"
    path.write_text(text)
    with pytest.raises(Exception) as caught:
        load_spec(path)
    assert str(caught.value) == (
        f"{path}: kernel.bandwidth: 1e-320 is out of range; allowed: >= 1e-09"
    )
    for bandwidth in (1e-9, 1e-4):
        spec = parse_spec(
            text.replace("1e-320", repr(bandwidth)).replace('"periodic":true', '"z":0')
        )
        image = render(spec, 8, 8, backend="cpu")
        assert np.all(np.isfinite(image))
