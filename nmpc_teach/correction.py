"""Section IV: correcting the model from past information.

The model of Section IV is strict-feedback,

.. math:: x_i(k+1) = \\hat f_i(x) + \\hat g_i(x)\\,c_i, \\qquad c_i = x_{i+1}\\ (i<m),\\ c_m = u,

and Assumption 1 writes the actual plant as ``f_i = f̂_i + Δf_i``, ``g_i = ĝ_i + Δg_i``.
Every past transition ``(x(j−1), u(j−1)) → x(j)`` then gives, for every row ``i``, one
linear equation in ``X_i = [Δf_i, Δg_i]``:

.. math:: \\underbrace{x_i(j) − [\\text{model.step}(x(j−1), u(j−1))]_i}_{\\text{row of } A_i}
          = \\underbrace{[1,\\; c_i(j−1)]}_{\\text{row of } B_i}\\, X_i .

The general rule ``x_i(j) − step_i`` equals the paper's
``x_i(j) − f̂_i(j−1) − ĝ_i(j−1) x_{i+1}(j−1)`` for a strict-feedback model and also
carries any constant linear coupling of form (2).

Indexing of the past horizon ``H_h``
------------------------------------
As printed, the paper's ``A_i`` runs over ``x_i(k) ... x_i(k−H_h+1)`` (``H_h`` rows) while
its ``B_i`` runs over ``x_{i+1}(k−1) ... x_{i+1}(k−H_h+1)`` (``H_h − 1`` rows), and its last
row of ``A_i`` pairs ``x_i(k−H_h+1)`` with ``f̂_i(k−H_h+1)`` instead of ``f̂_i(k−H_h)``.
The two cannot both hold. Here **``H_h`` is the number of past transitions used, i.e.
the number of equations per row**: the transitions ending at ``k, k−1, ..., k−H_h+1``.
``H_h = 1`` is one equation in two unknowns (as Example 2 uses it), solved by the
minimum-norm least-squares solution; ``H_h ≥ 2`` determines ``X_i`` when the channel
values differ.

The least squares ``min ½‖A_i − B_i X_i‖²`` (a linear least-squares problem, not a
"linear programming problem" as printed) is solved with :func:`numpy.linalg.lstsq`,
which returns the minimum-norm solution when ``B_i`` has rank one. For ``H_h = 1``
that is ``X_i = [1, c_i]ᵀ a_i / (1 + c_i²)``.

Guard against a vanishing or sign-changing gain
-----------------------------------------------
With ``H_h = 1`` the minimum-norm split puts ``c_i a_i / (1 + c_i²)`` into ``Δg_i``. A
large residual can then cancel or flip the corrected channel coefficient
``ĝ_i(x) + Δg_i``; for the input row that inverts or removes the input's effect on the
prediction, and the QP then pushes the input the wrong way. The guard checks, at the
current state, ``gain_floor ≤ (ĝ_i(x) + Δg_i) / ĝ_i(x) ≤ gain_ceiling`` for every row with
a nonzero model coefficient. The floor is the guard the issue asks for (a vanishing or
sign-changing gain); the ceiling catches the other failure of ``H_h ≥ 2``: when the
channel values in the window are nearly equal (an input held at its bound, a slow
state), ``B_i`` is nearly rank one and the least squares returns huge, opposite ``Δf_i``
and ``Δg_i`` (measured on Example 2 with ``H_h = 5``: ``|Δg_2|`` above 7000) that make
the QP ill-conditioned. When the check fails, the step is recorded as guarded and the
policy applies:

* ``"bias"`` (default): drop ``Δg_i`` for that row and that step and refit ``Δf_i`` alone
  (the bias-only least squares on the same equations);
* ``"clip"``: move ``Δg_i`` to the nearest value with ratio ``gain_floor`` (or
  ``gain_ceiling``) and refit ``Δf_i`` for that fixed ``Δg_i``.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from ._checks import all_finite, as_bool, as_int, as_real, as_scalar, as_state
from .models import CorrectedModel, Model, StrictFeedbackModel

__all__ = ["PastInformationCorrection", "channel_coefficients", "fit_row", "fit_rows"]

GUARD_POLICIES = ("bias", "clip")


def channel_coefficients(model, x):
    """The model's channel coefficients ``ĝ_1(x) ... ĝ_m(x)``.

    ``ĝ_i`` multiplies the channel ``c_i`` of row ``i`` (``x_{i+1}``, or ``u`` for the last
    row): the superdiagonal of ``G(x)`` and the last entry of ``b(x)``.

    Parameters
    ----------
    model : Model
        The nominal model (``f̂``, ``ĝ`` of Section IV).
    x : array_like, shape (m,)
        The state at which the coefficients are evaluated.

    Returns
    -------
    ndarray, shape (m,)
        ``[G_12(x), G_23(x), ..., G_{m−1,m}(x), b_m(x)]``.

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`~nmpc_teach.Model` or ``x`` is not ``m`` finite
        numbers.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
    return _channel_coefficients(model, as_state(x, model.m, "x"))


