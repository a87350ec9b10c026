"""Notebook 09, the aircraft: python-control's MPC example against the paper's formulation.

:func:`python_control_example` runs python-control's example exactly as it is written
(``create_mpc_iosystem``, ``feedback``, ``input_output_response``); :func:`paper_controller` is
the paper's formulation on the same plant; :func:`regulation_controller` is python-control's
problem written in the paper's terms, and :func:`agreement` compares its first move with
python-control's. The overview is in :mod:`nmpc_teach.studies.mimo`.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._checks import as_int
from ..controllers import NMPC
from ..examples import aircraft as ac
from ..models import LinearModel
from ..settings import MPCSettings
from . import plots
from .plots import new_figure

__all__ = ["PAPER", "PYTHON_CONTROL", "REGULATION", "AircraftRun", "python_control_problem",
           "python_control_example", "regulation_model", "regulation_controller",
           "regulation_reference", "paper_controller", "aircraft_loop", "agreement",
           "aircraft_table", "aircraft_figure"]

PAPER = "paper's QP"
"""The paper's one QP per step (:class:`~nmpc_teach.NMPC`) in the tables."""
PYTHON_CONTROL = "python-control example"
"""python-control's own ``create_mpc_iosystem`` loop of the aircraft example."""
REGULATION = "paper's blocks, python-control's problem"
""":func:`regulation_controller`: the example's problem written in the paper's terms."""

@dataclass
class AircraftRun:
    """One closed loop on the aircraft.

    Attributes
    ----------
    label : str
        Who chose the inputs.
    x : ndarray (N+1, 5)
        States ``x(0) … x(N)``.
    u : ndarray (N, 2)
        Inputs ``u(0) … u(N−1)``.
    seconds_per_step : float
        Wall-clock time of one controller step (mean).
    """

    label: str
    x: np.ndarray
    u: np.ndarray
    seconds_per_step: float

    @property
    def y(self):
        """Outputs ``C x`` (N+1, 4)."""
        return self.x @ ac.C.T


def _pc():
    import control as ct
    import control.optimal as obc
    return ct, obc


def python_control_problem(minimize_options=None):
    """The example's ``OptimalControlProblem`` (its cost, input range and six time points).

    Parameters
    ----------
    minimize_options : dict, optional
        Options for ``scipy.optimize.minimize`` (SLSQP); the example uses the defaults.

    Returns
    -------
    control.optimal.OptimalControlProblem
    """
    ct, obc = _pc()
    model = ct.ss(ac.A, ac.B, ac.C, 0, ac.DT)
    sys = ct.ss(ac.A, ac.B, np.eye(5), 0, ac.DT)
    x_d, u_d, _ = ac.targets()
    cost = obc.quadratic_cost(model, ac.state_weight(), np.diag(ac.R_U), x0=x_d, u0=u_d)
    constraints = [obc.input_range_constraint(sys, ac.U_MIN, ac.U_MAX)]
    kw = {} if minimize_options is None else {"minimize_options": dict(minimize_options)}
    return obc.OptimalControlProblem(model, np.arange(ac.HORIZON) * ac.DT, cost, constraints, **kw)


def python_control_example(n_steps=ac.N_SIM):
    """The example's closed loop, run as the example runs it.

    ``create_mpc_iosystem(model, np.arange(0, 6) * 0.2, cost, constraints)``, closed with
    ``feedback(sys, ctrl, 1)`` around the full-state plant and simulated by
    ``input_output_response`` from ``x = 0``. The inputs are read back from the states,
    ``u(k) = B⁺ (x(k+1) − A x(k))`` (``B`` has full column rank).

    Parameters
    ----------
    n_steps : int
        Samples (the example: 60).

    Returns
    -------
    AircraftRun
    """
    n_steps = as_int(n_steps, "n_steps", minimum=1)
    ct, obc = _pc()
    model = ct.ss(ac.A, ac.B, ac.C, 0, ac.DT)
    sys = ct.ss(ac.A, ac.B, np.eye(5), 0, ac.DT)
    x_d, u_d, _ = ac.targets()
    cost = obc.quadratic_cost(model, ac.state_weight(), np.diag(ac.R_U), x0=x_d, u0=u_d)
    constraints = [obc.input_range_constraint(sys, ac.U_MIN, ac.U_MAX)]
    ctrl = obc.create_mpc_iosystem(model, np.arange(0, ac.HORIZON) * ac.DT, cost, constraints)
    loop = ct.feedback(sys, ctrl, 1)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        resp = ct.input_output_response(loop, np.arange(0, n_steps + 1) * ac.DT, 0, 0)
    seconds = (time.perf_counter() - t0) / n_steps
    x = np.asarray(resp.outputs).T                            # the loop's outputs are sys's: x
    u = np.linalg.lstsq(ac.B, (x[1:] - x[:-1] @ ac.A.T).T, rcond=None)[0].T
    return AircraftRun(PYTHON_CONTROL, x, u, seconds)


