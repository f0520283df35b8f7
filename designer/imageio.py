"""Image files through OpenImageIO: float EXR/TIFF, 8/16-bit PNG, with the spec embedded.

Outputs (contract: Images)
--------------------------
- ``.exr``, ``.tif``, ``.tiff``: one float32 channel ``"Y"`` holding ``n`` itself, unmapped,
  zip-compressed (a phasor output: its value, ``profile(arg Z)``). An EXR may instead hold
  several named float channels (``value``, ``phase``, ``intensity``; :func:`write_images`
  with ``channels``); OpenEXR keeps them sorted by name, so :func:`read_channels` reads them
  by name.
- ``.png``: ``colormap(clamp(0.5 + n / 6, 0, 1))`` as RGB (or grey), 8 or 16 bits per channel,
  rounded half up (:mod:`designer.colormap`); a phasor output maps ``0.5 + 0.5 * value``
  (``spec.output.display_span``).

Metadata
--------
Every image carries the spec that made it, as the JSON text of :func:`designer.spec.dumps_spec`:

============================  =======  =======  =======
attribute                     EXR      TIFF     PNG
============================  =======  =======  =======
``gabor:spec`` (spec JSON)    kept     dropped  kept
``ImageDescription`` (same)   kept     kept     kept
``gabor:render`` (JSON)       kept     dropped  kept
``Software``                  kept     kept     kept
============================  =======  =======  =======

TIFF keeps only its standard tags, so the spec travels there in ``ImageDescription``;
:func:`read_spec_from_image` reads ``gabor:spec`` first and falls back to ``ImageDescription``.
``gabor:render`` records how the image was made: ``width``, ``height``, ``window`` (noise units),
``encoding`` (``"n"`` or ``"colormap"``), ``bits``, ``channels`` (the channel names of a
multi-channel EXR) and whatever the caller adds (the command line adds ``backend``). A TIFF's
render size is its pixel size.

Writes are atomic: the image goes to a temporary file in the destination's directory (same
extension, so OpenImageIO picks the same format) and is renamed over the destination only once
complete; on any failure the temporary file is removed and an existing file is left untouched.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import sys
import tempfile
import threading
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import OpenImageIO as oiio
from numpy.typing import ArrayLike, NDArray

from . import imageheader, jsontext
from .atomic import commit, staged
from .colormap import apply_colormap, quantize
from .spec.document import MAX_SPEC_SIZE
from .spec.errors import one_line, short_repr

if TYPE_CHECKING:
    from .spec import NoiseSpec

__all__ = [
    "DISPLAY_EXTENSIONS",
    "FLOAT_EXTENSIONS",
    "MAX_READ_VALUES",
    "MAX_RENDER_SIDE",
    "META_DESCRIPTION",
    "META_RENDER",
    "META_SOFTWARE",
    "META_SPEC",
    "SUPPORTED_EXTENSIONS",
    "ImageIOError",
    "MissingSpecError",
    "RenderInfoError",
    "UnsupportedFormatError",
    "atomic_output",
    "image_kind",
    "read_channels",
    "read_image",
    "read_render_info",
    "read_spec_from_image",
    "software_name",
    "tiled_float_output",
    "write_display_image",
    "write_float_image",
    "write_image",
    "write_images",
]

FLOAT_EXTENSIONS = (".exr", ".tif", ".tiff")
"""Extensions written as float32 ``n``."""

DISPLAY_EXTENSIONS = (".png",)
"""Extensions written as colormapped 8/16-bit images."""

SUPPORTED_EXTENSIONS = FLOAT_EXTENSIONS + DISPLAY_EXTENSIONS
"""Every extension :func:`write_image` accepts (case-insensitive)."""

META_SPEC = "gabor:spec"
"""Attribute holding the spec JSON (EXR, PNG)."""

META_DESCRIPTION = "ImageDescription"
"""Standard attribute that also holds the spec JSON (survives in TIFF too)."""

META_RENDER = "gabor:render"
"""Attribute holding the render settings as JSON (EXR, PNG)."""

META_SOFTWARE = "Software"
"""Standard attribute naming the tool."""

FLOAT_CHANNEL = "Y"

MAX_READ_VALUES = 2**28
"""Most values (width x height x depth x channels) :func:`read_image` reads: 1 GiB as float32,
a 16384 x 16384 grey image or 8192 x 8192 RGBA. A header declaring more is refused before any
pixel memory is allocated (a corrupt or hostile file may declare 100000 x 100000)."""

MAX_RENDER_SIDE = 16384
"""Largest ``width`` / ``height`` :func:`read_render_info` returns, pixels: the command line's
largest side (``designer.cli.base.MAX_SIDE``), so ``render --from`` never renders a size that
``--size`` would refuse."""
"""Channel name of float outputs."""

Kind = Literal["float", "display"]


class UnsupportedFormatError(ValueError):
    """The file's extension is not one this tool writes."""


