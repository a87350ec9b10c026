"""Notebook 09: the paper's method with several inputs and outputs.

Two plants.

**python-control's aircraft example** (:mod:`nmpc_teach.examples.aircraft`: five states, two
inputs, four outputs) is :mod:`nmpc_teach.studies.aircraft` (import its names from there):
:func:`~nmpc_teach.studies.aircraft.python_control_example` runs it exactly as that example
does (``create_mpc_iosystem``, ``feedback``, ``input_output_response``). Its problem is not the
paper's: it *regulates* the state and the input to a target pair ``(x_d, u_d)``, with a cost on
``u − u_d``, while the paper *tracks* an output reference ``y_d`` with a cost on the moves
``Δu`` (eq. 7). :func:`~nmpc_teach.studies.aircraft.paper_controller` is the paper's
formulation on the same plant (the same weights, Δu in place of ``u − u_d``, ``Hp = Hu = 6``).
To show that the paper's blocks solve python-control's problem when given it,
:func:`~nmpc_teach.studies.aircraft.regulation_controller` writes that problem in the paper's
terms: the state ``z = [x; u(k−1)]``, the outputs ``[C x; u(k−1)]`` with the reference
``[y_d; u_d]``, the weight ``blockdiag(10 I, R)`` on them, no move weight and ``Hp = Hu = 4``
(python-control's six time points put cost on ``x_0 … x_4`` and ``u_0 … u_4``; ``x_0`` is fixed
and ``u_4 = u_d`` at the optimum). Its first move equals python-control's
(:func:`~nmpc_teach.studies.aircraft.agreement`).

**Johansson's quadruple tank** (:mod:`nmpc_teach.examples.quadruple_tank`: two pumps, two
levels, nonlinear through ``√h``). :func:`tank_run` tracks a level step under pump and level
bounds with the paper's one QP, the exact NMPC or python-control's linear MPC, in either valve
setting; :func:`tank_comparison` tabulates them; :func:`gamma_sweep` moves the valve split
across the phase boundary ``γ_1 + γ_2 = 1``.
"""

from __future__ import annotations

import collections
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .._checks import as_int
from ..analysis import transmission_zeros
from ..controllers import NMPC
from ..controllers.full_nmpc import FullNMPC
from ..controllers.linear_mpc import LinearMPC
from ..examples import quadruple_tank as qt
from ..settings import MPCSettings
from . import plots
from .aircraft import PAPER
from .plots import new_figure

__all__ = ["FULL", "LINEAR", "TankRun", "tank_controller", "tank_scenario",
           "first_moves", "tank_run", "tank_metrics", "tank_comparison", "what_you_should_see_tank",
           "what_you_should_see_sweep", "tank_table", "tank_figure", "GammaPoint", "valve_split",
           "gamma_sweep",
           "gamma_table", "gamma_figure"]

FULL = "exact NMPC (IPOPT)"
""":class:`~nmpc_teach.controllers.full_nmpc.FullNMPC` in the tables."""
LINEAR = "linear MPC (python-control)"
""":class:`~nmpc_teach.controllers.LinearMPC` in the tables."""


# ======================================================================================
# The quadruple tank
# ======================================================================================
@dataclass
class TankRun:
    """One closed loop on the quadruple tank.

    Attributes
    ----------
    label : str
        The controller.
    setting : str
        ``"P-"``, ``"P+"`` or a valve split label.
    x : ndarray (N+1, 4)
        Levels ``h_1 … h_4`` (cm).
    u : ndarray (N, 2)
        Pump voltages (V).
    reference : ndarray (N, 2)
        The level reference (cm).
    seconds_per_step : float
        Mean controller time per step.
    statuses : list of str
        The controller's status at every step.
    settings : MPCSettings
        The bounds that applied.
    """

    label: str
    setting: str
    x: np.ndarray
    u: np.ndarray
    reference: np.ndarray
    seconds_per_step: float
    statuses: list = field(default_factory=list)
    settings: MPCSettings | None = None

    @property
    def y(self):
        """The measured levels ``h_1, h_2`` (N+1, 2)."""
        return self.x[:, :2]

    @property
    def t(self):
        """Sample times, s."""
        return qt.TS * np.arange(len(self.x))


