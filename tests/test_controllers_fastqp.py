"""The fast path (DAQP on explicit matrices) against the cvxpy problem, its oracle."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.controllers import fastqp
from nmpc_teach.controllers.fastqp import FastQP, constraint_violation, daqp_status, solve_daqp
from nmpc_teach.qp import qp_matrices, solve_qp_enumeration

from systems_for_tests import form2_nonlinear_in_xm1, model15, random_linear, robot_like
from textbook_qp import solve_textbook

TOL_DU = 1e-6


def _random_settings(rng):
    Hp = int(rng.integers(1, 13))
    Hu = int(rng.integers(1, min(Hp, 5) + 1))
    kw = dict(Hp=Hp, Hu=Hu, Q=float(rng.uniform(0.5, 20.0)), R=float(rng.uniform(0.01, 2.0)))
    # weights as diagonals now and then
    if rng.random() < 0.3:
        kw["Q"] = rng.uniform(0.5, 5.0, size=Hp)
    if rng.random() < 0.6:
        kw["u_min"] = float(rng.uniform(-3.0, -0.2))
    if rng.random() < 0.6:
        kw["u_max"] = float(rng.uniform(0.2, 3.0))
    if rng.random() < 0.6:
        kw["du_min"] = float(rng.uniform(-1.0, 0.0))
    if rng.random() < 0.6:
        kw["du_max"] = float(rng.uniform(0.0, 1.0))
    if rng.random() < 0.5:
        kw["y_min"] = float(rng.uniform(-3.0, 0.0))
    if rng.random() < 0.5:
        kw["y_max"] = float(rng.uniform(0.0, 3.0))
    if rng.random() < 0.4:
        kw["soft_output"] = True
        kw["soft_penalty"] = float(rng.choice([10.0, 1e3, 1e4]))
    return nt.MPCSettings(**kw)


def _random_model(rng, seed):
    kind = seed % 4
    if kind == 0:
        return random_linear(seed, m=int(rng.integers(1, 5)))
    return (robot_like, form2_nonlinear_in_xm1, model15)[kind - 1]()


def _random_case(seed):
    rng = np.random.default_rng(seed)
    s = _random_settings(rng)
    model = _random_model(rng, seed)
    x = rng.normal(scale=0.7, size=model.m)
    lo = -2.0 if s.u_min is None else s.u_min
    hi = 2.0 if s.u_max is None else s.u_max
    # mostly inside the input range, sometimes outside it (infeasible with a tight Δu bound)
    u_prev = float(rng.uniform(lo, hi)) if rng.random() < 0.85 else float(rng.choice([lo, hi]) * 1.3)
    ref = rng.normal(scale=1.5) + 0.3 * np.cumsum(rng.normal(size=s.Hp))
    return s, model, x, u_prev, ref


#: Oracles: the cvxpy problem (cvxpy's own canonicalisation) solved by
#: * DAQP through cvxpy (an active-set solver, exact at degenerate points): ΔU to 1e-6.
#: * Clarabel (interior point) to tight tolerances: the cost to 1e-8, ΔU only to 1e-4.
#:   Where a constraint is weakly active (zero multiplier) the cost is flat to second
#:   order, so an interior point pins ΔU only to about sqrt(gap): seed 74 here is off by
#:   3.5e-6 at Clarabel's default tolerances and 3.7e-5 at 1e-10 (the exact minimiser,
#:   checked by enumeration, is DAQP's). Its defaults leave ~1e-6 in well-posed cases.
TIGHT = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}
TIGHT_DAQP = {"primal_tol": 1e-10}


def _both(model, s, solver="CLARABEL"):
    opts = TIGHT if solver == "CLARABEL" else TIGHT_DAQP
    return (nt.NMPC(model, s.replace(solver=solver), backend="cvxpy", solver_options=opts),
            nt.NMPC(model, s, backend="daqp"))


CASES = list(range(160))


@pytest.fixture(scope="module")
def random_results():
    out = []
    for seed in CASES:
        s, model, x, u_prev, ref = _random_case(seed)
        slow, fast = _both(model, s)
        slow_as, _ = _both(model, s, "DAQP")
        out.append((seed, s, slow.step(x, u_prev, ref), fast.step(x, u_prev, ref), u_prev,
                    slow_as.step(x, u_prev, ref)))
    return out


def test_random_cases_cover_active_inactive_infeasible_soft(random_results):
    """The random set must actually contain every kind of case it claims to test."""
    n_inf = sum(not a.ok for _, _, a, _, _, _ in random_results)
    n_soft = sum(s.soft_output and s.has_output_bounds and a.ok for _, s, a, _, _, _ in random_results)
    n_soft_active = sum(a.ok and a.slack > 1e-6 for _, _, a, _, _, _ in random_results)
    n_active = n_free = 0
    for _, s, a, _, _, _ in random_results:
        if not a.ok:
            continue
        at_bound = any(v is not None and abs(a.dU - v).min() < 1e-6 for v in (s.du_min, s.du_max))
        n_active += at_bound
        n_free += not at_bound
    assert n_inf >= 5 and n_soft >= 10 and n_soft_active >= 2 and n_active >= 10 and n_free >= 10, \
        (n_inf, n_soft, n_soft_active, n_active, n_free)


def test_fast_path_du_matches_cvxpy_on_random_problems(random_results):
    """Same statuses as cvxpy; ΔU to 1e-6 (active-set oracle), 1e-4 and cost to 1e-8 (IPM)."""
    for seed, s, ipm, b, u_prev, act in random_results:
        for a, tol in ((act, TOL_DU), (ipm, 100 * TOL_DU)):
            assert a.status == b.status, (seed, a.status, b.status)
            assert a.ok == b.ok, seed
            if a.ok:
                np.testing.assert_allclose(b.dU, a.dU, rtol=0, atol=tol, err_msg=f"seed {seed}")
                np.testing.assert_allclose(b.u, a.u, rtol=0, atol=tol)
                np.testing.assert_allclose(b.slack, a.slack, rtol=tol, atol=tol)
            else:
                assert b.du == 0.0 and a.du == 0.0 and b.u == u_prev == a.u
        if b.ok:   # the fast path's cost is never above the interior point's
            assert b.cost <= ipm.cost + 1e-8 * (1 + abs(ipm.cost)), seed
            np.testing.assert_allclose(b.cost, ipm.cost, rtol=1e-8, atol=1e-8)


def test_fast_qp_data_equals_the_explicit_matrices_of_eq_7_and_11():
    """Same cost as qp_matrices; same feasible set as the stacked inequality (11)."""
    rng = np.random.default_rng(7)
    checked = 0
    for seed in range(40):
        s, model, x, u_prev, ref = _random_case(seed)
        pred = nt.predict(model, x, u_prev, s.Hp, s.Hu, s.method)
        ref_d = qp_matrices(s, pred, u_prev, ref)
        d = FastQP(s).qp.data(pred, u_prev, ref)
        assert d.n == ref_d.P.shape[0]
        np.testing.assert_allclose(d.P, ref_d.P, rtol=1e-12, atol=1e-10)
        np.testing.assert_allclose(d.f, ref_d.q, rtol=1e-12, atol=1e-10)
        # the ε ≥ 0 rows of qp_matrices are our simple bounds; compare set membership
        for z in rng.normal(scale=1.5, size=(200, d.n)):
            ours = constraint_violation(z, d.A, d.upper, d.lower, d.z_lower, d.z_upper)
            theirs = float(np.max(ref_d.A @ z - ref_d.b, initial=0.0))
            if min(ours, theirs) < 1e-9 < max(ours, theirs) and abs(ours - theirs) < 1e-6:
                continue   # on a boundary: both within rounding
            assert (ours == 0.0) == (theirs <= 0.0), (seed, z, ours, theirs)
            checked += 1
    assert checked > 1000


@pytest.mark.parametrize("seed", range(12))
def test_solve_daqp_on_qp_matrices_agrees_with_exact_enumeration(seed):
    """Handing qp_matrices straight to DAQP gives the exact (enumerated) minimiser."""
    rng = np.random.default_rng(100 + seed)
    s = nt.MPCSettings(Hp=3, Hu=2, Q=10.0, R=0.5, u_min=-1.0, u_max=1.0, du_min=-0.4,
                       du_max=0.4, y_min=-1.0, y_max=float(rng.uniform(0.2, 1.0)))
    model = random_linear(seed, m=2)
    x = rng.normal(scale=0.4, size=2)
    u_prev = float(rng.uniform(-0.8, 0.8))
    pred = nt.predict(model, x, u_prev, 3, 2)
    d = qp_matrices(s, pred, u_prev, rng.normal(scale=2.0, size=3))
    z_exact, _ = solve_qp_enumeration(d.P, d.q, d.A, d.b)
    z, status = solve_daqp(d.P, d.q, d.A, d.b)
    if z_exact is None:
        assert status == "infeasible" and z is None
    else:
        assert status == "optimal"
        np.testing.assert_allclose(z, z_exact, atol=1e-8)


def test_u_prev_outside_its_range_with_tight_rate_bound_is_infeasible_on_both_paths():
    s = nt.MPCSettings(Hp=4, Hu=2, u_min=-1.0, u_max=1.0, du_min=-0.1, du_max=0.1)
    model = random_linear(3, m=2)
    for backend in ("cvxpy", "daqp"):
        res = nt.NMPC(model, s, backend=backend).step(np.zeros(2), 1.5, np.ones(4))
        assert res.status == "infeasible" and not res.ok
        assert res.u == 1.5 and res.du == 0.0


@pytest.mark.parametrize("soft", [False, True])
def test_unreachable_hard_output_bound_is_infeasible_and_soft_one_is_not(soft):
    """y(k+1) is fixed by x(k) for this model: a bound below it cannot be met at Hp = 2."""
    model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    s = nt.MPCSettings(Hp=2, Hu=1, Q=1.0, R=0.1, du_min=-0.5, du_max=0.5, y_max=0.5,
                       soft_output=soft)
    x = np.array([1.0, 0.5])           # y(k+1) = 1.05 > y_max whatever the input
    res = [nt.NMPC(model, s, backend=b).step(x, 0.0, np.zeros(2)) for b in ("cvxpy", "daqp")]
    if not soft:
        assert [r.status for r in res] == ["infeasible", "infeasible"]
        assert not any(r.ok for r in res)
    else:
        assert [r.status for r in res] == ["optimal", "optimal"]
        np.testing.assert_allclose(res[1].dU, res[0].dU, atol=TOL_DU)
        np.testing.assert_allclose(res[1].slack, res[0].slack, rtol=1e-6)
        assert res[1].slack > 0.5


def test_a_garbage_point_reported_optimal_is_rejected_and_the_input_held(monkeypatch):
    """Raw solvers may return garbage: the fast path checks A z ≤ b itself."""
    s = nt.MPCSettings(Hp=3, Hu=2, u_min=-1.0, u_max=1.0)
    mpc = nt.NMPC(random_linear(1, m=2), s)

    def liar(H, f, A, bu, bl, **kw):
        return np.full(f.size, 50.0), 0.0, 1, {}

    monkeypatch.setattr(fastqp.daqp, "solve", liar)
    res = mpc.step(np.zeros(2), 0.2, np.ones(3))
    assert not res.ok and res.status.startswith("solver_error") and res.u == 0.2


@pytest.mark.parametrize("flag, status", [(1, "optimal"), (-1, "infeasible"), (-3, "unbounded"),
                                          (-4, "user_limit"), (-2, "solver_error: DAQP cycled"),
                                          (-99, "solver_error: DAQP exit flag -99")])
def test_daqp_status_strings_are_cvxpys(flag, status):
    assert daqp_status(flag) == status


def test_solve_daqp_reports_infeasible_for_conflicting_rows():
    z, status = solve_daqp(np.eye(2), np.zeros(2), np.array([[1.0, 0.0], [-1.0, 0.0]]),
                           np.array([-1.0, -1.0]))
    assert z is None and status == "infeasible"


def test_backend_choice_and_default():
    model = random_linear(0, m=2)
    s = nt.MPCSettings(Hp=3, Hu=2)
    assert nt.NMPC(model, s).backend == "daqp"
    slow = nt.NMPC(model, s, backend="cvxpy")
    assert slow.fast is None and slow.problem.is_dpp()
    with pytest.raises(ValueError, match="backend must be one of"):
        nt.NMPC(model, s, backend="quadprog")
    with pytest.raises(ValueError, match="primal_tol"):
        FastQP(s, primal_tol=0.0)


@pytest.mark.parametrize("model_fn, x0, kw", [
    (lambda: random_linear(5, m=3), [0.2, -0.1, 0.3], dict(u_min=-1.0, u_max=1.0, du_max=0.3)),
    (robot_like, [0.3, 0.0, 0.0, 0.0], dict(Hp=3, Hu=2, u_min=-2.0, u_max=2.0, y_max=0.8,
                                            soft_output=True)),
    (model15, [0.1, 0.1], dict(Hp=3, Hu=2, Q=1.0, R=0.1, u_min=-1.5, u_max=1.5)),
])
def test_closed_loops_of_both_backends_agree(model_fn, x0, kw):
    model = model_fn()
    s = nt.MPCSettings(**{"Hp": 8, "Hu": 3, "Q": 5.0, "R": 0.1, **kw})
    ref = np.sin(np.arange(80) / 8.0)
    runs = [nt.simulate(model, nt.NMPC(model, s, backend=b), ref, 60, x0) for b in ("cvxpy", "daqp")]
    assert list(runs[0].status) == list(runs[1].status)
    np.testing.assert_allclose(runs[1].u, runs[0].u, atol=1e-5)


def test_apply_moves_plan_is_the_same_on_both_backends():
    model = random_linear(2, m=2)
    s = nt.MPCSettings(Hp=6, Hu=3, apply_moves=3, du_min=-0.2, du_max=0.2)
    runs = [nt.simulate(model, nt.NMPC(model, s, backend=b), np.ones(30), 12, [0.0, 0.0])
            for b in ("cvxpy", "daqp")]
    assert list(runs[1].status).count("plan") == 8
    np.testing.assert_allclose(runs[1].u, runs[0].u, atol=1e-6)


# -- the predictor's cached Ω of a linear model (issue 7) ------------------------------------
@pytest.mark.parametrize("Hp,Hu", [(1, 1), (3, 2), (30, 10)])
def test_linear_prediction_cache_is_exact_and_follows_in_place_changes(Hp, Hu):
    A = np.array([[1.0, 0.1, 0.0], [-0.05, 0.95, 0.1], [0.0, -0.1, 0.9]])
    model = nt.LinearModel(A.copy(), [0.0, 0.0, 0.1], [1.0, 0.0, 0.0])
    T = nt.input_map(Hp, Hu)

    def reference(x, u):
        S, Om, Ps = np.zeros((3, Hu)), [], []
        for j in range(Hp):
            S = model.A @ S + np.outer(model.B, T[j])
            x = model.A @ x + model.B * u
            Om.append(S), Ps.append(x)
        return np.concatenate(Ps), np.vstack(Om)

    rng = np.random.default_rng(2)
    for change in range(3):
        for _ in range(3):
            x, u = rng.normal(size=3), float(rng.normal())
            pred = nt.predict(model, x, u, Hp, Hu)
            Psi, Om = reference(x, u)
            np.testing.assert_allclose(pred.Psi, Psi, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(pred.Omega, Om, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(pred.COmega, Om.reshape(Hp, 3, Hu)[:, 0, :], atol=1e-12)
            with pytest.raises(ValueError):
                pred.Omega[0, 0] = 1.0                 # the cached Ω is shared: read-only
        model.A[1, 0] -= 0.05                          # in place: the cache must notice
        model.B[2] += 0.02


@pytest.mark.parametrize("seed", range(0, 160, 3))
def test_the_package_cvxpy_problem_is_the_textbook_one(seed):
    """The cvxpy problem NMPC builds from ``qp.range_rows`` (any nu, ny) against the SISO problem
    written by hand bound by bound (tests/textbook_qp.py), both solved by DAQP through cvxpy:
    the same status and ΔU to 1e-6 on the random cases (hard, soft, active, infeasible)."""
    s, model, x, u_prev, ref = _random_case(seed)
    mpc = nt.NMPC(model, s.replace(solver="DAQP"), backend="cvxpy", solver_options=TIGHT_DAQP)
    pred = mpc.predict(x, u_prev)
    dU, _, status = mpc.solve(pred, u_prev, ref)
    want_status, want = solve_textbook(s, pred, u_prev, ref, solver="DAQP", **TIGHT_DAQP)
    assert status == want_status
    if want_status == "optimal":
        np.testing.assert_allclose(dU, want, atol=TOL_DU)
