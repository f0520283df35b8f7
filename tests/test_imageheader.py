"""Image headers bounded before OpenImageIO reads them (designer.imageheader, issue 29).

Found by ``bench/fuzz.py --kind metadata --cases 10000 --seed 1301``: a 69 MB EXR whose header
held one huge attribute. The files here are built small (an attribute just over the bound) or
by hand (a PNG chunk that declares a size it does not hold); each test asserts a refusal that
the reader without the walk does not make (OpenImageIO opens all of them), or that a valid file
still passes.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio
import pytest

from designer import imageheader
from designer.imageheader import (
    MAX_ATTRIBUTE,
    MAX_ATTRIBUTES,
    MAX_TEXT_ATTRIBUTE,
    HeaderLimitError,
    check_image_header,
)
from designer.imageio import ImageIOError, read_image

TEXT_ALLOWED = f"allowed: 0 to {MAX_TEXT_ATTRIBUTE} bytes for a text attribute"


def _write(path: Path, specs: list[Any]) -> Path:
    """An image of one or more 4 x 4 float parts, one per ImageSpec."""
    output = oiio.ImageOutput.create(str(path))
    assert output is not None and output.open(str(path), tuple(specs))
    for number, spec in enumerate(specs):
        if number:
            assert output.open(str(path), spec, "AppendSubimage")
        pixels = np.zeros((spec.height, spec.width, spec.nchannels), dtype=np.float32)
        assert output.write_image(pixels)
    output.close()
    return path


def _spec(pixel_type: str = "float", **attributes: Any) -> Any:
    spec = oiio.ImageSpec(4, 4, 3, pixel_type)
    for name, value in attributes.items():
        spec.attribute(name.replace("_", ":"), value)
    return spec


def _refused(path: Path) -> str:
    """The one-line refusal of ``path``, through the walk and through read_image."""
    with pytest.raises(HeaderLimitError) as walked:
        check_image_header(path)
    with pytest.raises(ImageIOError) as read:
        read_image(path)
    text = str(read.value)
    assert text == f"cannot read {path}: {walked.value}"
    assert "\n" not in text
    return text


@pytest.mark.parametrize("extension", [".exr", ".png"])
def test_a_valid_image_with_text_up_to_the_bound_passes(tmp_path: Path, extension: str) -> None:
    pixel_type = "float" if extension == ".exr" else "uint8"
    # PNG: a text chunk is its keyword, a NUL and the text; EXR: the attribute is the text
    text = "x" * (MAX_TEXT_ATTRIBUTE - (len("gabor:render") + 1) * (extension == ".png"))
    path = _write(tmp_path / f"ok{extension}", [_spec(pixel_type, gabor_render=text)])
    check_image_header(path)
    assert read_image(path)[1]["gabor:render"] == text


@pytest.mark.parametrize(
    ("extension", "what"),
    [
        (".exr", "EXR attribute 'gabor:render' of type 'string' is 1048577 bytes"),
        (".png", "PNG text chunk tEXt 'gabor:render' is 1048590 bytes"),
    ],
)
def test_a_text_attribute_over_the_bound_is_refused_naming_it(
    tmp_path: Path, extension: str, what: str
) -> None:
    pixel_type = "float" if extension == ".exr" else "uint8"
    spec = _spec(pixel_type, gabor_render="x" * (MAX_TEXT_ATTRIBUTE + 1))
    path = _write(tmp_path / f"big{extension}", [spec])
    assert _refused(path).endswith(f"{what}; {TEXT_ALLOWED}")


def test_a_huge_attribute_in_the_second_part_of_a_multipart_exr_is_refused(
    tmp_path: Path,
) -> None:
    first, second = _spec(), _spec(ImageDescription="y" * (MAX_TEXT_ATTRIBUTE + 1))
    first.attribute("oiio:subimagename", "a")
    second.attribute("oiio:subimagename", "b")
    path = _write(tmp_path / "parts.exr", [first, second])
    assert struct.unpack("<I", path.read_bytes()[4:8])[0] & imageheader.EXR_MULTIPART
    assert "'comments' of type 'string' is 1048577 bytes" in _refused(path)


def _exr_with_attribute(tmp_path: Path, kind: bytes, size: int, count: int = 1) -> Path:
    """A valid 4 x 4 EXR with ``count`` attributes of type ``kind`` declaring ``size`` bytes
    spliced in at the start of its header (their values: zeros, up to the end of the file)."""
    path = _write(tmp_path / "base.exr", [_spec()])
    data = path.read_bytes()
    added = b"".join(
        f"extra{i}".encode() + b"\0" + kind + b"\0" + struct.pack("<i", size) + bytes(min(size, 64))
        for i in range(count)
    )
    spliced = tmp_path / "spliced.exr"
    spliced.write_bytes(data[:8] + added + data[8:])
    return spliced


def test_an_exr_attribute_of_another_type_has_the_larger_bound(tmp_path: Path) -> None:
    # a 2 MiB preview image is allowed (the walk declares it fine; the file then ends early,
    # which is OpenImageIO's to refuse); 16 MiB and one byte is not
    check_image_header(_exr_with_attribute(tmp_path, b"preview", 2 * MAX_TEXT_ATTRIBUTE))
    path = _exr_with_attribute(tmp_path, b"preview", MAX_ATTRIBUTE + 1)
    text = _refused(path)
    assert text.endswith(
        f"EXR attribute 'extra0' of type 'preview' is {MAX_ATTRIBUTE + 1} bytes; "
        f"allowed: 0 to {MAX_ATTRIBUTE} bytes for an attribute of this type"
    )


def test_an_exr_with_too_many_attributes_is_refused(tmp_path: Path) -> None:
    path = _exr_with_attribute(tmp_path, b"int", 4, count=MAX_ATTRIBUTES)
    assert f"more than {MAX_ATTRIBUTES} attributes" in _refused(path)


def test_an_attribute_name_with_a_newline_is_shown_on_one_line(tmp_path: Path) -> None:
    path = _write(tmp_path / "base.exr", [_spec()])
    data = path.read_bytes()
    added = b"bad\nname\xff\0string\0" + struct.pack("<i", 2**31 - 1)
    (tmp_path / "odd.exr").write_bytes(data[:8] + added + data[8:])
    assert "EXR attribute 'bad\\nname\ufffd' of type 'string' is 2147483647 bytes" in _refused(
        tmp_path / "odd.exr"
    )


def _png_chunk(kind: bytes, payload: bytes, length: int | None = None) -> bytes:
    crc = zlib.crc32(kind + payload) & 0xFFFFFFFF
    declared = len(payload) if length is None else length
    return struct.pack(">I", declared) + kind + payload + struct.pack(">I", crc)


def _png_with(tmp_path: Path, *chunks: bytes) -> Path:
    """A valid 4 x 4 PNG with ``chunks`` inserted after its IHDR."""
    data = _write(tmp_path / "base.png", [_spec("uint8")]).read_bytes()
    path = tmp_path / "chunks.png"
    path.write_bytes(data[:33] + b"".join(chunks) + data[33:])
    return path


def test_a_png_text_chunk_declaring_more_than_the_bound_is_refused_unread(
    tmp_path: Path,
) -> None:
    path = _png_with(tmp_path, _png_chunk(b"tEXt", b"gabor:spec\0{}", length=2**31))
    assert _refused(path).endswith(
        f"PNG text chunk tEXt 'gabor:spec' is {2**31} bytes; {TEXT_ALLOWED}"
    )


@pytest.mark.parametrize("kind", [b"zTXt", b"iTXt"])
def test_png_compressed_text_is_bounded_by_its_inflated_size(tmp_path: Path, kind: bytes) -> None:
    # 64 MiB of spaces deflate to 64 KiB: a small chunk that OpenImageIO would inflate whole
    bomb = zlib.compress(b" " * (64 << 20), 9)
    assert len(bomb) < MAX_TEXT_ATTRIBUTE // 8
    head = b"\0" if kind == b"zTXt" else b"\1\0en\0Spec\0"
    path = _png_with(tmp_path, _png_chunk(kind, b"gabor:spec\0" + head + bomb))
    assert _refused(path).endswith(
        f"PNG text chunk {kind.decode()} 'gabor:spec' inflates to more than "
        f"{MAX_TEXT_ATTRIBUTE} bytes; {TEXT_ALLOWED}"
    )
    small = zlib.compress(b'{"a": 1}')
    check_image_header(_png_with(tmp_path, _png_chunk(kind, b"gabor:spec\0" + head + small)))


def test_a_png_with_too_many_chunks_before_its_image_data_is_refused(tmp_path: Path) -> None:
    path = _png_with(tmp_path, *[_png_chunk(b"tIME", bytes(7))] * MAX_ATTRIBUTES)
    assert f"more than {MAX_ATTRIBUTES} chunks before its image data" in _refused(path)


@pytest.mark.parametrize(
    "data",
    [
        b"",
        b"v/1",
        b"v/1\x01\x02\x00\x00\x00",
        b"v/1\x01\x02\x00\x00\x00" + b"a" * 300,
        b"\x89PNG\r\n\x1a\n\x00\x00",
    ],
    ids=["empty", "short-magic", "no-header", "name-without-nul", "cut-chunk"],
)
def test_a_header_the_walk_cannot_follow_is_left_to_the_reader(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "cut.exr"
    path.write_bytes(data)
    check_image_header(path)  # passes: OpenImageIO refuses it, in one line
    with pytest.raises(ImageIOError, match=rf"^cannot read {path}: "):
        read_image(path)
