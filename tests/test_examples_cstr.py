"""nmpc_teach.examples.cstr: the reactor's steady state, its instability, the three splits."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.examples import cstr


def test_the_operating_point_is_the_middle_steady_state_and_unstable():
    x = cstr.operating_point()
    assert np.abs(cstr.cstr_rhs(x, cstr.U_OP)).max() < 1e-9
    assert x == pytest.approx([0.5, 350.0], abs=0.01)
    # the linearisation by finite differences of the rhs, not the module's Jacobian
    h = np.array([1e-6, 1e-4])
    A = np.column_stack([(cstr.cstr_rhs(x + d, cstr.U_OP) - cstr.cstr_rhs(x - d, cstr.U_OP)) / (2 * d.sum())
                         for d in np.diag(h)])
    lam = np.linalg.eigvals(A).real
    assert lam.max() > 2.0 and lam.min() < 0                 # one unstable, one stable mode
    # the two other steady states: the cold one stable, the hot one an unstable focus (a real pair
    # of eigenvalues at the middle point, a complex pair there)
    def spectrum(xs):
        J = np.column_stack([(cstr.cstr_rhs(xs + d, cstr.U_OP) - cstr.cstr_rhs(xs - d, cstr.U_OP)) / (2 * d.sum())
                             for d in np.diag(h)])
        return np.linalg.eigvals(J)

    cold, hot = cstr.operating_point(guess=(0.9, 320.0)), cstr.operating_point(guess=(0.05, 390.0))
    assert cold[1] < x[1] - 20 and hot[1] > x[1] + 15
    assert spectrum(cold).real.max() < 0
    assert spectrum(hot).real.min() > 0 and abs(spectrum(hot).imag).max() > 0


def test_the_splits_are_one_euler_step_with_exact_jacobians():
    rng = np.random.default_rng(1)
    models = {s: cstr.cstr_model(s) for s in cstr.SPLITS}
    for _ in range(5):
        x = np.array([0.5, 350.0]) + rng.normal(scale=[0.1, 5.0])
        u = np.array(cstr.U_OP) + rng.normal(scale=[10.0, 5.0])
        euler = x + cstr.TS * cstr.cstr_rhs(x, u)
        for m in models.values():
            assert np.allclose(m.step(x, u), euler, rtol=1e-12, atol=1e-10)
        fd = nt.Model(models["plain"]._f, models["plain"]._G, models["plain"]._b, np.eye(2)).jacobian(x, u)
        for a, b in zip(models["plain"].jacobian(x, u), fd):
            assert np.allclose(a, b, rtol=1e-6, atol=1e-8)


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="split"):
        cstr.cstr_model("secant")
    with pytest.raises(ValueError, match="ts"):
        cstr.cstr_model("plain", ts=0.0)
    with pytest.raises(ValueError, match="no steady state"):
        cstr.operating_point(guess=(np.nan, 350.0))


def test_the_settings_are_per_channel_and_bound_only_the_temperature():
    s = cstr.cstr_settings(cstr.cstr_model(), T_max=360.0)
    assert (s.nu, s.ny, s.Hp, s.Hu) == (2, 2, 10, 3)
    assert s.channel_bounds("y_max").tolist() == [np.inf, 360.0]
    assert np.diag(s.Qm)[:2] == pytest.approx([400.0, 0.25], rel=1e-12)
