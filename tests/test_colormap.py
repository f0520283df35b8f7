"""Tests of the display mapping: clamp(0.5 + n/6), piecewise-linear colormap, quantization."""

from __future__ import annotations

import numpy as np
import pytest

from designer.colormap import apply_colormap, lookup, quantize, stop_arrays, to_display_unit
from designer.spec import NAMED_COLORMAPS, Colormap

BLACK = (0.0, 0.0, 0.0)
WHITE = (1.0, 1.0, 1.0)
RED = (1.0, 0.0, 0.0)
GREEN = (0.0, 1.0, 0.0)
BLUE = (0.0, 0.0, 1.0)
GREY = ((0.0, BLACK), (1.0, WHITE))


def test_display_unit_maps_three_sigma_to_unit_interval_and_clamps() -> None:
    n = np.array([-10.0, -3.0, -1.5, 0.0, 1.5, 3.0, 10.0, np.nan, np.inf, -np.inf])
    u = to_display_unit(n)
    assert u.dtype == np.float32
    np.testing.assert_array_equal(u, [0.0, 0.0, 0.25, 0.5, 0.75, 1.0, 1.0, 0.0, 1.0, 0.0])


def test_grey_ramp_is_identity_on_each_channel() -> None:
    u = np.linspace(0.0, 1.0, 11)
    rgb = lookup(u, GREY)
    assert rgb.shape == (11, 3)
    assert rgb.dtype == np.float32
    for channel in range(3):
        np.testing.assert_allclose(rgb[:, channel], u, atol=1e-7)


def test_interpolation_between_three_stops_matches_hand_values() -> None:
    stops = ((0.0, RED), (0.5, GREEN), (1.0, BLUE))
    rgb = lookup(np.array([0.0, 0.25, 0.5, 0.75, 1.0, 0.1]), stops)
    expected = [
        RED,
        (0.5, 0.5, 0.0),
        GREEN,
        (0.0, 0.5, 0.5),
        BLUE,
        (0.8, 0.2, 0.0),  # 0.1 is a fifth of the way from red to green
    ]
    np.testing.assert_allclose(rgb, expected, atol=1e-7)


def test_uneven_stops_interpolate_within_their_segment() -> None:
    # segment [0.2, 0.6]: u = 0.3 is a quarter of the way
    stops = ((0.0, BLACK), (0.2, (0.2, 0.4, 0.6)), (0.6, (0.6, 0.8, 1.0)), (1.0, WHITE))
    rgb = lookup(np.array([0.3]), stops)
    np.testing.assert_allclose(rgb[0], [0.3, 0.5, 0.7], atol=1e-7)


def test_positions_outside_the_stops_clamp_to_the_end_colours() -> None:
    stops = ((0.2, (0.1, 0.2, 0.3)), (0.8, (0.9, 0.8, 0.7)))
    rgb = lookup(np.array([0.0, 0.1, 0.2, 0.5, 0.8, 0.95, 1.0, -1.0, 2.0]), stops)
    first, last = (0.1, 0.2, 0.3), (0.9, 0.8, 0.7)
    np.testing.assert_allclose(
        rgb, [first, first, first, (0.5, 0.5, 0.5), last, last, last, first, last], atol=1e-7
    )


def test_equal_positions_make_a_hard_step() -> None:
    stops = ((0.0, BLACK), (0.5, (0.25, 0.25, 0.25)), (0.5, RED), (1.0, WHITE))
    u = np.array([0.25, np.nextafter(0.5, 0.0), 0.5, 0.75])
    rgb = lookup(u, stops)
    np.testing.assert_allclose(rgb[0], (0.125, 0.125, 0.125), atol=1e-7)
    np.testing.assert_allclose(rgb[1], (0.25, 0.25, 0.25), atol=1e-6)  # left of the step
    np.testing.assert_array_equal(rgb[2], RED)  # at the step: the right colour
    np.testing.assert_allclose(rgb[3], (1.0, 0.5, 0.5), atol=1e-7)


def test_single_colour_and_coincident_end_stops() -> None:
    constant = lookup(np.array([0.0, 0.5, 1.0]), ((0.5, GREEN),))
    np.testing.assert_array_equal(constant, [GREEN] * 3)
    # a step at 0: everything from 0 on is the second colour
    stepped = lookup(np.array([0.0, 0.5]), ((0.0, RED), (0.0, BLUE), (1.0, BLUE)))
    np.testing.assert_array_equal(stepped, [BLUE, BLUE])


def test_apply_colormap_composes_the_display_mapping_and_the_lookup() -> None:
    rng = np.random.default_rng(1)
    n = rng.standard_normal((7, 5)).astype(np.float32) * 2.0
    stops = ((0.0, RED), (0.3, GREEN), (1.0, BLUE))
    rgb = apply_colormap(n, stops)
    assert rgb.shape == (7, 5, 3)
    assert rgb.dtype == np.float32
    np.testing.assert_array_equal(rgb, lookup(to_display_unit(n), stops))
    # n = 0 sits at u = 0.5: 2/7 of the way from green to blue
    np.testing.assert_allclose(
        apply_colormap(np.zeros((1, 1)), stops)[0, 0], (0.0, 5 / 7, 2 / 7), atol=1e-6
    )


