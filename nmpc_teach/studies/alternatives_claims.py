"""Notebook 10's claims, one function each: a claim, its verdict computed from a study's table.

Each ``claim_*`` takes the table it reads (:func:`~nmpc_teach.studies.offset_free.offset_study`,
:func:`~nmpc_teach.studies.offset_free.correction_table`, the filtered rows of
:func:`~nmpc_teach.studies.offset_free.frequency_sweep`, or
:func:`~nmpc_teach.studies.alternatives.estimator_table`) and returns one row,
``{"claim", "verdict", "numbers", "reading"}``, or None when the table lacks the rows it needs;
:func:`nmpc_teach.studies.alternatives.verdicts` puts them together.
"""

from __future__ import annotations

import numpy as np

__all__ = ["claim_output_model_removes_a_sensor_bias",
           "claim_state_model_removes_a_state_disturbance",
           "claim_gain_one_is_bias_only", "claim_theory_predicts_the_runs",
           "claim_theory_tells_when_the_loop_gains",
           "claim_small_gain_on_a_fast_mismatch", "claim_large_gain_on_a_slow_mismatch",
           "claim_section_iv_agrees_with_gain_one",
           "claim_filter_gives_a_smoother_input", "claim_section_iv_tracks_better",
           "claim_filters_estimate_x4_better", "claim_our_ekf_is_cheaper",
           "claim_better_estimate_tracks_better"]


def _row(claim, verdict, numbers, reading):
    return {"claim": claim, "verdict": bool(verdict), "numbers": numbers, "reading": reading}


def claim_output_model_removes_a_sensor_bias(offsets):
    """:func:`~nmpc_teach.studies.offset_free.offset_study`: on the stable plant the output model
    (DMC) is offset-free under an output bias, the state model is not.

    Parameters
    ----------
    offsets : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.offset_study`'s table.

    Returns
    -------
    dict
        ``{"claim", "verdict", "numbers", "reading"}``.
    """
    free, err = offsets["offset-free"], offsets["max |y − r|, last samples"]
    key = ("stable", "output bias")
    ok = bool(free[key + ("output, gain 1 (DMC)",)] and not free[key + ("state, gain 1",)])
    return _row("the output disturbance removes a sensor bias that the state disturbance "
                "cannot see", ok,
                f"max |y − r| at the end, stable plant: output (DMC) "
                f"{err[key + ('output, gain 1 (DMC)',)]:.1e}, "
                f"state {err[key + ('state, gain 1',)]:.3f}",
                "a measured state does not contain the bias of the output sensor; y does" if ok
                else "on these runs the state disturbance removed the bias too")


def claim_state_model_removes_a_state_disturbance(offsets):
    """:func:`~nmpc_teach.studies.offset_free.offset_study`: on the integrating plant only the
    state model removes a constant state disturbance.

    Parameters
    ----------
    offsets : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.offset_study`'s table.

    Returns
    -------
    dict
        ``{"claim", "verdict", "numbers", "reading"}``.
    """
    free, err = offsets["offset-free"], offsets["max |y − r|, last samples"]
    key = ("integrating", "state w")
    ok = bool(free[key + ("state, gain 1",)] and not free[key + ("output, gain 1 (DMC)",)])
    return _row("on the integrating plant only the state disturbance removes a constant state "
                "disturbance", ok,
                f"max |y − r| at the end: state {err[key + ('state, gain 1',)]:.1e}, "
                f"output (DMC) "
                f"{err[key + ('output, gain 1 (DMC)',)]:.3f}",
                "the output model runs its state open loop: through an integrator a constant "
                "input disturbance is a ramp, not a constant output offset" if ok
                else "on these runs the output disturbance removed the offset of the integrating "
                     "plant")


