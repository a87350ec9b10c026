"""Example 2's study: the closed-loop runs, metrics, tables, claims and figures of Fig. 4/5."""

import math

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.examples import ge_li_lee_plant
from nmpc_teach.studies import _figures, _tables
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


def test_correction_helps_additive_slow_mismatch_and_hurts_sign_flipping():
    """The measured rule of notebook 06, on short runs."""
    slow = st.compare_correction(ge_li_lee_plant(blend=0.0, frequency=0.005), steps=260, start=60).metrics
    assert slow["with"]["rms_after"] < 0.2 * slow["without"]["rms_after"]
    assert slow["without"]["rho"] < 0.1
    flip = st.compare_correction(ge_li_lee_plant(blend=0.0, frequency=np.pi), steps=260, start=60).metrics
    assert flip["with"]["rms_after"] > flip["without"]["rms_after"]
    assert flip["without"]["rho"] > 1.9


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
    with pytest.raises(ValueError, match="start"):
        reproduce_fig4_fig5(None, steps=100, start=100)


def test_x1_escape_drive_is_a_fold():
    c_star = st.x1_escape_drive()
    assert 0.1 < c_star < 0.25
    f1 = lambda x: 1.4 * x ** 2 / (1 + x ** 2) * 4 * math.sin(x)

    def largest_late(c, n=3000):
        x, big = 0.0, 0.0
        for j in range(n):
            x = f1(x) + c
            if j >= n - 200:
                big = max(big, abs(x))
        return big

    assert largest_late(c_star - 0.005) < 0.3          # the small fixed point survives
    assert largest_late(c_star + 0.02) > 1.0           # it has gone: x1 escapes
    assert st.x1_escape_drive(blend=0.0) == float("inf")   # model (15) has no fold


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


def _metrics(rms=(0.6, 0.3), viol=(0.1, 0.9), u=((-0.5, 0.5), (-0.5, 0.5)), rms_in=(0.4, 0.2)):
    def m(r, v, lo_hi):
        return {"rms_after": r, "y_violation_after": v, "u_min": lo_hi[0], "u_max": lo_hi[1]}
    return {"unconstrained": {"without": m(rms[0], 0, u[0]), "with": m(rms[1], 0, u[1])},
            "output": {"without": m(0, viol[0], u[0]), "with": m(0, viol[1], u[1])},
            "input": {"without": m(rms_in[0], 0, u[0]), "with": m(rms_in[1], 0, u[1])}}


def test_paper_claims_verdicts_follow_the_numbers():
    c = st.paper_claims(_metrics())
    assert [x.figure for x in c] == ["Fig. 4", "Fig. 5a", "Fig. 5b", "Fig. 5b"]
    assert [x.holds for x in c] == [True, False, True, True] and [x.ours for x in c] == [False] * 3 + [True]
    assert (c[0].without, c[0].with_) == (0.6, 0.3) and (c[1].without, c[1].with_) == (0.1, 0.9)
    c = st.paper_claims(_metrics(rms=(0.3, 0.6), viol=(0.9, 0.1), u=((-0.5, 0.5), (-0.2, 0.7)),
                                  rms_in=(0.2, 0.4)))
    assert [x.holds for x in c] == [False, True, False, False]
    assert c[2].with_ == 0.7
    table = st.claims_table(c)
    assert list(table.columns) == ["figure", "the paper's words", "measure", "without correction",
                                   "with correction", "verdict"]
    assert table["verdict"].tolist() == [_tables.FAILS, _tables.HOLDS, _tables.FAILS, _tables.FAILS]
    assert table["the paper's words"][0] == "'tracking error is reduced significantly'"
    assert table["the paper's words"][3] == "(our measure, not a claim of the paper)"
    assert table["with correction"].tolist() == [x.with_ for x in c]
    assert "does not hold" in _tables.text(table)
    _tables.styled(table, verdicts=["verdict"]).to_html()     # the notebook's view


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
    assert _figures.problems(fig) == []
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
    assert st.uncorrected_run(plant, "input", 40, 20) is st.uncorrected_run(plant, "input", 40, 20)


