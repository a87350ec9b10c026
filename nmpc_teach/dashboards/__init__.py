"""Slider dashboards: one figure, re-drawn in place by one callback.

Every dashboard of the collection is a :class:`Dashboard`: a dict of ipywidgets
controls (sliders with ``continuous_update=False``, checkboxes, dropdowns), one
matplotlib figure created once, and a :meth:`Dashboard.draw` method that redraws the
axes and returns a short text of the numbers it computed. :meth:`Dashboard.update` is
the slider callback; it is a plain method so that tests can call it at the ends of every
control's range (:func:`control_extremes`) — an exception inside a widget callback
would not fail a notebook run.

The figure is created by :func:`nmpc_teach.studies.plots.new_figure` and rendered by
:meth:`Dashboard.render` (one canvas draw, the pixels of
:func:`nmpc_teach.studies.plots.png`) into an ``ipywidgets.Image``, so the plot that
changes is an ordinary widget value (a browser test can watch it) and no matplotlib
backend is needed. The studies a redraw runs go through :meth:`Dashboard.cached`: a
setting already drawn, and the runs a control does not change, are not computed again. The
axes are cleared and redrawn inside the collection's one figure style
(:func:`nmpc_teach.studies.plots.style`), and the image is shown at the PNG's own
pixel width (``figsize[0] · dpi``, 900 px by default), so the browser does not rescale it.

Controls are made by :func:`slider`, :func:`int_slider`, :func:`checkbox` and
:func:`dropdown`: each is wide enough for its label and its track (a long description does
not squeeze a slider to a stub, a checkbox's label is not cut).
"""

from __future__ import annotations

import base64
import html
import io
import math
import numbers
import re
from collections import OrderedDict

from PIL import Image

import ipywidgets as widgets
import numpy as np

from ..studies import plots

__all__ = ["Dashboard", "control_extremes", "check_control_value", "slider", "int_slider",
           "checkbox", "dropdown", "plain_text", "fixed_layout"]

_TRACK_PX = 190     # a slider's track and readout, in pixels, besides its label
_CHAR_PX = 7.5      # the width of one character of a label, in pixels (13 px sans-serif)
_PNG_LEVEL = 3      # zlib level of the rendered PNG (6, Pillow's default, costs more, saves ~5 %)


def _width_for(description):
    """A CSS width that fits the label ``description`` and a slider's track."""
    return f"{int(_CHAR_PX * len(description) + _TRACK_PX + 20)}px"


def slider(value, min, max, step, description, readout_format=".3g", width=None):
    """A FloatSlider with ``continuous_update=False`` (simulations run on release).

    Parameters
    ----------
    value : float
        The initial value.
    min, max : float
        The ends of the range.
    step : float
        The slider's step.
    description : str
        The label shown next to the slider.
    readout_format : str
        The format of the shown value.
    width : str, optional
        The whole widget's CSS width (e.g. ``"420px"``); default: wide enough for the
        description and a full track.

    Returns
    -------
    ipywidgets.FloatSlider
    """
    return widgets.FloatSlider(value=value, min=min, max=max, step=step, description=description,
                               continuous_update=False, readout_format=readout_format,
                               style={"description_width": "initial"},
                               layout=widgets.Layout(width=width or _width_for(description)))


def int_slider(value, min, max, description, step=1):
    """An IntSlider with ``continuous_update=False``.

    Parameters
    ----------
    value : int
        The initial value.
    min, max : int
        The ends of the range.
    description : str
        The label shown next to the slider.
    step : int
        The slider's step.

    Returns
    -------
    ipywidgets.IntSlider
    """
    return widgets.IntSlider(value=value, min=min, max=max, step=step, description=description,
                             continuous_update=False, style={"description_width": "initial"},
                             layout=widgets.Layout(width=_width_for(description)))


def checkbox(value, description):
    """A Checkbox whose label is shown whole (no indent, the width of its label).

    Parameters
    ----------
    value : bool
        The initial state.
    description : str
        The label shown next to the box.

    Returns
    -------
    ipywidgets.Checkbox
    """
    return widgets.Checkbox(value=bool(value), description=description, indent=False,
                            layout=widgets.Layout(width="auto", margin="2px 16px 2px 4px"))


def dropdown(options, value, description):
    """A Dropdown as wide as its label and its longest option.

    Parameters
    ----------
    options : sequence of str
        The options.
    value : str
        The initial option.
    description : str
        The label shown before the list.

    Returns
    -------
    ipywidgets.Dropdown
    """
    options = list(options)
    longest = max(len(str(o)) for o in options)
    return widgets.Dropdown(options=options, value=value, description=description,
                            style={"description_width": "initial"},
                            layout=widgets.Layout(
                                width=f"{int(_CHAR_PX * (len(description) + longest) + 60)}px"))


