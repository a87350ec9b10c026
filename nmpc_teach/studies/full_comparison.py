"""Notebook 08: the paper's one QP against the exact NMPC it approximates.

Four ways to choose ``u(k)`` on the same model, settings and plant:

* the paper's QP (:class:`~nmpc_teach.NMPC`): one QP on the frozen-coefficient prediction;
* the iterated QP (``NMPC(..., iterations=n)``, ``method="linearized"``): the prediction
  re-evaluated along the last plan, a Gauss–Newton SQP converging to the exact NMPC;
* the exact NMPC (:class:`~nmpc_teach.controllers.full_nmpc.FullNMPC`): the nonlinear
  program, IPOPT;
* do-mpc's ``MPC`` (:class:`~nmpc_teach.controllers.DoMPC`), the package a user would
  install for NMPC, set up as its documentation does: a discrete model, ``set_objective``
  on the output error,
  ``set_rterm`` on the input change, bounds, and the reference as a time-varying parameter.

What do-mpc's formulation cannot express of the paper's problem (each measured in
notebook 08): no control horizon — every input of the horizon is free, with the move
penalty on every stage (the paper: ``Hu`` moves, the input held after them); no bound on
``Δu``; output constraints (``set_nl_cons``) act on the states ``x(k) … x(k+Hp−1)``, the
current one included, instead of on ``y(k+1) … y(k+Hp)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._checks import as_int, as_real
from ..controllers import NMPC
from ..controllers.do_mpc import DoMPC
from ..correction import PastInformationCorrection
from ..controllers.full_nmpc import FullNMPC
from ..examples import (GE_LI_LEE_X0, flexible_joint_robot, ge_li_lee_model, ge_li_lee_plant,
                        ge_li_lee_reference, ge_li_lee_settings, robot_equilibrium, robot_reference,
                        robot_settings)
from . import plots
from .plots import new_figure
from .linear_comparison import compare_controllers

__all__ = ["PAPER", "FULL", "DO_MPC", "iterated", "controllers", "example1_comparison",
           "example2_comparison", "window_comparison", "table", "speed_table", "verdict_table",
           "comparison_figure", "line_style", "IterationStudy", "iteration_study",
           "iteration_table", "iteration_figure", "formulation_table"]

PAPER = "paper's QP"
"""The name of the paper's one QP per step (:class:`~nmpc_teach.NMPC`) in the tables."""
FULL = "exact NMPC (IPOPT)"
"""The name of :class:`~nmpc_teach.controllers.full_nmpc.FullNMPC` in the tables."""
DO_MPC = "do-mpc"
"""The name of :class:`~nmpc_teach.controllers.DoMPC` in the tables."""


def iterated(n):
    """The name of the iterated QP with ``n`` QPs per step.

    Parameters
    ----------
    n : int
        Iterations.

    Returns
    -------
    str
    """
    return f"iterated QP ×{n}"


def controllers(model, settings, iterations=(2, 3, 5), full=True, do_mpc_too=True):
    """The controllers of notebook 08 on one model and settings, by name.

    Parameters
    ----------
    model : Model
        The prediction model.
    settings : MPCSettings
        The paper's settings (the iterated QP uses them with ``method="linearized"``).
    iterations : sequence of int
        The iterated QP's QPs per step, one controller each.
    full : bool
        Include the exact NMPC (IPOPT).
    do_mpc_too : bool
        Include do-mpc (only where the settings have no ``Δu`` bound).

    Returns
    -------
    dict of str to controller
    """
    out = {PAPER: NMPC(model, settings)}
    for n in iterations:
        out[iterated(n)] = NMPC(model, settings.replace(method="linearized"), iterations=as_int(
            n, "iterations", minimum=1))
    if full:
        out[FULL] = FullNMPC(model, settings)
    if do_mpc_too:
        out[DO_MPC] = DoMPC(model, settings)
    return out


