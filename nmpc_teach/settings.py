"""Settings of the constrained MPC of Section II, as one validated dataclass."""

from __future__ import annotations

import functools
import numbers
from dataclasses import dataclass, fields, replace

import numpy as np

from ._checks import ArgumentTypeError, as_bool, as_real
from .channels import SIGNALS as _SIGNALS
from .channels import channel_count as _channel_count
from .channels import model_fix as _model_fix
from .channels import model_side as _model_side
from .channels import plural as _plural
from .channels import settings_fix as _settings_fix
from .channels import shown as _shown
from .channels import weight_forms as _weight_forms
from .channels import weight_reading as _weight_reading
from .predictor import METHODS, check_horizons

__all__ = ["MPCSettings", "weight_matrix", "stacked_weight", "psd_factor"]

_BOUNDS = ("u_min", "u_max", "du_min", "du_max", "y_min", "y_max")
SOLVERS = ("CLARABEL", "OSQP", "DAQP", "SCS", "HIGHS", "PIQP", "PROXQP", "ECOS")
ON_INFEASIBLE = ("hold", "raise")


def weight_matrix(W, n, name, given=None):
    """Return a weight as a symmetric positive semi-definite ``n x n`` matrix.

    Parameters
    ----------
    W : float, array_like (n,) or array_like (n, n)
        A scalar (``W I``), the diagonal, or the full matrix.
    n : int
        The size (``Hp`` for Q, ``Hu`` for R).
    name : str
        Used in error messages.
    given : object, optional
        What the user wrote, shown in the messages instead of ``W`` (when ``W`` was
        expanded from it, by :func:`stacked_weight`).

    Returns
    -------
    ndarray, shape (n, n)
        The weight matrix (``Q`` of eq. 7 for ``n = Hp``, ``R`` for ``n = Hu``).

    Raises
    ------
    ValueError
        On a wrong shape, non-finite entries, a non-symmetric matrix or a negative
        eigenvalue.
    """
    try:
        arr = np.asarray(W, dtype=float)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"{name} must be a number or an array of numbers, "
                                f"got {W!r}") from None
    if arr.ndim == 0:
        arr = float(arr) * np.eye(n)
    elif arr.ndim == 1:
        if arr.shape != (n,):
            raise ValueError(f"{name} as a diagonal must have {n} entries, got shape {arr.shape}")
        arr = np.diag(arr)
    elif arr.shape != (n, n):
        raise ValueError(f"{name} must be a scalar, a length-{n} diagonal or a {n}x{n} matrix, "
                         f"got shape {arr.shape}")
    shown = _shown(W if given is None else given)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {shown}")
    if not np.allclose(arr, arr.T, rtol=0, atol=1e-12 * max(1.0, np.abs(arr).max())):
        raise ValueError(f"{name} must be symmetric, got {shown}")
    lam = np.linalg.eigvalsh(arr).min()
    if lam < -1e-12 * max(1.0, np.abs(arr).max()):
        raise ValueError(f"{name} must be positive semi-definite; "
                         f"its smallest eigenvalue is {lam:g} "
                         f"({name}={shown})")
    return arr


def stacked_weight(W, channels, H, name):
    """A weight of ``channels`` signals over ``H`` steps as the stacked (time-major) matrix.

    With one channel this is :func:`weight_matrix` (the SISO rule, unchanged). With
    ``channels = c > 1``: a scalar ``w`` is ``w I``; a vector of ``c`` the per-channel
    diagonal at every step; a ``c × c`` matrix the weight of every step (``I_H ⊗ W``); a
    vector of ``c·H`` the stacked diagonal; a ``c·H × c·H`` matrix the stacked weight as
    given. (With ``H = 1`` the per-step and the stacked forms coincide.)

    Parameters
    ----------
    W : float or array_like
        The weight, in one of the forms above.
    channels : int
        ``ny`` for Q, ``nu`` for R.
    H : int
        ``Hp`` for Q, ``Hu`` for R.
    name : str
        Used in error messages.

    Returns
    -------
    ndarray, shape (channels·H, channels·H)
        Symmetric positive semi-definite.

    Raises
    ------
    ValueError
        On a shape that is none of the forms (the message lists them), non-finite entries,
        a non-symmetric matrix or a negative eigenvalue.
    """
    if channels == 1:
        return weight_matrix(W, H, name)
    c, n = channels, channels * H
    try:
        arr = np.asarray(W, dtype=float)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"{name} must be a number or an array of numbers, "
                                f"got {W!r}") from None
    if arr.shape == (c,):
        arr = np.diag(np.tile(arr, H))
    elif arr.shape == (c, c):
        arr = np.kron(np.eye(H), arr)
    elif arr.ndim > 0 and arr.shape not in ((n,), (n, n)):
        raise ValueError(f"{name} must be a scalar, a per-channel vector ({c},), "
                         f"a per-step matrix ({c}, {c}), "
                         f"the stacked diagonal ({n},) or the stacked matrix ({n}, {n}) "
                         f"({c} channels over "
                         f"{H} steps), got shape {arr.shape}")
    return weight_matrix(arr, n, name, given=W)


