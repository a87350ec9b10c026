"""Notebook 08's dashboard: every callback at the ends of every control's range."""

import pytest

from nmpc_teach.dashboards.full_nmpc import FullNMPCDashboard
from dashboard_checks import assert_every_extreme_draws


def test_every_callback_at_the_extremes():
    dash = FullNMPCDashboard(steps=25, start=10)
    assert_every_extreme_draws(dash, ("RMS error", "exact NMPC"))


def test_bad_window_is_refused():
    with pytest.raises(ValueError, match="start"):
        FullNMPCDashboard(steps=10, start=10)
