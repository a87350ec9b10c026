"""Notebook 01's "build it" cell and its function exercise (issue 28).

The build-it cell (id ``build-it-01``) writes Ψ and Ω of eq. (5) by the recursion of the
eq. (1) terms in plain numpy; its functions, run here without the rest of the notebook,
must give ``nt.predict``'s Ψ and Ω to 1e-8 on three systems the cell does not use.

Exercise 4 asks for ``my_psi_omega``. Its hidden test (the key's source, run through the
autograder's own test file) gives the key's solution and its equivalent full marks, the
stub zero with a message, and zero to a function that returns this notebook's own numbers
(it passes the notebook's visible check, so it cannot be one of the key's ``wrongs``).
"""

import ast
from pathlib import Path

import numpy as np
import pytest

import build_it_checks as checks
import nmpc_teach as nt
from key_for_tests import EXERCISES
from nmpc_teach.examples import systems
from systems_for_tests import form2_nonlinear_in_xm1, model15, random_linear, robot_like

NB = Path(__file__).resolve().parents[1] / "notebooks" / "01-predictor.ipynb"
NAME = NB.name
EXERCISE = next(e for e in EXERCISES if e.notebook == NAME and e.cell_id == "ex4-my-psi-omega")


def cell_source(cell_id):
    """The source of the notebook's cell ``cell_id``."""
    return checks.cell_source(NB, cell_id)


def definitions(cell_id, **namespace):
    """The imports and ``def`` blocks of a cell, executed (nothing else of the cell runs)."""
    return checks.definitions(cell_source(cell_id), cell_id, **namespace)


function = checks.function


def grade(fn, name="my_psi_omega"):
    """The autograder's hidden test of exercise 4 on ``fn``: ``(score, possible, messages)``."""
    return checks.grade(NAME, EXERCISE, fn, name)


# ---------------------------------------------------------------------------------- build it

CASES = [  # (model, x, u(k-1), Hp, Hu): none of them is the notebook's
    (random_linear(11, m=4), np.array([0.3, -1.2, 0.7, 0.1]), -0.4, 7, 3),
    (robot_like(ts=0.05), np.array([0.9, -0.3, 1.1, 0.4]), 0.8, 5, 5),
    (form2_nonlinear_in_xm1(), np.array([-0.6, 0.2, 1.3]), 0.25, 4, 1),
    (model15(), np.array([1.1, -0.7]), -0.3, 6, 2),
]


@pytest.mark.parametrize("model, x, u_prev, Hp, Hu", CASES, ids=lambda v: getattr(v, "name", None))
def test_the_cells_recursion_is_the_packages_predictor(model, x, u_prev, Hp, Hu):
    ns = definitions("build-it-01")
    Psi, Omega = ns["psi_omega"](model, x, u_prev, Hp, Hu)
    want = nt.predict(model, x, u_prev, Hp, Hu)
    assert Psi.shape == want.Psi.shape and Omega.shape == want.Omega.shape
    np.testing.assert_allclose(Psi, want.Psi, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(Omega, want.Omega, rtol=1e-8, atol=1e-10)


def test_the_cells_eq1_terms_are_the_closed_form_of_a_linear_system():
    """For x(k+1) = A x + B u: F_{.,j} = A^j x(k) and G_{.,j,p} = A^(j-1-p) B (section 2)."""
    model, x = random_linear(4, m=3), np.array([0.5, -0.2, 1.0])
    F, G = definitions("build-it-01")["eq1_terms"](model, x, 0.3, 5)
    A, B = model.A, model.B
    for j in range(1, 6):
        np.testing.assert_allclose(F[j - 1], np.linalg.matrix_power(A, j) @ x, atol=1e-12)
        for p in range(j):
            np.testing.assert_allclose(G[j - 1][p], np.linalg.matrix_power(A, j - 1 - p) @ B, atol=1e-12)


def test_the_cells_input_map_is_eqs_3_4():
    from nmpc_teach.predictor import input_map
    ns = definitions("build-it-01")
    for Hp, Hu in [(1, 1), (4, 1), (5, 3), (6, 6)]:
        np.testing.assert_array_equal(ns["input_map"](Hp, Hu), input_map(Hp, Hu))


def test_the_cell_prints_one_line_of_differences_and_uses_no_package_predictor_in_its_functions():
    source = cell_source("build-it-01")
    tree = ast.parse(source)
    defs = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert [d.name for d in defs] == ["input_map", "eq1_terms", "psi_omega"]
    body = "\n".join(ast.get_source_segment(source, d) for d in defs)
    assert "nt." not in body and "predict" not in body.replace("nt.predict", "")
    assert source.count("print(") == 1 and "nt.predict" in source


# ---------------------------------------------------------------------------------- exercise 4

def test_the_solution_and_the_equivalent_answer_score_full_marks():
    for answer in (EXERCISE.right, *EXERCISE.equivalent):
        score, possible, messages = grade(function(answer["my_psi_omega"], "my_psi_omega"))
        assert score == possible > 0, messages


def test_the_stub_scores_zero_and_says_to_write_it():
    stub = function(cell_source(EXERCISE.cell_id), "my_psi_omega")
    with pytest.raises(NotImplementedError):
        stub(systems.double_integrator(0.5), np.zeros(2), 0.0, 2, 1)
    score, possible, messages = grade(stub)
    assert score == 0 < possible
    assert any("my_psi_omega raises NotImplementedError: write it first" in m for m in messages), messages


def test_a_function_that_returns_the_notebooks_numbers_scores_zero():
    """The cheat passes the notebook's visible check (the four systems at x = 0.5, u(k−1) = 0.2,
    Hp = 4, Hu = 2) and fails the hidden systems."""
    shown = {  # the notebook's four systems, as its cell of section 1 builds them
        "linear": systems.double_integrator(ts=0.5),
        "form (2), nonlinear in xₘ₋₁": systems.form2_example(nonlinear_in=2),
        "form (2), nonlinear in x₁": systems.form2_example(nonlinear_in=1),
        "model (15)": nt.examples.ge_li_lee_model(),
    }
    stored = {}
    for model in shown.values():
        pred = nt.predict(model, np.full(model.m, 0.5), 0.2, Hp=4, Hu=2)
        fingerprint = tuple(np.round(model.step(np.full(model.m, 0.5), 0.2), 12))
        stored[fingerprint] = (pred.Psi.copy(), pred.Omega.copy())

    def cheat(model, x, u_prev, Hp, Hu):
        fingerprint = tuple(np.round(model.step(np.full(model.m, 0.5), 0.2), 12))
        return stored.get(fingerprint, next(iter(stored.values())))

    for model in shown.values():     # what the visible check compares: all equal
        want = nt.predict(model, np.full(model.m, 0.5), 0.2, Hp=4, Hu=2)
        Psi, Omega = cheat(model, np.full(model.m, 0.5), 0.2, 4, 2)
        assert np.array_equal(Psi, want.Psi) and np.array_equal(Omega, want.Omega)
    score, possible, messages = grade(cheat)
    assert score == 0 < possible and any("is wrong on" in m or "has shape" in m for m in messages), messages


def test_the_hidden_test_uses_systems_the_notebook_never_shows():
    source = EXERCISE.test
    assert "default_rng(2026)" in source and "ge_li_lee" not in source and "form2_example" not in source
    assert "def test_exercise_4(my_psi_omega):" in source      # only the answer, no notebook names
