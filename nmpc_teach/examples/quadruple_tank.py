"""Johansson's quadruple-tank process: two pumps, four tanks, two measured levels.

Source: K. H. Johansson, "The quadruple-tank process: a multivariable laboratory process with
an adjustable zero", IEEE Transactions on Control Systems Technology 8(3), 456-465, 2000.
Pump 1 feeds tank 1 (fraction γ1) and tank 4 (1 − γ1), pump 2 feeds tank 2 (γ2) and tank 3
(1 − γ2); tanks 3 and 4 drain into tanks 1 and 2, the lower tanks drain out. Mass balances and
Bernoulli's law (outflow ``a_i √(2 g h_i)``) give the paper's eq. (1):

.. math::
    \\dot h_1 &= -\\tfrac{a_1}{A_1}\\sqrt{2 g h_1} + \\tfrac{a_3}{A_1}\\sqrt{2 g h_3}
                + \\tfrac{γ_1 k_1}{A_1} v_1, &
    \\dot h_2 &= -\\tfrac{a_2}{A_2}\\sqrt{2 g h_2} + \\tfrac{a_4}{A_2}\\sqrt{2 g h_4}
                + \\tfrac{γ_2 k_2}{A_2} v_2, \\\\
    \\dot h_3 &= -\\tfrac{a_3}{A_3}\\sqrt{2 g h_3} + \\tfrac{(1-γ_2) k_2}{A_3} v_2, &
    \\dot h_4 &= -\\tfrac{a_4}{A_4}\\sqrt{2 g h_4} + \\tfrac{(1-γ_1) k_1}{A_4} v_1,

input-affine with a constant input matrix and nonlinear through ``√h`` only. Johansson
measures ``k_c h_1`` and ``k_c h_2`` (volts); here ``y = (h_1, h_2)`` in cm (``k_c`` only
scales the output weight).

Values (Johansson 2000, Tables I and II; the same numbers are reprinted in Seborg et al.,
*Process Dynamics and Control*, appendix on the quad-tank process): ``A_1 = A_3 = 28 cm²``,
``A_2 = A_4 = 32 cm²``, ``a_1 = a_3 = 0.071 cm²``, ``a_2 = a_4 = 0.057 cm²``,
``k_c = 0.50 V/cm``, ``g = 981 cm/s²``. Operating points:

* ``P−`` (minimum phase): ``(h_1, h_2) = (12.4, 12.7)``, ``(h_3, h_4) = (1.8, 1.4)`` cm,
  ``(v_1, v_2) = (3.00, 3.00)`` V, ``(k_1, k_2) = (3.33, 3.35)`` cm³/(V s),
  ``(γ_1, γ_2) = (0.70, 0.60)``;
* ``P+`` (non-minimum phase): ``(12.6, 13.0)``, ``(4.8, 4.9)`` cm, ``(3.15, 3.15)`` V,
  ``(3.14, 3.29)`` cm³/(V s), ``(0.43, 0.34)``.

The linearisation has a multivariable zero that satisfies
``(1 + s T_3)(1 + s T_4) = (1 − γ_1)(1 − γ_2)/(γ_1 γ_2)`` (``T_i = (A_i/a_i) √(2 h_i/g)``): it is
in the right half plane exactly when ``γ_1 + γ_2 < 1`` (Johansson's Section III). Moving the
valves moves the zero across the imaginary axis: this is the adjustable zero of the title.

Not from the paper (our choices, stated where used): the tanks are 20 cm high (the height
Seborg et al. give); the pumps take 0 to 10 V; the sampling period is 5 s.

**Discretisation.** The package's models are ``x(k+1) = f(x) + G(x) x + b(x) u``, ``y = C x``.
An explicit Euler step of length ``T`` keeps the form, with ``f = 0``, a constant
``b = T B`` and the state-dependent coefficient

.. math:: G_{ii}(h) = \\max\\Big(1 - \\tfrac{T a_i \\sqrt{2g}}{A_i \\sqrt{h_i}}, 0\\Big), \\qquad
          G_{13}(h) = \\tfrac{T a_3\\sqrt{2g}}{A_1\\sqrt{h_3}}, \\quad
          G_{24}(h) = \\tfrac{T a_4\\sqrt{2g}}{A_2\\sqrt{h_4}}

(``√h = h/√h``: the outflow written as a level times a coefficient, so the predictor carries
the effect of the input through every tank). That is the *secant* split; the model's default
*tangent* split writes the same step with the Jacobian's entries in ``G`` and the rest in
``f`` (:func:`quadruple_tank_model`), so that the paper's frozen coefficients propagate an
input change as the linearisation does — with the secant split they move each outflow twice
as fast as it really moves, and the prediction over 30 samples is several times worse. Why
Euler: its fixed points are exactly the steady states of the continuous process
(``x = x + T ẋ`` iff ``ẋ = 0``), so the operating
points above hold in the sampled model too, and its linearisation is ``I + T A_c``, whose
zeros are ``1 + T s`` — the continuous zero in the right half plane maps outside the unit
circle. The ``max(·, 0)`` says a tank cannot lose more in one sample than it holds; it only
acts when ``h_i < (T a_i √(2g)/A_i)²`` (below 0.32 cm at ``T = 5 s``), keeps every level
non-negative for non-negative pump voltages, and is never active near the operating points.
With ``T = 5 s`` against the smallest time constant (``T_3 = 23 s`` at ``P−``) one Euler step
is within about 2 % of the exact flow (:func:`discretisation_error` measures it).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace

import numpy as np

from .._checks import as_real
from ..analysis import transmission_zeros  # noqa: F401  (its one definition, named here for 09)
from ..models import Model
from ..settings import MPCSettings

__all__ = ["TankParameters", "OPERATING_POINTS", "SETTINGS", "TS", "H_MAX", "V_MAX",
           "tank_parameters", "gammas_for_sum", "continuous_rhs", "steady_state", "input_matrix",
           "discrete_step", "linearization", "transmission_zeros", "zero_closed_form",
           "time_constants", "quadruple_tank_model", "quadruple_tank_settings",
           "discretisation_error", "relative_gain"]

TS = 5.0
"""The sampling period in seconds (our choice, see the module docstring)."""
H_MAX = 20.0
"""Height of each tank, cm (Seborg et al.'s figure)."""
V_MAX = 10.0
"""Largest pump voltage, V (our choice)."""
H_FLOOR = 1e-12
"""Smallest level used inside ``1/√h`` (keeps the coefficients finite at an empty tank)."""


@dataclass(frozen=True)
class TankParameters:
    """Physical parameters of the quadruple tank (Johansson 2000, Table I).

    Parameters
    ----------
    A : tuple of 4 float
        Cross-sections of tanks 1-4, cm².
    a : tuple of 4 float
        Cross-sections of the outlet holes, cm².
    k : tuple of 2 float
        Pump gains, cm³/(V s): pump ``i`` delivers ``k_i v_i``.
    gamma : tuple of 2 float
        Valve splits ``γ_1, γ_2`` in (0, 1).
    g : float
        Gravity, cm/s².
    kc : float
        Level sensor gain, V/cm (Johansson's output is ``kc h``).
    """

    A: tuple = (28.0, 32.0, 28.0, 32.0)
    a: tuple = (0.071, 0.057, 0.071, 0.057)
    k: tuple = (3.33, 3.35)
    gamma: tuple = (0.70, 0.60)
    g: float = 981.0
    kc: float = 0.50

    def __post_init__(self):
        for name, n in (("A", 4), ("a", 4), ("k", 2), ("gamma", 2)):
            v = getattr(self, name)
            try:
                arr = np.asarray(v, dtype=float)
            except (TypeError, ValueError):
                raise ValueError(f"{name} must be {n} numbers, got {v!r}") from None
            if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
                raise ValueError(f"{name} must be {n} positive finite numbers, got {v!r}")
            object.__setattr__(self, name, tuple(float(x) for x in arr))
        if any(gm >= 1 for gm in self.gamma):
            raise ValueError(f"gamma must lie in (0, 1), got {self.gamma!r}")
        as_real(self.g, "g", positive=True)
        as_real(self.kc, "kc", positive=True)

    @functools.cached_property
    def c(self):
        """``a_i √(2g) / A_i`` (cm^½/s): the outflow of tank ``i`` is ``c_i √h_i`` (cm/s)."""
        return np.array(self.a) * np.sqrt(2 * self.g) / np.array(self.A)

    def with_gamma(self, gamma1, gamma2):
        """The same tanks with other valve splits.

        Parameters
        ----------
        gamma1, gamma2 : float
            The new ``γ_1, γ_2`` in (0, 1).

        Returns
        -------
        TankParameters
        """
        return replace(self, gamma=(gamma1, gamma2))


OPERATING_POINTS = {
    "P-": {"h": (12.4, 12.7, 1.8, 1.4), "v": (3.00, 3.00), "k": (3.33, 3.35),
           "gamma": (0.70, 0.60)},
    "P+": {"h": (12.6, 13.0, 4.8, 4.9), "v": (3.15, 3.15), "k": (3.14, 3.29),
           "gamma": (0.43, 0.34)},
}
"""Johansson's two operating points (Table II): levels (cm), voltages (V), pump gains, valves."""
SETTINGS = tuple(OPERATING_POINTS)
"""The names of the two valve settings: ``"P-"`` (minimum phase) and ``"P+"``."""


def _setting(setting):
    if setting not in OPERATING_POINTS:
        raise ValueError(f"unknown valve setting {setting!r}; known: {list(OPERATING_POINTS)}")
    return OPERATING_POINTS[setting]


def tank_parameters(setting="P-", gamma=None):
    """The tank parameters at one of Johansson's settings, optionally with other valves.

    Parameters
    ----------
    setting : {"P-", "P+"}
        Whose pump gains and valve splits to take.
    gamma : tuple of 2 float, optional
        Override the valve splits ``(γ_1, γ_2)``.

    Returns
    -------
    TankParameters
    """
    op = _setting(setting)
    return TankParameters(k=op["k"], gamma=op["gamma"] if gamma is None else tuple(gamma))


def gammas_for_sum(total, difference=0.1):
    """Valve splits with a given sum: ``γ_1 = (σ + δ)/2``, ``γ_2 = (σ − δ)/2``.

    Johansson's two settings lie near the line ``γ_1 − γ_2 = 0.1`` (0.70/0.60 and 0.43/0.34);
    moving ``σ = γ_1 + γ_2`` along it crosses the phase boundary ``σ = 1``.

    Parameters
    ----------
    total : float
        ``σ = γ_1 + γ_2``.
    difference : float
        ``δ = γ_1 − γ_2``.

    Returns
    -------
    tuple of 2 float
    """
    total, difference = float(total), float(difference)
    g1, g2 = (total + difference) / 2, (total - difference) / 2
    if not (0 < g2 < 1 and 0 < g1 < 1):
        raise ValueError(f"γ1 + γ2 = {total:g} with γ1 − γ2 = {difference:g} "
                         f"gives γ = ({g1:g}, {g2:g}),"
                         f" not both in (0, 1)")
    return g1, g2


def input_matrix(p):
    """The constant input matrix ``B`` of ``ḣ = φ(h) + B v`` (4 x 2, cm/(V s)).

    Parameters
    ----------
    p : TankParameters
        The tanks.

    Returns
    -------
    ndarray (4, 2)
    """
    (A1, A2, A3, A4), (k1, k2), (g1, g2) = p.A, p.k, p.gamma
    return np.array([[g1 * k1 / A1, 0.0],
                     [0.0, g2 * k2 / A2],
                     [0.0, (1 - g2) * k2 / A3],
                     [(1 - g1) * k1 / A4, 0.0]])


def _levels(h):
    h = np.asarray(h, dtype=float)
    if h.shape != (4,) or not np.all(np.isfinite(h)):
        raise ValueError(f"the levels h must be 4 finite numbers, got {h!r}")
    if np.any(h < 0):
        raise ValueError(f"the levels h must be non-negative, got {h!r}")
    return h


def _voltages(v):
    v = np.asarray(v, dtype=float)
    if v.shape != (2,) or not np.all(np.isfinite(v)):
        raise ValueError(f"the pump voltages v must be 2 finite numbers, got {v!r}")
    return v


def continuous_rhs(h, v, p):
    """Johansson's eq. (1): ``ḣ`` (cm/s) at levels ``h`` and pump voltages ``v``.

    Parameters
    ----------
    h : array_like (4,)
        Levels, cm, non-negative.
    v : array_like (2,)
        Pump voltages, V.
    p : TankParameters
        The tanks.

    Returns
    -------
    ndarray (4,)
    """
    h, v = _levels(h), _voltages(v)
    s = p.c * np.sqrt(h)                                        # outflows in cm/s of each tank
    A = np.array(p.A)
    inflow = np.array([s[2] * A[2] / A[0], s[3] * A[3] / A[1], 0.0, 0.0])
    return -s + inflow + input_matrix(p) @ v


def steady_state(v, p):
    """The levels at which constant pump voltages ``v`` hold the tanks still.

    From ``ḣ = 0``: ``a_3 √(2g h_3) = (1−γ_2) k_2 v_2``, ``a_4 √(2g h_4) = (1−γ_1) k_1 v_1``,
    ``a_1 √(2g h_1) = γ_1 k_1 v_1 + (1−γ_2) k_2 v_2``, ``a_2 √(2g h_2) = γ_2 k_2 v_2 +
    (1−γ_1) k_1 v_1``. It is also the fixed point of the sampled model (Euler keeps
    equilibria).

    Parameters
    ----------
    v : array_like (2,)
        Pump voltages, V, non-negative.
    p : TankParameters
        The tanks.

    Returns
    -------
    ndarray (4,)
        ``h_1 … h_4`` in cm.
    """
    v = _voltages(v)
    if np.any(v < 0):
        raise ValueError(f"the pump voltages must be non-negative for a steady state, got {v!r}")
    (k1, k2), (g1, g2), a = p.k, p.gamma, np.array(p.a)
    q = np.array([g1 * k1 * v[0] + (1 - g2) * k2 * v[1], g2 * k2 * v[1] + (1 - g1) * k1 * v[0],
                  (1 - g2) * k2 * v[1], (1 - g1) * k1 * v[0]])   # outflow of each tank, cm³/s
    return (q / a) ** 2 / (2 * p.g)


def relative_gain(p):
    """Johansson's relative gain ``λ = γ_1 γ_2 / (γ_1 + γ_2 − 1)`` of the pairing (v1→y1, v2→y2).

    ``λ > 1`` (up to ``∞`` at ``γ_1 + γ_2 = 1``) in the minimum-phase range, ``λ < 0`` in the
    non-minimum-phase one: the steady-state gain is singular at the boundary.

    Parameters
    ----------
    p : TankParameters
        The tanks.

    Returns
    -------
    float
        ``inf`` at ``γ_1 + γ_2 = 1``.
    """
    g1, g2 = p.gamma
    den = g1 + g2 - 1
    return float("inf") if den == 0 else g1 * g2 / den


def time_constants(h, p):
    """``T_i = (A_i/a_i) √(2 h_i / g)`` (s), the time constants of the linearisation at ``h``.

    Parameters
    ----------
    h : array_like (4,)
        Levels, cm, positive.
    p : TankParameters
        The tanks.

    Returns
    -------
    ndarray (4,)
    """
    h = _levels(h)
    if np.any(h == 0):
        raise ValueError(f"the linearisation needs positive levels, got {h!r}")
    return np.array(p.A) / np.array(p.a) * np.sqrt(2 * h / p.g)


def linearization(h, p):
    """The continuous linearisation ``(A_c, B_c, C)`` at levels ``h`` (Johansson's eq. (2)).

    ``A_c = diag(−1/T_i)`` plus ``A_3/(A_1 T_3)`` at (1, 3) and ``A_4/(A_2 T_4)`` at (2, 4);
    ``B_c`` = :func:`input_matrix`; ``C`` picks ``h_1, h_2``.

    Parameters
    ----------
    h : array_like (4,)
        Levels, cm, positive (usually a :func:`steady_state`).
    p : TankParameters
        The tanks.

    Returns
    -------
    A : ndarray (4, 4)
    B : ndarray (4, 2)
    C : ndarray (2, 4)
    """
    T = time_constants(h, p)
    A = np.diag(-1.0 / T)
    A[0, 2] = p.A[2] / (p.A[0] * T[2])
    A[1, 3] = p.A[3] / (p.A[1] * T[3])
    C = np.eye(2, 4)
    return A, input_matrix(p), C


def zero_closed_form(h, p):
    """The two zeros from Johansson's ``(1 + s T_3)(1 + s T_4) = (1−γ_1)(1−γ_2)/(γ_1 γ_2)``.

    Parameters
    ----------
    h : array_like (4,)
        Levels, cm, positive.
    p : TankParameters
        The tanks.

    Returns
    -------
    ndarray of complex (2,)
        Sorted by real part; the larger is positive exactly when ``γ_1 + γ_2 < 1``.
    """
    T = time_constants(h, p)
    g1, g2 = p.gamma
    eta = (1 - g1) * (1 - g2) / (g1 * g2)
    r = np.roots([T[2] * T[3], T[2] + T[3], 1 - eta]).astype(complex)
    return r[np.argsort(r.real)]


# -- the sampled model ------------------------------------------------------------------
def _casadi(z):
    """CasADi when ``z`` is one of its symbols or matrices, else None. CasADi is imported only
    here, for a symbol that already exists (``import`` of this module does not load it)."""
    if type(z).__module__.split(".")[0] != "casadi":
        return None
    import casadi

    return casadi


def _pos(z):
    """``max(z, 0)`` on a number or a CasADi symbol (the model's functions take both)."""
    ca = _casadi(z)
    if ca is not None:
        return ca.fmax(z, 0)
    return max(z, 0.0)


def _inv_sqrt(h):
    ca = _casadi(h)
    if ca is not None:
        return 1 / ca.sqrt(ca.fmax(h, H_FLOOR))
    return 1 / np.sqrt(max(h, H_FLOOR))


def _G(x, p, ts, split="secant"):
    if not (isinstance(x, np.ndarray) and x.dtype == object):
        return _G_numeric(np.asarray(x, dtype=float), p, ts, split)
    c, A = p.c, p.A
    r = [_inv_sqrt(x[i]) for i in range(4)]
    d = [_pos(1 - ts * c[i] * r[i]) for i in range(4)]
    half = 0.5 if split == "tangent" else 1.0
    if split == "tangent":
        d = [1 - 0.5 * ts * c[i] * r[i] for i in range(4)]
    G13 = half * ts * c[2] * A[2] / A[0] * r[2]
    G24 = half * ts * c[3] * A[3] / A[1] * r[3]
    return np.array([[d[0], 0.0, G13, 0.0],
                     [0.0, d[1], 0.0, G24],
                     [0.0, 0.0, d[2], 0.0],
                     [0.0, 0.0, 0.0, d[3]]], dtype=object if _casadi(d[0]) is not None else float)


def _G_numeric(x, p, ts, split):
    """:func:`_G` on numbers, vectorised (the predictor calls it at every step of the horizon)."""
    c, A = p.c, p.A
    r = 1 / np.sqrt(np.maximum(x, H_FLOOR))
    half = 0.5 if split == "tangent" else 1.0
    d = 1 - 0.5 * ts * c * r if split == "tangent" else np.maximum(1 - ts * c * r, 0.0)
    G = np.diag(d)
    G[0, 2] = half * ts * c[2] * A[2] / A[0] * r[2]
    G[1, 3] = half * ts * c[3] * A[3] / A[1] * r[3]
    return G


def _f(x, p, ts, split):
    """The free term: zero for the secant split; for the tangent split what the tangent
    coefficients leave out of the (same) step, ``(G_secant(x) − G_tangent(x)) x``."""
    if split == "secant":
        return np.zeros(4)
    if not (isinstance(x, np.ndarray) and x.dtype == object):
        x = np.asarray(x, dtype=float)
        r = 1 / np.sqrt(np.maximum(x, H_FLOOR))
        tcr = ts * p.c * r
        out = (np.maximum(1 - tcr, 0.0) - (1 - 0.5 * tcr)) * x
        out[0] += 0.5 * tcr[2] * p.A[2] / p.A[0] * x[2]
        out[1] += 0.5 * tcr[3] * p.A[3] / p.A[1] * x[3]
        return out
    D = _G(x, p, ts, "secant") - _G(x, p, ts, "tangent")
    return np.array([sum(D[i, j] * x[j] for j in range(4)) for i in range(4)],
                    dtype=D.dtype)


def discrete_step(h, v, p, ts=TS):
    """One sample of the discretised process: ``h(k+1) = G(h) h + T B v`` (Euler, see the module).

    Parameters
    ----------
    h : array_like (4,)
        Levels, cm.
    v : array_like (2,)
        Pump voltages, V.
    p : TankParameters
        The tanks.
    ts : float
        Sampling period, s.

    Returns
    -------
    ndarray (4,)
    """
    h, v = _levels(h), _voltages(v)
    ts = as_real(ts, "ts", positive=True)
    return _G(h, p, ts) @ h + ts * input_matrix(p) @ v


def _jacobian(x, p, ts):
    x = np.asarray(x, dtype=float)
    c, A = p.c, p.A
    J = np.zeros((4, 4))
    for i in range(4):
        s = np.sqrt(max(x[i], H_FLOOR))
        J[i, i] = 1 - ts * c[i] / (2 * s) if s > ts * c[i] else 0.0
    J[0, 2] = ts * c[2] * A[2] / A[0] / (2 * np.sqrt(max(x[2], H_FLOOR)))
    J[1, 3] = ts * c[3] * A[3] / A[1] / (2 * np.sqrt(max(x[3], H_FLOOR)))
    return J


def quadruple_tank_model(setting="P-", ts=TS, gamma=None, name=None, split="tangent"):
    """The sampled quadruple tank as a package model (states ``h_1 … h_4`` in cm).

    ``x(k+1) = f(x) + G(x) x + b u`` with ``b = T B`` (4 x 2); ``u = (v_1, v_2)`` in V,
    ``y = (h_1, h_2)`` in cm. The exact Jacobian is given (``I + T A_c`` away from empty
    tanks). Both splits give the same step; they differ in what the paper's predictor
    carries through ``G`` (eq. 5):

    * ``"secant"``: ``f = 0`` and ``G(x)`` of the module docstring, each outflow
      ``c √h`` written as ``(c/√h) h``. The predictor then moves a level's outflow with the
      slope ``c/√h``, twice the true ``c/(2√h)``.
    * ``"tangent"`` (default): ``G_ii = 1 − T c_i/(2√h_i)``, ``G_13 = T c_13/(2√h_3)`` (the
      Jacobian's entries) and ``f(x) = (G_secant(x) − G_tangent(x)) x``, so the paper's frozen
      coefficients propagate an input change as the linearisation does.

    Parameters
    ----------
    setting : {"P-", "P+"}
        Johansson's pump gains and valves.
    ts : float
        Sampling period, s.
    gamma : tuple of 2 float, optional
        Other valve splits (the pump gains stay those of ``setting``).
    name : str, optional
        The model's label (default names the setting and the valves).
    split : {"secant", "tangent"}
        How the step is split into ``f`` and ``G(x) x`` (see above).

    Returns
    -------
    Model
    """
    if split not in ("secant", "tangent"):
        raise ValueError(f"split must be 'secant' or 'tangent', got {split!r}")
    p = tank_parameters(setting, gamma)
    ts = as_real(ts, "ts", positive=True)
    B = ts * input_matrix(p)
    x_op = np.array(OPERATING_POINTS[setting]["h"])

    def G(x):
        return _G(x, p, ts, split)

    def f(x):
        return _f(x, p, ts, split)

    def jac(x, u):
        return _jacobian(x, p, ts), B

    label = name or f"quadruple tank {setting} (γ1={p.gamma[0]:.2f}, γ2={p.gamma[1]:.2f})"
    model = Model(f, G, B, np.eye(2, 4), jacobian=jac, name=label, x_check=x_op)
    model.parameters, model.ts = p, ts
    return model


def quadruple_tank_settings(Hp=30, Hu=3, Q=1.0, R=0.1, h_min=0.5, h_max=H_MAX, v_min=0.0,
                            v_max=V_MAX, **kw):
    """The MPC settings of the tank studies: pump and level bounds per channel.

    Parameters
    ----------
    Hp : int
        Prediction horizon (30 samples = 150 s at ``T = 5 s``; the non-minimum-phase
        setting needs a horizon longer than its zero's time scale ``1/s_0 ≈ 80 s``).
    Hu : int
        Control horizon.
    Q : float or array_like
        Level-error weight (a scalar: the same on both levels, cm⁻²).
    R : float or array_like
        Move weight (V⁻²).
    h_min, h_max : float
        Bounds on the measured levels ``h_1, h_2``, cm (the tanks are 20 cm high).
    v_min, v_max : float
        Pump voltage range, V.
    **kw
        More :class:`~nmpc_teach.MPCSettings` fields (``du_max``, ``soft_output`` …).

    Returns
    -------
    MPCSettings
    """
    return MPCSettings(Hp=Hp, Hu=Hu, Q=Q, R=R, u_min=[v_min, v_min], u_max=[v_max, v_max],
                       y_min=[h_min, h_min], y_max=[h_max, h_max], nu=2, ny=2, **kw)


def discretisation_error(setting="P-", ts=TS, duration=200.0, v=None):
    """How far the sampled model drifts from the exact flow of eq. (1) after a pump step.

    Starts at the setting's operating point, raises both pumps by 0.5 V (or applies ``v``)
    and compares the sampled levels with ``scipy.integrate.solve_ivp`` (tolerance 1e-10) at
    every sample.

    Parameters
    ----------
    setting : {"P-", "P+"}
        The operating point.
    ts : float
        Sampling period, s.
    duration : float
        Length of the comparison, s.
    v : array_like (2,), optional
        The pump voltages after the step.

    Returns
    -------
    float
        ``max_k |h_sampled(k) − h_exact(k T)| / max_k |h_exact(k T) − h(0)|`` (relative to
        the size of the response).
    """
    p = tank_parameters(setting)
    ts = as_real(ts, "ts", positive=True)
    op = OPERATING_POINTS[setting]
    h0 = np.array(op["h"], dtype=float)
    v = np.array(op["v"]) + 0.5 if v is None else _voltages(v)
    n = int(round(duration / ts))
    t = ts * np.arange(n + 1)
    import scipy.integrate

    sol = scipy.integrate.solve_ivp(lambda _t, h: continuous_rhs(np.maximum(h, 0), v, p),
                                    (0, t[-1]), h0, t_eval=t, rtol=1e-10, atol=1e-10)
    h, hs = h0.copy(), [h0]
    for _ in range(n):
        h = discrete_step(h, v, p, ts)
        hs.append(h)
    hs = np.array(hs)
    exact = sol.y.T
    return float(np.max(np.abs(hs - exact)) / np.max(np.abs(exact - h0)))
