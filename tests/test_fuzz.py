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


def _refusal(error: BaseException, path: Path) -> str:
    text = str(error)
    assert "\n" not in text and "\r" not in text, text
    assert str(path) in text, text
    return text


def _image(tmp_path: Path, name: str, pixels: Any, pixel_type: str, **attributes: Any) -> bytes:
    return bytes(fuzz.write_test_image(tmp_path / name, np.asarray(pixels), pixel_type, attributes))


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
