"""Notebook 04's dashboard: Section IV's correction on a plant whose Δf, Δg are known.

The nominal model is Example 2's model (15); the "plant" is the same model with
constant, known corrections (Assumption 1 with constant ``Δf``, ``Δg``), built by
:meth:`~nmpc_teach.Model.corrected`. :func:`known_mismatch_run` runs the closed loop with
the correction switched on at a chosen step; :class:`CorrectionDashboard` draws the
estimated ``Δf_2``, ``Δg_2`` against the true ones and the tracking error with and without
the correction.
"""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np

from ..controller import NMPC
from ..correction import PastInformationCorrection
from ..examples.ge_li_lee import ge_li_lee_model, ge_li_lee_settings
from ..simulation import simulate
from . import Dashboard, int_slider, slider

__all__ = ["known_mismatch_plant", "known_mismatch_run", "demo_reference", "CorrectionDashboard"]


def demo_reference(k):
    """The demo's reference: ``0.4 sin(k/8) + 0.2 sin(k/3)`` (it moves the input enough
    for ``H_h ≥ 2`` to tell ``Δf`` from ``Δg``).

    Parameters
    ----------
    k : int, float or array_like
        The time step(s).

    Returns
    -------
    float or ndarray
        ``r(k)``, of the shape of ``k``.
    """
    return 0.4 * np.sin(k / 8.0) + 0.2 * np.sin(k / 3.0)


def known_mismatch_plant(df2=0.1, dg2=-0.3, df1=0.05, dg1=0.0):
    """Model (15) with constant, known corrections: ``f_i = f̂_i + Δf_i``, ``g_i = ĝ_i + Δg_i``.

    The mismatch of Assumption 1 with constant ``Δf``, ``Δg`` (built by
    :meth:`~nmpc_teach.Model.corrected`), which Section IV's estimate must recover.

    Parameters
    ----------
    df2, dg2 : float
        ``Δf_2`` and ``Δg_2`` of the output row ``x_2``.
    df1, dg1 : float
        ``Δf_1`` and ``Δg_1`` of the row ``x_1``.

    Returns
    -------
    Model
        Usable as the plant of :func:`~nmpc_teach.simulate`.
    """
    return ge_li_lee_model().corrected([df1, df2], [dg1, dg2])


def known_mismatch_run(df2=0.1, dg2=-0.3, Hh=2, start=20, bias_only=False, steps=120,
                       correct=True, x0=(0.1, 0.1), reference=None):
    """Closed loop on :func:`known_mismatch_plant` with (or without) the correction.

    Parameters
    ----------
    df2, dg2 : float
        The plant's true constant ``Δf_2`` and ``Δg_2`` (see :func:`known_mismatch_plant`).
    Hh : int
        Past-information horizon.
    start : int
        The step from which the correction is used.
    bias_only : bool
        Fit ``Δf`` only (``Δg = 0``).
    steps : int
        Length of the run.
    correct : bool
        Use the correction (else the nominal model throughout).
    x0 : array_like
        Initial state.
    reference : callable, array_like or float, optional
        ``r(k)`` (see :func:`~nmpc_teach.simulate`); a float is a constant reference.
        Default: :func:`demo_reference`.

    Returns
    -------
    (SimulationResult, PastInformationCorrection)
        Without correction the correction object is attached with ``start`` beyond the
        run (it records residuals, the nominal model is used).
    """
    model = ge_li_lee_model()
    plant = known_mismatch_plant(df2, dg2)
    mpc = NMPC(model, ge_li_lee_settings("unconstrained"))
    corr = PastInformationCorrection(model, Hh=Hh, start=start if correct else steps + 1,
                                     bias_only=bias_only)
    if reference is None:
        reference = demo_reference
    elif np.ndim(reference) == 0 and not callable(reference):
        reference = np.full(steps + mpc.Hp, float(reference))
    res = simulate(plant, mpc, reference, steps, x0, correction=corr)
    return res, corr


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
        res, corr = known_mismatch_run(df2, dg2, Hh, start, bias_only, self.steps, True)
        base, _ = known_mismatch_run(df2, dg2, Hh, start, bias_only, self.steps, False)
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
        return (f"last 30 steps: max |Δf₂ error| = {ef:.2e}, max |Δg₂ error| = {eg:.2e}; "
                f"RMS(y−r) after k={start}: corrected {res.rms_error(s):.4f}, "
                f"uncorrected {base.rms_error(s):.4f}; guard fired {corr.guard_count} times")
