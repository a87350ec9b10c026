"""The textbook alternatives to Section III's Newton observer: an extended Kalman filter, and
do-mpc's EKF and moving-horizon estimator, behind the observer protocol.

Every class here has the protocol of :class:`~nmpc_teach.NewtonObserver` that
:func:`nmpc_teach.simulate` calls: ``model``, ``update(y, u_prev) -> x̂(k)`` (``u_prev`` is
``u(k−1)``, ignored on the first call), ``reset()`` and a ``history``.

The extended Kalman filter (:class:`ExtendedKalmanFilter`), for the model
``x(k+1) = F(x(k), u(k)) + w(k)``, ``y(k) = C x(k) + v(k)``, ``w ~ N(0, Q)``, ``v ~ N(0, R)``:

.. math::
   \\text{predict:}\\quad & \\hat x(k|k−1) = F(\\hat x(k−1|k−1), u(k−1)), \\qquad
       P(k|k−1) = A P(k−1|k−1) A^T + Q, \\quad A = ∂F/∂x\\,(\\hat x(k−1|k−1), u(k−1)),\\\\
   \\text{update:}\\quad & K = P(k|k−1) C^T (C P(k|k−1) C^T + R)^{-1}, \\qquad
       \\hat x(k|k) = \\hat x(k|k−1) + K\\,(y(k) − C \\hat x(k|k−1)),\\\\
   & P(k|k) = (I − K C) P(k|k−1) (I − K C)^T + K R K^T \\quad\\text{(Joseph form)}.

The first call updates the prior ``x̂(0|−1) = x0``, ``P(0|−1) = P0`` with ``y(0)``. On a
linear model the a-priori estimates ``x̂(k+1|k) = A x̂(k|k) + B u(k)`` and covariances are
those of python-control's discrete estimator (``control.create_estimator_iosystem``, whose
gain is ``L = A K``), and ``K`` converges to the gain of ``control.dlqe`` (tested).

Unlike the Newton observer, the filter has no start-up (it returns an estimate from the
first output on) and weighs the output noise ``R`` against the model's ``Q``; the Newton
observer inverts the last ``N`` outputs exactly.

do-mpc's estimators (:class:`DoMPCEKF`, :class:`DoMPCMHE`) are set up as do-mpc's
documentation does: a discrete ``do_mpc.model.Model`` with the model's step as right-hand
side, the measured output ``y = C x`` as measurement, and the estimator's ``make_step(y)``
once per sample. do-mpc is imported when one of them is built.
"""

from __future__ import annotations

import warnings

import numpy as np

from ._checks import all_finite, as_int, as_real, as_scalar, as_state
from ._optional import import_do_mpc
from .models import Model

__all__ = ["ExtendedKalmanFilter", "DoMPCEKF", "DoMPCMHE", "EstimatorRecord"]


