"""A linear MPC built with python-control, to compare with the paper's NMPC.

The paper's introduction argues that MPC on a *linearised* model is of limited use when the
plant is strongly nonlinear. This module builds that linear MPC with python-control
(``control`` 0.10), independently of our own QP (:class:`nmpc_teach.NMPC`), so that

* on a linear plant the two implementations must give the same inputs (a check of our QP), and
* on the nonlinear examples of Section V the difference is the linearisation's.

The pieces, each a small function:

1. :func:`linearize` wraps a :class:`~nmpc_teach.Model` as a ``control.NonlinearIOSystem``
   and calls ``control.linearize`` at an operating point ``(x_op, u_op)``; we keep the affine
   term ``c = step(x_op, u_op) − A x_op − B u_op`` so the model is the first-order Taylor
   expansion, exact at the operating point even when it is not an equilibrium::

       x(k+1) ≈ A x(k) + B u(k) + c,     y = C x.

2. :func:`velocity_form` puts that model in velocity form, the only way to get the paper's
   cost (7) ``‖Y − Υ‖²_Q + ‖ΔU‖²_R`` out of python-control, whose stage cost is a function
   ``L(z, v)`` of one state and one input and has no term in the input *rate*. The state is
   ``z = [x; u(k−1); i]``, the input is ``v = Δu``, and ``i`` is a clock (``i+ = i + 1``),
   because python-control's costs see ``(z, v)`` but not the time: the clock indexes the
   reference ``r(k+i+1)`` and the weights ``Q(i+1)``, ``R(i)``. Its output is
   ``[y(k+i+1); u(k+i)]`` (a function of ``z(i)`` and ``Δu(i)``: the *next* output).
3. :class:`MoveBlocking`, a ``BasisFamily`` whose ``Hu`` functions are the indicators of the
   first ``Hu`` steps: the optimiser's unknowns are exactly ``Δu(k) ... Δu(k+Hu−1)`` and
   ``Δu = 0`` afterwards, which is eq. (4) (inputs held after ``Hu``).
4. :class:`LinearMPC`: one ``control.optimal.OptimalControlProblem`` over the time points
   ``i = 0 ... Hp−1``, solved every step with ``compute_trajectory`` (SLSQP, single shooting,
   finite-difference gradients) in our own loop; same ``step`` signature as ``NMPC``, so
   :func:`nmpc_teach.simulate` runs either.

python-control's rough edges, handled here
------------------------------------------
* **No Δu cost, no control horizon**: velocity form (item 2) and move blocking (item 3).
* **Trajectory constraints are evaluated at every time point, k = 0 included**: an output
  constraint on ``y = C z`` would include the *current* output ``y(k)``, which no input can
  change, so one measured output outside its bounds makes every step infeasible. Our output
  at time point ``i`` is the *next* output ``y(k+i+1)``: the constraints cover exactly
  ``y(k+1) ... y(k+Hp)`` as in (9). (:func:`naive_output_constraint_solve` shows the
  failure.)
* **A failed solve only warns** (``UserWarning`` "unable to solve optimal control problem")
  and still returns the last iterate in ``res.inputs``. We catch that warning, read
  ``res.success``, check the returned plan against the constraints ourselves, and on any
  failure hold the input (``Δu = 0``) and record the status: garbage is never applied.
* **A single time point crashes** ``input_output_response`` (IndexError), so ``Hp = 1`` is
  refused with a ValueError.
* **The SLSQP tolerance**: python-control hands the problem to ``scipy.optimize.minimize``
  (SLSQP, gradients by finite differences), whose ``ftol`` is an *absolute* tolerance on the
  cost as written. We pass ``ftol`` through (default ``1e-10``, scipy's is ``1e-6``); on the
  linear test plants the moves then agree with our exact QP to about ``2e-5`` (``5e-6`` at
  ``1e-12``, ``3e-2`` at ``1e-6``, relative to ``max(1, |ΔU|)``; see
  ``tests/test_linear_mpc.py``). Making ``ftol``
  relative by scaling the cost (``scale_cost=True``) looks tidier but is worse: when the
  achievable decrease is a tiny fraction of the cost (Example 1 at the paper's ``Hp = 3``)
  SLSQP stops at its first iterate and reports success.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import control
import numpy as np
from control.flatsys import BasisFamily
from scipy.optimize import LinearConstraint

from ._checks import as_bool, as_int, as_real, as_scalar, as_state
from .controller import NMPC as NMPCType
from .controller import RecedingHorizonController, Solution, StepResult
from .models import Model
from .predictor import input_map
from .settings import MPCSettings

__all__ = ["Linearization", "linearize", "velocity_form", "MoveBlocking", "LinearMPC",
           "naive_output_constraint_solve", "operating_point", "Timed", "move_agreement",
           "example1_comparison", "example2_comparison", "format_table", "compare_controllers",
           "FAILED_WARNING", "draw_comparison"]

FAILED_WARNING = "unable to solve optimal control problem"


# -- 1. linearisation ------------------------------------------------------------------
@dataclass(frozen=True)
class Linearization:
    """The first-order model ``x(k+1) = A x + B u + c``, ``y = C x`` at ``(x_op, u_op)``.

    Attributes
    ----------
    A : ndarray (m, m)
        The state matrix, ``∂step/∂x`` at the operating point.
    B : ndarray (m,)
        The input vector, ``∂step/∂u`` at the operating point.
    C : ndarray (m,)
        The output row, ``y = C x``.
    c : ndarray (m,)
        The affine term ``step(x_op, u_op) − A x_op − B u_op`` (zero at an equilibrium of a
        linear model's origin).
    x_op : ndarray (m,)
        The operating state.
    u_op : float
        The operating input.
    sys : control.StateSpace
        The deviation model returned by ``control.linearize`` (discrete time, ``dt=True``).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    c: np.ndarray
    x_op: np.ndarray
    u_op: float
    sys: control.StateSpace

    @property
    def m(self):
        """The number of states."""
        return self.A.shape[0]

    def step(self, x, u):
        """One step of the linearised model, ``A x + B u + c``.

        Parameters
        ----------
        x : array_like (m,)
            The state ``x(k)``.
        u : float
            The input ``u(k)``.

        Returns
        -------
        ndarray (m,)
            ``x(k+1)`` of the linearisation.

        Raises
        ------
        ValueError
            If ``x`` is not ``m`` finite numbers or ``u`` not one finite number.
        """
        return self._step(as_state(x, self.m, "x"), as_scalar(u, "u"))

    def _step(self, x, u):
        """:meth:`step` on a checked state and input (the prediction's path)."""
        return self.A @ x + self.B * u + self.c

    def as_model(self, name=None):
        """The linearisation as an :class:`nmpc_teach.Model` (``f = c``, ``G = A``, ``b = B``).

        Running our own ``NMPC`` on it separates the two causes of a difference to the
        NMPC on the nonlinear model: the linear model, and the solver.

        Parameters
        ----------
        name : str, optional
            The model's name (default: names the operating state).

        Returns
        -------
        Model
            With the constant Jacobian ``(A, B)``.
        """
        A, B, c = self.A, self.B, self.c
        return Model(lambda x: c, lambda x: A, lambda x: B, self.C, m=self.m,
                     jacobian=lambda x, u: (A, B),
                     name=name or f"linearised at x={np.round(self.x_op, 3).tolist()}")


def as_iosystem(model: Model, name="plant"):
    """A :class:`Model` as a discrete-time ``control.NonlinearIOSystem`` (``dt=True``).

    Parameters
    ----------
    model : Model
        The model; its ``step`` is the update, ``output`` the output (one input, one
        output).
    name : str
        The system's name in python-control.

    Returns
    -------
    control.NonlinearIOSystem

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`~nmpc_teach.Model`.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")

    def update(t, x, u, params):
        return model.step(x, float(np.reshape(u, -1)[0]))

    def output(t, x, u, params):
        return np.array([model.output(x)])

    return control.NonlinearIOSystem(update, output, states=model.m, inputs=1, outputs=1,
                                     dt=True, name=name)


def linearize(model: Model, x_op=None, u_op=0.0):
    """Linearise ``model`` at ``(x_op, u_op)`` with ``control.linearize``.

    Parameters
    ----------
    model : Model
        The model to linearise.
    x_op : array_like (m,), optional
        The operating state (default: the origin).
    u_op : float
        The operating input.

    Returns
    -------
    Linearization

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`~nmpc_teach.Model`, ``x_op`` not ``m`` finite numbers
        or ``u_op`` not one finite number.

    Notes
    -----
    ``control.linearize`` uses one-sided finite differences (step ``1e-6``); on a linear
    model they are exact up to rounding, on the examples they agree with
    :meth:`Model.jacobian` to about ``1e-6``.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
    x_op = np.zeros(model.m) if x_op is None else as_state(x_op, model.m, "x_op")
    u_op = as_scalar(u_op, "u_op")
    sys = control.linearize(as_iosystem(model), x_op, [u_op])
    A = np.asarray(sys.A, float)
    B = np.asarray(sys.B, float).reshape(-1)
    C = np.asarray(sys.C, float).reshape(-1)
    c = model.step(x_op, u_op) - A @ x_op - B * u_op
    return Linearization(A, B, C, c, x_op, u_op, sys)


def operating_point(model: Model, y_op, x_guess=None, u_guess=0.0):
    """The equilibrium ``x = step(x, u)`` with output ``C x = y_op``, found by Newton (scipy).

    Parameters
    ----------
    model : Model
        The model whose equilibrium is sought.
    y_op : float
        The output to hold.
    x_guess : array_like (m,), optional
        Start of the search (default: ``y_op`` times ``C`` — the output set, the rest 0);
        models with several equilibria (Example 2) return the one found from it.
    u_guess : float
        Start of the search for the input.

    Returns
    -------
    x_op : ndarray (m,)
        The equilibrium state.
    u_op : float
        The input that holds it.

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`~nmpc_teach.Model`, ``y_op``/``u_guess`` not one
        finite number, ``x_guess`` not ``m`` finite numbers, or when no equilibrium is
        found near the guess.
    """
    from scipy.optimize import fsolve

    if not isinstance(model, Model):
        raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
    y_op = as_scalar(y_op, "y_op")
    u_guess = as_scalar(u_guess, "u_guess")
    m = model.m
    x0 = y_op * model.C / max(float(model.C @ model.C), 1e-300) if x_guess is None \
        else as_state(x_guess, m, "x_guess")

    def residual(v):
        x, u = v[:m], v[m]
        return np.append(model.step(x, u) - x, model.output(x) - y_op)

    sol, info, ok, msg = fsolve(residual, np.append(x0, float(u_guess)), full_output=True, xtol=1e-12)
    if ok != 1 or np.max(np.abs(residual(sol))) > 1e-8:
        raise ValueError(f"no equilibrium with output y_op={y_op!r} found from x_guess={x0!r}: {msg}")
    return sol[:m], float(sol[m])


# -- 2. velocity form ------------------------------------------------------------------
def velocity_form(lin: Linearization, name="velocity"):
    """The velocity form of a linearisation, with a clock, as a ``NonlinearIOSystem``.

    State ``z = [x; u(k−1); i]`` (m + 2), input ``Δu``, output ``[y(k+i+1); u(k+i)]``::

        u  = u(k−1) + Δu
        x+ = A x + B u + c,    u(k−1)+ = u,    i+ = i + 1.

    Parameters
    ----------
    lin : Linearization
        The model ``x(k+1) = A x + B u + c``, ``y = C x`` (:func:`linearize`).
    name : str
        The system's name in python-control.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Discrete time, ``dt=True``.
    M, o : ndarray (2, m+3), ndarray (2,)
        The output as an affine map of ``[z; Δu]``: ``[y_next; u] = M [z; Δu] + o``
        (used for the range constraints, which python-control stacks over the time points).

    Raises
    ------
    ValueError
        If ``lin`` is not a :class:`Linearization`.
    """
    if not isinstance(lin, Linearization):
        raise ValueError(f"lin must be a Linearization (see linearize), got {type(lin).__name__}")
    A, B, C, c, m = lin.A, lin.B, lin.C, lin.c, lin.m

    def update(t, z, v, params):
        x, up = z[:m], z[m]
        u = up + v[0]
        return np.concatenate([A @ x + B * u + c, [u, z[m + 1] + 1.0]])

    def output(t, z, v, params):
        x, up = z[:m], z[m]
        u = up + v[0]
        return np.array([C @ (A @ x + B * u + c), u])

    M = np.zeros((2, m + 3))
    M[0, :m] = C @ A
    M[0, m] = C @ B
    M[0, m + 2] = C @ B
    M[1, m] = 1.0
    M[1, m + 2] = 1.0
    o = np.array([C @ c, 0.0])
    sys = control.NonlinearIOSystem(update, output, states=m + 2, inputs=1, outputs=2,
                                    dt=True, name=name)
    return sys, M, o


# -- 3. move blocking ------------------------------------------------------------------
class MoveBlocking(BasisFamily):
    """Indicator basis of the first ``Hu`` time points: ``φ_j(i) = [i = j]``, ``j < Hu``.

    With this basis python-control's unknowns are ``Δu(k) ... Δu(k+Hu−1)`` and the input
    is ``Δu = 0`` at ``i ≥ Hu``: the paper's control horizon, eq. (4).

    Parameters
    ----------
    Hu : int
        The control horizon: the number of basis functions (free moves).

    Raises
    ------
    ValueError
        If ``Hu`` is not an integer ≥ 1.
    """

    def __init__(self, Hu):
        super().__init__(as_int(Hu, "Hu", minimum=1))

    def eval_deriv(self, i, k, t, var=None):
        """The ``k``-th derivative of ``φ_i`` at time point ``t``: ``[t = i]`` for k = 0, else 0.

        Parameters
        ----------
        i : int
            The basis function (the move ``Δu(k+i)``).
        k : int
            The derivative order (python-control's ``BasisFamily`` protocol).
        t : float
            The time point (an integer here, ``dt=True``).
        var : int, optional
            The variable (unused: one input).

        Returns
        -------
        float
        """
        if k != 0:
            return 0.0
        return 1.0 if int(round(float(t))) == int(i) else 0.0


def _diagonal(W, name):
    if not np.allclose(W, np.diag(np.diag(W))):
        raise ValueError(f"LinearMPC needs a diagonal {name} (python-control's cost is a sum of "
                         f"stage costs); got {W!r}")
    return np.diag(W).copy()


# -- 4. the controller -----------------------------------------------------------------
class LinearMPC(RecedingHorizonController):
    """Linear MPC with python-control's ``OptimalControlProblem`` (SLSQP), velocity form.

    Parameters
    ----------
    model : Model
        The model to linearise (see :func:`linearize`).
    settings : MPCSettings
        The same settings as :class:`nmpc_teach.NMPC`: ``Hp ≥ 2``, ``Hu``, ``Q``, ``R`` (both
        diagonal), range constraints, ``apply_moves``, ``on_infeasible``. ``soft_output``
        is not supported (ValueError); ``method`` and ``solver`` are ignored.
    x_op : array_like (m,), optional
        Linearisation state (default: the origin).
    u_op : float
        Linearisation input.
    ftol : float
        SLSQP's ``ftol``, an absolute tolerance on the cost (relative with
        ``scale_cost=True``; see the module notes).
    maxiter : int
        SLSQP's iteration limit.
    warm_start : bool
        Start SLSQP from the previous plan shifted by one step (else from ΔU = 0).
    scale_cost : bool
        Divide the cost by ``1 + V(ΔU=0)`` (the cost of holding the input) so that ``ftol``
        acts as a relative tolerance; False gives python-control's plain cost.
    constraint_tol : float
        A returned plan violating a range constraint by more than this is rejected
        (status ``"constraint-violation"``, input held).

    Raises
    ------
    ValueError
        Settings LinearMPC refuses: ``Hp = 1`` (python-control's simulation over a single
        time point fails), ``soft_output=True`` (hard output constraints only), a
        non-diagonal ``Q`` or ``R``; and, named, ``settings`` that is not an
        :class:`~nmpc_teach.MPCSettings`, ``model`` that is not a
        :class:`~nmpc_teach.Model`, ``x_op``/``u_op`` of the wrong shape or not finite,
        ``ftol`` not a positive finite number, ``maxiter`` not an integer ≥ 1,
        ``constraint_tol`` negative or not a number, ``warm_start``/``scale_cost`` not
        bools.

    Attributes
    ----------
    lin : Linearization
        The model the controller predicts with.
    ocp : control.optimal.OptimalControlProblem
        The problem over the time points ``0 ... Hp−1``, built once.
    last : control.optimal.OptimalControlResult or None
        The last solve's result (``.success``, ``.message``, ``.nit``, ``.nfev``).
    solve_times : list of float
        Wall time of each ``compute_trajectory`` call, in seconds.
    """

    label = "python-control MPC"

    def __init__(self, model: Model, settings: MPCSettings, x_op=None, u_op=0.0, ftol=1e-10,
                 maxiter=200, warm_start=True, constraint_tol=1e-6, scale_cost=False):
        super().__init__(model, settings)
        if settings.Hp < 2:
            raise ValueError(f"LinearMPC needs Hp ≥ 2 (python-control's simulation over a single time "
                             f"point fails with an IndexError), got Hp={settings.Hp}")
        if settings.soft_output:
            raise ValueError("LinearMPC supports hard output constraints only (soft_output=True given)")
        ftol = as_real(ftol, "ftol", positive=True)
        maxiter = as_int(maxiter, "maxiter", minimum=1)
        constraint_tol = as_real(constraint_tol, "constraint_tol", minimum=0.0)
        self.lin = linearize(model, x_op, u_op)
        self.ftol, self.maxiter = ftol, maxiter
        self.warm_start = as_bool(warm_start, "warm_start")
        self.scale_cost = as_bool(scale_cost, "scale_cost")
        self.constraint_tol = constraint_tol
        self.q = _diagonal(settings.Qm, "Q")
        self.rho = np.concatenate([_diagonal(settings.Rm, "R"), np.zeros(settings.Hp - settings.Hu)])
        self.last = None
        self.solve_times = []
        self._guess = np.zeros(settings.Hu)
        self._ref = np.zeros(settings.Hp)
        self._scale = 1.0
        self._build()

    def reset(self):
        """Forget the stored plan and the warm start."""
        super().reset()
        self._guess = np.zeros(self.Hu)

    def _bounds(self):
        s = self.settings
        lo = np.array([s.y_min, s.u_min], dtype=float)
        hi = np.array([s.y_max, s.u_max], dtype=float)
        lo[np.isnan(lo)] = -np.inf
        hi[np.isnan(hi)] = np.inf
        return lo, hi

    def _build(self):
        s = self.settings
        m = self.lin.m
        self.sys, M, o = velocity_form(self.lin)
        self._M, self._o = M, o
        lin, q, rho = self.lin, self.q, self.rho

        def stage_cost(z, v):
            i = int(round(z[m + 1]))
            u = z[m] + v[0]
            e = lin.C @ (lin.A @ z[:m] + lin.B * u + lin.c) - self._ref[i]
            return (q[i] * e * e + rho[i] * v[0] * v[0]) / self._scale

        cons = []
        lo, hi = self._bounds()
        keep = np.isfinite(lo) | np.isfinite(hi)
        if keep.any():
            cons.append(LinearConstraint(M[keep], (lo - o)[keep], (hi - o)[keep]))
        if s.du_min is not None or s.du_max is not None:
            cons.append(control.optimal.input_range_constraint(
                self.sys, [-np.inf if s.du_min is None else s.du_min],
                [np.inf if s.du_max is None else s.du_max]))
        self.timepts = np.arange(s.Hp)
        self.ocp = control.optimal.OptimalControlProblem(
            self.sys, self.timepts, stage_cost, trajectory_constraints=cons,
            terminal_cost=stage_cost, basis=MoveBlocking(s.Hu), minimize_method="SLSQP",
            minimize_options={"ftol": self.ftol, "maxiter": self.maxiter})

    # -- prediction and checks -------------------------------------------------------------
    def predict_outputs(self, x, u_prev, dU):
        """``y(k+1) ... y(k+Hp)`` of the linearised model for a plan, as in eq. (6).

        Parameters
        ----------
        x : array_like (m,)
            The state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        dU : array_like (Hu,)
            The moves ``Δu(k) ... Δu(k+Hu−1)``; inputs are held after ``Hu`` (eq. 3-4).

        Returns
        -------
        ndarray (Hp,)

        Raises
        ------
        ValueError
            If ``x`` is not ``m`` finite numbers, ``u_prev`` not one, or ``dU`` not ``Hu``.
        """
        return self._predict_outputs(*self._check_plan(x, u_prev, dU))

    def _check_plan(self, x, u_prev, dU):
        """``(x, u_prev, dU)`` of the public plan methods, checked: ``(m,)``, a float, ``(Hu,)``."""
        x = as_state(x, self.lin.m, "x")
        u_prev = as_scalar(u_prev, "u_prev")
        try:
            dU = np.asarray(dU, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"dU must be Hu={self.Hu} finite moves, got {dU!r}") from None
        if dU.shape != (self.Hu,) or not np.all(np.isfinite(dU)):
            raise ValueError(f"dU must be Hu={self.Hu} finite moves, got {dU!r}")
        return x, u_prev, dU

    def _predict_outputs(self, x, u_prev, dU):
        U = u_prev + input_map(self.Hp, self.Hu) @ dU   # eq. (3)-(4)
        xs, ys = x, np.empty(self.Hp)
        step, C = self.lin._step, self.lin.C
        for j in range(self.Hp):
            xs = step(xs, U[j])
            ys[j] = C @ xs
        return ys

    def violation(self, x, u_prev, dU):
        """Largest violation of the range constraints (8)-(10) by a plan, predicted.

        Parameters
        ----------
        x : array_like (m,)
            The state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        dU : array_like (Hu,)
            The plan.

        Returns
        -------
        float
            ``max(0, worst bound excess)`` over ``U``, ``ΔU`` and the predicted ``Y``.

        Raises
        ------
        ValueError
            As :meth:`predict_outputs`.
        """
        return self._violation(*self._check_plan(x, u_prev, dU))

    def _violation(self, x, u_prev, dU):
        s = self.settings
        U = u_prev + np.cumsum(dU)
        Y = self._predict_outputs(x, u_prev, dU)
        worst = 0.0
        for v, lo, hi in ((U, s.u_min, s.u_max), (dU, s.du_min, s.du_max), (Y, s.y_min, s.y_max)):
            if lo is not None:
                worst = max(worst, float(np.max(lo - v)))
            if hi is not None:
                worst = max(worst, float(np.max(v - hi)))
        return worst

    def cost(self, x, u_prev, reference, dU):
        """V(k) of eq. (7) for a plan, with the linearised model.

        Parameters
        ----------
        x : array_like (m,)
            The state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        reference : array_like (Hp,)
            Υ = ``r(k+1) ... r(k+Hp)``.
        dU : array_like (Hu,)
            The plan.

        Returns
        -------
        float

        Raises
        ------
        ValueError
            As :meth:`predict_outputs`, or ``reference`` not ``Hp`` finite values.
        """
        x, u_prev, dU = self._check_plan(x, u_prev, dU)
        return self._cost(x, u_prev, self.reference_vector(reference), dU)

    def _cost(self, x, u_prev, reference, dU):
        e = self._predict_outputs(x, u_prev, dU) - reference
        return float(e @ (self.q * e) + dU @ (self.rho[:self.Hu] * dU))

    # -- one solve -----------------------------------------------------------------------
    def solve(self, x, u_prev, reference):
        """Solve the OCP once with SLSQP; never raises on failure.

        Parameters
        ----------
        x : ndarray (m,)
            The state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        reference : ndarray (Hp,)
            ``r(k+1) ... r(k+Hp)``.

        Returns
        -------
        dU : ndarray (Hu,) or None
            The plan, or None when SLSQP failed, returned non-finite values or a plan
            violating the range constraints by more than ``constraint_tol``.
        status : str
            ``"optimal"``, ``"failed: <SLSQP message>"``, ``"failed: non-finite plan"`` or
            ``"constraint-violation"``.

        Raises
        ------
        ValueError
            If ``x`` is not ``m`` finite numbers, ``u_prev`` not one, or ``reference`` not
            ``Hp`` finite values (bad input is refused; only a failed solve is reported).
        """
        x = as_state(x, self.lin.m, "x")
        return self._solve(x, as_scalar(u_prev, "u_prev"), self.reference_vector(reference))

    def _solve(self, x, u_prev, reference):
        """:meth:`solve` on checked arguments."""
        z0 = np.concatenate([x, [u_prev, 0.0]])
        self._ref = reference
        self._scale = 1.0
        if self.scale_cost:
            self._scale = 1.0 + self._cost(x, u_prev, reference, np.zeros(self.Hu))
        guess = np.zeros((1, self.Hp))
        guess[0, :self.Hu] = self._guess if self.warm_start else 0.0
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = self.ocp.compute_trajectory(z0, initial_guess=guess, print_summary=False)
        self.solve_times.append(time.perf_counter() - t0)
        for w in caught:   # re-issue anything that is not the failure warning we handle
            if FAILED_WARNING not in str(w.message):
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        self.last = res
        inputs = np.asarray(res.inputs, float).reshape(-1)
        dU = inputs[:self.Hu]
        if not res.success:
            return None, f"failed: {res.message}"
        if not np.all(np.isfinite(dU)):
            return None, "failed: non-finite plan"
        if self._violation(x, u_prev, dU) > self.constraint_tol:
            return None, "constraint-violation"
        return dU.copy(), "optimal"

    def step_model(self, model):
        """The model a step predicts with: always the fixed linearisation's source model.

        Parameters
        ----------
        model : None
            Must be None: this controller predicts with its fixed linearisation, so
            Section IV's corrected model cannot be used.

        Returns
        -------
        Model
            ``self.model``.

        Raises
        ------
        ValueError
            If ``model`` is given.
        """
        if model is not None:
            raise ValueError("LinearMPC predicts with its fixed linearisation; model= (a corrected "
                             "model, Section IV) is not supported")
        return self.model

    def optimize(self, x, u_prev, reference, model):
        """One SLSQP solve of the velocity-form OCP, warm-started from the last plan.

        ``status`` is ``"optimal"``, ``"failed: <SLSQP message>"`` or
        ``"constraint-violation"`` (see :meth:`solve`); a failure also forgets the warm start.

        Parameters
        ----------
        x : ndarray (m,)
            The checked state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        reference : ndarray (Hp,)
            The checked ``r(k+1) ... r(k+Hp)``.
        model : Model
            Not used (the controller predicts with ``self.lin``).

        Returns
        -------
        nmpc_teach.controller.Solution
        """
        dU, status = self._solve(x, u_prev, reference)
        if dU is None:
            self._guess = np.zeros(self.Hu)
            zero = np.zeros(self.Hu)
            return Solution(None, status, self._predict_outputs(x, u_prev, zero))
        self._guess = np.append(dU[1:], 0.0)
        return Solution(dU, status, self._predict_outputs(x, u_prev, dU),
                        self._cost(x, u_prev, reference, dU))


def naive_output_constraint_solve(model: Model, settings: MPCSettings, x, u_prev=0.0, reference=0.0):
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
        ``res.success`` of python-control (the failure warning is caught).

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
        raise ValueError(f"reference must be a number or an array of numbers, got {reference!r}") from None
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
        minimize_method="SLSQP")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=FAILED_WARNING)
        res = ocp.compute_trajectory(np.append(x, u_prev), print_summary=False)
    return bool(res.success)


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
        The settings of both controllers (see :class:`LinearMPC` for the restrictions).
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
    worst : float
        ``max |ΔU_pc − ΔU_ours| / max(1, |ΔU_ours|)`` over the solved points.
    ms_pc, ms_ours : float
        Mean wall time of one ``step`` of each, in ms, measured here.
    solved : int
        Points solved by both.

    Raises
    ------
    ValueError
        If ``n`` is not an integer ≥ 1 or ``scale`` not a finite number ≥ 0 (and as
        :class:`LinearMPC` for ``model``, ``settings`` and ``ftol``).
    """
    n = as_int(n, "n", minimum=1)
    scale = as_real(scale, "scale", minimum=0.0)
    ours = NMPCType(model, settings)
    pc = LinearMPC(model, settings, ftol=ftol, warm_start=False)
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
    return worst, 1e3 * t_pc / n, 1e3 * t_ours / n, solved


class Timed:
    """Wrap a controller and time its ``step`` calls (the loop's plant and bookkeeping excluded).

    Parameters
    ----------
    controller : NMPC or LinearMPC
        Any object with ``step(x, u_prev, reference, model=None)``, ``Hp`` and ``model``.

    Attributes
    ----------
    times : list of float
        Wall time of each ``step`` call, in seconds.

    Raises
    ------
    ValueError
        If ``controller`` has no ``step`` method.
    """

    def __init__(self, controller):
        if not callable(getattr(controller, "step", None)):
            raise ValueError(f"controller must have step(x, u_prev, reference, model=None), got {controller!r}")
        self.controller = controller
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
        """Forget the times, and reset the wrapped controller if it can be."""
        self.times = []
        if hasattr(self.controller, "reset"):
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


def compare_controllers(plant, controllers, reference, steps, x0, u0=0.0, y_min=None, y_max=None,
                        u_min=None, u_max=None, start=0):
    """Run each controller on the same plant and tabulate the numbers of notebook 07.

    Parameters
    ----------
    plant : Model or callable
        The plant, ``plant(x, u, k)`` or a model (see :func:`nmpc_teach.simulate`).
    controllers : dict of str to controller
        Name -> a controller with the ``step`` protocol (``NMPC``, ``LinearMPC``).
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

    Returns
    -------
    rows : list of dict
        Per controller: ``name``, ``rms_error``, ``max_error`` (over ``start ...``),
        ``y_violation``, ``u_violation`` (largest, over the whole run; NaN without bounds),
        ``steps_not_ok``,
        ``ms_per_step`` (mean wall time of the controller's ``step``, measured in this run).
    results : dict of str to SimulationResult

    Raises
    ------
    ValueError
        Before any run: if ``controllers`` is not a non-empty dict of objects with a
        ``step`` method, or ``start`` is not an integer with ``0 ≤ start < steps``; and as
        :func:`nmpc_teach.simulate` for the rest.
    """
    from .simulation import simulate
    if not isinstance(controllers, dict) or not controllers:
        raise ValueError(f"controllers must be a non-empty dict name -> controller, got {controllers!r}")
    for name, ctrl in controllers.items():
        if not callable(getattr(ctrl, "step", None)):
            raise ValueError(f"controllers[{name!r}] must have step(x, u_prev, reference, model=None), "
                             f"got {ctrl!r}")
    steps = as_int(steps, "steps", minimum=1)
    start = as_int(start, "start", minimum=0, maximum=steps - 1)
    rows, results = [], {}
    for name, ctrl in controllers.items():
        timed = Timed(ctrl)
        timed.reset()
        res = simulate(plant, timed, reference, steps, x0, u0)
        results[name] = res
        rows.append({
            "name": name,
            "rms_error": res.rms_error(start),
            "max_error": res.max_error(start),
            "y_violation": (res.violation(y_min, y_max, "y")
                            if y_min is not None or y_max is not None else float("nan")),
            "u_violation": (res.violation(u_min, u_max, "u")
                            if u_min is not None or u_max is not None else float("nan")),
            "steps_not_ok": int(np.sum(~res.ok)),
            "ms_per_step": timed.ms_per_step,
        })
    return rows, results


def _controllers(model, settings, x_op, u_op, ftol):
    return {
        "NMPC (ours)": NMPCType(model, settings),
        "linear @ origin": LinearMPC(model, settings, ftol=ftol),
        "linear @ op. point": LinearMPC(model, settings, x_op=x_op, u_op=u_op, ftol=ftol),
    }


def example1_comparison(steps, theta0=2.0, amplitude=4.0, Hp=20, Hu=2, Q=1000.0, R=100.0, ftol=1e-10):
    """Example 1 at large angles: NMPC against the linear MPC at the origin and at ``theta0``.

    The robot (14) (``ts = 0.01``) is the plant and the prediction model (full-state
    feedback), so the only difference between the controllers is the linearisation. It
    starts at rest at the link angle ``theta0`` (held by its gravity torque,
    :func:`~nmpc_teach.examples.robot_equilibrium`) and tracks ``theta0`` plus the paper's
    filtered square wave of ``amplitude`` (plateaus at ``theta0 ± amplitude/8``).

    ``Hp = 20`` replaces the paper's ``Hp = 3``: at ``Hp = 3`` the input reaches the link only
    through ``ts³ c5 c10`` and the unconstrained loop's spectral radius is 0.99997 (see
    :func:`~nmpc_teach.examples.closed_loop_spectral_radius`), so nobody tracks anything in a
    short run. The weights are the paper's.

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

    Returns
    -------
    rows, results : see :func:`compare_controllers`
    """
    from .examples import flexible_joint_robot, robot_equilibrium, robot_reference, robot_settings
    model = flexible_joint_robot(0.01)
    settings = robot_settings(Hp=Hp, Hu=Hu, Q=Q, R=R)
    x_op, u_op = robot_equilibrium(theta0)
    ref = float(theta0) + robot_reference(steps, 0.01, amplitude=amplitude, extra=Hp + 1)
    return compare_controllers(model, _controllers(model, settings, x_op, u_op, ftol), ref, steps,
                               x_op, u_op)


def example2_comparison(steps, case="output", y_op=0.5, amplitude=1.0, Hp=3, Hu=2, ftol=1e-10,
                        plant=None):
    """Example 2: NMPC against the linear MPC at the origin and at the equilibrium ``y = y_op``.

    The model (15) is the plant (unless ``plant`` is given) and the prediction model, with
    the paper's settings of ``case`` (:func:`~nmpc_teach.examples.ge_li_lee_settings`), the
    reference ``amplitude · y_d(k)`` and ``x(0) = (0.1, 0.1)``.

    Parameters
    ----------
    steps : int
        Length of each run.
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

    Returns
    -------
    rows, results : see :func:`compare_controllers`

    Raises
    ------
    ValueError
        If ``amplitude`` or ``y_op`` is not a finite number, ``case`` is unknown, the
        horizons or ``ftol`` are bad (see :class:`LinearMPC`), or ``plant`` is not callable.
    """
    from .examples import GE_LI_LEE_X0, ge_li_lee_model, ge_li_lee_reference, ge_li_lee_settings
    model = ge_li_lee_model()
    settings = ge_li_lee_settings(case, Hp=Hp, Hu=Hu)
    x_op, u_op = operating_point(model, y_op, x_guess=[0.0, y_op])
    amp = as_real(amplitude, "amplitude")
    return compare_controllers(model if plant is None else plant,
                               _controllers(model, settings, x_op, u_op, ftol),
                               lambda k: amp * ge_li_lee_reference(k), steps, GE_LI_LEE_X0,
                               y_min=settings.y_min, y_max=settings.y_max,
                               u_min=settings.u_min, u_max=settings.u_max)


def format_table(rows_by_example):
    """The comparison as a fixed-width text table.

    Parameters
    ----------
    rows_by_example : dict of str to list of dict
        Example name -> the ``rows`` of :func:`compare_controllers`.

    Returns
    -------
    str
        One line per example and controller.
    """
    head = (f"{'example':<26s}{'controller':<20s}{'rms err':>9s}{'max err':>9s}{'y viol':>9s}"
            f"{'u viol':>8s}{'failed':>7s}{'ms/step':>9s}")
    lines = [head, "-" * len(head)]

    def viol(v, w, d):
        return f"{'-':>{w}s}" if not np.isfinite(v) else f"{v:{w}.{d}f}"

    for ex, rows in rows_by_example.items():
        for r in rows:
            lines.append(f"{ex:<26s}{r['name']:<20s}{r['rms_error']:9.4f}{r['max_error']:9.4f}"
                         f"{viol(r['y_violation'], 9, 4)}{viol(r['u_violation'], 8, 3)}"
                         f"{r['steps_not_ok']:7d}{r['ms_per_step']:9.2f}")
    return "\n".join(lines)


_STYLES = {"NMPC (ours)": "C0-", "linear @ origin": "C3--", "linear @ op. point": "C2-."}


def draw_comparison(axes, panels):
    """Notebook 07's figure: outputs (top row) and inputs (bottom row) of each controller.

    Parameters
    ----------
    axes : ndarray of matplotlib Axes, shape (2, n)
        One column per panel.
    panels : list of (runs, title, bounds)
        ``runs`` maps a controller's name to its :class:`~nmpc_teach.SimulationResult`
        (as returned by :func:`example1_comparison` / :func:`example2_comparison`);
        ``bounds`` is ``None`` or the output bounds ``(y_min, y_max)`` to draw.
    """
    for col, (runs, title, bounds) in enumerate(panels):
        top, bottom = axes[0, col], axes[1, col]
        top.plot(next(iter(runs.values())).r, "k:", label="reference")
        for name, res in runs.items():
            style = _STYLES.get(name, "-")
            top.plot(res.y, style, label=name)
            bottom.step(np.arange(res.u.size), res.u, style, where="post", label=name)
        for b in bounds or ():
            top.axhline(b, color="0.5", lw=0.8)
        top.set_title(title)
        top.set_ylabel("y")
        bottom.set_ylabel("u")
        bottom.set_xlabel("k")
    axes[0, 0].legend(fontsize=8)
