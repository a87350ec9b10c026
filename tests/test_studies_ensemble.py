"""Ensembles (nmpc_teach.studies.ensemble): members from a seed, Wilson intervals, the same
numbers serially, with joblib on all cores and on a Dask LocalCluster."""

import numpy as np
import pytest

from nmpc_teach import fast_mode
from nmpc_teach.examples import ge_li_lee_plant

from nmpc_teach.studies import ensemble as en
from nmpc_teach.studies import example2 as st
from nmpc_teach.studies import shares, tables
from nmpc_teach.studies.claims_scan import CLAIM_NAMES, MAP_CLAIMS, claim_holds, claim_name

SMALL = dict(n=3, seed=1, steps=(60, 80), start=(20, 40))


def test_members_are_drawn_from_the_seed_within_their_ranges():
    a, b = en.ensemble_members(**SMALL), en.ensemble_members(**SMALL)
    assert a == b and a != en.ensemble_members(**{**SMALL, "seed": 2})
    for m in a:
        assert 60 <= m.steps <= 80 and 20 <= m.start <= 40 and 0 <= m.phase < en.REFERENCE_PERIOD
        assert all(abs(v - 0.1) <= 0.2 for v in m.x0)
    fixed = en.ensemble_members(2, steps=1500, start=500, phase=False, x0=0.0)
    assert all((m.steps, m.start, m.phase, m.x0) == (1500, 500, 0, (0.1, 0.1)) for m in fixed)
    with pytest.raises(ValueError, match="start must lie inside"):
        en.ensemble_members(1, steps=50, start=60)


def test_a_member_of_the_paper_is_the_papers_run():
    (m,) = en.ensemble_members(1, steps=60, start=30, phase=False, x0=0.0)
    got, got_metrics = en.claims_member(m)
    metrics = {case: st.compare_correction(None, case, 60, 30).metrics for case in st.CASES}
    claims = st.paper_claims(metrics, nominal=st.nominal_input_metrics(60, 30))
    assert got == {name: claim_holds(claims, name) for name in CLAIM_NAMES}
    assert got_metrics == metrics


def test_the_ensemble_gives_the_same_numbers_serially_with_joblib_and_on_dask():
    serial = en.claims_ensemble(n_jobs=1, **SMALL)
    assert serial.verdicts == en.claims_ensemble(n_jobs=-1, **SMALL).verdicts
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        assert serial.verdicts == en.claims_ensemble(client=client, **SMALL).verdicts
    table = serial.table()
    assert table["claim"].tolist() == list(CLAIM_NAMES) and set(MAP_CLAIMS) <= set(CLAIM_NAMES)
    for _, row in table.iterrows():
        vs = serial.verdicts["paper's QP", row["claim"]]
        k = sum(v[0] for v in vs)
        assert row["share"] == k / 3 and row["95 % interval, low"] <= k / 3 <= row["95 % interval, high"]
        assert row["median with"] == np.median([v[2] for v in vs])


def test_controllers_ensemble_compares_the_qp_with_the_exact_nmpc():
    ens = en.controllers_ensemble(n=1, seed=0, steps=40, start=20, n_jobs=1)
    m = ens.members[0]
    assert set(ens.verdicts) == {("paper's QP", c) for c in en.CONTROLLER_CLAIMS} | \
        {("exact NMPC (IPOPT)", c) for c in en.CONTROLLER_CLAIMS[:2]}
    runs = en.controllers_member(m)
    ok, wo, wi = ens.verdicts["paper's QP", en.CONTROLLER_CLAIMS[0]][0]
    assert (wo, wi) == (runs["paper's QP"]["without"]["rms_after"], runs["paper's QP"]["with"]["rms_after"])
    assert ok == (wi < wo)
    with pytest.raises(ValueError, match="controllers must be among"):
        en.controllers_ensemble(n=1, controllers=("do-mpc",))


# -- ensembles of perturbed runs: the chaotic printed plant -----------------------------------

PERTURBED = dict(n=3, seed=5, steps=150, start=100)     # Fig. 4's runs part near step 90


