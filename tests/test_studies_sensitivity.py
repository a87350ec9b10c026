"""Sensitivity (nmpc_teach.studies.sensitivity): two runs of the printed plant 1e-13 apart per step."""

import numpy as np
import pytest

from figure_checks import figure_problems
from nmpc_teach.examples import ge_li_lee_plant
from nmpc_teach.studies import example2 as st
from nmpc_teach.studies import sensitivity as se


# -- sensitivity: two runs 1e-13 apart per step ----------------------------------------------

@pytest.fixture(scope="module")
def fig4_sensitivity():
    return se.sensitivity("unconstrained", 1e-13, seed=1, steps=250, start=200)


def test_two_runs_1e13_apart_part_before_step_200_and_agree_over_the_first_40(fig4_sensitivity):
    s = fig4_sensitivity
    assert s.parted is not None and s.parted < 200
    assert s.agree_over(40) < 1e-11                         # still of the perturbation's size
    assert np.max(s.difference[s.parted:s.parted + 5]) > s.threshold
    assert s.amplified is not None and 40 < s.amplified < s.parted
    assert s.growth_per_step > 1.2                          # it grows, step by step
    # step 1 differs by exactly the first perturbation (the same x(0), the same u(0))
    noise = ge_li_lee_plant(perturbation=1e-13, seed=1).noise(0)
    assert s.difference[0] == 0.0
    np.testing.assert_allclose(s.difference[1], np.max(np.abs(noise)), rtol=1e-3)
    assert s.output_difference.size == 250 and s.difference.size == 251


def test_sensitivity_reuses_a_base_run_and_refuses_bad_input(fig4_sensitivity):
    base = st.run_example2(None, "unconstrained", True, 250, 200)
    again = se.sensitivity("unconstrained", 1e-13, seed=1, steps=250, start=200, base=base)
    np.testing.assert_array_equal(again.difference, fig4_sensitivity.difference)
    other = se.sensitivity("unconstrained", 1e-13, seed=2, steps=250, start=200, base=base)
    assert not np.array_equal(other.difference, fig4_sensitivity.difference)
    with pytest.raises(ValueError, match="base must be"):
        se.sensitivity("unconstrained", steps=100, start=50, base=base)
    with pytest.raises(ValueError, match="perturbation"):
        se.sensitivity("unconstrained", 0.0, steps=100, start=50)
    with pytest.raises(ValueError, match="case"):
        se.sensitivity("fig4", steps=100, start=50)
    with pytest.raises(ValueError, match="plant_kw"):
        se.sensitivity("unconstrained", steps=100, start=50, plant_kw={"seed": 3})


def test_sensitivity_figure(fig4_sensitivity):
    fig = se.sensitivity_figure([fig4_sensitivity])
    assert figure_problems(fig) == []
    ax = fig.axes[0]
    assert ax.get_yscale() == "log" and ax.get_title() == st.TITLES["unconstrained"]
    assert any(f"parted at $k$ = {fig4_sensitivity.parted}" in t.get_text() for t in ax.get_legend().get_texts())
    with pytest.raises(ValueError, match="Sensitivity"):
        se.sensitivity_figure([])


def test_an_ensemble_members_kept_run_is_the_perturbed_run():
    from nmpc_teach.studies import ensemble as en
    ens = en.perturbed_ensemble(1, seed=1, steps=120, start=100, n_jobs=1, keep_runs=True)
    base = st.run_example2(None, "unconstrained", True, 120, 100)
    kept = se.sensitivity("unconstrained", seed=1, steps=120, start=100, base=base,
                          other=ens.runs[0]["unconstrained"]["with"])
    ran = se.sensitivity("unconstrained", seed=1, steps=120, start=100, base=base)
    np.testing.assert_array_equal(kept.difference, ran.difference)
    with pytest.raises(ValueError, match="other must be"):
        se.sensitivity("unconstrained", steps=120, start=100, base=base, other=base)
