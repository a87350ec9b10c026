"""The notebooks' exercise checks: one helper that answers, never a traceback.

Every exercise cell ends with :func:`check`. It runs the cell's test of the student's answer
and prints one line: ``check: True — Exercise N is right`` or ``check: False — Exercise N:``
followed by what is off. A test that raises on a malformed answer (a string where a number
is asked, a matrix of the wrong size) is reported the same way, with the error's message,
so a wrong answer never ends in a red traceback.

Equivalent right answers are accepted through the readers below: :func:`as_array` takes any
array-like with the right number of entries (a 1-D Ω for a 4 × 1 matrix), :func:`as_labels`
compares constraint labels as plain text (``<=`` for ``≤``, spaces ignored), :func:`as_bool`
and :func:`as_integer` take ``numpy`` scalars and integral floats.

This module imports only numpy: the notebooks load it without the studies or dashboards.
Its old name, :mod:`nmpc_teach.check`, still works (notebooks handed out before the rename
import it).
"""

from __future__ import annotations

import numbers
import textwrap

import numpy as np

__all__ = ["Off", "check", "check_function", "as_array", "as_labels", "as_bool", "as_integer",
           "as_number", "matches", "near"]

PASSED = "check: True"
FAILED = "check: False"
WIDTH = 100  # the verdict is wrapped to lines of at most this many characters


class Off(ValueError):
    """An answer that cannot be right; its message says what is off (raised by the readers)."""


def check(label, test, hint=""):
    """Run ``test()`` and print whether the answer is right; never raise.

    Parameters
    ----------
    label : str
        The exercise's name, e.g. ``"Exercise 1"``.
    test : callable
        Called without arguments. Returns a bool, ``(bool, message)`` (the message says what
        is off, printed when the bool is false) or a string (a pass, the string printed after
        it: what was measured). An exception it raises counts as a wrong answer: the message of an
        :class:`Off` or ``AssertionError`` is printed as what is off, any other with its type.
    hint : str
        Printed after a false verdict when ``test`` gives no message of its own.

    Returns
    -------
    bool
        The verdict (also printed as ``check: True`` or ``check: False``, wrapped to
        lines of at most :data:`WIDTH` characters).
    """
    try:
        outcome = test()
    except (Off, AssertionError) as err:  # a reader's or a study's message: what is off
        ok, message = False, str(err) or hint
    except Exception as err:  # a malformed answer: say what failed, not where
        ok, message = False, f"your answer could not be checked ({type(err).__name__}: {err})"
    else:
        if isinstance(outcome, str):  # a pass with what was measured
            ok, message = True, outcome
        else:
            ok, message = outcome if isinstance(outcome, tuple) else (outcome, "")
            ok = bool(ok)
            message = "" if ok else message
    line = (f"{PASSED} — {label} is right" + (f": {message}" if message else "") if ok
            else f"{FAILED} — {label}: {message or hint or 'not yet'}")
    print(textwrap.fill(line, width=WIDTH, subsequent_indent="    ", break_on_hyphens=False))
    return ok


def as_array(answer, shape, name="your answer"):
    """``answer`` as a float array of ``shape``: any array-like with as many entries is taken.

    Parameters
    ----------
    answer : array_like
        The student's answer (a nested list, a 1-D or 2-D array, ...).
    shape : tuple of int
        The shape asked for.
    name : str
        What the answer is, for the message.

    Returns
    -------
    numpy.ndarray
        ``answer`` reshaped to ``shape``.

    Raises
    ------
    Off
        If it is not numeric or has another number of entries.
    """
    try:
        arr = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise Off(f"{name} must be numbers (a {' × '.join(map(str, shape))} array), "
                  f"got {answer!r}") from None
    size = int(np.prod(shape))
    if arr.size != size:
        raise Off(f"{name} must have {size} entries (a {' × '.join(map(str, shape))} matrix), "
                  f"got shape {arr.shape}")
    return arr.reshape(shape)


def _plain(label):
    """A constraint label as plain text: ``≤`` -> ``<=``, ``≥`` -> ``>=``, no spaces, lower case."""
    text = str(label).replace("≤", "<=").replace("≥", ">=").replace("−", "-").replace("Δ", "d")
    return "".join(text.split()).lower().replace("(k+0)", "(k)")


def as_labels(answer, name="your labels"):
    """``answer`` (a list or tuple of labels, or one comma-separated string), sorted, as text.

    Parameters
    ----------
    answer : list of str, tuple of str or str
        Labels such as ``"u(k) ≤ 1"``; ``<=`` and ``>=`` stand for ``≤`` and ``≥``,
        ``du`` for ``Δu``, ``k+0`` for ``k``; spaces do not matter.
    name : str
        What the answer is, for the message.

    Returns
    -------
    list of str
        The labels in plain text (see above), sorted.

    Raises
    ------
    Off
        If it is not a list of strings.
    """
    if isinstance(answer, str):
        answer = answer.split(",")
    if not isinstance(answer, (list, tuple, set)) or not all(isinstance(a, str) for a in answer):
        raise Off(f"{name} must be a list of strings such as \"u(k) <= 1\", got {answer!r}")
    return sorted(_plain(a) for a in answer)


