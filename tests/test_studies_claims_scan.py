"""Fine scans of Example 2's claims (nmpc_teach.studies.claims_scan) against independent uniform scans."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.studies import claims_scan as cs
from nmpc_teach.studies import example2 as st

SIG = cs.MAP_CLAIMS[1]          # Fig. 4 read as "significantly"


def _uniform_significance(lo, hi, step, steps, start):
    """Fig. 4's ratio reading on a uniform grid, computed from the runs directly."""
    out = []
    for s in np.round(np.arange(lo, hi + step / 2, step), 10):
        plant = cs.claims_plant(float(s), 1.0)
        rms = [st.run_example2(plant, "unconstrained", c, steps, start).metrics["rms_after"] for c in (False, True)]
        out.append((float(s), rms[1] / rms[0] <= st.SIGNIFICANT_RATIO))
    return out


def _changes(points):
    return [(a, b) for (a, va), (b, vb) in zip(points, points[1:]) if va != vb]


def test_fine_scan_of_significance_agrees_with_a_uniform_scan_fast():
    """The same code as the full-length test below, on a short window and a small interval."""
    steps, start = 120, 60
    scan = cs.fine_scan((SIG,), (1.5, 2.0, 2.5), steps=steps, start=start, tol=0.05, n_jobs=1).scans[SIG]
    uniform = _uniform_significance(1.5, 2.5, 0.05, steps, start)
    assert scan.changes                      # the interval holds a change to find
    assert [(a, b) for a, b, _ in scan.changes] == _changes(uniform)
    assert all(b - a <= 0.05 + 1e-9 for a, b, _ in scan.changes)
    found = dict((s, v) for s, v, *_ in scan.points)
    assert all(found[s] == v for s, v in uniform if s in found)      # the same verdicts where both ran


@pytest.mark.skipif(nt.fast_mode(), reason="full length (1500 steps), many runs; run with NMPC_TEACH_FAST=0")
def test_fine_scan_of_significance_agrees_with_a_uniform_scan_at_the_printed_length():
    scan = cs.fine_scan((SIG,), steps=1500, start=500, tol=0.01).scans[SIG]
    assert scan.changes
    a, b, _ = scan.changes[0]
    uniform = _uniform_significance(round(a - 0.05, 2), round(b + 0.05, 2), 0.01, 1500, 500)
    inside = [(x, y, v) for x, y, v in scan.changes if a - 0.05 <= x and y <= b + 0.05]
    assert [(x, y) for x, y, _ in inside] == _changes(uniform)


def test_share_and_note_follow_the_points():
    pts = ((0.0, True, 1, 0), (1.0, True, 1, 0), (1.01, False, 1, 2), (2.0, False, 1, 2))
    scan = cs.ClaimScan("Fig. 5a", pts, (0.0, 1.0, 2.0), 0.01)
    assert scan.changes == ((1.0, 1.01, True),)
    assert scan.share_holding == pytest.approx((1.0 + 0.005) / 2.0)
    assert scan.holding_intervals == ((0.0, 1.0),) and "holds on 0–1" in scan.note
    flips = tuple((i / 10, i % 2 == 0, 0, 0) for i in range(11))
    assert "changes 10 times" in cs.ClaimScan("Fig. 5a", flips, (0.0, 1.0), 0.1).note
    held = cs.ClaimScan("Fig. 4", ((0.0, True, 1, 0), (1.0, True, 1, 0)), (0.0, 1.0), 0.01)
    assert "holds at all" not in held.note and "no change seen" in held.note


def test_flicker_regions_are_found_from_the_brackets_alone():
    # three changes within 0.1 flicker; two do not; a lone change far away stays outside
    assert cs.flicker_regions([(1.0, 1.01), (1.03, 1.04), (1.07, 1.08), (3.0, 3.01)]) == ((1.0, 1.08, 3),)
    assert cs.flicker_regions([(1.0, 1.01), (1.05, 1.06)]) == ()
    assert cs.flicker_regions([(1.0, 1.01), (1.09, 1.10), (1.18, 1.19)]) == ()       # 0.18 apart
    # a chain of changes 0.04 apart is one region
    chain = [(2 + 0.04 * i, 2.01 + 0.04 * i) for i in range(6)]
    assert cs.flicker_regions(chain) == ((2.0, 2.21, 6),)
    assert cs.flicker_regions([]) == ()
    with pytest.raises(ValueError, match="increasing"):
        cs.flicker_regions([(1.0, 1.01), (0.5, 0.51)])
    with pytest.raises(ValueError, match="width"):
        cs.flicker_regions([], width=0.0)


def test_a_flickering_scan_reports_the_region_and_its_share():
    # holds on 0-2, flickers on 2.00-2.06 (4 changes 0.02 apart), holds again from 2.06 (step 0.01 near)
    verdicts = [(0.0, True), (2.0, True), (2.01, False), (2.02, False), (2.03, True), (2.04, False),
                (2.05, False), (2.06, True), (3.0, True)]
    scan = cs.ClaimScan("Fig. 4", tuple((s, v, 1.0, 0.4) for s, v in verdicts), (0.0, 3.0), 0.01)
    (region,) = scan.flickers
    assert region[:3] == (2.0, 2.06, 4)
    assert region[3] == pytest.approx(scan.share_between(2.0, 2.06)) and 0 < region[3] < 1
    assert "flickers between 2 and 2.06: 4 changes seen at 0.01" in scan.note
    assert "not every change there is located" in scan.note and "located to" not in scan.note


