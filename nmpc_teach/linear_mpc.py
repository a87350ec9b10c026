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
* **The SLSQP tolerance**: ``ftol`` is an absolute tolerance on the cost, so we divide the
  cost by a scale (the cost of holding the input, plus one) to make it relative; the
  returned ΔU agrees with the exact QP to about ``sqrt(ftol)`` (see the tests).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import control
import numpy as np
from control.flatsys import BasisFamily
from scipy.optimize import LinearConstraint

from .controller import StepResult
from .models import Model, _as_scalar, as_state
from .settings import MPCSettings

__all__ = ["Linearization", "linearize", "velocity_form", "MoveBlocking", "LinearMPC",
           "naive_output_constraint_solve", "compare_controllers", "FAILED_WARNING"]

FAILED_WARNING = "unable to solve optimal control problem"


# -- 1. linearisation ------------------------------------------------------------------
@dataclass(frozen=True)
class Linearization:
    """The first-order model ``x(k+1) = A x + B u + c``, ``y = C x`` at ``(x_op, u_op)``.

    Attributes
    ----------
    A : ndarray (m, m)
    B : ndarray (m,)
    C : ndarray (m,)
    c : ndarray (m,)
        The affine term ``step(x_op, u_op) − A x_op − B u_op`` (zero at an equilibrium of a
        linear model's origin).
    x_op : ndarray (m,)
    u_op : float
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
        return self.A.shape[0]

    def step(self, x, u):
        """One step of the linearised model."""
        return self.A @ np.asarray(x, float) + self.B * float(u) + self.c

    def as_model(self, name=None):
        """The linearisation as an :class:`nmpc_teach.Model` (``f = c``, ``G = A``, ``b = B``).

        Running our own ``NMPC`` on it separates the two causes of a difference to the
        NMPC on the nonlinear model: the linear model, and the solver.
        """
        A, B, c = self.A, self.B, self.c
        return Model(lambda x: c, lambda x: A, lambda x: B, self.C, m=self.m,
                     jacobian=lambda x, u: (A, B),
                     name=name or f"linearised at x={np.round(self.x_op, 3).tolist()}")


def as_iosystem(model: Model, name="plant"):
    """A :class:`Model` as a discrete-time ``control.NonlinearIOSystem`` (``dt=True``)."""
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
    x_op : array_like (m,), optional
        The operating state (default: the origin).
    u_op : float
        The operating input.

    Returns
    -------
    Linearization

    Notes
    -----
    ``control.linearize`` uses one-sided finite differences (step ``1e-6``); on a linear
    model they are exact up to rounding, on the examples they agree with
    :meth:`Model.jacobian` to about ``1e-6``.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
    x_op = np.zeros(model.m) if x_op is None else as_state(x_op, model.m, "x_op")
    u_op = _as_scalar(u_op, "u_op")
    sys = control.linearize(as_iosystem(model), x_op, [u_op])
    A = np.asarray(sys.A, float)
    B = np.asarray(sys.B, float).reshape(-1)
    C = np.asarray(sys.C, float).reshape(-1)
    c = model.step(x_op, u_op) - A @ x_op - B * u_op
    return Linearization(A, B, C, c, x_op, u_op, sys)


# -- 2. velocity form ------------------------------------------------------------------
def velocity_form(lin: Linearization, name="velocity"):
    """The velocity form of a linearisation, with a clock, as a ``NonlinearIOSystem``.

    State ``z = [x; u(k−1); i]`` (m + 2), input ``Δu``, output ``[y(k+i+1); u(k+i)]``::

        u  = u(k−1) + Δu
        x+ = A x + B u + c,    u(k−1)+ = u,    i+ = i + 1.

    Returns
    -------
    sys : control.NonlinearIOSystem
        Discrete time, ``dt=True``.
    M, o : ndarray (2, m+3), ndarray (2,)
        The output as an affine map of ``[z; Δu]``: ``[y_next; u] = M [z; Δu] + o``
        (used for the range constraints, which python-control stacks over the time points).
    """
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
    """

    def __init__(self, Hu):
        super().__init__(int(Hu))

    def eval_deriv(self, i, k, t, var=None):
        if k != 0:
            return 0.0
        return 1.0 if int(round(float(t))) == int(i) else 0.0


def _diagonal(W, name):
    if not np.allclose(W, np.diag(np.diag(W))):
        raise ValueError(f"LinearMPC needs a diagonal {name} (python-control's cost is a sum of "
                         f"stage costs); got {W!r}")
    return np.diag(W).copy()


