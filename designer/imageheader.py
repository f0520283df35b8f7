"""Image headers bounded before OpenImageIO sees them: a cheap walk over EXR and PNG metadata.

OpenImageIO reads every attribute of an image's header when it opens the file, whatever the
attribute's size: a 69 MB EXR whose header held one huge text attribute (found by
``bench/fuzz.py --kind metadata --seed 1301``) cost seconds of CPU and hundreds of megabytes
before :mod:`designer.imageio` could look at it. :func:`check_image_header` walks the header in
pure Python, reading only names, types and sizes (values are skipped by seeking, except the
compressed text of a PNG, which is inflated up to the bound), and refuses

- a text attribute (EXR ``string`` or ``stringvector``; PNG ``tEXt``, ``zTXt``, ``iTXt`` once
  inflated, ``eXIf``) over :data:`MAX_TEXT_ATTRIBUTE` bytes: this tool's own are a few
  kilobytes (the spec is at most 256 KiB);
- any other EXR attribute over :data:`MAX_ATTRIBUTE` bytes (a preview image of 2048 x 2048
  RGBA fits);
- more than :data:`MAX_ATTRIBUTES` attributes (EXR, every part together) or chunks before the
  image data (PNG).

A header the walk cannot follow (a name without its terminating NUL, a negative size, the file
ending early) is left to OpenImageIO, which follows the same grammar and refuses it itself;
other formats are not walked.
"""

from __future__ import annotations

import os
import struct
import zlib
from typing import BinaryIO

__all__ = [
    "MAX_ATTRIBUTE",
    "MAX_ATTRIBUTES",
    "MAX_TEXT_ATTRIBUTE",
    "HeaderLimitError",
    "check_image_header",
]

MAX_TEXT_ATTRIBUTE = 1 << 20
"""Largest text attribute read, bytes (1 MiB; PNG compressed text: once inflated)."""

MAX_ATTRIBUTE = 1 << 24
"""Largest EXR attribute of another type read, bytes (16 MiB)."""

MAX_ATTRIBUTES = 4096
"""Most EXR attributes (all parts together), or PNG chunks before the image data, read."""

EXR_MAGIC = b"v/1\x01"
EXR_MULTIPART = 0x1000
EXR_TEXT_TYPES = (b"string", b"stringvector")
MAX_EXR_NAME = 255  # bytes before the NUL: 31 in a file without the long-names flag

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PNG_TEXT_CHUNKS = (b"tEXt", b"zTXt", b"iTXt", b"eXIf")
PNG_IMAGE_CHUNKS = (b"IDAT", b"IEND")
PNG_MAX_KEYWORD = 79  # bytes before the NUL


class HeaderLimitError(ValueError):
    """An image header beyond a bound: one line, the attribute named and the allowed range."""


def check_image_header(path: str | os.PathLike[str]) -> None:
    """Refuse an EXR or PNG whose header holds an attribute (or attributes) beyond the bounds.

    Reads at most a few bytes per attribute (and a PNG's compressed text, up to the bound);
    a file of another format, or shorter than its signature, passes unread.

    Parameters
    ----------
    path : str or path-like
        An existing file.

    Returns
    -------
    None
        The header is within the bounds, or is not one the walk follows (left to the reader).

    Raises
    ------
    HeaderLimitError
        An attribute over :data:`MAX_TEXT_ATTRIBUTE` (text) or :data:`MAX_ATTRIBUTE` bytes, or
        more than :data:`MAX_ATTRIBUTES`; the message is one line naming the attribute
        (without the file: the caller names it).
    OSError
        The file cannot be opened.
    """
    with open(path, "rb") as handle:
        signature = handle.read(8)
        if signature[:4] == EXR_MAGIC and len(signature) == 8:
            _check_exr(handle, struct.unpack("<I", signature[4:])[0])
        elif signature == PNG_SIGNATURE:
            _check_png(handle)


def _shown(name: bytes) -> str:
    """A name from the file, quoted on one line (``repr`` escapes newlines and odd bytes)."""
    return repr(name.decode("utf-8", errors="replace"))


def _terminated(handle: BinaryIO, longest: int) -> bytes | None:
    """The bytes before the next NUL (which is consumed), or None when there is none within
    ``longest`` bytes."""
    start = handle.tell()
    data = handle.read(longest + 1)
    end = data.find(b"\0")
    if end < 0:
        return None
    handle.seek(start + end + 1)
    return data[:end]


