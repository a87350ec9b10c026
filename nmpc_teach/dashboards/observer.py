"""Notebook 03's dashboard: the Newton observer (Section III, eq. 12-13).

:class:`ObserverDashboard` runs :func:`nmpc_teach.studies.observer.observer_study` with the
slider settings and draws the estimation error over time and the residual per Newton
iteration.
"""

from __future__ import annotations

import numpy as np

from ..studies import plots
from ..studies.observer import SYSTEMS, observer_study
from . import Dashboard, checkbox, dropdown, int_slider, slider

__all__ = ["ObserverDashboard"]


class ObserverDashboard(Dashboard):
    """Sliders: system, Newton iterations, N, measurement noise (log10), initial guess,
    warm start. Left: ``|x̂_i − x_i|`` over time (log scale); right: the residual per
    Newton iteration at the last update.

    Parameters
    ----------
    steps : int
        Length of the recorded run (keep the callback short).
    """

    def __init__(self, steps=150):
        self.steps = int(steps)
        controls = {
            "system": dropdown(SYSTEMS, "small", "system"),
            "iterations": int_slider(2, 0, 8, "Newton iterations"),
            "extra_N": int_slider(0, 0, 4, "N − m"),
            "log_noise": slider(-12.0, -12.0, -2.0, 1.0, "log10 noise std (−12: none)"),
            "initial_guess": slider(0.1, -2.0, 2.0, 0.1, "initial guess"),
            "warm_start": checkbox(False, "warm start"),
        }
        super().__init__(controls, nrows=1, ncols=2, figsize=(plots.WIDTH, 3.8))

    def draw(self, system, iterations, extra_N, log_noise, initial_guess, warm_start):
        noise = 0.0 if log_noise <= -12 else 10.0 ** log_noise
        m = 3 if system == "small" else 4
        out = self.cached(observer_study, system, int(iterations), m + int(extra_N), noise,
                          initial_guess, bool(warm_start), self.steps)
        ax, ax2 = self.axes
        err = np.abs(out.error)
        floor = 1e-17
        for i in range(err.shape[1]):
            ax.semilogy(out.t, np.maximum(err[:, i], floor), lw=1.0,
                        label=rf"$|\hat x_{i + 1} - x_{i + 1}|$")
        ax.set_xlabel("step $k$")
        ax.set_ylabel("estimation error")
        ax.set_title(f"estimation error, system {system!r} (zeros drawn at {floor:.0e})")
        plots.integer_ticks(ax, "x")
        ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.10), ncol=err.shape[1],
                  borderaxespad=0.0)
        res = np.maximum(out.residuals, floor)
        ax2.semilogy(np.arange(res.size), res, "o-", color="C0")
        ax2.set_xlabel("Newton iteration")
        ax2.set_ylabel(r"residual $\|Y_N - H(\hat x)\|$")
        ax2.set_title("residual at the last update")
        plots.integer_ticks(ax2, "x")
        me = ", ".join(f"{v:.2e}" for v in out.max_error)
        return (f"max |x̂ − x| per state after start-up: [{me}];<br>median cond(∂H/∂x) = "
                f"{out.condition:.3g}; statuses: {', '.join(out.statuses)}")
