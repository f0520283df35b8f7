"""The scripted drag of ``--replay-drag`` (benchmarks and tests)."""

from __future__ import annotations

import time
from dataclasses import dataclass

from designer.gui.actions import request_exit
from designer.gui.canvas import from_polar
from designer.gui.interaction import PointerInput, canvas_step
from designer.gui.session import Session


@dataclass
class ReplayDrag:
    """A scripted drag of region 1's body through :func:`canvas_step`, for benchmarks.

    Waits until the app has settled (the full-resolution preview of the starting design on
    screen, the preset thumbnails and the expected spectrum done, every worker idle), as a user
    who opens the app and then drags would find it; then drags for ``steps`` frames
    (F up by a quarter, theta round by 40 degrees), releases, and measures the time from the
    release until the full-resolution preview of the final design is on screen.
    """

    steps: int = 90
    phase: str = "warmup"
    step_index: int = 0
    released_at: float = 0.0
    warmup_frames: int = 10
    start: tuple[float, float] = (0.0, 0.0)

    def _pos(self, session: Session, frequency: float, theta: float) -> tuple[float, float]:
        return session.state.canvas.to_screen(*from_polar(frequency, theta))

    def step(self, session: Session) -> None:
        """Advance the script by one frame."""
        state = session.state
        if self.phase == "warmup":
            self.warmup_frames -= 1
            if self.warmup_frames > 0 or not session.a.scheduler.is_final:
                return
            if not session.presets_requested or not session.workers.idle():
                return
            region = state.spec.regions[0]
            f_mid = 0.5 * (region.frequency[0] + region.frequency[1])
            t_mid = 45.0 if region.is_isotropic else 0.5 * sum(region.orientation)
            self.start = (f_mid, t_mid)
            pointer = PointerInput(self._pos(session, f_mid, t_mid), pressed=True, down=True)
            session.apply(canvas_step(state, pointer))
            self.phase = "drag"
            return
        if self.phase == "drag":
            self.step_index += 1
            fraction = self.step_index / self.steps
            f = self.start[0] * (1.0 + 0.25 * fraction)
            theta = self.start[1] + 40.0 * fraction
            last = self.step_index >= self.steps
            pointer = PointerInput(self._pos(session, f, theta), down=not last, released=last)
            session.apply(canvas_step(state, pointer))
            if last:
                self.phase = "settle"
                self.released_at = time.perf_counter()
            return
        if self.phase == "settle" and session.a.scheduler.is_final:
            session.metrics.figures["full_preview_after_drag_s"] = (
                time.perf_counter() - self.released_at
            )
            self.phase = "done"
            request_exit()
