"""Notebook 10's study (nmpc_teach.studies.alternatives): the runs, tables, verdicts and
figures, on short windows."""

import numpy as np
import pytest

import offset_free_runs

from nmpc_teach.examples.robot import flexible_joint_robot
from figure_checks import figure_problems
from nmpc_teach.studies import alternatives as alt
from nmpc_teach.studies import offset_free


@pytest.fixture(scope="module")
def example1_runs():
    return [alt.estimator_run(name, 40, 0.01, 1e-4) for name in ("full state",) + alt.ESTIMATORS]


@pytest.fixture(scope="module")
def example2_runs():
    return list(offset_free_runs.example2_runs())      # shared with the other module: run once


def test_mismatch_plant_differs_from_the_model_only_by_the_payload():
    model, plant = flexible_joint_robot(0.01), alt.robot_mismatch_plant(0.01, 1.2)
    x = np.array([0.3, 0.1, 0.2, -0.1])
    assert np.abs(plant.step(x, 0.5) - model.step(x, 0.5)).max() > 1e-5
    np.testing.assert_allclose(alt.robot_mismatch_plant(0.01, 1.0).step(x, 0.5), model.step(x, 0.5))


def test_estimator_runs_and_table(example1_runs):
    table = alt.estimator_table(example1_runs[1:])
    assert list(table.index) == list(alt.ESTIMATORS)
    assert table.loc["Newton N=4", "time / Newton N=4"] == pytest.approx(1.0)
    assert (table["time per update [ms]"] > 0).all() and not table["diverged"].any()
    assert np.isnan(example1_runs[0].time_per_step)              # full state: no estimator
    np.testing.assert_array_equal(example1_runs[0].estimation_error, 0.0)
    # a filter beats the Newton observer on x4 with noise (the notebook's verdict; it can fail)
    assert table.loc["EKF (ours)", "RMS error x4"] < table.loc["Newton N=4", "RMS error x4"]


def test_timed_observer_counts_every_update(example1_runs):
    run = example1_runs[1]
    assert run.result.y.size == 40 and np.isfinite(run.time_per_step)


def test_ekf_agreement_is_round_off(example1_runs):
    ekf = next(r for r in example1_runs if r.name == "EKF (ours)")
    assert alt.ekf_agreement(ekf) < 1e-8


def test_breaking_points_find_a_break():
    points = alt.breaking_points(("Newton N=4",), (0.0, 1.0), (0.01,), steps=40)
    assert points["broken"].tolist() == [False, True]
    table = alt.breaking_table(points)
    assert table.loc["Newton N=4", "breaks at σ (ts = 0.01 s)"] == 1.0
    with pytest.raises(ValueError, match="increasing"):
        alt.breaking_points(("Newton N=4",), (1.0, 0.0), (0.01,), steps=40)


def test_make_estimator_names_bad_labels():
    with pytest.raises(ValueError, match="name"):
        alt.make_estimator("UKF", flexible_joint_robot(0.01))


def test_verdicts_are_computed(example1_runs, example2_runs):
    sweep = offset_free.frequency_sweep((0.05, np.pi), (1.0, 0.3), steps=240, start=100)
    v = alt.verdicts(offset_free.correction_table(example2_runs), sweep, alt.estimator_table(example1_runs[1:]))
    assert v["verdict"].map(type).eq(bool).all()
    assert v.loc["gain 1 ≡ Section IV bias-only, Hh = 1", "verdict"]
    assert {"numbers", "reading"} <= set(v.columns)


def test_figures_have_no_problems(example1_runs, example2_runs):
    sweep = offset_free.frequency_sweep((0.5,), (1.0,), steps=100, start=50, sections=())
    for fig in (alt.estimator_figure(example1_runs[1:4]), offset_free.frequency_figure(sweep),
                offset_free.correction_figure([r for r in example2_runs if r.case == "input"][:3])):
        assert figure_problems(fig) == []




def test_estimator_metrics_are_the_table_s_row(example1_runs):
    """The dashboard's numbers line and the table read one function."""
    run = example1_runs[1]
    met = alt.estimator_metrics(run)
    e = run.estimation_error[10:]
    np.testing.assert_allclose([met[f"RMS error x{i}"] for i in range(1, 5)], np.sqrt(np.nanmean(e ** 2, axis=0)))
    assert met["RMS(y − r)"] == pytest.approx(np.sqrt(np.mean(run.result.error ** 2)))
    row = alt.estimator_table(example1_runs[1:]).loc[run.name]
    assert row["RMS error x4"] == met["RMS error x4"]
