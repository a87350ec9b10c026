"""The full-length button of the dashboards whose sliders run a short window."""

import ipywidgets as widgets
import pytest

from nmpc_teach.dashboards.example2 import Example2Dashboard
from nmpc_teach.dashboards.predictor import PredictorDashboard
from nmpc_teach.dashboards.robot import RobotDashboard


def _buttons(box):
    found = []
    for child in getattr(box, "children", ()):
        if isinstance(child, widgets.Button):
            found.append(child)
        found += _buttons(child)
    return found


@pytest.mark.parametrize("make, full_steps", [
    (lambda: RobotDashboard(steps=100, full_steps=600), 600),
    (lambda: Example2Dashboard(steps=120, start=60, full_steps=400, full_start=200), 400),
])
def test_full_run_runs_the_full_length_then_returns_to_the_window(make, full_steps):
    dash = make()
    window = dash.steps
    short = dash.update()
    long = dash.run_full()
    assert dash.steps == window and not dash.progress          # back to the short window
    assert long != short                                       # the numbers are those of the longer run
    assert dash.update() == short                              # the sliders still work on the window
    (button,) = _buttons(dash.widget())
    assert str(full_steps) in button.description
    button.click()                                             # the button's handler runs without error
    assert not button.disabled and dash.steps == window


def test_dashboard_without_full_run_has_no_button_and_refuses():
    dash = PredictorDashboard()
    assert _buttons(dash.widget()) == []
    with pytest.raises(ValueError, match="no full-length run"):
        dash.run_full()


def test_update_returns_plain_text_and_the_widget_shows_html():
    from nmpc_teach.dashboards import plain_text
    assert plain_text("<b>a</b> &lt; b<br>c<br/>d") == "a < b\nc\nd"
    dash = Example2Dashboard(steps=120, start=60)
    text = dash.update()
    assert "<br>" not in text and "\n" in text
    assert "<br>" in dash.text.value


def _leaves(box):
    for child in getattr(box, "children", ()):
        yield child
        yield from _leaves(child)


def test_the_image_is_shown_at_the_width_it_is_rendered():
    """No rescaling in the browser: the Image widget is as wide as its PNG, in the HTML too."""
    from ipywidgets.embed import embed_data

    from nmpc_teach.studies import plots
    dash = PredictorDashboard()
    box = dash.widget()
    px = int.from_bytes(dash.image.value[16:20], "big")         # the PNG header's width
    assert px == plots.pixel_width(dash.fig, dash.dpi) == 900
    assert dash.image.layout.width == f"{px}px"
    state = embed_data(views=[box])["manager_state"]["state"]
    layout_id = dash.image.layout.model_id
    assert state[layout_id]["state"]["width"] == f"{px}px"


def test_controls_are_wide_enough_for_their_labels():
    from nmpc_teach.dashboards import checkbox, dropdown, int_slider, slider
    long = slider(-12.0, -12.0, -2.0, 1.0, "log10 noise std (−12: none)")
    short = int_slider(2, 1, 3, "Hu")
    assert int(long.layout.width[:-2]) > int(short.layout.width[:-2]) >= 200
    assert long.style.description_width == "initial"
    box = checkbox(True, "output bounds −0.1 ≤ y ≤ 0.5")
    assert box.indent is False and box.layout.width == "auto"       # the label is not cut
    menu = dropdown(["form (2), nonlinear in x_{m-1}", "b"], "b", "system")
    assert int(menu.layout.width[:-2]) > 7 * len("form (2), nonlinear in x_{m-1}")
    rows = [w for w in _leaves(Example2Dashboard(steps=60, start=30).widget())
            if isinstance(w, widgets.HBox) and w.layout.flex_flow == "row wrap"]
    assert rows                                                      # rows wrap, never overflow


def test_a_page_without_a_kernel_shows_the_figure_its_numbers_and_the_slider_values():
    """The HTML of a dashboard's output (what the site and nbconvert show): the current
    figure as a PNG, the numbers line under it, and a caption naming every control's value
    as drawn; after a slider moves, the caption follows."""
    import base64
    dash = PredictorDashboard()
    bundle = dash._repr_mimebundle_()
    page = bundle["text/html"]
    assert f'src="data:image/png;base64,{base64.b64encode(dash.image.value).decode()}"' in page
    assert dash.summary and dash.summary in page
    caption = dash.caption()
    assert caption.startswith("Drawn with: ") and caption in page.replace("&#x27;", "'")
    for name, w in dash.controls.items():
        assert w.description in caption, name
    assert "Hp = 6" in caption
    dash.controls["Hp"].value = 4          # the observer redraws, the caption follows
    assert "Hp = 4" in dash.caption() and "Hp = 4" in dash._repr_mimebundle_()["text/html"]
    assert "application/vnd.jupyter.widget-view+json" in bundle and "image/png" in bundle


def test_the_rendered_png_has_the_pixels_of_savefig():
    """One canvas draw per move (render) gives the pictures that savefig gave (it draws twice
    with a layout engine): a twin dashboard rendered by savefig, moved the same way, shows
    the same pixels at every move, for a figure with a constrained layout and one with a
    fixed layout."""
    import io

    import numpy as np
    from PIL import Image

    from nmpc_teach.dashboards.mimo import ValveSplitDashboard
    from nmpc_teach.studies import plots

    def pixels(data):
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))

    for make, moves in ((lambda: ValveSplitDashboard(steps=6), ({}, {"total": 0.8}, {"step": "both +2 cm"}, {})),
                        (PredictorDashboard, ({}, {"Hp": 9}, {"method": "linearized"}, {}))):
        ours, theirs = make(), make()
        theirs.render = lambda d=theirs: plots.png(d.fig, d.dpi)
        for move in moves:
            ours.update(**move)
            theirs.update(**move)
            a, b = pixels(ours.image.value), pixels(theirs.image.value)
            assert a.shape[1] == plots.pixel_width(ours.fig, ours.dpi)
            assert np.array_equal(a, b), move


def test_cached_computes_once_per_setting_and_window():
    calls = []

    def study(a, b=0):
        calls.append((a, b))
        return [a, b]

    dash = PredictorDashboard()
    dash.steps = 10
    first = dash.cached(study, 1, b=2)
    assert dash.cached(study, 1, b=2) is first and calls == [(1, 2)]       # the same setting: no rerun
    dash.cached(study, 1, b=3)
    dash.steps = 20                                                        # another window: its own entry
    dash.cached(study, 1, b=2)
    assert calls == [(1, 2), (1, 3), (1, 2)]
    dash.cache_size = 2                                                    # the least recently used goes
    dash.cached(study, 5)
    assert len(dash._cache) == 2
    dash.steps = 10
    dash.cached(study, 1, b=2)
    assert calls[-1] == (1, 2)


def test_moving_back_redraws_from_the_cache():
    dash = Example2Dashboard(steps=60, start=30)
    first_text = dash.update()
    entries = len(dash._cache)
    moved = dash.update(Hh=4)
    assert moved != first_text and len(dash._cache) == entries + 1      # one new run: the corrected
    assert dash.update(Hh=1) == first_text and len(dash._cache) == entries + 1


def test_control_extremes_yield_each_setting_once():
    from nmpc_teach.dashboards import control_extremes
    from nmpc_teach.dashboards.observer import ObserverDashboard
    dash = ObserverDashboard(steps=20)                 # its noise slider starts at its minimum
    settings = list(control_extremes(dash))
    assert all(a != b for i, a in enumerate(settings) for b in settings[:i])
    assert {**dash.values(), "log_noise": -2.0} in settings and dash.values() in settings
