"""Example 1's experiments: the closed loop of Fig. 2 and Fig. 3, why ``Hp = 3`` cannot track,
and the smallest horizon that does.

The runs (:func:`run_example1`, an :class:`Example1Run`), their numbers
(:func:`example1_metrics` and the tables), the linearised loop's spectral radius
(:func:`closed_loop_spectral_radius`, through :mod:`nmpc_teach.analysis`), the horizon search
(:func:`smallest_stable_horizon`), the figures (:func:`fig2_figure`, :func:`fig3_figure`) and
the headless reproduction the figures command runs (:func:`reproduce_fig2_fig3`). The model,
plant, reference and settings are :mod:`nmpc_teach.examples.robot`'s.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .. import analysis
from .._checks import as_int
from ..controllers import NMPC
from ..examples.robot import (flexible_joint_robot, linearized_robot, robot_constants,
                              robot_equilibrium, robot_input_coefficient, robot_plant,
                              robot_reference, robot_settings)
from ..observer import NewtonObserver
from ..predictor import prediction_error
from ..settings import MPCSettings
from ..simulation import DivergenceGuard, SimulationResult, simulate
from . import plots

__all__ = ["Example1Run", "run_example1", "example1_metrics", "closed_loop_spectral_radius",
           "worst_spectral_radius", "smallest_stable_horizon", "draw_fig2", "draw_fig3",
           "fig2_figure", "fig3_figure", "reproduce_fig2_fig3", "constants_table", "runs_table",
           "spectral_radius_table", "horizon_search_table"]

PAPER_ANGLES = (0.0, 1.25)
"""Link angles (rad) of the linearisations whose worst spectral radius is reported: rest and
the reference's top."""

SEARCH_ANGLES = (0.0, 0.6, 1.25)
"""Link angles (rad) of :func:`smallest_stable_horizon`'s search."""

_UNITS = {"c1": "1/s²", "c2": "1/s²", "c3": "1/s", "c4": "1/s²", "c5": "1/s",
          "c6": "1/s²", "c7": "1/s", "c8": "1/s²", "c9": "1/s", "c10": "1/(kg m²)"}
_STATE_UNITS = ("rad", "rad/s", "rad", "rad/s")


@dataclass(frozen=True)
class Example1Run:
    """One closed-loop run of Example 1 (:func:`run_example1`).

    Attributes
    ----------
    result : SimulationResult
        The signals; every signal after ``diverged_at`` is NaN.
    observer : NewtonObserver or None
        The observer of an output-feedback run (None: full-state feedback).
    diverged_at : int or None
        The step at which the plant's state or input crossed the guard's limit
        (:class:`~nmpc_teach.simulation.DivergenceGuard`), None if it never did.
    settings : MPCSettings
        The MPC settings of the run.
    plant : str
        ``"model"`` (the Euler model (14)) or ``"continuous"``.
    """

    result: SimulationResult
    observer: NewtonObserver | None
    diverged_at: int | None
    settings: MPCSettings
    plant: str


