"""Notebook 10's dashboards: every callback at the ends of every control, and the numbers
they print agree with the study."""

import re

import pytest

from nmpc_teach.dashboards.alternatives import DisturbanceDashboard, EstimatorDashboard
from nmpc_teach.disturbance import filtered_error_ratio
from dashboard_checks import assert_every_extreme_draws


def test_estimator_dashboard_every_extreme():
    assert_every_extreme_draws(EstimatorDashboard(steps=20), ("Newton N=4", "EKF (ours)", "ms per update"))


def test_disturbance_dashboard_every_extreme():
    assert_every_extreme_draws(DisturbanceDashboard(steps=60, start=30), ("theory", "roughness"))


def test_disturbance_dashboard_prints_the_theory_of_its_sliders():
    dash = DisturbanceDashboard(steps=300, start=100)
    text = dash.update(omega=0.5, gain=0.3)
    measured, theory = (float(v) for v in re.findall(r"measured ([0-9.]+), theory ρ_α\(ω\) = ([0-9.]+)", text)[0])
    assert theory == pytest.approx(filtered_error_ratio(0.5, 0.3), abs=1e-3)
    assert measured == pytest.approx(theory, abs=0.05)        # the run agrees with the theory


def test_bad_window_is_named():
    with pytest.raises(ValueError, match="start"):
        DisturbanceDashboard(steps=50, start=60)
