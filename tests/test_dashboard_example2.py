"""The Example 2 dashboard of notebooks 00 and 06: every callback at the ends of every control."""

import pytest

from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.example2 import Example2Dashboard
from nmpc_teach.studies import _figures


def test_example2_dashboard_every_extreme():
    dash = Example2Dashboard(steps=60, start=30)
    for vals in control_extremes(dash):
        text = dash.update(**vals)
        assert "RMS" in text and "violation" in text
        assert dash.image.value[:4] == b"\x89PNG"
        # labelled axes, no offset, integer counting axes, legends naming every line off the data
        assert _figures.problems(dash.fig) == [], vals


def test_example2_dashboard_rejects_bad_window():
    with pytest.raises(ValueError, match="start"):
        Example2Dashboard(steps=50, start=50)
