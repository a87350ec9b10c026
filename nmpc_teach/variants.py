"""A variant of an exercise per student: its parameters drawn from a seed of the student's id.

An exercise cell that takes a variant gets its parameters from :func:`parameters`, giving the
notebook's own values as defaults::

    p = parameters("exercise_1", Hh=1)

Without a variant (the notebooks as stored, the site) that is exactly the defaults. In a
student's notebook written by ``python -m nmpc_teach assignments --roster roster.csv`` the
notebook's metadata holds ``{"nmpc_teach": {"variant": {"assignment", "student", "seed"}}}``
(the seed is :func:`seed_for` the student's id) and the drawn values replace the defaults,
so a classmate's numbers answer another question. The hidden test does not ask the kernel:
the grader writes the submission's seed into it and it calls :func:`drawn` itself.

The kernel finds its notebook's variant through the environment variable :data:`VARIANT_ENV`
(the grader sets it from the graded notebook's metadata), else through the notebook file of
its Jupyter session (JupyterLab and Notebook 7 name it to the kernel; VS Code too).

:data:`RULES` is every exercise's rule: ``(assignment, exercise) -> function(rng) -> dict``.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

__all__ = ["RULES", "VARIANT_ENV", "seed_for", "drawn", "current", "parameters"]

VARIANT_ENV = "NMPC_TEACH_VARIANT"
"""Environment variable holding a variant as JSON ``{"assignment", "seed"}`` (set by the grader)."""


def _past_horizon(rng):
    # 06 exercise 1: the past horizon moves the frequency at which the correction stops helping
    # (measured on the dashboard's fast window: near 0.97 at Hh = 1, 0.66 at 2, 0.52 at 3)
    return {"Hh": int(rng.choice([1, 2, 3]))}


def _mismatch_frequency(rng):
    # 00 exercise 1: the additive mismatch's frequency decides whether the correction reduces the
    # largest violation (measured: it does up to 0.8 rad/step, it does not from 1.2 on)
    return {"frequency": float(rng.choice([0.05, 0.2, 0.4, 1.5, 2.0, 2.5]))}


def _sampling_period(rng):
    # 01 exercise 1: the double integrator's sampling period sets A and B, so Omega's column
    return {"ts": float(rng.choice([0.1, 0.2, 0.25, 0.5, 1.0, 2.0]))}


def _rate_bound(rng):
    # 02 exercise 1: the rate bound |du| <= b decides the active rows of (11) at the optimum
    # (measured: b = 0.3, 0.5, 0.8 keep it and y(k+5) active, b = 1 adds u(k) <= 1, b = 2 drops it)
    return {"du_bound": float(rng.choice([0.3, 0.5, 0.8, 1.0, 2.0]))}


def _tank_voltages(rng):
    # 09 exercise 2: the steady state's pump voltages at P+ move the positive zero (measured:
    # 0.0128 1/s at (3.15, 3.15) V; every pair of these zeros more than 1e-4 apart, the tolerance)
    v = [(3.15, 3.15), (3.0, 3.0), (3.5, 3.5), (2.6, 2.6), (3.6, 3.2), (2.8, 2.8)]
    v1, v2 = v[int(rng.integers(len(v)))]
    return {"v1": v1, "v2": v2}


def _tank_levels(rng):
    # 09 exercise 3: the levels to hold at P- (the printed 14 cm in both): the voltages that hold
    # them differ by far more than the 1e-3 cm the check allows on the levels
    return {"h1": float(rng.choice([12.0, 13.0, 14.0, 15.0, 16.0])),
            "h2": float(rng.choice([12.0, 13.0, 14.0, 15.0, 16.0]))}


def _filter_constant(rng):
    # 10 exercise 1: the filter constant sets the band edge arccos(1 - alpha/2); at each of these
    # the measured one-step ratios 0.2 below and above it bracket 1 (0.82-0.87 and 1.05-1.22)
    return {"alpha": float(rng.choice([0.2, 0.3, 0.5, 0.7, 1.0, 1.2, 1.5]))}


def _noise_levels(rng):
    # 10 exercise 2: the random walk's and the residual noise's standard deviations set the
    # Kalman gain through their ratio (0.095 at 0.001 and 0.01; each pair's gain at least 0.009
    # from every other's, the check allows 1e-3)
    pairs = [(0.001, 0.01), (0.002, 0.01), (0.001, 0.02), (0.005, 0.01), (0.003, 0.01),
             (0.002, 0.05)]
    sigma_eta, sigma_e = pairs[int(rng.integers(len(pairs)))]
    return {"sigma_eta": sigma_eta, "sigma_e": sigma_e}


RULES = {
    ("00-start-here", "exercise_1"): _mismatch_frequency,
    ("01-predictor", "exercise_1"): _sampling_period,
    ("02-constrained-qp", "exercise_1"): _rate_bound,
    ("06-example2-model-correction", "exercise_1"): _past_horizon,
    ("09-several-inputs-and-outputs", "exercise_2"): _tank_voltages,
    ("09-several-inputs-and-outputs", "exercise_3"): _tank_levels,
    ("10-textbook-alternatives", "exercise_1"): _filter_constant,
    ("10-textbook-alternatives", "exercise_2"): _noise_levels,
}
"""``(assignment, exercise name) -> rule``: a rule draws the exercise's varying parameters
(a dict) from a :class:`numpy.random.Generator`."""


def seed_for(student, assignment):
    """The variant seed of a student on an assignment (a stable 32-bit integer of both).

    Parameters
    ----------
    student : str
        The student's id (the roster's ``id`` column).
    assignment : str
        The assignment's name (the notebook's stem, ``"06-example2-model-correction"``).

    Returns
    -------
    int
    """
    if not isinstance(student, str) or not student.strip():
        raise ValueError(f"a student id must be a non-empty string, got {student!r}")
    digest = hashlib.sha256(f"{assignment}\0{student.strip()}".encode()).digest()
    return int.from_bytes(digest[:4], "big")


def drawn(assignment, exercise, seed):
    """The parameters a seed draws for an exercise (empty: no variant, or no rule for it).

    Parameters
    ----------
    assignment : str
        The assignment's name (a notebook's stem).
    exercise : str
        The exercise's name (``"exercise_1"``).
    seed : int or None
        The variant seed; None: no variant.

    Returns
    -------
    dict
    """
    rule = RULES.get((assignment, exercise))
    if seed is None or rule is None:
        return {}
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"a variant seed must be a non-negative integer, got {seed!r}")
    # one stream per exercise: adding a rule to another exercise changes no drawn value here
    stream = int.from_bytes(hashlib.sha256(exercise.encode()).digest()[:4], "big")
    return rule(np.random.default_rng([int(seed), stream]))


def _session_notebook():
    """The notebook file of this kernel's Jupyter session, if the front end names it."""
    try:
        from IPython import get_ipython
        shell = get_ipython()
    except ImportError:                               # pragma: no cover - IPython is a dependency
        shell = None
    names = [os.environ.get("JPY_SESSION_NAME")]
    if shell is not None:
        names += [shell.user_ns.get("__session__"), shell.user_ns.get("__vsc_ipynb_file__")]
    for name in filter(None, names):
        for path in (Path(name), Path.cwd() / Path(name).name):
            if path.suffix == ".ipynb" and path.is_file():
                return path
    return None


