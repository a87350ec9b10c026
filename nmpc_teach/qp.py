"""The problem of Section II, defined once: cost (7), ranges (8)-(10), the soft outputs.

Every solver path of the collection takes its data from this module, for any number of
inputs and outputs (one of each is the case ``nu = ny = 1``):

* :func:`objective` is ``V(k)`` itself — the one cost that every controller reports and
  that the exact NMPC minimises (it evaluates on numpy arrays and on CasADi symbols);
* :func:`range_rows` is the constraint set, the ranges (8)-(10) as two-sided rows in ΔU
  (:meth:`RangeRows.violation` measures a plan against it);
* :func:`quadratic_terms` and :func:`hessian_gradient` are eq. (7) expanded:
  ``P = 2(CΩ)'Q(CΩ) + 2R``, ``q = 2(CΩ)'Q(CΨ − Υ)``;
* :class:`DenseQP` puts them together as dense matrices in two-sided form for DAQP
  (:class:`nmpc_teach.controllers.fastqp.FastQP`), built once per settings;
* :func:`qp_matrices` writes the same problem in the paper's one-sided form (11),
  ``A z ≤ b``; :func:`stacked_constraints` is (11) itself, :func:`constraint_rows` says
  what each of its rows bounds, and :func:`range_matrices` gives the paper's printed ``E``,
  ``F``, ``G``.

Who takes what: :class:`nmpc_teach.NMPC` writes its readable cvxpy problem from
:func:`range_rows` (its DAQP path from :class:`DenseQP`); :class:`~nmpc_teach.controllers.FullNMPC`
and :class:`~nmpc_teach.controllers.LinearMPC` their constraints from :func:`range_rows` and
their cost from :func:`objective`; :func:`nmpc_teach.analysis.unconstrained_gain` its Hessian
from :func:`quadratic_terms`; notebook 02's row labels from :func:`constraint_rows`. The
exact enumeration solver that checks :func:`qp_matrices` on small horizons lives in
:mod:`nmpc_teach.enumeration` (``qp.solve_qp_enumeration`` is the same function). The tests
check the cvxpy problem against a SISO problem written by hand, bound by bound
(``tests/textbook_qp.py``), and DAQP against cvxpy (``tests/test_controllers_fastqp.py``).

The problem, with every symbol, is written out in :class:`~nmpc_teach.MPCSettings`
(``help(nmpc_teach.MPCSettings)``), whose fields are its horizons, weights and bounds.

A note on scaling: the paper divides each range row by its bound
(``∓ΔU/Δu_min ± 1 ≤ 0``), which fails for a bound of zero. Here each row is written as
``-ΔU + Δu_min ≤ 0`` and ``ΔU − Δu_max ≤ 0``: the same set, each row multiplied by a
positive number.

Several inputs and outputs (``settings.nu``, ``ny``): ΔU ``(nu·Hu)``, Y and Υ ``(ny·Hp)`` stack
time-major, 𝓛 becomes ``𝓛 ⊗ I_nu``, bounds are tiled per channel, one slack per output and step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import as_input, as_scalar
from .enumeration import solve_qp_enumeration  # noqa: F401  (kept here for notebook 02)
from .predictor import Prediction, stacked_reference
from .settings import MPCSettings, psd_factor

__all__ = ["objective", "RangeRows", "range_rows", "quadratic_terms", "hessian_gradient",
           "TwoSidedQP", "DenseQP", "RangeMatrices", "range_matrices", "ConstraintRow",
           "constraint_rows", "stacked_constraints", "qp_matrices", "QPData", "qp_cost",
           "psd_factor"]


def objective(settings: MPCSettings, y_pred, reference, dU, eps=None):
    """``V(k)`` of eq. (7), with the soft-output penalty: the one cost of the collection.

    ``V(k) = (Y − Υ)'Q(Y − Υ) + ΔU'RΔU + soft_penalty·Σε + soft_quadratic·Σε²`` (the last
    two terms only when ``eps`` is given). Every controller reports this value in its
    :class:`~nmpc_teach.StepResult`, and :class:`~nmpc_teach.controllers.FullNMPC` minimises
    it on CasADi symbols: the function uses only ``@``, ``.T`` and ``+``, so it evaluates on
    numpy vectors and on CasADi column vectors alike.

    Parameters
    ----------
    settings : MPCSettings
        ``Q`` (``Hp × Hp``), ``R`` (``Hu × Hu``), ``soft_penalty`` and ``soft_quadratic``
        (``ny·Hp`` and ``nu·Hu`` square with several outputs and inputs).
    y_pred : ndarray (Hp,) or casadi.SX (Hp, 1)
        The predicted outputs ``Y = y(k+1) … y(k+Hp)`` (``ny·Hp``, time-major).
    reference : ndarray (Hp,) or casadi.SX (Hp, 1)
        ``Υ = r(k+1) … r(k+Hp)`` (``ny·Hp``).
    dU : ndarray (Hu,) or casadi.SX (Hu, 1)
        The moves ``ΔU`` (``nu·Hu``, time-major).
    eps : ndarray (Hp,) or casadi.SX (Hp, 1), optional
        The output slacks ε (soft output constraints); None or empty: no slack term.

    Returns
    -------
    float or casadi.SX
        ``V(k)``.
    """
    e = y_pred - reference
    V = e.T @ settings.Qm @ e + dU.T @ settings.Rm @ dU
    if eps is not None and eps.shape[0]:
        V = V + settings.soft_penalty * (eps.T @ np.ones(eps.shape[0])) \
            + settings.soft_quadratic * (eps.T @ eps)
    return float(V) if isinstance(V, (float, np.floating, np.ndarray)) else V


@dataclass(frozen=True)
class RangeRows:
    """The ranges (8)-(10) as two-sided rows in ΔU: the constraint set, defined once.

    ``u_lo − u(k−1) ≤ 𝓛 ΔU ≤ u_hi − u(k−1)`` (8), ``y_lo − CΨ ≤ CΩ ΔU ≤ y_hi − CΨ`` (9)
    (``y_lo − ε ≤ y ≤ y_hi + ε`` when ``soft``), ``du_lo ≤ ΔU ≤ du_hi`` (10); a side
    without a bound is ``±inf``. Built by :func:`range_rows`.

    Attributes
    ----------
    L : ndarray (Hu, Hu)
        ``𝓛``, the lower-triangular ones of eq. (3): ``U = u(k−1) 1 + 𝓛 ΔU``.
    u_lo, u_hi : ndarray (Hu,)
        The input range (8).
    y_lo, y_hi : ndarray (Hp,)
        The output range (9).
    du_lo, du_hi : ndarray (Hu,)
        The rate range (10).
    soft : bool
        True when the output rows carry a slack ε (``soft_output`` and an output bound).
    """

    L: np.ndarray
    u_lo: np.ndarray
    u_hi: np.ndarray
    y_lo: np.ndarray
    y_hi: np.ndarray
    du_lo: np.ndarray
    du_hi: np.ndarray
    soft: bool

    @property
    def has_input_rows(self):
        """True when (8) has a finite side."""
        return bool(np.isfinite(self.u_lo).any() or np.isfinite(self.u_hi).any())

    @property
    def has_output_rows(self):
        """True when (9) has a finite side."""
        return bool(np.isfinite(self.y_lo).any() or np.isfinite(self.y_hi).any())

    def violation(self, u_prev, dU, y_pred):
        """The largest violation of the ranges (8)-(10) by a plan (0 when it respects them).

        Parameters
        ----------
        u_prev : float or ndarray (nu,)
            ``u(k−1)``.
        dU : ndarray (nu·Hu,)
            The plan ΔU (time-major).
        y_pred : ndarray (ny·Hp,)
            Its predicted outputs Y (eq. 6, or whatever the controller predicts with).

        Returns
        -------
        float
            ``max(0, worst excess)`` over ``U = 1 ⊗ u(k−1) + 𝓛 ΔU``, ``ΔU`` and ``Y``
            (the slacks of soft outputs not counted: the hard bounds are measured).
        """
        nu = np.size(u_prev)
        U = _tiled(u_prev, self.L.shape[0] // nu, nu) + self.L @ dU
        worst = 0.0
        for v, lo, hi in ((U, self.u_lo, self.u_hi), (dU, self.du_lo, self.du_hi),
                          (y_pred, self.y_lo, self.y_hi)):
            worst = max(worst, float(np.max(lo - v)), float(np.max(v - hi)))
        return worst


def _tiled(u_prev, H, nu):
    """``1 ⊗ u(k−1)`` over ``H`` steps (``u_prev`` itself with one input)."""
    return u_prev if nu == 1 else np.tile(u_prev, H)


def range_rows(settings: MPCSettings):
    """The constraint set of Section II, (8)-(10), for the settings' bounds.

    Parameters
    ----------
    settings : MPCSettings
        The horizons and ``u_min``, ``u_max``, ``du_min``, ``du_max``, ``y_min``, ``y_max``
        (None: no bound), ``soft_output``.

    Returns
    -------
    RangeRows
    """
    s = settings
    if s.nu > 1 or s.ny > 1:            # per channel, tiled over the horizon (time-major)
        def tile(name):
            return np.tile(s.channel_bounds(name), s.Hp if name.startswith("y") else s.Hu)
        return RangeRows(L=np.kron(np.tril(np.ones((s.Hu, s.Hu))), np.eye(s.nu)),
                         u_lo=tile("u_min"), u_hi=tile("u_max"),
                         y_lo=tile("y_min"), y_hi=tile("y_max"),
                         du_lo=tile("du_min"), du_hi=tile("du_max"),
                         soft=bool(s.soft_output and s.has_output_bounds))

    def side(v, n, default):
        return np.full(n, default if v is None else float(v))

    return RangeRows(L=np.tril(np.ones((s.Hu, s.Hu))),
                     u_lo=side(s.u_min, s.Hu, -np.inf), u_hi=side(s.u_max, s.Hu, np.inf),
                     y_lo=side(s.y_min, s.Hp, -np.inf), y_hi=side(s.y_max, s.Hp, np.inf),
                     du_lo=side(s.du_min, s.Hu, -np.inf), du_hi=side(s.du_max, s.Hu, np.inf),
                     soft=bool(s.soft_output and s.has_output_bounds))


def quadratic_terms(Q2, R2, COmega):
    """Eq. (7)'s quadratic part, times two: ``P = (CΩ)'(2Q)(CΩ) + 2R`` and the map
    ``G = (2Q CΩ)'`` with which the gradient is ``q = G (CΨ − Υ)``.

    The unconstrained minimiser of (7) is ``ΔU = −P⁻¹ q = P⁻¹ G (Υ − CΨ)``
    (:func:`nmpc_teach.analysis.unconstrained_gain` takes its first row).

    Parameters
    ----------
    Q2 : ndarray (Hp, Hp)
        ``2Q`` (``ny·Hp`` square with several outputs).
    R2 : ndarray (Hu, Hu)
        ``2R`` (``nu·Hu`` square with several inputs).
    COmega : ndarray (Hp, Hu)
        ``CΩ`` of eq. (6).

    Returns
    -------
    P : ndarray (Hu, Hu)
    G : ndarray (Hu, Hp)
    """
    QC = Q2 @ COmega
    return COmega.T @ QC + R2, QC.T


def hessian_gradient(Q2, R2, COmega, e0):
    """Eq. (7) expanded, times two: ``P = (CΩ)'(2Q)(CΩ) + 2R`` and ``q = (2Q CΩ)'(CΨ − Υ)``.

    Then ``½ΔU'PΔU + q'ΔU + (CΨ−Υ)'Q(CΨ−Υ) = V(k)`` (without the slack terms).

    Parameters
    ----------
    Q2 : ndarray (Hp, Hp)
        ``2Q``.
    R2 : ndarray (Hu, Hu)
        ``2R``.
    COmega : ndarray (Hp, Hu)
        ``CΩ`` of eq. (6).
    e0 : ndarray (Hp,)
        ``CΨ − Υ``, the free response's tracking error.

    Returns
    -------
    P : ndarray (Hu, Hu)
    q : ndarray (Hu,)
    """
    P, G = quadratic_terms(Q2, R2, COmega)
    return P, G @ e0


@dataclass(frozen=True)
class TwoSidedQP:
    """One step's QP in two-sided form: ``min ½z'Pz + q'z`` s.t. ``z_lower ≤ z ≤ z_upper``,
    ``lower ≤ A z ≤ upper``, with ``z = [ΔU; ε]``.

    ``bupper = [z_upper; upper]`` and ``blower = [z_lower; lower]`` are the vectors DAQP
    takes (its first ``n`` entries are simple bounds). Built by :meth:`DenseQP.data`.

    Attributes
    ----------
    P : ndarray (n, n)
        The Hessian: :func:`hessian_gradient`'s ``P`` in the ΔU block,
        ``2 soft_quadratic I`` in the slack block.
    f : ndarray (n,)
        The linear term: :func:`hessian_gradient`'s ``q``, then ``soft_penalty`` per slack.
    A : ndarray (r, n)
        The general rows: the input rows ``𝓛`` of (8), then the output rows ``CΩ`` of (9)
        (with ``+ε`` on the lower side's block and ``−ε`` on the upper side's when soft).
    bupper, blower : ndarray (n + r,)
        Upper and lower bounds: the simple bounds on z (10) first, then those of the rows
        of ``A`` (``±inf`` where there is no bound).
    n_du : int
        The number of ΔU entries (``Hu``).
    n_slack : int
        The number of slacks ε (``Hp`` with soft output constraints, else 0).
    """

    P: np.ndarray
    f: np.ndarray
    A: np.ndarray
    bupper: np.ndarray
    blower: np.ndarray
    n_du: int
    n_slack: int

    @property
    def n(self):
        """The number of variables, ``n_du + n_slack`` (the length of z)."""
        return self.n_du + self.n_slack

    @property
    def upper(self):
        """The upper bounds of the rows ``A z``, ``bupper[n:]``."""
        return self.bupper[self.n:]

    @property
    def lower(self):
        """The lower bounds of the rows ``A z``, ``blower[n:]``."""
        return self.blower[self.n:]

    @property
    def z_upper(self):
        """The simple upper bounds on z, ``bupper[:n]`` (Δu_max of (10), +inf on ε)."""
        return self.bupper[:self.n]

    @property
    def z_lower(self):
        """The simple lower bounds on z, ``blower[:n]`` (Δu_min of (10), 0 on ε)."""
        return self.blower[:self.n]


class DenseQP:
    """The problem of Section II as dense two-sided matrices, built once per settings.

    Everything that depends only on the settings — the input rows ``𝓛`` of (8), the slack
    columns, the simple bounds (10) and ``ε ≥ 0``, the slack part of the cost, ``2Q`` and
    ``2R`` — is built in the constructor from :func:`range_rows`; :meth:`data` fills in
    ``CΩ``, ``CΨ``, ``u(k−1)`` and Υ (:func:`hessian_gradient`). With soft output bounds each
    side gets its own block of rows, ``CΩ ΔU + ε ≥ y_min − CΨ`` and ``CΩ ΔU − ε ≤ y_max − CΨ``.

    Parameters
    ----------
    settings : MPCSettings
        Horizons, weights, bounds and the soft-output options.

    Attributes
    ----------
    rows : RangeRows
        The constraint set.
    n_du, n_slack, n : int
        ``Hu``, the number of slacks and their sum (the length of z).
    bupper0, blower0 : ndarray (n + r,)
        The bounds of every step before :meth:`data` shifts them by ``u(k−1)`` and ``CΨ``
        (the simple bounds, then ``±inf`` on the general rows, the input range on (8)).
    """

    def __init__(self, settings: MPCSettings):
        if not isinstance(settings, MPCSettings):
            raise ValueError(f"settings must be an MPCSettings, got {type(settings).__name__}")
        s = self.settings = settings
        rr = self.rows = range_rows(s)
        Hp, Hu = s.ny * s.Hp, s.nu * s.Hu       # the stacked lengths (Hp, Hu for SISO)
        self._nu, self._Hu = s.nu, s.Hu
        self.n_du = Hu
        self.n_slack = ns = Hp if rr.soft else 0
        n = self.n = Hu + ns
        self._Q2 = 2.0 * s.Qm
        self._R2 = 2.0 * s.Rm
        self._P0 = np.zeros((n, n))                      # the slack block of the cost
        self._P0[Hu:, Hu:] = 2.0 * s.soft_quadratic * np.eye(ns)
        self._f0 = np.zeros(n)
        self._f0[Hu:] = s.soft_penalty
        z_lo = np.concatenate([rr.du_lo, np.zeros(ns)])  # (10), ε ≥ 0
        z_hi = np.concatenate([rr.du_hi, np.full(ns, np.inf)])
        rows, lo, hi = [], [], []
        self.has_input_rows = rr.has_input_rows
        if self.has_input_rows:                          # (8)
            rows.append(np.hstack([rr.L, np.zeros((Hu, ns))]))
            lo.append(rr.u_lo)
            hi.append(rr.u_hi)
        r0 = Hu if self.has_input_rows else 0
        self._out_blocks = []                            # (first row, lower or None, upper or None)
        if rr.has_output_rows:                           # (9)
            if ns:
                sides = [(+1.0, rr.y_lo, None), (-1.0, None, rr.y_hi)]
                sides = [sd for sd in sides if np.isfinite(sd[1] if sd[0] > 0 else sd[2]).any()]
            else:
                sides = [(0.0, rr.y_lo, rr.y_hi)]
            for sign, ylo, yhi in sides:
                block = np.zeros((Hp, n))
                if ns:
                    block[:, Hu:] = sign * np.eye(Hp)
                rows.append(block)
                lo.append(np.full(Hp, -np.inf))
                hi.append(np.full(Hp, np.inf))
                self._out_blocks.append((r0, ylo, yhi))
                r0 += Hp
        self._A0 = np.vstack(rows) if rows else np.zeros((0, n))
        self.bupper0 = np.concatenate([z_hi] + hi)
        self.blower0 = np.concatenate([z_lo] + lo)
        self._in = slice(n, n + (Hu if self.has_input_rows else 0))

    def data(self, prediction, u_prev, reference):
        """The QP at one step.

        Parameters
        ----------
        prediction : Prediction
            ``CΨ`` and ``CΩ`` of eq. (6).
        u_prev : float
            ``u(k−1)``.
        reference : ndarray (Hp,)
            Υ.

        Returns
        -------
        TwoSidedQP
        """
        Hu, n = self.n_du, self.n
        COm, CPsi = prediction.COmega, prediction.CPsi
        P = self._P0.copy()
        f = self._f0.copy()
        P[:Hu, :Hu], f[:Hu] = hessian_gradient(self._Q2, self._R2, COm, CPsi - reference)
        A = self._A0.copy()
        bu = self.bupper0.copy()
        bl = self.blower0.copy()
        if self.has_input_rows:                          # (8): shift by u(k-1)
            shift = _tiled(u_prev, self._Hu, self._nu)
            bu[self._in] -= shift
            bl[self._in] -= shift
        for r0, ylo, yhi in self._out_blocks:            # (9)
            A[r0:r0 + COm.shape[0], :Hu] = COm
            if ylo is not None:
                bl[n + r0:n + r0 + CPsi.size] = ylo - CPsi
            if yhi is not None:
                bu[n + r0:n + r0 + CPsi.size] = yhi - CPsi
        return TwoSidedQP(P, f, A, bu, bl, Hu, self.n_slack)


@dataclass(frozen=True)
class RangeMatrices:
    """The paper's constraint matrices for range constraints (Section II).

    Sides with no bound have no rows; each element's lower-bound row comes before its
    upper-bound row, as printed in the paper.

    Attributes
    ----------
    E : ndarray, shape (n_e, Hu + 1)
        ``E = [E, e]`` of (10), acting on ``[ΔU; 1]``: ``E [ΔU; 1] ≤ 0``.
    F : ndarray, shape (n_f, Hu + 1)
        ``F = [F_1 ... F_Hu, f]`` of (8), acting on ``[U; 1]``: ``F [U; 1] ≤ 0``.
    G : ndarray, shape (n_g, Hp + 1)
        ``G = [Φ, g]`` of (9), acting on ``[Y; 1]``: ``G [Y; 1] ≤ 0``.
    """

    E: np.ndarray
    F: np.ndarray
    G: np.ndarray


def _range_rows(lo, hi):
    """The paper's rows of ``lo ≤ v ≤ hi`` on ``[v; 1]``: ``[−e_i, lo_i]`` and ``[e_i, −hi_i]``
    in the order of :func:`_sides` (each element's lower row before its upper row)."""
    n = len(lo)
    rows = [np.append(side * np.eye(n)[i], -side * (hi[i] if side > 0 else lo[i]))
            for i, side in _sides(lo, hi)]
    return np.array(rows) if rows else np.zeros((0, n + 1))


def range_matrices(settings: MPCSettings):
    """The matrices ``E``, ``F``, ``G`` of Section II for the settings' range constraints.

    Parameters
    ----------
    settings : MPCSettings
        Supplies the horizons and the bounds of (8)-(10).

    Returns
    -------
    RangeMatrices
        ``E`` (10), ``F`` (8) and ``G`` (9); a side with no bound has no rows.
    """
    rr = range_rows(settings)
    return RangeMatrices(E=_range_rows(rr.du_lo, rr.du_hi), F=_range_rows(rr.u_lo, rr.u_hi),
                         G=_range_rows(rr.y_lo, rr.y_hi))


def _sides(lo, hi):
    """``(element, +1 for its upper side or −1 for its lower side)`` of every one-sided row of
    ``lo ≤ v ≤ hi``: per element its lower row first, then its upper row, finite sides only
    (the order the paper prints). The one definition of the row order of (11)."""
    for i in range(len(lo)):
        if np.isfinite(lo[i]):
            yield i, -1
        if np.isfinite(hi[i]):
            yield i, +1


def _one_sided(M, lo, hi):
    """``lo ≤ M x ≤ hi`` as one-sided rows ``A x ≤ b`` in the order of :func:`_sides`
    (``−M_i x ≤ −lo_i``, ``M_i x ≤ hi_i``). Returns ``A``, ``b`` and the element of each row."""
    rows, rhs, element = [], [], []
    for i, side in _sides(lo, hi):
        rows.append(side * M[i])
        rhs.append(side * (hi[i] if side > 0 else lo[i]))
        element.append(i)
    if not rows:
        return np.zeros((0, M.shape[1])), np.zeros(0), np.zeros(0, dtype=int)
    return np.array(rows), np.array(rhs), np.array(element)


def _stacked(rows: RangeRows, prediction, u_prev):
    """(11) from the constraint set: input (8), output (9), then rate (10) rows, and for each
    output row the step it constrains (−1 for the others)."""
    Hu = rows.L.shape[0]
    u_prev = _tiled(u_prev, Hu // np.size(u_prev), np.size(u_prev))
    Ai, bi, _ = _one_sided(rows.L, rows.u_lo - u_prev, rows.u_hi - u_prev)
    Ao, bo, step = _one_sided(prediction.COmega, rows.y_lo - prediction.CPsi,
                              rows.y_hi - prediction.CPsi)
    Ar, br, _ = _one_sided(np.eye(Hu), rows.du_lo, rows.du_hi)
    steps = np.concatenate([np.full(bi.size, -1), step, np.full(br.size, -1)]).astype(int)
    return np.vstack([Ai, Ao, Ar]), np.concatenate([bi, bo, br]), steps


@dataclass(frozen=True)
class ConstraintRow:
    """What one row of the stacked inequality (11) bounds (see :func:`constraint_rows`).

    Attributes
    ----------
    signal : {"u", "y", "du"}
        The input (8), the output (9) or the move (10).
    step : int
        The horizon step: ``u(k+step)``, ``Δu(k+step)`` (0 … Hu−1) or ``y(k+step)`` (1 … Hp).
    channel : int
        The input or output (0 … nu−1 or ny−1).
    side : {"lower", "upper"}
        ``signal ≥ bound`` or ``signal ≤ bound``.
    bound : float
        The bound.
    """

    signal: str
    step: int
    channel: int
    side: str
    bound: float


def constraint_rows(settings: MPCSettings):
    """What each row of the stacked inequality (11) bounds, in the order of
    :func:`stacked_constraints` (and of :func:`qp_matrices`' first rows).

    Parameters
    ----------
    settings : MPCSettings
        Horizons and bounds.

    Returns
    -------
    list of ConstraintRow
        The input rows (8), then the output rows (9), then the rate rows (10); within each,
        per element (time-major, ``nu`` or ``ny`` per step) its lower row before its upper.
    """
    rr, s = range_rows(settings), settings
    out = []
    for signal, lo, hi, n, first in (("u", rr.u_lo, rr.u_hi, s.nu, 0),
                                     ("y", rr.y_lo, rr.y_hi, s.ny, 1),
                                     ("du", rr.du_lo, rr.du_hi, s.nu, 0)):
        for i, side in _sides(lo, hi):
            out.append(ConstraintRow(signal, first + i // n, i % n,
                                     "upper" if side > 0 else "lower",
                                     float(hi[i] if side > 0 else lo[i])))
    return out


def stacked_constraints(settings: MPCSettings, prediction: Prediction, u_prev):
    """The stacked inequality (11): ``A ΔU ≤ b``.

    ``A = [𝓕; ΦCΩ; E]`` and ``b = [−𝓕_1 u(k−1) − f; −ΦCΨ − g; −e]``, where
    ``𝓕_i = Σ_{j≥i} F_j`` (eq. 8): the one-sided rows of the constraint set
    :func:`range_rows`, in the order of (11) and, within each range, the order of the
    paper's printed matrices (:func:`range_matrices`: each element's lower-bound row before
    its upper-bound row).

    Parameters
    ----------
    settings : MPCSettings
        Horizons and bounds.
    prediction : Prediction
        Supplies ``CΨ`` and ``CΩ`` (eq. 6).
    u_prev : float
        ``u(k−1)``.

    Returns
    -------
    A : ndarray, shape (n, Hu)
        The rows ``[𝓕; ΦCΩ; E]``: input (8), output (9), then rate (10) constraints.
    b : ndarray, shape (n,)
        Their right-hand sides.
    """
    A, b, _ = _stacked(range_rows(settings), prediction, as_input(u_prev, settings.nu, "u_prev"))
    return A, b


@dataclass(frozen=True)
class QPData:
    """``min ½ z'Pz + q'z`` s.t. ``A z ≤ b``, with ``z = [ΔU; ε]`` (ε only when soft).

    ``P = 2H`` and ``q = 2c`` on the ΔU block, so the minimiser is that of eq. (7).

    Attributes
    ----------
    P : ndarray, shape (n, n)
        The Hessian, ``n = n_du + n_slack``; its ΔU block is ``2H = 2(Ω'C'QCΩ + R)``.
    q : ndarray, shape (n,)
        The linear term; ``2c = 2Ω'C'Q(CΨ − Υ)`` on the ΔU block, the L1 slack penalty
        on the slack block.
    A : ndarray, shape (r, n)
        The rows of the stacked inequality (11) (plus ``−ε ≤ 0`` when soft).
    b : ndarray, shape (r,)
        Their right-hand sides.
    n_du : int
        The number of moves, ``Hu``.
    n_slack : int
        ``Hp`` when the output constraints are soft, else 0.
    const : float
        The constant dropped from eq. (7), so ``½z'Pz + q'z + const = V(k)``.
    """

    P: np.ndarray
    q: np.ndarray
    A: np.ndarray
    b: np.ndarray
    n_du: int
    n_slack: int
    const: float


def qp_matrices(settings: MPCSettings, prediction: Prediction, u_prev, reference):
    """The QP of eq. (7) subject to (11), as explicit matrices.

    The cost is :func:`hessian_gradient`'s (eq. 7), the rows those of the constraint set
    :func:`range_rows` written one-sided as in (11) (:func:`stacked_constraints`); with soft
    outputs each output row of step ``i`` gets ``−ε_i`` and the rows ``−ε ≤ 0`` follow.

    Parameters
    ----------
    settings : MPCSettings
        Horizons, weights ``Q``, ``R``, bounds and the soft-output options.
    prediction : Prediction
        ``CΨ`` and ``CΩ`` of eq. (6).
    u_prev : float
        ``u(k−1)``.
    reference : array_like, shape (Hp,)
        Υ = r(k+1) ... r(k+Hp).

    Returns
    -------
    QPData
        ``P``, ``q``, ``A``, ``b`` of the QP in ``z = [ΔU; ε]`` (slacks ε only with
        ``settings.soft_output`` and output bounds).
    """
    s = settings
    if (prediction.Hp, prediction.Hu) != (s.Hp, s.Hu):
        raise ValueError(f"prediction has Hp={prediction.Hp}, Hu={prediction.Hu} but settings have "
                         f"Hp={s.Hp}, Hu={s.Hu}")
    s = s.resolve(prediction, "qp_matrices")        # nu, ny from the prediction where open
    if s.nu > 1 or s.ny > 1:
        u_prev = as_input(u_prev, s.nu, "u_prev")
        ref = stacked_reference(reference, s.Hp, s.ny)
    else:
        u_prev = as_scalar(u_prev, "u_prev")
        ref = np.asarray(reference, dtype=float).reshape(-1)
        if ref.size == 1:
            ref = np.full(s.Hp, ref[0])
        if ref.shape != (s.Hp,) or not np.all(np.isfinite(ref)):
            raise ValueError(f"reference must hold Hp={s.Hp} finite numbers, got {reference!r}")
    e0 = prediction.CPsi - ref
    P, q = hessian_gradient(2.0 * s.Qm, 2.0 * s.Rm, prediction.COmega, e0)
    rows = range_rows(s)
    A, b, steps = _stacked(rows, prediction, u_prev)
    const = float(e0 @ s.Qm @ e0)
    if not rows.soft:
        return QPData(P, q, A, b, s.nu * s.Hu, 0, const)
    Hp, Hu = s.ny * s.Hp, s.nu * s.Hu   # slack ε (one per output row) on the output rows; ε ≥ 0
    S = np.zeros((A.shape[0], Hp))
    out = np.flatnonzero(steps >= 0)
    S[out, steps[out]] = -1.0
    A_soft = np.vstack([np.hstack([A, S]), np.hstack([np.zeros((Hp, Hu)), -np.eye(Hp)])])
    b_soft = np.concatenate([b, np.zeros(Hp)])
    P_soft = np.zeros((Hu + Hp, Hu + Hp))
    P_soft[:Hu, :Hu] = P
    P_soft[Hu:, Hu:] = 2 * s.soft_quadratic * np.eye(Hp)
    q_soft = np.concatenate([q, np.full(Hp, s.soft_penalty)])
    return QPData(P_soft, q_soft, A_soft, b_soft, Hu, Hp, const)


def qp_cost(data: QPData, z):
    """The value ``½z'Pz + q'z + const`` (equals V(k) of eq. 7 plus the slack penalty).

    Parameters
    ----------
    data : QPData
        The QP of :func:`qp_matrices`.
    z : array_like, shape (n_du + n_slack,)
        ``[ΔU; ε]``.

    Returns
    -------
    float
        The cost at ``z``.
    """
    z = np.asarray(z, dtype=float)
    return float(0.5 * z @ data.P @ z + data.q @ z + data.const)
