"""Notebook 11's claims, checked against the package with the notebook's own cells.

The cells that write the models (the CSTR's ODE, its sampling and its three splits, the
unicycle) are executed here as stored, without a kernel; every claim of the notebook's
prose is then measured again through the package, where possible by another route than the
notebook's: the operating point's instability from the package's finite-difference Jacobian
(not the notebook's analytic one), the splits' equality from ``Model.step``, the statuses
and plans from the controllers themselves.
"""

from pathlib import Path

import numpy as np
import pytest

import build_it_checks as checks
import nmpc_teach as nt
from nmpc_teach.predictor import simulate_inputs

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "11-model-your-own-system.ipynb"
MODEL_CELLS = ("a11c0005", "a11c0007", "a11c0009", "a11c0018")   # the ODEs, sampling, splits, unicycle


@pytest.fixture(scope="module")
def nb():
    """The namespace of the notebook's model cells, run as stored."""
    import pandas as pd
    from scipy.optimize import fsolve

    from nmpc_teach.examples import cstr as package_cstr

    namespace = {"np": np, "nt": nt, "pd": pd, "fsolve": fsolve, "package_cstr": package_cstr,
                 "print": lambda *a, **k: None}
    for cell in MODEL_CELLS:
        exec(compile(checks.cell_source(NOTEBOOK, cell), f"{NOTEBOOK.name}:{cell}", "exec"), namespace)
    namespace["settings"] = _cstr_settings(namespace["cstr"]["plain"])
    namespace["reference"] = np.tile(namespace["x_op"], namespace["settings"].Hp)
    return namespace


def _cstr_settings(model):
    """The settings of the notebook's cell a11c0011, written out (the test checks they are its)."""
    return nt.MPCSettings.for_model(model, Hp=10, Hu=3, Q=[1 / 0.05**2, 1 / 2.0**2], R=[1 / 20.0**2, 1 / 2.0**2],
                                    u_min=[60.0, 285.0], u_max=[140.0, 315.0], du_min=[-10.0, -5.0],
                                    du_max=[10.0, 5.0], y_max=[np.inf, 359.0])


def test_the_package_copy_has_the_notebooks_settings(nb):
    from nmpc_teach.examples import cstr as package_cstr

    ours, theirs = package_cstr.cstr_settings(nb["cstr"]["plain"]), nb["settings"]
    assert ours == theirs


def test_the_settings_written_here_are_the_notebooks():
    source = checks.cell_source(NOTEBOOK, "a11c0011")
    for text in ("Hp=10", "Hu=3", "Q=[1 / 0.05**2, 1 / 2.0**2]", "R=[1 / 20.0**2, 1 / 2.0**2]",
                 "u_min=[60.0, 285.0]", "u_max=[140.0, 315.0]", "du_min=[-10.0, -5.0]",
                 "du_max=[10.0, 5.0]", "y_max=[np.inf, 359.0]"):
        assert text in source, text


def _plain_model(model):
    """The same f, G, b without the notebook's analytic Jacobian: the package's finite differences."""
    return nt.Model(model._f, model._G, model._b, model.C, x_check=model.x_check)


def test_the_cstr_operating_point_is_a_steady_state_and_unstable(nb):
    x_op, u_op = nb["x_op"], nb["u_op"]
    for model in nb["cstr"].values():
        assert np.abs(model.step(x_op, u_op) - x_op).max() < 1e-12      # a fixed point of every split
    A, _ = _plain_model(nb["cstr"]["tangent"]).jacobian(x_op, u_op)      # finite differences
    mu = np.sort(np.linalg.eigvals(A).real)
    assert mu.max() > 1 > mu.min() > 0                                   # one unstable mode
    lam = np.sort(np.linalg.eigvals(nb["A_c"]).real)                     # the notebook's continuous one
    assert np.allclose(mu, 1 + nb["TS"] * lam, atol=1e-6)                # Euler: 1 + ts λ
    assert lam.max() > 0 and 1 / lam.max() == pytest.approx(0.3528, abs=1e-4)


def test_the_analytic_jacobians_are_the_models_finite_differences(nb):
    rng = np.random.default_rng(11)
    for _ in range(3):
        x = nb["x_op"] + rng.normal(scale=[0.05, 3.0])
        u = nb["u_op"] + rng.normal(scale=[10.0, 5.0])
        exact = nb["cstr"]["plain"].jacobian(x, u)
        fd = _plain_model(nb["cstr"]["plain"]).jacobian(x, u)
        for a, b in zip(exact, fd):
            assert np.allclose(a, b, rtol=1e-6, atol=1e-8)
        xu, uu = rng.normal(size=3), rng.normal(size=2)
        exact = nb["unicycle"].jacobian(xu, uu)
        fd = nt.Model(np.zeros(3), np.eye(3), nb["unicycle_b"], nb["unicycle"].C).jacobian(xu, uu)
        for a, b in zip(exact, fd):
            assert np.allclose(a, b, rtol=1e-6, atol=1e-8)


