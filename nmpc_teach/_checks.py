"""Small argument checks shared by the public entry points.

Each one raises ``ValueError`` (``TypeError`` for a value of the wrong kind) whose message
names the parameter and shows the bad value, so that bad input fails at the call that
received it and not deep inside a solver. They are meant for constructors and public
entries, not for per-step inner loops.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["ArgumentTypeError", "as_int", "as_real", "as_bool", "as_callable", "as_state",
           "as_scalar", "all_finite", "format_vector", "shape_ok", "as_output_row",
           "as_output_matrix", "as_input", "check_model_functions", "input_count", "input_shape",
           "input_matrix_problem", "differences_jacobian"]


class ArgumentTypeError(TypeError, ValueError):
    """A value of the wrong kind (a string, None, a bool, ...): both a ``TypeError`` and,
    as every other bad argument of the package, a ``ValueError``."""


def as_int(value, name, minimum=None, maximum=None):
    """Return ``value`` as an ``int`` (an integral float such as ``3.0`` is accepted).

    Parameters
    ----------
    value : object
        The candidate.
    name : str
        The parameter's name, used in the message.
    minimum, maximum : int, optional
        Inclusive bounds.

    Returns
    -------
    int

    Raises
    ------
    ArgumentTypeError
        If ``value`` is not a real number (a string, None, a bool, an array, ...).
    ValueError
        If it is not integral, not finite, or outside ``[minimum, maximum]``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ArgumentTypeError(f"{name} must be an integer, got {value!r}")
    if not (math.isfinite(value) and float(value).is_integer()):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if minimum is not None and v < minimum:
        raise ValueError(f"{name} must be at least {minimum}, got {value!r}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be at most {maximum}, got {value!r}")
    return v


