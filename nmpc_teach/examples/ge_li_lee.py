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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_int, as_real, as_scalar, as_state
from ..models import StrictFeedbackModel

__all__ = ["ge_li_lee_model", "ge_li_lee_plant", "GeLiLeePlant", "ge_li_lee_reference",
           "ge_li_lee_settings", "GE_LI_LEE_X0", "CASES", "innovation_ratio", "run_example2",
           "run_metrics", "compare_correction", "mismatch_study", "STUDY_PLANTS",
           "horizon_study", "x1_escape_drive", "plot_case", "format_table", "Claim", "paper_claims",
           "format_claims", "reproduce_fig4_fig5"]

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
    ``M2 = 1 + blend (x1 x2 − 1)`` if ``product_factor`` else ``1``.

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
    """

    sin_factor: float = 4.0
    product_factor: bool = True
    amplitude: float = 0.1
    frequency: float = 0.05
    blend: float = 1.0

    def __post_init__(self):
        for name in ("sin_factor", "amplitude", "frequency", "blend"):
            as_real(getattr(self, name), name)
        if not isinstance(self.product_factor, (bool, np.bool_)):
            raise ValueError(f"product_factor must be a bool, got {self.product_factor!r}")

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
        x1, x2 = as_state(x, 2, "x")
        m1 = 1.0 + self.blend * (self.sin_factor * np.sin(x1) - 1.0)
        m2 = 1.0 + self.blend * (x1 * x2 - 1.0) if self.product_factor else 1.0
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
        x1 = as_state(x, 2, "x")[0]
        return self.amplitude * np.cos(self.frequency * k) * np.cos(x1)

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
        m1, m2 = self.multipliers(x)
        d = self.disturbance(x, k)
        return np.array([f1 * m1 + 0.3 * x[1] - d, f2 * m2 + u + d])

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
                    blend=1.0):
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

    Returns
    -------
    GeLiLeePlant
        Callable as ``plant(x, u, k) -> x(k+1)``.
    """
    return GeLiLeePlant(as_real(sin_factor, "sin_factor"), product_factor, as_real(amplitude, "amplitude"),
                        as_real(frequency, "frequency"), as_real(blend, "blend"))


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
    from ..settings import MPCSettings

    if case not in CASES:
        raise ValueError(f"case must be one of {tuple(CASES)}, got {case!r}")
    kw = dict(Hp=3, Hu=2, Q=1.0, R=0.1, soft_output=soft_output)
    kw.update(CASES[case])
    kw.update(overrides)
    return MPCSettings(**kw)


# -- closed-loop runs of Example 2 ----------------------------------------------------------

def innovation_ratio(residuals, row=-1):
    """How well the one-step-old residual predicts the next one.

    ``ρ = rms(a(k) − a(k−1)) / rms(a(k))`` for the residual ``a`` of one row (default: the
    output row ``x_2``). A correction from one-step-old information leaves the error
    ``a(k) − a(k−1)`` in the next prediction instead of ``a(k)``: it helps when
    ``ρ < 1`` (the mismatch changes slowly along the trajectory), does nothing useful at
    ``ρ ≈ 1`` and hurts when ``ρ > 1`` (``ρ ≈ √2`` for an uncorrelated mismatch, ``ρ → 2``
    for one that flips sign every step).

    Parameters
    ----------
    residuals : array_like, shape (n, m)
        Residuals ``x(k) − model.step(x(k−1), u(k−1))`` (NaN rows are dropped).
    row : int
        The state row (default ``-1``: ``x_2``, the output).

    Returns
    -------
    float
    """
    a = np.asarray(residuals, dtype=float)
    if a.ndim != 2:
        raise ValueError(f"residuals must be an (n, m) array, got shape {a.shape}")
    row = as_int(row, "row", minimum=-a.shape[1], maximum=a.shape[1] - 1)
    a = a[:, row]
    a = a[np.isfinite(a)]
    if a.size < 3:
        raise ValueError(f"need at least 3 finite residuals, got {a.size}")
    den = np.sqrt(np.mean(a[1:] ** 2))
    return float(np.sqrt(np.mean(np.diff(a) ** 2)) / den) if den > 0 else 0.0


