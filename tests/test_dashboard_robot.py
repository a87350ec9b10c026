"""The robot dashboard of notebook 05: every callback at the ends of every control's range."""

from dashboard_checks import assert_every_extreme_draws, assert_short_window
from nmpc_teach.dashboards.robot import RobotDashboard


def test_every_callback_at_the_extremes():
    assert_every_extreme_draws(RobotDashboard(steps=60))


def test_default_callback_runs_the_short_window_only():
    assert_short_window(RobotDashboard())


def test_robot_dashboard_text_reports_divergence():
    dash = RobotDashboard(steps=200)
    text = dash.update(Hp=3, Hu=2, log_Q=3.0, log_R=-3.0, observer=False)
    assert "DIVERGED" in text
    assert "DIVERGED" not in dash.update(Hp=16, log_R=2.0)
