"""Notebook 01's experiments: eq. (1) read off the predictor (5)-(6), and where the
prediction stops being exact.

* :func:`eq1_terms` recovers ``F_{i,j}`` and ``G_{i,j,p}`` of eq. (1) from a prediction with
  ``Hu = Hp``; :func:`eq1_linear_table` compares them with ``A^j x`` and ``A^{j-1-p} B`` of a
  linear model.
* :func:`exact_horizon` reads the last exact horizon step off a per-step error;
  :func:`check_exact_horizon` is the exercise check built on it.
* :func:`measure_accuracy` measures both predictors (``method="paper"`` and
  ``"linearized"``) against simulation, and the predictor-free
  :func:`~nmpc_teach.nonaffinity` of the true trajectory, per step;
  :func:`accuracy_table` and :func:`error_per_step_table` tabulate such measurements.
* :func:`scale_study` measures the error at the last step for several ΔU scales (the order
  of the error beyond the exact horizon); :func:`scale_table` tabulates it.
* :func:`example_dU` and :func:`state_for`: the ΔU and the state the dashboard draws;
  :func:`prediction_trace` one prediction against simulation, :func:`plot_prediction` and
  :func:`plot_accuracy` its two panels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._checks import as_int, as_real
from ..predictor import METHODS, nonaffinity, predict, prediction_error, simulate_inputs
from . import plots

__all__ = ["Eq1Terms", "eq1_terms", "eq1_linear_table", "exact_horizon", "check_exact_horizon",
           "EXACT_TOL", "Accuracy", "measure_accuracy", "accuracy_table", "error_per_step_table",
           "ScaleStudy", "scale_study", "scale_table", "example_dU", "state_for", "PredictionTrace",
           "prediction_trace", "plot_prediction", "plot_accuracy", "FLOOR"]

FLOOR = 1e-17
"""Plotted in place of an exact zero on :func:`plot_accuracy`'s log axis."""

EXACT_TOL = 1e-9
"""What counts as exact: a per-step error at most this."""

NOT_APPLICABLE = "—"
"""Shown in a table cell that has no number (e.g. no inexact step within the horizon)."""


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
    answer = as_int(answer, "answer", minimum=0)
    x = np.full(model.m, 0.5) if x is None else np.asarray(x, dtype=float)
    n = nonaffinity(model, x, u_prev, Hp, Hu, scale=scale)
    got = exact_horizon(n)
    if int(answer) != got:
        hint = "too long" if int(answer) > got else "too short"
        raise AssertionError(f"Not quite: your horizon {answer} is {hint}. Follow u(k) through the "
                             "equations step by step: at which step does it first enter a "
                             "nonlinear function?")
    return (f"Correct: x(k+j) is affine in the future inputs for j <= {got} "
            f"(measured up to Hp={Hp}).")


_SUPERSCRIPTS = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")


def eq1_linear_table(model, x, u_prev, Hp):
    """``F_{·,j}`` and ``G_{·,j,p}`` of eq. (1) for a linear model, against ``A^j x`` and
    ``A^{j-1-p} B``.

    Parameters
    ----------
    model : LinearModel
        A linear model (with ``A`` and ``B``).
    x : array_like, shape (m,)
        The state ``x(k)``.
    u_prev : float
        ``u(k−1)``.
    Hp : int
        Prediction horizon (``Hu = Hp``).

    Returns
    -------
    pandas.DataFrame
        One row per term (``F, j = 1`` for ``F_{·,1}`` and ``G, j = 1, p = 0`` for every
        ``G_{·,j,p}``, ``p < j``): its entries read off the predictor, the closed form's
        entries (written ``A²x``, ``A¹B``: no TeX in a shown table) and their largest difference.
    """
    x = np.asarray(x, dtype=float)
    t = eq1_terms(model, x, u_prev, Hp)
    A, B = np.asarray(model.A, dtype=float), np.asarray(model.B, dtype=float).reshape(-1)
    rows = []

    def row(term, got, want, closed):
        entry = {"term": term}
        entry.update({f"eq. (1): x{i + 1}": float(v) for i, v in enumerate(got)})
        entry["closed form"] = closed
        entry.update({f"closed form: x{i + 1}": float(v) for i, v in enumerate(want)})
        entry["max |difference|"] = float(np.max(np.abs(got - want)))
        rows.append(entry)

    def power(n):
        return "A" + str(n).translate(_SUPERSCRIPTS)

    for j in range(1, int(Hp) + 1):
        row(f"F, j = {j}", t.F[j - 1], np.linalg.matrix_power(A, j) @ x, f"{power(j)}x")
        for p in range(j):
            row(f"G, j = {j}, p = {p}", t.G[j - 1, :, p], np.linalg.matrix_power(A, j - 1 - p) @ B,
                f"{power(j - 1 - p)}B")
    return pd.DataFrame(rows).set_index("term")


