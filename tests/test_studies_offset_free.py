"""Notebook 10's Section IV study (nmpc_teach.studies.offset_free): Example 2's runs with
Section IV's correction and the offset-free estimator, the table, the ω sweep against the
theory, on short windows."""

import numpy as np
import pytest

import offset_free_runs

from nmpc_teach.disturbance import filtered_error_ratio
from nmpc_teach.examples.ge_li_lee import ge_li_lee_plant
from nmpc_teach.examples.robot import flexible_joint_robot
from nmpc_teach.studies import offset_free as alt


@pytest.fixture(scope="module")
def example2_runs():
    return list(offset_free_runs.example2_runs())      # shared with the other module: run once


def test_make_correction_names_bad_labels():
    for bad in ("Sec. IV", "offset-free, gain fast", "kalman"):
        with pytest.raises(ValueError, match="unknown correction"):
            alt.make_correction(bad, flexible_joint_robot(0.01), 0)
    with pytest.raises(ValueError, match="case"):
        alt.correction_run("none", case="both", steps=20, start=5)
    with pytest.raises(ValueError, match="start"):
        alt.correction_run("none", steps=20, start=20)


def test_correction_table_and_roughness(example2_runs):
    table = alt.correction_table(example2_runs)
    assert table.loc[("unconstrained", "none"), "RMS / none"] == 1.0
    # gain 1 is Section IV's bias-only Hh = 1: every metric equal
    a = table.loc[("unconstrained", "Sec. IV, bias only, Hh=1")]
    b = table.loc[("unconstrained", "offset-free, gain 1")]
    assert (a == b).all()
    run = example2_runs[1]
    assert alt.roughness(run.result, run.start) == pytest.approx(np.mean(np.abs(np.diff(run.result.u[run.start:]))))
    assert table.xs("input")["largest |u|"].max() <= 0.5 + 1e-9


def test_frequency_sweep_agrees_with_the_theory():
    sweep = alt.frequency_sweep((0.05, np.pi), (1.0, 0.3), steps=240, start=100)
    sec = sweep[sweep["correction"] == "Sec. IV, Hh=1"]
    assert len(sec) == 2 and sec["theory ρ_α(ω)"].isna().all() and (sec["closed-loop RMS / none"] > 0).all()
    filt = sweep[sweep["gain α"].notna()]
    np.testing.assert_allclose(filt["theory ρ_α(ω)"], [filtered_error_ratio(w, a) for w in (0.05, np.pi)
                                                       for a in (1.0, 0.3)])
    assert np.max(np.abs(filt["measured ratio"] - filt["theory ρ_α(ω)"])) < 0.05
    assert (filt["theory: helps"] == filt["run: helps"]).all()


def test_prediction_error_ratio_of_no_correction_is_one():
    run = alt.correction_run("none", ge_li_lee_plant(blend=0.0, frequency=0.5), "unconstrained", 120, 60)
    assert alt.prediction_error_ratio(run) == pytest.approx(1.0)   # Δf = NaN → no correction: ratio of z to z


def test_offset_study_shows_which_disturbance_model_removes_which_offset():
    """The textbook pattern: the state disturbance (measured state) cannot see a sensor bias;
    the output disturbance (y only) removes both offsets on a stable model but not a
    constant input disturbance through an integrator (its model state runs open loop)."""
    df = alt.offset_study()
    free = df["offset-free"]
    assert not free.xs("none", level="estimator").any()
    for plant in ("stable", "integrating"):
        assert free[(plant, "state w", "state, gain 1")]
        assert not free[(plant, "output bias", "state, gain 1")]
        for est in ("output, gain 1 (DMC)", "output, Kalman"):
            assert free[(plant, "output bias", est)]
            assert free[(plant, "state w", est)] == (plant == "stable")
    assert (df["max |y − r|, last samples"][~free] > 1e-2).all()     # no borderline verdict
    with pytest.raises(ValueError, match="tol"):
        alt.offset_study(tol=-1.0)


