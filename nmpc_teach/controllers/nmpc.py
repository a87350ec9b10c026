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

import functools
import math

import numpy as np

from .._checks import all_finite, as_int, as_real, format_vector
from ..models import LinearModel, Model
from ..predictor import Prediction, predict, propagate
from ..qp import objective, psd_factor, range_rows
from ..settings import MPCSettings
from .base import MODEL_ERROR, RecedingHorizonController, Solution, cost_on_model
from .fastqp import FastQP

__all__ = ["NMPC", "BACKENDS", "ITERATIONS", "OK_STATUSES", "ITERATED_STATUSES", "CYCLE_RATIO",
           "CYCLE_FLOOR", "RUNAWAY", "infeasible_message", "runaway_error"]

OK_STATUSES = ("optimal",)
"""The cvxpy statuses whose ΔU a controller applies."""
BACKENDS = ("daqp", "cvxpy")
"""Who solves NMPC's QP: DAQP on the explicit matrices (fast, the default) or cvxpy."""
ITERATIONS = ("gauss-newton", "paper")
"""How :class:`NMPC` re-evaluates the prediction after the first QP (``iteration=``)."""
ITERATED_STATUSES = ("optimal", "not_converged", "cycling")
"""The statuses of an iterated QP (``iterations > 1``) that applies a plan: converged
(``"optimal"``), stopped at the cap or at a failed QP (``"not_converged"``), or alternating
between two plans (``"cycling"``)."""
CYCLE_RATIO = 1e-3
"""The iterated QP is ``"cycling"`` when its plan returns to the one of two iterations
before to within this fraction of its last step (a period-2 pattern that would need
thousands of iterations to settle, if it ever does)."""
CYCLE_FLOOR = 1e-8
"""A step below this (relative to the size of ΔU) is round-off, never called cycling."""
RUNAWAY = 1e10
"""A prediction with an entry of ``CΨ`` or ``CΩ`` beyond this that the QP cannot solve is a
``model_error`` (the model ran away along the horizon), not the solver's failure."""


def _model_cost(settings, model, x, u_prev, dU, reference):
    return cost_on_model(settings, model, x, u_prev, dU, reference)[0]


def runaway_error(prediction, model, x):
    """The ``model_error`` status of a finite prediction too large for the QP, else None.

    A model that runs away along the horizon (the nominal trajectory Ψ of eq. 5 at 1e26,
    say) gives a QP whose Hessian ``Ω'C'QCΩ + R`` loses ``R`` to round-off: DAQP then
    reports the convex QP "nonconvex". That is the model's doing, and is named so.

    Parameters
    ----------
    prediction : Prediction
        The prediction the QP was built on (finite).
    model : Model
        The prediction model (named in the status).
    x : ndarray (m,)
        ``x(k)``.

    Returns
    -------
    str or None
        ``"model_error: the prediction of <name> from x=[...] runs away ..."`` when the
        largest entry of ``CΨ`` or ``CΩ`` exceeds :data:`RUNAWAY`.
    """
    size = max(float(np.max(np.abs(prediction.CPsi), initial=0.0)),
               float(np.max(np.abs(prediction.COmega), initial=0.0)))
    if not size > RUNAWAY:
        return None
    return (f"{MODEL_ERROR}: the prediction of {model.name} from x={format_vector(x)} runs away "
            f"(an output or its sensitivity reaches {size:.3g}): the QP cannot be solved on it")


