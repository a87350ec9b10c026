"""Notebook 07's "Build it" cells: python-control's ``create_mpc_iosystem`` set up as its
aircraft example does (issue 28).

The cells write the velocity-form model, the range constraints and the stage cost, then
close ``create_mpc_iosystem`` around the plant with ``ct.feedback``. Their functions are run
here (only the cells' imports and ``def`` blocks) on three linear systems and settings the
notebook does not show. What is exact is checked to 1e-8 against the package: the model's
outputs against ``nt.predict`` (eq. 5-6), the summed stage cost against ``LinearMPC.cost``
(eq. 7), the constraints' largest violation against ``LinearMPC.violation`` (eq. 8-10). The
closed loop's inputs are SLSQP's solution (``ftol = 1e-10``, absolute on the cost): they
agree with the exact QP (``NMPC``) only to SLSQP's tolerance, asserted at 1e-5.
"""

import ast
import contextlib
import io
from pathlib import Path

import nbformat
import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.controllers import LinearMPC
from nmpc_teach.examples.systems import double_integrator
from systems_for_tests import random_linear

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "07-linear-mpc-comparison.ipynb"
CELLS = ("build-it-pc-model", "build-it-pc-constraints", "build-it-pc-cost", "build-it-pc-loop")


def cell_sources():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    by_id = {c.get("id"): c.source for c in nb.cells}
    return [by_id[i] for i in CELLS]


@pytest.fixture(scope="module")
def cells():
    """One namespace holding the cells' imports and functions (nothing else of them is run)."""
    namespace = {"np": np, "nt": nt}
    for source in cell_sources():
        tree = ast.parse(source)
        keep = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom, ast.FunctionDef))]
        exec(compile(ast.Module(body=keep, type_ignores=[]), "cell", "exec"), namespace)
    return namespace


def _systems():
    """Three (plant, settings, x, u_prev): none of them the notebook's."""
    osc = nt.LinearModel([[0.95, 0.2], [-0.2, 0.95]], [0.0, 0.1], [1.0, 0.0], name="oscillator")
    return [
        (double_integrator(0.2), nt.MPCSettings(Hp=5, Hu=5, Q=2.0, R=0.5, u_min=-0.4, u_max=0.6,
                                                du_min=-0.15, du_max=0.1, y_min=-0.5, y_max=0.7),
         np.array([0.1, -0.2]), 0.05),
        (random_linear(3), nt.MPCSettings(Hp=3, Hu=3, Q=1.0, R=0.3, u_max=1.0, y_min=-1.0),
         np.array([0.2, 0.0, -0.1]), -0.1),
        (osc, nt.MPCSettings(Hp=4, Hu=4, Q=1.0, R=0.2, du_min=-0.3, du_max=0.3), np.array([0.3, -0.1]), 0.0),
    ]


def _trajectory(vmodel, z0, dU):
    """The velocity model's states and outputs at the time points 0 ... Hp−1 for the moves dU."""
    z, zs, outs = np.asarray(z0, float), [], []
    for dv in dU:
        zs.append(z)
        outs.append(vmodel.C @ z + vmodel.D[:, 0] * dv)
        z = vmodel.A @ z + vmodel.B[:, 0] * dv
    return np.array(zs), np.array(outs)


@pytest.mark.parametrize("index", range(3))
def test_the_velocity_models_outputs_are_the_predicted_outputs_and_inputs(cells, index):
    plant, s, x, u_prev = _systems()[index]
    vmodel = cells["velocity_model"](plant.A, plant.B, plant.C)
    dU = np.random.default_rng(index).uniform(-0.2, 0.2, s.Hp)
    _, outs = _trajectory(vmodel, np.append(x, u_prev), dU)
    pred = nt.predict(plant, x, u_prev, s.Hp, s.Hp)
    np.testing.assert_allclose(outs[:, 0], pred.CPsi + pred.COmega @ dU, rtol=1e-8, atol=1e-12)   # eq. (6)
    np.testing.assert_allclose(outs[:, 1], u_prev + np.cumsum(dU), rtol=1e-8, atol=1e-12)         # eq. (3)


