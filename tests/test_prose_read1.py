"""Prose that says what is shown, notebooks 00-03 (issue 19, the re-read of the first four).

Each test reads a sentence of a notebook's text and checks it against what the cell beside it
computes or draws: the run the text describes is run (shorter where the claim does not depend
on the length), the table it reads is built, the dashboard it describes is drawn.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from prose_checks import markdown as _markdown

NB = Path(__file__).resolve().parents[1] / "notebooks"


def _flat(text):
    """The text with its line breaks (and the indentation of list items) as single spaces."""
    return re.sub(r"\s+", " ", text)


# -- 00 ----------------------------------------------------------------------------------------

def test_00_exercise_2_no_threshold_claimed_for_blend_1():
    """Exercise 2: with blend 0 the correction helps at a slow ω and hurts at a fast one, in every
    run; with blend 1 the closed loop is chaotic, so the text gives no ω at which it hurts: runs
    10⁻¹³ a step apart end far apart, and at one ω the correction helps in some and hurts in others."""
    from nmpc_teach.examples import ge_li_lee_plant
    from nmpc_teach.studies import example2
    text = _flat(_markdown("00-start-here.ipynb"))
    assert "does not happen" not in text and "for example 2.5" not in text
    assert "blend 1, there is no such threshold" in text
    assert "helps in some runs and hurts in others" in text and "10⁻¹³ a step" in text

    def ratio_and_y(blend, frequency, seed):   # the demo's window: 300 steps, from k = 150
        plant = ge_li_lee_plant(frequency=frequency, blend=blend, perturbation=1e-13, seed=seed)
        c = example2.compare_correction(plant, "unconstrained", 300, 150)
        return c.with_.metrics["rms_after"] / c.without.metrics["rms_after"], c.without.result.y

    for seed in (1, 2):      # blend 0: the same outcome in every run
        assert ratio_and_y(0.0, 0.5, seed)[0] < 1 < ratio_and_y(0.0, 1.5, seed)[0]
    runs = [ratio_and_y(1.0, 2.5, seed) for seed in range(1, 17)]
    ratios = [r for r, _ in runs]
    assert min(ratios) < 1 < max(ratios), ratios
    assert np.abs(runs[0][1] - runs[1][1]).max() > 0.1


def test_00_accuracy_table_has_the_columns_the_text_reads():
    from nmpc_teach.examples import systems
    from nmpc_teach.studies import predictor
    text = _flat(_markdown("00-start-here.ipynb"))
    assert "at each step of a 6-step horizon (the table gives the last exact step and the largest error at " \
           "the first inexact step and at the last)" in text
    code = json.loads((NB / "00-start-here.ipynb").read_text(encoding="utf-8"))["cells"]
    assert any("measure_accuracy(" in "".join(c["source"]) and "Hp=6" in "".join(c["source"]) for c in code)
    acc = {"linear": predictor.measure_accuracy(systems.double_integrator(), np.full(2, 0.5), u_prev=0.2,
                                                Hp=6, Hu=2)}
    cols = list(predictor.accuracy_table(acc).columns)
    assert {"paper: exact to j", "paper: max |error| at the first inexact j", "paper: max |error| at j=6"} <= set(cols)


def test_00_demo_names_its_case_menu_and_prints_several_lines():
    from nmpc_teach.dashboards.example2 import Example2Dashboard
    from nmpc_teach.examples.ge_li_lee import CASES
    text = _flat(_markdown("00-start-here.ipynb"))
    assert "Fig. 4 (*unconstrained*), Fig. 5a (*output*) and Fig. 5b (*input*)" in text
    assert {"unconstrained", "output", "input"} == set(CASES)
    assert "a few lines of numbers under it" in text and "first line under the figure gives the RMS" in text
    dash = Example2Dashboard(steps=40, start=20)
    summary = dash.update()
    lines = summary.splitlines()
    assert len(lines) > 2 and lines[0].startswith("after k=20: RMS error without")
    assert dash.full_run and "*run the full … steps* under them" in text   # the button under the sliders


# -- 01 ----------------------------------------------------------------------------------------

def test_01_eq1_table_rows_are_the_ones_the_text_names_and_read_as_text():
    from nmpc_teach.examples import systems
    from nmpc_teach.studies.predictor import eq1_linear_table
    text = _markdown("01-predictor.ipynb")
    df = eq1_linear_table(systems.double_integrator(ts=0.5), np.array([0.4, -0.2]), 0.3, 3)
    assert "row *F, j = 2* is" in text and "F, j = 2" in df.index
    assert "row *G, j = 3, p = 0* is" in text and "G, j = 3, p = 0" in df.index
    shown = list(df.index) + list(df["closed form"]) + list(df.columns)
    assert not [s for s in shown if "_" in s or "^" in s], shown
    assert df.loc["G, j = 3, p = 0", "closed form"] == "A²B" and df.loc["F, j = 1", "closed form"] == "A¹x"
    assert "`F_{" not in text and "`G_{" not in text       # maths, not TeX shown as code


def _first_inexact(errors, tol=1e-9):
    return int(np.argmax(np.asarray(errors) > tol)) + 1


def test_01_output_picks_up_the_error_one_step_later_only_in_the_x_m_minus_1_system():
    import nmpc_teach as nt
    from nmpc_teach.examples import systems
    from nmpc_teach.predictor import simulate_inputs
    text = _flat(_markdown("01-predictor.ipynb"))
    assert "y = x₁ of the system nonlinear in xₘ₋₁ picks the error up one step later" in text
    assert "at j = 4, not 3" in text and "output and state err from the same step, j = 4" in text
    rng = np.random.default_rng(3)
    first = {}
    for nonlinear_in in (2, 1):
        model, x = systems.form2_example(nonlinear_in=nonlinear_in), np.full(3, 0.5)
        pred = nt.predict(model, x, 0.2, Hp=6, Hu=2)
        err = np.zeros((6, 3))
        for _ in range(20):
            dU = rng.uniform(-1, 1, 2)
            err = np.maximum(err, np.abs(pred.states(dU) - simulate_inputs(model, x, 0.2, dU, 6)))
        first[nonlinear_in] = (_first_inexact(err.max(axis=1)), _first_inexact(err @ model.C))
    assert first[2] == (3, 4)      # state at j = 3 (in x₂), the output y = x₁ at j = 4
    assert first[1] == (4, 4)      # nonlinear in x₁ itself: the same step


def test_01_dashboard_at_scale_0_is_exact_over_the_whole_horizon():
    from nmpc_teach.dashboards.predictor import PredictorDashboard
    assert "*ΔU scale* at 0 (ΔU = 0) every predictor is exact" in _flat(_markdown("01-predictor.ipynb"))
    dash = PredictorDashboard(samples=4)
    assert dash.controls["scale"].description == "ΔU scale"
    for method in ("paper", "linearized"):
        summary = dash.update(scale=0.0, Hp=6, method=method)
        assert "exact up to j=6" in summary and "affine up to j=6" in summary, summary


# -- 02 ----------------------------------------------------------------------------------------

def test_02_prints_no_variable_names_as_labels():
    nb = json.loads((NB / "02-constrained-qp.ipynb").read_text(encoding="utf-8"))
    printed = [re.sub(r"\{[^}]*\}", "", s)      # an f-string's {expression} is code, not shown
               for c in nb["cells"] if c["cell_type"] == "code"
               for s in re.findall(r'"([^"\n]*)"', "".join(c["source"]))]
    assert not [s for s in printed if re.search(r"\b(dU|u)_[a-z]+\b|\^", s)], printed


def test_02_try_y_min_05_empties_the_polygon_and_holds_the_input_then_soft_solves():
    from nmpc_teach.dashboards.qp_plane import QPPlaneDashboard
    from nmpc_teach.examples import systems
    text = _flat(_markdown("02-constrained-qp.ipynb"))
    assert "raise `y_min` to 0.5 (the output cannot get there in one step: the polygon is empty" in text
    dash = QPPlaneDashboard(systems.double_integrator(ts=0.5), x=np.zeros(2), u_prev=0.0, reference=1.0)
    assert dash.controls["y_min"].max >= 0.5 and dash.controls["du_max"].max >= 2.0   # exercise 1's |Δu| ≤ 2

    def polygon(ax):
        return [p for p in ax.patches if p.get_label() == "feasible set of (11)"]

    hard = dash.update(y_min=0.5)
    assert not polygon(dash.axes[0]) and "EMPTY" in " ".join(t.get_text() for t in dash.axes[0].texts)
    assert "status infeasible" in hard and "input held" in hard and "u(k) = 0.0000" in hard
    soft = dash.update(y_min=0.5, soft=True)
    slack = float(re.search(r"largest slack ([0-9.e+-]+?)\.?\n", soft).group(1))
    assert "status optimal" in soft and slack > 0     # "a move with a positive slack"
    dash.update(y_min=-1.0, soft=False)
    assert polygon(dash.axes[0])


# -- 03 ----------------------------------------------------------------------------------------

def test_styled_shows_a_named_index_of_consecutive_integers():
    """``set_index("iterations")`` on 1, 2, 3 gives a RangeIndex: 03's robot table lost its
    iterations column to the rule that hides a bare 0..N position."""
    import pandas as pd
    from nmpc_teach.studies.tables import styled
    named = pd.DataFrame({"iterations": [1, 2, 3], "error": [0.4, 1e-10, 1e-10]}).set_index("iterations")
    assert isinstance(named.index, pd.RangeIndex)
    html = styled(named).to_html()
    assert "iterations" in html and re.search(r'row_heading[^>]*>\s*2\s*<', html)
    bare = styled(pd.DataFrame({"error": [0.4, 1e-10]})).to_html()
    assert "row_heading" not in bare


def test_03_robot_table_shows_the_iterations_it_compares():
    from nmpc_teach.studies.observer import observer_table
    from nmpc_teach.studies.tables import styled
    df = observer_table("robot", [{"iterations": it} for it in [1, 2, 3]], steps=40)
    html = styled(df).to_html()
    assert df.index.name == "iterations" and "iterations" in html
    heads = re.findall(r'class="row_heading[^"]*"[^>]*>\s*([^<]*?)\s*<', html)
    assert heads == ["1", "2", "3"], heads
    errors = df["max |x̂ − x|, all states"]
    assert errors.loc[1] > 1e-3 > 1e-8 > errors.loc[2]     # "exact to round-off after two, one is not enough"


def test_03_warm_start_cuts_both_ways():
    from nmpc_teach.studies.observer import observer_table
    text = _flat(_markdown("03-newton-observer.ipynb"))
    assert "A warm start cuts both ways" in text and "so the estimate diverges (errors above 10¹⁰" in text
    settings = [{"initial_guess": g, "warm_start": True} for g in (-2.0, 0.1, 2.0)]
    df = observer_table("small", settings, steps=150)     # the notebook's fast-mode length
    half = df["max |x̂ − x|, second half"]
    assert half.loc[(-2.0, True)] > 1e10 and df["max |x̂ − x|, all states"].loc[(-2.0, True)] > 1e10
    assert half.loc[(0.1, True)] < 1e-6 and half.loc[(2.0, True)] < 1e-6
    assert df["max |x̂ − x|, all states"].loc[(2.0, True)] > 1     # the far guess costs the first estimates


def test_03_dashboard_draws_the_two_panels_the_text_names():
    from nmpc_teach.dashboards.observer import ObserverDashboard
    text = _flat(_markdown("03-newton-observer.ipynb"))
    assert "left, the estimation error of each state per step (log axis)" in text
    assert "right, at the last update, the residual" in text and "(0: at the initial guess; log axis)" in text
    dash = ObserverDashboard(steps=40)
    summary = dash.update(iterations=2)
    left, right = dash.axes
    assert left.get_yscale() == right.get_yscale() == "log"
    assert left.get_xlabel() == "step $k$" and right.get_xlabel() == "Newton iteration"
    assert "residual at the last update" == right.get_title()
    xs = right.get_lines()[0].get_xdata()
    assert list(xs) == [0, 1, 2]            # iteration 0 (the guess) and one point per iteration
    assert len(summary.splitlines()) == 2   # "the lines under it"


@pytest.mark.parametrize("name", ["00-start-here.ipynb", "01-predictor.ipynb", "02-constrained-qp.ipynb",
                                  "03-newton-observer.ipynb"])
def test_text_names_no_code_formatted_tex(name):
    """A subscript written as TeX inside backticks shows its braces (`F_{i,j}`): write maths."""
    spans = [span for line in _markdown(name).splitlines() for span in line.split("`")[1::2]]
    assert not [s for s in spans if "_{" in s]


def test_00_verdicts_are_green_when_they_hold_and_red_when_not():
    import matplotlib.colors as mcolors
    import pandas as pd
    from nmpc_teach.studies import tables
    text = _flat(_markdown("00-start-here.ipynb"))
    assert "marks each claim *holds* (green) or *does not hold* (red)" in text
    html = tables.styled(pd.DataFrame({"verdict": [tables.HOLDS, tables.FAILS]}), verdicts=["verdict"]).to_html()
    colour = dict(re.findall(r"#T_\w+_(row\d)_col0[^{]*\{\s*background-color: (#[0-9a-f]{6})", html))
    r, g, b = mcolors.to_rgb(colour["row0"])
    assert g > r and g > b                      # holds: green
    r, g, b = mcolors.to_rgb(colour["row1"])
    assert r > g and r > b                      # does not hold: red


def test_03_more_rows_lower_the_condition_and_noise_hits_x4_most():
    from nmpc_teach.studies.observer import observer_table
    text = _flat(_markdown("03-newton-observer.ipynb"))
    assert "the condition number falls as $N$ grows" in text and "amplified most on $x_4$" in text
    by_N = observer_table("robot", [{"N": N, "iterations": 4} for N in (4, 5, 6, 8)], steps=40)
    cond = by_N["median cond(∂H/∂x)"].to_numpy()
    assert np.all(np.diff(cond) < 0), cond
    noisy = observer_table("robot", [{"iterations": 2, "noise": n} for n in (1e-6, 1e-4)], steps=40)
    per_state = noisy[[f"max |x̂{i} − x{i}|" for i in range(1, 5)]].to_numpy()
    assert np.all(per_state.argmax(axis=1) == 3)
    assert per_state[1, 3] / per_state[0, 3] == pytest.approx(100, rel=0.2)   # linear in the noise
