"""The package's one figure renderer and its one style: every study, dashboard and the
figures command draw on a :func:`new_figure`, inside :func:`style`, and show or save it
through :func:`png`, :func:`show` or :func:`save`.

Figures are ``matplotlib.figure.Figure`` objects with their own Agg canvas: no pyplot, no
global backend, so the same code renders in a notebook kernel, in a test and on the
command line, and a figure is never shown as its text repr (``display(fig)`` of a bare
``Figure`` in a kernel where pyplot was never used shows only ``<Figure size ...>``).

The style (:data:`STYLE`: font sizes, line widths, a colour-blind-safe colour cycle, grid,
legend frame, no offset notation, mathtext) is applied with ``matplotlib.rc_context``, never
to the user's global ``rcParams``. Matplotlib reads most settings when an artist is
created, so drawing happens inside :func:`style` too: figure functions are decorated with
``@styled``, and the dashboards clear and redraw their axes inside it. Colours named
``"C0"``, ``"C1"``, ... are looked up when the figure is rendered: render with :func:`png`,
:func:`show` or :func:`save` (inside the style), not with a bare ``fig.savefig``. Figures are
:data:`WIDTH` inches wide and rendered at :data:`DPI`: a PNG of ``WIDTH · DPI`` = 900
pixels, the width at which JupyterLab shows it in a notebook column (no rescaling).

What a referee would flag that can be checked mechanically (an axis without label, offset
notation, fractional ticks on a counting axis, a line the legend does not name, a legend over
data, text cut at the figure's edge) is checked by the tests (``tests/figure_checks.py``) on
every figure function and dashboard.
"""

from __future__ import annotations

import functools
import io
from pathlib import Path

import matplotlib as mpl
from cycler import cycler
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator, ScalarFormatter

__all__ = ["DPI", "WIDTH", "COLORS", "STYLE", "REFERENCE", "BOUND", "SWITCH", "style", "styled",
           "new_figure", "png", "show", "save", "integer_ticks", "legend_outside", "pixel_width",
           "plain_axes",
           "NoOffsetFormatter", "IntegerLocator"]

DPI = 100
"""Resolution of every PNG, in dots per inch (a :data:`WIDTH`-inch figure is 900 px wide)."""

WIDTH = 9.0
"""Width of the collection's figures, in inches: ``WIDTH · DPI`` pixels fill a notebook column."""

COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#7F7F7F", "#F0E442")
"""The colour cycle (Okabe and Ito's colour-blind-safe palette): ``"C0"`` blue, ``"C1"``
vermillion, ``"C2"`` green, ``"C3"`` purple, ``"C4"`` orange, ``"C5"`` sky blue."""

STYLE = {
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "font.size": 10,
    "axes.titlesize": 10,
    "axes.labelsize": 10,
    "figure.titlesize": 11,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "legend.fontsize": 8.5,
    "legend.title_fontsize": 8.5,
    "legend.framealpha": 0.9,
    "legend.edgecolor": "0.8",
    "legend.borderaxespad": 0.4,
    "lines.linewidth": 1.3,
    "lines.markersize": 4.5,
    "axes.linewidth": 0.8,
    "axes.prop_cycle": cycler(color=COLORS),
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "axes.formatter.useoffset": False,
    "axes.formatter.use_mathtext": True,
    "axes.formatter.limits": (-4, 5),
    "mathtext.fontset": "dejavusans",
    "image.cmap": "viridis",
}
"""The rcParams of every figure (applied by :func:`style`)."""

REFERENCE = {"color": "black", "ls": ":", "lw": 1.5, "zorder": 2.5}
"""Line style of a reference (drawn over the lines that track it)."""

BOUND = {"color": "0.35", "ls": "--", "lw": 0.9}
"""Line style of a bound (a constraint's limit)."""

SWITCH = {"color": COLORS[2], "ls": "-.", "lw": 1.0}
"""Line style of an event in time, such as the step at which the correction is switched on."""


def style():
    """The collection's figure style as a context manager.

    ``with style(): ...`` applies :data:`STYLE` inside the block only
    (``matplotlib.rc_context``); the user's global ``rcParams`` are untouched.

    Returns
    -------
    contextlib.AbstractContextManager
    """
    return mpl.rc_context(STYLE)


def styled(func):
    """Decorate a figure or draw function: its body runs inside :func:`style`.

    Parameters
    ----------
    func : callable
        The function.

    Returns
    -------
    callable
        The function with the same signature and docstring.
    """
    @functools.wraps(func)
    def in_style(*args, **kwargs):
        with style():
            return func(*args, **kwargs)
    return in_style


