"""nmpc_teach: the paper *Output-Feedback Model Predictive Control with Constraints –
Improve Robustness Using Past Information*, rebuilt as small, tested blocks.

The closed loop, as data flows through it (see ``simulate``)::

    plant ─y(k)─▶ observer ─x̂(k)─▶ correction ─model─▶ predictor ─Ψ,Ω─▶ QP ─ΔU─▶ u(k) ─▶ plant
    (Sec. V)      (Sec. III)        (Sec. IV)           (eq. 1-6)        (eq. 7-11)

The blocks (exported here)
--------------------------
Models: ``Model``, ``LinearModel``, ``StrictFeedbackModel``.
Predictor: ``predict``, ``Prediction``, ``input_map`` (eq. 3-4), ``prediction_error``,
``nonaffinity``.
The QP: ``MPCSettings`` (horizons, weights, bounds) and ``nmpc_teach.qp``, the one formulation
of cost (7) and constraints (8)-(11) that every solver path takes its data from.
Controllers: ``NMPC``, ``FullNMPC``, ``LinearMPC``, ``DoMPC`` (the last three imported on
first use: CasADi, python-control, do-mpc), ``Solution``, ``StepResult``,
``RecedingHorizonController``, ``Controller`` (the protocol ``simulate`` asks for); their
modules are the shelf ``nmpc_teach.controllers``.
Closed loop: ``simulate``, ``SimulationResult`` (its ``plot()`` draws any run),
``SimulationStopped`` (a run that blew up, with its steps so far as ``.result``) and
``DivergenceGuard`` (a plant wrapper that holds the state instead).
Section III: ``NewtonObserver``. Section IV: ``PastInformationCorrection``.
Their textbook alternatives: ``ExtendedKalmanFilter``, ``DoMPCEKF``, ``DoMPCMHE`` (observers),
``DisturbanceEstimator`` (the offset-free disturbance model, a correction).

The export rule: every controller, estimator and result type is a name of ``nmpc_teach``
itself (those that need CasADi, python-control or do-mpc imported on first use), and of its
home module too.

The layers above them (imported on first use)
---------------------------------------------
``nmpc_teach.analysis`` (linear analysis of any model), ``nmpc_teach.examples`` (what the
paper prints), ``nmpc_teach.studies`` (the experiments; ``fast_mode()``, the switch for CI's
short runs, is ``nmpc_teach.studies.fast_mode``, also reachable as ``nmpc_teach.fast_mode``;
``site_build()``, the site's build that runs the long sweeps too, likewise),
``nmpc_teach.dashboards`` (the notebooks' sliders). Imports point one way:
blocks ← examples ← studies ← dashboards ← notebooks and the command line.
"""

import importlib

from .models import LinearModel, Model, StrictFeedbackModel
from .predictor import Prediction, input_map, nonaffinity, predict, prediction_error
from .settings import MPCSettings
from .controllers import NMPC, Controller, RecedingHorizonController, Solution, StepResult
from .simulation import DivergenceGuard, SimulationResult, SimulationStopped, simulate
from .observer import NewtonObserver
from .correction import PastInformationCorrection
from .disturbance import DisturbanceEstimator
from .estimators import DoMPCEKF, DoMPCMHE, ExtendedKalmanFilter
from . import controllers, qp

__version__ = "0.1.0"

_SUBPACKAGES = ("analysis", "examples", "studies", "dashboards")
_LAZY_CONTROLLERS = ("FullNMPC", "LinearMPC", "DoMPC")

__all__ = [
    "Model", "LinearModel", "StrictFeedbackModel",
    "Prediction", "predict", "input_map", "prediction_error", "nonaffinity",
    "MPCSettings", "NMPC", *_LAZY_CONTROLLERS, "Solution", "StepResult",
    "RecedingHorizonController",
    "Controller", "simulate", "SimulationResult", "SimulationStopped", "DivergenceGuard",
    "fast_mode", "site_build",
    "NewtonObserver", "PastInformationCorrection",
    "DisturbanceEstimator", "ExtendedKalmanFilter", "DoMPCEKF", "DoMPCMHE",
    "qp", "controllers", *_SUBPACKAGES,
]


def __getattr__(name):
    """``nmpc_teach.examples``, ``.studies`` ... imported on first use (PEP 562), so that
    ``import nmpc_teach`` loads the blocks only."""
    if name in _SUBPACKAGES:
        return importlib.import_module(f".{name}", __name__)
    if name in ("fast_mode", "site_build"):     # the studies' switches, for the notebooks' cells
        return getattr(importlib.import_module(".studies", __name__), name)
    if name in _LAZY_CONTROLLERS:       # CasADi, python-control, do-mpc: loaded when asked for
        return getattr(controllers, name)
    raise AttributeError(f"module 'nmpc_teach' has no attribute {name!r}")


def __dir__():
    """What a user reaches here (Tab in a notebook): the public names, not the modules the
    package is built of (``nmpc_teach.models`` and the like stay importable)."""
    return sorted([*__all__, "__version__"])