class Dashboard:
    """Base class: controls, one figure, one callback.

    Parameters
    ----------
    controls : dict of str to ipywidgets.ValueWidget
        The controls; their names are the keyword arguments of :meth:`draw`.
    nrows, ncols : int
        The subplot grid of the one figure.
    figsize : tuple
        Figure size in inches.
    dpi : int
        Resolution of the rendered PNG; the image is shown at its pixel width
        ``figsize[0] · dpi``.
    **subplot_kw
        Passed to ``Figure.subplots`` (e.g. ``sharex=True``, ``gridspec_kw``).

    Subclasses implement ``draw(**values) -> str``: clear and redraw ``self.axes``,
    return a short HTML/text summary of the computed numbers.

    A dashboard whose sliders run a short window of a long simulation sets
    ``full_run``, a dict of attribute values for the full length (for example
    ``{"steps": 1500}``), and reads those attributes, and ``self.progress``, in ``draw``.
    Its widget then has a button that runs the full length once, with a progress bar
    (:meth:`run_full`); the sliders keep working on the short window.
    """

    full_run = None

    def __init__(self, controls, nrows=1, ncols=1, figsize=(plots.WIDTH, 4), dpi=plots.DPI,
                 **subplot_kw):
        self.controls = dict(controls)
        self.fig, self.axes = plots.new_figure(figsize, nrows, ncols, **subplot_kw)
        self.dpi = dpi
        px = plots.pixel_width(self.fig, dpi)
        self.image = widgets.Image(format="png",
                                   layout=widgets.Layout(width=f"{px}px", height="auto"))
        self.text = widgets.HTML()
        self.summary = ""
        self.progress = False
        self._box = None
        self._cache = OrderedDict()
        self._rendered = False

    #: How many results :meth:`cached` keeps (the least recently used goes first).
    cache_size = 64

    def cached(self, func, *args, **kwargs):
        """``func(*args, **kwargs)``, computed once per argument set (and per ``steps``).

        A slider moved back to a setting already drawn does not run its study again, and a
        control that changes only some of a redraw's runs recomputes only those. The key
        is the function, its arguments (numbers, strings, bools: hashable) and the
        dashboard's ``steps`` and ``start`` attributes (a full-length run is its own entry).

        Parameters
        ----------
        func : callable
            A deterministic study function (its result is not changed by the caller).
        *args, **kwargs
            Its arguments; they must be hashable.

        Returns
        -------
        object
            What ``func`` returned for these arguments.
        """
        window = tuple(getattr(self, name, None) for name in ("steps", "start"))
        key = (func, args, tuple(sorted(kwargs.items())), window)
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        out = func(*args, **kwargs)
        self._cache[key] = out
        while len(self._cache) > self.cache_size:
            self._cache.popitem(last=False)
        return out

    def render(self):
        """The figure as PNG bytes: one draw of the canvas, then the pixels encoded.

        The same pixels as :func:`nmpc_teach.studies.plots.png` (``savefig``), which draws
        the figure twice when it has a layout engine (once for the layout, once to render)
        and is the larger part of a redraw's time; the first image of a dashboard is
        ``savefig``'s (a fresh figure's layout settles in its first pass).

        Returns
        -------
        bytes
        """
        if not self._rendered:     # the first image (outside any callback): savefig's two passes
            self._rendered = True   # settle a fresh figure's layout; later draws start from it
            return plots.png(self.fig, self.dpi)
        if self.fig.get_dpi() != self.dpi:
            self.fig.set_dpi(self.dpi)
        with plots.style():
            self.fig.canvas.draw()
            rgba = np.asarray(self.fig.canvas.buffer_rgba())
        buf = io.BytesIO()
        Image.fromarray(rgba).save(buf, format="png", compress_level=_PNG_LEVEL)
        return buf.getvalue()

    # -- to be written by subclasses ---------------------------------------------------
    def draw(self, **values):  # pragma: no cover - abstract
        """Redraw ``self.axes`` (already cleared) for the given control values.

        Implemented by each subclass; called by :meth:`update`.

        Parameters
        ----------
        **values
            One keyword per control: its name in ``self.controls`` and its value.

        Returns
        -------
        str
            A short HTML/text summary of the numbers computed for the figure.
        """
        raise NotImplementedError

    # -- the callback ------------------------------------------------------------------
    def values(self):
        """The controls' current values.

        Returns
        -------
        dict of str to object
            Control name -> its widget's ``value``.
        """
        return {name: w.value for name, w in self.controls.items()}

    def update(self, **values):
        """Redraw for the given control values (missing ones: the controls' values).

        The slider callback. Unknown names, and values a control could not take (outside
        a slider's range, not one of a dropdown's options, not a bool for a checkbox),
        raise ``ValueError`` naming the control (see :func:`check_control_value`).

        Parameters
        ----------
        **values
            Control name -> value; names not given take the control's current value.

        Returns
        -------
        str
            The summary as plain text (the widget shows it as HTML, ``self.summary``).

        Raises
        ------
        ValueError
            For an unknown control name or a value the control could not take.
        """
        unknown = set(values) - set(self.controls)
        if unknown:
            raise ValueError(f"unknown control(s) {sorted(unknown)}; "
                             f"known: {sorted(self.controls)}")
        for name, value in values.items():
            check_control_value(name, self.controls[name], value)
        vals = {**self.values(), **values}
        with plots.style():          # ax.clear() re-reads rcParams: clear and draw in the style
            for ax in self.axes:
                ax.clear()
                plots.plain_axes(ax)
            self.summary = self.draw(**vals) or ""
            self.image.value = self.render()
        self.text.value = self.summary
        return plain_text(self.summary)

    def _on_change(self, change):
        self.update()

    def run_full(self, progress=False):
        """Redraw once at full length (the attributes of ``full_run``), then return to the
        short window.

        Parameters
        ----------
        progress : bool
            Show a tqdm progress bar.

        Returns
        -------
        str
            The summary as plain text (as :meth:`update`).
        """
        if not self.full_run:
            raise ValueError(f"{type(self).__name__} has no full-length run")
        saved = {name: getattr(self, name) for name in self.full_run}
        try:
            for name, value in self.full_run.items():
                setattr(self, name, value)
            self.progress = bool(progress)
            return self.update()
        finally:
            for name, value in saved.items():
                setattr(self, name, value)
            self.progress = False

    def _full_run_widgets(self):
        out = widgets.Output()
        steps = self.full_run.get("steps")
        button = widgets.Button(description=f"run the full {steps} steps" if steps else "full run",
                                layout=widgets.Layout(width="auto"))

        def on_click(_):
            button.disabled = True
            try:
                with out:
                    out.clear_output()
                    self.run_full(progress=True)
            finally:
                button.disabled = False

        button.on_click(on_click)
        return [widgets.HBox([button, out])]

    def widget(self):
        """The dashboard as one widget; the first draw happens here, outside any callback.

        Returns
        -------
        ipywidgets.VBox
            The controls (three a row), the full-run button if any, the figure and the
            summary; built once and reused.
        """
        if self._box is None:
            self.update()
            for w in self.controls.values():
                w.observe(self._on_change, names="value")
            wrap = widgets.Layout(flex_flow="row wrap", align_items="center")
            rows = [widgets.HBox(list(c), layout=wrap)
                    for c in _chunks(list(self.controls.values()), 3)]
            if self.full_run:
                rows += self._full_run_widgets()
            self._box = widgets.VBox(rows + [self.image, self.text])
        return self._box

    def caption(self):
        """The control values the current figure was drawn with, as one line of text.

        Returns
        -------
        str
            ``"Drawn with: <label> = <value>, ..."``, each control by its label (a
            dropdown by its shown option, a checkbox as on/off).
        """
        parts = []
        for w in self.controls.values():
            if isinstance(w, widgets.Checkbox):
                shown = "on" if w.value else "off"
            elif isinstance(w, widgets.Dropdown):
                shown = str(w.label)
            elif isinstance(w.value, numbers.Real) and not isinstance(w.value, bool):
                shown = f"{w.value:g}".replace("-", "\u2212")
            else:
                shown = str(w.value)
            label = w.description.rstrip()
            # a label that ends in its relation ("|u| ≤", "y ≥") takes the value directly
            parts.append(f"{label} {shown}" if label.endswith(("≤", "≥", "=", "<", ">")) else
                         f"{label} = {shown}")
        return "Drawn with: " + ", ".join(parts)

    def _repr_mimebundle_(self, include=None, exclude=None):
        """The widget's output, plus its current figure, numbers line and control values.

        JupyterLab shows the live widget; a page without a kernel (the documentation site,
        nbconvert) cannot, and shows the HTML instead: the figure as a PNG, the numbers
        line under it and a caption naming the slider values it was drawn with.
        """
        data = dict(self.widget()._repr_mimebundle_())
        png = base64.b64encode(self.image.value).decode("ascii")
        data["image/png"] = png
        data["text/html"] = (
            '<div class="nmpc-dashboard">'
            f'<img src="data:image/png;base64,{png}" alt="the dashboard\'s figure">'
            f'<div class="nmpc-dashboard-numbers">{self.summary}</div>'
            f'<p class="nmpc-dashboard-caption"><em>{html.escape(self.caption())}</em> '
            '(a static page: run the notebook to move the sliders)</p></div>')
        return data


