"""Notebook 02's "build it" cell and its function exercise (issue 28).

The build-it cell (id ``build-it-02``) writes the QP of (7)-(11) as a cvxpy ``Problem`` (the
variable ΔU, the cost (7), the rows (8)-(10), the soft slack); its function, run here without
the rest of the notebook, must give the ΔU of ``NMPC(backend="cvxpy")`` and of DAQP (the
default backend) to 1e-8 on three systems and settings the cell does not use.

Exercise 4 asks for ``my_stacked_constraints`` (the rows of (11)). Its hidden test (the key's
source, run through the autograder's own test file) gives the key's solution and its
equivalent full marks, the stub zero with a message, and zero to a function that returns this
notebook's own rows (it passes the visible check, so it cannot be one of the key's ``wrongs``).
Exercise 1's visible check no longer computes the active set in the cell: the study's
``check_active_rows`` does, and says what is off without naming the rows.
"""

import ast
from pathlib import Path

import numpy as np
import pytest

import build_it_checks as checks
import nmpc_teach as nt
from nmpc_teach import qp
from key_for_tests import EXERCISES
from nmpc_teach.examples import systems
from nmpc_teach.studies.qp_plane import check_active_rows, default_plane_settings
from systems_for_tests import model15, random_linear, robot_like

NB = Path(__file__).resolve().parents[1] / "notebooks" / "02-constrained-qp.ipynb"
NAME = NB.name
EXERCISE = next(e for e in EXERCISES if e.notebook == NAME and e.cell_id == "ex4-my-stacked-constraints")
TIGHT = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12}


def cell_source(cell_id):
    """The source of the notebook's cell ``cell_id``."""
    return checks.cell_source(NB, cell_id)


def definitions(cell_id, **namespace):
    """The imports and ``def`` blocks of a cell, executed (nothing else of the cell runs)."""
    return checks.definitions(cell_source(cell_id), cell_id, **namespace)


function = checks.function


def grade(fn, name="my_stacked_constraints"):
    """The autograder's hidden test of exercise 4 on ``fn``: ``(score, possible, messages)``."""
    return checks.grade(NAME, EXERCISE, fn, name)


# ---------------------------------------------------------------------------------- build it

CASES = [  # (model, settings, x, u(k-1), reference): none of them is the notebook's
    (random_linear(7, m=3), nt.MPCSettings(Hp=8, Hu=3, Q=2.0, R=0.05, u_min=-0.4, u_max=0.6,
                                           du_min=-0.2, du_max=0.25, y_min=-0.3, y_max=0.8),
     np.array([0.5, -0.4, 0.2]), 0.1, 1.0),
    (robot_like(ts=0.05), nt.MPCSettings(Hp=6, Hu=2, Q=1000.0, R=100.0, u_min=-2.0, u_max=2.0,
                                         du_max=0.004), np.array([0.2, 0.0, 0.1, 0.0]), 0.3, 0.8),
    (model15(), nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1, y_min=-0.1, y_max=0.2, soft_output=True),
     np.array([0.1, 0.6]), 0.0, 0.5),         # x2 = y = 0.6 already above y_max: only soft is feasible
]


@pytest.mark.parametrize("model, st, x, u_prev, r", CASES, ids=lambda v: getattr(v, "name", None))
def test_the_cells_cvxpy_problem_gives_the_packages_move(model, st, x, u_prev, r):
    ns = definitions("build-it-02")
    pred = nt.predict(model, x, u_prev, st.Hp, st.Hu)
    ref = np.full(st.Hp, r)
    problem, dU = ns["qp_problem"](pred.CPsi, pred.COmega, u_prev, ref, st)
    problem.solve(solver="CLARABEL", **TIGHT)
    assert problem.status == "optimal"
    cvx = nt.NMPC(model, st, backend="cvxpy", solver_options=TIGHT).step(x, u_prev, ref)
    daqp = nt.NMPC(model, st).step(x, u_prev, ref)
    assert cvx.status == daqp.status == "optimal"
    np.testing.assert_allclose(dU.value, cvx.dU, rtol=0, atol=1e-8)
    np.testing.assert_allclose(dU.value, daqp.dU, rtol=0, atol=1e-8)
    A, b = qp.stacked_constraints(st.replace(soft_output=False), pred, u_prev)
    if not st.soft_output:         # the optimum is a point of (11), some rows active
        assert np.all(A @ dU.value <= b + 1e-8) and np.any(A @ dU.value > b - 1e-7)


