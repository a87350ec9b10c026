"""Command line: ``python -m nmpc_teach figures --out DIR [--fast] [--json]``,
``assignments --key KEY --out DIR [--roster CSV]`` and
``grade NOTEBOOK|DIR --key KEY [--json | --csv] [--timeout S] [--full]``.

Writes every paper figure the collection reproduces (Fig. 2-5) and our additions (each
notebook's dashboard at its default settings) as PNG files, and prints one table of the
metrics the notebooks report, so an instructor can check the collection without opening a
notebook, the paper's Example 2 claims with their verdicts, and for each claim the largest
factor of sin x1 in the printed plant at which it still holds (notebook 06's thresholds).
The printed plant's closed loop is chaotic while x1 bursts, so each claim is also checked on
an ensemble of runs that differ only by a 1e-13 per-step plant perturbation (20 members, 10
with ``--fast``): its share of members holding, a 95 % Wilson interval and the verdict over
the ensemble ("holds" from 90 %, "does not hold" up to 10 %, else "depends on the run").
``--json`` prints the same numbers (claims with their ensemble, thresholds) as JSON instead.

``assignments`` writes, for every notebook with exercises, otter-grader's student version and
autograder (with ``--roster``, one variant per student); ``grade`` grades a completed notebook
(or every notebook of a folder) locally and prints the score and the hidden test's message per
exercise and the total (``--json``: ``{"notebook", "student", "score", "max", "exercises":
[{"name", "score", "max", "message"}], "errors"}``; a folder: a list of those, or ``--csv`` one
table). Both need the answer key, instructor material kept outside the package (``--key`` or
``NMPC_TEACH_KEY``); see :mod:`nmpc_teach.coursework`.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

from .coursework import autograder, grading, keyfile
from .studies import plots, tables
from .studies.claims_map import claim_thresholds, fold_threshold, thresholds_table
from .studies.claims_scan import claim_name
from .studies.ensemble import claims_share_table, perturbed_ensemble
from .studies.example2 import nominal_input_metrics, paper_claims
from .studies.sensitivity import PERTURBATION

#: Members of the perturbed ensemble of the claims: at the paper's length, and with --fast.
ENSEMBLE_MEMBERS = {False: 20, True: 10}

# (name, dotted path of a function taking out_dir=, fast=, verbose=, and returning
#  {"metrics": {...}, "paths": [...]}; the command prints the metrics itself, once)
REPRODUCTIONS = [
    ("example1_fig2_fig3", "nmpc_teach.studies.example1:reproduce_fig2_fig3"),
    ("example2_fig4_fig5", "nmpc_teach.studies.example2:reproduce_fig4_fig5"),
]

# (file stem, dotted path of a Dashboard class constructible without arguments)
DASHBOARDS = [
    ("nb01_predictor", "nmpc_teach.dashboards.predictor:PredictorDashboard"),
    ("nb02_qp_plane", "nmpc_teach.dashboards.qp_plane:QPPlaneDashboard"),
    ("nb03_observer", "nmpc_teach.dashboards.observer:ObserverDashboard"),
    ("nb04_correction", "nmpc_teach.dashboards.correction:CorrectionDashboard"),
    ("nb05_robot", "nmpc_teach.dashboards.robot:RobotDashboard"),
    ("nb06_example2", "nmpc_teach.dashboards.example2:Example2Dashboard"),
    ("nb07_linear_mpc", "nmpc_teach.dashboards.linear_mpc:LinearMPCDashboard"),
    ("nb08_full_nmpc", "nmpc_teach.dashboards.full_nmpc:FullNMPCDashboard"),
    ("nb09_valve_split", "nmpc_teach.dashboards.mimo:ValveSplitDashboard"),
    ("nb10_estimators", "nmpc_teach.dashboards.alternatives:EstimatorDashboard"),
    ("nb10_disturbance", "nmpc_teach.dashboards.alternatives:DisturbanceDashboard"),
    ("nb11_first_step", "nmpc_teach.dashboards.own_system:FirstStepDashboard"),
]


def _load(dotted):
    import importlib
    mod, _, name = dotted.partition(":")
    return getattr(importlib.import_module(mod), name)


def _quiet(fn, *args, **kwargs):
    """Call fn with its own prints sent to stderr (stdout stays the table or the JSON)."""
    import contextlib
    with contextlib.redirect_stdout(sys.stderr):
        return fn(*args, **kwargs)


def figures(out, fast=False):
    """Write all figures to ``out``; return ``(metrics by reproduction, written paths)``.

    Parameters
    ----------
    out : str or path
        Folder for the PNG files (created if missing).
    fast : bool
        Short runs with the same code paths (the CI variant).

    Returns
    -------
    metrics : dict of str to dict of str to float
        Per reproduction (Example 1: Fig. 2-3, Example 2: Fig. 4-5), its metrics with
        nested keys flattened to ``"a.b"``.
    paths : list of str
        The files written: the paper's figures, then one PNG per notebook dashboard.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    metrics, paths = {}, []
    for name, dotted in REPRODUCTIONS:
        result = _quiet(_load(dotted), out_dir=out, fast=fast, verbose=False)
        metrics[name] = _flatten(result["metrics"])
        paths += [str(p) for p in result["paths"]]
    for stem, dotted in DASHBOARDS:
        dash = _load(dotted)()
        _quiet(dash.update)
        path = out / f"{stem}.png"
        plots.save(dash.fig, path, dpi=dash.dpi)
        paths.append(str(path))
    return metrics, paths


