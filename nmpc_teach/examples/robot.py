"""Example 1 of Section V: the one-link flexible-joint robot in a vertical plane.

Continuous-time equations (Section V, with ``x1 = θ_l``, ``x2 = θ̇_l``, ``x3 = θ_m``,
``x4 = θ̇_m``, ``u = T``)::

    ẋ1 = x2
    ẋ2 = [−k x1 − (m_l a + m_p b) g sin x1 − (c_l + d) x2 + (k/r) x3 + (d/r) x4] / J_l,eq
    ẋ3 = x4
    ẋ4 = [(k/r) x1 + (d/r) x2 − (k/r²) x3 − (c_m + d/r²) x4 + u] / J_m,eq
    y  = x1

with ``J_l,eq = m_l a² + J_l + m_p b² + J_p`` and ``J_m,eq = J_m + J_s/r²``.

Reading of the paper: its equation writes ``m_1, J_1, c_1`` where Table I lists the
link's ``m_l, J_l, c_l`` (the subscript "l" for link printed like a "1"); we use the
link's values. ``g = 9.81``.

The discrete model (14) is the forward-Euler step with period ``ts`` and the grouped
constants ``c1 … c10`` (:func:`robot_constants`). In the collection's form
``x(k+1) = f(x) + G x + b u`` its one nonlinear term ``ts c2 sin x1`` is ``f``, and every
linear coupling is in ``G``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np

from scipy.linalg import expm

from .._checks import as_int, as_real
from ..models import LinearModel, StrictFeedbackModel
from ..settings import MPCSettings

__all__ = ["RobotParameters", "ROBOT_TABLE_I", "robot_constants", "flexible_joint_robot",
           "robot_continuous_rhs", "robot_plant", "robot_reference", "square_wave",
           "robot_settings", "robot_input_coefficient", "GRAVITY",
           "linearized_robot", "robot_equilibrium"]

GRAVITY = 9.81
"""Gravitational acceleration, m/s² (not in Table I)."""


@dataclass(frozen=True)
class RobotParameters:
    """Table I of the paper (SI units).

    Attributes
    ----------
    a : distance from sprocket centre to link C.G.
    b : distance from sprocket centre to payload C.G.
    J_m : motor inertia.
    J_s : sprocket inertia.
    J_l : link inertia about its C.G.
    J_p : payload inertia about its C.G.
    m_l : link mass.
    m_p : payload mass.
    k : spring stiffness.
    d : spring internal damping.
    c_m : viscous friction at the motor bearing.
    c_l : viscous friction at the joint bearing.
    r : gear ratio.
    g : gravity (not in Table I; 9.81).
    """

    a: float = 0.09443
    b: float = 0.254
    J_m: float = 0.000525
    J_s: float = 0.00005
    J_l: float = 0.07
    J_p: float = 0.0005
    m_l: float = 3.545
    m_p: float = 1.0
    k: float = 6.77
    d: float = 0.001507
    c_m: float = 0.02
    c_l: float = 0.01
    r: float = 5.3
    g: float = GRAVITY

    def __post_init__(self):
        for f in fields(self):
            v = as_real(getattr(self, f.name), f.name, allow_inf=True)
            if not np.isfinite(v):
                raise ValueError(f"{f.name} must be finite, got {v!r}")
        for name in ("J_m", "k", "r"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        if self.link_inertia <= 0:
            raise ValueError("the link's total inertia must be positive, "
                             f"got {self.link_inertia!r}")

    @property
    def link_inertia(self):
        """``J_l,eq = m_l a² + J_l + m_p b² + J_p``."""
        return self.m_l * self.a ** 2 + self.J_l + self.m_p * self.b ** 2 + self.J_p

    @property
    def motor_inertia(self):
        """``J_m,eq = J_m + J_s / r²``."""
        return self.J_m + self.J_s / self.r ** 2


ROBOT_TABLE_I = RobotParameters()
"""Table I of the paper as :class:`RobotParameters`."""


def robot_constants(params: RobotParameters = ROBOT_TABLE_I):
    """The grouped constants ``c1 … c10`` of eq. (14).

    Parameters
    ----------
    params : RobotParameters
        Table I (default :data:`ROBOT_TABLE_I`).

    Returns
    -------
    dict
        ``{"c1": …, …, "c10": …}``: ``ẋ2 = c1 x1 + c2 sin x1 + c3 x2 + c4 x3 + c5 x4`` and
        ``ẋ4 = c6 x1 + c7 x2 + c8 x3 + c9 x4 + c10 u``.
    """
    p = params
    Jl, Jm = p.link_inertia, p.motor_inertia
    return {
        "c1": -p.k / Jl,
        "c2": -(p.m_l * p.a + p.m_p * p.b) * p.g / Jl,
        "c3": -(p.c_l + p.d) / Jl,
        "c4": p.k / (p.r * Jl),
        "c5": p.d / (p.r * Jl),
        "c6": p.k / (p.r * Jm),
        "c7": p.d / (p.r * Jm),
        "c8": -p.k / (p.r ** 2 * Jm),
        "c9": -(p.c_m + p.d / p.r ** 2) / Jm,
        "c10": 1.0 / Jm,
    }


def _check_ts(ts):
    return as_real(ts, "ts", positive=True)


def _check_params(params):
    if not isinstance(params, RobotParameters):
        raise ValueError(f"params must be a RobotParameters, got {params!r}")
    return params


def flexible_joint_robot(ts=0.01, params: RobotParameters = ROBOT_TABLE_I):
    """The discrete model (14) as a :class:`~nmpc_teach.StrictFeedbackModel`.

    Parameters
    ----------
    ts : float
        Sampling period (the paper: 0.01 s).
    params : RobotParameters
        Table I.

    Returns
    -------
    StrictFeedbackModel
        ``f(x) = [0, ts c2 sin x1, 0, 0]``; channel coefficients
        ``g = [ts, ts c4, ts, ts c10]``; the other linear couplings of (14) in
        ``linear``; output ``y = x1``; the analytic Jacobian of the step. Its attribute
        ``constants`` holds ``c1 … c10`` and ``ts`` the period.
    """
    ts = _check_ts(ts)
    c = robot_constants(_check_params(params))
    L = np.array([
        [1.0, 0.0, 0.0, 0.0],
        [ts * c["c1"], 1.0 + ts * c["c3"], 0.0, ts * c["c5"]],
        [0.0, 0.0, 1.0, 0.0],
        [ts * c["c6"], ts * c["c7"], ts * c["c8"], 1.0 + ts * c["c9"]],
    ])
    gvec = np.array([ts, ts * c["c4"], ts, ts * c["c10"]])
    A_lin = L + np.diag(gvec[:-1], 1)
    B = np.array([0.0, 0.0, 0.0, gvec[-1]])
    c2ts = ts * c["c2"]

    def f(x):
        return np.array([0.0, c2ts * np.sin(x[0]), 0.0, 0.0])

    def g(x):
        return gvec

    def jac(x, u):
        A = A_lin.copy()
        A[1, 0] += c2ts * np.cos(x[0])
        return A, B

    model = StrictFeedbackModel(f, g, [1.0, 0.0, 0.0, 0.0], linear=L, jacobian=jac,
                                name=f"flexible-joint robot (14), ts={ts:g}")
    model.constants = c
    model.ts = ts
    return model


def robot_input_coefficient(ts=0.01, params: RobotParameters = ROBOT_TABLE_I):
    """The only path from ``u(k)`` to ``y`` within three steps: ``∂y(k+3)/∂u(k) = ts³ c5 c10``.

    ``u(k)`` reaches ``x4(k+1)`` (coefficient ``ts c10``), then ``x2(k+2)`` through the
    spring *damping* term ``c5 = d/(r J_l,eq)`` (``x3`` only gets it at ``k+2``), then
    ``x1(k+3) = y(k+3)`` through ``ts``. The stiff path via ``c4`` arrives one step later.
    So ``y(k+1)`` and ``y(k+2)`` do not depend on ``u(k)`` at all. The same delay is why
    (14) has the form (1) for ``Hp ≤ 3`` (Section V): ``u(k)`` first reaches ``x1``, the
    argument of ``sin``, at ``k+3``, so it enters a nonlinear term only in ``x2(k+4)``.

    Parameters
    ----------
    ts : float
        Sampling period (the paper: 0.01 s).
    params : RobotParameters
        Table I (default :data:`ROBOT_TABLE_I`).

    Returns
    -------
    float
        ``ts³ c5 c10``.
    """
    ts = _check_ts(ts)
    c = robot_constants(_check_params(params))
    return ts ** 3 * c["c5"] * c["c10"]


def robot_continuous_rhs(params: RobotParameters = ROBOT_TABLE_I):
    """The continuous-time right-hand side ``ẋ = F(x, u)`` of Section V.

    Parameters
    ----------
    params : RobotParameters
        Table I (default :data:`ROBOT_TABLE_I`).

    Returns
    -------
    callable
        ``rhs(t, x, u) -> ndarray (4,)``, in the argument order of
        :func:`scipy.integrate.solve_ivp` (``u`` passed through ``args``).
    """
    c = robot_constants(params)

    def rhs(t, x, u):
        return np.array([
            x[1],
            c["c1"] * x[0] + c["c2"] * np.sin(x[0]) + c["c3"] * x[1] + c["c4"] * x[2]
            + c["c5"] * x[3],
            x[3],
            c["c6"] * x[0] + c["c7"] * x[1] + c["c8"] * x[2] + c["c9"] * x[3] + c["c10"] * u,
        ])

    return rhs


def robot_plant(ts=0.01, params: RobotParameters = ROBOT_TABLE_I, rtol=1e-8, atol=1e-10):
    """The continuous plant integrated over one period with the input held (ZOH).

    A more realistic "actual plant" than the Euler model (14). Uses
    :func:`scipy.integrate.solve_ivp` (RK45).

    Parameters
    ----------
    ts : float
        Sampling period: the length of each integration (the paper: 0.01 s).
    params : RobotParameters
        Table I (default :data:`ROBOT_TABLE_I`).
    rtol, atol : float
        Relative and absolute tolerances of ``solve_ivp``.

    Returns
    -------
    callable
        ``plant(x, u, k) -> x(k+1)``, the protocol of :func:`nmpc_teach.simulate`.
    """
    ts = _check_ts(ts)
    rtol, atol = as_real(rtol, "rtol", positive=True), as_real(atol, "atol", positive=True)
    rhs = robot_continuous_rhs(_check_params(params))
    from scipy.integrate import solve_ivp     # here: half a second to import, for this plant only

    def plant(x, u, k=None):
        sol = solve_ivp(rhs, (0.0, ts), np.asarray(x, dtype=float), args=(float(u),),
                        rtol=rtol, atol=atol)
        if not sol.success:  # pragma: no cover - RK45 on this smooth system does not fail
            raise RuntimeError(f"integration failed at step {k}: {sol.message}")
        return sol.y[:, -1]

    return plant


def square_wave(steps, ts=0.01, amplitude=10.0, frequency=0.05):
    """``amplitude · sign`` square wave sampled at ``k ts``: ``+A`` on the first half period.

    The level at step ``k`` is set by the integer count of half periods in ``k ts``
    (computed with a small tolerance, so ``k ts`` exactly on a switch switches).

    Parameters
    ----------
    steps : int
        Number of samples ``k = 0 … steps−1``.
    ts : float
        Sampling period.
    amplitude : float
        The level ``A`` (the paper: 10).
    frequency : float
        In Hz (the paper: 0.05, a 20 s period).

    Returns
    -------
    ndarray (steps,)
        ``±amplitude``.
    """
    ts = _check_ts(ts)
    if not (np.isfinite(frequency) and frequency > 0):
        raise ValueError(f"frequency must be positive, got {frequency!r}")
    steps = as_int(steps, "steps", minimum=1)
    amplitude = as_real(amplitude, "amplitude")
    half = 0.5 / frequency
    k = np.arange(steps)
    n_half = np.floor(k * ts / half + 1e-9).astype(int)
    return float(amplitude) * np.where(n_half % 2 == 0, 1.0, -1.0)


def robot_reference(steps=6000, ts=0.01, amplitude=10.0, frequency=0.05, extra=10):
    """The reference of Example 1: a square wave through ``1/(s³ + 6s² + 12s + 8)``.

    The filter ``1/(s+2)³`` has DC gain 1/8, so the reference settles at
    ``± amplitude/8`` (±1.25 rad for the paper's amplitude 10, read as ±10). The filter is
    discretised exactly for the piecewise-constant square wave (zero-order hold: one matrix
    exponential, :func:`scipy.linalg.expm`) and run from rest.

    Parameters
    ----------
    steps : int
        Number of samples of the run (6000 for the paper's 60 s).
    ts : float
        Sampling period.
    amplitude, frequency : float
        Of the square wave (the paper: 10 and 0.05 Hz).
    extra : int
        Extra samples beyond ``steps`` so that ``r(k+1) … r(k+Hp)`` exist at the end.

    Returns
    -------
    ndarray (steps + extra,)
        ``r(0) … r(steps+extra−1)``.
    """
    ts = _check_ts(ts)
    n = as_int(steps, "steps", minimum=1) + as_int(extra, "extra", minimum=0)
    if n < 1:
        raise ValueError(f"steps + extra must be positive, got {steps!r} + {extra!r}")
    square_wave(1, ts, amplitude, frequency)        # checks amplitude and frequency
    return _filtered_square_wave(n, ts, float(amplitude), float(frequency)).copy()


def _filter_zoh(ts):
    """``1/(s³ + 6s² + 12s + 8)`` in controllable canonical form, sampled exactly for a
    piecewise-constant input (zero-order hold): ``Ad = e^{A ts}``, ``Bd = ∫₀^ts e^{A t} B dt``
    from one matrix exponential of ``[[A, B], [0, 0]] ts``; ``Cd = (1, 0, 0)``."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-8.0, -12.0, -6.0]])
    M = np.zeros((4, 4))
    M[:3, :3], M[2, 3] = A * ts, ts
    E = expm(M)
    return E[:3, :3], E[:3, 3], np.array([1.0, 0.0, 0.0])


@lru_cache(maxsize=32)
def _filtered_square_wave(n, ts, amplitude, frequency):
    # Deterministic and the same for every run of a given length: filtered once per
    # (n, ts, amplitude, frequency); read-only (robot_reference hands out copies).
    sq = square_wave(n, ts, amplitude, frequency)
    Ad, Bd, Cd = _filter_zoh(ts)
    x = np.zeros(3)
    out = np.empty(n)
    for k in range(n):
        out[k] = Cd @ x
        x = Ad @ x + Bd * sq[k]
    out.flags.writeable = False
    return out


def robot_settings(Hp=3, Hu=2, Q=1000.0, R=100.0, **kw):
    """The paper's MPC settings of Example 1 (``Hp=3, Hu=2, Q=1000 I, R=100 I``, no bounds).

    Parameters
    ----------
    Hp : int
        Prediction horizon (the paper: 3).
    Hu : int
        Control horizon (the paper: 2).
    Q : float or array_like
        Output weight of eq. (7) (a scalar means ``Q I``; the paper: 1000).
    R : float or array_like
        Input-rate weight of eq. (7) (the paper: 100).
    **kw
        Further :class:`~nmpc_teach.MPCSettings` fields (bounds, ``method``, ...).

    Returns
    -------
    MPCSettings
    """
    return MPCSettings(Hp=Hp, Hu=Hu, Q=Q, R=R, **kw)


def linearized_robot(x1=0.0, ts=0.01, params: RobotParameters = ROBOT_TABLE_I):
    """The Jacobian of (14) at the rest state with link angle ``x1``, as a LinearModel.

    Parameters
    ----------
    x1 : float
        The link angle (rad); the other states and the input are 0.
    ts : float
        Sampling period.
    params : RobotParameters
        Table I (default :data:`ROBOT_TABLE_I`).

    Returns
    -------
    LinearModel
        ``A = ∂x(k+1)/∂x``, ``B = ∂x(k+1)/∂u`` at that point, output ``y = x1``.

    Notes
    -----
    At ``ts = 0.01`` it has one finite zero (:func:`nmpc_teach.analysis.transmission_zeros`),
    far outside the unit circle (near −44): the Euler-sampled model has a strongly
    non-minimum-phase zero, close to ``1 − ts c4 / c5``, set by the ratio of the stiff
    (``c4``) to the damping (``c5``) path from the motor to the link (the continuous plant
    has no finite zero through ``c4`` alone; the damping path adds one, and sampling moves it).
    """
    model = flexible_joint_robot(ts, params)
    A, B = model.jacobian(np.array([float(x1), 0.0, 0.0, 0.0]), 0.0)
    return LinearModel(A, B, model.C, name=f"robot linearised at x1={float(x1):g}")


def robot_equilibrium(x1, params: RobotParameters = ROBOT_TABLE_I):
    """The rest state holding the link at angle ``x1`` and the torque that holds it.

    Setting ``ẋ = 0``: ``x2 = x4 = 0``, ``x3 = −(c1 x1 + c2 sin x1)/c4``,
    ``u = −(c6 x1 + c8 x3)/c10``.

    Parameters
    ----------
    x1 : float
        The link angle (rad).
    params : RobotParameters
        Table I (default :data:`ROBOT_TABLE_I`).

    Returns
    -------
    x : ndarray (4,)
        The rest state ``[x1, 0, x3, 0]``.
    u : float
        The holding torque.
    """
    c = robot_constants(params)
    x1 = as_real(x1, "x1")
    x3 = -(c["c1"] * x1 + c["c2"] * np.sin(x1)) / c["c4"]
    u = -(c["c6"] * x1 + c["c8"] * x3) / c["c10"]
    return np.array([x1, 0.0, x3, 0.0]), float(u)