def as_real(value, name, minimum=None, positive=False, allow_inf=False):
    """Return ``value`` as a finite ``float`` (``±inf`` only with ``allow_inf``).

    Parameters
    ----------
    value : object
        The candidate.
    name : str
        The parameter's name, used in the message.
    minimum : float, optional
        Inclusive lower bound.
    positive : bool
        Require ``value > 0``.
    allow_inf : bool
        Accept ``±inf``.

    Returns
    -------
    float

    Raises
    ------
    ArgumentTypeError
        If ``value`` is not a real number (a string, None, a bool, an array, ...).
    ValueError
        If it is NaN, infinite (unless allowed), below ``minimum`` or not positive.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        if not (isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf"):
            raise ArgumentTypeError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if minimum is not None and v < minimum:
        raise ValueError(f"{name} must be ≥ {minimum}, got {value!r}")
    if positive and not v > 0:
        raise ValueError(f"{name} must be positive, got {value!r}")
    return v


def as_bool(value, name):
    """Return ``value`` as a ``bool``; only ``True``/``False`` (and numpy's) are accepted.

    Parameters
    ----------
    value : object
        The candidate.
    name : str
        The parameter's name, used in the message.

    Returns
    -------
    bool

    Raises
    ------
    ArgumentTypeError
        For anything else (``"no"`` would otherwise be silently true).
    """
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise ArgumentTypeError(f"{name} must be True or False, got {value!r}")


def as_callable(value, name, allow_none=False):
    """Return ``value`` unchanged if it is callable (or None with ``allow_none``).

    Parameters
    ----------
    value : object
        The candidate.
    name : str
        The parameter's name, used in the message.
    allow_none : bool
        Accept None.

    Returns
    -------
    callable or None

    Raises
    ------
    ArgumentTypeError
        Otherwise.
    """
    if (value is None and allow_none) or callable(value):
        return value
    raise ArgumentTypeError(f"{name} must be callable, got {value!r}")


def all_finite(a):
    """True when every entry of the float array ``a`` is finite (neither inf nor NaN).

    The same answer as ``np.isfinite(a).all()``; for the short vectors of a step it asks
    :func:`math.isfinite` per entry, which costs less than numpy's reduction machinery.

    Parameters
    ----------
    a : ndarray
        A float array.

    Returns
    -------
    bool
    """
    if a.size <= 64:
        return all(map(math.isfinite, a.ravel().tolist()))
    return bool(np.isfinite(a).all())


def as_state(x, m, name="x"):
    """Return ``x`` as a finite float array of length ``m``.

    Parameters
    ----------
    x : array_like
        The candidate state.
    m : int
        The expected length.
    name : str
        The name used in the error message.

    Returns
    -------
    ndarray (m,)
        ``x`` as floats (a scalar is accepted when ``m == 1``).

    Raises
    ------
    ValueError
        If ``x`` has the wrong shape or non-finite entries.
    """
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0 and m == 1:
        arr = arr.reshape(1)
    if arr.shape != (m,):
        raise ValueError(f"{name} must have shape ({m},), got shape {arr.shape}: {x!r}")
    if not all_finite(arr):
        raise ValueError(f"{name} must be finite, got {arr!r}")
    return arr


def as_scalar(u, name="u"):
    """Return ``u`` as one finite float (a SISO input or output).

    Parameters
    ----------
    u : object
        The candidate: a number or an array of one entry.
    name : str
        The name used in the error message.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If ``u`` is not exactly one number, or is not finite.
    """
    try:
        arr = np.asarray(u, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {u!r}") from None
    if arr.size != 1:
        raise ValueError(f"{name} must be a scalar (SISO), got shape {arr.shape}: {u!r}")
    val = float(arr.reshape(()))
    if not math.isfinite(val):
        raise ValueError(f"{name} must be finite, got {val!r}")
    return val


def as_input(u, nu, name="u"):
    """Return an input (or output) of ``nu`` channels: a float when ``nu == 1`` (SISO, as
    :func:`as_scalar`), else a finite float array of shape ``(nu,)``.

    Parameters
    ----------
    u : object
        The candidate.
    nu : int
        The number of channels.
    name : str
        The name used in the error message.

    Returns
    -------
    float or ndarray (nu,)

    Raises
    ------
    ValueError
        If ``u`` has the wrong shape or non-finite entries.
    """
    if nu == 1:
        return as_scalar(u, name)
    try:
        arr = np.asarray(u, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {nu} numbers (one per channel), got {u!r}") from None
    if arr.shape != (nu,):
        raise ValueError(f"{name} must have shape ({nu},) (one entry per channel), got shape "
                         f"{arr.shape}: {u!r}")
    if not all_finite(arr):
        raise ValueError(f"{name} must be finite, got {arr!r}")
    return arr


def format_vector(x):
    """A short vector for a message or a status: ``[0.1, -2, nan]`` (6 significant digits).

    Parameters
    ----------
    x : array_like
        The numbers.

    Returns
    -------
    str
    """
    return ("[" + ", ".join(f"{v:.6g}" for v in np.asarray(x, dtype=float).reshape(-1).tolist())
            + "]")


def shape_ok(arr, m, kind):
    """Whether ``arr`` is a model coefficient of ``m`` states.

    Parameters
    ----------
    arr : ndarray
        The value.
    m : int
        The state dimension.
    kind : {"vector", "matrix"}
        A vector of ``m`` entries (also as one row or one column) or an ``m x m`` matrix;
        a single number when ``m == 1``.

    Returns
    -------
    bool
    """
    if m == 1 and arr.size == 1 and arr.ndim <= 2:
        return True
    if kind == "vector":
        return arr.size == m and (arr.ndim == 1 or (arr.ndim == 2 and 1 in arr.shape))
    return arr.shape == (m, m)


def as_output_row(C, m=None):
    """Return the output row ``C`` of ``y = C x`` as ``m`` finite floats (one output).

    Parameters
    ----------
    C : array_like
        One row: shape ``(m,)`` or ``(1, m)``.
    m : int, optional
        The state dimension it must match (inferred from ``C`` when omitted).

    Returns
    -------
    ndarray (m,)

    Raises
    ------
    ValueError
        If ``C`` is None or not numbers, has several rows (several outputs), is empty,
        has another length than ``m``, or is not finite.
    """
    if C is None or isinstance(C, (str, bytes)):
        raise ValueError(f"C must be one row of m numbers (the output y = C x), got {C!r}")
    try:
        arr = np.asarray(C, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"C must be one row of m numbers (the output y = C x), "
                         f"got {C!r}") from None
    if arr.ndim > 2 or (arr.ndim == 2 and arr.shape[0] != 1):
        raise ValueError(f"C must be one row of m entries (a single output), got shape {arr.shape}")
    arr = arr.reshape(-1)
    if arr.size < 1:
        raise ValueError(f"C must have at least one entry (m ≥ 1), got {C!r}")
    if m is not None and arr.size != m:
        raise ValueError(f"C must have m={m} entries (one per state), got shape {arr.shape}: {C!r}")
    if not all_finite(arr):
        raise ValueError(f"C must be finite, got {C!r}")
    return arr


def as_output_matrix(C, m=None):
    """Return ``C`` of ``y = C x``: one row as ``(m,)`` (one output, as
    :func:`as_output_row`), several rows as ``(ny, m)``.

    Parameters
    ----------
    C : array_like
        Shape ``(m,)`` or ``(1, m)`` for one output, ``(ny, m)`` for ``ny`` outputs.
    m : int, optional
        The state dimension it must match (inferred from ``C`` when omitted).

    Returns
    -------
    ndarray (m,) or (ny, m)

    Raises
    ------
    ValueError
        If ``C`` is None or not numbers, has more than two dimensions, is empty, has
        another number of columns than ``m``, or is not finite.
    """
    if C is None or isinstance(C, (str, bytes)):
        raise ValueError(f"C must be a row of m numbers or an (ny, m) matrix (the output y = C x), "
                         f"got {C!r}")
    try:
        arr = np.asarray(C, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"C must be a row of m numbers or an (ny, m) matrix (the output y = C x), "
                         f"got {C!r}") from None
    if arr.ndim < 2 or arr.shape[0] == 1:
        return as_output_row(C, m)
    if arr.ndim > 2 or arr.shape[1] < 1:
        raise ValueError(f"C must be a row (m,) or a matrix (ny, m), got shape {arr.shape}")
    if m is not None and arr.shape[1] != m:
        raise ValueError(f"C must have m={m} columns (one per state), got shape {arr.shape}")
    if not all_finite(arr):
        raise ValueError(f"C must be finite, got {C!r}")
    return arr


def check_model_functions(label, m, m_from, functions, jacobian, x_check, nu=1):
    """Evaluate a model's functions once, at ``x_check``, and refuse what would fail later.

    Each function is called at ``x_check`` (zeros by default), the Jacobian at
    ``(x_check, 0)``; each must not raise and must return a finite value of its shape. A
    wrong length there would otherwise surface at the first step as numpy's "cannot
    reshape", a NaN as a solver's failure.

    Parameters
    ----------
    label : str
        The model, as named in the messages (its repr).
    m : int
        The state dimension.
    m_from : str
        Where ``m`` comes from, for the messages (``"C has 2 entries"``, ``"m=2"``).
    functions : list of (str, callable, str or tuple)
        ``(name, fn, kind)`` with ``kind`` ``"vector"`` or ``"matrix"`` (see :func:`shape_ok`),
        or an exact shape such as ``(m, nu)`` (the input matrix of a model with several inputs).
    jacobian : callable or None
        ``jacobian(x, u) -> (A, B)``.
    x_check : array_like (m,) or None
        The state to evaluate at; None for zeros.
    nu : int
        The number of inputs: the Jacobian is evaluated at ``u = 0`` (``zeros(nu)`` when
        ``nu > 1``) and its ``B`` must then have shape ``(m, nu)``.

    Returns
    -------
    ndarray (m,)
        The state used.

    Raises
    ------
    ValueError
        Naming the function, what it returned (its shape, or the non-finite values) and
        the state; when the default state fails, the message says to pass ``x_check``.
    """
    default = x_check is None
    x = np.zeros(m) if default else as_state(x_check, m, "x_check")
    if not functions and jacobian is None:
        return x
    where = f"x_check=zeros({m}) (the default)" if default else f"x_check={format_vector(x)}"
    hint = "; if it is not defined there, pass x_check=, a state where it is" if default else ""
    ctx = (label, m, m_from, hint)
    with np.errstate(all="ignore"):
        for name, fn, kind in functions:
            _evaluated(ctx, name, f"{name}(x)", lambda: fn(x), kind, where)
        if jacobian is not None:
            where += ", u=0"
            u0 = 0.0 if nu == 1 else np.zeros(nu)
            out = _evaluated(ctx, "jacobian", "jacobian(x, u)", lambda: jacobian(x, u0), None,
                             where)
            if not (isinstance(out, (tuple, list)) and len(out) == 2):
                raise ValueError(f"{label}: jacobian(x, u) must return a pair (A, B), "
                                 f"got {out!r} at {where}")
            for i, kind in enumerate(("matrix", "vector" if nu == 1 else (m, nu))):
                _evaluated(ctx, "jacobian", f"jacobian(x, u)[{i}] ({'AB'[i]})", lambda: out[i],
                           kind, where, "be")
    return x


def _evaluated(ctx, name, call, evaluate, kind, where, verb="return"):
    """``evaluate()``, refused (ValueError) if it raises or, unless ``kind`` is None, is not
    a finite ``kind`` of the model's size."""
    label, m, m_from, hint = ctx
    try:
        val = evaluate()
    except Exception as exc:
        raise ValueError(f"{label}: {call} raised {type(exc).__name__}: {exc} "
                         f"at {where}{hint}") from exc
    if kind is None:
        return val
    want = (m,) if kind == "vector" else (m, m) if kind == "matrix" else kind
    try:
        arr = np.asarray(val, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{label}: {call} must {verb} an array of numbers of shape {want}, "
                         f"got {val!r} "
                         f"at {where}") from None
    if not (arr.shape == want if isinstance(kind, tuple) else shape_ok(arr, m, kind)):
        raise ValueError(f"{label}: {call} must {verb} an array of shape {want} "
                         f"({m_from}: m={m} states), "
                         f"got shape {arr.shape} at {where}; "
                         f"either {name} or C (one column per state) has "
                         f"the wrong size")
    if not all_finite(arr):
        raise ValueError(f"{label}: {call} {'returned' if verb == 'return' else 'is'} "
                         f"a non-finite value at "
                         f"{where}: {format_vector(arr)}{hint}")
    return val


def input_shape(b, m, x_check):
    """The shape of a model's input coefficient: of a constant ``b``, or of ``b(x_check)``.

    Parameters
    ----------
    b : callable or array_like
        A constant ``b`` or ``b(x)``; it is evaluated once at ``x_check``.
    m : int
        The state dimension.
    x_check : array_like (m,) or None
        Where to evaluate a callable ``b`` (None: zeros).

    Returns
    -------
    tuple or None
        The shape, or None when ``b`` raises or is not numbers (left to
        :func:`check_model_functions`, which names it).
    """
    try:
        if callable(b):
            x = np.zeros(m) if x_check is None else np.asarray(x_check, dtype=float).reshape(m)
            with np.errstate(all="ignore"):
                b = b(x)
        return np.asarray(b, dtype=float).shape
    except Exception:
        return None


def _columns(shape, m):
    """The number of inputs a ``b`` of this shape has: 1 for a vector (also one row or one
    column), else its number of columns."""
    if len(shape) <= 1 or (len(shape) == 2
                           and (shape[1] == 1 or (shape[0] == 1 and shape[1] == m))):
        return 1
    return int(shape[1]) if len(shape) == 2 else 1


def input_count(b, m, x_check):
    """The number of inputs of a model's input coefficient ``b``.

    Parameters
    ----------
    b : callable or array_like
        A constant ``b`` or ``b(x)``; it is evaluated once at ``x_check``.
    m : int
        The state dimension.
    x_check : array_like (m,) or None
        Where to evaluate a callable ``b`` (None: zeros).

    Returns
    -------
    int
        The number of columns when ``b`` is a matrix with more than one column (whatever
        its number of rows: a wrong one is named by :func:`input_matrix_problem`), else 1.
        A ``b`` that fails here counts 1 and is left to :func:`check_model_functions`,
        which names it.
    """
    shape = input_shape(b, m, x_check)
    return 1 if shape is None else _columns(shape, m)


def input_matrix_problem(shape, m, m_from, nu, nu_from, call):
    """What is wrong with an input coefficient of ``shape`` for ``m`` states and ``nu``
    inputs, as a message, or None when nothing is.

    Parameters
    ----------
    shape : tuple
        The shape ``b`` has (or ``b(x)`` returns).
    m : int
        The number of states (one row per state).
    m_from : str
        Where ``m`` comes from (``"C has shape (2, 3)"``).
    nu : int
        The number of inputs (one column per input).
    nu_from : str
        Where ``nu`` comes from (``"nu=2"``, ``"its 2 columns"``).
    call : str
        ``"b(x) must return"`` or ``"b must have"``.

    Returns
    -------
    str or None
        For example ``"b(x) must return shape (3, 2) (one column per input: nu=2), got
        shape (3,): one column, that is one input"``.
    """
    want = (m,) if nu == 1 else (m, nu)
    if nu == 1 and shape_ok(np.zeros(shape), m, "vector"):
        return None
    if nu > 1 and tuple(shape) == want:
        return None
    rows = shape[0] if len(shape) >= 1 else 1
    cols = _columns(shape, m)
    if (len(shape) <= 2 and (rows == m or (len(shape) == 2 and shape[0] == 1 and shape[1] == m))
            and cols != nu):
        got = ("one column, that is one input" if cols == 1
               else f"{cols} columns, that is {cols} inputs")
        hint = "; stack the columns, e.g. np.column_stack([b1, b2])" if cols == 1 else ""
        return (f"{call} shape {want} (one row per state, one column per input: {nu_from}), "
                f"got shape "
                f"{tuple(shape)}: {got}{hint}")
    return (f"{call} shape {want} (one row per state: {m_from}: m={m} states; "
            f"one column per input: "
            f"{nu_from}), got shape {tuple(shape)}; "
            f"either b or C (one column per state) has the wrong size")


def differences_jacobian(step, x, u):
    """Central-difference Jacobians ``(∂step/∂x, ∂step/∂u)`` of ``step(x, u)`` with ``u`` an
    array (step ``1e-6 · max(1, |argument|)`` per entry).

    Parameters
    ----------
    step : callable
        ``step(x, u) -> x_next``.
    x : ndarray (m,)
        The state.
    u : ndarray (nu,)
        The input.

    Returns
    -------
    A : ndarray (m, m)
    B : ndarray (m, nu)
    """
    cols = []
    for arg in (x, u):
        M = np.empty((x.size, arg.size))
        for j in range(arg.size):
            h = 1e-6 * max(1.0, abs(arg[j]))
            e = np.zeros(arg.size)
            e[j] = h
            if arg is x:
                M[:, j] = (step(x + e, u) - step(x - e, u)) / (2 * h)
            else:
                M[:, j] = (step(x, u + e) - step(x, u - e)) / (2 * h)
        cols.append(M)
    return cols[0], cols[1]
