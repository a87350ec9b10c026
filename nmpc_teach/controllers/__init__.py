"""The shelf of controllers: the paper's NMPC and everything it is compared against.

Every controller here is a :class:`~nmpc_teach.controllers.base.RecedingHorizonController`:
it writes only how it optimises one step; the base applies the move, keeps the plan and
holds the input when the problem is not solved. Each takes its problem from the one
formulation of Section II in :mod:`nmpc_teach.qp` (cost (7), ranges (8)–(10), soft outputs).

========================  ==============================================  ======================
controller                what it solves                                  module
========================  ==============================================  ======================
:class:`NMPC`             the paper's QP on the frozen-coefficient        :mod:`.nmpc`
                          prediction (DAQP or cvxpy); ``iterations=n``
                          the Gauss–Newton SQP towards the exact move
:class:`FullNMPC`         the exact NMPC (CasADi + IPOPT)                 :mod:`.full_nmpc`
:class:`LinearMPC`        python-control's MPC on a linearisation         :mod:`.linear_mpc`
:class:`DoMPC`            do-mpc's ``MPC`` set up as its docs do          :mod:`.do_mpc`
========================  ==============================================  ======================

:func:`naive_output_constraint_solve` (:mod:`.naive_output`) shows python-control's rough
edge with output constraints at ``k = 0``. The base, :class:`NMPC` and the DAQP path load
with :mod:`nmpc_teach`; the others (CasADi, python-control, do-mpc) on first use.
"""

import importlib

# CorrectionParameters and check_controller are read from here too (nmpc_teach, simulation)
from .base import (Controller, CorrectionParameters, RecedingHorizonController,  # noqa: F401
                   Solution, StepResult, check_controller)
from .nmpc import NMPC

_LAZY = {"FullNMPC": "full_nmpc", "LinearMPC": "linear_mpc", "DoMPC": "do_mpc",
         "naive_output_constraint_solve": "naive_output",
         "full_nmpc": "full_nmpc", "linear_mpc": "linear_mpc", "do_mpc": "do_mpc",
         "naive_output": "naive_output", "fastqp": "fastqp"}

__all__ = ["Controller", "RecedingHorizonController", "Solution", "StepResult", "NMPC", "FullNMPC",
           "LinearMPC", "DoMPC", "naive_output_constraint_solve"]


def __getattr__(name):
    """The controllers that need CasADi, python-control or do-mpc, imported on first use."""
    if name in _LAZY:
        module = importlib.import_module(f".{_LAZY[name]}", __name__)
        return module if name == _LAZY[name] else getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    """The controllers and their protocol, the lazy ones included (not the module's imports)."""
    return sorted([*__all__, *(m for m in set(_LAZY.values()))])