def _covariance(value, n, name):
    """``value`` as an (n, n) symmetric positive semi-definite matrix (scalar: ``value · I``;
    vector: its diagonal); ValueError naming it otherwise."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or an array of numbers, got {value!r}") from None
    if arr.ndim == 0:
        arr = float(arr) * np.eye(n)
    elif arr.ndim == 1 and arr.size == n:
        arr = np.diag(arr)
    if arr.shape != (n, n) or not all_finite(arr):
        raise ValueError(f"{name} must be a finite number, {n} numbers or an ({n}, {n}) matrix, "
                         f"got {value!r}")
    if not np.allclose(arr, arr.T, atol=1e-12 * max(1.0, np.abs(arr).max())):
        raise ValueError(f"{name} must be symmetric, got {value!r}")
    lam = np.linalg.eigvalsh(arr).min()
    if lam < -1e-12 * max(1.0, np.abs(arr).max()):
        raise ValueError(f"{name} must be positive semi-definite; "
                         f"its smallest eigenvalue is {lam:g}")
    return 0.5 * (arr + arr.T)


def _guess(value, m, name):
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(m, float(arr))
    return as_state(arr, m, name)


def _measurement(y, name="y"):
    try:
        v = float(np.asarray(y, dtype=float).reshape(()))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be one finite number, got {y!r}") from None
    if not np.isfinite(v):
        raise ValueError(f"{name} must be one finite number, got {y!r}")
    return v


class EstimatorRecord(dict):
    """One update of an estimator: a dict with ``innovation`` (``y(k) − C x̂(k|k−1)``) and
    ``trace_P`` (the trace of ``P(k|k)``; NaN for the MHE)."""


class ExtendedKalmanFilter:
    """An extended Kalman filter on the package's model (equations in the module docstring).

    Parameters
    ----------
    model : Model
        The model ``F`` (its :meth:`~nmpc_teach.Model.jacobian` gives ``A``) and output row ``C``.
    Q : float or array_like (m,) or (m, m)
        Covariance of the process noise ``w`` (a scalar means ``Q·I``, a vector the diagonal).
    R : float
        Variance of the output noise ``v`` (positive).
    x0 : float or array_like (m,)
        The prior estimate ``x̂(0|−1)`` (default 0.1 in every state, the Newton observer's
        start).
    P0 : float or array_like (m,) or (m, m)
        The prior covariance ``P(0|−1)``.

    Attributes
    ----------
    x_hat : ndarray (m,) or None
        The latest estimate ``x̂(k|k)``.
    P : ndarray (m, m)
        Its covariance ``P(k|k)`` (``P0`` before the first update).
    K : ndarray (m,) or None
        The latest gain.
    history : list of EstimatorRecord
        One record per update.

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    >>> ekf = nt.ExtendedKalmanFilter(model, Q=1e-4, R=1e-2, x0=0.0)
    >>> ekf.update(0.3, 0.0).shape                     # an estimate from the first output on
    (2,)
    """

    label = "EKF (ours)"

    def __init__(self, model, Q=1e-6, R=1e-4, x0=0.1, P0=1.0):
        if not isinstance(model, Model):
            raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
        self.model = model
        m = model.m
        self.Q = _covariance(Q, m, "Q")
        self.R = as_real(R, "R", positive=True)
        self.x0 = _guess(x0, m, "x0")
        self.P0 = _covariance(P0, m, "P0")
        self.reset()

    def reset(self):
        """Back to the prior ``x0``, ``P0``; forget the history."""
        self.x_hat = None
        self.P = self.P0.copy()
        self.K = None
        self.history = []

    def update(self, y, u_prev):
        """One sample: predict with ``u(k−1)`` (not on the first call) and update with ``y(k)``.

        Parameters
        ----------
        y : float
            The measured output ``y(k)``.
        u_prev : float
            ``u(k−1)``.

        Returns
        -------
        ndarray (m,)
            ``x̂(k|k)``.
        """
        y = _measurement(y)
        u_prev = as_scalar(u_prev, "u_prev")
        if self.x_hat is None:
            x, P = self.x0.copy(), self.P0.copy()
        else:
            A, _ = self.model.jacobian(self.x_hat, u_prev)
            x = self.model.step(self.x_hat, u_prev)
            P = A @ self.P @ A.T + self.Q
        C = self.model.C
        PC = P @ C
        S = float(C @ PC) + self.R
        K = PC / S
        innovation = y - float(C @ x)
        x = x + K * innovation
        IKC = np.eye(self.model.m) - np.outer(K, C)
        P = IKC @ P @ IKC.T + self.R * np.outer(K, K)
        if not (all_finite(x) and all_finite(P)):
            raise FloatingPointError(f"the EKF diverged: x̂ = {x!r}")
        self.x_hat, self.P, self.K = x, 0.5 * (P + P.T), K
        self.history.append(EstimatorRecord(innovation=innovation, trace_P=float(np.trace(P))))
        return x.copy()

    def __repr__(self):
        return f"ExtendedKalmanFilter(model={self.model.name!r}, R={self.R:g})"


def _do_mpc_model(model, for_mhe=False):
    """A discrete do-mpc model of ``model``: state ``x`` (m), input ``u``, measurement ``y = C x``.

    ``for_mhe``: do-mpc's MHE example's form: additive process noise on every state
    (``process_noise=True``) and the input as a noise-free measurement (its MHE treats ``u``
    as an unknown otherwise).
    """
    from casadi import vertcat

    do_mpc = import_do_mpc()

    m = model.m
    dm = do_mpc.model.Model("discrete", "SX")
    x = dm.set_variable("_x", "x", shape=(m, 1))
    u = dm.set_variable("_u", "u")
    xs = np.array([x[i] for i in range(m)], dtype=object)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        f, G, b = model.symbolic_coefficients(xs)
        nxt = f + G.dot(xs) + b * u
    dm.set_rhs("x", vertcat(*[nxt[i] for i in range(m)]), process_noise=for_mhe)
    dm.set_meas("y", sum(float(c) * x[i] for i, c in enumerate(model.C) if c))
    if for_mhe:
        dm.set_meas("u_meas", u, meas_noise=False)
    dm.setup()
    return dm


class _DoMPCEstimator:
    """What the do-mpc wrappers share: the model, the protocol, the record."""

    def _start(self, model, x0):
        if not isinstance(model, Model):
            raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
        self.model = model
        self.x0 = _guess(x0, model.m, "x0")

    def reset(self):
        """Rebuild the do-mpc estimator (back to its prior ``x0``) and forget the history."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            self.estimator = self._build()
        self.history = []
        self._first = True

    def update(self, y, u_prev):
        """One sample: do-mpc's ``make_step(y(k))`` after setting ``u(k−1)``.

        Parameters
        ----------
        y : float
            The measured output ``y(k)``.
        u_prev : float
            ``u(k−1)``.

        Returns
        -------
        ndarray (m,)
            do-mpc's estimate of ``x(k)``.
        """
        y = _measurement(y)
        u_prev = as_scalar(u_prev, "u_prev")
        est = self.estimator
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            x = self._step(est, y, u_prev)
        x = np.asarray(x, dtype=float).reshape(self.model.m)
        if not all_finite(x):
            raise FloatingPointError(f"{type(self).__name__} returned a non-finite estimate {x!r}")
        self.history.append(EstimatorRecord(innovation=y - float(self.model.C @ x),
                                            trace_P=float("nan")))
        self._first = False
        return x


