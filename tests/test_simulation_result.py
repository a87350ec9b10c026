"""The record of a run and its metrics, on hand-made signals (no simulation)."""

import numpy as np
import pytest

from nmpc_teach.simulation_result import SimulationResult


def _result(y, u, r):
    y, u, r = (np.asarray(v, dtype=float) for v in (y, u, r))
    n = y.shape[0]
    du = np.diff(np.concatenate([np.zeros((1,) + u.shape[1:]), u]), axis=0)
    return SimulationResult(np.arange(n), np.zeros((n + 1, 2)), np.zeros((n, 2)), y, u, du, r,
                            np.array(["optimal"] * (n - 1) + ["infeasible"], dtype=object),
                            np.array([True] * (n - 1) + [False]), np.zeros(n))


def test_one_channel_metrics_are_floats_over_the_window():
    res = _result([0.0, 1.0, 3.0, 2.0], [0.5, -0.5, 1.5, 1.0], [1.0, 1.0, 1.0, 1.0])
    assert res.rms_error() == pytest.approx(np.sqrt((1 + 0 + 4 + 1) / 4))
    assert res.rms_error(1, 3) == pytest.approx(np.sqrt(2.0)) and isinstance(res.rms_error(), float)
    assert res.max_error(0, 2) == 1.0
    assert res.violation(None, 2.5) == 0.5 and res.violation(0.5, None) == 0.5
    assert res.violation(-1.0, 1.0, "u") == 0.5 and res.violation(-1.5, 1.5, "du") == 0.5
    met = res.metrics(start=1, y_min=0.0, y_max=2.0)
    assert met == {"rms_error": pytest.approx(np.sqrt(5 / 3)), "max_error": 2.0, "y_violation": 1.0,
                   "u_min": -0.5, "u_max": 1.5, "du_max_abs": 2.0, "steps_not_ok": 1}


def test_several_channels_give_one_number_per_channel():
    y = np.array([[0.0, 1.0], [2.0, 1.0], [1.0, -1.0]])
    res = _result(y, np.ones((3, 2)), np.zeros((3, 2)))
    np.testing.assert_allclose(res.rms_error(), [np.sqrt(5 / 3), 1.0])
    np.testing.assert_allclose(res.max_error(), [2.0, 1.0])
    np.testing.assert_allclose(res.violation([-0.5, 0.0], [1.5, 0.5]), [0.5, 1.0])
    with pytest.raises(ValueError, match="one per channel"):
        res.violation([0.0, 1.0, 2.0], None, "u")
    with pytest.raises(ValueError, match="stop <= 3"):         # steps, not steps × channels
        res.rms_error(0, 5)


@pytest.mark.parametrize("window", [(2, 1), (0, 5), (-1, 2)])
def test_a_bad_window_is_named(window):
    res = _result([0.0, 1.0, 3.0, 2.0], [0.5, -0.5, 1.5, 1.0], np.ones(4))
    with pytest.raises(ValueError, match="window"):
        res.rms_error(*window)