def claim_gain_one_is_bias_only(table):
    """:func:`~nmpc_teach.studies.offset_free.correction_table`: gain 1 and Section IV's bias-only
    ``Hh = 1`` give equal metrics (None when no case has both rows).

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.correction_table`'s table.

    Returns
    -------
    dict or None
        ``{"claim", "verdict", "numbers", "reading"}`` (None: rows missing).
    """
    cases = list(table.index.get_level_values(0).unique())
    both = [c for c in cases
            if (c, "Sec. IV, bias only, Hh=1") in table.index
            and (c, "offset-free, gain 1") in table.index]
    if not both:
        return None
    eq = max(float(np.max(np.abs(table.loc[(c, "Sec. IV, bias only, Hh=1")]
                                 - table.loc[(c, "offset-free, gain 1")])))
             for c in both)
    return _row("gain 1 ≡ Section IV bias-only, Hh = 1", eq == 0.0,
                f"largest difference of any metric ({', '.join(both)}): {eq:.1e}",
                "the deadbeat estimate d̂(k) = z(k) is the last residual: the same model every step")


def claim_theory_predicts_the_runs(sweep):
    """:func:`~nmpc_teach.studies.offset_free.frequency_sweep` (its filtered rows): measured ratio
    within 0.1 of ρ_α(ω).

    Parameters
    ----------
    sweep : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.frequency_sweep`'s filtered rows
        (:func:`~nmpc_teach.studies.offset_free.filtered_rows`).

    Returns
    -------
    dict
        ``{"claim", "verdict", "numbers", "reading"}``.
    """
    worst = float(np.max(np.abs(sweep["measured ratio"] - sweep["theory ρ_α(ω)"])))
    return _row("the error-ratio theory predicts the runs (within 0.1)", worst < 0.1,
                f"largest |measured − theory| = {worst:.3f}",
                "the closed loop barely changes the additive residual; ρ_α(ω) is its filter's gain"
                if worst < 0.1 else "the loop changes the residual it estimates: "
                                    "the derivation's assumption fails")


def claim_theory_tells_when_the_loop_gains(sweep):
    """:func:`~nmpc_teach.studies.offset_free.frequency_sweep` (filtered rows): ``ρ_α(ω) < 1``
    agrees with the run's gain.

    Parameters
    ----------
    sweep : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.frequency_sweep`'s filtered rows
        (:func:`~nmpc_teach.studies.offset_free.filtered_rows`).

    Returns
    -------
    dict
        ``{"claim", "verdict", "numbers", "reading"}``.
    """
    agree = float(np.mean(sweep["theory: helps"] == sweep["run: helps"]))
    return _row("ρ_α(ω) < 1 tells when the closed loop gains", agree == 1.0,
                f"agreement on {agree:.0%} of the (ω, α) runs",
                "below ω* = arccos(1 − α/2) the estimate helps; above it the correction adds error"
                + ("" if agree == 1.0
                   else "; near ω* the closed loop's gain departs from the one-step ratio"))


def claim_small_gain_on_a_fast_mismatch(sweep):
    """Filtered sweep rows with ω ≥ 1.5: the smallest gain has the smallest mean ratio (None
    without such rows).

    Parameters
    ----------
    sweep : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.frequency_sweep`'s filtered rows
        (:func:`~nmpc_teach.studies.offset_free.filtered_rows`).

    Returns
    -------
    dict or None
        ``{"claim", "verdict", "numbers", "reading"}`` (None: rows missing).
    """
    fast = sweep[sweep["ω [rad/step]"] >= 1.5]
    if not len(fast):
        return None
    by = fast.groupby("gain α")["closed-loop RMS / none"].mean()
    ok = bool(by.idxmin() == by.index.min())
    return _row("a smaller gain hurts less on a fast mismatch (ω ≥ 1.5)", ok,
                "mean closed-loop RMS / none: "
                + ", ".join(f"α={a:g}: {v:.2f}" for a, v in by.items()),
                "a slow filter averages a sign-flipping residual away instead of chasing it" if ok
                else "on these runs the smallest gain did not give the smallest ratio")


