"""Notebook 07's dashboard: every slider callback at the ends of its range, and what it draws."""

import pytest

from figure_checks import figure_problems
from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.linear_mpc import LinearMPCDashboard
from nmpc_teach.studies.linear_comparison import WINDOW


@pytest.fixture(scope="module")
def dash():
    return LinearMPCDashboard()


def test_every_callback_at_the_ends_of_its_range(dash):
    for vals in control_extremes(dash):
        text = dash.update(**vals)
        assert "NMPC (ours)" in text and "linear MPC" in text and "ms/step" in text
        assert dash.image.value[:4] == b"\x89PNG"
        # the window is short: both runs have WINDOW samples, whatever the sliders
        assert dash.axes[0].lines[1].get_xdata().size == WINDOW
        # labelled axes, no offset, integer counting axes, legends naming every line off the data
        assert figure_problems(dash.fig, drawn=True) == [], vals


def test_the_callback_redraws(dash):
    dash.update(y_op=0.5, amplitude=1.0)
    first = dash.image.value
    dash.update(y_op=-0.3, amplitude=1.0)
    assert dash.image.value != first
    lines = dash.axes[0].get_lines()
    assert len(lines) >= 3
