"""When one-step-old information helps (nmpc_teach.studies.mismatch): the mismatch and horizon studies."""


import numpy as np
import pytest

from nmpc_teach.examples import ge_li_lee_plant
from nmpc_teach.studies import example2 as st
from nmpc_teach.studies import mismatch as mis


def test_correction_helps_additive_slow_mismatch_and_hurts_sign_flipping():
    """The measured rule of notebook 06, on short runs."""
    slow = st.compare_correction(ge_li_lee_plant(blend=0.0, frequency=0.005), steps=260, start=60).metrics
    assert slow["with"]["rms_after"] < 0.2 * slow["without"]["rms_after"]
    assert slow["without"]["rho"] < 0.1
    flip = st.compare_correction(ge_li_lee_plant(blend=0.0, frequency=np.pi), steps=260, start=60).metrics
    assert flip["with"]["rms_after"] > flip["without"]["rms_after"]
    assert flip["without"]["rho"] > 1.9


def test_study_tables_have_a_row_per_result():
    rows = mis.mismatch_study(plants={"printed": {}, "additive": {"blend": 0.0}},
                             cases=("unconstrained",), steps=60, start=30)
    assert [(r.plant, r.case) for r in rows] == [("printed", "unconstrained"), ("additive", "unconstrained")]
    table = mis.mismatch_table(rows)
    assert len(table) == 2 and "RMS with / without" in table.columns
    np.testing.assert_allclose(table["RMS with / without"], [r.rms_with / r.rms_without for r in rows])
    hrows = mis.horizon_study(Hhs=(1, 2), steps=60, start=30)
    assert [(r.Hh, r.bias_only) for r in hrows] == [(1, False), (1, True), (2, False), (2, True)]
    table = mis.horizon_table({"printed": hrows})
    assert len(table) == 4 and st.METRIC_HEADERS["guarded"] in table.columns
    with pytest.raises(ValueError, match="unknown metric"):
        st.metrics_table({}, columns=("nope",))


def test_horizon_study_uses_a_given_run_and_gives_the_rows_it_would_compute():
    made = st.compare_correction(None, "input", 60, 30)
    reused = mis.horizon_study(None, "input", (1, 2), 60, 30, runs={(1, False): made.with_})
    fresh = mis.horizon_study(None, "input", (1, 2), 60, 30)
    assert [(r.Hh, r.bias_only) for r in reused] == [(r.Hh, r.bias_only) for r in fresh]
    for a, b in zip(reused, fresh):
        assert a.metrics == b.metrics
    assert reused[0].metrics is made.with_.metrics   # the given run, not a new one
    with pytest.raises(ValueError, match=r"runs\[\(1, False\)\] is a run of 60 steps from k=30"):
        mis.horizon_study(None, "input", (1,), 80, 30, runs={(1, False): made.with_})
    with pytest.raises(ValueError, match="runs must be None or a dict"):
        mis.horizon_study(None, "input", (1,), 60, 30, runs=[made.with_])


# -- where the claims hold: the map over the plant's factors and the thresholds ---------------



def test_horizon_study_runs_equal_separate_runs():
    """The two variants of one Hh share their steps before the switch-on (simulated once):
    their metrics equal those of separate runs exactly (the printed plant is chaotic, so only
    the same arithmetic gives the same numbers)."""
    rows = mis.horizon_study(None, "input", (1, 3), 200, 70)
    assert [(r.Hh, r.bias_only) for r in rows] == [(1, False), (1, True), (3, False), (3, True)]
    for r in rows:
        assert r.metrics == st.run_example2(None, "input", True, 200, 70, r.Hh, r.bias_only).metrics
