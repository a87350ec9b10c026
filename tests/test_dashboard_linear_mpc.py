"""Notebook 07's dashboard: every slider callback at the ends of its range, and what it draws."""

import numpy as np
import pytest

from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.linear_mpc import LinearMPCDashboard, WINDOW, run_window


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


def test_the_callback_redraws(dash):
    dash.update(y_op=0.5, amplitude=1.0)
    first = dash.image.value
    dash.update(y_op=-0.3, amplitude=1.0)
    assert dash.image.value != first
    lines = dash.axes[0].get_lines()
    assert len(lines) >= 3


def test_run_window_both_controllers_start_from_the_same_equilibrium():
    run = run_window(y_op=0.0, amplitude=1.0, k0=30, Hp=3, Hu=2, bounds=True)
    a, b = run["nmpc"], run["linear"]
    assert a.y.size == b.y.size == WINDOW
    np.testing.assert_allclose(a.x[0], b.x[0])
    np.testing.assert_allclose(a.y[0], a.r[0], atol=1e-9)
    # the NMPC keeps the output bound on the model plant; both report a time per step
    assert a.violation(None, 0.5, "y", start=1) <= 1e-6
    assert run["ms"]["nmpc"] > 0 and run["ms"]["linear"] > 0


def test_hu_is_clipped_to_hp():
    run = run_window(Hp=2, Hu=3, steps=3)
    assert run["settings"].Hu == 2
