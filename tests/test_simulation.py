"""The closed loop: bounds respected, block protocols, metrics; one input and one output, and several
(the same loop: signals per channel, per-channel metrics, the Newton observer, Section IV)."""

import numpy as np
import pytest

import nmpc_teach as nt
from systems_for_tests import model15, random_linear


@pytest.mark.parametrize("make", [lambda: random_linear(1), model15])
def test_closed_loop_respects_hard_input_and_rate_bounds(make):
    model = make()
    s = nt.MPCSettings(Hp=5, Hu=2, Q=10.0, R=0.01, u_min=-0.4, u_max=0.3, du_min=-0.05, du_max=0.08)
    ref = lambda k: 0.8 * np.sign(np.sin(k / 15.0))
    res = nt.simulate(model, nt.NMPC(model, s), ref, 120, np.full(model.m, 0.1))
    assert res.ok.all()
    assert res.u.min() >= -0.4 - 1e-7 and res.u.max() <= 0.3 + 1e-7
    assert res.du.min() >= -0.05 - 1e-7 and res.du.max() <= 0.08 + 1e-7
    # the bounds are active at some point (so the test can fail)
    assert res.u.max() > 0.3 - 1e-4 and np.abs(res.du).max() > 0.05 - 1e-4
    np.testing.assert_allclose(np.diff(np.concatenate([[0.0], res.u])), res.du, atol=1e-12)


def test_signals_are_consistent_with_the_plant():
    model = model15()
    s = nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1)
    res = nt.simulate(model, nt.NMPC(model, s), np.full(50, 0.3), 40, [0.1, 0.1])
    for k in range(40):
        np.testing.assert_allclose(res.x[k + 1], model.step(res.x[k], res.u[k]), rtol=1e-14)
        assert res.y[k] == pytest.approx(res.x[k, 1])
    assert res.rms_error(20) == pytest.approx(np.sqrt(np.mean((res.y[20:] - 0.3) ** 2)))
    assert res.max_error() == pytest.approx(np.abs(res.y - 0.3).max())
    m = res.metrics(y_min=0.0, y_max=0.2)
    assert m["y_violation"] == pytest.approx(max(0.0, res.y.max() - 0.2, -res.y.min()))


def test_time_varying_callable_plant_gets_k():
    model = model15()
    seen = []

    def plant(x, u, k):
        seen.append(k)
        return model.step(x, u) + np.array([0.0, 0.01 * np.cos(0.05 * k)])

    nt.simulate(plant, nt.NMPC(model, nt.MPCSettings(Hp=3, Hu=2)), 0.2 * np.ones(20), 10, [0.1, 0.1])
    assert seen == list(range(10))


class DelayedObserver:
    """Returns None for two updates, then the last output-consistent guess."""

    def __init__(self):
        self.calls = []

    def update(self, y, u_prev):
        self.calls.append((y, u_prev))
        return None if len(self.calls) <= 2 else np.array([0.0, y])


def test_observer_startup_holds_the_input_and_is_recorded():
    model = model15()
    obs = DelayedObserver()
    res = nt.simulate(model, nt.NMPC(model, nt.MPCSettings(Hp=3, Hu=2)), np.full(20, 0.5), 6,
                      [0.1, 0.1], u0=0.2, observer=obs)
    assert list(res.status[:2]) == ["observer-startup"] * 2
    np.testing.assert_allclose(res.u[:2], 0.2)
    assert np.isnan(res.x_hat[:2]).all() and np.isfinite(res.x_hat[2:]).all()
    assert res.status[2] == "optimal"
    # the observer got y(k) and u(k-1)
    assert obs.calls[0][1] == 0.2 and obs.calls[3][1] == pytest.approx(res.u[2])


