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

import numpy as np

from .._checks import as_int, as_real
from ..models import StrictFeedbackModel

__all__ = ["RobotParameters", "ROBOT_TABLE_I", "robot_constants", "flexible_joint_robot",
           "robot_continuous_rhs", "robot_plant", "robot_reference", "square_wave",
           "robot_settings", "robot_input_coefficient", "run_example1", "DivergenceGuard",
           "reproduce_fig2_fig3", "draw_fig2", "draw_fig3", "GRAVITY",
           "linearized_robot", "transmission_zeros", "unconstrained_gain", "closed_loop_matrix",
           "closed_loop_spectral_radius", "robot_equilibrium",
           "smallest_stable_horizon", "example1_metrics"]

GRAVITY = 9.81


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
            raise ValueError(f"the link's total inertia must be positive, got {self.link_inertia!r}")

    @property
    def link_inertia(self):
        """``J_l,eq = m_l a² + J_l + m_p b² + J_p``."""
        return self.m_l * self.a ** 2 + self.J_l + self.m_p * self.b ** 2 + self.J_p

    @property
    def motor_inertia(self):
        """``J_m,eq = J_m + J_s / r²``."""
        return self.J_m + self.J_s / self.r ** 2


ROBOT_TABLE_I = RobotParameters()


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
            c["c1"] * x[0] + c["c2"] * np.sin(x[0]) + c["c3"] * x[1] + c["c4"] * x[2] + c["c5"] * x[3],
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
    from scipy.integrate import solve_ivp

    ts = _check_ts(ts)
    rtol, atol = as_real(rtol, "rtol", positive=True), as_real(atol, "atol", positive=True)
    rhs = robot_continuous_rhs(_check_params(params))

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
    discretised exactly for the piecewise-constant square wave (zero-order hold,
    :func:`scipy.signal.cont2discrete`) and run from rest.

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
    from scipy import signal

    ts = _check_ts(ts)
    n = as_int(steps, "steps", minimum=1) + as_int(extra, "extra", minimum=0)
    if n < 1:
        raise ValueError(f"steps + extra must be positive, got {steps!r} + {extra!r}")
    sq = square_wave(n, ts, amplitude, frequency)
    num, den = [1.0], [1.0, 6.0, 12.0, 8.0]
    Ad, Bd, Cd, Dd, _ = signal.cont2discrete(signal.tf2ss(num, den), ts, method="zoh")
    x = np.zeros(Ad.shape[0])
    out = np.empty(n)
    Bd, Cd = Bd.reshape(-1), Cd.reshape(-1)
    for k in range(n):
        out[k] = Cd @ x + Dd.item() * sq[k]
        x = Ad @ x + Bd * sq[k]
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
    from ..settings import MPCSettings

    return MPCSettings(Hp=Hp, Hu=Hu, Q=Q, R=R, **kw)


def run_example1(steps=6000, ts=0.01, settings=None, observer=True, iterations=2, initial_guess=0.1,
                 warm_start=False, plant="model", x0=None, noise_std=0.0, progress=False,
                 divergence_limit=1e3):
    """Run Example 1's closed loop and return the :class:`~nmpc_teach.SimulationResult`.

    Parameters
    ----------
    steps : int
        Samples (6000 = the paper's 60 s at ts = 0.01).
    ts : float
        Sampling period of the model (14) and of the plant.
    settings : MPCSettings, optional
        Default :func:`robot_settings` (the paper's).
    observer : bool
        True: output feedback through :class:`~nmpc_teach.NewtonObserver` (``N = 4``);
        False: full-state feedback.
    iterations : int
        Newton steps per observer update (eq. 13; the paper: 2).
    initial_guess : float or array_like (4,)
        The observer's Newton start ``x̂^1(k−3)`` (the paper: 0.1).
    warm_start : bool
        Start each update from the previous estimate instead (the paper: False); see
        :class:`~nmpc_teach.NewtonObserver`.
    plant : {"model", "continuous"}
        The actual plant: the Euler model (14) itself or :func:`robot_plant`.
    x0 : array_like (4,), optional
        The plant's initial state (default: rest, 0).
    noise_std : float
        Measurement noise.
    progress : bool
        Show a tqdm progress bar.
    divergence_limit : float
        See :class:`DivergenceGuard`; ``res.diverged_at`` is the step (or None).

    Returns
    -------
    SimulationResult
        With two extra attributes: ``observer`` (the :class:`~nmpc_teach.NewtonObserver`
        or None) and ``diverged_at`` (int or None; every signal after it is NaN).
    """
    from ..controller import NMPC
    from ..observer import NewtonObserver
    from ..simulation import simulate

    model = flexible_joint_robot(ts)
    settings = robot_settings() if settings is None else settings
    mpc = NMPC(model, settings)
    obs = (NewtonObserver(model, iterations=iterations, initial_guess=initial_guess,
                          warm_start=warm_start) if observer else None)
    if plant == "model":
        actual = model
    elif plant == "continuous":
        actual = robot_plant(ts)
    else:
        raise ValueError(f"plant must be 'model' or 'continuous', got {plant!r}")
    ref = robot_reference(steps, ts, extra=settings.Hp + 1)
    x0 = np.zeros(4) if x0 is None else x0
    guard = DivergenceGuard(actual, limit=divergence_limit)
    res = simulate(guard, mpc, ref, steps, x0, observer=obs, output=model.output,
                   noise_std=noise_std, ts=ts, progress=progress)
    res.observer = obs
    res.diverged_at = guard.diverged_at
    if guard.diverged_at is not None:
        k = guard.diverged_at
        for name in ("y", "u", "du", "x_hat"):
            getattr(res, name)[k + 1:] = np.nan
        res.x[k + 1:] = np.nan
    return res