class MissingSpecError(ValueError):
    """An image carries no embedded noise spec."""


class RenderInfoError(ValueError):
    """An image's render settings (``gabor:render``, or its pixel size) that cannot be used; one
    line ``FILE: FIELD: problem; allowed: RANGE``."""


class ImageIOError(OSError):
    """OpenImageIO could not read or write a file; the message includes its error text."""


def software_name() -> str:
    """``"gabor-designer <version>"`` (the ``Software`` attribute of written images).

    Returns
    -------
    str
    """
    try:
        from importlib.metadata import version

        return f"gabor-designer {version('gabor-designer')}"
    except Exception:  # not installed (running from a checkout)
        return "gabor-designer"


def image_kind(path: str | os.PathLike[str]) -> Kind:
    """What :func:`write_image` writes for ``path``, chosen by its extension.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    {"float", "display"}

    Raises
    ------
    UnsupportedFormatError
        If the extension is not one of :data:`SUPPORTED_EXTENSIONS`.
    """
    suffix = Path(path).suffix.lower()
    if suffix in FLOAT_EXTENSIONS:
        return "float"
    if suffix in DISPLAY_EXTENSIONS:
        return "display"
    shown = suffix or "no extension"
    raise UnsupportedFormatError(
        f"{os.fspath(path)}: unsupported image type ({shown}); "
        f"supported: {', '.join(SUPPORTED_EXTENSIONS)}"
    )


_FULL_BELOW = 1 << 20
"""Bytes free under which a failed OpenImageIO write is reported as a full disk."""


def _out_of_space(directory: str) -> bool:
    try:
        status = os.statvfs(directory)
    except (OSError, AttributeError):
        return False
    return status.f_bavail * status.f_frsize < _FULL_BELOW


def _image_error(message: str, code: int | None) -> ImageIOError:
    error = ImageIOError(message)
    error.errno = code  # kept through the message-only constructor
    return error


@contextlib.contextmanager
def _staged(path: str | os.PathLike[str]) -> Iterator[str]:
    """:func:`designer.atomic.staged`, a temporary file that cannot be made as ImageIOError
    (its ``errno`` kept); an OpenImageIO write that fails on a full file system (its message
    names no cause: under 1 MiB left) becomes ``cannot write PATH: No space left on device``
    with ``errno`` ENOSPC."""
    shown = os.fspath(path)
    with contextlib.ExitStack() as stack:
        try:
            temp = stack.enter_context(staged(path))
        except OSError as error:
            reason = error.strerror or str(error)
            raise _image_error(f"cannot write {shown}: {reason}", error.errno) from error
        try:
            yield temp
        except ImageIOError as error:
            if error.errno is None and _out_of_space(os.path.dirname(temp)):
                reason = os.strerror(errno.ENOSPC)
                raise _image_error(f"cannot write {shown}: {reason}", errno.ENOSPC) from error
            raise


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str]) -> Iterator[str]:
    """:func:`designer.atomic.atomic_output` (write to the yielded temporary path; it is renamed
    over ``path`` when the block completes, removed on any exception), with a temporary file
    that cannot be created reported as :class:`ImageIOError`, one line naming ``path``.

    Parameters
    ----------
    path : str or path-like
        The final image file.

    Yields
    ------
    str
        The temporary path to write to.
    """
    with _staged(path) as temp:
        yield temp
        commit(temp, path)


def _as_hwc(pixels: ArrayLike, name: str) -> NDArray[Any]:
    """``pixels`` as a C-contiguous (H, W, C) array: OIIO needs the channel axis."""
    array = np.asarray(pixels)
    if array.ndim == 2:
        array = array[:, :, np.newaxis]
    if array.ndim != 3 or array.shape[0] < 1 or array.shape[1] < 1:
        raise ValueError(f"{name}: expected shape (H, W) or (H, W, C), got {array.shape}")
    return np.ascontiguousarray(array)


