"""Notebook 04's dashboard: Section IV's correction on a plant whose Δf, Δg are known.

The nominal model is Example 2's model (15); the "plant" is the same model with
constant, known corrections (Assumption 1 with constant ``Δf``, ``Δg``). The runs are the
study :func:`nmpc_teach.studies.correction.known_mismatch_run`; :class:`CorrectionDashboard`
draws the errors of the estimated ``Δf_2``, ``Δg_2`` (on log axes: they are round-off once
the past horizon is filled) and the tracking error with and without the correction.
"""

from __future__ import annotations

import numpy as np

from ..studies import plots
from ..studies.correction import known_mismatch_run
from . import Dashboard, checkbox, int_slider, slider

__all__ = ["CorrectionDashboard"]

FLOOR = 1e-17          # drawn in place of an exact zero on the log axes


def _num(v):
    return f"{v:g}".replace("-", "−")


class CorrectionDashboard(Dashboard):
    """Sliders: true ``Δf_2``, ``Δg_2``, ``H_h``, the switch-on step, bias-only.

    Parameters
    ----------
    steps : int
        Length of each run (two runs per redraw).
    """

    def __init__(self, steps=120):
        self.steps = int(steps)
        controls = {
            "df2": slider(0.1, -0.3, 0.3, 0.05, "true Δf₂"),
            "dg2": slider(-0.3, -0.6, 0.6, 0.05, "true Δg₂"),
            "Hh": int_slider(2, 1, 10, "Hh"),
            "start": int_slider(20, 0, self.steps // 2, "switch-on k"),
            "bias_only": checkbox(False, "bias only (Δg = 0)"),
        }
        super().__init__(controls, nrows=3, ncols=1, figsize=(plots.WIDTH, 6.5), sharex=True)

    def draw(self, df2, dg2, Hh, start, bias_only):
        run = self.cached(known_mismatch_run, df2, dg2, Hh, start, bias_only, self.steps, True)
        res, corr = run.result, run.correction
        # the uncorrected loop uses the nominal model throughout: it does not depend on Hh,
        # the switch-on step or bias-only (tested), so one run per (Δf₂, Δg₂) serves them all
        base = self.cached(known_mismatch_run, df2, dg2, 1, 0, False, self.steps, False).result
        k = corr.steps
        a_f, a_g, a_e = self.axes
        # the estimates equal the truth to round-off: their errors, on log axes, not the
        # estimates on a linear axis (where 1e-13 noise reads as a failure on an offset scale)
        ef_all = np.abs(corr.delta_f[:, 1] - df2)
        eg_all = np.abs(corr.delta_g[:, 1] - dg2)
        a_f.semilogy(k, np.maximum(ef_all, FLOOR), color="C0",
                     label=r"$|\hat{\Delta f}_2 - \Delta f_2|$")
        a_g.semilogy(k, np.maximum(eg_all, FLOOR), color="C4",
                     label=r"$|\hat{\Delta g}_2 - \Delta g_2|$")
        a_f.set_ylabel(r"error of $\Delta f_2$")
        a_g.set_ylabel(r"error of $\Delta g_2$")
        a_f.set_title(rf"estimates of the true $\Delta f_2$ = {_num(df2)}, "
                      rf"$\Delta g_2$ = {_num(dg2)}: "
                      f"their errors (exact zeros drawn at {FLOOR:.0e})")
        for ax in (a_f, a_g):
            ax.set_ylim(FLOOR / 3, 10.0)
            ax.set_yticks(10.0 ** np.arange(-16, 1, 4))
            ax.minorticks_off()
        a_e.plot(np.arange(base.y.size), base.error, color="C1", lw=1.0, label="no correction")
        a_e.plot(np.arange(res.y.size), res.error, color="C0", lw=1.0, label="corrected")
        a_e.set_ylabel("tracking error $y - r$")
        for ax in self.axes:
            ax.axvline(start, **plots.SWITCH, label=f"correction on ($k$ = {start})")
            plots.integer_ticks(ax, "x")
            plots.legend_outside(ax)
        a_e.set_xlabel("step $k$")
        tail = slice(max(start + Hh + 1, self.steps - 30), self.steps)
        ef = float(np.nanmax(ef_all[tail]))
        eg = float(np.nanmax(eg_all[tail]))
        s = start + 1
        return (f"last 30 steps: max |Δf₂ error| = {ef:.2e}, max |Δg₂ error| = {eg:.2e}<br>"
                f"RMS(y−r) after k={start}: corrected {res.rms_error(s):.4f}, "
                f"uncorrected {base.rms_error(s):.4f}<br>guard fired {corr.guard_count} times")
