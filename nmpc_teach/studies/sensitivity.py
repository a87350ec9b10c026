"""The printed plant's closed loop is chaotic: two runs of Example 2 that differ only by a
per-step perturbation of ``x(k+1)`` as small as round-off (1e-13), and how fast they part
(notebook 06).

While ``x1`` stays in its small basin the closed loop contracts and the two runs stay within
the perturbation's size; once ``x1`` bursts the difference grows by a factor of about two per
step to order one, and between bursts it shrinks back. Every number measured on one run
after its first burst is then one sample of the closed loop: the ensembles of
:mod:`nmpc_teach.studies.ensemble` give their spread.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_int, as_real
from ..examples.ge_li_lee import CASES, ge_li_lee_plant
from . import plots
from .example2 import TITLES, Example2Run, run_example2

__all__ = ["PERTURBATION", "Sensitivity", "sensitivity", "sensitivity_figure"]


#: The size of the per-step perturbation of ``x(k+1)`` in the sensitivity runs and the
#: ensembles (:class:`~nmpc_teach.examples.ge_li_lee.GeLiLeePlant`): a few round-offs.
PERTURBATION = 1e-13


@dataclass(frozen=True)
class Sensitivity:
    """One case run twice: the printed plant and the same plant with a per-step perturbation
    of ``x(k+1)`` (:func:`sensitivity`).

    Attributes
    ----------
    case : str
        The key of :data:`~nmpc_teach.examples.ge_li_lee.CASES`.
    perturbation : float
        The size of the perturbation (its standard deviation per state and step).
    seed : int
        The perturbation's seed.
    start : int
        The switch-on step of the correction (both runs are corrected from it).
    threshold : float
        The difference at which the runs count as parted.
    difference : ndarray, shape (steps + 1,)
        ``max_i |x_i(k) − x̃_i(k)|``, the largest state difference of the two runs at step ``k``.
    output_difference : ndarray, shape (steps,)
        ``|y(k) − ỹ(k)|``.
    """

    case: str
    perturbation: float
    seed: int
    start: int
    threshold: float
    difference: np.ndarray
    output_difference: np.ndarray

    @property
    def parted(self):
        """The first step at which the state difference exceeds :attr:`threshold` (None: never)."""
        above = np.flatnonzero(self.difference > self.threshold)
        return int(above[0]) if above.size else None

    @property
    def amplified(self):
        """The first step at which the difference exceeds 1000 × the perturbation: from
        there on it grows (None: never)."""
        above = np.flatnonzero(self.difference > 1e3 * self.perturbation)
        return int(above[0]) if above.size else None

    @property
    def growth_per_step(self):
        """The mean factor by which the difference grows per step between :attr:`amplified`
        and :attr:`parted` (NaN if either is None or they coincide)."""
        a, p = self.amplified, self.parted
        if a is None or p is None or p <= a:
            return float("nan")
        return float((self.difference[p] / self.difference[a]) ** (1.0 / (p - a)))

    @property
    def parted_share_after(self):
        """The share of the steps ``k > start`` at which the runs are parted (difference above
        :attr:`threshold`): between bursts of ``x1`` the loop contracts and they rejoin."""
        return float(np.mean(self.difference[self.start + 1:] > self.threshold))

    def agree_over(self, k):
        """The largest state difference over the steps ``0 … k``.

        Parameters
        ----------
        k : int
            The last step compared.

        Returns
        -------
        float
        """
        k = as_int(k, "k", minimum=0, maximum=self.difference.size - 1)
        return float(np.max(self.difference[:k + 1]))


def sensitivity(case="unconstrained", perturbation=PERTURBATION, seed=1, steps=1500, start=500,
                threshold=0.1, base=None, plant_kw=None, other=None):
    """The printed plant's closed loop run twice, once as printed and once with
    ``perturbation`` added to ``x(k+1)`` at every step: how fast the two runs part.

    Both runs use Section IV's correction from ``start`` (the corrected run of
    :func:`compare_correction`). A difference that stays of the perturbation's size means
    one run stands for all; a difference that grows to order one means the run is one
    sample of a chaotic closed loop, and every number measured on it after that step is a
    property of that sample, not of Example 2.

    Parameters
    ----------
    case : {"unconstrained", "output", "input"}
        Fig. 4, Fig. 5a, Fig. 5b.
    perturbation : float
        The perturbation's size (positive; :data:`PERTURBATION`, a few round-offs).
    seed : int
        The perturbation's seed.
    steps, start : int
        Run length and switch-on step (the paper: 1500, 500).
    threshold : float
        The state difference at which the runs count as parted (0.1: order one for a state
        that moves by about 1).
    base : Example2Run, optional
        The unperturbed corrected run of the same case and window, if already run (for
        example ``reproduce_fig4_fig5(...)["comparisons"][case].with_``): not run again.
    plant_kw : dict, optional
        Keywords of :func:`~nmpc_teach.examples.ge_li_lee.ge_li_lee_plant` for both runs
        (default: the printed plant).
    other : SimulationResult, optional
        The perturbed corrected run, if already run (an ensemble member's, for example
        ``perturbed_ensemble(..., keep_runs=True).runs[i][case]["with"]`` with seed
        ``seed + i``): not run again.

    Returns
    -------
    Sensitivity
    """
    if case not in CASES:
        raise ValueError(f"case must be one of {tuple(CASES)}, got {case!r}")
    perturbation = as_real(perturbation, "perturbation", positive=True)
    threshold = as_real(threshold, "threshold", positive=True)
    steps = as_int(steps, "steps", minimum=2)
    plant_kw = dict(plant_kw or {})
    if "perturbation" in plant_kw or "seed" in plant_kw:
        raise ValueError("plant_kw must not set perturbation or seed (they are this function's)")
    if base is None:
        base = run_example2(ge_li_lee_plant(**plant_kw), case, True, steps, start)
    elif (not isinstance(base, Example2Run) or base.result.x.shape[0] != steps + 1
          or base.start != start):
        raise ValueError(f"base must be an Example2Run of {steps} steps corrected from {start}, "
                         f"got {type(base).__name__}"
                         + (f" of {base.result.x.shape[0] - 1} steps from {base.start}"
                            if isinstance(base, Example2Run) else ""))
    if other is None:
        other = run_example2(ge_li_lee_plant(**plant_kw, perturbation=perturbation, seed=seed),
                             case, True, steps, start).result
    elif getattr(other, "x", np.empty((0, 0))).shape != base.result.x.shape:
        raise ValueError(f"other must be a SimulationResult of {steps} steps, "
                         f"got {type(other).__name__}")
    a, b = base.result, other
    return Sensitivity(case, perturbation, int(seed), int(start), threshold,
                       np.max(np.abs(a.x - b.x), axis=1), np.abs(a.y - b.y))


@plots.styled
def sensitivity_figure(found):
    """The state difference of each :class:`Sensitivity` over time, on a log scale.

    One panel per case (titled as its figure), the perturbation's size and the threshold
    as grey lines, the step at which the runs part and the switch-on as vertical lines.

    Parameters
    ----------
    found : sequence of Sensitivity
        One per case (as :func:`sensitivity` returns them).

    Returns
    -------
    matplotlib.figure.Figure
    """
    found = list(found)
    if not found or not all(isinstance(s, Sensitivity) for s in found):
        raise ValueError("found must be a non-empty sequence of Sensitivity (sensitivity())")
    fig, axes = plots.new_figure(figsize=(plots.WIDTH, 1.2 + 2.0 * len(found)), nrows=len(found),
                                 ncols=1, sharex=True, sharey=True)
    axes = np.atleast_1d(axes)
    for ax, s in zip(axes, found):
        k = np.arange(1, s.difference.size)             # x(0) is the same by construction
        ax.semilogy(k, np.maximum(s.difference[1:], 1e-3 * s.perturbation), color=plots.COLORS[0],
                    lw=1.0, label=r"$\max_i |x_i - \tilde x_i|$")
        ax.axhline(s.perturbation, **plots.BOUND,
                   label=f"perturbation per step ({s.perturbation:g})")
        ax.axhline(s.threshold, color="0.35", ls=":", lw=1.0,
                   label=f"parted: above {s.threshold:g}")
        if s.parted is not None:
            ax.axvline(s.parted, color=plots.COLORS[1], lw=1.2, label=f"parted at $k$ = {s.parted}")
        ax.axvline(s.start, **plots.SWITCH, label=f"correction on ($k$ = {s.start})")
        ax.set_title(TITLES[s.case], fontsize=10)
        ax.set_ylabel("state difference")
        plots.integer_ticks(ax, "x")
        plots.legend_outside(ax)
    axes[-1].set_xlabel("step $k$")
    fig.suptitle(f"Example 2: the printed plant, and the same plant with "
                 f"{found[0].perturbation:g} added to x(k+1) each step (seed {found[0].seed})")
    return fig