def test_correction_model_reaches_the_controller():
    model = model15()
    shifted = model.corrected([0.0, 0.5], [0.0, 0.0])

    class Correction:
        def update(self, x, u_prev, k):
            return shifted if k >= 3 else None

    s = nt.MPCSettings(Hp=1, Hu=1, Q=1.0, R=0.0)
    res = nt.simulate(model, nt.NMPC(model, s), np.zeros(20), 6, [0.1, 0.1], correction=Correction())
    assert res.models[:3] == [None] * 3 and res.models[3] is shifted
    # with R = 0 and Hp = 1 the controller puts the *model's* y(k+1) on the reference:
    # the corrected model expects +0.5 more, so the true plant lands 0.5 below it
    np.testing.assert_allclose(res.y[1:4], 0.0, atol=1e-6)
    np.testing.assert_allclose(res.y[4:], -0.5, atol=1e-6)


@pytest.mark.parametrize("kwargs, match", [(dict(steps=0), "steps must be a positive integer"),
                                           (dict(x0=[0.1]), "x0 must have shape"),
                                           (dict(noise_std=-1.0), "noise_std"),
                                           (dict(reference=[np.nan]), "reference must be")])
def test_bad_simulation_input(kwargs, match):
    model = model15()
    args = dict(plant=model, controller=nt.NMPC(model, nt.MPCSettings(Hp=3, Hu=2)), reference=np.zeros(5),
                steps=5, x0=[0.1, 0.1])
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        nt.simulate(**args)


def test_metric_window_is_checked():
    model = model15()
    res = nt.simulate(model, nt.NMPC(model, nt.MPCSettings(Hp=3, Hu=2)), np.zeros(5), 5, [0.1, 0.1])
    with pytest.raises(ValueError, match="window"):
        res.rms_error(4, 2)


def test_fast_mode_reads_the_environment(monkeypatch):
    monkeypatch.setenv("NMPC_TEACH_FAST", "0")
    assert not nt.fast_mode()
    monkeypatch.setenv("NMPC_TEACH_FAST", "1")
    assert nt.fast_mode()


def test_site_build_reads_the_environment(monkeypatch):
    monkeypatch.delenv("NMPC_TEACH_SITE", raising=False)
    assert not nt.site_build()
    for off in ("0", "no", "False", ""):
        monkeypatch.setenv("NMPC_TEACH_SITE", off)
        assert not nt.site_build(), off
    monkeypatch.setenv("NMPC_TEACH_SITE", "1")
    assert nt.site_build() and nt.studies.site_build()


# -- DivergenceGuard: a plant wrapper that holds the state once it crosses a limit ------------
def test_divergence_guard_passes_steps_through_below_the_limit():
    model = model15()
    guard = nt.simulation.DivergenceGuard(model, limit=10.0)
    x = np.array([0.1, 0.2])
    np.testing.assert_array_equal(guard(x, 0.5, 0), model.step(x, 0.5))
    assert guard.diverged_at is None


def test_divergence_guard_holds_the_state_after_the_limit():
    guard = nt.simulation.DivergenceGuard(lambda x, u, k: 2.0 * np.asarray(x), limit=10.0)
    x = np.ones(2)
    for k in range(6):
        x = guard(x, 0.0, k)
    assert guard.diverged_at == 3                   # 16 > 10 would be the 4th step's state
    np.testing.assert_array_equal(x, np.full(2, 8.0))
    guard = nt.simulation.DivergenceGuard(lambda x, u, k: x, limit=10.0)
    np.testing.assert_array_equal(guard(np.ones(2), 11.0, 5), np.ones(2))   # an input beyond it
    assert guard.diverged_at == 5


@pytest.mark.parametrize("limit", [0.0, -1.0, np.inf, np.nan])
def test_divergence_guard_limit_is_checked(limit):
    with pytest.raises(ValueError, match="limit"):
        nt.simulation.DivergenceGuard(lambda x, u, k: x, limit=limit)


def test_progress_bar_is_off_under_the_docs_build(monkeypatch):
    """``NMPC_TEACH_PROGRESS=0`` (set by docs/conf.py) disables every bar, even one asked
    for explicitly; otherwise ``disable`` is tqdm's own."""
    from nmpc_teach.simulation import progress_bar
    monkeypatch.setenv("NMPC_TEACH_PROGRESS", "0")
    bar = progress_bar(range(3), desc="x", disable=False)
    assert bar.disable and list(bar) == [0, 1, 2]
    monkeypatch.setenv("NMPC_TEACH_PROGRESS", "1")
    assert not progress_bar(range(3), disable=False).disable
    assert progress_bar(range(3), disable=True).disable