def current():
    """This kernel's variant ``{"assignment", "seed"}``, or None (the notebook's own values).

    Returns
    -------
    dict or None
    """
    text = os.environ.get(VARIANT_ENV)
    if text:
        variant = json.loads(text)
        return variant if variant.get("seed") is not None else None
    path = _session_notebook()
    if path is None:
        return None
    try:
        meta = json.loads(path.read_text(encoding="utf-8")).get("metadata", {})
    except (OSError, ValueError):
        return None
    variant = meta.get("nmpc_teach", {}).get("variant")
    return variant if isinstance(variant, dict) and variant.get("seed") is not None else None


def parameters(exercise, **defaults):
    """An exercise's parameters: the notebook's own values, or this student's variant of them.

    Parameters
    ----------
    exercise : str
        The exercise's name (``"exercise_1"``).
    **defaults
        The notebook's own values (what every parameter is without a variant).

    Returns
    -------
    dict
        ``defaults`` with the drawn values in place; a variant also prints them in one line.
    """
    variant = current()
    if variant is None:
        return dict(defaults)
    values = drawn(variant["assignment"], exercise, variant["seed"])
    unknown = set(values) - set(defaults)
    if unknown:
        raise ValueError(f"{exercise}: the variant draws {sorted(unknown)}, which the cell does "
                         "not name")
    if values:
        shown = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                          for k, v in values.items())
        print(f"your variant of {exercise.replace('_', ' ')}: {shown}")
    return {**defaults, **values}
