"""OpenImageIO round trips: float EXR/TIFF, 8/16-bit PNG, embedded spec, atomic writes."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio
import pytest

from designer import imageio
from designer.api import render
from designer.colormap import apply_colormap, quantize
from designer.imageio import (
    ImageIOError,
    MissingSpecError,
    UnsupportedFormatError,
    atomic_output,
    image_kind,
    read_image,
    read_render_info,
    read_spec_from_image,
    write_display_image,
    write_float_image,
    write_image,
    write_images,
)
from designer.spec import NoiseSpec, SpecError, parse_spec

WIDTH, HEIGHT = 48, 32  # not square: a transposed image would fail


@pytest.fixture(scope="module")
def spec() -> NoiseSpec:
    return parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 1,
            "name": "imageio-test é",  # non-ASCII survives the metadata round trip
            "seed": 11,
            "kernel": {"bandwidth": 12.0, "impulses_per_kernel": 16},
            "regions": [{"frequency": [10, 14], "orientation": [10, 80], "weight": 1}],
            "colormap": {"stops": [[0, "#102030"], [0.5, "#80ff00"], [1, "#fafafa"]]},
            "view": {"window": [0.25, -0.5, 1.25, 0.25], "z": 0},
        }
    )


@pytest.fixture(scope="module")
def noise(spec: NoiseSpec) -> np.ndarray:
    return render(spec, WIDTH, HEIGHT, backend="cpu")


def _temp_files(directory: Path) -> list[str]:
    return sorted(name for name in os.listdir(directory) if ".tmp" in name)


@pytest.mark.parametrize("suffix", [".exr", ".tif", ".tiff"])
def test_float_round_trip_is_bit_exact(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray, suffix: str
) -> None:
    path = tmp_path / f"noise{suffix}"
    write_float_image(path, noise, spec)
    pixels, metadata = read_image(path)
    assert pixels.shape == (HEIGHT, WIDTH, 1)
    assert pixels.dtype == np.float32
    np.testing.assert_array_equal(pixels[:, :, 0], noise)
    assert metadata["format"] == "float"
    assert metadata["channelnames"] == ("Y",)
    assert metadata["compression"].startswith("zip")
    assert _temp_files(tmp_path) == []


@pytest.mark.parametrize("bits", [8, 16])
def test_png_holds_the_quantized_colormap(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray, bits: int
) -> None:
    path = tmp_path / "noise.png"
    write_image(path, noise, spec, bits=bits)
    pixels, metadata = read_image(path)
    assert pixels.shape == (HEIGHT, WIDTH, 3)
    assert metadata["format"] == ("uint8" if bits == 8 else "uint16")
    expected = quantize(apply_colormap(noise, spec.colormap.resolved_stops()), bits)
    stored = np.rint(pixels.astype(np.float64) * (2**bits - 1)).astype(np.int64)
    np.testing.assert_array_equal(stored, expected)
    # the colours really vary (not a constant image written by mistake)
    assert len(np.unique(stored.reshape(-1, 3), axis=0)) > 50


@pytest.mark.parametrize("suffix", [".exr", ".tif", ".tiff", ".png"])
def test_embedded_spec_round_trips(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray, suffix: str
) -> None:
    path = tmp_path / f"noise{suffix}"
    write_image(path, noise, spec)
    assert read_spec_from_image(path) == spec


def test_metadata_that_survives_each_format(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray
) -> None:
    survived: dict[str, set[str]] = {}
    keys = {imageio.META_SPEC, imageio.META_DESCRIPTION, imageio.META_RENDER, "Software"}
    for suffix in (".exr", ".tif", ".png"):
        path = tmp_path / f"noise{suffix}"
        write_image(path, noise, spec, render_info={"backend": "cpu"})
        _, metadata = read_image(path)
        survived[suffix] = keys & set(metadata)
    assert survived[".exr"] == keys
    assert survived[".png"] == keys
    assert survived[".tif"] == {imageio.META_DESCRIPTION, "Software"}  # TIFF: standard tags


@pytest.mark.parametrize("suffix", [".exr", ".png"])
def test_render_info_records_size_window_and_extras(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray, suffix: str
) -> None:
    path = tmp_path / f"noise{suffix}"
    write_image(path, noise, spec, bits=16, render_info={"backend": "cpu", "window": (0, 0, 2, 1)})
    info = read_render_info(path)
    assert info["width"] == WIDTH and info["height"] == HEIGHT
    assert info["window"] == [0.0, 0.0, 2.0, 1.0]
    assert info["backend"] == "cpu"
    assert info["encoding"] == ("n" if suffix == ".exr" else "colormap")
    assert info["bits"] == (32 if suffix == ".exr" else 16)


def test_render_info_of_tiff_is_its_pixel_size(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray
) -> None:
    path = tmp_path / "noise.tif"
    write_image(path, noise, spec)
    assert read_render_info(path) == {"width": WIDTH, "height": HEIGHT}


def test_two_dimensional_arrays_are_written_with_a_channel_axis(
    tmp_path: Path, spec: NoiseSpec
) -> None:
    ramp = np.arange(15, dtype=np.float32).reshape(3, 5) - 7.0
    exr = tmp_path / "ramp.exr"
    write_float_image(exr, ramp, spec)
    pixels, _ = read_image(exr)
    assert pixels.shape == (3, 5, 1)
    np.testing.assert_array_equal(pixels[:, :, 0], ramp)
    # (H, W, 1) is accepted too and gives the same file content
    write_float_image(tmp_path / "ramp1.exr", ramp[:, :, None], spec)
    np.testing.assert_array_equal(read_image(tmp_path / "ramp1.exr")[0], pixels)
    # a 2-D grey display image becomes a one-channel PNG
    grey = np.linspace(0.0, 1.0, 15).reshape(3, 5)
    png = tmp_path / "grey.png"
    write_display_image(png, grey, spec, bits=16)
    pixels, metadata = read_image(png)
    assert pixels.shape == (3, 5, 1)
    assert metadata["channelnames"] == ("Y",)
    np.testing.assert_array_equal(
        np.rint(pixels[:, :, 0].astype(np.float64) * 65535), quantize(grey, 16)
    )


def test_display_image_accepts_integer_pixels_of_the_right_type(
    tmp_path: Path, spec: NoiseSpec
) -> None:
    pixels = np.arange(24, dtype=np.uint8).reshape(2, 4, 3) * 10
    write_display_image(tmp_path / "q.png", pixels, spec, bits=8)
    read, _ = read_image(tmp_path / "q.png")
    np.testing.assert_array_equal(np.rint(read * 255), pixels)
    with pytest.raises(ValueError, match="uint16"):
        write_display_image(tmp_path / "q16.png", pixels, spec, bits=16)
    assert not (tmp_path / "q16.png").exists()


def test_unsupported_extension_lists_the_supported_ones(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray
) -> None:
    for name in ("noise.jpg", "noise"):
        with pytest.raises(UnsupportedFormatError, match=r"\.exr, \.tif, \.tiff, \.png"):
            write_image(tmp_path / name, noise, spec)
    with pytest.raises(UnsupportedFormatError):
        write_float_image(tmp_path / "noise.png", noise, spec)
    with pytest.raises(UnsupportedFormatError):
        write_display_image(tmp_path / "noise.exr", noise, spec)
    assert os.listdir(tmp_path) == []
    assert image_kind("A.EXR") == "float" and image_kind("b.Png") == "display"


def test_missing_directory_is_a_clear_error(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray
) -> None:
    with pytest.raises(ImageIOError, match="No such file or directory"):
        write_image(tmp_path / "missing" / "noise.exr", noise, spec)
    assert os.listdir(tmp_path) == []


def _write_then_fail(*args: Any, **kwargs: Any) -> None:
    original_write_oiio(*args, **kwargs)  # the temporary file is complete...
    raise ImageIOError("simulated failure after writing")  # ...and then something fails


original_write_oiio = imageio._write_oiio


@pytest.mark.parametrize("suffix", [".exr", ".png"])
def test_failed_write_leaves_the_old_file_and_no_temporary(
    tmp_path: Path,
    spec: NoiseSpec,
    noise: np.ndarray,
    suffix: str,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    path = tmp_path / f"noise{suffix}"
    path.write_bytes(b"old content")
    monkeypatch.setattr(imageio, "_write_oiio", _write_then_fail)
    with pytest.raises(ImageIOError, match="simulated failure"):
        write_image(path, noise, spec)
    assert path.read_bytes() == b"old content"
    assert os.listdir(tmp_path) == [path.name]


class _FailingOutput:
    """Wraps an ImageOutput whose write_image fails like OIIO does (False + geterror)."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner

    def open(self, *args: Any) -> bool:
        return bool(self.inner.open(*args))

    def write_image(self, pixels: Any) -> bool:
        return False

    def geterror(self) -> str:
        return "simulated OIIO error text"

    def close(self) -> bool:
        return bool(self.inner.close())


