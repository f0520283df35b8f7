"""Animations to files: image sequences and videos, all or nothing (spec version 4).

An animation of ``N`` frames at ``F`` frames per second is the frames ``t = t0 + i / F``,
``i = 0 .. N - 1``. It is written either as

- an image sequence: one image per frame (any type :func:`designer.imageio.image_kind`
  knows: PNG colormapped, EXR/TIFF float), named by a printf pattern in the output name
  (``out/frame_%04d.png``) or, without one, ``<stem>_%04d<ext>`` (``out/clouds.exr`` ->
  ``out/clouds_0000.exr`` ...). Every frame is staged beside its destination
  (:func:`designer.atomic.staged`) and only when all are written are they renamed into place;
- or a video: ``.mp4`` (H.264, yuv420p: even width and height) or ``.gif``, encoded with
  PyAV (the ``av`` package: Python bindings of FFmpeg's libraries, whose wheels bundle FFmpeg,
  so no ``ffmpeg`` executable is needed and frames go to the encoder without a subprocess or
  a pipe), through one staged temporary file renamed at the end.

An interrupted or failed write (Ctrl-C, a full disk) leaves no destination changed.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .atomic import commit, staged
from .colormap import apply_colormap
from .imageio import image_kind, write_images

if TYPE_CHECKING:
    from .spec import NoiseSpec

__all__ = [
    "VIDEO_EXTENSIONS",
    "check_animation_output",
    "frame_times",
    "is_video",
    "sequence_paths",
    "write_frames",
]

VIDEO_EXTENSIONS = (".mp4", ".gif")
"""Video types :func:`write_frames` encodes (H.264 MP4, GIF)."""

_PATTERN = re.compile(r"%0?(\d*)d")
_CODECS = {".mp4": ("mp4", "libx264", "yuv420p"), ".gif": ("gif", "gif", "rgb8")}


def is_video(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` names a video (:data:`VIDEO_EXTENSIONS`), else an image sequence.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    bool
    """
    return Path(path).suffix.lower() in VIDEO_EXTENSIONS


def frame_times(frames: int, fps: float, start: float = 0.0) -> NDArray[np.float64]:
    """The times of an animation's frames: ``start + i / fps``.

    Parameters
    ----------
    frames : int
        ``N`` >= 1.
    fps : float
        Frames per second, > 0.
    start : float
        Time of the first frame, seconds.

    Returns
    -------
    times : ndarray of float64, shape (N,)

    Raises
    ------
    ValueError
        One line naming the bad value (``frames: 0 is out of range; allowed: integer >= 1``).
    """
    if isinstance(frames, bool) or not isinstance(frames, int | np.integer) or frames < 1:
        raise ValueError(f"frames: {frames!r} is out of range; allowed: integer >= 1")
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps: {fps!r} is out of range; allowed: > 0")
    if not math.isfinite(start):
        raise ValueError(f"time: {start!r} is out of range; allowed: finite seconds")
    return start + np.arange(int(frames), dtype=np.float64) / fps


def sequence_paths(path: str | os.PathLike[str], frames: int) -> list[str]:
    """The file names of an image sequence.

    Parameters
    ----------
    path : str or path-like
        With a printf pattern (``%d``, ``%04d``): the pattern filled with 0 .. N - 1;
        without: ``<stem>_%04d<suffix>`` beside it.
    frames : int
        ``N``.

    Returns
    -------
    list of str
    """
    text = os.fspath(path)
    directory, name = os.path.split(text)
    matches = list(_PATTERN.finditer(name))
    if len(matches) > 1:
        raise ValueError(f"{text}: more than one frame-number pattern")
    if not matches:
        stem, suffix = os.path.splitext(name)
        name = f"{stem}_%04d{suffix}"
    return [os.path.join(directory, name % index) for index in range(frames)]


def check_animation_output(path: str | os.PathLike[str], width: int, height: int) -> None:
    """Refuse, before anything is rendered, an output an animation cannot be written to.

    Parameters
    ----------
    path : str or path-like
        A video (:data:`VIDEO_EXTENSIONS`) or an image sequence's name (an image type).
    width, height : int
        Frame size, pixels.

    Raises
    ------
    ValueError
        One line: an unsupported type, or an MP4 of odd width or height (H.264 in yuv420p
        needs both even).
    """
    text = os.fspath(path)
    if is_video(text):
        if Path(text).suffix.lower() == ".mp4" and (width % 2 or height % 2):
            raise ValueError(
                f"{text}: an MP4 needs an even width and height, got {width}x{height}; "
                "use another --size, or a .gif or an image sequence"
            )
        return
    try:
        image_kind(text)
    except ValueError as error:
        raise ValueError(f"{error}; or a video: {', '.join(VIDEO_EXTENSIONS)}") from None


