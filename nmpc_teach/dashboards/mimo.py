"""Notebook 09's dashboard: the quadruple tank's valve split moved across ``γ1 + γ2 = 1``.

One slider sets ``σ = γ1 + γ2`` (with ``γ1 − γ2 = 0.1``, the line through Johansson's two
settings); the callback runs the paper's QP on a level step
(:func:`nmpc_teach.studies.mimo.tank_run`) and reports the linearisation's zero, the relative
gain and the tracking numbers (:func:`nmpc_teach.studies.mimo.tank_metrics`).
"""

from __future__ import annotations

from ..examples import quadruple_tank as qt
from ..studies import plots
from ..studies.aircraft import PAPER
from ..studies.mimo import tank_metrics, tank_run, valve_split
from . import Dashboard, dropdown, slider

__all__ = ["ValveSplitDashboard", "STEPS"]

STEPS = {"h1 +2 cm": (2.0, 0.0), "h2 +2 cm": (0.0, 2.0), "both +2 cm": (2.0, 2.0)}
"""The reference steps the dropdown offers (cm on ``h1, h2``)."""


def _split_run(total, step, steps):
    """The valve split at ``γ1 + γ2 = total`` (:func:`~nmpc_teach.studies.mimo.valve_split`)
    and the paper's QP on the level step ``step``: ``(γ, zero, λ, run)``."""
    g, _, zero, lam = valve_split(total, "P-")
    return g, zero, lam, tank_run(PAPER, "P-", steps, STEPS[step], gamma=g)


class ValveSplitDashboard(Dashboard):
    """Slider: ``γ1 + γ2`` from 0.5 to 1.5; dropdown: which level steps.

    Parameters
    ----------
    steps : int
        Samples of 5 s per redraw.
    """

    def __init__(self, steps=40):
        self.steps = int(steps)
        if self.steps < 2:
            raise ValueError(f"steps must be at least 2, got {steps!r}")
        controls = {"total": slider(1.3, 0.5, 1.5, 0.05, "valve split γ1 + γ2",
                                    readout_format=".2f"),
                    "step": dropdown(list(STEPS), "h1 +2 cm", "reference step")}
        super().__init__(controls, nrows=2, ncols=1, figsize=(plots.WIDTH, 5), sharex=True)

    def draw(self, total, step):
        g, zero, lam, run = self.cached(_split_run, total, step, self.steps)
        m = tank_metrics(run)
        top, bottom = self.axes
        # the levels in the first two colours, the pumps in the next two: no two legend
        # entries share a swatch (h1 and v1 are not the same line)
        for j, ls in ((0, "-"), (1, "--")):
            top.plot(run.t, run.y[:, j], ls, color=plots.COLORS[j], label=f"h{j + 1}")
            top.plot(run.t[1:], run.reference[:, j], **plots.REFERENCE,
                     label="reference" if j == 0 else None)
            bottom.step(run.t[:-1], run.u[:, j], ls, where="post", color=plots.COLORS[j + 2],
                        label=f"v{j + 1}")
        for j, b in enumerate((0.0, qt.V_MAX)):
            bottom.axhline(b, label="pump bounds" if j == 0 else None, **plots.BOUND)
        phase = "non-minimum phase" if zero > 0 else "minimum phase"
        top.set_title(f"Quadruple tank, paper's QP: γ1 = {g[0]:.2f}, γ2 = {g[1]:.2f} ({phase})")
        top.set_ylabel("level (cm)")
        bottom.set_ylabel("pump voltage (V)")
        bottom.set_xlabel("time t (s)")
        plots.legend_outside(top)           # each panel's lines named beside that panel
        plots.legend_outside(bottom)
        return "<br>".join([
            f"zero of the linearisation: {zero:+.4f} 1/s ({phase}); relative gain λ = {lam:.2f}",
            f"IAE h1 {m['IAE h1 (cm·s)']:.1f} cm·s, h2 {m['IAE h2 (cm·s)']:.1f} cm·s; "
            f"wrong-way h1, h2: {m['wrong-way h1, h2 (cm)']} cm; "
            f"final error {m['final |e| (cm)']:.3f} cm",
            f"steps with a pump at a bound: {m['pump at bound (steps)']} of {self.steps}; "
            f"{m['ms per step']:.1f} ms per step"])
