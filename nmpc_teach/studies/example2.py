"""Example 2's experiments: the closed loop of Fig. 4, 5a and 5b with and without Section
IV's correction, their metrics, tables and figures, and the paper's claims checked on them.

When one-step-old information helps (the mismatch and horizon studies) is
:mod:`nmpc_teach.studies.mismatch`; where over the plant's factors the claims hold (the
claims map and its thresholds) is :mod:`nmpc_teach.studies.claims_map`. The model (15), the
printed plant, the reference and the settings are :mod:`nmpc_teach.examples.ge_li_lee`.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass

import numpy as np
import pandas as pd
from .._checks import as_int
from ..controllers import NMPC
from ..correction import PastInformationCorrection
from ..examples.ge_li_lee import (CASES, GE_LI_LEE_X0, ge_li_lee_model, ge_li_lee_plant,
                                  ge_li_lee_reference, ge_li_lee_settings)
from ..simulation import progress_bar as tqdm  # tqdm.auto's bar; none under the docs build
from . import plots, tables
from .input_signal import input_roughness, input_sign_flips
from .correction import CorrectedRun
from .shared_start import runs_by_correction

__all__ = ["Example2Run", "Comparison", "innovation_ratio", "run_example2", "uncorrected_run",
           "run_metrics", "compare_correction", "FIGURE_NAMES", "TITLES", "plot_case",
           "case_figure", "METRIC_HEADERS", "TABLE_METRICS", "metrics_table", "UNAFFECTED_RATIO",
           "CLAIM_CASES", "Claim", "nominal_input_metrics", "SIGNIFICANT_RATIO", "paper_claims",
           "claims_table", "reproduce_fig4_fig5"]


@dataclass(frozen=True)
class Example2Run(CorrectedRun):
    """One closed-loop run of Example 2 (:func:`run_example2`).

    Attributes
    ----------
    result : SimulationResult
        Every signal of the run.
    correction : PastInformationCorrection
        The correction object of the run (its residuals and guard count).
    start : int
        The switch-on step of the correction (also the split of :attr:`metrics`).
    """

    start: int

    @functools.cached_property
    def metrics(self):
        """The run's :func:`run_metrics` with its ``start`` (a dict, computed once)."""
        return run_metrics(self.result, self.correction, self.start)


@dataclass(frozen=True)
class Comparison:
    """One case of Example 2 run with and without the correction (:func:`compare_correction`).

    Attributes
    ----------
    case : str
        The key of :data:`~nmpc_teach.examples.ge_li_lee.CASES`.
    without, with_ : Example2Run
        The run with the nominal model (15) throughout, and the corrected run.
    """

    case: str
    without: Example2Run
    with_: Example2Run

    @property
    def results(self):
        """``{"without": SimulationResult, "with": SimulationResult}`` (for :func:`plot_case`)."""
        return {"without": self.without.result, "with": self.with_.result}

    @property
    def metrics(self):
        """``{"without": metrics, "with": metrics}`` with the metrics of :func:`run_metrics`."""
        return {"without": self.without.metrics, "with": self.with_.metrics}



# -- closed-loop runs of Example 2 ----------------------------------------------------------

