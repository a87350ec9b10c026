"""The textbook alternative to Section IV: an integrating disturbance model (offset-free MPC).

Section IV corrects the model from the residuals of past transitions. The textbook way to
remove the effect of a model mismatch (Maciejowski, *Predictive Control with Constraints*,
2002; Muske and Badgwell, J. Process Control 2002; Pannocchia and Rawlings, AIChE J. 2003)
augments the model with a disturbance ``d`` that the model says is constant,

.. math:: x(k+1) = F(x(k), u(k)) + E\\,d(k), \\qquad d(k+1) = d(k),

estimates ``d`` from the measurements, and predicts with the augmented model. Here the
state the controller is given (measured, or the observer's estimate) measures the residual
of the last transition, as in Section IV,

.. math:: z(k) = x(k) − F(x(k−1), u(k−1)) = E\\,d + e(k),

and the estimate is the filter

.. math:: \\hat d(k) = \\hat d(k−1) + L\\,(z(k) − E\\,\\hat d(k−1)),

whose gain ``L`` is either a scalar filter constant ``α`` (``L = α E^+``, computed as
``d̂(k) = (1 − α) d̂(k−1) + α E^+ z(k)``, the same for ``E`` of full column rank) or the steady-state
Kalman gain of the random-walk model ``d(k) = d(k−1) + η``, ``η ~ N(0, Q_d)``, measured as
``z = E d + e``, ``e ~ N(0, R_e)`` (:func:`steady_state_gain`). The predictor gets
``model.corrected(E d̂(k), 0)``: the model with the free term ``f + E d̂``.

With ``E = I`` and ``α = 1`` the estimate is the last residual, ``d̂(k) = z(k)``: exactly
Section IV's bias-only correction with ``H_h = 1`` (a deadbeat estimate). ``α < 1`` averages
past residuals with weights ``α(1 − α)^j``.

``kind="output"``: the textbook output disturbance, ``y(k) = C x(k) + d(k)``,
``d(k+1) = d(k)``, in the form of dynamic matrix control (DMC): the estimator runs the
model's own state open loop from the inputs, ``x̂(k) = F(x̂(k−1), u(k−1))``, and filters the
output's innovation,

.. math:: \\hat d(k) = \\hat d(k−1) + α\\,(y(k) − C\\hat x(k) − \\hat d(k−1)),

(``α = 1``: DMC's ``d̂ = y − C x̂``; ``covariances=(Qd, Re)``: the steady-state Kalman gain of
this random walk, the Kalman filter of the augmented model with no process noise on ``x``).
The controller predicts from ``x̂`` and every predicted output is ``C x̂(k+j) + d̂(k)``
(``model.corrected(0, 0, delta_y=d̂)``, through :func:`nmpc_teach.predict`). It uses the output
only: the state measurement cannot see a disturbance that sits on the output, so the
estimator is also the loop's observer, ``simulate(..., observer=est.observer,
correction=est)``. At a steady state the innovation is zero, ``x̂`` is an equilibrium of the
model and the predicted output equals the measured one, so a loop that settles does so on
the reference (offset-free) for a constant disturbance on the state or on the output, if the
model's open-loop state settles: not through an integrator (notebook 10 measures both).

Error of the filtered estimate (the theory of notebook 10). If the residual is a sinusoid
``z(k) = A cos(ω k)`` that the loop does not change, the prediction error of the next
transition, ``z(k+1) − d̂(k)``, has the transfer function ``(q − 1)/(q − (1 − α))``, so its
RMS ratio to the uncorrected error is :func:`filtered_error_ratio`,
``ρ_α(ω) = 2 sin(ω/2) / |e^{iω} − (1 − α)|``; ``α = 1`` gives notebook 06's ``2 sin(ω/2)``.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_discrete_are

from ._checks import all_finite, as_int, as_real, as_scalar, as_state
from .models import CorrectedModel, Model

__all__ = ["DisturbanceEstimator", "steady_state_gain", "filtered_error_ratio", "helping_band",
           "noise_amplification", "offset_free_rank", "KINDS"]

#: The disturbance kinds of :class:`DisturbanceEstimator`.
KINDS = ("state", "output")


def _matrix(value, shape, name, psd=False):
    """``value`` as a float array of ``shape`` (a scalar means ``value · I``), checked."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or an array of numbers, got {value!r}") from None
    if arr.ndim == 0 and shape[0] == shape[1]:
        arr = float(arr) * np.eye(shape[0])
    elif arr.ndim == 1 and shape[0] == shape[1] and arr.size == shape[0]:
        arr = np.diag(arr)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {arr.shape}: {value!r}")
    if not all_finite(arr):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if psd:
        sym = 0.5 * (arr + arr.T)
        if not np.allclose(arr, sym, atol=1e-12 * max(1.0, np.abs(arr).max())):
            raise ValueError(f"{name} must be symmetric, got {value!r}")
        lam = np.linalg.eigvalsh(sym).min()
        if lam <= 0:
            raise ValueError(f"{name} must be positive definite; "
                             f"its smallest eigenvalue is {lam:g}")
        arr = sym
    return arr


