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


def test_one_transmission_zeros_for_a_model_and_for_matrices_square_mimo_included():
    """A LinearModel and its (A, B, C) give the same zeros; a square 2x2 system's zeros make
    its Rosenbrock matrix singular; a non-square one is refused by name."""
    model = random_linear(3)
    np.testing.assert_array_equal(transmission_zeros(model), transmission_zeros(model.A, model.B, model.C))
    rng = np.random.default_rng(0)
    A, B, C = 0.5 * rng.normal(size=(4, 4)), rng.normal(size=(4, 2)), rng.normal(size=(2, 4))
    z = transmission_zeros(A, B, C)
    assert z.size == 2
    for s in z:
        rosenbrock = np.block([[s * np.eye(4) - A, -B], [C, np.zeros((2, 2))]])
        assert abs(np.linalg.det(rosenbrock)) < 1e-8 * max(1.0, abs(s)) ** 4
    with pytest.raises(ValueError, match="as many outputs as inputs"):
        transmission_zeros(A, B, C[:1])
    with pytest.raises(ValueError, match="both B and C"):
        transmission_zeros(A, B)