@pytest.mark.parametrize("index", range(3))
def test_the_summed_stage_cost_is_eq_7(cells, index):
    plant, s, x, u_prev = _systems()[index]
    vmodel = cells["velocity_model"](plant.A, plant.B, plant.C)
    cost = cells["stage_cost"](vmodel, float(s.Qm[0, 0]), float(s.Rm[0, 0]), 0.4)
    dU = np.random.default_rng(10 + index).uniform(-0.2, 0.2, s.Hp)
    zs, _ = _trajectory(vmodel, np.append(x, u_prev), dU)
    total = sum(cost(z, [dv]) for z, dv in zip(zs, dU))     # Hp − 1 stage costs + the terminal one
    want = LinearMPC(plant, s).cost(x, u_prev, np.full(s.Hp, 0.4), dU)
    assert total == pytest.approx(want, rel=1e-8, abs=1e-12)


@pytest.mark.parametrize("index", range(3))
def test_the_constraints_are_eq_8_to_10(cells, index):
    plant, s, x, u_prev = _systems()[index]
    vmodel = cells["velocity_model"](plant.A, plant.B, plant.C)
    constraints = cells["range_constraints"](vmodel, s)
    mpc = LinearMPC(plant, s)
    rng = np.random.default_rng(20 + index)
    for _ in range(20):
        dU = rng.uniform(-0.4, 0.4, s.Hp)
        zs, _ = _trajectory(vmodel, np.append(x, u_prev), dU)
        worst = 0.0
        for kind, A, lb, ub in constraints:
            assert kind.__name__ == "LinearConstraint"
            for z, dv in zip(zs, dU):
                v = A @ np.append(z, dv)
                worst = max(worst, float(np.max(lb - v)), float(np.max(v - ub)))
        assert worst == pytest.approx(mpc.violation(x, u_prev, dU), abs=1e-10)


@pytest.mark.parametrize("index", range(3))
def test_the_closed_loop_agrees_with_the_exact_qp_to_slsqps_tolerance(cells, index):
    import control.optimal as opt
    plant, s, x, u_prev = _systems()[index]
    vmodel = cells["velocity_model"](plant.A, plant.B, plant.C)
    r = 0.4
    cost = cells["stage_cost"](vmodel, float(s.Qm[0, 0]), float(s.Rm[0, 0]), r)
    ctrl = opt.create_mpc_iosystem(vmodel, np.arange(s.Hp), cost, cells["range_constraints"](vmodel, s),
                                   terminal_cost=cost, minimize_method="SLSQP",
                                   minimize_options={"ftol": 1e-10})
    steps = 3
    u = cells["mpc_loop_inputs"](vmodel, ctrl, np.append(x, u_prev), steps)
    exact = nt.simulate(plant, nt.NMPC(plant, s), np.full(steps + s.Hp + 1, r), steps, x, u0=u_prev)
    assert set(exact.status) == {"optimal"}
    np.testing.assert_allclose(u, exact.u, atol=1e-5)      # SLSQP's tolerance, not round-off


def test_the_cells_print_short_lines_and_the_loop_agrees():
    plant = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0], name="double integrator")
    namespace = {"np": np, "nt": nt, "LinearMPC": LinearMPC, "plant": plant}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        for source in cell_sources():
            exec(source, namespace)
    lines = out.getvalue().splitlines()
    assert all(len(line) <= 100 for line in lines)
    agreement = next(line for line in lines if line.startswith("max |u (create_mpc_iosystem) − u|"))
    pc_vs_exact = float(agreement.rsplit("NMPC (exact QP) ", 1)[1])
    assert pc_vs_exact < 1e-5
    assert np.max(np.abs(namespace["u_direct"] - namespace["exact"].u)) == pytest.approx(pc_vs_exact, rel=0.1)