def _bounds(value, name, lower, n, what):
    """A bound of ``n`` channels: a float or None (:func:`_bound`), or, given as an array of
    ``n`` entries, a tuple of ``n`` floats with the free sides as the infinity of that side
    (None when every channel is free). With ``n = 1`` it is :func:`_bound` (a number or None)."""
    if n == 1 and np.ndim(value) == 1 and len(value) == 1 and not isinstance(value, (str, bytes)):
        value = value[0]              # one channel given as an array of one
    if n == 1:
        return _bound(value, name, lower)
    if (value is None or isinstance(value, numbers.Real)
            or (isinstance(value, np.ndarray) and value.ndim == 0)):
        return _bound(value if not isinstance(value, np.ndarray) else value.item(), name, lower)
    if isinstance(value, (str, bytes)):
        raise ArgumentTypeError(f"{name} must be a number, None or {n} numbers (one per {what}), "
                                f"got {value!r}")
    try:
        items = list(np.asarray(value, dtype=object).reshape(-1)) if np.ndim(value) == 1 else None
    except (TypeError, ValueError):
        items = None
    if items is None or len(items) != n:
        raise ValueError(f"{name} must be a number, None or an array of {n} (one per {what}: {n} "
                         f"{what}s), got shape {np.shape(value)}: {value!r}")
    free = -np.inf if lower else np.inf
    vals = [_bound(v, f"{name}[{i}]", lower) for i, v in enumerate(items)]
    if all(v is None for v in vals):
        return None
    return tuple(free if v is None else v for v in vals)


