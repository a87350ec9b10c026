"""Notebook 01's dashboard: the predictor (5)-(6) against simulation.

:func:`accuracy_table` measures, for one model and state, the per-step error of both
predictors (``method="paper"`` and ``"linearized"``) against simulation and the
predictor-free :func:`~nmpc_teach.nonaffinity` of the true trajectory; the dashboard
:class:`PredictorDashboard` draws one predicted trajectory and those errors.
"""

from __future__ import annotations

from dataclasses import dataclass

import ipywidgets as widgets
import numpy as np

from ..predictor import METHODS, nonaffinity, predict, prediction_error, simulate_inputs
from ..systems import TEACHING_SYSTEMS, exact_horizon, teaching_system
from . import Dashboard, int_slider, slider

__all__ = ["Accuracy", "accuracy_table", "PredictorDashboard", "example_dU", "state_for", "fixed_layout",
           "scale_study"]

FLOOR = 1e-17          # plotted in place of an exact zero on the log axis
TOL = 1e-9             # what counts as exact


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
        The exact horizon (:func:`~nmpc_teach.systems.exact_horizon`, tolerance 1e-9) of
        each of the three rows.
    """

    paper: np.ndarray
    linearized: np.ndarray
    nonaffinity: np.ndarray
    exact: dict


def accuracy_table(model, x, u_prev, Hp, Hu, scale=1.0, samples=20, seed=0):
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
                    {k: exact_horizon(v, TOL) for k, v in rows.items()})


def scale_study(model, x, u_prev, Hp, Hu, scales=(0.01, 0.1, 1.0), samples=20, seed=0):
    """The error at step ``Hp`` of both predictors, and the non-affinity, for several ΔU scales.

    Beyond the exact horizon the paper's frozen-coefficient Ω is not the derivative of
    the trajectory, so its error shrinks like the scale; the linearized Ω is, so its
    error shrinks like the scale squared (as does the non-affinity).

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
    scales : sequence of float
        The ΔU scales (ΔU drawn from ``[-scale, scale]^Hu``).
    samples, seed : int
        Number of random ΔU per scale and the seed.

    Returns
    -------
    dict of str to ndarray
        ``"scale"``, ``"paper"``, ``"linearized"``, ``"nonaffinity"``, each of length
        ``len(scales)``.
    """
    out = {"scale": np.asarray(scales, dtype=float)}
    rows = [accuracy_table(model, x, u_prev, Hp, Hu, sc, samples, seed) for sc in scales]
    for key in ("paper", "linearized", "nonaffinity"):
        out[key] = np.array([getattr(r, key)[-1] for r in rows])
    return out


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


def fixed_layout(fig, axes, **pars):
    """Replace the figure's constrained layout by fixed subplot parameters.

    The constrained-layout pass roughly doubles the time of each redraw; a dashboard's
    axes do not change, so fixed margins are enough.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The dashboard's figure.
    axes : sequence of matplotlib Axes
        Its axes, placed again on the fixed grid.
    **pars
        ``left``, ``right``, ``bottom``, ``top``, ``wspace``, ``hspace`` as in
        ``Figure.subplots_adjust``.
    """
    fig.set_layout_engine("none")
    fig.subplotpars.update(**pars)
    for ax in axes:
        ax.set_position(ax.get_subplotspec().get_position(fig))


class PredictorDashboard(Dashboard):
    """Prediction ``Y = CΨ + CΩ ΔU`` (6) against simulation, and its error per step.

    Controls: the system, ``Hp``, ``Hu`` (clipped to ``Hp``), the ΔU scale, the first two
    state entries, ``u(k−1)`` and the method. Left: the simulated output for
    :func:`example_dU`, the prediction for the same ΔU and the nominal ``CΨ``. Right, on a
    log axis: :func:`accuracy_table` per step.

    Parameters
    ----------
    system : str
        The initial system, a key of :data:`~nmpc_teach.systems.TEACHING_SYSTEMS`.
    samples : int
        Random ΔU per accuracy measurement.
    """

    def __init__(self, system="form (2), nonlinear in x_{m-1}", samples=20):
        names = list(TEACHING_SYSTEMS)
        if system not in names:
            raise ValueError(f"unknown system {system!r}; known: {names}")
        self.samples = int(samples)
        controls = {
            "system": widgets.Dropdown(options=names, value=system, description="system",
                                       style={"description_width": "initial"}),
            "Hp": int_slider(6, 1, 15, "Hp"),
            "Hu": int_slider(3, 1, 15, "Hu"),
            "scale": slider(1.0, 0.0, 3.0, 0.1, "ΔU scale"),
            "x1": slider(0.5, -2.0, 2.0, 0.1, "x1(k)"),
            "x2": slider(0.5, -2.0, 2.0, 0.1, "x2(k)"),
            "u_prev": slider(0.2, -2.0, 2.0, 0.1, "u(k-1)"),
            "method": widgets.Dropdown(options=list(METHODS), value="paper", description="method"),
        }
        super().__init__(controls, nrows=1, ncols=2, figsize=(10, 3.8))
        # a fixed layout: the constrained-layout pass would double the drawing time
        fixed_layout(self.fig, self.axes, left=0.07, right=0.98, bottom=0.13, top=0.92, wspace=0.22)

    def draw(self, system, Hp, Hu, scale, x1, x2, u_prev, method):
        model = teaching_system(system)
        Hp = int(Hp)
        Hu_used = min(int(Hu), Hp)
        x = state_for(model, x1, x2)
        dU = example_dU(Hu_used, scale)
        pred = predict(model, x, u_prev, Hp, Hu_used, method)
        y_sim = simulate_inputs(model, x, u_prev, dU, Hp) @ model.C
        y0 = model.output(x)
        j = np.arange(Hp + 1)
        ax, ax2 = self.axes
        ax.plot(j, np.r_[y0, y_sim], "k-o", ms=4, label="simulated y")
        ax.plot(j, np.r_[y0, pred.outputs(dU)], "C1--s", ms=4, label=f"predicted CΨ+CΩΔU ({method})")
        ax.plot(j, np.r_[y0, pred.CPsi], ":", color="0.5", label="nominal CΨ (ΔU = 0)")
        ax.set_xlabel("step j  (k+j)")
        ax.set_ylabel("y")
        ax.set_title(f"{model.name}: one ΔU = scale·(1, -1/2, ...)", fontsize=10)
        ax.legend(fontsize=8)

        acc = accuracy_table(model, x, u_prev, Hp, Hu_used, scale, self.samples)
        jj = np.arange(1, Hp + 1)
        styles = {"paper": ("C1", "-s"), "linearized": ("C2", "-^"), "nonaffinity": ("C3", ":o")}
        for key, (col, st) in styles.items():
            vals = getattr(acc, key)
            lw = 2.5 if key == method else 1.2
            ax2.semilogy(jj, np.maximum(vals, FLOOR), st, color=col, lw=lw, ms=4,
                         label=f"{key}: exact to j={acc.exact[key]}")
        ax2.axhline(TOL, color="0.6", lw=0.8)
        ax2.set_ylim(FLOOR / 3, 1e2)
        ax2.set_yticks(10.0 ** np.arange(-15, 1, 3))     # few ticks: drawing stays fast
        ax2.minorticks_off()
        ax2.set_xlabel("step j")
        ax2.set_ylabel("max |error| over random ΔU")
        ax2.set_title("prediction error and non-affinity per step", fontsize=10)
        ax2.legend(fontsize=8, loc="lower right")
        note = "" if Hu_used == int(Hu) else f" (Hu={int(Hu)} clipped to Hp={Hp})"
        err = getattr(acc, method)
        return (f"<b>{model.name}</b>, Hu={Hu_used}{note}: {method} predictor exact up to "
                f"j={acc.exact[method]} (tol 1e-9); largest error at j={Hp}: {err[-1]:.3g}; "
                f"true trajectory affine up to j={acc.exact['nonaffinity']}.")
