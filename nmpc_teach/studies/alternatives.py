"""Notebook 10's experiments: Sections III and IV against the textbook alternatives.

Section III against the estimators an MPC package ships (Example 1, the robot): the Newton
observer (``N = m`` and ``N > m``), an extended Kalman filter
(:class:`~nmpc_teach.estimators.ExtendedKalmanFilter`), do-mpc's EKF and MHE, all in the
closed loop with output noise and a model mismatch (:func:`robot_mismatch_plant`: the plant
carries a payload of 1.2 kg, the model Table I's 1.0 kg). :func:`estimator_run` runs one,
:func:`estimator_table` tabulates estimation error per state, tracking and time per step;
:func:`breaking_points` finds where each breaks as the noise grows, per sample time.

Section IV against the offset-free disturbance model (Example 2) is
:mod:`nmpc_teach.studies.offset_free` (import its names from there); :func:`verdicts` and
:func:`what_you_should_see` combine both.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._checks import as_int, as_real
from ..controllers import NMPC
from ..estimators import DoMPCEKF, DoMPCMHE, ExtendedKalmanFilter
from ..examples.robot import ROBOT_TABLE_I, flexible_joint_robot, robot_reference, robot_settings
from ..observer import NewtonObserver
from ..simulation import DivergenceGuard, SimulationResult, simulate
from . import plots
from .alternatives_claims import (claim_output_model_removes_a_sensor_bias,
                                  claim_state_model_removes_a_state_disturbance,
                                  claim_gain_one_is_bias_only, claim_theory_predicts_the_runs,
                                  claim_theory_tells_when_the_loop_gains,
                                  claim_small_gain_on_a_fast_mismatch,
                                  claim_large_gain_on_a_slow_mismatch,
                                  claim_section_iv_agrees_with_gain_one,
                                  claim_filter_gives_a_smoother_input,
                                  claim_section_iv_tracks_better, claim_filters_estimate_x4_better,
                                  claim_our_ekf_is_cheaper, claim_better_estimate_tracks_better)
from .offset_free import filtered_rows

__all__ = ["ESTIMATORS", "PAYLOAD", "EKF_Q", "robot_mismatch_plant", "make_estimator",
           "TimedObserver", "EstimatorRun", "estimator_run", "ekf_agreement", "estimator_metrics",
           "estimator_table", "breaking_points", "breaking_table", "estimator_figure",
           "draw_estimators", "verdicts", "what_you_should_see"]

#: The estimators of the Section III comparison (names used in every table).
ESTIMATORS = ("Newton N=4", "Newton N=8", "EKF (ours)", "EKF (do-mpc)", "MHE (do-mpc)")

#: The plant's payload, kg (the model: Table I's 1.0 kg): the stated model mismatch of Example 1.
PAYLOAD = 1.2

#: The EKFs' process-noise covariance: the mismatch enters the accelerations (rows 2 and 4).
EKF_Q = (1e-8, 1e-4, 1e-8, 1e-4)

#: The smallest output-noise standard deviation the filters are told (``R = max(σ, floor)²``).
R_FLOOR = 1e-6

HP_EXAMPLE1 = 16
"""The prediction horizon of the Example 1 runs: notebook 05's smallest stable one (the
printed ``Hp = 3`` does not track)."""


def robot_mismatch_plant(ts=0.01, payload=PAYLOAD):
    """The robot's Euler model (14) with another payload mass: Example 1's actual plant here.

    Parameters
    ----------
    ts : float
        Sampling period.
    payload : float
        The payload mass ``m_p`` in kg (Table I: 1.0).

    Returns
    -------
    Model
        :func:`~nmpc_teach.examples.robot.flexible_joint_robot` with ``m_p = payload``.
    """
    return flexible_joint_robot(ts, dataclasses.replace(ROBOT_TABLE_I,
                                                        m_p=as_real(payload, "payload")))


def make_estimator(name, model, noise_std=0.0, mhe_horizon=10):
    """One of :data:`ESTIMATORS` on ``model``, tuned as stated.

    The filters get ``Q = diag(EKF_Q)`` (the MHE its largest entry on every state) and
    ``R = max(noise_std, 1e-6)²`` (the noise they are told is the noise there is), the
    prior ``x̂ = 0`` (the rest state the runs start from) with ``P0 = I``. The Newton
    observers are the paper's: two iterations from 0.1, every update.

    Parameters
    ----------
    name : str
        One of :data:`ESTIMATORS`.
    model : Model
        The model (Example 1's robot).
    noise_std : float
        The output noise's standard deviation (for ``R``).
    mhe_horizon : int
        do-mpc's MHE window.

    Returns
    -------
    object
        An estimator with the observer protocol of :func:`nmpc_teach.simulate`.

    Raises
    ------
    ValueError
        For an unknown ``name`` (the known ones are listed).
    """
    R = max(as_real(noise_std, "noise_std", minimum=0.0), R_FLOOR) ** 2
    if name == "Newton N=4":
        return NewtonObserver(model, N=model.m)
    if name == "Newton N=8":
        return NewtonObserver(model, N=2 * model.m)
    if name == "EKF (ours)":
        return ExtendedKalmanFilter(model, Q=np.diag(EKF_Q), R=R, x0=0.0)
    if name == "EKF (do-mpc)":
        return DoMPCEKF(model, Q=np.diag(EKF_Q), R=R, x0=0.0)
    if name == "MHE (do-mpc)":
        return DoMPCMHE(model, n_horizon=mhe_horizon, Q=max(EKF_Q), R=R, x0=0.0)
    raise ValueError(f"name must be one of {ESTIMATORS}, got {name!r}")


class TimedObserver:
    """An observer whose ``update`` calls are timed (the loop's other work is not).

    Parameters
    ----------
    observer : object
        Any estimator with the observer protocol.

    Attributes
    ----------
    times : list of float
        Wall time of each update, s.
    """

    def __init__(self, observer):
        self.observer = observer
        self.model = observer.model
        self.times = []

    def update(self, y, u_prev):
        """The wrapped observer's update, timed.

        Parameters
        ----------
        y : float
            ``y(k)``.
        u_prev : float
            ``u(k−1)``.

        Returns
        -------
        ndarray or None
            The wrapped observer's answer.
        """
        t = time.perf_counter()
        out = self.observer.update(y, u_prev)
        self.times.append(time.perf_counter() - t)
        return out

    def reset(self):
        """Reset the wrapped observer and the times."""
        self.observer.reset()
        self.times = []

    @property
    def time_per_step(self):
        """Median update time, s."""
        return float(np.median(self.times)) if self.times else float("nan")


@dataclass(frozen=True)
class EstimatorRun:
    """One Example 1 closed loop with one estimator (:func:`estimator_run`).

    Attributes
    ----------
    name : str
        The estimator (one of :data:`ESTIMATORS`, or ``"full state"``).
    result : SimulationResult
        The signals (NaN after a divergence).
    noise_std, ts : float
        The output noise and the sample time.
    time_per_step : float
        Median time of one estimator update, s (NaN for full-state feedback).
    diverged_at : int or None
        The step at which the plant state or input crossed the divergence guard's limit.
    """

    name: str
    result: SimulationResult
    noise_std: float
    ts: float
    time_per_step: float
    diverged_at: int | None

    @property
    def estimation_error(self):
        """``x̂(k) − x(k)``, shape ``(steps, 4)`` (NaN during start-up)."""
        return self.result.x_hat - self.result.x[:-1]


def estimator_run(name, steps=600, ts=0.01, noise_std=1e-4, seed=0, payload=PAYLOAD, mhe_horizon=10,
                  divergence_limit=1e3):
    """Example 1's closed loop (``Hp = 16``, the paper's weights) with one estimator.

    Parameters
    ----------
    name : str
        One of :data:`ESTIMATORS`, or ``"full state"`` (the state measured, no estimator).
    steps : int
        Samples.
    ts : float
        Sampling period (model, plant and reference).
    noise_std : float
        Standard deviation of the output noise.
    seed : int
        Seed of the noise.
    payload : float
        The plant's payload, kg (:func:`robot_mismatch_plant`).
    mhe_horizon : int
        do-mpc's MHE window.
    divergence_limit : float
        See :class:`~nmpc_teach.simulation.DivergenceGuard`.

    Returns
    -------
    EstimatorRun
    """
    steps = as_int(steps, "steps", minimum=10)
    model = flexible_joint_robot(ts)
    guard = DivergenceGuard(robot_mismatch_plant(ts, payload), limit=divergence_limit)
    obs = (None if name == "full state"
           else TimedObserver(make_estimator(name, model, noise_std, mhe_horizon)))
    settings = robot_settings(Hp=HP_EXAMPLE1)
    ref = robot_reference(steps, ts, extra=settings.Hp + 1)
    res = simulate(guard, NMPC(model, settings), ref, steps, np.zeros(4), observer=obs,
                   output=model.output, noise_std=noise_std, seed=seed, ts=ts)
    if guard.diverged_at is not None:
        k = guard.diverged_at
        for field in ("y", "u", "du", "x_hat"):
            getattr(res, field)[k + 1:] = np.nan
        res.x[k + 1:] = np.nan
    tps = float("nan") if obs is None else obs.time_per_step
    return EstimatorRun(name, res, float(noise_std), float(ts), tps, guard.diverged_at)


def ekf_agreement(run, noise_std=None):
    """Our EKF and do-mpc's on the same recorded outputs and inputs: the largest difference.

    do-mpc's EKF predicts before every update, also the first, so its prior ``x0 = 0`` is an
    estimate of ``x(−1)``; ours is then given the prior one step on, ``x̂(0|−1) = F(0, u(−1))``,
    ``P(0|−1) = A P0 A^T + Q``. Both filters are fed the run's ``y(k)`` and ``u(k−1)`` (open
    loop: the estimates do not act on the plant here).

    Parameters
    ----------
    run : EstimatorRun
        A recorded run (its outputs and inputs are replayed).
    noise_std : float, optional
        The noise level the filters are told (default: the run's).

    Returns
    -------
    float
        ``max_k ‖x̂_ours(k) − x̂_do-mpc(k)‖_∞``.
    """
    model = flexible_joint_robot(run.ts)
    sigma = run.noise_std if noise_std is None else noise_std
    theirs = make_estimator("EKF (do-mpc)", model, sigma)
    ref = make_estimator("EKF (ours)", model, sigma)
    A, _ = model.jacobian(ref.x0, 0.0)
    ours = ExtendedKalmanFilter(model, Q=ref.Q, R=ref.R, x0=model.step(ref.x0, 0.0),
                                P0=A @ ref.P0 @ A.T + ref.Q)
    res = run.result
    worst = 0.0
    for k in range(res.y.size):
        u_prev = res.u[k - 1] if k else 0.0
        worst = max(worst, float(np.max(np.abs(ours.update(res.y[k], u_prev)
                                               - theirs.update(res.y[k], u_prev)))))
    return worst


def estimator_metrics(run, skip=10):
    """One run's numbers: the estimation error per state, the tracking, the time per update.

    Parameters
    ----------
    run : EstimatorRun
        From :func:`estimator_run`.
    skip : int
        Steps left out of the estimation error (the observers' start-up).

    Returns
    -------
    dict
        ``"estimator"``, ``"noise σ"``, ``"ts [s]"``; ``"RMS error x1"`` … ``"RMS error x4"``
        (of ``x̂ − x`` over the steps with an estimate after ``skip``; NaN with none);
        ``"RMS(y − r)"`` (NaN after a divergence), ``"diverged"``, ``"time per update [ms]"``.
    """
    e = run.estimation_error[skip:]
    out = {"estimator": run.name, "noise σ": run.noise_std, "ts [s]": run.ts}
    for i in range(4):
        col = e[:, i]
        out[f"RMS error x{i + 1}"] = (float(np.sqrt(np.nanmean(col ** 2))) if np.isfinite(col).any()
                                      else np.nan)
    res = run.result
    out["RMS(y − r)"] = res.rms_error()                              # NaN after a divergence
    out["diverged"] = run.diverged_at is not None
    out["time per update [ms]"] = 1e3 * run.time_per_step
    return out


def estimator_table(runs, reference=None):
    """Estimation error per state, tracking and time per update of Example 1 runs.

    Parameters
    ----------
    runs : sequence of EstimatorRun
        The runs (one row each).
    reference : str, optional
        The name of the run whose update time is the unit of the column ``time / <name>``
        (default: the first Newton observer among the runs).

    Returns
    -------
    pandas.DataFrame
        One row per run: ``RMS error x1 … x4`` (of ``x̂ − x`` after the first 10 steps),
        ``RMS(y − r)``, ``diverged``, ``time per update [ms]`` and the time ratio.
    """
    rows = [estimator_metrics(r) for r in runs]
    df = pd.DataFrame(rows).set_index("estimator")
    names = [r.name for r in runs]
    if reference is None:
        reference = next((n for n in names if n.startswith("Newton")), None)
    if reference is not None:
        t0 = df.loc[reference, "time per update [ms]"]
        t0 = float(t0.iloc[0]) if isinstance(t0, pd.Series) else float(t0)
        df[f"time / {reference}"] = df["time per update [ms]"] / t0
    return df


SETTLE = 20
"""Samples skipped before the tracking error of :func:`breaking_points` is measured (past every
observer's start-up, during which the loop holds the input)."""


def breaking_points(names=ESTIMATORS[:3], noise_levels=(1e-6, 1e-4, 1e-2), ts_values=(0.01, 0.02),
                    steps=100, factor=2.0, seed=0):
    """Where each estimator breaks: the smallest output noise at which the loop stops tracking.

    "Breaks" means: the run diverges, or its RMS tracking error over samples ``SETTLE …
    steps − 1`` exceeds ``factor`` times the full-state-feedback run's at the same sample
    time (the state measured, no noise). The search walks up ``noise_levels`` for each
    estimator and sample time; every run has ``steps`` samples.

    Parameters
    ----------
    names : sequence of str
        Estimators (of :data:`ESTIMATORS`).
    noise_levels : sequence of float
        Output noise levels, increasing.
    ts_values : sequence of float
        Sample times.
    steps : int
        Samples per run (more than ``SETTLE``).
    factor : float
        The tracking-error ratio to the full-state run that counts as broken.
    seed : int
        Seed of the noise.

    Returns
    -------
    pandas.DataFrame
        One row per (estimator, ts, noise): the tracking RMS, its ratio to full state,
        ``broken``; :func:`breaking_table` summarises it.
    """
    levels = [as_real(v, "noise level", minimum=0.0) for v in noise_levels]
    if list(levels) != sorted(levels):
        raise ValueError(f"noise_levels must be increasing, got {noise_levels!r}")
    n = as_int(steps, "steps", minimum=SETTLE + 10)

    def rms(run):
        return run.result.rms_error(SETTLE)

    rows = []
    for ts in ts_values:
        base = rms(estimator_run("full state", n, ts, 0.0))
        for name in names:
            for noise in levels:
                run = estimator_run(name, n, ts, noise, seed)
                r = rms(run)
                broken = bool(run.diverged_at is not None or not np.isfinite(r)
                              or r > factor * base)
                rows.append({"estimator": name, "ts [s]": ts, "noise σ": noise, "RMS(y − r)": r,
                             "full-state RMS": base, "ratio": r / base, "broken": broken})
    return pd.DataFrame(rows)


def breaking_table(points):
    """Per estimator and sample time: the smallest noise level that broke the loop.

    Parameters
    ----------
    points : pandas.DataFrame
        :func:`breaking_points`' table.

    Returns
    -------
    pandas.DataFrame
        Rows: estimators; columns: ``breaks at σ (ts = …)``; NaN (shown "—") where no tried
        level broke it.
    """
    out = {}
    for (name, ts), grp in points.groupby(["estimator", "ts [s]"], sort=False):
        broken = grp[grp["broken"]]
        out.setdefault(name, {})[f"breaks at σ (ts = {ts:g} s)"] = \
            float(broken["noise σ"].min()) if len(broken) else np.nan
    return pd.DataFrame(out).T


def estimator_figure(runs, figsize=(plots.WIDTH, 7.0)):
    """Estimation error of ``x2`` and ``x4`` (log scale) and the tracking error, one line per run.

    Parameters
    ----------
    runs : sequence of EstimatorRun
        The runs (same sample time).
    figsize : (float, float)
        Figure size, inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plots.new_figure(figsize, nrows=3, ncols=1, sharex=True)
    draw_estimators(axes, runs)
    return fig


ERROR_FLOOR = 1e-6
"""Errors below this are drawn at it (the first sample, where prior and state agree)."""

_STATE_LABELS = (r"$\theta_l$", r"$\dot\theta_l$", r"$\theta_m$", r"$\dot\theta_m$")


def draw_estimators(axes, runs):
    """Draw :func:`estimator_figure` into three axes (the dashboard reuses it).

    Parameters
    ----------
    axes : sequence of matplotlib Axes
        Three axes: the error of ``x2`` (link velocity), of ``x4`` (motor velocity), the
        tracking error.
    runs : sequence of EstimatorRun
        The runs.
    """
    a2, a4, ay = axes
    ay.axhline(0.0, **plots.BOUND, label="zero error")
    for j, run in enumerate(runs):
        res = run.result
        c = plots.COLORS[j % len(plots.COLORS)]
        e = np.abs(run.estimation_error)
        a2.semilogy(res.t, np.maximum(e[:, 1], ERROR_FLOOR), color=c, lw=0.9, label=run.name)
        a4.semilogy(res.t, np.maximum(e[:, 3], ERROR_FLOOR), color=c, lw=0.9, label=run.name)
        ay.plot(res.t, res.error, color=c, lw=0.9, label=run.name)
    a2.set_ylabel(f"|error| of {_STATE_LABELS[1]} [rad/s]")
    a4.set_ylabel(f"|error| of {_STATE_LABELS[3]} [rad/s]")
    for ax in (a2, a4):
        ax.set_ylim(bottom=ERROR_FLOOR / 2)
    ay.set_ylabel(r"tracking error $\theta_l - r$ [rad]")
    ay.set_xlabel("time [s]")
    a2.set_title(f"Example 1, payload {PAYLOAD:g} kg (model 1 kg), "
                 f"output noise σ = {runs[0].noise_std:g}")
    fig = a2.figure
    for old in list(fig.legends):                   # one legend for the three panels
        old.remove()
    fig.legend(*ay.get_legend_handles_labels(), loc="outside right upper")


def verdicts(table, sweep, estimators, offsets=None):
    """The notebook's verdicts, each computed from the tables by its ``claim_*`` function.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.correction_table` over the three cases (it needs
        the rows "none", "Sec. IV, bias only, Hh=1", "offset-free, gain 1" and "offset-free,
        gain 0.3").
    sweep : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.frequency_sweep`'s table.
    estimators : pandas.DataFrame
        :func:`estimator_table` of Example 1 runs at one noise level.
    offsets : pandas.DataFrame, optional
        :func:`~nmpc_teach.studies.offset_free.offset_study`'s table (two verdicts on the state
        and output disturbance).

    Returns
    -------
    pandas.DataFrame
        One row per claim (a claim whose rows are missing is left out): ``verdict``
        (``True``/``False``), ``numbers`` and ``reading``.
    """
    sections, filtered = sweep[sweep["gain α"].isna()], filtered_rows(sweep)
    rows = []
    if offsets is not None:
        rows += [claim_output_model_removes_a_sensor_bias(offsets),
                 claim_state_model_removes_a_state_disturbance(offsets)]
    rows += [claim_gain_one_is_bias_only(table), claim_theory_predicts_the_runs(filtered),
             claim_theory_tells_when_the_loop_gains(filtered),
             claim_small_gain_on_a_fast_mismatch(filtered),
             claim_large_gain_on_a_slow_mismatch(filtered)]
    if len(sections):
        rows.append(claim_section_iv_agrees_with_gain_one(filtered, sections))
    rows += [claim_filter_gives_a_smoother_input(table), claim_section_iv_tracks_better(table),
             claim_filters_estimate_x4_better(estimators), claim_our_ekf_is_cheaper(estimators),
             claim_better_estimate_tracks_better(estimators)]
    return pd.DataFrame([r for r in rows if r is not None]).set_index("claim")


def what_you_should_see(estimators, points, table, sweep):
    """The notebook's "what you should see", as sentences computed from its tables.

    Parameters
    ----------
    estimators : pandas.DataFrame
        :func:`estimator_table` (it needs the rows of :data:`ESTIMATORS`).
    points : pandas.DataFrame
        :func:`breaking_points`' table.
    table : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.correction_table` (with the ``unconstrained``
        case's rows "none", "Sec. IV, bias only, Hh=1", "offset-free, gain 1").
    sweep : pandas.DataFrame
        :func:`~nmpc_teach.studies.offset_free.frequency_sweep`'s table.

    Returns
    -------
    list of str
        One sentence per finding, every comparative word decided by the numbers.
    """
    e = estimators
    x4 = e["RMS error x4"]
    newton = [n for n in e.index if n.startswith("Newton")]
    filters = [n for n in e.index if not n.startswith("Newton")]
    out = ["x4 (motor velocity) RMS error: " + ", ".join(f"{n} {v:.3g}" for n, v in x4.items())
           + f". N = 8 {'lowers' if x4['Newton N=8'] < x4['Newton N=4'] else 'does not lower'} "
           f"the Newton "
           f"observer's error (×{x4['Newton N=8'] / x4['Newton N=4']:.2g}); the best filter is "
           f"{x4[filters].idxmin()}, {x4[newton].min() / x4[filters].min():.3g}× "
           f"below the best Newton observer."]
    trk = e["RMS(y − r)"]
    out.append(f"Tracking RMS(y − r): best {trk.idxmin()} ({trk.min():.4f}), "
               f"worst {trk.idxmax()} ({trk.max():.4f}).")
    tr = e["time per update [ms]"]
    out.append(f"Time per update: cheapest {tr.idxmin()} ({tr.min():.3f} ms), "
               f"most expensive {tr.idxmax()} "
               f"({tr.max():.3f} ms, {tr.max() / tr.min():.0f}× the cheapest).")
    bt = breaking_table(points)
    for name, row in bt.iterrows():
        parts = [f"σ = {v:g} at {c.split('(')[1].rstrip(')')}" if np.isfinite(v) else
                 f"not up to σ = {points['noise σ'].max():g} at {c.split('(')[1].rstrip(')')}"
                 for c, v in row.items()]
        out.append(f"{name} breaks: " + "; ".join(parts) + ".")
    u = table.xs("unconstrained")
    if "Sec. IV, bias only, Hh=1" in u.index and "offset-free, gain 1" in u.index:
        d = float(np.max(np.abs(u.loc["Sec. IV, bias only, Hh=1"] - u.loc["offset-free, gain 1"])))
        out.append(f"Gain 1 against Section IV bias-only Hh = 1 (Fig. 4 case): "
                   f"largest difference of any metric {d:.1e}.")
    for case in table.index.get_level_values(0).unique():
        c = table.xs(case)
        corr = c.drop(index="none", errors="ignore")
        out.append(f"{case}: lowest RMS(y − r) {corr['RMS(y − r)'].idxmin()} "
                   f"({corr['RMS(y − r)'].min():.3f}, "
                   f"none {c.loc['none', 'RMS(y − r)']:.3f}), "
                   f"smoothest input {corr['roughness'].idxmin()} "
                   f"(roughness {corr['roughness'].min():.4f}), "
                   f"roughest {corr['roughness'].idxmax()} "
                   f"({corr['roughness'].max():.4f}).")
    sweep = filtered_rows(sweep)
    worst = float(np.max(np.abs(sweep["measured ratio"] - sweep["theory ρ_α(ω)"])))
    agree = int(np.sum(sweep["theory: helps"] == sweep["run: helps"]))
    out.append(f"ω sweep: measured ratios within {worst:.3f} of ρ_α(ω); "
               f"the theory's 'helps' matches the closed "
               f"loop in {agree} of {len(sweep)} runs.")
    return out