def tank_scenario(setting="P-", step=(2.0, 0.0)):
    """Start, pumps and reference of a tank run: from the steady state of Johansson's
    voltages, a level step.

    Parameters
    ----------
    setting : {"P-", "P+"}
        The valve setting.
    step : tuple of 2 float
        The reference step on ``h_1, h_2`` (cm).

    Returns
    -------
    x0 : ndarray (4,)
    v0 : ndarray (2,)
    reference : ndarray (2,)
    """
    v0 = np.array(qt.OPERATING_POINTS[setting]["v"], dtype=float)
    x0 = qt.steady_state(v0, qt.tank_parameters(setting))
    return x0, v0, x0[:2] + np.asarray(step, dtype=float)


def tank_controller(kind, model, settings, x_op=None, u_op=None):
    """One of the three controllers of the tank studies.

    Parameters
    ----------
    kind : str
        :data:`~nmpc_teach.studies.aircraft.PAPER`, :data:`FULL` or :data:`LINEAR`.
    model : Model
        The prediction model.
    settings : MPCSettings
        Horizons, weights and bounds.
    x_op, u_op : array_like, optional
        The linearisation point of :data:`LINEAR`.

    Returns
    -------
    controller
    """
    if kind == PAPER:
        return NMPC(model, settings)
    if kind == FULL:
        return FullNMPC(model, settings)
    if kind == LINEAR:
        return LinearMPC(model, settings, x_op=x_op, u_op=u_op)
    raise ValueError(f"unknown controller {kind!r}; known: {[PAPER, FULL, LINEAR]}")


def tank_run(kind=PAPER, setting="P-", n_steps=120, step=(2.0, 0.0), gamma=None, settings=None,
             split="tangent", label=None):
    """Track a level step on the quadruple tank with one controller (the model is the plant).

    Parameters
    ----------
    kind : str
        :data:`~nmpc_teach.studies.aircraft.PAPER`, :data:`FULL` or :data:`LINEAR`.
    setting : {"P-", "P+"}
        Johansson's pump gains and valves (the start is their steady state).
    n_steps : int
        Samples of ``T = 5 s``.
    step : tuple of 2 float
        Reference step on ``h_1, h_2`` (cm), from the start.
    gamma : tuple of 2 float, optional
        Other valve splits (:func:`gamma_sweep`); the start is then the steady state of the
        setting's voltages with these valves.
    settings : MPCSettings, optional
        Default :func:`~nmpc_teach.examples.quadruple_tank.quadruple_tank_settings`.
    split : {"secant", "tangent"}
        The model's split (what the paper's predictor propagates).
    label : str, optional
        The run's name (default ``kind``).

    Returns
    -------
    TankRun
    """
    n_steps = as_int(n_steps, "n_steps", minimum=1)
    model = qt.quadruple_tank_model(setting, gamma=gamma, split=split)
    p = model.parameters
    v0 = np.array(qt.OPERATING_POINTS[setting]["v"], dtype=float)
    x0 = qt.steady_state(v0, p)
    ref = x0[:2] + np.asarray(step, dtype=float)
    s = settings if settings is not None else qt.quadruple_tank_settings()
    ctrl = tank_controller(kind, model, s, x_op=x0, u_op=v0)
    x, u = x0.copy(), v0.copy()
    xs, us, statuses, spent = [x], [], [], 0.0
    for _ in range(n_steps):
        t0 = time.perf_counter()
        res = ctrl.step(x, u, ref)
        spent += time.perf_counter() - t0
        statuses.append(res.status)
        u = np.asarray(res.u, dtype=float).reshape(2)
        x = qt.discrete_step(x, np.maximum(u, 0.0), p)
        xs.append(x)
        us.append(u)
    return TankRun(label or kind, setting, np.array(xs), np.array(us), np.tile(ref, (n_steps, 1)),
                   spent / n_steps, statuses, s)


def first_moves(setting="P+", kinds=(PAPER, FULL, LINEAR), step=(2.0, 0.0), settings=None):
    """Each controller's first input from the start of :func:`tank_scenario`, its cost and time.

    The cost is ``V(0)`` of eq. (7) as each controller reports it for its plan, on its own
    prediction (:attr:`StepResult.cost`); the time is one ``step`` call.

    Parameters
    ----------
    setting : {"P-", "P+"}
        The valve setting.
    kinds : sequence of str
        The controllers.
    step : tuple of 2 float
        The level step (cm).
    settings : MPCSettings, optional
        Default :func:`~nmpc_teach.examples.quadruple_tank.quadruple_tank_settings`.

    Returns
    -------
    pandas.DataFrame
    """
    model = qt.quadruple_tank_model(setting)
    s = settings if settings is not None else qt.quadruple_tank_settings()
    x0, v0, ref = tank_scenario(setting, step)
    rows = []
    for kind in kinds:
        ctrl = tank_controller(kind, model, s, x_op=x0, u_op=v0)
        t0 = time.perf_counter()
        res = ctrl.step(x0, v0, ref)
        ms = 1e3 * (time.perf_counter() - t0)
        u = np.asarray(res.u, dtype=float).reshape(2)
        rows.append({"controller": kind, "v1(0) (V)": u[0], "v2(0) (V)": u[1],
                     "V(0) as it predicts": float(res.cost), "status": res.status, "ms": ms})
    return pd.DataFrame(rows).set_index("controller")


