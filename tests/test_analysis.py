"""Linear analysis of any LinearModel under the unconstrained MPC (7): zeros, gain, loop."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.analysis import (closed_loop_matrix, closed_loop_radius, spectral_radius,
                                 transmission_zeros, unconstrained_gain)
from systems_for_tests import random_linear

DOUBLE_INTEGRATOR = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0])


def test_zero_of_the_sampled_double_integrator_is_minus_one():
    z = transmission_zeros(DOUBLE_INTEGRATOR)
    assert z.size == 1
    np.testing.assert_allclose(z, [-1.0], atol=1e-12)


def test_zeros_are_where_the_transfer_function_vanishes():
    model = random_linear(3)
    A, B, C = model.A, model.B, model.C
    for z in transmission_zeros(model):
        assert abs(C @ np.linalg.solve(z * np.eye(3) - A, B)) < 1e-8


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_unconstrained_gain_is_the_controllers_first_move(seed):
    """With no bound, the QP (7) solved by the controller gives the closed-form law."""
    model = random_linear(seed)
    Hp, Hu, Q, R = 5, 2, 10.0, 0.5
    kr, kx, ku = unconstrained_gain(model, Hp, Hu, Q, R)
    rng = np.random.default_rng(seed)
    x, u_prev, ref = rng.normal(size=3), 0.3, rng.normal(size=Hp)
    step = nt.NMPC(model, nt.MPCSettings(Hp=Hp, Hu=Hu, Q=Q, R=R)).step(x, u_prev, ref)
    np.testing.assert_allclose(step.du, kr @ ref - kx @ x - ku * u_prev, rtol=1e-6, atol=1e-9)


def test_closed_loop_matrix_propagates_the_regulated_loop():
    model = random_linear(4)
    Hp, Hu, Q, R = 4, 2, 1.0, 0.1
    Acl = closed_loop_matrix(model, Hp, Hu, Q, R)
    mpc = nt.NMPC(model, nt.MPCSettings(Hp=Hp, Hu=Hu, Q=Q, R=R))
    x, u_prev = np.array([0.4, -0.2, 0.1]), 0.2
    step = mpc.step(x, u_prev, np.zeros(Hp))
    np.testing.assert_allclose(Acl @ np.r_[x, u_prev], np.r_[model.step(x, step.u), step.u],
                               rtol=1e-6, atol=1e-9)
    assert closed_loop_radius(model, Hp, Hu, Q, R) == spectral_radius(Acl)


def test_spectral_radius():
    assert spectral_radius([[0.5, 1.0], [0.0, -0.9]]) == pytest.approx(0.9)
    assert spectral_radius([[0.0, -2.0], [2.0, 0.0]]) == pytest.approx(2.0)      # complex pair
    with pytest.raises(ValueError, match="square"):
        spectral_radius(np.ones((2, 3)))


def test_bad_horizons_are_named():
    with pytest.raises(ValueError, match="Hp must be at least 1"):
        unconstrained_gain(DOUBLE_INTEGRATOR, 0, 1, 1.0, 1.0)
