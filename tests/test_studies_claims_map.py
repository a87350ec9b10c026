"""Where Example 2's claims hold (nmpc_teach.studies.claims_map): the map, the thresholds, the fold."""

import math

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.examples import ge_li_lee_plant
from nmpc_teach.studies import tables
from nmpc_teach.studies import claims_map as cmp
from nmpc_teach.studies import claims_scan as cs
from nmpc_teach.studies import example2 as st


def test_x1_escape_drive_is_a_fold():
    c_star = cmp.x1_escape_drive()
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
    assert cmp.x1_escape_drive(blend=0.0) == float("inf")   # model (15) has no fold


SHORT = dict(steps=200, start=100)       # the short window of these tests (fast mode)


def test_claims_plant_scales_or_switches_off_the_product_factor():
    x = [0.3, -0.4]
    assert cs.claims_plant().multipliers(x) == ge_li_lee_plant().multipliers(x)
    assert cs.claims_plant(2.0, None).multipliers(x)[1] == 1.0
    np.testing.assert_allclose(cs.claims_plant(2.0, 0.5).multipliers(x)[1], 0.5 * 0.3 * -0.4)


def test_claims_map_checks_the_claims_exactly_as_paper_claims():
    cmap = cmp.claims_map((0.0, 4.0), (None, 1.0), tol=None, n_jobs=1, **SHORT)
    assert len(cmap.points) == 4 and cmap.verdicts("Fig. 5a").shape == (2, 2)
    nominal = st.nominal_input_metrics(**SHORT)
    for p in cmap.points:
        plant = cs.claims_plant(p.sin_factor, p.product_factor)
        metrics = {case: st.compare_correction(plant, case, **SHORT).metrics for case in st.CASES}
        assert list(p.claims) == st.paper_claims(metrics, nominal=nominal)
        assert p.holds(cs.MAP_CLAIMS[1]) == (p.rms_ratio <= st.SIGNIFICANT_RATIO)
        assert p.all_hold == all(p.claim(f).holds for f in st.CLAIM_CASES)
    printed = cmap.point(4.0, 1.0)
    assert printed.claim("Fig. 5b").holds                    # the input bound is respected
    table = cmp.claims_map_table(cmap)
    assert len(table) == 4 and set(cmp.MAP_VERDICT_COLUMNS) <= set(table.columns)
    assert table.index.get_level_values("factor of x1x2").tolist() == ["off", "off", "1 (printed)",
                                                                        "1 (printed)"]
    assert table[("Fig. 5a: y-violation", "reduced")].tolist() == [
        tables.HOLDS if q.claim("Fig. 5a").holds else tables.FAILS for q in cmap.points]
    tables.styled(table, verdicts=list(cmp.MAP_VERDICT_COLUMNS)).to_html()
    fig = cmp.claims_map_figure(cmap)
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 5 and "printed plant" in fig.get_suptitle()
    assert [ax.get_title().split(":")[0] for ax in fig.axes[:5]] == ["Fig. 4"] * 2 + ["Fig. 5a"] + ["Fig. 5b"] * 2
    with pytest.raises(ValueError, match="not on the grid"):
        cmap.point(3.0, 1.0)


def test_claim_thresholds_locate_every_change_to_the_tolerance():
    found = cmp.claim_thresholds((0.0, 2.0, 4.0), tol=0.25, n_jobs=1, **SHORT)
    assert set(found) == set(cs.MAP_CLAIMS)
    for name, t in found.items():
        assert all(b - a <= 0.25 + 1e-9 for a, b in t.changes)
        pts = t.evaluations
        # every change is between neighbours of the scan with different verdicts, and none is left out
        assert t.changes == tuple((a, b) for (a, va, *_), (b, vb, *_) in zip(pts, pts[1:]) if va != vb)
        if t.threshold is not None and t.changes:
            at, above = (cmp.plant_claims(s, 1.0, figures=(name[:7].rstrip(","),), **SHORT) for s in
                         (t.threshold, t.fails_from))
            assert cs.claim_holds(at, name)[0] and not cs.claim_holds(above, name)[0]
    cmap = cmp.claims_map((0.0, 2.0, 4.0), (1.0,), tol=0.25, n_jobs=1, **SHORT)        # the same runs
    again = cmp.claim_thresholds(grid=cmap, tol=0.25, **SHORT)
    assert {k: v.changes for k, v in again.items()} == {k: v.changes for k, v in found.items()}
    title = cmp.claims_map_figure(cmap, found).axes[2].get_title()
    assert f"changes found: {len(found['Fig. 5a'].changes)}" in title
    table = cmp.thresholds_table(found, cmp.fold_threshold())
    assert table["claim"].tolist() == list(cs.MAP_CLAIMS)
    assert table["verdict changes found"].tolist() == [len(found[n].changes) for n in cs.MAP_CLAIMS]


def _grid(verdicts_5a, sins, steps=60, start=30):
    """A ClaimsMap with made-up verdicts of Fig. 5a (the other claims hold)."""
    def claims(ok):
        return (st.Claim("Fig. 4", "", "", 1.0, 0.5, True), st.Claim("Fig. 5a", "", "", 1.0, 0.5 if ok else 2.0, ok),
                st.Claim("Fig. 5b", "", "", 0.5, 0.5, True, reading="bound"),
                st.Claim("Fig. 5b", "", "", 0.1, 0.1, True, reading="unaffected"))
    return cmp.ClaimsMap(sins, (1.0,), steps, start,
                        tuple(cmp.ClaimsPoint(s, 1.0, claims(v)) for s, v in zip(sins, verdicts_5a)))


def test_claim_thresholds_refuse_a_grid_of_another_window():
    with pytest.raises(ValueError, match="grid was run with steps=60"):
        cmp.claim_thresholds(grid=_grid([True, True], (0.0, 1.0)), steps=1500, start=500)
    assert _grid([True, False], (0.0, 1.0)).verdicts("Fig. 5a").tolist() == [[True, False]]


def test_the_fold_reaches_the_drive_at_the_output_bound_at_the_fold_threshold():
    s = cmp.fold_threshold()
    assert 1.9 < s < 2.1
    np.testing.assert_allclose(cmp.x1_escape_drive(s), 0.3 * 0.5 + 0.1, atol=1e-3)
    assert cmp.fold_threshold(drive=10.0) < cmp.fold_threshold(drive=0.2)
    assert cmp.fold_threshold(drive=0.01) == 5.0 or cmp.x1_escape_drive(5.0) < 0.01


@pytest.mark.skipif(nt.fast_mode(), reason="full length (1500 steps): minutes; run with NMPC_TEACH_FAST=0")
def test_fig5a_threshold_at_the_printed_length_agrees_with_a_uniform_scan():
    """The independent measurement: a uniform scan in steps of 0.01 around the fine scan's
    first change of the Fig. 5a claim finds the same change."""
    t = cmp.claim_thresholds()["Fig. 5a"]
    assert t.threshold is not None and t.fails_from - t.threshold <= 0.01 + 1e-9
    scan = np.round(np.arange(t.threshold - 0.05, t.fails_from + 0.05 + 1e-9, 0.01), 4)
    holds = [cmp.plant_claims(float(s), figures=("Fig. 5a",))[0].holds for s in scan]
    first_fail = scan[holds.index(False)]
    assert np.isclose(first_fail, t.fails_from) and all(holds[:holds.index(False)])
