import numpy as np

import nmpc_teach as nt


def test_linear_loop_tracks_a_step():
    model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0])
    mpc = nt.NMPC(model, nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.01, u_min=-1, u_max=1))
    res = nt.simulate(model, mpc, np.ones(300), 200, [0.0, 0.0])
    assert res.ok.all()
    assert abs(res.y[-1] - 1.0) < 1e-3


def test_the_package_surface_shows_public_names_and_loads_heavy_controllers_when_asked():
    """``dir`` shows what a user calls (``fast_mode``), not the package's internals; every
    controller, estimator and Solution is a top-level name (the export rule of the README),
    the CasADi / python-control / do-mpc ones loaded on first use."""
    import subprocess
    import sys
    names = dir(nt)
    assert "fast_mode" in names and "simulate" in names and "FullNMPC" in names
    assert not {"_checks", "_SUBPACKAGES", "importlib", "models", "simulation_result"} & set(names)
    assert set(nt.__all__) <= set(names) and all(not n.startswith("_") for n in nt.__all__)
    for name in ("NMPC", "FullNMPC", "LinearMPC", "DoMPC", "Solution", "NewtonObserver",
                 "ExtendedKalmanFilter", "DoMPCEKF", "DoMPCMHE", "PastInformationCorrection",
                 "DisturbanceEstimator"):
        assert name in nt.__all__
    assert nt.FullNMPC is nt.controllers.FullNMPC and nt.Solution is nt.controllers.Solution
    assert "naive_output_constraint_solve" in dir(nt.controllers) and "importlib" not in dir(nt.controllers)
    assert "fast_mode" in dir(nt.studies) and "os" not in dir(nt.studies)
    code = ("import sys, nmpc_teach as nt\n"
            "print(sorted(m for m in ('casadi', 'control', 'do_mpc') if m in sys.modules))\n"
            "nt.LinearMPC\n"
            "print('control' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split("\n")[:2] == ["[]", "True"], out