def _flatten(d, prefix=""):
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1.0}`` (numbers only)."""
    flat = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            flat.update(_flatten(v, key + "."))
        else:
            flat[key] = float(v)
    return flat


def _unflatten(flat):
    """``{"a.b": 1.0}`` -> ``{"a": {"b": 1.0}}`` (the inverse of :func:`_flatten`)."""
    nested = {}
    for key, v in flat.items():
        *parents, leaf = key.split(".")
        node = nested
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = v
    return nested


def claims(metrics, fast=False):
    """The paper's Example 2 claims checked on the metrics of :func:`figures` (Fig. 5b's
    unaffected reading against the uncorrected run and the nominal plant, as notebook 06 and
    the ensemble check it).

    Parameters
    ----------
    metrics : dict
        The first value :func:`figures` returns.
    fast : bool
        The window of ``metrics`` (300 steps from 100, or the paper's 1500 from 500).

    Returns
    -------
    list of nmpc_teach.studies.example2.Claim
        See :func:`nmpc_teach.studies.example2.paper_claims`.
    """
    steps, start = (300, 100) if fast else (1500, 500)
    return paper_claims(_unflatten(metrics["example2_fig4_fig5"]),
                        nominal=nominal_input_metrics(steps, start))


def thresholds(fast=False):
    """For each claim of Example 2, the largest factor of sin x1 at which it still holds.

    Parameters
    ----------
    fast : bool
        Short runs (300 steps, correction from 100) instead of the paper's 1500 and 500.

    Returns
    -------
    dict
        ``{"Fig. 4" | "Fig. 5a" | "Fig. 5b": {"threshold", "fails_from", "changes", "note",
        "flickers"},
        "fold": float, "steps": int, "start": int}`` (see
        :func:`nmpc_teach.studies.claims_map.claim_thresholds` and
        :func:`~nmpc_teach.studies.claims_map.fold_threshold`); a threshold of None: the
        claim fails at the smallest factor of the grid; ``fails_from`` None: none fails (the
        JSON stays strict: no NaN).
    """
    steps, start = (300, 100) if fast else (1500, 500)
    found = claim_thresholds(steps=steps, start=start)
    out = {fig: {"threshold": t.threshold,
                 "fails_from": None if math.isnan(t.fails_from) else float(t.fails_from),
                 "changes": len(t.changes), "note": t.note,
                 "flickers": [{"from": a, "to": b, "changes": k, "share_holding": x}
                              for a, b, k, x in t.flickers]}
           for fig, t in found.items()}
    out.update(fold=fold_threshold(), steps=steps, start=start)
    return out, found


def ensemble(fast=False, n_jobs=-1):
    """The paper's Example 2 claims over an ensemble of perturbed runs of the printed plant.

    Parameters
    ----------
    fast : bool
        Short runs (300 steps, correction from 100) and :data:`ENSEMBLE_MEMBERS` ``[True]``
        members instead of the paper's 1500 and 500 and ``[False]``.
    n_jobs : int
        1: serial; -1: all cores (joblib; the same numbers).

    Returns
    -------
    Ensemble
        :func:`nmpc_teach.studies.ensemble.perturbed_ensemble` (seeds 0 … n − 1, perturbation
        :data:`~nmpc_teach.studies.example2.PERTURBATION`).
    """
    steps, start = (300, 100) if fast else (1500, 500)
    return perturbed_ensemble(ENSEMBLE_MEMBERS[bool(fast)], 0, PERTURBATION, steps, start,
                              n_jobs=n_jobs)


def ensemble_summary(claim, ens):
    """One claim's share in the ensemble, as the JSON carries it.

    Parameters
    ----------
    claim : Claim
        A claim of :func:`claims`.
    ens : Ensemble
        :func:`ensemble`.

    Returns
    -------
    dict
        ``members``, ``holding``, ``share``, ``interval`` (95 % Wilson, ``[low, high]``),
        ``verdict``, and the median and range of the values without and with the correction.
    """
    name = claim_name(claim)
    sh = ens.count(name)
    vs = ens.verdicts["paper's QP", name]

    def spread(i):                              # NaN values (none compared) left out: strict JSON
        v = np.array([float(x[i]) for x in vs])
        v = v[np.isfinite(v)]
        if not v.size:
            return {"median": None, "lowest": None, "highest": None}
        return {"median": float(np.median(v)), "lowest": float(v.min()), "highest": float(v.max())}

    m = ens.members[0]
    return {"name": name, "members": sh.n, "holding": sh.k, "share": sh.share,
            "interval": list(sh.interval), "verdict": sh.verdict, "without": spread(1),
            "with": spread(2),
            "perturbation": m.perturbation, "seeds": [x.seed for x in ens.members],
            "steps": m.steps, "start": m.start}


def ensemble_json(ens):
    """The ensemble itself, as the JSON carries it: its members and the medians and ranges of
    :data:`nmpc_teach.studies.ensemble.MAGNITUDES`.

    Parameters
    ----------
    ens : Ensemble
        :func:`ensemble`.

    Returns
    -------
    dict
        ``members``, ``perturbation``, ``seeds``, ``steps``, ``start`` and ``magnitudes``
        (``{name: {"median", "lowest", "highest"}}``, None where no member has a value).
    """
    m = ens.members[0]
    mags = {}
    for _, row in ens.magnitudes().iterrows():
        mags[row["quantity"]] = {k: None if math.isnan(row[k]) else float(row[k])
                                 for k in ("median", "lowest", "highest")}
    return {"members": len(ens.members), "perturbation": m.perturbation,
            "seeds": [x.seed for x in ens.members], "steps": m.steps, "start": m.start,
            "magnitudes": mags}


def _table(metrics):
    lines = []
    for group, values in metrics.items():
        lines.append(group)
        for k, v in values.items():
            shown = f"{v:.6g}" if math.isfinite(v) else str(v)
            lines.append(f"  {k:<44s} {shown:>14s}")
    return "\n".join(lines)


def main(argv=None):
    """The command line entry point, ``python -m nmpc_teach figures --out DIR [--fast] [--json]``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0; 1 when ``assignments`` or ``grade`` wrote nothing or refused a file;
        2 for a missing key or bad arguments.
    """
    parser = argparse.ArgumentParser(prog="python -m nmpc_teach",
                                     description="Reproduce the paper's figures headless; "
                                                 "assign and grade the exercises.")
    sub = parser.add_subparsers(dest="command", required=True)
    fig = sub.add_parser("figures",
                         help="write Fig. 2-5 and the notebooks' figures as PNG, print metrics")
    fig.add_argument("--out", required=True, help="folder for the PNG files (created if missing)")
    fig.add_argument("--fast", action="store_true", help="short runs (the CI variant)")
    fig.add_argument("--json", action="store_true", help="print the metrics as JSON")
    asg = sub.add_parser("assignments", help="write each notebook's student version and "
                                             "autograder (otter-grader)")
    asg.add_argument("--key", help=f"the answer key (instructors/key.py; "
                                   f"default: ${keyfile.KEY_ENV})")
    asg.add_argument("--out", required=True,
                     help="folder for the assignments (one subfolder per notebook)")
    asg.add_argument("--roster", help="a CSV with the columns id,name: one variant per student")
    asg.add_argument("--notebooks",
                     help="the notebooks' folder (default: notebooks/ beside the key's folder)")
    grd = sub.add_parser("grade", help="grade a completed notebook (or a folder of them) locally")
    grd.add_argument("notebook", help="the completed notebook (.ipynb), or a folder of them")
    grd.add_argument("--key", help=f"the answer key (instructors/key.py; "
                                   f"default: ${keyfile.KEY_ENV})")
    grd.add_argument("--notebooks",
                     help="the notebooks' folder (default: notebooks/ beside the key's folder)")
    grd.add_argument("--assignment",
                     help="refuse a notebook of another assignment (a notebook's name)")
    form = grd.add_mutually_exclusive_group()
    form.add_argument("--json", action="store_true", help="print the grade as JSON")
    form.add_argument("--csv", action="store_true", help="print one CSV table (a row per exercise)")
    grd.add_argument("--timeout", type=float, default=grading.DEFAULT_TIMEOUT,
                     help=f"seconds a cell may run (default {grading.DEFAULT_TIMEOUT})")
    grd.add_argument("--full", action="store_true",
                     help="run the notebook at full length (default: fast mode)")
    args = parser.parse_args(argv)
    if args.command in ("assignments", "grade"):
        try:
            key = keyfile.load(args.key, notebooks=args.notebooks)
        except keyfile.KeyProblem as err:
            print(f"{args.command}: {err}", file=sys.stderr)
            return 2
        if args.command == "assignments":
            return _assignments(args.out, key, args.roster)
        if not args.timeout > 0:
            print(f"grade: --timeout must be a positive number of seconds, got {args.timeout:g}",
                  file=sys.stderr)
            return 2
        form = "json" if args.json else "csv" if args.csv else "text"
        return _grade(args.notebook, key, form, fast=not args.full, timeout=args.timeout,
                      assignment=args.assignment)
    metrics, paths = figures(args.out, fast=args.fast)
    checked = claims(metrics, fast=args.fast)
    ens = _quiet(ensemble, fast=args.fast)
    limits, found = _quiet(thresholds, fast=args.fast)
    if args.json:
        def strict(claim):              # a measure not compared (NaN) is null in strict JSON
            return {k: None if isinstance(v, float) and math.isnan(v) else v
                    for k, v in {**dataclasses.asdict(claim),
                                 "ensemble": ensemble_summary(claim, ens)}.items()}
        print(json.dumps({"metrics": metrics, "claims": [strict(c) for c in checked],
                          "ensemble": ensemble_json(ens), "paths": paths, "thresholds": limits},
                         indent=2))
    else:
        print(_table(metrics))
        m = ens.members[0]
        print(f"\nExample 2, the paper's claims: this run, and over {len(ens.members)} runs "
              f"that differ by {m.perturbation:g} per step")
        print(tables.text(claims_share_table(checked, ens)))
        print(f"\nExample 2, where each claim holds: the largest factor of sin x1 (printed: 4) "
              f"at which it still holds ({limits['steps']} steps, "
              f"correction from k={limits['start']}):")
        print(tables.text(thresholds_table(found, limits["fold"])))
        print("\nwrote:")
        for p in paths:
            print("  " + p)
    return 0


def _assignments(out, key, roster=None):
    """Write every notebook's assignment (per student with a roster) and list what was written."""
    try:
        made = autograder.assignments(out, key, roster=roster)
    except ValueError as err:
        print(f"assignments: {err}", file=sys.stderr)
        return 1
    per_student = made if roster else {None: made}
    for student, notebooks in per_student.items():
        for name, paths in notebooks.items():
            who = f" (student {student})" if student else ""
            print(f"{name}{who}\n  student:    {paths['student']}\n"
                  f"  autograder: {paths['autograder']}")
    return 0


def _grade(target, key, form, **kwargs):
    """Grade a notebook or a folder, print the report; status 1: a refused file or none graded."""
    target = Path(target)
    if target.is_dir():
        graded = grading.grade_folder(target, key, **kwargs)
        if not graded:
            print(f"grade: {target}: no notebook (.ipynb) in this folder", file=sys.stderr)
            return 1
    else:
        try:
            graded = [grading.grade(target, key, **kwargs)]
        except grading.Refused as err:
            print(f"grade: {err}", file=sys.stderr)
            return 1
    reports = [g for g in graded if isinstance(g, grading.GradeReport)]
    for g in graded:
        if isinstance(g, grading.Refused):
            print(f"grade: {g}", file=sys.stderr)
    if form == "csv":
        import csv
        writer = csv.DictWriter(sys.stdout, fieldnames=grading.TABLE_COLUMNS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(grading.table_rows(graded))
    elif form == "json":
        if target.is_dir():
            print(json.dumps([dict(r.as_dict(), file=r.path) for r in reports], indent=2))
        else:
            print(json.dumps(reports[0].as_dict(), indent=2))
    else:
        print("\n\n".join(r.text() for r in reports))
    return 0 if reports and len(reports) == len(graded) else 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
