"""The exact NMPC (CasADi + IPOPT) against independent solutions of the same problem."""

import numpy as np
import pytest
from scipy.optimize import minimize

import nmpc_teach as nt
from nmpc_teach.controllers.full_nmpc import FullNMPC
from nmpc_teach.predictor import simulate_inputs
from systems_for_tests import model15, random_linear, robot_like


def slsqp_first_move(model, settings, x, u_prev, ref, starts=6, seed=0):
    """An independent solution of the NLP: scipy's SLSQP on exact single shooting (the
    model's own numeric step), from several starting points, the best cost kept."""
    s = settings
    Hp, Hu = s.Hp, s.Hu
    C = model.C

    def outputs(dU):
        return simulate_inputs(model, x, u_prev, dU, Hp) @ C

    def cost(dU):
        e = outputs(dU) - ref
        return float(e @ s.Qm @ e + dU @ s.Rm @ dU)

    cons = []
    if s.u_min is not None:
        cons.append({"type": "ineq", "fun": lambda d: u_prev + np.cumsum(d) - s.u_min})
    if s.u_max is not None:
        cons.append({"type": "ineq", "fun": lambda d: s.u_max - u_prev - np.cumsum(d)})
    if s.y_min is not None:
        cons.append({"type": "ineq", "fun": lambda d: outputs(d) - s.y_min})
    if s.y_max is not None:
        cons.append({"type": "ineq", "fun": lambda d: s.y_max - outputs(d)})
    bounds = [(s.du_min, s.du_max)] * Hu
    rng = np.random.default_rng(seed)
    best = None
    for i in range(starts):
        d0 = np.zeros(Hu) if i == 0 else rng.uniform(-0.3, 0.3, Hu)
        res = minimize(cost, d0, method="SLSQP", bounds=bounds, constraints=cons,
                       options={"ftol": 1e-15, "maxiter": 1000})
        feasible = all(np.all(c["fun"](res.x) >= -1e-9) for c in cons)
        if feasible and (best is None or res.fun < best.fun):
            best = res
    return best.x, best.fun


def _random_problem(rng, m, Hp):
    return rng.uniform(-1.0, 1.0, m), float(rng.uniform(-0.3, 0.3)), rng.uniform(-1.0, 1.0, Hp)


CASES = [
    ("model (15), input bounds", model15, dict(Hp=3, Hu=2, Q=1.0, R=0.1, u_min=-0.5, u_max=0.5)),
    ("model (15), unconstrained", model15, dict(Hp=3, Hu=2, Q=1.0, R=0.1)),
    ("model (15), output bounds", model15, dict(Hp=4, Hu=2, Q=1.0, R=0.1, y_min=-0.1, y_max=0.5,
                                                 du_min=-0.8, du_max=0.8)),
    ("robot-like, long horizon", robot_like, dict(Hp=8, Hu=3, Q=1.0, R=0.01, u_min=-0.1, u_max=0.1)),
]


@pytest.mark.parametrize("name, make, kw", CASES, ids=[c[0] for c in CASES])
def test_first_move_equals_an_independent_nlp_solution(name, make, kw):
    model = make()
    s = nt.MPCSettings(**kw)
    mpc = FullNMPC(model, s)
    gn = nt.NMPC(model, s.replace(method="linearized"), iterations=10)
    plain = nt.NMPC(model, s, iterations=10)          # iterations alone: the paper's QP, then Gauss-Newton
    rng = np.random.default_rng(3)
    checked = active = 0
    for _ in range(6):
        x, u_prev, ref = _random_problem(rng, model.m, s.Hp)
        mpc.reset()
        res = mpc.step(x, u_prev, ref)
        if not res.ok:          # a hard output bound the horizon cannot meet: nothing to compare
            continue
        dU, cost = slsqp_first_move(model, s, x, u_prev, ref)
        np.testing.assert_allclose(res.du, dU[0], atol=1e-5)
        assert res.cost <= cost + 1e-8
        y = simulate_inputs(model, x, u_prev, res.dU, s.Hp) @ model.C
        np.testing.assert_allclose(res.y_pred, y, atol=1e-10)     # the prediction is exact
        it = gn.step(x, u_prev, ref)
        np.testing.assert_allclose(it.du, dU[0], atol=1e-5)       # Gauss-Newton SQP converges there
        np.testing.assert_allclose(plain.step(x, u_prev, ref).du, dU[0], atol=1e-5)
        U = u_prev + np.cumsum(res.dU)
        for lo, hi, v in ((s.u_min, s.u_max, U), (s.y_min, s.y_max, y)):
            if lo is not None:
                assert np.all(v >= lo - 1e-9)
                active += bool(np.any(np.abs(v - lo) < 1e-6))
            if hi is not None:
                assert np.all(v <= hi + 1e-9)
                active += bool(np.any(np.abs(v - hi) < 1e-6))
        checked += 1
    assert checked >= 3
    if any(k in kw for k in ("u_min", "y_min")):
        assert active >= 1, "the bounded cases must meet an active bound at least once"