def _render_info(base: Mapping[str, Any], spec: NoiseSpec, extra: Mapping[str, Any] | None) -> str:
    info: dict[str, Any] = dict(base)
    info["window"] = [float(v) for v in spec.view.window]
    if extra:
        info.update(extra)
    if "window" in info:
        info["window"] = [float(v) for v in info["window"]]
    return json.dumps(info, allow_nan=False)


def _write_oiio(
    temp: str,
    shown: str,
    pixels: NDArray[Any],
    type_desc: Any,
    channel_names: Sequence[str],
    attributes: Mapping[str, str],
    compression: str | None,
) -> None:
    height, width, channels = pixels.shape
    output = oiio.ImageOutput.create(temp)
    if output is None:
        raise ImageIOError(f"cannot write {shown}: {oiio.geterror() or 'no writer'}")
    spec = oiio.ImageSpec(width, height, channels, type_desc)
    spec.channelnames = tuple(channel_names)
    if compression is not None:
        spec.attribute("compression", compression)
    for key, value in attributes.items():
        spec.attribute(key, value)
    if not output.open(temp, spec):
        message = output.geterror() or oiio.geterror() or "open failed"
        raise ImageIOError(f"cannot write {shown}: {message}")
    try:
        if not output.write_image(pixels):
            message = output.geterror() or oiio.geterror() or "write failed"
            raise ImageIOError(f"cannot write {shown}: {message}")
    finally:
        closed = output.close()
    if not closed:
        message = output.geterror() or oiio.geterror() or "close failed"
        raise ImageIOError(f"cannot write {shown}: {message}")


def _metadata(spec: NoiseSpec, render_json: str) -> dict[str, str]:
    from .spec import dumps_spec

    text = dumps_spec(spec)
    return {
        META_SPEC: text,
        META_DESCRIPTION: text,
        META_RENDER: render_json,
        META_SOFTWARE: software_name(),
    }


def _prepare_float(
    n: ArrayLike,
    spec: NoiseSpec,
    render_info: Mapping[str, Any] | None,
    channels: Sequence[str] | None = None,
) -> tuple[NDArray[np.float32], dict[str, str]]:
    pixels = _as_hwc(np.asarray(n, dtype=np.float32), "n")
    expected = 1 if channels is None else len(channels)
    if pixels.shape[2] != expected:
        raise ValueError(f"n: expected {expected} channel(s), got shape {pixels.shape}")
    height, width = pixels.shape[:2]
    base: dict[str, Any] = {"width": width, "height": height, "encoding": "n", "bits": 32}
    if channels is not None:
        base["channels"] = list(channels)
    return pixels, _metadata(spec, _render_info(base, spec, render_info))


def _prepare_display(
    image: ArrayLike, spec: NoiseSpec, bits: int, render_info: Mapping[str, Any] | None
) -> tuple[NDArray[Any], dict[str, str]]:
    array = _as_hwc(image, "image")
    if array.shape[2] not in (1, 3, 4):
        raise ValueError(f"image: expected 1, 3 or 4 channels, got shape {array.shape}")
    if np.issubdtype(array.dtype, np.integer):
        expected = np.uint8 if bits == 8 else np.uint16
        if array.dtype != expected:
            raise ValueError(
                f"image: integer pixels must be {np.dtype(expected).name} for {bits} bits, "
                f"got {array.dtype}"
            )
        pixels: NDArray[Any] = array
    else:
        pixels = quantize(array, bits)
    height, width = pixels.shape[:2]
    base = {"width": width, "height": height, "encoding": "colormap", "bits": bits}
    return pixels, _metadata(spec, _render_info(base, spec, render_info))


def _channel_names(channels: int) -> tuple[str, ...]:
    return {1: ("Y",), 3: ("R", "G", "B"), 4: ("R", "G", "B", "A")}[channels]


def _check_bits(bits: int) -> int:
    if isinstance(bits, bool) or bits not in (8, 16):
        raise ValueError(f"bits: {bits!r} is not allowed; expected 8 or 16")
    return int(bits)


def _write_float_to(
    temp: str,
    shown: str,
    n: ArrayLike,
    spec: NoiseSpec,
    render_info: Mapping[str, Any] | None,
    channels: Sequence[str] | None = None,
) -> None:
    pixels, attributes = _prepare_float(n, spec, render_info, channels)
    names = (FLOAT_CHANNEL,) if channels is None else tuple(channels)
    _write_oiio(temp, shown, pixels, oiio.FLOAT, names, attributes, "zip")


