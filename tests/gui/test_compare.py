"""A/B compare, the shortcut table behind the keys, menus and Help, and the unit tooltips:
pure logic and source checks, no window."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from designer.gui.actions import SHORTCUT_ACTIONS
from designer.gui.compare import Compare, field_changes, image_uv, move_split, region_diff
from designer.gui.fields import DIMENSIONLESS, FIELDS, UNITS, tooltip
from designer.gui.help import help_rows
from designer.gui.shortcuts import (
    BROWSER_KEYS,
    GESTURES,
    SHORTCUTS,
    Chord,
    chord_text,
    imgui_key_names,
    shortcut_text,
)
from designer.spec import parse_spec, replace, spec_to_dict

ROOT = Path(__file__).resolve().parents[2]
GUI = ROOT / "designer" / "gui"


def _spec(*regions: tuple[tuple[float, float], tuple[float, float], float]) -> object:
    return parse_spec(
        {
            "format": "gabor-noise-spec",
            "version": 3,
            "name": "t",
            "regions": [
                {"frequency": list(f), "orientation": list(o), "weight": w} for f, o, w in regions
            ],
        }
    )


R1 = ((24.0, 32.0), (0.0, 360.0), 1.0)
R2 = ((10.0, 12.0), (30.0, 60.0), 1.0)
R3 = ((40.0, 50.0), (100.0, 120.0), 0.5)


# -- region differences -------------------------------------------------------------------------


def test_same_regions_have_no_difference() -> None:
    diff = region_diff(_spec(R1, R2), _spec(R1, R2))
    assert diff.empty and diff.unchanged == 2 and diff.lines() == []


def test_a_moved_region_is_changed_with_its_fields() -> None:
    moved = ((26.0, 34.0), (0.0, 360.0), 1.0)
    diff = region_diff(_spec(R1, R2), _spec(moved, R2))
    assert diff.added == () and diff.removed == () and diff.unchanged == 1
    (change,) = diff.changed
    assert (change.b_index, change.a_index) == (0, 0)
    assert [(c.field, c.b, c.a) for c in change.fields] == [
        ("frequency", [24.0, 32.0], [26.0, 34.0])
    ]
    assert diff.lines() == ["region 1 changed: frequency [24, 32] -> [26, 34]"]


def test_a_removed_region_in_the_middle_keeps_the_others_matched() -> None:
    diff = region_diff(_spec(R1, R2, R3), _spec(R1, R3))
    assert diff.removed == (1,) and diff.added == () and diff.changed == ()
    assert diff.unchanged == 2
    assert diff.lines() == ["region 2 of B removed"]


def test_added_regions_are_listed_by_their_index_in_a() -> None:
    diff = region_diff(_spec(R1), _spec(R2, R1, R3))
    assert diff.added == (0, 2) and diff.removed == () and diff.unchanged == 1


def test_a_region_different_in_every_field_is_removed_and_added() -> None:
    diff = region_diff(_spec(R1, R2), _spec(R1, R3))
    assert diff.removed == (1,) and diff.added == (1,) and diff.changed == ()


def test_a_change_after_a_removal_names_both_indices() -> None:
    reweighted = (R3[0], R3[1], 2.0)
    diff = region_diff(_spec(R1, R2, R3), _spec(R1, reweighted))
    assert diff.removed == (1,)
    (change,) = diff.changed
    assert (change.b_index, change.a_index) == (2, 1)
    assert diff.lines()[-1] == "region 3 of B (now 2) changed: weight 0.5 -> 2"


def test_field_changes_name_nested_paths_and_skip_regions() -> None:
    b = _spec(R1)
    kernel = dict(spec_to_dict(b)["kernel"], bandwidth=8.0)
    a = replace(b, kernel=kernel, seed=7, colormap={"name": "viridis"})  # type: ignore[arg-type]
    changes = {c.field: (c.b, c.a) for c in field_changes(b, a)}  # type: ignore[arg-type]
    assert changes["kernel.bandwidth"] == (16.0, 8.0)
    assert changes["seed"] == (0, 7)
    assert changes["colormap"][1] == "viridis"
    assert not any(name.startswith("regions") for name in changes)
    assert field_changes(b, b) == ()  # type: ignore[arg-type]


# -- the compare state, split and texture coordinates -----------------------------------------


def test_flip_and_split_need_a_held_design() -> None:
    compare = Compare()
    assert compare.flip() == "a" and compare.toggle_split() == "a" and not compare.shows_b
    spec = _spec(R1)
    compare.hold(spec)  # type: ignore[arg-type]
    assert compare.flip() == "b" and compare.shows_b
    assert compare.flip() == "a" and not compare.shows_b
    assert compare.toggle_split() == "split" and compare.shows_b
    assert compare.flip() == "b"  # from the split, the flip shows B
    compare.view.fidelity = 0.1
    compare.hold(spec)  # type: ignore[arg-type]
    assert compare.view.fidelity is None  # a new B is rendered again
    compare.release()
    assert compare.held is None and compare.mode == "a"


def test_split_follows_the_drag_and_stays_inside() -> None:
    assert move_split(0.5, 60.0, 600.0) == pytest.approx(0.6)
    assert move_split(0.5, -1000.0, 600.0) == pytest.approx(0.02)
    assert move_split(0.9, 1000.0, 600.0) == pytest.approx(0.98)
    assert move_split(0.3, 10.0, 0.0) == 0.3


def test_image_uv_maps_the_shown_window_onto_the_old_image() -> None:
    assert image_uv((0, 0, 1, 1), (0, 0, 1, 1)) == (0.0, 0.0, 1.0, 1.0)
    # Panned right by half the width: the left half of the shown window is the old right half.
    assert image_uv((0.5, 0, 1.5, 1), (0, 0, 1, 1)) == pytest.approx((0.5, 0.0, 1.5, 1.0))
    # Zoomed in on the top-left quarter (y up, v down): v spans the top half of the image.
    assert image_uv((0, 0.5, 0.5, 1), (0, 0, 1, 1)) == pytest.approx((0.0, 0.0, 0.5, 0.5))


# -- the shortcut table: single source of keys, menus and Help ---------------------------------


def test_every_shortcut_has_an_action_and_every_action_a_shortcut() -> None:
    assert {row.action for row in SHORTCUTS} == set(SHORTCUT_ACTIONS)


def test_no_two_actions_share_a_chord() -> None:
    chords = [chord for row in SHORTCUTS for chord in row.chords]
    assert len(chords) == len(set(chords))


def test_chords_name_real_imgui_keys() -> None:
    imgui = pytest.importorskip("imgui_bundle").imgui
    for row in (*SHORTCUTS, *BROWSER_KEYS):
        for chord in row.chords:
            key, mods = imgui_key_names(chord)
            assert hasattr(imgui.Key, key), chord
            assert all(hasattr(imgui.Key, m) for m in mods), chord
    assert imgui_key_names(Chord("\\")) == ("backslash", ())
    assert imgui_key_names(Chord("Z", ("Ctrl", "Shift"))) == ("z", ("mod_ctrl", "mod_shift"))


def test_chord_text_and_modifier_order() -> None:
    assert chord_text(Chord("Z", ("Ctrl", "Shift"))) == "Ctrl+Shift+Z"
    assert shortcut_text("redo") == "Ctrl+Shift+Z"
    with pytest.raises(ValueError, match="modifiers"):
        Chord("Z", ("Shift", "Ctrl"))


def test_help_lists_every_shortcut_gesture_and_unit() -> None:
    rows = help_rows()
    for row in SHORTCUTS:
        keys = ", ".join(chord_text(c) for c in row.chords)
        assert any(k == keys and row.label in what for _, k, what in rows), row
    for gesture in GESTURES:
        assert (f"Mouse: {gesture.panel}", gesture.gesture, gesture.effect) in rows
    assert sum(section == "Units" for section, _, _ in rows) == len(FIELDS)


def _calls(path: Path) -> list[tuple[ast.Call, str]]:
    """Every call in ``path`` with its dotted function name (``imgui.is_key_pressed``)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Call):
            out.append((node, ast.unparse(node.func)))
    return out