@pytest.mark.parametrize("seed", range(4))
def test_equals_the_qp_on_a_linear_model_with_active_bounds(seed):
    model = random_linear(seed)
    s = nt.MPCSettings(Hp=8, Hu=3, Q=1.0, R=0.1, u_min=-0.2, u_max=0.2, du_min=-0.1, du_max=0.1)
    full, qp = FullNMPC(model, s), nt.NMPC(model, s)
    rng = np.random.default_rng(seed)
    x, ref = rng.normal(size=model.m), 2.0 * np.ones(s.Hp)
    a, b = full.step(x, 0.0, ref), qp.step(x, 0.0, ref)
    np.testing.assert_allclose(a.dU, b.dU, atol=1e-6)
    np.testing.assert_allclose(a.cost, b.cost, rtol=1e-6)
    assert np.any(np.abs(np.abs(np.cumsum(a.dU)) - 0.2) < 1e-6) or np.any(np.abs(np.abs(a.dU) - 0.1) < 1e-6)


def test_corrected_model_is_predicted_exactly():
    base = model15()
    s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1, u_min=-0.5, u_max=0.5)
    mpc = FullNMPC(base, s)
    corrected = base.corrected([0.05, -0.1], [0.2, 0.3])
    x, ref = np.array([0.4, -0.2]), np.array([0.3, 0.4, 0.5])
    res = mpc.step(x, 0.1, ref, model=corrected)
    dU, _ = slsqp_first_move(corrected, s, x, 0.1, ref)
    np.testing.assert_allclose(res.du, dU[0], atol=1e-5)
    nominal = mpc.step(x, 0.1, ref)
    assert abs(nominal.du - res.du) > 1e-3          # the offsets reach the prediction


def test_closed_loop_with_the_correction_runs():
    from nmpc_teach.examples import ge_li_lee_plant, ge_li_lee_reference
    model = model15()
    mpc = FullNMPC(model, nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1, u_min=-0.5, u_max=0.5))
    corr = nt.PastInformationCorrection(model, Hh=1, start=20)
    res = nt.simulate(ge_li_lee_plant(), mpc, ge_li_lee_reference, 60, [0.1, 0.1], correction=corr)
    assert res.ok.all() and np.all(np.abs(res.u) <= 0.5 + 1e-9)
    assert set(mpc.statuses) <= {"Solve_Succeeded", "Solved_To_Acceptable_Level"}


def test_an_infeasible_problem_holds_the_input_and_records_ipopts_status():
    model = model15()
    s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1, y_min=-0.1, y_max=0.5, du_min=-0.01, du_max=0.01)
    mpc = FullNMPC(model, s)
    # y(k+1) = x1/(1 + x1² + x2²) + u(k) ≥ 0.99 > y_max for u(k−1) = 1 and |Δu| ≤ 0.01
    res = mpc.step([0.0, 3.0], 1.0, np.zeros(3))
    assert not res.ok and res.u == 1.0 and res.du == 0.0
    assert res.status == "locally_infeasible" and res.raw_status == mpc.statuses[-1] == "Infeasible_Problem_Detected"
    assert "local" in res.message and "soft_output=True" in res.message and "starts=k" in res.message
    with pytest.raises(RuntimeError, match="not solved"):
        FullNMPC(model, s.replace(on_infeasible="raise")).step([0.0, 3.0], 1.0, np.zeros(3))
    soft = FullNMPC(model, s.replace(soft_output=True)).step([0.0, 3.0], 1.0, np.zeros(3))
    assert soft.ok and soft.slack > 0.4


