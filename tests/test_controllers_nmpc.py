"""The NMPC step and the receding-horizon base (plan, infeasibility, the controller contract)."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.qp import qp_matrices
from systems_for_tests import model15, random_linear


@pytest.fixture
def mpc():
    return nt.NMPC(model15(), nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1, u_min=-0.5, u_max=0.5))


@pytest.mark.parametrize("x, u_prev, ref, match", [
    ([0.1], 0.0, 0.0, "x must have shape"),
    ([np.nan, 0.1], 0.0, 0.0, "x must be finite"),
    ([0.1, 0.1], np.nan, 0.0, "u_prev must be finite"),
    ([0.1, 0.1], 0.0, [0.0, 1.0], "reference must have Hp=3"),
    ([0.1, 0.1], 0.0, [0.0, np.inf, 1.0], "reference must be finite"),
])
def test_bad_step_input_raises(mpc, x, u_prev, ref, match):
    with pytest.raises(ValueError, match=match):
        mpc.step(x, u_prev, ref)


def test_problem_is_dpp_and_built_once(mpc):
    assert mpc.problem.is_dpp()
    problem = mpc.problem
    for k in range(3):
        mpc.step([0.1 * k, 0.2], 0.0, np.full(3, 0.3))
    assert mpc.problem is problem


def test_unconstrained_step_equals_the_closed_form_of_eq_7():
    model = random_linear(2)
    s = nt.MPCSettings(Hp=8, Hu=3, Q=2.0, R=0.5)
    res = nt.NMPC(model, s).step([0.2, -0.1, 0.3], 0.1, np.linspace(0, 1, 8))
    data = qp_matrices(s, nt.predict(model, [0.2, -0.1, 0.3], 0.1, 8, 3), 0.1, np.linspace(0, 1, 8))
    np.testing.assert_allclose(res.dU, np.linalg.solve(data.P, -data.q), atol=1e-7)
    assert res.u == pytest.approx(0.1 + res.dU[0])
    assert res.status == "optimal" and res.ok


def test_infeasible_hard_output_bound_holds_the_input_and_records_status():
    # the measured output is far above y_max and the input cannot pull it back in one step
    model = model15()
    s = nt.MPCSettings(Hp=1, Hu=1, Q=1.0, R=0.1, du_min=-0.01, du_max=0.01, y_min=-0.1, y_max=0.1)
    res = nt.NMPC(model, s).step([0.0, 2.0], 0.3, [0.0])
    assert res.status == "infeasible" and not res.ok
    assert res.u == 0.3 and res.du == 0.0
    np.testing.assert_array_equal(res.dU, [0.0])


def test_infeasible_can_raise():
    s = nt.MPCSettings(Hp=1, Hu=1, du_min=-0.01, du_max=0.01, y_max=0.1, on_infeasible="raise")
    with pytest.raises(RuntimeError, match="infeasible"):
        nt.NMPC(model15(), s).step([0.0, 2.0], 0.3, [0.0])


def test_soft_output_recovers_from_the_same_infeasible_situation():
    s = nt.MPCSettings(Hp=1, Hu=1, Q=1.0, R=0.1, du_min=-0.01, du_max=0.01, y_min=-0.1, y_max=0.1,
                       soft_output=True)
    res = nt.NMPC(model15(), s).step([0.0, 2.0], 0.3, [0.0])
    assert res.ok and res.status == "optimal"
    assert res.du == pytest.approx(-0.01, abs=1e-7)     # pulls down as hard as allowed
    assert res.slack == pytest.approx(res.y_pred[0] - 0.1, abs=1e-6)


def test_apply_moves_two_uses_the_plan_then_solves_again():
    model = random_linear(5)
    s = nt.MPCSettings(Hp=6, Hu=3, Q=1.0, R=0.1, apply_moves=2)
    mpc = nt.NMPC(model, s)
    r1 = mpc.step([0.3, 0.0, 0.0], 0.0, np.ones(6))
    r2 = mpc.step([9.0, 9.0, 9.0], r1.u, np.ones(6))        # state ignored: open-loop move
    assert r2.status == "plan" and r2.du == pytest.approx(r1.dU[1])
    r3 = mpc.step([0.3, 0.0, 0.0], r2.u, np.ones(6))
    assert r3.status == "optimal"


def test_bad_model_or_settings_type():
    with pytest.raises(ValueError, match="model must be"):
        nt.NMPC(lambda x: x, nt.MPCSettings(Hp=2, Hu=1))
    with pytest.raises(ValueError, match="settings must be"):
        nt.NMPC(model15(), dict(Hp=2, Hu=1))


def test_check_controller_names_what_is_missing():
    from nmpc_teach.controllers import check_controller
    mpc = nt.NMPC(model15(), nt.MPCSettings(Hp=3, Hu=2))
    assert check_controller(mpc) is mpc

    class NoReset:
        Hp = 3

        def step(self, x, u_prev, reference, model=None):
            return None

    with pytest.raises(ValueError, match="reset"):
        check_controller(NoReset(), "ctrl")
    with pytest.raises(ValueError, match="controller must have Hp"):
        nt.simulate(model15(), NoReset(), np.zeros(5), 5, [0.1, 0.1])


def test_the_daqp_backend_builds_the_cvxpy_problem_only_when_asked():
    """cvxpy (seconds to import) is loaded only by the cvxpy backend or by reading
    ``problem``; the Problem then built is the one the cvxpy backend solves."""
    import subprocess
    import sys
    code = ("import sys, numpy as np, nmpc_teach as nt\n"
            "m = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])\n"
            "s = nt.MPCSettings(Hp=5, Hu=2, u_min=-1, u_max=1)\n"
            "c = nt.NMPC(m, s); r = c.step(np.zeros(2), 0.0, 1.0)\n"
            "print('cvxpy' in sys.modules)\n"
            "print(c.problem.is_dpp(), 'cvxpy' in sys.modules, c.dU.shape, c.eps)\n"
            "print(np.allclose(nt.NMPC(m, s, backend='cvxpy').step(np.zeros(2), 0.0, 1.0).dU, r.dU, atol=1e-6))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split("\n")[:3] == ["False", "True True (2,) None", "True"], out


# -- what the iterated QP and an infeasible QP say they solved ---------------------------------

def unicycle(dt=0.5):
    """A kinematic unicycle x = (px, py, θ), u = (v, ω), y = (px, py), Euler-discretised."""
    def b(x):
        return np.array([[dt * np.cos(x[2]), 0.0], [dt * np.sin(x[2]), 0.0], [0.0, dt]])
    return nt.Model(lambda x: np.zeros(3), np.eye(3), b, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                    name="unicycle")


def bilinear():
    """x(k+1) = x − 0.5 + x·u (b(x) = x): the input's authority grows with the state it raises.
    Along u(k−1) = 0 held the state decays, so the frozen coefficients (eq. 5) under-rate the
    input at later steps."""
    return nt.Model(lambda x: np.array([-0.5]), np.eye(1), lambda x: np.array([x[0]]), [1.0],
                    name="bilinear")


def _uni_settings(model):
    return nt.MPCSettings.for_model(model, Hp=6, Hu=3, Q=1.0, R=0.1, u_min=[-1, -1], u_max=[1, 1])


def test_the_iterated_qp_reaches_the_exact_plan_or_does_not_say_optimal():
    """Gauss–Newton on the unicycle: where it stops on FullNMPC's plan it says optimal; where
    it does not (it cycles, or runs out of iterations), it says so."""
    from nmpc_teach.controllers.full_nmpc import FullNMPC
    model = unicycle()
    s = _uni_settings(model)
    rng = np.random.default_rng(0)
    words = set()
    for _ in range(10):
        x = np.r_[rng.uniform(-1, 1, 2), rng.uniform(-np.pi, np.pi)]
        u_prev, ref = np.zeros(2), np.tile(rng.uniform(-3, 3, 2), s.Hp)
        it = nt.NMPC(model, s, iterations=30).step(x, u_prev, ref)
        exact = FullNMPC(model, s).step(x, u_prev, ref)
        assert it.ok and exact.ok
        reached = np.max(np.abs(it.dU - exact.dU)) < 1e-6
        assert reached or it.status != "optimal", (x, it.status)
        assert it.status in ("optimal", "not_converged", "cycling")
        assert it.cost_on_model >= exact.cost - 1e-7          # never below the exact optimum
        words.add(it.status)
    assert {"optimal", "cycling"} <= words


def test_a_cycling_iteration_is_named_with_its_step_size_and_cost_change():
    model = unicycle()
    s = _uni_settings(model)
    x, u_prev, ref = np.array([0.27, -0.46, -2.88]), np.zeros(2), np.tile([-2.9, 1.88], 6)
    mpc = nt.NMPC(model, s, iterations=50)
    res = mpc.step(x, u_prev, ref)
    assert res.status == "cycling" and res.ok and res.iterations < 50 == mpc.iterations
    assert res.step_size > 0.1 and np.isfinite(res.cost_change) and "FullNMPC" in res.message
    # its last two plans alternate: one more iteration from the applied plan goes back
    capped = nt.NMPC(model, s, iterations=res.iterations - 1).step(x, u_prev, ref)
    assert capped.status in ("not_converged", "cycling")
    assert "cap of" in capped.message or capped.status == "cycling"


def test_the_cap_says_not_converged_with_the_last_step():
    model = unicycle()
    s = _uni_settings(model)
    x, u_prev, ref = np.array([0.27, -0.46, -2.88]), np.zeros(2), np.tile([-2.9, 1.88], 6)
    res = nt.NMPC(model, s, iterations=3).step(x, u_prev, ref)
    assert res.status == "not_converged" and res.ok and res.iterations == 3
    assert res.step_size > 1e-3 and "cap of 3 QPs" in res.message
    one = nt.NMPC(model, s).step(x, u_prev, ref)                   # one QP: no iteration to report
    assert one.status == "optimal" and one.iterations == 1 and np.isnan(one.step_size)


def test_cost_is_on_the_prediction_and_cost_on_model_on_the_model():
    """On model (15) at Hp = 6 the frozen-coefficient prediction is not the model (the input
    reaches the nonlinear x1 after two steps): the two costs of the same plan differ."""
    from nmpc_teach.predictor import simulate_inputs
    from nmpc_teach.qp import objective
    model = model15()
    s = nt.MPCSettings(Hp=6, Hu=2, Q=1.0, R=0.1)
    x, u_prev, ref = np.array([0.8, -0.5]), 0.2, np.full(6, 2.0)
    res = nt.NMPC(model, s).step(x, u_prev, ref)
    np.testing.assert_allclose(res.cost, objective(s, res.y_pred, ref, res.dU), rtol=1e-12)
    y = simulate_inputs(model, x, u_prev, res.dU, s.Hp) @ model.C
    np.testing.assert_allclose(res.cost_on_model, objective(s, y, ref, res.dU), rtol=1e-12)
    assert abs(res.cost - res.cost_on_model) > 0.1 * res.cost      # the frozen prediction is not the model
    lin = random_linear(2)
    r = nt.NMPC(lin, nt.MPCSettings(Hp=8, Hu=3, u_min=-0.2, u_max=0.2)).step([0.2, -0.1, 0.3], 0.0, 1.0)
    np.testing.assert_allclose(r.cost, r.cost_on_model, rtol=1e-9)   # exact for a linear model


def test_an_infeasible_approximation_says_so_and_names_the_remedies():
    """At x = 1 with u(k−1) = 0 the exact problem keeps y ≥ 0.5 (u = 0.4: y = 0.9, 0.76, 0.564),
    the frozen-coefficient prediction cannot (its best y(k+3) is 0.1)."""
    from nmpc_teach.controllers.full_nmpc import FullNMPC
    from nmpc_teach.predictor import simulate_inputs
    model = bilinear()
    s = nt.MPCSettings(Hp=3, Hu=1, Q=1.0, R=0.1, u_min=-1, u_max=0.4, y_min=0.5)
    res = nt.NMPC(model, s).step([1.0], 0.0, 1.0)
    assert res.status == "infeasible" and not res.ok and res.raw_status == "infeasible"
    assert "approximation" in res.message and "frozen-coefficient" in res.message
    assert "soft_output=True" in res.message and "FullNMPC" in res.message
    with pytest.raises(RuntimeError, match="soft_output=True"):
        nt.NMPC(model, s.replace(on_infeasible="raise")).step([1.0], 0.0, 1.0)
    exact = FullNMPC(model, s).step([1.0], 0.0, 1.0)
    assert exact.ok and exact.du == pytest.approx(0.4, abs=1e-7)
    assert np.all(simulate_inputs(model, [1.0], 0.0, exact.dU, 3)[:, 0] >= 0.5 - 1e-9)
    # the iterated QP now starts (from the soft-output QP's plan) and reaches the exact plan
    it = nt.NMPC(model, s, iterations=10).step([1.0], 0.0, 1.0)
    assert it.status == "optimal" and it.ok
    np.testing.assert_allclose(it.dU, exact.dU, atol=1e-7)
    np.testing.assert_allclose(it.cost_on_model, exact.cost, rtol=1e-7)
    soft = nt.NMPC(model, s.replace(soft_output=True)).step([1.0], 0.0, 1.0)
    assert soft.ok and soft.slack > 0.1                             # the approximation needs a slack


def test_an_infeasible_linear_problem_is_not_blamed_on_an_approximation():
    s = nt.MPCSettings(Hp=1, Hu=1, du_min=-0.01, du_max=0.01, y_max=0.1)
    lin = nt.LinearModel([[0.9]], [1.0], [1.0])
    res = nt.NMPC(lin, s).step([2.0], 0.3, [0.0])
    assert res.status == "infeasible" and "itself is infeasible" in res.message
    assert "soft_output=True" in res.message and "FullNMPC" not in res.message


def test_a_prediction_that_runs_away_is_a_model_error_not_a_nonconvex_qp():
    """x(k+1) = x²·x + u (G = x²) from x = 10: the nominal prediction reaches 1e27 and its
    sensitivity CΩ 1e24, both finite; DAQP calls the (convex) QP nonconvex, R lost to round-off
    in its Hessian. From x = 1000 (1e81) cvxpy's Clarabel fails too."""
    model = nt.Model(lambda x: np.zeros(1), lambda x: np.array([[x[0] ** 2]]), [1.0], [1.0], name="cubic")
    for backend, x0 in (("daqp", 10.0), ("cvxpy", 1000.0)):
        mpc = nt.NMPC(model, nt.MPCSettings(Hp=3, Hu=2), backend=backend)
        assert np.all(np.isfinite(mpc.predict([x0], 0.0).CPsi))
        with np.errstate(all="ignore"):
            res = mpc.step([x0], 0.0, 0.0)
        assert not res.ok and res.status.startswith("model_error: the prediction of cubic"), (backend, res.status)
        assert "runs away" in res.status and "nonconvex" not in res.status
        assert res.raw_status.startswith("solver_error")             # what the solver said is kept