class NoOffsetFormatter(ScalarFormatter):
    """Tick labels without offset text: a power of ten goes into every label (``2×10⁻⁷``).

    Matplotlib's default puts an offset or a ``×10⁻⁷`` above the axis, where it is missed
    or read as part of the title; :data:`STYLE` turns the offset off, and this formatter
    writes the scale of very small or large values into each tick label.

    Parameters
    ----------
    useOffset, useMathText, useLocale, usetex : bool, optional
        As ``matplotlib.ticker.ScalarFormatter`` (default: the rcParams, in :func:`style`
        no offset and mathtext); an offset is never shown.
    """

    def get_offset(self):
        """No offset text.

        Returns
        -------
        str
            Always ``""``.
        """
        return ""

    def __call__(self, x, pos=None):
        """The label of the tick at ``x``.

        Parameters
        ----------
        x : float
            The tick's value.
        pos : int, optional
            The tick's position (unused).

        Returns
        -------
        str
        """
        label = super().__call__(x, pos)
        # the attribute is private from matplotlib 3.11 on, public before
        oom = vars(self).get("_orderOfMagnitude", vars(self).get("orderOfMagnitude", 0))
        if not oom or not label or abs(x) < 1e-300:
            return label
        power = rf"\times10^{{{oom}}}"
        return label[:-1] + power + "$" if label.endswith("$") else f"{label}×10^{oom}"


class IntegerLocator(MaxNLocator):
    """Ticks at integers only (also when the view spans less than one: one tick)."""

    def __init__(self):
        super().__init__(integer=True, steps=[1, 2, 5, 10])

    def __call__(self):
        """The tick locations.

        Returns
        -------
        list of float
        """
        lo, hi = sorted(self.axis.get_view_interval())
        ticks = [v for v in super().__call__() if abs(v - round(v)) < 1e-9]
        return ticks or [float(round((lo + hi) / 2))]


def plain_axes(ax):
    """Give the axes' linear axes the :class:`NoOffsetFormatter` (after ``ax.clear()`` too).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes.
    """
    for axis in (ax.xaxis, ax.yaxis):
        if axis.get_scale() == "linear":
            axis.set_major_formatter(NoOffsetFormatter())


def new_figure(figsize=(WIDTH, 5), nrows=None, ncols=1, **subplot_kw):
    """A figure with its own Agg canvas and a constrained layout, made in :func:`style`.

    Its axes tick without offset text (:func:`plain_axes`).

    Parameters
    ----------
    figsize : tuple of float
        Width and height in inches.
    nrows : int, optional
        When given, also create an ``nrows`` × ``ncols`` grid of axes.
    ncols : int
        Columns of the grid (with ``nrows``).
    **subplot_kw
        Passed to ``Figure.subplots`` (``sharex=True``, ``gridspec_kw=...``).

    Returns
    -------
    Figure or (Figure, ndarray of Axes)
        The figure; with ``nrows``, also its axes as a flat array.
    """
    with style():
        fig = Figure(figsize=figsize, layout="constrained", dpi=DPI)
        FigureCanvasAgg(fig)
        if nrows is None:
            return fig
        axes = fig.subplots(nrows, ncols, squeeze=False, **subplot_kw).ravel()
        for ax in axes:
            plain_axes(ax)
        return fig, axes


def pixel_width(fig, dpi=DPI):
    """The width in pixels of the figure's PNG at ``dpi`` (the width to show it at).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure of :func:`new_figure` or a dashboard's.
    dpi : int
        Dots per inch of the PNG.

    Returns
    -------
    int
        ``figwidth · dpi``, rounded.
    """
    return int(round(fig.get_figwidth() * dpi))


def png(fig, dpi=DPI):
    """The figure as PNG bytes (rendered in :func:`style`).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    dpi : int
        Resolution.

    Returns
    -------
    bytes
    """
    buf = io.BytesIO()
    with style():
        fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def show(fig, dpi=DPI):
    """Display the figure in a notebook as an image (``image/png``) at its pixel size.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    dpi : int
        Resolution.

    Returns
    -------
    None
    """
    from IPython.display import Image, display

    display(Image(data=png(fig, dpi), format="png", width=pixel_width(fig, dpi)))


def save(fig, path, dpi=DPI):
    """Write the figure to a PNG file (its folder is created).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or pathlib.Path
        The file.
    dpi : int
        Resolution.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(png(fig, dpi))
    return path


def integer_ticks(ax, axis="x"):
    """Ticks at integers only, for an axis that counts (steps, iterations, horizons).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes.
    axis : {"x", "y"}
        Which of its axes.
    """
    getattr(ax, f"{axis}axis").set_major_locator(IntegerLocator())


def legend_outside(ax, **kwargs):
    """The axes' legend to the right of it, top-aligned: it never covers data.

    With the constrained layout of :func:`new_figure` the axes shrink to make room.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes.
    **kwargs
        Passed to ``Axes.legend`` (``handles``, ``labels``, ``ncol``, ``title``...).

    Returns
    -------
    matplotlib.legend.Legend
    """
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kwargs)