def test_three_splits_are_one_model_with_three_predictions(nb):
    cstr, x_op, u_op = nb["cstr"], nb["x_op"], nb["u_op"]
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, u = x_op + rng.normal(scale=[0.1, 5.0]), u_op + rng.normal(scale=[10.0, 5.0])
        steps = [m.step(x, u) for m in cstr.values()]
        assert np.abs(steps[1] - steps[0]).max() < 1e-10 and np.abs(steps[2] - steps[0]).max() < 1e-10
    # the tangent split's G is I + ts da/dx, by finite differences of the drift
    steps = np.diag([1e-6, 1e-4])                                       # mol/L and K
    J = np.column_stack([(nb["drift"](x_op + h) - nb["drift"](x_op - h)) / (2 * h.sum()) for h in steps])
    x = x_op
    assert np.allclose(cstr["tangent"].G(x), np.eye(2) + nb["TS"] * J, rtol=1e-6)
    # a move of Tc at k reaches T(k+10): only the last step's ts·γ with everything in f
    effect = {s: nt.predict(m, x_op, u_op, 10, 3).COmega[-1, 1] for s, m in cstr.items()}
    assert effect["all in f"] == pytest.approx(nb["TS"] * nb["gamma"], rel=1e-12)
    assert effect["all in f"] < effect["plain"] < effect["tangent"]


def test_the_first_step_statuses_are_what_the_notebook_says(nb):
    cstr, s, x, u, r = nb["cstr"], nb["settings"], nb["x_hot"], nb["u_op"], nb["reference"]
    hard = nt.NMPC(cstr["all in f"], s).step(x, u, r)
    assert not hard.ok and "infeasible" in hard.status
    iterated_hard = nt.NMPC(cstr["all in f"], s, iterations=10).step(x, u, r)
    full_all_in_f = nt.FullNMPC(cstr["all in f"], s).step(x, u, r)
    # no plan (the iteration starts from a solved QP), or one started from the soft plan: the exact one
    assert not iterated_hard.ok or np.abs(iterated_hard.dU - full_all_in_f.dU).max() < 1e-5
    assert not (iterated_hard.ok and iterated_hard.slack > 1e-6)
    soft = nt.NMPC(cstr["all in f"], s.replace(soft_output=True)).step(x, u, r)
    assert soft.ok and soft.slack > 1.0                           # a plan, with a slack
    exact = {}
    for split, model in cstr.items():
        full = nt.FullNMPC(model, s).step(x, u, r)
        assert full.status == "optimal" and full.slack == 0.0
        iterated = nt.NMPC(model, s.replace(soft_output=True), iterations=10).step(x, u, r)
        assert np.abs(iterated.dU - full.dU).max() < 1e-5 and iterated.slack < 1e-9
        exact[split] = full
    costs = {}
    for split in ("plain", "tangent"):
        res = nt.NMPC(cstr[split], s).step(x, u, r)
        assert res.status == "optimal"
        Y = simulate_inputs(cstr[split], x, u, res.dU, s.Hp).reshape(-1)
        costs[split] = nt.qp.objective(s, Y, r, res.dU)
        assert costs[split] > exact[split].cost + 1.0              # the plan costs more on the model
    assert costs["tangent"] < costs["plain"]


def test_the_closed_loops_keep_or_break_the_bound_as_said(nb):
    cstr, s = nb["cstr"], nb["settings"]
    steps = 30                                                   # the notebook's fast-mode length
    run = lambda ctrl: nt.simulate(nb["exact_flow"], ctrl, nb["x_op"], steps, nb["x_hot"], u0=nb["u_op"])
    hard = run(nt.NMPC(cstr["all in f"], s))
    assert (~hard.ok).sum() > 5 and hard.y[:, 1].max() > 370.0    # held inputs, a runaway
    for ctrl in (nt.NMPC(cstr["all in f"], s.replace(soft_output=True)), nt.NMPC(cstr["plain"], s),
                 nt.NMPC(cstr["tangent"], s)):
        r = run(ctrl)
        assert r.ok.all() and r.y[:, 1].max() <= nb["x_hot"][1] + 1e-9


def test_the_unicycle_qp_cannot_turn_and_gauss_newton_reaches_the_exact_move(nb):
    model, s = nb["unicycle"], nb["uni_settings"]
    x, u, r = nb["x_start"], nb["u_rest"], nb["uni_ref"]
    CO = nt.predict(model, x, u, s.Hp, s.Hu).COmega
    assert np.all(CO[:, 1::2] == 0.0) and np.abs(CO[:, 0::2]).max() > 1.0
    qp = nt.NMPC(model, s).step(x, u, r)
    assert qp.status == "optimal" and np.all(qp.dU[1::2] == 0.0)         # ω never moves
    full = nt.FullNMPC(model, s).step(x, u, r)
    converged = nt.NMPC(model, s, iterations=50).step(x, u, r)
    assert np.abs(converged.dU - full.dU).max() < 1e-6
    five = nt.NMPC(model, s, iterations=5)
    capped = five.step(x, u, r)
    assert five.iterations_used[-1] == 5 and np.abs(capped.dU - full.dU).max() > 0.1   # not settled
    # what the notebook's table says today; a status naming the cap is the better answer
    assert capped.status == "optimal" or capped.status.startswith("not_converged")
    end = nt.simulate(model, nt.NMPC(model, s), nb["target"], 25, x, u0=u).y[-1]
    assert abs(end[1]) < 1e-12 and np.linalg.norm(end - nb["target"]) > 0.99   # drives along p_x only
