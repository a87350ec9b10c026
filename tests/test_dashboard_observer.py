"""The observer dashboard of notebook 03: every callback at the ends of every control's range."""

from dashboard_checks import assert_every_extreme_draws, assert_short_window
from nmpc_teach.dashboards.observer import ObserverDashboard


def test_every_callback_at_the_extremes():
    assert_every_extreme_draws(ObserverDashboard(steps=60))


def test_default_callback_runs_the_short_window_only():
    assert_short_window(ObserverDashboard())
