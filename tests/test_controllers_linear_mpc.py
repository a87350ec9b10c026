"""python-control's linear MPC (nmpc_teach.controllers.linear_mpc) against our QP (nmpc_teach.NMPC).

On a linear plant both solve the same problem (7)-(11), so they must give the same ΔU up
to the tolerance python-control's SLSQP reaches. Measured with ``ftol=1e-12`` (plain cost,
finite-difference gradients) over the cases below: the worst ``|ΔU_pc − ΔU_ours|`` is 5e-6
(relative to ``max(1, |ΔU|)``; 2e-5 with ftol=1e-10, 1.5e-4 with 1e-8, 3e-2 with scipy's default
1e-6); ``AGREE_TOL`` = 1e-4 leaves a factor of 20.
"""

import warnings

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.controllers.linear_mpc import (FAILED_WARNING, LinearMPC, MoveBlocking, linearize, operating_point,
                                   velocity_form)

AGREE_TOL = 1e-4     # |ΔU_pc − ΔU_ours| / max(1, |ΔU_ours|), see the module docstring
FTOL = 1e-12

DOUBLE_INT = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0], name="double integrator")
THIRD = nt.LinearModel([[0.9, 0.2, 0.0], [0.0, 0.8, 0.3], [0.1, 0.0, 0.7]], [0.0, 0.1, 0.5],
                       [1.0, 0.0, 0.0], name="third order")


def pendulum():
    """A small nonlinear model with a known Jacobian (a stand-in, tests only)."""
    def f(x):
        return np.array([0.0, -0.1 * np.sin(x[0])])
    G = np.array([[1.0, 0.1], [0.0, 0.98]])
    b = np.array([0.0, 0.1])

    def jac(x, u):
        return G + np.array([[0.0, 0.0], [-0.1 * np.cos(x[0]), 0.0]]), b
    return nt.Model(f, G, b, [1.0, 0.0], jacobian=jac, name="pendulum")


CASES = [
    (DOUBLE_INT, dict(Hp=3, Hu=2, Q=1.0, R=0.01)),
    (DOUBLE_INT, dict(Hp=10, Hu=3, Q=1.0, R=0.01)),
    (DOUBLE_INT, dict(Hp=3, Hu=2, Q=1000.0, R=100.0)),
    (DOUBLE_INT, dict(Hp=6, Hu=6, Q=[1, 1, 2, 2, 3, 3], R=[0.1, 0.1, 0.2, 0.2, 0.3, 0.3])),
    (THIRD, dict(Hp=5, Hu=2, Q=1.0, R=0.1)),
    (DOUBLE_INT, dict(Hp=3, Hu=2, Q=1.0, R=0.01, u_min=-0.5, u_max=0.5)),
    (DOUBLE_INT, dict(Hp=10, Hu=3, Q=1.0, R=0.01, y_max=0.6, du_min=-0.2, du_max=0.2)),
    (THIRD, dict(Hp=5, Hu=3, Q=1.0, R=0.1, u_min=-1.0, u_max=1.0, y_min=-0.8, y_max=0.8)),
]
IDS = ["di-3-2", "di-10-3", "di-Q1000", "di-diagQR", "third-5-2",
       "di-u-bounds", "di-y-du-bounds", "third-all-bounds"]