@dataclass(frozen=True)
class Accuracy:
    """Per-step accuracy of the prediction (5) at one state.

    Attributes
    ----------
    paper, linearized : ndarray (Hp,)
        :func:`~nmpc_teach.prediction_error` of each method.
    nonaffinity : ndarray (Hp,)
        :func:`~nmpc_teach.nonaffinity` of the true trajectory.
    exact : dict
        The exact horizon (:func:`exact_horizon`, tolerance :data:`EXACT_TOL`) of each of
        the three rows.
    """

    paper: np.ndarray
    linearized: np.ndarray
    nonaffinity: np.ndarray
    exact: dict


def measure_accuracy(model, x, u_prev, Hp, Hu, scale=1.0, samples=20, seed=0):
    """Measure both predictors and the non-affinity of the true trajectory, per step.

    Parameters
    ----------
    model : Model
        The prediction model (and the simulated system).
    x : array_like (m,)
        The state ``x(k)``.
    u_prev : float
        ``u(k−1)``.
    Hp, Hu : int
        Horizons, ``1 ≤ Hu ≤ Hp``.
    scale : float
        ΔU is drawn from ``[-scale, scale]^Hu`` (eq. 3-4).
    samples, seed : int
        Number of random ΔU and the seed.

    Returns
    -------
    Accuracy
    """
    kw = dict(scale=scale, samples=samples, seed=seed)
    rows = {meth: prediction_error(model, x, u_prev, Hp, Hu, meth, **kw) for meth in METHODS}
    rows["nonaffinity"] = nonaffinity(model, x, u_prev, Hp, Hu, **kw)
    return Accuracy(rows["paper"], rows["linearized"], rows["nonaffinity"],
                    {k: exact_horizon(v, EXACT_TOL) for k, v in rows.items()})


def accuracy_table(accuracies):
    """The exact horizons of :func:`measure_accuracy` results, one row per system.

    Parameters
    ----------
    accuracies : dict of str to Accuracy
        System name -> its measurement (all with the same ``Hp``).

    Returns
    -------
    pandas.DataFrame
        Per system: the last exact step of each predictor and of the true trajectory's
        affinity, the paper predictor's error at its first inexact step and at ``j = Hp``.
    """
    rows = []
    for name, acc in accuracies.items():
        j, Hp = acc.exact["paper"], acc.paper.size
        rows.append({
            "system": name,
            "paper: exact to j": acc.exact["paper"],
            "linearized: exact to j": acc.exact["linearized"],
            "true trajectory: affine to j": acc.exact["nonaffinity"],
            "paper: max |error| at the first inexact j": (float(acc.paper[j]) if j < Hp
                                                           else NOT_APPLICABLE),
            f"paper: max |error| at j={Hp}": float(acc.paper[-1]),
        })
    return pd.DataFrame(rows).set_index("system")


def error_per_step_table(accuracies, row="paper", steps=None):
    """One per-step row of :func:`measure_accuracy` results, one table row per system.

    Parameters
    ----------
    accuracies : dict of str to Accuracy
        System name -> its measurement.
    row : {"paper", "linearized", "nonaffinity"}
        Which per-step row: a predictor's error or the non-affinity.
    steps : int, optional
        Show steps ``1 ... steps`` only (default: the whole horizon).

    Returns
    -------
    pandas.DataFrame
        Per system, the largest error (or non-affinity) over the random ΔU at each step j.
    """
    if row not in ("paper", "linearized", "nonaffinity"):
        raise ValueError(f"row must be 'paper', 'linearized' or 'nonaffinity', got {row!r}")
    what = "non-affinity" if row == "nonaffinity" else f"{row}: max |error|"
    table = {}
    for name, acc in accuracies.items():
        vals = getattr(acc, row)
        n = vals.size if steps is None else min(as_int(steps, "steps", minimum=1), vals.size)
        table[name] = {f"{what} at j={j + 1}": float(vals[j]) for j in range(n)}
    return pd.DataFrame.from_dict(table, orient="index").rename_axis("system")