def example1_comparison(steps, amplitude=16.0, theta0=0.0, Hp=20, Hu=2, Q=1000.0, R=100.0,
                        iterations=(2, 3, 5), full=True, do_mpc_too=True, progress=False):
    """Example 1 at large angles: every controller on the robot (14), full-state feedback.

    The robot starts at rest at ``theta0`` and tracks ``theta0`` plus the paper's filtered
    square wave of ``amplitude`` (plateaus at ``theta0 ± amplitude/8``). ``Hp = 20``: long
    enough to track (the printed ``Hp = 3`` does not, notebook 05) and long enough that
    ``sin x1`` changes along the horizon when the link swings.

    Parameters
    ----------
    steps : int
        Length of each run (``ts = 0.01``).
    amplitude : float
        The square wave's amplitude, rad.
    theta0 : float
        The rest angle, rad.
    Hp, Hu : int
        Horizons.
    Q, R : float
        The weights of eq. (7).
    iterations : sequence of int
        The iterated QPs.
    full, do_mpc_too : bool
        Include the exact NMPC / do-mpc.
    progress : bool
        A progress bar per controller's run.

    Returns
    -------
    nmpc_teach.studies.linear_comparison.Comparison
    """
    model = flexible_joint_robot(0.01)
    settings = robot_settings(Hp=Hp, Hu=Hu, Q=Q, R=R)
    x0, u0 = robot_equilibrium(theta0)
    ref = float(theta0) + robot_reference(steps, 0.01, amplitude=amplitude, extra=Hp + 1)
    return compare_controllers(model, controllers(model, settings, iterations, full, do_mpc_too),
                               ref, steps, x0, u0, progress=progress)


def example2_comparison(steps, plant="printed", correct=False, case="input", start=None, Hp=3,
                        iterations=(2, 3, 5), full=True, do_mpc_too=True, progress=False):
    """Example 2: every controller on the nominal or the printed plant, with or without
    Section IV's correction.

    Parameters
    ----------
    steps : int
        Length of each run.
    plant : {"nominal", "printed"}
        The model (15) itself, or the paper's "actual plant"
        (:func:`~nmpc_teach.examples.ge_li_lee_plant`).
    correct : bool
        Section IV's correction (``Hh = 1``) from step ``start``.
    case : {"unconstrained", "output", "input"}
        Fig. 4, 5a or 5b's bounds (:func:`~nmpc_teach.examples.ge_li_lee_settings`).
    start : int, optional
        The correction's first step and the first step of the error window (default
        ``steps // 3``).
    Hp : int
        Prediction horizon (the paper: 3).
    iterations : sequence of int
        The iterated QPs.
    full, do_mpc_too : bool
        Include the exact NMPC / do-mpc.
    progress : bool
        A progress bar per controller's run.

    Returns
    -------
    nmpc_teach.studies.linear_comparison.Comparison

    Raises
    ------
    ValueError
        For an unknown ``plant``, or ``start`` outside ``0 … steps−1``.
    """
    if plant not in ("nominal", "printed"):
        raise ValueError(f"plant must be 'nominal' or 'printed', got {plant!r}")
    steps = as_int(steps, "steps", minimum=2)
    start = steps // 3 if start is None else as_int(start, "start", minimum=0, maximum=steps - 1)
    model = ge_li_lee_model()
    settings = ge_li_lee_settings(case).replace(Hp=Hp)
    actual = model if plant == "nominal" else ge_li_lee_plant()
    corr = PastInformationCorrection(model, Hh=1, start=start) if correct else None
    return compare_controllers(actual, controllers(model, settings, iterations, full, do_mpc_too),
                               ge_li_lee_reference, steps, GE_LI_LEE_X0,
                               y_min=settings.y_min, y_max=settings.y_max,
                               u_min=settings.u_min, u_max=settings.u_max, start=start,
                               correction=corr, progress=progress)


def table(comparisons):
    """Notebook 08's table: one row per example and controller, time relative to the QP.

    Parameters
    ----------
    comparisons : dict of str to Comparison
        Example name -> a comparison that includes :data:`PAPER`.

    Returns
    -------
    pandas.DataFrame
        Columns ``example``, ``controller``, RMS and largest ``|y − r|`` (after the
        comparison's start), largest output- and input-bound violations, failed steps,
        time per step in ms and that time over the paper's QP's.
    """
    rows = []
    for example, cmp in comparisons.items():
        base = cmp.row(PAPER).ms_per_step
        for r in cmp.rows:
            rows.append({"example": example, "controller": r.name,
                         "RMS error |y − r|": r.rms_error, "max error |y − r|": r.max_error,
                         "largest y-bound violation": r.y_violation,
                         "largest u-bound violation": r.u_violation,
                         "failed steps": r.steps_not_ok, "time per step [ms]": r.ms_per_step,
                         "time / paper's QP [×]": r.ms_per_step / base})
    return pd.DataFrame(rows)


