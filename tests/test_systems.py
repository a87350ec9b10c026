"""Tests of nmpc_teach.systems: the teaching systems of notebook 01 and eq. (1)."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach import systems
from nmpc_teach.models import Model
from nmpc_teach.predictor import simulate_inputs

METHODS = ["paper", "linearized"]


def test_double_integrator_matrices():
    m = systems.double_integrator(0.5)
    np.testing.assert_allclose(m.A, [[1, 0.5], [0, 1]])
    np.testing.assert_allclose(m.B, [0.125, 0.5])
    np.testing.assert_allclose(m.C, [1, 0])


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_double_integrator_rejects_bad_ts(bad):
    with pytest.raises(ValueError, match="ts"):
        systems.double_integrator(bad)


def test_example2_model_is_eq15():
    m = systems.example2_model()
    rng = np.random.default_rng(3)
    for _ in range(10):
        x1, x2 = rng.normal(size=2)
        u = rng.normal()
        want = [1.4 * x1 ** 2 / (1 + x1 ** 2) + 0.3 * x2, x1 / (1 + x1 ** 2 + x2 ** 2) + u]
        np.testing.assert_allclose(m.step([x1, x2], u), want, rtol=0, atol=1e-14)
        assert m.output([x1, x2]) == pytest.approx(x2)


def test_form2_example_equations():
    m = systems.form2_example(2, a=0.5)
    x, u = np.array([0.3, -0.7, 1.1]), 0.4
    want = [0.9 * x[0] + 0.5 * x[1], 0.8 * x[1] + 0.5 * np.sin(x[1]) + 0.5 * x[2], 0.7 * x[2] + u]
    np.testing.assert_allclose(m.step(x, u), want, rtol=0, atol=1e-14)
    m1 = systems.form2_example(1, a=0.5)
    want1 = [0.9 * x[0] + 0.5 * x[1] + 0.5 * np.sin(x[0]), 0.8 * x[1] + 0.5 * x[2], 0.7 * x[2] + u]
    np.testing.assert_allclose(m1.step(x, u), want1, rtol=0, atol=1e-14)


@pytest.mark.parametrize("kw", [{"nonlinear_in": 3}, {"nonlinear_in": 0}, {"a": np.nan}])
def test_form2_example_rejects_bad_arguments(kw):
    with pytest.raises(ValueError):
        systems.form2_example(**kw)


@pytest.mark.parametrize("name", list(systems.TEACHING_SYSTEMS))
def test_analytic_jacobians_match_finite_differences(name):
    m = systems.teaching_system(name)
    fd = Model(m.f, m.G, m.b, m.C, m=m.m)          # no analytic jacobian: central differences
    rng = np.random.default_rng(1)
    for _ in range(5):
        x, u = rng.normal(size=m.m), rng.normal()
        A, B = m.jacobian(x, u)
        A2, B2 = fd.jacobian(x, u)
        np.testing.assert_allclose(A, A2, atol=1e-7)
        np.testing.assert_allclose(B, B2, atol=1e-7)


# name, exact horizon of the state prediction (None: every horizon)
EXACT = [("linear (double integrator)", None), ("form (2), nonlinear in x_{m-1}", 2),
         ("form (2), nonlinear in x_1", 3), ("model (15) of Example 2", 1)]


@pytest.mark.parametrize("name, exact", EXACT)
@pytest.mark.parametrize("method", METHODS)
def test_exact_horizon_of_each_system(name, exact, method):
    m = systems.teaching_system(name)
    Hp = 7
    x = np.linspace(0.3, -0.4, m.m)
    err = nt.prediction_error(m, x, 0.2, Hp, 3, method, scale=1.0, samples=10)
    if exact is None:
        assert np.all(err < 1e-9)
        assert systems.exact_horizon(err) == Hp
    else:
        assert np.all(err[:exact] < 1e-9)
        assert err[exact] > 1e-3                       # a measured, non-zero error beyond it
        assert systems.exact_horizon(err) == exact


@pytest.mark.parametrize("name, exact", EXACT)
def test_nonaffinity_agrees_with_the_exact_horizon(name, exact):
    m = systems.teaching_system(name)
    n = nt.nonaffinity(m, np.linspace(0.3, -0.4, m.m), 0.2, 6, 2, scale=1.0, samples=10)
    assert systems.exact_horizon(n) == (6 if exact is None else exact)


def test_paper_claim_hp3_fails_for_nonlinearity_in_x_m_minus_1():
    """Form (2) nonlinear in x_{m-1}: x(k+3) is not affine in u(k) (Hp ≤ 3 does not hold)."""
    m = systems.form2_example(2)
    n = nt.nonaffinity(m, [0.5, 0.5, 0.0], 0.0, 3, 1, scale=1.0)
    assert n[:2].max() < 1e-12 and n[2] > 1e-3


def test_zero_amplitude_makes_form2_linear():
    m = systems.form2_example(2, a=0.0)
    err = nt.prediction_error(m, [0.5, 0.5, 0.5], 0.1, 8, 4, scale=2.0)
    assert err.max() < 1e-9


@pytest.mark.parametrize("Hp", [1, 3, 6])
def test_eq1_terms_linear_are_powers_of_A(Hp):
    m = systems.double_integrator(0.3)
    A, B = m.A, m.B
    x, u_prev = np.array([0.4, -1.2]), 0.7
    t = systems.eq1_terms(m, x, u_prev, Hp)
    for j in range(1, Hp + 1):
        np.testing.assert_allclose(t.F[j - 1], np.linalg.matrix_power(A, j) @ x, atol=1e-12)
        for p in range(Hp):
            want = np.linalg.matrix_power(A, j - 1 - p) @ B if p < j else np.zeros(2)
            np.testing.assert_allclose(t.G[j - 1, :, p], want, atol=1e-12)


@pytest.mark.parametrize("name, exact", EXACT)
def test_eq1_reproduces_simulation_within_the_exact_horizon(name, exact):
    m = systems.teaching_system(name)
    Hp = 5
    x, u_prev = np.linspace(0.3, -0.4, m.m), 0.2
    t = systems.eq1_terms(m, x, u_prev, Hp)
    rng = np.random.default_rng(7)
    U = u_prev + rng.uniform(-1, 1, Hp)
    dU = np.diff(np.r_[u_prev, U])
    sim = simulate_inputs(m, x, u_prev, dU, Hp)
    n = Hp if exact is None else exact
    np.testing.assert_allclose(t.states(U)[:n], sim[:n], atol=1e-10)
    if exact is not None:
        assert np.abs(t.states(U)[n] - sim[n]).max() > 1e-4


def test_exact_horizon_counts_leading_exact_steps():
    assert systems.exact_horizon([0, 1e-12, 1e-3, 0]) == 2
    assert systems.exact_horizon([1.0, 0.0]) == 0
    assert systems.exact_horizon([0.0, 0.0, 0.0]) == 3


def test_unknown_system_raises():
    with pytest.raises(ValueError, match="unknown system"):
        systems.teaching_system("no such system")


@pytest.mark.parametrize("model, answer", [(systems.form2_example(1), 3), (systems.form2_example(2), 2)])
def test_check_exact_horizon_accepts_the_right_answer_only(model, answer):
    assert "Correct" in systems.check_exact_horizon(model, answer)
    for wrong in (answer - 1, answer + 1):
        with pytest.raises(AssertionError, match="Not quite"):
            systems.check_exact_horizon(model, wrong)
