"""python-control's linear MPC and the linearisation it predicts with.

The paper's problem (7)-(11) on a model linearised at an operating point,
``x(k+1) ≈ A x + B u + c``, ``y = C x`` (:func:`linearize`), solved every step by
python-control's ``control.optimal`` (SLSQP), independently of our QP
(:class:`nmpc_teach.NMPC`). python-control's stage cost ``L(z, v)`` has no term in the
input rate, so :func:`velocity_form` makes the move the input, with a clock ``i`` that
indexes the reference and the weights::

    z = [x; u(k−1); i],   v = Δu,   u = u(k−1) + Δu,   output [y(k+i+1); u(k+i)].

The output is the *next* one, so the output bounds cover ``y(k+1) ... y(k+Hp)`` and not the
current ``y(k)``. :class:`MoveBlocking` holds the input after ``Hu`` moves (eq. 4), and
:class:`LinearMPC` holds the input when a solve fails. The derivation, python-control's
rough edges and the comparison with the paper's NMPC: notebook 07
(``notebooks/07-linear-mpc-comparison.ipynb``, study
:mod:`nmpc_teach.studies.linear_comparison`).
"""

from __future__ import annotations

import time
import warnings

import control
import numpy as np
from control.flatsys import BasisFamily
from scipy.optimize import LinearConstraint

from .._checks import as_bool, as_input, as_int, as_real, as_state
from ..models import Model
from ..predictor import stacked_input_map
from ..qp import objective, range_rows
from ..settings import MPCSettings
from .base import RecedingHorizonController, Solution
from .linearization import Linearization, as_iosystem, linearize, operating_point
from .nmpc import NMPC

__all__ = ["Linearization", "as_iosystem", "linearize", "operating_point", "velocity_form",
           "MoveBlocking", "LinearMPC", "FAILED_WARNING"]

FAILED_WARNING = "unable to solve optimal control problem"
"""The text of python-control's warning on a failed solve (caught and turned into a status)."""

INITIAL_GUESSES = ("previous", "qp")
"""Where SLSQP starts: the previous plan shifted by one step (zeros without ``warm_start``), or
the paper's QP (:class:`~nmpc_teach.NMPC`, DAQP) on the same linearisation."""


# -- 2. velocity form ------------------------------------------------------------------
def velocity_form(lin: Linearization, name="velocity"):
    """The velocity form of a linearisation, with a clock, as a ``NonlinearIOSystem``.

    State ``z = [x; u(k−1); i]`` (``m + nu + 1``), input ``Δu`` (``nu``), output
    ``[y(k+i+1) (ny); u(k+i) (nu)]``::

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
    M, o : ndarray (ny+nu, m+2nu+1), ndarray (ny+nu,)
        The output as an affine map of ``[z; Δu]``: ``[y_next; u] = M [z; Δu] + o``
        (used for the range constraints, which python-control stacks over the time points).

    Raises
    ------
    ValueError
        If ``lin`` is not a :class:`Linearization`.
    """
    if not isinstance(lin, Linearization):
        raise ValueError(f"lin must be a Linearization (see linearize), got {type(lin).__name__}")
    m, nu = lin.m, lin.nu
    A, c = lin.A, lin.c
    B = lin.B.reshape(m, nu)
    C = lin.C.reshape(-1, m)
    ny = C.shape[0]

    def update(t, z, v, params):
        u = z[m:m + nu] + np.reshape(v, -1)
        return np.concatenate([A @ z[:m] + B @ u + c, u, [z[m + nu] + 1.0]])

    def output(t, z, v, params):
        u = z[m:m + nu] + np.reshape(v, -1)
        return np.concatenate([C @ (A @ z[:m] + B @ u + c), u])

    M = np.zeros((ny + nu, m + 2 * nu + 1))
    M[:ny, :m] = C @ A
    M[:ny, m:m + nu] = M[:ny, m + nu + 1:] = C @ B
    M[ny:, m:m + nu] = M[ny:, m + nu + 1:] = np.eye(nu)
    o = np.concatenate([C @ c, np.zeros(nu)])
    sys = control.NonlinearIOSystem(update, output, states=m + nu + 1, inputs=nu, outputs=ny + nu,
                                    dt=True, name=name)
    return sys, M, o


