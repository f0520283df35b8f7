"""The frame-time figures of a run: what ``--frames`` and ``--replay-drag`` print on exit and
``bench/bench_gui.py`` reads."""

from __future__ import annotations

from typing import TYPE_CHECKING

from designer.gui.preview import frame_stats

if TYPE_CHECKING:
    from designer.gui.session import FrameMetrics

__all__ = ["print_report", "report"]


def report(frames: FrameMetrics) -> dict[str, float]:
    """Frame-time figures of a run (printed on exit by :func:`print_report`), milliseconds."""
    mean, p95 = frame_stats(frames.frame_times[1:])  # the first frame includes start-up
    metrics = {
        "frames": float(frames.frame),
        "frame_mean_ms": mean * 1e3,
        "frame_p95_ms": p95 * 1e3,
    }
    if frames.drag_frame_times:
        d_mean, d_p95 = frame_stats(frames.drag_frame_times)
        metrics["drag_frame_mean_ms"] = d_mean * 1e3
        metrics["drag_frame_p95_ms"] = d_p95 * 1e3
        drag_seconds = sum(frames.drag_frame_times)
        metrics["drag_fft_updates_per_s"] = frames.drag_fft_updates / drag_seconds
        metrics["drag_preview_updates_per_s"] = frames.drag_preview_updates / drag_seconds
    metrics["cpu_mean_ms"] = frame_stats(frames.frame_cpu_times[1:])[0] * 1e3
    if frames.drag_frame_cpu_times:
        metrics["drag_cpu_mean_ms"] = frame_stats(frames.drag_frame_cpu_times)[0] * 1e3
    py_mean, py_p95 = frame_stats(frames.python_times[1:])
    metrics["python_mean_ms"] = py_mean * 1e3
    metrics["python_p95_ms"] = py_p95 * 1e3
    if "full_preview_after_drag_s" in frames.figures:
        metrics["full_preview_after_drag_ms"] = frames.figures["full_preview_after_drag_s"] * 1e3
    return metrics


def print_report(metrics: dict[str, float]) -> None:
    """Print the figures of :func:`report` (frame, drag, Python and CPU time per frame)."""
    print(
        f"frame time: mean {metrics['frame_mean_ms']:.1f} ms, "
        f"p95 {metrics['frame_p95_ms']:.1f} ms over {int(metrics['frames'])} frames"
    )
    print(
        f"python time per frame (panels, workers polling, uploads): "
        f"mean {metrics['python_mean_ms']:.1f} ms, p95 {metrics['python_p95_ms']:.1f} ms"
    )
    if "drag_frame_mean_ms" in metrics:
        print(
            f"drag frame time: mean {metrics['drag_frame_mean_ms']:.1f} ms, "
            f"p95 {metrics['drag_frame_p95_ms']:.1f} ms; "
            f"FFT estimate {metrics['drag_fft_updates_per_s']:.1f} updates/s"
        )
    if "full_preview_after_drag_ms" in metrics:
        print(f"full preview after drag: {metrics['full_preview_after_drag_ms']:.0f} ms")
    drag_cpu = metrics.get("drag_cpu_mean_ms")
    print(
        f"cpu time per frame (this process, all threads): mean {metrics['cpu_mean_ms']:.1f} ms"
        + (f"; while dragging {drag_cpu:.1f} ms" if drag_cpu is not None else "")
    )