def innovation_ratio(residuals, row=-1):
    """How well the one-step-old residual predicts the next one.

    ``ρ = rms(a(k) − a(k−1)) / rms(a(k))`` for the residual ``a`` of one row (default: the
    output row ``x_2``). A correction from one-step-old information leaves the error
    ``a(k) − a(k−1)`` in the next prediction instead of ``a(k)``: it helps when
    ``ρ < 1`` (the mismatch changes slowly along the trajectory), does nothing useful at
    ``ρ ≈ 1`` and hurts when ``ρ > 1`` (``ρ ≈ √2`` for an uncorrelated mismatch, ``ρ → 2``
    for one that flips sign every step).

    Parameters
    ----------
    residuals : array_like, shape (n, m)
        Residuals ``x(k) − model.step(x(k−1), u(k−1))`` (NaN rows are dropped).
    row : int
        The state row (default ``-1``: ``x_2``, the output).

    Returns
    -------
    float
    """
    a = np.asarray(residuals, dtype=float)
    if a.ndim != 2:
        raise ValueError(f"residuals must be an (n, m) array, got shape {a.shape}")
    row = as_int(row, "row", minimum=-a.shape[1], maximum=a.shape[1] - 1)
    a = a[:, row]
    a = a[np.isfinite(a)]
    if a.size < 3:
        raise ValueError(f"need at least 3 finite residuals, got {a.size}")
    den = np.sqrt(np.mean(a[1:] ** 2))
    return float(np.sqrt(np.mean(np.diff(a) ** 2)) / den) if den > 0 else 0.0


def run_example2(plant=None, case="unconstrained", correct=True, steps=1500, start=500, Hh=1,
                 bias_only=False, soft_output=False, x0=GE_LI_LEE_X0, progress=False, du_bound=None,
                 **correction_kw):
    """One closed-loop run of Example 2 (measured states).

    Parameters
    ----------
    plant : callable, optional
        The actual plant (default: the printed one, :func:`ge_li_lee_plant`).
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a, Fig. 5b (see :func:`ge_li_lee_settings`).
    correct : bool
        Use Section IV's correction from step ``start`` on. Without it a correction
        object is still attached with ``start`` beyond the run, so that the model
        residuals are recorded while the nominal model (15) is used throughout.
    steps : int
        Length of the run.
    start : int
        The step from which the correction is used (Example 2: 500).
    Hh : int
        The past-information horizon of Section IV (see
        :class:`~nmpc_teach.PastInformationCorrection`).
    bias_only : bool
        Fit ``Δf`` only (``Δg = 0``).
    soft_output : bool
        Soft output bounds (case "output"); default hard, as in the paper, with the
        per-step status recorded.
    x0 : array_like
        Initial state.
    progress : bool
        Show a progress bar (see :func:`~nmpc_teach.simulate`).
    du_bound : float, optional
        Add the rate bound ``|Δu| ≤ du_bound`` (10) to the case's settings (default: none, as
        printed).
    **correction_kw
        Further arguments of :class:`~nmpc_teach.PastInformationCorrection`.

    Returns
    -------
    Example2Run
        The run, its correction object and ``start`` (its :attr:`~Example2Run.metrics`).
    """
    return _example2_runs(plant, case, [(correct, Hh, bias_only)], steps, start, soft_output, x0,
                          progress, du_bound, correction_kw)[0]


def _example2_runs(plant, case, variants, steps, start, soft_output, x0, progress, du_bound,
                   correction_kw):
    """:func:`run_example2` for each ``(correct, Hh, bias_only)`` of ``variants``: runs that differ
    only in their correction, which share their steps before ``start``
    (:func:`~nmpc_teach.studies.shared_start.runs_by_correction`).
    """
    steps = as_int(steps, "steps", minimum=1)
    if any(v[0] for v in variants) and not 0 <= as_int(start, "start") < steps:
        raise ValueError(f"start must satisfy 0 ≤ start < steps={steps} (else the correction "
                         f"never acts), got start={start!r}")
    model = ge_li_lee_model()
    plant = ge_li_lee_plant() if plant is None else plant
    if not callable(plant):
        raise ValueError(f"plant must be a callable plant(x, u, k), got {plant!r}")
    rate = {} if du_bound is None else {"du_min": -float(du_bound), "du_max": float(du_bound)}
    mpc = NMPC(model, ge_li_lee_settings(case, soft_output=soft_output, **rate))

    def correction(correct, Hh, bias_only):
        return PastInformationCorrection(model, Hh=Hh, start=start if correct else steps + 1,
                                         bias_only=bias_only, **correction_kw)

    # the reference as the array of the values r(0) … r(steps + Hp) the run reads: the same
    # numbers as the callable's, evaluated in one call instead of Hp + 1 calls per step
    reference = ge_li_lee_reference(np.arange(steps + mpc.Hp + 1))
    return [Example2Run(res, corr, int(start)) for res, corr in
            runs_by_correction(plant, mpc, reference, steps, int(start), x0,
                                [correction(*v) for v in variants], progress)]