def regulation_model():
    """The aircraft with the last input as a state: python-control's cost in the paper's terms.

    ``z = [x; u(k−1)]``, ``z(k+1) = [A x + B u; u]``, outputs ``[C x; u(k−1)]`` (six).

    Returns
    -------
    LinearModel
    """
    G = np.block([[ac.A, np.zeros((5, 2))], [np.zeros((2, 7))]])
    b = np.vstack([ac.B, np.eye(2)])
    C = np.block([[ac.C, np.zeros((4, 2))], [np.zeros((2, 5)), np.eye(2)]])
    return LinearModel(G, b, C, name="aircraft, u(k−1) as a state")


def regulation_controller(backend="daqp"):
    """The paper's QP (:class:`~nmpc_teach.NMPC`) given python-control's problem.

    On :func:`regulation_model`: ``Hp = Hu = HORIZON − 2 = 4``, the output weight
    ``diag(10, 10, 10, 10, 3, 2)`` at every step, no move weight, the input range of the
    example; the reference is ``[y_d; u_d]`` (:func:`regulation_reference`). Then
    ``Σ_{j=1..4} ‖y(k+j) − y_d‖²_10 + ‖u(k+j−1) − u_d‖²_R`` is python-control's
    ``Σ_{i=0..4} (x_i − x_d)ᵀQ(x_i − x_d) + (u_i − u_d)ᵀR(u_i − u_d)`` without its constant
    ``i = 0`` state term and its ``u_4`` term (zero at the optimum ``u_4 = u_d``), because
    ``Q = Cᵀ 10 C`` makes ``(x − x_d)ᵀQ(x − x_d) = 10 ‖C x − y_d‖²``.

    Parameters
    ----------
    backend : {"daqp", "cvxpy"}
        Who solves the QP.

    Returns
    -------
    NMPC
    """
    H = ac.HORIZON - 2
    s = MPCSettings(Hp=H, Hu=H, Q=np.r_[ac.Q_Y, ac.R_U], R=0.0, u_min=ac.U_MIN, u_max=ac.U_MAX,
                    nu=2, ny=6)
    return NMPC(regulation_model(), s, backend=backend)


def regulation_reference():
    """``[y_d; u_d]``, the reference of :func:`regulation_controller`.

    Returns
    -------
    ndarray (6,)
    """
    _, u_d, y_d = ac.targets()
    return np.r_[y_d, u_d]


def paper_controller(Hp=ac.HORIZON, Hu=ac.HORIZON, backend="daqp"):
    """The paper's formulation on the aircraft: track ``y_d`` with a cost on the moves.

    ``Σ_{j=1..Hp} ‖y(k+j) − y_d‖²_10 + Σ_i Δu(k+i)ᵀ diag(3, 2) Δu(k+i)``, the example's input
    range, ``Hp = Hu = 6`` (the example's horizon), on ``LinearModel(A, B, C)``.

    Parameters
    ----------
    Hp, Hu : int
        Horizons.
    backend : {"daqp", "cvxpy"}
        Who solves the QP.

    Returns
    -------
    NMPC
    """
    s = MPCSettings(Hp=Hp, Hu=Hu, Q=ac.Q_Y, R=ac.R_U, u_min=ac.U_MIN, u_max=ac.U_MAX, nu=2, ny=4)
    return NMPC(LinearModel(ac.A, ac.B, ac.C, name="aircraft"), s, backend=backend)


def aircraft_loop(controller, n_steps=ac.N_SIM, label=PAPER, regulation=False):
    """Close the loop on the aircraft from ``x = 0``, ``u(−1) = 0``, with one of our controllers.

    Parameters
    ----------
    controller : NMPC
        :func:`paper_controller` (reference ``y_d``) or :func:`regulation_controller`
        (``regulation=True``: the state ``[x; u(k−1)]``, reference ``[y_d; u_d]``).
    n_steps : int
        Samples.
    label : str
        The run's name.
    regulation : bool
        Whether ``controller`` is :func:`regulation_controller`.

    Returns
    -------
    AircraftRun
    """
    n_steps = as_int(n_steps, "n_steps", minimum=1)
    _, _, y_d = ac.targets()
    ref = regulation_reference() if regulation else y_d
    x, u = np.zeros(5), np.zeros(2)
    xs, us, spent = [x], [], 0.0
    for _ in range(n_steps):
        state = np.r_[x, u] if regulation else x
        t0 = time.perf_counter()
        res = controller.step(state, u, ref)
        spent += time.perf_counter() - t0
        if not res.ok:
            raise RuntimeError(f"{label}: the QP failed ({res.status})")
        u = np.asarray(res.u, dtype=float).reshape(2)
        x = ac.A @ x + ac.B @ u
        xs.append(x)
        us.append(u)
    return AircraftRun(label, np.array(xs), np.array(us), spent / n_steps)