def run_example1(steps=6000, ts=0.01, settings=None, observer=True, iterations=2, initial_guess=0.1,
                 warm_start=False, plant="model", x0=None, noise_std=0.0, progress=False,
                 divergence_limit=1e3):
    """Run Example 1's closed loop.

    Parameters
    ----------
    steps : int
        Samples (6000 = the paper's 60 s at ts = 0.01).
    ts : float
        Sampling period of the model (14) and of the plant.
    settings : MPCSettings, optional
        Default :func:`~nmpc_teach.examples.robot.robot_settings` (the paper's).
    observer : bool
        True: output feedback through :class:`~nmpc_teach.NewtonObserver` (``N = 4``);
        False: full-state feedback.
    iterations : int
        Newton steps per observer update (eq. 13; the paper: 2).
    initial_guess : float or array_like (4,)
        The observer's Newton start ``x̂^1(k−3)`` (the paper: 0.1).
    warm_start : bool
        Start each update from the previous estimate instead (the paper: False); see
        :class:`~nmpc_teach.NewtonObserver`.
    plant : {"model", "continuous"}
        The actual plant: the Euler model (14) itself or
        :func:`~nmpc_teach.examples.robot.robot_plant`.
    x0 : array_like (4,), optional
        The plant's initial state (default: rest, 0).
    noise_std : float
        Measurement noise.
    progress : bool
        Show a tqdm progress bar.
    divergence_limit : float
        See :class:`~nmpc_teach.simulation.DivergenceGuard`.

    Returns
    -------
    Example1Run
        The :class:`~nmpc_teach.SimulationResult` with the observer, the step of divergence
        (every signal after it NaN) and the settings.
    """
    model = flexible_joint_robot(ts)
    settings = robot_settings() if settings is None else settings
    mpc = NMPC(model, settings)
    obs = (NewtonObserver(model, iterations=iterations, initial_guess=initial_guess,
                          warm_start=warm_start) if observer else None)
    if plant == "model":
        actual = model
    elif plant == "continuous":
        actual = robot_plant(ts)
    else:
        raise ValueError(f"plant must be 'model' or 'continuous', got {plant!r}")
    ref = robot_reference(steps, ts, extra=settings.Hp + 1)
    x0 = np.zeros(4) if x0 is None else x0
    guard = DivergenceGuard(actual, limit=divergence_limit)
    res = simulate(guard, mpc, ref, steps, x0, observer=obs, output=model.output,
                   noise_std=noise_std, ts=ts, progress=progress)
    if guard.diverged_at is not None:
        k = guard.diverged_at
        for name in ("y", "u", "du", "x_hat"):
            getattr(res, name)[k + 1:] = np.nan
        res.x[k + 1:] = np.nan
    return Example1Run(res, obs, guard.diverged_at, settings, plant)


def example1_metrics(run, start=0):
    """The numbers reported for one Example 1 run (a dict of floats).

    ``rms_error``, ``max_error`` (of ``y − r``), ``u_min``, ``u_max``, ``du_max_abs``,
    ``du_total_variation`` (``Σ|Δu|``, the input effort), ``diverged_at`` (−1 when the run
    did not diverge), ``x1_abs_max`` and the largest estimation error per state
    (``est_err_x1_max`` …; NaN without an observer).

    Parameters
    ----------
    run : Example1Run
        A run of :func:`run_example1`.
    start : int
        The first step of the window (the metrics cover ``start`` to the end).

    Returns
    -------
    dict
        ``{name: float}`` as listed above.
    """
    res = run.result
    m = res.metrics(start=start)
    est = res.x_hat - res.x[:-1]
    good = np.all(np.isfinite(est), axis=1)
    out = {k: float(v) for k, v in m.items()}
    out["du_total_variation"] = float(np.sum(np.abs(res.du[start:])))
    out["diverged_at"] = float(-1 if run.diverged_at is None else run.diverged_at)
    out["x1_abs_max"] = float(np.nanmax(np.abs(res.x[:, 0])))
    for i in range(4):
        out[f"est_err_x{i + 1}_max"] = (float(np.abs(est[good, i]).max()) if good.any()
                                        else float("nan"))
    return out


def closed_loop_spectral_radius(Hp, Hu=2, Q=1000.0, R=100.0, x1=0.0, ts=0.01):
    """Largest closed-loop eigenvalue modulus of the robot linearised at ``x1``
    under the unconstrained MPC (7) (< 1: locally stable; near 1: slow).

    Parameters
    ----------
    Hp, Hu : int
        Prediction and control horizons (the paper: 3, 2).
    Q, R : float or array_like
        The weights of eq. (7) (the paper: 1000, 100).
    x1 : float
        The link angle of the linearisation
        (:func:`~nmpc_teach.examples.robot.linearized_robot`).
    ts : float
        Sampling period.

    Returns
    -------
    float
        :func:`nmpc_teach.analysis.closed_loop_radius` of that linear model.
    """
    return analysis.closed_loop_radius(linearized_robot(x1, ts), Hp, Hu, Q, R)