def uncorrected_run(plant, case, steps, start, progress=False, cache=None):
    """The run without correction (it depends on the plant, the case and the window only).

    Parameters
    ----------
    plant : GeLiLeePlant
        The actual plant (hashable: part of the key in ``cache``).
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a, Fig. 5b.
    steps, start : int
        Run length and the step that splits the metrics.
    progress : bool
        Show a progress bar.
    cache : dict, optional
        A dict the caller owns (and may clear): the run is looked up in it and stored in
        it under ``(plant, case, steps, start)``, so that a dashboard redrawing the
        corrected run does not recompute the uncorrected one. Default: no cache.

    Returns
    -------
    Example2Run
        As :func:`run_example2` with ``correct=False`` (the object stored in ``cache``
        when one is given).
    """
    if cache is None:
        return run_example2(plant, case, False, steps, start, progress=progress)
    if not isinstance(cache, dict):
        raise ValueError(f"cache must be None or a dict, got {type(cache).__name__}")
    key = (plant, case, int(steps), int(start))
    if key not in cache:
        cache[key] = run_example2(plant, case, False, steps, start, progress=progress)
    return cache[key]


def run_metrics(res, corr, start=500):
    """The numbers of the table of notebook 06 for one run (the same keys for every case).

    Parameters
    ----------
    res : SimulationResult
        The run.
    corr : PastInformationCorrection
        The correction object of the run (its residuals and guard count).
    start : int
        The switch-on step that splits "before" from "after". The correction first acts
        on ``u(start)``, so the first output it can change is ``y(start + 1)``: "after"
        is ``k > start``, "before" is ``k ≤ start``.

    Returns
    -------
    dict
        ``rms_before``, ``rms_after``, ``max_before``, ``max_after`` (tracking error over
        ``k ≤ start`` and ``k > start``), ``y_violation_before/after`` (largest violation
        of ``−0.1 ≤ y ≤ 0.5``, reported for every case), ``u_min``, ``u_max``,
        ``steps_not_ok`` (QP not solved: input held), ``guarded`` (guard firings),
        ``x1_max_abs`` (the internal state), ``rho`` (:func:`innovation_ratio` of the
        output row over the run), ``burst_fraction_after`` (share of steps ``k > start``
        with ``|x1| > 1``: the internal state has left its small basin and wanders over
        the plant's ``±5.6 sin x1`` range), ``rms_after_calm`` (RMS error over the steps
        ``k > start`` with ``|x1| ≤ 1``; NaN if none), ``y_violation_steps_after``
        (steps ``k > start`` violating ``−0.1 ≤ y ≤ 0.5`` by more than 0.01),
        ``input_roughness_after`` (:func:`input_roughness`: mean ``|u(k) − u(k−1)|`` over
        ``k > start``), ``input_sign_flips_after`` (:func:`input_sign_flips`: share of steps
        ``k > start`` at which ``Δu`` changes sign, both moves larger than 0.05).
    """
    n = res.y.size
    s = min(max(int(start) + 1, 1), n - 1)       # the first output the correction can change
    bounds = CASES["output"]
    calm = np.abs(res.x[s:n, 0]) <= 1.0
    err = res.error[s:n]
    viol = np.maximum(bounds["y_min"] - res.y[s:n], res.y[s:n] - bounds["y_max"])
    return {
        "rms_before": res.rms_error(0, s), "rms_after": res.rms_error(s, n),
        "max_before": res.max_error(0, s), "max_after": res.max_error(s, n),
        "y_violation_before": res.violation(bounds["y_min"], bounds["y_max"], "y", 0, s),
        "y_violation_after": res.violation(bounds["y_min"], bounds["y_max"], "y", s, n),
        "u_min": float(res.u.min()), "u_max": float(res.u.max()),
        "steps_not_ok": int(np.sum(~res.ok)), "guarded": corr.guard_count,
        "x1_max_abs": float(np.max(np.abs(res.x[:, 0]))),
        "rho": innovation_ratio(corr.residuals),
        "burst_fraction_after": float(np.mean(~calm)),
        "rms_after_calm": float(np.sqrt(np.mean(err[calm] ** 2))) if calm.any() else float("nan"),
        "y_violation_steps_after": int(np.sum(viol > 0.01)),
        "input_roughness_after": input_roughness(res.u, start),
        "input_sign_flips_after": input_sign_flips(res.u, start),
    }


