"""Notebook 02's dashboard: the QP (7) subject to (11) in the ΔU plane (Hu = 2).

:func:`plane_solution` builds everything the picture needs from the package — the
prediction (5)-(6), the explicit matrices of (7) and (11)
(:func:`~nmpc_teach.qp.qp_matrices`), the unconstrained optimum, the constrained optimum
of :class:`~nmpc_teach.NMPC` (cvxpy) and an independent solution of the same explicit
QP (:func:`~nmpc_teach.qp.solve_qp_enumeration` for the hard QP, DAQP for the soft one)
— and :class:`QPPlaneDashboard` draws it: the feasible polygon ``A ΔU ≤ b``, every
constraint line, the cost contours and the optima. :func:`plot_closed_loop` draws a
receding-horizon run of :func:`~nmpc_teach.simulate` with its bounds.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import ipywidgets as widgets
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..controller import BACKENDS, NMPC, StepResult
from ..fastqp import DAQP_PRIMAL_TOL
from ..fastqp import solve_daqp as _solve_daqp
from ..predictor import Prediction
from ..qp import QPData, qp_matrices, solve_qp_enumeration, stacked_constraints
from ..settings import MPCSettings
from ..systems import double_integrator
from . import Dashboard, int_slider, slider
from .predictor import fixed_layout

__all__ = ["constraint_labels", "feasible_polygon", "PlaneSolution", "plane_solution",
           "solve_daqp", "QPPlaneDashboard", "available_backends", "make_controller",
           "plot_closed_loop", "default_plane_settings", "figure_image"]


def _side_labels(n, lo, hi, fmt):
    labels = []
    for i in range(n):
        if lo is not None:
            labels.append(fmt(i, "≥", lo))
        if hi is not None:
            labels.append(fmt(i, "≤", hi))
    return labels                      # per element: lower bound, then upper bound


def constraint_labels(settings: MPCSettings):
    """A label for every row of the stacked inequality (11), in its order.

    The rows are (8) on ``u(k) ... u(k+Hu−1)``, then (9) on ``y(k+1) ... y(k+Hp)``, then
    (10) on ``Δu(k) ... Δu(k+Hu−1)``, each element's lower bound before its upper one
    (:func:`nmpc_teach.qp.stacked_constraints`).

    Parameters
    ----------
    settings : MPCSettings
        Horizons and bounds.

    Returns
    -------
    list of str
        E.g. ``"u(k+0) ≤ 1"``, ``"y(k+1) ≥ -1"``, ``"Δu(k+1) ≤ 0.8"``.
    """
    s = settings
    u = _side_labels(s.Hu, s.u_min, s.u_max, lambda i, op, v: f"u(k+{i}) {op} {v:g}")
    y = _side_labels(s.Hp, s.y_min, s.y_max, lambda i, op, v: f"y(k+{i + 1}) {op} {v:g}")
    du = _side_labels(s.Hu, s.du_min, s.du_max, lambda i, op, v: f"Δu(k+{i}) {op} {v:g}")
    return u + y + du


def feasible_polygon(A, b, box):
    """The polygon ``{z ∈ R² : A z ≤ b}`` clipped to a box, by successive half-planes.

    Parameters
    ----------
    A : ndarray (r, 2)
        The inequality rows.
    b : ndarray (r,)
        Their right-hand sides.
    box : tuple (xmin, xmax, ymin, ymax)
        The clipping box.

    Returns
    -------
    ndarray (n, 2)
        The vertices in order (counter-clockwise); ``n = 0`` when the set is empty
        inside the box.
    """
    A = np.asarray(A, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1)
    if A.shape[0] != b.size:
        raise ValueError(f"A has {A.shape[0]} rows but b has {b.size} entries")
    x0, x1, y0, y1 = (float(v) for v in box)
    if not (x0 < x1 and y0 < y1):
        raise ValueError(f"box must satisfy xmin < xmax and ymin < ymax, got {box!r}")
    poly = [np.array(p) for p in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
    for a, beta in zip(A, b):
        if not poly:
            break
        out = []
        vals = [float(a @ p - beta) for p in poly]
        for i, p in enumerate(poly):
            q, vp, vq = poly[(i + 1) % len(poly)], vals[i], vals[(i + 1) % len(poly)]
            if vp <= 0:
                out.append(p)
            if (vp < 0 < vq) or (vq < 0 < vp):
                out.append(p + (q - p) * (vp / (vp - vq)))
        poly = out
    return np.array(poly).reshape(-1, 2)


def solve_daqp(data: QPData, primal_tol=DAQP_PRIMAL_TOL):
    """Solve the explicit QP ``min ½z'Pz + q'z, Az ≤ b`` with DAQP (an active-set solver).

    A thin wrapper of :func:`nmpc_teach.fastqp.solve_daqp` (which also checks the point
    against the constraints) for a :class:`~nmpc_teach.qp.QPData`.

    Parameters
    ----------
    data : QPData
        The QP of :func:`~nmpc_teach.qp.qp_matrices`.
    primal_tol : float
        DAQP's primal tolerance, tightened from its default 1e-6 (see the design notes).

    Returns
    -------
    ndarray or None
        The minimiser, or None unless DAQP reports success.
    """
    z, _ = _solve_daqp(data.P, data.q, data.A, data.b, primal_tol=primal_tol)
    return z


def available_backends():
    """The QP backends of :class:`~nmpc_teach.NMPC` (:data:`nmpc_teach.controller.BACKENDS`)."""
    return BACKENDS


def make_controller(model, settings, backend="cvxpy"):
    """``NMPC(model, settings)`` solved by ``backend`` (one of :func:`available_backends`).

    Parameters
    ----------
    model : Model
        The prediction model.
    settings : MPCSettings
        The controller's settings.
    backend : str
        One of :func:`available_backends`.

    Returns
    -------
    NMPC
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    return NMPC(model, settings, backend=backend)