def test_study_tables_have_a_row_per_result():
    rows = st.mismatch_study(plants={"printed": {}, "additive": {"blend": 0.0}},
                             cases=("unconstrained",), steps=60, start=30)
    assert [(r.plant, r.case) for r in rows] == [("printed", "unconstrained"), ("additive", "unconstrained")]
    table = st.mismatch_table(rows)
    assert len(table) == 2 and "RMS with / without" in table.columns
    np.testing.assert_allclose(table["RMS with / without"], [r.rms_with / r.rms_without for r in rows])
    hrows = st.horizon_study(Hhs=(1, 2), steps=60, start=30)
    assert [(r.Hh, r.bias_only) for r in hrows] == [(1, False), (1, True), (2, False), (2, True)]
    table = st.horizon_table({"printed": hrows})
    assert len(table) == 4 and st.METRIC_HEADERS["guarded"] in table.columns
    with pytest.raises(ValueError, match="unknown metric"):
        st.metrics_table({}, columns=("nope",))


# -- where the claims hold: the map over the plant's factors and the thresholds ---------------

SHORT = dict(steps=200, start=100)       # the short window of these tests (fast mode)


def test_paper_claims_for_some_figures_needs_only_their_cases():
    m = _metrics()
    del m["unconstrained"], m["input"]
    (c,) = st.paper_claims(m, figures=("Fig. 5a",))
    assert c.figure == "Fig. 5a" and (c.without, c.with_) == (0.1, 0.9) and not c.holds
    with pytest.raises(ValueError, match="figures must be among"):
        st.paper_claims(m, figures=("Fig. 6",))


def test_claims_plant_scales_or_switches_off_the_product_factor():
    x = [0.3, -0.4]
    assert st.claims_plant().multipliers(x) == ge_li_lee_plant().multipliers(x)
    assert st.claims_plant(2.0, None).multipliers(x)[1] == 1.0
    np.testing.assert_allclose(st.claims_plant(2.0, 0.5).multipliers(x)[1], 0.5 * 0.3 * -0.4)


def test_claims_map_checks_the_claims_exactly_as_paper_claims():
    cmap = st.claims_map((0.0, 4.0), (None, 1.0), **SHORT)
    assert len(cmap.points) == 4 and cmap.verdicts("Fig. 5a").shape == (2, 2)
    for p in cmap.points:
        plant = st.claims_plant(p.sin_factor, p.product_factor)
        metrics = {case: st.compare_correction(plant, case, **SHORT).metrics for case in st.CASES}
        assert list(p.claims) == st.paper_claims(metrics)
        assert p.holds(st.MAP_CLAIMS[1]) == (p.rms_ratio <= st.SIGNIFICANT_RATIO)
        assert p.all_hold == all(p.claim(f).holds for f in st.CLAIM_CASES)
    printed = cmap.point(4.0, 1.0)
    assert printed.claim("Fig. 5b").holds                    # the input bound is respected
    table = st.claims_map_table(cmap)
    assert len(table) == 4 and set(st.MAP_VERDICT_COLUMNS) <= set(table.columns)
    assert table.index.get_level_values("factor of x1x2").tolist() == ["off", "off", "1 (printed)",
                                                                        "1 (printed)"]
    assert table[("Fig. 5a: y-violation", "reduced")].tolist() == [
        _tables.HOLDS if q.claim("Fig. 5a").holds else _tables.FAILS for q in cmap.points]
    _tables.styled(table, verdicts=list(st.MAP_VERDICT_COLUMNS)).to_html()
    fig = st.claims_map_figure(cmap)
    assert len(fig.axes) == 4 and "printed plant" in fig.get_suptitle()
    assert [ax.get_title().split(":")[0] for ax in fig.axes] == ["Fig. 4"] * 2 + ["Fig. 5a", "Fig. 5b"]
    with pytest.raises(ValueError, match="not on the grid"):
        cmap.point(3.0, 1.0)


