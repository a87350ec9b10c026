"""python-control's aircraft MPC example: five states, two inputs, four outputs.

Source: the example notebook "Model Predictive Control: Aircraft Model" of the python-control
project (``examples/mpc_aircraft.ipynb``, R. M. Murray, 2021), which rebuilds the regulation
problem of the MPT3 toolbox's documentation. Everything here is the numbers that notebook
states; the code is ours.

* The plant: a linearised aircraft sampled at 0.2 s, ``x(k+1) = A x + B u``, ``y = C x`` with
  five states, two inputs and four outputs (:data:`A`, :data:`B`, :data:`C`, :data:`DT`).
* The target: the steady state of the input ``u_d = (0.8, −0.3)``,
  ``x_d = (I − A)^{-1} B u_d``, ``y_d = C x_d`` (:func:`targets`).
* The inputs are bounded, ``−5 ≤ u_1 ≤ 5``, ``−6 ≤ u_2 ≤ 6`` (:data:`U_MIN`, :data:`U_MAX`).
* The cost: python-control's ``quadratic_cost(model, Q, R, x0=x_d, u0=u_d)`` with
  ``Q = Cᵀ diag(10, 10, 10, 10) C`` and ``R = diag(3, 2)``: each stage costs
  ``(x − x_d)ᵀ Q (x − x_d) + (u − u_d)ᵀ R (u − u_d)``.
* The horizon: six time points ``0, 0.2, …, 1.0 s`` (:data:`HORIZON`); the closed loop runs
  60 samples from ``x = 0`` (:data:`N_SIM`).

How python-control 0.10 reads that horizon for a discrete-time system (read from
``control/optimal.py``): the decision variables are the inputs at the six time points, the
states follow ``x_{i+1} = A x_i + B u_i`` from the measured ``x_0``, the cost sums the stage
cost over the first five points ``i = 0 … 4`` (``x_5`` and ``u_5`` carry no cost), and the
input range applies at all six points. So the predicted outputs that count are
``y(k+1) … y(k+4)`` and the inputs ``u(k) … u(k+4)``; ``u(k+4)`` only appears in its own
stage cost, so the optimum has ``u(k+4) = u_d`` whenever ``u_d`` is inside the range.
:func:`stage_cost_problem` states exactly this problem.
"""

from __future__ import annotations

import numpy as np

__all__ = ["A", "B", "C", "DT", "U_D", "U_MIN", "U_MAX", "Q_Y", "R_U", "HORIZON", "N_SIM",
           "targets", "state_weight", "stage_cost_problem", "StageCostProblem"]

A = np.array([[0.99, 0.01, 0.18, -0.09, 0.0],
              [0.0, 0.94, 0.0, 0.29, 0.0],
              [0.0, 0.14, 0.81, -0.9, 0.0],
              [0.0, -0.2, 0.0, 0.95, 0.0],
              [0.0, 0.09, 0.0, 0.0, 0.9]])
"""State matrix of the sampled aircraft (5 x 5)."""
B = np.array([[0.01, -0.02],
              [-0.14, 0.0],
              [0.05, -0.2],
              [0.02, 0.0],
              [-0.01, 0.0]])
"""Input matrix (5 x 2)."""
C = np.array([[0.0, 1.0, 0.0, 0.0, -1.0],
              [0.0, 0.0, 1.0, 0.0, 0.0],
              [0.0, 0.0, 0.0, 1.0, 0.0],
              [1.0, 0.0, 0.0, 0.0, 0.0]])
"""Output matrix (4 x 5)."""
DT = 0.2
"""Sampling period, s."""
U_D = np.array([0.8, -0.3])
"""The input whose steady state is the target."""
U_MIN = np.array([-5.0, -6.0])
"""Lower input bounds."""
U_MAX = np.array([5.0, 6.0])
"""Upper input bounds."""
Q_Y = np.array([10.0, 10.0, 10.0, 10.0])
"""The output weights: the state weight is ``Cᵀ diag(Q_Y) C``."""
R_U = np.array([3.0, 2.0])
"""The input weights ``R = diag(R_U)`` (on ``u − u_d`` in python-control's cost)."""
HORIZON = 6
"""Time points of python-control's horizon (``np.arange(0, 6) * DT``)."""
N_SIM = 60
"""Samples of the example's closed loop."""


def targets(u_d=U_D):
    """The steady state of a constant input: ``x_d = (I − A)^{-1} B u_d``, ``y_d = C x_d``.

    Parameters
    ----------
    u_d : array_like (2,)
        The input.

    Returns
    -------
    x_d : ndarray (5,)
    u_d : ndarray (2,)
    y_d : ndarray (4,)
    """
    u_d = np.asarray(u_d, dtype=float)
    if u_d.shape != (2,) or not np.all(np.isfinite(u_d)):
        raise ValueError(f"u_d must be 2 finite numbers, got {u_d!r}")
    x_d = np.linalg.solve(np.eye(5) - A, B @ u_d)
    return x_d, u_d, C @ x_d


def state_weight(q_y=Q_Y):
    """python-control's state weight ``Q = Cᵀ diag(q_y) C`` (5 x 5).

    Parameters
    ----------
    q_y : array_like (4,)
        The weights of the four outputs.

    Returns
    -------
    ndarray (5, 5)
    """
    return C.T @ np.diag(np.asarray(q_y, dtype=float)) @ C