def compare_correction(plant=None, case="unconstrained", steps=1500, start=500, Hh=1,
                       bias_only=False, soft_output=False, **correction_kw):
    """Run a case with and without the correction; return both metrics and runs.

    Parameters
    ----------
    plant : callable, optional
        The actual plant (default: the printed one).
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a, Fig. 5b.
    steps, start, Hh : int
        Run length, switch-on step and past horizon, as in :func:`run_example2`.
    bias_only, soft_output : bool
        As in :func:`run_example2`.
    **correction_kw
        Further arguments of :class:`~nmpc_teach.PastInformationCorrection`.

    Returns
    -------
    Comparison
        Both runs (each with its :func:`run_metrics`).
    """
    without, with_ = _example2_runs(plant, case, [(False, Hh, bias_only), (True, Hh, bias_only)],
                                    steps, start, soft_output, GE_LI_LEE_X0, False, None,
                                    correction_kw)
    return Comparison(case, without, with_)


# -- figures and tables ------------------------------------------------------------------

FIGURE_NAMES = {"unconstrained": "fig4", "output": "fig5a", "input": "fig5b"}
"""The file stem of each case's figure (:func:`reproduce_fig4_fig5` writes ``<stem>.png``)."""
TITLES = {"unconstrained": "Fig. 4: unconstrained",
          "output": "Fig. 5a: output constraint −0.1 ≤ y ≤ 0.5",
          "input": "Fig. 5b: input constraint −0.5 ≤ u ≤ 0.5"}
"""The title of each case's figure (:func:`case_figure`)."""

def _bounds_label(bounds, sig):
    lo, hi = bounds.get(f"{sig}_min"), bounds.get(f"{sig}_max")
    parts = (([f"{lo:g}"] if lo is not None else []) + [sig]
             + ([f"{hi:g}"] if hi is not None else []))
    return "bounds $" + r" \leq ".join(parts) + "$"


@plots.styled
def plot_case(axes, runs, case, start=500):
    """Draw one case with and without correction into two axes.

    Both share the step axis (the bottom one is labelled); each has its legend to its right,
    naming every line: the reference, both runs, the bounds and the switch-on step.

    Parameters
    ----------
    axes : sequence of two matplotlib Axes
        Top: output and reference (and the output bounds); bottom: the tracking error
        (case "unconstrained", as Fig. 4b) or the input (as Fig. 5b).
    runs : dict
        ``{"without": SimulationResult, "with": SimulationResult}``.
    case : str
        A key of :data:`CASES`: its bounds are drawn as dashed lines.
    start : int
        The step at which the correction is switched on (a vertical line).

    Returns
    -------
    None
    """
    top, bottom = axes
    wo, wi = runs["without"], runs["with"]
    k = np.arange(wo.y.size)
    top.plot(k, wo.r, **plots.REFERENCE, label="reference $y_d$")
    top.plot(k, wo.y, color="C1", lw=1.0, label="$y$, no correction")
    top.plot(k, wi.y, color="C0", lw=1.0, label="$y$, corrected")
    if case == "unconstrained":
        bottom.plot(k, wo.error, color="C1", lw=1.0, label="no correction")
        bottom.plot(k, wi.error, color="C0", lw=1.0, label="corrected")
        bottom.set_ylabel("tracking error $y - y_d$")
    else:
        bottom.plot(k, wo.u, color="C1", lw=1.0, label="no correction")
        bottom.plot(k, wi.u, color="C0", lw=1.0, label="corrected")
        bottom.set_ylabel("input $u$")
    bounds = CASES.get(case, {})
    for ax, sig in ((top, "y"), (bottom, "u")):
        label = _bounds_label(bounds, sig)
        for key in (f"{sig}_min", f"{sig}_max"):
            if key in bounds:
                ax.axhline(bounds[key], **plots.BOUND, label=label)
                label = None
    for ax in axes:
        ax.axvline(start, **plots.SWITCH, label=f"correction on ($k$ = {start})")
        plots.integer_ticks(ax, "x")
        plots.legend_outside(ax)
    top.set_ylabel("output $y$")
    top.set_xlabel("")
    bottom.set_xlabel("step $k$")