# -- 4. the controller -----------------------------------------------------------------
class LinearMPC:
    """Linear MPC with python-control's ``OptimalControlProblem`` (SLSQP), velocity form.

    Parameters
    ----------
    model : Model
        The model to linearise (see :func:`linearize`).
    settings : MPCSettings
        The same settings as :class:`nmpc_teach.NMPC`: ``Hp``, ``Hu``, ``Q``, ``R`` (both
        diagonal), range constraints, ``apply_moves``, ``on_infeasible``. ``soft_output``
        is not supported (ValueError); ``method`` and ``solver`` are ignored.
    x_op : array_like (m,), optional
        Linearisation state (default: the origin).
    u_op : float
        Linearisation input.
    ftol : float
        SLSQP's ``ftol`` on the scaled cost (see the module notes).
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

    Attributes
    ----------
    lin : Linearization
    ocp : control.optimal.OptimalControlProblem
    last : control.optimal.OptimalControlResult or None
        The last solve's result (``.success``, ``.message``, ``.nit``, ``.nfev``).
    solve_times : list of float
        Wall time of each ``compute_trajectory`` call, in seconds.
    """

    def __init__(self, model: Model, settings: MPCSettings, x_op=None, u_op=0.0, ftol=1e-10,
                 maxiter=200, warm_start=True, constraint_tol=1e-6, scale_cost=True):
        if not isinstance(settings, MPCSettings):
            raise ValueError(f"settings must be an MPCSettings, got {type(settings).__name__}")
        if settings.soft_output:
            raise ValueError("LinearMPC supports hard output constraints only (soft_output=True given)")
        if not (np.isfinite(ftol) and ftol > 0):
            raise ValueError(f"ftol must be a positive number, got {ftol!r}")
        if isinstance(maxiter, bool) or int(maxiter) != maxiter or int(maxiter) < 1:
            raise ValueError(f"maxiter must be a positive integer, got {maxiter!r}")
        if not (np.isfinite(constraint_tol) and constraint_tol >= 0):
            raise ValueError(f"constraint_tol must be ≥ 0, got {constraint_tol!r}")
        self.model = model
        self.settings = settings
        self.lin = linearize(model, x_op, u_op)
        self.ftol, self.maxiter = float(ftol), int(maxiter)
        self.warm_start = bool(warm_start)
        self.scale_cost = bool(scale_cost)
        self.constraint_tol = float(constraint_tol)
        self.q = _diagonal(settings.Qm, "Q")
        self.rho = np.concatenate([_diagonal(settings.Rm, "R"), np.zeros(settings.Hp - settings.Hu)])
        self.last = None
        self.solve_times = []
        self._plan = []
        self._guess = np.zeros(settings.Hu)
        self._ref = np.zeros(settings.Hp)
        self._scale = 1.0
        self._build()

    @property
    def Hp(self):
        return self.settings.Hp

    @property
    def Hu(self):
        return self.settings.Hu

    def reset(self):
        """Forget the stored plan and the warm start."""
        self._plan = []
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
        """``y(k+1) ... y(k+Hp)`` of the linearised model for a plan ``dU`` (Hu)."""
        T = np.tril(np.ones((self.Hp, self.Hu)))
        T[self.Hu:, :] = 1.0
        U = float(u_prev) + T @ np.asarray(dU, float)
        xs, ys = np.asarray(x, float), np.empty(self.Hp)
        for j in range(self.Hp):
            xs = self.lin.step(xs, U[j])
            ys[j] = self.lin.C @ xs
        return ys

    def violation(self, x, u_prev, dU):
        """Largest violation of the range constraints (8)-(10) by a plan, predicted."""
        s = self.settings
        dU = np.asarray(dU, float)
        U = float(u_prev) + np.cumsum(dU)
        Y = self.predict_outputs(x, u_prev, dU)
        worst = 0.0
        for v, lo, hi in ((U, s.u_min, s.u_max), (dU, s.du_min, s.du_max), (Y, s.y_min, s.y_max)):
            if lo is not None:
                worst = max(worst, float(np.max(lo - v)))
            if hi is not None:
                worst = max(worst, float(np.max(v - hi)))
        return worst

    def cost(self, x, u_prev, reference, dU):
        """V(k) of eq. (7) for a plan, with the linearised model."""
        dU = np.asarray(dU, float)
        e = self.predict_outputs(x, u_prev, dU) - np.asarray(reference, float)
        return float(e @ (self.q * e) + dU @ (self.rho[:self.Hu] * dU))

    # -- one solve -----------------------------------------------------------------------
    def solve(self, x, u_prev, reference):
        """Solve the OCP once. Returns ``(dU or None, status)``; never raises on failure."""
        m = self.lin.m
        z0 = np.concatenate([x, [u_prev, 0.0]])
        self._ref = reference
        self._scale = 1.0
        if self.scale_cost:
            self._scale = 1.0 + self.cost(x, u_prev, reference, np.zeros(self.Hu))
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
        if self.violation(x, u_prev, dU) > self.constraint_tol:
            return None, "constraint-violation"
        return dU.copy(), "optimal"

    def step(self, x, u_prev, reference, model=None):
        """One receding-horizon step, the protocol of :func:`nmpc_teach.simulate`.

        Parameters
        ----------
        x : array_like (m,)
            The current state.
        u_prev : float
            ``u(k−1)``.
        reference : float or array_like (Hp,)
            ``r(k+1) ... r(k+Hp)``.
        model : None
            Must be None: this controller predicts with its fixed linearisation, so
            Section IV's corrected model cannot be used (ValueError when given).

        Returns
        -------
        StepResult
            ``status`` is ``"optimal"``, ``"plan"``, ``"failed: <SLSQP message>"`` or
            ``"constraint-violation"``; on a failure ``u = u_prev`` and ``ok`` is False.
        """
        if model is not None:
            raise ValueError("LinearMPC predicts with its fixed linearisation; model= (a corrected "
                             "model, Section IV) is not supported")
        s = self.settings
        x = as_state(x, self.lin.m, "x")
        u_prev = _as_scalar(u_prev, "u_prev")
        r = np.asarray(reference, dtype=float)
        r = np.full(s.Hp, float(r)) if r.ndim == 0 else r.reshape(-1)
        if r.shape != (s.Hp,) or not np.all(np.isfinite(r)):
            raise ValueError(f"reference must be {s.Hp} finite values r(k+1)...r(k+Hp), got {reference!r}")
        if self._plan:
            du = self._plan.pop(0)
            return StepResult(u_prev + du, du, np.array([du]), np.full(s.Hp, np.nan), "plan", True)
        dU, status = self.solve(x, u_prev, r)
        if dU is None:
            if s.on_infeasible == "raise":
                raise RuntimeError(f"python-control MPC not solved: {status} at x={x!r}, u_prev={u_prev!r}")
            self._guess = np.zeros(s.Hu)
            zero = np.zeros(s.Hu)
            return StepResult(u_prev, 0.0, zero, self.predict_outputs(x, u_prev, zero), status, False)
        self._plan = [float(v) for v in dU[1:s.apply_moves]]
        self._guess = np.append(dU[1:], 0.0)
        return StepResult(u_prev + float(dU[0]), float(dU[0]), dU, self.predict_outputs(x, u_prev, dU),
                          status, True, 0.0, self.cost(x, u_prev, r, dU))


