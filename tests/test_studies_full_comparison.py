"""Notebook 08's study: do-mpc behind our contract, the comparisons, the table and the figure."""

import numpy as np
import pytest

from figure_checks import figure_problems
import nmpc_teach as nt
from nmpc_teach.studies import plots
from nmpc_teach.studies import full_comparison as fc
from systems_for_tests import model15


def test_example2_comparison_and_table():
    cmp = fc.example2_comparison(40, plant="printed", correct=True, case="input", iterations=(2,))
    names = [r.name for r in cmp.rows]
    assert names == [fc.PAPER, fc.iterated(2), fc.FULL, fc.DO_MPC]
    assert all(np.all(np.abs(res.u) <= 0.5 + 1e-9) for res in cmp.runs.values())
    table = fc.table({"Example 2": cmp})
    assert list(table["controller"]) == names
    assert table.loc[0, "time / paper's QP [×]"] == pytest.approx(1.0)
    speed = fc.speed_table({"Example 2": cmp})
    assert set(speed.index) == set(names[1:])
    with pytest.raises(ValueError, match="plant"):
        fc.example2_comparison(10, plant="nope")


def test_comparison_figure_labels_every_axis():
    cmp = fc.example1_comparison(20, iterations=(), do_mpc_too=False)
    fig = fc.comparison_figure(cmp.runs, "Example 1", unit="rad")
    for ax in fig.axes:
        assert ax.get_ylabel()
    assert fig.axes[-1].get_xlabel()
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "reference r" in labels and fc.PAPER in labels and fc.FULL in labels
    plots.png(fig)
    assert figure_problems(fig) == []


def test_every_figure_draws_each_controller_in_its_one_style():
    from matplotlib.colors import to_hex
    cmp = fc.example2_comparison(12, "nominal", False, start=4, iterations=(2, 5), do_mpc_too=False)
    expected = {fc.PAPER: (plots.COLORS[0], "-"), fc.FULL: ("black", "--"),
                fc.iterated(2): (plots.COLORS[3], "-."), fc.iterated(5): (plots.COLORS[4], "-.")}
    two = fc.comparison_figure(cmp.runs, "Example 2")
    diff = fc.comparison_figure(cmp.runs, "Example 2", relative_to=fc.FULL)
    for fig, label in ((two, lambda n: n), (diff, lambda n: n if n == fc.FULL else f"{n} − {fc.FULL}")):
        lines = {ln.get_label(): ln for ax in fig.axes for ln in ax.get_lines()}
        for name, (colour, ls) in expected.items():
            ln = lines[label(name)]
            assert (to_hex(ln.get_color()), ln.get_linestyle()) == (to_hex(colour), ls), name
    assert fc.line_style(fc.DO_MPC) == (plots.COLORS[1], ":")


def test_the_switch_on_is_drawn_in_both_panels_as_the_text_of_notebook_08_says():
    from matplotlib.colors import to_hex
    from prose_checks import markdown
    cmp = fc.example2_comparison(12, "printed", True, start=4, iterations=(), do_mpc_too=False)
    for fig in (fc.comparison_figure(cmp.runs, "Example 2", switch=4),
                fc.comparison_figure(cmp.runs, "Example 2", switch=4, relative_to=fc.FULL)):
        for ax in fig.axes:
            (line,) = [ln for ln in ax.get_lines() if list(ln.get_xdata()) == [4, 4]]
            assert (to_hex(line.get_color()), line.get_linestyle()) == (to_hex(plots.SWITCH["color"]), "-.")
        assert "correction on (k = 4)" in [t.get_text() for t in fig.legends[0].get_texts()]
    assert figure_problems(fig_two := fc.comparison_figure(cmp.runs, "Example 2", switch=4)) == [], fig_two
    assert "the switch-on as the green dash-dotted line" in markdown("08-full-nmpc-comparison.ipynb")
    assert to_hex(plots.SWITCH["color"]) == to_hex(plots.COLORS[2])          # green


def test_iteration_study_converges_for_gauss_newton_only():
    study = fc.iteration_study(model15(), nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1, u_min=-0.5, u_max=0.5),
                               [0.8, -0.5], 0.2, [0.6, -0.4, 0.7], n_max=8)
    assert study.linearized[-1] < 1e-6 < study.paper[-1]
    assert np.all(np.diff(study.linearized[2:]) < 0)
    fig = fc.iteration_figure(study)
    plots.png(fig)
    assert figure_problems(fig) == []
    assert list(fc.iteration_table(study).index) == list(range(1, 9))
