"""Notebook 09's tank study: the paper's QP, the exact NMPC and the linear MPC on the quadruple tank."""

import numpy as np
import pytest
import scipy.optimize

import nmpc_teach as nt
from figure_checks import figure_problems
from nmpc_teach.examples import quadruple_tank as qt
from nmpc_teach.studies import mimo
from nmpc_teach.studies.aircraft import PAPER


def _single_shooting(model, s, x, u_prev, ref):
    """An independent solution of the exact NMPC problem: SLSQP over ΔU, the model simulated."""
    nu, Hp, Hu = 2, s.Hp, s.Hu
    p = model.parameters

    def plan(dU):
        d = dU.reshape(Hu, nu)
        return [u_prev + d[:min(j, Hu - 1) + 1].sum(axis=0) for j in range(Hp)]

    def outputs(dU):
        h, ys = x.copy(), []
        for u in plan(dU):
            h = qt.discrete_step(np.maximum(h, 0), u, p)
            ys.append(h[:2])
        return np.array(ys)

    def cost(dU):
        e = outputs(dU) - ref
        return float(np.sum(e ** 2) * 1.0 + 0.1 * np.sum(dU ** 2))

    cons = [{"type": "ineq", "fun": lambda d: np.r_[np.array(plan(d)[:Hu]).ravel(),
                                                   10 - np.array(plan(d)[:Hu]).ravel()]},
            {"type": "ineq", "fun": lambda d: np.r_[outputs(d).ravel() - 0.5, 20 - outputs(d).ravel()]}]
    res = scipy.optimize.minimize(cost, np.zeros(nu * Hu), method="SLSQP", constraints=cons,
                                  options={"ftol": 1e-14, "maxiter": 500})
    assert res.success, res.message
    return res.x


@pytest.mark.parametrize("setting", qt.SETTINGS)
def test_iterated_qp_reaches_the_single_shooting_move(setting):
    model = qt.quadruple_tank_model(setting)
    s = qt.quadruple_tank_settings(Hp=12, Hu=3)
    x0, v0, ref = mimo.tank_scenario(setting)
    want = _single_shooting(model, s, x0, v0, ref)
    res = nt.NMPC(model, s, iterations=30, iteration_tol=1e-12).step(x0, v0, ref)
    np.testing.assert_allclose(np.asarray(res.dU).reshape(-1), want, atol=1e-4)
    one = nt.NMPC(model, s).step(x0, v0, ref)                   # the paper's one QP is not exact
    assert np.abs(np.asarray(one.dU).reshape(-1) - want).max() > 1e-4


def test_full_nmpc_equals_single_shooting_on_the_tank():
    model = qt.quadruple_tank_model("P+")
    s = qt.quadruple_tank_settings(Hp=12, Hu=3)
    x0, v0, ref = mimo.tank_scenario("P+")
    want = _single_shooting(model, s, x0, v0, ref)
    res = mimo.tank_controller(mimo.FULL, model, s).step(x0, v0, ref)
    np.testing.assert_allclose(np.asarray(res.dU).reshape(-1), want, atol=1e-5)


@pytest.mark.parametrize("setting", qt.SETTINGS)
def test_paper_qp_tracks_within_bounds(setting):
    run = mimo.tank_run(PAPER, setting, 60 if setting == "P-" else 120)
    m = mimo.tank_metrics(run)
    assert m["failed steps"] == 0
    assert np.all(run.u >= -1e-7) and np.all(run.u <= qt.V_MAX + 1e-7)
    assert np.all(run.y >= 0.5 - 1e-6) and np.all(run.y <= qt.H_MAX + 1e-6)
    assert m["final |e| (cm)"] < (1e-3 if setting == "P-" else 0.05)
    assert mimo.tank_table([run]).shape[0] == 1


def test_secant_split_is_worse_in_p_plus():
    tan = mimo.tank_metrics(mimo.tank_run(PAPER, "P+", 40))
    sec = mimo.tank_metrics(mimo.tank_run(PAPER, "P+", 40, split="secant"))
    assert sec["IAE h1 (cm·s)"] + sec["IAE h2 (cm·s)"] > 2 * (tan["IAE h1 (cm·s)"] + tan["IAE h2 (cm·s)"])


def test_gamma_sweep_crosses_the_boundary():
    pts = mimo.gamma_sweep((0.8, 1.2), n_steps=10)
    assert pts[0].zero > 0 > pts[1].zero
    assert pts[0].relative_gain < 0 < 1 < pts[1].relative_gain
    t = mimo.gamma_table(pts)
    assert list(t["phase"]) == ["non-minimum", "minimum"]
    assert figure_problems(mimo.gamma_figure(pts, highlight=1)) == []
    lines = mimo.what_you_should_see_sweep(pts)
    assert "True" in lines[0] and "False" not in lines[0]


def test_tank_figure_and_lines():
    runs = mimo.tank_comparison(("P-",), (PAPER,), 8)
    assert figure_problems(mimo.tank_figure(runs)) == []
    lines = mimo.what_you_should_see_tank(mimo.tank_table(runs))
    assert lines[0].startswith("P-: smallest IAE") and all(len(x) <= 100 for x in lines)


def test_first_moves_linear_mpc_is_the_paper_qp_at_a_steady_start():
    t = mimo.first_moves("P+", settings=qt.quadruple_tank_settings(Hp=12, Hu=3))
    u = t[["v1(0) (V)", "v2(0) (V)"]]
    assert (u.loc[mimo.LINEAR] - u.loc[PAPER]).abs().max() < 1e-4   # SLSQP's tolerance
    assert (u.loc[mimo.FULL] - u.loc[PAPER]).abs().max() > 1e-2
    assert set(t["status"]) == {"optimal"}


def test_unknown_controller_named():
    with pytest.raises(ValueError, match="unknown controller"):
        mimo.tank_controller("LQR", qt.quadruple_tank_model(), qt.quadruple_tank_settings())


def test_valve_split_finds_the_zero_crossing_at_a_sum_of_one():
    """Johansson: the linearisation is non-minimum phase exactly when γ1 + γ2 < 1, and then
    the relative gain is negative."""
    for total in (0.7, 0.95, 1.05, 1.3):
        g, p, zero, lam = mimo.valve_split(total)
        assert sum(g) == pytest.approx(total) and (zero > 0) == (total < 1) == (lam < 0)
