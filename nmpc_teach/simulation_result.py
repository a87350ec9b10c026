"""The record of one closed-loop run of :func:`nmpc_teach.simulate`, and its metrics.

:class:`SimulationResult` holds every signal of the loop, one row per step (1-D arrays with
one input and one output, ``(steps, n)`` per channel with several), and computes the numbers
the notebooks report over a window: RMS and largest tracking error, bound violations, the
input's range and moves; :meth:`SimulationResult.plot` draws it (any numbers of inputs and
outputs).
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field

import numpy as np

from ._checks import as_int, as_real

__all__ = ["SimulationResult", "VIOLATION_SIGNALS"]

VIOLATION_SIGNALS = ("y", "u", "du")
"""The signals :meth:`SimulationResult.violation` measures."""


@dataclass
class SimulationResult:
    """Every signal of a closed-loop run.

    With several inputs or outputs ``y``, ``r`` are ``(steps, ny)`` and ``u``, ``du``
    ``(steps, nu)``, and the metrics are per channel (an array of ``ny`` or ``nu``
    entries where a SISO run gives a float); a SISO run keeps the 1-D arrays below.

    Attributes
    ----------
    t : ndarray (steps,)
        Time ``k · ts``.
    x : ndarray (steps+1, m)
        Plant states ``x(0) ... x(steps)``.
    x_hat : ndarray (steps, m)
        The states the controller used (NaN while the observer starts up).
    y : ndarray (steps,)
        Measured outputs ``y(k)`` (with noise, if any).
    u, du : ndarray (steps,)
        Applied inputs ``u(k)`` and moves ``Δu(k) = u(k) − u(k−1)``.
    r : ndarray (steps,)
        The reference ``r(k)``.
    status : ndarray of str (steps,)
        The controller's status per step.
    ok : ndarray of bool (steps,)
        True where the input came from a converged QP (or its plan).
    slack : ndarray (steps,)
        The largest output-constraint slack per step.
    models : list
        The corrected model used per step (None where the nominal one was).

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> m = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0])
    >>> mpc = nt.NMPC(m, nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.1, u_min=-1, u_max=1))
    >>> res = nt.simulate(m, mpc, 1.0, 80, np.zeros(2))
    >>> res.y.shape, res.x.shape, res.status[0]
    ((80,), (81, 2), 'optimal')
    >>> met = res.metrics(start=60)
    >>> met["rms_error"] < 1e-3, met["u_min"] >= -1, met["steps_not_ok"]
    (True, True, 0)
    """

    t: np.ndarray
    x: np.ndarray
    x_hat: np.ndarray
    y: np.ndarray
    u: np.ndarray
    du: np.ndarray
    r: np.ndarray
    status: np.ndarray
    ok: np.ndarray
    slack: np.ndarray
    models: list = field(default_factory=list, repr=False)

    @property
    def error(self):
        """Tracking error ``y(k) − r(k)``."""
        return self.y - self.r

    def _window(self, start, stop):
        n = self.y.shape[0]             # steps (y is (steps, ny) with several outputs)
        start = 0 if start is None else as_int(start, "start")
        stop = n if stop is None else as_int(stop, "stop")
        if not 0 <= start < stop <= n:
            raise ValueError(f"window must satisfy 0 <= start < stop <= {n}, "
                             f"got start={start}, stop={stop}")
        return slice(start, stop)

    def rms_error(self, start=None, stop=None):
        """RMS of ``y − r`` over steps ``start ... stop−1``.

        Parameters
        ----------
        start : int, optional
            First step of the window (default 0).
        stop : int, optional
            One past the last step of the window (default: the end of the run).

        Returns
        -------
        float or ndarray (ny,)
            ``sqrt(mean((y(k) − r(k))²))`` (per output with several).

        Raises
        ------
        ValueError
            Unless ``start`` and ``stop`` are integers with ``0 ≤ start < stop ≤ steps``.
        """
        e = self.error[self._window(start, stop)]
        if e.ndim == 2:                  # per output
            return np.sqrt(np.mean(e ** 2, axis=0))
        return float(np.sqrt(np.mean(e ** 2)))

    def max_error(self, start=None, stop=None):
        """Largest ``|y − r|`` over steps ``start ... stop−1``.

        Parameters
        ----------
        start : int, optional
            First step of the window (default 0).
        stop : int, optional
            One past the last step of the window (default: the end of the run).

        Returns
        -------
        float or ndarray (ny,)
            Per output with several.

        Raises
        ------
        ValueError
            Unless ``start`` and ``stop`` are integers with ``0 ≤ start < stop ≤ steps``.
        """
        e = np.abs(self.error[self._window(start, stop)])
        return e.max(axis=0) if e.ndim == 2 else float(np.max(e))

    def violation(self, lo=None, hi=None, signal="y", start=None, stop=None):
        """Largest violation of ``lo ≤ signal ≤ hi`` (0 when respected).

        Parameters
        ----------
        lo, hi : float, array_like or None
            The bounds (None: no bound on that side), e.g. ``y_min, y_max`` of (9); per
            channel (an array of ``ny`` or ``nu``) for a run with several.
        signal : {"y", "u", "du"}
            The recorded signal to check: output (9), input (8) or input rate (10).
        start, stop : int, optional
            The window of steps ``start ... stop−1`` (default: the whole run).

        Returns
        -------
        float or ndarray
            ``max(lo − signal, signal − hi)`` over the window, at least 0 (per channel for a
            run with several inputs or outputs).

        Raises
        ------
        ValueError
            If ``signal`` is not one of ``"y"``, ``"u"``, ``"du"``, ``lo``/``hi`` is NaN or
            not a number, ``lo > hi``, or the window is bad (see :meth:`rms_error`).
        """
        if signal not in VIOLATION_SIGNALS:
            raise ValueError(f"signal must be one of {VIOLATION_SIGNALS}, got {signal!r}")
        if getattr(self, signal).ndim == 2:
            return _channel_violation(getattr(self, signal)[self._window(start, stop)], lo, hi,
                                      signal)
        if lo is not None:
            lo = as_real(lo, "lo", allow_inf=True)
        if hi is not None:
            hi = as_real(hi, "hi", allow_inf=True)
        if lo is not None and hi is not None and lo > hi:
            raise ValueError(f"lo must be ≤ hi, got lo={lo!r} > hi={hi!r}")
        v = getattr(self, signal)[self._window(start, stop)]
        worst = 0.0
        if lo is not None:
            worst = max(worst, float(np.max(lo - v)))
        if hi is not None:
            worst = max(worst, float(np.max(v - hi)))
        return worst

    def metrics(self, start=None, stop=None, y_min=None, y_max=None):
        """A dict of the numbers the notebooks report over one window.

        Parameters
        ----------
        start : int, optional
            First step of the window (default 0).
        stop : int, optional
            One past the last step of the window (default: the end of the run).
        y_min, y_max : float, optional
            Output bounds for ``"y_violation"`` (None: no bound on that side).

        Returns
        -------
        dict
            ``"rms_error"``, ``"max_error"`` (floats, of ``y − r``), ``"y_violation"``
            (see :meth:`violation`), ``"u_min"``, ``"u_max"``, ``"du_max_abs"`` (floats)
            and ``"steps_not_ok"`` (int: steps whose input did not come from a solved QP).
            With several inputs or outputs each but the last is an array per channel.

        Raises
        ------
        ValueError
            If the window is bad (see :meth:`rms_error`) or ``y_min > y_max`` (see
            :meth:`violation`).
        """
        w = self._window(start, stop)
        if self.u.ndim == 2 or self.y.ndim == 2:
            return {"rms_error": self.rms_error(start, stop),
                    "max_error": self.max_error(start, stop),
                    "y_violation": self.violation(y_min, y_max, "y", start, stop),
                    "u_min": self.u[w].min(axis=0), "u_max": self.u[w].max(axis=0),
                    "du_max_abs": np.abs(self.du[w]).max(axis=0),
                    "steps_not_ok": int(np.sum(~self.ok[w]))}
        return {
            "rms_error": self.rms_error(start, stop),
            "max_error": self.max_error(start, stop),
            "y_violation": self.violation(y_min, y_max, "y", start, stop),
            "u_min": float(self.u[w].min()),
            "u_max": float(self.u[w].max()),
            "du_max_abs": float(np.abs(self.du[w]).max()),
            "steps_not_ok": int(np.sum(~self.ok[w])),
        }


    # -- the figure ----------------------------------------------------------------------
    def channels(self):
        """``(nu, ny)``: the numbers of inputs and outputs of the run.

        Returns
        -------
        tuple of int
        """
        return ((1 if self.u.ndim == 1 else self.u.shape[1]),
                (1 if self.y.ndim == 1 else self.y.shape[1]))

    def plot(self, settings=None, title="", **bounds):
        """Draw the run: every output with its reference and bounds (9), every input with
        its bounds (8), every move ``Δu`` with its bounds (10), one panel per channel.

        Panels are stacked top to bottom, outputs ``y_1 … y_ny``, then inputs
        ``u_1 … u_nu``, then moves ``Δu_1 … Δu_nu`` (three panels for a SISO run), sharing
        the step axis. Steps whose input did not come from a solved problem (``ok``
        False) are marked with a cross on the outputs.

        Parameters
        ----------
        settings : MPCSettings, optional
            Supplies the bounds (:meth:`~nmpc_teach.MPCSettings.channel_bounds`); its
            ``nu``, ``ny`` must be the run's.
        title : str
            The figure's title (none when empty).
        **bounds
            ``y_min``, ``y_max``, ``u_min``, ``u_max``, ``du_min``, ``du_max``: a number
            (every channel), an array per channel, or None; each given one replaces the
            settings' bound.

        Returns
        -------
        matplotlib.figure.Figure
            With its own Agg canvas (no pyplot); a notebook shows it as a PNG when it is
            the cell's value, and ``fig.savefig(path)`` saves it.

        Raises
        ------
        ValueError
            On a bound name that is none of the six, a bound of the wrong number of
            channels, or settings of other ``nu``, ``ny`` than the run's.

        Examples
        --------
        >>> import numpy as np, nmpc_teach as nt
        >>> m = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0])
        >>> s = nt.MPCSettings(Hp=10, Hu=3, u_min=-1, u_max=1)
        >>> fig = nt.simulate(m, nt.NMPC(m, s), 1.0, 40, np.zeros(2)).plot(s)
        >>> [ax.get_ylabel() for ax in fig.axes][:2], len(fig.axes)
        (['output $y$', 'input $u$'], 3)
        """
        nu, ny = self.channels()
        lims = _plot_bounds(settings, bounds, nu, ny)
        return _draw(self, lims, nu, ny, title)


_BOUND_NAMES = ("y_min", "y_max", "u_min", "u_max", "du_min", "du_max")


def _plot_bounds(settings, given, nu, ny):
    """The six bounds as arrays per channel (±inf: none), from the settings and the keywords."""
    bad = sorted(set(given) - set(_BOUND_NAMES))
    if bad:
        raise ValueError(f"plot() takes the bounds {_BOUND_NAMES} as keywords, got {bad}")
    if (settings is not None
            and (getattr(settings, "nu", nu), getattr(settings, "ny", ny)) != (nu, ny)):
        raise ValueError(f"the settings have nu={settings.nu}, ny={settings.ny} "
                         f"but the run has {nu} "
                         f"input(s) and {ny} output(s); pass the settings the controller used "
                         f"(controller.settings)")
    out = {}
    for name in _BOUND_NAMES:
        n = ny if name.startswith("y") else nu
        free = -np.inf if name.endswith("min") else np.inf
        if name in given:
            v = given[name]
            arr = np.full(n, free) if v is None else np.asarray(v, dtype=float)
            if arr.ndim == 0:
                arr = np.full(n, float(arr))
            if arr.shape != (n,):
                raise ValueError(f"{name} must be a number, None or {n} numbers "
                                 f"(one per channel), got {v!r}")
            out[name] = np.where(np.isnan(arr), free, arr)
        elif settings is not None:
            out[name] = np.asarray(settings.channel_bounds(name), dtype=float)
        else:
            out[name] = np.full(n, free)
    return out


def _draw(res, lims, nu, ny, title):
    """The figure of :meth:`SimulationResult.plot`."""
    from matplotlib.ticker import MaxNLocator

    panels = ([("y", i) for i in range(ny)] + [("u", j) for j in range(nu)]
              + [("du", j) for j in range(nu)])
    fig = _new_figure(figsize=(9.0, 0.6 + 1.55 * len(panels)), layout="constrained")
    axs = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    k = np.arange(res.y.shape[0])
    bad = ~np.asarray(res.ok, dtype=bool)
    words = {"y": "output", "u": "input", "du": "move"}
    for ax, (sig, i) in zip(axs, panels):
        data = getattr(res, sig)
        many = ny if sig == "y" else nu
        v = data if data.ndim == 1 else data[:, i]
        sym = (r"\Delta u" if sig == "du" else sig) + (f"_{i + 1}" if many > 1 else "")
        ax.step(k, v, where="post", color="#0072B2", lw=1.3, label=f"${sym}$")
        if sig == "y":
            r = res.r if res.r.ndim == 1 else res.r[:, i]
            ax.step(k, r, where="post", color="black", ls=":", lw=1.5, zorder=2.5,
                    label=f"reference $r{sym[1:]}$")
            if bad.any():
                ax.plot(k[bad], v[bad], "x", color="#D55E00", ms=4.5,
                        label="not solved (input held)")
        lo, hi = lims[f"{sig}_min"][i], lims[f"{sig}_max"][i]
        label = _bound_label(sym, lo, hi)
        for b in (lo, hi):
            if np.isfinite(b):
                ax.axhline(b, color="0.35", ls="--", lw=0.9, label=label)
                label = None
        ax.set_ylabel(f"{words[sig]} ${sym}$")
        ax.grid(True, alpha=0.35, lw=0.6)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8.5)
    axs[-1].set_xlabel("step $k$")
    axs[-1].xaxis.set_major_locator(MaxNLocator(integer=True))
    if title:
        fig.suptitle(title)
    return fig


def _bound_label(sym, lo, hi):
    parts = (([f"{lo:g}"] if np.isfinite(lo) else []) + [sym]
             + ([f"{hi:g}"] if np.isfinite(hi) else []))
    return ("bounds $" if len(parts) == 3 else "bound $") + r" \leq ".join(parts) + "$"


def _new_figure(**kwargs):
    """A matplotlib ``Figure`` with its own Agg canvas (no pyplot, no global backend) that a
    notebook shows as a PNG when it is a cell's value (its ``_repr_png_``)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)

    def _repr_png_():
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=100)
        return buf.getvalue()
    fig._repr_png_ = _repr_png_
    return fig


def _channel_violation(v, lo, hi, signal):
    """:meth:`SimulationResult.violation` per channel of a 2-D signal ``v`` (steps, n)."""
    n = v.shape[1]
    worst = np.zeros(n)
    for side, b in ((1.0, lo), (-1.0, hi)):
        if b is None:
            continue
        arr = np.asarray(b, dtype=float)
        if arr.ndim and arr.shape != (n,) or np.isnan(arr).any():
            raise ValueError(f"{'lo' if side > 0 else 'hi'} must be a number, None or {n} numbers "
                             f"(one per channel of {signal}), got {b!r}")
        worst = np.maximum(worst, np.max(side * (arr - v), axis=0))
    return worst
