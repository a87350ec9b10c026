"""The QP: the cvxpy problem against the paper's explicit matrices (7) and (11)."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.qp import (qp_cost, qp_matrices, range_matrices, solve_qp_enumeration,
                           stacked_constraints)
from systems_for_tests import form2_nonlinear_in_xm1, model15, random_linear


def _settings(Hp=4, Hu=2, **kw):
    base = dict(Q=1.0, R=0.1, u_min=-0.6, u_max=0.8, du_min=-0.3, du_max=0.25, y_min=-0.5, y_max=0.4)
    base.update(kw)
    return nt.MPCSettings(Hp=Hp, Hu=Hu, **base)


def _solve_cvxpy(mpc, pred, u_prev, ref):
    """Solve the controller's own cvxpy Problem directly (the readable definition)."""
    p = mpc.params
    p["CPsi"].value, p["COmega"].value = pred.CPsi, pred.COmega
    p["u_prev"].value, p["ref"].value = u_prev, ref
    mpc.problem.solve(solver="CLARABEL", enforce_dpp=True)
    return mpc.problem.status, mpc.dU.value, (None if mpc.eps is None else mpc.eps.value)


def _direct_feasible(s, pred, u_prev, dU, tol=0.0):
    """The range constraints evaluated from their definitions, not from (11)."""
    U = u_prev + np.cumsum(dU)
    Y = pred.outputs(dU)
    ok = True
    for v, lo, hi in ((U, s.u_min, s.u_max), (dU, s.du_min, s.du_max), (Y, s.y_min, s.y_max)):
        if lo is not None:
            ok &= bool(np.all(v >= lo - tol))
        if hi is not None:
            ok &= bool(np.all(v <= hi + tol))
    return ok


def test_range_matrices_have_the_paper_shapes_and_meaning():
    s = _settings(Hp=3, Hu=2)
    M = range_matrices(s)
    assert M.E.shape == (2 * s.Hu, s.Hu + 1)
    assert M.F.shape == (2 * s.Hu, s.Hu + 1)
    assert M.G.shape == (2 * s.Hp, s.Hp + 1)
    # rows 2i and 2i+1 bound element i from below and above
    dU = np.array([0.1, -0.29])
    assert np.all(M.E @ np.append(dU, 1.0) <= 0)
    assert np.any(M.E @ np.append([0.26, 0.0], 1.0) > 0)
    # one-sided bounds have rows for that side only
    assert range_matrices(_settings(y_min=None)).G.shape == (4, 5)


@pytest.mark.parametrize("seed", range(5))
def test_stacked_inequality_11_describes_the_same_set_as_the_cvxpy_constraints(seed):
    rng = np.random.default_rng(seed)
    model = random_linear(seed)
    s = _settings(Hp=5, Hu=3, y_min=-1.0, y_max=1.2)
    mpc = nt.NMPC(model, s)
    x, u_prev = rng.normal(size=3) * 0.1, 0.1
    pred = nt.predict(model, x, u_prev, s.Hp, s.Hu)
    A, b = stacked_constraints(s, pred, u_prev)
    p = mpc.params
    p["CPsi"].value, p["COmega"].value, p["u_prev"].value = pred.CPsi, pred.COmega, u_prev
    inside = outside = 0
    for _ in range(400):
        dU = rng.uniform(-0.4, 0.4, size=s.Hu)
        margin = np.max(A @ dU - b)
        if abs(margin) < 1e-9:
            continue
        mpc.dU.value = dU
        cvx_ok = all(c.violation().max() <= 1e-12 for c in mpc.problem.constraints)
        assert cvx_ok == (margin < 0) == _direct_feasible(s, pred, u_prev, dU)
        inside += cvx_ok
        outside += not cvx_ok
    assert inside > 5 and outside > 5


CASES = [(random_linear, 4, 2), (random_linear, 6, 3), (model15, 3, 2), (form2_nonlinear_in_xm1, 5, 2)]


@pytest.mark.parametrize("make, Hp, Hu", CASES)
@pytest.mark.parametrize("seed", range(6))
def test_cvxpy_qp_agrees_with_enumeration_of_the_explicit_matrices(make, Hp, Hu, seed):
    rng = np.random.default_rng(100 + seed)
    model = make(seed) if make is random_linear else make()
    s = _settings(Hp=Hp, Hu=Hu, Q=rng.uniform(0.5, 3.0, Hp), R=rng.uniform(0.01, 0.5))
    mpc = nt.NMPC(model, s)
    x = rng.normal(size=model.m) * 0.2
    u_prev = rng.uniform(-0.3, 0.3)
    ref = rng.uniform(-1.0, 1.0, size=Hp)
    pred = nt.predict(model, x, u_prev, Hp, Hu)
    data = qp_matrices(s, pred, u_prev, ref)
    z, active = solve_qp_enumeration(data.P, data.q, data.A, data.b)
    status, dU, _ = _solve_cvxpy(mpc, pred, u_prev, ref)
    if z is None:
        assert status == "infeasible"
        return
    assert status == "optimal"
    np.testing.assert_allclose(dU, z, atol=1e-6)
    # the cost value equals V(k) of eq. (7) computed from its definition
    Y = pred.outputs(z)
    V = (Y - ref) @ s.Qm @ (Y - ref) + z @ s.Rm @ z
    assert qp_cost(data, z) == pytest.approx(V, rel=1e-9)
    assert mpc.problem.value == pytest.approx(V, rel=1e-6, abs=1e-8)


