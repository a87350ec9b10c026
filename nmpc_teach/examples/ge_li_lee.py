"""Example 2 of Section V: the Ge-Li-Lee plant (15) and its "actual plant".

The model (15), taken by the paper from Ge, Li and Lee (2003), is strict-feedback:

.. math:: x_1(k+1) = \\frac{1.4 x_1^2}{1 + x_1^2} + 0.3 x_2, \\qquad
          x_2(k+1) = \\frac{x_1}{1 + x_1^2 + x_2^2} + u, \\qquad y = x_2 .

The "actual plant" of Example 2, as printed::

    x1(k+1) = 1.4 x1²/(1+x1²) × 4 sin(x1) + 0.3 x2 − 0.1 cos(0.05k) cos(x1)
    x2(k+1) = x1/(1+x1²+x2²) × x1 x2 + u + 0.1 cos(0.05k) cos(x1)
    y(k)    = x2(k)

:func:`ge_li_lee_plant` implements it with its factors as parameters (the defaults are
the printed values), plus one blend parameter that moves continuously from the printed
multiplicative mismatch to an additive-only one.

The closed-loop runs, metrics, claims and figures of Example 2 are the study
:mod:`nmpc_teach.studies.example2`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_real, as_scalar, as_state
from ..models import StrictFeedbackModel
from ..settings import MPCSettings

__all__ = ["ge_li_lee_model", "ge_li_lee_plant", "GeLiLeePlant", "ge_li_lee_reference",
           "ge_li_lee_settings", "GE_LI_LEE_X0", "CASES"]

#: x(0) of Example 2.
GE_LI_LEE_X0 = (0.1, 0.1)


def _f_hat(x):
    x1, x2 = x
    return np.array([1.4 * x1 ** 2 / (1.0 + x1 ** 2), x1 / (1.0 + x1 ** 2 + x2 ** 2)])


def _g_hat(x):
    return np.array([0.3, 1.0])


def _jacobian(x, u):
    x1, x2 = x
    d1 = 2.8 * x1 / (1.0 + x1 ** 2) ** 2
    den = 1.0 + x1 ** 2 + x2 ** 2
    A = np.array([[d1, 0.3],
                  [(1.0 + x2 ** 2 - x1 ** 2) / den ** 2, -2.0 * x1 * x2 / den ** 2]])
    return A, np.array([0.0, 1.0])


def ge_li_lee_model():
    """The model (15) as a :class:`~nmpc_teach.StrictFeedbackModel`.

    ``f̂_1 = 1.4 x_1²/(1+x_1²)``, ``ĝ_1 = 0.3`` (channel ``x_2``),
    ``f̂_2 = x_1/(1+x_1²+x_2²)``, ``ĝ_2 = 1`` (channel ``u``), ``y = x_2``.

    Returns
    -------
    StrictFeedbackModel
        With the analytic Jacobian of (15).
    """
    return StrictFeedbackModel(_f_hat, _g_hat, [0.0, 1.0], jacobian=_jacobian,
                               name="Ge-Li-Lee model (15)")


@dataclass(frozen=True)
class GeLiLeePlant:
    """The "actual plant" of Example 2, ``plant(x, u, k) -> x(k+1)``.

    With the defaults it is the printed plant, term by term::

        x1+ = f̂1 · M1 + 0.3 x2 − a cos(ω k) cos(x1)
        x2+ = f̂2 · M2 + u      + a cos(ω k) cos(x1)

    where ``M1 = 1 + blend (sin_factor sin x1 − 1)`` and
    ``M2 = 1 + blend (product_scale x1 x2 − 1)`` if ``product_factor`` else ``1``.

    Parameters
    ----------
    sin_factor : float
        The printed factor in front of ``sin(x1(k))`` (4).
    product_factor : bool
        Multiply ``f̂2`` by ``x1(k) x2(k)`` as printed.
    amplitude : float
        The amplitude ``a`` of the ``cos(0.05k) cos(x1)`` terms (0.1).
    frequency : float
        The frequency ``ω`` of the time variation (0.05 rad/step); 0 makes the
        additive terms time-invariant.
    blend : float
        1 (printed): the full multiplicative factors; 0: no multiplicative mismatch, only
        the additive terms remain ("additive-only"); in between: a convex blend.
    product_scale : float
        The factor in front of ``x1(k) x2(k)`` when ``product_factor`` is on (printed: 1).
    perturbation : float
        The size of a per-step perturbation added to ``x(k+1)`` (0: none, the printed plant).
        The printed plant's closed loop is chaotic once ``x1`` first bursts, so two runs that
        differ by round-off part to order-one differences; runs with a tiny perturbation
        (``1e-13``) and different seeds are the members of an ensemble.
    seed : int
        The perturbation's seed: step ``k`` adds ``perturbation · w`` with ``w`` the two
        standard normal numbers of ``numpy.random.default_rng((seed, k))``, so the plant stays
        a function of ``(x, u, k)`` and a run is reproducible from its seed.
    """

    sin_factor: float = 4.0
    product_factor: bool = True
    amplitude: float = 0.1
    frequency: float = 0.05
    blend: float = 1.0
    product_scale: float = 1.0
    perturbation: float = 0.0
    seed: int = 0

    def __post_init__(self):
        for name in ("sin_factor", "amplitude", "frequency", "blend", "product_scale",
                     "perturbation"):
            as_real(getattr(self, name), name)
        if not isinstance(self.product_factor, (bool, np.bool_)):
            raise ValueError(f"product_factor must be a bool, got {self.product_factor!r}")
        if self.perturbation < 0:
            raise ValueError(f"perturbation must be >= 0, got {self.perturbation!r}")
        if isinstance(self.seed, (bool, np.bool_)) or not isinstance(self.seed, (int, np.integer)) \
                or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")

    def noise(self, k):
        """The perturbation added to ``x(k+1)`` at step ``k`` (zeros when ``perturbation`` is 0).

        Parameters
        ----------
        k : int
            The time step.

        Returns
        -------
        ndarray, shape (2,)
        """
        if self.perturbation == 0:
            return np.zeros(2)
        return self.perturbation * np.random.default_rng(
            (int(self.seed), int(k))).standard_normal(2)

    def multipliers(self, x):
        """The multiplicative factors ``(M1, M2)`` at the state ``x``.

        Parameters
        ----------
        x : array_like, shape (2,)
            The state ``x(k)``.

        Returns
        -------
        M1, M2 : float
            The factors of ``f̂1`` and ``f̂2`` (see the class docstring).
        """
        return self._multipliers(as_state(x, 2, "x"))

    def _multipliers(self, x):          # on a checked state (the per-step path)
        x1, x2 = x
        m1 = 1.0 + self.blend * (self.sin_factor * np.sin(x1) - 1.0)
        m2 = 1.0 + self.blend * (self.product_scale * x1 * x2 - 1.0) if self.product_factor else 1.0
        return m1, m2

    def disturbance(self, x, k):
        """The additive term ``a cos(ω k) cos(x1)`` (subtracted in row 1, added in row 2).

        Parameters
        ----------
        x : array_like, shape (2,)
            The state ``x(k)``.
        k : int or float
            The time step.

        Returns
        -------
        float
        """
        return self._disturbance(as_state(x, 2, "x"), k)

    def _disturbance(self, x, k):       # on a checked state (the per-step path)
        return self.amplitude * np.cos(self.frequency * k) * np.cos(x[0])

    def __call__(self, x, u, k):
        """One step of the actual plant, ``x(k+1)``.

        Parameters
        ----------
        x : array_like, shape (2,)
            The state ``x(k)``.
        u : float
            The input ``u(k)``.
        k : int
            The time step (the additive terms vary with ``cos(ω k)``).

        Returns
        -------
        ndarray, shape (2,)
        """
        x = as_state(x, 2, "x")
        u = as_scalar(u, "u")
        f1, f2 = _f_hat(x)
        m1, m2 = self._multipliers(x)
        d = self._disturbance(x, k)
        nxt = np.array([f1 * m1 + 0.3 * x[1] - d, f2 * m2 + u + d])
        return nxt + self.noise(k) if self.perturbation else nxt

    def mismatch(self, x, u, k):
        """``plant(x, u, k) − model.step(x, u)``: the true ``Δf`` of Assumption 1
        (here ``Δg = 0``: the plant's channel coefficients equal the model's).

        Parameters
        ----------
        x : array_like, shape (2,)
            The state ``x(k)``.
        u : float
            The input ``u(k)``.
        k : int
            The time step.

        Returns
        -------
        ndarray, shape (2,)
            The difference to the model (15).
        """
        return self(x, u, k) - ge_li_lee_model().step(x, u)


def ge_li_lee_plant(sin_factor=4.0, product_factor=True, amplitude=0.1, frequency=0.05,
                    blend=1.0, product_scale=1.0, perturbation=0.0, seed=0):
    """The "actual plant" of Example 2 (defaults: as printed). See :class:`GeLiLeePlant`.

    Parameters
    ----------
    sin_factor : float
        The factor in front of ``sin(x1(k))`` (printed: 4).
    product_factor : bool
        Multiply ``f̂2`` by ``x1(k) x2(k)`` as printed (a bool; ValueError otherwise).
    amplitude : float
        The amplitude of the ``cos(0.05k) cos(x1)`` terms (printed: 0.1).
    frequency : float
        Their frequency, rad/step (printed: 0.05).
    blend : float
        1: the printed multiplicative mismatch; 0: additive terms only.
    product_scale : float
        The factor in front of ``x1(k) x2(k)`` (printed: 1; used when ``product_factor``).
    perturbation : float
        A per-step perturbation of ``x(k+1)`` of this size (0: the printed plant); see
        :class:`GeLiLeePlant`.
    seed : int
        The perturbation's seed (a non-negative integer).

    Returns
    -------
    GeLiLeePlant
        Callable as ``plant(x, u, k) -> x(k+1)``.
    """
    return GeLiLeePlant(as_real(sin_factor, "sin_factor"), product_factor,
                        as_real(amplitude, "amplitude"), as_real(frequency, "frequency"),
                        as_real(blend, "blend"), as_real(product_scale, "product_scale"),
                        as_real(perturbation, "perturbation"), seed)


def ge_li_lee_reference(k):
    """The reference of Example 2, ``y_d(k) = 0.5 sin(k/120) + 0.5 sin(k/60)``.

    Parameters
    ----------
    k : int, float or array_like
        The time step(s).

    Returns
    -------
    float or ndarray
        ``y_d(k)``, of the shape of ``k``.
    """
    return 0.5 * np.sin(k / 120.0) + 0.5 * np.sin(k / 60.0)


#: The three cases of Fig. 4, Fig. 5a and Fig. 5b: name -> the bounds they add.
CASES = {
    "unconstrained": {},
    "output": {"y_min": -0.1, "y_max": 0.5},
    "input": {"u_min": -0.5, "u_max": 0.5},
}


def ge_li_lee_settings(case="unconstrained", soft_output=False, **overrides):
    """The MPC settings of Example 2: ``Hp = 3``, ``Hu = 2``, ``Q = I``, ``R = 0.1 I``.

    Parameters
    ----------
    case : {"unconstrained", "output", "input"}
        Fig. 4 (no bounds), Fig. 5a (``−0.1 ≤ y ≤ 0.5``), Fig. 5b (``−0.5 ≤ u ≤ 0.5``).
    soft_output : bool
        Soften the output bounds (see :class:`~nmpc_teach.MPCSettings`).
    **overrides
        Any other field of :class:`~nmpc_teach.MPCSettings`.

    Returns
    -------
    MPCSettings
    """
    if case not in CASES:
        raise ValueError(f"case must be one of {tuple(CASES)}, got {case!r}")
    kw = dict(Hp=3, Hu=2, Q=1.0, R=0.1, soft_output=soft_output)
    kw.update(CASES[case])
    kw.update(overrides)
    return MPCSettings(**kw)
