"""Example 2: the Ge-Li-Lee model (15), the printed plant, the reproduction of Fig. 4/5."""

import math

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.examples import ge_li_lee as gll
from nmpc_teach.examples import (ge_li_lee_model, ge_li_lee_plant, ge_li_lee_reference,
                                 reproduce_fig4_fig5)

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


def test_innovation_ratio():
    k = np.arange(200)
    slow = np.column_stack([k, np.sin(k / 50.0)])
    flip = np.column_stack([k, (-1.0) ** k])
    assert gll.innovation_ratio(slow) < 0.05
    np.testing.assert_allclose(gll.innovation_ratio(flip), 2.0)
    with pytest.raises(ValueError):
        gll.innovation_ratio(np.zeros((2, 2)))


def test_correction_helps_additive_slow_mismatch_and_hurts_sign_flipping():
    """The measured rule of notebook 06, on short runs."""
    slow = gll.compare_correction(ge_li_lee_plant(blend=0.0, frequency=0.005), steps=260, start=60)
    assert slow["with"]["rms_after"] < 0.2 * slow["without"]["rms_after"]
    assert slow["without"]["rho"] < 0.1
    flip = gll.compare_correction(ge_li_lee_plant(blend=0.0, frequency=np.pi), steps=260, start=60)
    assert flip["with"]["rms_after"] > flip["without"]["rms_after"]
    assert flip["without"]["rho"] > 1.9


def test_reproduce_fast(tmp_path):
    out = reproduce_fig4_fig5(tmp_path, fast=True)
    assert set(out["metrics"]) == {"unconstrained", "output", "input"}
    assert len(out["paths"]) == 3
    for p in out["paths"]:
        with open(p, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    m = out["metrics"]
    # before the switch-on step both runs are the same run
    for case in m:
        assert m[case]["with"]["rms_before"] == m[case]["without"]["rms_before"]
    # the input bounds hold in the input case
    assert m["input"]["with"]["u_min"] >= -0.5 - 1e-9 and m["input"]["with"]["u_max"] <= 0.5 + 1e-9
    assert "rms_after" in gll.format_table(m)
    with pytest.raises(ValueError, match="start"):
        reproduce_fig4_fig5(None, steps=100, start=100)


def test_x1_escape_drive_is_a_fold():
    c_star = gll.x1_escape_drive()
    assert 0.1 < c_star < 0.25
    f1 = lambda x: 1.4 * x ** 2 / (1 + x ** 2) * 4 * math.sin(x)

    def largest_late(c, n=3000):
        x, big = 0.0, 0.0
        for j in range(n):
            x = f1(x) + c
            if j >= n - 200:
                big = max(big, abs(x))
        return big

    assert largest_late(c_star - 0.005) < 0.3          # the small fixed point survives
    assert largest_late(c_star + 0.02) > 1.0           # it has gone: x1 escapes
    assert gll.x1_escape_drive(blend=0.0) == float("inf")   # model (15) has no fold


def test_plant_factory_refuses_a_non_bool_product_factor():
    from nmpc_teach.examples import ge_li_lee_plant
    with pytest.raises(ValueError, match="product_factor must be a bool, got 'yes'"):
        ge_li_lee_plant(product_factor="yes")


def test_after_window_starts_with_the_first_output_the_correction_can_change():
    from nmpc_teach.examples.ge_li_lee import compare_correction

    start = 100
    c = compare_correction(ge_li_lee_plant(), "unconstrained", 200, start)
    (without, _), (with_, _) = c["runs"]["without"], c["runs"]["with"]
    # the correction acts first on u(start): y(start) is shared, y(start + 1) is not
    assert without.y[start] == with_.y[start] and without.u[start] != with_.u[start]
    assert without.y[start + 1] != with_.y[start + 1]
    m = c["with"]
    np.testing.assert_allclose(m["max_after"], np.max(np.abs(with_.error[start + 1:])))
    np.testing.assert_allclose(m["max_before"], np.max(np.abs(with_.error[:start + 1])))
    np.testing.assert_allclose(m["rms_after"], np.sqrt(np.mean(with_.error[start + 1:] ** 2)))


def _metrics(rms=(0.6, 0.3), viol=(0.1, 0.9), u=((-0.5, 0.5), (-0.5, 0.5)), rms_in=(0.4, 0.2)):
    def m(r, v, lo_hi):
        return {"rms_after": r, "y_violation_after": v, "u_min": lo_hi[0], "u_max": lo_hi[1]}
    return {"unconstrained": {"without": m(rms[0], 0, u[0]), "with": m(rms[1], 0, u[1])},
            "output": {"without": m(0, viol[0], u[0]), "with": m(0, viol[1], u[1])},
            "input": {"without": m(rms_in[0], 0, u[0]), "with": m(rms_in[1], 0, u[1])}}


def test_paper_claims_verdicts_follow_the_numbers():
    c = gll.paper_claims(_metrics())
    assert [x.figure for x in c] == ["Fig. 4", "Fig. 5a", "Fig. 5b", "Fig. 5b"]
    assert [x.holds for x in c] == [True, False, True, True] and [x.ours for x in c] == [False] * 3 + [True]
    assert (c[0].without, c[0].with_) == (0.6, 0.3) and (c[1].without, c[1].with_) == (0.1, 0.9)
    c = gll.paper_claims(_metrics(rms=(0.3, 0.6), viol=(0.9, 0.1), u=((-0.5, 0.5), (-0.2, 0.7)),
                                  rms_in=(0.2, 0.4)))
    assert [x.holds for x in c] == [False, True, False, False]
    assert c[2].with_ == 0.7
    text = gll.format_claims(c)
    assert text.count("does NOT hold") == 2 and "NOT lower with correction" in text
    assert "'tracking error is reduced significantly'" in text


def test_paper_claims_refuses_missing_cases():
    m = _metrics()
    del m["output"]
    with pytest.raises(ValueError, match="output"):
        gll.paper_claims(m)
