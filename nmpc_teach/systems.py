"""Small teaching systems for notebooks 01 and 02, and eq. (1) read off the predictor.

Three systems, one per class of Section II:

* :func:`double_integrator` — a linear system (the paper's first class): the
  prediction (5) is exact at every horizon.
* :func:`form2_example` — a three-state system of the paper's form (2). With the
  nonlinearity in ``x_{m-1}`` (the default) the input ``u(k)`` reaches the nonlinear
  term in two steps, so ``x(k+3)`` is *not* affine in ``u(k)``: the paper's claim "form
  (2) is applicable when Hp ≤ 3" fails at ``Hp = 3``. With the nonlinearity in ``x_1``
  only (``nonlinear_in=1``, the structure of Example 1) the claim holds.
* :func:`example2_model` — the plant model (15) of Example 2 (Ge, Li and Lee). Its
  ``f_2`` depends on ``x_2 = x_m``, so it belongs to the paper's third class: exact at
  ``Hp = 1`` only.

:func:`eq1_terms` recovers ``F_{i,j}`` and ``G_{i,j,p}`` of eq. (1) from a prediction
with ``Hu = Hp``, and :func:`exact_horizon` reads the last exact horizon step off a
per-step error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import as_int, as_real
from .models import LinearModel, StrictFeedbackModel
from .predictor import predict

__all__ = ["double_integrator", "form2_example", "example2_model", "Eq1Terms", "eq1_terms",
           "exact_horizon", "TEACHING_SYSTEMS", "teaching_system", "check_exact_horizon"]


def double_integrator(ts=0.1):
    """A sampled double integrator, the linear class of Section II.

    .. math:: x_1(k+1) = x_1 + t_s x_2 + \\tfrac{t_s^2}{2} u, \\quad
              x_2(k+1) = x_2 + t_s u, \\quad y = x_1.

    Parameters
    ----------
    ts : float
        Sampling period, > 0.

    Returns
    -------
    LinearModel
    """
    ts = as_real(ts, "ts", positive=True)
    return LinearModel([[1.0, ts], [0.0, 1.0]], [ts ** 2 / 2, ts], [1.0, 0.0],
                       name="double integrator")


def form2_example(nonlinear_in=2, a=0.5):
    """A three-state system of the paper's form (2).

    .. math::
        x_1(k+1) &= 0.9 x_1 + 0.5 x_2 + a_1 \\sin x_1, \\\\
        x_2(k+1) &= 0.8 x_2 + a_2 \\sin x_2 + 0.5 x_3, \\\\
        x_3(k+1) &= 0.7 x_3 + u, \\qquad y = x_1,

    with ``a_2 = a, a_1 = 0`` for ``nonlinear_in=2`` (nonlinear in ``x_{m-1}``) and
    ``a_1 = a, a_2 = 0`` for ``nonlinear_in=1``. Here ``f_1 = a_1 sin x_1`` and
    ``f_2 = a_2 sin x_2`` depend on ``x̄_{m-1} = (x_1, x_2)`` only, ``g_1 = 0.5``,
    ``c_{23} = 0.5``, ``c_{33} = 0.7`` and ``g_3 = 1``, as form (2) requires; the linear
    terms sit in ``G`` (the ``linear`` argument), so the predictor keeps them.

    ``u(k)`` reaches ``x_3(k+1)``, then ``x_2(k+2)``, then ``x_1(k+3)``. With
    ``nonlinear_in=2`` the term ``sin x_2(k+2)`` makes ``x(k+3)`` non-affine in ``u(k)``
    (the prediction is exact up to ``Hp = 2``); with ``nonlinear_in=1`` the first
    non-affine step is ``x(k+4)`` (exact up to ``Hp = 3``, like Example 1).

    Parameters
    ----------
    nonlinear_in : {1, 2}
        Which state the nonlinearity acts on.
    a : float
        The amplitude of the nonlinear term (0 gives a linear system).

    Returns
    -------
    StrictFeedbackModel
    """
    if nonlinear_in not in (1, 2):
        raise ValueError(f"nonlinear_in must be 1 or 2, got {nonlinear_in!r}")
    a = float(a)
    if not np.isfinite(a):
        raise ValueError(f"a must be finite, got {a!r}")
    a1, a2 = (a, 0.0) if nonlinear_in == 1 else (0.0, a)
    L = np.diag([0.9, 0.8, 0.7])
    gv = np.array([0.5, 0.5, 1.0])

    def f(x):
        return np.array([a1 * np.sin(x[0]), a2 * np.sin(x[1]), 0.0])

    def g(x):
        return gv

    def jac(x, u):
        A = L + np.diag(gv[:-1], 1)
        A = A + np.diag([a1 * np.cos(x[0]), a2 * np.cos(x[1]), 0.0])
        return A, np.array([0.0, 0.0, 1.0])

    return StrictFeedbackModel(f, g, [1.0, 0.0, 0.0], linear=L, jacobian=jac,
                               name=f"form (2), nonlinear in x{nonlinear_in}")


def example2_model():
    """The plant model (15) of Example 2 (Ge, Li and Lee [9]).

    .. math::
        x_1(k+1) &= \\frac{1.4 x_1^2}{1 + x_1^2} + 0.3 x_2, \\\\
        x_2(k+1) &= \\frac{x_1}{1 + x_1^2 + x_2^2} + u, \\qquad y = x_2.

    The one definition lives in :func:`nmpc_teach.examples.ge_li_lee_model`; this returns
    it. Because ``f_2`` depends on ``x_2``, which ``u(k)`` reaches in one step, ``x(k+2)``
    is not affine in ``u(k)``: the paper's third class, exact at ``Hp = 1`` only.

    Returns
    -------
    StrictFeedbackModel
    """
    from .examples.ge_li_lee import ge_li_lee_model

    return ge_li_lee_model()


TEACHING_SYSTEMS = {
    "linear (double integrator)": double_integrator,
    "form (2), nonlinear in x_{m-1}": lambda: form2_example(2),
    "form (2), nonlinear in x_1": lambda: form2_example(1),
    "model (15) of Example 2": example2_model,
}


def teaching_system(name):
    """One of :data:`TEACHING_SYSTEMS` by name (a fresh model).

    Parameters
    ----------
    name : str
        A key of :data:`TEACHING_SYSTEMS`.

    Returns
    -------
    Model
        A new model; ``ValueError`` for an unknown name.
    """
    if name not in TEACHING_SYSTEMS:
        raise ValueError(f"unknown system {name!r}; known: {sorted(TEACHING_SYSTEMS)}")
    return TEACHING_SYSTEMS[name]()


@dataclass(frozen=True)
class Eq1Terms:
    """``F_{i,j}`` and ``G_{i,j,p}`` of eq. (1) at one state.

    Attributes
    ----------
    F : ndarray, shape (Hp, m)
        ``F[j-1, i-1] = F_{i,j}``.
    G : ndarray, shape (Hp, m, Hp)
        ``G[j-1, i-1, p] = G_{i,j,p}`` (zero for ``p ≥ j``).
    """

    F: np.ndarray
    G: np.ndarray

    def states(self, U):
        """``x(k+j) = F_{·,j} + Σ_p G_{·,j,p} u(k+p)`` of eq. (1) for an input sequence.

        Parameters
        ----------
        U : array_like, shape (Hp,)
            The inputs ``u(k) ... u(k+Hp−1)``.

        Returns
        -------
        ndarray, shape (Hp, m)
            Row ``j−1`` is ``x(k+j)``.
        """
        U = np.asarray(U, dtype=float).reshape(self.G.shape[2])
        return self.F + self.G @ U


def eq1_terms(model, x, u_prev, Hp, method="paper"):
    """Read ``F_{i,j}`` and ``G_{i,j,p}`` of eq. (1) off the predictor (5).

    With ``Hu = Hp`` every future input is free and eq. (3) gives
    ``u(k+p) = u(k−1) + Σ_{q≤p} Δu(k+q)``, so the column ``q`` of Ω's block row ``j`` is
    ``Σ_{p=q}^{j-1} G_{·,j,p}``: differences of neighbouring columns give ``G_{·,j,p}``,
    and ``F_{·,j} = Ψ_j − Σ_p G_{·,j,p} u(k−1)``.

    Parameters
    ----------
    model : Model
        The prediction model.
    x : array_like, shape (m,)
        The state ``x(k)`` at which the terms are read.
    u_prev : float
        ``u(k−1)``.
    Hp : int
        Prediction horizon (also the control horizon here, ``Hu = Hp``).
    method : {"paper", "linearized"}
        The predictor, see :func:`nmpc_teach.predict`.

    Returns
    -------
    Eq1Terms
        ``F`` and ``G`` of eq. (1) as the predictor sees them.
    """
    pred = predict(model, x, u_prev, Hp, Hp, method)
    m = model.m
    Om = pred.Omega.reshape(Hp, m, Hp)
    G = Om - np.concatenate([Om[:, :, 1:], np.zeros((Hp, m, 1))], axis=2)
    F = pred.Psi.reshape(Hp, m) - G.sum(axis=2) * float(u_prev)
    return Eq1Terms(F, G)


def exact_horizon(errors, tol=1e-9):
    """The largest ``j`` with ``errors[0..j-1] ≤ tol`` (0 if the first step errs).

    Parameters
    ----------
    errors : array_like, shape (Hp,)
        A per-step error, e.g. from :func:`nmpc_teach.prediction_error` or
        :func:`nmpc_teach.nonaffinity`.
    tol : float
        The tolerance counted as exact.

    Returns
    -------
    int
        The number of leading steps with an error at most ``tol``.
    """
    tol = as_real(tol, "tol", minimum=0.0)
    e = np.asarray(errors, dtype=float).reshape(-1)
    if np.isnan(e).any():
        raise ValueError(f"errors must not contain NaN (it would count as exact), got {e!r}")
    bad = np.nonzero(e > tol)[0]
    return int(e.size if bad.size == 0 else bad[0])


def check_exact_horizon(model, answer, x=None, u_prev=0.2, Hp=8, Hu=2, scale=1.0):
    """Exercise check: is ``answer`` the horizon up to which the true trajectory is affine?

    Measures :func:`nmpc_teach.nonaffinity` (no predictor involved) at ``x`` (default
    ``0.5`` in every entry) and compares its :func:`exact_horizon` with ``answer``.

    Parameters
    ----------
    model : Model
        The system of the exercise.
    answer : int
        The student's horizon: the largest ``j`` with ``x(k+j)`` affine in the inputs.
    x : array_like, shape (m,), optional
        The state at which the trajectory is measured (default ``0.5`` everywhere).
    u_prev : float
        ``u(k−1)``.
    Hp, Hu : int
        Horizons over which the non-affinity is measured (eq. 3-4).
    scale : float
        ΔU is drawn from ``[-scale, scale]^Hu``.

    Returns
    -------
    str
        A message; raises ``AssertionError`` with a hint when the answer is wrong.
    """
    from .predictor import nonaffinity

    answer = as_int(answer, "answer", minimum=0)
    x = np.full(model.m, 0.5) if x is None else np.asarray(x, dtype=float)
    n = nonaffinity(model, x, u_prev, Hp, Hu, scale=scale)
    got = exact_horizon(n)
    if int(answer) != got:
        hint = "too long" if int(answer) > got else "too short"
        raise AssertionError(f"Not quite: your horizon {answer} is {hint}. Follow u(k) through the "
                             "equations step by step: at which step does it first enter a "
                             "nonlinear function?")
    return f"Correct: x(k+j) is affine in the future inputs for j <= {got} (measured up to Hp={Hp})."