class StageCostProblem:
    """python-control's finite-horizon problem of the example, as explicit matrices.

    ``min Σ_{i=0}^{N−2} (x_i − x_d)ᵀ Q (x_i − x_d) + (u_i − u_d)ᵀ R (u_i − u_d)`` over
    ``u_0 … u_{N−1}``, ``x_{i+1} = A x_i + B u_i``, ``u_min ≤ u_i ≤ u_max`` (``N`` =
    :data:`HORIZON` time points); ``u_{N−1}`` carries no cost. Condensed to ``½ Uᵀ H U + gᵀ U``
    over ``U = [u_0; …; u_{N−2}]`` (``u_{N−1}`` dropped: any value in range is optimal).

    Parameters
    ----------
    horizon : int
        Time points ``N`` (``≥ 2``).
    q_y : array_like (4,)
        Output weights.
    r_u : array_like (2,)
        Input weights.
    u_d : array_like (2,)
        The target input (``x_d`` follows from it).

    Attributes
    ----------
    H : ndarray
        The Hessian (``2 (Γᵀ Q̄ Γ + R̄)``).
    M : ndarray
        The stacked prediction ``X = M x_0 + Γ U`` of ``x_0 … x_{N−2}``, here ``M``.
    Gamma : ndarray
        ``Γ`` of the same prediction.
    """

    def __init__(self, horizon=HORIZON, q_y=Q_Y, r_u=R_U, u_d=U_D):
        if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or horizon < 2:
            raise ValueError(f"horizon must be an integer ≥ 2, got {horizon!r}")
        self.horizon = int(horizon)
        self.x_d, self.u_d, self.y_d = targets(u_d)
        Qx = state_weight(q_y)
        R = np.diag(np.asarray(r_u, dtype=float))
        n, nu, N = 5, 2, self.horizon - 1                           # N stages carry cost
        M = np.zeros((n * N, n))
        Gam = np.zeros((n * N, nu * N))
        Ak = np.eye(n)
        for i in range(N):                          # x_i = A^i x_0 + Σ A^(i−1−j) B u_j
            M[i * n:(i + 1) * n] = Ak
            for j in range(i):
                Gam[i * n:(i + 1) * n, j * nu:(j + 1) * nu] = (np.linalg.matrix_power(A, i - 1 - j)
                                                               @ B)
            Ak = A @ Ak
        self.M, self.Gamma = M, Gam
        self._Qbar = np.kron(np.eye(N), Qx)
        self._Rbar = np.kron(np.eye(N), R)
        self.H = 2 * (Gam.T @ self._Qbar @ Gam + self._Rbar)
        self._n_stages = N

    def linear_term(self, x0):
        """``g`` of ``½ Uᵀ H U + gᵀ U`` at the measured state ``x0``.

        Parameters
        ----------
        x0 : array_like (5,)
            The current state.

        Returns
        -------
        ndarray
        """
        x0 = np.asarray(x0, dtype=float)
        N = self._n_stages
        dx = self.M @ x0 - np.tile(self.x_d, N)
        return 2 * (self.Gamma.T @ self._Qbar @ dx - self._Rbar @ np.tile(self.u_d, N))

    def cost(self, x0, U):
        """The example's cost of the input plan ``U = [u_0; …; u_{N−2}]`` from ``x0``.

        Parameters
        ----------
        x0 : array_like (5,)
            The current state.
        U : array_like (2 (N−1),)
            The inputs that carry cost.

        Returns
        -------
        float
        """
        x0, U = np.asarray(x0, dtype=float), np.asarray(U, dtype=float).reshape(-1)
        N = self._n_stages
        dx = self.M @ x0 + self.Gamma @ U - np.tile(self.x_d, N)
        du = U - np.tile(self.u_d, N)
        return float(dx @ self._Qbar @ dx + du @ self._Rbar @ du)


    def solve(self, x0):
        """The exact minimiser ``[u_0; …; u_{N−2}]`` in the input range (cvxpy, Clarabel, 1e-12).

        Parameters
        ----------
        x0 : array_like (5,)
            The current state.

        Returns
        -------
        ndarray (2 (N−1),)
        """
        import cvxpy as cp
        N = self._n_stages
        U = cp.Variable(2 * N)
        H = 0.5 * (self.H + self.H.T)
        prob = cp.Problem(cp.Minimize(0.5 * cp.quad_form(U, cp.psd_wrap(H))
                                      + self.linear_term(x0) @ U),
                          [U >= np.tile(U_MIN, N), U <= np.tile(U_MAX, N)])
        prob.solve(solver="CLARABEL", tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
        if prob.status != "optimal":
            raise RuntimeError(f"the stage-cost QP was not solved: {prob.status}")
        return np.asarray(U.value, dtype=float)


def stage_cost_problem(horizon=HORIZON):
    """The example's problem as :class:`StageCostProblem` (its weights and target).

    Parameters
    ----------
    horizon : int
        Time points of the horizon.

    Returns
    -------
    StageCostProblem
    """
    return StageCostProblem(horizon)
