"""Notebook 10's claims, each alone on a hand-made table: the verdict follows the numbers."""

import numpy as np
import pandas as pd
import pytest

from nmpc_teach.studies import alternatives_claims as ac


def _offsets(bias_state=0.05, bias_output=0.0, w_state=0.0, w_output=0.1):
    rows = []
    for plant, dist, row, err in (("stable", "output bias", "state, gain 1", bias_state),
                                  ("stable", "output bias", "output, gain 1 (DMC)", bias_output),
                                  ("integrating", "state w", "state, gain 1", w_state),
                                  ("integrating", "state w", "output, gain 1 (DMC)", w_output)):
        rows.append({"plant": plant, "disturbance": dist, "row": row, "max |y − r|, last samples": err,
                     "offset-free": err < 1e-4})
    return pd.DataFrame(rows).set_index(["plant", "disturbance", "row"])


def test_the_disturbance_model_claims_follow_the_offsets():
    assert ac.claim_output_model_removes_a_sensor_bias(_offsets())["verdict"] is True
    assert ac.claim_output_model_removes_a_sensor_bias(_offsets(bias_state=0.0))["verdict"] is False
    assert ac.claim_state_model_removes_a_state_disturbance(_offsets())["verdict"] is True
    assert ac.claim_state_model_removes_a_state_disturbance(_offsets(w_output=0.0))["verdict"] is False


def _table(rough=(0.01, 0.05), rms=(0.4, 0.3), same=True):
    rows = []
    for case in ("unconstrained", "input"):
        for name, r, e in (("offset-free, gain 0.3", rough[0], rms[0]), ("Sec. IV, Hh=1", rough[1], rms[1]),
                           ("offset-free, gain 1", 0.02, 0.35),
                           ("Sec. IV, bias only, Hh=1", 0.02 if same else 0.021, 0.35)):
            rows.append({"case": case, "correction": name, "roughness": r, "RMS(y − r)": e})
    return pd.DataFrame(rows).set_index(["case", "correction"])


def test_the_correction_table_claims_follow_the_table():
    assert ac.claim_gain_one_is_bias_only(_table())["verdict"] is True
    row = ac.claim_gain_one_is_bias_only(_table(same=False))
    assert row["verdict"] is False and "1.0e-03" in row["numbers"]
    assert ac.claim_gain_one_is_bias_only(_table().drop("offset-free, gain 1", level=1)) is None
    assert ac.claim_filter_gives_a_smoother_input(_table())["verdict"] is True
    assert ac.claim_filter_gives_a_smoother_input(_table(rough=(0.06, 0.05)))["verdict"] is False
    assert ac.claim_section_iv_tracks_better(_table())["verdict"] is True
    assert ac.claim_section_iv_tracks_better(_table(rms=(0.2, 0.3)))["verdict"] is False


def _sweep(measured=(0.5, 1.2, 0.9, 1.1), helps=(True, False, True, False), rms=(0.9, 1.3, 0.8, 1.1)):
    omega, alpha = (0.05, 2.0, 0.05, 2.0), (1.0, 1.0, 0.3, 0.3)
    theory = (0.5, 1.2, 0.95, 1.05)
    return pd.DataFrame({"ω [rad/step]": omega, "gain α": alpha, "measured ratio": measured,
                         "theory ρ_α(ω)": theory, "theory: helps": [t < 1 for t in theory],
                         "run: helps": helps, "closed-loop RMS / none": rms})


def test_the_sweep_claims_follow_the_sweep():
    assert ac.claim_theory_predicts_the_runs(_sweep())["verdict"] is True
    assert ac.claim_theory_predicts_the_runs(_sweep(measured=(0.5, 1.5, 0.9, 1.1)))["verdict"] is False
    assert ac.claim_theory_tells_when_the_loop_gains(_sweep())["verdict"] is True
    row = ac.claim_theory_tells_when_the_loop_gains(_sweep(helps=(True, True, True, False)))
    assert row["verdict"] is False and "75%" in row["numbers"]
    assert ac.claim_small_gain_on_a_fast_mismatch(_sweep())["verdict"] is True        # α 0.3: 1.1 < 1.3
    assert ac.claim_small_gain_on_a_fast_mismatch(_sweep(rms=(0.9, 1.0, 0.8, 1.1)))["verdict"] is False
    assert ac.claim_large_gain_on_a_slow_mismatch(_sweep(rms=(0.7, 1.3, 0.8, 1.1)))["verdict"] is True
    assert ac.claim_large_gain_on_a_slow_mismatch(_sweep())["verdict"] is False       # α 0.3: 0.8 < 0.9
    assert ac.claim_small_gain_on_a_fast_mismatch(_sweep().iloc[[0, 2]]) is None
    sections = pd.DataFrame({"ω [rad/step]": (0.05, 2.0), "correction": ("Sec. IV, Hh=1",) * 2,
                             "closed-loop RMS / none": (0.905, 1.3)})
    assert ac.claim_section_iv_agrees_with_gain_one(_sweep(), sections)["verdict"] is True
    sections["closed-loop RMS / none"] = (1.0, 1.3)
    assert ac.claim_section_iv_agrees_with_gain_one(_sweep(), sections)["verdict"] is False
    assert ac.claim_section_iv_agrees_with_gain_one(_sweep(), sections.assign(**{"ω [rad/step]": (1.0, 3.0)})) is None


def _estimators(x4=(0.01, 0.02, 0.001), ms=(0.5, 0.6, 0.1), rms=(0.3, 0.31, 0.2)):
    return pd.DataFrame({"RMS error x4": x4, "time per update [ms]": ms, "RMS(y − r)": rms},
                        index=pd.Index(["Newton N=4", "Newton N=8", "EKF (ours)"], name="estimator"))


@pytest.mark.parametrize("claim, bad", [
    (ac.claim_filters_estimate_x4_better, dict(x4=(0.01, 0.02, 0.05))),
    (ac.claim_our_ekf_is_cheaper, dict(ms=(0.5, 0.6, 0.9))),
    (ac.claim_better_estimate_tracks_better, dict(rms=(0.3, 0.31, 0.4)))])
def test_the_estimator_claims_follow_the_table(claim, bad):
    assert claim(_estimators())["verdict"] is True
    assert claim(_estimators(**bad))["verdict"] is False
    assert claim(_estimators().loc[["Newton N=4", "Newton N=8"]]) is None
    assert set(claim(_estimators())) == {"claim", "verdict", "numbers", "reading"}
    assert np.isfinite(len(claim(_estimators())["reading"]))
