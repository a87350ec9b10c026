"""Checks every dashboard test module asks of its dashboard (kept in one place)."""

from figure_checks import figure_problems
from nmpc_teach.dashboards import control_extremes


def assert_every_extreme_draws(dash, must_contain=()):
    """Call the slider callback at the ends of every control's range (each distinct setting
    once): each call returns a summary (containing ``must_contain``), renders a PNG, and the
    figure it drew passes :func:`figure_checks.figure_problems` (labelled axes, no offset,
    integer counting axes, legends naming every line off the data), checked on the callback's
    own draw: one draw per setting."""
    for vals in control_extremes(dash):
        text = dash.update(**vals)
        assert isinstance(text, str) and text
        for part in must_contain:
            assert part in text, (part, vals)
        assert dash.image.value[:4] == b"\x89PNG"
        assert figure_problems(dash.fig, drawn=True) == [], vals


def assert_short_window(dash, limit=300):
    """What keeps the callback short is its window: the default redraw simulates
    ``dash.steps`` samples, not a full-length run (speed itself is measured by
    benchmarks/bench.py, not here)."""
    assert dash.steps <= limit
    dash.update()
    assert dash.axes[0].lines[0].get_xdata().size == dash.steps