def test_the_cells_hard_problem_is_infeasible_where_the_package_says_so():
    ns = definitions("build-it-02")
    model, st = systems.double_integrator(ts=0.5), default_plane_settings(y_min=0.5)
    pred = nt.predict(model, np.zeros(2), 0.3, st.Hp, st.Hu)
    problem, _ = ns["qp_problem"](pred.CPsi, pred.COmega, 0.3, np.ones(st.Hp), st)
    problem.solve(solver="CLARABEL")
    assert problem.status == "infeasible" == nt.NMPC(model, st).step(np.zeros(2), 0.3, np.ones(st.Hp)).status


def test_the_cell_writes_the_problem_itself_and_prints_one_line():
    source = cell_source("build-it-02")
    tree = ast.parse(source)
    (fn,) = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    body = ast.get_source_segment(source, fn)
    assert fn.name == "qp_problem" and "nt." not in body and "qp." not in body
    for piece in ("cp.Variable", "cp.Problem", "cp.Minimize", "nonneg=True", "soft_penalty"):
        assert piece in body, piece
    assert source.count("print(") == 1 and 'backend=backend' in source


# ---------------------------------------------------------------------------------- exercise 4

def test_the_solution_and_the_equivalent_answer_score_full_marks():
    for answer in (EXERCISE.right, *EXERCISE.equivalent):
        score, possible, messages = grade(function(answer["my_stacked_constraints"], "my_stacked_constraints"))
        assert score == possible > 0, messages


def test_the_stub_scores_zero_and_says_to_write_it():
    stub = function(cell_source(EXERCISE.cell_id), "my_stacked_constraints")
    score, possible, messages = grade(stub)
    assert score == 0 < possible
    assert any("my_stacked_constraints raises NotImplementedError: write it first" in m for m in messages)


def test_a_function_that_returns_the_notebooks_rows_scores_zero():
    """The cheat returns the rows of the notebook's three settings (looked up by their horizons
    and bounds), so the visible check passes; the hidden settings fail it."""
    model, x = systems.double_integrator(ts=0.5), np.zeros(2)
    shown = [(default_plane_settings(Hp=5), 0.0), (default_plane_settings(y_min=0.5), 0.3),
             (nt.MPCSettings(Hp=10, Hu=2, Q=1.0, R=0.1, u_min=-1, u_max=1, du_min=-0.3, du_max=0.3), 0.2)]

    def key(st, up):
        return (st.Hp, st.Hu, st.u_min, st.u_max, st.du_min, st.du_max, st.y_min, st.y_max, up)

    stored = {key(st, up): qp.stacked_constraints(st, nt.predict(model, x, up, st.Hp, st.Hu), up)
              for st, up in shown}

    def cheat(st, CPsi, COmega, u_prev):
        return stored.get(key(st, u_prev), next(iter(stored.values())))

    for st, up in shown:                # the visible check's comparisons: all equal
        A, b = qp.stacked_constraints(st, nt.predict(model, x, up, st.Hp, st.Hu), up)
        got = cheat(st, None, None, up)
        assert np.array_equal(got[0], A) and np.array_equal(got[1], b)
    score, possible, messages = grade(cheat)
    assert score == 0 < possible and any("shape" in m or "is wrong" in m for m in messages), messages


def test_the_hidden_test_uses_settings_the_notebook_never_shows():
    assert "default_rng(2026)" in EXERCISE.test and "default_plane_settings" not in EXERCISE.test
    assert "def test_exercise_4(my_stacked_constraints):" in EXERCISE.test


# ---------------------------------------------------------------------------------- exercise 1

def test_exercise_1s_check_names_wrong_labels_and_counts_missing_ones_without_naming_them():
    model, st = systems.double_integrator(ts=0.5), default_plane_settings(du_min=-2.0, du_max=2.0)
    args = (model, st, np.zeros(2), 0.0, 1.0)
    assert check_active_rows(*args, ["u(k) ≤ 1", "y(k+5) ≤ 1.2"]) == (True, "")
    ok, message = check_active_rows(*args, [])
    assert not ok and message == "2 active rows missing (an input bound (8), an output bound (9))"
    assert "u(k)" not in message and "y(k+5)" not in message
    ok, message = check_active_rows(*args, ["u(k)<=1", "du(k) <= 2"])
    assert not ok and message == "not active at the optimum: du(k) <= 2; 1 active row missing (an output bound (9))"
    source = cell_source("ce1c96e3")
    assert "check_active_rows" in source and "plane_solution" not in source and ".active" not in source
