"""Small teaching systems for notebooks 01-03 (not systems of the paper).

Three systems, one per class of Section II, for notebooks 01 and 02:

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

And one for notebook 03's observer: :func:`small_strict_feedback`, three states, nonlinear
where the first outputs do not pin the states down.

The studies of these systems (eq. (1) read off the predictor, the exact horizon) are in
:mod:`nmpc_teach.studies.predictor`.
"""

from __future__ import annotations

import numpy as np

from .._checks import as_real
from ..models import LinearModel, StrictFeedbackModel
from .ge_li_lee import ge_li_lee_model

__all__ = ["double_integrator", "form2_example", "example2_model", "TEACHING_SYSTEMS",
           "teaching_system", "small_strict_feedback"]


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

    where = "x₂ = xₘ₋₁" if nonlinear_in == 2 else "x₁"       # m = 3
    return StrictFeedbackModel(f, g, [1.0, 0.0, 0.0], linear=L, jacobian=jac,
                               name=f"form (2), nonlinear in {where}")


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
    return ge_li_lee_model()


TEACHING_SYSTEMS = {
    "linear (double integrator)": double_integrator,
    "form (2), nonlinear in xₘ₋₁": lambda: form2_example(2),
    "form (2), nonlinear in x₁": lambda: form2_example(1),
    "model (15) of Example 2": example2_model,
}
"""The teaching systems of notebooks 01-02 by name (each a function returning the model)."""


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


def small_strict_feedback():
    """A three-state strict-feedback system of Section III's form, ``y = x1`` (notebook 03).

    ``x1+ = 0.9 x1 + 0.15 sin x2 + (0.3 + 0.1 cos x1) x2``,
    ``x2+ = 0.8 x2 − 0.1 sin(x1) x3²/(1 + x3²) + (0.4 + 0.1 sin² x3) x3``,
    ``x3+ = 0.7 x3 + 0.1 tanh x1 + 0.5 u``.

    Returns
    -------
    StrictFeedbackModel
    """
    def f(x):
        return np.array([0.9 * x[0] + 0.15 * np.sin(x[1]),
                         0.8 * x[1] - 0.1 * np.sin(x[0]) * x[2] ** 2 / (1 + x[2] ** 2),
                         0.7 * x[2] + 0.1 * np.tanh(x[0])])

    def g(x):
        return np.array([0.3 + 0.1 * np.cos(x[0]), 0.4 + 0.1 * np.sin(x[2]) ** 2, 0.5])

    def jac(x, u):
        # the exact Jacobians of the step (the observer's Newton iteration uses them)
        s1, c1, s3, c3 = np.sin(x[0]), np.cos(x[0]), np.sin(x[2]), np.cos(x[2])
        w = x[2] ** 2 / (1 + x[2] ** 2)
        A = np.array([
            [0.9 - 0.1 * s1 * x[1], 0.15 * np.cos(x[1]) + 0.3 + 0.1 * c1, 0.0],
            [-0.1 * c1 * w, 0.8,
             -0.2 * s1 * x[2] / (1 + x[2] ** 2) ** 2 + 0.4 + 0.1 * s3 ** 2 + 0.2 * s3 * c3 * x[2]],
            [0.1 * (1 - np.tanh(x[0]) ** 2), 0.0, 0.7]])
        return A, np.array([0.0, 0.0, 0.5])

    return StrictFeedbackModel(f, g, [1.0, 0.0, 0.0], jacobian=jac,
                               name="small strict-feedback system")