def test_named_colormap_hits_its_stop_colours_exactly() -> None:
    stops = Colormap(name="viridis").resolved_stops()
    n = np.array([[-3.0, 0.0, 3.0]])  # u = 0, 0.5, 1
    quantized = quantize(apply_colormap(n, stops), 8)
    expected = [
        [int(colour[i : i + 2], 16) for i in (1, 3, 5)]
        for colour in (
            NAMED_COLORMAPS["viridis"][0][1],
            NAMED_COLORMAPS["viridis"][4][1],
            NAMED_COLORMAPS["viridis"][-1][1],
        )
    ]
    np.testing.assert_array_equal(quantized[0], expected)


def test_quantize_rounds_half_up_and_clamps() -> None:
    values = np.array([0.0, 1.0, -0.5, 1.5, np.nan, 0.2, 0.3, 0.5])
    q8 = quantize(values, 8)
    assert q8.dtype == np.uint8
    # 0.3 * 255 == 76.5 exactly in float64: half up gives 77 (round-half-even would give 76)
    assert 0.3 * 255 == 76.5 and np.rint(76.5) == 76
    np.testing.assert_array_equal(q8, [0, 255, 0, 255, 0, 51, 77, 128])
    q16 = quantize(values, 16)
    assert q16.dtype == np.uint16
    np.testing.assert_array_equal(
        q16, np.floor(np.nan_to_num(np.clip(values, 0, 1)) * 65535 + 0.5).astype(np.uint16)
    )
    assert q16[1] == 65535 and q16[7] == 32768  # 32767.5 rounds up


def test_quantize_is_exact_on_level_centres() -> None:
    levels = np.arange(256)
    np.testing.assert_array_equal(quantize(levels / 255.0, 8), levels)
    levels16 = np.arange(0, 65536, 257)
    np.testing.assert_array_equal(quantize(levels16 / 65535.0, 16), levels16)


@pytest.mark.parametrize("bits", [0, 1, 12, 32])
def test_quantize_rejects_other_bit_depths(bits: int) -> None:
    with pytest.raises(ValueError, match="bits"):
        quantize(np.zeros(3), bits)


def test_stop_checks() -> None:
    with pytest.raises(ValueError, match="non-decreasing"):
        stop_arrays(((0.5, BLACK), (0.2, WHITE)))
    with pytest.raises(ValueError, match="at least one"):
        stop_arrays(())
    with pytest.raises(ValueError, match="triples"):
        stop_arrays(((0.0, (1.0, 0.0)), (1.0, (1.0, 0.0))))
    positions, colours = stop_arrays(GREY)
    assert positions.tolist() == [0.0, 1.0]
    assert colours.shape == (2, 3)


def test_span_maps_a_phasor_output_onto_the_whole_colormap() -> None:
    grey = ((0.0, (0.0, 0.0, 0.0)), (1.0, (1.0, 1.0, 1.0)))
    values = np.array([-1.0, -0.5, 0.0, 0.5, 1.0], dtype=np.float32)
    # phasor values: 0.5 + 0.5 * value (span 2), exactly
    assert to_display_unit(values, span=2.0).tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert apply_colormap(values[None], grey, span=2.0)[0, :, 0].tolist() == [0, 0.25, 0.5, 0.75, 1]
    # the default span is the noise's +-3 sigma, bit for bit the old mapping
    noise = np.random.default_rng(1).normal(size=1000).astype(np.float32)
    expected = np.clip(np.float32(0.5) + noise / np.float32(6.0), 0.0, 1.0)
    assert np.array_equal(to_display_unit(noise), expected)
    assert np.array_equal(to_display_unit(noise, span=6.0), expected)


def test_stop_count_is_searchsorted_with_nan_after_every_stop() -> None:
    """The per-stop comparison count (few stops) and ``np.searchsorted`` (many) agree, NaN and
    infinities included, so both branches pick the same segment."""
    from designer.colormap import _stops_at_or_below

    rng = np.random.default_rng(5)
    values = np.concatenate([rng.random(500) * 1.4 - 0.2, [np.nan, -np.inf, np.inf, 0.0, 1.0]])
    for count in (1, 2, 5, 32, 33, 80):
        positions = np.sort(np.round(rng.random(count), 2))  # rounding makes repeated stops
        expected = np.searchsorted(positions, values, side="right")
        np.testing.assert_array_equal(_stops_at_or_below(positions, values), expected)
        at_stops = np.searchsorted(positions, positions, side="right")
        np.testing.assert_array_equal(_stops_at_or_below(positions, positions), at_stops)
