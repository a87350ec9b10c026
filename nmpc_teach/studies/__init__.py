"""The experiments the notebooks and the figures command run, one module per subject.

Each study calls the paper's blocks (:mod:`nmpc_teach`) on the examples
(:mod:`nmpc_teach.examples`) and returns its results as dataclasses, ``pandas`` tables
(:mod:`.tables`) and figures (:mod:`.plots`, the package's one renderer). Studies
import blocks and examples, never dashboards.

* :mod:`.predictor`: notebook 01, where the prediction (5) is exact (eq. 1 terms, accuracy tables);
* :mod:`.qp_plane`: notebook 02, the QP (7)-(11) in the ΔU plane, infeasibility, soft outputs;
* :mod:`.observer`: notebook 03, the Newton observer (12)-(13) on a small system and the robot;
* :mod:`.correction`: notebook 04, Section IV's correction recovering known Δf, Δg;
* :mod:`.example1`: notebook 05, Example 1 (Fig. 2-3), why the printed settings do not track;
* :mod:`.example2`: notebook 06, Example 2 (Fig. 4-5), the paper's claims checked;
* :mod:`.linear_comparison`: notebook 07, python-control's linear MPC against the NMPC;
* :mod:`.full_comparison`: notebook 08, the exact NMPC, the iterated QP and do-mpc against the
  one QP;
* :mod:`.mimo`: notebook 09, several inputs and outputs (python-control's aircraft, the
  quadruple tank);
* :mod:`.alternatives`: notebook 10, Section III against EKF and MHE, and the notebook's verdicts;
* :mod:`.offset_free`: notebook 10, Section IV against the offset-free disturbance model.
"""

import importlib
import os

_STUDIES = ("predictor", "qp_plane", "observer", "correction", "example1", "example2",
            "linear_comparison", "full_comparison", "mimo", "alternatives", "offset_free")

__all__ = ["fast_mode", "site_build", *_STUDIES]


def fast_mode():
    """True when ``NMPC_TEACH_FAST`` is set to a true value (CI's short runs).

    The test suite sets it (see the root ``conftest.py``); set ``NMPC_TEACH_FAST=0`` for
    the full-length runs.
    """
    return _true("NMPC_TEACH_FAST")


def site_build():
    """True when ``NMPC_TEACH_SITE`` is set to a true value: the documentation site's build.

    ``docs/conf.py`` sets it for the notebooks it executes, which then also run the sweeps
    and the full-size ensembles that a notebook's Run All leaves for when asked (notebook
    06's ``SWEEPS``, 08's and 10's ``ENSEMBLE_N``); the build is where the long computations
    belong. Set it yourself to run a notebook as the site does. Fast mode
    (:func:`fast_mode`) keeps its short runs either way.
    """
    return _true("NMPC_TEACH_SITE")


def _true(name):
    """True when the environment variable ``name`` is set to anything but 0, false, no."""
    return os.environ.get(name, "0").strip().lower() not in ("", "0", "false", "no")


def __getattr__(name):
    """Each study imported on first use (PEP 562)."""
    if name in _STUDIES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'nmpc_teach.studies' has no attribute {name!r}")


def __dir__():
    """The switches and the studies (each imported on first use), not the module's imports."""
    return sorted(__all__)
