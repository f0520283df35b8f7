"""Hostile input to the readers of outside files (issue 29): a fixed-seed fuzz sample of every
kind, and each failure ``bench/fuzz.py`` found, kept as a regression test.

The sample runs the harness in-process (``run_cases``: Hypothesis generation with a fixed seed,
every case under the time bound, warnings as errors); the full runs (10^4 to 10^5 cases per
kind, in bounded worker subprocesses) are ``python bench/fuzz.py``. A reproducer here is the
minimised input the harness wrote, inline, or rebuilt from a valid file by the same mutation.
"""

from __future__ import annotations

import importlib.util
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
