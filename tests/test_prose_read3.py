"""Notebooks 08 and 09 say what they show (issue 19, item 4): the index, columns, colours,
line styles and comparisons their text names are those of the tables and figures the
cells beside it draw.

Each test computes the output the text describes (at the notebook's own settings where a
comparison is read, shorter runs where only a style is named) and checks the text's words
against it, in the style of ``tests/test_notebook_prose.py``.
"""

import re
from pathlib import Path

import matplotlib.colors as mcolors
import numpy as np
import pandas as pd
import pytest

from nmpc_teach.studies import plots, tables
from prose_checks import markdown as _markdown, lines as _lines

BLUE, VERMILLION, GREEN, REDDISH_PURPLE = plots.COLORS[:4]


def _is(line, colour, style=None, marker=None):
    with plots.style():
        same = mcolors.to_hex(line.get_color()) == mcolors.to_hex(colour)
    return (same and (style is None or line.get_linestyle() == style)
            and (marker is None or line.get_marker() == marker))


def _row_headers(html):
    return re.findall(r'<th id="T_\w+_level0_row\d+"[^>]*>([^<]*)</th>', html)


# -- the shared table helper: a named index is shown, a bare position is not ---------------

def test_styled_shows_a_named_index_even_when_pandas_stores_it_as_a_range():
    named = pd.DataFrame({"QPs per step": [1, 2, 3], "d": [0.1, 0.2, 0.3]}).set_index("QPs per step")
    assert isinstance(named.index, pd.RangeIndex)         # pandas turns 1, 2, 3 into a range
    html = tables.styled(named).to_html()
    assert "QPs per step" in html and [h.strip() for h in _row_headers(html)] == ["1", "2", "3"]
    bare = pd.DataFrame({"d": [0.1, 0.2, 0.3]})
    assert _row_headers(tables.styled(bare).to_html()) == []


# -- notebook 08 ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def iters():
    from nmpc_teach.examples import ge_li_lee_model, ge_li_lee_settings
    from nmpc_teach.studies import full_comparison as fc
    # Section 1's state and settings, as the notebook's cell sets them
    return fc.iteration_study(ge_li_lee_model(), ge_li_lee_settings("input"), np.array([0.8, -0.5]),
                              0.2, np.array([0.6, -0.4, 0.7]), n_max=8)


def test_08_section1_reads_its_table_and_figure(iters):
    from nmpc_teach.studies import full_comparison as fc
    text = _markdown("08-full-nmpc-comparison.ipynb")
    html = tables.styled(fc.iteration_table(iters)).to_html()
    assert "the index *QPs per step*" in text and "QPs per step" in html
    assert [int(h) for h in _row_headers(html)] == list(range(1, 9))
    # "from the second QP on ... a roughly constant factor per QP"
    ratios = iters.linearized[2:] / iters.linearized[1:-1]
    assert "From the second QP on" in text and ratios.max() / ratios.min() < 1.5 and ratios.max() < 1
    # "the paper's iteration settles at a different move"
    assert np.ptp(iters.paper[1:]) < 1e-2 * iters.paper[-1] and iters.paper[-1] > 1e3 * iters.linearized[-1]
    # "the linearised predictor's first move is already close ... the paper's is farther from it
    # than the exact move itself is from zero (the printed line)"
    assert iters.linearized[0] < 0.1 * iters.paper[0]
    assert "farther from it than the exact move itself is from zero" in text
    assert iters.paper[0] > abs(iters.exact_du)
    assert "Section 1 shows why a single QP is close" not in text
    lines = _lines(fc.iteration_figure(iters))
    assert "paper's coefficients blue with circles" in text
    assert _is(lines["paper's coefficients"], BLUE, "-", "o")
    assert "linearised predictor vermillion dashed with squares" in text
    assert _is(lines["linearized (Gauss–Newton SQP)"], VERMILLION, "--", "s")


def test_08_example1_figure_draws_what_the_text_names():
    from nmpc_teach.studies import full_comparison as fc
    text = _markdown("08-full-nmpc-comparison.ipynb")
    ex1 = fc.example1_comparison(15, amplitude=16.0, iterations=(), do_mpc_too=False)
    fig = fc.comparison_figure(ex1.runs, "Example 1", unit="rad", u_unit="N·m", relative_to=fc.FULL)
    top, mid, bottom = fig.axes[:3]
    lines = {ln.get_label(): ln for ln in top.get_lines()}
    assert "exact NMPC's output (black dashed)" in text and _is(lines[fc.FULL], "black", "--")
    assert "the reference, black dotted" in text and _is(lines["reference r"], "black", ":")
    assert "[N·m]" in bottom.get_ylabel() and "[rad]" in mid.get_ylabel()