def _rgb8(values: NDArray[np.float32], spec: NoiseSpec) -> NDArray[np.uint8]:
    """A frame colormapped as 8-bit PNGs are (``spec.colormap``, ``display_span``)."""
    output = getattr(spec, "output", None)
    span = float(output.display_span) if output is not None else 6.0
    shown = values if values.ndim == 2 else values[:, :, 0]
    rgb = apply_colormap(shown, spec.colormap.resolved_stops(), span)
    return np.ascontiguousarray(np.clip(np.rint(rgb * 255.0), 0, 255).astype(np.uint8))


def _encode(
    temp: str, suffix: str, frames: Iterable[NDArray[np.float32]], spec: NoiseSpec, fps: float
) -> int:
    """Encode frames into ``temp`` (a video of type ``suffix``); the number written."""
    import fractions

    import av

    container_format, codec, pixel_format = _CODECS[suffix]
    count = 0
    rate = fractions.Fraction(fps).limit_denominator(1001)
    with av.open(temp, "w", format=container_format) as container:
        stream: Any = None
        for values in frames:
            rgb = _rgb8(values, spec)
            if stream is None:
                stream = container.add_stream(codec, rate=rate)
                stream.height, stream.width = rgb.shape[:2]
                stream.pix_fmt = pixel_format
                if codec == "libx264":
                    stream.options = {"crf": "18", "preset": "medium"}
            frame = av.VideoFrame.from_ndarray(rgb, format="rgb24")
            for packet in stream.encode(frame):
                container.mux(packet)
            count += 1
        if stream is not None:
            for packet in stream.encode():
                container.mux(packet)
    return count


def write_frames(
    path: str | os.PathLike[str],
    frames: Iterable[NDArray[np.float32]],
    spec: NoiseSpec,
    fps: float,
    count: int,
    *,
    bits: int = 8,
    render_info: Mapping[str, Any] | None = None,
    channels: tuple[str, ...] | None = None,
    stack: contextlib.ExitStack[Any] | None = None,
) -> list[tuple[str, str]]:
    """Write an animation's frames to a video or an image sequence, all or nothing.

    Parameters
    ----------
    path : str or path-like
        A video (``.mp4``, ``.gif``) or an image sequence (:func:`sequence_paths`).
    frames : iterable of ndarray of float32, shape (H, W) or (H, W, C)
        The frames in order (rendered lazily: each is consumed as it comes).
    spec : NoiseSpec
        For the colormap (videos, PNGs) and the metadata images embed.
    fps : float
        Frames per second (the video's rate).
    count : int
        ``N``, the number of frames ``frames`` yields.
    bits : {8, 16}
        PNG bit depth of a sequence.
    render_info : mapping, optional
        Extra entries of each image's ``gabor:render``; a sequence's frames get ``frame`` and
        ``time`` (seconds) besides, from ``render_info["times"]`` when given.
    channels : tuple of str, optional
        EXR channels of a sequence (as :func:`designer.imageio.write_images`).
    stack : contextlib.ExitStack, optional
        Stage the files in this stack and do not rename them: the caller commits the returned
        pairs (:func:`designer.atomic.commit`) once every output is staged, so that several
        outputs are written all or nothing together; the stack removes the temporary files if
        it unwinds with an exception. Default: commit here.

    Returns
    -------
    list of (str, str)
        ``(temporary file, destination)`` of each file (one video, or the ``N`` frames),
        already renamed unless ``stack`` was given.

    Raises
    ------
    ValueError
        When ``frames`` yields another number of frames than ``count``.
    """
    if stack is None:
        with contextlib.ExitStack() as own:
            staged_files = write_frames(
                path,
                frames,
                spec,
                fps,
                count,
                bits=bits,
                render_info=render_info,
                channels=channels,
                stack=own,
            )
            for temp, target in staged_files:
                commit(temp, target)
        return staged_files
    text = os.fspath(path)
    suffix = Path(text).suffix.lower()
    if is_video(text):
        temp = stack.enter_context(staged(text))
        written = _encode(temp, suffix, frames, spec, fps)
        if written != count:
            raise ValueError(f"frames: got {written} frames, expected {count}")
        return [(temp, text)]
    targets = sequence_paths(text, count)
    info = dict(render_info or {})
    times = list(info.pop("times", []))
    pending: list[tuple[str, str]] = []
    for index, values in enumerate(_bounded(frames, count)):
        target = targets[index]
        temp = stack.enter_context(staged(target))
        frame_info = {**info, "frame": index}
        if index < len(times):
            frame_info["time"] = float(times[index])
        write_images([temp], values, spec, bits, render_info=frame_info, channels=channels)
        pending.append((temp, target))
    if len(pending) != count:
        raise ValueError(f"frames: got {len(pending)} frames, expected {count}")
    return pending


def _bounded(frames: Iterable[NDArray[np.float32]], count: int) -> Iterator[NDArray[np.float32]]:
    """The frames, refusing more than ``count``."""
    for index, values in enumerate(frames):
        if index >= count:
            raise ValueError(f"frames: more than {count} frames")
        yield values