def as_bool(answer, name="your answer"):
    """``answer`` as a bool: ``True``/``False`` or a numpy bool.

    Parameters
    ----------
    answer : bool
        The student's answer.
    name : str
        What the answer is, for the message.

    Returns
    -------
    bool

    Raises
    ------
    Off
        For anything else (a string such as ``"True"``, a number).
    """
    if isinstance(answer, (bool, np.bool_)):
        return bool(answer)
    raise Off(f"{name} must be True or False, got {answer!r}")


def as_integer(answer, name="your answer"):
    """``answer`` as an int: an integer or an integral float such as ``6.0``.

    Parameters
    ----------
    answer : int or float
        The student's answer.
    name : str
        What the answer is, for the message.

    Returns
    -------
    int

    Raises
    ------
    Off
        If it is not an integral number (a bool, a string, 2.5, ...).
    """
    if isinstance(answer, (bool, np.bool_)) or not isinstance(answer, numbers.Real) \
            or not float(answer).is_integer():
        raise Off(f"{name} must be an integer, got {answer!r}")
    return int(answer)


def as_number(answer, name="your answer"):
    """``answer`` as a finite float (an int, a float or a numpy scalar).

    Parameters
    ----------
    answer : float
        The student's answer.
    name : str
        What the answer is, for the message.

    Returns
    -------
    float

    Raises
    ------
    Off
        If it is not a finite real number.
    """
    if isinstance(answer, (bool, np.bool_)) or not isinstance(answer, numbers.Real) \
            or not np.isfinite(answer):
        raise Off(f"{name} must be a finite number, got {answer!r}")
    return float(answer)


def matches(got, want, name="your answer", rtol=1e-8, atol=1e-10):
    """Does ``got`` equal the array ``want`` to a tolerance? Says what is off, never ``want``.

    The message names the shape when it differs, else the worst entry, by how much it is off
    (absolutely and relative to the size of ``want``) and how many entries are off, so a
    student learns where to look without being shown the answer.

    Parameters
    ----------
    got : array_like
        The student's result.
    want : array_like
        The reference (never printed).
    name : str
        What the result is, for the message (``"Ω"``).
    rtol, atol : float
        Relative and absolute tolerance, as in :func:`numpy.allclose`.

    Returns
    -------
    bool
        True when every entry is within the tolerance.

    Raises
    ------
    Off
        When the shape differs, an entry is not finite, or an entry is off.
    """
    want = np.asarray(want, dtype=float)
    try:
        got = np.asarray(got, dtype=float)
    except (TypeError, ValueError) as err:
        raise Off(f"{name} must be an array of numbers ({err})") from None
    if got.shape != want.shape:
        raise Off(f"{name} has shape {got.shape}, expected {want.shape}")
    if not np.all(np.isfinite(got)):
        raise Off(f"{name} has {int(np.sum(~np.isfinite(got)))} entries that are not finite")
    err = np.abs(got - want)
    bad = err > atol + rtol * np.abs(want)
    if not bad.any():
        return True
    worst = np.unravel_index(int(np.argmax(np.where(bad, err, -1.0))), err.shape)
    size = float(np.abs(want).max()) or 1.0
    where = f"{name}[{', '.join(str(int(i)) for i in worst)}]" if want.ndim else name
    raise Off(f"{where} is off by {err[worst]:.2e} ({100 * err[worst] / size:.2g} % of the largest "
              f"entry); {int(bad.sum())} of {bad.size} entries are off")


def near(answer, want, name="your answer", rtol=0.02):
    """Is the number ``answer`` within ``rtol`` of ``want``? Says "too high" or "too low" and
    by how many per cent, never ``want``.

    Parameters
    ----------
    answer : float
        The student's number.
    want : float
        The reference (never printed).
    name : str
        What the number is, for the message.
    rtol : float
        The relative tolerance (0.02: within 2 %).

    Returns
    -------
    bool
        True when within the tolerance.

    Raises
    ------
    Off
        When it is not a finite number, or is off (the message says which way and by how much).
    """
    value = as_number(answer, name)
    want = float(want)
    scale = abs(want) or 1.0
    if abs(value - want) <= rtol * scale:
        return True
    way = "too high" if value > want else "too low"
    raise Off(f"{name} is {way}: off by {100 * abs(value - want) / scale:.3g} %")


def check_function(label, test, name="your function"):
    """:func:`check` for an exercise that asks for a function: quiet while it is a stub.

    While the student's function still raises ``NotImplementedError`` the cell prints one
    line saying so (not a verdict); once it is written, ``test`` is run as :func:`check`
    runs it (a wrong result, a wrong shape or an exception is a ``check: False`` with what
    is off).

    Parameters
    ----------
    label : str
        The exercise's name, e.g. ``"Exercise 2"``.
    test : callable
        As for :func:`check`; it calls the student's function.
    name : str
        The function's name, for the line printed while it is a stub.

    Returns
    -------
    None
        The verdict is printed only (a cell that ends in this call shows no ``True`` after
        it); ``check_function.last`` holds it (None while the function is not written).
    """
    try:
        outcome = test()
    except NotImplementedError:
        print(f"{label}: {name} is not written yet (it raises NotImplementedError)")
        check_function.last = None
        return None
    except Exception as err:  # noqa: BLE001 - reported by check, as a wrong answer
        def again(err=err):
            raise err
        check_function.last = check(label, again)
        return None
    check_function.last = check(label, lambda: outcome)
    return None


check_function.last = None
