"""What every controller of the collection shares: the receding-horizon step of Section II.

The last paragraph of Section II: solve for ΔU, apply ``u(k) = u(k−1) + Δu(k)`` (or the
first few moves of the plan), repeat at the next step. :class:`RecedingHorizonController`
owns that loop once — the stored plan, hold-on-failure with the solver's status, the
:class:`StepResult` — and each controller of :mod:`nmpc_teach.controllers` writes only how it
optimises (:meth:`RecedingHorizonController.optimize`). :class:`Controller` is the contract
:func:`nmpc_teach.simulate` asks for.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from .._checks import all_finite, as_input, as_scalar, as_state, format_vector
from ..models import CorrectedModel, Model
from ..predictor import Prediction, simulate_inputs, stacked_reference
from ..qp import objective, range_rows
from ..settings import MPCSettings

__all__ = ["StepResult", "Controller", "check_controller", "Solution",
           "RecedingHorizonController", "CorrectionParameters", "MODEL_ERROR", "model_error",
           "nominal_model_error", "cost_on_model"]

MODEL_ERROR = "model_error"
"""The prefix of the status of a step whose model returned a non-finite value (the input
is held): ``"model_error: <model name> returned a non-finite value at x=[...]"``."""


def model_error(model, x, ahead=0, x_k=None, u_prev=None):
    """The status of a step whose model returned a non-finite value.

    Parameters
    ----------
    model : Model
        The model (named by ``model.name``).
    x : array_like (m,)
        The state at which it returned the non-finite value.
    ahead : int
        How many steps of the nominal prediction (inputs held at ``u(k−1)``) ``x`` lies
        ahead of ``x(k)``: 0 when ``x`` is ``x(k)`` itself.
    x_k : array_like (m,), optional
        ``x(k)`` (only used when ``ahead > 0``).
    u_prev : float, optional
        ``u(k−1)`` (only used when ``ahead > 0``).

    Returns
    -------
    str
        ``"model_error: <name> returned a non-finite value at x=[...]"``, followed, when
        ``ahead > 0``, by where that state lies on the nominal prediction from ``x(k)``.
    """
    status = f"{MODEL_ERROR}: {model.name} returned a non-finite value at x={format_vector(x)}"
    if ahead:
        held = f"{float(u_prev):.6g}" if np.size(u_prev) == 1 else format_vector(u_prev)
        status += (f", {ahead} step(s) ahead of x(k)={format_vector(x_k)} "
                   f"on the nominal prediction "
                   f"(input held at u(k-1)={held})")
    return status


def nominal_model_error(model, x, u_prev, Hp, jacobian=False):
    """Where the model is not finite along the nominal prediction from ``x(k)``, if anywhere.

    Evaluates the model's ``f``, ``G``, ``b`` (and, with ``jacobian``, its Jacobians) along
    the nominal trajectory of the predictor (5): ``x̄(0) = x(k)``, ``x̄(j+1) = step(x̄(j),
    u(k−1))`` for ``j < Hp``, and stops at the first state where a value is not finite.
    This is the trajectory Ψ of the paper's prediction, so every controller names the same
    state for the same model, ``x(k)`` and ``u(k−1)``.

    Parameters
    ----------
    model : Model
        The prediction model.
    x : ndarray (m,)
        The state ``x(k)`` (checked).
    u_prev : float
        ``u(k−1)``, at which every input of the nominal trajectory is held.
    Hp : int
        The number of steps to follow.
    jacobian : bool
        Check ``model.jacobian`` too (the linearized predictor uses it).

    Returns
    -------
    str or None
        The :func:`model_error` status, or None when the model is finite along the whole
        nominal trajectory.
    """
    xs = x
    with np.errstate(all="ignore"):
        for j in range(Hp):
            f, G, b = model.coefficients(xs)
            nxt = f + G @ xs + (b @ u_prev if np.ndim(b) == 2 else b * u_prev)
            bad = not (all_finite(f) and all_finite(G) and all_finite(b) and all_finite(nxt))
            if not bad and jacobian:
                A, B = model.jacobian(xs, u_prev)
                bad = not (all_finite(np.asarray(A, float)) and all_finite(np.asarray(B, float)))
            if bad:
                return model_error(model, xs, j, x, u_prev)
            xs = nxt
    return None


def cost_on_model(settings, model, x, u_prev, dU, reference):
    """``V(k)`` of a plan on the model itself: the cost (7) along the model's own nonlinear step.

    The controllers' :attr:`StepResult.cost` is ``V(k)`` on the prediction they optimised
    (for the paper's QP, the frozen-coefficient prediction (5)-(6)); this is the same cost
    with the outputs of the plan simulated on ``model``
    (:func:`~nmpc_teach.predictor.simulate_inputs`, ``Hp`` model steps). With soft output
    bounds the slack term is charged on the smallest
    ε that the simulated outputs need; hard bounds are not part of the cost (see the
    returned violation).

    Parameters
    ----------
    settings : MPCSettings
        Horizons, weights, bounds.
    model : Model
        The model the plan is simulated on.
    x : ndarray (m,)
        ``x(k)``.
    u_prev : float or ndarray (nu,)
        ``u(k−1)``.
    dU : ndarray (nu·Hu,)
        The plan ΔU.
    reference : ndarray (ny·Hp,)
        Υ.

    Returns
    -------
    cost : float
        ``V(k)`` of the plan on the model (NaN when the model is not finite along it).
    violation : float
        The largest violation of an output bound by the simulated outputs (0 when none).
    """
    with np.errstate(all="ignore"):
        xs = simulate_inputs(model, x, u_prev, dU, settings.Hp)
        y = (xs @ np.atleast_2d(model.C).T).reshape(-1)
        dy = getattr(model, "delta_y", None)               # a corrected model's output offset
        if dy is not None:
            y = y + np.tile(dy, settings.Hp)
        if not all_finite(y):
            return float("nan"), float("nan")
        rr = range_rows(settings)
        gap = np.maximum(np.maximum(rr.y_lo - y, y - rr.y_hi), 0.0)
        cost = objective(settings, y, reference, np.asarray(dU, float), gap if rr.soft else None)
    return float(cost), float(gap.max(initial=0.0))


@dataclass(frozen=True)
class StepResult:
    """What one controller step returns.

    Attributes
    ----------
    u : float or ndarray (nu,)
        The input to apply, ``u(k) = u(k−1) + Δu(k)`` (an array of ``nu`` with several inputs).
    du : float or ndarray (nu,)
        The applied move ``Δu(k)``.
    dU : ndarray (nu·Hu,)
        The optimal ΔU, time-major (zeros when the QP failed and the controller held the input).
    y_pred : ndarray (ny·Hp,)
        The predicted outputs ``CΨ + CΩ ΔU`` for that ΔU, time-major.
    status : str
        What was solved, in the package's words:

        - ``"optimal"``: the controller's problem was solved — for the paper's
          :class:`~nmpc_teach.NMPC` the QP on its prediction (with ``iterations=n``: the
          iteration converged), for :class:`~nmpc_teach.controllers.FullNMPC` a local
          optimum of the exact problem;
        - ``"not_converged"``: the iterated QP stopped at its cap (or a later QP failed),
          or IPOPT stopped before converging; ``"cycling"``: the iterated QP alternates
          between two plans. The iterated QP applies a solved plan (``ok`` is True:
          that QP was solved; the last one, or the better on the model of the two it
          alternates between); IPOPT's unconverged point is not applied;
        - ``"infeasible"`` (no plan within the bounds on the controller's prediction; see
          ``message``), ``"locally_infeasible"`` (IPOPT stopped at a point of locally
          least constraint violation: a feasible plan may still exist), or a solver's
          status (``"unbounded"``, ``"solver_error: ..."``);
        - ``"model_error: <model name> returned a non-finite value at x=[...]"``
          (:func:`model_error`), also when the prediction ran away to numbers the QP
          cannot take;
        - ``"plan"``: a move taken from an earlier plan (``apply_moves > 1``).

        Unless ``ok``, the input was held.
    ok : bool
        True when ``u`` comes from a solved problem (or its plan).
    slack : float
        The largest output-constraint slack ε (0 with hard constraints).
    cost : float
        ``V(k)`` of eq. (7) (with the slack penalty) at ΔU *on the controller's own
        prediction* — for the paper's QP the frozen-coefficient prediction, not the model;
        NaN when not solved.
    prediction : Prediction or None
        The prediction (5)-(6) the problem was built on, where there is one.
    cost_on_model : float
        ``V(k)`` of the same ΔU on the model's own nonlinear step (:func:`cost_on_model`);
        equal to ``cost`` where the prediction is exact (a linear model, FullNMPC). NaN
        when not solved. A property: the paper's QP computes it (``Hp`` model steps) on
        first access, so a closed loop that never reads it does not pay for it.
    raw_status : str
        The solver's own status of the solve that decided the step (DAQP's or cvxpy's
        status, IPOPT's return status such as ``"Infeasible_Problem_Detected"``); empty
        where there is none.
    message : str
        A sentence on what happened and what to try, empty when ``status`` says all.
    iterations : int
        QPs solved in this step (:class:`~nmpc_teach.NMPC`) or IPOPT's iterations of the
        chosen solve (:class:`~nmpc_teach.controllers.FullNMPC`); 0 where not counted.
    step_size : float
        The iterated QP (``iterations=n``): the largest change of a move in its last
        iteration (NaN with one QP).
    cost_change : float
        The iterated QP that did not converge: the change of ``cost_on_model`` in its
        last iteration (NaN with one QP or when it converged).
    model_cost : float or callable
        What ``cost_on_model`` reads: the number, or a function of no arguments that
        computes it on first access (then the number is kept).
    """

    u: float
    du: float
    dU: np.ndarray
    y_pred: np.ndarray
    status: str
    ok: bool
    slack: float = 0.0
    cost: float = float("nan")
    prediction: Prediction | None = None
    raw_status: str = ""
    message: str = ""
    iterations: int = 0
    step_size: float = float("nan")
    cost_change: float = float("nan")
    model_cost: object = field(default=float("nan"), repr=False, compare=False)

    @property
    def cost_on_model(self):
        """``V(k)`` of ΔU on the model's own step (see the class docstring), computed once."""
        value = self.model_cost
        if callable(value):
            value = float(value())
            object.__setattr__(self, "model_cost", value)     # keep the number (frozen dataclass)
        return float(value)


@runtime_checkable
class Controller(Protocol):
    """What :func:`nmpc_teach.simulate` asks of a controller: the contract, written once.

    Attributes
    ----------
    Hp : int
        The prediction horizon: ``step`` receives ``Hp`` reference values.

    Any object with ``Hp`` and these two methods can close the loop: the paper's
    :class:`NMPC`, python-control's :class:`nmpc_teach.controllers.linear_mpc.LinearMPC`, or one of
    your own.
    """

    Hp: int

    def step(self, x, u_prev, reference, model=None) -> StepResult:
        """One receding-horizon step (see :meth:`NMPC.step`).

        Parameters
        ----------
        x : ndarray (m,)
            The state ``x(k)``, measured or estimated.
        u_prev : float
            ``u(k−1)``.
        reference : ndarray (Hp,)
            ``r(k+1) ... r(k+Hp)``.
        model : Model, optional
            Predict with this model (Section IV's corrected model).

        Returns
        -------
        StepResult
        """

    def reset(self):
        """Forget any state kept between steps (a stored plan, a warm start)."""


def check_controller(controller, name="controller"):
    """Refuse an object that does not follow the :class:`Controller` contract.

    Parameters
    ----------
    controller : object
        The candidate.
    name : str
        Its name in the error message.

    Returns
    -------
    object
        ``controller``, unchanged.

    Raises
    ------
    ValueError
        If it lacks ``Hp``, ``step`` or ``reset``.
    """
    if not (isinstance(controller, Controller) and callable(controller.step)
            and callable(controller.reset)):
        raise ValueError(f"{name} must have Hp, step(x, u_prev, reference, model=None) and reset() "
                         f"(e.g. an NMPC), got {controller!r}")
    return controller


@dataclass(frozen=True)
class Solution:
    """What one optimisation of a :class:`RecedingHorizonController` returns.

    Attributes
    ----------
    dU : ndarray (Hu,) or None
        The optimal moves; None when the problem was not solved (the input is then held).
    status : str
        ``"optimal"``, the solver's status, or a :func:`model_error` status (the words of
        :attr:`StepResult.status`).
    y_pred : ndarray (Hp,)
        The predicted outputs for ``dU`` (for zero moves when not solved; NaN when the
        model was not finite at ``x(k)``).
    cost : float
        V(k) of eq. (7) at ``dU`` on the prediction (NaN when not solved).
    slack : float
        The largest output-constraint slack ε (0 with hard constraints).
    prediction : Prediction or None
        The prediction (5)-(6) the problem was built on, where there is one.
    model_cost : float or callable
        V(k) of ``dU`` on the model's own step (:func:`cost_on_model`), or a function of no
        arguments computing it (:attr:`StepResult.cost_on_model` calls it on first access).
    raw_status : str
        The solver's own status.
    message : str
        What happened and what to try.
    iterations : int
        QPs solved, or the solver's iterations.
    step_size : float
        The iterated QP's last change of a move.
    cost_change : float
        The iterated QP's last change of ``cost_on_model``.

    Each of the last six is passed to the :class:`StepResult` as it is (see there).
    """

    dU: np.ndarray | None
    status: str
    y_pred: np.ndarray
    cost: float = float("nan")
    slack: float = 0.0
    prediction: Prediction | None = None
    model_cost: object = float("nan")
    raw_status: str = ""
    message: str = ""
    iterations: int = 0
    step_size: float = float("nan")
    cost_change: float = float("nan")

    def extras(self):
        """The fields a :class:`StepResult` takes from this solution beyond the first nine."""
        return dict(model_cost=self.model_cost, raw_status=self.raw_status, message=self.message,
                    iterations=self.iterations, step_size=self.step_size,
                    cost_change=self.cost_change)


class RecedingHorizonController:
    """What every controller of the collection shares: one receding-horizon step.

    A subclass writes how it optimises (:meth:`optimize`); this base owns the rest of
    Section II's last paragraph: apply the first ``apply_moves`` moves of the plan
    (``u(k) = u(k−1) + Δu(k)``), keep the remaining ones as the stored plan, and, when the
    problem was not solved, *hold* the input (``Δu = 0``) and record the solver's status
    (``settings.on_infeasible="hold"``), or raise (``"raise"``). An unconverged or
    garbage ΔU is never applied.

    A model that returns NaN or inf is treated the same way by every controller: the
    input is held and the step's status is :func:`model_error`'s
    ``"model_error: <model name> returned a non-finite value at x=[...]"``. The base
    evaluates the model once at ``x(k)`` before optimising (:meth:`check_model`); a
    controller that evaluates it there anyway (the paper's :class:`~nmpc_teach.NMPC`, in its
    prediction) skips that evaluation and finds a non-finite prediction itself. When the
    model is finite at ``x(k)`` but not further along the horizon, the QP of
    :class:`~nmpc_teach.NMPC` (whose prediction Ψ, Ω is then not finite) and an IPOPT solve
    that fails on a non-finite evaluation report the first state of the nominal prediction
    at which the model is not finite (:func:`nominal_model_error`); an IPOPT solve that
    converges all the same is applied. A model that *raises* is not caught.

    Parameters
    ----------
    model : Model
        The prediction model.
    settings : MPCSettings
        Horizons, weights, bounds, ``apply_moves`` and ``on_infeasible``.
    """

    label = "MPC"
    """The controller's name in error messages."""

    evaluates_model_at_state = False
    """True when :meth:`optimize` itself evaluates the model at ``x(k)`` and reports a
    non-finite value as :func:`model_error` (then :meth:`step` does not evaluate it first)."""

    def __init__(self, model: Model, settings: MPCSettings):
        if not isinstance(model, Model):
            raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
        if not isinstance(settings, MPCSettings):
            raise ValueError(f"settings must be an MPCSettings, got {type(settings).__name__}")
        self.model = model
        self.settings = settings.resolve(model, type(self).__name__)    # nu, ny from the model
        self._plan = []

    @property
    def Hp(self):
        """The prediction horizon ``Hp`` (``settings.Hp``): the length of Y in eq. (6)."""
        return self.settings.Hp

    @property
    def Hu(self):
        """The control horizon ``Hu`` (``settings.Hu``): the length of ΔU in eqs. (3)-(5)."""
        return self.settings.Hu

    def reset(self):
        """Forget the stored plan (``apply_moves > 1``) and anything kept between steps."""
        self._plan = []

    def reference_vector(self, reference):
        """``Υ = r(k+1) ... r(k+Hp)`` of eq. (7) as ``Hp`` finite floats (``ny·Hp``, time-major,
        with several outputs).

        Parameters
        ----------
        reference : float or array_like (Hp,)
            A scalar is held over the horizon. With ``ny`` outputs: ``(ny,)`` held over the
            horizon or ``(Hp, ny)`` (:func:`~nmpc_teach.predictor.stacked_reference`).

        Returns
        -------
        ndarray (Hp,) or (ny·Hp,)

        Raises
        ------
        ValueError
            If ``reference`` is not one or ``Hp`` finite numbers (with several outputs:
            not of one of the shapes above, named in the message).
        """
        Hp = self.settings.Hp
        if self.settings.ny > 1:
            return stacked_reference(reference, Hp, self.settings.ny)
        try:
            r = np.asarray(reference, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"reference must be a number or {Hp} numbers r(k+1)...r(k+Hp), "
                             f"got {reference!r}") from None
        r = np.full(Hp, float(r)) if r.ndim == 0 else r.reshape(-1)
        if r.shape != (Hp,):
            raise ValueError(f"reference must have Hp={Hp} entries r(k+1)...r(k+Hp), "
                             f"got shape {r.shape}")
        if not all_finite(r):
            raise ValueError(f"reference must be finite, got {r!r}")
        return r

    def step_model(self, model):
        """The model a step predicts with: ``self.model``, or ``model`` when given.

        Parameters
        ----------
        model : Model or None
            Section IV's corrected model, or None.

        Returns
        -------
        Model

        Raises
        ------
        ValueError
            If ``model`` is not a Model with this controller's state dimension.
        """
        if model is None:
            return self.model
        if not isinstance(model, Model) or model.m != self.model.m or \
                (model.nu, model.ny) != (self.model.nu, self.model.ny):
            raise ValueError(f"model must be an nmpc_teach.Model with m={self.model.m} states "
                             f"like the controller's, got {model!r}")
        return model

    def check_model(self, x, model):
        """The :func:`model_error` status when ``model`` is not finite at ``x(k)``, else None.

        One evaluation of ``f``, ``G``, ``b`` at ``x(k)``, made by :meth:`step` before
        :meth:`optimize` unless :attr:`evaluates_model_at_state`.

        Parameters
        ----------
        x : ndarray (m,)
            The checked state ``x(k)``.
        model : Model
            The model the step predicts with.

        Returns
        -------
        str or None
        """
        with np.errstate(all="ignore"):
            f, G, b = model.shared_coefficients(x)
        if all_finite(f) and all_finite(G) and all_finite(b):
            return None
        return model_error(model, x)

    def prediction_error(self, prediction, x, u_prev, model):
        """The :func:`model_error` status when a prediction (5) is not finite, else None.

        Parameters
        ----------
        prediction : Prediction
            Ψ and Ω of eq. (5), as the step computed them.
        x : ndarray (m,)
            The checked state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        model : Model
            The model the step predicts with.

        Returns
        -------
        str or None
            None when Ψ and Ω are finite; else the first state of the nominal prediction
            at which the model is not finite (:func:`nominal_model_error`), or, when it is
            finite everywhere (an overflow), a ``"model_error: the prediction of <model
            name> from x=[...] is not finite"``.
        """
        if all_finite(prediction.Psi) and all_finite(prediction.Omega):
            return None
        s = self.settings
        return (nominal_model_error(model, x, u_prev, s.Hp, s.method == "linearized")
                or f"{MODEL_ERROR}: the prediction of {model.name} from x={format_vector(x)} "
                   f"is not finite")

    def optimize(self, x, u_prev, reference, model):
        """Solve the problem of one step (written by each subclass).

        Parameters
        ----------
        x : ndarray (m,)
            The checked state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        reference : ndarray (Hp,)
            The checked ``Υ``.
        model : Model
            The model to predict with (see :meth:`step_model`).

        Returns
        -------
        Solution
        """
        raise NotImplementedError  # pragma: no cover - abstract

    def step(self, x, u_prev, reference, model=None):
        """One receding-horizon step.

        Parameters
        ----------
        x : array_like, shape (m,)
            The current state ``x(k)``, measured or estimated.
        u_prev : float or array_like (nu,)
            ``u(k−1)``.
        reference : float or array_like, shape (Hp,)
            ``Υ = r(k+1) ... r(k+Hp)`` (a scalar is held over the horizon); with ``ny``
            outputs ``(ny,)`` held over the horizon or ``(Hp, ny)``.
        model : Model, optional
            Predict with this model instead of ``self.model`` (for Section IV's
            corrected model).

        Returns
        -------
        StepResult

        Raises
        ------
        ValueError
            On a state, input or reference of the wrong shape or not finite, or a
            ``model`` the controller cannot predict with.
        RuntimeError
            When the problem is not solved and ``on_infeasible="raise"``.
        """
        s = self.settings
        mdl = self.step_model(model)
        x = as_state(x, mdl.m, "x")
        u_prev = as_scalar(u_prev, "u_prev") if s.nu == 1 else as_input(u_prev, s.nu, "u_prev")
        r = self.reference_vector(reference)
        if self._plan:
            du = self._plan.pop(0)
            return StepResult(u_prev + du, du, np.array([du]).reshape(-1),
                              np.full(s.ny * s.Hp, np.nan), "plan", True)
        error = None if self.evaluates_model_at_state else self.check_model(x, mdl)
        if error is not None:
            sol = Solution(None, error, np.full(s.ny * s.Hp, np.nan))
        else:
            sol = self.optimize(x, u_prev, r, mdl)
        if sol.dU is None:
            if s.on_infeasible == "raise":
                why = f" ({sol.message})" if sol.message else ""
                raise RuntimeError(f"{self.label} not solved: status {sol.status!r}{why} "
                                   f"at x={x!r}, u_prev={u_prev!r}")
            return StepResult(u_prev, 0.0 if s.nu == 1 else np.zeros(s.nu), np.zeros(s.nu * s.Hu),
                              sol.y_pred, sol.status, False, 0.0, float("nan"), sol.prediction,
                              **{**sol.extras(), "model_cost": float("nan")})
        dU = sol.dU
        if s.nu > 1:                     # moves of nu inputs, time-major
            moves = dU.reshape(s.Hu, s.nu)
            self._plan = [moves[i].copy() for i in range(1, s.apply_moves)]
            return StepResult(u_prev + moves[0], moves[0].copy(), dU, sol.y_pred, sol.status, True,
                              sol.slack, sol.cost, sol.prediction, **sol.extras())
        self._plan = [float(v) for v in dU[1:s.apply_moves]]
        return StepResult(u_prev + float(dU[0]), float(dU[0]), dU, sol.y_pred, sol.status, True,
                          sol.slack, sol.cost, sol.prediction, **sol.extras())


class CorrectionParameters:
    """For controllers built once on ``self.model`` with Section IV's offsets ``Δf``, ``Δg``
    as parameters (:class:`FullNMPC`, do-mpc's in notebook 08): a step may predict with
    ``self.model`` or with ``self.model.corrected(Δf, Δg)`` (what
    :class:`~nmpc_teach.PastInformationCorrection` returns), not with another model.
    """

    def step_model(self, model):
        """The model a step predicts with: ``self.model``, or its corrected version.

        Parameters
        ----------
        model : Model or None
            None, ``self.model``, or a :class:`~nmpc_teach.corrected_model.CorrectedModel` of it.

        Returns
        -------
        Model

        Raises
        ------
        ValueError
            For any other model.
        """
        if model is None or model is self.model:
            return self.model
        if isinstance(model, CorrectedModel) and model.base is self.model:
            if model.delta_y is not None:
                raise ValueError(f"{type(self).__name__} takes Section IV's state correction "
                                 f"(Δf, Δg) only, not an output offset "
                                 f"(delta_y={model.delta_y!r}): predict with "
                                 f"the paper's NMPC for the output disturbance model")
            return model
        raise ValueError(f"{type(self).__name__} predicts with its own model or Section IV's "
                         f"correction of it (model.corrected(df, dg)); got {model!r}")

    def offsets(self, model):
        """``(Δf, Δg)`` of the model a step predicts with (zeros for ``self.model``).

        Parameters
        ----------
        model : Model
            What :meth:`step_model` returned.

        Returns
        -------
        delta_f, delta_g : ndarray (m,)
        """
        if isinstance(model, CorrectedModel):
            return model.delta_f, model.delta_g
        zero = np.zeros(self.model.m)
        return zero, zero