def _violation(y, lo, hi, tol=1e-9):
    """The largest violation of ``lo ≤ y ≤ hi`` (0 below ``tol``: round-off at an active bound)."""
    v = float(max(np.max(lo - y, initial=0.0), np.max(y - hi, initial=0.0), 0.0))
    return v if v > tol else 0.0


def tank_metrics(run):
    """The numbers of one tank run: tracking, inverse response, bounds, time.

    Parameters
    ----------
    run : TankRun
        The run.

    Returns
    -------
    dict
    """
    y, r = run.y[1:], run.reference
    err = np.abs(y - r)
    s = run.settings
    u_lo, u_hi = np.broadcast_to(s.u_min, 2), np.broadcast_to(s.u_max, 2)
    y_lo, y_hi = np.broadcast_to(s.y_min, 2), np.broadcast_to(s.y_max, 2)
    start = run.y[0]
    rise = np.sign(r[0] - start)
    wrong_way = np.max(np.clip(-(run.y - start) * np.where(rise == 0, 1, rise), 0, None), axis=0)
    settled = np.all(err[-max(1, len(err) // 10):] < 0.05, axis=0)
    return {"controller": run.label, "setting": run.setting,
            "IAE h1 (cm·s)": float(err[:, 0].sum() * qt.TS),
            "IAE h2 (cm·s)": float(err[:, 1].sum() * qt.TS),
            "final |e| (cm)": float(err[-1].max()), "settled": bool(np.all(settled)),
            "wrong-way h1, h2 (cm)": f"{wrong_way[0]:.2f}, {wrong_way[1]:.2f}",
            "pump at bound (steps)": int(np.sum(np.any((run.u <= u_lo + 1e-6)
                                                       | (run.u >= u_hi - 1e-6),
                                                       axis=1))),
            "level bound violated (cm)": _violation(y, y_lo, y_hi),
            "failed steps": sum(st not in ("optimal", "plan") for st in run.statuses),
            "ms per step": 1e3 * run.seconds_per_step}


def tank_comparison(settings_names=qt.SETTINGS, kinds=(PAPER, FULL, LINEAR), n_steps=120, **kw):
    """Every controller in every valve setting: the runs, by ``(setting, kind)``.

    Parameters
    ----------
    settings_names : sequence of str
        Valve settings.
    kinds : sequence of str
        Controllers.
    n_steps : int
        Samples of each run.
    **kw
        More arguments of :func:`tank_run` (``step``, ``settings``).

    Returns
    -------
    dict
    """
    return {(sn, k): tank_run(k, sn, n_steps, **kw) for sn in settings_names for k in kinds}


def tank_table(runs):
    """:func:`tank_metrics` of each run as a table.

    Parameters
    ----------
    runs : dict or sequence of TankRun
        The runs.

    Returns
    -------
    pandas.DataFrame
    """
    runs = list(runs.values()) if isinstance(runs, dict) else list(runs)
    return pd.DataFrame([tank_metrics(r) for r in runs]).set_index(["setting", "controller"])


@plots.styled
def tank_figure(runs, title="Quadruple tank: level step"):
    """Levels and pump voltages of tank runs (one colour per controller; h1 solid, h2 dashed).

    Parameters
    ----------
    runs : sequence of TankRun
        Runs of one setting.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    runs = list(runs.values()) if isinstance(runs, dict) else list(runs)
    fig, (ay, au) = new_figure((plots.WIDTH, 5.5), nrows=2)
    for i, r in enumerate(runs):
        ay.plot(r.t, r.y[:, 0], "-", color=f"C{i}", label=f"h1, {r.label}")
        ay.plot(r.t, r.y[:, 1], "--", color=f"C{i}", label=f"h2, {r.label}")
        au.step(r.t[:-1], r.u[:, 0], "-", where="post", color=f"C{i}", label=f"v1, {r.label}")
        au.step(r.t[:-1], r.u[:, 1], "--", where="post", color=f"C{i}", label=f"v2, {r.label}")
    r0 = runs[0]
    for j in range(2):
        ay.plot(r0.t[1:], r0.reference[:, j], **plots.REFERENCE,
                label="reference" if j == 0 else None)
    s = r0.settings
    for b in np.unique(np.r_[np.broadcast_to(s.u_min, 2), np.broadcast_to(s.u_max, 2)]):
        if np.isfinite(b):
            au.axhline(b, **plots.BOUND)
    au.plot([], [], **plots.BOUND, label="pump bounds")
    ay.set(xlabel="time t (s)", ylabel="level (cm)", title=title)
    au.set(xlabel="time t (s)", ylabel="pump voltage (V)")
    plots.legend_outside(ay, fontsize=7)
    plots.legend_outside(au, fontsize=7)
    return fig


def what_you_should_see_tank(table, runs=None):
    """The sentences under the tank table, each computed from it.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`tank_table`'s result.
    runs : dict, optional
        The runs behind it: adds, for a run with failed steps, the solver's statuses there.

    Returns
    -------
    list of str
    """
    lines = []
    for setting in table.index.get_level_values(0).unique():
        t = table.loc[setting]
        iae = t["IAE h1 (cm·s)"] + t["IAE h2 (cm·s)"]
        lines.append(f"{setting}: smallest IAE h1 + h2: {iae.idxmin()}")
        for k in t.index:
            failed = int(t.loc[k, "failed steps"])
            lines.append(f"    {k}: IAE {iae[k]:.1f} cm·s, "
                         f"{t.loc[k, 'ms per step']:.1f} ms per step"
                         + (f", {failed} failed steps (input held)" if failed else ""))
            run = next((r for r in (runs or {}).values()
                        if r.label == k and r.setting == setting), None)
            if failed and run is not None:
                bad = collections.Counter(st for st in run.statuses
                                          if st not in ("optimal", "plan"))
                lines.append("        the solver's status there: "
                             + ", ".join(f"{st[:40]} ({n}×)" for st, n in bad.most_common(2)))
    return lines


def what_you_should_see_sweep(points):
    """The sentences under the sweep table, each computed from the sweep.

    Parameters
    ----------
    points : sequence of GammaPoint
        :func:`gamma_sweep`'s result.

    Returns
    -------
    list of str
    """
    below = [pt for pt in points if pt.total < 1]
    above = [pt for pt in points if pt.total > 1]
    iae = {pt.total: sum(tank_metrics(pt.run)[k] for k in ("IAE h1 (cm·s)", "IAE h2 (cm·s)"))
           for pt in points}
    lines = [f"zero > 0 at every γ1 + γ2 < 1: {all(pt.zero > 0 for pt in below)}; "
             f"zero < 0 at every γ1 + γ2 > 1: {all(pt.zero < 0 for pt in above)}",
             f"relative gain < 0 below 1: {all(pt.relative_gain < 0 for pt in below)}; "
             f"> 1 above: {all(pt.relative_gain > 1 for pt in above)}"]
    if below and above:
        worst_above = max(iae[pt.total] for pt in above)
        best_below = min(iae[pt.total] for pt in below)
        lines.append(f"IAE h1 + h2: at most {worst_above:.1f} cm·s above the boundary, at least "
                     f"{best_below:.1f} cm·s below it ({best_below / worst_above:.1f}×)")
    return lines


# -- the valve split across the phase boundary ------------------------------------------
def valve_split(total, setting="P-"):
    """The valves at ``γ_1 + γ_2 = total``, the tanks, and what the linearisation at the
    steady state of the setting's voltages says about them.

    Parameters
    ----------
    total : float
        ``γ_1 + γ_2`` (:func:`~nmpc_teach.examples.quadruple_tank.gammas_for_sum`).
    setting : {"P-", "P+"}
        Pump gains and voltages.

    Returns
    -------
    gammas : tuple of float
        ``(γ_1, γ_2)``.
    params : TankParameters
        The tanks with these valves.
    zero : float
        The largest real part of the linearisation's transmission zeros
        (:func:`nmpc_teach.analysis.transmission_zeros`; positive: non-minimum phase).
    relative_gain : float
        Bristol's relative gain λ.
    """
    g = qt.gammas_for_sum(total)
    p = qt.tank_parameters(setting, g)
    h = qt.steady_state(np.array(qt.OPERATING_POINTS[setting]["v"], dtype=float), p)
    return g, p, float(transmission_zeros(*qt.linearization(h, p)).real.max()), qt.relative_gain(p)


@dataclass
class GammaPoint:
    """One valve split of :func:`gamma_sweep`.

    Attributes
    ----------
    total : float
        ``γ_1 + γ_2``.
    gamma : tuple of 2 float
        The splits.
    zero : float
        The larger real part of the linearisation's two zeros (1/s).
    relative_gain : float
        Johansson's ``λ = γ_1 γ_2/(γ_1 + γ_2 − 1)``.
    run : TankRun
        The paper's QP tracking the level step.
    """

    total: float
    gamma: tuple
    zero: float
    relative_gain: float
    run: TankRun


def gamma_sweep(totals=(0.6, 0.8, 0.9, 1.1, 1.2, 1.4), kind=PAPER, n_steps=120, step=(2.0, 0.0),
                setting="P-", settings=None):
    """Move the valve split ``γ_1 + γ_2`` across 1 and track the same level step.

    The valves follow :func:`~nmpc_teach.examples.quadruple_tank.gammas_for_sum` (``γ_1 − γ_2 =
    0.1``, the line through Johansson's two settings), the pumps and tanks are ``setting``'s,
    the start is the steady state of its voltages.

    Parameters
    ----------
    totals : sequence of float
        Values of ``γ_1 + γ_2``.
    kind : str
        The controller (:data:`~nmpc_teach.studies.aircraft.PAPER` by default).
    n_steps : int
        Samples of each run.
    step : tuple of 2 float
        The level step (cm).
    setting : {"P-", "P+"}
        Pump gains.
    settings : MPCSettings, optional
        Default :func:`~nmpc_teach.examples.quadruple_tank.quadruple_tank_settings`.

    Returns
    -------
    list of GammaPoint
    """
    points = []
    for total in totals:
        g, _, zero, lam = valve_split(total, setting)
        run = tank_run(kind, setting, n_steps, step, gamma=g, settings=settings,
                       label=f"γ1+γ2 = {total:.2f}")
        points.append(GammaPoint(float(total), g, zero, lam, run))
    return points


def gamma_table(points):
    """One row per valve split: the zero, the relative gain and the tracking.

    Parameters
    ----------
    points : sequence of GammaPoint
        :func:`gamma_sweep`'s result.

    Returns
    -------
    pandas.DataFrame
    """
    rows = []
    for pt in points:
        m = tank_metrics(pt.run)
        rows.append({"γ1 + γ2": pt.total, "γ1, γ2": f"{pt.gamma[0]:.2f}, {pt.gamma[1]:.2f}",
                     "zero (1/s)": pt.zero, "phase": "non-minimum" if pt.zero > 0 else "minimum",
                     "relative gain λ": pt.relative_gain, "IAE h1 (cm·s)": m["IAE h1 (cm·s)"],
                     "IAE h2 (cm·s)": m["IAE h2 (cm·s)"],
                     "wrong-way h1, h2 (cm)": m["wrong-way h1, h2 (cm)"],
                     "pump at bound (steps)": m["pump at bound (steps)"],
                     "final |e| (cm)": m["final |e| (cm)"]})
    return pd.DataFrame(rows).set_index("γ1 + γ2")


@plots.styled
def gamma_figure(points, highlight=None):
    """The level responses across the valve split, and the zero against ``γ_1 + γ_2``.

    Parameters
    ----------
    points : sequence of GammaPoint
        :func:`gamma_sweep`'s result.
    highlight : int, optional
        Index of a point drawn thick.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ay, az) = new_figure((plots.WIDTH, 6.0), nrows=2)
    for i, pt in enumerate(points):
        lw = 2.4 if highlight == i else 1.2
        r = pt.run
        ay.plot(r.t, r.y[:, 0] - r.y[0, 0], "-", color=f"C{i % 8}", lw=lw, label=f"h1, {r.label}")
        ay.plot(r.t, r.y[:, 1] - r.y[0, 1], "--", color=f"C{i % 8}", lw=lw, label=f"h2, {r.label}")
    ay.set(xlabel="time t (s)", ylabel="level change (cm)",
           title="Level step under the paper's QP across the valve split")
    plots.legend_outside(ay, fontsize=7)
    tot = np.array([pt.total for pt in points])
    zer = np.array([pt.zero for pt in points])
    az.plot(tot, zer, "o-", color="C0", label="largest zero of the linearisation")
    if highlight is not None:
        az.plot(tot[highlight], zer[highlight], "o", ms=10, mfc="none", color="C1",
                label="selected")
    az.axhline(0, color="0.6", lw=0.8, label="zero = 0 (the imaginary axis)")
    az.axvline(1, **plots.BOUND, label="γ1 + γ2 = 1")
    az.set(xlabel="γ1 + γ2", ylabel="zero (1/s)")
    plots.legend_outside(az, fontsize=7)
    return fig