def _write_display_to(
    temp: str,
    shown: str,
    image: ArrayLike,
    spec: NoiseSpec,
    bits: int,
    render_info: Mapping[str, Any] | None,
) -> None:
    pixels, attributes = _prepare_display(image, spec, bits, render_info)
    type_desc = oiio.UINT8 if bits == 8 else oiio.UINT16
    names = _channel_names(pixels.shape[2])
    _write_oiio(temp, shown, pixels, type_desc, names, attributes, None)


def write_float_image(
    path: str | os.PathLike[str],
    n: ArrayLike,
    spec: NoiseSpec,
    *,
    render_info: Mapping[str, Any] | None = None,
) -> None:
    """Write ``n`` unmapped as a one-channel float32 EXR or TIFF, atomically.

    Parameters
    ----------
    path : str or path-like
        ``.exr``, ``.tif`` or ``.tiff``; its directory must exist.
    n : array_like of float, shape (H, W) or (H, W, 1)
        The noise.
    spec : NoiseSpec
        Embedded as JSON (see the module docstring for which attributes survive).
    render_info : mapping, optional
        Extra JSON-ready entries for ``gabor:render`` (e.g. ``window``, ``backend``).

    Raises
    ------
    UnsupportedFormatError
        If ``path`` is not a float format.
    ImageIOError
        If OpenImageIO fails; ``path`` is then unchanged.
    """
    if image_kind(path) != "float":
        raise UnsupportedFormatError(
            f"{os.fspath(path)}: not a float image type; expected one of "
            f"{', '.join(FLOAT_EXTENSIONS)}"
        )
    with _staged(path) as temp:
        _write_float_to(temp, os.fspath(path), n, spec, render_info)
        commit(temp, path)


@contextlib.contextmanager
def tiled_float_output(
    path: str | os.PathLike[str],
    width: int,
    height: int,
    tile: tuple[int, int],
    spec: NoiseSpec,
    *,
    render_info: Mapping[str, Any] | None = None,
    channels: Sequence[str] | None = None,
) -> Iterator[Any]:
    """Write a float32 EXR tile by tile (tiled, zip-compressed), atomically.

    The image is never held whole: each call of the yielded ``write(x, y, pixels)`` hands one
    block to OpenImageIO, which encodes it into the file. The metadata (embedded spec, render
    info) is that of :func:`write_float_image` plus ``"tile": [tw, th]`` in the render info.

    Parameters
    ----------
    path : str or path-like
        An ``.exr`` file; its directory must exist.
    width, height : int
        Image size, pixels.
    tile : (int, int)
        The EXR's tile size (tw, th), pixels; every block written starts on a tile corner
        and spans whole tiles (or reaches the image's edge).
    spec : NoiseSpec
        Embedded as JSON.
    render_info : mapping, optional
        Extra JSON-ready entries for ``gabor:render``.
    channels : sequence of str, optional
        Channel names (default one channel ``Y``); blocks are then (h, w, C).

    Yields
    ------
    write : callable ``(x, y, pixels) -> None``
        ``pixels`` float32 of shape (h, w) or (h, w, C): the block whose top-left pixel is
        column ``x``, row ``y``.

    Raises
    ------
    UnsupportedFormatError
        If ``path`` is not an ``.exr``.
    ImageIOError
        If OpenImageIO fails; ``path`` is then unchanged (the temporary file is removed, as
        on any exception in the block).
    """
    shown = os.fspath(path)
    if os.path.splitext(shown)[1].lower() != ".exr":
        raise UnsupportedFormatError(f"{shown}: a tiled render writes EXR only (.exr)")
    names = (FLOAT_CHANNEL,) if channels is None else tuple(channels)
    base: dict[str, Any] = {"width": int(width), "height": int(height), "encoding": "n"}
    base["bits"] = 32
    if channels is not None:
        base["channels"] = list(channels)
    extra = {**(render_info or {}), "tile": [int(tile[0]), int(tile[1])]}
    attributes = _metadata(spec, _render_info(base, spec, extra))
    with _staged(path) as temp:
        output = oiio.ImageOutput.create(temp)
        if output is None or not output.supports("tiles"):
            raise ImageIOError(f"cannot write {shown}: {oiio.geterror() or 'no tiled writer'}")
        image_spec = oiio.ImageSpec(int(width), int(height), len(names), oiio.FLOAT)
        image_spec.channelnames = names
        image_spec.tile_width, image_spec.tile_height = int(tile[0]), int(tile[1])
        image_spec.tile_depth = 1
        image_spec.attribute("compression", "zip")
        for key, value in attributes.items():
            image_spec.attribute(key, value)
        if not output.open(temp, image_spec):
            raise ImageIOError(f"cannot write {shown}: {output.geterror() or 'open failed'}")

        def write(x: int, y: int, pixels: ArrayLike) -> None:
            # an aligned C-contiguous copy: arrays unpickled from a Dask message may be unaligned
            block = np.require(_as_hwc(pixels, "pixels"), np.float32, ["C", "A", "W", "O"])
            rows, columns = block.shape[:2]
            if not output.write_tiles(x, x + columns, y, y + rows, 0, 1, block):
                message = output.geterror() or oiio.geterror() or "write failed"
                raise ImageIOError(f"cannot write {shown}: {message}")

        try:
            yield write
        finally:
            closed = output.close()
        if not closed:
            raise ImageIOError(f"cannot write {shown}: {output.geterror() or 'close failed'}")
        commit(temp, path)


