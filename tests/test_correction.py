"""Section IV: the past-information correction."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.correction import PastInformationCorrection, channel_coefficients, fit_row, fit_rows


def chain_model():
    """A 2-state strict-feedback model with state-dependent terms."""
    return nt.StrictFeedbackModel(
        lambda x: np.array([0.5 * np.sin(x[0]), 0.2 * x[0] * x[1]]),
        lambda x: np.array([0.4 + 0.1 * np.cos(x[0]), 1.0 + 0.2 * x[0] ** 2]),
        [0.0, 1.0], name="chain")


def shifted_plant(model, df, dg):
    """The model with constant, known Δf, Δg (Assumption 1)."""
    return model.corrected(df, dg)


@pytest.mark.parametrize("Hh", [2, 3, 7])
@pytest.mark.parametrize("df,dg", [([0.1, -0.2], [0.05, 0.3]), ([-0.3, 0.0], [0.0, -0.4])])
def test_constant_known_correction_is_recovered(Hh, df, dg):
    model = chain_model()
    plant = shifted_plant(model, df, dg)
    corr = PastInformationCorrection(model, Hh=Hh, start=0, gain_floor=None, gain_ceiling=None)
    rng = np.random.default_rng(1)
    x = np.array([0.3, -0.2])
    u_prev = 0.0
    for k in range(Hh + 3):
        out = corr.update(x, u_prev, k)
        u = float(rng.uniform(-1, 1))
        x = plant.step(x, u)
        u_prev = u
    est = corr.estimate()
    np.testing.assert_allclose(est[0], df, atol=1e-8)
    np.testing.assert_allclose(est[1], dg, atol=1e-8)
    np.testing.assert_allclose(corr.delta_f[-1], df, atol=1e-8)
    assert isinstance(out, nt.Model)
    # the corrected model reproduces the plant
    np.testing.assert_allclose(out.step(x, 0.3), plant.step(x, 0.3), atol=1e-8)


def test_window_holds_Hh_transitions_newest_first():
    model = chain_model()
    corr = PastInformationCorrection(model, Hh=2)
    xs = [np.array([0.1, 0.2]), np.array([0.3, -0.1]), np.array([0.0, 0.4]), np.array([0.2, 0.2])]
    us = [0.5, -0.2, 0.1]
    corr.update(xs[0], 0.0, 0)
    for k in range(1, 4):
        corr.update(xs[k], us[k - 1], k)
    assert corr.A.shape == (2, 2)
    np.testing.assert_allclose(corr.A[0], xs[3] - model.step(xs[2], us[2]))
    np.testing.assert_allclose(corr.A[1], xs[2] - model.step(xs[1], us[1]))
    np.testing.assert_allclose(corr.B_channel[0], [xs[2][1], us[2]])


def test_Hh1_is_minimum_norm():
    a, c = 0.3, 2.0
    df, dg = fit_row([a], [c])
    np.testing.assert_allclose([df, dg], np.array([1.0, c]) * a / (1 + c ** 2), atol=1e-14)
    # it solves the one equation exactly
    np.testing.assert_allclose(df + c * dg, a, atol=1e-14)


def test_bias_only_is_mean_residual():
    df, dg = fit_row([0.1, 0.3, 0.2], [1.0, 2.0, 3.0], bias_only=True)
    assert dg == 0.0
    np.testing.assert_allclose(df, 0.2)
    dfs, dgs = fit_rows([[0.1, 1.0], [0.3, 2.0]], [[0.0, 1.0], [0.0, 1.0]], bias_only=True)
    np.testing.assert_allclose(dfs, [0.2, 1.5])
    np.testing.assert_allclose(dgs, [0.0, 0.0])


def test_none_before_start_and_history():
    model = chain_model()
    corr = PastInformationCorrection(model, Hh=1, start=3)
    x = np.array([0.1, 0.1])
    outs = []
    for k in range(6):
        outs.append(corr.update(x, 0.1, k))
        x = model.step(x, 0.1) + np.array([0.01, -0.02])
    assert outs[:3] == [None, None, None]
    assert all(isinstance(o, nt.Model) for o in outs[3:])
    assert np.all(np.isnan(corr.delta_f[:3]))
    assert np.all(np.isfinite(corr.delta_f[3:]))
    np.testing.assert_array_equal(corr.steps, np.arange(6))


def test_plant_equal_model_gives_zero_correction_and_same_tracking():
    model = chain_model()
    settings = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1)
    ref = lambda k: 0.3 * np.sin(k / 15.0)
    base = nt.simulate(model, nt.NMPC(model, settings), ref, 80, [0.1, 0.1])
    corr = PastInformationCorrection(model, Hh=1, start=0)
    res = nt.simulate(model, nt.NMPC(model, settings), ref, 80, [0.1, 0.1], correction=corr)
    np.testing.assert_allclose(np.nan_to_num(corr.delta_f), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.nan_to_num(corr.delta_g), 0.0, atol=1e-12)
    np.testing.assert_allclose(res.y, base.y, atol=1e-9)
    np.testing.assert_allclose(res.rms_error(), base.rms_error(), rtol=1e-9)
    assert corr.guard_count == 0


def _one_transition(corr, model, residual, u):
    x0 = np.array([0.0, 0.0])
    corr.update(x0, 0.0, 0)
    x1 = model.step(x0, u) + residual
    return corr.update(x1, u, 1)


@pytest.mark.parametrize("policy", ["bias", "clip"])
def test_guard_triggers_on_sign_change_of_input_gain(policy):
    model = chain_model()       # ĝ_2 = 1 + 0.2 x1², at x1 = 0 it is 1
    corr = PastInformationCorrection(model, Hh=1, gain_floor=0.1, guard_policy=policy)
    # Hh = 1 with u = 1: Δg_2 = a/2; a = -4 gives Δg_2 = -2, corrected gain -1
    mdl = _one_transition(corr, model, np.array([0.0, -4.0]), 1.0)
    assert corr.guard_count == 1 and corr.history[-1]["guarded"] == [1]
    g = channel_coefficients(mdl, corr._last)
    g0 = channel_coefficients(model, corr._last)
    assert g[1] / g0[1] >= 0.1 - 1e-12
    if policy == "bias":
        assert corr.delta_g[-1][1] == 0.0
        np.testing.assert_allclose(corr.delta_f[-1][1], -4.0)
    else:
        np.testing.assert_allclose(g[1] / g0[1], 0.1)
        # Δf refit for the clipped Δg still explains the equation
        np.testing.assert_allclose(corr.delta_f[-1][1] + 1.0 * corr.delta_g[-1][1], -4.0)


def test_guard_quiet_for_small_residual_and_when_disabled():
    model = chain_model()
    corr = PastInformationCorrection(model, Hh=1)
    _one_transition(corr, model, np.array([0.0, -0.5]), 1.0)   # gain 1 - 0.25 > 0.1
    assert corr.guard_count == 0
    off = PastInformationCorrection(model, Hh=1, gain_floor=None, gain_ceiling=None)
    mdl = _one_transition(off, model, np.array([0.0, -4.0]), 1.0)
    assert off.guard_count == 0
    assert channel_coefficients(mdl, off._last)[1] < 0       # the sign really flipped


def test_guard_ceiling_triggers_on_huge_gain():
    model = chain_model()
    corr = PastInformationCorrection(model, Hh=1, gain_ceiling=10.0)
    _one_transition(corr, model, np.array([0.0, 30.0]), 1.0)    # Δg_2 = 15 -> ratio 16
    assert corr.history[-1]["guarded"] == [1]


@pytest.mark.parametrize("kw", [{"Hh": 0}, {"Hh": 1.5}, {"start": -1}, {"gain_floor": 0.0},
                                {"gain_floor": 2.0}, {"gain_ceiling": 0.5},
                                {"guard_policy": "hold"}])
def test_bad_arguments_raise(kw):
    with pytest.raises(ValueError):
        PastInformationCorrection(chain_model(), **kw)


def test_bad_model_raises():
    with pytest.raises(ValueError, match="model"):
        PastInformationCorrection("not a model")


# -- the corrected model and the fast paths (issue 7) ---------------------------------------
def coupled_model(jacobian=True):
    """Strict-feedback with a linear coupling on the superdiagonal (L[0, 1] ≠ 0)."""
    L = np.array([[0.9, 0.25], [0.1, 0.8]])

    def jac(x, u):
        return (L + np.array([[0.5 * np.cos(x[0]), 0.4 + 0.1 * np.cos(x[0])],
                              [0.2 * x[1], 0.2 * x[0]]])
                + np.array([[-0.1 * np.sin(x[0]) * x[1], 0.0], [0.4 * x[0] * u, 0.0]]),
                np.array([0.0, 1.0 + 0.2 * x[0] ** 2]))
    base = chain_model()
    return nt.StrictFeedbackModel(base._fs, base._gs, [0.0, 1.0], linear=L,
                                  jacobian=jac if jacobian else None, name="coupled")


@pytest.mark.parametrize("jacobian", [True, False])
def test_corrected_model_is_the_definition_of_assumption_1(jacobian):
    model = coupled_model(jacobian)
    df, dg = np.array([0.1, -0.2]), np.array([0.05, 0.3])
    corr = model.corrected(df, dg)
    twice = corr.corrected(dg, df)
    rng = np.random.default_rng(5)
    for _ in range(10):
        x, u = rng.normal(size=2), float(rng.normal())
        f = model.f(x) + df
        G = model.G(x) + np.diag(dg[:-1], 1)
        b = model.b(x) + np.array([0.0, dg[-1]])
        for got, want in zip(corr.coefficients(x), (f, G, b)):
            np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(corr.f(x), f)
        np.testing.assert_array_equal(corr.G(x), G)
        np.testing.assert_array_equal(corr.b(x), b)
        np.testing.assert_array_equal(corr.step(x, u), f + G @ x + b * u)
        np.testing.assert_array_equal(twice.step(x, u), (f + dg) + (G + np.diag(df[:-1], 1)) @ x
                                      + (b + np.array([0.0, df[-1]])) * u)
        A, B = corr.jacobian(x, u)
        A0, B0 = model.jacobian(x, u)
        np.testing.assert_allclose(A, A0 + np.diag(dg[:-1], 1), atol=1e-8)
        np.testing.assert_allclose(B, B0 + np.array([0.0, dg[-1]]), atol=1e-8)
    assert (corr._jacobian is None) == (not jacobian)
    np.testing.assert_array_equal(model.step([0.3, 0.1], 0.2), coupled_model(jacobian).step([0.3, 0.1], 0.2))


def test_channel_coefficients_include_the_linear_coupling():
    model = coupled_model()
    x = np.array([0.7, -0.4])
    want = np.append(np.diag(model.G(x), 1), model.b(x)[-1])
    np.testing.assert_array_equal(channel_coefficients(model, x), want)
    assert want[0] == pytest.approx(0.25 + 0.4 + 0.1 * np.cos(0.7))


def test_update_returns_a_new_model_each_step():
    model = chain_model()
    corr = PastInformationCorrection(model, Hh=1, start=0, gain_floor=None, gain_ceiling=None)
    x, outs = np.array([0.3, -0.2]), []
    for k, u in enumerate([0.5, -0.2, 0.1, 0.4]):
        outs.append(corr.update(x, u, k))
        x = model.step(x, u) + np.array([0.05 * k, -0.02])
    live = [o for o in outs if o is not None]
    assert len(live) == 3 and len({id(o) for o in live}) == 3
    for o, df, dg in zip(live, corr.delta_f[1:], corr.delta_g[1:]):
        np.testing.assert_array_equal(o.delta_f, df)    # earlier models keep their offsets
        np.testing.assert_array_equal(o.delta_g, dg)
    with pytest.raises(ValueError, match="delta_f"):
        corr._corrected(np.array([np.nan, 0.0]), np.zeros(2))


def test_fit_rows_rejects_mismatched_shapes():
    with pytest.raises(ValueError, match="same shape"):
        fit_rows([[0.1, 0.2]], [[1.0]])
    with pytest.raises(ValueError, match="same shape"):
        fit_rows(np.zeros((0, 2)), np.zeros((0, 2)))


def test_a_pickled_correction_keeps_its_history_bit_for_bit():
    """The history travels as a few arrays (an ensemble's workers send runs back) and comes
    back as the same list of dicts: the same keys, types and bits."""
    import cloudpickle as pickle  # as joblib's workers send results (the models hold closures)

    from nmpc_teach.examples import ge_li_lee_model, ge_li_lee_plant
    model, plant = ge_li_lee_model(), ge_li_lee_plant()
    corr = PastInformationCorrection(model, Hh=2, start=5)
    x, u = np.array([0.1, 0.1]), 0.0
    for k in range(30):
        corr.update(x, u, k)
        u = 0.3 * np.sin(k)
        x = plant(x, u, k)
    back = pickle.loads(pickle.dumps(corr))
    assert len(back.history) == len(corr.history) == 30
    for a, b in zip(corr.history, back.history):
        assert list(a) == list(b)
        for key, v in a.items():
            w = b[key]
            assert type(w) is type(v)
            assert (v.tobytes() == w.tobytes()) if isinstance(v, np.ndarray) else v == w
    assert back.guard_count == corr.guard_count and repr(back) == repr(corr)
    nxt = plant(x, u, 30)
    assert corr.update(nxt, u, 30).delta_f.tobytes() == back.update(nxt, u, 30).delta_f.tobytes()