@dataclass(frozen=True)
class PlaneSolution:
    """Everything :class:`QPPlaneDashboard` draws, for one setting.

    Attributes
    ----------
    settings : MPCSettings
        The settings solved for.
    prediction : Prediction
        ``Ψ``, ``Ω`` of eq. (5)-(6) at the state.
    data : QPData
        The explicit QP (7) + (11) (with slacks when ``soft_output``).
    A, b : ndarray
        The hard stacked inequality (11), ``A ΔU ≤ b``.
    labels : list of str
        :func:`constraint_labels`.
    dU_unconstrained : ndarray (2,)
        ``−H⁻¹c``, the minimiser of (7) without constraints.
    step : StepResult
        :meth:`NMPC.step` with cvxpy.
    dU_check : ndarray or None
        The independent solution: enumeration of the hard QP, or DAQP on the soft one.
    check_name : str
        How ``dU_check`` was computed.
    active : list of str
        The labels of the rows of (11) active at the cvxpy optimum (within 1e-7).
    hard_feasible : bool
        Whether the hard QP has a solution (by enumeration).
    others : dict of str to StepResult
        The same step solved by the controller's other backends (e.g. ``"daqp"``).
    """

    settings: MPCSettings
    prediction: Prediction
    data: QPData
    A: np.ndarray
    b: np.ndarray
    labels: list
    dU_unconstrained: np.ndarray
    step: StepResult
    dU_check: np.ndarray | None
    check_name: str
    active: list
    hard_feasible: bool
    others: dict

    def backend_difference(self, name):
        """``max |ΔU_cvxpy − ΔU_name|`` for another backend (NaN if either failed, 0 if both
        failed: then both held the input).

        Parameters
        ----------
        name : str
            A key of ``others`` (a backend of :func:`available_backends`).

        Returns
        -------
        float
        """
        other = self.others[name]
        if not self.step.ok and not other.ok:
            return 0.0
        if self.step.ok != other.ok:
            return float("nan")
        return float(np.max(np.abs(self.step.dU - other.dU)))

    @property
    def agreement(self):
        """``max |ΔU_cvxpy − ΔU_check|`` (NaN when either is missing)."""
        if self.dU_check is None or not self.step.ok:
            return float("nan")
        return float(np.max(np.abs(self.step.dU - self.dU_check[:self.settings.Hu])))