@dataclass(frozen=True)
class ScaleStudy:
    """The error at the last step ``Hp`` for several ΔU scales (:func:`scale_study`).

    Attributes
    ----------
    scale : ndarray (n,)
        The ΔU scales.
    paper, linearized : ndarray (n,)
        Each predictor's largest error at ``j = Hp``, per scale.
    nonaffinity : ndarray (n,)
        The non-affinity at ``j = Hp``, per scale.
    Hp : int
        The step measured.
    """

    scale: np.ndarray
    paper: np.ndarray
    linearized: np.ndarray
    nonaffinity: np.ndarray
    Hp: int

    def ratio(self, row, i, j):
        """``row[i] / row[j]``: how the error changes from scale ``j`` to scale ``i``.

        Parameters
        ----------
        row : {"paper", "linearized", "nonaffinity"}
            The measured row.
        i, j : int
            Indices into :attr:`scale`.

        Returns
        -------
        float
        """
        vals = getattr(self, row)
        return float(vals[i] / vals[j])


def scale_study(model, x, u_prev, Hp, Hu, scales=(0.01, 0.1, 1.0), samples=20, seed=0):
    """The error at step ``Hp`` of both predictors, and the non-affinity, for several ΔU scales.

    Beyond the exact horizon the paper's frozen-coefficient Ω is not the derivative of
    the trajectory, so its error shrinks like the scale; the linearized Ω is, so its
    error shrinks like the scale squared (as does the non-affinity).

    Parameters
    ----------
    model, x, u_prev, Hp, Hu : Model, array_like (m,), float, int, int
        The system, the state ``x(k)``, ``u(k−1)`` and the horizons, as in
        :func:`measure_accuracy`.
    scales : sequence of float
        The ΔU scales (ΔU drawn from ``[-scale, scale]^Hu``).
    samples, seed : int
        Number of random ΔU per scale and the seed.

    Returns
    -------
    ScaleStudy
    """
    rows = [measure_accuracy(model, x, u_prev, Hp, Hu, sc, samples, seed) for sc in scales]
    last = {key: np.array([getattr(r, key)[-1] for r in rows])
            for key in ("paper", "linearized", "nonaffinity")}
    return ScaleStudy(np.asarray(scales, dtype=float), last["paper"], last["linearized"],
                      last["nonaffinity"], int(Hp))


def scale_table(studies):
    """:func:`scale_study` results, one row per system and ΔU scale.

    Parameters
    ----------
    studies : dict of str to ScaleStudy
        System name -> its study.

    Returns
    -------
    pandas.DataFrame
        Per system and scale: each predictor's error and the non-affinity at ``j = Hp``,
        and how much each predictor's error grew from the previous (smaller) scale.
    """
    rows = []
    for name, st in studies.items():
        for i, sc in enumerate(st.scale):
            row = {"system": name, "ΔU scale": float(sc)}
            for key in ("paper", "linearized"):
                row[f"{key}: max |error| at j={st.Hp}"] = float(getattr(st, key)[i])
            row[f"non-affinity at j={st.Hp}"] = float(st.nonaffinity[i])
            for key in ("paper", "linearized"):
                row[f"{key}: error ÷ error at the previous scale"] = (
                    st.ratio(key, i, i - 1) if i > 0 else NOT_APPLICABLE)
            rows.append(row)
    return pd.DataFrame(rows).set_index(["system", "ΔU scale"])


def example_dU(Hu, scale):
    """The ΔU drawn in the dashboard: ``scale · (1, −½, ¼, …)`` — a move and its unwinding.

    Parameters
    ----------
    Hu : int
        The number of moves.
    scale : float
        The first move.

    Returns
    -------
    ndarray (Hu,)
    """
    return float(scale) * (-0.5) ** np.arange(int(Hu))