def test_08_section4_names_the_column_that_holds_the_switch_on_step():
    from nmpc_teach.studies import full_comparison as fc
    text = _markdown("08-full-nmpc-comparison.ipynb")
    assert "table's last row label" not in text
    assert "the *example* column of the table's last three rows" in text
    cmp = fc.example2_comparison(12, "printed", True, start=4, iterations=(5,), do_mpc_too=False)
    table = fc.table({"printed plant + correction from k = 4": cmp})
    assert "example" in table.columns and len(table) == 3
    assert set(table["example"]) == {"printed plant + correction from k = 4"}


def test_08_verdict_header_names_both_conditions():
    from nmpc_teach.studies import full_comparison as fc
    text = _markdown("08-full-nmpc-comparison.ipynb")
    cmp = fc.example2_comparison(12, "nominal", False, start=4, iterations=(), do_mpc_too=False)
    header = [c for c in fc.verdict_table({"nominal": cmp}).columns if c.startswith("as good")]
    assert header == ["as good as the exact NMPC (RMS within 5%, no larger violation)"]
    assert "(RMS within 5 %, no larger violation)" in text


def test_08_dashboard_draws_the_colours_styles_and_bounds_its_text_names():
    from nmpc_teach.dashboards.full_nmpc import FullNMPCDashboard
    from nmpc_teach.studies import full_comparison as fc
    text = _markdown("08-full-nmpc-comparison.ipynb")
    dash = FullNMPCDashboard(steps=20, start=8)
    numbers = dash.update()
    lines = _lines(dash.fig)
    assert "The paper's QP is blue, the iterated QP reddish purple dash-dotted" in text
    assert _is(lines[fc.PAPER], BLUE, "-")
    assert _is(lines[fc.iterated(3)], REDDISH_PURPLE, "-.")
    # the notebook's figures draw the iterated QP the same way
    assert fc.line_style(fc.iterated(5)) == (REDDISH_PURPLE, "-.")
    assert _is(lines[fc.FULL], "black", "--")
    switch = next(v for k, v in lines.items() if k.startswith("correction on"))
    assert "the green dash-dotted line" in text and _is(switch, GREEN, "-.")
    # case "input" (the default): |u| <= 0.5 drawn grey dashed in the input panel
    bottom = dash.axes[1]
    bounds = [ln for ln in bottom.get_lines() if ln.get_label() == "input bound" or
              (ln.get_linestyle() == "--" and _is(ln, plots.BOUND["color"]))]
    assert "bounds (drawn grey dashed)" in text
    assert sorted({round(float(ln.get_ydata()[0]), 6) for ln in bounds}) == [-0.5, 0.5]
    assert "*Section IV correction*" in text and "Section IV correction" in dash.controls["correct"].description
    assert "RMS error after k=8" in numbers and "failed steps" in numbers


# -- notebook 09 ---------------------------------------------------------------------------

def test_09_zeros_are_within_a_thousandth_of_johansson_s():
    from nmpc_teach.examples import quadruple_tank as qt
    text = _markdown("09-several-inputs-and-outputs.ipynb")
    assert "match his to his rounding" not in text
    assert "within 0.001 1/s of his (he prints −0.060, −0.018 at P−; −0.057, 0.013 at P+)" in text
    printed = {"P-": (-0.060, -0.018), "P+": (-0.057, 0.013)}
    for name, his in printed.items():
        p = qt.tank_parameters(name)
        h = qt.steady_state(qt.OPERATING_POINTS[name]["v"], p)
        ours = np.sort(qt.transmission_zeros(*qt.linearization(h, p)).real)
        assert np.max(np.abs(ours - np.sort(his))) < 1e-3, (name, ours)


RAW = re.compile(r"(?<!\$)\b[a-zA-Z]_[a-zA-Z]\b(?!\$)")