def random_points(m, Hp, n=8, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield rng.normal(size=m) * 0.5, float(rng.normal() * 0.3), rng.normal(size=Hp)


# -- linearisation and building blocks --------------------------------------------------
def test_linearize_a_linear_model_is_exact():
    lin = linearize(THIRD, x_op=[0.3, -0.2, 0.1], u_op=0.4)
    np.testing.assert_allclose(lin.A, THIRD.A, atol=1e-9)
    np.testing.assert_allclose(lin.B, THIRD.B, atol=1e-9)
    np.testing.assert_allclose(lin.C, THIRD.C)
    np.testing.assert_allclose(lin.c, 0.0, atol=1e-9)


@pytest.mark.parametrize("x_op", [[0.0, 0.0], [1.2, 0.3], [2.5, -1.0]])
def test_linearize_matches_the_jacobian_and_the_model_at_the_point(x_op):
    model = pendulum()
    lin = linearize(model, x_op, u_op=0.2)
    A, B = model.jacobian(np.array(x_op, float), 0.2)
    np.testing.assert_allclose(lin.A, A, atol=1e-6)
    np.testing.assert_allclose(lin.B, B, atol=1e-6)
    np.testing.assert_allclose(lin.step(x_op, 0.2), model.step(x_op, 0.2), atol=1e-12)
    mdl = lin.as_model()
    np.testing.assert_allclose(mdl.step([0.1, 0.2], 0.3), lin.step([0.1, 0.2], 0.3))


def test_velocity_form_output_map_is_the_next_output():
    lin = linearize(THIRD)
    sys, M, o = velocity_form(lin)
    z = np.array([0.2, -0.1, 0.4, 0.3, 0.0])
    v = np.array([0.25])
    y_next = THIRD.output(THIRD.step(z[:3], 0.3 + 0.25))
    np.testing.assert_allclose(sys._out(0, z, v), [y_next, 0.55])
    np.testing.assert_allclose(M @ np.append(z, v) + o, [y_next, 0.55])
    np.testing.assert_allclose(sys._rhs(0, z, v)[-2:], [0.55, 1.0])


def test_move_blocking_holds_the_input_after_Hu():
    mpc = LinearMPC(DOUBLE_INT, nt.MPCSettings(Hp=8, Hu=3, Q=1.0, R=0.01), ftol=FTOL)
    res = mpc.step([0.0, 0.0], 0.0, np.ones(8))
    assert res.ok
    inputs = np.asarray(mpc.last.inputs).reshape(-1)
    assert inputs.shape == (8,)
    np.testing.assert_array_equal(inputs[3:], 0.0)
    assert np.all(np.abs(inputs[:3]) > 1e-3)
    basis = MoveBlocking(3)
    assert [basis(1, t) for t in range(5)] == [0.0, 1.0, 0.0, 0.0, 0.0]


# -- agreement on a linear plant ---------------------------------------------------------
@pytest.mark.parametrize("model,kw", CASES, ids=IDS)
def test_same_moves_as_our_qp_on_a_linear_plant(model, kw):
    s = nt.MPCSettings(**kw)
    ours, pc = nt.NMPC(model, s), LinearMPC(model, s, ftol=FTOL)
    solved = 0
    for x, up, r in random_points(model.m, s.Hp):
        a = ours.step(x, up, r)
        pc.reset()
        b = pc.step(x, up, r)
        assert a.ok == b.ok, (a.status, b.status)
        if a.ok:
            solved += 1
            err = np.max(np.abs(a.dU - b.dU)) / max(1.0, np.max(np.abs(a.dU)))
            assert err < AGREE_TOL, (a.dU, b.dU)
            np.testing.assert_allclose(b.y_pred, a.y_pred, atol=AGREE_TOL * max(1.0, np.abs(a.y_pred).max()))
    assert solved >= 4


def test_looser_ftol_agrees_less():
    """The tolerance figure is SLSQP's: with scipy's default ftol the moves are visibly off."""
    s = nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.01)
    ours = nt.NMPC(DOUBLE_INT, s)
    errs = {}
    for ftol in (1e-6, FTOL):
        pc = LinearMPC(DOUBLE_INT, s, ftol=ftol, warm_start=False)
        errs[ftol] = max(np.max(np.abs(ours.step(x, up, r).dU - pc.step(x, up, r).dU))
                         for x, up, r in random_points(2, 10))
    assert errs[FTOL] < AGREE_TOL < 1e-3 < errs[1e-6]


@pytest.mark.parametrize("kw", [dict(), dict(u_min=-0.3, u_max=0.3, du_min=-0.05, du_max=0.05)],
                         ids=["unconstrained", "constrained"])
def test_closed_loops_agree_and_respect_the_constraints(kw):
    s = nt.MPCSettings(Hp=6, Hu=2, Q=1.0, R=0.01, **kw)
    ours, pc = nt.NMPC(DOUBLE_INT, s), LinearMPC(DOUBLE_INT, s, ftol=FTOL)
    ref = np.ones(200)
    a = nt.simulate(DOUBLE_INT, ours, ref, 40, [0.0, 0.0])
    b = nt.simulate(DOUBLE_INT, pc, ref, 40, [0.0, 0.0])
    assert a.ok.all() and b.ok.all()
    np.testing.assert_allclose(b.u, a.u, atol=10 * AGREE_TOL)
    for res in (a, b):
        assert res.violation(s.u_min, s.u_max, "u") <= 1e-6
        assert res.violation(s.du_min, s.du_max, "du") <= 1e-6
        assert res.violation(s.y_min, s.y_max, "y") <= 1e-6
    if kw:
        assert np.max(np.abs(a.du)) > 0.049        # the rate bound is active