def test_soft_outputs_equal_the_soft_qp_on_a_linear_model():
    model = random_linear(7)
    s = nt.MPCSettings(Hp=6, Hu=2, Q=1.0, R=0.1, y_min=-0.05, y_max=0.05, soft_output=True,
                       du_min=-0.05, du_max=0.05)
    x = np.array([0.5, -0.3, 0.2])
    a, b = FullNMPC(model, s).step(x, 0.0, np.zeros(6)), nt.NMPC(model, s).step(x, 0.0, np.zeros(6))
    np.testing.assert_allclose(a.dU, b.dU, atol=1e-6)
    np.testing.assert_allclose(a.slack, b.slack, atol=1e-6)


def test_paper_iteration_predicts_its_own_plan_exactly_but_is_not_the_exact_optimum():
    """The paper's frozen coefficients evaluated along the last plan reproduce that plan's
    trajectory exactly, yet the fixed point ignores how the coefficients move with ΔU."""
    model = model15()
    s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1, u_min=-0.5, u_max=0.5)
    x, u_prev, ref = np.array([0.8, -0.5]), 0.2, np.array([0.6, -0.4, 0.7])
    paper = nt.NMPC(model, s, iterations=50, iteration="paper", iteration_tol=1e-13)
    res = paper.step(x, u_prev, ref)
    y = simulate_inputs(model, x, u_prev, res.dU, s.Hp) @ model.C
    np.testing.assert_allclose(res.y_pred, y, atol=1e-9)
    exact = FullNMPC(model, s).step(x, u_prev, ref)
    assert abs(res.du - exact.du) > 1e-3 and exact.cost < res.cost - 1e-6


def test_a_model_that_refuses_symbols_is_named():
    f = lambda x: np.array([float(np.sin(x[0])), 0.0])     # float(): numbers only
    model = nt.Model(f, np.eye(2), [0.0, 1.0], [1.0, 0.0])
    with pytest.raises(ValueError, match="without float"):
        FullNMPC(model, nt.MPCSettings(Hp=2, Hu=1))


@pytest.mark.parametrize("kw, match", [(dict(tol=-1.0), "tol"), (dict(max_iter=0), "max_iter"),
                                       (dict(warm_start="yes"), "warm_start"),
                                       (dict(ipopt_options=3), "ipopt_options"),
                                       (dict(starts=0), "starts"), (dict(seed=-1), "seed")])
def test_bad_options_are_named(kw, match):
    with pytest.raises(ValueError, match=match):
        FullNMPC(model15(), nt.MPCSettings(Hp=3, Hu=2), **kw)


def test_another_model_at_step_is_refused():
    mpc = FullNMPC(model15(), nt.MPCSettings(Hp=3, Hu=2))
    with pytest.raises(ValueError, match="correction"):
        mpc.step([0.1, 0.1], 0.0, np.zeros(3), model=model15())


def test_iterations_alone_reach_the_exact_move_and_the_paper_iteration_is_named():
    """NMPC(iterations=n) without more: Gauss–Newton from the paper's first QP, converging to
    the exact NMPC's move; iteration="paper" keeps the frozen coefficients and stays away."""
    model = model15()
    s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1, u_min=-0.5, u_max=0.5)
    x, u_prev, ref = np.array([0.8, -0.5]), 0.2, np.array([0.6, -0.4, 0.7])
    exact = FullNMPC(model, s).step(x, u_prev, ref)
    gauss_newton = nt.NMPC(model, s, iterations=20).step(x, u_prev, ref)
    paper = nt.NMPC(model, s, iterations=20, iteration="paper").step(x, u_prev, ref)
    one = nt.NMPC(model, s).step(x, u_prev, ref)
    np.testing.assert_allclose(gauss_newton.du, exact.du, atol=1e-7)
    assert abs(paper.du - exact.du) > 1e-3
    assert nt.NMPC(model, s, iterations=1, iteration="paper").step(x, u_prev, ref).du == one.du
    with pytest.raises(ValueError, match="iteration must be one of"):
        nt.NMPC(model, s, iteration="newton")


