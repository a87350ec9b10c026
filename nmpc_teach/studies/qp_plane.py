"""Notebook 02's experiments: the QP (7) subject to (11), solved every way the notebook
compares, and its receding-horizon run.

:func:`plane_solution` builds everything the ΔU-plane picture needs from the package — the
prediction (5)-(6), the explicit matrices of (7) and (11)
(:func:`~nmpc_teach.qp.qp_matrices`), the unconstrained optimum, the constrained optimum
of :class:`~nmpc_teach.NMPC` (cvxpy) and an independent solution of the same explicit
QP (:func:`~nmpc_teach.enumeration.solve_qp_enumeration` for the hard QP,
:func:`~nmpc_teach.controllers.fastqp.solve_daqp` for the soft one). :func:`feasible_polygon` is the
set ``A ΔU ≤ b`` in the plane, :func:`constraint_labels` names each row of (11) and
:func:`constraint_table` lists them. :func:`plot_closed_loop` draws a receding-horizon run
of :func:`~nmpc_teach.simulate` with its bounds, :func:`closed_loop_table` measures runs and
:func:`steps_table` lists single steps solved in different ways side by side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..controllers import NMPC, StepResult
from ..controllers.nmpc import BACKENDS
from ..exercises import as_labels
from ..controllers.fastqp import solve_daqp
from ..predictor import Prediction
from ..enumeration import solve_qp_enumeration
from ..qp import QPData, constraint_rows, qp_matrices, stacked_constraints
from ..settings import MPCSettings
from . import plots

__all__ = ["constraint_labels", "constraint_table", "feasible_polygon", "PlaneSolution",
           "plane_solution", "available_backends", "make_controller", "default_plane_settings",
           "plot_closed_loop", "closed_loop_table", "steps_table", "check_active_rows"]


def _step(i):
    """``k`` for ``i = 0``, else ``k+i``: the step a label names."""
    return "k" if i == 0 else f"k+{i}"


def constraint_labels(settings: MPCSettings):
    """A label for every row of the stacked inequality (11), in its order.

    The rows are (8) on ``u(k) ... u(k+Hu−1)``, then (9) on ``y(k+1) ... y(k+Hp)``, then
    (10) on ``Δu(k) ... Δu(k+Hu−1)``, each element's lower bound before its upper one: the
    row metadata of :func:`nmpc_teach.qp.constraint_rows`, the order of
    :func:`nmpc_teach.qp.stacked_constraints` (a channel is numbered, ``u_2(k)``, with several).

    Parameters
    ----------
    settings : MPCSettings
        Horizons and bounds.

    Returns
    -------
    list of str
        E.g. ``"u(k) ≤ 1"``, ``"y(k+1) ≥ -1"``, ``"Δu(k+1) ≤ 0.8"`` (step ``k`` itself is
        written ``k``, not ``k+0``).
    """
    several = {"u": settings.nu > 1, "du": settings.nu > 1, "y": settings.ny > 1}
    names = {"u": "u", "du": "Δu", "y": "y"}
    return [f"{names[r.signal]}{f'_{r.channel + 1}' if several[r.signal] else ''}({_step(r.step)}) "
            f"{'≤' if r.side == 'upper' else '≥'} {r.bound:g}" for r in constraint_rows(settings)]


def constraint_table(settings: MPCSettings, prediction: Prediction, u_prev):
    """The stacked inequality (11), ``A ΔU ≤ b``, one row per constraint with its label.

    Parameters
    ----------
    settings : MPCSettings
        Horizons and bounds.
    prediction : Prediction
        ``Ψ``, ``Ω`` of eq. (5)-(6) at the state.
    u_prev : float
        ``u(k−1)``.

    Returns
    -------
    pandas.DataFrame
        Indexed by :func:`constraint_labels`; the coefficients of ``Δu(k+i)`` (the row of
        ``A``) and the right-hand side ``b``.
    """
    A, b = stacked_constraints(settings, prediction, u_prev)
    cols = {f"coefficient of Δu({_step(i)})": A[:, i] + 0.0 for i in range(A.shape[1])}
    df = pd.DataFrame({**cols, "b (right-hand side)": b}, index=constraint_labels(settings))
    return df.rename_axis("row of (11)")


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


def available_backends():
    """The QP backends of :class:`~nmpc_teach.NMPC`.

    The tuple :data:`nmpc_teach.controllers.nmpc.BACKENDS`.
    """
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
    """Everything notebook 02's ΔU-plane dashboard draws, for one setting.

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
        z_chk, name = solve_daqp(data.P, data.q, data.A, data.b)[0], "DAQP on the explicit soft QP"
    else:
        z_chk, name = z_hard, "enumeration of active sets (enumeration.solve_qp_enumeration)"
    active = []
    if step.ok and A.size:
        slack = A @ step.dU - b
        active = [lab for lab, v in zip(constraint_labels(s), slack) if v > -1e-7]
    return PlaneSolution(s, pred, data, A, b, constraint_labels(s), z_unc, step, z_chk, name,
                         active, z_hard is not None, others)


