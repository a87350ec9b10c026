"""The package's one figure renderer: every study, dashboard and the figures command draw
on a :func:`new_figure` and show or save it through :func:`png`, :func:`show` or
:func:`save`.

Figures are ``matplotlib.figure.Figure`` objects with their own Agg canvas: no pyplot, no
global backend, so the same code renders in a notebook kernel, in a test and on the
command line, and a figure is never shown as its text repr (``display(fig)`` of a bare
``Figure`` in a kernel where pyplot was never used shows only ``<Figure size ...>``).
"""

from __future__ import annotations

import io
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["DPI", "new_figure", "png", "show", "save"]

DPI = 100
"""Resolution of every PNG, in dots per inch."""


def new_figure(figsize=(8, 5), nrows=None, ncols=1, **subplot_kw):
    """A figure with its own Agg canvas and a constrained layout.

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
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    if nrows is None:
        return fig
    return fig, fig.subplots(nrows, ncols, squeeze=False, **subplot_kw).ravel()


def png(fig, dpi=DPI):
    """The figure as PNG bytes.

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
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def show(fig, dpi=DPI):
    """Display the figure in a notebook as an image (``image/png``).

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

    display(Image(data=png(fig, dpi), format="png"))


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
    fig.savefig(path, format="png", dpi=dpi)
    return path