def claim_large_gain_on_a_slow_mismatch(sweep):
    """Filtered sweep rows with ω ≤ 0.1: the largest gain has the smallest mean ratio (None without
    such rows).

    Parameters
    ----------
    sweep : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.frequency_sweep`'s filtered rows
        (:func:`~nmpc_teach.studies.offset_free.filtered_rows`).

    Returns
    -------
    dict or None
        ``{"claim", "verdict", "numbers", "reading"}`` (None: rows missing).
    """
    slow = sweep[sweep["ω [rad/step]"] <= 0.1]
    if not len(slow):
        return None
    by = slow.groupby("gain α")["closed-loop RMS / none"].mean()
    ok = bool(by.idxmin() == by.index.max())
    return _row("the largest gain wins on a slow mismatch (ω ≤ 0.1)", ok,
                "mean closed-loop RMS / none: "
                + ", ".join(f"α={a:g}: {v:.3f}" for a, v in by.items()),
                "a slowly varying residual is best predicted by the newest one "
                "(ρ_1 = 2 sin(ω/2))" if ok
                else "on these runs a filtered estimate beat the newest residual")


def claim_section_iv_agrees_with_gain_one(sweep, sections):
    """The sweep's gain-1 rows against its Section IV ``Hh = 1`` rows (``sections``): within 2 % on
    the common ω (None without common ω).

    Parameters
    ----------
    sweep : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.frequency_sweep`'s filtered rows
        (:func:`~nmpc_teach.studies.offset_free.filtered_rows`).
    sections : pandas.DataFrame
        The sweep's rows of Section IV's corrections (``gain α`` NaN).

    Returns
    -------
    dict or None
        ``{"claim", "verdict", "numbers", "reading"}`` (None: rows missing).
    """
    one = sweep[sweep["gain α"] == 1.0].set_index("ω [rad/step]")["closed-loop RMS / none"]
    full = sections[sections["correction"] == "Sec. IV, Hh=1"].set_index(
        "ω [rad/step]")["closed-loop RMS / none"]
    common = one.index.intersection(full.index)
    if not len(common):
        return None
    rel = float(np.max(np.abs(full[common] - one[common]) / one[common]))
    same = rel < 0.02
    return _row("Sec. IV Hh = 1 (Δf and Δg) and its bias-only form (gain 1) agree within 2 % "
                "on the ω family",
                same, f"largest relative difference {rel:.1e}; RMS / none, Hh = 1 vs gain 1: "
                + ", ".join(f"ω={w:.2g}: {full[w]:.3f} vs {one[w]:.3f}" for w in common),
                "with one equation the minimum-norm split predicts the next step as the bias "
                "does while u(k+1) ≈ u(k): Δf + Δg u(k+1) ≈ z(k)" if same else
                "the input moves enough per step for the split into Δg to matter")


def claim_filter_gives_a_smoother_input(table):
    """:func:`~nmpc_teach.studies.offset_free.correction_table`: α = 0.3's roughness below Section
    IV ``Hh = 1``'s in every case.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.correction_table`'s table.

    Returns
    -------
    dict
        ``{"claim", "verdict", "numbers", "reading"}``.
    """
    rough = {c: (table.loc[(c, "offset-free, gain 0.3"), "roughness"],
                 table.loc[(c, "Sec. IV, Hh=1"), "roughness"])
             for c in table.index.get_level_values(0).unique()}
    ok = bool(all(a < b for a, b in rough.values()))
    return _row("the filtered estimate (α = 0.3) gives a smoother input than Sec. IV Hh = 1 "
                "in every case", ok,
                "roughness, α = 0.3 vs Hh = 1: "
                + "; ".join(f"{c}: {a:.4f} vs {b:.4f}" for c, (a, b) in rough.items()),
                "roughness = mean |Δu| after switch-on; " + (
                    "the filter passes older residuals, weighted by (1 − α)^j, so less of their "
                    "step-to-step change reaches the input" if ok
                    else "in at least one case the filter's input moved more"))


def claim_section_iv_tracks_better(table):
    """:func:`~nmpc_teach.studies.offset_free.correction_table`: Section IV ``Hh = 1``'s RMS below
    α = 0.3's in every case.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.correction_table`'s table.

    Returns
    -------
    dict
        ``{"claim", "verdict", "numbers", "reading"}``.
    """
    track = {c: (table.loc[(c, "offset-free, gain 0.3"), "RMS(y − r)"],
                 table.loc[(c, "Sec. IV, Hh=1"), "RMS(y − r)"])
             for c in table.index.get_level_values(0).unique()}
    ok = bool(all(b < a for a, b in track.values()))
    return _row("Sec. IV Hh = 1 tracks better than the filtered estimate (α = 0.3) in every case",
                ok, "RMS(y − r), Hh = 1 vs α = 0.3: "
                + "; ".join(f"{c}: {b:.3f} vs {a:.3f}" for c, (a, b) in track.items()),
                "smoothness is bought with tracking" if ok else
                "no single winner: on the printed plant the bursts of x1 (notebook 06) "
                "decide single runs; "
                "the ω sweep is the controlled comparison")


