"""Notebook 05's dashboard: Example 1 (the flexible-joint robot) with sliders for the MPC.

The callback runs a short window of Example 1 (the first rise of the reference) with the
slider's ``Hp, Hu, Q, R`` and output or full-state feedback, and prints the measured
tracking numbers and the linearised loop's spectral radius.
"""

from __future__ import annotations

from ..examples.robot import robot_settings
from ..studies import plots
from ..studies.example1 import example1_metrics, run_example1, worst_spectral_radius
from . import Dashboard, checkbox, int_slider, slider

__all__ = ["RobotDashboard"]


def _run(steps, Hp, Hu, Q, R, observer, progress):
    """:func:`~nmpc_teach.studies.example1.run_example1` with hashable arguments (for
    :meth:`Dashboard.cached`)."""
    return run_example1(steps, settings=robot_settings(Hp=Hp, Hu=Hu, Q=Q, R=R), observer=observer,
                        progress=progress)


class RobotDashboard(Dashboard):
    """Sliders: ``Hp``, ``Hu``, ``log10 Q``, ``log10 R``, observer on/off.

    Parameters
    ----------
    steps : int
        Length of the run per callback (300 = the first 3 s, the first rise).
    full_steps : int
        Length of the run of the widget's full-run button (6000 = the paper's 60 s).
    """

    def __init__(self, steps=300, full_steps=6000):
        self.full_run = {"steps": int(full_steps)}
        self.steps = int(steps)
        controls = {
            "Hp": int_slider(3, 3, 20, "Hp"),
            "Hu": int_slider(2, 1, 3, "Hu"),
            "log_Q": slider(3.0, 0.0, 4.0, 0.5, "log10 Q"),
            "log_R": slider(2.0, -4.0, 3.0, 0.5, "log10 R"),
            "observer": checkbox(True, "observer (else full state)"),
        }
        super().__init__(controls, nrows=2, ncols=1, figsize=(plots.WIDTH, 5), sharex=True)

    def draw(self, Hp, Hu, log_Q, log_R, observer):
        Hp, Hu = int(Hp), min(int(Hu), int(Hp))
        Q, R = 10.0 ** log_Q, 10.0 ** log_R
        run = self.cached(_run, self.steps, Hp, Hu, Q, R, bool(observer), self.progress)
        m = example1_metrics(run)
        # the same with or without observer
        rho = self.cached(worst_spectral_radius, Hp, Hu, Q, R)
        res = run.result
        a, b = self.axes
        a.plot(res.t, res.r, **plots.REFERENCE, label="reference $r$")
        a.plot(res.t, res.y, color="C0", label="output $y$")
        a.set_ylabel(r"link angle $\theta_l$ [rad]")
        plots.legend_outside(a)
        a.set_title(f"Hp={Hp}, Hu={Hu}, Q={Q:.3g}, R={R:.3g}, "
                    f"{'observer' if observer else 'full-state'} feedback")
        b.plot(res.t, res.u, color="C0")
        b.set_ylabel("torque $u$ [N m]")
        b.set_xlabel("time $t$ [s]")
        div = "" if run.diverged_at is None else f" DIVERGED at step {run.diverged_at};"
        return (f"{div} RMS error {m['rms_error']:.3g} rad, max error {m['max_error']:.3g} rad, "
                f"u in [{m['u_min']:.3g}, {m['u_max']:.3g}] N m, "
                f"max |Δu| {m['du_max_abs']:.3g} N m; "
                f"linearised loop's spectral radius {rho:.5f}")