def run_example2(plant=None, case="unconstrained", correct=True, steps=1500, start=500, Hh=1,
                 bias_only=False, soft_output=False, x0=GE_LI_LEE_X0, progress=False, **correction_kw):
    """One closed-loop run of Example 2 (measured states).

    Parameters
    ----------
    plant : callable, optional
        The actual plant (default: the printed one, :func:`ge_li_lee_plant`).
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a, Fig. 5b (see :func:`ge_li_lee_settings`).
    correct : bool
        Use Section IV's correction from step ``start`` on. Without it a correction
        object is still attached with ``start`` beyond the run, so that the model
        residuals are recorded while the nominal model (15) is used throughout.
    steps : int
        Length of the run.
    start : int
        The step from which the correction is used (Example 2: 500).
    Hh : int
        The past-information horizon of Section IV (see
        :class:`~nmpc_teach.PastInformationCorrection`).
    bias_only : bool
        Fit ``Δf`` only (``Δg = 0``).
    soft_output : bool
        Soft output bounds (case "output"); default hard, as in the paper, with the
        per-step status recorded.
    x0 : array_like
        Initial state.
    progress : bool
        Show a progress bar (see :func:`~nmpc_teach.simulate`).
    **correction_kw
        Further arguments of :class:`~nmpc_teach.PastInformationCorrection`.

    Returns
    -------
    (SimulationResult, PastInformationCorrection)
    """
    from ..controller import NMPC
    from ..correction import PastInformationCorrection
    from ..simulation import simulate

    steps = as_int(steps, "steps", minimum=1)
    if correct and not 0 <= as_int(start, "start") < steps:
        raise ValueError(f"start must satisfy 0 ≤ start < steps={steps} (else the correction "
                         f"never acts), got start={start!r}")
    model = ge_li_lee_model()
    plant = ge_li_lee_plant() if plant is None else plant
    if not callable(plant):
        raise ValueError(f"plant must be a callable plant(x, u, k), got {plant!r}")
    mpc = NMPC(model, ge_li_lee_settings(case, soft_output=soft_output))
    corr = PastInformationCorrection(model, Hh=Hh, start=start if correct else steps + 1,
                                     bias_only=bias_only, **correction_kw)
    res = simulate(plant, mpc, ge_li_lee_reference, steps, x0, correction=corr, progress=progress)
    return res, corr


def run_metrics(res, corr, start=500):
    """The numbers of the table of notebook 06 for one run (the same keys for every case).

    Parameters
    ----------
    res : SimulationResult
        The run.
    corr : PastInformationCorrection
        The correction object of the run (its residuals and guard count).
    start : int
        The switch-on step that splits "before" from "after". The correction first acts
        on ``u(start)``, so the first output it can change is ``y(start + 1)``: "after"
        is ``k > start``, "before" is ``k ≤ start``.

    Returns
    -------
    dict
        ``rms_before``, ``rms_after``, ``max_before``, ``max_after`` (tracking error over
        ``k ≤ start`` and ``k > start``), ``y_violation_before/after`` (largest violation
        of ``−0.1 ≤ y ≤ 0.5``, reported for every case), ``u_min``, ``u_max``,
        ``steps_not_ok`` (QP not solved: input held), ``guarded`` (guard firings),
        ``x1_max_abs`` (the internal state), ``rho`` (:func:`innovation_ratio` of the
        output row over the run), ``burst_fraction_after`` (share of steps ``k > start``
        with ``|x1| > 1``: the internal state has left its small basin and wanders over
        the plant's ``±5.6 sin x1`` range), ``rms_after_calm`` (RMS error over the steps
        ``k > start`` with ``|x1| ≤ 1``; NaN if none), ``y_violation_steps_after``
        (steps ``k > start`` violating ``−0.1 ≤ y ≤ 0.5`` by more than 0.01).
    """
    n = res.y.size
    s = min(max(int(start) + 1, 1), n - 1)       # the first output the correction can change
    bounds = CASES["output"]
    calm = np.abs(res.x[s:n, 0]) <= 1.0
    err = res.error[s:n]
    viol = np.maximum(bounds["y_min"] - res.y[s:n], res.y[s:n] - bounds["y_max"])
    return {
        "rms_before": res.rms_error(0, s), "rms_after": res.rms_error(s, n),
        "max_before": res.max_error(0, s), "max_after": res.max_error(s, n),
        "y_violation_before": res.violation(bounds["y_min"], bounds["y_max"], "y", 0, s),
        "y_violation_after": res.violation(bounds["y_min"], bounds["y_max"], "y", s, n),
        "u_min": float(res.u.min()), "u_max": float(res.u.max()),
        "steps_not_ok": int(np.sum(~res.ok)), "guarded": corr.guard_count,
        "x1_max_abs": float(np.max(np.abs(res.x[:, 0]))),
        "rho": innovation_ratio(corr.residuals),
        "burst_fraction_after": float(np.mean(~calm)),
        "rms_after_calm": float(np.sqrt(np.mean(err[calm] ** 2))) if calm.any() else float("nan"),
        "y_violation_steps_after": int(np.sum(viol > 0.01)),
    }


