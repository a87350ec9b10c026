"""Fine scans of Example 2's claims over the factor of ``sin x1``: every verdict change, found.

A statement "the claim holds for every factor from a to b" needs a scan fine enough to see
it. :func:`fine_scan` starts from a grid of factors, runs each claim's case with and without
the correction at every grid factor, and then bisects **every** interval whose two ends
disagree (for any claim of that case) until it is at most ``tol`` wide (0.01). Bisection
finds one change per interval; a verdict that flickers (several changes within a few ``tol``)
would hide the others, so every change located is then flanked by ``settle`` lattice points on
each side, evaluated too, and any new change found there is flanked in turn: a cluster of
changes is resolved point by point, as a uniform scan would. The factors lie on a lattice of
step ``tol`` from the grid's first value, so an independent uniform scan in steps of ``tol``
evaluates the same plants. Where a verdict changes many times,
:attr:`ClaimScan.share_holding` reports the share of the interval in which the claim holds.

The runs are independent: :func:`~nmpc_teach.studies.engine.run_tasks` sends each round of
the bisection to all cores (joblib) or to a Dask cluster (``client=``); the numbers are those
of the serial run. :mod:`nmpc_teach.studies.claims_map` builds the map and the thresholds on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_int, as_real
from ..examples.ge_li_lee import ge_li_lee_plant
from .engine import check_engine, run_tasks
from .example2 import (CLAIM_CASES, SIGNIFICANT_RATIO, nominal_input_metrics, paper_claims,
                       run_example2)

__all__ = ["MAP_CLAIMS", "OURS_CLAIM", "CLAIM_NAMES", "CLAIM_CASE", "claim_name", "claims_plant",
           "case_metrics", "claim_holds", "ClaimScan", "FineScan", "next_factors", "fine_scan",
           "SCAN_FACTORS", "flicker_regions", "FLICKER_WIDTH"]

#: A verdict that changes more than twice within this width of the factor flickers
#: (:func:`flicker_regions`): a scan reports the region, not every change.
FLICKER_WIDTH = 0.1


def flicker_regions(changes, width=FLICKER_WIDTH):
    """The regions in which a verdict flickers: it changes more than twice within ``width``.

    Consecutive changes closer than ``width`` to each other form a cluster; a cluster in which
    three consecutive changes lie within ``width`` flickers, and its region runs from its first
    change's bracket to its last one's. Pure: it reads the brackets only.

    Parameters
    ----------
    changes : sequence of (float, float)
        The verdict changes, each bracketed ``(a, b)``, increasing (:attr:`ClaimScan.changes`
        gives them with a third entry, which is ignored).
    width : float
        The width (0.1).

    Returns
    -------
    tuple of (float, float, int)
        Per flickering region: its ends and the number of changes in it.
    """
    width = as_real(width, "width", positive=True)
    brackets = [(float(c[0]), float(c[1])) for c in changes]
    if any(b < a for a, b in brackets) or any(n[0] < p[1] for p, n in zip(brackets, brackets[1:])):
        raise ValueError(f"changes must be increasing brackets (a, b) with a <= b, got {brackets}")
    mids = [(a + b) / 2 for a, b in brackets]
    out, first = [], 0
    for i in range(1, len(mids) + 1):
        if i < len(mids) and mids[i] - mids[i - 1] <= width:
            continue
        cluster = mids[first:i]
        if any(cluster[j + 2] - cluster[j] <= width for j in range(len(cluster) - 2)):
            out.append((brackets[first][0], brackets[i - 1][1], len(cluster)))
        first = i
    return tuple(out)

#: The claims a map, a scan and the thresholds report: the paper's three (Fig. 5b in its
#: bound reading), Fig. 4 read as "significantly", Fig. 5b read as "the input unaffected".
MAP_CLAIMS = ("Fig. 4", f"Fig. 4, RMS ratio ≤ {SIGNIFICANT_RATIO:g}", "Fig. 5a", "Fig. 5b",
              "Fig. 5b, input unaffected")

#: Our own measure of Fig. 5b (the RMS error after the switch-on lower with the correction).
OURS_CLAIM = "Fig. 5b, RMS error (our measure)"

#: Every claim :func:`~nmpc_teach.studies.example2.paper_claims` checks, by name: the map's
#: five and our own measure (an ensemble reports them all).
CLAIM_NAMES = MAP_CLAIMS + (OURS_CLAIM,)

#: The case each claim of :data:`CLAIM_NAMES` is checked on.
CLAIM_CASE = {name: CLAIM_CASES[name[:7].rstrip(",")] for name in CLAIM_NAMES}

# name -> (figure, reading, ours) of the Claim it picks out of paper_claims' list
_WHICH = {MAP_CLAIMS[0]: ("Fig. 4", "", False), MAP_CLAIMS[1]: ("Fig. 4", "significantly", False),
          MAP_CLAIMS[2]: ("Fig. 5a", "", False), MAP_CLAIMS[3]: ("Fig. 5b", "bound", False),
          MAP_CLAIMS[4]: ("Fig. 5b", "unaffected", False), OURS_CLAIM: ("Fig. 5b", "", True)}


def claim_name(claim):
    """The name in :data:`CLAIM_NAMES` of one :class:`~nmpc_teach.studies.example2.Claim`.

    Parameters
    ----------
    claim : Claim
        A claim of :func:`~nmpc_teach.studies.example2.paper_claims`.

    Returns
    -------
    str
    """
    key = (claim.figure, claim.reading, bool(claim.ours))
    for name, which in _WHICH.items():
        if which == key:
            return name
    raise ValueError(f"no claim name for {key!r}")

#: The default grid of :func:`fine_scan`: 0 to 5 in steps of 0.25.
SCAN_FACTORS = tuple(round(0.25 * i, 2) for i in range(21))


def claims_plant(sin_factor=4.0, product_factor=1.0):
    """The printed plant with its two factors changed (everything else as printed).

    Parameters
    ----------
    sin_factor : float
        The factor in front of ``sin(x1(k))`` (printed: 4).
    product_factor : float or None
        The factor in front of ``x1(k) x2(k)`` in row 2 (printed: 1); None: row 2 is not
        multiplied at all (the x1x2 factor off).

    Returns
    -------
    GeLiLeePlant
    """
    if product_factor is None:
        return ge_li_lee_plant(sin_factor, product_factor=False)
    return ge_li_lee_plant(sin_factor, product_factor=True, product_scale=product_factor)


def case_metrics(sin_factor, product_factor, case, steps, start):
    """One case on one plant of the map, with and without the correction.

    Parameters
    ----------
    sin_factor, product_factor : float
        As in :func:`claims_plant` (``product_factor`` None: off).
    case : {"unconstrained", "output", "input"}
        Fig. 4, 5a, 5b.
    steps, start : int
        Run length and switch-on step.

    Returns
    -------
    dict
        ``{"without": metrics, "with": metrics}``
        (:func:`~nmpc_teach.studies.example2.run_metrics`).
    """
    plant = claims_plant(sin_factor, product_factor)
    return {"without": run_example2(plant, case, False, steps, start).metrics,
            "with": run_example2(plant, case, True, steps, start).metrics}


def claim_holds(claims, name):
    """The verdict of one of :data:`CLAIM_NAMES` among the claims of :func:`paper_claims`.

    Parameters
    ----------
    claims : sequence of Claim
        As :func:`~nmpc_teach.studies.example2.paper_claims` returns them (with the claim's figure).
    name : str
        A claim of :data:`CLAIM_NAMES`.

    Returns
    -------
    tuple of (bool, float, float)
        The verdict and the values without and with the correction (Fig. 4's ratio reading:
        the RMS errors; its verdict compares their ratio with :data:`SIGNIFICANT_RATIO`).
    """
    if name not in CLAIM_NAMES:
        raise ValueError(f"name must be one of {CLAIM_NAMES}, got {name!r}")
    fig, reading, ours = _WHICH[name]
    plain = None
    for c in claims:
        if c.figure != fig or bool(c.ours) != ours:
            continue
        if c.reading == reading:
            return bool(c.holds), c.without, c.with_
        if c.reading == "" and plain is None:
            plain = c
    if name == MAP_CLAIMS[1] and plain is not None:       # a list without the ratio reading
        ratio = plain.with_ / plain.without if plain.without > 0 else float("nan")
        return bool(ratio <= SIGNIFICANT_RATIO), plain.without, plain.with_
    raise ValueError(f"the claims hold no claim of {fig!r} ({name!r})")


@dataclass(frozen=True)
class ClaimScan:
    """One claim over the factors of ``sin x1`` (:func:`fine_scan`).

    Attributes
    ----------
    name : str
        A claim of :data:`MAP_CLAIMS`.
    points : tuple of (float, bool, float, float)
        Every factor evaluated, increasing: factor, verdict, value without and with the correction.
    grid : tuple of float
        The starting grid.
    tol : float
        The width to which every change was bisected.
    """

    name: str
    points: tuple
    grid: tuple
    tol: float

    @property
    def lo(self):
        """The first factor of the scan."""
        return self.points[0][0]

    @property
    def hi(self):
        """The last factor of the scan."""
        return self.points[-1][0]

    @property
    def changes(self):
        """Every verdict change found: ``(a, b, holds_at_a)`` with ``b − a ≤ tol``, increasing."""
        return tuple((a, b, va) for (a, va, *_), (b, vb, *_) in zip(self.points, self.points[1:])
                     if va != vb)

    @property
    def share_holding(self):
        """The share of ``[lo, hi]`` in which the claim holds (a change counts half its bracket)."""
        if self.hi == self.lo:
            return float(self.points[0][1])
        held = sum((b - a) * (va + vb) / 2
                   for (a, va, *_), (b, vb, *_) in zip(self.points, self.points[1:]))
        return float(held / (self.hi - self.lo))

    @property
    def holding_intervals(self):
        """The intervals ``(a, b)`` of measured factors on which the claim held throughout."""
        out, first = [], None
        for s, v, *_ in self.points:
            if v and first is None:
                first = s
            if v:
                last = s
            if not v and first is not None:
                out.append((first, last))
                first = None
        if first is not None:
            out.append((first, last))
        return tuple(out)

    def share_between(self, lo, hi):
        """The share of ``[lo, hi]`` (two evaluated factors) in which the claim holds.

        Parameters
        ----------
        lo, hi : float
            Factors of the scan, ``lo < hi``.

        Returns
        -------
        float
        """
        pts = [p for p in self.points if lo <= p[0] <= hi]
        if len(pts) < 2 or hi <= lo:
            raise ValueError(f"lo, hi must be two evaluated factors with lo < hi, "
                             f"got {lo!r}, {hi!r}")
        held = sum((b - a) * (va + vb) / 2 for (a, va, *_), (b, vb, *_) in zip(pts, pts[1:]))
        return float(held / (hi - lo))

    @property
    def flickers(self):
        """The regions where the verdict flickers (:func:`flicker_regions`), each with its share
        holding: ``(lo, hi, changes, share)``."""
        return tuple((a, b, k, self.share_between(a, b))
                     for a, b, k in flicker_regions(self.changes))

    @property
    def note(self):
        """What the scan found, in words (a flickering region as a region, never as located
        changes; no verdict claimed between the factors evaluated)."""
        n = len(self.changes)
        span = f"from {self.lo:g} to {self.hi:g}"
        if n == 0:
            gap = (max(b - a for a, b in zip(self.grid, self.grid[1:])) if len(self.grid) > 1
                   else 0.0)
            return (f"no change seen: {'held' if self.points[0][1] else 'failed'} "
                    f"at each of the "
                    f"{len(self.points)} factors evaluated {span}; "
                    f"between grid factors {gap:g} apart "
                    f"it is not measured (a finer scan may find changes)")
        regions = self.flickers
        if regions:
            where = "; ".join(f"flickers between {a:g} and {b:g}: "
                              f"{k} changes seen at {self.tol:g}, "
                              f"holding on {100 * x:.0f} % of it" for a, b, k, x in regions)
            rest = n - sum(k for _, _, k, _ in regions)
            return (f"{where} (not every change there is located: a finer scan may find more)"
                    + (f"; {rest} other change{'s' if rest != 1 else ''} {span}" if rest else "")
                    + f"; holds on {100 * self.share_holding:.0f} % of {self.lo:g}–{self.hi:g}")
        where = "; ".join(f"{a:g}–{b:g}" if a != b else f"{a:g}"
                          for a, b in self.holding_intervals) or "nowhere"
        if n > 4:
            return (f"the verdict changes {n} times {span}: "
                    f"holds on {100 * self.share_holding:.0f} % "
                    f"of the interval")
        located = (f"each change located to {self.tol:g}" if np.isfinite(self.tol) else
                   "grid only: each change lies somewhere between two grid factors")
        return (f"the verdict changes {n} time{'s' if n > 1 else ''} {span}; "
                f"holds on {where} ({located})")


@dataclass(frozen=True)
class FineScan:
    """The result of :func:`fine_scan`.

    Attributes
    ----------
    scans : dict of str to ClaimScan
        One per claim.
    pairs : dict
        ``{(case, factor): {"without": metrics, "with": metrics}}`` of every run.
    product_factor : float or None
        The factor of ``x1 x2``.
    steps, start : int
        Run length and switch-on step.
    nominal : dict or None
        :func:`~nmpc_teach.studies.example2.nominal_input_metrics` (the unaffected reading).
    runs : int
        How many closed-loop runs the scan took.
    """

    scans: dict
    pairs: dict
    product_factor: object
    steps: int
    start: int
    nominal: object
    runs: int

    def claims(self, factor, cases=None):
        """:func:`~nmpc_teach.studies.example2.paper_claims` at one factor the scan evaluated.

        Parameters
        ----------
        factor : float
            A factor of the scan (evaluated in every case of ``cases``).
        cases : sequence of str, optional
            The cases (default: every case the scan ran).

        Returns
        -------
        list of Claim
        """
        cases = sorted({c for c, _ in self.pairs}) if cases is None else list(cases)
        metrics = {c: self.pairs[c, factor] for c in cases}
        figures = [f for f, c in CLAIM_CASES.items() if c in cases]
        return paper_claims(metrics, figures=figures, nominal=self.nominal)


def _lattice(factors, tol):
    """The factors as integer steps of ``tol`` from the first (ValueError: one off the lattice)."""
    f0 = factors[0]
    idx = []
    for f in factors:
        i = round((f - f0) / tol)
        if abs(f0 + i * tol - f) > 1e-9 * max(1.0, abs(f)):
            raise ValueError(f"factor {f!r} is not on the lattice {f0:g} + i·{tol:g} "
                             f"(tol must divide the "
                             f"grid's spacing)")
        idx.append(i)
    return f0, idx


def next_factors(verdicts, f0, tol, last, settle=3):
    """One round of :func:`fine_scan`'s search: the lattice factors to evaluate next.

    Pure (no run): from the verdicts known so far at factors of the lattice
    ``f0 + i · tol`` (``i = 0 … last``), every interval between neighbouring known factors
    whose verdicts differ is either halved (its lattice midpoint, when it spans more than one
    step) or, once one step wide (the change is located), flanked by the ``settle`` lattice
    points on each side of it that lie within the grid and are not known yet.

    Parameters
    ----------
    verdicts : dict
        ``{factor: verdict}``, the verdicts known so far (any comparable values, a tuple of
        several claims' verdicts for instance); the factors on the lattice.
    f0, tol : float
        The lattice's first factor and its step (positive).
    last : int
        The index of the grid's last factor (no flank beyond ``0 … last``).
    settle : int
        Lattice points evaluated on each side of every located change (0: bisection only).

    Returns
    -------
    list of float
        The factors to evaluate, each once, in the order found (empty: the search is done).

    Examples
    --------
    >>> next_factors({0.0: False, 0.4: True}, 0.0, 0.1, 4, settle=1)
    [0.2]
    >>> next_factors({0.0: False, 0.2: False, 0.3: True, 0.4: True}, 0.0, 0.1, 4, settle=1)
    [0.1]
    """
    tol = as_real(tol, "tol", positive=True)
    settle = as_int(settle, "settle", minimum=0)
    at = lambda i: round(f0 + i * tol, 10)                          # noqa: E731
    done = sorted(verdicts)
    todo = []
    for a, b in zip(done, done[1:]):
        if verdicts[a] == verdicts[b]:
            continue
        ia, ib = round((a - f0) / tol), round((b - f0) / tol)
        if ib - ia > 1:
            todo.append(at((ia + ib) // 2))
        else:   # located: flank it, within the grid
            flank = (at(i) for i in range(ia - settle, ib + settle + 1) if 0 <= i <= last)
            todo += [f for f in flank if f not in verdicts]
    return list(dict.fromkeys(todo))


def _scan_grid(names, factors):
    """:func:`fine_scan`'s claims and starting grid, checked (ValueError naming the bad one)."""
    names = tuple(names)
    bad = [n for n in names if n not in MAP_CLAIMS]
    if bad or not names:
        raise ValueError(f"names must be a non-empty sequence of {MAP_CLAIMS}, got {names!r}")
    factors = tuple(as_real(f, "factors entry") for f in factors)
    if not factors or any(b <= a for a, b in zip(factors, factors[1:])):
        raise ValueError(f"factors must be a non-empty increasing sequence, got {factors}")
    return names, factors


def fine_scan(names=MAP_CLAIMS, factors=SCAN_FACTORS, product_factor=1.0, steps=1500, start=500,
              tol=0.01, n_jobs=-1, client=None, progress=False, known=None, settle=3):
    """Every verdict change of every claim over the factor of ``sin x1``, located to ``tol``.

    Runs each claim's case with and without the correction at every factor of ``factors``,
    then, round by round, the midpoints (on the lattice of step ``tol``) of every interval
    whose ends disagree for any claim of that case, until every such interval is at most
    ``tol`` wide; then the ``settle`` lattice points on each side of every change so located
    (and of every change found among them, in turn). A change between two grid factors with
    the same verdict at both ends and no located change within ``settle · tol`` of it (an
    even number of changes) is not seen: the grid sets the scan's resolution for those.

    Parameters
    ----------
    names : sequence of str
        Claims of :data:`MAP_CLAIMS` (only their cases are run).
    factors : sequence of float
        The starting grid (increasing; on the lattice ``factors[0] + i · tol``).
    product_factor : float or None
        The factor of ``x1 x2`` (printed: 1; None: off).
    steps, start : int
        Run length and switch-on step (the paper: 1500, 500).
    tol : float or None
        The width to which every change is bisected (0.01); None: the grid only.
    n_jobs : int
        1: serial; -1: all cores (joblib); see :func:`~nmpc_teach.studies.engine.run_tasks`.
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    progress : bool
        A progress bar over each round's runs.
    known : dict, optional
        ``{(case, factor): pair}`` already run with the same plant row and window (a
        :attr:`FineScan.pairs`): not run again.
    settle : int
        How many lattice points on each side of every located change are evaluated too
        (0: bisection only).

    Returns
    -------
    FineScan
    """
    names, factors = _scan_grid(names, factors)
    if product_factor is not None:
        product_factor = as_real(product_factor, "product_factor")
    check_engine(n_jobs, client)
    settle = as_int(settle, "settle", minimum=0)
    tol_ = None if tol is None else as_real(tol, "tol", positive=True)
    f0, idx = _lattice(factors, tol_) if tol_ is not None else (factors[0], None)
    cases = sorted({CLAIM_CASE[n] for n in names})
    nominal = nominal_input_metrics(steps, start) if "input" in cases else None
    pairs, runs = {}, int(nominal is not None)

    def evaluate(todo):
        nonlocal runs
        for key in [t for t in todo if t in (known or {})]:
            pairs[key] = known[key]
        todo = [t for t in todo if t not in pairs]
        results = run_tasks(case_metrics, [(s, product_factor, c, steps, start) for c, s in todo],
                            n_jobs=n_jobs, client=client, progress=progress, desc="claims scan")
        pairs.update(zip(todo, results))
        runs += 2 * len(todo)

    def verdict(name, s):
        case = CLAIM_CASE[name]
        fig = name[:7].rstrip(",")
        claims = paper_claims({case: pairs[case, s]}, figures=(fig,), nominal=nominal)
        return claim_holds(claims, name)

    evaluate([(c, s) for c in cases for s in factors])
    while tol_ is not None:
        todo = []
        for c in cases:
            mine = [n for n in names if CLAIM_CASE[n] == c]
            seen = {s: tuple(verdict(n, s)[0] for n in mine) for cc, s in pairs if cc == c}
            todo += [(c, f) for f in next_factors(seen, f0, tol_, idx[-1], settle)]
        if not todo:
            break
        evaluate(todo)
    scans = {}
    for n in names:
        done = sorted(s for cc, s in pairs if cc == CLAIM_CASE[n])
        scans[n] = ClaimScan(n, tuple((s, *verdict(n, s)) for s in done), factors,
                             tol_ if tol_ is not None else float("nan"))
    return FineScan(scans, pairs, product_factor, int(steps), int(start), nominal, runs)