def _entries(v, digits):
    """A short vector as ``"a, b, …"`` to ``digits`` significant digits (no ``-0``)."""
    return ", ".join(f"{float(e) + 0.0:.{digits}g}" for e in np.ravel(v))


def agreement(states=None, minimize_options=None):
    """First moves of python-control's problem: python-control's SLSQP against the paper's QP.

    Parameters
    ----------
    states : array_like (n, 5), optional
        Where to compare (default: ``x = 0`` and two states of the example's loop).
    minimize_options : dict, optional
        SLSQP options; default ``{"ftol": 1e-12, "maxiter": 1000}`` (SLSQP's default ``ftol``
        of 1e-6 leaves the moves about 1e-4 from the optimum).

    Returns
    -------
    pandas.DataFrame
        Per state (the index): python-control's ``u(k)``, ours, the largest difference and
        both costs.
    """
    if states is None:
        states = [np.zeros(5), [0.3, -0.2, 0.5, 0.1, -0.4], [-0.5, 0.1, -0.2, 0.3, 0.2]]
    opts = {"ftol": 1e-12, "maxiter": 1000} if minimize_options is None else minimize_options
    ocp = python_control_problem(opts)
    mpc = regulation_controller()
    ref = regulation_reference()
    pb = ac.stage_cost_problem()
    rows = []
    for x0 in np.atleast_2d(np.asarray(states, dtype=float)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = ocp.compute_trajectory(x0, print_summary=False)
        pc_u = np.asarray(r.inputs)[:, :ac.HORIZON - 1].T.reshape(-1)
        mpc.reset()
        res = mpc.step(np.r_[x0, np.zeros(2)], np.zeros(2), ref)
        ours = np.cumsum(np.asarray(res.dU, float).reshape(-1, 2), axis=0).reshape(-1)
        ours = np.r_[ours, ac.U_D]                      # u_4 = u_d: no cost on it at the optimum
        rows.append({"x(k)": _entries(x0, 2),
                     "python-control u(k)": _entries(pc_u[:2], 7),
                     "paper's QP u(k)": _entries(ours[:2], 7),
                     "max |Δ first move|": float(np.max(np.abs(pc_u[:2] - ours[:2]))),
                     "python-control cost": pb.cost(x0, pc_u),
                     "paper's QP cost": pb.cost(x0, ours)})
    return pd.DataFrame(rows).set_index("x(k)")


def aircraft_table(runs):
    """Final errors and time per step of aircraft runs.

    Parameters
    ----------
    runs : sequence of AircraftRun
        The runs to compare.

    Returns
    -------
    pandas.DataFrame
    """
    x_d, u_d, y_d = ac.targets()
    rows = []
    for r in runs:
        rows.append({"controller": r.label, "samples": len(r.u),
                     "|y − yd| at the end": float(np.max(np.abs(r.y[-1] - y_d))),
                     "|x − xd| at the end": float(np.max(np.abs(r.x[-1] - x_d))),
                     "|u − ud| at the end": float(np.max(np.abs(r.u[-1] - u_d))),
                     "max |u1|, |u2|": (f"{np.abs(r.u[:, 0]).max():.2f}, "
                                        f"{np.abs(r.u[:, 1]).max():.2f}"),
                     "ms per step": 1e3 * r.seconds_per_step})
    return pd.DataFrame(rows).set_index("controller")


@plots.styled
def aircraft_figure(runs):
    """Outputs and inputs of aircraft runs against ``y_d`` (one column per run kind).

    Parameters
    ----------
    runs : sequence of AircraftRun
        The runs (drawn solid, dashed, dotted in turn).

    Returns
    -------
    matplotlib.figure.Figure
    """
    _, u_d, y_d = ac.targets()
    fig, (ay, au) = new_figure((plots.WIDTH, 6.0), nrows=2)
    styles = ["-", "--", ":", "-."]
    for r, ls in zip(runs, styles):
        t = ac.DT * np.arange(len(r.x))
        for i in range(4):
            ay.plot(t, r.y[:, i], ls, color=f"C{i}", label=f"y{i + 1}, {r.label}")
        tu = ac.DT * np.arange(len(r.u))
        for i in range(2):
            au.step(tu, r.u[:, i], ls, where="post", color=f"C{i}", label=f"u{i + 1}, {r.label}")
    for i in range(4):
        ay.axhline(y_d[i], **plots.REFERENCE)
    ay.plot([], [], **plots.REFERENCE, label="targets $y_d$")
    for i in range(2):
        au.axhline(u_d[i], **plots.REFERENCE)
    au.plot([], [], **plots.REFERENCE, label="target $u_d$")
    ay.set(xlabel="time t (s)", ylabel="outputs y", title="Aircraft: outputs and inputs")
    au.set(xlabel="time t (s)", ylabel="inputs u")
    plots.legend_outside(ay, fontsize=7)
    plots.legend_outside(au, fontsize=7)
    return fig


