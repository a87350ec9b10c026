"""The predictor dashboard of notebook 01: every callback at the ends of every control's range."""

import pytest

from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.predictor import PredictorDashboard
from nmpc_teach.studies import _figures


@pytest.fixture(scope="module")
def pred_dash():
    return PredictorDashboard()


def test_predictor_dashboard_every_control_extreme(pred_dash):
    for vals in control_extremes(pred_dash):
        text = pred_dash.update(**vals)
        assert "exact up to" in text
        assert pred_dash.image.value[:4] == b"\x89PNG"
        # labelled axes, no offset, integer counting axes, legends naming every line off the data
        assert _figures.problems(pred_dash.fig) == [], vals


@pytest.mark.parametrize("system, exact", [("linear (double integrator)", 8),
                                           ("form (2), nonlinear in x_{m-1}", 2),
                                           ("form (2), nonlinear in x_1", 3),
                                           ("model (15) of Example 2", 1)])
def test_predictor_dashboard_reports_the_exact_horizon(pred_dash, system, exact):
    text = pred_dash.update(system=system, Hp=8, Hu=3, scale=1.0, method="paper")
    assert f"exact up to j={exact} " in text


def test_predictor_dashboard_clips_hu(pred_dash):
    text = pred_dash.update(Hp=2, Hu=9)
    assert "Hu=9 clipped to Hp=2" in text
