"""The constrained NMPC of Section II: predictor (5)-(6), cost (7), constraints (8)-(11).

The QP is one cvxpy :class:`~cvxpy.Problem`, built once with Parameters for ``CΨ``,
``CΩ``, ``u(k−1)`` and the reference Υ, and re-solved every step:

.. math:: \\min_{ΔU}\\; \\|L_Q (CΨ + CΩ ΔU − Υ)\\|^2 + \\|L_R ΔU\\|^2
          \\quad\\text{s.t. (8), (9), (10)},

with ``Q = L_Q'L_Q`` and ``R = L_R'L_R``. This is eq. (7) plus the constant
``(CΨ−Υ)'Q(CΨ−Υ)``, and it is DPP (``problem.is_dpp()``): writing ``Ω'C'QCΩ`` with Ω a
Parameter would not be.

Two backends solve that one problem. ``backend="daqp"`` (the default, used by
:func:`nmpc_teach.simulate`) fills the same QP's matrices with numpy and hands them to
DAQP (:class:`nmpc_teach.controllers.fastqp.FastQP`): tens of microseconds a step.
``backend="cvxpy"`` solves :attr:`NMPC.problem` itself with ``settings.solver``: about a
millisecond a step, the readable reference and the test oracle (``tests/test_controllers_fastqp.py``
checks that both give the same ΔU to 1e-6 and the same infeasibility verdicts).
"""


from __future__ import annotations

import math

import numpy as np

from .._checks import all_finite, as_int, as_real
from ..models import Model
from ..predictor import Prediction, predict, propagate
from ..qp import objective, psd_factor, range_rows
from ..settings import MPCSettings
from .base import RecedingHorizonController, Solution
from .fastqp import FastQP

__all__ = ["NMPC", "BACKENDS", "ITERATIONS", "OK_STATUSES"]

OK_STATUSES = ("optimal",)
"""The cvxpy statuses whose ΔU a controller applies."""
BACKENDS = ("daqp", "cvxpy")
"""Who solves NMPC's QP: DAQP on the explicit matrices (fast, the default) or cvxpy."""
ITERATIONS = ("gauss-newton", "paper")
"""How :class:`NMPC` re-evaluates the prediction after the first QP (``iteration=``)."""


