"""Refusals worded as the panels name things (designer.gui.messages), without a window."""

from __future__ import annotations

import pytest

from designer.gui import state as st
from designer.gui.messages import field_label, refusal, round_numbers
from designer.spec import SpecError, parse_spec, replace

SPEC = parse_spec(
    {
        "format": "gabor-noise-spec",
        "version": 1,
        "name": "two",
        "regions": [
            {"frequency": [10, 20], "orientation": [0, 90]},
            {"frequency": [30, 43.661420158], "orientation": [0, 360]},
        ],
    }
)


def _refused(make: object) -> SpecError:
    with pytest.raises(SpecError) as info:
        make()  # type: ignore[operator]
    return info.value


def test_the_issues_example_reads_as_the_table() -> None:
    """The table's row #2 (index 1), its column names, and rounded numbers."""
    error = _refused(lambda: st.set_region_field(SPEC, 1, "frequency", [99.0, 43.661420158]))
    assert str(error) == "<spec>: regions[1].frequency: F_min 99.0 > F_max 43.661420158"
    assert refusal(error) == "region #2 frequency: F min 99 > F max 43.66"


@pytest.mark.parametrize(
    ("path", "label"),
    [
        ("regions[0].frequency", "region #1 frequency"),
        ("regions[15].orientation", "region #16 theta"),
        ("regions[2].elevation", "region #3 elevation"),
        ("regions[4].weight", "region #5 weight"),
        ("regions[3]", "region #4"),
        ("regions", "regions"),
        ("colormap.stops[0]", "colormap stop 1"),
        ("kernel.bandwidth", "bandwidth a"),
        ("kernel.impulses_per_kernel", "impulses / kernel"),
        ("seed", "seed"),
    ],
)
def test_field_labels(path: str, label: str) -> None:
    assert field_label(path) == label


@pytest.mark.parametrize(
    ("text", "rounded"),
    [
        ("F_min 99.0 > F_max 43.661420158", "F_min 99 > F_max 43.66"),
        ("4000000000 is out of range; allowed: 0 to 4294967295", None),  # integers kept
        ("-0.123456 is out of range; allowed: > 0", "-0.1235 is out of range; allowed: > 0"),
        ("1.5e-07 is tiny", "1.5e-07 is tiny"),
        ("colour '#a1b2c3' is fine", None),
    ],
)
def test_round_numbers(text: str, rounded: str | None) -> None:
    assert round_numbers(text) == (text if rounded is None else rounded)


def test_theta_span_and_kernel_messages() -> None:
    wide = _refused(lambda: st.set_region_field(SPEC, 0, "orientation", [-10.0, 355.5]))
    assert refusal(wide).startswith("region #1 theta: span 365.5 degrees > 360")
    assert "theta min -10" in refusal(wide) and "theta max 355.5" in refusal(wide)
    bandwidth = _refused(lambda: replace(SPEC, kernel={"bandwidth": -1.25}))
    assert refusal(bandwidth) == "bandwidth a: -1.25 is out of range; allowed: >= 1e-09"


def test_more_problems_are_counted() -> None:
    error = _refused(lambda: replace(SPEC, kernel={"bandwidth": -1, "truncation": 2}))
    assert len(error.problems) == 2
    assert refusal(error).endswith(" (and 1 more)")