_KEY_QUERIES = ("is_key_pressed", "is_key_chord_pressed", "is_key_down", "is_key_released")


def test_keys_are_handled_only_through_the_table() -> None:
    """No module of the GUI asks imgui about a key except ``keys.py``, which presses the
    chords of the tables, and no ``imgui.Key.<name>`` appears anywhere: every key the code
    handles is a row of SHORTCUTS or BROWSER_KEYS (and so in Help)."""
    offenders = []
    for path in sorted(GUI.rglob("*.py")):
        source = path.read_text(encoding="utf-8")
        for node, name in _calls(path):
            if name.split(".")[-1] in _KEY_QUERIES and path.name != "keys.py":
                offenders.append(f"{path.name}:{node.lineno} {name}")
        if "imgui.Key." in source:
            offenders.append(f"{path.name}: names an imgui key directly")
    assert offenders == []
    # ... and keys.py asks only for the chords it is given (imgui names from the table).
    source = (GUI / "keys.py").read_text(encoding="utf-8")
    assert "imgui_key_names(chord)" in source


def test_every_browser_key_is_in_help_and_used() -> None:
    rows = help_rows()
    dialogs = (GUI / "dialogs.py").read_text(encoding="utf-8")
    for row in BROWSER_KEYS:
        keys = ", ".join(chord_text(c) for c in row.chords)
        assert ("Keys: file browser", keys, f"{row.label} ({row.when})") in rows, row
        assert f'action_pressed("{row.action}"' in dialogs, f"{row.action} is not handled"