_KINDS = {"u": "an input bound (8)", "y": "an output bound (9)", "d": "a rate bound (10)"}


def check_active_rows(model, settings: MPCSettings, x, u_prev, reference, answer):
    """Are ``answer``'s labels the rows of (11) active at the constrained optimum?

    The check of notebook 02's exercise 1, which keeps the active set out of the notebook's
    cell: the message names the answer's labels that are not active rows and counts the
    active rows the answer misses, by kind (input, output or rate bound), never naming them.

    Parameters
    ----------
    model : Model
        The prediction model.
    settings : MPCSettings
        Horizons and bounds.
    x : array_like (m,)
        The state ``x(k)``.
    u_prev : float
        ``u(k−1)``.
    reference : float or array_like (Hp,)
        ``r(k+1) ... r(k+Hp)``.
    answer : list of str or str
        The labels, as :func:`nmpc_teach.exercises.as_labels` reads them (``<=`` for ``≤``,
        ``du`` for ``Δu``, spaces ignored).

    Returns
    -------
    ok : bool
        True when the labels are exactly the active rows.
    message : str
        What is off ("" when ok).

    Raises
    ------
    nmpc_teach.exercises.Off
        When ``answer`` is not a list of strings (or one comma-separated string).
    """
    mine = as_labels(answer, "my_active")
    given = answer.split(",") if isinstance(answer, str) else list(answer)
    active = set(as_labels(plane_solution(model, settings, x, u_prev, reference,
                                          compare_backends=False).active))
    extra = [str(g).strip() for g in given if as_labels([g])[0] not in active]
    missing = sorted(active - set(mine))
    parts = []
    if extra:
        parts.append("not active at the optimum: " + ", ".join(extra))
    if missing:
        kinds = ", ".join(sorted({_KINDS.get(label[0], "a bound") for label in missing}))
        parts.append(f"{len(missing)} active row{'s' if len(missing) > 1 else ''} "
                     f"missing ({kinds})")
    return not parts, "; ".join(parts)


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


