"""Shares (nmpc_teach.studies.shares): Wilson intervals and the verdict a share allows."""

import pytest

from nmpc_teach.studies import shares as en
from nmpc_teach.studies import tables


def test_wilson_interval():
    lo, hi = en.wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)       # the textbook value
    lo, hi = en.wilson_interval(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)
    with pytest.raises(ValueError, match="at most n"):
        en.wilson_interval(4, 3)


def test_verdicts_say_holds_only_from_90_and_does_not_hold_only_up_to_10_percent():
    assert en.ensemble_verdict(18, 20) == tables.HOLDS and en.ensemble_verdict(17, 20) == en.DEPENDS
    assert en.ensemble_verdict(2, 20) == tables.FAILS and en.ensemble_verdict(3, 20) == en.DEPENDS
    assert en.ensemble_verdict(10, 10) == tables.HOLDS and en.ensemble_verdict(0, 10) == tables.FAILS
    # too few runs to decide: what they measured, never "holds" / "does not hold"
    assert en.ensemble_verdict(4, 4) == "in all 4 runs" and en.ensemble_verdict(0, 9) == "in none of the 9 runs"
    assert en.ensemble_verdict(1, 1) == "in the one run" and en.ensemble_verdict(0, 1) == "not in the one run"
    assert en.ensemble_verdict(3, 4) == en.DEPENDS
    s = en.Share(9, 20)
    assert s.verdict == en.DEPENDS and s.interval == en.wilson_interval(9, 20)
    assert s.text() == "depends on the run: 9 of 20 (45 %, 95 % interval 26–66 %)"
    with pytest.raises(ValueError, match="at most n"):
        en.ensemble_verdict(3, 2)
