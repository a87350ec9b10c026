"""What a journal referee would flag in a figure, checked mechanically (used by the tests of
every figure function and dashboard)."""

import re

import matplotlib as mpl
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.path import Path as MplPath

from nmpc_teach.studies.plots import style


_COUNTING = re.compile(r"\b(step|iteration|horizon|steps|samples)\b|^\$?[kj]\$?\b", re.I)
_MATH = re.compile(r"\$[^$]*\$")
_RAW_SUBSCRIPT = re.compile(r"[A-Za-zθ]_[A-Za-z0-9{]")


def _shares_labelled_x(ax):
    """An inner panel of a column sharing x: its tick labels hidden, a sibling labelled."""
    if any(t.get_visible() for t in ax.get_xticklabels()) and ax.xaxis.get_ticklabels():
        return False
    return any(o is not ax and o.get_xlabel().strip() for o in ax.get_shared_x_axes().get_siblings(ax))


def _line_style(line):
    return (mpl.colors.to_hex(line.get_color()), line.get_linestyle(), line.get_marker())


def _runs(points):
    finite = np.isfinite(points).all(axis=1)
    runs, start = [], None
    for i, ok in enumerate(np.r_[finite, False]):
        if ok and start is None:
            start = i
        elif not ok and start is not None:
            runs.append(points[start:i])
            start = None
    return runs


def _covers(line, box):
    pts = line.get_transform().transform(np.asarray(line.get_xydata(), dtype=float))
    if line.get_linestyle() in ("None", "", " ") or len(pts) == 1:
        inside = ((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1)
                  & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1))
        return bool(inside.any())
    return any(MplPath(run).intersects_bbox(box, filled=False) for run in _runs(pts) if len(run) > 1)


def figure_problems(fig, drawn=False):
    """What a journal referee would flag that can be checked mechanically.

    The figure is drawn (in :func:`style`) and each visible axes is checked for: an x and a
    y label (an inner panel of a column that shares x, its tick labels hidden, takes the
    bottom panel's); offset notation on either axis; ticks at non-integers on an axis that
    counts (its label names a step, an iteration, a horizon, or is ``k``/``j``); a raw
    ``_`` subscript outside mathtext in a title or label; a line that neither the axes'
    legend nor a figure legend names (an unnamed line of the same colour, style and marker as
    a named one counts as named: the second of two bounds); a legend over a line of any
    axes; text outside the figure.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, drawn as it will be shown.
    drawn : bool
        The figure was just drawn on its canvas in :func:`style` and not changed since (a
        dashboard's redraw): check that drawing instead of drawing it again.

    Returns
    -------
    list of str
        One sentence per problem; empty for a figure fit to print.
    """
    if not hasattr(fig.canvas, "get_renderer"):
        FigureCanvasAgg(fig)
    with style():
        if not drawn or fig.stale:
            fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        found = []
        axes = [ax for ax in fig.axes if ax.get_visible() and ax.axison]
        fig_named = {_line_style(h) for leg in fig.legends for h in leg.legend_handles
                     if isinstance(h, mpl.lines.Line2D)}
        fig_box = fig.bbox.padded(2)
        for n, ax in enumerate(axes):
            name = f"axes {n} ({ax.get_title() or 'untitled'})"
            if not ax.get_ylabel().strip():
                found.append(f"{name}: no y label")
            if not ax.get_xlabel().strip() and not _shares_labelled_x(ax):
                found.append(f"{name}: no x label")
            for which, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
                offset = axis.get_major_formatter().get_offset()
                if offset:
                    found.append(f"{name}: offset notation {offset!r} on the {which} axis")
                label = axis.get_label_text() or (ax.get_xlabel() if which == "x" else "")
                if axis.get_scale() == "linear" and _COUNTING.search(label):
                    lo, hi = sorted(axis.get_view_interval())
                    locs = [v for v in axis.get_majorticklocs() if lo - 1e-9 <= v <= hi + 1e-9]
                    if any(abs(v - round(v)) > 1e-9 for v in locs):
                        found.append(f"{name}: non-integer ticks {locs} on the counting {which} "
                                     f"axis {label!r}")
            for text in (ax.get_title(), ax.get_xlabel(), ax.get_ylabel()):
                if _RAW_SUBSCRIPT.search(_MATH.sub("", text)):
                    found.append(f"{name}: raw subscript in {text!r} (use mathtext)")
            leg = ax.get_legend()
            named = set(fig_named)
            if leg is not None:
                named |= {_line_style(h) for h in leg.legend_handles if isinstance(h, mpl.lines.Line2D)}
            lines = [ln for ln in ax.get_lines() if ln.get_visible()]
            if len(lines) > 1:
                for ln in lines:
                    if _line_style(ln) not in named:
                        found.append(f"{name}: a line ({ln.get_label()!r}, colour "
                                     f"{_line_style(ln)[0]}) is not named in a legend")
            tight = ax.get_tightbbox(renderer)
            if (tight.x0 < fig_box.x0 or tight.x1 > fig_box.x1 or tight.y0 < fig_box.y0
                    or tight.y1 > fig_box.y1):
                found.append(f"{name}: text cut at the figure's edge")
        legends = [ax.get_legend() for ax in axes if ax.get_legend() is not None] + list(fig.legends)
        for leg in legends:
            box = leg.get_window_extent(renderer)
            for n, ax in enumerate(axes):
                area = ax.get_window_extent(renderer)
                if not box.overlaps(area):
                    continue
                clip = mpl.transforms.Bbox.intersection(box, area)
                for ln in ax.get_lines():
                    if ln.get_visible() and _covers(ln, clip):
                        found.append(f"axes {n} ({ax.get_title() or 'untitled'}): the legend "
                                     f"covers the line {ln.get_label()!r}")
                        break
        return found
