"""Notebook 05's "Build it" cell and its function exercise (issue 28).

The cell writes the receding-horizon loop (plant, observer, NMPC, hold when there is no
estimate or no solution). Its function is run here (only the cell's imports and ``def``
blocks) on three systems and settings the notebook does not show, against
:func:`nmpc_teach.simulate`: the same inputs, to 1e-8 (exact: the same blocks in the same
order). Exercise 4's key: the solution scores full marks on the hidden test, the stub zero
with a message, and a function that returns the notebook's own inputs scores zero.
"""

import contextlib
import io
from pathlib import Path

import numpy as np
import pytest

import build_it_checks as checks
import nmpc_teach as nt
from key_for_tests import KEY

for_notebook = KEY.for_notebook
from nmpc_teach.examples import ge_li_lee_model, ge_li_lee_settings
from nmpc_teach.examples.systems import double_integrator, small_strict_feedback
from systems_for_tests import robot_like

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "05-example1-flexible-joint-robot.ipynb"
CELL = "build-it-loop"


def cell_source(cell_id=CELL):
    return checks.cell_source(NOTEBOOK, cell_id)


def definitions(source):
    """A namespace holding the cell's imports and functions (nothing else of it is run)."""
    return checks.definitions(source, CELL)


@pytest.fixture(scope="module")
def cell():
    return definitions(cell_source())


def _cases():
    """(plant, model, settings, steps, reference, x0): three loops with an observer."""
    m2, m3, rl = ge_li_lee_model(), small_strict_feedback(), robot_like()
    return [
        (m2.corrected([0.05, -0.02], [0.0, 0.2]), m2, ge_li_lee_settings("output"), 40,
         0.5 * np.sin(np.arange(60) / 7.0), [0.1, 0.1]),
        (m3, m3, nt.MPCSettings(Hp=4, Hu=2, Q=1.0, R=0.1, u_min=-0.4, u_max=0.4, du_max=0.1), 40,
         0.3 * np.cos(np.arange(60) / 4.0), [0.05, -0.1, 0.0]),
        (rl, rl, nt.MPCSettings(Hp=6, Hu=3, Q=10.0, R=0.1, y_max=0.2), 30, np.full(50, 0.5), np.zeros(4)),
    ]


@pytest.mark.parametrize("index", range(3))
def test_the_cells_loop_gives_the_inputs_of_simulate(cell, index):
    plant, model, s, steps, r, x0 = _cases()[index]
    ours = cell["closed_loop"](plant, nt.NMPC(model, s), nt.NewtonObserver(model), r, steps, x0)
    res = nt.simulate(plant, nt.NMPC(model, s), r, steps, x0, observer=nt.NewtonObserver(model))
    assert ours.shape == res.u.shape
    np.testing.assert_allclose(ours, res.u, rtol=1e-8, atol=1e-10)
    assert res.status[0] == "observer-startup"          # the loop held while the observer started


def test_the_cells_loop_holds_where_the_qp_is_infeasible(cell):
    di = double_integrator(0.1)                         # 07's exercise 2: cannot brake in time
    s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.01, du_min=-0.1, du_max=0.1, y_max=1.0)
    ours = cell["closed_loop"](di, nt.NMPC(di, s), nt.NewtonObserver(di), np.ones(40), 30, [0.0, 0.0])
    res = nt.simulate(di, nt.NMPC(di, s), np.ones(40), 30, [0.0, 0.0], observer=nt.NewtonObserver(di))
    infeasible = res.status == "infeasible"
    assert infeasible.any()
    np.testing.assert_allclose(ours, res.u, rtol=1e-8, atol=1e-10)
    assert np.all(np.diff(ours)[infeasible[1:]] == 0)   # held


def test_the_cell_prints_one_comparison_line_at_round_off():
    from nmpc_teach.examples import flexible_joint_robot, robot_reference, robot_settings
    namespace = {"model": flexible_joint_robot(0.01), "paper": robot_settings(),
                 "robot_reference": robot_reference}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(cell_source(), namespace)
    (line,) = out.getvalue().splitlines()
    assert line.startswith("max |u (our loop) − u (nt.simulate)| over 100 steps = ") and len(line) <= 100
    assert float(line.rsplit("= ", 1)[1]) < 1e-12


# -- exercise 4: the key -----------------------------------------------------------------

(EXERCISE,) = [e for e in for_notebook(NOTEBOOK.name) if e.name == "exercise_4"]


def _function(source):
    namespace = {"np": np, "nt": nt}
    exec(source, namespace)
    return namespace["my_closed_loop"]


def _hidden(fn):
    namespace = {}
    exec(EXERCISE.test, namespace)
    namespace["test_exercise_4"](fn)


def test_the_solution_and_the_equivalent_score_full_marks():
    _hidden(_function(EXERCISE.right["my_closed_loop"]))
    for values in EXERCISE.equivalent:
        _hidden(_function(values["my_closed_loop"]))


def test_the_stub_scores_zero_with_a_message():
    stub = definitions(cell_source("ex4-closed-loop"))["my_closed_loop"]
    with pytest.raises(AssertionError, match="raises NotImplementedError: write it first"):
        _hidden(stub)


def test_the_wrong_functions_score_zero():
    for values, _ in EXERCISE.wrongs:
        with pytest.raises(AssertionError):
            _hidden(_function(values["my_closed_loop"]))


def test_a_function_returning_the_notebooks_own_inputs_scores_zero():
    from nmpc_teach.correction import PastInformationCorrection
    from nmpc_teach.examples import flexible_joint_robot, robot_reference, robot_settings
    from nmpc_teach.examples.robot import RobotParameters
    model = flexible_joint_robot(0.01)
    heavier = flexible_joint_robot(0.01, RobotParameters(m_p=1.5))
    s16 = robot_settings(Hp=16)
    own = {}
    for steps, observe in ((100, True), (30, False)):   # the visible check's two runs
        own[steps] = nt.simulate(heavier, nt.NMPC(model, s16), robot_reference(steps, extra=17), steps,
                                 np.zeros(4), observer=nt.NewtonObserver(model) if observe else None,
                                 correction=PastInformationCorrection(model, Hh=2, start=20)).u

    def cheat(plant, mpc, reference, steps, x0, observer=None, correction=None):
        return own.get(steps, own[100][:steps])

    with pytest.raises(AssertionError):
        _hidden(cheat)


def test_the_hidden_test_meets_infeasible_steps_where_the_input_is_held():
    solution = _function(EXERCISE.right["my_closed_loop"])
    failures = []

    def spy(plant, mpc, reference, steps, x0, observer=None, correction=None):
        original, count = mpc.step, [0]

        def step(*args, **kwargs):
            res = original(*args, **kwargs)
            count[0] += not res.ok
            return res

        mpc.step = step
        out = solution(plant, mpc, reference, steps, x0, observer, correction)
        failures.append(count[0])
        return out

    _hidden(spy)
    assert len(failures) == 3 and failures[-1] > 0, failures
