"""Example 2: the Ge-Li-Lee model (15), the printed plant, the reference and the settings."""

import math

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.examples import ge_li_lee as gll
from nmpc_teach.examples import ge_li_lee_model, ge_li_lee_plant, ge_li_lee_reference

POINTS = [((0.1, 0.1), 0.0, 0), ((0.7, -0.3), 0.4, 17), ((-2.0, 1.5), -1.2, 250),
          ((3.0, 0.2), 0.9, 1499)]


def printed_plant(x, u, k):
    """Independent transcription of the paper's "actual plant" of Example 2."""
    x1, x2 = x
    a = 1.4 * x1 * x1 / (1 + x1 * x1) * 4 * math.sin(x1) + 0.3 * x2 - 0.1 * math.cos(0.05 * k) * math.cos(x1)
    b = x1 / (1 + x1 * x1 + x2 * x2) * x1 * x2 + u + 0.1 * math.cos(0.05 * k) * math.cos(x1)
    return [a, b]


def printed_model(x, u):
    x1, x2 = x
    return [1.4 * x1 ** 2 / (1 + x1 ** 2) + 0.3 * x2, x1 / (1 + x1 ** 2 + x2 ** 2) + u]


@pytest.mark.parametrize("x,u,k", POINTS)
def test_plant_as_printed(x, u, k):
    np.testing.assert_allclose(ge_li_lee_plant()(x, u, k), printed_plant(x, u, k), rtol=0, atol=1e-14)


@pytest.mark.parametrize("x,u,k", POINTS)
def test_model_15(x, u, k):
    model = ge_li_lee_model()
    np.testing.assert_allclose(model.step(x, u), printed_model(x, u), atol=1e-14)
    assert model.output(x) == x[1]
    np.testing.assert_allclose(nt.correction.channel_coefficients(model, x), [0.3, 1.0])
    A, B = model.jacobian(x, u)
    h = 1e-6
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        fd = (np.array(printed_model(np.add(x, e), u)) - np.array(printed_model(np.subtract(x, e), u))) / (2 * h)
        np.testing.assert_allclose(A[:, j], fd, atol=1e-7)
    np.testing.assert_allclose(B, [0.0, 1.0])


@pytest.mark.parametrize("x,u,k", POINTS)
def test_additive_only_and_factor_parameters(x, u, k):
    d = 0.1 * math.cos(0.05 * k) * math.cos(x[0])
    add = ge_li_lee_plant(blend=0.0)(x, u, k)
    np.testing.assert_allclose(add, np.array(printed_model(x, u)) + [-d, d], atol=1e-14)
    # sin factor 2, no product factor, amplitude 0.3, frequency 0
    p = ge_li_lee_plant(sin_factor=2.0, product_factor=False, amplitude=0.3, frequency=0.0)
    x1, x2 = x
    d0 = 0.3 * math.cos(x1)
    want = [1.4 * x1 ** 2 / (1 + x1 ** 2) * 2 * math.sin(x1) + 0.3 * x2 - d0,
            x1 / (1 + x1 ** 2 + x2 ** 2) + u + d0]
    np.testing.assert_allclose(p(x, u, k), want, atol=1e-14)
    # the mismatch is a pure Δf: the plant is affine in u with the model's gain
    plant = ge_li_lee_plant()
    np.testing.assert_allclose(plant(x, u + 1.0, k) - plant(x, u, k), [0.0, 1.0], atol=1e-14)


def test_reference():
    k = np.array([0, 60, 377, 1499])
    np.testing.assert_allclose(ge_li_lee_reference(k), 0.5 * np.sin(k / 120) + 0.5 * np.sin(k / 60))


def test_settings_cases():
    s = gll.ge_li_lee_settings("output")
    assert (s.Hp, s.Hu, s.y_min, s.y_max, s.u_min) == (3, 2, -0.1, 0.5, None)
    s = gll.ge_li_lee_settings("input")
    assert (s.u_min, s.u_max, s.y_min) == (-0.5, 0.5, None)
    with pytest.raises(ValueError, match="case"):
        gll.ge_li_lee_settings("both")


@pytest.mark.parametrize("kw", [{"sin_factor": float("nan")}, {"product_factor": "yes"},
                                {"amplitude": float("inf")}])
def test_bad_plant_parameters(kw):
    with pytest.raises(ValueError):
        gll.GeLiLeePlant(**kw)


def test_plant_factory_refuses_a_non_bool_product_factor():
    from nmpc_teach.examples import ge_li_lee_plant
    with pytest.raises(ValueError, match="product_factor must be a bool, got 'yes'"):
        ge_li_lee_plant(product_factor="yes")


def test_plant_perturbation_is_reproducible_from_its_seed_and_zero_by_default():
    from nmpc_teach.examples import ge_li_lee_plant
    x, u = np.array([0.3, -0.2]), 0.1
    printed = ge_li_lee_plant()(x, u, 7)
    a, b = ge_li_lee_plant(perturbation=1e-3, seed=4), ge_li_lee_plant(perturbation=1e-3, seed=4)
    assert np.array_equal(a(x, u, 7), b(x, u, 7))
    assert 0 < np.abs(a(x, u, 7) - printed).max() < 1e-2
    assert not np.array_equal(a(x, u, 7), ge_li_lee_plant(perturbation=1e-3, seed=5)(x, u, 7))
    assert np.allclose(a(x, u, 7) - printed, a.noise(7), rtol=0, atol=1e-15)
    assert np.array_equal(ge_li_lee_plant(perturbation=0.0, seed=3)(x, u, 7), printed)


@pytest.mark.parametrize("kw, word", [({"perturbation": -1e-3}, "perturbation"),
                                      ({"perturbation": float("nan")}, "perturbation"),
                                      ({"seed": -1}, "seed"), ({"seed": 1.5}, "seed")])
def test_plant_perturbation_refuses_a_bad_size_or_seed(kw, word):
    from nmpc_teach.examples import ge_li_lee_plant
    with pytest.raises(ValueError, match=word):
        ge_li_lee_plant(**kw)
