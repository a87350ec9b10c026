"""Notebook 08's dashboard: the paper's QP, the iterated QP and the exact NMPC on a window of
Example 2 (the printed plant), with the horizon, the reference amplitude and the iterations on
sliders. The runs are :func:`nmpc_teach.studies.full_comparison.window_comparison`.
"""

from __future__ import annotations

import numpy as np

from ..examples.ge_li_lee import CASES, ge_li_lee_settings
from ..studies.full_comparison import FULL, PAPER, iterated, line_style, window_comparison
from ..studies import plots
from . import Dashboard, checkbox, dropdown, int_slider, slider

__all__ = ["FullNMPCDashboard"]


def _bounds(case):
    """The output bounds ``(y_min, y_max)`` of a case (None where there is none)."""
    s = ge_li_lee_settings(case)
    return s.y_min, s.y_max


def _input_bounds(case):
    """The input bounds ``(u_min, u_max)`` of a case (None where there is none)."""
    s = ge_li_lee_settings(case)
    return s.u_min, s.u_max


class FullNMPCDashboard(Dashboard):
    """Sliders: ``Hp``, the reference amplitude, the iterated QP's QPs per step; the case and
    Section IV's correction.

    Parameters
    ----------
    steps : int
        Length of the window (every controller runs it once per redraw).
    start : int
        The correction's first step and the first step of the error window.
    """

    def __init__(self, steps=150, start=50):
        if not 0 <= int(start) < int(steps):
            raise ValueError("start must satisfy 0 ≤ start < steps, "
                             f"got start={start}, steps={steps}")
        self.steps, self.start = int(steps), int(start)
        controls = {
            "Hp": int_slider(3, 2, 8, "horizon Hp"),
            "amplitude": slider(1.0, 0.25, 2.0, 0.05, "reference amplitude"),
            "iterations": int_slider(3, 1, 6, "QPs per step"),
            "case": dropdown(CASES, "input", "case"),
            "correct": checkbox(True, "Section IV correction"),
        }
        super().__init__(controls, nrows=2, ncols=1, figsize=(plots.WIDTH, 5), sharex=True)

    def draw(self, Hp, amplitude, iterations, case, correct):
        cmp = self.cached(window_comparison, self.steps, Hp, amplitude, iterations, case, correct,
                          self.start)
        top, bottom = self.axes
        first = next(iter(cmp.runs.values()))
        top.plot(first.r, label="reference r", **plots.REFERENCE)
        bounds = [b for b in _bounds(case) if b is not None]
        for j, b in enumerate(bounds):
            top.axhline(b, label="output bound" if j == 0 else None, **plots.BOUND)
        for j, b in enumerate(b for b in _input_bounds(case) if b is not None):
            bottom.axhline(b, label="input bound" if j == 0 else None, **plots.BOUND)
        if correct:
            for ax in self.axes:
                ax.axvline(self.start,
                           label=f"correction on (k = {self.start})" if ax is top else None,
                           **plots.SWITCH)
        for name, res in cmp.runs.items():
            colour, ls = line_style(name)       # as in the notebook's figures
            top.plot(res.y, color=colour, ls=ls, label=name)
            bottom.step(np.arange(res.u.size), res.u, color=colour, ls=ls, where="post", label=name)
        top.set_ylabel("output $y$")
        bottom.set_ylabel("input $u$")
        bottom.set_xlabel("step $k$")
        plots.integer_ticks(bottom)
        for old in list(self.fig.legends):           # one legend, outside the axes
            old.remove()
        handles, labels = top.get_legend_handles_labels()
        for h, lab in zip(*bottom.get_legend_handles_labels()):
            if lab == "input bound":
                handles, labels = handles + [h], labels + [lab]
        self.fig.legend(handles, labels, loc="outside right upper")
        top.set_title(f"Example 2, printed plant, case {case}, $H_p$ = {Hp}")
        qp, it, ex = (cmp.row(n) for n in (PAPER, iterated(iterations), FULL))
        return "<br>".join([
            f"RMS error after k={self.start}: paper's QP {qp.rms_error:.4f}, "
            f"iterated ×{iterations} {it.rms_error:.4f}, exact NMPC {ex.rms_error:.4f}",
            f"time per step: paper's QP {qp.ms_per_step:.3f} ms, iterated {it.ms_per_step:.3f} ms, "
            f"exact {ex.ms_per_step:.3f} ms ({ex.ms_per_step / qp.ms_per_step:.0f}× the QP)",
            f"failed steps (input held): {qp.steps_not_ok}, {it.steps_not_ok}, {ex.steps_not_ok}"])