def plane_solution(model, settings: MPCSettings, x, u_prev, reference, controller=None,
                   compare_backends=True):
    """Solve the QP of Section II at one state in every way notebook 02 compares.

    Parameters
    ----------
    model : Model
        The prediction model.
    settings : MPCSettings
        Must have ``Hu = 2`` for the plane picture (any Hu works here).
    x : array_like (m,)
        The state ``x(k)``.
    u_prev : float
        ``u(k−1)``.
    reference : float or array_like (Hp,)
        ``r(k+1) ... r(k+Hp)``; a float is held over the horizon.
    controller : NMPC, optional
        A controller built for these settings, solving with cvxpy (built here when
        omitted).
    compare_backends : bool
        Also solve the step with every other backend of :func:`available_backends`.

    Returns
    -------
    PlaneSolution
    """
    s = settings
    ctrl = make_controller(model, s, "cvxpy") if controller is None else controller
    ref = ctrl.reference_vector(reference)
    step = ctrl.step(x, u_prev, ref)
    others = {}
    if compare_backends:
        for name in available_backends():
            if name != "cvxpy":
                others[name] = make_controller(model, s, name).step(x, u_prev, ref)
    pred = step.prediction if step.prediction is not None else ctrl.predict(x, u_prev)
    data = qp_matrices(s, pred, u_prev, ref)
    hard = qp_matrices(s.replace(soft_output=False), pred, u_prev, ref)
    A, b = stacked_constraints(s, pred, u_prev)
    H2, q2 = hard.P, hard.q
    z_unc = -np.linalg.solve(H2, q2)
    z_hard, _ = solve_qp_enumeration(H2, q2, hard.A, hard.b)
    if s.soft_output and s.has_output_bounds:
        z_chk, name = solve_daqp(data), "DAQP on the explicit soft QP"
    else:
        z_chk, name = z_hard, "enumeration of active sets (qp.solve_qp_enumeration)"
    active = []
    if step.ok and A.size:
        slack = A @ step.dU - b
        active = [lab for lab, v in zip(constraint_labels(s), slack) if v > -1e-7]
    return PlaneSolution(s, pred, data, A, b, constraint_labels(s), z_unc, step, z_chk, name,
                         active, z_hard is not None, others)


def default_plane_settings(Hp=5, **changes):
    """The settings the dashboard starts from (Hu = 2; bounds on u, Δu and y).

    Parameters
    ----------
    Hp : int
        Prediction horizon.
    **changes
        Any other field of :class:`~nmpc_teach.MPCSettings`, replacing the default.

    Returns
    -------
    MPCSettings
    """
    base = dict(Hp=Hp, Hu=2, Q=1.0, R=0.1, u_min=-1.0, u_max=1.0, du_min=-0.8, du_max=0.8,
                y_min=-1.0, y_max=1.2)
    base.update(changes)
    return MPCSettings(**base)


_KIND_COLOURS = {"u": "C0", "y": "C3", "Δ": "C2"}