def test_perturbed_members_keep_the_papers_window_and_differ_by_their_seed():
    ms = en.perturbed_members(**PERTURBED)
    assert [m.seed for m in ms] == [5, 6, 7] and all(m.perturbation == 1e-13 for m in ms)
    assert all((m.steps, m.start, m.phase, m.x0) == (150, 100, 0, (0.1, 0.1)) for m in ms)
    assert ms[1].plant() == ge_li_lee_plant(perturbation=1e-13, seed=6)
    assert en.ensemble_members(2, seed=3, steps=100, start=50)[0].perturbation == 0.0   # unchanged default
    with pytest.raises(ValueError, match="perturbation must be positive"):
        en.perturbed_members(2, perturbation=0.0)
    with pytest.raises(ValueError, match="plant_kw"):
        ms[0].plant({"seed": 1})


@pytest.fixture(scope="module")
def perturbed():
    return en.perturbed_ensemble(n_jobs=1, **PERTURBED)


def test_perturbed_shares_are_reproducible_from_their_seeds_and_equal_on_both_engines(perturbed):
    again = en.perturbed_ensemble(n_jobs=1, **PERTURBED)
    assert again.verdicts == perturbed.verdicts and again.metrics == perturbed.metrics
    parallel = en.perturbed_ensemble(n_jobs=-1, **PERTURBED)
    assert parallel.verdicts == perturbed.verdicts and parallel.metrics == perturbed.metrics
    # the members are not one run three times: 1e-13 per step moves Fig. 4's RMS error
    rms = {m["unconstrained"]["with"]["rms_after"] for m in perturbed.metrics}
    assert len(rms) == 3
    # each member is the run of its own plant
    m = perturbed.members[2]
    run = st.run_example2(m.plant(), "unconstrained", True, m.steps, m.start)
    assert perturbed.metrics[2]["unconstrained"]["with"] == run.metrics


def test_the_ensemble_table_and_magnitudes_follow_the_members(perturbed):
    table = perturbed.table()
    for _, row in table.iterrows():
        vs = perturbed.verdicts["paper's QP", row["claim"]]
        k = sum(v[0] for v in vs)
        assert row["verdict"] == shares.ensemble_verdict(k, 3)
        assert row["lowest with"] == min(v[2] for v in vs) and row["highest with"] == max(v[2] for v in vs)
    mags = perturbed.magnitudes().set_index("quantity")
    assert list(mags.index) == list(en.MAGNITUDES)
    ratio = [m["unconstrained"]["with"]["rms_after"] / m["unconstrained"]["without"]["rms_after"]
             for m in perturbed.metrics]
    row = mags.loc["Fig. 4: RMS error after, with ÷ without"]
    assert (row["median"], row["lowest"], row["highest"]) == (np.median(ratio), min(ratio), max(ratio))
    with pytest.raises(ValueError, match="name must be one of"):
        perturbed.values("nonsense")


def test_claims_share_table_puts_each_claims_share_beside_the_run(perturbed):
    claims = st.paper_claims(perturbed.metrics[0], nominal=st.nominal_input_metrics(150, 100))
    df = en.claims_share_table(claims, perturbed)
    assert len(df) == len(claims)
    for c, (_, row) in zip(claims, df.iterrows()):
        sh = perturbed.count(claim_name(c))
        assert row["holds in [runs]"] == f"{sh.k} of {sh.n}" and row["over the ensemble"] == sh.verdict
        assert row["this run"] == (tables.HOLDS if c.holds else tables.FAILS)


@pytest.mark.slow
@pytest.mark.skipif(fast_mode(), reason="full length only: set NMPC_TEACH_FAST=0")
def test_the_full_length_ensemble_reports_what_independent_runs_measured():
    """20 perturbed runs of the paper's window (about a minute on two cores): Fig. 5a and Fig. 5b's
    unaffected reading fail, Fig. 4's plain reading holds, its "significantly" depends on the run;
    the magnitudes' ranges contain what independent runs measured (Fig. 4's ratio 0.42–0.57)."""
    ens = en.perturbed_ensemble(20, n_jobs=-1)
    assert ens.count("Fig. 5a").verdict == tables.FAILS
    assert ens.count(MAP_CLAIMS[4]).verdict == tables.FAILS
    assert ens.count("Fig. 4").verdict == tables.HOLDS
    sig = ens.count(MAP_CLAIMS[1])
    assert sig.verdict == shares.DEPENDS and 0.25 <= sig.share <= 0.9
    lo, hi = sig.interval
    assert lo <= 8 / 11 <= hi or lo <= 20 / 25 <= hi                  # the referee's noisy shares
    ratio = ens.values("Fig. 4: RMS error after, with ÷ without")
    assert 0.42 <= np.median(ratio) <= 0.57
