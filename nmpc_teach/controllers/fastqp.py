"""A fast path for the QP of eq. (7) subject to (8)-(10): the same problem, handed to DAQP.

:class:`nmpc_teach.NMPC` writes its QP readably as a cvxpy ``Problem``; solving it through
cvxpy costs about a millisecond per step, almost all of it cvxpy's own parameter handling;
the solver needs microseconds. :class:`FastQP` takes the problem's dense two-sided matrices
from the one formulation, :class:`nmpc_teach.qp.DenseQP` (cost (7) by
:func:`~nmpc_teach.qp.hessian_gradient`, ranges (8)-(10) by :func:`~nmpc_teach.qp.range_rows`,
the soft outputs), and hands them straight to the dual active-set solver DAQP:

.. math:: \\min_z\\; ½ z'Pz + f'z \\quad\\text{s.t.}\\quad
          l_z ≤ z ≤ u_z,\\qquad l ≤ A z ≤ u,

with ``z = [ΔU; ε]`` (ε only for soft output constraints).

A raw solver can return garbage on an infeasible problem, so :meth:`FastQP.solve`
trusts a point only when DAQP's exit flag says optimal *and* the point satisfies every
constraint (checked here, independently of the solver). Statuses use cvxpy's strings:
``"optimal"``, ``"infeasible"``, ``"unbounded"``, ``"user_limit"``, ``"solver_error: ..."``.
"""

from __future__ import annotations

from dataclasses import dataclass

import daqp
import numpy as np

from ..qp import DenseQP
from ..settings import MPCSettings

__all__ = ["FastQP", "FastQPSolution", "daqp_status", "solve_daqp",
           "constraint_violation", "DAQP_PRIMAL_TOL"]

#: DAQP's default primal tolerance (1e-6) moves ΔU by about 5e-4 at Hp = 30 (design notes).
DAQP_PRIMAL_TOL = 1e-9

_DAQP_STATUS = {
    1: "optimal",
    2: "optimal_inaccurate",          # "soft optimal": a soft row was relaxed (we use none)
    -1: "infeasible",
    -2: "solver_error: DAQP cycled",
    -3: "unbounded",
    -4: "user_limit",                 # iteration limit
    -5: "solver_error: DAQP found the problem nonconvex",
    -6: "solver_error: DAQP's initial working set is overdetermined",
    -7: "user_limit",                 # time limit
}


def daqp_status(exitflag):
    """cvxpy's status string for a DAQP exit flag (``1 -> "optimal"``, ``-1 -> "infeasible"``...).

    Parameters
    ----------
    exitflag : int
        DAQP's exit flag (1 optimal, -1 infeasible, -3 unbounded, ...).

    Returns
    -------
    str
    """
    flag = int(exitflag)
    return _DAQP_STATUS.get(flag, f"solver_error: DAQP exit flag {flag}")


def constraint_violation(z, A, upper, lower=None, z_lower=None, z_upper=None):
    """The largest violation of ``lower ≤ A z ≤ upper`` and ``z_lower ≤ z ≤ z_upper`` (≥ 0).

    Infinite bounds are never violated; ``None`` means no bound on that side.

    Parameters
    ----------
    z : ndarray (n,)
        The point to check.
    A : ndarray (r, n)
        The constraint rows.
    upper : ndarray (r,)
        Upper bounds of ``A z``.
    lower, z_lower, z_upper : ndarray, optional
        Lower bounds of ``A z`` (shape (r,)) and simple bounds on ``z`` (shape (n,)).

    Returns
    -------
    float
        0 when ``z`` is feasible; ``inf`` when ``z`` is not finite.
    """
    z = np.asarray(z, dtype=float)
    if not np.all(np.isfinite(z)):
        return float("inf")
    Az = A @ z
    gaps = [Az - upper]
    if lower is not None:
        gaps.append(lower - Az)
    if z_upper is not None:
        gaps.append(z - z_upper)
    if z_lower is not None:
        gaps.append(z_lower - z)
    worst = 0.0
    for d in gaps:
        if d.size:
            worst = max(worst, float(np.max(d)))
    return worst


def _feasibility_tol(tol, *bounds):
    scale = 1.0
    for b in bounds:
        if b is not None and b.size:
            fin = np.abs(b[np.isfinite(b)])
            if fin.size:
                scale = max(scale, float(fin.max()))
    return tol * scale


def solve_daqp(P, q, A, upper, lower=None, primal_tol=DAQP_PRIMAL_TOL, feas_tol=1e-7):
    """Solve ``min ½z'Pz + q'z`` s.t. ``lower ≤ A z ≤ upper`` with DAQP, verified.

    For instance ``solve_daqp(d.P, d.q, d.A, d.b)`` solves a :class:`nmpc_teach.qp.QPData`
    ``d`` (the stacked inequality (11)) directly.

    Parameters
    ----------
    P : ndarray (n, n)
        Symmetric positive (semi-)definite.
    q : ndarray (n,)
        The linear term.
    A : ndarray (r, n)
        The constraint rows.
    upper : ndarray (r,)
        Upper bounds of ``A z``.
    lower : ndarray (r,), optional
        Default: no lower side.
    primal_tol : float
        DAQP's primal feasibility tolerance.
    feas_tol : float
        Our own check: a returned point violating a row by more than
        ``feas_tol · max(1, max|finite bound|)`` is rejected.

    Returns
    -------
    z : ndarray (n,) or None
        The minimiser, None unless the status is ``"optimal"``.
    status : str
        cvxpy's status string (:func:`daqp_status`), or ``"solver_error: ..."`` when
        DAQP says optimal but the point fails our feasibility check.
    """
    P = np.ascontiguousarray(P, dtype=float)
    q = np.ascontiguousarray(q, dtype=float).reshape(-1)
    A = np.ascontiguousarray(A, dtype=float).reshape(-1, q.size)
    upper = np.ascontiguousarray(upper, dtype=float).reshape(-1)
    lower = np.full(upper.size, -np.inf) if lower is None else \
        np.ascontiguousarray(lower, dtype=float).reshape(-1)
    z, _, flag, _ = daqp.solve(P, q, A, upper, lower, primal_tol=primal_tol)
    return _verified(np.asarray(z, dtype=float), flag, A, upper, lower, None, None,
                     _feasibility_tol(feas_tol, upper, lower))