def steady_state_gain(E, Qd, Re):
    """The steady-state Kalman gain of the random-walk disturbance ``d`` seen as ``z = E d + e``.

    The model is ``d(k) = d(k−1) + η(k)``, ``η ~ N(0, Q_d)``, ``z(k) = E d(k) + e(k)``,
    ``e ~ N(0, R_e)``. The a-priori covariance ``P`` solves the filter Riccati equation
    ``P = P − P E^T (E P E^T + R_e)^{-1} E P + Q_d`` (computed with
    :func:`scipy.linalg.solve_discrete_are`), and the gain of the update
    ``d̂ ← d̂ + L (z − E d̂)`` is ``L = P E^T (E P E^T + R_e)^{-1}``. For one disturbance seen
    directly (``E = 1``) with ``q = Q_d / R_e``: ``L = p/(p + 1)``, ``p = (q + √(q² + 4q))/2``.

    Parameters
    ----------
    E : array_like, shape (p, nd)
        How the disturbance enters the measured residual (a number or a vector: one
        disturbance, one column).
    Qd : float or array_like, shape (nd, nd)
        Covariance of the disturbance's random walk per step (positive definite).
    Re : float or array_like, shape (p, p)
        Covariance of the residual's noise (process noise and measurement noise of the
        transition; positive definite).

    Returns
    -------
    ndarray, shape (nd, p)
        The gain ``L``.

    Raises
    ------
    ValueError
        If ``E`` is not a finite 2-D array (a vector is one column), or ``Qd``/``Re`` are not
        positive definite of matching size, each named.
    """
    try:
        E = np.asarray(E, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"E must be a finite (p, nd) array, got {E!r}") from None
    if E.ndim < 2:
        E = E.reshape(-1, 1)               # a number or a vector: one disturbance
    if E.ndim != 2 or E.size == 0 or not all_finite(E):
        raise ValueError(f"E must be a finite (p, nd) array, got {E!r}")
    p, nd = E.shape
    Qd = _matrix(Qd, (nd, nd), "Qd", psd=True)
    Re = _matrix(Re, (p, p), "Re", psd=True)
    P = solve_discrete_are(np.eye(nd), E.T, Qd, Re)
    return np.linalg.solve(E @ P @ E.T + Re, E @ P).T


def filtered_error_ratio(omega, gain=1.0):
    """RMS of the filtered estimate's prediction error over the uncorrected one, for a sinusoid.

    For the residual ``z(k) = A cos(ω k)`` and ``d̂(k) = d̂(k−1) + α (z(k) − d̂(k−1))``, the
    next prediction's error ``e(k+1) = z(k+1) − d̂(k)`` obeys ``E(q) = (q − 1)/(q − (1 − α)) Z(q)``,
    so in steady state

    .. math:: ρ_α(ω) = \\frac{|e^{iω} − 1|}{|e^{iω} − (1 − α)|}
              = \\frac{2\\sin(ω/2)}{\\sqrt{1 − 2(1−α)\\cos ω + (1−α)^2}}.

    ``α = 1`` gives ``2 sin(ω/2)`` (Section IV with ``H_h = 1``, bias only); ``ω = 0`` gives 0
    for every ``α`` (no offset for a constant disturbance).

    Parameters
    ----------
    omega : float or array_like
        The frequency of the residual, rad per step, in ``[0, π]``.
    gain : float
        The filter constant ``α`` in ``(0, 2)``.

    Returns
    -------
    float or ndarray
        ``ρ_α(ω)``, of the shape of ``omega``.

    Raises
    ------
    ValueError
        If ``gain`` is not in ``(0, 2)`` or ``omega`` is not finite.
    """
    alpha = _check_alpha(gain)
    w = np.asarray(omega, dtype=float)
    if not all_finite(w):
        raise ValueError(f"omega must be finite, got {omega!r}")
    beta = 1.0 - alpha
    out = 2.0 * np.abs(np.sin(w / 2.0)) / np.sqrt(1.0 - 2.0 * beta * np.cos(w) + beta ** 2)
    return float(out) if out.ndim == 0 else out


