"""Prose that says what is shown, notebooks 04-07 (issue 19, item 4): the rows, columns,
colours and controls the text names are those of the outputs beside it.

Style of ``tests/test_notebook_prose.py``: each test builds the (short) output the text
describes and checks the fact the text states about it, next to the sentence that states it.
"""

import re

import matplotlib.colors as mcolors
import pytest

from nmpc_teach.studies import plots
from prose_checks import cells as _cells, markdown as _markdown, lines as _lines

BLUE, VERMILLION, GREEN = plots.COLORS[:3]


def _code_cell(name, needle):
    hits = ["".join(c["source"]) for c in _cells(name)
            if c["cell_type"] == "code" and needle in "".join(c["source"])]
    assert len(hits) == 1, f"{len(hits)} code cells of {name} contain {needle!r}"
    return hits[0]


def _hex(line):
    with plots.style():
        return mcolors.to_hex(line.get_color())


# -- 04 -----------------------------------------------------------------------------------

def test_04_guard_table_numbers_the_rows_as_the_text_reads_them():
    from nmpc_teach.studies.correction import guard_table
    text = _markdown("04-past-information-correction.ipynb")
    table = guard_table(floors=(0.1, None), residual=-4.0, u=1.0)   # the notebook's call
    assert table["guarded rows"].tolist() == ["2", "none"]           # row 2, as Δf₂ is named
    assert "`guarded rows` column numbers the state rows" in text and "row 2 is the one" in text
    floor, none = table.iloc[0], table.iloc[1]
    assert "whole residual $-4$ into $\\Delta f_2$ (input gain 1)" in text
    assert floor["Δf₂"] == pytest.approx(-4.0) and floor["corrected input gain"] == pytest.approx(1.0)
    assert "$\\Delta f_2 = -2$ and the input gain $-1$" in text
    assert none["Δf₂"] == pytest.approx(-2.0) and none["corrected input gain"] == pytest.approx(-1.0)


def test_04_estimates_table_last_two_columns_are_the_largest_errors():
    from nmpc_teach.studies.correction import estimates_table
    text = _markdown("04-past-information-correction.ipynb")
    assert "in its last two columns, the larger of the two rows' errors" in text
    table = estimates_table((1, 2), steps=40)
    assert list(table.columns[-2:]) == ["max |Δf − true|", "max |Δg − true|"]


# -- 05 -----------------------------------------------------------------------------------

def test_05_dashboard_has_the_controls_and_lines_the_text_names():
    import ipywidgets as widgets
    from nmpc_teach.dashboards.robot import RobotDashboard
    text = _markdown("05-example1-flexible-joint-robot.ipynb")
    assert "$\\log_{10} Q$ and $\\log_{10} R$, and a checkbox for the observer" in text
    dash = RobotDashboard(steps=20)
    labels = {k: c.description for k, c in dash.controls.items()}
    assert labels["log_Q"] == "log10 Q" and labels["log_R"] == "log10 R"
    assert isinstance(dash.controls["observer"], widgets.Checkbox)
    assert f"(\"run the full {dash.full_run['steps']} steps\")" in text
    assert dash._full_run_widgets()[0].children[0].description == "run the full 6000 steps"
    numbers = dash.update()
    assert "Top: the link angle and the reference (black dotted); bottom: the torque" in text
    top, bottom = dash.axes
    ref = _lines(dash.fig)["reference $r$"]
    assert ref in top.get_lines() and _hex(ref) == "#000000" and ref.get_linestyle() == ":"
    assert "torque" in bottom.get_ylabel()
    for what in ("RMS error", "max error", "u in [", "max |Δu|", "spectral radius"):
        assert what in numbers, what
    assert re.search(r"RMS error \S+ rad, max error \S+ rad, u in \[.*\] N m, max \|Δu\| \S+ N m", numbers)


def test_05_runs_table_has_the_move_columns_the_text_compares():
    from nmpc_teach.examples import robot_settings
    from nmpc_teach.studies.example1 import run_example1, runs_table
    text = _markdown("05-example1-flexible-joint-robot.ipynb")
    assert "compare the max $|\\Delta u|$ and $\\Sigma|\\Delta u|$ columns of the observer and " \
           "full-state rows" in text and "observer and full-state lines" not in text
    table = runs_table({"a": run_example1(30, settings=robot_settings(Hp=6, R=1e-3), observer=False)})
    assert {"max |Δu| [N·m]", "Σ|Δu| [N·m]"} <= set(table.columns)


# -- 06 -----------------------------------------------------------------------------------

def test_06_zoom_draws_the_runs_in_the_colours_the_text_gives():
    from nmpc_teach.studies import input_signal
    from nmpc_teach.studies.example2 import run_example2
    name = "06-example2-model-correction.ipynb"
    text = _markdown(name)
    assert ("blue the corrected run and vermillion the uncorrected one, as in the figures above, "
            "green the nominal plant, grey dashed the bounds") in text
    source = _code_cell(name, "input_zoom_figure")
    call = source[source.index("input_zoom_figure"):]
    labels = re.findall(r'"([^"]+)":\s*(?:runs5b|nominal_run)\b', call)   # in the cell's order
    assert len(labels) == 3, labels
    res = run_example2(None, "input", True, 40, 10).result
    fig = input_signal.input_zoom_figure({label: res for label in labels}, (10, 30))
    lines = _lines(fig)
    expected = {"corrected": BLUE, "no correction": VERMILLION, "nominal": GREEN}
    for label in labels:
        colour = next(c for key, c in expected.items() if key in label)
        assert _hex(lines[label]) == mcolors.to_hex(colour), label
    bound = next(v for k, v in lines.items() if "bounds" in k)
    assert _hex(bound) == mcolors.to_hex(plots.BOUND["color"]) and bound.get_linestyle() == "--"


