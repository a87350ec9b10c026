"""The linearisation python-control's linear MPC predicts with.

The linear MPC is :mod:`nmpc_teach.controllers.linear_mpc`.

``x(k+1) ≈ A x + B u + c``, ``y = C x`` at an operating point (:func:`linearize`, through
python-control's ``control.linearize`` of the model as an I/O system, :func:`as_iosystem`),
and the equilibrium that holds a given output (:func:`operating_point`). With several
inputs and outputs ``B`` is ``(m, nu)``, ``C`` ``(ny, m)`` and ``u`` ``(nu,)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import fsolve

from .._checks import as_input, as_scalar, as_state, format_vector
from ..models import Model

__all__ = ["Linearization", "as_iosystem", "linearize", "operating_point"]


@dataclass(frozen=True)
class Linearization:
    """The first-order model ``x(k+1) = A x + B u + c``, ``y = C x`` at ``(x_op, u_op)``.

    Attributes
    ----------
    A : ndarray (m, m)
        The state matrix, ``∂step/∂x`` at the operating point.
    B : ndarray (m,) or (m, nu)
        The input vector, ``∂step/∂u`` at the operating point (one column per input).
    C : ndarray (m,) or (ny, m)
        The output row, ``y = C x`` (one row per output).
    c : ndarray (m,)
        The affine term ``step(x_op, u_op) − A x_op − B u_op`` (zero at an equilibrium of a
        linear model's origin).
    x_op : ndarray (m,)
        The operating state.
    u_op : float or ndarray (nu,)
        The operating input.
    sys : control.StateSpace
        The deviation model returned by ``control.linearize`` (discrete time, ``dt=True``).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    c: np.ndarray
    x_op: np.ndarray
    u_op: object
    sys: control.StateSpace

    @property
    def nu(self):
        """The number of inputs (the columns of ``B``)."""
        return 1 if self.B.ndim == 1 else self.B.shape[1]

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
        return self._step(as_state(x, self.m, "x"), as_input(u, self.nu, "u"))

    def _step(self, x, u):
        """:meth:`step` on a checked state and input (the prediction's path)."""
        if self.B.ndim == 2:
            return self.A @ x + self.B @ u + self.c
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

    nu, ny = model.nu, model.ny

    def update(t, x, u, params):
        return model.step(x, float(np.reshape(u, -1)[0]) if nu == 1 else np.reshape(u, -1))

    def output(t, x, u, params):
        return np.atleast_1d(model.output(x))

    return control.NonlinearIOSystem(update, output, states=model.m, inputs=nu, outputs=ny,
                                     dt=True, name=name)


def linearize(model: Model, x_op=None, u_op=0.0):
    """Linearise ``model`` at ``(x_op, u_op)`` with ``control.linearize``.

    Parameters
    ----------
    model : Model
        The model to linearise.
    x_op : array_like (m,), optional
        The operating state (default: the origin).
    u_op : float or array_like (nu,)
        The operating input (default 0, for every input).

    Returns
    -------
    Linearization

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`~nmpc_teach.Model`, ``x_op`` not ``m`` finite numbers
        or ``u_op`` not one finite number; or when the model is not finite at the point
        (``A``, ``B`` or ``c`` with a NaN or an inf), naming the point: every solve on such a
        linearisation would fail (SLSQP: "Rank-deficient equality constraint subproblem").

    Notes
    -----
    ``control.linearize`` uses one-sided finite differences (step ``1e-6``); on a linear
    model they are exact up to rounding, on the examples they agree with
    :meth:`Model.jacobian` to about ``1e-6``.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
    x_op = np.zeros(model.m) if x_op is None else as_state(x_op, model.m, "x_op")
    if model.nu > 1 or model.ny > 1:
        if model.nu > 1 and np.ndim(u_op) == 0 and u_op == 0.0:
            u_op = np.zeros(model.nu)             # the default, for every input
        u_op = as_input(u_op, model.nu, "u_op")
        with np.errstate(all="ignore"):           # a model not finite here is refused below
            sys = control.linearize(as_iosystem(model), x_op, np.atleast_1d(u_op))
        A = np.asarray(sys.A, float)
        B = np.asarray(sys.B, float).reshape((model.m, model.nu) if model.nu > 1 else -1)
        C = np.asarray(sys.C, float).reshape((model.ny, model.m) if model.ny > 1 else -1)
        with np.errstate(all="ignore"):
            c = model.step(x_op, u_op) - A @ x_op - (B @ u_op if model.nu > 1 else B * u_op)
        return _finite(model, Linearization(A, B, C, c, x_op, u_op, sys))
    u_op = as_scalar(u_op, "u_op")
    with np.errstate(all="ignore"):               # a model not finite here is refused below
        sys = control.linearize(as_iosystem(model), x_op, [u_op])
    A = np.asarray(sys.A, float)
    B = np.asarray(sys.B, float).reshape(-1)
    C = np.asarray(sys.C, float).reshape(-1)
    with np.errstate(all="ignore"):
        c = model.step(x_op, u_op) - A @ x_op - B * u_op
    return _finite(model, Linearization(A, B, C, c, x_op, u_op, sys))


def _finite(model, lin):
    """``lin``, refused when the model is not finite at its operating point (its ``A``, ``B``
    or ``c`` has a NaN or an inf): every solve on it would fail."""
    bad = [name for name in ("A", "B", "c") if not np.all(np.isfinite(getattr(lin, name)))]
    if bad:
        with np.errstate(all="ignore"):
            nxt = format_vector(model.step(lin.x_op, lin.u_op))
        u = format_vector(np.atleast_1d(lin.u_op))
        raise ValueError(f"{model!r} is not finite at the linearisation point "
                         f"x_op={format_vector(lin.x_op)}, "
                         f"u_op={u}: {', '.join(bad)} {'has' if len(bad) == 1 else 'have'} "
                         f"non-finite entries "
                         f"(step(x_op, u_op) = {nxt}); pass an "
                         f"x_op, u_op where the model is defined "
                         f"(an operating point: operating_point)")
    return lin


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
    if not isinstance(model, Model):
        raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
    if model.nu > 1 or model.ny > 1:
        raise ValueError(f"operating_point solves for one input and one output; {model!r} has "
                         f"nu={model.nu} inputs and ny={model.ny} outputs "
                         f"(give linearize x_op, u_op)")
    y_op = as_scalar(y_op, "y_op")
    u_guess = as_scalar(u_guess, "u_guess")
    m = model.m
    x0 = y_op * model.C / max(float(model.C @ model.C), 1e-300) if x_guess is None \
        else as_state(x_guess, m, "x_guess")

    def residual(v):
        x, u = v[:m], v[m]
        return np.append(model.step(x, u) - x, model.output(x) - y_op)

    sol, info, ok, msg = fsolve(residual, np.append(x0, float(u_guess)), full_output=True,
                                xtol=1e-12)
    if ok != 1 or np.max(np.abs(residual(sol))) > 1e-8:
        raise ValueError(f"no equilibrium with output y_op={y_op!r} "
                         f"found from x_guess={x0!r}: {msg}")
    return sol[:m], float(sol[m])


