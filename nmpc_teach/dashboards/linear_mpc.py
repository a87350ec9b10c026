"""Notebook 07's dashboard: the paper's NMPC and python-control's linear MPC side by side.

:class:`LinearMPCDashboard` runs both controllers on Example 2's model (15) over a short
window (python-control's SLSQP costs milliseconds a step, so the window is short enough for
the callback to stay well under a second): the plant starts at rest at the reference's value
at step ``k0`` and tracks ``amplitude · y_d(k)`` from there. Sliders: the linearisation
point ``y_op`` of the linear MPC, the reference amplitude, the window start, the horizons,
and the output bounds of Fig. 5a on or off.
"""

from __future__ import annotations

import time

from ..studies import plots
from ..studies.linear_comparison import WINDOW, run_window
from . import Dashboard, checkbox, int_slider, slider

__all__ = ["LinearMPCDashboard"]


class LinearMPCDashboard(Dashboard):
    """Output and input of both controllers over a short window of Example 2.

    Sliders: the linearisation point ``y_op``, the reference amplitude, the window start
    ``k0``, ``Hp``, ``Hu`` and Fig. 5a's output bounds on/off (see
    :func:`nmpc_teach.studies.linear_comparison.run_window`).

    Parameters
    ----------
    steps : int
        Length of the window each redraw runs (python-control costs ms a step).
    """

    def __init__(self, steps=WINDOW):
        self.steps = int(steps)
        controls = {
            "y_op": slider(0.5, -0.5, 1.0, 0.05, "linearise at y ="),
            "amplitude": slider(1.0, 0.2, 1.5, 0.1, "reference amplitude"),
            "k0": int_slider(30, 0, 700, "window start k0", step=10),
            "Hp": int_slider(3, 2, 5, "Hp"),
            "Hu": int_slider(2, 1, 3, "Hu (≤ Hp)"),
            "bounds": checkbox(True, "output bounds −0.1 ≤ y ≤ 0.5"),
        }
        super().__init__(controls, nrows=2, ncols=1, figsize=(plots.WIDTH, 5.5), sharex=True)

    def draw(self, y_op, amplitude, k0, Hp, Hu, bounds):
        t0 = time.perf_counter()
        run = self.cached(run_window, y_op, amplitude, k0, Hp, Hu, bounds, steps=self.steps)
        s, k = run.settings, run.k
        a, b = run.nmpc, run.linear
        ax_y, ax_u = self.axes
        ax_y.plot(k, a.r, **plots.REFERENCE, label="reference $r$")
        ax_y.plot(k, a.y, "C0-", label="NMPC (ours)")
        ax_y.plot(k, b.y, "C1--", label=f"linear MPC at $y$ = {y_op:.2f}\n(python-control)")
        label = rf"bounds ${s.y_min:g} \leq y \leq {s.y_max:g}$" if bounds else None
        for lim in (s.y_min, s.y_max):
            if lim is not None:
                ax_y.axhline(lim, **plots.BOUND, label=label)
                label = None
        bad = ~b.ok
        if bad.any():
            ax_y.plot(k[bad], b.y[bad], "x", color="C3",
                      label="python-control failed\n(input held)")
        ax_y.set_ylabel("output $y$")
        ax_u.step(k, a.u, "C0-", where="post", label="NMPC (ours)")
        ax_u.step(k, b.u, "C1--", where="post", label="linear MPC")
        ax_u.set_ylabel("input $u$")
        ax_u.set_xlabel("step $k$")
        for ax in self.axes:
            plots.integer_ticks(ax, "x")
            plots.legend_outside(ax)
        lo, hi = s.y_min, s.y_max
        rows = []
        for name, res, ms in (("NMPC (ours)", a, run.ms_nmpc), ("linear MPC", b, run.ms_linear)):
            v = res.violation(lo, hi, "y", start=1) if bounds else float("nan")
            rows.append(f"{name}: rms error {res.rms_error():.4f}, y violation "
                        f"{'-' if not bounds else f'{v:.4f}'}, "
                        f"failed steps {int((~res.ok).sum())}, "
                        f"{ms:.2f} ms/step")
        rows.append(f"(violations from k0+1 on: y(k0) is the initial state; Hu used: {s.Hu}; "
                    f"redraw took {time.perf_counter() - t0:.2f} s)")
        return "<br>".join(rows)