# -- failures surface as a recorded status ------------------------------------------------
def test_both_fail_on_the_same_steps_when_a_short_horizon_cannot_brake():
    """Rate-limited double integrator, y ≤ 1.05: both controllers find the QP infeasible on
    the same steps (neither can plan the braking within Hu = 2), and both hold the input."""
    s = nt.MPCSettings(Hp=6, Hu=2, Q=1.0, R=0.01, u_min=-0.3, u_max=0.3, du_min=-0.05, du_max=0.05,
                       y_max=1.05)
    a = nt.simulate(DOUBLE_INT, nt.NMPC(DOUBLE_INT, s), np.ones(100), 30, [0.0, 0.0])
    b = nt.simulate(DOUBLE_INT, LinearMPC(DOUBLE_INT, s, ftol=FTOL), np.ones(100), 30, [0.0, 0.0])
    assert (~a.ok).sum() >= 3
    np.testing.assert_array_equal(b.ok, a.ok)
    assert all(str(st).startswith("failed") for st in b.status[~b.ok])
    np.testing.assert_array_equal(b.du[~b.ok], 0.0)
    np.testing.assert_allclose(b.u, a.u, atol=10 * AGREE_TOL)


def infeasible_point():
    # y(k+1) = x1 + 0.1 x2 = 0.9 > y_max whatever the input (B[0] = 0.005, |Δu| ≤ 0.1)
    return np.array([0.8, 1.0]), 0.0


def test_infeasible_step_is_held_and_recorded_without_a_warning():
    s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.01, y_max=0.5, du_min=-0.1, du_max=0.1)
    pc = LinearMPC(DOUBLE_INT, s, ftol=FTOL)
    x, up = infeasible_point()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = pc.step(x, up, np.zeros(3))
    assert not any(FAILED_WARNING in str(w.message) for w in caught)
    assert not res.ok and res.status.startswith("failed")
    assert res.u == up and res.du == 0.0
    assert pc.last.success is False or pc.last.success == False  # noqa: E712  (numpy bool)
    assert nt.NMPC(DOUBLE_INT, s).step(x, up, np.zeros(3)).status == "infeasible"
    with pytest.raises(RuntimeError, match="not solved"):
        LinearMPC(DOUBLE_INT, s.replace(on_infeasible="raise")).step(x, up, np.zeros(3))


def test_unconverged_solve_is_never_applied():
    s = nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.01, u_min=-0.5, u_max=0.5)
    pc = LinearMPC(DOUBLE_INT, s, ftol=FTOL, maxiter=1)
    res = pc.step([0.3, 0.0], 0.2, np.ones(10))
    assert not res.ok and "Iteration limit" in res.status
    assert res.u == 0.2
    np.testing.assert_array_equal(res.dU, 0.0)


def test_closed_loop_records_failures():
    s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.01, y_max=0.5, du_min=-0.1, du_max=0.1)
    x, _ = infeasible_point()
    res = nt.simulate(DOUBLE_INT, LinearMPC(DOUBLE_INT, s, ftol=FTOL), np.zeros(10), 3, x)
    assert not res.ok[0] and str(res.status[0]).startswith("failed")
    assert res.u[0] == 0.0


def test_output_bounds_do_not_constrain_the_current_output():
    """The k = 0 rough edge is avoided: y(k) = 0.7 > y_max, but y(k+1) ≈ 0.5 is fine (the naive
    constraint's failure: tests/test_studies_linear_comparison.py)."""
    s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.01, y_max=0.6)
    x = np.array([0.7, -2.0])
    a = nt.NMPC(DOUBLE_INT, s).step(x, 0.0, np.zeros(3))
    b = LinearMPC(DOUBLE_INT, s, ftol=FTOL).step(x, 0.0, np.zeros(3))
    assert a.ok and b.ok
    np.testing.assert_allclose(b.dU, a.dU, atol=AGREE_TOL)


# -- nonlinear model: the linearisation is what the controller sees ------------------------
def test_on_a_nonlinear_model_it_equals_our_qp_on_the_linearisation():
    model = pendulum()
    s = nt.MPCSettings(Hp=4, Hu=2, Q=1.0, R=0.1, u_min=-2.0, u_max=2.0)
    lin = linearize(model, [1.0, 0.0], 0.0)
    pc = LinearMPC(model, s, x_op=[1.0, 0.0], ftol=FTOL)
    ours_lin = nt.NMPC(lin.as_model(), s)
    ours_nl = nt.NMPC(model, s)
    x, r = np.array([2.0, 0.0]), np.full(4, 2.5)
    a, b, c = ours_lin.step(x, 0.0, r), pc.step(x, 0.0, r), ours_nl.step(x, 0.0, r)
    np.testing.assert_allclose(b.dU, a.dU, atol=AGREE_TOL * max(1, np.abs(a.dU).max()))
    assert np.max(np.abs(c.dU - a.dU)) > 1e-2      # the nonlinear model asks for other moves