def _channel_coefficients(model, x):
    """:func:`channel_coefficients` on a checked state (the per-update path)."""
    if type(model) is StrictFeedbackModel:
        # the superdiagonal of L + diag(g_1 … g_{m−1}, 1) and g_m e_m, from one call of g
        gv = model.g(x)
        out = np.empty(model.m)
        out[:-1] = model.linear.diagonal(1) + gv[:-1]
        out[-1] = gv[-1]
        return out
    G, b = model.G(x), model.b(x)
    return np.append(np.diag(G, 1), b[-1])


def fit_row(a, c, bias_only=False, rcond=None):
    """Least squares ``min ½‖a − [1, c] X‖²`` for one row ``i`` (Section IV).

    Parameters
    ----------
    a : array_like, shape (n,)
        The row's residuals ``x_i(j) − step_i(x(j−1), u(j−1))`` (the vector ``A_i``).
    c : array_like, shape (n,)
        The row's channel values ``c_i(j−1)`` (second column of ``B_i``).
    bias_only : bool
        Fit ``Δf_i`` alone (``Δg_i = 0``): the mean residual.
    rcond : float, optional
        Passed to :func:`numpy.linalg.lstsq`.

    Returns
    -------
    (float, float)
        ``(Δf_i, Δg_i)``; the minimum-norm solution when ``B_i`` has rank one.

    Raises
    ------
    ValueError
        If ``a``, ``c`` are empty, of different shapes or not finite, ``bias_only`` is not a
        bool, or ``rcond`` is negative or not a number.
    """
    bias_only, rcond = _check_fit_options(bias_only, rcond)
    a = np.asarray(a, dtype=float).reshape(-1)
    c = np.asarray(c, dtype=float).reshape(-1)
    if a.size == 0 or a.shape != c.shape:
        raise ValueError("a and c must be non-empty and of equal length, "
                         f"got {a.shape} and {c.shape}")
    for name, v in (("a", a), ("c", c)):
        if not all_finite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")
    return _fit_row(a, c, bias_only, rcond)


def _check_fit_options(bias_only, rcond):
    """``bias_only`` a bool and ``rcond`` None or a real ≥ 0; ValueError naming them."""
    rcond = None if rcond is None else as_real(rcond, "rcond", minimum=0.0)
    return as_bool(bias_only, "bias_only"), rcond


def _fit_row(a, c, bias_only, rcond):
    """:func:`fit_row` on checked arguments (float arrays of equal, non-zero length)."""
    if bias_only:
        return float(a.mean()), 0.0
    B = np.empty((c.size, 2))
    B[:, 0] = 1.0
    B[:, 1] = c
    X = np.linalg.lstsq(B, a, rcond=rcond)[0]
    return float(X[0]), float(X[1])


