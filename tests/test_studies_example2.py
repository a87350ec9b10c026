"""Example 2's study: the closed-loop runs, metrics, tables, claims and figures of Fig. 4/5."""


import numpy as np
import pytest

from figure_checks import figure_problems
from nmpc_teach.examples import ge_li_lee_plant
from nmpc_teach.studies import tables
from nmpc_teach.studies import example2 as st
from nmpc_teach.studies.example2 import reproduce_fig4_fig5


def test_innovation_ratio():
    k = np.arange(200)
    slow = np.column_stack([k, np.sin(k / 50.0)])
    flip = np.column_stack([k, (-1.0) ** k])
    assert st.innovation_ratio(slow) < 0.05
    np.testing.assert_allclose(st.innovation_ratio(flip), 2.0)
    with pytest.raises(ValueError):
        st.innovation_ratio(np.zeros((2, 2)))


def test_reproduce_fast(tmp_path):
    out = reproduce_fig4_fig5(tmp_path, fast=True)
    assert set(out["metrics"]) == {"unconstrained", "output", "input"}
    assert len(out["paths"]) == 3
    for p in out["paths"]:
        with open(p, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    m = out["metrics"]
    # before the switch-on step both runs are the same run
    for case in m:
        assert m[case]["with"]["rms_before"] == m[case]["without"]["rms_before"]
    # the input bounds hold in the input case
    assert m["input"]["with"]["u_min"] >= -0.5 - 1e-9 and m["input"]["with"]["u_max"] <= 0.5 + 1e-9
    table = st.metrics_table(m)
    assert list(table.columns[:2]) == ["case", "correction"] and len(table) == 6
    assert st.METRIC_HEADERS["rms_after"] in table.columns
    assert table[st.METRIC_HEADERS["rms_after"]].tolist() == [
        m[case][run]["rms_after"] for case in m for run in ("without", "with")]
    assert set(out["figures"]) == set(m)
    # the runs behind the figures, with the metrics the table shows
    for case, c in out["comparisons"].items():
        assert c.case == case and c.metrics == m[case]
        assert len(c.with_.result.y) == out["steps"] == 300 and c.with_.start == out["start"] == 100
    with pytest.raises(ValueError, match="start"):
        reproduce_fig4_fig5(None, steps=100, start=100)


def test_after_window_starts_with_the_first_output_the_correction_can_change():
    start = 100
    c = st.compare_correction(ge_li_lee_plant(), "unconstrained", 200, start)
    without, with_ = c.without.result, c.with_.result
    # the correction acts first on u(start): y(start) is shared, y(start + 1) is not
    assert without.y[start] == with_.y[start] and without.u[start] != with_.u[start]
    assert without.y[start + 1] != with_.y[start + 1]
    m = c.with_.metrics
    np.testing.assert_allclose(m["max_after"], np.max(np.abs(with_.error[start + 1:])))
    np.testing.assert_allclose(m["max_before"], np.max(np.abs(with_.error[:start + 1])))
    np.testing.assert_allclose(m["rms_after"], np.sqrt(np.mean(with_.error[start + 1:] ** 2)))


def _metrics(rms=(0.6, 0.3), viol=(0.1, 0.9), u=((-0.5, 0.5), (-0.5, 0.5)), rms_in=(0.4, 0.2),
             rough=(0.01, 0.015)):
    def m(r, v, lo_hi, rough_=0.0):
        return {"rms_after": r, "y_violation_after": v, "u_min": lo_hi[0], "u_max": lo_hi[1],
                "input_roughness_after": rough_}
    return {"unconstrained": {"without": m(rms[0], 0, u[0]), "with": m(rms[1], 0, u[1])},
            "output": {"without": m(0, viol[0], u[0]), "with": m(0, viol[1], u[1])},
            "input": {"without": m(rms_in[0], 0, u[0], rough[0]), "with": m(rms_in[1], 0, u[1], rough[1])}}


def test_paper_claims_verdicts_follow_the_numbers():
    c = st.paper_claims(_metrics())
    assert [x.figure for x in c] == ["Fig. 4", "Fig. 5a", "Fig. 5b", "Fig. 5b", "Fig. 5b", "Fig. 4"]
    assert [x.reading for x in c[2:4]] == ["bound", "unaffected"] and c[5].reading == "significantly"
    assert [x.holds for x in c] == [True, False, True, True, True, True]      # 0.3 / 0.6: halved
    assert [x.ours for x in c] == [False] * 4 + [True, False]
    assert (c[0].without, c[0].with_) == (0.6, 0.3) and (c[1].without, c[1].with_) == (0.1, 0.9)
    # the unaffected reading: at most UNAFFECTED_RATIO x the uncorrected run and the nominal plant
    nominal = {"input_roughness_after": 0.005}
    assert not st.paper_claims(_metrics(), nominal=nominal)[3].holds         # 0.015 > 2 x 0.005
    assert st.paper_claims(_metrics(), nominal={"input_roughness_after": 0.0075})[3].holds
    assert st.paper_claims(_metrics(), nominal=nominal)[3].nominal == 0.005
    assert not st.paper_claims(_metrics(rough=(0.01, 0.021)))[3].holds
    c = st.paper_claims(_metrics(rms=(0.3, 0.6), viol=(0.9, 0.1), u=((-0.5, 0.5), (-0.2, 0.7)),
                                  rms_in=(0.2, 0.4), rough=(0.01, 0.3)))
    assert [x.holds for x in c] == [False, True, False, False, False, False]
    assert c[2].with_ == 0.7
    table = st.claims_table(c)
    assert list(table.columns) == ["figure", "the paper's words", "measure", "without correction",
                                   "with correction", "verdict"]    # no nominal given: no column of "—"
    with_nominal = st.claims_table(st.paper_claims(_metrics(), nominal=nominal))
    assert with_nominal.columns.tolist()[5] == "nominal plant"
    assert with_nominal["nominal plant"].notna().tolist() == [False, False, False, True, False, False]
    assert table["verdict"].tolist() == [tables.FAILS, tables.HOLDS, tables.FAILS, tables.FAILS, tables.FAILS,
                                         tables.FAILS]
    assert table["the paper's words"][0] == "'tracking error is reduced significantly'"
    assert table["the paper's words"][4] == "(our measure, not a claim of the paper)"
    assert table["with correction"].tolist() == [x.with_ for x in c]
    assert "does not hold" in tables.text(table)
    tables.styled(table, verdicts=["verdict"]).to_html()     # the notebook's view


def test_paper_claims_refuses_missing_cases():
    m = _metrics()
    del m["output"]
    with pytest.raises(ValueError, match="output"):
        st.paper_claims(m)


@pytest.mark.parametrize("case", ["unconstrained", "output", "input"])
def test_plot_case_labels_every_axis(case):
    fig = st.case_figure(st.compare_correction(case=case, steps=40, start=20))
    axes = fig.get_axes()
    assert len(axes) == 2
    # labelled axes (the shared step axis under the bottom panel), integer steps, no offset,
    # legends naming the reference, both runs, the bounds and the switch-on line, off the data
    assert figure_problems(fig) == []
    assert axes[1].get_ylabel() == ("tracking error $y - y_d$" if case == "unconstrained" else "input $u$")
    assert axes[1].get_xlabel() == "step $k$"
    names = [t.get_text() for t in axes[0].get_legend().get_texts()]
    assert "reference $y_d$" in names and "correction on ($k$ = 20)" in names
    assert any(n.startswith("bounds") for n in names) == (case == "output")
    assert "_" not in fig.get_suptitle().replace("$H_h$", "")


def test_runs_are_records_with_their_metrics():
    run = st.run_example2(steps=40, start=20)
    assert isinstance(run, st.Example2Run) and run.start == 20
    assert run.metrics == st.run_metrics(run.result, run.correction, 20)
    plant = ge_li_lee_plant()
    cache = {}
    first = st.uncorrected_run(plant, "input", 40, 20, cache=cache)
    assert st.uncorrected_run(plant, "input", 40, 20, cache=cache) is first and len(cache) == 1
    again = st.uncorrected_run(plant, "input", 40, 20)           # no cache: a new run, the same numbers
    assert again is not first and again.metrics == first.metrics


def test_paper_claims_for_some_figures_needs_only_their_cases():
    m = _metrics()
    del m["unconstrained"], m["input"]
    (c,) = st.paper_claims(m, figures=("Fig. 5a",))
    assert c.figure == "Fig. 5a" and (c.without, c.with_) == (0.1, 0.9) and not c.holds
    with pytest.raises(ValueError, match="figures must be among"):
        st.paper_claims(m, figures=("Fig. 6",))


def test_a_rate_bound_is_respected_and_smooths_the_corrected_input():
    free = st.run_example2(None, "input", True, 200, 100)
    bounded = st.run_example2(None, "input", True, 200, 100, du_bound=0.05)
    assert np.max(np.abs(bounded.result.du[bounded.result.ok])) <= 0.05 + 1e-9
    assert np.max(np.abs(free.result.du)) > 0.05                      # the bound is active
    assert bounded.metrics["input_roughness_after"] <= 0.05 + 1e-9



def test_the_significantly_reading_is_the_last_claim():
    m = _metrics(rms=(0.4, 0.2))
    c = st.paper_claims(m)
    assert [x.reading for x in c][-1] == "significantly" and c[-1].figure == "Fig. 4"
    assert c[-1].holds and not st.paper_claims(_metrics(rms=(0.4, 0.21)))[-1].holds
    assert not st.paper_claims(_metrics(rms=(0.0, 0.0)))[-1].holds    # nothing to halve
    assert [x.reading for x in st.paper_claims(m, figures=("Fig. 5a",))] == [""]


def _same_bits(a, b):
    """Every signal of two runs and of their corrections equal bit for bit."""
    for name in ("t", "x", "x_hat", "y", "u", "du", "r", "slack", "ok"):
        x, y = getattr(a.result, name), getattr(b.result, name)
        assert x.shape == y.shape and x.tobytes() == y.tobytes(), name
    assert list(a.result.status) == list(b.result.status)
    assert [m is None for m in a.result.models] == [m is None for m in b.result.models]
    for key in ("residuals", "delta_f", "delta_g", "steps"):
        assert getattr(a.correction, key).tobytes() == getattr(b.correction, key).tobytes(), key
    assert repr(a.correction) == repr(b.correction)
    assert a.correction.guard_count == b.correction.guard_count


@pytest.mark.parametrize("plant", [None, "nominal", "perturbed"])
def test_compare_correction_shares_the_first_steps_and_equals_two_separate_runs(plant):
    """compare_correction simulates the steps before the switch-on once (both runs are the
    same run there) and continues each run from there: the printed plant's closed loop is
    chaotic, so only bit-for-bit equal arithmetic keeps both runs equal to separate ones."""
    from nmpc_teach.examples import ge_li_lee_model
    plant = {None: None, "nominal": ge_li_lee_model(),
             "perturbed": ge_li_lee_plant(perturbation=1e-13, seed=3)}[plant]
    for case in ("output", "input"):
        c = st.compare_correction(plant, case, 240, 80)
        _same_bits(c.without, st.run_example2(plant, case, False, 240, 80))
        _same_bits(c.with_, st.run_example2(plant, case, True, 240, 80))
        assert c.with_.result.models[79] is None and c.with_.result.models[80] is not None
        assert c.with_.correction.steps.tolist() == list(range(240))