def speed_table(comparisons):
    """How many times faster the paper's QP is than each other controller, per example.

    Parameters
    ----------
    comparisons : dict of str to Comparison
        As :func:`table`.

    Returns
    -------
    pandas.DataFrame
        Indexed by controller, one column per example.
    """
    return pd.DataFrame({example: {r.name: r.ms_per_step / cmp.row(PAPER).ms_per_step
                                   for r in cmp.rows if r.name != PAPER}
                         for example, cmp in comparisons.items()})


_STYLES = {PAPER: (plots.COLORS[0], "-"), FULL: ("black", "--"), DO_MPC: (plots.COLORS[1], ":")}
_OTHER_COLOURS = (plots.COLORS[3], plots.COLORS[4], plots.COLORS[5], plots.COLORS[2])


def line_style(name, index=0):
    """The colour and line style of a controller in this study's figures and dashboard.

    The paper's QP is blue solid, the exact NMPC black dashed, do-mpc vermillion dotted;
    every other controller (the iterated QPs) is dash-dotted, the first reddish purple, the
    next orange, sky blue and green.

    Parameters
    ----------
    name : str
        The controller's name (:data:`PAPER`, :data:`FULL`, :data:`DO_MPC`, :func:`iterated`).
    index : int
        Its place among the other controllers of the figure (0 for the first).

    Returns
    -------
    tuple of (str, str)
        Colour and matplotlib line style.
    """
    return _STYLES.get(name, (_OTHER_COLOURS[index % len(_OTHER_COLOURS)], "-."))


@plots.styled
def comparison_figure(runs, title, y_bounds=None, u_bounds=None, names=None,
                      figsize=(plots.WIDTH, 5.5), unit="", u_unit="", relative_to=None,
                      switch=None):
    """Output (top) and input (bottom) of each controller of one comparison.

    With ``relative_to`` (a controller's name) the figure has three panels: that
    controller's output and the reference (top), and every other controller's output
    and input *minus* that controller's (middle, bottom), so curves that coincide at the
    scale of the signals are told apart.

    Parameters
    ----------
    runs : dict of str to SimulationResult
        The ``runs`` of a comparison.
    title : str
        The figure's title.
    y_bounds, u_bounds : tuple of float, optional
        Output and input bounds to draw.
    names : sequence of str, optional
        The controllers to draw (default: all).
    figsize : tuple of float
        Width and height in inches.
    unit : str
        The unit of ``y`` for the axis label (e.g. ``"rad"``).
    u_unit : str
        The unit of ``u`` for the axis label (e.g. ``"N·m"``).
    relative_to : str, optional
        Draw the other controllers' differences from this one's run.
    switch : int, optional
        The step at which Section IV's correction is switched on: drawn as a green dash-dotted
        line in every panel.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    KeyError
        If a name (or ``relative_to``) is not among the runs.
    """
    names = list(runs) if names is None else list(names)
    missing = [n for n in names + ([relative_to] if relative_to is not None else [])
               if n not in runs]
    if missing:
        raise KeyError(f"no runs for {missing}; the comparison has {list(runs)}")
    if relative_to is not None:
        return _difference_figure(runs, title, names, relative_to, figsize, unit, u_unit, switch)
    fig, (top, bottom) = new_figure(figsize, nrows=2, sharex=True)
    top.plot(runs[names[0]].r, label="reference r", **plots.REFERENCE)
    others = [n for n in names if n not in _STYLES]
    for name in names:
        res = runs[name]
        colour, ls = line_style(name, others.index(name) if name in others else 0)
        top.plot(res.y, color=colour, ls=ls, lw=1.2, label=name)
        bottom.step(np.arange(res.u.size), res.u, color=colour, ls=ls, lw=1.2, where="post")
    for ax, bounds, what in ((top, y_bounds, "output bound"), (bottom, u_bounds, "input bound")):
        for j, b in enumerate(bounds or ()):
            ax.axhline(b, label=what if j == 0 else None, **plots.BOUND)
    _draw_switch((top, bottom), switch)
    suffix = f" [{unit}]" if unit else ""
    top.set_ylabel(f"output $y${suffix}")
    bottom.set_ylabel("input $u$" + (f" [{u_unit}]" if u_unit else ""))
    bottom.set_xlabel("step $k$")
    plots.integer_ticks(bottom)
    top.set_title(title)
    handles, labels = [], []
    for ax in (top, bottom):
        h, lab = ax.get_legend_handles_labels()
        handles += h
        labels += lab
    fig.legend(handles, labels, loc="outside right upper")
    return fig