def _check_exr(handle: BinaryIO, version: int) -> None:
    """Walk the header (every part's, for a multi-part file) from just after the version."""
    file_size = os.fstat(handle.fileno()).st_size
    count = 0
    while True:  # one part's header per pass; a multi-part file ends the list with a NUL
        name = _terminated(handle, MAX_EXR_NAME)
        if not name:  # an empty name ends the header (or the part list); None: malformed
            if name is None or not version & EXR_MULTIPART or count == 0:
                return
            name = _terminated(handle, MAX_EXR_NAME)  # the next part's first attribute
            if not name:
                return
        kind = _terminated(handle, MAX_EXR_NAME)
        size_bytes = handle.read(4)
        if kind is None or len(size_bytes) < 4:
            return
        size = struct.unpack("<i", size_bytes)[0]
        count += 1
        if count > MAX_ATTRIBUTES:
            raise HeaderLimitError(
                f"EXR header has more than {MAX_ATTRIBUTES} attributes; allowed: at most "
                f"{MAX_ATTRIBUTES}"
            )
        text = kind in EXR_TEXT_TYPES
        bound = MAX_TEXT_ATTRIBUTE if text else MAX_ATTRIBUTE
        if size > bound:
            what = "a text attribute" if text else "an attribute of this type"
            raise HeaderLimitError(
                f"EXR attribute {_shown(name)} of type {_shown(kind)} is {size} bytes; "
                f"allowed: 0 to {bound} bytes for {what}"
            )
        if size < 0 or handle.tell() + size > file_size:
            return
        handle.seek(size, os.SEEK_CUR)


def _check_png(handle: BinaryIO) -> None:
    """Walk the chunks from just after the signature up to the first image data chunk."""
    for _ in range(MAX_ATTRIBUTES):
        head = handle.read(8)
        if len(head) < 8:
            return
        length, kind = struct.unpack(">I", head[:4])[0], head[4:]
        if kind in PNG_IMAGE_CHUNKS:
            return
        if kind in PNG_TEXT_CHUNKS:
            _check_png_text(handle, kind, length)
        handle.seek(length + 4, os.SEEK_CUR)  # the data (or what is left of it) and the CRC
    raise HeaderLimitError(
        f"PNG has more than {MAX_ATTRIBUTES} chunks before its image data; allowed: at most "
        f"{MAX_ATTRIBUTES}"
    )


def _check_png_text(handle: BinaryIO, kind: bytes, length: int) -> None:
    """Refuse a text chunk over the bound, compressed text by its inflated size; leaves the
    file where the chunk's data starts."""
    start = handle.tell()
    keyword = _terminated(handle, PNG_MAX_KEYWORD) if kind != b"eXIf" else b"Exif"
    name = f"{kind.decode('ascii')} {_shown(keyword or b'')}"
    allowed = f"allowed: 0 to {MAX_TEXT_ATTRIBUTE} bytes for a text attribute"
    if length > MAX_TEXT_ATTRIBUTE:
        raise HeaderLimitError(f"PNG text chunk {name} is {length} bytes; {allowed}")
    compressed = False
    if keyword is not None and kind == b"zTXt":
        compressed = handle.read(1) == b"\0"  # method 0, deflate; others are not read
    elif keyword is not None and kind == b"iTXt":
        flags = handle.read(2)
        compressed = flags[:1] == b"\1"
        for _ in range(2):  # language tag, translated keyword
            if _terminated(handle, max(0, length - (handle.tell() - start))) is None:
                compressed = False
                break
    if compressed:
        data = handle.read(max(0, length - (handle.tell() - start)))
        inflater = zlib.decompressobj()
        try:
            inflated = len(inflater.decompress(data, MAX_TEXT_ATTRIBUTE + 1))
        except zlib.error:  # damaged: libpng refuses (or skips) it
            inflated = 0
        if inflated > MAX_TEXT_ATTRIBUTE:
            raise HeaderLimitError(
                f"PNG text chunk {name} inflates to more than {MAX_TEXT_ATTRIBUTE} bytes; {allowed}"
            )
    handle.seek(start)