def _newton_and_filters(estimators):
    names = list(estimators.index)
    return ([n for n in names if n.startswith("Newton")],
            [n for n in names if not n.startswith("Newton")])


def claim_filters_estimate_x4_better(estimators):
    """:func:`~nmpc_teach.studies.alternatives.estimator_table`: the worst filter's x4 error below
    the best Newton observer's (None without both kinds).

    Parameters
    ----------
    estimators : pandas.DataFrame
        :func:`~nmpc_teach.studies.alternatives.estimator_table`'s table.

    Returns
    -------
    dict or None
        ``{"claim", "verdict", "numbers", "reading"}`` (None: rows missing).
    """
    newton, filters = _newton_and_filters(estimators)
    if not (newton and filters):
        return None
    nx4 = float(estimators.loc[newton, "RMS error x4"].min())
    fx4 = float(estimators.loc[filters, "RMS error x4"].max())
    return _row("with output noise, every filter estimates x4 better than the Newton observers",
                fx4 < nx4,
                f"RMS error x4: worst filter {fx4:.3g}, best Newton {nx4:.3g}",
                "the Newton step inverts a Jacobian of condition ~1e6 (notebook 03): the noise is "
                "amplified; a filter weighs it against the model" if fx4 < nx4 else
                "at this noise level the Newton observer's amplification does not yet dominate")


def claim_our_ekf_is_cheaper(estimators):
    """:func:`~nmpc_teach.studies.alternatives.estimator_table`: our EKF's time per update below
    every Newton observer's (None without our EKF and a Newton observer).

    Parameters
    ----------
    estimators : pandas.DataFrame
        :func:`~nmpc_teach.studies.alternatives.estimator_table`'s table.

    Returns
    -------
    dict or None
        ``{"claim", "verdict", "numbers", "reading"}`` (None: rows missing).
    """
    newton, filters = _newton_and_filters(estimators)
    ours = [n for n in filters if "ours" in n]
    if not (newton and ours):
        return None
    times = estimators["time per update [ms]"]
    cheap = float(times.loc[ours].max())
    if not np.isfinite(cheap):
        return None
    fast = cheap < float(times.loc[newton].min())
    return _row("our EKF costs less per update than the Newton observer (N = 4)", fast,
                ", ".join(f"{n}: {v:.3f} ms" for n, v in times.items()),
                "one Jacobian and one 4 x 4 update against two Newton steps through an N-step "
                "window; do-mpc's steps go through CasADi (and IPOPT for the MHE)" if fast else
                "timings move with the machine's load: see benchmarks/bench.py --only estimators")


def claim_better_estimate_tracks_better(estimators):
    """:func:`~nmpc_teach.studies.alternatives.estimator_table`: the best filter's tracking RMS
    below the best Newton observer's (None without both kinds).

    Parameters
    ----------
    estimators : pandas.DataFrame
        :func:`~nmpc_teach.studies.alternatives.estimator_table`'s table.

    Returns
    -------
    dict or None
        ``{"claim", "verdict", "numbers", "reading"}`` (None: rows missing).
    """
    newton, filters = _newton_and_filters(estimators)
    if not (newton and filters):
        return None
    best_f = float(estimators.loc[filters, "RMS(y − r)"].min())
    best_n = float(estimators.loc[newton, "RMS(y − r)"].min())
    return _row("the filters' better x4 estimate also gives better tracking", best_f < best_n,
                f"best RMS(y − r): filters {best_f:.4f}, Newton {best_n:.4f}",
                "the tracking follows the estimate" if best_f < best_n else
                "it does not here: estimation error and tracking are separate measures; "
                "the estimate best "
                "in x4 is not the one that tracks best")
