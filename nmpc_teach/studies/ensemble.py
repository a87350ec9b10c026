"""Ensembles, not single runs: Example 2's comparisons over many runs, reported per claim and
per controller as the share of runs in which it holds (with a 95 % Wilson interval) and the
medians and ranges of the metrics.

Two things vary from member to member. What the paper leaves open — the run length, the
switch-on step, the reference's phase and the initial state — and, because the printed
plant's closed loop is chaotic while ``x1`` bursts (two runs 1e-13 apart per step part to
order-one differences, :func:`~nmpc_teach.studies.example2.sensitivity`), a tiny per-step
perturbation of the plant with its own seed (``perturbation=``; :func:`perturbed_members`
keeps the paper's window and varies only that). A verdict is then a share:
:func:`~nmpc_teach.studies.shares.ensemble_verdict` says "holds" only where at least 90 % of
the members hold it, "does not hold" where at most 10 % do, and "depends on the run" in between
(with fewer than ten members, what they measured: "in all 4 runs").

:func:`ensemble_members` draws the members from a seed; :func:`claims_ensemble` (notebook 06)
checks the paper's claims on each, :func:`controllers_ensemble` (notebook 08) compares the
paper's QP with the exact NMPC on the printed plant, with and without Section IV's
correction. Each member is one task of :func:`~nmpc_teach.studies.engine.run_tasks`: serial,
on all cores (joblib) or on a Dask cluster (``client=``), with the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._checks import as_int, as_real
from ..controllers import NMPC
from ..controllers.full_nmpc import FullNMPC
from ..correction import PastInformationCorrection
from ..examples.ge_li_lee import (CASES, ge_li_lee_model, ge_li_lee_plant, ge_li_lee_reference,
                                  ge_li_lee_settings)
from ..simulation import simulate
from .claims_scan import CLAIM_NAMES, claim_holds, claim_name
from .engine import check_engine, run_tasks
from .example2 import claims_table, paper_claims, run_metrics
from .full_comparison import FULL, PAPER
from .sensitivity import PERTURBATION
from .shared_start import runs_by_correction
from .shares import Share

__all__ = ["Member", "ensemble_members", "perturbed_members", "member_run", "member_case",
           "claims_member", "claims_ensemble", "perturbed_ensemble", "controllers_member",
           "controllers_ensemble", "Ensemble", "claims_share_table", "MAGNITUDES",
           "CONTROLLER_CLAIMS", "REFERENCE_PERIOD"]


#: One period of the reference ``0.5 sin(k/120) + 0.5 sin(k/60)``: ``2π · 120`` steps.
REFERENCE_PERIOD = 2 * np.pi * 120


@dataclass(frozen=True)
class Member:
    """One run of an ensemble: what the paper leaves open, drawn from a seed.

    Attributes
    ----------
    index : int
        Its place in the ensemble.
    steps, start : int
        Run length and switch-on step of the correction.
    phase : int
        The reference is ``y_d(k + phase)``.
    x0 : tuple of float
        The initial state.
    perturbation : float
        The size of the plant's per-step perturbation of ``x(k+1)`` (0: none).
    seed : int
        The perturbation's seed (see :class:`~nmpc_teach.examples.ge_li_lee.GeLiLeePlant`).
    """

    index: int
    steps: int
    start: int
    phase: int
    x0: tuple
    perturbation: float = 0.0
    seed: int = 0

    def plant(self, plant_kw=None):
        """The member's actual plant: :func:`~nmpc_teach.examples.ge_li_lee.ge_li_lee_plant`
        with ``plant_kw`` and the member's perturbation and seed.

        Parameters
        ----------
        plant_kw : dict, optional
            Keywords of the plant (not ``perturbation`` or ``seed``; default: the printed plant).

        Returns
        -------
        GeLiLeePlant
        """
        kw = dict(plant_kw or {})
        if "perturbation" in kw or "seed" in kw:
            raise ValueError("plant_kw must not set perturbation or seed (they are the member's)")
        return ge_li_lee_plant(**kw, perturbation=self.perturbation, seed=self.seed)


def ensemble_members(n=20, seed=0, steps=(1200, 1800), start=(300, 700), phase=True, x0=0.2,
                     perturbation=0.0):
    """``n`` members drawn from ``seed`` (the same seed, the same members).

    Parameters
    ----------
    n : int
        How many.
    seed : int
        The seed of ``numpy.random.default_rng``.
    steps, start : tuple of int
        The ranges ``(low, high)`` (inclusive) of the run length and the switch-on step
        (the paper: 1500, 500); a single int fixes it.
    phase : bool
        Draw the reference's phase over one period (False: the paper's, 0).
    x0 : float
        The initial state is drawn uniformly from ``(0.1, 0.1) ± x0`` (0: the paper's).
    perturbation : float
        The plant's per-step perturbation (0: none); member ``i`` perturbs with the seed
        ``seed + i``, so member ``i`` is reproduced by
        ``ge_li_lee_plant(perturbation=perturbation, seed=seed + i)``.

    Returns
    -------
    tuple of Member
    """
    n = as_int(n, "n", minimum=1)
    rng = np.random.default_rng(as_int(seed, "seed", minimum=0))

    def draw(rng_, v, name):
        lo, hi = (v, v) if np.isscalar(v) else tuple(v)
        lo, hi = as_int(lo, name, minimum=1), as_int(hi, name, minimum=1)
        if hi < lo:
            raise ValueError(f"{name} must be (low, high) with low <= high, got {v!r}")
        return int(rng_.integers(lo, hi + 1))

    x0 = as_real(x0, "x0")
    perturbation = as_real(perturbation, "perturbation")
    if perturbation < 0:
        raise ValueError(f"perturbation must be >= 0, got {perturbation!r}")
    out = []
    for i in range(n):
        s, k0 = draw(rng, steps, "steps"), draw(rng, start, "start")
        if not 0 < k0 < s:
            raise ValueError(f"start must lie inside the run: drew start={k0} for steps={s}")
        ph = int(rng.integers(0, int(REFERENCE_PERIOD))) if phase else 0
        x = tuple(float(v) for v in 0.1 + rng.uniform(-x0, x0, 2)) if x0 > 0 else (0.1, 0.1)
        out.append(Member(i, s, k0, ph, x, perturbation, int(seed) + i if perturbation > 0 else 0))
    return tuple(out)


def perturbed_members(n=20, seed=0, perturbation=PERTURBATION, steps=1500, start=500):
    """``n`` members with the paper's window, phase and initial state, that differ only by the
    plant's per-step perturbation (member ``i``: seed ``seed + i``).

    Parameters
    ----------
    n, seed : int
        How many, and the first perturbation seed.
    perturbation : float
        The perturbation's size (positive; default 1e-13, a few round-offs).
    steps, start : int
        Run length and switch-on step (the paper: 1500, 500).

    Returns
    -------
    tuple of Member
    """
    if as_real(perturbation, "perturbation") <= 0:
        raise ValueError(f"perturbation must be positive, got {perturbation!r}")
    return ensemble_members(n, seed, as_int(steps, "steps", minimum=2),
                            as_int(start, "start", minimum=1),
                            phase=False, x0=0.0, perturbation=perturbation)


def _reference(member, Hp=3):
    return ge_li_lee_reference(np.arange(member.steps + Hp + 2) + member.phase)


def member_run(member, controller, plant, correct, case="input"):
    """One closed-loop run of a member: ``controller`` on ``plant``, the correction from the
    member's switch-on step (or recorded only), its :func:`run_metrics`.

    Parameters
    ----------
    member : Member
        The window, phase and initial state.
    controller : Controller
        A controller on model (15).
    plant : callable or Model
        The plant.
    correct : bool
        Use Section IV's correction (``Hh = 1``).
    case : str
        The bounds of the metrics' case (a key of :data:`CASES`).

    Returns
    -------
    dict
        :func:`run_metrics`.
    """
    return run_metrics(*_member_result(member, controller, plant, correct), member.start)


def _member_result(member, controller, plant, correct):
    corr = PastInformationCorrection(controller.model, Hh=1,
                                     start=member.start if correct else member.steps + 1)
    return simulate(plant, controller, _reference(member), member.steps, member.x0,
                    correction=corr), corr


def member_case(member, case, plant_kw=None, keep=False):
    """One case of a member, run with and without the correction (one task of an ensemble).

    Parameters
    ----------
    member : Member
        The run (its window, and its plant's perturbation and seed).
    case : {"unconstrained", "output", "input"}
        Fig. 4, 5a, 5b.
    plant_kw : dict, optional
        Keywords of :func:`ge_li_lee_plant` (default: the printed plant).
    keep : bool
        Also return the two runs.

    Returns
    -------
    metrics : dict
        ``{"without": metrics, "with": metrics}`` (:func:`run_metrics`).
    runs : dict or None
        ``{"without": SimulationResult, "with": SimulationResult}`` when ``keep``.
    """
    if case not in CASES:
        raise ValueError(f"case must be one of {tuple(CASES)}, got {case!r}")
    model, plant = ge_li_lee_model(), member.plant(plant_kw)

    def correction(correct):
        return PastInformationCorrection(model, Hh=1,
                                         start=member.start if correct else member.steps + 1)

    # the two runs share their first `start` steps: simulated once (the same numbers as two runs)
    pair = runs_by_correction(plant, NMPC(model, ge_li_lee_settings(case)), _reference(member),
                              member.steps, member.start, member.x0,
                              [correction(False), correction(True)])
    metrics, runs = {}, {}
    for label, (res, corr) in zip(("without", "with"), pair):
        metrics[label], runs[label] = run_metrics(res, corr, member.start), res
    return metrics, (runs if keep else None)


def claims_member(member, plant_kw=None, nominal=None):
    """The paper's claims on one member: the three cases with and without the correction, and
    the nominal plant in the Fig. 5b case.

    Parameters
    ----------
    member : Member
        The run (its window, and its plant's perturbation and seed).
    plant_kw : dict, optional
        Keywords of :func:`ge_li_lee_plant` (default: the printed plant).
    nominal : dict, optional
        :func:`~nmpc_teach.studies.example2.run_metrics` of the nominal plant on the member's
        window, if already run (it has no perturbation: members of one window share it).

    Returns
    -------
    verdicts : dict of str to tuple
        Claim of :data:`~nmpc_teach.studies.claims_scan.CLAIM_NAMES` -> (holds, value without,
        value with).
    metrics : dict
        ``{case: {"without": metrics, "with": metrics}}`` (:func:`run_metrics`).
    """
    metrics = {case: member_case(member, case, plant_kw)[0] for case in CASES}
    return _verdicts(member, metrics, nominal), metrics


def _nominal(member):
    model = ge_li_lee_model()
    return member_run(member, NMPC(model, ge_li_lee_settings("input")), model, False)


def _verdicts(member, metrics, nominal=None):
    claims = paper_claims(metrics, nominal=_nominal(member) if nominal is None else nominal)
    return {name: claim_holds(claims, name) for name in CLAIM_NAMES}


#: The claims :func:`controllers_ensemble` checks per controller (on the Fig. 5b case).
CONTROLLER_CLAIMS = ("correction lowers the RMS error",
                     "input roughness with correction ≤ 2 × without",
                     "with correction, RMS within 5 % of the exact NMPC's (values: exact NMPC, QP)")


def controllers_member(member, controllers=(PAPER, FULL)):
    """The paper's QP and the exact NMPC on the printed plant (Fig. 5b's bounds), with and
    without the correction, on one member.

    Parameters
    ----------
    member : Member
        The run.
    controllers : sequence of str
        Among :data:`~nmpc_teach.studies.full_comparison.PAPER` and ``FULL``.

    Returns
    -------
    dict
        ``{name: {"without": metrics, "with": metrics}}``.
    """
    model, settings, plant = ge_li_lee_model(), ge_li_lee_settings("input"), member.plant()
    make = {PAPER: lambda: NMPC(model, settings), FULL: lambda: FullNMPC(model, settings)}
    return {name: {label: member_run(member, make[name](), plant, correct)
                   for label, correct in (("without", False), ("with", True))}
            for name in controllers}


def _ratio(pair, key):
    wo, wi = float(pair["without"][key]), float(pair["with"][key])
    return wi / wo if wo > 0 else float("nan")


#: The magnitudes an ensemble of :func:`claims_ensemble` reports with their spread
#: (:meth:`Ensemble.magnitudes`): name -> a function of one member's metrics
#: ``{case: {"without": m, "with": m}}`` (:func:`~nmpc_teach.studies.example2.run_metrics`).
MAGNITUDES = {
    "Fig. 4: RMS error after, with ÷ without": lambda m: _ratio(m["unconstrained"], "rms_after"),
    "Fig. 5a: largest y-violation after, without":
        lambda m: m["output"]["without"]["y_violation_after"],
    "Fig. 5a: largest y-violation after, with": lambda m: m["output"]["with"]["y_violation_after"],
    "Fig. 5a: steps violating y by > 0.01 after, without":
        lambda m: m["output"]["without"]["y_violation_steps_after"],
    "Fig. 5a: steps violating y by > 0.01 after, with":
        lambda m: m["output"]["with"]["y_violation_steps_after"],
    "Fig. 5a: share of steps with |x1| > 1 after, without":
        lambda m: m["output"]["without"]["burst_fraction_after"],
    "Fig. 5a: share of steps with |x1| > 1 after, with":
        lambda m: m["output"]["with"]["burst_fraction_after"],
    "Fig. 5b: input roughness after, with ÷ without":
        lambda m: _ratio(m["input"], "input_roughness_after"),
    "Fig. 5b: share of steps where Δu flips sign after, with":
        lambda m: m["input"]["with"]["input_sign_flips_after"],
    "Fig. 5b: RMS error after, with ÷ without": lambda m: _ratio(m["input"], "rms_after"),
}


@dataclass(frozen=True)
class Ensemble:
    """An ensemble's members and their results.

    Attributes
    ----------
    members : tuple of Member
        The runs.
    verdicts : dict
        ``{(controller, claim): [(holds, without, with), ...]}`` one entry per member.
    metrics : tuple of dict
        Per member (:func:`claims_ensemble`): ``{case: {"without": m, "with": m}}`` with the
        metrics of :func:`run_metrics`; empty for :func:`controllers_ensemble`.
    runs : tuple of dict
        Per member, when kept (``keep_runs=True``): ``{case: {"without": SimulationResult,
        "with": SimulationResult}}``; else empty.
    """

    members: tuple
    verdicts: dict
    metrics: tuple = ()
    runs: tuple = ()

    def count(self, claim, controller=PAPER):
        """How many members hold ``claim`` for ``controller``.

        Parameters
        ----------
        claim : str
            A claim of the ensemble.
        controller : str
            A controller of the ensemble.

        Returns
        -------
        Share
        """
        if (controller, claim) not in self.verdicts:
            raise ValueError(f"(controller, claim) must be one of {list(self.verdicts)}, got "
                             f"{(controller, claim)!r}")
        vs = self.verdicts[controller, claim]
        return Share(sum(bool(v[0]) for v in vs), len(vs))

    def share(self, claim, controller=PAPER):
        """The share of runs in which ``claim`` holds for ``controller``.

        Parameters
        ----------
        claim : str
            A claim of the ensemble.
        controller : str
            A controller of the ensemble.

        Returns
        -------
        float
        """
        return self.count(claim, controller).share

    def table(self):
        """Per controller and claim: the runs in which it holds, their share with its 95 % Wilson
        interval, the verdict (:func:`~nmpc_teach.studies.shares.ensemble_verdict`), and the
        median and range of the values without and with.

        Returns
        -------
        pandas.DataFrame
        """
        rows = []
        for (ctrl, claim), vs in self.verdicts.items():
            sh = self.count(claim, ctrl)
            lo, hi = sh.interval
            w, c = np.array([v[1] for v in vs], float), np.array([v[2] for v in vs], float)
            rows.append({"controller": ctrl, "claim": claim, "holds in [runs]": f"{sh.k} of {sh.n}",
                         "share": sh.share, "95 % interval, low": lo, "95 % interval, high": hi,
                         "verdict": sh.verdict,
                         "median without": np.median(w), "lowest without": w.min(),
                         "highest without": w.max(),
                         "median with": np.median(c), "lowest with": c.min(),
                         "highest with": c.max()})
        return pd.DataFrame(rows)

    def values(self, name):
        """One of :data:`MAGNITUDES` on every member.

        Parameters
        ----------
        name : str
            A key of :data:`MAGNITUDES`.

        Returns
        -------
        ndarray
        """
        if name not in MAGNITUDES:
            raise ValueError(f"name must be one of {list(MAGNITUDES)}, got {name!r}")
        if not self.metrics:
            raise ValueError("this ensemble holds no metrics (a claims_ensemble has them)")
        return np.array([float(MAGNITUDES[name](m)) for m in self.metrics])

    def magnitudes(self, names=None):
        """The magnitudes of :data:`MAGNITUDES` over the members: median and range.

        Parameters
        ----------
        names : sequence of str, optional
            Keys of :data:`MAGNITUDES` (default: all).

        Returns
        -------
        pandas.DataFrame
            Columns ``quantity``, ``median``, ``lowest``, ``highest``, ``members``.
        """
        rows = []
        for name in (MAGNITUDES if names is None else names):
            v = self.values(name)
            v = v[np.isfinite(v)]
            rows.append({"quantity": name, "median": np.median(v) if v.size else np.nan,
                         "lowest": v.min() if v.size else np.nan,
                         "highest": v.max() if v.size else np.nan,
                         "members": int(v.size)})
        return pd.DataFrame(rows)


def _same_window(members):
    return len({(m.steps, m.start, m.phase, m.x0) for m in members}) == 1


def claims_ensemble(n=20, seed=0, n_jobs=-1, client=None, progress=False, plant_kw=None,
                    perturbation=0.0, nominal=None, keep_runs=False, **ranges):
    """The paper's claims about Example 2 over ``n`` members (:func:`ensemble_members`).

    Parameters
    ----------
    n, seed : int
        How many members, and their seed.
    n_jobs : int
        1: serial; -1: all cores (joblib).
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    progress : bool
        A progress bar over the members.
    plant_kw : dict, optional
        Keywords of :func:`ge_li_lee_plant` (default: printed).
    perturbation : float
        The plant's per-step perturbation of every member (0: none; member ``i`` has the seed
        ``seed + i``).
    nominal : dict, optional
        The nominal plant's :func:`run_metrics` (Fig. 5b case, no correction) on the members'
        window, if already run; only when every member has the same window. Default: run
        once per member, or once for all when their windows are the same.
    keep_runs : bool
        Keep every run (:attr:`Ensemble.runs`).
    **ranges
        ``steps``, ``start``, ``phase``, ``x0`` of :func:`ensemble_members`.

    Returns
    -------
    Ensemble
        Controller :data:`~nmpc_teach.studies.full_comparison.PAPER`, one entry per claim of
        :data:`~nmpc_teach.studies.claims_scan.CLAIM_NAMES`, and every member's metrics.
    """
    check_engine(n_jobs, client)
    members = ensemble_members(n, seed, perturbation=perturbation, **ranges)
    return _claims_over(members, n_jobs, client, progress, plant_kw, nominal, keep_runs)


def perturbed_ensemble(n=20, seed=0, perturbation=PERTURBATION, steps=1500, start=500, n_jobs=-1,
                       client=None, progress=False, plant_kw=None, nominal=None, keep_runs=False):
    """The paper's claims over ``n`` runs of the paper's window that differ only by a per-step
    plant perturbation (:func:`perturbed_members`): the spread of the chaotic closed loop.

    Parameters
    ----------
    n, seed : int
        How many members, and the first perturbation seed (member ``i``: ``seed + i``).
    perturbation : float
        The perturbation's size (default 1e-13).
    steps, start : int
        Run length and switch-on step (the paper: 1500, 500).
    n_jobs : int
        1: serial; -1: all cores (joblib).
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    progress : bool
        A progress bar over the members.
    plant_kw : dict, optional
        Keywords of :func:`ge_li_lee_plant` (default: printed).
    nominal : dict, optional
        The nominal plant's :func:`run_metrics` on this window, if already run.
    keep_runs : bool
        Keep every run (:attr:`Ensemble.runs`; member ``i``'s corrected runs are the perturbed
        runs of :func:`~nmpc_teach.studies.sensitivity.sensitivity` with seed ``seed + i``).

    Returns
    -------
    Ensemble
        As :func:`claims_ensemble`.
    """
    check_engine(n_jobs, client)
    return _claims_over(perturbed_members(n, seed, perturbation, steps, start), n_jobs, client,
                        progress, plant_kw, nominal, keep_runs)


def _claims_over(members, n_jobs, client, progress, plant_kw, nominal, keep=False):
    if nominal is None and len(members) > 1 and _same_window(members):
        nominal = _nominal(members[0])
    elif nominal is not None and not _same_window(members):
        raise ValueError("nominal is one window's run: the members' windows differ")
    tasks = [(m, case, plant_kw, keep) for m in members for case in CASES]     # one case a task
    results = iter(run_tasks(member_case, tasks, n_jobs, client, progress, "claims ensemble"))
    metrics, runs = [], []
    for _ in members:
        got = {case: next(results) for case in CASES}
        metrics.append({case: g[0] for case, g in got.items()})
        runs.append({case: g[1] for case, g in got.items()})
    verdicts = [_verdicts(m, mm, nominal) for m, mm in zip(members, metrics)]
    return Ensemble(members, {(PAPER, name): [v[name] for v in verdicts] for name in CLAIM_NAMES},
                    tuple(metrics), tuple(runs) if keep else ())


def claims_share_table(claims, ens, controller=PAPER):
    """:func:`~nmpc_teach.studies.example2.claims_table` of one run with each claim's share in an
    ensemble beside it.

    Parameters
    ----------
    claims : list of Claim
        :func:`~nmpc_teach.studies.example2.paper_claims` of the run (its verdict is the
        column ``this run``).
    ens : Ensemble
        A :func:`claims_ensemble` (its claims are those of the list).
    controller : str
        The ensemble's controller.

    Returns
    -------
    pandas.DataFrame
        The columns of ``claims_table`` (``verdict`` renamed ``this run``), then ``holds in
        [runs]``, ``95 % interval`` (of the share, in per cent) and ``over the ensemble``
        (:func:`~nmpc_teach.studies.shares.ensemble_verdict`).
    """
    df = claims_table(claims).rename(columns={"verdict": "this run"})
    shares = [ens.count(claim_name(c), controller) for c in claims]
    df["holds in [runs]"] = [f"{s.k} of {s.n}" for s in shares]
    df["95 % interval"] = [f"{100 * s.interval[0]:.0f}–{100 * s.interval[1]:.0f} %" for s in shares]
    df["over the ensemble"] = [s.verdict for s in shares]
    return df


def controllers_ensemble(n=10, seed=0, controllers=(PAPER, FULL), n_jobs=-1, client=None,
                         progress=False, perturbation=0.0, **ranges):
    """The paper's QP against the exact NMPC on the printed plant over ``n`` members.

    Per controller: the correction lowers the RMS error after the switch-on; it leaves the
    input's roughness within twice the uncorrected run's; and (the paper's QP only) with the
    correction its RMS error is within 5 % of the corrected exact NMPC's (or lower).

    Parameters
    ----------
    n, seed : int
        How many members, and their seed.
    controllers : sequence of str
        Among ``PAPER`` and ``FULL``.
    n_jobs : int
        1: serial; -1: all cores (joblib).
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    progress : bool
        A progress bar over the members.
    perturbation : float
        The plant's per-step perturbation of every member (0: none; member ``i`` has the seed
        ``seed + i``).
    **ranges
        ``steps``, ``start``, ``phase``, ``x0`` of :func:`ensemble_members`.

    Returns
    -------
    Ensemble
        One entry per controller and claim of :data:`CONTROLLER_CLAIMS`.
    """
    check_engine(n_jobs, client)
    controllers = tuple(controllers)
    bad = [c for c in controllers if c not in (PAPER, FULL)]
    if bad or not controllers:
        raise ValueError(f"controllers must be among {(PAPER, FULL)}, got {controllers!r}")
    members = ensemble_members(n, seed, perturbation=perturbation, **ranges)
    results = run_tasks(controllers_member, [(m, controllers) for m in members], n_jobs, client,
                        progress, "controllers ensemble")
    verdicts = {}
    for r in results:
        for name in controllers:
            wo, wi = r[name]["without"], r[name]["with"]
            rows = [(wi["rms_after"] < wo["rms_after"], wo["rms_after"], wi["rms_after"]),
                    (wi["input_roughness_after"] <= 2 * wo["input_roughness_after"],
                     wo["input_roughness_after"], wi["input_roughness_after"])]
            if name == PAPER and FULL in controllers:
                full = r[FULL]["with"]["rms_after"]
                rows.append((wi["rms_after"] <= 1.05 * full, full, wi["rms_after"]))
            for claim, v in zip(CONTROLLER_CLAIMS, rows):
                verdicts.setdefault((name, claim), []).append(v)
    return Ensemble(members, verdicts)