def _stacked_lstsq(A, C, rcond):
    """``(Δf, Δg)`` of every row from one call of LAPACK's ``gelsd`` over the stack of the
    rows' problems ``[1, c_i] X_i ≈ a_i``, or None when that call is not available.

    It is the routine :func:`numpy.linalg.lstsq` calls (numpy's ``_umath_linalg.lstsq``
    gufunc, with lstsq's default ``rcond``), on the same matrices: every row's solution is
    bit for bit :func:`_fit_row`'s, at one Python call for all rows instead of one per row.
    """
    if _GELSD is None:
        return None
    n, m = A.shape
    B = np.empty((m, n, 2))
    B[:, :, 0] = 1.0
    B[:, :, 1] = C.T
    cond = _EPS * max(n, 2) if rcond is None else rcond
    X = _GELSD(B, A.T.reshape(m, n, 1), cond, signature="ddd->ddid")[0]
    df, dg = X[:, 0, 0].copy(), X[:, 1, 0].copy()
    if not (all_finite(df) and all_finite(dg)):     # lstsq's "SVD did not converge"
        raise np.linalg.LinAlgError("SVD did not converge in Linear Least Squares")
    return df, dg


try:        # the gufunc behind numpy.linalg.lstsq; without it, lstsq row by row
    from numpy.linalg import _umath_linalg as _linalg_core
    _GELSD = _linalg_core.lstsq
except (ImportError, AttributeError):     # pragma: no cover - another numpy layout
    _GELSD = None
_EPS = float(np.finfo(float).eps)


def fit_rows(A, C, bias_only=False, rcond=None):
    """:func:`fit_row` for every row ``i`` of the model at once.

    Parameters
    ----------
    A : array_like, shape (n, m)
        Column ``i`` is the residual vector ``A_i`` of row ``i``.
    C : array_like, shape (n, m)
        Column ``i`` is the channel vector (second column of ``B_i``).
    bias_only : bool
        Fit ``Δf`` alone (``Δg = 0``).
    rcond : float, optional
        Passed to :func:`numpy.linalg.lstsq`.

    Returns
    -------
    (ndarray, ndarray)
        ``Δf`` and ``Δg``, each of shape ``(m,)``.

    Raises
    ------
    ValueError
        If ``A``, ``C`` are empty, of different shapes or not finite, ``bias_only`` is not a
        bool, or ``rcond`` is negative or not a number.
    """
    bias_only, rcond = _check_fit_options(bias_only, rcond)
    A = np.atleast_2d(np.asarray(A, dtype=float))
    C = np.atleast_2d(np.asarray(C, dtype=float))
    if A.ndim != 2 or A.size == 0 or A.shape != C.shape:
        raise ValueError(f"A and C must be non-empty (n, m) arrays of the same shape, "
                         f"got {A.shape} and {C.shape}")
    for name, v in (("A", A), ("C", C)):
        if not all_finite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")
    return _fit_rows(A, C, bias_only, rcond)


def _fit_rows(A, C, bias_only, rcond):
    """:func:`fit_rows` on checked float arrays of shape ``(n, m)``."""
    m = A.shape[1]
    if not bias_only:
        both = _stacked_lstsq(A, C, rcond)
        if both is not None:
            return both
    df, dg = np.empty(m), np.empty(m)
    for i in range(m):
        df[i], dg[i] = _fit_row(A[:, i], C[:, i], bias_only, rcond)
    return df, dg