def fixed_layout(fig, axes, **pars):
    """Replace the figure's constrained layout by fixed subplot parameters.

    The constrained-layout pass roughly doubles the time of each redraw; a dashboard's
    axes do not change, so fixed margins are enough.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The dashboard's figure.
    axes : sequence of matplotlib Axes
        Its axes, placed again on the fixed grid.
    **pars
        ``left``, ``right``, ``bottom``, ``top``, ``wspace``, ``hspace`` as in
        ``Figure.subplots_adjust``.
    """
    fig.set_layout_engine("none")
    fig.subplotpars.update(**pars)
    for ax in axes:
        ax.set_position(ax.get_subplotspec().get_position(fig))


def plain_text(markup):
    """The text of a small HTML summary: ``<br>`` as a new line, other tags dropped.

    Parameters
    ----------
    markup : str
        The HTML of a dashboard's summary.

    Returns
    -------
    str
        The text, HTML entities unescaped.
    """
    text = re.sub(r"<br\s*/?>", "\n", markup, flags=re.I)
    return html.unescape(re.sub(r"<[^>]+>", "", text))


def check_control_value(name, widget, value):
    """Check that ``widget`` (the control ``name``) could take ``value``.

    Parameters
    ----------
    name : str
        The control's name (used in the message).
    widget : ipywidgets.ValueWidget
        The control: a dropdown-like widget (``options``), a checkbox (a bool value) or a
        slider (``min``/``max``; an integer slider also requires an integer).
    value : object
        The candidate value, as passed to :meth:`Dashboard.update`.

    Raises
    ------
    ValueError
        When ``value`` is not one of the options, not a bool for a checkbox, not a finite
        number within ``[min, max]`` for a slider, or not an integer for an integer slider.
    """
    if hasattr(widget, "options") and widget.options:
        opts = _ends(widget)
        if not any(value == o for o in opts):
            raise ValueError(f"{name}={value!r} is not one of its options {opts}")
        return
    if isinstance(widget.value, bool):
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{name} must be True or False, got {value!r}")
        return
    if hasattr(widget, "min") and hasattr(widget, "max"):
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real) \
                or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number in [{widget.min}, {widget.max}], "
                             f"got {value!r}")
        if isinstance(widget.value, int) and not float(value).is_integer():
            raise ValueError(f"{name} must be an integer in [{widget.min}, {widget.max}], "
                             f"got {value!r}")
        tol = 1e-9 * max(1.0, abs(widget.max - widget.min))
        if not widget.min - tol <= value <= widget.max + tol:
            raise ValueError(f"{name}={value!r} is outside its slider's range "
                             f"[{widget.min}, {widget.max}]")