def infeasible_message(model, settings, iterated=False, started=False):
    """What an infeasible QP of :class:`NMPC` says: whose verdict it is, and what to try.

    Parameters
    ----------
    model : Model
        The prediction model (a :class:`~nmpc_teach.LinearModel` is predicted exactly).
    settings : MPCSettings
        ``method`` names the prediction; ``soft_output`` is False (soft bounds are never
        infeasible on the output side).
    iterated : bool
        The iterated QP ran (from the soft QP's plan) and found no plan either.
    started : bool
        The iterated QP had a plan to linearise along.

    Returns
    -------
    str
    """
    if type(model) is LinearModel:
        what = ("the prediction (exact for this linear model) admits no plan within the bounds "
                "(8)-(10): the problem itself is infeasible here")
    elif settings.method == "paper":
        what = ("the approximation — the paper's frozen-coefficient prediction (eq. 5: f, G, b "
                "evaluated along u(k-1) held) — admits no plan within the bounds (8)-(10); the "
                "exact problem may still be feasible")
    else:
        what = ("the approximation — the prediction linearised along u(k-1) held — admits no "
                "plan within the bounds (8)-(10); the exact problem may still be feasible")
    if iterated and started:
        what += "; neither did the iterated QP linearised along the soft-output QP's plan"
    remedies = "soft_output=True (an exact penalty keeps a plan when the bounds cannot be met)"
    if type(model) is not LinearModel:
        remedies += ", FullNMPC (the exact prediction)"
        if not iterated:
            remedies += " or iterations=n (relinearised along the soft-output plan)"
    return f"{what}; the input is held. Try {remedies}"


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
    subject to (11); the one definition of the problem is :mod:`nmpc_teach.qp`.
    :attr:`StepResult.cost <nmpc_teach.StepResult.cost>` is ``V(k)`` of the plan *on the
    prediction* (the frozen-coefficient approximation for a nonlinear model), and
    :attr:`StepResult.cost_on_model <nmpc_teach.StepResult.cost_on_model>` the same plan's
    ``V(k)`` on the model's own step (``Hp`` model steps; the two agree for a linear model).
    When the QP is not solved the input is held (``Δu = 0``) and the status recorded:
    ``"infeasible"`` when no plan meets the bounds *on the prediction* — for a nonlinear
    model that is the approximation's verdict, not the exact problem's, and
    :attr:`StepResult.message <nmpc_teach.StepResult.message>` says so and names the
    remedies (``soft_output=True``, :class:`~nmpc_teach.controllers.FullNMPC`,
    ``iterations=n``); a non-finite prediction, or one that runs away to numbers the QP
    cannot take, is a ``model_error`` (:func:`runaway_error`).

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
        The most QPs per step (default 1: the paper's one QP). Each further QP evaluates
        the prediction along the last plan instead of along ``u(k−1)`` held
        (:func:`~nmpc_teach.predict` with ``nominal=``) and solves again, until no move
        changes by more than ``iteration_tol`` (status ``"optimal"``). It may not get
        there: at the cap the status is ``"not_converged"``, and a plan that alternates
        between two (its distance to the plan of two iterations before below
        :data:`CYCLE_RATIO` times its last step) stops early as ``"cycling"``. At the cap
        the last solved plan is applied; when cycling, the better on the model of the two
        it alternates between. Both report ``step_size`` and ``cost_change`` (of the cost
        on the model) of the last iteration in the :class:`~nmpc_teach.StepResult`. Gauss–Newton
        is not globalised (no line search), so it can cycle far from the optimum. When
        the first QP admits no plan within hard output bounds, the iteration starts from
        the plan of the same QP with soft outputs (a phase 1, not applied and not counted):
        without a plan there is no trajectory to linearise along.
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
        self._soft = None               # the soft-output QP of the iteration's phase 1, when needed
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
        # a number with one input
        u_prev = cp.Parameter(() if s.nu == 1 else s.nu, name="u_prev")
        ref = cp.Parameter(nY, name="ref")
        self.params = {"CPsi": CPsi, "COmega": COmega, "u_prev": u_prev, "ref": ref}
        Y = CPsi + COmega @ self.dU                                                       # eq. (6)
        cost = (cp.sum_squares(psd_factor(s.Qm) @ (Y - ref))
                + cp.sum_squares(psd_factor(s.Rm) @ self.dU))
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
                cost = (cost + s.soft_penalty * cp.sum(self.eps)
                        + s.soft_quadratic * cp.sum_squares(self.eps))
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
            sol = self.fast.solve(prediction, float(u_prev) if self.settings.nu == 1 else u_prev,
                                  reference)
            return sol.dU, sol.eps, sol.status
        return self._solve_cvxpy(prediction, u_prev, reference)

    def _solve_cvxpy(self, prediction, u_prev, reference):
        import cvxpy as cp

        # cvxpy would raise
        if not (all_finite(prediction.CPsi) and all_finite(prediction.COmega)):
            return None, None, "non-finite prediction"
        p = self.params
        p["CPsi"].value = prediction.CPsi
        p["COmega"].value = prediction.COmega
        p["u_prev"].value = (float(u_prev) if self.settings.nu == 1
                             else np.asarray(u_prev, dtype=float))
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
        """The paper's one QP (predict (5)-(6) along ``u(k−1)`` held, solve (7) s.t. (8)-(10)),
        then, with ``iterations > 1``, the iterated QP.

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
            With the status words of :attr:`StepResult.status <nmpc_teach.StepResult.status>`
            (``"optimal"``, ``"not_converged"``, ``"cycling"``, ``"infeasible"``, a
            ``model_error`` ...), ``cost_on_model``, ``iterations`` (QPs solved),
            ``step_size`` and ``cost_change`` of the last iteration.
        """
        s = self.settings
        pred = propagate(model, x, u_prev, s.Hp, s.Hu, s.method)    # x, u_prev checked
        dU, eps, status = self._solve(pred, u_prev, reference)
        used, plans, along = 1, [], None
        if dU is not None:
            plans.append((dU, pred, eps, status))
            along = dU
        elif (self.iterations > 1 and status == "infeasible" and s.has_output_bounds
              and not s.soft_output):
            along = self._soft_plan(pred, u_prev, reference)     # a trajectory to linearise along
        failed, stop = None, None
        while along is not None and used < self.iterations:        # the iterated QP
            nxt = propagate(model, x, u_prev, s.Hp, s.Hu, self._next_method, along)
            dU_n, eps_n, status_n = self._solve(nxt, u_prev, reference)
            used += 1
            if dU_n is None:            # keep the last solved iterate: its QP was solved
                failed = (nxt, status_n)
                break
            plans.append((dU_n, nxt, eps_n, status_n))
            along = dU_n
            if len(plans) >= 2:
                change = float(np.max(np.abs(plans[-1][0] - plans[-2][0])))
                if change <= self.iteration_tol:
                    stop = "converged"
                    break
                if (len(plans) >= 3
                        and change > CYCLE_FLOOR * (1.0 + float(np.max(np.abs(dU_n))))
                        and float(np.max(np.abs(plans[-1][0] - plans[-3][0])))
                        <= CYCLE_RATIO * change):
                    stop = "cycling"
                    break
        self.iterations_used.append(used)
        if not plans:                      # not solved
            return self._not_solved(pred if failed is None else failed[0], x, u_prev, model,
                                    status if failed is None else failed[1], used,
                                    along is not None)
        step = change_cost = float("nan")
        pick = -1
        # computed when first read
        costs = [functools.partial(_model_cost, s, model, np.array(x), np.copy(u_prev),
                                   plans[-1][0], np.array(reference))]
        if len(plans) >= 2:
            step = float(np.max(np.abs(plans[-1][0] - plans[-2][0])))
        # 2·Hp model steps, only when it did not converge
        if len(plans) >= 2 and stop != "converged":
            costs = [_model_cost(s, model, x, u_prev, p[0], reference) for p in plans[-2:]]
            change_cost = costs[-1] - costs[-2]
            if stop == "cycling" and costs[-2] < costs[-1]:     # alternating: the better of the two
                pick = -2
        dU, pred, eps, status = plans[pick]
        on_model = costs[pick]
        y_pred = pred.CPsi + pred.COmega @ dU                      # eq. (6)
        cost = objective(s, y_pred, reference, dU, eps)
        if not math.isfinite(cost):        # a non-finite prediction reached V(k)
            return Solution(None,
                            self.prediction_error(pred, x, u_prev, model) or "solver_error: V(k) "
                            "is not finite", pred.outputs(np.zeros(s.nu * s.Hu)), prediction=pred,
                            raw_status=status, iterations=used)
        slack = max(float(eps.max()), 0.0) if eps.size else 0.0
        word, message = status, ""
        if self.iterations > 1 and stop != "converged":
            word, message = self._unconverged(stop, failed, used, step, change_cost, pick)
        return Solution(dU, word, y_pred, cost, slack, pred, model_cost=on_model, raw_status=status,
                        message=message, iterations=used, step_size=step, cost_change=change_cost)

    def _soft_plan(self, prediction, u_prev, reference):
        """The plan of the same QP with soft output bounds (a phase 1): where the hard QP on
        the paper's prediction admits no plan, the iteration linearises along this one."""
        if self._soft is None:
            soft = self.settings.replace(soft_output=True)
            self._soft = NMPC(self.model, soft, backend=self.backend,
                              solver_options=self.solver_options or None)
        dU, _, _ = self._soft._solve(prediction, u_prev, reference)
        return dU

    def _unconverged(self, stop, failed, used, step, change_cost, pick):
        """The status word and message of an iterated QP that did not converge."""
        moved = (f"the last iteration changed a move by {step:.3g} and the cost on the model by "
                 f"{change_cost:+.3g}")
        applied = "the last plan is applied" if pick == -1 else \
            "the plan before it is applied (lower cost on the model)"
        if stop == "cycling":
            return "cycling", (f"the iterated QP alternates between two plans ({moved}); "
                               f"{applied}; it is not the exact optimum (compare FullNMPC)")
        if failed is not None:
            return "not_converged", (f"the QP along the last plan was {failed[1]} after {used - 1} "
                                     f"QP(s); the last solved plan is applied")
        if math.isnan(step):
            return "not_converged", (f"stopped after {used} QP(s) with one solved plan; "
                                     f"raise iterations=")
        return "not_converged", (f"stopped at the cap of {used} QPs: {moved} "
                                 f"(iteration_tol={self.iteration_tol:.3g}); {applied}")

    def _not_solved(self, pred, x, u_prev, model, status, used, started):
        """The Solution of a step whose QP was not solved: a non-finite or runaway
        prediction is a model_error; an infeasible QP says whose verdict it is."""
        s = self.settings
        y0 = pred.outputs(np.zeros(s.nu * s.Hu))
        error = self.prediction_error(pred, x, u_prev, model)
        if error is not None:
            return Solution(None, error, y0, prediction=pred, raw_status=status, iterations=used)
        error = runaway_error(pred, model, x)
        if error is not None:
            return Solution(None, error, y0, prediction=pred, raw_status=status, iterations=used,
                            message=f"the solver said {status!r} of a QP built on that prediction; "
                                    f"the input is held")
        message = ""
        if status == "infeasible":
            message = infeasible_message(model, s, self.iterations > 1 and used > 1, started)
        return Solution(None, status, y0, prediction=pred, raw_status=status, iterations=used,
                        message=message)