def state_for(model, x1, x2):
    """A state of ``model.m`` entries whose first two are ``x1, x2`` (the rest 0).

    Parameters
    ----------
    model : Model
        Supplies the number of states ``m``.
    x1, x2 : float
        The first two entries (``x2`` is dropped when ``m = 1``).

    Returns
    -------
    ndarray (m,)
    """
    x = np.zeros(model.m)
    x[0] = x1
    if model.m > 1:
        x[1] = x2
    return x


@dataclass(frozen=True)
class PredictionTrace:
    """One prediction (6) against simulation, for one ΔU (:func:`prediction_trace`).

    Attributes
    ----------
    y0 : float
        The output ``y(k)`` now.
    simulated, predicted, nominal : ndarray (Hp,)
        ``y(k+1) … y(k+Hp)``: simulated with the model's own step, predicted
        ``CΨ + CΩ ΔU``, and the nominal ``CΨ`` (ΔU = 0).
    model_name, method : str
        The system and the predictor's method.
    """

    y0: float
    simulated: np.ndarray
    predicted: np.ndarray
    nominal: np.ndarray
    model_name: str
    method: str


def prediction_trace(model, x, u_prev, Hp, Hu, scale=1.0, method="paper"):
    """The prediction of eq. (6) for :func:`example_dU` against the simulated outputs.

    Parameters
    ----------
    model : Model
        A model with one output.
    x : array_like (m,)
        The state ``x(k)``.
    u_prev : float
        ``u(k−1)``.
    Hp, Hu : int
        The horizons.
    scale : float
        The first move of :func:`example_dU`.
    method : {"paper", "linearized"}
        The predictor.

    Returns
    -------
    PredictionTrace
    """
    dU = example_dU(Hu, scale)
    pred = predict(model, x, u_prev, Hp, Hu, method)
    return PredictionTrace(model.output(x), simulate_inputs(model, x, u_prev, dU, Hp) @ model.C,
                           pred.outputs(dU), pred.CPsi, model.name, method)


def plot_prediction(ax, trace: PredictionTrace):
    """Simulated, predicted and nominal outputs over the horizon (notebook 01's left panel).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    trace : PredictionTrace
        From :func:`prediction_trace`.
    """
    j = np.arange(trace.simulated.size + 1)
    ax.plot(j, np.r_[trace.y0, trace.simulated], "k-o", ms=4, label="simulated $y$")
    ax.plot(j, np.r_[trace.y0, trace.predicted], "C1--s", ms=4,
            label=rf"predicted $C\Psi + C\Omega\,\Delta U$ ({trace.method})")
    ax.plot(j, np.r_[trace.y0, trace.nominal], ":", color="0.5",
            label=r"nominal $C\Psi$ ($\Delta U = 0$)")
    ax.set_xlabel("horizon step $j$ (time $k+j$)")
    ax.set_ylabel("output $y(k+j)$")
    ax.set_title(f"{trace.model_name}: one ΔU = scale·(1, −1/2, ...)")
    plots.integer_ticks(ax, "x")


def plot_accuracy(ax, acc: Accuracy, method="paper"):
    """Both predictors' error and the non-affinity per step, on a log axis (the right panel).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    acc : Accuracy
        From :func:`measure_accuracy`.
    method : {"paper", "linearized"}
        The predictor drawn with a thicker line.
    """
    jj = np.arange(1, acc.paper.size + 1)
    styles = {"paper": ("C1", "-s"), "linearized": ("C2", "-^"), "nonaffinity": ("C3", ":o")}
    for key, (col, st) in styles.items():
        ax.semilogy(jj, np.maximum(getattr(acc, key), FLOOR), st, color=col,
                    lw=2.5 if key == method else 1.2, ms=4,
                    label=f"{key}: exact to j={acc.exact[key]}")
    ax.axhline(EXACT_TOL, color="0.6", lw=0.8, label=f"tolerance {EXACT_TOL:.0e} (exact below)")
    ax.set_ylim(FLOOR / 3, 1e2)
    ax.set_yticks(10.0 ** np.arange(-15, 1, 3))     # few ticks: drawing stays fast
    ax.minorticks_off()
    ax.set_xlabel("horizon step $j$")
    ax.set_ylabel(r"max $|$error$|$ over random $\Delta U$")
    ax.set_title("prediction error and non-affinity per step")
    plots.integer_ticks(ax, "x")
