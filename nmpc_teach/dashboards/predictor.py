"""Notebook 01's dashboard: the predictor (5)-(6) against simulation.

:class:`PredictorDashboard` draws one predicted trajectory and the per-step errors that
:func:`nmpc_teach.studies.predictor.measure_accuracy` measures.
"""

from __future__ import annotations

from ..examples.systems import TEACHING_SYSTEMS, teaching_system
from ..predictor import METHODS
from ..studies import plots
from ..studies.predictor import (measure_accuracy, plot_accuracy, plot_prediction, prediction_trace,
                                 state_for)
from . import Dashboard, dropdown, fixed_layout, int_slider, slider

__all__ = ["PredictorDashboard"]


def _trace(system, x1, x2, u_prev, Hp, Hu, scale, method):
    """:func:`~nmpc_teach.studies.predictor.prediction_trace` by the system's name (hashable
    arguments, for :meth:`Dashboard.cached`)."""
    model = teaching_system(system)
    return prediction_trace(model, state_for(model, x1, x2), u_prev, Hp, Hu, scale, method)


def _accuracy(system, x1, x2, u_prev, Hp, Hu, scale, samples):
    """:func:`~nmpc_teach.studies.predictor.measure_accuracy` by the system's name."""
    model = teaching_system(system)
    return measure_accuracy(model, state_for(model, x1, x2), u_prev, Hp, Hu, scale, samples)


class PredictorDashboard(Dashboard):
    """Prediction ``Y = CΨ + CΩ ΔU`` (6) against simulation, and its error per step.

    Controls: the system, ``Hp``, ``Hu`` (clipped to ``Hp``), the ΔU scale, the first two
    state entries, ``u(k−1)`` and the method. Left: the simulated output for
    :func:`~nmpc_teach.studies.predictor.example_dU`, the prediction for the same ΔU and the
    nominal ``CΨ``. Right, on a log axis:
    :func:`~nmpc_teach.studies.predictor.measure_accuracy` per step.

    Parameters
    ----------
    system : str
        The initial system, a key of :data:`~nmpc_teach.examples.systems.TEACHING_SYSTEMS`.
    samples : int
        Random ΔU per accuracy measurement.
    """

    def __init__(self, system="form (2), nonlinear in xₘ₋₁", samples=20):
        names = list(TEACHING_SYSTEMS)
        if system not in names:
            raise ValueError(f"unknown system {system!r}; known: {names}")
        self.samples = int(samples)
        controls = {
            "system": dropdown(names, system, "system"),
            "Hp": int_slider(6, 1, 15, "Hp"),
            "Hu": int_slider(3, 1, 15, "Hu"),
            "scale": slider(1.0, 0.0, 3.0, 0.1, "ΔU scale"),
            "x1": slider(0.5, -2.0, 2.0, 0.1, "x1(k)"),
            "x2": slider(0.5, -2.0, 2.0, 0.1, "x2(k)"),
            "u_prev": slider(0.2, -2.0, 2.0, 0.1, "u(k-1)"),
            "method": dropdown(METHODS, "paper", "method"),
        }
        super().__init__(controls, nrows=1, ncols=2, figsize=(plots.WIDTH, 5))
        # legends under the axes; a fixed layout: the constrained-layout pass would double the
        # drawing time
        fixed_layout(self.fig, self.axes, left=0.075, right=0.985, bottom=0.34, top=0.93,
                     wspace=0.26)

    def draw(self, system, Hp, Hu, scale, x1, x2, u_prev, method):
        model = teaching_system(system)
        Hp = int(Hp)
        Hu_used = min(int(Hu), Hp)
        ax, ax2 = self.axes
        plot_prediction(ax, self.cached(_trace, system, x1, x2, u_prev, Hp, Hu_used, scale, method))
        _below(ax)
        # the accuracy per step does not depend on the method menu: one measurement serves both
        acc = self.cached(_accuracy, system, x1, x2, u_prev, Hp, Hu_used, scale, self.samples)
        plot_accuracy(ax2, acc, method)
        _below(ax2)
        note = "" if Hu_used == int(Hu) else f" (Hu={int(Hu)} clipped to Hp={Hp})"
        err = getattr(acc, method)
        return (f"<b>{model.name}</b>, Hu={Hu_used}{note}:<br>{method} predictor exact up to "
                f"j={acc.exact[method]} (tol 1e-9); largest error at j={Hp}: {err[-1]:.3g};<br>"
                f"true trajectory affine up to j={acc.exact['nonaffinity']}.")


def _below(ax):
    """The axes' legend under its x label."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), borderaxespad=0.0)
