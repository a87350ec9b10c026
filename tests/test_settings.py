"""MPCSettings: validation, weights, replace."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.settings import weight_matrix


@pytest.mark.parametrize("kwargs, match", [
    (dict(Hp=0, Hu=1), "Hp must be at least 1"),
    (dict(Hp=3, Hu=0), "Hu must be at least 1"),
    (dict(Hp=2, Hu=3), "Hu must not exceed Hp"),
    (dict(Hp=3, Hu=2, Q=-1.0), "Q must be positive semi-definite"),
    (dict(Hp=2, Hu=1, Q=[[1.0, 0.5], [0.0, 1.0]]), "Q must be symmetric"),
    (dict(Hp=3, Hu=2, R=[[1.0, 2.0, 3.0]]), "R must be a number, a vector or a square matrix"),
    (dict(Hp=3, Hu=2, R=[[1.0, 0.0], [0.0, -2.0]]), "R must be positive semi-definite"),
    (dict(Hp=3, Hu=2, Q=np.nan), "Q must be finite"),
    (dict(Hp=3, Hu=2, u_min=1.0, u_max=0.5), "u_min=1.0 is above u_max=0.5"),
    (dict(Hp=3, Hu=2, y_min=0.6, y_max=0.5), "y_min=0.6 is above y_max=0.5"),
    (dict(Hp=3, Hu=2, du_min=0.1), "du_min=0.1 must be"),
    (dict(Hp=3, Hu=2, du_max=-0.1), "du_max=-0.1 must be"),
    (dict(Hp=3, Hu=2, u_min=float("nan")), "u_min must be a number"),
    (dict(Hp=3, Hu=2, apply_moves=3), "apply_moves must be an integer in 1..Hu=2"),
    (dict(Hp=3, Hu=2, method="magic"), "method must be one of"),
    (dict(Hp=3, Hu=2, solver="nope"), "solver must be one of"),
    (dict(Hp=3, Hu=2, on_infeasible="pray"), "on_infeasible must be one of"),
    (dict(Hp=3, Hu=2, soft_penalty=0.0), "soft_penalty must be a positive"),
])
def test_bad_settings_raise_value_error_naming_the_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        nt.MPCSettings(**kwargs)


def test_infinite_bound_means_no_bound():
    s = nt.MPCSettings(Hp=3, Hu=2, u_min=-np.inf, u_max=np.inf)
    assert s.u_min is None and s.u_max is None


def test_weight_matrix_forms_agree():
    np.testing.assert_allclose(weight_matrix(2.0, 3, "Q"), 2.0 * np.eye(3))
    np.testing.assert_allclose(weight_matrix([1.0, 2.0, 3.0], 3, "Q"), np.diag([1.0, 2.0, 3.0]))
    W = np.array([[2.0, 1.0], [1.0, 2.0]])
    np.testing.assert_allclose(weight_matrix(W, 2, "R"), W)


def test_replace_revalidates():
    s = nt.MPCSettings(Hp=3, Hu=2, u_min=-1.0, u_max=1.0)
    assert s.replace(Hp=5).Hp == 5 and s.Hp == 3
    with pytest.raises(ValueError, match="u_min"):
        s.replace(u_min=2.0)


def test_a_weight_of_another_length_than_its_horizon_is_one_weight_per_channel():
    s = nt.MPCSettings(Hp=3, Hu=2, R=[1.0, 2.0, 3.0])
    assert s.nu == 3 and s.Rm.shape == (6, 6)
    siso = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    with pytest.raises(ValueError, match=r"R has 3 entries \(one weight per input for 3 inputs\), but the "
                                         r"model's B has shape \(2,\): one input.*2 entries \(the diagonal"):
        nt.NMPC(siso, s)


def test_replace_keeps_an_open_count_open():
    s = nt.MPCSettings(Hp=3, Hu=2, R=[1.0, 2.0])        # the diagonal over Hu = 2, or 2 inputs
    assert s.nu == 1 and s.channels_from("nu") is None
    t = s.replace(Hu=3, R=[1.0, 2.0])                   # now only 2 inputs fit
    assert t.nu == 2 and t.channels_from("nu").startswith("R has 2 entries")
