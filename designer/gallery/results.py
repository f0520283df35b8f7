"""What a gallery build reports: per-preset results and the whole build's outcome."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .plan import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_RENDER_FAILED,
    Failure,
    Status,
    find_preset_files,
    is_animated,
)

if TYPE_CHECKING:
    from rich.table import Table

    from ..spec import NoiseSpec
    from ..spectrum import LocalCheck


# --------------------------------------------------------------------------------------------
# Results


@dataclass(frozen=True)
class PresetResult:
    """What happened to one preset.

    Attributes
    ----------
    name : str
        Output name (the directory and file stem under the output directory).
    source : Path
        The preset file.
    status : {"rendered", "cached", "failed"}
        Rendered now, up to date from an earlier run, or failed.
    seconds : float
        Time spent on it in this run (render, spectrum and writes; ~0 when cached).
    fidelity : float or None
        Spectral fidelity score (TV distance, :func:`designer.spectrum.fidelity`); None when
        failed. A varied preset's is its local check's (the worst calm window).
    failure : {"invalid", "render"} or None
        Why it failed: invalid input (unreadable file, bad JSON, invalid spec) or a render
        (or write) failure.
    error : str or None
        One-line error message when failed.
    spec : NoiseSpec or None
        The spec, when it could be read.
    width, height : int
        Image size, pixels (0 when failed).
    backend : str or None
        Backend that rendered the images ("cpu" or "gpu").
    local : LocalCheck or None
        A varied preset's local check (:func:`designer.spectrum.local_check`): its windows and
        their scores; None for a stationary preset.
    """

    name: str
    source: Path
    status: Status
    seconds: float = 0.0
    fidelity: float | None = None
    failure: Failure | None = None
    error: str | None = None
    spec: NoiseSpec | None = None
    width: int = 0
    height: int = 0
    backend: str | None = None
    local: LocalCheck | None = None

    @property
    def ok(self) -> bool:
        """Whether the preset's outputs are in place (rendered or cached)."""
        return self.status != "failed"

    @property
    def matches(self) -> bool:
        """Whether the fidelity score is below :data:`designer.spectrum.FIDELITY_THRESHOLD` (a
        varied preset: every window of its local check, and all of them were found)."""
        from ..spectrum import FIDELITY_THRESHOLD

        if self.local is not None:
            return self.local.matches
        return self.fidelity is not None and self.fidelity < FIDELITY_THRESHOLD

    def files(self, out_dir: Path) -> dict[str, Path]:
        """The preset's output files.

        Parameters
        ----------
        out_dir : Path
            The gallery's output directory.

        Returns
        -------
        dict of str to Path
            Keys ``"exr"``, ``"png"``, ``"spectrum"``, ``"json"``, ``"key"``, and ``"material"``
        (the three-mapping material preview) for solid and surface presets; periodic presets
        add ``"tiled"`` (2 x 2 copies of the PNG) and ``"bake"`` (the glTF of their baked
        texture set, in ``bake/``); animated presets ``"loop"`` (a short MP4).
        """
        solid = self.spec is not None and self.spec.dims == 3
        periodic = self.spec is not None and self.spec.view.periodic
        animated = self.spec is not None and is_animated(self.spec)
        return find_preset_files(Path(out_dir) / self.name, self.name, solid, periodic, animated)


@dataclass(frozen=True)
class GalleryResult:
    """The outcome of :func:`build_gallery`.

    Attributes
    ----------
    out_dir : Path
    presets : tuple of PresetResult
        One per preset file, in input order.
    index_html : Path
        The web page.
    contact_sheet : Path or None
        The contact sheet; None when no preset succeeded.
    backend : str
        Backend used for renders ("cpu" or "gpu"; the requested one when nothing rendered).
    seconds : float
        Wall time of the whole build.
    jobs : int
        Worker processes used (1: rendered in this process).
    notes : tuple of str
        Things worth telling the user, e.g. that "auto" fell back to the CPU.
    """

    out_dir: Path
    presets: tuple[PresetResult, ...]
    index_html: Path
    contact_sheet: Path | None
    backend: str
    seconds: float
    jobs: int = 1
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def failed(self) -> bool:
        """Whether any preset failed (invalid input or render failure)."""
        return any(not preset.ok for preset in self.presets)

    @property
    def exit_status(self) -> int:
        """0 if all succeeded; 2 if any preset is invalid input; else 1 if any failed."""
        if any(preset.failure == "invalid" for preset in self.presets):
            return EXIT_BAD_INPUT
        if self.failed:
            return EXIT_RENDER_FAILED
        return EXIT_OK

    def by_status(self, status: Status) -> list[PresetResult]:
        """The presets with the given status, in input order.

        Parameters
        ----------
        status : {"rendered", "cached", "failed"}

        Returns
        -------
        list of PresetResult
        """
        return [preset for preset in self.presets if preset.status == status]

    def summary_table(self) -> Table:
        """A rich table: preset, status, time, fidelity, and a note (verdict or error).

        Returns
        -------
        rich.table.Table
            One row per preset, in input order.
        """
        from rich.table import Table
        from rich.text import Text

        from ..spectrum import FIDELITY_THRESHOLD

        table = Table(title=f"gallery: {self.out_dir}", title_justify="left")
        table.add_column("preset")
        table.add_column("status")
        table.add_column("time", justify="right")
        table.add_column("fidelity", justify="right")
        table.add_column("note", overflow="fold")
        styles = {"rendered": "green", "cached": "cyan", "failed": "bold red"}
        for preset in self.presets:
            if preset.fidelity is None:
                score = "-"
            else:
                score = f"{preset.fidelity:.3f}"
            if preset.error is not None:
                kind = "invalid input" if preset.failure == "invalid" else "render failed"
                note = Text(f"{kind}: {preset.error}", style="red")
            elif preset.matches:
                phasor = preset.spec is not None and preset.spec.output.phasor
                note = Text("Re Z matches theory" if phasor else "matches theory")
            else:
                note = Text(f"above threshold {FIDELITY_THRESHOLD:g}", style="yellow")
            table.add_row(
                Text(preset.name),
                Text(preset.status, style=styles[preset.status]),
                f"{preset.seconds:.2f} s",
                score,
                note,
            )
        return table