def test_claim_thresholds_bisect_the_first_change_to_the_tolerance():
    found = st.claim_thresholds((0.0, 2.0, 4.0), **SHORT)
    assert set(found) == set(st.CLAIM_CASES)
    t = found["Fig. 5a"]
    assert t.changes == ((2.0, 4.0),) and 2.0 <= t.threshold < t.fails_from <= 4.0
    assert t.fails_from - t.threshold <= 0.05 and len(t.evaluations) == 6
    # the bracket's ends re-measured: holds at the threshold, fails just above it
    at, above = (st.plant_claims(s, 1.0, figures=("Fig. 5a",), **SHORT)[0] for s in (t.threshold, t.fails_from))
    assert at.holds and not above.holds
    for fig in ("Fig. 4", "Fig. 5b"):
        assert found[fig].threshold == 4.0 and not found[fig].changes and "whole grid" in found[fig].note
    cmap = st.claims_map((0.0, 2.0, 4.0), (1.0,), **SHORT)          # the same runs: cached uncorrected ones
    assert st.claim_thresholds(grid=cmap, **SHORT)["Fig. 5a"].threshold == t.threshold
    title = st.claims_map_figure(cmap, found).axes[2].get_title()
    assert f"holds up to {t.threshold:.2f}" in title
    table = st.thresholds_table(found, st.fold_threshold())
    assert table["claim"].tolist() == list(st.CLAIM_CASES) and table["changes on the grid"].tolist()[1] == 1


def _grid(verdicts_5a, sins, steps=60, start=30):
    """A ClaimsMap with made-up verdicts of Fig. 5a (the other claims hold)."""
    def claims(ok):
        return (st.Claim("Fig. 4", "", "", 1.0, 0.5, True), st.Claim("Fig. 5a", "", "", 1.0, 0.5 if ok else 2.0, ok),
                st.Claim("Fig. 5b", "", "", 0.5, 0.5, True))
    return st.ClaimsMap(sins, (1.0,), steps, start,
                        tuple(st.ClaimsPoint(s, 1.0, claims(v)) for s, v in zip(sins, verdicts_5a)))


def test_claim_thresholds_report_several_changes_and_return_the_first():
    t = st.claim_thresholds(grid=_grid([True, False, True, False], (0.0, 0.5, 1.0, 1.5)), steps=60, start=30)
    assert len(t["Fig. 5a"].changes) == 3 and "3 times" in t["Fig. 5a"].note and "first" in t["Fig. 5a"].note
    assert 0.0 <= t["Fig. 5a"].threshold < t["Fig. 5a"].fails_from <= 0.5
    t = st.claim_thresholds(grid=_grid([False, True], (0.0, 1.0)), steps=60, start=30)
    assert t["Fig. 5a"].threshold is None and "fails at the first" in t["Fig. 5a"].note
    with pytest.raises(ValueError, match="grid was run with steps=60"):
        st.claim_thresholds(grid=_grid([True, True], (0.0, 1.0)), steps=1500, start=500)


def test_the_fold_reaches_the_drive_at_the_output_bound_at_the_fold_threshold():
    s = st.fold_threshold()
    assert 1.9 < s < 2.1
    np.testing.assert_allclose(st.x1_escape_drive(s), 0.3 * 0.5 + 0.1, atol=1e-3)
    assert st.fold_threshold(drive=10.0) < st.fold_threshold(drive=0.2)
    assert st.fold_threshold(drive=0.01) == 5.0 or st.x1_escape_drive(5.0) < 0.01


@pytest.mark.skipif(nt.fast_mode(), reason="full length (1500 steps): about a minute; run with NMPC_TEACH_FAST=0")
def test_fig5a_threshold_at_the_printed_length_agrees_with_a_fine_scan():
    """The independent measurement: a scan in steps of 0.01 around the bisection's threshold
    finds the first failure of the Fig. 5a claim inside the bisection's final bracket."""
    t = st.claim_thresholds()["Fig. 5a"]
    assert t.threshold is not None and t.fails_from - t.threshold <= 0.05
    scan = np.round(np.arange(t.threshold - 0.1, t.fails_from + 0.1 + 1e-9, 0.01), 4)
    holds = [st.plant_claims(float(s), figures=("Fig. 5a",))[0].holds for s in scan]
    first_fail = scan[holds.index(False)]
    assert t.threshold < first_fail <= t.fails_from + 1e-9
    assert all(holds[:holds.index(False)])
