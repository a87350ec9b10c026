"""Run many independent closed-loop runs: serially, on every core (joblib), or on a Dask cluster.

The fine scans of :mod:`nmpc_teach.studies.claims_scan` and the ensembles of
:mod:`nmpc_teach.studies.ensemble` are lists of independent tasks (one plant, one window,
one case). :func:`run_tasks` calls one function on each and returns the results in the
order of the tasks, whatever the engine:

* ``n_jobs=1``: a plain loop in this process;
* ``n_jobs=-1`` (the default) or ``n_jobs=k``: joblib's process pool on all (or ``k``) cores;
* ``client=`` a :class:`dask.distributed.Client`: joblib's Dask backend sends the tasks to
  that cluster's workers (a class that outgrows one machine points it at its cluster).

Every task is deterministic (its random numbers, if any, are drawn by the caller from a
seed before the tasks are made), so the three engines return the same numbers.
"""

from __future__ import annotations

import contextlib

import joblib
from ..simulation import progress_bar as tqdm  # tqdm.auto's bar; none under the docs build

from .._checks import as_int

__all__ = ["run_tasks", "check_engine"]


def check_engine(n_jobs=-1, client=None):
    """``n_jobs`` and ``client`` checked (a ValueError naming the bad value).

    Parameters
    ----------
    n_jobs : int
        1: serial; -1: all cores; ``k > 1``: ``k`` processes; ``-k``: all cores but ``k − 1``
        (joblib's convention).
    client : dask.distributed.Client, optional
        Run on this Dask cluster instead (through joblib's Dask backend).

    Returns
    -------
    int
        ``n_jobs``.
    """
    if isinstance(n_jobs, bool):
        raise ValueError("n_jobs must be a non-zero integer (1: serial, -1: all cores), "
                         f"got {n_jobs!r}")
    n_jobs = as_int(n_jobs, "n_jobs")
    if n_jobs == 0:
        raise ValueError("n_jobs must be a non-zero integer (1: serial, -1: all cores), got 0")
    if client is not None and not callable(getattr(client, "submit", None)):
        raise ValueError(f"client must be a dask.distributed.Client, got {type(client).__name__}")
    return n_jobs


def run_tasks(func, tasks, n_jobs=-1, client=None, progress=False, desc="runs"):
    """``[func(*task) for task in tasks]``, on the engine chosen, in the order of ``tasks``.

    Parameters
    ----------
    func : callable
        A module-level function (it is pickled to the workers).
    tasks : sequence of tuple
        The arguments of each call.
    n_jobs : int
        1: in this process; -1: joblib on all cores (default); ``k``: ``k`` processes.
    client : dask.distributed.Client, optional
        Run on this Dask cluster through joblib's Dask backend (``n_jobs`` is then the
        number of concurrent tasks, -1: as many as the cluster has worker threads).
    progress : bool
        A progress bar over the tasks (as they finish).
    desc : str
        The bar's label.

    Returns
    -------
    list
        One result per task, in the order of ``tasks``.
    """
    n_jobs = check_engine(n_jobs, client)
    tasks = [tuple(t) for t in tasks]
    bar = tqdm(total=len(tasks), desc=desc, disable=not progress, leave=False)
    try:
        if n_jobs == 1 and client is None:
            out = []
            for t in tasks:
                out.append(func(*t))
                bar.update()
            return out
        calls = (joblib.delayed(func)(*t) for t in tasks)
        engine = (contextlib.nullcontext() if client is None
                  else joblib.parallel_config(backend="dask", client=client))
        out = []
        with engine:
            for r in joblib.Parallel(n_jobs=n_jobs, return_as="generator")(calls):
                out.append(r)
                bar.update()
        return out
    finally:
        bar.close()