# -- interface ------------------------------------------------------------------------------
def test_bad_arguments_raise():
    s = nt.MPCSettings(Hp=3, Hu=2)
    pc = LinearMPC(DOUBLE_INT, s)
    with pytest.raises(ValueError, match="model="):
        pc.step([0, 0], 0.0, np.zeros(3), model=DOUBLE_INT)
    with pytest.raises(ValueError, match="reference"):
        pc.step([0, 0], 0.0, np.zeros(4))
    with pytest.raises(ValueError, match="diagonal Q"):
        LinearMPC(DOUBLE_INT, nt.MPCSettings(Hp=2, Hu=1, Q=[[1.0, 0.5], [0.5, 1.0]]))
    with pytest.raises(ValueError, match="soft_output"):
        LinearMPC(DOUBLE_INT, s.replace(y_max=1.0, soft_output=True))
    with pytest.raises(ValueError, match="ftol"):
        LinearMPC(DOUBLE_INT, s, ftol=0.0)
    with pytest.raises(ValueError, match="settings"):
        LinearMPC(DOUBLE_INT, {"Hp": 3})


def test_apply_moves_plays_the_plan():
    s = nt.MPCSettings(Hp=5, Hu=3, Q=1.0, R=0.01, apply_moves=2)
    pc = LinearMPC(DOUBLE_INT, s, ftol=FTOL)
    first = pc.step([0.0, 0.0], 0.0, np.ones(5))
    second = pc.step([0.0, 0.0], first.u, np.ones(5))
    assert second.status == "plan"
    assert second.du == pytest.approx(first.dU[1])
    assert len(pc.solve_times) == 1


# -- operating points, horizons, tolerances ------------------------------------------
def test_operating_point_is_an_equilibrium_with_the_output():
    model = pendulum()
    x, u = operating_point(model, 0.7)
    np.testing.assert_allclose(model.step(x, u), x, atol=1e-10)
    assert model.output(x) == pytest.approx(0.7)
    with pytest.raises(ValueError, match="no equilibrium"):
        operating_point(nt.Model([0.1], [[1.0]], [0.0], [1.0]), 0.3)   # x+ = x + 0.1: none


def test_hp_one_is_refused():
    with pytest.raises(ValueError, match="Hp ≥ 2"):
        LinearMPC(DOUBLE_INT, nt.MPCSettings(Hp=1, Hu=1))


def test_relative_ftol_stops_at_the_first_iterate_on_a_badly_scaled_problem():
    """Why ``scale_cost`` is off: Example 1 at the paper's Hp=3 asks for Δu ≈ 3e-5; with the
    cost scaled to 1 the achievable decrease is below ftol and SLSQP 'succeeds' at Δu = 0."""
    ex = pytest.importorskip("nmpc_teach.examples")
    model = ex.flexible_joint_robot(0.01)
    s = ex.robot_settings()
    x, r = np.zeros(4), np.ones(3)
    exact = nt.NMPC(model, s).step(x, 0.0, r).dU
    scaled = LinearMPC(model, s, ftol=1e-10, scale_cost=True).step(x, 0.0, r)
    plain = LinearMPC(model, s, ftol=1e-10).step(x, 0.0, r)
    assert scaled.ok and abs(scaled.dU[0]) < 1e-3 * abs(exact[0])
    np.testing.assert_allclose(plain.dU, exact, rtol=1e-3, atol=1e-9)


def test_the_qp_start_gives_the_same_moves_in_fewer_simulations():
    """initial_guess="qp" (SLSQP started at the paper's QP plan on the same linearisation):
    the same closed loop as the previous-plan start, to SLSQP's tolerance, with fewer
    simulations of the velocity form per step (measured: 230 against 561 over 16 steps; with
    ftol=1e-12 the previous-plan start fails 'Positive directional derivative for linesearch'
    at 4 of the 16 steps, the QP start at none)."""
    kw = dict(Hp=8, Hu=3, Q=10.0, R=0.1, u_min=-1.0, u_max=1.0, du_min=-0.3, du_max=0.3, y_min=-1.2, y_max=1.2)
    s = nt.MPCSettings(**kw)
    ref = np.where(np.arange(40) < 12, 1.0, -1.0)
    runs, sims = [], []
    for guess in ("previous", "qp"):
        ctrl = LinearMPC(THIRD, s, initial_guess=guess)        # SLSQP's default ftol here, 1e-10
        runs.append(nt.simulate(THIRD, ctrl, ref, 16, np.zeros(3)))
        sims.append(ctrl.ocp.system_simulations)
    assert runs[0].ok.all() and runs[1].ok.all()
    np.testing.assert_allclose(runs[1].u, runs[0].u, atol=AGREE_TOL)
    ours = nt.simulate(THIRD, nt.NMPC(THIRD, s), ref, 16, np.zeros(3))
    np.testing.assert_allclose(runs[1].u, ours.u, atol=AGREE_TOL)
    assert sims[1] < sims[0]
    with pytest.raises(ValueError, match="initial_guess must be one of"):
        LinearMPC(THIRD, s, initial_guess="warm")