def test_enumeration_cases_include_active_constraints():
    """Guard that the agreement test above really exercises active constraints."""
    n_active = 0
    for make, Hp, Hu in CASES:
        for seed in range(6):
            rng = np.random.default_rng(100 + seed)
            model = make(seed) if make is random_linear else make()
            s = _settings(Hp=Hp, Hu=Hu, Q=rng.uniform(0.5, 3.0, Hp), R=rng.uniform(0.01, 0.5))
            x, u_prev = rng.normal(size=model.m) * 0.2, rng.uniform(-0.3, 0.3)
            ref = rng.uniform(-1.0, 1.0, size=Hp)
            data = qp_matrices(s, nt.predict(model, x, u_prev, Hp, Hu), u_prev, ref)
            z, active = solve_qp_enumeration(data.P, data.q, data.A, data.b)
            n_active += z is not None and len(active) > 0
    assert n_active >= 8


@pytest.mark.parametrize("seed", range(6))
def test_soft_output_qp_agrees_with_explicit_soft_matrices(seed):
    rng = np.random.default_rng(seed)
    model = model15()
    s = _settings(Hp=3, Hu=2, soft_output=True, soft_penalty=50.0, soft_quadratic=1.0,
                  y_min=-0.1, y_max=0.1)
    mpc = nt.NMPC(model, s)
    x, u_prev = rng.normal(size=2) * 0.5, 0.0
    ref = rng.uniform(-1.0, 1.0, size=3)
    pred = nt.predict(model, x, u_prev, 3, 2)
    data = qp_matrices(s, pred, u_prev, ref)
    z, _ = solve_qp_enumeration(data.P, data.q, data.A, data.b)
    status, dU, eps = _solve_cvxpy(mpc, pred, u_prev, ref)
    assert status == "optimal" and z is not None
    np.testing.assert_allclose(dU, z[:2], atol=1e-6)
    np.testing.assert_allclose(eps, z[2:], atol=1e-6)


def test_soft_penalty_is_exact_when_the_hard_problem_is_feasible():
    model = random_linear(3)
    hard = _settings(Hp=6, Hu=3, y_min=-0.2, y_max=0.2)
    soft = hard.replace(soft_output=True, soft_penalty=1e4)
    x, u_prev, ref = np.array([0.1, 0.0, -0.1]), 0.0, np.full(6, 1.0)
    rh = nt.NMPC(model, hard).step(x, u_prev, ref)
    rs = nt.NMPC(model, soft).step(x, u_prev, ref)
    assert rh.status == rs.status == "optimal"
    assert np.max(np.abs(rh.y_pred)) > 0.2 - 1e-6  # the output bound is active
    np.testing.assert_allclose(rs.dU, rh.dU, atol=1e-6)
    assert rs.slack < 1e-7


def test_enumeration_reports_infeasible_as_none():
    z, _ = solve_qp_enumeration(np.eye(1) * 2, np.zeros(1), np.array([[1.0], [-1.0]]), np.array([-1.0, -1.0]))
    assert z is None


# -- the one formulation: V(k) and the constraint set every path takes ----------------------
@pytest.mark.parametrize("soft", [False, True])
def test_objective_is_v_of_eq_7_on_numbers_and_on_symbols(soft):
    """objective() against the explicit QP (½z'Pz + q'z + const) and against a sum written
    term by term; the same function on CasADi symbols gives the same number."""
    import casadi as ca
    s = _settings(Hp=4, Hu=2, Q=[1.0, 2.0, 3.0, 4.0], R=[[0.2, 0.05], [0.05, 0.1]], soft_output=soft)
    model = model15()
    rng = np.random.default_rng(7)
    x, u_prev, ref = rng.uniform(-0.5, 0.5, 2), 0.1, rng.uniform(-0.5, 0.5, 4)
    pred = nt.predict(model, x, u_prev, s.Hp, s.Hu)
    dU = rng.uniform(-0.2, 0.2, 2)
    eps = rng.uniform(0, 0.1, 4) if soft else np.zeros(0)
    y = pred.outputs(dU)
    V = nt.qp.objective(s, y, ref, dU, eps)
    by_hand = sum((y[i] - ref[i]) * s.Qm[i, j] * (y[j] - ref[j]) for i in range(4) for j in range(4)) \
        + sum(dU[i] * s.Rm[i, j] * dU[j] for i in range(2) for j in range(2)) \
        + (s.soft_penalty * eps.sum() + s.soft_quadratic * (eps ** 2).sum() if soft else 0.0)
    np.testing.assert_allclose(V, by_hand, rtol=1e-12)
    np.testing.assert_allclose(V, qp_cost(qp_matrices(s, pred, u_prev, ref), np.r_[dU, eps]), rtol=1e-10)
    ys, rs, ds = ca.SX.sym("y", 4), ca.SX.sym("r", 4), ca.SX.sym("d", 2)
    es = ca.SX.sym("e", 4) if soft else None
    f = ca.Function("V", [ys, rs, ds] + ([es] if soft else []), [nt.qp.objective(s, ys, rs, ds, es)])
    np.testing.assert_allclose(float(f(y, ref, dU, *([eps] if soft else []))), V, rtol=1e-12)