def write_display_image(
    path: str | os.PathLike[str],
    image: ArrayLike,
    spec: NoiseSpec,
    bits: int = 8,
    *,
    render_info: Mapping[str, Any] | None = None,
) -> None:
    """Write display pixels (already colormapped) as an 8- or 16-bit PNG, atomically.

    Parameters
    ----------
    path : str or path-like
        ``.png``; its directory must exist.
    image : array_like, shape (H, W), (H, W, 1), (H, W, 3) or (H, W, 4)
        Floats in [0, 1] (quantized with :func:`designer.colormap.quantize`), or integers of
        the output type (uint8 for 8 bits, uint16 for 16).
    spec : NoiseSpec
        Embedded as JSON.
    bits : {8, 16}
    render_info : mapping, optional
        Extra JSON-ready entries for ``gabor:render``.

    Raises
    ------
    UnsupportedFormatError
        If ``path`` is not a PNG.
    ImageIOError
        If OpenImageIO fails; ``path`` is then unchanged.
    """
    bits = _check_bits(bits)
    if image_kind(path) != "display":
        raise UnsupportedFormatError(
            f"{os.fspath(path)}: not a display image type; expected one of "
            f"{', '.join(DISPLAY_EXTENSIONS)}"
        )
    with _staged(path) as temp:
        _write_display_to(temp, os.fspath(path), image, spec, bits, render_info)
        commit(temp, path)


def write_images(
    paths: Sequence[str | os.PathLike[str]],
    n: ArrayLike,
    spec: NoiseSpec,
    bits: int = 8,
    *,
    render_info: Mapping[str, Any] | None = None,
    channels: Sequence[str] | None = None,
    value: ArrayLike | None = None,
) -> None:
    """Write one render to several files, all or nothing.

    Each path's type comes from its extension as in :func:`write_image`. Every file is first
    written to a temporary file; only when all succeeded are they renamed into place.

    Parameters
    ----------
    paths : sequence of str or path-like
    n : array_like of float, shape (H, W), or (H, W, C) with ``channels``
        The noise (or a phasor output's value); PNGs get ``spec.colormap`` applied, with
        ``spec.output.display_span``. With ``channels``: the channels of an EXR.
    spec : NoiseSpec
    bits : {8, 16}
        Bit depth of PNG outputs.
    render_info : mapping, optional
        Extra JSON-ready entries for ``gabor:render``.
    channels : sequence of str, optional
        Names of the C channels of ``n`` (e.g. ``"value"``, ``"phase"``, ``"intensity"``);
        EXRs hold them all under these names. TIFFs hold one channel, so they are refused
        with more than one; PNGs show the ``value`` (below).
    value : array_like of float, shape (H, W), optional
        What PNGs show when ``channels`` is given; default the channel named ``"value"``.

    Raises
    ------
    UnsupportedFormatError
        If an extension is not supported, or a TIFF is asked for several channels (checked
        before anything is written).
    ImageIOError
        If OpenImageIO fails; no destination is then changed.
    """
    bits = _check_bits(bits)
    kinds = [image_kind(path) for path in paths]
    noise = np.asarray(n, dtype=np.float32)
    shown = noise
    if channels is not None:
        channels = tuple(channels)
        if noise.ndim != 3 or noise.shape[2] != len(channels):
            raise ValueError(f"n: expected shape (H, W, {len(channels)}), got {noise.shape}")
        for path in paths:
            if Path(path).suffix.lower() != ".exr" and image_kind(path) == "float":
                raise UnsupportedFormatError(
                    f"{os.fspath(path)}: a TIFF holds one float channel; write the channels "
                    f"{', '.join(channels)} to an .exr"
                )
        if value is not None:
            shown = np.asarray(value, dtype=np.float32)
        elif "value" in channels:
            shown = noise[:, :, channels.index("value")]
        elif any(kind == "display" for kind in kinds):
            raise ValueError("value: a PNG shows the value; render the channel 'value' too")
    rgb: NDArray[np.float32] | None = None
    with contextlib.ExitStack() as stack:
        staged: list[tuple[str, str]] = []
        for path, kind in zip(paths, kinds, strict=True):
            temp = stack.enter_context(_staged(path))
            if kind == "float":
                _write_float_to(temp, os.fspath(path), noise, spec, render_info, channels)
            else:
                if rgb is None:
                    rgb = apply_colormap(shown, spec.colormap.resolved_stops(), _display_span(spec))
                _write_display_to(temp, os.fspath(path), rgb, spec, bits, render_info)
            staged.append((temp, os.fspath(path)))
        for temp, target in staged:
            commit(temp, target)


