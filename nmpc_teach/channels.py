"""Where the numbers of inputs and outputs come from: the settings' per-channel bounds and
weights, the model's ``b`` and ``C``, and the messages that name both sides of a mismatch.

:class:`~nmpc_teach.MPCSettings` asks :func:`channel_count` for its ``nu`` and ``ny`` (given,
fixed by a per-channel bound or weight, or open until a controller takes its model's), and
:meth:`~nmpc_teach.MPCSettings.resolve` words a mismatch with :func:`model_side`,
:func:`model_fix` and :func:`settings_fix`, e.g. ``"u_min has 2 entries (2 inputs), but the
model's b(x) returns shape (3,): one input; for 2 inputs b(x) must return shape (3, 2)"``.
The weights are those of eq. (7), the bounds those of (8)-(10).
"""

from __future__ import annotations

import numbers

import numpy as np

from ._checks import _columns, as_int

__all__ = ["SIGNALS", "weight_channels", "channel_count", "bound_count", "model_side", "model_fix",
           "settings_fix", "weight_forms", "weight_reading", "shown", "plural", "input_count_from",
           "output_source", "model_needs"]


SIGNALS = {"nu": ("input", ("u_min", "u_max", "du_min", "du_max"), "R", "Hu"),
            "ny": ("output", ("y_min", "y_max"), "Q", "Hp")}
"""Per count: the signal's word, its bounds (8)-(10), its weight of eq. (7) and the weight's
horizon."""


def entries(k):
    """``"1 entry"``, ``"2 entries"``.

    Parameters
    ----------
    k : int
        The number.

    Returns
    -------
    str
    """
    return f"{k} entr{'y' if k == 1 else 'ies'}"


def plural(k, what):
    """``"one input"``, ``"2 inputs"``.

    Parameters
    ----------
    k : int
        The number.
    what : str
        The word.

    Returns
    -------
    str
    """
    return f"{'one' if k == 1 else k} {what}{'' if k == 1 else 's'}"


def bound_count(value, name, what):
    """The number of channels a bound fixes.

    Parameters
    ----------
    value : object
        The bound as given (a number, None or an array).
    name : str
        Its name, for the message.
    what : str
        ``"input"`` or ``"output"``.

    Returns
    -------
    int or None
        Its length when it is an array (``[60, 285]`` fixes two), None for a number or
        None (every channel).

    Raises
    ------
    ValueError
        For an array of more than one dimension.
    """
    if value is None or isinstance(value, (numbers.Real, str, bytes)):
        return None
    nd = np.ndim(value)
    if nd == 0:
        return None
    if nd != 1:
        raise ValueError(f"{name} must be a number, None or one number per {what}, got shape "
                         f"{np.shape(value)}: {value!r}")
    return len(value)