class DoMPCEKF(_DoMPCEstimator):
    """do-mpc's extended Kalman filter (``do_mpc.estimator.EKF``) on one of our models.

    Set up as in do-mpc's documentation: ``EKF(model)``, ``setup()``, the prior ``x0`` and
    ``P0``, ``set_initial_guess()``, then per sample ``make_step(y_next, u_next, Q_k, R_k)`` with
    the covariances given here. do-mpc's step always predicts first (with ``u_next``), also on
    the first call: its prior ``x0`` is an estimate of ``x(−1)``, one sample before our
    :class:`ExtendedKalmanFilter`'s ``x̂(0|−1)``.

    Parameters
    ----------
    model : Model
        The model (its step is written on do-mpc's CasADi symbols).
    Q : float or array_like
        Process noise covariance (scalar, diagonal or (m, m)).
    R : float
        Output noise variance (positive).
    x0 : float or array_like (m,)
        The prior estimate.
    P0 : float or array_like
        The prior covariance.
    """

    label = "EKF (do-mpc)"

    def __init__(self, model, Q=1e-6, R=1e-4, x0=0.1, P0=1.0):
        self._start(model, x0)
        m = model.m
        self.Q = _covariance(Q, m, "Q")
        self.R = as_real(R, "R", positive=True)
        self.P0 = _covariance(P0, m, "P0")
        self.reset()

    def _build(self):
        do_mpc = import_do_mpc()
        dm = _do_mpc_model(self.model)
        ekf = do_mpc.estimator.EKF(model=dm)
        ekf.settings.t_step = 1.0
        ekf.setup()
        ekf.x0 = self.x0.copy()
        ekf.P0 = self.P0.copy()
        ekf.set_initial_guess()
        return ekf

    def _step(self, est, y, u_prev):
        return est.make_step(y_next=np.array([[y]]), u_next=np.array([[u_prev]]),
                             Q_k=self.Q, R_k=np.array([[self.R]]))

    @property
    def P(self):
        """do-mpc's current covariance ``P(k|k)``."""
        return np.asarray(self.estimator.P0, dtype=float)


class DoMPCMHE(_DoMPCEstimator):
    """do-mpc's moving-horizon estimator (``do_mpc.estimator.MHE``) on one of our models.

    Set up as do-mpc's MHE example: the model with process noise on every state and the
    input as a noise-free measurement (``[y(k), u(k−1)]`` is passed to ``make_step``),
    ``n_horizon`` samples, the arrival cost and the default stage cost weighted by ``P_x``
    (on the state at the start of the window, inverse of the prior covariance), ``P_v`` (on
    the measurement residuals, inverse of ``R``) and
    ``P_w`` (on the process noise, inverse of ``Q``) through ``set_default_objective``; IPOPT
    solves the window once per sample.

    Parameters
    ----------
    model : Model
        The model.
    n_horizon : int
        The estimation window, in samples.
    Q : float
        Process noise variance per state (``P_w = I/Q``).
    R : float
        Output noise variance (``P_v = 1/R``).
    x0 : float or array_like (m,)
        The prior estimate.
    P0 : float
        The prior variance per state (``P_x = I/P0``).
    """

    label = "MHE (do-mpc)"

    def __init__(self, model, n_horizon=10, Q=1e-6, R=1e-4, x0=0.1, P0=1.0):
        self._start(model, x0)
        self.n_horizon = as_int(n_horizon, "n_horizon", minimum=1)
        self.Q = as_real(Q, "Q", positive=True)
        self.R = as_real(R, "R", positive=True)
        self.P0 = as_real(P0, "P0", positive=True)
        self.reset()

    def _build(self):
        do_mpc = import_do_mpc()
        m = self.model.m
        dm = _do_mpc_model(self.model, for_mhe=True)
        mhe = do_mpc.estimator.MHE(dm)
        mhe.settings.n_horizon = self.n_horizon
        mhe.settings.t_step = 1.0
        mhe.settings.store_full_solution = False
        mhe.settings.meas_from_data = True
        mhe.settings.nlpsol_opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"}
        mhe.set_default_objective(P_x=np.eye(m) / self.P0, P_v=np.array([[1.0 / self.R]]),
                                  P_w=np.eye(m) / self.Q)
        mhe.setup()
        mhe.x0 = self.x0.copy()
        mhe.set_initial_guess()
        return mhe

    def _step(self, est, y, u_prev):
        return est.make_step(np.array([[y], [u_prev]]))