def test_every_controller_reports_the_one_cost():
    """NMPC (both backends) and FullNMPC report objective() at their own solution."""
    from nmpc_teach.controllers import FullNMPC
    model, s = model15(), _settings(Hp=3, Hu=2, soft_output=True)
    x, u_prev, ref = np.array([0.3, -0.2]), 0.05, np.array([0.3, 0.5, 0.2])
    for ctrl in (nt.NMPC(model, s), nt.NMPC(model, s, backend="cvxpy"), FullNMPC(model, s)):
        res = ctrl.step(x, u_prev, ref)
        assert res.ok
        # the soft slack of the solution, recomputed from its own predicted outputs
        eps = np.maximum.reduce([np.zeros(3), s.y_min - res.y_pred, res.y_pred - s.y_max])
        np.testing.assert_allclose(res.cost, nt.qp.objective(s, res.y_pred, ref, res.dU, eps),
                                   rtol=1e-6, atol=1e-9)


def test_the_constraint_set_is_read_from_one_place():
    """range_rows: a missing side is ±inf; (11) and the DAQP rows are the same set."""
    s = _settings(Hp=3, Hu=2, u_min=None, du_max=None)
    rows = nt.qp.range_rows(s)
    assert np.all(rows.u_lo == -np.inf) and np.all(rows.u_hi == 0.8) and np.all(rows.du_hi == np.inf)
    pred = nt.predict(model15(), [0.2, 0.1], 0.1, 3, 2)
    A, b = stacked_constraints(s, pred, 0.1)
    d = nt.qp.DenseQP(s).data(pred, 0.1, np.zeros(3))
    rng = np.random.default_rng(0)
    for dU in rng.uniform(-0.5, 0.5, (200, 2)):
        in_11 = bool(np.all(A @ dU <= b + 1e-12))
        w = np.r_[dU, d.A @ dU]
        in_daqp = bool(np.all(w <= d.bupper + 1e-12) and np.all(w >= d.blower - 1e-12))
        assert in_11 == in_daqp == _direct_feasible(s, pred, 0.1, dU, tol=1e-12)


@pytest.mark.parametrize("nu, ny", [(1, 1), (2, 2), (2, 1)])
def test_constraint_rows_say_what_each_row_of_11_bounds(nu, ny):
    """Row r of (11) is ``side·(v − bound) ≤ 0`` for the signal, step and channel that
    ``qp.constraint_rows`` names: checked at random plans against the signals themselves."""
    from nmpc_teach.qp import constraint_rows
    rng = np.random.default_rng(nu + 3 * ny)
    model = nt.LinearModel(0.4 * rng.normal(size=(3, 3)), rng.normal(size=(3, nu)).squeeze(),
                           rng.normal(size=(ny, 3)).squeeze())
    s = nt.MPCSettings(Hp=4, Hu=2, nu=nu, ny=ny, u_min=-0.6, u_max=0.8, du_max=0.25, y_min=-0.5,
                       y_max=0.4 if ny == 1 else [0.4, np.inf])
    u_prev = 0.1 if nu == 1 else np.array([0.1, -0.2])
    pred = nt.predict(model, rng.normal(size=3), u_prev, s.Hp, s.Hu)
    A, b = stacked_constraints(s, pred, u_prev)
    rows = constraint_rows(s)
    assert len(rows) == A.shape[0]
    assert [r.signal for r in rows] == sorted((r.signal for r in rows), key=["u", "y", "du"].index)
    for _ in range(5):
        dU = rng.uniform(-0.5, 0.5, size=nu * s.Hu)
        U = np.tile(u_prev, s.Hu).reshape(s.Hu, nu) + np.cumsum(dU.reshape(s.Hu, nu), axis=0)
        signals = {"u": U, "du": dU.reshape(s.Hu, nu), "y": pred.outputs(dU).reshape(s.Hp, ny)}
        for r, a_row, b_r in zip(rows, A, b):
            v = signals[r.signal][r.step - (r.signal == "y"), r.channel]
            side = 1.0 if r.side == "upper" else -1.0
            assert a_row @ dU - b_r == pytest.approx(side * (v - r.bound), abs=1e-12)