class NMPC(RecedingHorizonController):
    """Constrained NMPC of Section II: one QP per step on the paper's prediction.

    At each step ``k`` it predicts ``Y = CΨ + CΩ ΔU`` (eqs. 5-6, :func:`~nmpc_teach.predict`
    with ``settings.method``) from the state ``x(k)`` and ``u(k−1)``, solves

    .. code-block:: text

        min over ΔU = [Δu(k) … Δu(k+Hu−1)]  (and ε ≥ 0 with soft output bounds) of
            V(k) = Σ_{i,j=1..Hp} (y(k+i) − r(k+i)) Q_ij (y(k+j) − r(k+j))      tracking, Q (Hp × Hp)
                 + Σ_{i,j=0..Hu−1} Δu(k+i) R_ij Δu(k+j)                      moves, R (Hu × Hu)
                 + soft_penalty · Σ ε_i + soft_quadratic · Σ ε_i²              (soft outputs only)
        subject to, with u(k+i) = u(k−1) + Δu(k) + … + Δu(k+i)  (eq. 3; held after Hu, eq. 4),
            u_min  ≤ u(k+i)  ≤ u_max,          i = 0 … Hu−1    (8)
            y_min − ε_i ≤ y(k+i) ≤ y_max + ε_i,  i = 1 … Hp     (9)   (ε = 0: hard bounds)
            du_min ≤ Δu(k+i) ≤ du_max,         i = 0 … Hu−1    (10)

    and applies ``u(k) = u(k−1) + Δu(k)``. ``Q``, ``R``, the horizons ``Hp``, ``Hu`` and
    every bound are fields of :class:`~nmpc_teach.MPCSettings` (a scalar weight means
    that number times the identity; a bound of None means no bound). This is eq. (7)
    subject to (11); the one definition of the problem is :mod:`nmpc_teach.qp`, and
    :attr:`StepResult.cost <nmpc_teach.StepResult.cost>` reports ``V(k)`` at the solution.
    When the QP is not solved the input is held (``Δu = 0``) and the status recorded.

    Parameters
    ----------
    model : Model
        The prediction model.
    settings : MPCSettings
        Horizons, weights, bounds, and the behaviour on infeasibility.
    backend : {"daqp", "cvxpy"}
        Who solves the QP each step. ``"daqp"`` (default): the same QP as explicit
        matrices handed to DAQP (:class:`nmpc_teach.controllers.fastqp.FastQP`), fast;
        ``settings.solver`` is then not used. ``"cvxpy"``: :attr:`problem` is solved with
        ``settings.solver``. Both give the same ΔU (to about 1e-6) and the same statuses.
    solver_options : dict, optional
        Keyword arguments for ``problem.solve`` (``backend="cvxpy"`` only), e.g. tighter
        tolerances: ``{"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12}``
        for Clarabel, whose defaults leave ΔU about 1e-6 from the exact minimiser.
    iterations : int
        QPs per step (default 1: the paper's one QP). Each further QP evaluates the
        prediction along the last plan instead of along ``u(k−1)`` held
        (:func:`~nmpc_teach.predict` with ``nominal=``) and solves again, until no move
        changes by more than ``iteration_tol``.
    iteration : {"gauss-newton", "paper"}
        How the further QPs predict. ``"gauss-newton"`` (default): with the full Jacobian
        along the last plan (``method="linearized"``), a Gauss–Newton SQP whose fixed point
        is a KKT point of the exact NMPC problem — after enough iterations the move of
        :class:`~nmpc_teach.controllers.FullNMPC`. ``"paper"``: with ``settings.method``
        again (the paper's frozen coefficients, for ``method="paper"``); its fixed point
        predicts its own trajectory exactly but ignores how the frozen coefficients change
        with ΔU, so it is not the exact move in general (notebook 08 shows both). The first
        QP always uses ``settings.method``: ``iterations=1`` is the paper's one QP either way.
    iteration_tol : float
        Stop iterating when no move changes by more than this.

    Attributes
    ----------
    problem : cvxpy.Problem
        The QP; ``problem.is_dpp()`` is true. There in both backends (it is the one
        readable definition): built with the controller for ``backend="cvxpy"``, on first
        access for DAQP (so cvxpy is imported only when needed); only ``backend="cvxpy"``
        solves it, so only then do ``dU.value`` and ``eps.value`` hold the last solution.
    fast : FastQP or None
        The fast path (``backend="daqp"``).
    iterations_used : list of int
        The QPs solved in each optimisation (1 when ``iterations=1``).
    dU : cvxpy.Variable
        ΔU (length ``nu·Hu``; ``Hu`` with one input).
    params : dict of cvxpy.Parameter
        ``"CPsi"``, ``"COmega"``, ``"u_prev"``, ``"ref"``.

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    >>> mpc = nt.NMPC(model, nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.1, u_min=-1, u_max=1))
    >>> res = mpc.step(np.zeros(2), 0.0, np.ones(10))
    >>> res.status, -1 <= res.u <= 1
    ('optimal', True)
    """

    label = "MPC QP"
    evaluates_model_at_state = True     # the prediction does: a non-finite one is a model_error

    def __init__(self, model: Model, settings: MPCSettings, backend="daqp", solver_options=None,
                 iterations=1, iteration="gauss-newton", iteration_tol=1e-10):
        super().__init__(model, settings)
        self.iterations = as_int(iterations, "iterations", minimum=1)
        if iteration not in ITERATIONS:
            raise ValueError(f"iteration must be one of {ITERATIONS}, got {iteration!r}")
        self.iteration = iteration
        self._next_method = "linearized" if iteration == "gauss-newton" else settings.method
        self.iteration_tol = as_real(iteration_tol, "iteration_tol", minimum=0.0)
        self.iterations_used = []
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
        self.backend = backend
        if solver_options is not None and not isinstance(solver_options, dict):
            raise ValueError(f"solver_options must be None or a dict, got {solver_options!r}")
        self.solver_options = dict(solver_options or {})
        if self.solver_options and backend != "cvxpy":
            raise ValueError(f"solver_options are for backend='cvxpy', got backend={backend!r}")
        if backend == "cvxpy":
            self._build()
        # with DAQP the cvxpy Problem (and cvxpy itself) is built when first asked for
        self.fast = FastQP(self.settings) if backend == "daqp" else None

    _LAZY = ("problem", "dU", "params", "eps")

    def __getattr__(self, name):
        # only called for an attribute not set yet: build the cvxpy Problem on first use
        if name in NMPC._LAZY and "settings" in self.__dict__:
            self._build()
            return self.__dict__[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    # -- the problem -------------------------------------------------------------------
    def _build(self):
        """The QP (7) s.t. (8)-(10) in cvxpy, every row taken from :func:`~nmpc_teach.qp.range_rows`
        (a row is kept where its bound is finite): ΔU and Y stacked time-major, ``nu·Hu`` and
        ``ny·Hp`` long (``Hu`` and ``Hp`` with one input and one output)."""
        import cvxpy as cp   # here, not at import: only the cvxpy backend and the oracle need it

        s = self.settings
        rr = range_rows(s)
        nY, nU = s.ny * s.Hp, s.nu * s.Hu
        self.dU = cp.Variable(nU, name="dU")
        CPsi = cp.Parameter(nY, name="CPsi")
        COmega = cp.Parameter((nY, nU), name="COmega")
        u_prev = cp.Parameter(() if s.nu == 1 else s.nu, name="u_prev")     # a number with one input
        ref = cp.Parameter(nY, name="ref")
        self.params = {"CPsi": CPsi, "COmega": COmega, "u_prev": u_prev, "ref": ref}
        Y = CPsi + COmega @ self.dU                                                       # eq. (6)
        cost = cp.sum_squares(psd_factor(s.Qm) @ (Y - ref)) + cp.sum_squares(psd_factor(s.Rm) @ self.dU)
        held = u_prev if s.nu == 1 else np.kron(np.ones((s.Hu, 1)), np.eye(s.nu)) @ u_prev
        U = held + rr.L @ self.dU                                                         # eq. (3)
        cons = []

        def bound(expr, lo, hi, slack=None):
            for side, v in ((1, lo), (-1, hi)):
                i = np.flatnonzero(np.isfinite(v))
                if i.size:
                    g = 0 if slack is None else slack[i]
                    cons.append(expr[i] >= v[i] - g if side > 0 else expr[i] <= v[i] + g)
        bound(U, rr.u_lo, rr.u_hi)                                                        # (8)
        bound(self.dU, rr.du_lo, rr.du_hi)                                                # (10)
        self.eps = None
        if s.has_output_bounds:                                                           # (9)
            if s.soft_output:
                self.eps = cp.Variable(nY, name="eps", nonneg=True)
                cost = cost + s.soft_penalty * cp.sum(self.eps) + s.soft_quadratic * cp.sum_squares(self.eps)
            bound(Y, rr.y_lo, rr.y_hi, self.eps)
        self.problem = cp.Problem(cp.Minimize(cost), cons)
        if not self.problem.is_dpp():  # pragma: no cover - a guard against later edits
            raise RuntimeError("the MPC problem is not DPP")

    # -- one step ----------------------------------------------------------------------
    def predict(self, x, u_prev, model=None):
        """The prediction (5)-(6) at ``x(k)`` with this controller's horizons and method.

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)`` (``x̄_m(k)`` of eq. 1), measured or estimated.
        u_prev : float
            ``u(k−1)``, the input already applied (eq. 3).
        model : Model, optional
            Predict with this model instead of ``self.model`` (e.g. Section IV's
            corrected model).

        Returns
        -------
        Prediction
            Ψ, Ω of eq. (5) and CΨ, CΩ of eq. (6), from
            :func:`nmpc_teach.predict` with ``settings.Hp``, ``settings.Hu`` and
            ``settings.method``.
        """
        s = self.settings
        return predict(self.model if model is None else model, x, u_prev, s.Hp, s.Hu, s.method)

    def solve(self, prediction: Prediction, u_prev, reference):
        """Solve the QP (7) s.t. (8)-(10) for a given prediction, with this controller's backend.

        Unlike :meth:`step`, this neither checks its arguments nor applies a move, a
        plan or ``on_infeasible``.

        Parameters
        ----------
        prediction : Prediction
            ``CΨ`` and ``CΩ`` of eq. (6), e.g. from :meth:`predict`.
        u_prev : float
            ``u(k−1)``, which shifts the input constraint (8).
        reference : ndarray (Hp,)
            ``Υ = r(k+1) ... r(k+Hp)`` of eq. (7).

        Returns
        -------
        dU : ndarray (Hu,) or None
            The optimal ΔU; None when the QP was not solved.
        slack : float
            The largest output-constraint slack ε (0 with hard constraints or when not
            solved).
        status : str
            ``"optimal"`` or the solver's status (cvxpy's strings).
        """
        dU, eps, status = self._solve(prediction, u_prev, reference)
        if dU is None:
            return None, 0.0, status
        return dU, max(float(np.max(eps, initial=0.0)), 0.0), status

    def _solve(self, prediction, u_prev, reference):
        """``(dU or None, eps, status)`` with the chosen backend; ``eps`` empty when hard."""
        if self.fast is not None:
            sol = self.fast.solve(prediction, float(u_prev) if self.settings.nu == 1 else u_prev, reference)
            return sol.dU, sol.eps, sol.status
        return self._solve_cvxpy(prediction, u_prev, reference)

    def _solve_cvxpy(self, prediction, u_prev, reference):
        import cvxpy as cp

        if not (all_finite(prediction.CPsi) and all_finite(prediction.COmega)):   # cvxpy would raise
            return None, None, "non-finite prediction"
        p = self.params
        p["CPsi"].value = prediction.CPsi
        p["COmega"].value = prediction.COmega
        p["u_prev"].value = float(u_prev) if self.settings.nu == 1 else np.asarray(u_prev, dtype=float)
        p["ref"].value = reference
        try:
            self.problem.solve(solver=self.settings.solver, enforce_dpp=True, **self.solver_options)
            status = self.problem.status
        except cp.error.SolverError as exc:
            status = f"solver_error: {exc}"
        dU = self.dU.value
        if status not in OK_STATUSES or dU is None or not np.all(np.isfinite(dU)):
            return None, None, str(status)
        eps = np.zeros(0) if self.eps is None else np.array(self.eps.value, dtype=float)
        return np.array(dU, dtype=float), eps, status

    def optimize(self, x, u_prev, reference, model):
        """The paper's one QP: predict (5)-(6) along ``u(k−1)`` held, solve (7) s.t. (8)-(10).

        Parameters
        ----------
        x : ndarray (m,)
            The checked state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        reference : ndarray (Hp,)
            The checked ``Υ``.
        model : Model
            The model to predict with.

        Returns
        -------
        Solution
        """
        s = self.settings
        pred = propagate(model, x, u_prev, s.Hp, s.Hu, s.method)    # x, u_prev checked
        dU, eps, status = self._solve(pred, u_prev, reference)
        used = 1
        while dU is not None and used < self.iterations:            # the iterated QP
            nxt = propagate(model, x, u_prev, s.Hp, s.Hu, self._next_method, dU)
            dU_n, eps_n, status_n = self._solve(nxt, u_prev, reference)
            if dU_n is None:            # keep the last solved iterate: its QP was solved
                break
            change = float(np.max(np.abs(dU_n - dU)))
            pred, dU, eps, status = nxt, dU_n, eps_n, status_n
            used += 1
            if change <= self.iteration_tol:
                break
        self.iterations_used.append(used)
        if dU is None:                     # not solved: a non-finite prediction is a model_error
            return Solution(None, self.prediction_error(pred, x, u_prev, model) or status,
                            pred.outputs(np.zeros(s.nu * s.Hu)), prediction=pred)
        y_pred = pred.CPsi + pred.COmega @ dU                      # eq. (6)
        cost = objective(s, y_pred, reference, dU, eps)
        if not math.isfinite(cost):        # a non-finite prediction reached V(k)
            return Solution(None, self.prediction_error(pred, x, u_prev, model) or "solver_error: V(k) "
                            "is not finite", pred.outputs(np.zeros(s.nu * s.Hu)), prediction=pred)
        slack = max(float(eps.max()), 0.0) if eps.size else 0.0
        return Solution(dU, status, y_pred, cost, slack, pred)