def naive_output_constraint_solve(model: Model, settings: MPCSettings, x, u_prev=0.0, reference=0.0):
    """The rough edge, shown: an output constraint on ``y = C x`` with python-control.

    Builds the velocity form *without* our next-output trick (state ``[x; u(k−1)]``,
    output ``y = C x``), puts ``output_range_constraint`` on it, and solves once from ``x``.
    Because python-control evaluates trajectory constraints at the first time point too,
    a current output outside ``[y_min, y_max]`` makes the problem infeasible whatever the
    input. Returns ``res.success`` (the warning is caught).
    """
    lin = linearize(model)
    A, B, C, c, m = lin.A, lin.B, lin.C, lin.c, lin.m

    def update(t, z, v, params):
        u = z[m] + v[0]
        return np.concatenate([A @ z[:m] + B * u + c, [u]])

    def output(t, z, v, params):
        return np.array([C @ z[:m]])

    sys = control.NonlinearIOSystem(update, output, states=m + 1, inputs=1, outputs=1, dt=True)
    ref = float(np.mean(reference))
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
        res = ocp.compute_trajectory(np.append(as_state(x, m), float(u_prev)), print_summary=False)
    return bool(res.success)


def compare_controllers(plant, controllers, reference, steps, x0, u0=0.0, y_min=None, y_max=None,
                        u_min=None, u_max=None, start=0):
    """Run each controller on the same plant and tabulate the numbers of notebook 07.

    Parameters
    ----------
    plant : Model or callable
    controllers : dict of str to controller
    reference : callable or array_like
    steps : int
    x0 : array_like
    u0 : float
    y_min, y_max, u_min, u_max : float or None
        The bounds whose violation is reported.
    start : int
        First step of the window over which errors are measured.

    Returns
    -------
    rows : list of dict
        Per controller: ``name``, ``rms_error``, ``max_error``, ``y_violation``,
        ``u_violation``, ``steps_not_ok``, ``ms_per_step`` (wall time of the whole loop
        divided by ``steps``, measured in this run).
    results : dict of str to SimulationResult
    """
    from .simulation import simulate
    rows, results = [], {}
    for name, ctrl in controllers.items():
        if hasattr(ctrl, "reset"):
            ctrl.reset()
        t0 = time.perf_counter()
        res = simulate(plant, ctrl, reference, steps, x0, u0)
        dt = (time.perf_counter() - t0) / steps
        results[name] = res
        rows.append({
            "name": name,
            "rms_error": res.rms_error(start),
            "max_error": res.max_error(start),
            "y_violation": res.violation(y_min, y_max, "y"),
            "u_violation": res.violation(u_min, u_max, "u"),
            "steps_not_ok": int(np.sum(~res.ok)),
            "ms_per_step": 1e3 * dt,
        })
    return rows, results
