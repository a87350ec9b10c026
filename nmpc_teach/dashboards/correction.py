"""Notebook 04's dashboard: Section IV's correction on a plant whose Δf, Δg are known.

The nominal model is Example 2's model (15); the "plant" is the same model with
constant, known corrections (Assumption 1 with constant ``Δf``, ``Δg``). The runs are the
study :func:`nmpc_teach.studies.correction.known_mismatch_run`; :class:`CorrectionDashboard`
draws the estimated ``Δf_2``, ``Δg_2`` against the true ones and the tracking error with and
without the correction.
"""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np

from ..studies.correction import known_mismatch_run
from . import Dashboard, int_slider, slider

__all__ = ["CorrectionDashboard"]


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
            "bias_only": widgets.Checkbox(value=False, description="bias only (Δg = 0)"),
        }
        super().__init__(controls, nrows=3, ncols=1, figsize=(8, 6.5), sharex=True)

    def draw(self, df2, dg2, Hh, start, bias_only):
        run = known_mismatch_run(df2, dg2, Hh, start, bias_only, self.steps, True)
        res, corr = run.result, run.correction
        base = known_mismatch_run(df2, dg2, Hh, start, bias_only, self.steps, False).result
        k = corr.steps
        a_f, a_g, a_e = self.axes
        a_f.plot(k, corr.delta_f[:, 1], color="tab:blue", label="estimated Δf₂")
        a_f.axhline(df2, color="k", ls=":", label="true Δf₂")
        a_g.plot(k, corr.delta_g[:, 1], color="tab:orange", label="estimated Δg₂")
        a_g.axhline(dg2, color="k", ls=":", label="true Δg₂")
        a_e.plot(np.arange(base.y.size), base.error, color="tab:red", lw=0.9, label="no correction")
        a_e.plot(np.arange(res.y.size), res.error, color="tab:blue", lw=0.9, label="corrected")
        for ax, lab in zip(self.axes, ("Δf₂", "Δg₂", "y − r")):
            ax.axvline(start, color="green", ls="-.", lw=0.8)
            ax.set_ylabel(lab)
            ax.grid(alpha=0.3)
            ax.legend(loc="upper right", fontsize=7)
        a_e.set_xlabel("k")
        tail = slice(max(start + Hh + 1, self.steps - 30), self.steps)
        ef = float(np.nanmax(np.abs(corr.delta_f[tail, 1] - df2)))
        eg = float(np.nanmax(np.abs(corr.delta_g[tail, 1] - dg2)))
        s = start + 1
        return (f"last 30 steps: max |Δf₂ error| = {ef:.2e}, max |Δg₂ error| = {eg:.2e}<br>"
                f"RMS(y−r) after k={start}: corrected {res.rms_error(s):.4f}, "
                f"uncorrected {base.rms_error(s):.4f}<br>guard fired {corr.guard_count} times")