class PastInformationCorrection:
    """Section IV's model correction from the last ``H_h`` transitions.

    Follows the correction protocol of :func:`nmpc_teach.simulate`:
    ``update(x, u_prev, k) -> Model or None``.

    Parameters
    ----------
    model : Model
        The nominal model (``f̂``, ``ĝ``). Any :class:`~nmpc_teach.Model`; its
        :meth:`~nmpc_teach.Model.channel` gives ``c_i`` and
        :meth:`~nmpc_teach.Model.corrected` applies ``Δf, Δg``.
    Hh : int
        The past information horizon: the number of past transitions (equations per
        row) used, ≥ 1. See the module docstring for why this reading of the paper.
    start : int
        The first step ``k`` at which the corrected model is returned (Example 2:
        500). Transitions are stored from the first call on, so at ``start`` a full
        window is already available.
    bias_only : bool
        Fit ``Δf`` alone, ``Δg = 0``.
    gain_floor : float or None
        The guard: the corrected channel coefficient must keep at least this fraction
        of the model's, ``(ĝ_i + Δg_i)/ĝ_i ≥ gain_floor`` (so it can neither vanish nor
        change sign). ``None`` disables this side. Must be in ``(0, 1]``.
    gain_ceiling : float or None
        The upper side of the same check, ``(ĝ_i + Δg_i)/ĝ_i ≤ gain_ceiling`` (≥ 1);
        ``None`` disables it.
    guard_policy : {"bias", "clip"}
        What to do when the guard fails (module docstring).
    rcond : float, optional
        Passed to :func:`numpy.linalg.lstsq`.

    Attributes
    ----------
    history : list of dict
        One entry per call: ``k``, ``df``, ``dg`` (the applied correction; NaN before
        ``start`` or without data), ``active`` (a corrected model was returned),
        ``guarded`` (rows whose guard fired), ``residual`` (the newest ``A`` row).

    Examples
    --------
    A plant with Δf₂ = 0.05 and Δg₂ = 0.2 against its form (2) model: from two past
    transitions (``Hh = 2``) the correction recovers both.

    >>> import numpy as np, nmpc_teach as nt
    >>> model = nt.StrictFeedbackModel(lambda x: np.array([0.5 * np.sin(x[0]), 0.0]),
    ...                                lambda x: np.array([1.0, 1.0]), [1.0, 0.0])
    >>> plant = model.corrected([0.0, 0.05], [0.0, 0.2])
    >>> corr = nt.PastInformationCorrection(model, Hh=2)
    >>> x, u_prev = np.array([0.1, 0.2]), 0.0
    >>> for k, u in enumerate([0.3, -0.1, 0.2]):
    ...     _ = corr.update(x, u_prev, k)            # x(k), u(k-1)
    ...     x, u_prev = plant.step(x, u), u
    >>> fixed = corr.update(x, u_prev, 3)
    >>> fixed.delta_f.round(12), fixed.delta_g.round(12)
    (array([0.  , 0.05]), array([0. , 0.2]))
    """

    def __init__(self, model, Hh=1, start=0, bias_only=False, gain_floor=0.1,
                 gain_ceiling=10.0, guard_policy="bias", rcond=None):
        if not isinstance(model, Model):
            raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
        if model.nu > 1 or model.ny > 1:
            raise ValueError(f"PastInformationCorrection: Section IV's least squares fits the "
                             f"paper's single-input single-output chain (form (2)); {model!r} "
                             f"has nu={model.nu} inputs and ny={model.ny} outputs")
        as_int(Hh, "Hh", minimum=1)
        as_int(start, "start", minimum=0)
        if gain_floor is not None and not (0.0 < as_real(gain_floor, "gain_floor") <= 1.0):
            raise ValueError(f"gain_floor must be in (0, 1] or None, got {gain_floor!r}")
        if (gain_ceiling is not None
                and not as_real(gain_ceiling, "gain_ceiling", allow_inf=True) >= 1.0):
            raise ValueError(f"gain_ceiling must be ≥ 1 or None, got {gain_ceiling!r}")
        if rcond is not None:
            as_real(rcond, "rcond", minimum=0.0)
        bias_only = as_bool(bias_only, "bias_only")
        if guard_policy not in GUARD_POLICIES:
            raise ValueError(f"guard_policy must be one of {GUARD_POLICIES}, got {guard_policy!r}")
        self.model = model
        self.Hh = int(Hh)
        self.start = int(start)
        self.bias_only = bool(bias_only)
        self.gain_floor = None if gain_floor is None else float(gain_floor)
        self.gain_ceiling = None if gain_ceiling is None else float(gain_ceiling)
        self.guard_policy = guard_policy
        self.rcond = rcond
        self.reset()

    def reset(self):
        """Forget the stored past and the history."""
        self._A = deque(maxlen=self.Hh)
        self._C = deque(maxlen=self.Hh)
        self._last = None
        self.history = []

    def _continue_from(self, other):
        """Take over the recorded past of ``other`` (the same model and ``H_h``): its window,
        its last state and its history, as if this object had made ``other``'s calls (its own
        settings kept). For runs that are the same up to a step (a study continues each from
        there); the history's entries are shared, never changed after they are written."""
        if other.Hh != self.Hh or other.model is not self.model:
            raise ValueError("_continue_from needs a correction of the same model and Hh")
        self._A = deque(other._A, maxlen=self.Hh)
        self._C = deque(other._C, maxlen=self.Hh)
        self._last = other._last
        self.history = list(other.history)

    # -- the past ----------------------------------------------------------------------
    def observe(self, x, u_prev):
        """Store the transition ``(x(k−1), u(k−1)) → x(k)`` (if there was an ``x(k−1)``).

        Parameters
        ----------
        x : array_like, shape (m,)
            The newest state ``x(k)`` (measured or estimated).
        u_prev : float
            ``u(k−1)``, the input applied after the previously observed state.

        Returns
        -------
        ndarray or None
            The new row of ``A`` (residuals of every row), or None on the first call.
        """
        x = as_state(x, self.model.m, "x")
        u_prev = as_scalar(u_prev, "u_prev")
        row = None
        if self._last is not None:
            xp = self._last
            row = x - self.model.step(xp, u_prev)
            self._A.append(row)
            self._C.append(self.model.channel(xp, u_prev))
        self._last = x
        return row

    @property
    def A(self):
        """The stored residuals, newest first, shape ``(n, m)``: column ``i`` is ``A_i``."""
        return np.array(list(self._A)[::-1]).reshape(-1, self.model.m)

    @property
    def B_channel(self):
        """The stored channels, newest first, shape ``(n, m)``: column ``i`` is the second
        column of ``B_i``."""
        return np.array(list(self._C)[::-1]).reshape(-1, self.model.m)

    # -- the correction ----------------------------------------------------------------
    def estimate(self, x=None):
        """Solve the least squares of Section IV on the stored window, with the guard.

        Parameters
        ----------
        x : array_like, optional
            The state at which the guard checks the corrected gains (default: the
            newest stored state).

        Returns
        -------
        (df, dg, guarded) or None
            ``Δf``, ``Δg`` (each ``(m,)``) and the list of rows whose guard fired; None
            while no transition is stored.
        """
        if not self._A:
            return None
        A, Cc = self.A, self.B_channel
        df, dg = _fit_rows(A, Cc, self.bias_only, self.rcond)
        guarded = []
        lo = -np.inf if self.gain_floor is None else self.gain_floor
        hi = np.inf if self.gain_ceiling is None else self.gain_ceiling
        if not self.bias_only and (np.isfinite(lo) or np.isfinite(hi)):
            xg = self._last if x is None else as_state(x, self.model.m, "x")
            g = _channel_coefficients(self.model, xg)
            for i in range(self.model.m):
                if g[i] == 0.0:
                    continue
                ratio = (g[i] + dg[i]) / g[i]
                if lo <= ratio <= hi:
                    continue
                guarded.append(i)
                if self.guard_policy == "bias":
                    dg[i] = 0.0
                else:  # "clip"
                    dg[i] = (min(max(ratio, lo), hi) - 1.0) * g[i]
                df[i] = float(np.mean(A[:, i] - Cc[:, i] * dg[i]))
        return df, dg, guarded

    def update(self, x, u_prev, k):
        """The correction protocol of :func:`nmpc_teach.simulate`.

        Parameters
        ----------
        x : array_like, shape (m,)
            ``x(k)``, measured or estimated.
        u_prev : float
            ``u(k−1)``.
        k : int
            The step.

        Returns
        -------
        Model or None
            ``model.corrected(Δf, Δg)`` from step ``start`` on (once a transition is
            stored); None before, meaning "use the nominal model".
        """
        if type(k) is not int or k < 0:
            k = as_int(k, "k", minimum=0)
        row = self.observe(x, u_prev)
        m = self.model.m
        entry = {"k": int(k), "df": np.full(m, np.nan), "dg": np.full(m, np.nan),
                 "active": False, "guarded": [],
                 "residual": np.full(m, np.nan) if row is None else row}
        out = None
        if int(k) >= self.start:
            est = self.estimate()
            if est is not None:
                df, dg, guarded = est
                entry.update(df=df, dg=dg, active=True, guarded=guarded)
                out = self._corrected(df, dg)
        self.history.append(entry)
        return out

    def _corrected(self, df, dg):
        """``model.corrected(df, dg)`` without re-checking arrays this class computed."""
        model = self.model
        if type(model).corrected is Model.corrected and all_finite(df) and all_finite(dg):
            return CorrectedModel(model, df, dg)
        return model.corrected(df, dg)     # checks (and raises on non-finite values)

    # -- pickling: the history as a few arrays (the ensembles' workers send runs back) ---
    def __getstate__(self):
        state = self.__dict__.copy()
        packed = _pack_history(state["history"], self.model.m)
        if packed is not None:
            state["history"] = packed
        return state

    def __setstate__(self, state):
        if isinstance(state.get("history"), tuple):
            state = dict(state, history=_unpack_history(state["history"]))
        self.__dict__.update(state)

    # -- the record --------------------------------------------------------------------
    def _stack(self, key):
        return np.array([h[key] for h in self.history]).reshape(-1, self.model.m)

    @property
    def steps(self):
        """The steps ``k`` of the history."""
        return np.array([h["k"] for h in self.history], dtype=int)

    @property
    def delta_f(self):
        """Applied ``Δf`` per call, shape ``(calls, m)`` (NaN where not applied)."""
        return self._stack("df")

    @property
    def delta_g(self):
        """Applied ``Δg`` per call, shape ``(calls, m)`` (NaN where not applied)."""
        return self._stack("dg")

    @property
    def residuals(self):
        """The one-step model residual ``x(k) − step(x(k−1), u(k−1))`` per call."""
        return self._stack("residual")

    @property
    def guard_count(self):
        """Number of calls at which the guard fired for at least one row."""
        return int(sum(bool(h["guarded"]) for h in self.history))

    @property
    def guarded_steps(self):
        """The steps ``k`` at which the guard fired."""
        return np.array([h["k"] for h in self.history if h["guarded"]], dtype=int)

    def __repr__(self):
        return (f"PastInformationCorrection(Hh={self.Hh}, start={self.start}, "
                f"bias_only={self.bias_only}, gain_floor={self.gain_floor}, "
                f"gain_ceiling={self.gain_ceiling}, "
                f"guard_policy={self.guard_policy!r})")


