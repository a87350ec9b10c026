"""Runs shared up to a step (nmpc_teach.studies.shared_start): equal to separate runs, bit for bit."""

import numpy as np
import pytest

from nmpc_teach import NMPC, PastInformationCorrection, simulate
from nmpc_teach.examples import ge_li_lee_model, ge_li_lee_plant, ge_li_lee_reference, ge_li_lee_settings
from nmpc_teach.studies.shared_start import runs_by_correction

STEPS, START = 160, 60


def _corrections(model):
    return [PastInformationCorrection(model, Hh=2, start=STEPS + 1),
            PastInformationCorrection(model, Hh=2, start=START),
            PastInformationCorrection(model, Hh=2, start=START, bias_only=True),
            PastInformationCorrection(model, Hh=2, start=START + 30)]


def _separate(plant, model, reference, make):
    out = []
    for corr in make(model):
        out.append((simulate(plant, NMPC(model, ge_li_lee_settings("output")), reference, STEPS,
                             (0.1, 0.1), correction=corr), corr))
    return out


@pytest.mark.parametrize("kind", ["printed", "stateful"])
def test_shared_runs_equal_separate_runs(kind):
    """Four corrections (recording only, from START, bias only, from a later step): the shared
    runs and four separate simulate calls agree in every signal and every residual. A plant
    that keeps a state between calls is not shared (each run is simulated whole)."""
    model = ge_li_lee_model()
    reference = ge_li_lee_reference(np.arange(STEPS + 4))
    printed = ge_li_lee_plant()
    calls = []

    def stateful(x, u, k):          # counts its calls: a plant with a state of its own
        calls.append(k)
        return printed(x, u, k)

    plant = printed if kind == "printed" else stateful
    shared = runs_by_correction(plant, NMPC(model, ge_li_lee_settings("output")), reference, STEPS,
                                START, (0.1, 0.1), _corrections(model))
    n_shared = len(calls)
    separate = _separate(plant, model, reference, _corrections)
    assert n_shared == (0 if kind == "printed" else 4 * STEPS)
    for (a, ca), (b, cb) in zip(shared, separate):
        for name in ("t", "x", "x_hat", "y", "u", "du", "r", "slack", "ok"):
            assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
        assert list(a.status) == list(b.status)
        assert [m is None for m in a.models] == [m is None for m in b.models]
        assert ca.residuals.tobytes() == cb.residuals.tobytes()
        assert ca.delta_f.tobytes() == cb.delta_f.tobytes()
        assert ca.steps.tolist() == list(range(STEPS)) and repr(ca) == repr(cb)
    assert shared[0][0].models[STEPS - 1] is None and shared[1][0].models[START] is not None
    assert shared[3][0].models[START + 29] is None and shared[3][0].models[START + 30] is not None