class DivergenceGuard:
    """Wrap a plant; once ``‖x‖_inf`` exceeds ``limit``, stop moving (hold the state).

    A closed loop that goes unstable would otherwise run into floating-point overflow.
    ``diverged_at`` is the first step whose next state crossed the limit (None if none);
    :func:`run_example1` blanks every signal after it (NaN), so metrics over the run are
    NaN and a diverged run cannot pass for a tracking one.

    Parameters
    ----------
    plant : callable
        The wrapped plant ``plant(x, u, k) -> x_next`` (a Model or a callable).
    limit : float
        The bound on ``‖x‖_inf`` and on ``|u|`` (positive).

    Attributes
    ----------
    diverged_at : int or None
        The step at which the limit was first crossed.
    """

    def __init__(self, plant, limit=1e3):
        if not (np.isfinite(limit) and limit > 0):
            raise ValueError(f"limit must be a positive number, got {limit!r}")
        self.plant, self.limit, self.diverged_at = plant, float(limit), None

    def __call__(self, x, u, k=None):
        """One step of the wrapped plant, or ``x`` itself once the limit was crossed.

        Parameters
        ----------
        x : array_like (m,)
            The state ``x(k)``.
        u : float
            The input ``u(k)``.
        k : int, optional
            The step (recorded in ``diverged_at``).

        Returns
        -------
        ndarray (m,)
            ``plant(x, u, k)``; ``x`` unchanged when ``u`` or that next state is not finite
            or exceeds ``limit``, and at every step after that.
        """
        if self.diverged_at is not None:
            return np.asarray(x, dtype=float)
        if not np.isfinite(u) or abs(u) > self.limit:
            self.diverged_at = k
            return np.asarray(x, dtype=float)
        xn = np.asarray(self.plant(x, u, k), dtype=float)
        if not np.all(np.isfinite(xn)) or np.max(np.abs(xn)) > self.limit:
            self.diverged_at = k
            return np.asarray(x, dtype=float)
        return xn


def example1_metrics(res, start=0):
    """The numbers reported for one Example 1 run (a dict of floats).

    ``rms_error``, ``max_error`` (of ``y − r``), ``u_min``, ``u_max``, ``du_max_abs``,
    ``du_total_variation`` (``Σ|Δu|``, the input effort), ``diverged_at`` (−1 when the run
    did not diverge), ``x1_abs_max`` and the largest estimation error per state
    (``est_err_x1_max`` …; NaN without an observer).

    Parameters
    ----------
    res : SimulationResult
        A run of :func:`run_example1`.
    start : int
        The first step of the window (the metrics cover ``start`` to the end).

    Returns
    -------
    dict
        ``{name: float}`` as listed above.
    """
    m = res.metrics(start=start)
    est = res.x_hat - res.x[:-1]
    good = np.all(np.isfinite(est), axis=1)
    out = {k: float(v) for k, v in m.items()}
    out["du_total_variation"] = float(np.sum(np.abs(res.du[start:])))
    d = getattr(res, "diverged_at", None)
    out["diverged_at"] = float(-1 if d is None else d)
    out["x1_abs_max"] = float(np.nanmax(np.abs(res.x[:, 0])))
    for i in range(4):
        out[f"est_err_x{i + 1}_max"] = float(np.abs(est[good, i]).max()) if good.any() else float("nan")
    return out


