"""Notebook 08's "Build it" cell: the exact NMPC written with CasADi's ``Opti`` is the
package's :class:`~nmpc_teach.controllers.full_nmpc.FullNMPC`.

The cell (id ``a8b10002``) is read from the stored notebook; only its imports and function
definitions are executed (the comparison at the notebook's state is the notebook's own
run). Its ``exact_nmpc`` is then solved on three systems the notebook does not show, each
with a bound active at the optimum (checked: the plan differs from the unconstrained
one), and compared with ``FullNMPC``. Both are IPOPT solves of the same NLP; the package's
controller is run at ``tol=1e-12`` like the cell's, and both keep the bounds exact
(``bound_relax_factor`` 0), so the two plans agree to far better than 1e-8.
"""

import ast
from pathlib import Path

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.controllers.full_nmpc import FullNMPC
from nmpc_teach.examples import ge_li_lee_model, ge_li_lee_settings
from nmpc_teach.examples.robot import flexible_joint_robot
from nmpc_teach.examples.systems import form2_example

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "08-full-nmpc-comparison.ipynb"
CELL = "a8b10002"
# CasADi's one-time note on numpy's elementwise functions of symbols (np.sin of an MX), which
# the robot's and form (2)'s coefficients call; the notebook's model (15) does not
pytestmark = pytest.mark.filterwarnings("ignore::FutureWarning:casadi")


def build_it_functions(path, cell_id):
    """The imports and ``def`` blocks of the notebook's cell ``cell_id``, executed."""
    import nbformat
    nb = nbformat.read(path, as_version=4)
    (source,) = [c.source for c in nb.cells if c.get("id") == cell_id]
    tree = ast.parse(source)
    kept = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom, ast.FunctionDef))]
    namespace = {"np": np, "nt": nt}
    exec(compile(ast.Module(body=kept, type_ignores=[]), f"{path.name}:{cell_id}", "exec"), namespace)
    return namespace


@pytest.fixture(scope="module")
def cell():
    return build_it_functions(NOTEBOOK, CELL)


def test_the_cell_writes_the_nlp_itself(cell):
    import nbformat
    nb = nbformat.read(NOTEBOOK, as_version=4)
    (source,) = [c.source for c in nb.cells if c.get("id") == CELL]
    for piece in ("ca.Opti()", "opti.variable", "opti.minimize", "opti.subject_to", "FullNMPC"):
        assert piece in source, piece
    assert callable(cell["exact_nmpc"]) and callable(cell["model_step"])


CASES = {
    # Example 2's model (15) with Fig. 5a's output bounds softened, another state and reference
    "model (15), soft output": (ge_li_lee_model(), ge_li_lee_settings("output", soft_output=True),
                                np.array([-0.4, 0.9]), -0.3, np.array([0.8, 0.7, 0.9])),
    # Example 1's robot (14), Hp = 6, input and rate bounds
    "robot (14), |u| and |du| bounds": (
        flexible_joint_robot(), nt.MPCSettings(Hp=6, Hu=2, Q=1.0, R=1e-4, u_min=-2.0, u_max=2.0,
                                               du_min=-1.5, du_max=1.5),
        np.array([0.3, -0.2, 0.25, 0.1]), 0.5, np.full(6, 1.5)),
    # a three-state system of form (2), hard output bound and rate bounds
    "form (2), hard y bound": (
        form2_example(), nt.MPCSettings(Hp=4, Hu=3, Q=[1.0, 1.0, 2.0, 2.0], R=0.05, du_min=-0.8,
                                        du_max=0.8, y_max=0.9),
        np.array([0.2, -0.3, 0.4]), -0.1, np.array([1.2, 1.2, 1.2, 1.2])),
}


@pytest.mark.parametrize("name", CASES)
def test_opti_solves_the_nlp_of_full_nmpc(cell, name):
    model, settings, x, u_prev, ref = CASES[name]
    mine = cell["exact_nmpc"](model, settings, x, u_prev, ref)
    res = FullNMPC(model, settings, tol=1e-12).step(x, u_prev, ref)
    assert res.status == "optimal"
    assert mine.shape == res.dU.shape == (settings.Hu,)
    assert np.max(np.abs(mine - res.dU)) < 1e-8, (mine, res.dU)
    free = settings.replace(u_min=None, u_max=None, du_min=None, du_max=None, y_min=None,
                            y_max=None, soft_output=False)
    unconstrained = FullNMPC(model, free, tol=1e-12).step(x, u_prev, ref).dU
    assert np.max(np.abs(unconstrained - res.dU)) > 1e-3, "no bound is active: a weak comparison"


def test_the_cells_step_is_the_models_step(cell):
    import casadi as ca
    model = form2_example()
    x, u = ca.MX.sym("x", 3), ca.MX.sym("u")
    step = ca.Function("step", [x, u], [cell["model_step"](model, x, u)])
    rng = np.random.default_rng(8)
    for _ in range(3):
        xv, uv = rng.uniform(-1, 1, 3), float(rng.uniform(-1, 1))
        got = np.asarray(step(xv, uv), float).reshape(-1)
        assert np.allclose(got, model.step(xv, uv), rtol=1e-12, atol=1e-14)
