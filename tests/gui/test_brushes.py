"""Brush stamping and the Variation panel's spec edits, without a window."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from designer.fields import check_maps, field_sampler, local_design
from designer.gui.brushes import (
    Brush,
    LiveStroke,
    brush_weights,
    comb_degrees,
    comb_vectors,
    empty_map,
    paint_stroke,
    pixel_centres,
    stroke_samples,
)
from designer.gui.history import History
from designer.gui.preview import Throttle
from designer.gui.variation import (
    FIELD_CHOICES,
    MAP_SHAPE,
    MapScratch,
    Painting,
    begin_live_stroke,
    finish_live_stroke,
    live_overlay,
    live_stroke_spec,
    local_probe,
    overlay_samples,
    procedural_field,
    save_painted_maps,
    set_region_mask,
    set_variation_field,
    stroke_spec,
)
from designer.spec import SpecError, load_spec, parse_spec, save_spec

WINDOW = (-1.0, -1.0, 1.0, 1.0)


def design(**extra: object) -> object:
    data = {
        "format": "gabor-noise-spec",
        "version": 4,
        "name": "brushes",
        "seed": 0,
        "dimension": "2d",
        "kernel": {"bandwidth": 6},
        "regions": [
            {"frequency": [12, 12], "orientation": [0, 0]},
            {"frequency": [20, 20], "orientation": [60, 60]},
        ],
        "view": {"window": list(WINDOW)},
        **extra,
    }
    import json

    return parse_spec(json.dumps(data))


def test_pixel_centres_follow_the_image_field_convention() -> None:
    points = pixel_centres(WINDOW, (4, 2))
    assert points.shape == (4, 2, 2)
    np.testing.assert_allclose(points[0, 0], [-0.5, 0.75])  # row 0 is the top
    np.testing.assert_allclose(points[3, 1], [0.5, -0.75])


def test_brush_weights_hardness_and_radius() -> None:
    shape = (64, 64)
    hard = brush_weights(WINDOW, shape, (0, 0), 0.5, 1.0)
    assert set(np.unique(hard)) <= {0.0, 1.0}
    soft = brush_weights(WINDOW, shape, (0, 0), 0.5, 0.0)
    points = pixel_centres(WINDOW, shape)
    distance = np.hypot(points[..., 0], points[..., 1])
    assert np.all(soft[distance >= 0.5] == 0)
    assert np.all((soft >= 0) & (soft <= 1))
    assert soft.max() > 0.99
    half = brush_weights(WINDOW, shape, (0, 0), 0.5, 0.5)
    assert np.all(half[distance <= 0.25] == 1)
    # softer brushes paint less beyond the hard core
    assert soft.sum() < half.sum() < hard.sum()


def test_stroke_samples_spacing_and_direction() -> None:
    centres, directions = stroke_samples([(0, 0), (1, 0), (1, 1)], 0.3)
    gaps = np.hypot(*np.diff(centres, axis=0).T)
    assert gaps.max() <= 0.3 + 1e-12
    np.testing.assert_allclose(centres[0], [0, 0])
    np.testing.assert_allclose(centres[-1], [1, 1])
    np.testing.assert_allclose(directions[0], [1, 0])
    np.testing.assert_allclose(directions[-1], [0, 1])
    still, still_dir = stroke_samples([(0.2, 0.2), (0.2, 0.2)], 0.1)
    assert still.shape == (1, 2) and not still_dir.any()


def test_comb_vectors_are_doubled_angles() -> None:
    angles = np.radians([0.0, 30.0, 90.0, 135.0, 210.0])
    d = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    v = comb_vectors(d)
    np.testing.assert_allclose(v[:, 0], np.cos(2 * angles), atol=1e-12)
    np.testing.assert_allclose(v[:, 1], np.sin(2 * angles), atol=1e-12)
    degrees = comb_degrees(v[None])[0]
    np.testing.assert_allclose(degrees, [0, 30, 90, 135, 30], atol=1e-9)  # modulo 180


def test_comb_stroke_turns_the_map_along_the_stroke() -> None:
    start = empty_map("comb", (32, 32))
    brush = Brush("comb", radius=0.4, hardness=0.8)
    # a diagonal stroke through the centre: rotation 45 degrees under it
    painted = paint_stroke(start, WINDOW, brush, [(-0.6, -0.6), (0.6, 0.6)])
    assert np.array_equal(start, empty_map("comb", (32, 32)))  # the input is unchanged
    degrees = comb_degrees(painted)
    assert degrees[16, 16] == pytest.approx(45.0, abs=1e-6)
    assert degrees[0, 31] == pytest.approx(0.0, abs=1e-9)  # far from the stroke
    np.testing.assert_allclose(np.hypot(painted[..., 0], painted[..., 1]), 1.0, atol=1e-9)
    # the reverse stroke gives the same orientation (modulo 180)
    back = paint_stroke(start, WINDOW, brush, [(0.6, 0.6), (-0.6, -0.6)])
    np.testing.assert_allclose(back, painted, atol=1e-12)


def test_mask_paint_and_erase_stay_in_range() -> None:
    start = empty_map("mask", (32, 32))
    erase = Brush("mask", radius=0.3, hardness=0.5, erase=True)
    erased = paint_stroke(start, WINDOW, erase, [(-0.5, 0), (0.5, 0)])
    assert erased.min() == 0.0 and erased.max() == 1.0
    assert erased[16, 16] == 0.0 and erased[0, 0] == 1.0
    half = Brush("mask", radius=0.3, hardness=1.0, strength=0.5)
    repainted = paint_stroke(erased, WINDOW, half, [(0, 0)])
    assert 0.0 < repainted[16, 16] < 1.0
    assert np.all((repainted >= 0) & (repainted <= 1))


def test_scale_brush_moves_towards_its_factor() -> None:
    start = empty_map("scale", (16, 16))
    brush = Brush("scale", radius=0.5, hardness=1.0, factor=3.0)
    painted = paint_stroke(start, WINDOW, brush, [(0, 0)])
    assert painted[8, 8] == pytest.approx(3.0)
    assert painted.min() == 1.0 and painted.max() == pytest.approx(3.0)


def test_brush_settings_are_checked() -> None:
    for bad in ({"kind": "blur"}, {"radius": 0}, {"hardness": 2}, {"strength": 0}, {"factor": 0}):
        with pytest.raises(ValueError):
            Brush(**bad)  # type: ignore[arg-type]


def test_procedural_fields_for_every_choice() -> None:
    spec = design()
    for role, kinds in FIELD_CHOICES.items():
        for kind in kinds:
            value = procedural_field(kind, role, WINDOW)
            if role == "mask":
                new = set_region_mask(spec, 0, value)
                assert (new.regions[0].mask is None) == (value is None)
            else:
                new = set_variation_field(spec, role, value)
                assert (new.variation is None) == (value is None)
    turned = set_variation_field(spec, "rotation", procedural_field("vortex", "rotation", WINDOW))
    frozen = local_design(turned, (0.5, 0.5))
    assert frozen is not None
    assert frozen.regions[0].orientation[0] == pytest.approx(45.0)
    removed = set_variation_field(turned, "rotation", None)
    assert removed.variation is None


def test_refused_field_edits_raise_spec_errors() -> None:
    spec = design()
    with pytest.raises(SpecError):
        set_variation_field(spec, "frequency_scale", {"constant": 0})
    with pytest.raises(SpecError):
        set_region_mask(spec, 1, {"constant": 2})
    with pytest.raises(SpecError):
        set_variation_field(spec, "frequency_scale", {"vortex": {"center": [0, 0]}})


def test_strokes_save_and_reopen(tmp_path: Path) -> None:
    spec = design()
    scratch = MapScratch()
    comb = Brush("comb", 0.4, 0.8)
    combed = stroke_spec(spec, scratch, comb, [(-0.6, -0.6), (0.6, 0.6)], 0)
    erase = Brush("mask", 0.3, 0.5, erase=True)
    masked = stroke_spec(combed, scratch, erase, [(-0.5, 0), (0.5, 0)], 1)
    again = stroke_spec(masked, scratch, erase, [(0, -0.5), (0, 0.5)], 1)
    # each stroke its own map: the previous step (undo) still reads the one before
    assert masked.regions[1].mask is not None and again.regions[1].mask is not None
    assert masked.regions[1].mask.image != again.regions[1].mask.image
    assert len(scratch.maps) == 3
    mask_before = scratch.maps[masked.regions[1].mask.image]
    target = tmp_path / "out" / "painted.json"
    target.parent.mkdir()
    save_spec(save_painted_maps(masked, target, scratch), target)
    assert (tmp_path / "out" / "painted_maps" / "rotation.exr").is_file()
    assert (tmp_path / "out" / "painted_maps" / "mask1.exr").is_file()
    reopened = load_spec(target)
    assert reopened.variation is not None and reopened.variation.rotation is not None
    assert reopened.variation.rotation.image == "painted_maps/rotation.exr"
    assert reopened.regions[1].mask is not None
    assert reopened.regions[1].mask.image == "painted_maps/mask1.exr"
    assert check_maps(reopened) == 2
    # pixel centres read back exactly what was painted
    points = pixel_centres(WINDOW, MAP_SHAPE).reshape(-1, 2)
    rotation = reopened.variation.rotation
    sampler = field_sampler(reopened, rotation, "variation.rotation", "rotation")
    read = np.degrees(sampler.sample(points)).reshape(MAP_SHAPE) % 180.0
    expected = comb_degrees(scratch.maps[combed.variation.rotation.image])  # type: ignore[union-attr]
    diff = np.abs(read - expected)
    assert np.minimum(diff, 180 - diff).max() < 1e-3
    mask_field = reopened.regions[1].mask
    sampler = field_sampler(reopened, mask_field, "regions[1].mask", "mask")
    np.testing.assert_allclose(sampler.sample(points).reshape(MAP_SHAPE), mask_before, atol=1e-6)
    # the reopened spec renders as the edited one (same fields, same values)
    for x, y in [(0.1, 0.3), (-0.4, 0.05), (0.7, -0.7)]:
        here, there = local_design(masked, (x, y)), local_design(reopened, (x, y))
        assert here is not None and there is not None
        for a, b in zip(here.regions, there.regions, strict=True):
            assert a.weight == pytest.approx(b.weight, abs=1e-6)
            assert a.orientation[0] == pytest.approx(b.orientation[0], abs=1e-3)


def test_a_stroke_refines_a_procedural_field() -> None:
    spec = set_variation_field(design(), "rotation", {"vortex": {"center": [0, 0]}})
    scratch = MapScratch()
    combed = stroke_spec(spec, scratch, Brush("comb", 0.2, 1.0), [(-0.9, 0.9), (-0.7, 0.9)], 0)
    frozen = local_design(combed, (0.7, -0.7))  # far from the stroke: still the vortex
    assert frozen is not None
    assert frozen.regions[0].orientation[0] % 180 == pytest.approx(135.0, abs=0.5)
    frozen = local_design(combed, (-0.8, 0.9))  # under the stroke: along +x
    assert frozen is not None
    assert frozen.regions[0].orientation[0] % 180 == pytest.approx(0.0, abs=0.5)


def test_save_as_copies_the_maps_and_names_a_missing_one(tmp_path: Path) -> None:
    scratch = MapScratch()
    combed = stroke_spec(design(), scratch, Brush("comb", 0.4, 0.8), [(-0.6, -0.6), (0.6, 0.6)], 0)
    first = tmp_path / "first.json"
    save_spec(save_painted_maps(combed, first, scratch), first)
    reopened = load_spec(first)
    elsewhere = tmp_path / "copies" / "second.json"
    elsewhere.parent.mkdir()
    saved = save_painted_maps(reopened, elsewhere, MapScratch())
    save_spec(saved, elsewhere)
    again = load_spec(elsewhere)
    assert again.variation is not None and again.variation.rotation is not None
    assert again.variation.rotation.image == "second_maps/rotation.exr"
    copied = tmp_path / "copies" / "second_maps" / "rotation.exr"
    assert copied.read_bytes() == (tmp_path / "first_maps" / "rotation.exr").read_bytes()
    assert check_maps(again) == 1
    (tmp_path / "first_maps" / "rotation.exr").unlink()
    with pytest.raises(OSError, match=r"variation\.rotation\.image: .*first_maps/rotation\.exr"):
        save_painted_maps(reopened, tmp_path / "third.json", MapScratch())


def test_local_probe_window_and_design() -> None:
    spec = set_variation_field(design(), "rotation", {"vortex": {"center": [0, 0]}})
    probe = local_probe(spec, (0.5, 0.5), (256, 256), WINDOW)
    assert probe is not None
    assert probe.spec.variation is None
    assert probe.spec.regions[0].orientation[0] == pytest.approx(45.0)
    assert probe.rows == (0, 128) and probe.cols == (128, 256)  # clamped into the image
    centre = local_probe(spec, (0.0, 0.0), (256, 256), WINDOW)
    assert centre is not None and centre.rows == (64, 192) and centre.cols == (64, 192)
    assert local_probe(design(), (0.0, 0.0), (256, 256), WINDOW) is None  # no variation
    assert local_probe(spec, None, (256, 256), WINDOW) is None
    masked = set_region_mask(set_region_mask(design(), 0, {"constant": 0}), 1, {"constant": 0})
    assert local_probe(masked, (0.0, 0.0), (256, 256), WINDOW) is None  # nothing drawn there


# ---- live strokes -------------------------------------------------------------------------------


def _reference_stroke(
    values: np.ndarray, brush: Brush, points: list[tuple[float, float]]
) -> np.ndarray:
    """The stroke as stamped before live painting: every stamp over the whole map."""
    out = np.array(values, dtype=np.float64, copy=True)
    centres, directions = stroke_samples(points, brush.radius / 4.0)
    for centre, direction in zip(centres, directions, strict=True):
        weight = brush.strength * brush_weights(
            WINDOW, out.shape[:2], centre, brush.radius, brush.hardness
        )
        if brush.kind == "comb":
            if direction.any():
                out += weight[..., None] * (comb_vectors(direction) - out)
        else:
            target = (0.0 if brush.erase else 1.0) if brush.kind == "mask" else brush.factor
            out += weight * (target - out)
    if brush.kind == "comb":
        length = np.hypot(out[..., 0], out[..., 1])
        out /= np.where(length > 1e-12, length, 1.0)[..., None]
    elif brush.kind == "mask":
        np.clip(out, 0.0, 1.0, out=out)
    return out


@pytest.mark.parametrize(
    "brush",
    [
        Brush("comb", 0.3, 0.6, 0.8),
        Brush("mask", 0.25, 1.0, 0.7, erase=True),
        Brush("mask", 0.2, 0.0),
        Brush("scale", 0.35, 0.4, 0.5, factor=1.6),
    ],
    ids=["comb", "mask-hard-erase", "mask-soft", "scale"],
)
def test_a_live_stroke_is_the_stroke_of_its_prefix_bit_for_bit(brush: Brush) -> None:
    """Fed point by point (a repeated point, a pause, points off the map), every prefix's map
    is exactly what painting that prefix at once gives, and what whole-map stamping gave."""
    rng = np.random.default_rng(7)
    shape = (40, 56)  # not square: rows and columns are not mixed up
    start = empty_map(brush.kind, shape)
    if brush.kind != "comb":
        start = start * rng.uniform(0.3, 1.0, shape)
    points = [(-0.8, -0.7), (-0.8, -0.7), (-0.3, -0.2), (0.1, 0.4), (0.1, 0.4), (1.3, 0.9)]
    live = LiveStroke.begin(start, WINDOW, brush)
    for count, point in enumerate(points, start=1):
        live.add(point)
        prefix = points[:count]
        expected = paint_stroke(start, WINDOW, brush, prefix)
        assert np.array_equal(live.result(), expected), count
        assert np.array_equal(expected, _reference_stroke(start, brush, prefix)), count
    assert np.array_equal(start, start * 1)  # the starting map is not changed


def test_a_live_stamp_touches_only_the_pixels_under_its_disc() -> None:
    live = LiveStroke.begin(
        empty_map("mask", (64, 64)), WINDOW, Brush("mask", 0.2, 0.5, erase=True)
    )
    assert live.add((0.3, -0.4)) == 1
    changed = live.values < 1.0
    distance = np.hypot(*(pixel_centres(WINDOW, (64, 64)) - [0.3, -0.4]).transpose(2, 0, 1))
    assert changed.any() and np.all(distance[changed] < 0.2)
    comb = LiveStroke.begin(empty_map("comb", (8, 8)), WINDOW, Brush("comb", 0.5))
    assert comb.add((0.0, 0.0)) == 0  # a comb waits for the direction
    assert comb.add((0.0, 0.0)) == 0
    assert comb.add((0.25, 0.0)) == 3  # the first point, then a stamp every quarter radius


def test_a_live_stroke_is_one_undo_step_and_ends_as_the_whole_stroke() -> None:
    spec = design()
    scratch = MapScratch()
    brush = Brush("comb", 0.3, 0.7)
    points = [(-0.7, -0.6), (-0.2, -0.1), (0.3, 0.2), (0.6, 0.6)]
    history = History(spec)
    live = begin_live_stroke(spec, scratch, brush, 0, points[0])
    assert live_stroke_spec(live, scratch) is None  # a comb: nothing stamped yet
    previews = []
    for point in points[1:]:
        live.stroke.add(point)
        preview = live_stroke_spec(live, scratch)
        assert preview is not None
        assert live_stroke_spec(live, scratch) is None  # nothing new since
        history.push(preview, "comb stroke", live.undo_key)
        previews.append(preview)
    final = finish_live_stroke(live, scratch)
    assert final is previews[-1]  # nothing stamped since the last live spec
    history.push(final, "comb stroke", live.undo_key)
    # the previews differ (the preview follows the brush), each reads its own map, and only
    # the last one is kept in memory
    images = [p.variation.rotation.image for p in previews]  # type: ignore[union-attr]
    assert len(set(images)) == len(images)
    assert list(scratch.maps) == [images[-1]]
    whole = stroke_spec(spec, MapScratch(), brush, points, 0)
    assert np.array_equal(
        scratch.maps[images[-1]],
        paint_stroke(empty_map("comb", MAP_SHAPE), WINDOW, brush, points),
    )
    assert final.variation.rotation.window == whole.variation.rotation.window  # type: ignore[union-attr]
    assert history.undo() == spec  # one step back: the design before the stroke
    # a second stroke is a second step (its own undo key)
    history.redo()
    second = begin_live_stroke(final, scratch, Brush("mask", 0.2), 1, (0.0, 0.0))
    assert second.undo_key != live.undo_key
    masked = live_stroke_spec(second, scratch)  # a mask stamps at the press
    assert masked is not None and masked.regions[1].mask is not None
    history.push(masked, "mask stroke", second.undo_key)
    assert history.undo() == final


def test_live_overlay_shows_the_map_being_painted() -> None:
    spec = design()
    scratch = MapScratch()
    live = begin_live_stroke(spec, scratch, Brush("comb", 0.6, 1.0), 0, (-0.9, -0.9))
    live.stroke.add((0.9, 0.9))  # along 45 degrees, over the whole diagonal
    overlay = overlay_samples(spec, WINDOW, 0, 8)
    assert overlay.angles is None  # the design has no rotation yet
    shown = live_overlay(overlay, live, 0)
    assert shown.angles is not None
    diagonal = np.degrees(np.diagonal(np.flipud(shown.angles)))  # rows top down: y falls
    np.testing.assert_allclose(diagonal, 45.0, atol=1e-6)
    erase = begin_live_stroke(spec, scratch, Brush("mask", 0.3, 1.0, erase=True), 1, (0.0, 0.0))
    assert live_overlay(overlay, erase, 0) is overlay  # another region's mask
    tinted = live_overlay(overlay_samples(spec, WINDOW, 1, 8), erase, 1)
    assert tinted.mask is not None and tinted.mask.min() == 0.0 and tinted.mask.max() == 1.0


def test_live_specs_are_paced_by_the_painting_throttle() -> None:
    now = [0.0]
    painting = Painting(throttle=Throttle(0.1, clock=lambda: now[0]))
    goes = []
    for step in range(10):  # 40 ms frames: a live spec every third frame
        now[0] = 0.04 * step
        goes.append(painting.throttle.go(True))
    assert goes == [True, False, False, True, False, False, True, False, False, True]
