"""The textbook SISO QP of Section II written by hand in cvxpy, independent of ``nmpc_teach.qp``.

The package builds its cvxpy problem from :func:`nmpc_teach.qp.range_rows` for any number of
inputs and outputs; this is the problem written straight from the settings for one input and
one output, bound by bound, as a textbook prints it: the oracle that the package's problem is
checked against (``tests/test_controllers_nmpc.py``).
"""

import cvxpy as cp
import numpy as np


def _factor(W):
    """``L`` with ``L'L = W`` for a symmetric positive semidefinite ``W`` (eigenvalues)."""
    w, V = np.linalg.eigh(W)
    return np.sqrt(np.clip(w, 0.0, None))[:, None] * V.T


def textbook_problem(s):
    """``(problem, dU, eps, params)`` of eq. (7) s.t. (8)-(10) for SISO settings ``s``."""
    Hp, Hu = s.Hp, s.Hu
    dU = cp.Variable(Hu)
    params = {"CPsi": cp.Parameter(Hp), "COmega": cp.Parameter((Hp, Hu)), "u_prev": cp.Parameter(),
              "ref": cp.Parameter(Hp)}
    Lq, Lr = _factor(s.Qm), _factor(s.Rm)                           # Q = Lq'Lq, R = Lr'Lr
    Y = params["CPsi"] + params["COmega"] @ dU                       # eq. (6)
    cost = cp.sum_squares(Lq @ (Y - params["ref"])) + cp.sum_squares(Lr @ dU)
    U = params["u_prev"] + np.tril(np.ones((Hu, Hu))) @ dU           # eq. (3)
    cons = []
    if s.u_min is not None:
        cons.append(U >= s.u_min)                                    # (8)
    if s.u_max is not None:
        cons.append(U <= s.u_max)
    if s.du_min is not None:
        cons.append(dU >= s.du_min)                                  # (10)
    if s.du_max is not None:
        cons.append(dU <= s.du_max)
    eps = None
    if s.y_min is not None or s.y_max is not None:                   # (9)
        lo = hi = 0
        if s.soft_output:
            eps = cp.Variable(Hp, nonneg=True)
            lo = hi = eps
            cost = cost + s.soft_penalty * cp.sum(eps) + s.soft_quadratic * cp.sum_squares(eps)
        if s.y_min is not None:
            cons.append(Y >= s.y_min - lo)
        if s.y_max is not None:
            cons.append(Y <= s.y_max + hi)
    return cp.Problem(cp.Minimize(cost), cons), dU, eps, params


def solve_textbook(s, prediction, u_prev, reference, **options):
    """``(status, dU or None)`` of the textbook problem at one step."""
    problem, dU, _, params = textbook_problem(s)
    params["CPsi"].value, params["COmega"].value = prediction.CPsi, prediction.COmega
    params["u_prev"].value, params["ref"].value = float(u_prev), np.asarray(reference, dtype=float)
    problem.solve(**options)
    return problem.status, (None if dU.value is None else np.array(dU.value))