def test_06_dashboard_controls_are_the_ones_the_text_names():
    import ipywidgets as widgets
    from nmpc_teach.dashboards.example2 import Example2Dashboard
    text = _markdown("06-example2-model-correction.ipynb")
    assert "the $x_1x_2$ term on or off" in text and "the $x_1x_2$ factor," not in text
    assert "(`unconstrained`: Fig. 4, `output`: Fig. 5a, `input`: Fig. 5b)" in text
    dash = Example2Dashboard(steps=40, start=20)
    assert isinstance(dash.controls["product_factor"], widgets.Checkbox)
    assert tuple(dash.controls["case"].options) == ("unconstrained", "output", "input")
    button = dash._full_run_widgets()[0].children[0].description
    assert f"(\"{button}\") runs the paper's length once, correction from $k = " \
           f"{dash.full_run['start']}$" in text and button == "run the full 1500 steps"
    numbers = dash.update()
    assert "prints the RMS error and the largest violation" in text and "ρ" in numbers
    for what in ("RMS error without", "largest violation of −0.1 ≤ y ≤ 0.5", "max |x₁|", "guard fired"):
        assert what in numbers, what


def test_06_sweep_verdicts_are_printed_not_typed():
    """The plant study's and the H_h study's findings are printed by their cells (computed
    when the sweeps run), and the text points at those lines instead of typing them."""
    from nmpc_teach.studies import mismatch
    name = "06-example2-model-correction.ipynb"
    text = _markdown(name)
    assert "helps strongly when the mismatch is additive and slowly varying" not in text
    assert "mismatch.helps_summary" in _code_cell(name, "mismatch_study(")
    assert "mismatch.horizon_summary" in _code_cell(name, "horizon_study(\n            ge_li_lee_plant")
    rows = [mismatch.MismatchRow("a", "unconstrained", 0.1, 1.0, 0.2, 0.2, 0.0, 0.0, 1.0, 1.0),
            mismatch.MismatchRow("b", "unconstrained", 2.0, 1.0, 1.5, 1.5, 0.0, 0.0, 1.0, 1.0),
            mismatch.MismatchRow("a", "output", 0.1, 1.0, 0.2, 0.2, 0.3, 0.1, 1.0, 1.0)]
    lines = mismatch.helps_summary(rows)
    assert "helps (ratio < 1): a" in lines[0] and "hurts (ratio ≥ 1): b" in lines[0]
    assert "output" in lines[1] and "lower with correction: a" in lines[1]
    H = mismatch.HorizonRow
    m = lambda rms, guarded: {"rms_after": rms, "guarded": guarded}   # noqa: E731
    studies = {"p": [H(1, False, m(0.3, 0)), H(1, True, m(0.2, 0)), H(2, False, m(0.5, 700)),
                     H(5, False, m(0.4, 600))]}
    (line,) = mismatch.horizon_summary(studies)
    assert "with Hh=1 0.3; lower: Hh=1 bias-only 0.2; higher: Hh=2 0.5 | Hh=5 0.4" in line
    assert "guard firings with Hh ≥ 2: 600 to 700 steps" in line
    assert all(len(x) <= 100 for x in line.splitlines())
    with pytest.raises(ValueError, match="no Hh = 1"):
        mismatch.horizon_summary({"p": studies["p"][2:]})


# -- 07 -----------------------------------------------------------------------------------

def test_07_times_are_measured_not_typed():
    text = _markdown("07-linear-mpc-comparison.ipynb")
    assert "0.05–0.1 s" not in text and "shows the ratio at $H_p = 6$" not in text
    assert "the table's last column gives each controller's time per step, the summary table " \
           "at the end their ratio" in text
    from nmpc_teach.studies import linear_comparison as lc
    cmp = lc.example2_comparison(3, case="unconstrained", y_op=0.5)
    assert lc.comparison_table({"x": cmp}).columns[-1] == "time per step [ms]"
    assert lc.summary_table({"x": cmp}).columns[-1].startswith("time per step, python-control / ours")


def test_05_the_sampled_zero_is_eulers_image_of_a_minimum_phase_continuous_zero():
    """05's "Why it does not track": the zero far outside the unit circle comes from forward
    Euler (z = 1 + ts s) applied to the continuous plant's zero at s = -k/d, which is in the
    left half plane. Checked on the continuous linearisation recovered from (14) itself."""
    import numpy as np
    import scipy.linalg
    from nmpc_teach.analysis import transmission_zeros
    from nmpc_teach.examples import linearized_robot
    from nmpc_teach.examples.robot import ROBOT_TABLE_I as p
    text = " ".join(_markdown("05-example1-flexible-joint-robot.ipynb").split())
    assert "$s = -k/d$" in text and "minimum phase" in text and "$z = 1 + t_s s$" in text
    ts = 0.01
    lin = linearized_robot(0.0, ts=ts)
    A, B, C = (lin.A - np.eye(4)) / ts, lin.B.reshape(4, 1) / ts, lin.C.reshape(1, 4)   # (14) = Euler
    M = np.block([[A, B], [C, np.zeros((1, 1))]])
    N = np.block([[np.eye(4), np.zeros((4, 1))], [np.zeros((1, 5))]])
    s = scipy.linalg.eigvals(M, N)
    s = s[np.isfinite(s)]
    assert s.size == 1 and abs(s[0].imag) < 1e-9 and s[0].real < 0           # minimum phase
    assert np.isclose(s[0].real, -p.k / p.d, rtol=1e-9)
    (z,) = transmission_zeros(lin)
    assert np.isclose(z.real, 1 + ts * s[0].real, rtol=1e-9) and abs(z) > 1      # Euler's image, outside