@plots.styled
def plot_closed_loop(result, settings: MPCSettings, title=""):
    """Output, input and input move of a run of :func:`~nmpc_teach.simulate`, with bounds.

    The teaching systems are dimensionless; the three panels share the step axis and each
    has its legend to its right. A run with several inputs or outputs is drawn by
    :meth:`~nmpc_teach.SimulationResult.plot` (one panel per channel, in this style).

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
    if result.y.ndim == 2 or result.u.ndim == 2:        # several channels: the run's own figure
        return result.plot(settings, title=title)
    fig, axs = plots.new_figure((plots.WIDTH, 5.5), 3, 1, sharex=True)
    k = np.arange(result.y.size)
    rows = ((result.y, "y", "output $y$", settings.y_min, settings.y_max),
            (result.u, "u", "input $u$", settings.u_min, settings.u_max),
            (result.du, r"\Delta u", r"move $\Delta u$", settings.du_min, settings.du_max))
    axs[0].step(k, result.r, where="post", **plots.REFERENCE, label="reference $r$")
    for ax, (sig, sym, name, lo, hi) in zip(axs, rows):
        ax.step(k, sig, where="post", color="C0", label=f"${sym}$")
        label = _bounds_label(sym, lo, hi)
        for v in (lo, hi):
            if v is not None:
                ax.axhline(v, **plots.BOUND, label=label)
                label = None
        ax.set_ylabel(name)
        plots.integer_ticks(ax, "x")
    bad = ~result.ok
    if bad.any():
        axs[0].plot(k[bad], result.y[bad], "x", color="C1", label="QP not solved (input held)")
    for ax in axs:
        plots.legend_outside(ax)
    axs[-1].set_xlabel("step $k$")
    if title:
        axs[0].set_title(title)
    return fig


def _bounds_label(sym, lo, hi):
    parts = (([f"{lo:g}"] if lo is not None else []) + [sym]
             + ([f"{hi:g}"] if hi is not None else []))
    return "bounds $" + r" \leq ".join(parts) + "$"


def closed_loop_table(results, y_bounds):
    """Metrics of receding-horizon runs, one row per run.

    Parameters
    ----------
    results : dict of str to SimulationResult
        Run name -> the run of :func:`~nmpc_teach.simulate`.
    y_bounds : tuple of float
        ``(y_min, y_max)``: the band whose violation is measured in every run.

    Returns
    -------
    pandas.DataFrame
        Per run: the RMS tracking error, the largest ``|u|`` and ``|Δu|``, how far ``y``
        leaves the band and the number of steps whose QP was not solved.
    """
    lo, hi = y_bounds
    rows = {name: {"RMS(y − r)": r.rms_error(),
                   "max |u|": float(np.abs(r.u).max()),
                   "max |Δu|": float(np.abs(r.du).max()),
                   f"y outside [{lo:g}, {hi:g}] by": r.violation(lo, hi, "y"),
                   "steps not solved": int(np.sum(~r.ok))}
            for name, r in results.items()}
    return pd.DataFrame.from_dict(rows, orient="index").rename_axis("run")


def steps_table(steps, u_prev, compare_to=None):
    """One QP step solved in several ways, one row per way: status, input and moves.

    Parameters
    ----------
    steps : dict of str to StepResult or array_like
        Name -> a controller's :class:`~nmpc_teach.controllers.base.StepResult`, or a bare
        ``ΔU`` (for example from :func:`~nmpc_teach.enumeration.solve_qp_enumeration`; ``None``: no
        solution).
    u_prev : float
        ``u(k−1)``, to give ``u(k)`` of a bare ``ΔU``.
    compare_to : str, optional
        A key of ``steps``: add the column ``max |ΔU − ΔU_<name>|``.

    Returns
    -------
    pandas.DataFrame
        Per way: the status, whether ``u(k)`` comes from a converged solution, ``u(k)``,
        each move ``Δu(k+i)`` and the largest output-constraint slack (0 for hard
        constraints, NaN for a bare ``ΔU``).
    """
    if compare_to is not None and compare_to not in steps:
        raise ValueError(f"compare_to={compare_to!r} is not one of {list(steps)}")

    def parts(v):
        if isinstance(v, StepResult):
            return v.status, bool(v.ok), float(v.u), np.asarray(v.dU, float), float(v.slack)
        if v is None:
            return "no solution", False, float("nan"), None, float("nan")
        dU = np.asarray(v, float)
        return "solved", True, float(u_prev) + float(dU[0]), dU, float("nan")

    got = {name: parts(v) for name, v in steps.items()}
    rows = {}
    for name, (status, ok, u, dU, slack) in got.items():
        row = {"status": status, "ok": ok, "u(k)": u}
        row.update({f"Δu({_step(i)})": float(d) for i, d in enumerate([] if dU is None else dU)})
        row["largest slack ε"] = slack
        if compare_to is not None:
            ref = got[compare_to][3]
            row[f"max |ΔU − ΔU {compare_to}|"] = (float(np.max(np.abs(dU - ref)))
                                                  if dU is not None and ref is not None
                                                  else float("nan"))
        rows[name] = row
    return pd.DataFrame.from_dict(rows, orient="index").rename_axis("solved by")