def worst_spectral_radius(Hp, Hu=2, Q=1000.0, R=100.0, angles=PAPER_ANGLES, ts=0.01):
    """The largest :func:`closed_loop_spectral_radius` over several link angles.

    Parameters
    ----------
    Hp, Hu : int
        Prediction and control horizons.
    Q, R : float or array_like
        The weights of eq. (7).
    angles : sequence of float
        Link angles (rad) of the linearisations (default: 0 and 1.25, the reference's top).
    ts : float
        Sampling period.

    Returns
    -------
    float
        The worst radius.
    """
    return max(closed_loop_spectral_radius(Hp, Hu, Q, R, a, ts) for a in angles)


def smallest_stable_horizon(R=100.0, Q=1000.0, Hu=2, Hp_max=40, angles=SEARCH_ANGLES, ts=0.01,
                            rho_max=0.99):
    """The smallest ``Hp`` whose linearised unconstrained loop is stable, and fast enough,
    at every angle.

    A search by measurement: for ``Hp = max(Hu, 3) … Hp_max`` compute
    :func:`closed_loop_spectral_radius` at each link angle in ``angles`` and return the
    first ``Hp`` with every radius at most ``rho_max``, with the radii of every Hp tried.
    ``rho_max = 0.99`` asks the slowest mode to decay with a time constant of at most
    ``ts / (1 − ρ) = 1 s`` (a radius of 0.99999 is "stable" but takes minutes).

    Parameters
    ----------
    R : float or array_like
        Input-rate weight of eq. (7).
    Q : float or array_like
        Output weight of eq. (7).
    Hu : int
        Control horizon.
    Hp_max : int
        The largest ``Hp`` tried.
    angles : sequence of float
        Link angles (rad) of the linearisations; the worst radius counts.
    ts : float
        Sampling period.
    rho_max : float
        The largest spectral radius accepted.

    Returns
    -------
    Hp : int or None
        None when no ``Hp ≤ Hp_max`` is stable.
    radii : dict
        ``{Hp: worst radius}`` for each Hp tried.
    """
    radii = {}
    Hu = as_int(Hu, "Hu", minimum=1)
    Hp_max = as_int(Hp_max, "Hp_max", minimum=max(Hu, 3))
    for Hp in range(max(Hu, 3), Hp_max + 1):
        rho = worst_spectral_radius(Hp, Hu, Q, R, angles, ts)
        radii[Hp] = rho
        if rho <= rho_max:
            return Hp, radii
    return None, radii


# -- figures ------------------------------------------------------------------------------
_STATE_NAMES = (r"\theta_l", r"\dot\theta_l", r"\theta_m", r"\dot\theta_m")
FLOOR = 1e-17
"""Drawn in place of an exact zero on Fig. 3's log axes."""


@plots.styled
def draw_fig2(axes, run, full=None):
    """Fig. 2 on three axes: (a) output vs reference, (b) input, (c) input move.

    Parameters
    ----------
    axes : sequence of three matplotlib.axes.Axes
        Drawn into, top to bottom (sharing the time axis: the bottom one is labelled).
    run : Example1Run
        The output-feedback run (:func:`run_example1`).
    full : Example1Run, optional
        A full-state-feedback run whose output is added to panel (a).
    """
    res = run.result
    a, b, c = axes
    a.plot(res.t, res.r, **plots.REFERENCE, label="reference $r$")
    a.plot(res.t, res.y, color="C0", label="$y$, observer feedback")
    if full is not None:
        a.plot(full.result.t, full.result.y, color="C1", lw=1.0, ls="--",
               label="$y$, full-state feedback")
    a.set_ylabel(r"link angle $\theta_l$ [rad]")
    plots.legend_outside(a)
    a.set_title("(a) output and reference")
    b.plot(res.t, res.u, color="C0", label="observer feedback")
    if full is not None:
        b.plot(full.result.t, full.result.u, color="C1", lw=1.0, ls="--",
               label="full-state feedback")
        plots.legend_outside(b)
    b.set_ylabel("torque $u = T$ [N m]")
    b.set_title("(b) input")
    c.plot(res.t, res.du, color="C0")
    c.set_ylabel(r"move $\Delta u$ [N m]")
    c.set_title(r"(c) input move $\Delta u(k) = u(k) - u(k-1)$")
    _time_axis(axes)