class QPPlaneDashboard(Dashboard):
    """The ΔU plane of the QP (7) + (11) for ``Hu = 2``.

    Parameters
    ----------
    model : Model, optional
        Default: :func:`~nmpc_teach.systems.double_integrator` with ``ts = 0.5``.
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
            "y_min": slider(-1.0, -2.0, 0.5, 0.05, "y_min"),
            "y_max": slider(1.2, 0.0, 3.0, 0.05, "y_max"),
            "Q": slider(1.0, 0.1, 10.0, 0.1, "Q (× I)"),
            "R": slider(0.1, 0.01, 2.0, 0.01, "R (× I)"),
            "Hp": int_slider(5, 2, 10, "Hp"),
            "soft": widgets.Checkbox(value=False, description="soft output constraints"),
        }
        super().__init__(controls, nrows=1, ncols=2, figsize=(10, 4.2),
                         gridspec_kw={"width_ratios": [1.25, 1]})
        fixed_layout(self.fig, self.axes, left=0.07, right=0.98, bottom=0.12, top=0.92, wspace=0.25)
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
            self.last = None
            return f"<b>no QP</b>: y_min={y_min:g} > y_max={y_max:g} is rejected by MPCSettings."
        s = self.settings_for(u_max, du_max, y_min, y_max, Q, R, Hp, soft)
        sol = plane_solution(self.model, s, self.x, self.u_prev, self.reference)
        self.last = sol
        self._draw_plane(ax, sol)
        self._draw_outputs(ax2, sol)
        st = sol.step
        got = (f"ΔU* = ({st.dU[0]:.4f}, {st.dU[1]:.4f})" if st.ok
               else "no solution: input held, Δu(k) = 0")
        chk = ("—" if sol.dU_check is None else
               f"({sol.dU_check[0]:.4f}, {sol.dU_check[1]:.4f})")
        agree = "" if np.isnan(sol.agreement) else f"; max difference {sol.agreement:.1e}"
        other = "".join(f"<br>backend {n}: status {r.status}, max |ΔU difference| to cvxpy "
                        f"{sol.backend_difference(n):.1e}" for n, r in sol.others.items())
        return (f"cvxpy status <b>{st.status}</b>: {got}; u(k) = {st.u:.4f}; largest slack "
                f"{st.slack:.3g}.<br>Check by {sol.check_name}: {chk}{agree}. "
                f"Hard QP feasible: {sol.hard_feasible}. Active: {', '.join(sol.active) or 'none'}."
                f"{other}")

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
        for a, beta, lab in zip(sol.A, sol.b, sol.labels):
            col = _KIND_COLOURS[lab[0]]
            if abs(a[1]) > 1e-12 * max(1.0, abs(a[0])):
                ax.plot(g, (beta - a[0] * g) / a[1], color=col, lw=0.8, alpha=0.7)
            elif abs(a[0]) > 0:
                ax.axvline(beta / a[0], color=col, lw=0.8, alpha=0.7)
        ax.plot(*zu, "k+", ms=12, mew=2, label="unconstrained optimum")
        st = sol.step
        if st.ok:
            ax.plot(*st.dU, "o", color="C1", ms=9, label="NMPC (cvxpy) optimum")
        else:
            ax.plot(0, 0, "x", color="C3", ms=10, mew=2, label=f"{st.status}: ΔU = 0 (held)")
        if sol.dU_check is not None:
            ax.plot(*sol.dU_check[:2], ".", color="k", ms=5, label="independent check")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_xlabel("Δu(k)")
        ax.set_ylabel("Δu(k+1)")
        ax.set_title("ΔU plane: blue u, green Δu, red y constraints", fontsize=10)
        ax.legend(fontsize=7, loc="lower left")

    def _draw_outputs(self, ax, sol):
        s, pred, st = sol.settings, sol.prediction, sol.step
        j = np.arange(1, s.Hp + 1)
        ax.plot(j, pred.CPsi, ":", color="0.5", label="CΨ (ΔU = 0)")
        if st.ok:
            ax.plot(j, pred.outputs(st.dU), "C1-o", ms=4, label="predicted y at ΔU*")
        ax.axhline(self.reference, color="k", lw=0.8, label="reference")
        for v in (s.y_min, s.y_max):
            if v is not None:
                ax.axhline(v, color="C3", ls="--", lw=0.8)
        ax.set_xlabel("step j")
        ax.set_ylabel("y(k+j)")
        ax.set_title("predicted outputs (6) and the y bounds", fontsize=10)
        ax.legend(fontsize=7)


def plot_closed_loop(result, settings: MPCSettings, title=""):
    """Output, input and input rate of a run of :func:`~nmpc_teach.simulate`, with bounds.

    Parameters
    ----------
    result : SimulationResult
        The run.
    settings : MPCSettings
        For the bounds drawn as dashed lines.
    title : str
        The figure's title (none when empty).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(10, 5.5), layout="constrained")
    FigureCanvasAgg(fig)
    axs = fig.subplots(3, 1, sharex=True)
    k = np.arange(result.y.size)
    rows = ((result.y, "y", settings.y_min, settings.y_max),
            (result.u, "u", settings.u_min, settings.u_max),
            (result.du, "Δu", settings.du_min, settings.du_max))
    for ax, (sig, name, lo, hi) in zip(axs, rows):
        ax.step(k, sig, where="post", color="C0", label=name)
        for v in (lo, hi):
            if v is not None:
                ax.axhline(v, color="C3", ls="--", lw=0.8)
        ax.set_ylabel(name)
    axs[0].plot(k, result.r, "k:", label="r")
    bad = ~result.ok
    if bad.any():
        axs[0].plot(k[bad], result.y[bad], "rx", label="QP not solved (input held)")
    axs[0].legend(fontsize=8)
    axs[-1].set_xlabel("step k")
    if title:
        axs[0].set_title(title, fontsize=10)
    return fig


def figure_image(fig, dpi=90):
    """A matplotlib figure as an ``IPython.display.Image`` (PNG), whatever the backend.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    dpi : int
        Resolution of the PNG.

    Returns
    -------
    IPython.display.Image
    """
    from IPython.display import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return Image(data=buf.getvalue(), format="png")