def reproduce_fig2_fig3(out_dir=None, fast=False, settings=None, plant="model", dpi=110, verbose=True):
    """Run Example 1 (60 s, or 10 s when ``fast``) and draw Fig. 2 and Fig. 3.

    Parameters
    ----------
    out_dir : str or Path, optional
        Where to write ``fig2_example1.png`` and ``fig3_example1.png``; nothing is
        written when None.
    fast : bool
        A 1000-step run instead of 6000.
    settings : MPCSettings, optional
        Default: the paper's (:func:`robot_settings`).
    plant : {"model", "continuous"}
        The actual plant (see :func:`run_example1`).
    dpi : int
        Resolution of the written PNG files.
    verbose : bool
        Print the metrics.

    Returns
    -------
    dict
        ``{"metrics": {name: float}, "paths": [str, ...]}``: the output-feedback run's
        tracking metrics (``rms_error``, ``max_error``, ``u_min``, ``u_max``, ``du_max_abs``,
        estimation-error maxima, ...), those of the full-state run under ``"state_feedback_*"``
        keys, ``"input_coefficient"`` (``∂y(k+3)/∂u(k)``), ``"zero"`` (the sampled model's
        zero), ``"paper_spectral_radius"`` (of the linearised unconstrained loop, worst of
        x1 = 0 and 1.25), ``"found_Hp"`` (:func:`smallest_stable_horizon` at the same R) and
        that run's metrics under ``"found_*"``; and the written files.
    """
    from pathlib import Path

    steps = 1000 if fast else 6000
    settings = robot_settings() if settings is None else settings
    res = run_example1(steps, settings=settings, observer=True, plant=plant)
    full = run_example1(steps, settings=settings, observer=False, plant=plant)
    metrics = {"steps": float(steps), "Hp": float(settings.Hp), "Hu": float(settings.Hu)}
    metrics.update(example1_metrics(res))
    metrics.update({f"state_feedback_{k}": v for k, v in example1_metrics(full).items()
                    if not k.startswith("est_")})
    metrics["input_coefficient"] = float(robot_input_coefficient(0.01))
    metrics["zero"] = float(np.real(transmission_zeros(linearized_robot(0.0))[0]))
    metrics["paper_spectral_radius"] = max(closed_loop_spectral_radius(
        settings.Hp, settings.Hu, settings.Q, settings.R, a) for a in (0.0, 1.25))
    Hp_found, _ = smallest_stable_horizon(R=settings.R, Q=settings.Q, Hu=settings.Hu)
    if Hp_found is not None:
        found = run_example1(steps, settings=settings.replace(Hp=Hp_found), observer=True, plant=plant)
        metrics["found_Hp"] = float(Hp_found)
        metrics.update({f"found_{k}": v for k, v in example1_metrics(found).items()})
    metrics["reference_abs_max"] = float(np.abs(res.r).max())
    paths = []
    if out_dir is not None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        fig = Figure(figsize=(8, 7), layout="constrained")
        FigureCanvasAgg(fig)
        draw_fig2(fig.subplots(3, 1, sharex=True), res, full)
        fig.suptitle(f"Example 1, Hp={settings.Hp}, Hu={settings.Hu}, Q={settings.Q}, R={settings.R}")
        p2 = out / "fig2_example1.png"
        fig.savefig(p2, dpi=dpi)
        fig = Figure(figsize=(8, 7), layout="constrained")
        FigureCanvasAgg(fig)
        draw_fig3(fig.subplots(4, 1, sharex=True), res)
        p3 = out / "fig3_example1.png"
        fig.savefig(p3, dpi=dpi)
        paths = [str(p2), str(p3)]
    if verbose:
        for k, v in metrics.items():
            print(f"{k:>34s} = {v:.6g}")
        for p in paths:
            print("wrote", p)
    return {"metrics": metrics, "paths": paths}