class _FakeImageOutput:
    @staticmethod
    def create(path: str) -> _FailingOutput:
        return _FailingOutput(oiio.ImageOutput.create(path))


class _FakeOiio:
    ImageOutput = _FakeImageOutput
    FLOAT = oiio.FLOAT
    UINT8 = oiio.UINT8
    UINT16 = oiio.UINT16
    ImageSpec = oiio.ImageSpec

    @staticmethod
    def geterror() -> str:
        return ""


def test_oiio_error_text_is_reported_and_nothing_is_left(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(imageio, "oiio", _FakeOiio)
    with pytest.raises(ImageIOError, match="simulated OIIO error text") as caught:
        write_image(tmp_path / "noise.tif", noise, spec)
    assert "noise.tif" in str(caught.value)
    assert os.listdir(tmp_path) == []


def test_several_outputs_are_all_or_nothing(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: list[str] = []

    def fail_on_second(temp: str, *args: Any, **kwargs: Any) -> None:
        calls.append(temp)
        if len(calls) == 2:
            raise ImageIOError("simulated failure of the second output")
        original_write_oiio(temp, *args, **kwargs)

    monkeypatch.setattr(imageio, "_write_oiio", fail_on_second)
    outputs = [tmp_path / "a.exr", tmp_path / "b.png"]
    with pytest.raises(ImageIOError, match="second output"):
        write_images(outputs, noise, spec)
    assert os.listdir(tmp_path) == []
    monkeypatch.undo()
    write_images(outputs, noise, spec, bits=16)
    assert sorted(os.listdir(tmp_path)) == ["a.exr", "b.png"]
    assert read_image(outputs[1])[1]["format"] == "uint16"


def test_atomic_output_replaces_only_on_success(tmp_path: Path) -> None:
    """The wrapper of designer.atomic.atomic_output (tests/test_atomic.py has the rest)."""
    path = tmp_path / "plot.png"
    path.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_output(path) as temp:
        Path(temp).write_bytes(b"half")
        raise RuntimeError("boom")
    assert path.read_bytes() == b"old" and os.listdir(tmp_path) == ["plot.png"]
    with pytest.raises(ImageIOError, match=r"cannot write .*missing.*plot\.png"):
        with atomic_output(tmp_path / "missing" / "plot.png"):
            pass


def test_new_files_get_normal_permissions(
    tmp_path: Path, spec: NoiseSpec, noise: np.ndarray
) -> None:
    path = tmp_path / "noise.exr"
    write_image(path, noise, spec)
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~umask


def _write_plain_png(path: Path, attributes: dict[str, str]) -> None:
    output = oiio.ImageOutput.create(str(path))
    image_spec = oiio.ImageSpec(4, 3, 1, oiio.UINT8)
    for key, value in attributes.items():
        image_spec.attribute(key, value)
    assert output.open(str(path), image_spec)
    assert output.write_image(np.zeros((3, 4, 1), dtype=np.uint8))
    output.close()


def test_image_without_a_spec_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "plain.png"
    _write_plain_png(path, {"ImageDescription": "a holiday photo"})
    with pytest.raises(MissingSpecError, match="no embedded noise spec"):
        read_spec_from_image(path)


def test_invalid_embedded_spec_names_the_image(tmp_path: Path) -> None:
    path = tmp_path / "broken.png"
    _write_plain_png(path, {imageio.META_SPEC: '{"format": "gabor-noise-spec", "version": 1}'})
    with pytest.raises(SpecError) as caught:
        read_spec_from_image(path)
    assert str(caught.value).startswith(f"{path}: ")
    assert any("name: missing required field" in line for line in caught.value.lines())


def test_reading_a_non_image_reports_oiio_error(tmp_path: Path) -> None:
    path = tmp_path / "spec.json"
    path.write_text("{}")
    with pytest.raises(ImageIOError, match=r"spec\.json.*could not find a format reader"):
        read_image(path)
    with pytest.raises(ImageIOError, match="no such file"):
        read_image(tmp_path / "missing.exr")


def _damaged_pngs(directory: Path) -> list[Path]:
    """A truncated PNG and one whose compressed data is corrupt under a correct CRC: libpng
    prints its own "libpng error: ..." line on stderr for both."""
    import struct
    import zlib

    good = directory / "good.png"
    pixels = (np.random.default_rng(7).random((64, 64, 3)) * 255).astype(np.uint8)
    output = oiio.ImageOutput.create(str(good))
    assert output.open(str(good), oiio.ImageSpec(64, 64, 3, "uint8"))
    assert output.write_image(pixels)
    output.close()
    data = good.read_bytes()
    truncated = directory / "truncated.png"
    truncated.write_bytes(data[: len(data) // 2])
    start = data.index(b"IDAT")
    length = struct.unpack(">I", data[start - 4 : start])[0]
    body = bytearray(data[start + 4 : start + 4 + length])
    body[10] ^= 0xFF
    body[20] ^= 0x55
    crc = struct.pack(">I", zlib.crc32(b"IDAT" + bytes(body)))
    corrupt = directory / "corrupt.png"
    corrupt.write_bytes(data[: start + 4] + bytes(body) + crc + data[start + 8 + length :])
    return [truncated, corrupt]


def test_damaged_png_is_one_line_and_libpng_prints_nothing(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    for path in _damaged_pngs(tmp_path):
        with pytest.raises(ImageIOError) as caught:
            read_image(path)
        assert "\n" not in str(caught.value)
        assert str(caught.value).startswith(f"cannot read {path}: ")
        assert "PNG" in str(caught.value)  # libpng's reason is in the error itself
        captured = capfd.readouterr()
        assert captured.err == "", path  # before the fix: "libpng error: IDAT: ..."


def test_native_stderr_of_a_good_read_is_passed_on(capfd: pytest.CaptureFixture[str]) -> None:
    with imageio._native_stderr_held():
        os.write(2, b"libpng warning: kept\n")
    assert capfd.readouterr().err == "libpng warning: kept\n"
    with pytest.raises(RuntimeError), imageio._native_stderr_held():
        os.write(2, b"libpng error: dropped\n")
        raise RuntimeError("the read failed")
    assert capfd.readouterr().err == ""
    os.write(2, b"after\n")  # fd 2 is restored
    assert capfd.readouterr().err == "after\n"
