"""AppState edits: apply_edit with undo, region operations, enable/disable (no window)."""

from __future__ import annotations

from pathlib import Path

import pytest

from designer.gui import state as st
from designer.gui.canvas import Sector
from designer.spec import MAX_REGIONS, NoiseSpec, SpecError, load_spec, replace

DEFAULT = Path(__file__).resolve().parents[2] / "presets" / "default.json"


@pytest.fixture
def app() -> st.AppState:
    return st.AppState.new(load_spec(DEFAULT), path=str(DEFAULT))


def two_regions(spec: NoiseSpec) -> NoiseSpec:
    return st.add_region(spec, Sector((5.0, 10.0), (30.0, 60.0)), weight=2.0)


def test_new_state_is_clean(app: st.AppState) -> None:
    assert not app.dirty
    assert app.title == "default.json - Gabor Designer"
    assert app.selection == 0


def test_apply_edit_pushes_history_and_marks_dirty(app: st.AppState) -> None:
    original = app.spec
    assert st.apply_edit(app, replace(app.spec, seed=5), "seed")
    assert app.spec.seed == 5 and app.dirty
    assert app.title.startswith("*")
    assert not st.apply_edit(app, None, "nothing")
    assert not st.apply_edit(app, app.spec, "same")
    assert st.undo(app) and app.spec == original and not app.dirty
    assert not st.undo(app)
    assert st.redo(app) and app.spec.seed == 5
    assert not st.redo(app)


def test_coalesced_edits_undo_at_once(app: st.AppState) -> None:
    original = app.spec
    for seed in range(1, 10):
        st.apply_edit(app, replace(app.spec, seed=seed), "seed", coalesce="seed")
    st.undo(app)
    assert app.spec == original


def test_add_region_normalises_orientation(app: st.AppState) -> None:
    spec = st.add_region(app.spec, Sector((5.0, 10.0), (350.0, 370.0)))
    assert len(spec.regions) == 2
    assert spec.regions[1].orientation == (-10.0, 10.0)
    assert spec.regions[1].frequency == (5.0, 10.0)


def test_add_region_in_solid_gets_elevation(app: st.AppState) -> None:
    solid = replace(app.spec, dimension="solid")
    assert st.add_region(solid, Sector((1.0, 2.0), (0.0, 90.0))).regions[1].elevation == (0, 0)


def test_add_region_refuses_seventeenth(app: st.AppState) -> None:
    spec = app.spec
    for _ in range(MAX_REGIONS - 1):
        spec = st.add_region(spec, Sector((1.0, 2.0), (0.0, 10.0)))
    with pytest.raises(SpecError, match="16 regions"):
        st.add_region(spec, Sector((1.0, 2.0), (0.0, 10.0)))
    with pytest.raises(SpecError, match="16 regions"):
        st.duplicate_region(spec, 0)


def test_duplicate_move_remove(app: st.AppState) -> None:
    spec = two_regions(app.spec)
    spec = st.duplicate_region(spec, 1)
    assert len(spec.regions) == 3 and spec.regions[2] == spec.regions[1]
    moved = st.move_region(spec, 2, -2)
    assert moved.regions[0] == spec.regions[2]
    assert st.move_region(spec, 0, -5) == spec  # clamped: no move
    removed = st.remove_region(spec, 0)
    assert len(removed.regions) == 2


def test_remove_last_region_is_refused(app: st.AppState) -> None:
    with pytest.raises(SpecError, match="last region"):
        st.remove_region(app.spec, 0)


def test_set_region_field_validates(app: st.AppState) -> None:
    spec = st.set_region_field(app.spec, 0, "frequency", [10.0, 20.0])
    assert spec.regions[0].frequency == (10.0, 20.0)
    with pytest.raises(SpecError) as info:
        st.set_region_field(app.spec, 0, "frequency", [30.0, 20.0])
    assert "regions[0].frequency" in str(info.value)
    assert "F_min 30.0 > F_max 20.0" in str(info.value)


def test_set_region_geometry(app: st.AppState) -> None:
    spec = st.set_region_geometry(app.spec, 0, Sector((1.0, 3.0), (-20.0, 20.0)))
    assert spec.regions[0].orientation == (-20.0, 20.0)
    assert spec.regions[0].weight == app.spec.regions[0].weight


def test_disable_and_enable_restores_weight(app: st.AppState) -> None:
    st.apply_edit(app, two_regions(app.spec), "add")
    new = st.set_region_enabled(app, 1, False)
    assert new is not None and new.regions[1].weight == 0.0
    st.apply_edit(app, new, "disable")
    assert not app.region_enabled(1)
    assert st.set_region_enabled(app, 1, False) is None  # already disabled
    again = st.set_region_enabled(app, 1, True)
    assert again is not None and again.regions[1].weight == 2.0


def test_cannot_disable_last_enabled_region(app: st.AppState) -> None:
    with pytest.raises(SpecError, match="last enabled"):
        st.set_region_enabled(app, 0, False)


def test_enable_without_memory_uses_weight_one(app: st.AppState) -> None:
    spec = st.add_region(app.spec, Sector((1.0, 2.0), (0.0, 10.0)), weight=0.0)
    st.apply_edit(app, spec, "add")
    enabled = st.set_region_enabled(app, 1, True)
    assert enabled is not None and enabled.regions[1].weight == 1.0


def test_remaps_keep_disabled_weights_with_their_region(app: st.AppState) -> None:
    spec = two_regions(app.spec)
    spec = st.add_region(spec, Sector((1.0, 2.0), (0.0, 10.0)), weight=3.0)
    st.apply_edit(app, spec, "add")
    app.disabled_weights = {2: 3.0}
    app.selection = 2
    st.remap_after_move(app, 2, 0)
    assert app.disabled_weights == {0: 3.0} and app.selection == 0
    app.disabled_weights = {2: 3.0}
    app.selection = 2
    st.remap_after_remove(app, 1)
    assert app.disabled_weights == {1: 3.0} and app.selection == 1


def test_selection_is_fixed_after_undo(app: st.AppState) -> None:
    st.apply_edit(app, two_regions(app.spec), "add")
    app.selection = 1
    st.undo(app)
    assert app.selection == 0
