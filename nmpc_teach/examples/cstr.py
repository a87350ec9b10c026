"""An exothermic CSTR with two inputs and two outputs (notebook 11): the ODE, its Euler
sampling in the package's form in three splits, and the open-loop unstable operating point.

A first-order reaction A → B in a cooled stirred tank (the textbook reactor of Seborg, Edgar
and Mellichamp, *Process Dynamics and Control*), states and outputs ``x = (C_A, T)``, inputs
``u = (q, T_c)``:

.. code-block:: text

    dC_A/dt = q/V (C_Af − C_A) − k(T) C_A
    dT/dt   = q/V (T_f − T) + β k(T) C_A + γ (T_c − T),     k(T) = k0 exp(−E/(R T))

with ``β = (−ΔH)/(ρ C_p)`` and ``γ = UA/(V ρ C_p)``: affine in the inputs, ``ẋ = a(x) + B(x) u``.
Sampled by Euler, ``x(k+1) = x + ts a(x) + ts B(x) u``, it is the package's form with
``b(x) = ts B(x)``; :func:`cstr_model` writes ``x + ts a(x)`` as ``f(x) + G(x) x`` three ways
(:data:`SPLITS`). Notebook 11 writes the same in its cells and compares them with these.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models import Model
from ..settings import MPCSettings

__all__ = ["CSTRParameters", "SPLITS", "TS", "U_OP", "HOT_STATE", "cstr_drift", "cstr_input_matrix",
           "cstr_rhs", "cstr_drift_jacobian", "operating_point", "cstr_model", "cstr_settings"]

SPLITS = ("all in f", "plain", "tangent")
"""The splits of the Euler step between ``f`` and ``G`` (see :func:`cstr_model`)."""
TS = 0.05
"""The sampling period, min."""
U_OP = (100.0, 300.0)
"""The inputs of the operating point: the feed flow q (L/min) and the coolant temperature Tc (K)."""
HOT_STATE = (0.45, 354.0)
"""The state notebook 11 starts from: C_A (mol/L) and T (K), after a disturbance."""


@dataclass(frozen=True)
class CSTRParameters:
    """The reactor's constants (L, mol, K, J, min).

    Attributes
    ----------
    V, rho, Cp : float
        Volume (L), density (g/L), heat capacity (J/(g K)).
    dH : float
        The heat of reaction −ΔH (J/mol), positive: exothermic.
    E_R, k0 : float
        Activation temperature E/R (K) and pre-exponential factor (1/min).
    UA : float
        Heat transfer coefficient times area (J/(min K)).
    Tf, CAf : float
        Feed temperature (K) and concentration (mol/L).
    """

    V: float = 100.0
    rho: float = 1000.0
    Cp: float = 0.239
    dH: float = 5e4
    E_R: float = 8750.0
    k0: float = 7.2e10
    UA: float = 5e4
    Tf: float = 350.0
    CAf: float = 1.0

    @property
    def beta(self):
        """``(−ΔH)/(ρ C_p)``, K L/mol."""
        return self.dH / (self.rho * self.Cp)

    @property
    def gamma(self):
        """``UA/(V ρ C_p)``, 1/min."""
        return self.UA / (self.V * self.rho * self.Cp)

    def rate(self, T):
        """The rate constant ``k(T) = k0 exp(−E/(RT))``, 1/min.

        Parameters
        ----------
        T : float or array_like
            Temperature, K.

        Returns
        -------
        float or ndarray
        """
        return self.k0 * np.exp(-self.E_R / T)


def cstr_drift(x, p=CSTRParameters()):
    """``a(x)``: the right-hand side without the inputs (the reaction and the cooling's −γT).

    Parameters
    ----------
    x : array_like (2,)
        ``(C_A, T)``.
    p : CSTRParameters
        The constants.

    Returns
    -------
    ndarray (2,)
    """
    CA, T = x[0], x[1]
    r = p.rate(T) * CA
    return np.array([-r, p.beta * r - p.gamma * T])


def cstr_input_matrix(x, p=CSTRParameters()):
    """``B(x)``: the columns of the feed flow ``q`` and the coolant temperature ``T_c``.

    Parameters
    ----------
    x : array_like (2,)
        ``(C_A, T)``.
    p : CSTRParameters
        The constants.

    Returns
    -------
    ndarray (2, 2)
    """
    CA, T = x[0], x[1]
    return np.array([[(p.CAf - CA) / p.V, 0 * CA], [(p.Tf - T) / p.V, p.gamma + 0 * T]])


def cstr_rhs(x, u, p=CSTRParameters()):
    """The ODE's right-hand side ``a(x) + B(x) u``.

    Parameters
    ----------
    x : array_like (2,)
        ``(C_A, T)``.
    u : array_like (2,)
        ``(q, T_c)``.
    p : CSTRParameters
        The constants.

    Returns
    -------
    ndarray (2,)
    """
    return cstr_drift(x, p) + cstr_input_matrix(x, p) @ np.asarray(u, dtype=float)


def cstr_drift_jacobian(x, p=CSTRParameters()):
    """``∂a/∂x``, the Jacobian of :func:`cstr_drift`.

    Parameters
    ----------
    x : array_like (2,)
        ``(C_A, T)``.
    p : CSTRParameters
        The constants.

    Returns
    -------
    ndarray (2, 2)
    """
    CA, T = x[0], x[1]
    k = p.rate(T)
    dk = k * p.E_R / T**2
    return np.array([[-k, -dk * CA], [p.beta * k, p.beta * dk * CA - p.gamma]])


def operating_point(u=U_OP, p=CSTRParameters(), guess=(0.5, 350.0)):
    """The steady state of the inputs ``u`` nearest ``guess`` (by ``scipy.optimize.fsolve``).

    At the default inputs and guess: the middle one of the reactor's three steady states,
    open-loop unstable.

    Parameters
    ----------
    u : array_like (2,)
        ``(q, T_c)``.
    p : CSTRParameters
        The constants.
    guess : array_like (2,)
        Where the search starts.

    Returns
    -------
    ndarray (2,)
        ``(C_A, T)`` with ``|a(x) + B(x) u| < 1e-9``.

    Raises
    ------
    ValueError
        When no steady state is found from ``guess``.
    """
    from scipy.optimize import fsolve

    u = np.asarray(u, dtype=float)
    x, _, found, msg = fsolve(lambda x: cstr_rhs(x, u, p), np.asarray(guess, dtype=float),
                              xtol=1e-13, full_output=True)
    if found != 1 or np.abs(cstr_rhs(x, u, p)).max() > 1e-9:
        raise ValueError(f"no steady state found from guess={tuple(guess)} for u={tuple(u)}: {msg}")
    return x


def cstr_model(split="tangent", ts=TS, p=CSTRParameters()):
    """The Euler step ``x + ts a(x) + ts B(x) u`` in the package's form, split three ways.

    * ``"all in f"``: ``G = 0``, ``f(x) = x + ts a(x)`` (the paper's prediction then forgets
      a move after one step);
    * ``"plain"``: the linear part (``I`` and the cooling ``−ts γ T``) in ``G``, the reaction
      in ``f``;
    * ``"tangent"``: ``G(x) = I + ts ∂a/∂x``, ``f(x) = x + ts a(x) − G(x) x``.

    Every split is the same model (the same step); the model carries the step's exact
    Jacobians.

    Parameters
    ----------
    split : {"all in f", "plain", "tangent"}
        How ``x + ts a(x)`` is written as ``f(x) + G(x) x``.
    ts : float
        Sampling period, min (> 0).
    p : CSTRParameters
        The constants.

    Returns
    -------
    Model
        Two states, two inputs, two outputs (``C = I``).

    Raises
    ------
    ValueError
        On an unknown split or a non-positive ``ts``.
    """
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    if not (isinstance(ts, (int, float)) and ts > 0):
        raise ValueError(f"ts must be a positive number, got {ts!r}")
    def b(x):
        return ts * cstr_input_matrix(x, p)

    def jacobian(x, u):
        return np.eye(2) + ts * (cstr_drift_jacobian(x, p) - u[0] / p.V * np.eye(2)), b(x)

    def tangent_G(x):
        return np.eye(2) + ts * cstr_drift_jacobian(x, p)

    def f(x):
        if split == "all in f":
            return x + ts * cstr_drift(x, p)
        if split == "plain":
            return ts * np.array([-p.rate(x[1]) * x[0], p.beta * p.rate(x[1]) * x[0]])
        return x + ts * cstr_drift(x, p) - tangent_G(x) @ x

    G = {"all in f": np.zeros((2, 2)), "plain": np.array([[1.0, 0.0], [0.0, 1.0 - ts * p.gamma]]),
         "tangent": tangent_G}[split]
    return Model(f, G, b, np.eye(2), jacobian=jacobian, x_check=np.array([0.5, 350.0]),
                 name=f"CSTR, {split}")


def cstr_settings(model, T_max=359.0):
    """Notebook 11's settings: per-channel weights ``1/scale²``, input, rate and one output bound.

    Scales 0.05 mol/L and 2 K on the outputs, 20 L/min and 2 K on the moves; ``Hp = 10``,
    ``Hu = 3``; ``60 ≤ q ≤ 140`` L/min, ``285 ≤ T_c ≤ 315`` K, ``|Δq| ≤ 10``, ``|ΔT_c| ≤ 5``;
    ``T ≤ T_max`` (hard), no bound on ``C_A``.

    Parameters
    ----------
    model : Model
        The model whose ``nu``, ``ny`` the settings take.
    T_max : float
        The temperature bound, K.

    Returns
    -------
    MPCSettings
    """
    return MPCSettings.for_model(
        model, Hp=10, Hu=3, Q=[1 / 0.05**2, 1 / 2.0**2], R=[1 / 20.0**2, 1 / 2.0**2],
        u_min=[60.0, 285.0], u_max=[140.0, 315.0], du_min=[-10.0, -5.0], du_max=[10.0, 5.0],
        y_max=[np.inf, float(T_max)])