def _bound(value, name, lower):
    """A range bound as a float, or None for "no bound" (None, or the infinity of its side:
    −inf for a lower bound, +inf for an upper one). The other infinity is refused: a lower
    bound of +inf (an upper bound of −inf) admits no value at all."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ArgumentTypeError(f"{name} must be a number or None, got {value!r}")
    v = float(value)
    if np.isnan(v):
        raise ValueError(f"{name} must be a number or None, got {value!r}")
    if np.isinf(v):
        if (v > 0) == lower:
            side, free = ("a lower", "-inf") if lower else ("an upper", "inf")
            raise ValueError(f"{name}={value!r} is {side} bound of {'+' if lower else '-'}inf, "
                             f"which no "
                             f"value satisfies; for no {side.split()[1]} bound use None "
                             f"(or {free})")
        return None
    return v


@dataclass(frozen=True)
class MPCSettings:
    """Horizons, weights and range constraints of the MPC of Section II.

    Every controller of :mod:`nmpc_teach.controllers` solves, at each step ``k``, this
    problem in the moves ``ΔU = [Δu(k) … Δu(k+Hu−1)]`` (and the slacks ``ε ≥ 0`` when
    ``soft_output``), with the predicted outputs ``y(k+1) … y(k+Hp)`` and the reference
    ``r(k+1) … r(k+Hp)``:

    .. code-block:: text

        V(k) = Σ_{i,j=1..Hp} (y(k+i) − r(k+i)) Q_ij (y(k+j) − r(k+j))      Q: Hp × Hp
             + Σ_{i,j=0..Hu−1} Δu(k+i) R_ij Δu(k+j)                      R: Hu × Hu
             + soft_penalty · Σ ε_i + soft_quadratic · Σ ε_i²              (soft_output only)

        u(k+i) = u(k−1) + Δu(k) + … + Δu(k+i)     (eq. 3; u held after Hu moves, eq. 4)
        u_min  ≤ u(k+i)  ≤ u_max,           i = 0 … Hu−1    (8)
        y_min − ε_i ≤ y(k+i) ≤ y_max + ε_i,  i = 1 … Hp      (9)   (ε = 0 when hard)
        du_min ≤ Δu(k+i) ≤ du_max,          i = 0 … Hu−1    (10)

    This is the paper's eq. (7) subject to (11) (written once in :mod:`nmpc_teach.qp`). A
    larger ``Q`` tracks harder, a larger ``R`` moves the input more gently; only the ratio
    of the two matters (with hard bounds).

    With ``nu`` inputs and ``ny`` outputs every signal above is a vector per step and the
    sums run over channels too. The counts need no bookkeeping: a per-channel bound
    (``u_min=[60, 285]``: two inputs) or a weight of another length than its horizon
    (``Q=[1, 2]`` with ``Hp=10``: two outputs) fixes them, and where nothing does (scalar
    weights and bounds) a controller takes its model's (:meth:`resolve`); ``nu=``, ``ny=``
    may still be given. A mismatch names both sides and the fix (``"u_min has 2 entries
    (2 inputs), but the model's b(x) returns shape (3,): one input; for 2 inputs b(x) must
    return shape (3, 2) ..."``). Stacked per channel: ``ΔU = [Δu(k); …; Δu(k+Hu−1)]``
    (length ``nu·Hu``) and the outputs the same way (``ny·Hp``); ``Q`` and ``R`` act on
    those stacked vectors (see :func:`stacked_weight`), each bound holds per channel.
    ``nu = ny = 1`` is the problem above, unchanged.

    Parameters
    ----------
    Hp : int
        Prediction horizon, ``Hp ≥ 1``.
    Hu : int
        Control horizon, ``1 ≤ Hu ≤ Hp`` (inputs are held after ``Hu`` moves, eq. 4).
    Q : float or array_like
        Output-error weight of eq. (7): a scalar (``Q I_Hp``), a diagonal of length Hp
        or an ``Hp x Hp`` symmetric PSD matrix. With ``ny > 1`` also a per-channel vector
        ``(ny,)`` or matrix ``(ny, ny)`` applied at every step; the stacked forms are then
        ``(ny·Hp,)`` and ``(ny·Hp, ny·Hp)`` (:func:`stacked_weight`).
    R : float or array_like
        Input-rate weight of eq. (7): scalar, diagonal (Hu) or ``Hu x Hu`` matrix; with
        ``nu > 1`` as ``Q`` with ``nu`` and ``Hu``.
    u_min, u_max, du_min, du_max, y_min, y_max : float, array_like or None
        Range constraints (8)-(10); ``None`` leaves that side free, and so does the
        infinity of that side (``-inf`` for a ``*_min``, ``+inf`` for a ``*_max``); the
        other infinity (``u_min=inf``, ``du_max=-inf``) and a lower bound above its upper
        bound are refused.
        Input and rate bounds hold for ``u(k) ... u(k+Hu-1)``, output bounds for
        ``y(k+1) ... y(k+Hp)``. With several channels a bound is a scalar (every channel)
        or an array of ``nu`` (inputs, rates) or ``ny`` (outputs) entries, stored as a
        tuple (a free channel as the infinity of its side); :meth:`channel_bounds` gives
        it as an array.
    soft_output : bool
        Soften the output constraints with a slack ``ε ≥ 0`` per step,
        ``y_min − ε ≤ y ≤ y_max + ε``, charged ``soft_penalty Σε + soft_quadratic Σε²``.
        With ``soft_penalty`` above the constraints' Lagrange multipliers the penalty is
        exact: the soft QP returns the hard solution whenever that one is feasible.
    soft_penalty : float
        The exact-penalty (L1) weight, > 0.
    soft_quadratic : float
        A small quadratic slack weight, ≥ 0, keeping the QP strictly convex in ε.
    apply_moves : int
        How many moves of the optimal ΔU to apply before solving again: 1 is the
        receding horizon, up to ``Hu`` is the paper's "apply a few elements".
    method : {"paper", "linearized"}
        The predictor, see :func:`nmpc_teach.predict`.
    solver : str
        The cvxpy solver name (default ``"CLARABEL"``).
    on_infeasible : {"hold", "raise"}
        What the controller does when the QP has no (converged) solution: ``"hold"``
        applies ``Δu = 0`` (``u(k) = u(k-1)``) and records the status; ``"raise"``
        raises ``RuntimeError``. An unconverged or garbage ΔU is never applied.
    nu, ny : int, optional
        The numbers of inputs and outputs. Omitted, they come from the per-channel bounds
        and weights, else they read 1 (SISO) until a controller takes its model's
        (:meth:`channels_from` says which); given, every bound and weight is checked
        against them. The soft outputs have one slack per output and step (``ny·Hp``).

    Examples
    --------
    Example 2's Fig. 5b settings: a scalar weight is that number times the identity.

    >>> import nmpc_teach as nt
    >>> s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1, u_min=-0.5, u_max=0.5)
    >>> s.Qm.shape, s.Rm.tolist(), s.u_max
    ((3, 3), [[0.1, 0.0], [0.0, 0.1]], 0.5)
    >>> s.replace(Hp=5).Qm.shape
    (5, 5)
    """

    Hp: int
    Hu: int
    Q: object = 1.0
    R: object = 0.1
    u_min: float | None = None
    u_max: float | None = None
    du_min: float | None = None
    du_max: float | None = None
    y_min: float | None = None
    y_max: float | None = None
    soft_output: bool = False
    soft_penalty: float = 1e4
    soft_quadratic: float = 1.0
    apply_moves: int = 1
    method: str = "paper"
    solver: str = "CLARABEL"
    on_infeasible: str = "hold"
    nu: int | None = None
    ny: int | None = None

    def __post_init__(self):
        Hp, Hu = check_horizons(self.Hp, self.Hu)
        object.__setattr__(self, "Hp", Hp)
        object.__setattr__(self, "Hu", Hu)
        counts = {key: _channel_count(self, key) for key in ("nu", "ny")}
        object.__setattr__(self, "_counts", counts)     # (count, where it came from, open)
        object.__setattr__(self, "_given", {key: getattr(self, key) is not None for key in counts})
        nu, ny = counts["nu"][0], counts["ny"][0]
        object.__setattr__(self, "nu", nu)
        object.__setattr__(self, "ny", ny)
        stacked_weight(self.Q, ny, Hp, "Q")
        stacked_weight(self.R, nu, Hu, "R")
        for lo, hi, n, what in (("u_min", "u_max", nu, "input"), ("du_min", "du_max", nu, "input"),
                                ("y_min", "y_max", ny, "output")):
            a, b = (_bounds(getattr(self, lo), lo, True, n, what),
                    _bounds(getattr(self, hi), hi, False, n, what))
            object.__setattr__(self, lo, a)
            object.__setattr__(self, hi, b)
            if n == 1:
                if a is not None and b is not None and a > b:
                    raise ValueError(f"{lo}={a!r} is above {hi}={b!r}: no value satisfies both")
                continue
            bad = np.flatnonzero(self.channel_bounds(lo) > self.channel_bounds(hi))
            if bad.size:
                i = int(bad[0])
                raise ValueError(f"{lo}[{i}]={float(self.channel_bounds(lo)[i])!r} "
                                 f"is above {hi}[{i}]="
                                 f"{float(self.channel_bounds(hi)[i])!r}: "
                                 f"no value satisfies both")
        for name, sign in (("du_min", 1.0), ("du_max", -1.0)):
            v = self.channel_bounds(name)
            if np.any(sign * v > 0):
                raise ValueError(f"{name}={getattr(self, name)!r} "
                                 f"must be {'≤' if sign > 0 else '≥'} 0 "
                                 f"(Δu = 0 must be allowed)")
        object.__setattr__(self, "soft_output", as_bool(self.soft_output, "soft_output"))
        as_real(self.soft_penalty, "soft_penalty")
        if not self.soft_penalty > 0:
            raise ValueError(f"soft_penalty must be a positive number, got {self.soft_penalty!r}")
        as_real(self.soft_quadratic, "soft_quadratic")
        if not self.soft_quadratic >= 0:
            raise ValueError(f"soft_quadratic must be ≥ 0, got {self.soft_quadratic!r}")
        if not isinstance(self.apply_moves, numbers.Real):
            raise ArgumentTypeError(f"apply_moves must be an integer in 1..Hu={Hu}, "
                                    f"got {self.apply_moves!r}")
        if isinstance(self.apply_moves, bool) or int(self.apply_moves) != self.apply_moves \
                or not 1 <= int(self.apply_moves) <= Hu:
            raise ValueError(f"apply_moves must be an integer in 1..Hu={Hu}, "
                             f"got {self.apply_moves!r}")
        object.__setattr__(self, "apply_moves", int(self.apply_moves))
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        if str(self.solver).upper() not in SOLVERS:
            raise ValueError(f"solver must be one of {SOLVERS}, got {self.solver!r}")
        object.__setattr__(self, "solver", str(self.solver).upper())
        if self.on_infeasible not in ON_INFEASIBLE:
            raise ValueError(f"on_infeasible must be one of {ON_INFEASIBLE}, "
                             f"got {self.on_infeasible!r}")

    @classmethod
    def for_model(cls, model, **fields):
        """Settings whose ``nu``, ``ny`` are the model's.

        The same as ``MPCSettings(**fields)`` handed to a controller of ``model``, which
        takes ``nu`` and ``ny`` from its model (:meth:`resolve`); useful to check the
        settings against the model before building one, or for a weight whose shape alone
        does not say how many channels it has (the stacked forms).

        Parameters
        ----------
        model : Model
            Supplies ``nu`` and ``ny``.
        **fields
            Every other field (``Hp``, ``Hu``, ``Q``, ...).

        Returns
        -------
        MPCSettings

        Raises
        ------
        ValueError
            When a per-channel bound or weight does not fit the model (see :meth:`resolve`).
        """
        fields = dict(fields)
        for key in ("nu", "ny"):
            if fields.get(key) is None:
                fields[key] = None
        try:
            settings = cls(**fields)
        except ValueError as exc:       # a stacked weight needs the model's count: give it
            if fields["nu"] is not None and fields["ny"] is not None:
                raise
            try:
                settings = cls(**{**fields, "nu": fields["nu"] or getattr(model, "nu", 1),
                                  "ny": fields["ny"] or getattr(model, "ny", 1)})
            except ValueError:
                raise exc from None
        return settings.resolve(model, "MPCSettings.for_model")

    def channels_from(self, key):
        """Where ``nu`` or ``ny`` came from.

        Parameters
        ----------
        key : {"nu", "ny"}
            The count.

        Returns
        -------
        str or None
            ``"nu=2"`` (given), ``"u_min has 2 entries"`` (a per-channel bound),
            ``"Q has 2 entries (...)"`` (a per-channel weight), or None when nothing fixed
            it: then it reads 1 and a controller takes its model's (:meth:`resolve`).
        """
        if key not in _SIGNALS:
            raise ValueError(f"key must be 'nu' or 'ny', got {key!r}")
        return self._counts[key][1]

    def resolve(self, model, who="controller"):
        """These settings for ``model``: ``nu``, ``ny`` taken from it where nothing fixed
        them, and refused where a per-channel bound, a weight or an explicit count disagrees.

        Every controller calls this when it is built, so that ``MPCSettings(Hp=10, Hu=3,
        u_min=[60, 285])`` needs no ``nu=``: its bounds fix ``nu = 2``, a scalar or a
        horizon-long weight fits any count, and the model says the rest.

        Parameters
        ----------
        model : Model or Prediction
            Supplies ``nu`` and ``ny`` (a :class:`~nmpc_teach.Model` also says where they
            came from, for the message).
        who : str
            The caller, named in the message.

        Returns
        -------
        MPCSettings
            ``self`` when the counts agree, else a copy with the model's.

        Raises
        ------
        ValueError
            Naming both sides (the setting and the model's ``b`` or ``C``) and the fix, e.g.
            ``"u_min has 2 entries (2 inputs), but the model's b(x) returns shape (3,): one
            input; for 2 inputs b(x) must return shape (3, 2)"``.
        """
        want = {"nu": int(getattr(model, "nu", 1)), "ny": int(getattr(model, "ny", 1))}
        changes = {}
        for key, (what, _, wname, hname) in _SIGNALS.items():
            n, src, open_ = self._counts[key]
            k = want[key]
            if k == n:
                continue
            model_side = _model_side(model, key, k)
            if src is None and (open_ is None or k in open_):
                changes[key] = k
                continue
            if src is None:             # an open weight that fits neither one channel nor k
                W, H = getattr(self, wname), getattr(self, hname)
                raise ValueError(f"{who}: {_weight_reading(wname, W, H, what)}, "
                                 f"but {model_side}; for "
                                 f"{_plural(k, what)} give {wname} as "
                                 f"{_weight_forms(wname, k, H)}")
            fix = _model_fix(model, key, n)
            mine = _settings_fix(self, key, k)
            mine_count = "" if src.startswith(wname) else f" ({_plural(n, what)})"
            raise ValueError(f"{who}: {src}{mine_count}, but {model_side}; {fix}, or {mine}")
        if not changes:
            return self
        return self.replace(**changes)

    def check_model(self, model, who="controller"):
        """Refuse a model whose numbers of inputs or outputs the settings cannot take.

        Parameters
        ----------
        model : Model
            The model a controller is built on.
        who : str
            The controller, named in the message.

        Raises
        ------
        ValueError
            As :meth:`resolve`, which this calls (and whose result it drops).
        """
        self.resolve(model, who)

    @functools.cached_property
    def Qm(self):
        """Q as an ``Hp x Hp`` matrix (``ny·Hp`` square, stacked time-major, with several
        outputs; computed once, read-only)."""
        W = stacked_weight(self.Q, self.ny, self.Hp, "Q")
        W.setflags(write=False)
        return W

    @functools.cached_property
    def Rm(self):
        """R as an ``Hu x Hu`` matrix (``nu·Hu`` square with several inputs; computed once,
        read-only)."""
        W = stacked_weight(self.R, self.nu, self.Hu, "R")
        W.setflags(write=False)
        return W

    def channel_bounds(self, name):
        """A bound per channel as an array, the free sides as infinities.

        Parameters
        ----------
        name : {"u_min", "u_max", "du_min", "du_max", "y_min", "y_max"}
            The bound.

        Returns
        -------
        ndarray, shape (nu,) or (ny,)
            ``nu`` entries for the input and rate bounds, ``ny`` for the output bounds.
        """
        if name not in _BOUNDS:
            raise ValueError(f"name must be one of {_BOUNDS}, got {name!r}")
        n = self.ny if name.startswith("y") else self.nu
        v = getattr(self, name)
        if v is None:
            return np.full(n, -np.inf if name.endswith("min") else np.inf)
        return np.array(v, dtype=float) if isinstance(v, tuple) else np.full(n, float(v))

    @property
    def has_output_bounds(self):
        """Whether any output bound of (9) is set (``y_min`` or ``y_max`` not None)."""
        return self.y_min is not None or self.y_max is not None

    def replace(self, **changes):
        """A copy with some fields changed (validated again).

        A count (``nu``, ``ny``) that nothing fixed stays open in the copy.

        Parameters
        ----------
        **changes
            Field names of :class:`MPCSettings` and their new values.

        Returns
        -------
        MPCSettings
        """
        for key in ("nu", "ny"):
            if key not in changes and self._counts[key][1] is None:
                changes[key] = None
        return replace(self, **changes)

    def as_dict(self):
        """The fields as a plain ``dict`` (name -> value, as validated).

        Returns
        -------
        dict
        """
        return {f.name: getattr(self, f.name) for f in fields(self)}


def psd_factor(W):
    """A matrix ``L`` with ``L'L = W`` for a symmetric PSD ``W`` (via eigh).

    :class:`NMPC` writes the weighted norms of eq. (7) as ``‖L_Q e‖²`` and ``‖L_R ΔU‖²``
    with ``L_Q = psd_factor(Q)`` and ``L_R = psd_factor(R)``, which keeps the problem DPP.

    Parameters
    ----------
    W : ndarray (n, n)
        Symmetric positive semidefinite (e.g. ``Q`` or ``R`` of eq. 7). Slightly
        negative eigenvalues from rounding are clipped to zero.

    Returns
    -------
    L : ndarray (n, n)
        ``sqrt(Λ) V'`` for ``W = V Λ V'``, so that ``L'L = W``.

    Examples
    --------
    >>> import numpy as np
    >>> W = np.array([[2.0, 1.0], [1.0, 2.0]])
    >>> L = psd_factor(W)
    >>> bool(np.allclose(L.T @ L, W))
    True
    """
    w, V = np.linalg.eigh(W)
    return np.sqrt(np.clip(w, 0.0, None))[:, None] * V.T