@plots.styled
def case_figure(comparison, Hh=1):
    """One case of Fig. 4 / 5a / 5b as a figure (9 × 5 in, the output above the error or input).

    Parameters
    ----------
    comparison : Comparison
        The case run with and without the correction (:func:`compare_correction`).
    Hh : int
        The past-information horizon of the corrected run (for the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    case, start = comparison.case, comparison.with_.start
    fig, axes = plots.new_figure(figsize=(plots.WIDTH, 5), nrows=2, ncols=1, sharex=True)
    plot_case(axes, comparison.results, case, start)
    fig.suptitle(f"Example 2, {TITLES[case]} (correction with $H_h$ = {Hh} from $k$ = {start})")
    return fig


#: Column header (meaning and unit) of every metric of :func:`run_metrics`; "after" is
#: from the first output the correction can change (``k > start``), "before" up to it.
METRIC_HEADERS = {
    "rms_before": "RMS tracking error, before",
    "rms_after": "RMS tracking error, after",
    "max_before": "largest tracking error, before",
    "max_after": "largest tracking error, after",
    "y_violation_before": "largest violation of −0.1 ≤ y ≤ 0.5, before",
    "y_violation_after": "largest violation of −0.1 ≤ y ≤ 0.5, after",
    "u_min": "min u",
    "u_max": "max u",
    "steps_not_ok": "QP not solved [steps]",
    "guarded": "guard firings [steps]",
    "x1_max_abs": "max |x1|",
    "rho": "innovation ratio ρ of the mismatch",
    "burst_fraction_after": "share of steps with |x1| > 1, after",
    "rms_after_calm": "RMS error on the steps with |x1| ≤ 1, after",
    "y_violation_steps_after": "steps violating the y-bounds by > 0.01, after",
    "input_roughness_after": "input roughness: mean |u(k) − u(k−1)|, after",
    "input_sign_flips_after": "share of steps where Δu flips sign (|Δu| > 0.05), after",
}

#: The metrics of the table of Fig. 4 / 5 (:func:`metrics_table`'s default columns).
TABLE_METRICS = ("rms_before", "rms_after", "max_before", "max_after", "y_violation_before",
                 "y_violation_after", "u_min", "u_max", "steps_not_ok", "guarded", "x1_max_abs")


def metrics_table(metrics, columns=TABLE_METRICS):
    """The metrics of :func:`reproduce_fig4_fig5` as a table, one row per case and run.

    Parameters
    ----------
    metrics : dict
        ``{case: {"without": metrics, "with": metrics}}`` with the metrics of
        :func:`run_metrics`.
    columns : sequence of str
        The metrics shown (keys of :data:`METRIC_HEADERS`).

    Returns
    -------
    pandas.DataFrame
        Columns ``case``, ``correction`` and one per metric, headed by its meaning
        (:data:`METRIC_HEADERS`).
    """
    unknown = [c for c in columns if c not in METRIC_HEADERS]
    if unknown:
        raise ValueError(f"unknown metric column(s) {unknown}; known: {list(METRIC_HEADERS)}")
    rows = []
    for case, pair in metrics.items():
        for label in ("without", "with"):
            row = {"case": case, "correction": label}
            row.update({METRIC_HEADERS[c]: pair[label][c] for c in columns})
            rows.append(row)
    return pd.DataFrame(rows)



#: Fig. 5b read as "the input signal is unaffected": the corrected run's input roughness
#: after the switch-on (:func:`input_roughness`) at most this multiple of the uncorrected
#: run's and of the nominal plant's (model (15) as the plant, no mismatch).
UNAFFECTED_RATIO = 2.0

#: Fig. 4's "reduced significantly", read as a number: the RMS error after the switch-on
#: with the correction at most this share of the one without (at least halved).
SIGNIFICANT_RATIO = 0.5

#: The case each claim of the paper is checked on (:func:`paper_claims`).
CLAIM_CASES = {"Fig. 4": "unconstrained", "Fig. 5a": "output", "Fig. 5b": "input"}


@dataclass(frozen=True)
class Claim:
    """One claim of the paper about Example 2, checked against measured metrics.

    Attributes
    ----------
    figure : str
        Where the paper makes it ("Fig. 4", "Fig. 5a", "Fig. 5b").
    words : str
        What the paper says, quoted.
    measure : str
        What is compared, and how (what "holds" means here).
    without, with_ : float
        The measured value without and with the correction.
    holds : bool
        The verdict on the measured values.
    ours : bool
        True when the measure is our own reading rather than the paper's sentence.
    reading : str
        Which reading of the paper's sentence (``"significantly"`` for Fig. 4; ``"bound"``,
        ``"unaffected"`` for Fig. 5b; empty: the plain one).
    nominal : float
        The same measure on the nominal plant (model (15), no mismatch), where it is compared.
    """

    figure: str
    words: str
    measure: str
    without: float
    with_: float
    holds: bool
    ours: bool = False
    reading: str = ""
    nominal: float = float("nan")


def nominal_input_metrics(steps=1500, start=500):
    """:func:`run_metrics` of the Fig. 5b case on the nominal plant (model (15) itself, no
    mismatch, no correction): the input signal the paper's sentence compares with.

    Parameters
    ----------
    steps, start : int
        Run length and the step that splits the metrics.

    Returns
    -------
    dict
    """
    return run_example2(ge_li_lee_model(), "input", False, steps, start).metrics


def paper_claims(metrics, u_bound=0.5, figures=None, nominal=None):
    """The paper's claims about Fig. 4, 5a and 5b, each checked on measured metrics.

    * Fig. 4, "tracking error is reduced significantly": the RMS tracking error after
      the switch-on is lower with the correction; and, in a second reading (the list's last
      claim, ``reading="significantly"``), at most :data:`SIGNIFICANT_RATIO` times the one
      without (at least halved).
    * Fig. 5a, the correction "reduces the violation of the output constraint": the
      largest violation of ``−0.1 ≤ y ≤ 0.5`` after the switch-on is lower with it.
    * Fig. 5b, "model uncertainty does not affect the control input signal", in two
      readings. *Bound*: the input stays within ``±u_bound`` in both runs (the two values
      are the largest ``|u|``). *Unaffected*: the corrected run's input roughness after the
      switch-on (mean ``|u(k) − u(k−1)|``) is at most :data:`UNAFFECTED_RATIO` times the
      uncorrected run's and (given ``nominal``) the nominal plant's.
    * Fig. 5b, our own measure: the RMS tracking error after the switch-on is lower
      with the correction.

    Parameters
    ----------
    metrics : dict
        ``{"unconstrained" | "output" | "input": {"without": m, "with": m}}`` with the
        metrics ``m`` of :func:`run_metrics` (as :func:`reproduce_fig4_fig5` returns).
    u_bound : float
        The input bound of the Fig. 5b case (paper: 0.5).
    figures : sequence of str, optional
        Check only the claims of these figures ("Fig. 4", "Fig. 5a", "Fig. 5b"); then
        ``metrics`` needs only their cases (:data:`CLAIM_CASES`). Default: all.
    nominal : dict, optional
        :func:`nominal_input_metrics` of the same window (the unaffected reading of Fig. 5b
        then compares with it too; without it, with the uncorrected run only).

    Returns
    -------
    list of Claim
    """
    figures = tuple(CLAIM_CASES) if figures is None else tuple(figures)
    unknown = [f for f in figures if f not in CLAIM_CASES]
    if unknown:
        raise ValueError(f"figures must be among {list(CLAIM_CASES)}, got {unknown}")
    needed = [CLAIM_CASES[f] for f in figures]
    missing = [c for c in needed if c not in metrics]
    if missing:
        raise ValueError(f"metrics must hold the cases {needed}, missing {missing}")

    def pair(case, key):
        return float(metrics[case]["without"][key]), float(metrics[case]["with"][key])

    out = []
    if "Fig. 4" in figures:
        w, c = pair("unconstrained", "rms_after")
        out.append(Claim("Fig. 4", "tracking error is reduced significantly",
                         "RMS error after the switch-on", w, c, c < w))
    if "Fig. 5a" in figures:
        w, c = pair("output", "y_violation_after")
        out.append(Claim("Fig. 5a", "reduces the violation of the output constraint",
                         "largest violation of −0.1 ≤ y ≤ 0.5 after the switch-on",
                         w, c, c < w))
    if "Fig. 5b" in figures:
        amp = [max(abs(float(metrics["input"][run]["u_min"])),
                   abs(float(metrics["input"][run]["u_max"])))
               for run in ("without", "with")]
        tol = 1e-9 * max(1.0, u_bound)
        out.append(Claim("Fig. 5b", "model uncertainty does not affect the control input signal",
                         f"largest |u| (holds: within {u_bound:g} in both runs)", amp[0], amp[1],
                         max(amp) <= u_bound + tol, reading="bound"))
        w, c = pair("input", "input_roughness_after")
        n = float(nominal["input_roughness_after"]) if nominal is not None else float("nan")
        against = "the uncorrected run's" + (" and the nominal plant's" if nominal is not None
                                             else "")
        ok = c <= UNAFFECTED_RATIO * w and (nominal is None or c <= UNAFFECTED_RATIO * n)
        out.append(Claim("Fig. 5b", "model uncertainty does not affect the control input signal",
                         f"input roughness mean |u(k) − u(k−1)| after the switch-on "
                         f"(holds: at most {UNAFFECTED_RATIO:g} × {against})", w, c, bool(ok),
                         reading="unaffected", nominal=n))
        w, c = pair("input", "rms_after")
        out.append(Claim("Fig. 5b", "(our measure, not a claim of the paper)",
                         "RMS error after the switch-on", w, c, c < w, ours=True))
    if "Fig. 4" in figures:                     # last, so that the list's first places stay
        w, c = pair("unconstrained", "rms_after")
        out.append(Claim("Fig. 4", "tracking error is reduced significantly",
                         f"RMS error after the switch-on "
                         f"(holds: with at most {SIGNIFICANT_RATIO:g} × without)", w, c,
                         bool(w > 0 and c <= SIGNIFICANT_RATIO * w), reading="significantly"))
    return out


def claims_table(claims):
    """:func:`paper_claims` as a table: per claim the paper's words, the measure, the values
    without and with the correction, and the verdict (``"holds"`` means lower with the
    correction, or for the input bound: respected in both runs).

    Parameters
    ----------
    claims : list of Claim

    Returns
    -------
    pandas.DataFrame
        Columns ``figure``, ``the paper's words``, ``measure``, ``without correction``,
        ``with correction``, ``nominal plant`` (the measure on model (15) as the plant, where
        compared; NaN elsewhere; left out when no claim was compared with it) and ``verdict``
        (:data:`~nmpc_teach.studies.tables.HOLDS` or :data:`~nmpc_teach.studies.tables.FAILS`;
        show it with ``tables.styled(df, verdicts=["verdict"])``).
    """
    df = pd.DataFrame([{"figure": c.figure,
                        "the paper's words": c.words if c.ours else repr(c.words),
                        "measure": c.measure, "without correction": c.without,
                        "with correction": c.with_, "nominal plant": c.nominal,
                        "verdict": tables.HOLDS if c.holds else tables.FAILS} for c in claims])
    if not df.empty and df["nominal plant"].isna().all():      # no claim compared with it
        df = df.drop(columns="nominal plant")
    return df


def reproduce_fig4_fig5(out_dir=None, fast=False, plant=None, Hh=1, bias_only=False,
                        soft_output=False, steps=None, start=None, verbose=False, progress=False):
    """Reproduce Fig. 4, Fig. 5a and Fig. 5b of Example 2, headless.

    Runs the three cases (unconstrained; ``−0.1 ≤ y ≤ 0.5``; ``−0.5 ≤ u ≤ 0.5``), each
    with and without the correction of Section IV (``H_h = 1`` from ``k = 500``), with
    ``H_p = 3``, ``H_u = 2``, ``Q = I``, ``R = 0.1 I``, ``x(0) = (0.1, 0.1)``, measured
    states and the printed plant.

    Parameters
    ----------
    out_dir : str or path, optional
        Where to write ``fig4.png``, ``fig5a.png``, ``fig5b.png``; None writes nothing.
    fast : bool
        Short runs (300 steps, correction from 100) with the same code paths.
    plant : callable, optional
        Another actual plant (default: as printed).
    Hh : int
        The past-information horizon of Section IV (paper: 1).
    bias_only : bool
        Fit ``Δf`` only (``Δg = 0``).
    soft_output : bool
        Soft output bounds in the Fig. 5a case. Default: hard, as printed; steps whose
        QP is infeasible hold the input and are counted in ``steps_not_ok``.
    steps, start : int, optional
        Override the run length (1500, fast 300) and switch-on step (500, fast 100).
    verbose : bool
        Print the table (:func:`metrics_table`).
    progress : bool
        Show a progress bar over the three cases (tqdm's notebook bar in a notebook).

    Returns
    -------
    dict
        ``{"metrics": {case: {"without": {...}, "with": {...}}}, "paths": [str, ...],
        "figures": {case: Figure}, "comparisons": {case: Comparison}, "steps": int,
        "start": int}`` with the metrics of :func:`run_metrics` (plain floats and ints),
        the three figures (:func:`case_figure`; show them with
        :func:`~nmpc_teach.studies.plots.show`) and the runs behind them
        (:class:`Comparison`, for further measurements without running them again).
    """
    steps = (300 if fast else 1500) if steps is None else int(steps)
    start = (100 if fast else 500) if start is None else int(start)
    if not 0 < start < steps:
        raise ValueError(f"start must satisfy 0 < start < steps={steps}, got {start}")
    metrics, paths, figures, comparisons = {}, [], {}, {}
    for case in tqdm(CASES, desc="Fig. 4, 5a, 5b", disable=not progress, leave=False):
        c = compare_correction(plant, case, steps, start, Hh, bias_only, soft_output)
        metrics[case], comparisons[case] = c.metrics, c
        figures[case] = case_figure(c, Hh)
    if out_dir is not None:
        for case, fig in figures.items():
            path = os.path.join(str(out_dir), FIGURE_NAMES[case] + ".png")
            plots.save(fig, path, dpi=110)
            paths.append(path)
    if verbose:
        print(tables.text(metrics_table(metrics)))
    return {"metrics": metrics, "paths": paths, "figures": figures, "comparisons": comparisons,
            "steps": steps, "start": start}