def _verified(z, flag, A, upper, lower, z_lower, z_upper, tol):
    status = daqp_status(flag)
    if status != "optimal":
        return None, status
    viol = constraint_violation(z, A, upper, lower, z_lower, z_upper)
    if not viol <= tol:
        return None, ("solver_error: DAQP reported optimal but the point violates a constraint "
                      f"by {viol:.3g}")
    return z, status


@dataclass(frozen=True)
class FastQPSolution:
    """What :meth:`FastQP.solve` returns.

    Attributes
    ----------
    dU : ndarray (Hu,) or None
        The optimal ΔU; None unless ``status == "optimal"``.
    eps : ndarray (n_slack,) or None
        The output slacks ε (empty for hard constraints); None when not solved.
    status : str
        cvxpy's status strings.
    exitflag : int
        DAQP's own exit flag.
    """

    dU: np.ndarray | None
    eps: np.ndarray | None
    status: str
    exitflag: int


class FastQP:
    """The QP of :class:`nmpc_teach.NMPC` (eq. 7 with 8-10), precomputed for DAQP.

    Parameters
    ----------
    settings : MPCSettings
        Horizons, weights and bounds; everything that does not change between steps is
        built from them once.
    primal_tol : float
        DAQP's primal tolerance (default 1e-9: its own 1e-6 moves ΔU visibly).
    feas_tol : float
        Relative tolerance of our feasibility check of the returned point.

    Attributes
    ----------
    qp : nmpc_teach.qp.DenseQP
        The problem's matrices (``fast.qp.data(prediction, u_prev, reference)`` gives one
        step's :class:`~nmpc_teach.qp.TwoSidedQP`).

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> from nmpc_teach.controllers.fastqp import FastQP
    >>> model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    >>> s = nt.MPCSettings(Hp=5, Hu=2, u_min=-1, u_max=1)
    >>> sol = FastQP(s).solve(nt.predict(model, [0.0, 0.0], 0.0, 5, 2), 0.0, np.ones(5))
    >>> sol.status, bool(abs(sol.dU[0]) <= 1)
    ('optimal', True)
    """

    def __init__(self, settings: MPCSettings, primal_tol=DAQP_PRIMAL_TOL, feas_tol=1e-7):
        if not isinstance(settings, MPCSettings):
            raise ValueError(f"settings must be an MPCSettings, got {type(settings).__name__}")
        if not (np.isfinite(primal_tol) and primal_tol > 0):
            raise ValueError(f"primal_tol must be a positive number, got {primal_tol!r}")
        if not (np.isfinite(feas_tol) and feas_tol > 0):
            raise ValueError(f"feas_tol must be a positive number, got {feas_tol!r}")
        self.settings = settings
        self.primal_tol, self.feas_tol = float(primal_tol), float(feas_tol)
        self.qp = DenseQP(settings)
        self.n_du, self.n_slack, self.n = self.qp.n_du, self.qp.n_slack, self.qp.n
        rr = self.qp.rows
        self._tol_base = _feasibility_tol(
            self.feas_tol, self.qp.bupper0, self.qp.blower0,
            *(v[:1] for v in (rr.y_lo, rr.y_hi) if np.isfinite(v).any()))

    def solve(self, prediction, u_prev, reference):
        """Solve the QP at one step with DAQP and verify the point.

        Parameters
        ----------
        prediction : Prediction
            ``CΨ`` and ``CΩ`` of eq. (6).
        u_prev : float
            ``u(k−1)``.
        reference : ndarray (Hp,)
            Υ.

        Returns
        -------
        FastQPSolution
        """
        # u_prev: a float, (nu,) with several inputs
        d = self.qp.data(prediction, u_prev, reference)
        z, _, flag, _ = daqp.solve(d.P, d.f, d.A, d.bupper, d.blower, primal_tol=self.primal_tol)
        status = daqp_status(flag)
        if status != "optimal":
            return FastQPSolution(None, None, status, int(flag))
        z = np.asarray(z, dtype=float)
        if np.ndim(u_prev):              # several inputs
            u_prev = float(np.abs(u_prev).max())
        # our own check of the point, independent of the solver: [z; Az] inside [blower, bupper]
        w = np.concatenate((z, d.A @ z))
        viol = max(float((w - d.bupper).max()), float((d.blower - w).max()))
        tol = self.feas_tol * max(1.0, abs(float(u_prev)), float(np.abs(prediction.CPsi).max()))
        tol = max(tol, self._tol_base)
        if not viol <= tol:     # also catches NaN
            return FastQPSolution(None, None, "solver_error: DAQP reported optimal but the point "
                                  f"violates a constraint by {viol:.3g}", int(flag))
        return FastQPSolution(z[:self.n_du], z[self.n_du:], status, int(flag))
