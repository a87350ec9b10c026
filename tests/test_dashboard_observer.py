"""The observer dashboard of notebook 03: every callback at the ends of every control's range."""

from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.observer import ObserverDashboard
from nmpc_teach.studies import _figures


def test_every_callback_at_the_extremes():
    dash = ObserverDashboard(steps=60)
    for vals in control_extremes(dash):
        text = dash.update(**vals)
        assert isinstance(text, str) and text
        assert dash.image.value[:4] == b"\x89PNG"
        # labelled axes, no offset, integer counting axes, legends naming every line off the data
        assert _figures.problems(dash.fig) == [], vals


def test_default_callback_runs_the_short_window_only():
    """What keeps the callback short is its window: it simulates ``dash.steps`` samples,
    not a full-length run (speed itself is measured by benchmarks/bench.py, not here)."""
    dash = ObserverDashboard()
    assert dash.steps <= 300
    dash.update()
    assert dash.axes[0].lines[0].get_xdata().size == dash.steps