def compare_correction(plant=None, case="unconstrained", steps=1500, start=500, Hh=1,
                       bias_only=False, soft_output=False, **correction_kw):
    """Run a case with and without the correction; return both metrics and runs.

    Parameters
    ----------
    plant : callable, optional
        The actual plant (default: the printed one).
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a, Fig. 5b.
    steps, start, Hh : int
        Run length, switch-on step and past horizon, as in :func:`run_example2`.
    bias_only, soft_output : bool
        As in :func:`run_example2`.
    **correction_kw
        Further arguments of :class:`~nmpc_teach.PastInformationCorrection`.

    Returns
    -------
    dict
        ``{"without": metrics, "with": metrics, "runs": {"without": (res, corr),
        "with": (res, corr)}}`` with the metrics of :func:`run_metrics`.
    """
    out = {"runs": {}}
    for label, correct in (("without", False), ("with", True)):
        res, corr = run_example2(plant, case, correct, steps, start, Hh, bias_only, soft_output,
                                 **correction_kw)
        out[label] = run_metrics(res, corr, start)
        out["runs"][label] = (res, corr)
    return out


#: The plants of the mismatch study: label -> keyword arguments of ge_li_lee_plant.
STUDY_PLANTS = {
    "printed": {},
    "blend 0.5": {"blend": 0.5},
    "blend 0.2": {"blend": 0.2},
    "sin factor 1, no x1x2": {"sin_factor": 1.0, "product_factor": False},
    "additive, ω=0.05 (printed)": {"blend": 0.0},
    "additive, ω=0 (constant)": {"blend": 0.0, "frequency": 0.0},
    "additive, ω=0.005 (slow)": {"blend": 0.0, "frequency": 0.005},
    "additive, ω=0.5 (fast)": {"blend": 0.0, "frequency": 0.5},
    "additive, ω=π (flips sign)": {"blend": 0.0, "frequency": float(np.pi)},
}


