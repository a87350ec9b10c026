"""python-control's rough edge at ``k = 0``: an output constraint on ``y = C x``.

python-control evaluates trajectory constraints at the first time point too, so an output
constraint written on the current output makes the problem infeasible whenever the
measured output is already outside its bounds. :class:`~nmpc_teach.controllers.LinearMPC`
avoids it with its next-output velocity form; :func:`naive_output_constraint_solve` builds
the problem without that trick, to show the edge (notebook 07).
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from .._checks import as_scalar, as_state
from ..models import Model
from ..settings import MPCSettings
from .linear_mpc import FAILED_WARNING, linearize

__all__ = ["naive_output_constraint_solve", "MAXITER"]

MAXITER = 30
"""SLSQP's iteration limit here: a solvable problem of this size converges in a few
iterations; an infeasible one would otherwise run to scipy's 100 (seconds of finite
differences) before it reports the failure."""


def naive_output_constraint_solve(model: Model, settings: MPCSettings, x, u_prev=0.0,
                                  reference=0.0):
    """The rough edge, shown: an output constraint on ``y = C x`` with python-control.

    Builds the velocity form *without* our next-output trick (state ``[x; u(k−1)]``,
    output ``y = C x``), puts ``output_range_constraint`` on it, and solves once from ``x``.
    Because python-control evaluates trajectory constraints at the first time point too,
    a current output outside ``[y_min, y_max]`` makes the problem infeasible whatever the
    input.

    Parameters
    ----------
    model : Model
        Linearised at the origin.
    settings : MPCSettings
        ``Hp``, the first diagonal entries of ``Q`` and ``R`` (used at every step) and the
        output bounds.
    x : array_like (m,)
        The state from which the problem is solved once.
    u_prev : float
        ``u(k−1)``.
    reference : float or array_like
        The reference; its mean is held over the horizon.

    Returns
    -------
    bool
        ``res.success`` of python-control (the failure warning is caught; SLSQP stops after
        :data:`MAXITER` iterations).

    Raises
    ------
    ValueError
        If ``model`` is not a Model, ``settings`` not an MPCSettings, ``x`` not ``m``
        finite numbers, ``u_prev`` not one, or ``reference`` not finite.
    """
    if not isinstance(settings, MPCSettings):
        raise ValueError(f"settings must be an MPCSettings, got {type(settings).__name__}")
    lin = linearize(model)
    x = as_state(x, lin.m, "x")
    u_prev = as_scalar(u_prev, "u_prev")
    try:
        ref = float(np.mean(np.asarray(reference, dtype=float)))
    except (TypeError, ValueError):
        raise ValueError("reference must be a number or an array of numbers, "
                         f"got {reference!r}") from None
    if not np.isfinite(ref):
        raise ValueError(f"reference must be finite, got {reference!r}")
    A, B, C, c, m = lin.A, lin.B, lin.C, lin.c, lin.m

    def update(t, z, v, params):
        u = z[m] + v[0]
        return np.concatenate([A @ z[:m] + B * u + c, [u]])

    def output(t, z, v, params):
        return np.array([C @ z[:m]])

    sys = control.NonlinearIOSystem(update, output, states=m + 1, inputs=1, outputs=1, dt=True)
    Hp = settings.Hp
    cost = control.optimal.quadratic_cost(sys, None, float(np.diag(settings.Rm)[0]))

    def stage(z, v):
        return float(np.diag(settings.Qm)[0]) * (C @ z[:m] - ref) ** 2 + cost(z, v)

    lo = -np.inf if settings.y_min is None else settings.y_min
    hi = np.inf if settings.y_max is None else settings.y_max
    ocp = control.optimal.OptimalControlProblem(
        sys, np.arange(Hp + 1), stage, terminal_cost=stage,
        trajectory_constraints=[control.optimal.output_range_constraint(sys, [lo], [hi])],
        minimize_method="SLSQP", minimize_options={"maxiter": MAXITER})
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=FAILED_WARNING)
        res = ocp.compute_trajectory(np.append(x, u_prev), print_summary=False)
    return bool(res.success)
