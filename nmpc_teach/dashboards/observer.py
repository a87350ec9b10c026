"""Notebook 03's dashboard: the Newton observer (Section III, eq. 12-13).

Two systems: a small strict-feedback system (:func:`small_strict_feedback`, three
states, nonlinear where the first outputs do not pin the states down) and the robot of
Example 1. :func:`open_loop_run` records a run of either; :class:`ObserverDashboard`
feeds it to a :class:`~nmpc_teach.NewtonObserver` with the slider settings and draws the
estimation error over time and the residual per Newton iteration.
"""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np

from ..examples.robot import flexible_joint_robot, robot_equilibrium
from ..models import StrictFeedbackModel
from ..observer import NewtonObserver, run_observer
from . import Dashboard, int_slider, slider

__all__ = ["small_strict_feedback", "open_loop_run", "observer_study", "ObserverDashboard",
           "SYSTEMS"]

SYSTEMS = ("small", "robot")


def small_strict_feedback():
    """A three-state strict-feedback system of Section III's form, ``y = x1``.

    ``x1+ = 0.9 x1 + 0.15 sin x2 + (0.3 + 0.1 cos x1) x2``,
    ``x2+ = 0.8 x2 − 0.1 sin(x1) x3²/(1 + x3²) + (0.4 + 0.1 sin² x3) x3``,
    ``x3+ = 0.7 x3 + 0.1 tanh x1 + 0.5 u``.

    Returns
    -------
    StrictFeedbackModel
    """
    def f(x):
        return np.array([0.9 * x[0] + 0.15 * np.sin(x[1]),
                         0.8 * x[1] - 0.1 * np.sin(x[0]) * x[2] ** 2 / (1 + x[2] ** 2),
                         0.7 * x[2] + 0.1 * np.tanh(x[0])])

    def g(x):
        return np.array([0.3 + 0.1 * np.cos(x[0]), 0.4 + 0.1 * np.sin(x[2]) ** 2, 0.5])

    return StrictFeedbackModel(f, g, [1.0, 0.0, 0.0], name="small strict-feedback system")


def open_loop_run(system="small", steps=200, ts=0.01):
    """Record ``(model, states, outputs, inputs)`` of an open-loop run.

    ``"small"``: from ``[1, −0.5, 1]`` with ``u = 0.5 sin(0.07k) + 0.25 cos(0.023k)``;
    ``"robot"``: from the rest state at 1.2 rad, torque ``u_eq + 0.3 sin(2π 0.5 t)``.

    Parameters
    ----------
    system : {"small", "robot"}
        :func:`small_strict_feedback` or the robot (14) of Example 1.
    steps : int
        Length of the run.
    ts : float
        The robot's sampling period, s (unused for ``"small"``).

    Returns
    -------
    model : Model
        The system.
    states : ndarray, shape (steps, m)
        ``x(0) ... x(steps−1)``.
    outputs : ndarray, shape (steps,)
        ``y(k) = C x(k)``.
    inputs : ndarray, shape (steps,)
        ``u(k)``.
    """
    if system not in SYSTEMS:
        raise ValueError(f"system must be one of {SYSTEMS}, got {system!r}")
    k = np.arange(int(steps))
    if system == "small":
        model = small_strict_feedback()
        x = np.array([1.0, -0.5, 1.0])
        u = 0.5 * np.sin(0.07 * k) + 0.25 * np.cos(0.023 * k)
    else:
        model = flexible_joint_robot(ts)
        x, ue = robot_equilibrium(1.2)
        u = ue + 0.3 * np.sin(2 * np.pi * 0.5 * k * ts)
    xs = np.empty((len(k), model.m))
    for i in range(len(k)):
        xs[i] = x
        x = model.step(x, u[i])
    ys = xs @ model.C
    return model, xs, ys, u