def mismatch_study(plants=None, cases=("unconstrained", "output"), steps=1500, start=500, Hh=1,
                   bias_only=False):
    """When does the correction help? Post-``start`` metrics with and without it.

    Parameters
    ----------
    plants : dict, optional
        label -> keyword arguments of :func:`ge_li_lee_plant` (default
        :data:`STUDY_PLANTS`).
    cases : sequence of str
        The cases run for each plant (keys of :data:`CASES`).
    steps, start, Hh : int
        Run length, switch-on step and past horizon, as in :func:`run_example2`.
    bias_only : bool
        As in :func:`run_example2`.

    Returns
    -------
    list of dict
        One row per plant and case: ``plant``, ``case``, ``rho`` (of the uncorrected
        run), ``rms_without``, ``rms_with``, ``rms_ratio`` (with/without, after
        ``start``), ``viol_without``, ``viol_with`` (largest violation of −0.1 ≤ y ≤ 0.5
        after ``start``), ``x1_without``, ``x1_with`` (largest |x1|).

    Raises
    ------
    ValueError
        Before any run: if ``plants`` is not a non-empty dict of keyword dicts that
        :func:`ge_li_lee_plant` accepts, or ``cases`` is empty or names an unknown case.
    """
    plants = STUDY_PLANTS if plants is None else plants
    if not isinstance(plants, dict) or not plants:
        raise ValueError(f"plants must be a non-empty dict label -> ge_li_lee_plant keywords, got {plants!r}")
    for label, kw in plants.items():
        if not isinstance(kw, dict):
            raise ValueError(f"plants[{label!r}] must be a dict of ge_li_lee_plant keywords, got {kw!r}")
        try:
            ge_li_lee_plant(**kw)
        except TypeError as exc:
            raise ValueError(f"plants[{label!r}] = {kw!r}: {exc}") from None
    cases = _check_cases(cases)
    rows = []
    for label, kw in plants.items():
        for case in cases:
            c = compare_correction(ge_li_lee_plant(**kw), case, steps, start, Hh, bias_only)
            wo, wi = c["without"], c["with"]
            rows.append({
                "plant": label, "case": case, "rho": wo["rho"],
                "rms_without": wo["rms_after"], "rms_with": wi["rms_after"],
                "rms_ratio": wi["rms_after"] / wo["rms_after"] if wo["rms_after"] > 0 else np.nan,
                "viol_without": wo["y_violation_after"], "viol_with": wi["y_violation_after"],
                "x1_without": wo["x1_max_abs"], "x1_with": wi["x1_max_abs"],
            })
    return rows


def _check_cases(cases):
    """``cases`` as a non-empty list of keys of :data:`CASES`."""
    if isinstance(cases, str):
        cases = [cases]
    try:
        cases = list(cases)
    except TypeError:
        raise ValueError(f"cases must be a non-empty sequence of {tuple(CASES)}, got {cases!r}") from None
    if not cases:
        raise ValueError(f"cases must be a non-empty sequence of {tuple(CASES)}, got {cases!r}")
    for case in cases:
        if case not in CASES:
            raise ValueError(f"case must be one of {tuple(CASES)}, got {case!r}")
    return cases


def horizon_study(plant=None, case="unconstrained", Hhs=(1, 2, 5, 20), steps=1500, start=500):
    """Hh = 1 against larger Hh, each with and without the bias-only variant.

    Parameters
    ----------
    plant : callable, optional
        The actual plant (default: the printed one).
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a, Fig. 5b.
    Hhs : sequence of int
        The past-information horizons ``H_h`` of Section IV to compare.
    steps, start : int
        Run length and switch-on step, as in :func:`run_example2`.

    Returns
    -------
    list of dict
        One row per ``(Hh, bias_only)``: the metrics of :func:`run_metrics` plus
        ``Hh`` and ``bias_only``.

    Raises
    ------
    ValueError
        Before any run: if ``Hhs`` is empty or holds anything but integers ≥ 1, or
        ``case`` is unknown.
    """
    _check_cases([case])
    try:
        Hhs = list(Hhs)
    except TypeError:
        raise ValueError(f"Hhs must be a non-empty sequence of integers ≥ 1, got {Hhs!r}") from None
    if not Hhs:
        raise ValueError(f"Hhs must be a non-empty sequence of integers ≥ 1, got {Hhs!r}")
    Hhs = [as_int(Hh, "Hhs entry", minimum=1) for Hh in Hhs]
    rows = []
    for Hh in Hhs:
        for bias_only in (False, True):
            res, corr = run_example2(plant, case, True, steps, start, Hh, bias_only)
            rows.append({"Hh": int(Hh), "bias_only": bias_only, **run_metrics(res, corr, start)})
    return rows


