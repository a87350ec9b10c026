"""Notebook 11's dashboard: the CSTR's first step from a hot state, the paper's QP against the
exact NMPC, with the split of the model and the temperature bound as controls.
"""

from __future__ import annotations

import numpy as np

from ..controllers.full_nmpc import FullNMPC
from ..controllers.nmpc import NMPC
from ..examples.cstr import HOT_STATE, SPLITS, U_OP, cstr_model, cstr_settings, operating_point
from ..predictor import simulate_inputs
from ..qp import objective
from ..studies import plots
from . import Dashboard, dropdown, slider

__all__ = ["FirstStepDashboard"]


class FirstStepDashboard(Dashboard):
    """Controls: the split of the CSTR's Euler step and the bound ``T ≤ T_max``.

    Each redraw takes the first step from the hot state with the paper's QP and with
    ``FullNMPC`` and draws the predicted temperatures over the horizon: the QP's
    frozen-coefficient prediction (dashed), and each plan on the model itself (solid).
    """

    def __init__(self):
        controls = {
            "split": dropdown(SPLITS, "all in f", "split"),
            "T_max": slider(359.0, 355.0, 366.0, 0.5, "largest T (K)", readout_format=".1f"),
        }
        super().__init__(controls, figsize=(plots.WIDTH, 3.6))
        self.x = np.array(HOT_STATE)
        self.u_prev = np.array(U_OP)
        self.target = operating_point()

    def draw(self, split, T_max):
        model = cstr_model(split)
        s = cstr_settings(model, T_max)
        ref = np.tile(self.target, s.Hp)
        (ax,) = self.axes
        j = np.arange(1, s.Hp + 1)
        words = []
        controllers = (("paper's QP", NMPC(model, s), "C0"), ("FullNMPC", FullNMPC(model, s), "C1"))
        for name, ctrl, colour in controllers:
            res = ctrl.step(self.x, self.u_prev, ref)
            X = simulate_inputs(model, self.x, self.u_prev, res.dU, s.Hp)
            ax.plot(j, X[:, 1], color=colour, marker=".",
                    label=f"{name} ({res.status}): on the model")
            if name == "paper's QP" and res.ok:
                ax.plot(j, res.y_pred[1::2], color=colour, ls="--",
                        label=f"{name}: its own prediction")
            if res.ok:
                cost = objective(s, (X @ model.C.T).reshape(-1), ref, res.dU)
                words.append(f"{name}: {res.status}, V on the model {cost:.2f}, "
                             f"largest T on the model {X[:, 1].max():.2f} K")
            else:
                words.append(f"{name}: {res.status}, no plan (the input is held)")
        ax.axhline(T_max, label="bound T_max", **plots.BOUND)
        ax.set_xlabel("steps ahead $j$")
        ax.set_ylabel("$T(k+j)$ (K)")
        plots.integer_ticks(ax)
        for old in list(self.fig.legends):
            old.remove()
        self.fig.legend(*ax.get_legend_handles_labels(), loc="outside right upper")
        ax.set_title(f"CSTR, {split} split: the first step from T = {self.x[1]:g} K")
        return "<br>".join([f"the bound T ≤ {T_max:.1f} K", *words])