def _time_axis(axes):
    for ax in axes:
        ax.set_xlabel("")
    axes[-1].set_xlabel("time $t$ [s]")


@plots.styled
def draw_fig3(axes, run):
    """Fig. 3 on four axes: the estimation errors ``|x̂_i − x_i|``, on log axes.

    With the exact model and no noise the errors are round-off (1e-16 ... 1e-12): on a
    linear axis they would read as noise on an offset scale; exact zeros are drawn at
    :data:`FLOOR`.

    Parameters
    ----------
    axes : sequence of four matplotlib.axes.Axes
        One per state, top to bottom (sharing the time axis: the bottom one is labelled).
    run : Example1Run
        An output-feedback run (its ``result.x_hat`` is NaN during the observer's start-up).
    """
    res = run.result
    est = np.abs(res.x_hat - res.x[:-1])
    for i, ax in enumerate(axes):
        ax.semilogy(res.t, np.maximum(est[:, i], FLOOR), color="C0", lw=1.0,
                    label=f"$x_{i + 1} = {_STATE_NAMES[i]}$")
        ax.set_ylabel(rf"$|\hat x_{i + 1} - x_{i + 1}|$ [{_STATE_UNITS[i]}]")
        ax.set_ylim(bottom=FLOOR / 2)
        ax.text(0.01, 0.95, f"$x_{i + 1} = {_STATE_NAMES[i]}$", transform=ax.transAxes, va="top",
                bbox={"facecolor": "white", "edgecolor": "0.8", "alpha": 0.9})
    axes[0].set_title("estimation errors of the Newton observer (exact zeros drawn at "
                      f"{FLOOR:.0e}; none during its start-up)")
    _time_axis(axes)


@plots.styled
def fig2_figure(run, full=None, title=None, figsize=(plots.WIDTH, 7)):
    """Fig. 2 as a figure (:func:`draw_fig2` on a new three-panel figure).

    Parameters
    ----------
    run : Example1Run
        The output-feedback run.
    full : Example1Run, optional
        A full-state-feedback run added to panels (a) and (b).
    title : str, optional
        The figure's title (default: the run's settings).
    figsize : tuple of float
        Width and height in inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    s = run.settings
    fig, axes = plots.new_figure(figsize, nrows=3, sharex=True)
    draw_fig2(axes, run, full)
    fig.suptitle(f"Example 1, Hp={s.Hp}, Hu={s.Hu}, Q={s.Q}, R={s.R}" if title is None else title)
    return fig


@plots.styled
def fig3_figure(run, figsize=(plots.WIDTH, 7)):
    """Fig. 3 as a figure (:func:`draw_fig3` on a new four-panel figure).

    Parameters
    ----------
    run : Example1Run
        An output-feedback run.
    figsize : tuple of float
        Width and height in inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plots.new_figure(figsize, nrows=4, sharex=True)
    draw_fig3(axes, run)
    return fig