def _draw_switch(axes, switch):
    """The correction's switch-on step as a vertical line in every panel (labelled once)."""
    if switch is not None:
        for ax in axes:
            ax.axvline(switch, label=f"correction on (k = {switch})" if ax is axes[0] else None,
                       **plots.SWITCH)


def _difference_figure(runs, title, names, ref, figsize, unit, u_unit, switch=None):
    """The three-panel variant of :func:`comparison_figure` (differences from ``ref``)."""
    fig, (top, mid, bottom) = new_figure((figsize[0], figsize[1] * 1.3), nrows=3, sharex=True)
    base = runs[ref]
    top.plot(base.r, label="reference r", **plots.REFERENCE)
    others = [n for n in names if n not in _STYLES]
    colour, ls = line_style(ref, others.index(ref) if ref in others else 0)
    top.plot(base.y, color=colour, ls=ls, lw=1.2, label=ref)
    for name in (n for n in names if n != ref):
        res = runs[name]
        colour, ls = line_style(name, others.index(name) if name in others else 0)
        n = min(res.y.size, base.y.size)
        mid.plot(res.y[:n] - base.y[:n], color=colour, ls=ls, lw=1.2, label=f"{name} − {ref}")
        bottom.step(np.arange(n), res.u[:n] - base.u[:n], color=colour, ls=ls, lw=1.2, where="post")
    _draw_switch((top, mid, bottom), switch)
    mid.axhline(0.0, color="0.5", lw=0.6)
    bottom.axhline(0.0, color="0.5", lw=0.6)
    y_suffix = f" [{unit}]" if unit else ""
    u_suffix = f" [{u_unit}]" if u_unit else ""
    top.set_ylabel(f"output $y${y_suffix}")
    mid.set_ylabel(f"$y$ minus the\n{ref}'s{y_suffix}")
    bottom.set_ylabel(f"$u$ minus the\n{ref}'s{u_suffix}")
    bottom.set_xlabel("step $k$")
    plots.integer_ticks(bottom)
    top.set_title(title)
    handles, labels = [], []
    for ax in (top, mid):
        h, lab = ax.get_legend_handles_labels()
        handles += h
        labels += lab
    fig.legend(handles, labels, loc="outside right upper")
    return fig


def window_comparison(steps=60, Hp=3, amplitude=1.0, iterations=3, case="input", correct=False,
                      start=20, do_mpc_too=False):
    """The dashboard's short window of Example 2 on the printed plant: the paper's QP, the
    iterated QP with ``iterations`` QPs, the exact NMPC (and do-mpc), reference
    ``amplitude · y_d(k)``.

    Parameters
    ----------
    steps : int
        Window length.
    Hp : int
        Prediction horizon (``Hu = min(2, Hp)``).
    amplitude : float
        The reference is ``amplitude · y_d(k)``.
    iterations : int
        QPs per step of the iterated QP.
    case : {"unconstrained", "output", "input"}
        The bounds of Fig. 4, 5a or 5b.
    correct : bool
        Section IV's correction from ``start``.
    start : int
        The correction's first step and the first step of the error window.
    do_mpc_too : bool
        Include do-mpc.

    Returns
    -------
    nmpc_teach.studies.linear_comparison.Comparison
    """
    amplitude = as_real(amplitude, "amplitude")
    Hp = as_int(Hp, "Hp", minimum=1)
    model = ge_li_lee_model()
    settings = ge_li_lee_settings(case).replace(Hp=Hp, Hu=min(2, Hp))
    ctrls = controllers(model, settings, (as_int(iterations, "iterations", minimum=1),), True,
                        do_mpc_too)
    corr = PastInformationCorrection(model, Hh=1, start=start) if correct else None
    return compare_controllers(ge_li_lee_plant(), ctrls,
                               lambda k: amplitude * ge_li_lee_reference(k),
                               steps, GE_LI_LEE_X0, y_min=settings.y_min, y_max=settings.y_max,
                               u_min=settings.u_min, u_max=settings.u_max, start=start,
                               correction=corr)