def unicycle(dt=0.5):
    """A kinematic unicycle x = (px, py, θ), u = (v, ω), y = (px, py), Euler-discretised:
    the input coefficient b(x) turns with the heading, G = I, f = 0."""
    def b(x):
        return np.array([[dt * np.cos(x[2]), 0.0], [dt * np.sin(x[2]), 0.0], [0.0, dt]])
    return nt.Model(lambda x: np.zeros(3), np.eye(3), b, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                    name="unicycle")


def corridor():
    """The unicycle driving forward (0.4 ≤ v ≤ 1) in the corridor |py| ≤ 0.3 towards px = 3."""
    model = unicycle()
    s = nt.MPCSettings.for_model(model, Hp=6, Hu=3, Q=1.0, R=0.1, u_min=[0.4, -1], u_max=[1, 1],
                                 y_min=[-5, -0.3], y_max=[5, 0.3])
    return model, s, np.tile([3.0, 0.0], s.Hp)


@pytest.mark.parametrize("x, u_prev", [([0.0, 0.12, -2.32], [0.8, 0.3]), ([0.0, -0.16, 2.0], [0.77, 0.0])])
def test_the_cold_start_is_locally_infeasible_where_the_default_start_solves(x, u_prev):
    """Heading almost backwards near a wall: IPOPT from ΔU = 0 (the cold start) stops at a point
    of locally least violation; from the paper's QP plan (the default first start) it finds a
    plan that meets every bound on the model itself."""
    model, s, ref = corridor()
    cold = FullNMPC(model, s, warm_start=False).step(x, u_prev, ref)
    assert not cold.ok and cold.status == "locally_infeasible"
    assert cold.raw_status == "Infeasible_Problem_Detected" and "starts=k" in cold.message
    warm = FullNMPC(model, s).step(x, u_prev, ref)
    assert warm.ok and warm.status == "optimal" and warm.raw_status in ("Solve_Succeeded",
                                                                          "Solved_To_Acceptable_Level")
    y = (simulate_inputs(model, x, u_prev, warm.dU, s.Hp) @ model.C.T)
    assert np.all(np.abs(y[:, 1]) <= 0.3 + 1e-7)                          # inside the corridor
    U = np.asarray(u_prev) + np.cumsum(warm.dU.reshape(s.Hu, 2), axis=0)
    assert np.all(U >= np.array([0.4, -1]) - 1e-8) and np.all(U <= 1 + 1e-8)
    np.testing.assert_allclose(warm.cost_on_model, warm.cost, rtol=1e-12)
    assert warm.iterations > 0


def test_more_starts_find_a_lower_local_minimum_reproducibly():
    """FullNMPC is local: at this state the default start stops at V = 78.7, and six seeded starts
    find a lower minimum (V = 74.5); the same seed gives the same answer, and the result is the
    best of the starts (never worse than the default start)."""
    model, s, ref = corridor()
    x, u_prev = [0.0, 0.27, -2.6], [0.6, 0.45]
    one = FullNMPC(model, s).step(x, u_prev, ref)
    a = FullNMPC(model, s, starts=6)
    many = a.step(x, u_prev, ref)
    again = FullNMPC(model, s, starts=6).step(x, u_prev, ref)
    assert one.ok and many.ok and many.cost < one.cost - 1.0
    np.testing.assert_array_equal(many.dU, again.dU)
    assert len(a.statuses) == 6
    a.reset()
    np.testing.assert_array_equal(a.step(x, u_prev, ref).dU, many.dU)     # reset re-seeds


def test_ipopt_statuses_are_named_in_the_packages_words():
    from nmpc_teach.controllers.full_nmpc import ipopt_status
    assert ipopt_status("Solve_Succeeded") == "optimal"
    assert ipopt_status("Infeasible_Problem_Detected") == "locally_infeasible"
    assert ipopt_status("Maximum_Iterations_Exceeded") == "not_converged"
    assert ipopt_status("Internal_Error") == "solver_error: Internal_Error"
    mpc = FullNMPC(unicycle(), corridor()[1], max_iter=2)
    res = mpc.step([0.0, 0.12, -2.32], [0.8, 0.3], corridor()[2])
    assert res.status == "not_converged" and res.raw_status == "Maximum_Iterations_Exceeded" and not res.ok


def test_the_docstring_says_the_solve_is_local():
    doc = FullNMPC.__doc__
    assert "local" in doc and "locally_infeasible" in doc and "starts=k" in doc
