"""Runs that are one run up to a step, simulated once up to it.

Runs of one closed loop that differ only in Section IV's correction (with and without it, bias
only or not) are the same run up to the step from which the first of them corrects: before it
every correction only records the residuals and returns None. :func:`runs_by_correction`
simulates those steps once and continues each run from there with its own copy of the
controller and its own correction holding the recorded past; the joined runs are equal to
separate runs in every bit (the printed plant's closed loop is chaotic, so nothing less would
keep its numbers; ``tests/test_studies_example2.py`` checks it).
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from ..examples.ge_li_lee import GeLiLeePlant
from ..models import Model
from ..simulation import simulate

__all__ = ["runs_by_correction"]


def runs_by_correction(plant, controller, reference, steps, start, x0, corrections,
                        progress=False):
    """The closed loop with each of ``corrections``, the steps before ``start`` simulated once.

    Runs whose corrections have the same ``H_h`` and act from step ``start`` or later (or
    never: they record only) are one run up to step ``start``. With a stateless plant (the
    printed one, a :class:`~nmpc_teach.Model`) those steps are simulated once and each run
    continues from step ``start`` with its own copy of ``controller`` and its own correction,
    which takes over the recorded past; otherwise every run is simulated separately. Either
    way the runs are those of separate :func:`~nmpc_teach.simulate` calls, bit for bit.

    Parameters
    ----------
    plant : callable
        The actual plant ``plant(x, u, k)``.
    controller : Controller
        The controller (copied for each run when there are several).
    reference : ndarray
        The reference ``r(0) … r(steps + Hp)`` (an array: the continued runs read it from
        step ``start`` on).
    steps, start : int
        Run length, and the step up to which the runs are shared.
    x0 : array_like
        Initial state.
    corrections : list of PastInformationCorrection
        Fresh corrections (no call made yet), one per run.
    progress : bool
        Progress bars of :func:`~nmpc_teach.simulate`.

    Returns
    -------
    list of (SimulationResult, PastInformationCorrection)
        One run per correction, in their order.
    """
    shared = (len(corrections) > 1 and 0 < start < steps
              and isinstance(plant, (GeLiLeePlant, Model))
              and len({(c.Hh, id(c.model)) for c in corrections}) == 1
              and min(c.start for c in corrections) >= start)
    if not shared:
        out = []
        for corr in corrections:
            ctrl = controller if len(corrections) == 1 else copy.deepcopy(controller)
            out.append((simulate(plant, ctrl, reference, steps, x0, correction=corr,
                                 progress=progress), corr))
        return out
    recorder = copy.copy(corrections[0])      # its settings; it never acts within the head
    recorder.reset()
    head = simulate(plant, controller, reference[:start + controller.Hp + 1], start, x0,
                    correction=recorder, progress=progress)
    out = []
    for corr in corrections:
        corr._continue_from(recorder)
        ctrl = copy.deepcopy(controller)
        out.append((_continued(head, plant, ctrl, reference, steps, corr, progress), corr))
    return out


class _FromStep:
    """A stateless plant or a correction seen from step ``k0`` on: step ``k`` of the
    continued run is step ``k0 + k`` of the whole run."""

    def __init__(self, block, k0):
        self.block, self.k0 = block, k0
        self.model = getattr(block, "model", None)

    def __call__(self, x, u, k):
        return self.block(x, u, k + self.k0)

    def update(self, x, u_prev, k):
        return self.block.update(x, u_prev, k + self.k0)


def _continued(head, plant, controller, reference, steps, correction, progress=False):
    """The run of ``steps`` steps whose first ``n = len(head.y)`` steps are ``head``: from
    ``x(n)`` and ``u(n−1)`` on, with the controller and the correction as they were at step
    ``n``, then both joined into one :class:`~nmpc_teach.SimulationResult`."""
    n = head.y.size
    if not isinstance(plant, Model):        # a Model is time-invariant: k does not matter
        plant = _FromStep(plant, n)
    tail = simulate(plant, controller, reference[n:], steps - n, head.x[-1], u0=float(head.u[-1]),
                    correction=_FromStep(correction, n), progress=progress)
    joined = {}
    for f in dataclasses.fields(head):
        a, b = getattr(head, f.name), getattr(tail, f.name)
        if f.name == "t":                   # k · ts with simulate's default ts = 1
            joined["t"] = np.arange(steps) * 1.0
        elif f.name == "x":
            joined["x"] = np.concatenate((a[:-1], b))
        elif isinstance(a, list):
            joined[f.name] = a + b
        else:
            joined[f.name] = np.concatenate((a, b))
    return dataclasses.replace(head, **joined)


