"""The input signal of Example 2's Fig. 5b, measured: how rough it is, how often it flips,
what Section IV's estimate and its guard do on the flipping steps, and a zoom of it.

The paper says of Fig. 5b that "model uncertainty does not affect the control input
signal". A plot of ``u`` within its bound does not show that: a period-2 oscillation of the
actuator also stays within the bound. :func:`input_roughness` (the mean move
``|u(k) − u(k−1)|``) and :func:`input_sign_flips` (the share of steps at which the move
changes sign, both moves larger than 0.05) measure it; :func:`flip_mechanism` compares the
correction's estimate on the flipping steps with the other steps.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .._checks import as_int
from . import plots

__all__ = ["input_roughness", "input_sign_flips", "flip_steps", "flip_mechanism",
           "mechanism_table", "input_zoom_figure"]


def input_roughness(u, start=0):
    """The mean size of the input's moves after ``start``: mean ``|u(k) − u(k−1)|``, ``k > start``.

    Parameters
    ----------
    u : array_like, shape (n,)
        The applied inputs ``u(0) … u(n−1)``.
    start : int
        The moves ``k = start + 1 … n − 1`` are averaged.

    Returns
    -------
    float
        NaN when no move lies after ``start``.
    """
    u = np.asarray(u, dtype=float).ravel()
    start = max(as_int(start, "start"), 0)
    du = np.diff(u)[start:]                  # du[j] = u(start + 1 + j) − u(start + j)
    return float(np.mean(np.abs(du))) if du.size else float("nan")


def input_sign_flips(u, start=0, threshold=0.05):
    """The share of steps ``k > start`` at which the move ``Δu(k)`` changes sign and both moves,
    ``Δu(k−1)`` and ``Δu(k)``, are larger than ``threshold`` in magnitude (a period-2
    oscillation of the actuator flips at every step).

    Parameters
    ----------
    u : array_like, shape (n,)
        The applied inputs.
    start : int
        The steps ``k = start + 1 … n − 1`` are counted (``k ≥ 2``: two moves are needed).
    threshold : float
        The smallest move counted (0.05).

    Returns
    -------
    float
        In ``[0, 1]``; NaN when no step lies after ``start``.
    """
    u = np.asarray(u, dtype=float).ravel()
    start = max(as_int(start, "start"), 0)
    du = np.diff(u)                           # du[k − 1] = Δu(k)
    big = np.abs(du) > threshold
    flip = (du[1:] * du[:-1] < 0) & big[1:] & big[:-1]      # flip[k − 2]: at step k
    first = max(start + 1, 2) - 2
    steps = u.size - 1 - start                # the steps k = start + 1 … n − 1
    if steps <= 0:
        return float("nan")
    return float(np.sum(flip[first:]) / steps)


def flip_steps(u, start=0, threshold=0.05):
    """The steps ``k > start`` counted by :func:`input_sign_flips`.

    Parameters
    ----------
    u : array_like, shape (n,)
        The applied inputs.
    start : int
        Only steps after it.
    threshold : float
        The smallest move counted.

    Returns
    -------
    ndarray of int
    """
    u = np.asarray(u, dtype=float).ravel()
    start = max(as_int(start, "start"), 0)
    du = np.diff(u)
    big = np.abs(du) > threshold
    k = np.flatnonzero((du[1:] * du[:-1] < 0) & big[1:] & big[:-1]) + 2
    return k[k > start]


def flip_mechanism(run, threshold=0.05):
    """What Section IV's estimate and its guard do on the flipping steps, against the other
    steps after the switch-on.

    Parameters
    ----------
    run : Example2Run
        A corrected run (:func:`~nmpc_teach.studies.example2.run_example2`).
    threshold : float
        As in :func:`input_sign_flips`.

    Returns
    -------
    dict of str to dict
        ``{"flipping steps": {...}, "other steps": {...}}``, each with ``steps`` (how many),
        ``guard fired [share]`` (the guard replaced the fitted ``Δg`` by a bias-only fit),
        ``mean |Δf(k) − Δf(k−1)|`` (how much the estimate of the output row moves from one
        step to the next), ``mean |Δg|`` (the fitted channel offset) and ``mean |Δu|``.
    """
    res, corr, start = run.result, run.correction, int(run.start)
    n = res.u.size
    flips = set(flip_steps(res.u, start, threshold).tolist())
    k = corr.steps
    df, dg = corr.delta_f[:, -1], corr.delta_g[:, -1]
    ddf = np.abs(np.diff(df, prepend=np.nan))
    guarded = set(corr.guarded_steps.tolist())
    out = {}
    for label, pick in (("flipping steps", lambda j: j in flips),
                        ("other steps", lambda j: j not in flips)):
        sel = np.array([start < j < n and pick(j) for j in k])
        ks = k[sel]
        du = np.abs(res.du[ks]) if ks.size else np.array([])
        out[label] = {"steps": int(ks.size),
                      "guard fired [share]": (float(np.mean([j in guarded for j in ks]))
                                              if ks.size else np.nan),
                      "mean |Δf(k) − Δf(k−1)|": float(np.nanmean(ddf[sel])) if ks.size else np.nan,
                      "mean |Δg|": float(np.nanmean(np.abs(dg[sel]))) if ks.size else np.nan,
                      "mean |Δu|": float(np.mean(du)) if ks.size else np.nan}
    return out


def mechanism_table(mechanism):
    """:func:`flip_mechanism` as a table (one row per group of steps).

    Parameters
    ----------
    mechanism : dict
        As :func:`flip_mechanism` returns it.

    Returns
    -------
    pandas.DataFrame
    """
    return pd.DataFrame(mechanism).T


@plots.styled
def input_zoom_figure(runs, window, bound=0.5, title="Fig. 5b: the input, zoomed"):
    """The input of several runs over a window of steps (one colour per run, the bound dashed).

    Parameters
    ----------
    runs : dict of str to SimulationResult
        Label -> run.
    window : tuple of int
        ``(first, last)`` step shown.
    bound : float
        The input bound ``|u| ≤ bound`` (drawn dashed).
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    a, b = (as_int(v, "window") for v in window)
    if not 0 <= a < b:
        raise ValueError(f"window must be (first, last) with 0 <= first < last, got {window!r}")
    fig, axes = plots.new_figure(figsize=(plots.WIDTH, 3.2), nrows=1)
    ax = axes[0]
    for i, (label, res) in enumerate(runs.items()):
        k = np.arange(res.u.size)[a:b + 1]
        ax.plot(k, res.u[a:b + 1], color=plots.COLORS[i % len(plots.COLORS)], lw=1.0, label=label)
    ax.axhline(bound, **plots.BOUND, label=f"bounds $|u| \\leq {bound:g}$")
    ax.axhline(-bound, **plots.BOUND)
    ax.set_xlabel("step $k$")
    ax.set_ylabel("input $u$")
    plots.integer_ticks(ax, "x")
    plots.legend_outside(ax)
    fig.suptitle(title)
    return fig
