"""The Kernel panel: kernel, seed, dimension, name, description, view fields and the Output
box (Gabor noise or a phasor profile)."""

from __future__ import annotations

import random
from functools import partial

from designer.gui.output import MODES, PROFILES, output_note, with_output
from designer.gui.session import Session
from designer.gui.state import Edit
from designer.gui.widgets import end_gesture, field_edit, number, show_field_errors
from designer.spec import UINT32_MAX, NoiseSpec, replace, spec_to_dict


def _with_seed(spec: NoiseSpec, text: str) -> NoiseSpec:
    """``spec`` with the seed typed as ``text`` (validated by the spec)."""
    try:
        value: object = int(text.strip())
    except ValueError:
        value = text
    return replace(spec, seed=value)


def gui_kernel(session: Session) -> Edit | None:
    """Kernel and spec fields: bandwidth, truncation, impulses, seed, dimension, name, text."""
    from imgui_bundle import imgui

    state = session.state
    spec = state.spec
    edit: Edit | None = None
    kernel = spec_to_dict(spec)["kernel"]
    for key, label, speed in (
        ("bandwidth", "bandwidth a", 0.05),
        ("truncation", "truncation t", 0.002),
        ("impulses_per_kernel", "impulses / kernel", 0.5),
    ):
        changed, value = number(
            f"kernel.{key}", imgui.drag_float, label, float(kernel[key]), speed, 0, 0, "%.4g"
        )
        active = imgui.is_item_active()
        if changed:
            new_kernel = dict(kernel, **{key: value})
            edit = (
                field_edit(
                    session,
                    f"kernel.{key}",
                    partial(replace, state.spec, kernel=new_kernel),
                    key,
                    active,
                )
                or edit
            )
        end_gesture(session)
    # A text field: seeds go up to 2**32 - 1, past imgui's int widgets.
    imgui.set_next_item_width(imgui.calc_item_width() - 90)
    entered, seed_text = number(
        "seed",
        imgui.input_text,
        "seed",
        session.seed_text if session.seed_text is not None else str(spec.seed),
        imgui.InputTextFlags_.chars_decimal | imgui.InputTextFlags_.enter_returns_true,
    )
    session.probes.widget_ids["seed"] = imgui.get_item_id()
    if imgui.is_item_active():
        session.seed_text = seed_text
    if entered or imgui.is_item_deactivated():
        session.seed_text = None
        edit = (
            field_edit(session, "seed", partial(_with_seed, state.spec, seed_text), "seed", False)
            or edit
        )
    imgui.same_line()
    if imgui.button("Randomise"):
        edit = Edit(replace(spec, seed=random.randint(0, UINT32_MAX)), "randomise seed")
    dims = ["2d", "solid", "surface"]
    changed, which = imgui.combo("dimension", dims.index(spec.dimension), dims)
    if changed:
        edit = (
            field_edit(
                session,
                "dimension",
                lambda: replace(state.spec, dimension=dims[which]),
                "dimension",
                False,
            )
            or edit
        )
    changed, name = imgui.input_text("name", spec.name)
    if changed:
        edit = (
            field_edit(session, "name", lambda: replace(state.spec, name=name), "name", True)
            or edit
        )
    end_gesture(session)
    changed, text = imgui.input_text_multiline(
        "description", spec.description, imgui.ImVec2(-1, 50)
    )
    if changed:
        edit = (
            field_edit(
                session,
                "description",
                lambda: replace(state.spec, description=text),
                "description",
                True,
            )
            or edit
        )
    end_gesture(session)
    view = spec_to_dict(spec)["view"]
    changed, window = number(
        "view.window", imgui.input_float4, "view window", [float(v) for v in view["window"]]
    )
    if changed:
        edit = (
            field_edit(
                session,
                "view",
                lambda: replace(state.spec, view=dict(view, window=list(window))),
                "view window",
                False,
            )
            or edit
        )
    if spec.dimension != "2d":
        changed, z = number("view.z", imgui.drag_float, "view z", float(view["z"]), 0.01)
        active = imgui.is_item_active()
        if changed:
            edit = (
                field_edit(
                    session,
                    "view",
                    lambda: replace(state.spec, view=dict(view, z=z)),
                    "view z",
                    active,
                )
                or edit
            )
        end_gesture(session)
    edit = _output_box(session) or edit
    for prefix in ("kernel", "seed", "dimension", "name", "description", "view", "output"):
        show_field_errors(state, prefix)
    return edit


def _output_box(session: Session) -> Edit | None:
    """Output: mode combo (gabor / phasor), profile combo (phasor only), a one-line note."""
    from imgui_bundle import imgui

    state = session.state
    output = state.spec.output
    edit: Edit | None = None
    imgui.separator_text("Output")
    changed, mode_index = imgui.combo("output mode", MODES.index(output.mode), list(MODES))
    if changed:
        mode = MODES[mode_index]
        edit = field_edit(
            session, "output", lambda: with_output(state.spec, mode=mode), f"output {mode}", False
        )
    imgui.begin_disabled(not output.phasor)
    changed, profile_index = imgui.combo("profile", PROFILES.index(output.profile), list(PROFILES))
    imgui.end_disabled()
    if changed:
        profile = PROFILES[profile_index]
        edit = (
            field_edit(
                session,
                "output",
                lambda: with_output(state.spec, profile=profile),
                f"profile {profile}",
                False,
            )
            or edit
        )
    imgui.text_disabled(output_note(state.spec))
    return edit