def _step_blocks(W, n, H, name):
    """The per-step blocks ``W_j`` (``n × n``) of a stacked weight with no cross-step terms
    (python-control's cost is a sum of stage costs)."""
    blocks = np.array([W[j * n:(j + 1) * n, j * n:(j + 1) * n] for j in range(H)])
    off = W - np.kron(np.eye(H), np.ones((n, n))) * W
    if np.any(off != 0):
        what = f"a diagonal {name}" if n == 1 else f"{name} without terms between steps"
        raise ValueError(f"LinearMPC needs {what} (python-control's cost is a sum of stage costs); "
                         f"got {W!r}")
    return blocks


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


def _guess_qp(lin, settings):
    """The paper's QP on the linearisation ``x+ = A x + B u + c`` (a model with constant
    coefficients, for which the paper's prediction (5) is exact): the same problem as the OCP."""
    model = Model(lin.c.copy(), lin.A, lin.B, lin.C, name="linearisation")
    return NMPC(model, settings.replace(apply_moves=1, on_infeasible="hold"))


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
        ``scale_cost=True``; see notebook 07).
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
    initial_guess : {"previous", "qp"}
        Where SLSQP starts: ``"previous"``, the previous plan shifted (or zeros, see
        ``warm_start``); ``"qp"``, the plan of the paper's QP (eq. 7 s.t. 11, DAQP) on this
        same linearisation, which is the problem's optimum, so that SLSQP only confirms it
        (python-control's own ``initial_guess``: the answer is SLSQP's, to its ``ftol``; a
        QP that finds no plan leaves the previous one). Each SLSQP iteration simulates the
        velocity form ``nu·Hu + 1`` times or more (finite differences), so fewer iterations
        is what saves time: measured on the quadruple tank (2 inputs, Hp = 30, Hu = 3),
        115 simulations in 4 steps against 839 and 6-8x less time per step, the first
        moves equal to 1e-5 (``ftol=1e-10``); see ``benchmarks/bench.py``.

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
    rows : nmpc_teach.qp.RangeRows
        The ranges (8)-(10) of the settings: the OCP's bounds and the plan check.
    last : control.optimal.OptimalControlResult or None
        The last solve's result (``.success``, ``.message``, ``.nit``, ``.nfev``).
    solve_times : list of float
        Wall time of each ``compute_trajectory`` call, in seconds.
    """

    label = "python-control MPC"

    def __init__(self, model: Model, settings: MPCSettings, x_op=None, u_op=0.0, ftol=1e-10,
                 maxiter=200, warm_start=True, constraint_tol=1e-6, scale_cost=False,
                 initial_guess="previous"):
        super().__init__(model, settings)
        settings = self.settings                # nu, ny resolved against the model
        if settings.Hp < 2:
            raise ValueError(f"LinearMPC needs Hp ≥ 2 (python-control's simulation over a single "
                             f"time point fails with an IndexError), got Hp={settings.Hp}")
        if settings.soft_output:
            raise ValueError("LinearMPC supports hard output constraints only "
                             "(soft_output=True given)")
        ftol = as_real(ftol, "ftol", positive=True)
        maxiter = as_int(maxiter, "maxiter", minimum=1)
        constraint_tol = as_real(constraint_tol, "constraint_tol", minimum=0.0)
        self.lin = linearize(model, x_op, u_op)
        self.ftol, self.maxiter = ftol, maxiter
        self.warm_start = as_bool(warm_start, "warm_start")
        if initial_guess not in INITIAL_GUESSES:
            raise ValueError(f"initial_guess must be one of {INITIAL_GUESSES}, "
                             f"got {initial_guess!r}")
        self.initial_guess = initial_guess
        self._qp = _guess_qp(self.lin, settings) if initial_guess == "qp" else None
        self.scale_cost = as_bool(scale_cost, "scale_cost")
        self.constraint_tol = constraint_tol
        nu, ny = settings.nu, settings.ny
        self.q = _step_blocks(settings.Qm, ny, settings.Hp, "Q")          # per stage (ny, ny)
        self.rho = np.concatenate([_step_blocks(settings.Rm, nu, settings.Hu, "R"),
                                   np.zeros((settings.Hp - settings.Hu, nu, nu))])
        self.rows = range_rows(settings)                                  # the ranges (8)-(10)
        self.last = None
        self.solve_times = []
        self._guess = np.zeros(settings.nu * settings.Hu)
        self._ref = np.zeros(settings.ny * settings.Hp)
        self._scale = 1.0
        self._build()

    def reset(self):
        """Forget the stored plan and the warm start."""
        super().reset()
        self._guess = np.zeros(self.settings.nu * self.Hu)

    def _build(self):
        s = self.settings
        m, nu, ny = self.lin.m, s.nu, s.ny
        self.sys, M, o = velocity_form(self.lin)
        self._M, self._o = M, o
        c = self.lin.c
        B, C = self.lin.B.reshape(m, nu), self.lin.C.reshape(ny, m)
        CA, q, rho = M[:ny, :m], self.q, self.rho

        def stage_cost(z, v):
            i = int(round(z[m + nu]))
            dv = np.reshape(v, -1)
            u = z[m:m + nu] + dv
            e = CA @ z[:m] + C @ (B @ u + c) - self._ref[i * ny:(i + 1) * ny]
            return (e @ q[i] @ e + dv @ rho[i] @ dv) / self._scale

        cons = []
        rr = self.rows      # the output and input ranges of one time point: [y; u] = M [z; Δu] + o
        lo, hi = (np.concatenate([rr.y_lo[:ny], rr.u_lo[:nu]]),
                  np.concatenate([rr.y_hi[:ny], rr.u_hi[:nu]]))
        keep = np.isfinite(lo) | np.isfinite(hi)
        if keep.any():
            cons.append(LinearConstraint(M[keep], (lo - o)[keep], (hi - o)[keep]))
        if np.isfinite(rr.du_lo).any() or np.isfinite(rr.du_hi).any():              # (10)
            cons.append(control.optimal.input_range_constraint(self.sys, rr.du_lo[:nu],
                                                               rr.du_hi[:nu]))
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
        u_prev = as_input(u_prev, self.settings.nu, "u_prev")
        n = self.settings.nu * self.Hu
        try:
            dU = np.asarray(dU, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"dU must be Hu={self.Hu} finite moves, got {dU!r}") from None
        if dU.shape != (n,) or not np.all(np.isfinite(dU)):
            raise ValueError(f"dU must be Hu={self.Hu} finite moves, got {dU!r}")
        return x, u_prev, dU

    def _predict_outputs(self, x, u_prev, dU):
        s, step = self.settings, self.lin.step
        U = (np.tile(u_prev, self.Hp)
             + stacked_input_map(self.Hp, self.Hu, s.nu) @ dU).reshape(self.Hp, s.nu)
        xs, ys = x, []
        for j in range(self.Hp):                        # eq. (3)-(4): held after Hu
            xs = step(xs, U[j] if s.nu > 1 else U[j, 0])
            ys.append(np.atleast_1d(self.lin.C @ xs))
        return np.concatenate(ys)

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
        return self.rows.violation(u_prev, dU, self._predict_outputs(x, u_prev, dU))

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
        # V(k)
        return objective(self.settings, self._predict_outputs(x, u_prev, dU), reference, dU)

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
        return self._solve(x, as_input(u_prev, self.settings.nu, "u_prev"),
                           self.reference_vector(reference))

    def _solve(self, x, u_prev, reference):
        """:meth:`solve` on checked arguments (ΔU time-major, ``nu`` per move)."""
        nu, Hu = self.settings.nu, self.Hu
        z0 = np.concatenate([x, np.reshape(u_prev, -1), [0.0]])
        self._ref = reference
        self._scale = 1.0 + (self._cost(x, u_prev, reference, np.zeros(nu * Hu))
                             if self.scale_cost else 0.0)
        guess = np.zeros((nu, self.Hp))
        start = self._guess if self.warm_start else np.zeros(nu * Hu)
        if self._qp is not None:          # the paper's QP on this linearisation: its optimum
            qp = self._qp.step(x, u_prev, reference)
            start = qp.dU if qp.ok else start
        guess[:, :Hu] = start.reshape(Hu, nu).T
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = self.ocp.compute_trajectory(z0, initial_guess=guess, print_summary=False)
        self.solve_times.append(time.perf_counter() - t0)
        for w in caught:   # re-issue anything that is not the failure warning we handle
            if FAILED_WARNING not in str(w.message):
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        self.last = res
        dU = np.asarray(res.inputs, float).reshape(nu, -1)[:, :Hu].T.reshape(-1)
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
        nmpc_teach.controllers.base.Solution
        """
        dU, status = self._solve(x, u_prev, reference)
        nu = self.settings.nu
        if dU is None:
            self._guess = np.zeros(nu * self.Hu)
            zero = np.zeros(nu * self.Hu)
            return Solution(None, status, self._predict_outputs(x, u_prev, zero))
        self._guess = np.append(dU[nu:], np.zeros(nu))
        return Solution(dU, status, self._predict_outputs(x, u_prev, dU),
                        self._cost(x, u_prev, reference, dU))