def x1_escape_drive(sin_factor=4.0, blend=1.0, x_max=3.0, n=30001):
    """The largest constant drive ``c`` for which the plant's internal state keeps its
    small fixed point.

    Row 1 of the plant is ``x1+ = f̂1(x1) M1(x1) + c`` with the drive
    ``c = 0.3 x2 − a cos(ωk) cos(x1)`` from the output. A fixed point near 0 solves
    ``x1 − f̂1 M1 = c``; the left side rises to a first local maximum and then falls, so
    above that maximum the fixed point has disappeared (a fold) and ``x1`` leaves for
    the large oscillations of ``f̂1 · sin_factor · sin x1`` (up to ±5.6 as printed).

    Parameters
    ----------
    sin_factor, blend : float
        As in :class:`GeLiLeePlant`.
    x_max : float
        The search range ``0 ≤ x1 ≤ x_max``.
    n : int
        Grid points.

    Returns
    -------
    float
        The critical drive; ``inf`` when ``x1 − f̂1 M1`` rises over the whole range.
    """
    x_max = as_real(x_max, "x_max", positive=True)
    n = as_int(n, "n", minimum=2)
    sin_factor, blend = as_real(sin_factor, "sin_factor"), as_real(blend, "blend")
    x = np.linspace(0.0, x_max, n)
    m1 = 1.0 + blend * (sin_factor * np.sin(x) - 1.0)
    g = x - 1.4 * x ** 2 / (1.0 + x ** 2) * m1
    falling = np.flatnonzero(np.diff(g) < 0)
    return float(g[falling[0]]) if falling.size else float("inf")


# -- figures --------------------------------------------------------------------------------

def plot_case(axes, runs, case, start=500):
    """Draw one case with and without correction into two axes.

    Parameters
    ----------
    axes : sequence of two matplotlib Axes
        Top: output and reference (and the output bounds); bottom: the tracking error
        (case "unconstrained", as Fig. 4b) or the input (as Fig. 5b).
    runs : dict
        ``{"without": SimulationResult, "with": SimulationResult}``.
    case : str
        A key of :data:`CASES`: its bounds are drawn as dashed lines.
    start : int
        The step at which the correction is switched on (a vertical line).
    """
    top, bottom = axes
    wo, wi = runs["without"], runs["with"]
    k = np.arange(wo.y.size)
    top.plot(k, wo.r, "k:", lw=1.2, label="$y_d$")
    top.plot(k, wo.y, color="tab:red", lw=0.9, alpha=0.8, label="y, no correction")
    top.plot(k, wi.y, color="tab:blue", lw=0.9, label="y, corrected")
    if case == "unconstrained":
        bottom.plot(k, wo.error, color="tab:red", lw=0.9, alpha=0.8, label="no correction")
        bottom.plot(k, wi.error, color="tab:blue", lw=0.9, label="corrected")
        bottom.set_ylabel("$y - y_d$")
    else:
        bottom.plot(k, wo.u, color="tab:red", lw=0.9, alpha=0.8, label="no correction")
        bottom.plot(k, wi.u, color="tab:blue", lw=0.9, label="corrected")
        bottom.set_ylabel("u")
    bounds = CASES.get(case, {})
    for ax, sig in ((top, "y"), (bottom, "u")):
        for key in (f"{sig}_min", f"{sig}_max"):
            if key in bounds:
                ax.axhline(bounds[key], color="gray", ls="--", lw=0.8)
    for ax in axes:
        ax.axvline(start, color="green", ls="-.", lw=0.8)
        ax.grid(alpha=0.3)
    top.set_ylabel("y")
    bottom.set_xlabel("k")
    top.legend(loc="upper right", fontsize=7, ncol=3)
    bottom.legend(loc="upper right", fontsize=7, ncol=2)


FIGURE_NAMES = {"unconstrained": "fig4", "output": "fig5a", "input": "fig5b"}
TITLES = {"unconstrained": "Fig. 4: unconstrained",
          "output": "Fig. 5a: output constraint -0.1 <= y <= 0.5",
          "input": "Fig. 5b: input constraint -0.5 <= u <= 0.5"}