# -- several inputs and outputs: the same loop, signals and metrics per channel ---------------

def _plant(seed=5):
    rng = np.random.default_rng(seed)
    return nt.LinearModel(0.5 * rng.normal(size=(3, 3)), rng.normal(size=(3, 2)), rng.normal(size=(2, 3)))


def _nonlinear():
    def f(x):
        return np.array([0.9 * x[0] + 0.1 * np.sin(x[1]), 0.8 * x[1] + 0.05 * x[0] * x[2], 0.95 * x[2]])

    def b(x):
        return np.array([[0.1, 0.0], [0.0, 0.2], [0.05, 0.1 * np.cos(x[0])]])
    return nt.Model(f, np.zeros((3, 3)), b, [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], name="nl2x2")


SETTINGS = nt.MPCSettings(Hp=6, Hu=2, nu=2, ny=2, Q=[1.0, 2.0], R=0.1, u_min=-1.0, u_max=[1.0, 0.5],
                          du_max=[0.3, 0.6], du_min=-0.6)


def test_simulate_records_per_channel_and_replays_the_controller():
    model = _plant()
    ref = np.array([[0.5, -0.5]] * 10 + [[0.0, 0.3]] * 10)
    res = nt.simulate(model, nt.NMPC(model, SETTINGS), ref, 20, np.zeros(3), u0=[0.0, 0.0])
    assert res.y.shape == (20, 2) and res.u.shape == (20, 2) and res.du.shape == (20, 2)
    assert res.r.shape == (20, 2) and res.x.shape == (21, 3)
    # replay by hand: the same controller steps, the same plant
    mpc, x, u = nt.NMPC(model, SETTINGS), np.zeros(3), np.zeros(2)
    for k in range(20):
        window = ref[np.minimum(np.arange(k + 1, k + 7), 19)]
        step = mpc.step(x, u, window)
        np.testing.assert_array_equal(res.u[k], step.u)
        np.testing.assert_allclose(res.y[k], model.output(x))
        x, u = model.step(x, step.u), step.u
    assert np.all(res.u <= [1.0 + 1e-9, 0.5 + 1e-9]) and np.all(res.u >= -1.0 - 1e-9)
    assert np.all(np.abs(res.du[:, 0]) <= 0.3 + 1e-9)
    np.testing.assert_allclose(res.du[1:], np.diff(res.u, axis=0), atol=1e-12)


def test_metrics_are_per_channel():
    model = _plant()
    res = nt.simulate(model, nt.NMPC(model, SETTINGS), np.array([0.5, -0.5]), 15, np.zeros(3), u0=[0.0, 0.0])
    met = res.metrics(y_min=[-2.0, -0.1], y_max=[0.2, 2.0])
    e = res.y - res.r
    np.testing.assert_allclose(met["rms_error"], np.sqrt(np.mean(e ** 2, axis=0)))
    np.testing.assert_allclose(met["max_error"], np.abs(e).max(axis=0))
    np.testing.assert_allclose(met["y_violation"], [max(0.0, (res.y[:, 0] - 0.2).max()),
                                                    max(0.0, (-0.1 - res.y[:, 1]).max())])
    np.testing.assert_allclose(met["u_max"], res.u.max(axis=0))
    with pytest.raises(ValueError, match="one per channel"):
        res.violation([0.0, 1.0, 2.0], None, "u")


def test_siso_simulate_keeps_one_dimensional_arrays():
    model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    res = nt.simulate(model, nt.NMPC(model, nt.MPCSettings(Hp=5, Hu=2)), 1.0, 5, np.zeros(2))
    assert res.y.shape == (5,) and res.u.shape == (5,) and isinstance(res.rms_error(), float)


