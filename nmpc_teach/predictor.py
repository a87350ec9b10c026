"""The predictor ``X = Ψ + Ω ΔU`` of eq. (5) and ``Y = CΨ + CΩ ΔU`` of eq. (6).

The input over the horizon follows the input-rate parametrisation (3)-(4):
``u(k+j) = u(k-1) + Σ_{p≤min(j, Hu-1)} Δu(k+p)``. Writing that as ``U = u(k-1) 1 + T ΔU``
with the ``Hp x Hu`` matrix ``T`` of :func:`input_map`, the prediction propagates

* the nominal trajectory ``x̄(j+1) = step(x̄(j), u(k-1))`` (this is Ψ, since ``ΔU = 0``
  holds every input at ``u(k-1)``), and
* the sensitivity ``S(j+1) = A_j S(j) + B_j T[j]`` (this is Ω, block row ``j``).

``method="paper"`` takes ``A_j = G(x̄(j))`` and ``B_j = b(x̄(j))``: the coefficients of the
state-dependent form frozen along the nominal trajectory, the paper's rule of replacing
``u(k), ..., u(k+j-2)`` by ``u(k-1)`` inside ``F`` and ``G`` of eq. (1).
``method="linearized"`` takes the full Jacobians of the step along the same trajectory
(successive linearisation): same Ψ, different Ω.

Several inputs and outputs (``nu``, ``ny`` of the model) stack time-major:
``ΔU = [Δu(k); Δu(k+1); …; Δu(k+Hu−1)]`` (each block ``nu``, length ``nu·Hu``),
``X = [x(k+1); …; x(k+Hp)]`` and ``Y = [y(k+1); …; y(k+Hp)]`` (each block ``ny``). Then
Ψ is ``(m·Hp,)``, Ω ``(m·Hp, nu·Hu)``, ``CΨ = (I_Hp ⊗ C)Ψ`` ``(ny·Hp,)`` and
``CΩ = (I_Hp ⊗ C)Ω`` ``(ny·Hp, nu·Hu)``; the input map is ``T ⊗ I_nu``
(:func:`stacked_input_map`). With ``nu = ny = 1`` this is the SISO predictor unchanged.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, replace

import numpy as np

from ._checks import all_finite, as_input, as_int, as_real, as_state
from .models import LinearModel, Model

__all__ = ["Prediction", "predict", "input_map", "stacked_input_map", "prediction_error",
           "nonaffinity", "simulate_inputs", "stacked_reference"]

METHODS = ("paper", "linearized")

_OMEGA_CACHE = weakref.WeakKeyDictionary()
"""Ω and CΩ of each LinearModel per ``(Hp, Hu)`` (see :func:`propagate`), gone with the model."""


def check_horizons(Hp, Hu):
    """Validate the horizons ``1 ≤ Hu ≤ Hp``; return them as ints.

    Parameters
    ----------
    Hp : int
        The prediction horizon ``H_p`` (number of predicted steps, eq. 5-6).
    Hu : int
        The control horizon ``H_u`` (number of moves Δu, eq. 3).

    Returns
    -------
    Hp, Hu : int

    Raises
    ------
    ValueError
        When either is not an integer (a string, None or a bool included: those raise
        :class:`~nmpc_teach._checks.ArgumentTypeError`, also a ``TypeError``), is below 1,
        or ``Hu > Hp``.
    """
    for name, v in (("Hp", Hp), ("Hu", Hu)):
        as_int(v, name, minimum=1)
    if int(Hu) > int(Hp):
        raise ValueError(f"Hu must not exceed Hp, got Hu={Hu!r} > Hp={Hp!r}")
    return int(Hp), int(Hu)


def input_map(Hp, Hu):
    """The ``Hp x Hu`` matrix ``T`` with ``U = u(k-1) 1 + T ΔU`` (eq. 3-4).

    Row ``j`` (input ``u(k+j)``) has ones in columns ``0 ... min(j, Hu-1)``.

    Parameters
    ----------
    Hp : int
        Prediction horizon (rows).
    Hu : int
        Control horizon (columns), ``1 ≤ Hu ≤ Hp``.

    Returns
    -------
    ndarray, shape (Hp, Hu)
        ``T``: lower-triangular ones of eq. (3), the last column repeated per eq. (4).
    """
    Hp, Hu = check_horizons(Hp, Hu)
    T = np.zeros((Hp, Hu))
    for j in range(Hp):
        T[j, : min(j, Hu - 1) + 1] = 1.0
    return T


def stacked_input_map(Hp, Hu, nu):
    """``T ⊗ I_nu``: the ``(nu·Hp, nu·Hu)`` map with ``U = 1 ⊗ u(k−1) + (T ⊗ I_nu) ΔU``
    for ``nu`` inputs stacked time-major (eq. 3-4 per channel).

    Parameters
    ----------
    Hp : int
        Prediction horizon.
    Hu : int
        Control horizon, ``1 ≤ Hu ≤ Hp``.
    nu : int
        The number of inputs.

    Returns
    -------
    ndarray, shape (nu·Hp, nu·Hu)
        :func:`input_map` for ``nu = 1``.
    """
    T = input_map(Hp, Hu)
    nu = as_int(nu, "nu", minimum=1)
    return T if nu == 1 else np.kron(T, np.eye(nu))


@dataclass(frozen=True)
class Prediction:
    """The result of :func:`predict`.

    Attributes
    ----------
    Psi : ndarray, shape (m*Hp,)
        Ψ of eq. (5): ``[x(k+1); ...; x(k+Hp)]`` with every input held at ``u(k-1)``.
    Omega : ndarray, shape (m*Hp, nu*Hu)
        Ω of eq. (5) (ΔU stacked time-major, ``nu`` entries per step).
    CPsi : ndarray, shape (ny*Hp,)
        ``CΨ`` of eq. (6): ``[y(k+1); ...; y(k+Hp)]``, ``ny`` entries per step.
    COmega : ndarray, shape (ny*Hp, nu*Hu)
        ``CΩ`` of eq. (6).
    Hp, Hu, m : int
        Prediction horizon, control horizon and state dimension.
    method : str
        ``"paper"`` or ``"linearized"`` (see :func:`predict`).
    nu, ny : int
        The numbers of inputs and outputs (1 and 1 for SISO).
    """

    Psi: np.ndarray
    Omega: np.ndarray
    CPsi: np.ndarray
    COmega: np.ndarray
    Hp: int
    Hu: int
    m: int
    method: str
    nu: int = 1
    ny: int = 1

    def states(self, dU):
        """Predicted states ``X = Ψ + Ω ΔU`` (eq. 5) reshaped to ``(Hp, m)``.

        Parameters
        ----------
        dU : array_like, shape (nu*Hu,)
            The input moves ``ΔU = [Δu(k); ...; Δu(k+Hu−1)]`` (time-major; ``(Hu, nu)`` is
            accepted too).

        Returns
        -------
        ndarray, shape (Hp, m)
            Row ``j`` is the predicted ``x(k+j+1)``.
        """
        dU = as_state(np.reshape(dU, -1) if self.nu > 1 else dU, self.Hu * self.nu, "dU")
        return (self.Psi + self.Omega @ dU).reshape(self.Hp, self.m)

    def outputs(self, dU):
        """Predicted outputs ``Y = CΨ + CΩ ΔU`` (eq. 6, length ``ny·Hp``, time-major).

        Parameters
        ----------
        dU : array_like, shape (nu*Hu,)
            The input moves ΔU.

        Returns
        -------
        ndarray, shape (ny*Hp,)
            ``y(k+1) ... y(k+Hp)`` (``reshape(Hp, ny)`` gives one row per step).
        """
        dU = as_state(np.reshape(dU, -1) if self.nu > 1 else dU, self.Hu * self.nu, "dU")
        return self.CPsi + self.COmega @ dU


def predict(model: Model, x, u_prev, Hp, Hu, method="paper", nominal=None):
    """Build Ψ and Ω of eq. (5) and ``CΨ, CΩ`` of eq. (6) at the state ``x(k)``.

    Parameters
    ----------
    model : Model
        The prediction model.
    x : array_like, shape (m,)
        The current state ``x(k)`` (measured or estimated).
    u_prev : float or array_like (nu,)
        The input ``u(k-1)``.
    Hp, Hu : int
        Prediction and control horizons, ``1 ≤ Hu ≤ Hp``.
    method : {"paper", "linearized"}
        ``"paper"``: coefficients ``G, b`` frozen along the nominal trajectory;
        ``"linearized"``: full Jacobians along it.
    nominal : array_like (nu*Hu,), optional
        The moves ΔU⁰ whose trajectory is the nominal one. Default: zeros, the paper's
        "replace u(k) … u(k+j−2) by u(k−1)". The iterated QP (``NMPC(iterations=n)``)
        passes its last plan; the prediction is then ``X = Ψ + ΩΔU`` with
        ``Ψ = X(ΔU⁰) − ΩΔU⁰``, exact at ``ΔU = ΔU⁰``.

    Returns
    -------
    Prediction
        Ψ, Ω (eq. 5) and CΨ, CΩ (eq. 6).

    Notes
    -----
    The prediction is exact wherever the true trajectory is affine in ΔU: for linear
    models at any ``Hp``; for a nonlinear model up to the step at which the input first
    reaches an argument of a nonlinear term. Use :func:`prediction_error` and
    :func:`nonaffinity` to measure where that is.

    Examples
    --------
    For a linear model the prediction (6) is the simulation, at any horizon:

    >>> import numpy as np, nmpc_teach as nt
    >>> m = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0])
    >>> pred = nt.predict(m, [0.0, 0.0], 0.0, 3, 2)
    >>> pred.COmega
    array([[0.005, 0.   ],
           [0.02 , 0.005],
           [0.045, 0.02 ]])
    >>> y = pred.outputs([1.0, -1.0])                 # u = 1, 0, 0
    >>> bool(np.allclose(y, nt.predictor.simulate_inputs(m, [0.0, 0.0], 0.0, [1.0, -1.0], 3) @ m.C))
    True
    """
    _check_model(model)
    Hp, Hu = check_horizons(Hp, Hu)
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if nominal is not None:
        nominal = as_state(nominal, Hu * model.nu, "nominal")
    return propagate(model, as_state(x, model.m, "x"), as_input(u_prev, model.nu, "u_prev"), Hp, Hu,
                     method, nominal)


def stacked_reference(reference, Hp, ny):
    """``Υ = [r(k+1); …; r(k+Hp)]`` of ``ny`` outputs, stacked time-major (``ny·Hp``).

    Parameters
    ----------
    reference : array_like
        ``(ny,)`` held over the horizon, ``(Hp, ny)`` one row per step, or already
        stacked ``(ny·Hp,)``; a scalar holds every output at that value.
    Hp : int
        The prediction horizon.
    ny : int
        The number of outputs.

    Returns
    -------
    ndarray (ny·Hp,)

    Raises
    ------
    ValueError
        On any other shape (named) or a non-finite entry.
    """
    try:
        r = np.asarray(reference, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"reference must be numbers: shape (ny,)=({ny},) held over the horizon or "
                         f"(Hp, ny)=({Hp}, {ny}), got {reference!r}") from None
    if r.ndim == 0:
        r = np.full(Hp * ny, float(r))
    elif r.shape == (ny,):
        r = np.tile(r, Hp)
    elif r.shape == (Hp, ny) or r.shape == (Hp * ny,):
        r = r.reshape(-1)
    else:
        raise ValueError(f"reference must have shape (ny,)=({ny},) (held over the horizon), "
                         f"(Hp, ny)=({Hp}, {ny}) or ({Hp * ny},) stacked, got shape {r.shape}")
    if not all_finite(r):
        raise ValueError(f"reference must be finite, got {r!r}")
    return r


def _check_model(model):
    if not isinstance(model, Model):
        raise ValueError("model must be an nmpc_teach.Model, "
                         f"got {type(model).__name__}: {model!r}")


def _check_sampling(scale, samples):
    as_real(scale, "scale", minimum=0.0)
    return as_int(samples, "samples", minimum=1)


def propagate(model: Model, xbar, u_prev, Hp, Hu, method="paper", nominal=None):
    """:func:`predict` without checking its arguments (for callers that already did).

    ``xbar`` must be a float array of shape (m,), ``u_prev`` a float (an array (nu,) with
    several inputs), ``1 ≤ Hu ≤ Hp`` ints and ``method`` one of ``METHODS``.

    For a :class:`~nmpc_teach.LinearModel` Ω does not depend on the state; it is computed
    once per ``(Hp, Hu)`` and reused (read-only) while ``A`` and ``B`` are unchanged. A
    corrected model with an output offset ``Δy`` (``model.corrected(Δf, Δg, delta_y=Δy)``)
    predicts ``y = C x + Δy``: ``CΨ`` moves by ``Δy`` at every step, ``Ψ``, ``Ω`` and ``CΩ``
    are those of the model without it.

    Parameters
    ----------
    model : Model
        The prediction model.
    xbar : ndarray, shape (m,)
        The state ``x(k)`` (float array, already checked).
    u_prev : float or ndarray (nu,)
        The input ``u(k−1)``, at which the nominal trajectory Ψ holds every input.
    Hp, Hu : int
        Prediction and control horizons, ``1 ≤ Hu ≤ Hp``.
    method : {"paper", "linearized"}
        As in :func:`predict`.
    nominal : ndarray (nu*Hu,) or None
        As in :func:`predict` (a float array, already checked).

    Returns
    -------
    Prediction
        Ψ, Ω (eq. 5) and CΨ, CΩ (eq. 6).
    """
    if type(model) is LinearModel:      # exact and independent of the nominal trajectory
        return _propagate_linear(model, xbar, u_prev, Hp, Hu, method)
    dy = getattr(model, "delta_y", None)
    if dy is not None:                  # an output offset y = C x + Δy: CΨ moves by Δy
        pred = propagate(model.base.corrected(model.delta_f, model.delta_g), xbar, u_prev, Hp, Hu,
                         method, nominal)
        return replace(pred, CPsi=pred.CPsi + np.tile(dy, Hp))
    m, nu = model.m, model.nu
    # Row j of the input map T ⊗ I_nu (eq. 3-4) has identity blocks in the input blocks
    # 0 ... min(j, Hu-1), so S(j+1) = A_j S(j) + B_j (T[j] ⊗ I_nu) adds B_j to those blocks
    # of A_j S(j); S(0) = 0.
    Psi = np.empty((Hp, m))
    Omega = np.zeros((Hp, m, nu * Hu))
    blocks = Omega.reshape(Hp, m, Hu, nu)       # a view: block row j, input block i
    paper = method == "paper"
    U = _horizon_inputs(u_prev, Hp, Hu, nu, nominal)
    coefficients, jacobian, step = model.shared_coefficients, model.jacobian, model.step
    matmul = np.matmul
    for j in range(Hp):
        u = U[j]
        if paper:
            f, A, B = coefficients(xbar)
            xnext = f + A @ xbar + (B * u if nu == 1 else B @ u)
        else:
            A, B = jacobian(xbar, u)
            xnext = step(xbar, u)
        # _sensitivity_step inlined (the same operations): S(j+1) = A S(j) + B (T[j] ⊗ I_nu)
        if j:
            matmul(A, Omega[j - 1], out=Omega[j])
        blocks[j, :, :min(j, Hu - 1) + 1] += B.reshape(m, 1, nu)
        Psi[j] = xnext
        xbar = xnext
    if nominal is not None:             # Ψ = X(ΔU⁰) − Ω ΔU⁰: the prediction is exact at ΔU⁰
        Psi -= Omega @ nominal
    return _prediction(model, Psi, Omega.reshape(Hp * m, nu * Hu),
                       _output_sensitivity(model, Omega), Hp, Hu, method)


def _horizon_inputs(u_prev, Hp, Hu, nu, nominal):
    """The inputs ``u(k) … u(k+Hp−1)`` of the nominal trajectory, one per step (a float for one
    input, ``(nu,)`` for several): ``u(k−1)`` held, or ``1 ⊗ u(k−1) + (T ⊗ I_nu) ΔU⁰``."""
    if nominal is None:
        return [u_prev] * Hp
    U = (np.tile(u_prev, Hp) + stacked_input_map(Hp, Hu, nu) @ nominal).reshape(Hp, nu)
    return [float(row[0]) for row in U] if nu == 1 else list(U)


def _input_term(B, u, nu):
    """``b(x) u``: ``B`` (m,) times a float for one input, (m, nu) times (nu,) for several."""
    return B * u if nu == 1 else B @ u


def _sensitivity_step(Omega, j, A, B, Hu, nu):
    """Block row ``j`` of Ω: ``S(j+1) = A S(j) + B (T[j] ⊗ I_nu)`` (S(0) = 0): ``B`` added to
    the input blocks ``0 … min(j, Hu−1)``."""
    if j:
        np.matmul(A, Omega[j - 1], out=Omega[j])
    blocks = Omega[j].reshape(B.shape[0], Hu, nu)      # a view: row j is C-contiguous
    blocks[:, :min(j, Hu - 1) + 1] += B[:, None, :]


def _output_sensitivity(model, Omega):
    """``CΩ = (I_Hp ⊗ C) Ω`` (time-major) from Ω of shape (Hp, m, nu·Hu)."""
    Hp, _, n = Omega.shape
    return (model.C @ Omega).reshape(Hp * model.ny, n)


def _prediction(model, Psi, Omega, COmega, Hp, Hu, method):
    """The :class:`Prediction` from Ψ (Hp, m), Ω and CΩ (stacked): ``CΨ = (I ⊗ C)Ψ``."""
    m, nu, ny = model.m, model.nu, model.ny
    return Prediction(Psi.reshape(Hp * m), Omega, (Psi @ model.C.T).reshape(Hp * ny), COmega,
                      Hp, Hu, m, method, nu, ny)


def _linear_sensitivity(model, Hp, Hu):
    """Ω and CΩ of a linear model (state independent), cached on the model per
    ``(Hp, Hu)``, read-only, and recomputed when ``A``, ``B`` or ``C`` differ from the
    copies stored with them (in-place changes included)."""
    cache = _OMEGA_CACHE.setdefault(model, {})
    A, B, C = model.A, model.B, model.C
    key = (Hp, Hu)
    hit = cache.get(key)
    if (hit is not None and np.array_equal(hit[2], A) and np.array_equal(hit[3], B)
            and np.array_equal(hit[4], C)):
        return hit[0], hit[1]
    m, nu = model.m, model.nu
    Omega = np.zeros((Hp, m, nu * Hu))
    for j in range(Hp):
        _sensitivity_step(Omega, j, A, B.reshape(m, nu), Hu, nu)
    COmega = _output_sensitivity(model, Omega)
    Omega = Omega.reshape(Hp * m, nu * Hu)
    Omega.flags.writeable = False
    COmega.flags.writeable = False
    cache[key] = (Omega, COmega, A.copy(), B.copy(), C.copy())
    return Omega, COmega


def _propagate_linear(model, xbar, u_prev, Hp, Hu, method):
    """:func:`propagate` for a :class:`LinearModel`: Ψ by the recursion, Ω from the cache."""
    Omega, COmega = _linear_sensitivity(model, Hp, Hu)
    f, A, B = model.shared_coefficients(xbar)
    Bu = _input_term(B, u_prev, model.nu)
    Psi = np.empty((Hp, model.m))
    for j in range(Hp):
        xbar = f + A @ xbar + Bu
        Psi[j] = xbar
    return _prediction(model, Psi, Omega, COmega, Hp, Hu, method)


def simulate_inputs(model: Model, x, u_prev, dU, Hp):
    """Simulate the model over ``Hp`` steps with the inputs (3)-(4) built from ``ΔU``.

    Parameters
    ----------
    model : Model
        The model to simulate (with its own nonlinear step, no prediction).
    x : array_like, shape (m,)
        The state ``x(k)``.
    u_prev : float or array_like (nu,)
        ``u(k−1)``.
    dU : array_like, shape (nu*Hu,)
        The input moves ΔU (time-major); ``Hu = len(dU) / nu``.
    Hp : int
        Number of steps.

    Returns
    -------
    ndarray, shape (Hp, m)
        The states ``x(k+1) ... x(k+Hp)``.
    """
    dU = np.asarray(dU, dtype=float).reshape(-1)
    nu = getattr(model, "nu", 1)
    if nu == 1:
        U = float(u_prev) + input_map(Hp, dU.size) @ dU
    else:
        U = (np.tile(as_input(u_prev, nu, "u_prev"), Hp)
             + stacked_input_map(Hp, dU.size // nu, nu) @ dU).reshape(Hp, nu)
    xs = np.empty((Hp, model.m))
    xc = as_state(x, model.m, "x")
    for j in range(Hp):
        xc = model.step(xc, U[j])
        xs[j] = xc
    return xs


def _random_dU(rng, n, Hu, scale):
    return scale * rng.uniform(-1.0, 1.0, size=(n, Hu))


def prediction_error(model, x, u_prev, Hp, Hu, method="paper", scale=1.0, samples=20, seed=0):
    """Largest state error of the prediction against simulation, per horizon step.

    The prediction of :func:`predict` (eq. 5) is compared with :func:`simulate_inputs`,
    the model's own nonlinear step driven by the inputs (3)-(4), for random ΔU.

    Parameters
    ----------
    model : Model
        The model, used both to predict and to simulate.
    x : array_like, shape (m,)
        The state ``x(k)``.
    u_prev : float
        ``u(k−1)``.
    Hp, Hu : int
        Prediction and control horizons, ``1 ≤ Hu ≤ Hp``.
    method : {"paper", "linearized"}
        The prediction method (see :func:`predict`).
    scale : float
        ΔU is drawn uniformly from ``[-scale, scale]^Hu``.
    samples : int
        Number of random ΔU.
    seed : int
        Seed of the random generator.

    Returns
    -------
    ndarray, shape (Hp,)
        ``max over samples of ‖x_pred(k+j) − x_sim(k+j)‖_inf`` for ``j = 1 ... Hp``.
    """
    samples = _check_sampling(scale, samples)
    pred = predict(model, x, u_prev, Hp, Hu, method)
    rng = np.random.default_rng(seed)
    err = np.zeros(pred.Hp)
    for dU in _random_dU(rng, samples, pred.Hu * pred.nu, scale):
        diff = pred.states(dU) - simulate_inputs(model, x, u_prev, dU, pred.Hp)
        err = np.maximum(err, np.max(np.abs(diff), axis=1))
    return err


def nonaffinity(model, x, u_prev, Hp, Hu, scale=1.0, samples=20, seed=0):
    """How far the true trajectory is from affine in ΔU, per horizon step.

    For an affine map ``g``, ``g(a) + g(b) − 2 g((a+b)/2) = 0``. This returns, for each
    ``j = 1 ... Hp``, the largest ``‖x_j(a) + x_j(b) − 2 x_j((a+b)/2)‖_inf`` over random
    pairs ``a, b`` in ``[-scale, scale]^Hu``. It does not use any predictor: a zero
    here means an exact affine predictor exists at that step.

    Parameters
    ----------
    model : Model
        The model whose true trajectory is measured.
    x : array_like, shape (m,)
        The state ``x(k)``.
    u_prev : float
        ``u(k−1)``.
    Hp, Hu : int
        Prediction and control horizons.
    scale : float
        ΔU is drawn uniformly from ``[-scale, scale]^Hu``.
    samples : int
        Number of random pairs.
    seed : int
        Seed of the random generator.

    Returns
    -------
    ndarray, shape (Hp,)
        The largest ``‖x_j(a) + x_j(b) − 2 x_j((a+b)/2)‖_inf`` for ``j = 1 ... Hp``.
    """
    _check_model(model)
    Hp, Hu = check_horizons(Hp, Hu)
    samples = _check_sampling(scale, samples)
    x = as_state(x, model.m, "x")
    u_prev = as_input(u_prev, model.nu, "u_prev")
    rng = np.random.default_rng(seed)
    err = np.zeros(Hp)
    nH = Hu * model.nu
    for a, b in zip(_random_dU(rng, samples, nH, scale), _random_dU(rng, samples, nH, scale)):
        d = (simulate_inputs(model, x, u_prev, a, Hp) + simulate_inputs(model, x, u_prev, b, Hp)
             - 2 * simulate_inputs(model, x, u_prev, (a + b) / 2, Hp))
        err = np.maximum(err, np.max(np.abs(d), axis=1))
    return err