def format_table(metrics):
    """The metrics of :func:`reproduce_fig4_fig5` as a plain-text table.

    Parameters
    ----------
    metrics : dict
        ``{case: {"without": metrics, "with": metrics}}`` with the metrics of
        :func:`run_metrics`.

    Returns
    -------
    str
        One line per case and run.
    """
    cols = ["rms_before", "rms_after", "max_before", "max_after", "y_violation_before",
            "y_violation_after", "u_min", "u_max", "steps_not_ok", "guarded", "x1_max_abs"]
    head = f"{'case':14s}{'run':9s}" + "".join(f"{c:>19s}" for c in cols)
    lines = [head]
    for case, pair in metrics.items():
        for label in ("without", "with"):
            m = pair[label]
            vals = "".join(f"{m[c]:>19d}" if isinstance(m[c], (int, np.integer)) else f"{m[c]:>19.4f}"
                           for c in cols)
            lines.append(f"{case:14s}{label:9s}{vals}")
    return "\n".join(lines)


@dataclass(frozen=True)
class Claim:
    """One claim of the paper about Example 2, checked against measured metrics.

    Attributes
    ----------
    figure : str
        Where the paper makes it ("Fig. 4", "Fig. 5a", "Fig. 5b").
    words : str
        What the paper says, quoted.
    measure : str
        What is compared, and how (what "holds" means here).
    without, with_ : float
        The measured value without and with the correction.
    holds : bool
        The verdict on the measured values.
    ours : bool
        True when the measure is our own reading rather than the paper's sentence.
    """

    figure: str
    words: str
    measure: str
    without: float
    with_: float
    holds: bool
    ours: bool = False


def paper_claims(metrics, u_bound=0.5):
    """The paper's claims about Fig. 4, 5a and 5b, each checked on measured metrics.

    * Fig. 4, "tracking error is reduced significantly": the RMS tracking error after
      the switch-on is lower with the correction.
    * Fig. 5a, the correction "reduces the violation of the output constraint": the
      largest violation of ``−0.1 ≤ y ≤ 0.5`` after the switch-on is lower with it.
    * Fig. 5b, "model uncertainty does not affect the control input signal": a plot
      cannot show that sentence; what can be measured is that the input stays within
      ``±u_bound`` in both runs (the two values are the largest ``|u|``).
    * Fig. 5b, our own measure: the RMS tracking error after the switch-on is lower
      with the correction.

    Parameters
    ----------
    metrics : dict
        ``{"unconstrained" | "output" | "input": {"without": m, "with": m}}`` with the
        metrics ``m`` of :func:`run_metrics` (as :func:`reproduce_fig4_fig5` returns).
    u_bound : float
        The input bound of the Fig. 5b case (paper: 0.5).

    Returns
    -------
    list of Claim
    """
    missing = [c for c in CASES if c not in metrics]
    if missing:
        raise ValueError(f"metrics must hold the cases {list(CASES)}, missing {missing}")

    def pair(case, key):
        return float(metrics[case]["without"][key]), float(metrics[case]["with"][key])

    out = []
    w, c = pair("unconstrained", "rms_after")
    out.append(Claim("Fig. 4", "tracking error is reduced significantly",
                     "RMS error after the switch-on", w, c, c < w))
    w, c = pair("output", "y_violation_after")
    out.append(Claim("Fig. 5a", "reduces the violation of the output constraint",
                     "largest violation of -0.1 <= y <= 0.5 after the switch-on",
                     w, c, c < w))
    amp = [max(abs(float(metrics["input"][run]["u_min"])), abs(float(metrics["input"][run]["u_max"])))
           for run in ("without", "with")]
    tol = 1e-9 * max(1.0, u_bound)
    out.append(Claim("Fig. 5b", "model uncertainty does not affect the control input signal",
                     f"largest |u| (holds: within {u_bound:g} in both runs)", amp[0], amp[1],
                     max(amp) <= u_bound + tol))
    w, c = pair("input", "rms_after")
    out.append(Claim("Fig. 5b", "(our measure, not a claim of the paper)",
                     "RMS error after the switch-on", w, c, c < w, ours=True))
    return out


