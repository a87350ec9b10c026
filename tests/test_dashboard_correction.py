"""The correction dashboard of notebook 04: every callback at the ends of every control."""

import re

import pytest

from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.correction import CorrectionDashboard
from nmpc_teach.studies import _figures


def test_correction_dashboard_every_extreme():
    dash = CorrectionDashboard(steps=60)
    for vals in control_extremes(dash):
        text = dash.update(**vals)
        assert "RMS" in text
        assert dash.image.value[:4] == b"\x89PNG"
        # labelled axes, no offset, integer counting axes, legends naming every line off the data
        assert _figures.problems(dash.fig) == [], vals


def test_correction_dashboard_recovers_truth_at_defaults():
    dash = CorrectionDashboard(steps=80)
    text = dash.update()
    # the estimation errors over the last 30 steps are at round-off level (Hh = 2)
    ef, eg = (float(v) for v in re.findall(r"error\| = ([0-9.e+-]+)", text))
    assert ef < 1e-8 and eg < 1e-8


def test_unknown_control_raises():
    with pytest.raises(ValueError, match="unknown"):
        CorrectionDashboard(steps=40).update(nope=1)
