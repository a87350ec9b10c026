"""When does one-step-old information help? Example 2's correction over other plants and
past horizons (notebook 06's mismatch and horizon studies).

Each study runs :func:`nmpc_teach.studies.example2.run_example2` with and without Section
IV's correction on plants that differ from the printed one (a blend towards an additive
mismatch, other factors, other frequencies of the additive term) or with longer past
horizons ``Hh``, and reports the metrics after the switch-on.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass

import numpy as np
import pandas as pd
from ..simulation import progress_bar as tqdm  # tqdm.auto's bar; none under the docs build

from .._checks import as_int
from ..examples.ge_li_lee import CASES, GE_LI_LEE_X0, ge_li_lee_plant
from .example2 import METRIC_HEADERS, _example2_runs, compare_correction

__all__ = ["MismatchRow", "HorizonRow", "STUDY_PLANTS", "mismatch_study", "horizon_study",
           "mismatch_table", "horizon_table", "helps_summary", "horizon_summary"]


@dataclass(frozen=True)
class MismatchRow:
    """One plant and case of :func:`mismatch_study`, after the switch-on step.

    Attributes
    ----------
    plant, case : str
        The plant's label and the case.
    rho : float
        :func:`innovation_ratio` of the uncorrected run.
    rms_without, rms_with : float
        RMS tracking error without and with the correction.
    rms_ratio : float
        ``rms_with / rms_without`` (below 1: the correction helps; NaN if no error).
    viol_without, viol_with : float
        Largest violation of ``−0.1 ≤ y ≤ 0.5``.
    x1_without, x1_with : float
        Largest ``|x1|`` over the run.
    """

    plant: str
    case: str
    rho: float
    rms_without: float
    rms_with: float
    rms_ratio: float
    viol_without: float
    viol_with: float
    x1_without: float
    x1_with: float


@dataclass(frozen=True)
class HorizonRow:
    """One ``(H_h, bias_only)`` of :func:`horizon_study`.

    Attributes
    ----------
    Hh : int
        The past-information horizon.
    bias_only : bool
        Whether only ``Δf`` was fitted.
    metrics : dict
        The corrected run's :func:`run_metrics`.
    """

    Hh: int
    bias_only: bool
    metrics: dict


#: The plants of the mismatch study: label -> keyword arguments of ge_li_lee_plant.
STUDY_PLANTS = {
    "printed": {},
    "blend 0.5": {"blend": 0.5},
    "blend 0.2": {"blend": 0.2},
    "sin factor 1, no x1x2": {"sin_factor": 1.0, "product_factor": False},
    "additive, ω=0.05 (printed)": {"blend": 0.0},
    "additive, ω=0 (constant)": {"blend": 0.0, "frequency": 0.0},
    "additive, ω=0.005 (slow)": {"blend": 0.0, "frequency": 0.005},
    "additive, ω=0.5 (fast)": {"blend": 0.0, "frequency": 0.5},
    "additive, ω=π (flips sign)": {"blend": 0.0, "frequency": float(np.pi)},
}


def mismatch_study(plants=None, cases=("unconstrained", "output"), steps=1500, start=500, Hh=1,
                   bias_only=False, progress=False):
    """When does the correction help? Post-``start`` metrics with and without it.

    Parameters
    ----------
    plants : dict, optional
        label -> keyword arguments of :func:`ge_li_lee_plant` (default
        :data:`STUDY_PLANTS`).
    cases : sequence of str
        The cases run for each plant (keys of :data:`CASES`).
    steps, start, Hh : int
        Run length, switch-on step and past horizon, as in :func:`run_example2`.
    bias_only : bool
        As in :func:`run_example2`.
    progress : bool
        Show a progress bar over the plants and cases (tqdm's notebook bar in a notebook).

    Returns
    -------
    list of MismatchRow
        One row per plant and case (see :func:`mismatch_table`).

    Raises
    ------
    ValueError
        Before any run: if ``plants`` is not a non-empty dict of keyword dicts that
        :func:`ge_li_lee_plant` accepts, or ``cases`` is empty or names an unknown case.
    """
    plants = STUDY_PLANTS if plants is None else plants
    if not isinstance(plants, dict) or not plants:
        raise ValueError("plants must be a non-empty dict label -> ge_li_lee_plant keywords, "
                         f"got {plants!r}")
    for label, kw in plants.items():
        if not isinstance(kw, dict):
            raise ValueError(f"plants[{label!r}] must be a dict of ge_li_lee_plant keywords, "
                             f"got {kw!r}")
        try:
            ge_li_lee_plant(**kw)
        except TypeError as exc:
            raise ValueError(f"plants[{label!r}] = {kw!r}: {exc}") from None
    cases = _check_cases(cases)
    rows = []
    pairs = [(label, kw, case) for label, kw in plants.items() for case in cases]
    for label, kw, case in tqdm(pairs, desc="mismatch study", disable=not progress, leave=False):
        c = compare_correction(ge_li_lee_plant(**kw), case, steps, start, Hh, bias_only)
        wo, wi = c.without.metrics, c.with_.metrics
        rows.append(MismatchRow(
            plant=label, case=case, rho=wo["rho"],
            rms_without=wo["rms_after"], rms_with=wi["rms_after"],
            rms_ratio=wi["rms_after"] / wo["rms_after"] if wo["rms_after"] > 0 else np.nan,
            viol_without=wo["y_violation_after"], viol_with=wi["y_violation_after"],
            x1_without=wo["x1_max_abs"], x1_with=wi["x1_max_abs"]))
    return rows


def _check_cases(cases):
    """``cases`` as a non-empty list of keys of :data:`CASES`."""
    if isinstance(cases, str):
        cases = [cases]
    try:
        cases = list(cases)
    except TypeError:
        raise ValueError(f"cases must be a non-empty sequence of {tuple(CASES)}, "
                         f"got {cases!r}") from None
    if not cases:
        raise ValueError(f"cases must be a non-empty sequence of {tuple(CASES)}, got {cases!r}")
    for case in cases:
        if case not in CASES:
            raise ValueError(f"case must be one of {tuple(CASES)}, got {case!r}")
    return cases


def horizon_study(plant=None, case="unconstrained", Hhs=(1, 2, 5, 20), steps=1500, start=500,
                  progress=False, runs=None):
    """Hh = 1 against larger Hh, each with and without the bias-only variant.

    Parameters
    ----------
    plant : callable, optional
        The actual plant (default: the printed one).
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a, Fig. 5b.
    Hhs : sequence of int
        The past-information horizons ``H_h`` of Section IV to compare.
    steps, start : int
        Run length and switch-on step, as in :func:`run_example2`.
    progress : bool
        Show a progress bar over the runs (tqdm's notebook bar in a notebook).
    runs : dict, optional
        Corrected runs already made with these ``plant``, ``case``, ``steps`` and
        ``start``, keyed by ``(Hh, bias_only)`` (e.g. ``{(1, False): comparison.with_}``
        from :func:`~nmpc_teach.studies.example2.compare_correction`): used, not run again.

    Returns
    -------
    list of HorizonRow
        One row per ``(Hh, bias_only)`` with the corrected run's :func:`run_metrics`.

    Raises
    ------
    ValueError
        Before any run: if ``Hhs`` is empty or holds anything but integers ≥ 1,
        ``case`` is unknown, or a run in ``runs`` has another length or switch-on step.
    """
    _check_cases([case])
    try:
        Hhs = list(Hhs)
    except TypeError:
        raise ValueError(f"Hhs must be a non-empty sequence of integers ≥ 1, got {Hhs!r}") from None
    if not Hhs:
        raise ValueError(f"Hhs must be a non-empty sequence of integers ≥ 1, got {Hhs!r}")
    Hhs = [as_int(Hh, "Hhs entry", minimum=1) for Hh in Hhs]
    runs = {} if runs is None else runs
    if not isinstance(runs, dict):
        raise ValueError(f"runs must be None or a dict keyed by (Hh, bias_only), "
                         f"got {type(runs).__name__}")
    for key, run in runs.items():
        if getattr(run, "start", start) != start or len(run.result.y) != steps:
            raise ValueError(f"runs[{key!r}] is a run of {len(run.result.y)} steps from "
                             f"k={getattr(run, 'start', None)}, "
                             f"not of steps={steps} from start={start}")
    rows = []
    for Hh in tqdm(Hhs, desc=f"H_h study ({case})", disable=not progress, leave=False):
        todo = [b for b in (False, True) if not runs.get((Hh, b))]
        # the two variants of one Hh are one run before the switch-on: its steps simulated once
        made = dict(zip(todo, _example2_runs(plant, case, [(True, Hh, b) for b in todo], steps,
                                             start, False, GE_LI_LEE_X0, False, None, {})
                        if todo else []))
        for bias_only in (False, True):
            run = runs.get((Hh, bias_only)) or made[bias_only]
            rows.append(HorizonRow(int(Hh), bias_only, run.metrics))
    return rows


def mismatch_table(rows):
    """The rows of :func:`mismatch_study` as a table (all after the switch-on step).

    Parameters
    ----------
    rows : list of MismatchRow
        As :func:`mismatch_study` returns them.

    Returns
    -------
    pandas.DataFrame
        One row per plant and case.
    """
    return pd.DataFrame([{
        "plant": r.plant, "case": r.case, "ρ (uncorrected run)": r.rho,
        "RMS error, without": r.rms_without, "RMS error, with": r.rms_with,
        "RMS with / without": r.rms_ratio,
        "largest y-violation, without": r.viol_without, "largest y-violation, with": r.viol_with,
        "max |x1|, with": r.x1_with} for r in rows])


def horizon_table(studies):
    """Rows of :func:`horizon_study` for one or more plants as one table.

    Parameters
    ----------
    studies : dict of str to list of HorizonRow
        Plant label -> the rows :func:`horizon_study` returned for it.

    Returns
    -------
    pandas.DataFrame
        One row per plant, ``H_h`` and bias-only: the error after the switch-on step,
        the guard firings and the steps whose QP was not solved.
    """
    keys = ("rms_after", "max_after", "guarded", "steps_not_ok")
    return pd.DataFrame([{"plant": label, "Hh": r.Hh, "bias only": r.bias_only,
                          **{METRIC_HEADERS[k]: r.metrics[k] for k in keys}}
                         for label, rows in studies.items() for r in rows])


def _wrapped(text, width=100):
    """``text`` wrapped to lines of at most ``width`` characters (continuations indented)."""
    return "\n".join(textwrap.wrap(text, width=width, subsequent_indent="    "))


def _names(items):
    return " | ".join(items) if items else "none"


def helps_summary(rows):
    """Where the correction helped, read from the rows of :func:`mismatch_study`.

    For a case with output bounds (``"output"``) the measure is the largest violation of
    ``−0.1 ≤ y ≤ 0.5`` (lower with the correction or not; the RMS error to ``y_d`` is not the
    measure there), for the other cases the RMS ratio with / without (below 1: it helps).

    Parameters
    ----------
    rows : list of MismatchRow
        As :func:`mismatch_study` returns them.

    Returns
    -------
    list of str
        One entry per case, in the rows' order, naming the plants on each side (wrapped to
        lines of at most 100 characters).
    """
    cases = list(dict.fromkeys(r.case for r in rows))
    out = []
    for case in cases:
        mine = [r for r in rows if r.case == case]
        if case == "output":
            lower = [r.plant for r in mine if r.viol_with < r.viol_without]
            other = [r.plant for r in mine if not r.viol_with < r.viol_without]
            out.append(_wrapped(f"{case}, largest y-violation: lower with correction: "
                                f"{_names(lower)}; "
                                f"not lower: {_names(other)}"))
        else:
            helps = [r.plant for r in mine if r.rms_ratio < 1]
            hurts = [r.plant for r in mine if not r.rms_ratio < 1]
            out.append(_wrapped(f"{case}, RMS with / without: helps (ratio < 1): {_names(helps)}; "
                                f"hurts (ratio ≥ 1): {_names(hurts)}"))
    return out


def horizon_summary(studies):
    """Which variants beat ``H_h = 1``, read from the rows of :func:`horizon_study`.

    Parameters
    ----------
    studies : dict of str to list of HorizonRow
        Plant label -> the rows :func:`horizon_study` returned for it (as for
        :func:`horizon_table`); each must hold the row ``H_h = 1`` without bias-only.

    Returns
    -------
    list of str
        One entry per plant: the RMS error after the switch-on with ``H_h = 1``, the
        variants with a lower and with a higher one (each with its RMS error), and the
        range of guard firings of the full fits with ``H_h ≥ 2`` (wrapped to lines of at most
        100 characters).

    Raises
    ------
    ValueError
        If a plant's rows lack ``H_h = 1`` without bias-only.
    """
    out = []
    for label, rows in studies.items():
        base = next((r for r in rows if r.Hh == 1 and not r.bias_only), None)
        if base is None:
            raise ValueError(f"the rows of {label!r} have no Hh = 1 without bias-only "
                             f"to compare with")
        ref = base.metrics["rms_after"]
        name = lambda r: (f"Hh={r.Hh}" + (" bias-only" if r.bias_only else "")   # noqa: E731
                          + f" {r.metrics['rms_after']:.3g}")
        others = [r for r in rows if r is not base]
        better = [name(r) for r in others if r.metrics["rms_after"] < ref]
        worse = [name(r) for r in others if not r.metrics["rms_after"] < ref]
        guards = [r.metrics["guarded"] for r in rows if r.Hh >= 2 and not r.bias_only]
        fired = (f"; guard firings with Hh ≥ 2: {min(guards)} to {max(guards)} steps"
                 if guards else "")
        out.append(_wrapped(f"{label}: RMS after the switch-on with Hh=1 {ref:.3g}; lower: "
                            f"{_names(better)}; higher: {_names(worse)}{fired}"))
    return out