def test_the_output_disturbance_row_runs_dmc_as_the_loops_observer():
    run = alt.correction_run("output disturbance, gain 1", None, "unconstrained", 60, 30)
    est = run.correction
    assert est.kind == "output" and est.observer is not None
    # the controller was given the model's own state, run open loop from the plant's start
    xm = est.x0.copy()
    for k in range(1, 5):
        xm = est.model.step(xm, run.result.u[k - 1])
    np.testing.assert_allclose(run.result.x_hat[4], xm, rtol=0, atol=1e-12)
    assert np.all(np.isfinite(est.delta_y[:, 0]))          # on from k = 0


def test_corrections_ensemble_counts_each_member_against_none_and_the_best():
    ens = alt.corrections_ensemble(2, seed=1, n_jobs=1, steps=(80, 100), start=(30, 50))
    t = alt.corrections_ensemble_table(ens)
    labels = ("Sec. IV, Hh=1", "offset-free, gain 0.3", "output disturbance, gain 1")
    assert set(t.index.get_level_values(0)) == set(labels)
    # exactly one correction is the lowest in each member (ties aside), and the counts agree
    lowest = [ens.verdicts[(lab, alt.CORRECTION_CLAIMS[1])] for lab in labels]
    for j in range(2):
        assert sum(v[j][0] for v in lowest) >= 1
        best = min(v[j][2] for v in lowest)
        assert all(v[j][1] == best for v in lowest)
    # the member's own run, rebuilt, gives the same RMS as the ensemble's entry
    m = ens.members[0]
    again = alt.corrections_member(m, ("Sec. IV, Hh=1",), "input")
    assert again["Sec. IV, Hh=1"]["RMS(y − r)"] == ens.verdicts[("Sec. IV, Hh=1", alt.CORRECTION_CLAIMS[0])][0][2]
    assert again["none"]["RMS(y − r)"] == ens.verdicts[("Sec. IV, Hh=1", alt.CORRECTION_CLAIMS[0])][0][1]
    with pytest.raises(ValueError, match="labels"):
        alt.corrections_ensemble(2, labels=("none",), n_jobs=1)
    with pytest.raises(ValueError, match="unknown correction"):
        alt.corrections_ensemble(2, labels=("Sec. V",), n_jobs=1)


def test_offset_free_rank_is_the_textbook_condition_per_row():
    """rank [[I − A, −B_d], [C, C_d]] = n + n_d: the output disturbance passes on the stable
    plant and fails on the integrating one (a state offset along the integrator looks like d);
    the state model with the measured state always passes."""
    import numpy as np
    from nmpc_teach.disturbance import offset_free_rank
    stable = np.array([[0.9, 0.1], [0.0, 0.8]])
    integrating = np.array([[1.0, 0.1], [0.0, 0.9]])
    C = np.array([[1.0, 0.0]])
    assert offset_free_rank(stable, C, np.zeros((2, 1)), np.ones((1, 1))) == (3, 3)
    assert offset_free_rank(integrating, C, np.zeros((2, 1)), np.ones((1, 1))) == (2, 3)
    assert offset_free_rank(integrating, np.eye(2), np.eye(2), np.zeros((2, 2))) == (4, 4)
    assert offset_free_rank(stable, C, np.eye(2), np.zeros((1, 2)))[0] < 4      # n_d > n_y fails
    with pytest.raises(ValueError, match="do not fit"):
        offset_free_rank(stable, np.eye(3), np.zeros((2, 1)), np.ones((3, 1)))
    df = alt.offset_study(steps=60, settle=10)
    col = df["rank condition"]
    assert col.loc[("integrating", "state w", "output, gain 1 (DMC)")] == "2 < 3"
    assert col.loc[("stable", "state w", "output, gain 1 (DMC)")] == "3 = 3"
    assert (col.xs("none", level="estimator") == "—").all()
    assert (col.xs("state, gain 1", level="estimator") == "4 = 4").all()
