"""Notebook 08's dashboard: every callback at the ends of every control's range."""

import pytest

from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.full_nmpc import FullNMPCDashboard
from nmpc_teach.studies import _figures


def test_every_callback_at_the_extremes():
    dash = FullNMPCDashboard(steps=25, start=10)
    for vals in control_extremes(dash):
        text = dash.update(**vals)
        assert "RMS error" in text and "exact NMPC" in text
        assert dash.image.value[:4] == b"\x89PNG"
        assert _figures.problems(dash.fig) == []


def test_bad_window_is_refused():
    with pytest.raises(ValueError, match="start"):
        FullNMPCDashboard(steps=10, start=10)
