"""The corrected model (nmpc_teach.corrected_model): Section IV's offsets on the state
equation, the output offset through the output and the predictor, bad input named."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.predictor import simulate_inputs
from systems_for_tests import form2_nonlinear_in_xm1, model15


def test_corrected_adds_delta_f_and_delta_g_on_the_channel():
    model = form2_nonlinear_in_xm1()
    df, dg = np.array([0.1, -0.2, 0.3]), np.array([0.01, 0.02, -0.5])
    x, u = np.array([0.4, -0.1, 0.7]), 0.8
    before = model.step(x, u)
    corr = model.corrected(df, dg)
    expected = before + df + dg * model.channel(x, u)
    np.testing.assert_allclose(corr.step(x, u), expected, rtol=1e-14)
    np.testing.assert_array_equal(model.step(x, u), before)      # the base model is unchanged


def test_corrected_rejects_wrong_length():
    with pytest.raises(ValueError, match="delta_f"):
        model15().corrected([0.1], [0.0, 0.0])


@pytest.mark.parametrize("method", ["paper", "linearized"])
def test_an_output_offset_moves_every_predicted_output_and_nothing_else(method):
    model = model15()
    x, u_prev, dU = np.array([0.3, -0.2]), 0.1, np.array([0.05, -0.02])
    plain = model.corrected([0.01, -0.02], [0.0, 0.0])
    shifted = model.corrected([0.01, -0.02], [0.0, 0.0], delta_y=0.25)
    assert plain.delta_y is None and shifted.delta_y.tolist() == [0.25]
    a, b = nt.predict(plain, x, u_prev, 6, 2, method), nt.predict(shifted, x, u_prev, 6, 2, method)
    np.testing.assert_array_equal(b.Psi, a.Psi)
    np.testing.assert_array_equal(b.COmega, a.COmega)
    np.testing.assert_allclose(b.CPsi - a.CPsi, 0.25, rtol=0, atol=1e-15)
    assert shifted.output(x) == pytest.approx(model.output(x) + 0.25)
    np.testing.assert_array_equal(shifted.step(x, 0.3), plain.step(x, 0.3))
    # on a linear model the prediction with the offset is its simulation plus the offset, exactly
    lin = nt.LinearModel([[0.9, 0.1], [0.0, 0.8]], [0.0, 0.1], [1.0, 0.0])
    pred = nt.predict(lin.corrected(np.zeros(2), np.zeros(2), delta_y=-0.1), x, u_prev, 6, 2, method)
    exact = simulate_inputs(lin, x, u_prev, dU, 6) @ lin.C - 0.1
    np.testing.assert_allclose(pred.outputs(dU), exact, rtol=0, atol=1e-14)


def test_an_output_offset_of_the_wrong_size_is_named():
    with pytest.raises(ValueError, match="delta_y"):
        model15().corrected([0.0, 0.0], [0.0, 0.0], delta_y=[0.1, 0.2])
    with pytest.raises(ValueError, match="delta_y"):
        model15().corrected([0.0, 0.0], [0.0, 0.0], delta_y=float("nan"))


def test_a_pickled_corrected_model_steps_as_the_original():
    import cloudpickle as pickle  # as joblib's workers send results (the models hold closures)

    from nmpc_teach.examples import ge_li_lee_model
    cm = ge_li_lee_model().corrected([0.01, -0.02], [0.0, 0.3])
    back = pickle.loads(pickle.dumps(cm))
    x = np.array([0.2, -0.1])
    assert back.step(x, 0.4).tobytes() == cm.step(x, 0.4).tobytes()
    for a, b in zip(back.shared_coefficients(x), cm.shared_coefficients(x)):
        assert a.tobytes() == b.tobytes()