def observer_study(system="small", iterations=2, N=None, noise=0.0, initial_guess=0.1,
                   warm_start=False, steps=200, seed=0, ts=0.01):
    """Run the Newton observer (12)-(13) on a recorded run; return arrays and numbers.

    Parameters
    ----------
    system : {"small", "robot"}
        The recorded system (:func:`open_loop_run`).
    iterations : int
        Newton iterations per update (eq. 13).
    N : int, optional
        The window length of eq. (12) (default: the observer's, ``m``).
    noise : float
        Standard deviation of Gaussian noise added to the outputs (0: none).
    initial_guess : float
        The observer's initial estimate (in every entry).
    warm_start : bool
        Start each update's Newton iteration from the previous estimate propagated.
    steps : int
        Length of the run.
    seed : int
        Seed of the noise.
    ts : float
        The robot's sampling period, s.

    Returns
    -------
    dict
        ``t`` (steps), ``error`` (steps x m, NaN in start-up), ``x`` (true states),
        ``observer`` (the :class:`~nmpc_teach.NewtonObserver`), ``max_error`` (per
        state, after start-up), ``residuals`` (of the last update, per iteration),
        ``condition`` (median over updates), ``statuses`` (the distinct statuses).
    """
    model, xs, ys, u = open_loop_run(system, steps, ts)
    rng = np.random.default_rng(seed)
    noisy = ys + (noise * rng.normal(size=ys.size) if noise > 0 else 0.0)
    obs = NewtonObserver(model, N=N, iterations=iterations, initial_guess=initial_guess,
                         warm_start=warm_start)
    est = run_observer(obs, noisy, u)
    err = est - xs
    good = slice(obs.N - 1, None)
    return {
        "t": np.arange(len(u)),
        "error": err,
        "x": xs,
        "observer": obs,
        "max_error": np.nanmax(np.abs(err[good]), axis=0),
        "residuals": np.array(obs.history[-1].residuals),
        "condition": float(np.median(obs.conditions)) if iterations > 0 else float("nan"),
        "statuses": sorted(set(obs.statuses)),
    }


class ObserverDashboard(Dashboard):
    """Sliders: system, Newton iterations, N, measurement noise (log10), initial guess,
    warm start. Left: ``|x̂_i − x_i|`` over time (log scale); right: the residual per
    Newton iteration at the last update.

    Parameters
    ----------
    steps : int
        Length of the recorded run (keep the callback short).
    """

    def __init__(self, steps=150):
        self.steps = int(steps)
        controls = {
            "system": widgets.Dropdown(options=list(SYSTEMS), value="small", description="system"),
            "iterations": int_slider(2, 0, 8, "Newton iterations"),
            "extra_N": int_slider(0, 0, 4, "N − m"),
            "log_noise": slider(-12.0, -12.0, -2.0, 1.0, "log10 noise std (−12: none)"),
            "initial_guess": slider(0.1, -2.0, 2.0, 0.1, "initial guess"),
            "warm_start": widgets.Checkbox(value=False, description="warm start"),
        }
        super().__init__(controls, nrows=1, ncols=2, figsize=(10, 3.6))

    def draw(self, system, iterations, extra_N, log_noise, initial_guess, warm_start):
        noise = 0.0 if log_noise <= -12 else 10.0 ** log_noise
        m = 3 if system == "small" else 4
        out = observer_study(system, int(iterations), m + int(extra_N), noise, initial_guess,
                             bool(warm_start), self.steps)
        ax, ax2 = self.axes
        err = np.abs(out["error"])
        floor = 1e-17
        for i in range(err.shape[1]):
            ax.semilogy(out["t"], np.maximum(err[:, i], floor), lw=1, label=f"|x̂{i + 1} − x{i + 1}|")
        ax.set_xlabel("step k")
        ax.set_title(f"estimation error, {system}")
        ax.legend(fontsize=7, loc="upper right")
        res = np.maximum(out["residuals"], floor)
        ax2.semilogy(np.arange(res.size), res, "o-")
        ax2.set_xlabel("Newton iteration")
        ax2.set_title("residual ‖Y_N − H(x̂)‖ at the last update")
        me = ", ".join(f"{v:.2e}" for v in out["max_error"])
        return (f"max |x̂ − x| per state after start-up: [{me}]; median cond(∂H/∂x) = "
                f"{out['condition']:.3g}; statuses: {', '.join(out['statuses'])}")
