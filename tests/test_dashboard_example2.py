"""The Example 2 dashboard of notebooks 00 and 06: every callback at the ends of every control."""

import pytest

from nmpc_teach.dashboards.example2 import Example2Dashboard
from dashboard_checks import assert_every_extreme_draws


def test_example2_dashboard_every_extreme():
    dash = Example2Dashboard(steps=60, start=30)
    assert_every_extreme_draws(dash, ("RMS", "violation"))


def test_example2_dashboard_rejects_bad_window():
    with pytest.raises(ValueError, match="start"):
        Example2Dashboard(steps=50, start=50)
