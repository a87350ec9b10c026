"""nmpc_teach: the paper *Output-Feedback Model Predictive Control with Constraints –
Improve Robustness Using Past Information*, rebuilt as small, tested blocks.

The closed loop, as data flows through it (see ``simulate``)::

    plant ─y(k)─▶ observer ─x̂(k)─▶ correction ─model─▶ predictor ─Ψ,Ω─▶ QP ─ΔU─▶ u(k) ─▶ plant
    (Sec. V)      (Sec. III)        (Sec. IV)           (eq. 1-6)        (eq. 7-11)

Public API
----------
Models: ``Model``, ``LinearModel``, ``StrictFeedbackModel``.
Predictor: ``predict``, ``Prediction``, ``input_map`` (eq. 3-4), ``prediction_error``, ``nonaffinity``.
QP: ``MPCSettings``, ``NMPC``, ``StepResult``; the explicit matrices in ``nmpc_teach.qp``.
Closed loop: ``simulate``, ``SimulationResult``, ``fast_mode``.
Section III: ``NewtonObserver``. Section IV: ``PastInformationCorrection``.
Examples of Section V: ``nmpc_teach.examples``; small teaching systems: ``nmpc_teach.systems``. Linear MPC with python-control:
``nmpc_teach.linear_mpc``.
"""

from .models import LinearModel, Model, StrictFeedbackModel
from .predictor import Prediction, input_map, nonaffinity, predict, prediction_error
from .settings import MPCSettings
from .controller import NMPC, StepResult
from .simulation import SimulationResult, fast_mode, simulate
from .observer import NewtonObserver
from .correction import PastInformationCorrection
from . import qp, examples, linear_mpc, dashboards, systems

__version__ = "0.1.0"

__all__ = [
    "Model", "LinearModel", "StrictFeedbackModel",
    "Prediction", "predict", "input_map", "prediction_error", "nonaffinity",
    "MPCSettings", "NMPC", "StepResult",
    "simulate", "SimulationResult", "fast_mode",
    "NewtonObserver", "PastInformationCorrection",
    "qp", "examples", "linear_mpc", "dashboards", "systems",
]
