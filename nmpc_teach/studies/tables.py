"""The package's one table style: studies return ``pandas.DataFrame`` tables (units in the
column headers), notebooks show them as HTML through :func:`styled`, and the command line
prints them with :func:`text`.
"""

from __future__ import annotations

import math
import numbers
import textwrap

import pandas as pd

__all__ = ["styled", "text", "significant", "WIDTH"]

WIDTH = 100
"""The widest line :func:`text` prints, in characters (a notebook's or terminal's width)."""

HOLDS = "holds"
FAILS = "does not hold"
NOT_A_VALUE = "—"
"""How a table shows NaN: no value (the case has no such bound, no factor fails, ...)."""
_COLOURS = {True: "background-color: #d9f2d9", False: "background-color: #f8d7d7"}


def significant(value, digits=3):
    """A number written with ``digits`` significant digits (integers as integers).

    Parameters
    ----------
    value : object
        A number (anything else is returned as ``str(value)``).
    digits : int
        Significant digits.

    Returns
    -------
    str
        ``"—"`` for NaN (no value: the case has no such bound, no factor fails, ...).
    """
    if isinstance(value, (bool, str)) or not isinstance(value, numbers.Real):
        return str(value)
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if math.isnan(value):
        return NOT_A_VALUE
    if not math.isfinite(value):
        return str(value)
    if value == int(value) and abs(value) < 1e6:
        return str(int(value))
    return f"{value:.{digits}g}"


def _verdict_colour(value):
    if isinstance(value, bool):
        return _COLOURS[value]
    if value in (HOLDS, FAILS):
        return _COLOURS[value == HOLDS]
    return ""


def styled(df, verdicts=(), digits=3, caption=None):
    """A table as a ``Styler``: numbers to ``digits`` significant digits, verdicts coloured.

    Parameters
    ----------
    df : pandas.DataFrame
        The table (as a study returns it).
    verdicts : sequence of str
        Columns holding verdicts (bools, or :data:`HOLDS` / :data:`FAILS`): green when the
        claim holds, red when it does not.
    digits : int
        Significant digits of every number.
    caption : str, optional
        A caption above the table.

    Returns
    -------
    pandas.io.formats.style.Styler
        A default ``0..N`` index (an unnamed ``RangeIndex``) is hidden: a row's position says
        nothing the row does not. A named index is shown, even when its values happen to be
        consecutive integers (``set_index("iterations")`` on 1, 2, 3 gives a ``RangeIndex``).
    """
    missing = [c for c in verdicts if c not in df.columns]
    if missing:
        raise ValueError(f"verdict columns {missing} are not in the table's columns "
                         f"{list(df.columns)}")
    sty = df.style.format(lambda v: significant(v, digits)).format_index(
        lambda v: significant(v, digits), axis=0)
    if verdicts:
        sty = sty.map(_verdict_colour, subset=list(verdicts))
    if isinstance(df.index, pd.RangeIndex) and df.index.name is None:
        sty = sty.hide(axis="index")     # a bare 0..N position says nothing: not shown
    if caption:
        sty = sty.set_caption(caption)
    return sty


def text(df, digits=4, width=WIDTH):
    """A table as plain text for the command line (numbers to ``digits`` significant digits),
    no line wider than ``width``.

    A table wider than ``width`` is printed in blocks of columns (each block with the row
    labels, as pandas wraps a wide table); when even one column does not fit, one record per
    row (``column: value`` lines, long values wrapped).

    Parameters
    ----------
    df : pandas.DataFrame
        The table.
    digits : int
        Significant digits.
    width : int
        The widest line, in characters (at least 40).

    Returns
    -------
    str
    """
    if width < 40:
        raise ValueError(f"width must be at least 40 characters, got {width}")
    shown = df.map(lambda v: significant(v, digits))
    for out in (shown.to_string(), shown.to_string(line_width=width)):
        out = "\n".join(line.rstrip() for line in out.splitlines())
        if _widest(out) <= width:
            return out
    return _records(shown, width)


def _widest(out):
    return max((len(line) for line in out.splitlines()), default=0)


def _records(shown, width):
    """One block per row: ``column: value`` lines, values wrapped to ``width``."""
    pad = max(len(str(c)) for c in shown.columns) + 2
    if pad > width // 2:
        pad = 0
    blocks = []
    for label, row in shown.iterrows():
        lines = [f"[{label}]"]
        for col, value in row.items():
            head = f"  {col}:"
            if pad:
                lines += textwrap.wrap(str(value), width, initial_indent=head.ljust(pad + 2),
                                       subsequent_indent=" " * (pad + 2)) or [head]
            else:
                lines += textwrap.wrap(str(col) + ":", width, initial_indent="  ",
                                       subsequent_indent="  ")
                lines += textwrap.wrap(str(value), width, initial_indent="    ",
                                       subsequent_indent="    ") or [""]
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)