def helping_band(gain=1.0):
    """The frequency below which the filtered estimate helps, ``ρ_α(ω) < 1``.

    From :func:`filtered_error_ratio`: ``ρ_α(ω) = 1`` at ``cos ω = (2 − α)/2``, so
    ``ω* = arccos(1 − α/2)`` (``π/3`` for ``α = 1``; smaller for a slower filter).

    Parameters
    ----------
    gain : float
        The filter constant ``α`` in ``(0, 2)``.

    Returns
    -------
    float
        ``ω*`` in rad per step.
    """
    return float(np.arccos(1.0 - _check_alpha(gain) / 2.0))


def noise_amplification(gain=1.0):
    """RMS of the prediction error over the residual's for an uncorrelated residual.

    With white ``z`` of variance ``σ²``, ``e(k+1) = z(k+1) − d̂(k)`` has variance
    ``σ² (1 + α/(2 − α)) = 2σ²/(2 − α)``: ratio ``√(2/(2 − α))`` (``√2`` for ``α = 1``).

    Parameters
    ----------
    gain : float
        The filter constant ``α`` in ``(0, 2)``.

    Returns
    -------
    float
    """
    return float(np.sqrt(2.0 / (2.0 - _check_alpha(gain))))


def offset_free_rank(A, C, Bd, Cd):
    """The textbook offset-free condition for a constant disturbance model, as a rank.

    For the augmented model ``x(k+1) = A x + B u + B_d d``, ``d(k+1) = d``,
    ``y = C x + C_d d`` (Muske and Badgwell 2002; Pannocchia and Rawlings 2003), the pair is
    detectable, and a constant disturbance of this model can be estimated and removed at
    steady state, only if ``(C, A)`` is detectable and

    ``rank [[I − A, −B_d], [C, C_d]] = n + n_d``,

    which needs ``n_d ≤ n_y``. A rank below ``n + n_d`` means some constant ``d`` and state
    offset produce no output at all: the estimate cannot see them.

    Parameters
    ----------
    A : array_like, shape (n, n)
        The (linear, or linearised) state matrix.
    C : array_like, shape (ny, n)
        What the estimator measures (the identity when it uses the measured state).
    Bd : array_like, shape (n, nd)
        Where the disturbance enters the state equation (zeros for an output disturbance).
    Cd : array_like, shape (ny, nd)
        Where it enters the measurement (zeros for a state disturbance).

    Returns
    -------
    rank, needed : int
        The rank of the matrix above and ``n + n_d``; offset-free needs ``rank == needed``.

    Raises
    ------
    ValueError
        If the shapes do not fit together (the message names them).
    """
    A, C = np.atleast_2d(np.asarray(A, dtype=float)), np.atleast_2d(np.asarray(C, dtype=float))
    Bd, Cd = np.asarray(Bd, dtype=float), np.asarray(Cd, dtype=float)
    n = A.shape[0]
    Bd = Bd.reshape(n, -1) if Bd.size else np.zeros((n, 0))
    Cd = Cd.reshape(C.shape[0], -1) if Cd.size else np.zeros((C.shape[0], 0))
    if A.shape != (n, n) or C.shape[1] != n or Bd.shape[1] != Cd.shape[1]:
        raise ValueError(f"offset_free_rank: A {A.shape}, C {C.shape}, Bd {Bd.shape}, "
                         f"Cd {Cd.shape} "
                         "do not fit (A n×n, C ny×n, Bd n×nd, Cd ny×nd)")
    M = np.block([[np.eye(n) - A, -Bd], [C, Cd]])
    return int(np.linalg.matrix_rank(M)), n + Bd.shape[1]


def _check_alpha(gain):
    alpha = as_real(gain, "gain")
    if not 0.0 < alpha < 2.0:
        raise ValueError(f"gain must be a filter constant in (0, 2), got {gain!r}")
    return alpha