_HISTORY_KEYS = ("k", "df", "dg", "active", "guarded", "residual")


def _pack_history(history, m):
    """:attr:`PastInformationCorrection.history` as ``("packed", k, df, dg, residual, active,
    guarded)`` (one array per key), or None when an entry is not of the form update writes."""
    rows = {key: [] for key in _HISTORY_KEYS}
    for h in history:
        if tuple(h) != _HISTORY_KEYS or type(h["k"]) is not int:
            return None
        for key in ("df", "dg", "residual"):
            v = h[key]
            if type(v) is not np.ndarray or v.dtype != np.float64 or v.shape != (m,):
                return None
        for key in _HISTORY_KEYS:
            rows[key].append(h[key])

    def stack(key):
        return np.array(rows[key], dtype=float).reshape(-1, m)

    return ("packed", np.array(rows["k"], dtype=np.int64), stack("df"), stack("dg"),
            stack("residual"), np.array(rows["active"], dtype=bool),
            [list(g) for g in rows["guarded"]])


def _unpack_history(packed):
    """The list of dicts of :func:`_pack_history`'s arrays (the same numbers, bit for bit)."""
    _, k, df, dg, res, active, guarded = packed
    return [{"k": int(k[i]), "df": df[i].copy(), "dg": dg[i].copy(), "active": bool(active[i]),
             "guarded": guarded[i], "residual": res[i].copy()} for i in range(k.size)]
