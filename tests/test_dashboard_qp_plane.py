"""The ΔU-plane dashboard of notebook 02: every callback at the ends of every control's range."""

import pytest

from figure_checks import figure_problems
from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.qp_plane import QPPlaneDashboard


@pytest.fixture(scope="module")
def plane_dash():
    return QPPlaneDashboard()


def test_plane_dashboard_every_control_extreme(plane_dash):
    for vals in control_extremes(plane_dash):
        text = plane_dash.update(**vals)
        assert "status" in text
        sol = plane_dash.last
        if sol.step.ok and sol.dU_check is not None:
            assert sol.agreement < 1e-6
        # labelled axes, no offset, integer counting axes, legends naming every line off the data
        assert figure_problems(plane_dash.fig, drawn=True) == [], vals


def test_plane_dashboard_infeasible_and_soft(plane_dash):
    text = plane_dash.update(y_min=0.5, soft=False)
    assert "infeasible" in text and "input held" in text
    text = plane_dash.update(y_min=0.5, soft=True)
    assert "optimal" in text and plane_dash.last.step.slack > 0
    plane_dash.update(y_min=-1.0, soft=False)


def test_plane_dashboard_crossed_bounds(plane_dash):
    text = plane_dash.update(y_min=0.5, y_max=0.0)
    assert "no QP" in text and plane_dash.last is None
    plane_dash.update(y_min=-1.0, y_max=1.2)
