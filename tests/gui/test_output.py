"""The Kernel panel's Output box and the FFT panel's verdict (designer.gui.output), no window."""

from __future__ import annotations

import pytest

from designer.gui.history import History
from designer.gui.messages import refusal
from designer.gui.output import MODES, PROFILES, fft_verdict, output_note, with_output
from designer.spec import SpecError, parse_spec

SPEC = parse_spec(
    {
        "format": "gabor-noise-spec",
        "version": 1,
        "name": "out",
        "regions": [{"frequency": [10, 20], "orientation": [0, 90]}],
    }
)


def test_combos_list_the_spec_values() -> None:
    assert MODES == ("gabor", "phasor")
    assert PROFILES == ("sine", "square", "triangle", "sawtooth")


def test_mode_and_profile_edits() -> None:
    phasor = with_output(SPEC, mode="phasor")
    assert phasor.output.phasor and phasor.output.profile == "sine"
    square = with_output(phasor, profile="square")
    assert (square.output.mode, square.output.profile) == ("phasor", "square")
    # back to gabor keeps the profile, so phasor again restores the square wave
    back = with_output(square, mode="gabor")
    assert (back.output.mode, back.output.profile) == ("gabor", "square")
    assert with_output(back, mode="phasor") == square
    # nothing else changes
    assert square.model_copy(update={"output": SPEC.output}) == SPEC


def test_bad_values_are_refused_with_the_field() -> None:
    with pytest.raises(SpecError) as caught:
        with_output(SPEC, profile="zigzag")
    assert "output.profile: 'zigzag' is not allowed" in str(caught.value)
    assert "zigzag" in refusal(caught.value)


def test_output_edits_undo() -> None:
    history = History(SPEC)
    history.push(with_output(SPEC, mode="phasor"), "output phasor")
    assert history.current.output.phasor
    assert history.undo() == SPEC


def test_note_says_how_images_map_the_output() -> None:
    assert "0.5 + n / 6" in output_note(SPEC)
    note = output_note(with_output(SPEC, mode="phasor", profile="sawtooth"))
    assert "arg Z / pi" in note and "0.5 + 0.5 v" in note


def test_fft_verdict() -> None:
    assert fft_verdict(SPEC, None, 0.15).tone == "pending"
    good = fft_verdict(SPEC, 0.05, 0.15)
    assert good.tone == "ok" and "0.050 < 0.15" in good.text
    assert fft_verdict(SPEC, 0.4, 0.15).tone == "bad"
    # a phasor output gets a note, whatever the score: the theory shown is not its spectrum
    phasor = with_output(SPEC, mode="phasor")
    for score in (None, 0.05, 0.4):
        verdict = fft_verdict(phasor, score, 0.15)
        assert verdict.tone == "note"
        assert "no verdict" in verdict.text and "matches" not in verdict.text
