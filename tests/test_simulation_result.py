"""The record of a run and its metrics, on hand-made signals (no simulation)."""

import numpy as np
import pytest

from nmpc_teach.simulation_result import SimulationResult


def _result(y, u, r):
    y, u, r = (np.asarray(v, dtype=float) for v in (y, u, r))
    n = y.shape[0]
    du = np.diff(np.concatenate([np.zeros((1,) + u.shape[1:]), u]), axis=0)
    return SimulationResult(np.arange(n), np.zeros((n + 1, 2)), np.zeros((n, 2)), y, u, du, r,
                            np.array(["optimal"] * (n - 1) + ["infeasible"], dtype=object),
                            np.array([True] * (n - 1) + [False]), np.zeros(n))


def test_one_channel_metrics_are_floats_over_the_window():
    res = _result([0.0, 1.0, 3.0, 2.0], [0.5, -0.5, 1.5, 1.0], [1.0, 1.0, 1.0, 1.0])
    assert res.rms_error() == pytest.approx(np.sqrt((1 + 0 + 4 + 1) / 4))
    assert res.rms_error(1, 3) == pytest.approx(np.sqrt(2.0)) and isinstance(res.rms_error(), float)
    assert res.max_error(0, 2) == 1.0
    assert res.violation(None, 2.5) == 0.5 and res.violation(0.5, None) == 0.5
    assert res.violation(-1.0, 1.0, "u") == 0.5 and res.violation(-1.5, 1.5, "du") == 0.5
    met = res.metrics(start=1, y_min=0.0, y_max=2.0)
    assert met == {"rms_error": pytest.approx(np.sqrt(5 / 3)), "max_error": 2.0, "y_violation": 1.0,
                   "u_min": -0.5, "u_max": 1.5, "du_max_abs": 2.0, "steps_not_ok": 1}


def test_several_channels_give_one_number_per_channel():
    y = np.array([[0.0, 1.0], [2.0, 1.0], [1.0, -1.0]])
    res = _result(y, np.ones((3, 2)), np.zeros((3, 2)))
    np.testing.assert_allclose(res.rms_error(), [np.sqrt(5 / 3), 1.0])
    np.testing.assert_allclose(res.max_error(), [2.0, 1.0])
    np.testing.assert_allclose(res.violation([-0.5, 0.0], [1.5, 0.5]), [0.5, 1.0])
    with pytest.raises(ValueError, match="one per channel"):
        res.violation([0.0, 1.0, 2.0], None, "u")
    with pytest.raises(ValueError, match="stop <= 3"):         # steps, not steps × channels
        res.rms_error(0, 5)


@pytest.mark.parametrize("window", [(2, 1), (0, 5), (-1, 2)])
def test_a_bad_window_is_named(window):
    res = _result([0.0, 1.0, 3.0, 2.0], [0.5, -0.5, 1.5, 1.0], np.ones(4))
    with pytest.raises(ValueError, match="window"):
        res.rms_error(*window)


# -- SimulationResult.plot: any numbers of inputs and outputs ------------------------------------
def _two_by_two_run():
    import nmpc_teach as nt
    A = np.array([[0.9, 0.1, 0.0], [0.0, 0.8, 0.1], [0.05, 0.0, 0.85]])
    B = np.array([[0.1, 0.0], [0.0, 0.1], [0.05, 0.05]])
    model = nt.LinearModel(A, B, np.eye(3)[:2])
    s = nt.MPCSettings(Hp=10, Hu=3, Q=[1.0, 2.0], R=0.1, u_min=[-1, -0.5], u_max=[1, 0.5], du_min=-0.3,
                       du_max=0.3, y_max=[0.8, np.inf])
    ctrl = nt.NMPC(model, s)
    return nt.simulate(model, ctrl, np.array([1.0, 0.5]), 30, np.zeros(3), u0=[0.0, 0.0]), ctrl.settings


def _bound_lines(ax):
    return sorted(float(ln.get_ydata()[0]) for ln in ax.lines if ln.get_linestyle() == "--")


def test_plot_draws_a_two_input_two_output_run_with_its_references_and_bounds():
    from figure_checks import figure_problems
    res, s = _two_by_two_run()
    fig = res.plot(s, title="2 x 2")
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["output $y_1$", "output $y_2$", "input $u_1$", "input $u_2$", r"move $\Delta u_1$",
                      r"move $\Delta u_2$"]
    # y_1: y, r, one bound (y_max = 0.8); y_2: y, r and no bound (y_max = inf)
    assert [len(ax.lines) for ax in fig.axes] == [3, 2, 3, 3, 3, 3]
    assert [_bound_lines(ax) for ax in fig.axes] == [[0.8], [], [-1.0, 1.0], [-0.5, 0.5], [-0.3, 0.3], [-0.3, 0.3]]
    np.testing.assert_array_equal(fig.axes[3].lines[0].get_ydata(), res.u[:, 1])
    np.testing.assert_array_equal(fig.axes[1].lines[1].get_ydata(), res.r[:, 1])
    assert figure_problems(fig) == [] and fig._repr_png_()[:4] == b"\x89PNG"
    # keywords replace the settings' bounds; the wrong number of channels is refused by name
    assert _bound_lines(res.plot(s, y_max=[0.8, 0.9]).axes[1]) == [0.9]
    with pytest.raises(ValueError, match=r"u_min must be a number, None or 2 numbers"):
        res.plot(u_min=[0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match=r"the settings have nu=1, ny=1 but the run has 2 input"):
        import nmpc_teach as nt
        res.plot(nt.MPCSettings(Hp=3, Hu=2))


def test_the_closed_loop_helper_takes_a_two_input_run():
    from nmpc_teach.studies.qp_plane import plot_closed_loop
    res, s = _two_by_two_run()
    assert len(plot_closed_loop(res, s, "run").axes) == 6


def test_plot_of_a_siso_run_has_three_panels_and_marks_unsolved_steps():
    res = _result([0.0, 1.0, 3.0, 2.0], [0.5, -0.5, 1.5, 1.0], [1.0, 1.0, 1.0, 1.0])
    fig = res.plot(u_min=-1.0, u_max=2.0)
    assert len(fig.axes) == 3 and _bound_lines(fig.axes[1]) == [-1.0, 2.0] and _bound_lines(fig.axes[0]) == []
    crosses = [ln for ln in fig.axes[0].lines if ln.get_marker() == "x"]
    assert len(crosses) == 1 and crosses[0].get_xdata().tolist() == [3]