def _display_span(spec: NoiseSpec) -> float:
    """``spec.output.display_span`` (6 for a stand-in spec without an output)."""
    output = getattr(spec, "output", None)
    return float(output.display_span) if output is not None else 6.0


def write_image(
    path: str | os.PathLike[str],
    n: ArrayLike,
    spec: NoiseSpec,
    bits: int = 8,
    *,
    render_info: Mapping[str, Any] | None = None,
) -> None:
    """Write noise to an image file, its type chosen by the extension, atomically.

    ``.exr`` / ``.tif`` / ``.tiff``: float32 ``n`` (:func:`write_float_image`); ``.png``:
    ``spec.colormap`` applied to ``clamp(0.5 + n / 6, 0, 1)`` (``0.5 + 0.5 * value`` for a
    phasor output), quantized to ``bits`` (:func:`write_display_image`).

    Parameters
    ----------
    path : str or path-like
    n : array_like of float, shape (H, W)
    spec : NoiseSpec
    bits : {8, 16}
        Bit depth of a PNG (ignored for float formats).
    render_info : mapping, optional
        Extra JSON-ready entries for ``gabor:render``.

    Raises
    ------
    UnsupportedFormatError
        For any other extension; the message lists the supported ones.
    ImageIOError
        If OpenImageIO fails; ``path`` is then unchanged.
    """
    write_images([path], n, spec, bits, render_info=render_info)


def _read_error(*sources: Any, default: str) -> str:
    """The first error message of ``sources`` (OpenImageIO, ImageInput), one line; ``default``
    when none has one. A message that is not UTF-8 (OpenImageIO quotes bytes of a damaged
    file; its binding cannot decode them) is reported as such, not raised."""
    for source in sources:
        try:
            message = source.geterror()
        except UnicodeDecodeError:
            return "damaged file (the reader's error message is not UTF-8)"
        if message:
            return one_line(message)
    return default


def _attributes(spec: Any) -> dict[str, Any]:
    """Every attribute of ``spec`` by name; one whose name or text is not UTF-8 is left out
    (OpenImageIO's binding cannot decode it, or decodes it with lone surrogates standing for
    the bad bytes, which no writer can encode again; no attribute this tool reads is such)."""
    attributes: dict[str, Any] = {}
    for attribute in spec.extra_attribs:
        with contextlib.suppress(UnicodeError):
            value = _attribute_value(attribute.value)
            if isinstance(value, str):
                value.encode("utf-8")  # fuzz metadata seed 1313: '\udc80' in gabor:spec
            attributes[attribute.name.encode("utf-8").decode("utf-8")] = value
    return attributes


