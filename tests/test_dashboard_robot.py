"""The robot dashboard of notebook 05: every callback at the ends of every control's range."""

from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.robot import RobotDashboard
from nmpc_teach.studies import _figures


def test_every_callback_at_the_extremes():
    dash = RobotDashboard(steps=60)
    for vals in control_extremes(dash):
        text = dash.update(**vals)
        assert isinstance(text, str) and text
        assert dash.image.value[:4] == b"\x89PNG"
        # labelled axes, no offset, integer counting axes, legends naming every line off the data
        assert _figures.problems(dash.fig) == [], vals


def test_default_callback_runs_the_short_window_only():
    """What keeps the callback short is its window: it simulates ``dash.steps`` samples,
    not a full-length run (speed itself is measured by benchmarks/bench.py, not here)."""
    dash = RobotDashboard()
    assert dash.steps <= 300
    dash.update()
    assert dash.axes[0].lines[0].get_xdata().size == dash.steps


def test_robot_dashboard_text_reports_divergence():
    dash = RobotDashboard(steps=200)
    text = dash.update(Hp=3, Hu=2, log_Q=3.0, log_R=-3.0, observer=False)
    assert "DIVERGED" in text
    assert "DIVERGED" not in dash.update(Hp=16, log_R=2.0)
