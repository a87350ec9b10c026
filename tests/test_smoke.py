import numpy as np

import nmpc_teach as nt


def test_linear_loop_tracks_a_step():
    model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0])
    mpc = nt.NMPC(model, nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.01, u_min=-1, u_max=1))
    res = nt.simulate(model, mpc, np.ones(300), 200, [0.0, 0.0])
    assert res.ok.all()
    assert abs(res.y[-1] - 1.0) < 1e-3
