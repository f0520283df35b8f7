"""The Kernel panel's *Output* box and the FFT panel's verdict, as pure functions (no window).

The Output box edits ``spec.output`` (mode ``"gabor"`` or ``"phasor"``, and the phasor
profile); the preview follows because it renders whatever spec is current. For a phasor
output the FFT panel keeps showing the Gabor theory, which is the spectrum of ``Re Z`` and
not of the phasor output, so it shows a note instead of a "matches theory" verdict.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from designer.spec import OUTPUT_MODES, PHASOR_PROFILES, NoiseSpec, replace, spec_to_dict

__all__ = ["MODES", "PROFILES", "Verdict", "fft_verdict", "output_note", "with_output"]

MODES: tuple[str, ...] = OUTPUT_MODES
"""The mode combo's entries, in order."""

PROFILES: tuple[str, ...] = PHASOR_PROFILES
"""The profile combo's entries, in order."""

_WAVES = {
    "sine": "sin(arg Z)",
    "square": "+-1, the sign of sin(arg Z)",
    "triangle": "triangle wave of arg Z",
    "sawtooth": "arg Z / pi",
}


def with_output(spec: NoiseSpec, mode: str | None = None, profile: str | None = None) -> NoiseSpec:
    """``spec`` with its output mode and/or profile replaced, validated like a loaded file.

    Parameters
    ----------
    spec : NoiseSpec
    mode : {"gabor", "phasor"}, optional
    profile : {"sine", "square", "triangle", "sawtooth"}, optional
        Kept when the mode changes, so switching back to "phasor" restores it.

    Returns
    -------
    NoiseSpec

    Raises
    ------
    SpecError
        For a value the spec does not allow (one line naming ``output.mode`` or
        ``output.profile``).
    """
    output = dict(spec_to_dict(spec)["output"])
    if mode is not None:
        output["mode"] = mode
    if profile is not None:
        output["profile"] = profile
    return replace(spec, output=output)


def output_note(spec: NoiseSpec) -> str:
    """One line under the Output box: what the output is and how images map it."""
    if spec.output.phasor:
        wave = _WAVES[spec.output.profile]
        return f"phasor: {wave}, in [-1, 1]; images map 0.5 + 0.5 v"
    return "Gabor noise n = Re Z / sigma; images map 0.5 + n / 6"


@dataclass(frozen=True)
class Verdict:
    """The FFT panel's line.

    Attributes
    ----------
    text : str
    tone : {"ok", "bad", "note", "pending"}
        Green, orange, neutral (no verdict) or waiting.
    """

    text: str
    tone: Literal["ok", "bad", "note", "pending"]


def fft_verdict(spec: NoiseSpec, fidelity: float | None, threshold: float) -> Verdict:
    """What the FFT panel says about the preview's spectrum against the theory shown.

    Parameters
    ----------
    spec : NoiseSpec
        The design shown.
    fidelity : float or None
        TV distance of the measured and expected spectra (None while computing).
    threshold : float
        :data:`designer.spectrum.FIDELITY_THRESHOLD`.

    Returns
    -------
    Verdict
        For a phasor output a note (tone "note"), never "matches theory": the expectation
        shown is the Gabor noise's spectrum, not the phasor output's.
    """
    if spec.output.phasor:
        score = "" if fidelity is None else f"; TV distance {fidelity:.3f}"
        return Verdict(
            f"phasor output: the analytic spectrum is the Gabor noise's (Re Z), not this "
            f"output's: no verdict{score}",
            "note",
        )
    if fidelity is None:
        return Verdict("fidelity: computing...", "pending")
    ok = fidelity < threshold
    return Verdict(
        f"fidelity (TV distance) {fidelity:.3f} {'<' if ok else '>='} {threshold}",
        "ok" if ok else "bad",
    )
