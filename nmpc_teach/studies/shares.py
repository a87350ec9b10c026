"""Shares of an ensemble: how many of its runs hold a claim, the 95 % Wilson interval of that
share, and the verdict it allows ("holds" from 90 %, "does not hold" up to 10 %, "depends on
the run" in between). :mod:`nmpc_teach.studies.ensemble` reports every claim this way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_int
from . import tables

__all__ = ["wilson_interval", "ensemble_verdict", "Share", "HOLDS_FROM", "FAILS_UP_TO", "DEPENDS",
           "MIN_MEMBERS"]

#: A claim "holds" over an ensemble where at least this share of its members hold it ...
HOLDS_FROM = 0.9
#: ... and "does not hold" where at most this share do; in between it depends on the run.
FAILS_UP_TO = 0.1
#: The verdict of a share between :data:`FAILS_UP_TO` and :data:`HOLDS_FROM`.
DEPENDS = "depends on the run"
#: Fewer members than this decide nothing beyond themselves: a claim that fails in one run in
#: five holds in all of 4 runs two times in five. Their verdict at the extremes is what they
#: measured ("in all 4 runs", "in none of the 4 runs"), not "holds" / "does not hold".
MIN_MEMBERS = 10


def wilson_interval(k, n, z=1.96):
    """The Wilson score interval of a share ``k / n`` (95 % for ``z = 1.96``).

    Parameters
    ----------
    k, n : int
        Successes and trials (``0 ≤ k ≤ n``, ``n ≥ 1``).
    z : float
        The normal quantile.

    Returns
    -------
    tuple of float
        ``(low, high)``.
    """
    k, n = as_int(k, "k", minimum=0), as_int(n, "n", minimum=1)
    if k > n:
        raise ValueError(f"k must be at most n={n}, got {k}")
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return float(max(0.0, mid - half)), float(min(1.0, mid + half))


def ensemble_verdict(k, n):
    """The verdict of a claim that holds in ``k`` of ``n`` members.

    Parameters
    ----------
    k, n : int
        Members holding it, and members (``0 ≤ k ≤ n``, ``n ≥ 1``).

    Returns
    -------
    str
        With at least :data:`MIN_MEMBERS` members: ``"holds"`` (share at least
        :data:`HOLDS_FROM`), ``"does not hold"`` (at most :data:`FAILS_UP_TO`) or
        :data:`DEPENDS`. With fewer: :data:`DEPENDS` for a mixed share, else what they measured,
        ``"in all n runs"`` or ``"in none of the n runs"``.
    """
    k, n = as_int(k, "k", minimum=0), as_int(n, "n", minimum=1)
    if k > n:
        raise ValueError(f"k must be at most n={n}, got {k}")
    share = k / n
    if n < MIN_MEMBERS:
        if 0 < k < n:
            return DEPENDS
        return (f"in all {n} runs" if n > 1 else "in the one run") if k == n else \
            (f"in none of the {n} runs" if n > 1 else "not in the one run")
    return (tables.HOLDS if share >= HOLDS_FROM
            else tables.FAILS if share <= FAILS_UP_TO else DEPENDS)


@dataclass(frozen=True)
class Share:
    """How many members of an ensemble hold a claim.

    Attributes
    ----------
    k, n : int
        Members holding it, and members.
    """

    k: int
    n: int

    @property
    def share(self):
        """``k / n``."""
        return self.k / self.n

    @property
    def interval(self):
        """The 95 % Wilson interval of the share (:func:`wilson_interval`)."""
        return wilson_interval(self.k, self.n)

    @property
    def verdict(self):
        """:func:`ensemble_verdict`."""
        return ensemble_verdict(self.k, self.n)

    def text(self):
        """The verdict and its share in words, e.g. ``"depends on the run: 9 of 20 (45 %,
        95 % interval 26–66 %)"``."""
        lo, hi = self.interval
        return (f"{self.verdict}: {self.k} of {self.n} ({100 * self.share:.0f} %, "
                f"95 % interval {100 * lo:.0f}–{100 * hi:.0f} %)")
