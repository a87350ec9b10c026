"""Notebook 10's dashboards: Sections III and IV against their textbook alternatives.

:class:`EstimatorDashboard` runs Example 1 (payload mismatch, output noise) with the Newton
observer (``N = 4`` and ``N = 8``) and our EKF and draws their estimation errors and the
tracking; :class:`DisturbanceDashboard` runs Example 2's additive-mismatch plant at a chosen
frequency with no correction, Section IV's and the offset-free estimator, and prints the
measured prediction-error ratio against the theory ``ρ_α(ω)``. The runs are the studies
:mod:`nmpc_teach.studies.alternatives` and :mod:`nmpc_teach.studies.offset_free`.
"""

from __future__ import annotations

from ..disturbance import filtered_error_ratio
from ..examples.ge_li_lee import CASES, ge_li_lee_plant
from ..studies import plots
from ..studies.alternatives import ESTIMATORS, draw_estimators, estimator_metrics, estimator_run
from ..studies.offset_free import (correction_metrics, correction_run, draw_corrections,
                                   prediction_error_ratio)
from . import Dashboard, dropdown, int_slider, slider

__all__ = ["EstimatorDashboard", "DisturbanceDashboard"]


class EstimatorDashboard(Dashboard):
    """Sliders: the output noise (log₁₀ σ), the sample time, the plant's payload.

    Parameters
    ----------
    steps : int
        Samples per run at ``ts = 0.01`` (the same duration at other sample times); three
        runs per redraw.
    """

    def __init__(self, steps=250):
        self.steps = int(steps)
        controls = {
            "log_noise": slider(-4.0, -7.0, -1.0, 0.5, "log₁₀ output noise σ"),
            "ts": dropdown(("0.01", "0.02", "0.05"), "0.01", "sample time ts [s]"),
            "payload": slider(1.2, 1.0, 1.6, 0.05, "plant payload [kg] (model: 1)"),
        }
        super().__init__(controls, nrows=3, ncols=1, figsize=(plots.WIDTH, 7.0), sharex=True)

    def draw(self, log_noise, ts, payload):
        noise, ts = 10.0 ** log_noise, float(ts)
        n = max(20, int(round(self.steps * 0.01 / ts)))
        runs = [self.cached(estimator_run, name, n, ts, noise, payload=payload)
                for name in ESTIMATORS[:3]]
        draw_estimators(self.axes, runs)
        self.axes[0].set_title(f"Example 1, payload {payload:g} kg (model 1 kg), "
                               f"output noise σ = {noise:.1e}, ts = {ts:g} s")
        lines = []
        for run in runs:
            met = estimator_metrics(run)
            status = ("diverged" if run.diverged_at is not None
                      else f"RMS(y − r) = {met['RMS(y − r)']:.4f}")
            lines.append(f"{run.name}: RMS error x1…x4 = "
                         + ", ".join(f"{met[f'RMS error x{i}']:.2e}" for i in range(1, 5))
                         + f"; {status}; {1e3 * run.time_per_step:.3f} ms per update")
        return "<br>".join(lines)


def _correction_run(label, omega, case, steps, start):
    """One run of :func:`~nmpc_teach.studies.offset_free.correction_run` on the additive-mismatch
    plant at frequency ``omega`` (its arguments hashable, for :meth:`Dashboard.cached`)."""
    return correction_run(label, ge_li_lee_plant(blend=0.0, frequency=omega), case, steps, start)


class DisturbanceDashboard(Dashboard):
    """Three sliders (the mismatch's frequency ω, the estimator's gain α, Section IV's ``H_h``)
    and a menu (the case).

    Parameters
    ----------
    steps : int
        Length of each run (three runs per redraw).
    start : int
        The switch-on step.
    """

    def __init__(self, steps=500, start=200):
        if not 0 < int(start) < int(steps) - 2:
            raise ValueError("start must satisfy 0 < start < steps − 2, "
                             f"got start={start}, steps={steps}")
        self.steps, self.start = int(steps), int(start)
        controls = {
            "omega": slider(0.5, 0.0, 3.1416, 0.05, "mismatch frequency ω [rad/step]"),
            "gain": slider(0.3, 0.05, 1.95, 0.05, "offset-free gain α"),
            "Hh": int_slider(1, 1, 10, "Sec. IV Hh"),
            "case": dropdown(CASES, "unconstrained", "case"),
        }
        super().__init__(controls, nrows=2, ncols=1, figsize=(plots.WIDTH, 5.5), sharex=True)

    def draw(self, omega, gain, Hh, case):
        labels = ("none", f"Sec. IV, Hh={Hh}", f"offset-free, gain {gain:g}")
        # one run per correction, each cached: the gain or Hh slider reruns one of the three
        runs = [self.cached(_correction_run, label, omega, case, self.steps, self.start)
                for label in labels]
        draw_corrections(self.axes, runs)
        self.axes[0].set_title(f"Example 2, additive mismatch ∓0.1 cos(ω k) cos x₁, "
                               f"ω = {omega:g}, case {case}")
        m = [correction_metrics(r) for r in runs]
        measured = prediction_error_ratio(runs[2])
        lines = [f"{r.label}: RMS(y − r) = {mi['RMS(y − r)']:.4f}, "
                 f"largest y-violation {mi['largest y-violation']:.3f}, "
                 f"roughness {mi['roughness']:.4f}" for r, mi in zip(runs, m)]
        lines.append(f"prediction error ratio of the offset-free estimate: "
                     f"measured {measured:.3f}, "
                     f"theory ρ_α(ω) = {filtered_error_ratio(omega, gain):.3f}")
        return "<br>".join(lines)
