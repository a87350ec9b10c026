"""Notebook 02's dashboard: the QP (7) subject to (11) in the ΔU plane (Hu = 2).

:class:`QPPlaneDashboard` draws what :func:`nmpc_teach.studies.qp_plane.plane_solution`
computes: the feasible polygon ``A ΔU ≤ b``, every constraint line, the cost contours and
the optima.
"""

from __future__ import annotations

import numpy as np

from ..examples.systems import double_integrator
from ..studies import plots
from ..studies.qp_plane import default_plane_settings, feasible_polygon, plane_solution
from . import Dashboard, checkbox, fixed_layout, int_slider, slider

__all__ = ["QPPlaneDashboard"]


_KIND_COLOURS = {"u": "C0", "y": "C3", "Δ": "C2"}
_KIND_NAMES = {"u": "$u$ bounds (8)", "y": "$y$ bounds (9)", "Δ": r"$\Delta u$ bounds (10)"}


class QPPlaneDashboard(Dashboard):
    """The ΔU plane of the QP (7) + (11) for ``Hu = 2``.

    Parameters
    ----------
    model : Model, optional
        Default: :func:`~nmpc_teach.examples.systems.double_integrator` with ``ts = 0.5``.
    x : array_like, optional
        The state ``x(k)`` (default zeros).
    u_prev : float
        ``u(k−1)``.
    reference : float
        The reference, held over the horizon.

    Controls: symmetric bounds ``|u| ≤ u_max`` and ``|Δu| ≤ du_max``, output bounds
    ``y_min, y_max``, weights ``Q, R`` (scalars times the identity), ``Hp`` and the
    soft-output switch.
    """

    def __init__(self, model=None, x=None, u_prev=0.0, reference=1.0):
        self.model = double_integrator(0.5) if model is None else model
        self.x = np.zeros(self.model.m) if x is None else np.asarray(x, dtype=float)
        self.u_prev = float(u_prev)
        self.reference = float(reference)
        controls = {
            "u_max": slider(1.0, 0.1, 2.0, 0.05, "|u| ≤"),
            "du_max": slider(0.8, 0.1, 2.0, 0.05, "|Δu| ≤"),
            "y_min": slider(-1.0, -2.0, 0.5, 0.05, "y ≥"),
            "y_max": slider(1.2, 0.0, 3.0, 0.05, "y ≤"),
            "Q": slider(1.0, 0.1, 10.0, 0.1, "Q (× I)"),
            "R": slider(0.1, 0.01, 2.0, 0.01, "R (× I)"),
            "Hp": int_slider(5, 2, 10, "Hp"),
            "soft": checkbox(False, "soft output constraints"),
        }
        super().__init__(controls, nrows=1, ncols=2, figsize=(plots.WIDTH, 5.2),
                         gridspec_kw={"width_ratios": [1.15, 1]})
        # legends under the axes; a fixed layout: constrained layout would double the drawing time
        fixed_layout(self.fig, self.axes, left=0.08, right=0.985, bottom=0.30, top=0.94,
                     wspace=0.28)
        self.last = None

    def settings_for(self, u_max, du_max, y_min, y_max, Q, R, Hp, soft):
        """The :class:`MPCSettings` of one control setting (a ValueError if y_min > y_max).

        Parameters
        ----------
        u_max, du_max : float
            Symmetric bounds ``|u| ≤ u_max`` (8) and ``|Δu| ≤ du_max`` (10).
        y_min, y_max : float
            Output bounds (9).
        Q, R : float
            The weights of eq. (7), times the identity.
        Hp : int
            Prediction horizon (``Hu = 2``).
        soft : bool
            Soft output constraints.

        Returns
        -------
        MPCSettings
        """
        return default_plane_settings(Hp=int(Hp), Q=Q, R=R, u_min=-u_max, u_max=u_max,
                                      du_min=-du_max, du_max=du_max, y_min=y_min, y_max=y_max,
                                      soft_output=bool(soft))

    def draw(self, u_max, du_max, y_min, y_max, Q, R, Hp, soft):
        ax, ax2 = self.axes
        if y_min > y_max:
            for a in self.axes:
                a.text(0.5, 0.5, f"y_min = {y_min:g} is above y_max = {y_max:g}:\n"
                       "MPCSettings refuses it (ValueError)", ha="center", va="center",
                       transform=a.transAxes)
            self._labels(ax, ax2)
            self.last = None
            return f"<b>no QP</b>: y_min={y_min:g} > y_max={y_max:g} is rejected by MPCSettings."
        sol = self.cached(self._solution, u_max, du_max, y_min, y_max, Q, R, Hp, soft)
        self.last = sol
        self._draw_plane(ax, sol)
        self._draw_outputs(ax2, sol)
        self._labels(ax, ax2)
        st = sol.step
        got = (f"ΔU* = ({st.dU[0]:.4f}, {st.dU[1]:.4f})" if st.ok
               else "no solution: input held, Δu(k) = 0")
        chk = ("—" if sol.dU_check is None else
               f"({sol.dU_check[0]:.4f}, {sol.dU_check[1]:.4f})")
        agree = "" if np.isnan(sol.agreement) else f"; max difference {sol.agreement:.1e}"
        other = "".join(f"<br>backend {n}: status {r.status}, max |ΔU difference| to cvxpy "
                        f"{sol.backend_difference(n):.1e}" for n, r in sol.others.items())
        return (f"cvxpy status <b>{st.status}</b>: {got}; u(k) = {st.u:.4f}; largest slack "
                f"{st.slack:.3g}.<br>Independent check ({sol.check_name}):<br>ΔU = {chk}{agree}."
                f"<br>Hard QP feasible: {sol.hard_feasible}. "
                f"Active: {', '.join(sol.active) or 'none'}."
                f"{other}")

    def _solution(self, u_max, du_max, y_min, y_max, Q, R, Hp, soft):
        s = self.settings_for(u_max, du_max, y_min, y_max, Q, R, Hp, soft)
        return plane_solution(self.model, s, self.x, self.u_prev, self.reference)

    def _view(self, sol):
        pts = [sol.dU_unconstrained, sol.step.dU]
        du = sol.settings.du_max or 1.0
        half = 1.3 * max([du] + [float(np.max(np.abs(p))) for p in pts])
        return (-half, half, -half, half)

    def _draw_plane(self, ax, sol):
        box = self._view(sol)
        x0, x1, y0, y1 = box
        g = np.linspace(x0, x1, 121)
        Z1, Z2 = np.meshgrid(g, np.linspace(y0, y1, 121))
        Zs = np.stack([Z1.ravel(), Z2.ravel()], axis=1)
        P, q = sol.data.P[:2, :2], sol.data.q[:2]
        V = 0.5 * np.einsum("ni,ij,nj->n", Zs, P, Zs) + Zs @ q + sol.data.const
        zu = sol.dU_unconstrained
        Vmin = float(0.5 * zu @ P @ zu + q @ zu + sol.data.const)
        levels = Vmin + (V.max() - Vmin) * np.geomspace(1e-3, 1.0, 12)
        ax.contour(Z1, Z2, V.reshape(Z1.shape), levels=levels, colors="0.55", linewidths=0.7)
        poly = feasible_polygon(sol.A, sol.b, (10 * x0, 10 * x1, 10 * y0, 10 * y1))
        if len(poly):
            ax.fill(poly[:, 0], poly[:, 1], color="C2", alpha=0.18, label="feasible set of (11)")
        else:
            ax.text(0.5, 0.93, "feasible set of (11) is EMPTY", transform=ax.transAxes,
                    ha="center", color="C3", fontweight="bold",
                    bbox={"facecolor": "white", "edgecolor": "C3"})
        named = set()
        for a, beta, lab in zip(sol.A, sol.b, sol.labels):
            col = _KIND_COLOURS[lab[0]]
            name = None if lab[0] in named else _KIND_NAMES[lab[0]]
            named.add(lab[0])
            if abs(a[1]) > 1e-12 * max(1.0, abs(a[0])):
                ax.plot(g, (beta - a[0] * g) / a[1], color=col, lw=0.9, alpha=0.8, label=name)
            elif abs(a[0]) > 0:
                ax.axvline(beta / a[0], color=col, lw=0.9, alpha=0.8, label=name)
        ax.plot(*zu, "k+", ms=12, mew=2, label="unconstrained optimum")
        st = sol.step
        if st.ok:
            ax.plot(*st.dU, "o", color="C1", ms=9, label="NMPC (cvxpy) optimum")
        else:
            ax.plot(0, 0, "x", color="C3", ms=10, mew=2, label=f"{st.status}: ΔU = 0 (held)")
        if sol.dU_check is not None:
            ax.plot(*sol.dU_check[:2], ".", color="k", ms=5, label="independent check")
        ax.plot([], [], color="0.55", lw=0.7, label="cost contours of (7)")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_title(r"the $\Delta U$ plane: cost and constraints (11)")
        _below(ax, ncol=2)

    def _draw_outputs(self, ax, sol):
        s, pred, st = sol.settings, sol.prediction, sol.step
        j = np.arange(1, s.Hp + 1)
        ax.plot(j, pred.CPsi, ":", color="0.5", label=r"$C\Psi$ ($\Delta U = 0$)")
        if st.ok:
            ax.plot(j, pred.outputs(st.dU), "C1-o", ms=4, label=r"predicted $y$ at $\Delta U^*$")
        ax.axhline(self.reference, **plots.REFERENCE, label="reference $r$")
        label = "$y$ bounds (9)"
        for v in (s.y_min, s.y_max):
            if v is not None:
                ax.axhline(v, color=_KIND_COLOURS["y"], ls="--", lw=0.9, label=label)
                label = None
        ax.set_title("predicted outputs (6) and the $y$ bounds")
        _below(ax, ncol=2)

    @staticmethod
    def _labels(ax, ax2):
        ax.set_xlabel(r"$\Delta u(k)$")
        ax.set_ylabel(r"$\Delta u(k+1)$")
        ax2.set_xlabel("horizon step $j$")
        ax2.set_ylabel("predicted output $y(k+j)$")
        plots.integer_ticks(ax2, "x")


def _below(ax, ncol):
    """The axes' legend under its tick labels and x label."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=ncol, borderaxespad=0.0)
