"""Notebook 10's Section IV experiments: the paper's correction against the offset-free
disturbance model on Example 2.

:func:`correction_run` runs the printed plant (or notebook 06's additive-mismatch family) with
Section IV's correction (:class:`~nmpc_teach.PastInformationCorrection`) or with
:class:`~nmpc_teach.disturbance.DisturbanceEstimator`; :func:`correction_table` compares
tracking, violations and input roughness per case; :func:`frequency_sweep` checks the filtered
estimator's error ratio (:func:`~nmpc_teach.disturbance.filtered_error_ratio`) against the runs;
:func:`offset_study` shows on two linear plants which disturbance model is offset-free where.
The verdicts that combine these with Section III's runs are in
:mod:`nmpc_teach.studies.alternatives`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._checks import as_int, as_real
from ..controllers import NMPC
from ..correction import PastInformationCorrection
from ..disturbance import DisturbanceEstimator, filtered_error_ratio, helping_band, offset_free_rank
from ..models import LinearModel
from ..settings import MPCSettings
from ..examples.ge_li_lee import (CASES, GE_LI_LEE_X0, ge_li_lee_model, ge_li_lee_plant,
                                  ge_li_lee_reference, ge_li_lee_settings)
from ..simulation import SimulationResult, simulate
from . import plots
from .engine import check_engine, run_tasks
from .ensemble import Ensemble, ensemble_members

__all__ = ["CORRECTIONS", "KALMAN_COVARIANCES", "make_correction", "CorrectionRun",
           "correction_run", "roughness", "correction_metrics", "correction_table",
           "prediction_error_ratio", "frequency_sweep", "filtered_rows", "frequency_figure",
           "correction_figure", "draw_corrections", "OFFSET_PLANTS", "offset_study",
           "CORRECTION_CLAIMS", "corrections_member", "corrections_ensemble",
           "corrections_ensemble_table"]


#: The corrections compared on Example 2 (label -> how it is built by :func:`make_correction`).
CORRECTIONS = ("none", "Sec. IV, Hh=1", "Sec. IV, Hh=5", "Sec. IV, bias only, Hh=1",
               "Sec. IV, bias only, Hh=5", "offset-free, gain 1", "offset-free, gain 0.3",
               "offset-free, gain 0.1", "offset-free, Kalman", "output disturbance, gain 1",
               "output disturbance, gain 0.3")

#: The covariances of the "offset-free, Kalman" row: random walk 1e-4, residual noise 1e-3.
KALMAN_COVARIANCES = (1e-4, 1e-3)


def make_correction(label, model, start, x0=GE_LI_LEE_X0):
    """One of :data:`CORRECTIONS` on ``model``, switched on at ``start``.

    ``"none"`` is a bias-only correction that never switches on (it records the residuals);
    ``"Sec. IV, …"`` is :class:`~nmpc_teach.PastInformationCorrection` (with its default
    guard); ``"offset-free, gain α"`` a state :class:`~nmpc_teach.disturbance.DisturbanceEstimator`
    on every row with the filter constant ``α``; ``"offset-free, Kalman"`` the same with the
    steady-state Kalman gain of :data:`KALMAN_COVARIANCES`; ``"output disturbance, gain α"``
    the textbook output disturbance (``kind="output"``, DMC form: it is the loop's observer
    too, runs the model's state from the plant's known start and is on from ``k = 0``, since
    the state it predicts from is its own).

    Parameters
    ----------
    label : str
        One of :data:`CORRECTIONS`, or ``"offset-free, gain <α>"`` (``"output disturbance,
        gain <α>"``) for any ``α`` in (0, 2).
    model : Model
        The nominal model.
    start : int
        The switch-on step.
    x0 : array_like (m,)
        The plant's known start, where the output disturbance's model state starts.

    Returns
    -------
    PastInformationCorrection or DisturbanceEstimator

    Raises
    ------
    ValueError
        For an unknown label.
    """
    if label == "none":
        return PastInformationCorrection(model, Hh=1, start=10 ** 9, bias_only=True)
    if label.startswith("Sec. IV"):
        bias = "bias only" in label
        try:
            Hh = int(label.rsplit("Hh=", 1)[1])
        except (IndexError, ValueError):
            raise ValueError(f"unknown correction {label!r}; known: {CORRECTIONS}") from None
        return PastInformationCorrection(model, Hh=Hh, start=start, bias_only=bias)
    if label == "offset-free, Kalman":
        return DisturbanceEstimator(model, covariances=KALMAN_COVARIANCES, start=start)
    for prefix, kind in (("offset-free, gain ", "state"), ("output disturbance, gain ", "output")):
        if label.startswith(prefix):
            try:
                alpha = float(label.rsplit(" ", 1)[1])
            except ValueError:
                raise ValueError(f"unknown correction {label!r}; known: {CORRECTIONS}") from None
            if kind == "output":
                return DisturbanceEstimator(model, kind="output", gain=alpha, x0=x0)
            return DisturbanceEstimator(model, gain=alpha, start=start)
    raise ValueError(f"unknown correction {label!r}; known: {CORRECTIONS}")


@dataclass(frozen=True)
class CorrectionRun:
    """One Example 2 run with one correction (:func:`correction_run`).

    Attributes
    ----------
    label : str
        The correction (:data:`CORRECTIONS`).
    case : str
        ``"unconstrained"``, ``"output"`` or ``"input"`` (Fig. 4, 5a, 5b).
    result : SimulationResult
        The signals.
    correction : object
        The correction object (its residuals).
    start : int
        The switch-on step.
    """

    label: str
    case: str
    result: SimulationResult
    correction: object
    start: int


def correction_run(label, plant=None, case="unconstrained", steps=1000, start=500):
    """Example 2's closed loop (measured states) with one correction of :data:`CORRECTIONS`.

    Parameters
    ----------
    label : str
        The correction (see :func:`make_correction`).
    plant : callable, optional
        The actual plant (default: the printed one).
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a, Fig. 5b.
    steps : int
        Samples (the paper: 1500).
    start : int
        The switch-on step (the paper: 500), ``0 ≤ start < steps``.

    Returns
    -------
    CorrectionRun
    """
    steps = as_int(steps, "steps", minimum=2)
    start = as_int(start, "start", minimum=0, maximum=steps - 1)
    if case not in CASES:
        raise ValueError(f"case must be one of {tuple(CASES)}, got {case!r}")
    model = ge_li_lee_model()
    plant = ge_li_lee_plant() if plant is None else plant
    corr = make_correction(label, model, start)
    res = simulate(plant, NMPC(model, ge_li_lee_settings(case)), ge_li_lee_reference, steps,
                   GE_LI_LEE_X0, observer=getattr(corr, "observer", None), correction=corr)
    return CorrectionRun(label, case, res, corr, start)


def roughness(result, start):
    """The input's roughness after the switch-on: mean ``|u(k) − u(k−1)|`` over ``k > start``.

    Parameters
    ----------
    result : SimulationResult
        A run.
    start : int
        The switch-on step.

    Returns
    -------
    float
    """
    return float(np.mean(np.abs(result.du[int(start) + 1:])))


def correction_metrics(run):
    """Tracking, violations and roughness of one Example 2 run after its switch-on.

    Parameters
    ----------
    run : CorrectionRun
        The run.

    Returns
    -------
    dict
        ``RMS(y − r)`` and ``max |y − r|`` over ``k > start``, ``largest y-violation`` of
        ``−0.1 ≤ y ≤ 0.5`` (the bounds of the output case, reported for every case),
        ``largest |u|``, ``roughness`` (:func:`roughness`), ``QP not solved`` (steps).
    """
    res, s = run.result, run.start + 1
    n = res.y.size
    b = CASES["output"]
    return {"RMS(y − r)": res.rms_error(s, n), "max |y − r|": res.max_error(s, n),
            "largest y-violation": res.violation(b["y_min"], b["y_max"], "y", s, n),
            "largest |u|": float(np.max(np.abs(res.u[s:]))), "roughness": roughness(res, run.start),
            "QP not solved": int(np.sum(~res.ok))}


def correction_table(runs):
    """One row per run: case, correction and :func:`correction_metrics`, with the RMS ratio
    to the uncorrected run of the same case (when it is among the runs).

    Parameters
    ----------
    runs : sequence of CorrectionRun
        The runs.

    Returns
    -------
    pandas.DataFrame
        Indexed by (case, correction).
    """
    rows = [{"case": r.case, "correction": r.label, **correction_metrics(r)} for r in runs]
    df = pd.DataFrame(rows).set_index(["case", "correction"])
    base = {case: df.loc[(case, "none"), "RMS(y − r)"] for case in df.index.get_level_values(0)
            if (case, "none") in df.index}
    df["RMS / none"] = [v / base[c] if c in base else np.nan
                        for (c, _), v in zip(df.index, df["RMS(y − r)"])]
    return df


def prediction_error_ratio(run, row=1):
    """Measured ``rms(z(k+1) − d̂(k)) / rms(z(k+1))`` on one row after the switch-on.

    ``z(k+1)`` is the residual of the transition ``k → k+1`` against the nominal model and
    ``d̂(k)`` the offset ``Δf`` handed to the predictor at step ``k`` (0 where the correction
    is not active): the ratio of the corrected one-step prediction's error to the
    uncorrected one's.

    Parameters
    ----------
    run : CorrectionRun
        A run with a correction that applies ``Δf`` only (the offset-free estimator, or
        Section IV's bias-only correction).
    row : int
        The state row (default 1: ``x_2``, the output).

    Returns
    -------
    float
    """
    corr, s = run.correction, run.start
    z = corr.residuals[:, row]
    df = np.nan_to_num(corr.delta_f[:, row], nan=0.0)    # NaN: not active, the nominal model
    e = z[s + 1:] - df[s:-1]
    return float(np.sqrt(np.mean(e ** 2)) / np.sqrt(np.mean(z[s + 1:] ** 2)))


def frequency_sweep(omegas=(0.05, 0.5, 1.5, np.pi), gains=(1.0, 0.3), steps=600, start=300,
                    sections=("Sec. IV, Hh=1",)):
    """Notebook 06's additive-mismatch family, ω swept: measured error ratios against theory.

    For each frequency ω the plant is ``ge_li_lee_plant(blend=0, frequency=ω)`` (the model
    plus ``∓0.1 cos(ω k) cos x1``), run in the Fig. 4 case without correction, with the
    offset-free estimator at each gain and with each of Section IV's corrections in
    ``sections``. Per offset-free run: the measured one-step prediction error ratio on the
    output row, ``rms(z(k+1) − d̂(k)) / rms(z(k+1))`` over ``k > start``, the theory
    :func:`~nmpc_teach.disturbance.filtered_error_ratio`; for every run the closed loop's RMS
    ratio to the uncorrected run.

    Parameters
    ----------
    omegas : sequence of float
        Frequencies, rad per step, in ``[0, π]``.
    gains : sequence of float
        Filter constants ``α`` in ``(0, 2)`` (``α = 1`` is Section IV's bias-only ``H_h = 1``).
    steps, start : int
        Run length and switch-on step.
    sections : sequence of str
        Section IV corrections (labels of :data:`CORRECTIONS`) run at every ω too; their rows
        have no gain and no theory (NaN).

    Returns
    -------
    pandas.DataFrame
        One row per (ω, correction): ``correction``, ``gain α``, ``measured ratio``,
        ``theory ρ_α(ω)``, ``closed-loop RMS / none``, ``ω* = arccos(1 − α/2)``, ``theory:
        helps`` and ``run: helps`` (the last two as text for Section IV's rows: "—" for the
        theory).
    """
    rows = []
    for w in omegas:
        w = as_real(w, "omega", minimum=0.0)
        plant = ge_li_lee_plant(blend=0.0, frequency=w)
        base = correction_run("none", plant, "unconstrained", steps, start)
        rms0 = base.result.rms_error(start + 1)
        for a in gains:
            label = f"offset-free, gain {a:g}"
            run = correction_run(label, plant, "unconstrained", steps, start)
            rms = run.result.rms_error(start + 1)
            rows.append({"ω [rad/step]": w, "correction": label, "gain α": float(a),
                         "measured ratio": prediction_error_ratio(run),
                         "theory ρ_α(ω)": filtered_error_ratio(w, a),
                         "closed-loop RMS / none": rms / rms0,
                         "ω* = arccos(1 − α/2)": helping_band(a),
                         "theory: helps": bool(w < helping_band(a)),
                         "run: helps": bool(rms < rms0)})
        for label in sections:
            run = correction_run(label, plant, "unconstrained", steps, start)
            rms = run.result.rms_error(start + 1)
            rows.append({"ω [rad/step]": w, "correction": label, "gain α": np.nan,
                         "measured ratio": np.nan,
                         "theory ρ_α(ω)": np.nan, "closed-loop RMS / none": rms / rms0,
                         "ω* = arccos(1 − α/2)": np.nan, "theory: helps": np.nan,
                         "run: helps": bool(rms < rms0)})
    return pd.DataFrame(rows)


def filtered_rows(sweep):
    """The offset-free rows of a :func:`frequency_sweep` table (those with a gain).

    Parameters
    ----------
    sweep : pandas.DataFrame
        :func:`frequency_sweep`'s table.

    Returns
    -------
    pandas.DataFrame
    """
    return sweep[sweep["gain α"].notna()]


def frequency_figure(sweep, figsize=(plots.WIDTH, 4.0)):
    """The theory ``ρ_α(ω)`` as lines and the measured ratios as markers, one colour per gain.

    Parameters
    ----------
    sweep : pandas.DataFrame
        :func:`frequency_sweep`'s table.
    figsize : (float, float)
        Figure size, inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax,) = plots.new_figure(figsize, nrows=1)
    w = np.linspace(0.0, np.pi, 300)
    for j, (a, grp) in enumerate(filtered_rows(sweep).groupby("gain α", sort=False)):
        c = plots.COLORS[j % len(plots.COLORS)]
        ax.plot(w, filtered_error_ratio(w, a), color=c, lw=1.2, label=f"theory, α = {a:g}")
        ax.plot(grp["ω [rad/step]"], grp["measured ratio"], "o", color=c, ms=6, mfc="none",
                label=f"measured, α = {a:g}")
    ax.axhline(1.0, **plots.BOUND, label="no correction (ratio 1)")
    ax.set_xlabel(r"frequency $\omega$ of the mismatch [rad per sample]")
    ax.set_ylabel("prediction error / uncorrected")
    ax.set_title(r"filtered estimate: $\rho_\alpha(\omega) = "
                 r"2\sin(\omega/2)\,/\,|e^{i\omega} - (1-\alpha)|$")
    plots.legend_outside(ax)
    return fig


def correction_figure(runs, figsize=(plots.WIDTH, 5.5)):
    """Output and input of Example 2 runs of one case, one colour per correction.

    Parameters
    ----------
    runs : sequence of CorrectionRun
        Runs of the same case.
    figsize : (float, float)
        Figure size, inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plots.new_figure(figsize, nrows=2, ncols=1, sharex=True)
    draw_corrections(axes, runs)
    return fig


def draw_corrections(axes, runs):
    """Draw :func:`correction_figure` into two axes (the dashboard reuses it).

    Parameters
    ----------
    axes : sequence of matplotlib Axes
        Output axes, input axes.
    runs : sequence of CorrectionRun
        The runs.
    """
    ay, au = axes
    k = np.arange(runs[0].result.y.size)
    # the switch-on line's colour is its own
    colours = [c for c in plots.COLORS if c != plots.SWITCH["color"]]
    for j, run in enumerate(runs):
        c = colours[j % len(colours)]
        ay.plot(k, run.result.y, color=c, lw=0.9, label=run.label)
        au.plot(k, run.result.u, color=c, lw=0.9, label=run.label)
    ay.plot(k, ge_li_lee_reference(k), **plots.REFERENCE, label="reference $y_d$")
    for ax in axes:
        ax.axvline(runs[0].start, **plots.SWITCH, label=f"switch-on ($k$ = {runs[0].start})")
        plots.integer_ticks(ax, "x")
        plots.legend_outside(ax)
    ay.set_ylabel("output $y = x_2$")
    au.set_ylabel("input $u$")
    au.set_xlabel("step $k$")


#: The two linear models of :func:`offset_study`: ``x_1`` reads ``x_2`` (``y = x_1``), with
#: ``x_1`` stable (0.9) or an integrator (1.0).
OFFSET_PLANTS = {"stable": ([[0.9, 0.1], [0.0, 0.8]], [0.0, 0.1], [1.0, 0.0]),
                 "integrating": ([[1.0, 0.1], [0.0, 0.9]], [0.0, 0.1], [1.0, 0.0])}


def _rank_text(A, C, estimator):
    """``rank [[I − A, −B_d], [C, C_d]]`` against ``n + n_d`` for one row of the offset study:
    the state model measures the state (``C = I``, ``B_d = I``), the output model measures
    ``y`` (``B_d = 0``, ``C_d = 1``); no estimator, no condition."""
    n = len(A)
    if estimator.startswith("state"):
        rank, need = offset_free_rank(A, np.eye(n), np.eye(n), np.zeros((n, n)))
    elif estimator.startswith("output"):
        rank, need = offset_free_rank(A, C, np.zeros((n, 1)), np.ones((1, 1)))
    else:
        return "—"
    return f"{rank} {'=' if rank == need else '<'} {need}"


def offset_study(steps=120, reference=0.7, w=(0.03, -0.05), bias=0.05, settle=20, tol=1e-4):
    """Which disturbance model removes which constant offset: two linear plants, two
    disturbances, the nominal model and three estimators.

    The disturbances: ``w`` added to the state equation every step (the model does not have
    it), or ``bias`` added to the measured output (a sensor offset; the controller tracks the
    measured output). The estimators: a state disturbance on every row (gain 1: Section IV's
    bias-only ``H_h = 1``; it uses the measured state), the output disturbance ``y = C x + d``
    (gain 1: DMC, and the Kalman gain of :data:`KALMAN_COVARIANCES`; it uses ``y`` only).
    Controller: the paper's QP, ``H_p = 10``, ``H_u = 3``, ``Q = 1``, ``R = 0.1``.

    Parameters
    ----------
    steps : int
        Samples per run.
    reference : float
        The constant reference.
    w : sequence of 2 floats
        The constant state disturbance.
    bias : float
        The constant bias of the measured output.
    settle : int
        The last ``settle`` samples are read (``settle < steps``).
    tol : float
        ``offset-free``: the largest error over those samples is below ``tol`` (far below
        the uncorrected offsets, which the rows ``"none"`` give; the test of this study checks
        that no row lies between ``tol`` and 1e-2).

    Returns
    -------
    pandas.DataFrame
        Indexed by (plant, disturbance, estimator): the textbook condition
        (:func:`~nmpc_teach.disturbance.offset_free_rank`, ``"3 = 3"`` or ``"2 < 3"``; ``"—"``
        without an estimator), ``max |y − r|`` over the last ``settle`` samples and
        ``offset-free`` (below ``tol``).
    """
    steps = as_int(steps, "steps", minimum=2)
    settle = as_int(settle, "settle", minimum=1, maximum=steps - 1)
    w = np.asarray(w, dtype=float)
    reference, bias = as_real(reference, "reference"), as_real(bias, "bias")
    tol = as_real(tol, "tol", positive=True)
    settings = MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.1)
    rows = []
    for pname, (A, B, C) in OFFSET_PLANTS.items():
        model = LinearModel(A, B, C, name=pname)
        disturbances = {
            "state w": (lambda x, u, k, model=model: model.step(x, u) + w, None),
            "output bias": (model, lambda x, model=model: float(model.C @ x) + bias)}
        for dname, (plant, output) in disturbances.items():
            estimators = {"none": None,
                          "state, gain 1": DisturbanceEstimator(model, kind="state", gain=1.0),
                          "output, gain 1 (DMC)": DisturbanceEstimator(model, kind="output",
                                                                       gain=1.0),
                          "output, Kalman": DisturbanceEstimator(model, kind="output",
                                                                 covariances=KALMAN_COVARIANCES)}
            for ename, est in estimators.items():
                res = simulate(plant, NMPC(model, settings), np.full(steps, reference), steps,
                               np.zeros(2), observer=getattr(est, "observer", None),
                               correction=est, output=output)
                err = res.max_error(steps - settle, steps)
                rows.append({"plant": pname, "disturbance": dname, "estimator": ename,
                             "rank condition": _rank_text(A, C, ename),
                             "max |y − r|, last samples": err, "offset-free": bool(err < tol)})
    return pd.DataFrame(rows).set_index(["plant", "disturbance", "estimator"])


#: The claims of :func:`corrections_ensemble`, per correction.
CORRECTION_CLAIMS = ("lowers RMS(y − r) below none", "lowest RMS(y − r) of the corrections")


def corrections_member(member, labels, case):
    """Example 2's printed plant with each correction of ``labels`` (and ``"none"``) on one
    ensemble member: its window, switch-on, reference phase and initial state.

    Parameters
    ----------
    member : Member
        The run (:func:`~nmpc_teach.studies.ensemble.ensemble_members`).
    labels : sequence of str
        Corrections of :data:`CORRECTIONS`.
    case : str
        ``"unconstrained"``, ``"output"`` or ``"input"``.

    Returns
    -------
    dict
        ``{label: correction_metrics}`` for ``"none"`` and each label.
    """
    model, settings, plant = ge_li_lee_model(), ge_li_lee_settings(case), ge_li_lee_plant()
    ref = ge_li_lee_reference(np.arange(member.steps + settings.Hp + 2) + member.phase)
    out = {}
    for label in ("none", *labels):
        corr = make_correction(label, model, member.start, x0=member.x0)
        res = simulate(plant, NMPC(model, settings), ref, member.steps, member.x0,
                       observer=getattr(corr, "observer", None), correction=corr)
        out[label] = correction_metrics(CorrectionRun(label, case, res, corr, member.start))
    return out


def corrections_ensemble(n=10, seed=0, labels=("Sec. IV, Hh=1", "offset-free, gain 0.3",
                                               "output disturbance, gain 1"),
                         case="input", n_jobs=-1, client=None, progress=False, steps=(300, 400),
                         start=(100, 200), **ranges):
    """Section IV's correction against the disturbance models over ``n`` windows of Example 2.

    One window ranks the corrections by the bursts of ``x_1`` it happens to contain (notebook
    06); the ensemble reports per correction the share of members in which it lowers the RMS
    error after the switch-on below the uncorrected run's, and in which it is the lowest of
    ``labels``, each with its 95 % Wilson interval and the medians behind it.

    Parameters
    ----------
    n, seed : int
        How many members, and their seed.
    labels : sequence of str
        Corrections of :data:`CORRECTIONS` (at least one; ``"none"`` is always run).
    case : str
        The bounds: ``"unconstrained"``, ``"output"`` or ``"input"`` (Fig. 4, 5a, 5b).
    n_jobs : int
        1: serial; -1: all cores (joblib).
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    progress : bool
        A progress bar over the members.
    steps, start : tuple of int
        The ranges of the run length and the switch-on step.
    **ranges
        ``phase``, ``x0`` of :func:`~nmpc_teach.studies.ensemble.ensemble_members`.

    Returns
    -------
    Ensemble
        One entry per correction and claim of :data:`CORRECTION_CLAIMS`: ``(holds, RMS of
        none, RMS of the correction)``.
    """
    check_engine(n_jobs, client)
    labels = tuple(labels)
    if not labels or "none" in labels:
        raise ValueError(f"labels must be one or more corrections other than 'none', "
                         f"got {labels!r}")
    for label in labels:
        make_correction(label, ge_li_lee_model(), 1)          # an unknown label is named here
    if case not in CASES:
        raise ValueError(f"case must be one of {tuple(CASES)}, got {case!r}")
    members = ensemble_members(n, seed, steps=steps, start=start, **ranges)
    results = run_tasks(corrections_member, [(m, labels, case) for m in members], n_jobs, client,
                        progress, "corrections ensemble")
    key = "RMS(y − r)"
    verdicts = {}
    for r in results:
        best = min(r[label][key] for label in labels)
        for label in labels:
            none, mine = r["none"][key], r[label][key]
            verdicts.setdefault((label, CORRECTION_CLAIMS[0]), []).append(
                (mine < none, none, mine))
            verdicts.setdefault((label, CORRECTION_CLAIMS[1]), []).append(
                (mine == best, best, mine))
    return Ensemble(members, verdicts)


def corrections_ensemble_table(ens):
    """:func:`corrections_ensemble`'s result as the notebook shows it: per correction and
    claim, the runs in which it holds, the share with its 95 % Wilson interval, and the
    medians of the correction's RMS error and of the value it is compared with (the
    uncorrected run's, or the lowest of the corrections').

    Parameters
    ----------
    ens : Ensemble
        What :func:`corrections_ensemble` returned.

    Returns
    -------
    pandas.DataFrame
        Indexed by (correction, claim).
    """
    t = ens.table().rename(columns={"controller": "correction", "median with": "median RMS(y − r)",
                                    "median without": "median, compared with"})
    cols = ["correction", "claim", "holds in [runs]", "share", "95 % interval, low",
            "95 % interval, high", "median RMS(y − r)", "median, compared with"]
    return t[cols].set_index(["correction", "claim"])