def _attribute_value(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode("utf-8", errors="replace")
    return value


_NATIVE_STDERR_LOCK = threading.Lock()


@contextlib.contextmanager
def _native_stderr_held() -> Iterator[None]:
    """Hold what native code writes to file descriptor 2 while the block runs.

    libpng, inside OpenImageIO's PNG reader, prints its own ``libpng error: ...`` line on
    stderr before it reports the same text through OpenImageIO's error, which our one-line
    :class:`ImageIOError` carries. Text written while the block runs is dropped when it raises
    (the error says it already) and passed on to stderr when it succeeds (libpng warnings stay
    visible). Held process-wide for the read, so one lock serialises the readers.
    """
    with _NATIVE_STDERR_LOCK:
        try:
            sys.stderr.flush()
            saved = os.dup(2)
        except (OSError, ValueError, AttributeError):  # no fd 2: nothing to hold
            yield
            return
        held = tempfile.TemporaryFile()
        try:
            os.dup2(held.fileno(), 2)
            failed = True
            try:
                yield
                failed = False
            finally:
                os.dup2(saved, 2)
                if not failed:
                    held.seek(0)
                    text = held.read()
                    if text:
                        os.write(2, text)
        finally:
            os.close(saved)
            held.close()


def read_image(path: str | os.PathLike[str]) -> tuple[NDArray[np.float32], dict[str, Any]]:
    """Read an image (first subimage) as float32 pixels with its metadata.

    Parameters
    ----------
    path : str or path-like
        Any format OpenImageIO reads.

    Returns
    -------
    pixels : ndarray of float32, shape (H, W, C)
        Float images as stored; integer images scaled to [0, 1] (``q / (2**bits - 1)``).
    metadata : dict
        Every attribute of the file by name (``gabor:spec``, ``ImageDescription``, ...), plus
        ``"channelnames"`` (tuple of str) and ``"format"`` (the stored pixel type, e.g.
        ``"float"``, ``"uint8"``, ``"uint16"``).

    Raises
    ------
    ImageIOError
        If the file cannot be opened or read, declares more than :data:`MAX_READ_VALUES`
        values, or (EXR, PNG) holds an attribute beyond the bounds of
        :func:`designer.imageheader.check_image_header` (both refused before OpenImageIO
        reads the pixels or the header); one line naming the file, with the reason.
    """
    shown = os.fspath(path)
    if not os.path.isfile(shown):
        reason = "no such file" if not os.path.exists(shown) else "not a file"
        raise ImageIOError(f"cannot read {shown}: {reason}")
    try:
        imageheader.check_image_header(shown)
    except imageheader.HeaderLimitError as error:
        raise ImageIOError(f"cannot read {shown}: {error}") from error
    except OSError as error:
        reason = one_line(error.strerror or str(error))
        raise ImageIOError(f"cannot read {shown}: {reason}") from error
    with _native_stderr_held():
        return _read_image_quietly(shown)


def _read_image_quietly(shown: str) -> tuple[NDArray[np.float32], dict[str, Any]]:
    """:func:`read_image` of an existing file, while native stderr is held."""
    image_input = oiio.ImageInput.open(shown)
    if image_input is None:
        message = _read_error(oiio, default="unknown format")
        raise ImageIOError(f"cannot read {shown}: {message}")
    try:
        spec = image_input.spec()
        values = spec.width * spec.height * max(spec.depth, 1) * spec.nchannels
        if values > MAX_READ_VALUES:
            raise ImageIOError(
                f"cannot read {shown}: image size: {spec.width}x{spec.height} pixels, "
                f"{spec.nchannels} channels ({values} values) is too large; allowed: at most "
                f"{MAX_READ_VALUES} values"
            )
        pixels = image_input.read_image(oiio.FLOAT)
        if pixels is None:
            message = _read_error(image_input, oiio, default="read failed")
            raise ImageIOError(f"cannot read {shown}: {message}")
        metadata = _attributes(spec)
        try:
            metadata["channelnames"] = tuple(spec.channelnames)
        except UnicodeDecodeError as error:
            raise ImageIOError(f"cannot read {shown}: channel names are not UTF-8") from error
        metadata["format"] = str(spec.format)
    finally:
        image_input.close()
    array = np.asarray(pixels, dtype=np.float32)
    if array.ndim == 2:
        array = array[:, :, np.newaxis]
    return np.ascontiguousarray(array), metadata


def read_channels(path: str | os.PathLike[str]) -> dict[str, NDArray[np.float32]]:
    """The float channels of an image by name (an EXR written with ``channels``).

    OpenEXR stores channels sorted by name (``intensity``, ``phase``, ``value``), whatever
    order they were written in, so read them by name.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    dict of str to ndarray of float32, shape (H, W)
        One entry per channel name of the file (``{"Y": n}`` for a one-channel image).

    Raises
    ------
    ImageIOError
        If the image cannot be read.
    """
    pixels, metadata = read_image(path)
    names = metadata["channelnames"]
    return {str(name): np.ascontiguousarray(pixels[:, :, i]) for i, name in enumerate(names)}


def _embedded_spec_text(metadata: Mapping[str, Any]) -> tuple[str, str] | None:
    """The attribute holding the spec and its text, if any."""
    for key in (META_SPEC, META_DESCRIPTION):
        value = metadata.get(key)
        if isinstance(value, str) and value.lstrip().startswith("{"):
            if key == META_SPEC or '"gabor-noise-spec"' in value:
                return key, value
    return None


def read_spec_from_image(path: str | os.PathLike[str]) -> NoiseSpec:
    """The noise spec embedded in an image written by this tool.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    NoiseSpec

    Raises
    ------
    MissingSpecError
        If the image has no embedded spec.
    SpecError
        If the embedded spec is invalid (errors name the image as the source), or longer than
        ``MAX_SPEC_SIZE`` characters (:mod:`designer.spec.document`; the attribute named).
    ImageIOError
        If the image cannot be read.
    """
    from .spec import SpecError, SpecProblem, parse_spec

    shown = os.fspath(path)
    _, metadata = read_image(path)
    found = _embedded_spec_text(metadata)
    if found is None:
        raise MissingSpecError(
            f"{shown}: no embedded noise spec (no {META_SPEC!r} or spec-like "
            f"{META_DESCRIPTION!r} attribute); was it written by gabor-designer?"
        )
    key, text = found
    if len(text) > MAX_SPEC_SIZE:  # parse_spec refuses it too, without naming the attribute
        message = f"{key}: spec is {len(text)} characters; allowed: at most {MAX_SPEC_SIZE}"
        raise SpecError(shown, [SpecProblem("", None, message)])
    return parse_spec(text, source=shown)


def read_render_info(path: str | os.PathLike[str]) -> dict[str, Any]:
    """How an image was rendered: ``gabor:render`` where present, else its pixel size.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    dict
        At least ``width`` and ``height``: integers, 1 to :data:`MAX_RENDER_SIDE` pixels;
        ``window``, ``encoding``, ``bits`` and ``backend`` where the file kept ``gabor:render``
        (EXR, PNG; not TIFF), as stored (unchecked).

    Raises
    ------
    RenderInfoError
        A ``width`` or ``height`` that is not such an integer (a damaged or hostile
        ``gabor:render``, or a larger image without one), or a ``gabor:render`` text longer
        than ``MAX_SPEC_SIZE`` characters (:mod:`designer.spec.document`), refused unread.
    ImageIOError
        If the image cannot be read.
    """
    shown = os.fspath(path)
    pixels, metadata = read_image(path)
    info: dict[str, Any] = {}
    text = metadata.get(META_RENDER)
    if isinstance(text, str) and len(text) > MAX_SPEC_SIZE:  # refused before it is scanned
        raise RenderInfoError(
            f"{shown}: {META_RENDER}: text of {len(text)} characters; allowed: at most "
            f"{MAX_SPEC_SIZE}"
        )
    if isinstance(text, str):
        with contextlib.suppress(ValueError):
            decoded = jsontext.loads(text)
            if isinstance(decoded, dict):
                info.update(decoded)
    for name, pixel_size in (("width", pixels.shape[1]), ("height", pixels.shape[0])):
        field = f"{META_RENDER}.{name}" if name in info else f"image {name}"
        value = info.setdefault(name, int(pixel_size))
        allowed = f"allowed: 1 to {MAX_RENDER_SIDE} pixels"
        if isinstance(value, bool) or not isinstance(value, int):
            shown_value = one_line(short_repr(value))
            message = f"{shown_value} is not an integer; {allowed}"
            raise RenderInfoError(f"{shown}: {field}: {message}")
        if not 1 <= value <= MAX_RENDER_SIDE:
            raise RenderInfoError(f"{shown}: {field}: {value} is out of range; {allowed}")
    return info