def test_the_docs_page_lists_every_shortcut() -> None:
    page = (ROOT / "docs" / "guide" / "mouse-and-keys.md").read_text(encoding="utf-8")
    missing = [
        chord_text(chord)
        for row in SHORTCUTS
        for chord in row.chords
        if f"`{chord_text(chord)}`" not in page
    ]
    assert missing == [], "add these keys to the Keys table of the guide"


# -- units on every number field ----------------------------------------------------------------

_NUMERIC_WIDGETS = {
    "drag_float",
    "drag_float2",
    "drag_float3",
    "drag_float4",
    "drag_float_range2",
    "drag_int",
    "drag_int2",
    "slider_float",
    "slider_float2",
    "slider_int",
    "slider_angle",
    "input_float",
    "input_float2",
    "input_float4",
    "input_int",
    "input_double",
}


def test_every_field_has_a_unit_in_its_tooltip() -> None:
    for key, info in FIELDS.items():
        assert info.unit in UNITS, key
        assert f"({info.unit})" in tooltip(key), key
    assert FIELDS["kernel.bandwidth"].unit == "per noise unit"
    assert FIELDS["regions.frequency"].unit == "cycles per noise unit"
    assert FIELDS["regions.orientation"].unit == "degrees"
    assert FIELDS["view.window"].unit == "noise units"
    assert FIELDS["kernel.truncation"].unit == DIMENSIONLESS


def _key_ok(node: ast.expr) -> bool:
    """A literal key of FIELDS, or an f-string whose fixed start begins some key of it."""
    if isinstance(node, ast.Constant):
        return node.value in FIELDS
    if isinstance(node, ast.JoinedStr) and isinstance(node.values[0], ast.Constant):
        prefix = str(node.values[0].value)
        return any(key.startswith(prefix) for key in FIELDS)
    return False


def test_every_numeric_widget_goes_through_number_with_a_known_key() -> None:
    """Walk every widget call of the GUI: a numeric imgui widget (or the seed's decimal text
    field) is never called directly, only handed to ``widgets.number`` with a FIELDS key."""
    direct, bad_keys, wrapped = [], [], 0
    for path in sorted(GUI.rglob("*.py")):
        for node, name in _calls(path):
            leaf = name.split(".")[-1]
            decimal = leaf == "input_text" and "chars_decimal" in ast.unparse(node)
            if name.startswith("imgui.") and (leaf in _NUMERIC_WIDGETS or decimal):
                direct.append(f"{path.name}:{node.lineno} {name}")
            if name == "number":
                wrapped += 1
                widget = ast.unparse(node.args[1]).split(".")[-1]
                assert widget in _NUMERIC_WIDGETS | {"input_text"}, widget
                if not _key_ok(node.args[0]):
                    bad_keys.append(f"{path.name}:{node.lineno} {ast.unparse(node.args[0])}")
    assert direct == [], "numeric widgets without a unit tooltip"
    assert bad_keys == []
    assert wrapped >= 12  # kernel 3 + seed + window + z, regions 4, colormap, material 4, dialog