def _direction(model, kind, direction):
    """The disturbance direction ``E`` (m, nd) and the residual map ``M`` (p, m): z = M r
    (``kind="output"``: no state direction, ``E`` None and ``M`` the identity of the output)."""
    m = model.m
    if kind == "output":
        if direction is not None:
            raise ValueError("direction is for kind='state' only (kind='output' sits on y), "
                             f"got {direction!r}")
        return None, np.eye(1)
    if direction is None:
        return np.eye(m), np.eye(m)
    if isinstance(direction, (int, np.integer)) and not isinstance(direction, bool):
        i = as_int(direction, "direction", minimum=0, maximum=m - 1)
        E = np.zeros((m, 1))
        E[i, 0] = 1.0
        return E, np.eye(m)
    try:
        E = np.asarray(direction, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("direction must be None, a row index or an (m, nd) array, "
                         f"got {direction!r}") from None
    if E.ndim == 1:
        E = E.reshape(-1, 1)
    if E.ndim != 2 or E.shape[0] != m or E.shape[1] < 1 or not all_finite(E) \
            or np.linalg.matrix_rank(E) < E.shape[1]:
        raise ValueError(f"direction must be a finite ({m}, nd) array of full column rank, "
                         f"got {direction!r}")
    return E, np.eye(m)


class _OutputObserver:
    """The observer half of a ``kind="output"`` :class:`DisturbanceEstimator`: the model's
    own state, run open loop, and the output disturbance's estimate (see the module)."""

    def __init__(self, est):
        self.est = est
        self.model = est.model

    def reset(self):
        """Back to the start (the estimator's :meth:`~DisturbanceEstimator.reset`)."""
        self.est.reset()

    def update(self, y, u_prev):
        """One step: ``x̂(k) = F(x̂(k−1), u(k−1))`` (``x0`` first), ``d̂`` from ``y(k)``.

        Parameters
        ----------
        y : float
            The measured output ``y(k)``.
        u_prev : float
            ``u(k−1)`` (unused at the first call).

        Returns
        -------
        ndarray (m,)
            ``x̂(k)``: the state the controller predicts from.
        """
        return self.est._observe(y, u_prev)

    def __repr__(self):
        return f"{self.est!r}.observer"


class DisturbanceEstimator:
    """The offset-free disturbance model: an integrating disturbance estimated with a gain.

    Follows the correction protocol of :func:`nmpc_teach.simulate`,
    ``update(x, u_prev, k) -> Model or None``, like
    :class:`~nmpc_teach.PastInformationCorrection`. See the module docstring for the
    equations.

    Parameters
    ----------
    model : Model
        The nominal model ``F``.
    kind : {"state", "output"}
        ``"state"``: the disturbance acts on the states along ``direction`` and is estimated
        from the whole state residual; ``"output"``: the textbook output disturbance
        ``y = C x + d`` (DMC form): the estimator runs the model's state open loop and is the
        loop's observer too (pass ``observer=est.observer`` to :func:`nmpc_teach.simulate`).
    gain : float or array_like, optional
        A filter constant ``α`` in ``(0, 2)`` (``L = α E^+``), or the gain matrix ``L`` of
        shape ``(nd, p)`` itself. Default 1 when ``covariances`` is not given.
    direction : None, int or array_like (m,) or (m, nd)
        ``kind="state"`` only: the disturbance direction ``E``. None: every state row has
        its own disturbance (``E = I``); an int ``i``: row ``i`` only.
    covariances : (Qd, Re), optional
        Noise covariances for the steady-state Kalman gain (:func:`steady_state_gain`) instead
        of ``gain``: ``Qd`` of the disturbance's random walk (nd x nd) and ``Re`` of the
        residual (p x p, with ``p = m`` for ``"state"`` and 1 for ``"output"``); scalars mean
        multiples of the identity.
    start : int
        The first step at which the corrected model is returned (the disturbance is
        estimated from the first transition on).
    d0 : float or array_like (nd,)
        The initial estimate ``d̂``.
    x0 : array_like (m,), optional
        ``kind="output"`` only: the model state's start ``x̂(0)`` (default: zeros).

    Attributes
    ----------
    E : ndarray (m, nd) or None
        The disturbance direction (None for ``kind="output"``: it sits on the output).
    L : ndarray (nd, p)
        The gain.
    d_hat : ndarray (nd,)
        The current estimate.
    observer : object or None
        ``kind="output"``: the observer half, ``update(y, u_prev) -> x̂`` (the model's state);
        None for ``kind="state"``.
    history : list of dict
        One entry per call: ``k``, ``df`` (``E d̂`` handed to the predictor; NaN when not
        active, zeros for ``"output"``), ``dy`` (the output offset handed to it: ``d̂`` for
        ``"output"``, zeros for ``"state"``, NaN when not active), ``d`` (the estimate),
        ``residual`` (the state residual ``x(k) − F(x(k−1), u(k−1))`` for ``"state"``, NaN on
        the first call; the output's innovation ``y − C x̂ − d̂`` for ``"output"``) and
        ``active``.

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    >>> est = nt.DisturbanceEstimator(model, gain=0.5)
    >>> est.update([0.0, 0.0], 0.0, 0) is None       # no transition yet
    True
    >>> mdl = est.update([0.2, 0.0], 0.0, 1)          # residual (0.2, 0): half of it
    >>> np.allclose(mdl.delta_f, [0.1, 0.0])
    True
    """

    def __init__(self, model, kind="state", gain=None, direction=None, covariances=None, start=0,
                 d0=0.0, x0=None):
        if not isinstance(model, Model):
            raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
        if model.nu > 1 or model.ny > 1:
            raise ValueError(f"DisturbanceEstimator: the offset-free disturbance model here is "
                             f"written for one input and one output; {model!r} "
                             f"has nu={model.nu} inputs and ny={model.ny} outputs")
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
        self.model, self.kind = model, kind
        self.E, self._M = _direction(model, kind, direction)
        p = self._M.shape[0]
        nd = 1 if self.E is None else self.E.shape[1]
        self._ME = self._M if self.E is None else self._M @ self.E     # (p, nd): z = ME d + e
        if covariances is not None:
            if gain is not None:
                raise ValueError(f"give gain or covariances, not both (gain={gain!r})")
            try:
                Qd, Re = covariances
            except (TypeError, ValueError):
                raise ValueError(f"covariances must be a pair (Qd, Re), "
                                 f"got {covariances!r}") from None
            self.L = steady_state_gain(self._ME, Qd, Re)
            self.alpha = None
        else:
            gain = 1.0 if gain is None else gain
            if np.ndim(gain) == 0:
                self.alpha = _check_alpha(gain)
                ME = self._ME
                square_identity = ME.shape[0] == ME.shape[1] and np.array_equal(ME, np.eye(nd))
                self._pinv = None if square_identity else np.linalg.pinv(ME)
                self.L = self.alpha * (np.eye(nd) if self._pinv is None else self._pinv)
            else:
                self.L = _matrix(gain, (nd, p), "gain")
                self.alpha = None
        # the error dynamics d̃ ← (I − L M E) d̃ must be stable
        rad = max(abs(np.linalg.eigvals(np.eye(nd) - self.L @ self._ME)))
        if not rad < 1.0:
            raise ValueError(f"gain gives an unstable estimate: the spectral radius of I − L E "
                             f"is {rad:.3g} ≥ 1")
        self.start = as_int(start, "start", minimum=0)
        d0 = np.asarray(d0, dtype=float)
        self.d0 = as_state(np.full(nd, float(d0)) if d0.ndim == 0 else d0, nd, "d0")
        if kind == "state" and x0 is not None:
            raise ValueError(f"x0 is for kind='output' only (the model state it runs), got {x0!r}")
        self.x0 = np.zeros(model.m) if x0 is None else as_state(x0, model.m, "x0")
        self.observer = _OutputObserver(self) if kind == "output" else None
        self.reset()

    def reset(self):
        """Forget the estimate (back to ``d0``), the last state and the history."""
        self.d_hat = self.d0.copy()
        self._last = None
        self._x_model = None          # kind="output": the model's state x̂(k), once observed
        self._innovation = np.nan
        self._observed = False
        self.history = []

    def _filter(self, z):
        """``d̂ ← d̂ + L (z − ME d̂)`` (with a scalar α: ``(1 − α) d̂ + α (ME)⁺ z``)."""
        if self.alpha is not None:
            # (1 − α) d̂ + α E⁺ z: the same filter, and with α = 1 exactly d̂ = E⁺ z
            zp = z if self._pinv is None else self._pinv @ z
            self.d_hat = (1.0 - self.alpha) * self.d_hat + self.alpha * zp
        else:
            self.d_hat = self.d_hat + self.L @ (z - self._ME @ self.d_hat)

    def _observe(self, y, u_prev):
        """The observer half (``kind="output"``): the model's state and ``d̂`` from ``y(k)``."""
        y = as_scalar(y, "y")
        if self._x_model is None:
            self._x_model = self.x0.copy()
        else:
            self._x_model = self.model.step(self._x_model, as_scalar(u_prev, "u_prev"))
        self._innovation = y - self.model.output(self._x_model) - float(self.d_hat[0])
        self._filter(np.array([y - self.model.output(self._x_model)]))
        self._observed = True
        return self._x_model.copy()

    def update(self, x, u_prev, k):
        """One step: estimate ``d̂(k)`` from the last transition; the corrected model.

        Parameters
        ----------
        x : array_like, shape (m,)
            ``x(k)`` (measured or estimated; for ``kind="output"`` the state its observer
            returned at this step).
        u_prev : float
            ``u(k−1)``.
        k : int
            The step.

        Returns
        -------
        Model or None
            ``model.corrected(E d̂(k), 0)`` (``kind="state"``) or
            ``model.corrected(0, 0, delta_y=d̂(k))`` (``kind="output"``) from step ``start``
            on, once a transition is stored; None before (the nominal model).

        Raises
        ------
        ValueError
            ``kind="output"`` when its observer did not run at this step (it was not passed
            as the loop's observer).
        """
        if type(k) is not int or k < 0:
            k = as_int(k, "k", minimum=0)
        x = as_state(x, self.model.m, "x")
        u_prev = as_scalar(u_prev, "u_prev")
        m = self.model.m
        if self.kind == "output":
            if not self._observed:
                raise ValueError("DisturbanceEstimator(kind='output') uses the output only and "
                                 "predicts from the model's own state: pass observer=est.observer "
                                 "to simulate together with correction=est (a measured state "
                                 "cannot see a "
                                 "disturbance on the output)")
            self._observed = False
            row = np.array([self._innovation])
            active = k >= self.start
            entry = {"k": int(k), "d": self.d_hat.copy(), "residual": row, "active": bool(active),
                     "df": np.zeros(m) if active else np.full(m, np.nan),
                     "dy": self.d_hat.copy() if active else np.full(1, np.nan)}
            self.history.append(entry)
            return (CorrectedModel(self.model, np.zeros(m), np.zeros(m), self.d_hat.copy())
                    if active else None)
        row = np.full(m, np.nan)
        if self._last is not None:
            row = x - self.model.step(self._last, u_prev)
            self._filter(self._M @ row)
        self._last = x
        active = not np.isnan(row[0]) and k >= self.start
        entry = {"k": int(k), "d": self.d_hat.copy(), "residual": row, "active": bool(active),
                 "df": np.full(m, np.nan), "dy": np.full(1, np.nan)}
        out = None
        if active:
            df = self.E @ self.d_hat
            entry["df"] = df
            entry["dy"] = np.zeros(1)
            out = CorrectedModel(self.model, df, np.zeros(m))
        self.history.append(entry)
        return out

    def _stack(self, key, width):
        return np.array([h[key] for h in self.history]).reshape(-1, width)

    @property
    def steps(self):
        """The steps ``k`` of the history."""
        return np.array([h["k"] for h in self.history], dtype=int)

    @property
    def delta_f(self):
        """``E d̂`` handed to the predictor per call, shape ``(calls, m)`` (NaN where not active)."""
        return self._stack("df", self.model.m)

    @property
    def delta_y(self):
        """The output offset handed to the predictor per call, shape ``(calls, 1)`` (NaN where
        not active; zeros for ``kind="state"``)."""
        return self._stack("dy", 1)

    @property
    def estimates(self):
        """``d̂`` after each call, shape ``(calls, nd)``."""
        return self._stack("d", self.d0.size)

    @property
    def residuals(self):
        """The one-step model residual ``x(k) − F(x(k−1), u(k−1))`` per call, shape ``(calls, m)``
        (``kind="output"``: the output's innovation ``y − C x̂ − d̂``, shape ``(calls, 1)``)."""
        return self._stack("residual", self.model.m if self.kind == "state" else 1)

    @property
    def guard_count(self):
        """0: the estimator has no guard (for tables shared with the correction)."""
        return 0

    def __repr__(self):
        g = (f"gain={self.alpha:g}" if self.alpha is not None
             else "L=" + np.array2string(self.L, precision=3))
        return (f"DisturbanceEstimator(kind={self.kind!r}, nd={self.d0.size}, {g}, "
                f"start={self.start})")