def verdict_table(comparisons, rel=0.05):
    """Where the paper's one QP is as good as the exact NMPC, and what it buys in time.

    Parameters
    ----------
    comparisons : dict of str to Comparison
        Example name -> a comparison with :data:`PAPER` and :data:`FULL`.
    rel : float
        "As good" means an RMS error within ``rel`` (relative) of the exact NMPC's and no
        larger bound violation (beyond 1e-6).

    Returns
    -------
    pandas.DataFrame
        Indexed by example: both RMS errors, their ratio, both largest violations, the
        verdict, and how many times faster the paper's QP is.
    """
    rel = as_real(rel, "rel", minimum=0.0)
    rows = {}
    for example, cmp in comparisons.items():
        qp, ex = cmp.row(PAPER), cmp.row(FULL)
        viol = [np.nan_to_num(v, nan=0.0) for v in (qp.y_violation, ex.y_violation)]
        good = qp.rms_error <= (1 + rel) * ex.rms_error and viol[0] <= viol[1] + 1e-6
        rows[example] = {"RMS error, paper's QP": qp.rms_error,
                         "RMS error, exact NMPC": ex.rms_error,
                         "RMS ratio QP / exact": qp.rms_error / ex.rms_error,
                         "y-bound violation, paper's QP": viol[0],
                         "y-bound violation, exact NMPC": viol[1],
                         f"as good as the exact NMPC (RMS within {rel:.0%}, "
                         f"no larger violation)": bool(good),
                         "paper's QP faster by [×]": ex.ms_per_step / qp.ms_per_step}
    return pd.DataFrame.from_dict(rows, orient="index")


@dataclass(frozen=True)
class IterationStudy:
    """The iterated QP's first move against the exact NMPC's at one state.

    Attributes
    ----------
    iterations : ndarray of int
        ``1 … n_max`` QPs per step.
    paper, linearized : ndarray
        ``|Δu_n − Δu_exact|`` of the iterated QP with ``method="paper"`` / ``"linearized"``.
    exact_du : float
        The exact NMPC's first move.
    """

    iterations: np.ndarray
    paper: np.ndarray
    linearized: np.ndarray
    exact_du: float


def iteration_study(model, settings, x, u_prev, reference, n_max=8):
    """How the iterated QP's first move approaches the exact NMPC's, for both predictors.

    Parameters
    ----------
    model : Model
        The prediction model.
    settings : MPCSettings
        The problem (``method`` is set per row).
    x : array_like (m,)
        The state ``x(k)``.
    u_prev : float
        ``u(k−1)``.
    reference : array_like (Hp,)
        ``r(k+1) … r(k+Hp)``.
    n_max : int
        The largest number of QPs per step.

    Returns
    -------
    IterationStudy
    """
    n_max = as_int(n_max, "n_max", minimum=1)
    exact = FullNMPC(model, settings).step(x, u_prev, reference)
    if not exact.ok:
        raise ValueError(f"the exact NMPC is not solved at this state ({exact.status}); "
                         f"choose another")
    ns = np.arange(1, n_max + 1)
    errs = {}
    for method, iteration in (("paper", "paper"), ("linearized", "gauss-newton")):
        s = settings.replace(method=method)
        errs[method] = np.array([abs(NMPC(model, s, iterations=int(n), iteration=iteration,
                                          iteration_tol=0.0)
                                     .step(x, u_prev, reference).du - exact.du) for n in ns])
    return IterationStudy(ns, errs["paper"], errs["linearized"], exact.du)


def iteration_table(study):
    """:class:`IterationStudy` as a table, one row per number of QPs.

    Parameters
    ----------
    study : IterationStudy
        The measurement.

    Returns
    -------
    pandas.DataFrame
    """
    return pd.DataFrame({"QPs per step": study.iterations,
                         "|Δu − Δu of the exact NMPC|, paper's coefficients": study.paper,
                         "|Δu − Δu of the exact NMPC|, linearized (Gauss–Newton)": study.linearized}
                        ).set_index("QPs per step")


