"""Notebook 06's dashboard: Example 2 (Fig. 4, 5a, 5b) with the plant's mismatch on sliders.

Each redraw runs a short window of Example 2 (default 400 steps, correction from
``k = 200``; the full 1500-step runs are in
:func:`~nmpc_teach.studies.example2.reproduce_fig4_fig5`) with and without Section IV's
correction, for the chosen plant (:func:`~nmpc_teach.examples.ge_li_lee_plant`), past
horizon and case. The runs are the study :mod:`nmpc_teach.studies.example2`.
"""

from __future__ import annotations

from ..examples.ge_li_lee import CASES, ge_li_lee_plant
from ..studies import plots
from ..studies.example2 import plot_case, run_example2, uncorrected_run
from . import Dashboard, checkbox, dropdown, int_slider, slider

__all__ = ["Example2Dashboard"]


class Example2Dashboard(Dashboard):
    """Sliders: the mismatch factors, ``H_h``, bias-only, the case, correction on/off.

    Parameters
    ----------
    steps : int
        Length of each run (a short window; two runs per redraw).
    start : int
        The switch-on step of the correction.
    full_steps, full_start : int
        The run of the widget's full-run button (the paper's 1500 steps, from k = 500).
    """

    def __init__(self, steps=400, start=200, full_steps=1500, full_start=500):
        self.full_run = {"steps": int(full_steps), "start": int(full_start)}
        if not 0 < int(start) < int(steps):
            raise ValueError("start must satisfy 0 < start < steps, "
                             f"got start={start}, steps={steps}")
        self.steps, self.start = int(steps), int(start)
        # the uncorrected runs drawn so far, by plant and case (clear to recompute)
        self.baselines = {}
        controls = {
            "blend": slider(1.0, 0.0, 1.0, 0.05, "multiplicative blend"),
            "sin_factor": slider(4.0, 0.0, 5.0, 0.05, "factor of sin x₁"),
            "product_factor": checkbox(True, "× x₁x₂ in row 2"),
            "amplitude": slider(0.1, 0.0, 0.3, 0.01, "amplitude a"),
            "frequency": slider(0.05, 0.0, 3.1416, 0.01, "frequency ω"),
            "Hh": int_slider(1, 1, 10, "Hh"),
            "bias_only": checkbox(False, "bias only"),
            "case": dropdown(CASES, "unconstrained", "case"),
            "correct": checkbox(True, "correction on"),
        }
        super().__init__(controls, nrows=2, ncols=1, figsize=(plots.WIDTH, 5.5), sharex=True)

    def draw(self, blend, sin_factor, product_factor, amplitude, frequency, Hh, bias_only, case,
             correct):
        plant = ge_li_lee_plant(sin_factor, product_factor, amplitude, frequency, blend)
        base = uncorrected_run(plant, case, self.steps, self.start, progress=self.progress,
                               cache=self.baselines)
        run = (self.cached(run_example2, plant, case, True, self.steps, self.start, Hh, bias_only,
                           progress=self.progress) if correct else base)
        mwo, mwi = base.metrics, run.metrics
        plot_case(self.axes, {"without": base.result, "with": run.result}, case, self.start)
        self.axes[0].set_title(f"{case}: plant blend={blend:g}, sin factor={sin_factor:g}, "
                               f"$x_1x_2$ term {'on' if product_factor else 'off'}, "
                               f"a={amplitude:g}, ω={frequency:g}")
        lines = [f"after k={self.start}: RMS error without {mwo['rms_after']:.4f}, "
                 f"with {mwi['rms_after']:.4f}" + ("" if correct else " (correction off)"),
                 f"largest violation of −0.1 ≤ y ≤ 0.5: without {mwo['y_violation_after']:.3f}, "
                 f"with {mwi['y_violation_after']:.3f}",
                 f"ρ (one-step innovation ratio of the mismatch) = {mwo['rho']:.2f}; "
                 f"max |x₁|: without {mwo['x1_max_abs']:.2f}, with {mwi['x1_max_abs']:.2f}",
                 f"guard fired {mwi['guarded']} times; "
                 f"QP not solved at {mwi['steps_not_ok']} steps"]
        return "<br>".join(lines)