def test_fine_scan_refuses_bad_input_before_running():
    with pytest.raises(ValueError, match="names must be"):
        cs.fine_scan(("Fig. 6",))
    with pytest.raises(ValueError, match="not on the lattice"):
        cs.fine_scan(("Fig. 5a",), (0.0, 0.015), tol=0.01)
    with pytest.raises(ValueError, match="increasing"):
        cs.fine_scan(("Fig. 5a",), (1.0, 0.0))
    with pytest.raises(ValueError, match="n_jobs"):
        cs.fine_scan(("Fig. 5a",), (0.0, 1.0), n_jobs=0)
    with pytest.raises(ValueError, match="name must be one of"):
        cs.claim_holds([], "Fig. 6")


def test_a_flickering_verdict_is_resolved_point_by_point(monkeypatch):
    """A verdict that changes at every 0.01 over a short stretch (as Fig. 4's "significantly"
    does near 2.7 at the printed length): bisection alone finds one change; the flanking
    points find all of them, as a uniform scan does. The runs are replaced by a known pattern."""
    def holds(s):
        i = round(s * 100)
        return i <= 268 or (i <= 273 and i % 2 == 0)      # holds, then flickers, then fails

    monkeypatch.setattr(cs, "case_metrics", lambda s, p, c, steps, start: {"s": s})
    monkeypatch.setattr(cs, "paper_claims", lambda m, figures=None, nominal=None: m)
    monkeypatch.setattr(cs, "claim_holds", lambda m, name: (holds(m["unconstrained"]["s"]), 1.0, 0.4))
    grid = tuple(np.round(np.arange(2.0, 3.51, 0.25), 10))
    want = [(i / 100, (i + 1) / 100) for i in range(200, 350) if holds(i / 100) != holds((i + 1) / 100)]
    assert want == [(2.68, 2.69), (2.69, 2.7), (2.7, 2.71), (2.71, 2.72), (2.72, 2.73)]
    found = cs.fine_scan((SIG,), grid, steps=10, start=5, n_jobs=1).scans[SIG]
    assert [(a, b) for a, b, _ in found.changes] == want
    alone = cs.fine_scan((SIG,), grid, steps=10, start=5, n_jobs=1, settle=0).scans[SIG]
    assert len(alone.changes) < len(want)                    # bisection alone misses the cluster


def _search(verdict_at, grid, tol, settle):
    """next_factors driven to the end on a verdict function of the factor (no run)."""
    f0, last = grid[0], round((grid[-1] - grid[0]) / tol)
    known = {f: verdict_at(f) for f in grid}
    rounds = 0
    while todo := cs.next_factors(known, f0, tol, last, settle):
        assert not set(todo) & set(known), "a known factor asked again"
        known |= {f: verdict_at(f) for f in todo}
        rounds += 1
        assert rounds < 100
    return known


@pytest.mark.parametrize("edges", [(1.234,), (0.517, 3.981), (0.999, 1.001)])
def test_next_factors_locates_every_change_the_grid_sees_to_one_step(edges):
    """Bisection on a known step function (each change in its own grid interval): every change
    is bracketed by two neighbouring lattice points, flanked by `settle` points on each side
    inside the grid."""
    tol, grid, settle = 0.01, tuple(np.round(np.arange(0.0, 5.0 + 1e-9, 0.5), 10)), 2
    verdict_at = lambda f: sum(f > e for e in edges) % 2 == 0
    known = _search(verdict_at, grid, tol, settle)
    done = sorted(known)
    found = [(a, b) for a, b in zip(done, done[1:]) if known[a] != known[b]]
    assert len(found) == len(edges)
    assert all(b - a < tol + 1e-9 and a < e <= b for (a, b), e in zip(found, edges)), found
    for a, b in found:
        for k in range(1, settle + 1):
            for f in (round(a - k * tol, 10), round(b + k * tol, 10)):
                assert f in known or not 0 <= f <= 5.0, f"flank {f} not evaluated"
    assert len(known) < len(grid) + 40 * len(edges), "not a bisection: too many points"


def test_next_factors_misses_a_pair_of_changes_inside_one_grid_interval():
    """The documented blind spot: two changes between grid factors that agree are not seen."""
    known = _search(lambda f: not 1.1 < f < 1.3, (0.0, 1.0, 2.0), 0.01, 3)
    assert sorted(known) == [0.0, 1.0, 2.0]


def test_next_factors_agrees_with_the_scan_on_its_own_pairs():
    """fine_scan's result is a fixed point: one more round of next_factors asks for nothing."""
    steps, start = 10, 5
    scan = cs.fine_scan((SIG,), (1.0, 1.5, 2.0), steps=steps, start=start, tol=0.1, n_jobs=1,
                        settle=1).scans[SIG]
    known = {s: v for s, v, *_ in scan.points}
    assert cs.next_factors(known, 1.0, 0.1, 10, settle=1) == []


def test_next_factors_refuses_a_bad_step():
    with pytest.raises(ValueError, match="tol"):
        cs.next_factors({0.0: True}, 0.0, 0.0, 3)
    with pytest.raises(ValueError, match="settle"):
        cs.next_factors({0.0: True}, 0.0, 0.1, 3, settle=-1)
