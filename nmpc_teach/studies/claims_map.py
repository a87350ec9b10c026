"""Where Example 2's claims hold: a map over the printed plant's factors, the thresholds at
which a verdict changes, and the fold that predicts the Fig. 5a threshold (notebook 06).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from matplotlib.colors import ListedColormap
from matplotlib.patches import Rectangle

from .._checks import as_int, as_real
from ..examples.ge_li_lee import (ge_li_lee_plant)
from . import plots, tables
from .claims_scan import (MAP_CLAIMS, SIGNIFICANT_RATIO, claim_holds, claims_plant,
                          fine_scan)
from .example2 import (CLAIM_CASES, nominal_input_metrics, paper_claims, run_example2,
                       uncorrected_run)

__all__ = ["PRINTED_SIN_FACTOR", "PRINTED_PRODUCT_FACTOR", "MAP_SIN_FACTORS",
           "MAP_PRODUCT_FACTORS", "plant_claims", "ClaimsPoint", "ClaimsMap", "claims_map",
           "ClaimThreshold", "claim_thresholds", "x1_escape_drive", "fold_threshold",
           "claims_map_table", "MAP_VERDICT_COLUMNS", "thresholds_table", "claims_map_figure",
           "largest_drive"]


def x1_escape_drive(sin_factor=4.0, blend=1.0, x_max=3.0, n=30001):
    """The largest constant drive ``c`` for which the plant's internal state keeps its
    small fixed point.

    Row 1 of the plant is ``x1+ = f̂1(x1) M1(x1) + c`` with the drive
    ``c = 0.3 x2 − a cos(ωk) cos(x1)`` from the output. A fixed point near 0 solves
    ``x1 − f̂1 M1 = c``; the left side rises to a first local maximum and then falls, so
    above that maximum the fixed point has disappeared (a fold) and ``x1`` leaves for
    the large oscillations of ``f̂1 · sin_factor · sin x1`` (up to ±5.6 as printed).

    Parameters
    ----------
    sin_factor, blend : float
        As in :class:`GeLiLeePlant`.
    x_max : float
        The search range ``0 ≤ x1 ≤ x_max``.
    n : int
        Grid points.

    Returns
    -------
    float
        The critical drive; ``inf`` when ``x1 − f̂1 M1`` rises over the whole range.
    """
    x_max = as_real(x_max, "x_max", positive=True)
    n = as_int(n, "n", minimum=2)
    sin_factor, blend = as_real(sin_factor, "sin_factor"), as_real(blend, "blend")
    x = np.linspace(0.0, x_max, n)
    m1 = 1.0 + blend * (sin_factor * np.sin(x) - 1.0)
    g = x - 1.4 * x ** 2 / (1.0 + x ** 2) * m1
    falling = np.flatnonzero(np.diff(g) < 0)
    return float(g[falling[0]]) if falling.size else float("inf")




#: The printed factors: ``× 4 sin(x1(k))`` in row 1, ``× 1 · x1(k) x2(k)`` in row 2.
PRINTED_SIN_FACTOR, PRINTED_PRODUCT_FACTOR = 4.0, 1.0

#: The grid of :func:`claims_map`: the factor of sin x1, and the x1x2 factor (None: off,
#: row 2 not multiplied; a number p: row 2 multiplied by ``p x1 x2``).
MAP_SIN_FACTORS = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0)
MAP_PRODUCT_FACTORS = (None, 0.5, 1.0)

def _factor_grid(values, name, allow_off=False, increasing=False):
    """A grid of plant factors as a tuple of floats (None: off), or ValueError naming the value."""
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__"):
        raise ValueError(f"{name} must be a non-empty sequence of numbers, got {values!r}")
    out = []
    for i, v in enumerate(values):
        if v is None and allow_off:
            out.append(None)
            continue
        if isinstance(v, (bool, np.bool_)):
            raise ValueError(f"{name}[{i}] must be a number"
                             f"{' or None (off)' if allow_off else ''}, got {v!r}")
        try:
            out.append(as_real(v, f"{name}[{i}]"))
        except ValueError:
            raise ValueError(f"{name}[{i}] must be a finite number"
                             f"{' or None (off)' if allow_off else ''}, got {v!r}") from None
    if not out:
        raise ValueError(f"{name} must be a non-empty sequence of numbers, got {values!r}")
    if len(set(out)) < len(out):
        raise ValueError(f"{name} holds a value twice: {out}")
    if increasing and any(b <= a for a, b in zip(out, out[1:])):
        raise ValueError(f"{name} must be increasing, got {out}")
    return tuple(out)


def plant_claims(sin_factor=PRINTED_SIN_FACTOR, product_factor=PRINTED_PRODUCT_FACTOR, steps=1500,
                 start=500, figures=None):
    """The paper's claims checked by :func:`paper_claims` on one plant of the map.

    Parameters
    ----------
    sin_factor, product_factor : float
        As in :func:`claims_plant` (``product_factor`` None: off).
    steps, start : int
        Run length and switch-on step (the paper: 1500, 500).
    figures : sequence of str, optional
        Only these claims (and only their cases are run); default all three.

    Returns
    -------
    list of Claim
        As :func:`paper_claims` returns them.
    """
    plant = claims_plant(sin_factor, product_factor)
    figures = tuple(CLAIM_CASES) if figures is None else tuple(figures)
    metrics = {}
    for fig in figures:
        case = CLAIM_CASES[fig]
        metrics[case] = {"without": uncorrected_run(plant, case, steps, start).metrics,
                         "with": run_example2(plant, case, True, steps, start).metrics}
    nominal = nominal_input_metrics(steps, start) if "Fig. 5b" in figures else None
    return paper_claims(metrics, figures=figures, nominal=nominal)


@dataclass(frozen=True)
class ClaimsPoint:
    """One plant of :func:`claims_map` and the claims checked on it.

    Attributes
    ----------
    sin_factor : float
        The factor of ``sin x1``.
    product_factor : float or None
        The factor of ``x1 x2`` in row 2 (None: off).
    claims : tuple of Claim
        :func:`paper_claims` on the plant's six runs (with the numbers behind each verdict).
    """

    sin_factor: float
    product_factor: float | None
    claims: tuple

    def claim(self, figure):
        """The paper's claim of ``figure`` ("Fig. 4", "Fig. 5a", "Fig. 5b"; not our own measure).

        Parameters
        ----------
        figure : str
            The figure.

        Returns
        -------
        Claim
        """
        for c in self.claims:
            if c.figure == figure and not c.ours:
                return c
        raise ValueError(f"figure must be one of {list(CLAIM_CASES)}, got {figure!r}")

    @property
    def rms_ratio(self):
        """Fig. 4: RMS error after the switch-on, with / without the correction."""
        c = self.claim("Fig. 4")
        return c.with_ / c.without if c.without > 0 else float("nan")

    def holds(self, name):
        """The verdict of one of :data:`MAP_CLAIMS` on this plant.

        Parameters
        ----------
        name : str
            A claim of :data:`MAP_CLAIMS` (the second is Fig. 4 at :data:`SIGNIFICANT_RATIO`,
            the last Fig. 5b's unaffected reading).

        Returns
        -------
        bool
        """
        return claim_holds(self.claims, name)[0]

    @property
    def all_hold(self):
        """All three claims of the paper hold (as :func:`paper_claims` checks them)."""
        return all(self.holds(f) for f in CLAIM_CASES)


@dataclass(frozen=True)
class ClaimsMap:
    """The claims of the paper over a grid of the printed plant's factors (:func:`claims_map`).

    Attributes
    ----------
    sin_factors : tuple of float
        The factors of ``sin x1`` (columns).
    product_factors : tuple of float or None
        The factors of ``x1 x2`` (rows; None: off).
    steps, start : int
        Run length and switch-on step of every run.
    points : tuple of ClaimsPoint
        One per plant, row by row.
    scans : dict, optional
        Product factor -> the :class:`~nmpc_teach.studies.claims_scan.FineScan` of its row
        (every verdict change between the grid's factors, bisected); None: the grid only.
    """

    sin_factors: tuple
    product_factors: tuple
    steps: int
    start: int
    points: tuple
    scans: dict | None = None

    def point(self, sin_factor, product_factor=PRINTED_PRODUCT_FACTOR):
        """The point of one plant of the grid.

        Parameters
        ----------
        sin_factor : float
            A factor of ``sin x1`` on the grid.
        product_factor : float or None
            A factor of ``x1 x2`` on the grid.

        Returns
        -------
        ClaimsPoint
        """
        for p in self.points:
            if p.sin_factor == sin_factor and p.product_factor == product_factor:
                return p
        raise ValueError(f"({sin_factor!r}, {product_factor!r}) is not on the grid "
                         f"{self.sin_factors} x {self.product_factors}")

    def verdicts(self, name):
        """The verdicts of one claim on the grid.

        Parameters
        ----------
        name : str
            A claim of :data:`MAP_CLAIMS`.

        Returns
        -------
        ndarray of bool, shape (len(product_factors), len(sin_factors))
        """
        if name not in MAP_CLAIMS:
            raise ValueError(f"name must be one of {MAP_CLAIMS}, got {name!r}")
        return np.array([[self.point(s, p).holds(name) for s in self.sin_factors]
                         for p in self.product_factors])


def claims_map(sin_factors=MAP_SIN_FACTORS, product_factors=MAP_PRODUCT_FACTORS, steps=1500,
               start=500, progress=False, tol=0.01, n_jobs=-1, client=None):
    """Where the paper's claims hold: :func:`paper_claims` on every plant of a grid of factors,
    and along each row every verdict change between the grid's factors located to ``tol``.

    Each plant is the printed one with the factor of ``sin x1`` and the factor of
    ``x1 x2`` changed (:func:`claims_plant`); each is run in the three cases with and
    without the correction (six runs). Then, for each row (factor of ``x1 x2``), every
    interval of the grid on which a claim of :data:`MAP_CLAIMS` changes its verdict is
    bisected down to ``tol`` (:func:`~nmpc_teach.studies.claims_scan.fine_scan`; the map's
    :attr:`ClaimsMap.scans`).

    Parameters
    ----------
    sin_factors : sequence of float
        Factors of ``sin x1`` (increasing; printed: 4; on a lattice of step ``tol``).
    product_factors : sequence of float or None
        Factors of ``x1 x2`` in row 2 (printed: 1; None: off).
    steps, start : int
        Run length and switch-on step (the paper: 1500, 500).
    progress : bool
        A progress bar over the runs.
    tol : float or None
        The width to which each change is located (0.01); None: the grid only.
    n_jobs : int
        1: serial; -1: all cores (joblib, the default).
    client : dask.distributed.Client, optional
        Run on this Dask cluster.

    Returns
    -------
    ClaimsMap

    Raises
    ------
    ValueError
        Before any run: a grid that is empty, holds a non-number or a value twice, or
        (``sin_factors``) is not increasing; a window with ``start`` not inside the run.
    """
    sins = _factor_grid(sin_factors, "sin_factors", increasing=True)
    prods = _factor_grid(product_factors, "product_factors", allow_off=True)
    steps, start = _claims_window(steps, start)
    scans = {p: fine_scan(MAP_CLAIMS, sins, p, steps, start, tol, n_jobs, client, progress)
             for p in prods}
    points = tuple(ClaimsPoint(s, p, tuple(scans[p].claims(s))) for p in prods for s in sins)
    return ClaimsMap(sins, prods, steps, start, points, scans)


def _claims_window(steps, start):
    steps = as_int(steps, "steps", minimum=2)
    start = as_int(start, "start")
    if not 0 < start < steps:
        raise ValueError(f"start must satisfy 0 < start < steps={steps}, got start={start}")
    return steps, start


@dataclass(frozen=True)
class ClaimThreshold:
    """Where one claim changes its verdict as ``sin x1``'s factor grows (:func:`claim_thresholds`).

    Attributes
    ----------
    figure : str
        The claim (one of :data:`MAP_CLAIMS`).
    threshold : float or None
        The largest factor measured to hold below the first change from holding to failing;
        the last factor when it holds throughout; None when it fails at the first factor.
    fails_from : float
        The factor measured to fail just above ``threshold`` (NaN if none).
    changes : tuple of (float, float)
        Every verdict change the fine scan found, each bracketed to ``tol``.
    share_holding : float
        The share of the scanned interval in which the claim holds.
    grid : tuple of (float, bool)
        The starting grid's factors and verdicts.
    evaluations : tuple of (float, bool, float, float)
        Every factor evaluated: factor, verdict, value without and with the correction.
    steps, start : int
        Run length and switch-on step.
    tol : float
        The width of every bracket.
    note : str
        What the fine scan found, in words (:attr:`ClaimScan.note`).
    flickers : tuple of (float, float, int, float)
        The regions where the verdict flickers: ends, changes seen, share holding
        (:attr:`~nmpc_teach.studies.claims_scan.ClaimScan.flickers`).
    """

    figure: str
    threshold: float | None
    fails_from: float
    changes: tuple
    share_holding: float
    grid: tuple
    evaluations: tuple
    steps: int
    start: int
    tol: float
    note: str
    flickers: tuple = ()

    @classmethod
    def from_scan(cls, scan, steps, start):
        """The threshold of one :class:`~nmpc_teach.studies.claims_scan.ClaimScan`.

        Parameters
        ----------
        scan : ClaimScan
            One claim's scan.
        steps, start : int
            Its window.

        Returns
        -------
        ClaimThreshold
        """
        pts = scan.points
        down = [(a, b) for a, b, held in scan.changes if held]
        if not pts[0][1]:
            lo, hi = None, pts[0][0]
        elif not down:
            lo, hi = pts[-1][0], float("nan")
        else:
            lo, hi = down[0]
        grid = tuple((s, v) for s, v, *_ in pts if s in scan.grid)
        return cls(scan.name, lo, hi, tuple((a, b) for a, b, _ in scan.changes), scan.share_holding,
                   grid, pts, int(steps), int(start), scan.tol, scan.note, scan.flickers)


def claim_thresholds(sin_factors=MAP_SIN_FACTORS, product_factor=PRINTED_PRODUCT_FACTOR, steps=1500,
                     start=500, tol=0.01, grid=None, progress=False, n_jobs=-1, client=None):
    """For each claim, every factor of ``sin x1`` at which its verdict changes, located to ``tol``.

    A fine scan (:func:`~nmpc_teach.studies.claims_scan.fine_scan`) from the grid
    ``sin_factors``: every grid interval whose ends disagree is bisected down to ``tol``, and
    every change found is reported (not only the first); the threshold is the first change
    from holding to failing. With ``grid`` (a :func:`claims_map` of the same window whose
    row ``product_factor`` was scanned) its runs are used, none repeated.

    Parameters
    ----------
    sin_factors : sequence of float
        The starting grid of factors of ``sin x1`` (increasing, at least two).
    product_factor : float or None
        The factor of ``x1 x2`` (printed: 1; None: off).
    steps, start : int
        Run length and switch-on step (the paper: 1500, 500).
    tol : float or None
        The width of every final bracket (0.01); None: the grid's verdicts only (no bisection).
    grid : ClaimsMap, optional
        A map already scanned (then ``sin_factors`` is its grid).
    progress : bool
        A progress bar over the runs.
    n_jobs : int
        1: serial; -1: all cores (joblib).
    client : dask.distributed.Client, optional
        Run on this Dask cluster.

    Returns
    -------
    dict of str to ClaimThreshold
        Keyed by the claims of :data:`MAP_CLAIMS`.
    """
    tol = None if tol is None else as_real(tol, "tol", positive=True)
    steps, start = _claims_window(steps, start)
    scan, known = None, None
    if grid is not None:
        if not isinstance(grid, ClaimsMap):
            raise ValueError(f"grid must be a ClaimsMap (claims_map), got {type(grid).__name__}")
        if (grid.steps, grid.start) != (steps, start) or product_factor not in grid.product_factors:
            raise ValueError(f"grid was run with steps={grid.steps}, start={grid.start}, product "
                             f"factors {grid.product_factors}; "
                             f"asked: steps={steps}, start={start}, "
                             f"product_factor={product_factor!r}")
        sins = grid.sin_factors
        found = (grid.scans or {}).get(product_factor)
        known = None if found is None else found.pairs
        if found is not None and all((tol is None and np.isnan(t.tol))
                                     or (tol is not None and np.isclose(t.tol, tol))
                                     for t in found.scans.values()):
            scan = found
    else:
        sins = _factor_grid(sin_factors, "sin_factors", increasing=True)
        if product_factor is not None:
            product_factor = as_real(product_factor, "product_factor")
    if len(sins) < 2:
        raise ValueError(f"sin_factors needs at least two values to bracket a change, got {sins}")
    if scan is None:
        scan = fine_scan(MAP_CLAIMS, sins, product_factor, steps, start, tol, n_jobs, client,
                         progress, known)
    return {name: ClaimThreshold.from_scan(scan.scans[name], steps, start) for name in MAP_CLAIMS}


def fold_threshold(drive=None, y_max=0.5, amplitude=0.1, hi=5.0, tol=1e-4):
    """The factor of ``sin x1`` above which the drive ``drive`` crosses the fold of the
    x1-dynamics (:func:`x1_escape_drive` falls below it).

    The critical drive ``c*`` falls as the factor grows (it is infinite up to a factor of
    about 1.1: no fold). The default drive is the largest one an output held at the upper
    bound allows: ``0.3 y_max + amplitude`` (the ``0.3 x2`` of row 1 and the time-varying
    term at its peak, 0.25 as printed).

    Parameters
    ----------
    drive : float, optional
        The drive ``c`` (default ``0.3 y_max + amplitude``).
    y_max, amplitude : float
        The upper output bound and the amplitude of the time-varying term (printed: 0.5, 0.1).
    hi : float
        The upper end of the search (the factor).
    tol : float
        The accuracy of the bisection (in the factor).

    Returns
    -------
    float
        The factor at which ``x1_escape_drive(factor) = drive``; ``hi`` when the fold stays
        above the drive up to ``hi``.
    """
    drive = 0.3 * as_real(y_max, "y_max") + as_real(amplitude, "amplitude") if drive is None else \
        as_real(drive, "drive")
    hi, tol = as_real(hi, "hi", positive=True), as_real(tol, "tol", positive=True)
    if x1_escape_drive(hi) >= drive:
        return hi
    lo = 0.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if x1_escape_drive(mid) >= drive else (lo, mid)
    return lo


def _product_label(p):
    if p is None:
        return "off"
    return f"{p:g} (printed)" if p == PRINTED_PRODUCT_FACTOR else f"{p:g}"


def claims_map_table(cmap):
    """:func:`claims_map` as a table: one row per plant, the numbers behind each verdict.

    Parameters
    ----------
    cmap : ClaimsMap
        The map.

    Returns
    -------
    pandas.DataFrame
        Indexed by the factors (of ``sin x1``, of ``x1x2``); columns grouped by claim
        (a two-level header): the values without and with the correction and the verdict
        (:data:`~nmpc_teach.studies.tables.HOLDS` / ``FAILS``), Fig. 4's RMS ratio and its
        reading at :data:`SIGNIFICANT_RATIO` (whether all three hold:
        :attr:`ClaimsPoint.all_hold`).
    """
    def verdict(ok):
        return tables.HOLDS if ok else tables.FAILS

    rows, index = [], []
    for p in cmap.points:
        f4, f5a, f5b = (p.claim(f) for f in CLAIM_CASES)
        index.append((p.sin_factor, _product_label(p.product_factor)))
        rows.append({("Fig. 4: RMS error", "without"): f4.without,
                     ("Fig. 4: RMS error", "with"): f4.with_,
                     ("Fig. 4: RMS error", "with / without"): p.rms_ratio,
                     ("Fig. 4: RMS error", "reduced"): verdict(f4.holds),
                     ("Fig. 4: RMS error", f"ratio ≤ {SIGNIFICANT_RATIO:g}"):
                         verdict(p.holds(MAP_CLAIMS[1])),
                     ("Fig. 5a: y-violation", "without"): f5a.without,
                     ("Fig. 5a: y-violation", "with"): f5a.with_,
                     ("Fig. 5a: y-violation", "reduced"): verdict(f5a.holds),
                     ("Fig. 5b: largest |u|", "without"): f5b.without,
                     ("Fig. 5b: largest |u|", "with"): f5b.with_,
                     ("Fig. 5b: largest |u|", "≤ 0.5"): verdict(f5b.holds),
                     ("Fig. 5b: input roughness", "without"):
                         claim_holds(p.claims, MAP_CLAIMS[4])[1],
                     ("Fig. 5b: input roughness", "with"): claim_holds(p.claims, MAP_CLAIMS[4])[2],
                     ("Fig. 5b: input roughness", "unaffected"): verdict(p.holds(MAP_CLAIMS[4]))})
    table = pd.DataFrame(rows, index=pd.MultiIndex.from_tuples(
        index, names=["factor of sin x1", "factor of x1x2"]))
    table.columns = pd.MultiIndex.from_tuples(table.columns)
    return table


#: The verdict columns of :func:`claims_map_table` (for ``tables.styled(df, verdicts=...)``).
MAP_VERDICT_COLUMNS = (("Fig. 4: RMS error", "reduced"),
                       ("Fig. 4: RMS error", f"ratio ≤ {SIGNIFICANT_RATIO:g}"),
                       ("Fig. 5a: y-violation", "reduced"),
                       ("Fig. 5b: largest |u|", "≤ 0.5"),
                       ("Fig. 5b: input roughness", "unaffected"))


def thresholds_table(thresholds, fold=None):
    """:func:`claim_thresholds` as a table, one row per claim.

    Parameters
    ----------
    thresholds : dict of str to ClaimThreshold
        As :func:`claim_thresholds` returns it.
    fold : float, optional
        :func:`fold_threshold`, shown next to the Fig. 5a row.

    Returns
    -------
    pandas.DataFrame
        Columns ``claim``, ``holds up to (factor of sin x1)`` (below the first change to
        failing), ``fails at``, ``verdict changes found``, ``share of the interval where it
        holds``, ``what the fine scan found`` and, with ``fold``, the fold's factor.
    """
    rows = []
    for fig, t in thresholds.items():
        row = {"claim": fig,
               "holds up to (factor of sin x1)": np.nan if t.threshold is None else t.threshold,
               "fails at": t.fails_from, "verdict changes found": len(t.changes),
               "share of the interval where it holds": t.share_holding,
               "what the fine scan found": t.note}
        if fold is not None:
            row["fold reached at the bound (factor)"] = fold if fig == "Fig. 5a" else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


def claims_map_figure(cmap, thresholds=None):
    """The map of :func:`claims_map`: per claim, the verdict on the grid, coloured.

    Green: holds; red: does not hold. Each cell prints the number behind its verdict (Fig.
    4: RMS ratio with / without; Fig. 5a: the largest violation without → with; Fig. 5b:
    the largest ``|u|`` of the two runs, and the input roughness without → with). The
    printed plant's cell is framed.

    Parameters
    ----------
    cmap : ClaimsMap
        The map.
    thresholds : dict of str to ClaimThreshold, optional
        :func:`claim_thresholds` on the map's printed row: the number of verdict changes the
        fine scan found and the share of the interval where the claim holds join each title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plots.new_figure(figsize=(9.5, 1.5 + 3 * (0.9 + 0.45 * len(cmap.product_factors))),
                                 nrows=3, ncols=2, sharex=True, sharey=True)
    axes[-1].set_visible(False)
    sins, prods = cmap.sin_factors, cmap.product_factors
    cmap_colours = ListedColormap(["#f4a9a8", "#a8dca8"])
    for ax, name in zip(axes, MAP_CLAIMS):
        v = cmap.verdicts(name)
        ax.imshow(v.astype(float), cmap=cmap_colours, vmin=0, vmax=1, aspect="auto", origin="lower")
        for i, p in enumerate(prods):
            for j, s in enumerate(sins):
                pt = cmap.point(s, p)
                _, wo, wi = claim_holds(pt.claims, name)
                txt = (f"{pt.rms_ratio:.2f}" if name.startswith("Fig. 4") else
                       f"{wo:.2f}→{wi:.2f}" if name in ("Fig. 5a", MAP_CLAIMS[4]) else
                       f"{max(wo, wi):.2f}")
                ax.text(j, i, txt, ha="center", va="center", fontsize=8)
        if PRINTED_PRODUCT_FACTOR in prods and PRINTED_SIN_FACTOR in sins:
            ax.add_patch(Rectangle((sins.index(PRINTED_SIN_FACTOR) - 0.5,
                                    prods.index(PRINTED_PRODUCT_FACTOR) - 0.5),
                                   1, 1, fill=False, lw=2, ec="black"))
        t = (thresholds or {}).get(name)
        limit = (f"\nchanges found: {len(t.changes)}, holds on {100 * t.share_holding:.0f} % of "
                 f"{t.evaluations[0][0]:g}–{t.evaluations[-1][0]:g}" if t is not None else "")
        ax.set_title({"Fig. 4": "Fig. 4: RMS reduced (RMS with/without)",
                      MAP_CLAIMS[1]: f"Fig. 4: 'significantly', ratio ≤ {SIGNIFICANT_RATIO:g}",
                      "Fig. 5a": "Fig. 5a: largest y-violation reduced (without→with)",
                      "Fig. 5b": "Fig. 5b: |u| ≤ 0.5 in both runs (largest |u|)",
                      MAP_CLAIMS[4]: "Fig. 5b: input unaffected (roughness without→with)"}[name]
                     + limit,
                     fontsize=9)
    for ax in axes:
        ax.set_xticks(range(len(sins)), [f"{s:g}" for s in sins])
        ax.set_yticks(range(len(prods)), [_product_label(p) for p in prods])
    for ax in axes[3:5]:
        ax.set_xlabel(r"factor of $\sin x_1$ (printed: 4)")
        ax.xaxis.set_tick_params(labelbottom=True)
    for ax in axes[::2]:
        ax.set_ylabel(r"factor of $x_1 x_2$")
    fig.suptitle(f"Example 2: where the paper's claims hold (green: holds, red: does not)\n"
                 f"{cmap.steps} steps, correction from $k$ = {cmap.start}; "
                 f"framed: the printed plant",
                 fontsize=10)
    return fig


def largest_drive(run, plant=None):
    """The largest drive ``c(k) = 0.3 x2(k) − a cos(ωk) cos x1(k)`` of row 1 in a run, up to the
    first step at which ``|x1| > 1`` (the internal state has left its small basin).

    Compare it with :func:`x1_escape_drive`: a drive above the fold's critical value for
    long enough pushes ``x1`` out; :func:`fold_threshold` with this drive is the factor of
    ``sin x1`` at which the fold would be reached.

    Parameters
    ----------
    run : Example2Run
        The run (:func:`run_example2`).
    plant : GeLiLeePlant, optional
        The plant of the run, for its time-varying term (default: the printed one).

    Returns
    -------
    float
    """
    plant = ge_li_lee_plant() if plant is None else plant
    x = run.result.x[:-1]
    out = np.flatnonzero(np.abs(x[:, 0]) > 1.0)
    x = x[:out[0]] if out.size else x
    if not len(x):
        return float("nan")
    drive = [0.3 * xk[1] - plant.disturbance(xk, k) for k, xk in enumerate(x)]
    return float(np.max(drive))
