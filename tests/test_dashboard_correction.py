"""The correction dashboard of notebook 04: every callback at the ends of every control."""

import numpy as np
import pytest

from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.correction import CorrectionDashboard, known_mismatch_run


def test_correction_dashboard_every_extreme():
    dash = CorrectionDashboard(steps=60)
    for vals in control_extremes(dash):
        text = dash.update(**vals)
        assert "RMS" in text
        assert dash.image.value[:4] == b"\x89PNG"


def test_correction_dashboard_recovers_truth_at_defaults():
    dash = CorrectionDashboard(steps=80)
    dash.update()
    res, corr = known_mismatch_run(0.1, -0.3, Hh=2, start=20, steps=80)
    np.testing.assert_allclose(corr.delta_f[-1], [0.05, 0.1], atol=1e-8)
    np.testing.assert_allclose(corr.delta_g[-1], [0.0, -0.3], atol=1e-8)


def test_unknown_control_raises():
    with pytest.raises(ValueError, match="unknown"):
        CorrectionDashboard(steps=40).update(nope=1)


def test_known_mismatch_run_takes_a_constant_reference():
    with_, _ = known_mismatch_run(Hh=1, start=20, steps=80, reference=0.3)
    without, _ = known_mismatch_run(Hh=1, start=20, steps=80, reference=0.3, correct=False)
    np.testing.assert_allclose(with_.r, 0.3)
    assert with_.rms_error(21) < 0.5 * without.rms_error(21)