def test_09_aircraft_figure_and_agreement_table_show_no_raw_names():
    from nmpc_teach.studies import aircraft as air
    text = _markdown("09-several-inputs-and-outputs.ipynb")
    reg = air.aircraft_loop(air.regulation_controller(), 5, air.REGULATION, regulation=True)
    paper = air.aircraft_loop(air.paper_controller(), 5)
    fig = air.aircraft_figure([reg, paper])
    labels = [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
    assert not [lab for lab in labels if RAW.search(lab.replace("$y_d$", "").replace("$u_d$", ""))], labels
    assert "targets $y_d$" in labels and "target $u_d$" in labels
    assert "the dotted lines are $y_d$ and $u_d$" in text
    styles = {lab: ln for lab, ln in _lines(fig).items()}
    assert styles["targets $y_d$"].get_linestyle() == ":" and styles["target $u_d$"].get_linestyle() == ":"
    # the first table: numbers, not numpy's array print ("[-1.657587  6.  ]") nor "-0"
    agree = air.agreement(states=[np.zeros(5)])
    for cell in [*agree.index, *agree["python-control u(k)"], *agree["paper's QP u(k)"]]:
        assert "[" not in cell and not re.search(r"-0(?![.\d])", cell), cell
    assert agree.index[0] == "0, 0, 0, 0, 0"


def test_09_valve_split_reads_as_the_text_says():
    from nmpc_teach.studies import mimo
    text = _markdown("09-several-inputs-and-outputs.ipynb")
    assert "needs far longer to settle" not in text
    assert ("a larger IAE and final error at every split below the boundary than at any "
            "above it") in text
    # the notebook's full-length sweep: its totals and TANK_STEPS // 2 = 30 samples
    table = mimo.gamma_table(mimo.gamma_sweep((0.6, 0.8, 0.9, 1.1, 1.2, 1.4), n_steps=30))
    iae = table["IAE h1 (cm·s)"] + table["IAE h2 (cm·s)"]
    below, above = table.index < 1, table.index > 1
    assert iae[below].min() > iae[above].max()
    assert table["final |e| (cm)"][below].min() > table["final |e| (cm)"][above].max()
    assert (table["zero (1/s)"][below] > 0).all() and (table["relative gain λ"][below] < 0).all()


def test_09_dashboard_draws_the_styles_its_text_names():
    from nmpc_teach.dashboards.mimo import ValveSplitDashboard
    text = _markdown("09-several-inputs-and-outputs.ipynb")
    dash = ValveSplitDashboard(steps=6)
    numbers = dash.update()
    top, bottom = dash.axes
    lines = {ln.get_label(): ln for ln in top.get_lines()}
    assert "the levels $h_1$ (solid) and $h_2$ (dashed) against the reference (dotted)" in text
    assert lines["h1"].get_linestyle() == "-" and lines["h2"].get_linestyle() == "--"
    assert lines["reference"].get_linestyle() == ":"
    assert "bottom: the pump voltages and their bounds" in text
    assert {ln.get_label() for ln in bottom.get_lines()} >= {"v1", "v2", "pump bounds"}
    assert "zero of the linearisation" in numbers and "relative gain" in numbers and "IAE" in numbers


# -- the site's pages --------------------------------------------------------------------

DOCS = Path(__file__).resolve().parents[1] / "docs"
MEASURE_WORDS = (("RMS", "RMS"), ("largest violation", "violation"), ("largest |u|", "|u|"),
                 ("input roughness", "roughness"))


def test_findings_reads_each_claim_by_the_measure_it_names():
    """A ``claims/N/...`` number on the findings page sits in a sentence that names claim N's
    measure (the claims are a list: inserting claim 3 where the text says "RMS error" showed
    the input's roughness under that name)."""
    from nmpc_teach.studies.example2 import paper_claims
    run = {"rms_after": 1.0, "y_violation_after": 0.0, "u_min": -0.5, "u_max": 0.5,
           "input_roughness_after": 0.1}
    claims = paper_claims({case: {"without": run, "with": run} for case in ("unconstrained", "output", "input")})
    text = (DOCS / "findings.md").read_text(encoding="utf-8")
    found = 0
    for m in re.finditer(r"\{finding\}`claims/(\d+)/", text):
        bullet = text[:m.start()].rsplit("\n- ", 1)[-1]
        sentence = re.split(r"(?<!Fig)\.\s", bullet)[-1]
        measure = claims[int(m.group(1))].measure
        word = next(w for start, w in MEASURE_WORDS if measure.startswith(start))
        assert word in sentence, (m.group(0), measure, sentence[-200:])
        found += 1
    assert found >= 6


def test_bibliography_has_every_work_notebooks_08_to_10_cite():
    sys_path = str(DOCS / "_ext")
    import sys
    if sys_path not in sys.path:
        sys.path.insert(0, sys_path)
    import paperlinks
    bib = (DOCS / "bibliography.md").read_text(encoding="utf-8")
    bibtex = (DOCS / "references.bib").read_text(encoding="utf-8")
    for needle, anchor in paperlinks.BIB_KEYS:
        assert f"({anchor})=" in bib, anchor
        assert f"{{{anchor.removeprefix('bib-')}," in bibtex, anchor
    for name in ("08-full-nmpc-comparison.ipynb", "09-several-inputs-and-outputs.ipynb",
                 "10-textbook-alternatives.ipynb"):
        refs = _markdown(name).split("## References", 1)[1]
        for author in ("Nocedal", "Andersson", "Wächter", "Lucia", "Johansson", "Muske",
                       "Pannocchia", "Rao"):
            if re.search(rf"\b{author}\b", refs):
                assert author in bib, (name, author)