def weight_channels(W, H):
    """The channel counts for which a weight is one of :func:`stacked_weight`'s forms.

    A weight vector of length ``L`` over ``H`` steps is the per-channel diagonal of ``L``
    channels, or the stacked diagonal of ``L / H`` channels when that is whole (with one
    channel: the diagonal over the horizon); the same for an ``L x L`` matrix.

    Parameters
    ----------
    W : float or array_like
        The weight (``Q`` or ``R`` of eq. 7).
    H : int
        Its horizon (``Hp`` for Q, ``Hu`` for R).

    Returns
    -------
    set of int or None
        None for a scalar (any number of channels), else the counts (empty for a shape
        that is none of the forms).

    Examples
    --------
    >>> sorted(weight_channels([1.0, 2.0], 10)), sorted(weight_channels([1.0, 2.0], 2))
    ([2], [1, 2])
    """
    shape = np.shape(W)
    if len(shape) == 0:
        return None
    if len(shape) > 2 or (len(shape) == 2 and shape[0] != shape[1]) or shape[0] < 1:
        return set()
    L = shape[0]
    return {L} | ({L // H} if L % H == 0 else set())


def weight_forms(name, k, H):
    """The forms a weight takes for ``k`` channels over ``H`` steps, for a message.

    Parameters
    ----------
    name : str
        ``"Q"`` or ``"R"``.
    k : int
        The number of channels.
    H : int
        The horizon.

    Returns
    -------
    str
    """
    if k == 1:
        return f"a number, {H} entries (the diagonal over {H} steps) or a ({H}, {H}) matrix"
    return (f"a number, {k} entries (one per channel), a ({k}, {k}) matrix, "
            f"{k * H} stacked entries or a ({k * H}, {k * H}) matrix")


def weight_reading(name, W, H, what):
    """What a weight of this shape can mean, for a message.

    Parameters
    ----------
    name : str
        ``"Q"`` or ``"R"``.
    W : array_like
        The weight as given.
    H : int
        Its horizon.
    what : str
        ``"output"`` or ``"input"``.

    Returns
    -------
    str
        For example ``"Q has 3 entries (one weight per output for 3 outputs)"``.
    """
    shape = np.shape(W)
    cands = sorted(weight_channels(W, H) or ())
    size = entries(shape[0]) if len(shape) == 1 else f"shape {shape}"
    readings = []
    for c in cands:
        if c == 1:
            readings.append(f"the weights over {H} steps of one {what}")
        elif c == shape[0]:
            readings.append(f"one weight per {what} for {c} {what}s" if len(shape) == 1 else
                            f"the weight of every step for {c} {what}s")
        else:
            readings.append(f"the stacked weight of {c} {what}s over {H} steps")
    return f"{name} has {size}" + (f" ({' or '.join(readings)})" if readings else "")


def channel_count(s, key):
    """The number of inputs or outputs of settings, and where it comes from.

    Given (``nu=2``), fixed by a per-channel bound (``u_min=[60, 285]``) or weight (``Q`` of
    another length than its horizon), or open: then it reads 1 (the SISO problem) until a
    controller takes its model's.

    Parameters
    ----------
    s : MPCSettings
        The settings, their fields as the user gave them.
    key : {"nu", "ny"}
        The count.

    Returns
    -------
    count : int
        The number of channels (1 when open).
    source : str or None
        What fixed it (``"u_min has 2 entries"``), None when open.
    open : set of int, None or False
        False when fixed; else the counts its weight allows (None: any).

    Raises
    ------
    ValueError
        When two of its sources disagree (naming both), a weight has a shape none of the
        forms of :func:`~nmpc_teach.settings.stacked_weight` has, or its length reads as two
        counts and none is one (pass ``nu=``/``ny=`` or use ``MPCSettings.for_model``).
    """
    what, bounds, wname, hname = SIGNALS[key]
    W, H = getattr(s, wname), getattr(s, hname)
    sources = []
    for b in bounds:
        k = bound_count(getattr(s, b), b, what)
        if k is not None:
            sources.append((k, f"{b} has {entries(k)}"))
    given = getattr(s, key)
    if given is not None:
        n = as_int(given, key, minimum=1)
        sources.append((n, f"{key}={n}"))
    if given is not None:               # the count given: every per-channel bound must have it
        n = sources[-1][0]
        for k, src in sources[:-1]:
            if k != n:
                b = src.split()[0]
                raise ValueError(f"{src} ({plural(k, what)}), but {key}={n}: give {b} "
                                 f"{entries(n)} (one per {what}) or one number for every "
                                 f"{what}, or leave {key} out")
    for k, src in sources[1:]:
        if k != sources[0][0]:
            n0, src0 = sources[0]
            raise ValueError(f"{src} ({plural(k, what)}), but {src0} ({plural(n0, what)}): "
                             f"give every {what} bound {entries(n0)} (one per {what}), "
                             "or one number for all of them")
    cands = weight_channels(W, H)
    if cands is not None and not cands:
        raise ValueError(f"{wname} must be a number, a vector or a square matrix, "
                         f"got shape {np.shape(W)}: {shown(W)}")
    if sources:
        n, src = sources[0]
        if cands is not None and n not in cands:
            raise ValueError(f"{weight_reading(wname, W, H, what)}, but {src} "
                             f"({plural(n, what)}): for {plural(n, what)} give {wname} as "
                             f"{weight_forms(wname, n, H)}")
        return n, src, False
    if cands is None or 1 in cands:
        return 1, None, cands
    if len(cands) == 1:
        n = next(iter(cands))
        return n, weight_reading(wname, W, H, what), False
    raise ValueError(f"{weight_reading(wname, W, H, what)}: pass {key}= to say which, or build the "
                     f"settings with MPCSettings.for_model(model, ...)")


def shown(W):
    """A weight as the user wrote it, for a message.

    Parameters
    ----------
    W : object
        The weight.

    Returns
    -------
    str
        A list for an array (``[1, -1]``), the value's repr otherwise.
    """
    if isinstance(W, np.ndarray):
        return repr(W.tolist()) if W.size <= 64 else f"an array of shape {W.shape}"
    return repr(W)


def model_side(model, key, k):
    """The model's side of a mismatch, for a message.

    Parameters
    ----------
    model : Model or Prediction
        The model (a :class:`~nmpc_teach.Model` records where its counts come from).
    key : {"nu", "ny"}
        The count.
    k : int
        The model's count.

    Returns
    -------
    str
        For example ``"the model's b(x) returns shape (3,): one input"``.
    """
    what = "input" if key == "nu" else "output"
    src = getattr(model, "_channel_sources", {}).get(key)     # set by Model's constructor
    who = "the prediction" if type(model).__name__ == "Prediction" else "the model"
    label = f"{who}'s {src}" if src else f"{who} has {key}={k}"
    return f"{label}: {plural(k, what)}"


def model_fix(model, key, n):
    """How the model would have ``n`` channels, for a message.

    Parameters
    ----------
    model : Model or Prediction
        The model (a :class:`~nmpc_teach.Model` says how its ``b`` or ``C`` was given).
    key : {"nu", "ny"}
        The count.
    n : int
        The settings' count.

    Returns
    -------
    str
        For example ``"for 2 inputs b(x) must return shape (3, 2)"``.
    """
    what = "input" if key == "nu" else "output"
    if getattr(model, "_channel_sources", None) is None:
        return f"for {plural(n, what)} the model must have {key}={n}"
    return model_needs(key, n, model.m, getattr(model, "_b_word", "b(x)"))


def settings_fix(s, key, k):
    """How the settings would have ``k`` channels (the other side of :func:`model_fix`).

    Parameters
    ----------
    s : MPCSettings
        The settings.
    key : {"nu", "ny"}
        The count.
    k : int
        The model's count.

    Returns
    -------
    str
        For example ``"give u_min, u_max one number (for the input)"``.
    """
    what, bounds, wname, hname = SIGNALS[key]
    named = [b for b in bounds if bound_count(getattr(s, b), b, what) is not None]
    parts = []
    if named:
        parts.append(f"give {', '.join(named)} {'one number' if k == 1 else f'{k} entries'} "
                     f"({'for every' if k > 1 else 'for the'} {what})")
    W, H = getattr(s, wname), getattr(s, hname)
    cands = weight_channels(W, H)
    if cands is not None and k not in cands:
        parts.append(f"give {wname} as {weight_forms(wname, k, H)}")
    if s._given[key]:
        parts.append(f"leave {key} out (the controller takes it from the model)")
    return " and ".join(parts) or f"pass {key}={k}"


def input_count_from(b, shape, m, nu):
    """A model's number of inputs and where it comes from.

    Parameters
    ----------
    b : callable or array_like
        The input coefficient as given.
    shape : tuple or None
        Its shape (of ``b(x_check)`` for a callable); None when not known.
    m : int
        The number of states.
    nu : int or None
        The count the user gave, or None to take it from ``b`` (its number of columns).

    Returns
    -------
    nu : int
    source : str or None
        ``"nu=2"``, ``"b(x) returns shape (3,)"``, ``"b has shape (3, 2)"`` (None: not known).
    """
    if nu is not None:
        n = as_int(nu, "nu", minimum=1)
        return n, f"nu={n}"
    if shape is None:
        return 1, None
    return _columns(shape, m), f"{'b(x) returns' if callable(b) else 'b has'} shape {shape}"


def output_source(C):
    """Where a model's number of outputs comes from: ``"C has 3 entries"`` (one row) or
    ``"C has shape (2, 3)"``.

    Parameters
    ----------
    C : ndarray (m,) or (ny, m)
        The output matrix.

    Returns
    -------
    str
    """
    return f"C has {entries(C.shape[-1])}" if C.ndim == 1 else f"C has shape {C.shape}"


def model_needs(key, n, m, b_word="b(x)"):
    """What a model of ``m`` states needs for ``n`` inputs (``key="nu"``) or outputs (``"ny"``).

    Parameters
    ----------
    key : {"nu", "ny"}
        The count.
    n : int
        The number wanted.
    m : int
        The number of states.
    b_word : str
        How the input coefficient was given: ``"b(x)"`` (a function), ``"b"`` or ``"B"``.

    Returns
    -------
    str
        ``"for 2 inputs b(x) must return shape (3, 2)"`` or ``"for 2 outputs C must have
        shape (2, 3)"``.
    """
    if key == "ny":
        return f"for {plural(n, 'output')} C must have shape {(m,) if n == 1 else (n, m)}"
    verb = "must return" if b_word.endswith(")") else "must have"
    return f"for {plural(n, 'input')} {b_word} {verb} shape {(m,) if n == 1 else (m, n)}"