def format_claims(claims):
    """:func:`paper_claims` as plain text: per claim the paper's words, then the measure,
    the values without → with correction and the verdict ("holds" means lower with the
    correction, or for the input bound: respected in both runs).

    Parameters
    ----------
    claims : list of Claim

    Returns
    -------
    str
    """
    width = max(len(c.measure) for c in claims)
    lines = []
    for c in claims:
        verdict = (("lower" if c.holds else "NOT lower") + " with correction") if c.ours else \
            ("holds" if c.holds else "does NOT hold")
        lines.append(f"{c.figure:8s}{c.words if c.ours else repr(c.words)}")
        lines.append(f"{'':8s}{c.measure:<{width}s}  {c.without:7.3f} -> {c.with_:7.3f}   {verdict}")
    return "\n".join(lines)


def reproduce_fig4_fig5(out_dir=None, fast=False, plant=None, Hh=1, bias_only=False,
                        soft_output=False, steps=None, start=None, verbose=False):
    """Reproduce Fig. 4, Fig. 5a and Fig. 5b of Example 2, headless.

    Runs the three cases (unconstrained; ``−0.1 ≤ y ≤ 0.5``; ``−0.5 ≤ u ≤ 0.5``), each
    with and without the correction of Section IV (``H_h = 1`` from ``k = 500``), with
    ``H_p = 3``, ``H_u = 2``, ``Q = I``, ``R = 0.1 I``, ``x(0) = (0.1, 0.1)``, measured
    states and the printed plant.

    Parameters
    ----------
    out_dir : str or path, optional
        Where to write ``fig4.png``, ``fig5a.png``, ``fig5b.png``; None writes nothing.
    fast : bool
        Short runs (300 steps, correction from 100) with the same code paths.
    plant : callable, optional
        Another actual plant (default: as printed).
    Hh : int
        The past-information horizon of Section IV (paper: 1).
    bias_only : bool
        Fit ``Δf`` only (``Δg = 0``).
    soft_output : bool
        Soft output bounds in the Fig. 5a case. Default: hard, as printed; steps whose
        QP is infeasible hold the input and are counted in ``steps_not_ok``.
    steps, start : int, optional
        Override the run length (1500, fast 300) and switch-on step (500, fast 100).
    verbose : bool
        Print the table (:func:`format_table`).

    Returns
    -------
    dict
        ``{"metrics": {case: {"without": {...}, "with": {...}}}, "paths": [str, ...],
        "steps": int, "start": int}`` with the metrics of :func:`run_metrics` (plain
        floats and ints).
    """
    steps = (300 if fast else 1500) if steps is None else int(steps)
    start = (100 if fast else 500) if start is None else int(start)
    if not 0 < start < steps:
        raise ValueError(f"start must satisfy 0 < start < steps={steps}, got {start}")
    metrics, paths = {}, []
    runs = {}
    for case in CASES:
        c = compare_correction(plant, case, steps, start, Hh, bias_only, soft_output)
        metrics[case] = {"without": c["without"], "with": c["with"]}
        runs[case] = {lab: c["runs"][lab][0] for lab in ("without", "with")}
    if out_dir is not None:
        import os

        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        os.makedirs(out_dir, exist_ok=True)
        for case in CASES:
            fig = Figure(figsize=(8, 5), layout="constrained")
            FigureCanvasAgg(fig)
            axes = fig.subplots(2, 1, sharex=True)
            plot_case(axes, runs[case], case, start)
            fig.suptitle(f"Example 2, {TITLES[case]} (correction Hh={Hh} from k={start})")
            path = os.path.join(str(out_dir), FIGURE_NAMES[case] + ".png")
            fig.savefig(path, dpi=110)
            paths.append(path)
    if verbose:
        print(format_table(metrics))
    return {"metrics": metrics, "paths": paths, "steps": steps, "start": start}
