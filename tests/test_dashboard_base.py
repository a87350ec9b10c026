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
