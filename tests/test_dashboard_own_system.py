"""Notebook 11's dashboard: every callback at the ends of every control's range, and what it
says at the notebook's default (the paper's QP infeasible, FullNMPC optimal)."""

from nmpc_teach.dashboards.own_system import FirstStepDashboard
from dashboard_checks import assert_every_extreme_draws


def test_every_callback_at_the_extremes():
    assert_every_extreme_draws(FirstStepDashboard(), ("the bound T ≤", "paper's QP", "FullNMPC: optimal"))


def test_the_default_shows_the_infeasible_frozen_qp_beside_the_exact_plan():
    dash = FirstStepDashboard()
    text = dash.update()
    assert "paper's QP: infeasible" in text and "FullNMPC: optimal" in text
    assert "on the model" in " ".join(line.get_label() for line in dash.axes[0].lines)
    assert "no plan (the input is held)" in text and "the bound T ≤ 359.0 K" in text
    relaxed = dash.update(split="tangent", T_max=366.0)
    assert "paper's QP: optimal, V on the model" in relaxed and "366.0" in relaxed