def reproduce_fig2_fig3(out_dir=None, fast=False, settings=None, plant="model", dpi=110,
                        verbose=True):
    """Run Example 1 (60 s, or 10 s when ``fast``) and draw Fig. 2 and Fig. 3.

    Parameters
    ----------
    out_dir : str or Path, optional
        Where to write ``fig2_example1.png`` and ``fig3_example1.png``; nothing is
        written when None.
    fast : bool
        A 1000-step run instead of 6000.
    settings : MPCSettings, optional
        Default: the paper's (:func:`~nmpc_teach.examples.robot.robot_settings`).
    plant : {"model", "continuous"}
        The actual plant (see :func:`run_example1`).
    dpi : int
        Resolution of the written PNG files.
    verbose : bool
        Print the metrics.

    Returns
    -------
    dict
        ``{"metrics": {name: float}, "paths": [str, ...]}``: the output-feedback run's
        tracking metrics (``rms_error``, ``max_error``, ``u_min``, ``u_max``, ``du_max_abs``,
        estimation-error maxima, ...), those of the full-state run under ``"state_feedback_*"``
        keys, ``"input_coefficient"`` (``∂y(k+3)/∂u(k)``), ``"zero"`` (the sampled model's
        zero), ``"paper_spectral_radius"`` (of the linearised unconstrained loop, worst of
        x1 = 0 and 1.25), ``"found_Hp"`` (:func:`smallest_stable_horizon` at the same R) and
        that run's metrics under ``"found_*"``; and the written files.
    """
    steps = 1000 if fast else 6000
    settings = robot_settings() if settings is None else settings
    run = run_example1(steps, settings=settings, observer=True, plant=plant)
    full = run_example1(steps, settings=settings, observer=False, plant=plant)
    metrics = {"steps": float(steps), "Hp": float(settings.Hp), "Hu": float(settings.Hu)}
    metrics.update(example1_metrics(run))
    metrics.update({f"state_feedback_{k}": v for k, v in example1_metrics(full).items()
                    if not k.startswith("est_")})
    metrics["input_coefficient"] = float(robot_input_coefficient(0.01))
    metrics["zero"] = float(np.real(analysis.transmission_zeros(linearized_robot(0.0))[0]))
    metrics["paper_spectral_radius"] = worst_spectral_radius(settings.Hp, settings.Hu, settings.Q,
                                                             settings.R)
    Hp_found, _ = smallest_stable_horizon(R=settings.R, Q=settings.Q, Hu=settings.Hu)
    if Hp_found is not None:
        found = run_example1(steps, settings=settings.replace(Hp=Hp_found), observer=True,
                             plant=plant)
        metrics["found_Hp"] = float(Hp_found)
        metrics.update({f"found_{k}": v for k, v in example1_metrics(found).items()})
    metrics["reference_abs_max"] = float(np.abs(run.result.r).max())
    paths = []
    if out_dir is not None:
        out = Path(out_dir)
        p2 = plots.save(fig2_figure(run, full), out / "fig2_example1.png", dpi=dpi)
        p3 = plots.save(fig3_figure(run), out / "fig3_example1.png", dpi=dpi)
        paths = [str(p2), str(p3)]
    if verbose:
        for k, v in metrics.items():
            print(f"{k:>34s} = {v:.6g}")
        for p in paths:
            print("wrote", p)
    return {"metrics": metrics, "paths": paths}


# -- tables -------------------------------------------------------------------------------
def constants_table(params=None):
    """The grouped constants ``c1 … c10`` of eq. (14), with the unit of each.

    Parameters
    ----------
    params : RobotParameters, optional
        Table I (default :data:`~nmpc_teach.examples.robot.ROBOT_TABLE_I`).

    Returns
    -------
    pandas.DataFrame
        Indexed by ``"c1" … "c10"``; columns ``"value [SI]"`` and ``"unit"``.
    """
    c = robot_constants() if params is None else robot_constants(params)
    return pd.DataFrame({"value [SI]": list(c.values()), "unit": [_UNITS[k] for k in c]},
                        index=pd.Index(list(c), name="constant"))


def runs_table(runs):
    """The tracking numbers of several runs, one row per run.

    Parameters
    ----------
    runs : dict of str to Example1Run
        Label -> run (:func:`run_example1`).

    Returns
    -------
    pandas.DataFrame
        Indexed by the labels; columns ``"Hp"``, ``"R"``, ``"RMS error [rad]"``,
        ``"max error [rad]"``, ``"u min [N·m]"``, ``"u max [N·m]"``, ``"max |Δu| [N·m]"``,
        ``"Σ|Δu| [N·m]"`` (:func:`example1_metrics`) and ``"diverged at step"``.
    """
    rows = []
    for run in runs.values():
        m = example1_metrics(run)
        rows.append({"Hp": run.settings.Hp, "R": run.settings.R,
                     "RMS error [rad]": m["rms_error"], "max error [rad]": m["max_error"],
                     "u min [N·m]": m["u_min"], "u max [N·m]": m["u_max"],
                     "max |Δu| [N·m]": m["du_max_abs"], "Σ|Δu| [N·m]": m["du_total_variation"],
                     "diverged at step": "no" if run.diverged_at is None else run.diverged_at})
    return pd.DataFrame(rows, index=pd.Index(list(runs), name="run"))


