"""The observer dashboard of notebook 03: every callback at the ends of every control's range."""

from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.observer import ObserverDashboard, observer_study


def test_every_callback_at_the_extremes():
    dash = ObserverDashboard(steps=60)
    for vals in control_extremes(dash):
        text = dash.update(**vals)
        assert isinstance(text, str) and text
        assert dash.image.value[:4] == b"\x89PNG"


def test_default_callback_runs_the_short_window_only():
    """What keeps the callback short is its window: it simulates ``dash.steps`` samples,
    not a full-length run (speed itself is measured by benchmarks/bench.py, not here)."""
    dash = ObserverDashboard()
    assert dash.steps <= 300
    dash.update()
    assert dash.axes[0].lines[0].get_xdata().size == dash.steps


def test_observer_study_reports_paper_setting_on_robot():
    out = observer_study("robot", iterations=2, steps=100)
    assert out["max_error"].max() < 1e-8 and out["condition"] > 1e5
    noisy = observer_study("robot", iterations=2, noise=1e-6, steps=100)
    assert noisy["max_error"][3] > 1e3 * noisy["max_error"][0]