@plots.styled
def iteration_figure(study, floor=1e-16, figsize=(plots.WIDTH, 3.6)):
    """The distance of the iterated QP's first move from the exact NMPC's, log scale.

    Parameters
    ----------
    study : IterationStudy
        The measurement.
    floor : float
        Values below it (round-off) are drawn at it.
    figsize : tuple of float
        Width and height in inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax,) = new_figure(figsize, nrows=1)
    for name, vals, style in (("paper's coefficients", study.paper, "o-"),
                              ("linearized (Gauss–Newton SQP)", study.linearized, "s--")):
        ax.semilogy(study.iterations, np.maximum(vals, floor), style, label=name)
    ax.set_xlabel("QPs per step $n$")
    ax.set_ylabel(r"$|\Delta u_n - \Delta u_{\mathrm{exact}}|$")
    plots.integer_ticks(ax)
    fig.legend(loc="outside upper center", ncols=2)
    return fig


def formulation_table(model, settings, n=6, seed=0):
    """What do-mpc's formulation expresses of the paper's problem, measured on ``model``.

    At ``n`` random states (``|x_i| ≤ 1``, ``|u(k−1)| ≤ 0.1``, ``|r| ≤ 1``) it compares
    do-mpc's first move with the exact NMPC's for the same problem without a control
    horizon (``Hu = Hp``) and with the paper's ``Hu``; then it asks both to start from an
    output above ``y_max`` that the next output can leave, and whether do-mpc takes a bound
    on ``Δu``.

    Parameters
    ----------
    model : Model
        The prediction model (SISO, ``y = C x``).
    settings : MPCSettings
        The paper's problem, with input bounds only (``Hu < Hp``).
    n : int
        Random states.
    seed : int
        Their seed.

    Returns
    -------
    pandas.DataFrame
        One row per question: ``measured`` and what it means.
    """
    n = as_int(n, "n", minimum=1)
    rng = np.random.default_rng(seed)
    dompc = DoMPC(model, settings)
    free, paper = FullNMPC(model, settings.replace(Hu=settings.Hp)), FullNMPC(model, settings)
    d_free = d_paper = 0.0
    for _ in range(n):
        x = rng.uniform(-1.0, 1.0, model.m)
        u_prev, ref = float(rng.uniform(-0.1, 0.1)), rng.uniform(-1.0, 1.0, settings.Hp)
        free.reset()
        paper.reset()
        a, b, c = dompc.step(x, u_prev, ref), free.step(x, u_prev, ref), paper.step(x, u_prev, ref)
        d_free = max(d_free, abs(a.du - b.du))
        d_paper = max(d_paper, abs(a.du - c.du))
    y_max = 0.5
    bounded = settings.replace(y_min=None, y_max=y_max, u_min=None, u_max=None)
    x_out = np.zeros(model.m)
    x_out[np.flatnonzero(model.C)[0]] = (y_max + 0.3) / model.C[np.flatnonzero(model.C)[0]]
    do_ok = DoMPC(model, bounded).step(x_out, 0.0, np.zeros(settings.Hp)).ok
    ex_ok = FullNMPC(model, bounded).step(x_out, 0.0, np.zeros(settings.Hp)).ok
    try:
        DoMPC(model, settings.replace(du_min=-0.1, du_max=0.1))
        du_taken = True
    except ValueError:
        du_taken = False
    return pd.DataFrame([
        {"question": "max |Δu of do-mpc − Δu of the exact NMPC| with Hu = Hp (no control horizon)",
         "measured": d_free, "meaning": "the same problem: do-mpc frees every input"},
        {"question": ("max |Δu of do-mpc − Δu of the exact NMPC| "
                      f"with the paper's Hu = {settings.Hu}"),
         "measured": d_paper, "meaning": "the control horizon changes the move"},
        {"question": f"y(k) = {y_max + 0.3:g} above the bound y ≤ {y_max:g}: do-mpc solved?",
         "measured": do_ok, "meaning": "set_nl_cons also binds the current state x(k)"},
        {"question": f"y(k) = {y_max + 0.3:g} above the bound y ≤ {y_max:g}: exact NMPC solved?",
         "measured": ex_ok, "meaning": "(9) binds y(k+1) … y(k+Hp) only"},
        {"question": "a bound on Δu expressible in do-mpc's MPC?", "measured": du_taken,
         "meaning": "bounds act on x and u, not on u(k) − u(k−1)"},
    ]).set_index("question")