def _chunks(seq, n):
    return [seq[i:i + n] for i in range(0, len(seq), n)]


def _ends(w):
    if hasattr(w, "options") and w.options:
        opts = [o[1] if isinstance(o, tuple) else o for o in w.options]
        return list(opts)
    if isinstance(w.value, bool):
        return [False, True]
    if hasattr(w, "min") and hasattr(w, "max"):
        return [w.min, w.max]
    return [w.value]


def control_extremes(dashboard):
    """Yield control-value dicts: each control at each end of its range, the others at
    their defaults, and all controls at their low ends and at their high ends together;
    each distinct setting once (a control whose default is an end gives no repeat).

    Used by the tests to call every slider callback at the ends of its range.

    Parameters
    ----------
    dashboard : Dashboard
        The dashboard whose ``controls`` are varied: a slider's ends are its ``min`` and
        ``max``, a dropdown's every option, a checkbox's ``False`` and ``True``.

    Yields
    ------
    dict of str to object
        Control values for :meth:`Dashboard.update`.
    """
    defaults = dashboard.values()
    ends = {name: _ends(w) for name, w in dashboard.controls.items()}
    settings = [{**defaults, name: v} for name, vals in ends.items() for v in vals]
    settings += [{name: vals[0] for name, vals in ends.items()},
                 {name: vals[-1] for name, vals in ends.items()}]
    seen = []
    for values in settings:
        if values not in seen:
            seen.append(values)
            yield values