def draw_fig2(axes, res, full=None):
    """Fig. 2 on three axes: (a) output vs reference, (b) input, (c) input rate.

    Parameters
    ----------
    axes : sequence of three matplotlib.axes.Axes
        Drawn into, top to bottom.
    res : SimulationResult
        The output-feedback run (:func:`run_example1`).
    full : SimulationResult, optional
        A full-state-feedback run whose output is added to panel (a).
    """
    a, b, c = axes
    a.plot(res.t, res.r, "k--", lw=1, label="reference r")
    a.plot(res.t, res.y, lw=1.2, label="y (observer feedback)")
    if full is not None:
        a.plot(full.t, full.y, lw=1, alpha=0.7, label="y (full-state feedback)")
    a.set_ylabel("θ_l  [rad]")
    a.legend(loc="upper right", fontsize=8)
    a.set_title("(a) output vs reference")
    b.plot(res.t, res.u, lw=1)
    b.set_ylabel("u = T  [N m]")
    b.set_title("(b) input")
    c.plot(res.t, res.du, lw=1)
    c.set_ylabel("Δu")
    c.set_xlabel("t [s]")
    c.set_title("(c) input rate")


def draw_fig3(axes, res):
    """Fig. 3 on four axes: the estimation errors ``x̂_i − x_i``.

    Parameters
    ----------
    axes : sequence of four matplotlib.axes.Axes
        One per state, top to bottom.
    res : SimulationResult
        An output-feedback run (``res.x_hat`` is NaN during the observer's start-up).
    """
    est = res.x_hat - res.x[:-1]
    for i, ax in enumerate(axes):
        ax.plot(res.t, est[:, i], lw=1)
        ax.set_ylabel(f"x̂{i + 1} − x{i + 1}")
    axes[0].set_title("estimation errors (NaN during the observer's start-up)")
    axes[-1].set_xlabel("t [s]")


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
    """
    from ..models import LinearModel

    model = flexible_joint_robot(ts, params)
    A, B = model.jacobian(np.array([float(x1), 0.0, 0.0, 0.0]), 0.0)
    return LinearModel(A, B, model.C, name=f"robot linearised at x1={float(x1):g}")


def transmission_zeros(model):
    """Finite zeros of ``C (zI − A)^{-1} B`` of a LinearModel (Rosenbrock pencil).

    For the robot at ``ts = 0.01`` there is one, far outside the unit circle (near −44):
    the Euler-sampled model has a strongly non-minimum-phase zero, close to
    ``1 − ts c4 / c5``, set by the ratio of the stiff (``c4``) to the damping (``c5``)
    path from the motor to the link (the continuous plant has no finite zero through
    ``c4`` alone; the damping path adds one, and sampling moves it).

    Parameters
    ----------
    model : LinearModel
        A SISO linear model (e.g. :func:`linearized_robot`).

    Returns
    -------
    ndarray of complex
        The finite generalised eigenvalues of the pencil ``([A, B; C, 0], [I, 0; 0, 0])``,
        sorted.
    """
    from scipy.linalg import eigvals

    A, B, C = model.A, model.B.reshape(-1, 1), model.C.reshape(1, -1)
    m = A.shape[0]
    M = np.block([[A, B], [C, np.zeros((1, 1))]])
    E = np.block([[np.eye(m), np.zeros((m, 1))], [np.zeros((1, m + 1))]])
    with np.errstate(divide="ignore", invalid="ignore"):
        z = eigvals(M, E)
    return np.sort_complex(z[np.isfinite(z)])


def unconstrained_gain(model, Hp, Hu, Q, R):
    """The unconstrained MPC law of eq. (7) for a LinearModel: ``Δu(k) = k_r'Υ − k_x'x − k_u u(k−1)``.

    With no active constraint the QP's solution is
    ``ΔU = (Ω'C'QCΩ + R)^{-1} Ω'C'Q (Υ − CΨ)``, and ``CΨ`` is linear in ``x, u(k−1)``.

    Parameters
    ----------
    model : LinearModel
        The prediction model (for it, Ψ and Ω of eq. 5 are exact).
    Hp, Hu : int
        Prediction and control horizons.
    Q : float or array_like
        Output weight of eq. (7) (scalar, diagonal or ``Hp x Hp``).
    R : float or array_like
        Input-rate weight of eq. (7) (scalar, diagonal or ``Hu x Hu``).

    Returns
    -------
    k_r : ndarray (Hp,)
        The gain on the reference Υ (first row of the solution map).
    k_x : ndarray (m,)
        The gain on the state ``x(k)``.
    k_u : float
        The gain on ``u(k−1)``.
    """
    from ..predictor import predict
    from ..settings import weight_matrix

    from ..predictor import check_horizons

    Hp, Hu = check_horizons(Hp, Hu)
    Qm, Rm = weight_matrix(Q, Hp, "Q"), weight_matrix(R, Hu, "R")
    p0 = predict(model, np.zeros(model.m), 0.0, Hp, Hu)
    COm = p0.COmega
    K = np.linalg.solve(COm.T @ Qm @ COm + Rm, COm.T @ Qm)[0]
    Px = np.column_stack([predict(model, e, 0.0, Hp, Hu).CPsi for e in np.eye(model.m)])
    Pu = predict(model, np.zeros(model.m), 1.0, Hp, Hu).CPsi
    return K, K @ Px, float(K @ Pu)


def closed_loop_matrix(model, Hp, Hu, Q, R):
    """The closed-loop matrix of ``[x; u(k−1)]`` under the unconstrained MPC of a LinearModel.

    With Υ = 0 and the law of :func:`unconstrained_gain`,
    ``[x(k+1); u(k)] = A_cl [x(k); u(k−1)]``.

    Parameters
    ----------
    model : LinearModel
        Prediction model and plant.
    Hp, Hu : int
        Prediction and control horizons.
    Q, R : float or array_like
        The weights of eq. (7).

    Returns
    -------
    ndarray (m+1, m+1)
        ``A_cl``.
    """
    _, kx, ku = unconstrained_gain(model, Hp, Hu, Q, R)
    m = model.m
    A, B = model.A, model.B
    Acl = np.zeros((m + 1, m + 1))
    Acl[:m, :m] = A - np.outer(B, kx)
    Acl[:m, m] = B * (1.0 - ku)
    Acl[m, :m] = -kx
    Acl[m, m] = 1.0 - ku
    return Acl


def closed_loop_spectral_radius(Hp, Hu=2, Q=1000.0, R=100.0, x1=0.0, ts=0.01):
    """Largest closed-loop eigenvalue modulus of the robot linearised at ``x1``
    under the unconstrained MPC (7) (< 1: locally stable; near 1: slow).

    Parameters
    ----------
    Hp, Hu : int
        Prediction and control horizons (the paper: 3, 2).
    Q, R : float or array_like
        The weights of eq. (7) (the paper: 1000, 100).
    x1 : float
        The link angle of the linearisation (:func:`linearized_robot`).
    ts : float
        Sampling period.

    Returns
    -------
    float
        The spectral radius of :func:`closed_loop_matrix`.
    """
    A = closed_loop_matrix(linearized_robot(x1, ts), Hp, Hu, Q, R)
    return float(np.max(np.abs(np.linalg.eigvals(A))))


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


def smallest_stable_horizon(R=100.0, Q=1000.0, Hu=2, Hp_max=40, angles=(0.0, 0.6, 1.25), ts=0.01,
                            rho_max=0.99):
    """The smallest ``Hp`` whose linearised unconstrained loop is stable, and fast enough,
    at every angle.

    A search by measurement: for ``Hp = max(Hu, 3) … Hp_max`` compute
    :func:`closed_loop_spectral_radius` at each link angle in ``angles`` and return the
    first ``Hp`` with every radius at most ``rho_max``, with the radii of every Hp tried.
    ``rho_max = 0.99`` asks the slowest mode to decay with a time constant of at most
    ``ts / (1 − ρ) = 1 s`` (a radius of 0.99999 is "stable" but takes minutes).

    Parameters
    ----------
    R : float or array_like
        Input-rate weight of eq. (7).
    Q : float or array_like
        Output weight of eq. (7).
    Hu : int
        Control horizon.
    Hp_max : int
        The largest ``Hp`` tried.
    angles : sequence of float
        Link angles (rad) of the linearisations; the worst radius counts.
    ts : float
        Sampling period.
    rho_max : float
        The largest spectral radius accepted.

    Returns
    -------
    Hp : int or None
        None when no ``Hp ≤ Hp_max`` is stable.
    radii : dict
        ``{Hp: worst radius}`` for each Hp tried.
    """
    radii = {}
    Hu = as_int(Hu, "Hu", minimum=1)
    Hp_max = as_int(Hp_max, "Hp_max", minimum=max(Hu, 3))
    for Hp in range(max(Hu, 3), Hp_max + 1):
        rho = max(closed_loop_spectral_radius(Hp, Hu, Q, R, a, ts) for a in angles)
        radii[Hp] = rho
        if rho <= rho_max:
            return Hp, radii
    return None, radii
