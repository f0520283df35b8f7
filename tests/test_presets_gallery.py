"""The gallery's verdict on varied presets: the local check, not the stationary theory.

A varied preset (spec version 4) has no stationary theory, so its card shows the *local
fidelity* of :func:`designer.spectrum.local_check` (the rule of
``tests/test_presets.py::test_varied_preset_local_spectra_match_local_theory``): the worst of
its calm windows, the windows named, and a badge that follows that score.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import designer
from designer.gallery import KEY_FILE, PresetResult, build_gallery, render_index
from designer.spectrum import FIDELITY_THRESHOLD, LOCAL_POINTS, LocalCheck, calm_windows

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"
VARIED_PRESET = PRESET_DIR / "wood-around-a-knot.json"  # reads image maps beside it


def _card(page: str, name: str) -> str:
    return page.split(f'<article class="card" id="{name}">', 1)[1].split("</article>", 1)[0]


@pytest.mark.parametrize(
    ("scores", "matches"),
    [
        ((0.05, 0.07, 0.09), True),
        ((0.05, 0.07, FIDELITY_THRESHOLD), False),  # one window at the threshold fails
        ((0.05, 0.07), False),  # too few calm windows: not checkable, not a match
    ],
)
def test_varied_card_shows_the_local_score_and_its_verdict(
    scores: tuple[float, ...], matches: bool
) -> None:
    spec = designer.load_spec(VARIED_PRESET)
    windows = tuple((0.1 * k, 0.0, 0.1 * k + 0.6, 0.6) for k in range(len(scores)))
    local = LocalCheck(windows, scores)
    preset = PresetResult(
        spec.name,
        VARIED_PRESET,
        "rendered",
        fidelity=local.fidelity,
        spec=spec,
        width=256,
        height=256,
        backend="cpu",
        local=local,
    )
    assert preset.matches is matches
    card = _card(render_index([preset], 256, has_sheet=False, backend="cpu"), spec.name)
    assert "local fidelity" in card
    assert f"{max(scores):.3f}" in card
    assert "[0.1, 0, 0.7, 0.6]: 0.070" in card  # each window named with its score
    assert "differs from theory" not in card and "matches theory" not in card
    # the windows drawn over the noise image (view [0, 0, 2, 2], row 0 at the top)
    assert card.count('class="window"') == len(scores)
    assert "left: 0.00%; top: 70.00%; width: 30.00%; height: 30.00%" in card
    if matches:
        assert '<span class="badge ok">matches local theory</span>' in card
    else:
        assert '<span class="badge bad">differs from local theory' in card


def test_gallery_card_of_a_varied_preset_uses_the_local_check(tmp_path: Path) -> None:
    """Built for real (64 px: the local windows render at 64 px too, one Welch segment, so
    the score is noisy; the test checks the card follows the score, not the score), then
    rebuilt from the cache: the same windows, score and verdict, read from the key record."""
    spec = designer.load_spec(VARIED_PRESET)
    out = tmp_path / "gallery"
    result = build_gallery([VARIED_PRESET], out, size=64, backend="cpu", progress=False)
    (preset,) = result.presets
    assert preset.status == "rendered" and preset.local is not None
    assert list(preset.local.windows) == calm_windows(spec)
    assert len(preset.local.windows) == LOCAL_POINTS
    assert preset.fidelity == max(preset.local.scores)
    record = json.loads((out / spec.name / KEY_FILE).read_text(encoding="utf-8"))
    assert record["local_scores"] == list(preset.local.scores)
    card = _card(result.index_html.read_text(encoding="utf-8"), spec.name)
    assert f"local fidelity</th><td>{preset.fidelity:.3f}" in card
    badge = "matches local theory" if preset.matches else "differs from local theory"
    assert badge in card and "differs from theory" not in card
    again = build_gallery([VARIED_PRESET], out, size=64, backend="cpu", progress=False)
    (cached,) = again.presets
    assert cached.status == "cached"
    assert cached.local == preset.local and cached.matches is preset.matches
