"""The Compare panel: A/B compare of the design with a snapshot of it (Hold as B).

The logic is :mod:`designer.gui.compare` (pure); this module draws the buttons, what is
shown (A, B or the split), the fidelity of both and what differs from B to A. The lines of
text it drew are kept in ``session.probes.drawn_lines["Compare"]`` for the end-to-end test.
"""

from __future__ import annotations

from designer.gui.actions import SHORTCUT_ACTIONS, release_b
from designer.gui.compare import MODES, field_changes, region_diff
from designer.gui.session import Session
from designer.gui.shortcuts import shortcut_text

PANEL = "Compare"

_MODE_LABELS = {"a": "A", "b": "B", "split": "A | B split"}


def compare_lines(session: Session) -> list[str]:
    """What the panel says about A and B: fidelity of both, then the differences."""
    compare = session.compare
    held = compare.held
    if held is None:
        return [f"nothing held: Hold as B ({shortcut_text('hold_b')}) snapshots the design"]
    spec = session.state.spec
    a_fid, b_fid = session.a.view.fidelity, compare.view.fidelity
    lines = [
        "fidelity (TV distance): A "
        + ("-" if a_fid is None else f"{a_fid:.3f}")
        + " | B "
        + ("-" if b_fid is None else f"{b_fid:.3f}")
    ]
    diff = region_diff(held, spec)
    others = field_changes(held, spec)
    if diff.empty and not others:
        lines.append("A is the same as B")
        return lines
    lines += diff.lines()
    lines += [f"{c.field}: {_value(c.b)} -> {_value(c.a)}" for c in others]
    return lines


def _value(value: object) -> str:
    text = repr(value) if isinstance(value, str) else str(value)
    return text if len(text) <= 60 else text[:57] + "..."


def gui_compare(session: Session) -> None:
    """Hold as B / Release B, show A, B or the split, the fidelity of both, the differences."""
    from imgui_bundle import imgui

    compare = session.compare
    if imgui.button(f"Hold as B ({shortcut_text('hold_b')})"):
        SHORTCUT_ACTIONS["hold_b"](session)
    imgui.same_line()
    imgui.begin_disabled(compare.held is None)
    if imgui.button("Release B"):
        release_b(session)
    for mode in MODES:
        imgui.same_line()
        if imgui.radio_button(_MODE_LABELS[mode], compare.mode == mode):
            compare.mode = mode
    imgui.end_disabled()
    imgui.text_disabled(
        f"{shortcut_text('flip_ab')}: A / B   {shortcut_text('split_ab')}: split   "
        "B is read-only; edits act on A"
    )
    lines = compare_lines(session)
    for line in lines:
        imgui.text_wrapped(line)
    session.probes.drawn_lines[PANEL] = lines
