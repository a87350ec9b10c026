"""Notebook 07's study: python-control's linear MPC against the paper's NMPC.

* On a linear plant both solve the same QP (7)-(11): :func:`move_agreement` measures how
  close python-control's SLSQP gets to our exact QP (:func:`agreement_table`).
* On the nonlinear examples the difference is the linearisation's:
  :func:`example1_comparison` and :func:`example2_comparison` run our NMPC and the linear
  MPC at the origin and at an operating point (:func:`comparison_table`,
  :func:`summary_table`, :func:`comparison_figure`).
* :func:`run_window` is the dashboard's short run of Example 2 (python-control's ``k = 0``
  rough edge is :func:`nmpc_teach.controllers.naive_output_constraint_solve`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._checks import as_int, as_real
from ..controllers import NMPC, check_controller
from ..examples import (GE_LI_LEE_X0, flexible_joint_robot, ge_li_lee_model, ge_li_lee_reference,
                        ge_li_lee_settings, robot_equilibrium, robot_reference, robot_settings)
from .. import controllers as ctl        # python-control loads with the first LinearMPC
from ..settings import MPCSettings
from ..simulation import SimulationResult, simulate
from . import plots
from .plots import new_figure

__all__ = ["MoveAgreement", "move_agreement", "agreement_table",
           "Timed", "ControllerRow", "Comparison", "compare_controllers", "example1_comparison",
           "example2_comparison", "comparison_table", "summary_table", "draw_comparison",
           "comparison_figure", "WINDOW", "WindowRun", "run_window"]

#: Steps of the dashboard's window (:func:`run_window`).
WINDOW = 25


# -- agreement on a linear plant ------------------------------------------------------------
@dataclass(frozen=True)
class MoveAgreement:
    """How close python-control's moves come to our QP's (:func:`move_agreement`).

    Attributes
    ----------
    worst : float
        ``max |ΔU_pc − ΔU_ours| / max(1, |ΔU_ours|)`` over the points both solved (``inf``
        when one solved a point the other did not).
    ms_pc, ms_ours : float
        Mean wall time of one ``step`` of each, in ms, measured in the same loop.
    solved : int
        Points solved by both.
    points : int
        Points tried.
    """

    worst: float
    ms_pc: float
    ms_ours: float
    solved: int
    points: int


def move_agreement(model, settings, ftol=1e-10, n=8, seed=0, scale=0.5):
    """Worst ``|ΔU_python-control − ΔU_ours|`` over ``n`` random points, and the time per solve.

    Both controllers see the same states ``x ~ N(0, scale²)``, inputs ``u(k−1)`` and
    references; points where either reports a failure count only if the other disagrees
    (then the result is ``inf``). Each python-control solve starts cold (``ΔU = 0``).

    Parameters
    ----------
    model : Model
        A model (linear for an agreement test of the two QPs).
    settings : MPCSettings
        The settings of both controllers (see :class:`~nmpc_teach.controllers.linear_mpc.LinearMPC`
        for the restrictions).
    ftol : float
        SLSQP's ``ftol``.
    n : int
        The number of random points.
    seed : int
        Seed of the random points.
    scale : float
        Standard deviation of the random states and inputs.

    Returns
    -------
    MoveAgreement

    Raises
    ------
    ValueError
        If ``n`` is not an integer ≥ 1 or ``scale`` not a finite number ≥ 0 (and as
        :class:`~nmpc_teach.controllers.linear_mpc.LinearMPC` for ``model``, ``settings``
        and ``ftol``).
    """
    n = as_int(n, "n", minimum=1)
    scale = as_real(scale, "scale", minimum=0.0)
    ours = NMPC(model, settings)
    pc = ctl.LinearMPC(model, settings, ftol=ftol, warm_start=False)
    rng = np.random.default_rng(seed)
    worst, t_pc, t_ours, solved = 0.0, 0.0, 0.0, 0
    for _ in range(n):
        x = rng.normal(size=model.m) * scale
        up = float(rng.normal() * scale)
        r = rng.normal(size=settings.Hp)
        t0 = time.perf_counter()
        a = ours.step(x, up, r)
        t1 = time.perf_counter()
        b = pc.step(x, up, r)
        t2 = time.perf_counter()
        t_ours, t_pc = t_ours + t1 - t0, t_pc + t2 - t1
        if a.ok != b.ok:
            worst = float("inf")
        elif a.ok:
            solved += 1
            worst = max(worst, float(np.max(np.abs(a.dU - b.dU)) / max(1.0, np.max(np.abs(a.dU)))))
    return MoveAgreement(worst, 1e3 * t_pc / n, 1e3 * t_ours / n, solved, n)


def agreement_table(agreements):
    """The agreement of the two QPs as a table, one row per case and ``ftol``.

    Parameters
    ----------
    agreements : dict of (str, float) to MoveAgreement
        ``(case, ftol)`` -> the result of :func:`move_agreement`.

    Returns
    -------
    pandas.DataFrame
        Columns ``case``, ``SLSQP ftol``, the worst relative move difference, the points
        solved by both, and each controller's time per step in ms.
    """
    return pd.DataFrame([{
        "case": case,
        "SLSQP ftol": ftol,
        "worst |ΔU of python-control − ours| / max(1, |ΔU|)": a.worst,
        "solved by both (of points)": f"{a.solved}/{a.points}",
        "python-control time per step [ms]": a.ms_pc,
        "our QP time per step [ms]": a.ms_ours,
    } for (case, ftol), a in agreements.items()])


# -- closed loops -----------------------------------------------------------------------------
class Timed:
    """Wrap a controller and time its ``step`` calls (the loop's plant and bookkeeping excluded).

    Parameters
    ----------
    controller : NMPC or LinearMPC
        Any controller (:class:`nmpc_teach.controllers.base.Controller`) with a ``model``.

    Attributes
    ----------
    times : list of float
        Wall time of each ``step`` call, in seconds.

    Raises
    ------
    ValueError
        If ``controller`` does not follow the controller contract.
    """

    def __init__(self, controller):
        self.controller = check_controller(controller)
        self.times = []

    @property
    def Hp(self):
        """The wrapped controller's prediction horizon."""
        return self.controller.Hp

    @property
    def model(self):
        """The wrapped controller's prediction model."""
        return self.controller.model

    def reset(self):
        """Forget the times, and reset the wrapped controller."""
        self.times = []
        self.controller.reset()

    def step(self, x, u_prev, reference, model=None):
        """The wrapped controller's ``step``, timed.

        Parameters
        ----------
        x : array_like (m,)
            The state (or estimate) ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        reference : float or array_like (Hp,)
            ``r(k+1) ... r(k+Hp)``.
        model : Model, optional
            A corrected model (Section IV), passed on.

        Returns
        -------
        StepResult
            What the wrapped controller returned.
        """
        t0 = time.perf_counter()
        out = self.controller.step(x, u_prev, reference, model=model)
        self.times.append(time.perf_counter() - t0)
        return out

    @property
    def ms_per_step(self):
        """Mean wall time of one ``step`` call, in ms (NaN before the first call)."""
        return 1e3 * float(np.mean(self.times)) if self.times else float("nan")


@dataclass(frozen=True)
class ControllerRow:
    """One controller's numbers in :func:`compare_controllers`.

    Attributes
    ----------
    name : str
        The controller's name.
    rms_error, max_error : float
        RMS and largest ``|y − r|`` over the window ``start ...``.
    y_violation, u_violation : float
        Largest violation of the output / input bounds over the whole run (NaN without
        bounds; below :data:`ROUND_OFF` it is the round-off of ``u(k−1) + Δu`` and is
        reported as 0).
    steps_not_ok : int
        Steps at which the controller failed and held its input.
    ms_per_step : float
        Mean wall time of the controller's ``step``, in ms, measured in this run.
    """

    name: str
    rms_error: float
    max_error: float
    y_violation: float
    u_violation: float
    steps_not_ok: int
    ms_per_step: float


@dataclass(frozen=True)
class Comparison:
    """Several controllers run on one plant (:func:`compare_controllers`).

    Attributes
    ----------
    rows : list of ControllerRow
        One per controller, in the order given.
    runs : dict of str to SimulationResult
        Each controller's closed loop.
    """

    rows: list
    runs: dict

    def row(self, name):
        """The row of the controller ``name``.

        Parameters
        ----------
        name : str
            A controller's name.

        Returns
        -------
        ControllerRow

        Raises
        ------
        KeyError
            If no controller has that name.
        """
        for r in self.rows:
            if r.name == name:
                return r
        raise KeyError(f"no controller {name!r}; the comparison has {[r.name for r in self.rows]}")


ROUND_OFF = 1e-12
"""Bound violations below this are floating-point round-off, reported as 0."""


def _violation(res, lo, hi, signal):
    if lo is None and hi is None:
        return float("nan")
    v = res.violation(lo, hi, signal)
    return 0.0 if v < ROUND_OFF else v


def compare_controllers(plant, controllers, reference, steps, x0, u0=0.0, y_min=None, y_max=None,
                        u_min=None, u_max=None, start=0, correction=None, progress=False):
    """Run each controller on the same plant and measure the numbers of notebook 07.

    Parameters
    ----------
    plant : Model or callable
        The plant, ``plant(x, u, k)`` or a model (see :func:`nmpc_teach.simulate`).
    controllers : dict of str to controller
        Name -> a controller (:class:`nmpc_teach.controllers.base.Controller`: ``NMPC``,
        ``LinearMPC``).
    reference : callable or array_like
        ``r(k)`` (see :func:`nmpc_teach.simulate`).
    steps : int
        Length of each run.
    x0 : array_like
        Initial state.
    u0 : float
        Initial input ``u(−1)``.
    y_min, y_max, u_min, u_max : float or None
        The bounds whose violation is reported.
    start : int
        First step of the window over which errors are measured.
    correction : PastInformationCorrection, optional
        Section IV's correction, reset before each controller's run.
    progress : bool
        Show a progress bar per run.

    Returns
    -------
    Comparison
        A :class:`ControllerRow` and a ``SimulationResult`` per controller.

    Raises
    ------
    ValueError
        Before any run: if ``controllers`` is not a non-empty dict of controllers, or
        ``start`` is not an integer with ``0 ≤ start < steps``; and as
        :func:`nmpc_teach.simulate` for the rest.
    """
    if not isinstance(controllers, dict) or not controllers:
        raise ValueError("controllers must be a non-empty dict name -> controller, "
                         f"got {controllers!r}")
    for name, ctrl in controllers.items():
        check_controller(ctrl, f"controllers[{name!r}]")
    steps = as_int(steps, "steps", minimum=1)
    start = as_int(start, "start", minimum=0, maximum=steps - 1)
    rows, runs = [], {}
    for name, ctrl in controllers.items():
        timed = Timed(ctrl)
        timed.reset()
        if correction is not None:
            correction.reset()
        res = simulate(plant, timed, reference, steps, x0, u0, correction=correction,
                       progress=progress)
        runs[name] = res
        rows.append(ControllerRow(
            name=name,
            rms_error=res.rms_error(start),
            max_error=res.max_error(start),
            y_violation=_violation(res, y_min, y_max, "y"),
            u_violation=_violation(res, u_min, u_max, "u"),
            steps_not_ok=int(np.sum(~res.ok)),
            ms_per_step=timed.ms_per_step,
        ))
    return Comparison(rows, runs)


# -- the nonlinear examples -------------------------------------------------------------------
OURS, AT_ORIGIN, AT_OP = "NMPC (ours)", "linear @ origin", "linear @ op. point"


def _controllers(model, settings, x_op, u_op, ftol):
    return {
        OURS: NMPC(model, settings),
        AT_ORIGIN: ctl.LinearMPC(model, settings, ftol=ftol),
        AT_OP: ctl.LinearMPC(model, settings, x_op=x_op, u_op=u_op, ftol=ftol),
    }


def example1_comparison(steps, theta0=2.0, amplitude=4.0, Hp=20, Hu=2, Q=1000.0, R=100.0,
                        ftol=1e-10, progress=False):
    """Example 1 at large angles: NMPC against the linear MPC at the origin and at ``theta0``.

    The robot (14) (``ts = 0.01``) is the plant and the prediction model (full-state
    feedback), so the only difference between the controllers is the linearisation. It
    starts at rest at the link angle ``theta0`` (held by its gravity torque,
    :func:`~nmpc_teach.examples.robot_equilibrium`) and tracks ``theta0`` plus the paper's
    filtered square wave of ``amplitude`` (plateaus at ``theta0 ± amplitude/8``).

    ``Hp = 20`` replaces the paper's ``Hp = 3``: at ``Hp = 3`` the input reaches the link only
    through ``ts³ c5 c10`` and the unconstrained loop's spectral radius is 0.99997 (see
    :func:`~nmpc_teach.studies.example1.closed_loop_spectral_radius`), so nobody tracks
    anything in a short run. The weights are the paper's.

    Parameters
    ----------
    steps : int
        Length of each run (``ts = 0.01``: 100 steps a second).
    theta0 : float
        The link angle of the rest state and of the linear MPC's operating point, rad.
    amplitude : float
        The square wave's amplitude (plateaus at ``theta0 ± amplitude/8``).
    Hp, Hu : int
        Horizons.
    Q, R : float
        The weights of eq. (7) (scalars times the identity).
    ftol : float
        python-control's SLSQP tolerance.
    progress : bool
        Show a progress bar per run (tqdm's notebook bar in a notebook).

    Returns
    -------
    Comparison
        See :func:`compare_controllers`.
    """
    model = flexible_joint_robot(0.01)
    settings = robot_settings(Hp=Hp, Hu=Hu, Q=Q, R=R)
    x_op, u_op = robot_equilibrium(theta0)
    ref = float(theta0) + robot_reference(steps, 0.01, amplitude=amplitude, extra=Hp + 1)
    return compare_controllers(model, _controllers(model, settings, x_op, u_op, ftol), ref, steps,
                               x_op, u_op, progress=progress)


def example2_comparison(steps, case="output", y_op=0.5, amplitude=1.0, Hp=3, Hu=2, ftol=1e-10,
                        plant=None, progress=False, k0=0):
    """Example 2: NMPC against the linear MPC at the origin and at the equilibrium ``y = y_op``.

    The model (15) is the plant (unless ``plant`` is given) and the prediction model, with
    the paper's settings of ``case`` (:func:`~nmpc_teach.examples.ge_li_lee_settings`), the
    reference ``amplitude · y_d(k)`` and ``x(0) = (0.1, 0.1)``; or, with ``k0 > 0``, the
    window of the reference from step ``k0`` on, the plant starting at rest at the
    equilibrium whose output is the reference's value there (as :func:`run_window`).

    Parameters
    ----------
    steps : int
        Length of each run (step ``j`` of the run is step ``k0 + j`` of the reference).
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a or Fig. 5b's bounds.
    y_op : float
        The output of the equilibrium at which the second linear MPC is linearised.
    amplitude : float
        The reference is ``amplitude · y_d(k)``.
    Hp, Hu : int
        Horizons.
    ftol : float
        python-control's SLSQP tolerance.
    plant : callable, optional
        Another plant (e.g. :func:`~nmpc_teach.examples.ge_li_lee_plant`); default the
        model (15) itself.
    progress : bool
        Show a progress bar per run (tqdm's notebook bar in a notebook).
    k0 : int
        The reference's first step (0: the paper's run from ``x(0) = (0.1, 0.1)``).

    Returns
    -------
    Comparison
        See :func:`compare_controllers`.

    Raises
    ------
    ValueError
        If ``amplitude`` or ``y_op`` is not a finite number, ``case`` is unknown, the
        horizons or ``ftol`` are bad (see :class:`~nmpc_teach.controllers.linear_mpc.LinearMPC`),
        ``plant`` is not callable, or ``k0`` is not an integer ≥ 0.
    """
    model = ge_li_lee_model()
    settings = ge_li_lee_settings(case, Hp=Hp, Hu=Hu)
    x_op, u_op = ctl.linear_mpc.operating_point(model, y_op, x_guess=[0.0, y_op])
    amp = as_real(amplitude, "amplitude")
    k0 = as_int(k0, "k0", minimum=0)

    def reference(j):
        return amp * ge_li_lee_reference(k0 + j)

    x0, u0 = (GE_LI_LEE_X0, 0.0) if k0 == 0 else \
        ctl.linear_mpc.operating_point(model, reference(0), x_guess=[0.0, reference(0)])
    return compare_controllers(model if plant is None else plant,
                               _controllers(model, settings, x_op, u_op, ftol),
                               reference, steps, x0, u0,
                               y_min=settings.y_min, y_max=settings.y_max,
                               u_min=settings.u_min, u_max=settings.u_max, progress=progress)


# -- tables and the figure --------------------------------------------------------------------
def comparison_table(comparisons):
    """The comparison as a table, one row per example and controller.

    Parameters
    ----------
    comparisons : dict of str to Comparison
        Example name -> the result of :func:`compare_controllers` (or of an example's
        comparison).

    Returns
    -------
    pandas.DataFrame
        Columns ``example``, ``controller``, the RMS and largest ``|y − r|`` (in the unit of
        ``y``), the largest violations of the output and input bounds (NaN: the case has
        none), the failed steps and the time per step in ms.
    """
    return pd.DataFrame([{
        "example": example,
        "controller": r.name,
        "RMS error |y − r|": r.rms_error,
        "max error |y − r|": r.max_error,
        "largest y-bound violation": r.y_violation,
        "largest u-bound violation": r.u_violation,
        "failed steps (input held)": r.steps_not_ok,
        "time per step [ms]": r.ms_per_step,
    } for example, cmp in comparisons.items() for r in cmp.rows])


def summary_table(comparisons):
    """What the linearisation costs, one row per example of :func:`example1_comparison` /
    :func:`example2_comparison`.

    Parameters
    ----------
    comparisons : dict of str to Comparison
        Example name -> a comparison with the three controllers ``"NMPC (ours)"``,
        ``"linear @ origin"`` and ``"linear @ op. point"``.

    Returns
    -------
    pandas.DataFrame
        Indexed by example: the RMS error and the largest output-bound violation of each
        controller, and python-control's time per step (at the origin) over ours.

    Raises
    ------
    KeyError
        If a comparison lacks one of the three controllers.
    """
    rows = {}
    for example, cmp in comparisons.items():
        ours, r0, rop = (cmp.row(n) for n in (OURS, AT_ORIGIN, AT_OP))
        rows[example] = {
            "RMS error, ours": ours.rms_error,
            "RMS error, linear @ origin": r0.rms_error,
            "RMS error, linear @ op.": rop.rms_error,
            "y-bound violation, ours": ours.y_violation,
            "y-bound violation, linear @ origin": r0.y_violation,
            "y-bound violation, linear @ op.": rop.y_violation,
            "time per step, python-control / ours [×]": r0.ms_per_step / ours.ms_per_step,
        }
    return pd.DataFrame.from_dict(rows, orient="index")


_STYLES = {OURS: "C0-", AT_ORIGIN: "C1--", AT_OP: "C2-."}

#: Axis labels (output, input) of a panel whose title starts with the key; other panels are
#: Example 2's or a teaching system's (dimensionless).
PANEL_UNITS = {"Example 1": (r"link angle $\theta_l$ [rad]", "torque $u$ [N m]")}
_DIMENSIONLESS = ("output $y$", "input $u$")


def _panel_labels(panel):
    runs, title, bounds = panel[:3]
    if len(panel) > 3 and panel[3] is not None:
        return tuple(panel[3])
    for prefix, labels in PANEL_UNITS.items():
        if title.startswith(prefix):
            return labels
    return _DIMENSIONLESS


@plots.styled
def draw_comparison(axes, panels):
    """Notebook 07's figure: outputs (top row) and inputs (bottom row) of each controller.

    One legend, under the figure, names every controller, the reference and the
    bounds (with :func:`~nmpc_teach.studies.plots.new_figure`'s constrained layout the axes
    make room for it).

    Parameters
    ----------
    axes : ndarray of matplotlib Axes, shape (2, n)
        One column per panel.
    panels : list of (runs, title, bounds) or (runs, title, bounds, labels)
        ``runs`` maps a controller's name to its :class:`~nmpc_teach.SimulationResult`
        (the ``runs`` of :func:`example1_comparison` / :func:`example2_comparison`);
        ``bounds`` is ``None`` or the output bounds ``(y_min, y_max)`` to draw; ``labels``,
        optional, the (output, input) axis labels with units (default: from
        :data:`PANEL_UNITS` by the title, else dimensionless ``output y`` and ``input u``).
    """
    handles = {}
    for col, panel in enumerate(panels):
        runs, title, bounds = panel[:3]
        y_label, u_label = _panel_labels(panel)
        top, bottom = axes[0, col], axes[1, col]
        top.plot(next(iter(runs.values())).r, **plots.REFERENCE, label="reference $r$")
        for name, res in runs.items():
            style = _STYLES.get(name, "-")
            top.plot(res.y, style, label=name)
            bottom.step(np.arange(res.u.size), res.u, style, where="post", label=name)
        for b in bounds or ():
            top.axhline(b, **plots.BOUND, label="output bounds")
        top.set_title(title)
        top.set_ylabel(y_label)
        bottom.set_ylabel(u_label)
        for ax in (top, bottom):
            ax.set_xlabel("step $k$")
            plots.integer_ticks(ax, "x")
        for h, lab in zip(*top.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    axes[0, 0].figure.legend(handles.values(), handles.keys(), loc="outside lower center",
                             ncol=min(len(handles), 5))


@plots.styled
def comparison_figure(panels, figsize=(plots.WIDTH, 6)):
    """Notebook 07's figure on a new figure (see :func:`draw_comparison`).

    Parameters
    ----------
    panels : list of (runs, title, bounds) or (runs, title, bounds, labels)
        One column per panel, as :func:`draw_comparison`.
    figsize : tuple of float
        Width and height in inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(figsize, nrows=2, ncols=len(panels))
    draw_comparison(axes.reshape(2, len(panels)), panels)
    return fig


# -- the dashboard's window -------------------------------------------------------------------
@dataclass(frozen=True)
class WindowRun:
    """Both controllers over a short window of Example 2 (:func:`run_window`).

    Attributes
    ----------
    nmpc, linear : SimulationResult
        Our NMPC's and python-control's linear MPC's closed loops.
    ms_nmpc, ms_linear : float
        Mean wall time of one ``step`` of each, in ms, measured in the same run.
    settings : MPCSettings
        The settings of both (``Hu`` clipped to ``Hp``).
    k : ndarray of int
        The steps of the window, ``k0 ... k0+steps−1``.
    x_op : ndarray (2,)
        The linear MPC's operating state.
    u_op : float
        The linear MPC's operating input.
    """

    nmpc: SimulationResult
    linear: SimulationResult
    ms_nmpc: float
    ms_linear: float
    settings: MPCSettings
    k: np.ndarray
    x_op: np.ndarray
    u_op: float


def run_window(y_op=0.5, amplitude=1.0, k0=30, Hp=3, Hu=2, bounds=True, steps=WINDOW, ftol=1e-10):
    """Both controllers on Example 2's model over ``steps`` samples from step ``k0``.

    Parameters
    ----------
    y_op : float
        The output of the equilibrium at which the linear MPC is linearised.
    amplitude : float
        The reference is ``amplitude · y_d(k)`` of Example 2.
    k0 : int
        First step; the plant starts at the equilibrium with ``y = r(k0)``.
    Hp, Hu : int
        Horizons (``Hu`` is clipped to ``Hp``).
    bounds : bool
        Add Fig. 5a's output bounds ``−0.1 ≤ y ≤ 0.5``.
    steps : int
        Length of the window.
    ftol : float
        python-control's SLSQP tolerance.

    Returns
    -------
    WindowRun
    """
    model = ge_li_lee_model()
    Hu = min(int(Hu), int(Hp))
    settings = ge_li_lee_settings("output" if bounds else "unconstrained", Hp=int(Hp), Hu=Hu)
    k0, amp = int(k0), float(amplitude)

    def ref(j):
        return amp * ge_li_lee_reference(k0 + j)

    x0, u0 = ctl.linear_mpc.operating_point(model, ref(0), x_guess=[0.0, ref(0)])
    x_op, u_op = ctl.linear_mpc.operating_point(model, y_op, x_guess=[0.0, y_op])
    runs, ms = [], []
    for ctrl in (NMPC(model, settings),
                 ctl.LinearMPC(model, settings, x_op=x_op, u_op=u_op, ftol=ftol)):
        timed = Timed(ctrl)
        runs.append(simulate(model, timed, ref, steps, x0, u0))
        ms.append(timed.ms_per_step)
    return WindowRun(runs[0], runs[1], ms[0], ms[1], settings, k0 + np.arange(steps), x_op, u_op)
