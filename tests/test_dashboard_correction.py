"""The correction dashboard of notebook 04: every callback at the ends of every control."""

import re

import pytest

from nmpc_teach.dashboards.correction import CorrectionDashboard
from dashboard_checks import assert_every_extreme_draws


def test_correction_dashboard_every_extreme():
    dash = CorrectionDashboard(steps=60)
    assert_every_extreme_draws(dash, ("RMS",))


def test_correction_dashboard_recovers_truth_at_defaults():
    dash = CorrectionDashboard(steps=80)
    text = dash.update()
    # the estimation errors over the last 30 steps are at round-off level (Hh = 2)
    ef, eg = (float(v) for v in re.findall(r"error\| = ([0-9.e+-]+)", text))
    assert ef < 1e-8 and eg < 1e-8


def test_unknown_control_raises():
    with pytest.raises(ValueError, match="unknown"):
        CorrectionDashboard(steps=40).update(nope=1)


def test_the_uncorrected_run_does_not_depend_on_the_correction_controls():
    """What lets the dashboard run the uncorrected loop once per (Δf₂, Δg₂): without the
    correction the nominal model is used throughout, whatever Hh, the switch-on step or
    bias-only."""
    import numpy as np

    from nmpc_teach.studies.correction import known_mismatch_run
    base = known_mismatch_run(0.2, -0.4, 1, 0, False, 50, False).result
    for Hh, start, bias_only in ((10, 25, True), (3, 5, False)):
        other = known_mismatch_run(0.2, -0.4, Hh, start, bias_only, 50, False).result
        assert np.array_equal(other.y, base.y) and np.array_equal(other.u, base.u)