def test_simulate_names_a_reference_of_the_wrong_shape():
    model = _plant()
    with pytest.raises(ValueError, match=r"reference must have shape \(ny,\)=\(2,\) or \(steps, ny\)"):
        nt.simulate(model, nt.NMPC(model, SETTINGS), np.zeros(3), 5, np.zeros(3), u0=[0.0, 0.0])
    with pytest.raises(ValueError, match=r"u0 must have shape \(2,\)"):
        nt.simulate(model, nt.NMPC(model, SETTINGS), np.zeros(2), 5, np.zeros(3))


@pytest.mark.parametrize("model", [_plant(), _nonlinear()], ids=["linear", "nonlinear"])
def test_newton_observer_recovers_the_state_from_two_outputs(model):
    obs = nt.NewtonObserver(model, iterations=6)
    assert obs.p == 2 and obs.N == 2
    rng = np.random.default_rng(1)
    x, u, errors = np.array([0.3, -0.4, 0.2]), np.zeros(2), []
    for _ in range(8):
        xh = obs.update(model.output(x), u)
        if xh is not None:
            errors.append(np.abs(xh - x).max())
        u = 0.3 * rng.normal(size=2)
        x = model.step(x, u)
    assert len(errors) == 7 and max(errors) < 1e-10
    J = obs.jacobian_H(np.zeros(3), [np.zeros(2)])
    assert J.shape == (4, 3)


def test_closed_loop_with_the_observer():
    model = _nonlinear()
    s = SETTINGS.replace(u_max=1.0)
    res = nt.simulate(model, nt.NMPC(model, s), np.array([0.2, 0.1]), 25, np.array([0.1, 0.0, 0.05]),
                      u0=[0.0, 0.0], observer=nt.NewtonObserver(model, iterations=4))
    assert res.status[0] == "observer-startup" and res.ok[1:].all()
    np.testing.assert_allclose(res.x_hat[1:], res.x[1:-1], atol=1e-8)


def test_section_iv_blocks_refuse_several_inputs_by_name():
    with pytest.raises(ValueError, match=r"PastInformationCorrection: .* nu=2 inputs and ny=2 outputs"):
        nt.PastInformationCorrection(_plant())
    with pytest.raises(ValueError, match=r"DisturbanceEstimator: .* nu=2 inputs and ny=2 outputs"):
        nt.DisturbanceEstimator(_plant())


def test_divergence_guard_takes_several_inputs():
    from nmpc_teach.simulation import DivergenceGuard
    guard = DivergenceGuard(_plant(), limit=10.0)
    np.testing.assert_allclose(guard(np.ones(3), np.array([0.1, 0.2]), 0), _plant().step(np.ones(3), [0.1, 0.2]))
    assert guard.diverged_at is None
    guard(np.ones(3), np.array([0.1, 20.0]), 3)
    assert guard.diverged_at == 3


def test_two_inputs_one_output_take_a_one_output_reference():
    """nu = 2, ny = 1: the reference is the SISO one (a number, a 1-D array, (steps, 1) or a
    callable returning one number), y and r 1-D, u (steps, 2)."""
    rng = np.random.default_rng(3)
    model = nt.LinearModel(0.5 * rng.normal(size=(3, 3)), rng.normal(size=(3, 2)), rng.normal(size=3))
    s = nt.MPCSettings(Hp=5, Hu=2, nu=2, ny=1, Q=1.0, R=0.1, u_min=-1.0, u_max=1.0)
    runs = [nt.simulate(model, nt.NMPC(model, s), ref, 8, np.zeros(3), u0=[0.0, 0.0])
            for ref in (0.3, np.full(8, 0.3), np.full((8, 1), 0.3), lambda k: 0.3)]
    assert runs[0].y.shape == (8,) and runs[0].r.shape == (8,) and runs[0].u.shape == (8, 2)
    assert isinstance(runs[0].rms_error(), float)
    for res in runs[1:]:
        np.testing.assert_array_equal(res.u, runs[0].u)