def spectral_radius_table(Rs, Hp=3, Hu=2, Q=1000.0, angles=PAPER_ANGLES, rho_max=0.99):
    """The linearised unconstrained loop's worst spectral radius for several ``R``.

    Parameters
    ----------
    Rs : sequence of float
        Input-rate weights of eq. (7).
    Hp, Hu : int
        Prediction and control horizons (the paper: 3, 2).
    Q : float
        Output weight of eq. (7) (the paper: 1000).
    angles : sequence of float
        Link angles (rad) of the linearisations (:func:`worst_spectral_radius`).
    rho_max : float
        The largest radius counted as fast enough (as in :func:`smallest_stable_horizon`:
        0.99 is a slowest time constant of ``ts / (1 − ρ) = 1 s``).

    Returns
    -------
    pandas.DataFrame
        Indexed by ``"R"`` (the weights written with ``:g``); columns
        ``"spectral radius (worst angle)"``, ``"stable"``
        (radius below 1) and the verdict ``"fast enough"`` (radius at most ``rho_max``).
    """
    rho = [worst_spectral_radius(Hp, Hu, Q, R, angles) for R in Rs]
    return pd.DataFrame({"spectral radius (worst angle)": rho,
                         "stable": [bool(r < 1.0) for r in rho],
                         "fast enough": [bool(r <= rho_max) for r in rho]},
                        index=pd.Index([f"{float(R):g}" for R in Rs], name="R"))


def horizon_search_table(Rs, Q=1000.0, Hu=2, x1=1.25, scale=0.05):
    """:func:`smallest_stable_horizon` for several ``R``, and how exact the predictor is there.

    The prediction error is :func:`~nmpc_teach.prediction_error` of the paper's predictor
    (eq. 5) at the rest state holding the link at ``x1``, for random ``|ΔU| ≤ scale``: zero
    (round-off) within ``Hp ≤ 3``, where (14) has the form (1).

    Parameters
    ----------
    Rs : sequence of float
        Input-rate weights of eq. (7).
    Q : float
        Output weight of eq. (7).
    Hu : int
        Control horizon.
    x1 : float
        Link angle (rad) of the state the prediction error is measured at.
    scale : float
        Bound on the random ``|ΔU|`` of the prediction error.

    Returns
    -------
    pandas.DataFrame
        Indexed by ``"R"`` (the weights written with ``:g``), in the order of ``Rs``; columns
        ``"smallest Hp"``, ``"radius at Hp − 1"``,
        ``"radius at Hp"``, ``"first inexact prediction step"`` and
        ``"largest prediction error [rad, rad/s]"`` (of the states).
    """
    model = flexible_joint_robot(0.01)
    xe, ue = robot_equilibrium(x1)
    rows = []
    for R in Rs:
        Hp, radii = smallest_stable_horizon(R=R, Q=Q, Hu=Hu)
        row = {"smallest Hp": Hp, "radius at Hp − 1": np.nan, "radius at Hp": np.nan,
               "first inexact prediction step": None,
               "largest prediction error [rad, rad/s]": np.nan}
        if Hp is not None:
            err = prediction_error(model, xe, ue, Hp, Hu, scale=scale)
            row.update({"radius at Hp − 1": radii.get(Hp - 1, np.nan), "radius at Hp": radii[Hp],
                        "first inexact prediction step": int(np.argmax(err > 1e-9)) + 1,
                        "largest prediction error [rad, rad/s]": float(err.max())})
        rows.append(row)
    return pd.DataFrame(rows, index=pd.Index([f"{float(R):g}" for R in Rs], name="R"))
