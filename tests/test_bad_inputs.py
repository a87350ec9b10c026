"""Bad input to the public API fails at the call with a ValueError naming the parameter.

Each case below went through silently (a wrong answer, NaN) or failed deep inside numpy /
a solver with a message that did not name the bad argument, before its check was added.
Cases already covered elsewhere (tests/test_models.py, test_controller.py, ...) are not
repeated. The last tests pin behaviour that is deliberate: a diverged plant is recorded
(Example 1's guard) or named by step (simulate), not hidden.
"""

import inspect
import re

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach import analysis, qp, simulation
from nmpc_teach.examples import systems
from nmpc_teach.studies import predictor as predictor_study
from nmpc_teach.correction import fit_row, fit_rows
from nmpc_teach.dashboards.correction import CorrectionDashboard
from nmpc_teach.examples import ge_li_lee as gll
from nmpc_teach.studies import claims_map as claims2
from nmpc_teach.studies import example2 as study2
from nmpc_teach.studies import mismatch as mismatch2
from nmpc_teach.examples import robot as rb
from nmpc_teach.studies import example1 as ex1
from systems_for_tests import model15

M = model15()
S = nt.MPCSettings(Hp=3, Hu=2)
OTHER_M = nt.LinearModel(np.eye(3), [1.0, 0.0, 0.0], [1.0, 0.0, 0.0])


def _mpc():
    return nt.NMPC(M, S)


def _sim(**kw):
    args = dict(plant=M, controller=_mpc(), reference=np.zeros(5), steps=5, x0=[0.1, 0.1])
    args.update(kw)
    return nt.simulate(**args)


def _pred():
    return nt.predict(M, [0.1, 0.1], 0.0, 3, 2)


CASES = {
    # MPCSettings: values of the wrong kind
    "settings Q string": (lambda: nt.MPCSettings(Hp=3, Hu=2, Q="a"), "Q must be a number"),
    "settings u_min string": (lambda: nt.MPCSettings(Hp=3, Hu=2, u_min="x"), "u_min must be a number"),
    "settings u_min bool": (lambda: nt.MPCSettings(Hp=3, Hu=2, u_min=True), "u_min must be a number"),
    "settings y_max nested list": (lambda: nt.MPCSettings(Hp=3, Hu=2, y_max=[[0.5]]), "y_max must be a number"),
    "settings soft_output string": (lambda: nt.MPCSettings(Hp=3, Hu=2, soft_output="yes"), "soft_output"),
    "settings soft_penalty None": (lambda: nt.MPCSettings(Hp=3, Hu=2, soft_penalty=None), "soft_penalty"),
    "settings Hp string": (lambda: nt.MPCSettings(Hp="3", Hu=2), "Hp must be an integer"),
    "settings Hp None": (lambda: nt.MPCSettings(Hp=None, Hu=2), "Hp must be an integer"),
    "settings apply_moves None": (lambda: nt.MPCSettings(Hp=3, Hu=2, apply_moves=None), "apply_moves"),
    # models
    "Model constant G of the wrong shape": (lambda: nt.Model(np.zeros(2), np.eye(3), [0, 1], [1, 0]),
                                            "G must have shape"),
    "Model constant b of the wrong shape": (lambda: nt.Model(np.zeros(2), np.eye(2), [0, 1, 2], [1, 0]),
                                            "b must have shape"),
    "Model constant G NaN": (lambda: nt.Model(np.zeros(2), np.full((2, 2), np.nan), [0, 1], [1, 0]),
                             "G must be finite"),
    "Model f string": (lambda: nt.Model("abc", np.eye(2), [0, 1], [1, 0]), "f must be"),
    "Model jacobian not callable": (lambda: nt.Model(np.zeros(2), np.eye(2), [0, 1], [1, 0], jacobian=3),
                                    "jacobian must be"),
    "StrictFeedbackModel g None": (lambda: nt.StrictFeedbackModel(lambda x: x, None, [1, 0]), "g must be"),
    "StrictFeedbackModel empty C": (lambda: nt.StrictFeedbackModel(lambda x: x, lambda x: x, []),
                                    "C must have at least one"),
    "Model.step state too long": (lambda: M.step([1.0, 2.0, 3.0], 0.0), r"x must have shape \(2,\)"),
    "Model.output state too long": (lambda: M.output([1.0, 2.0, 3.0]), r"x must have shape \(2,\)"),
    "Model.jacobian state too long": (lambda: M.jacobian([1.0, 2.0, 3.0], 0.0), r"x must have shape"),
    "Model.channel state too long": (lambda: M.channel([1.0, 2.0, 3.0], 0.0), r"x must have shape"),
    "LinearModel.step state too long": (lambda: OTHER_M.step([1.0, 2.0], 0.0), r"x must have shape \(3,\)"),
    "CorrectedModel.step state too long": (lambda: M.corrected([0, 0], [0, 0]).step([1, 2, 3], 0.0),
                                           r"x must have shape"),
    # predictor
    "predict model string": (lambda: nt.predict("m", [0, 0], 0.0, 3, 2), "model must be"),
    "predict Hp None": (lambda: nt.predict(M, [0, 0], 0.0, None, 2), "Hp must be an integer"),
    "prediction_error samples 0": (lambda: nt.prediction_error(M, [0, 0], 0, 3, 2, samples=0), "samples"),
    "prediction_error samples 2.5": (lambda: nt.prediction_error(M, [0, 0], 0, 3, 2, samples=2.5), "samples"),
    "prediction_error scale NaN": (lambda: nt.prediction_error(M, [0, 0], 0, 3, 2, scale=np.nan), "scale"),
    "prediction_error scale negative": (lambda: nt.prediction_error(M, [0, 0], 0, 3, 2, scale=-1), "scale"),
    "nonaffinity u_prev NaN": (lambda: nt.nonaffinity(M, [0, 0], np.nan, 3, 2), "u_prev must be finite"),
    "nonaffinity samples 0": (lambda: nt.nonaffinity(M, [0, 0], 0.0, 3, 2, samples=0), "samples"),
    "Prediction.outputs dU too short": (lambda: _pred().outputs([1.0]), r"dU must have shape \(2,\)"),
    "Prediction.outputs dU NaN": (lambda: _pred().outputs([np.nan, 0.0]), "dU must be finite"),
    "Prediction.states dU too long": (lambda: _pred().states([1.0, 2.0, 3.0]), "dU must have shape"),
    # NMPC
    "NMPC solver_options not a dict": (lambda: nt.NMPC(M, S, backend="cvxpy", solver_options=3),
                                       "solver_options must be"),
    "NMPC.step reference string": (lambda: _mpc().step([0, 0], 0.0, "a"), "reference must be"),
    "NMPC.step model string": (lambda: _mpc().step([0, 0], 0.0, 0.0, model="abc"), "model must be"),
    "NMPC.step model of another size": (lambda: _mpc().step([0, 0], 0.0, 0.0, model=OTHER_M),
                                        "model must be .* m=2"),
    # simulate
    "simulate steps None": (lambda: _sim(steps=None), "steps must be a positive integer"),
    "simulate steps inf": (lambda: _sim(steps=np.inf), "steps must be a positive integer"),
    "simulate ts 0": (lambda: _sim(ts=0.0), "ts must be positive"),
    "simulate ts negative": (lambda: _sim(ts=-1.0), "ts must be positive"),
    "simulate ts NaN": (lambda: _sim(ts=np.nan), "ts must be finite"),
    "simulate noise_std None": (lambda: _sim(noise_std=None), "noise_std"),
    "simulate reference string": (lambda: _sim(reference="abc"), "reference must be"),
    "simulate reference matrix": (lambda: _sim(reference=np.zeros((2, 3))), "reference must be .*1-D"),
    "simulate controller string": (lambda: _sim(controller="abc"), "controller must have"),
    "simulate observer int": (lambda: _sim(observer=3), "observer must be"),
    "simulate correction int": (lambda: _sim(correction=3), "correction must be"),
    "simulate output int": (lambda: _sim(output=3), "output must be"),
    "simulate output NaN": (lambda: _sim(output=lambda x: np.nan), "output.* non-finite"),
    "simulate output vector": (lambda: _sim(output=lambda x: [1.0, 2.0]), "output.* one number"),
    "simulate plant returns wrong shape": (lambda: _sim(plant=lambda x, u, k: np.zeros(3)),
                                           r"plant.* shape \(2,\)"),
    "simulate plant returns None": (lambda: _sim(plant=lambda x, u, k: None), r"plant.* shape \(2,\)"),
    "simulate controller of another size": (lambda: _sim(controller=nt.NMPC(OTHER_M, S)),
                                            "controller.model has m=3"),
    "simulate observer of another size": (lambda: _sim(observer=nt.NewtonObserver(OTHER_M)),
                                          "observer.model has m=3"),
    "simulate correction of another size": (lambda: _sim(correction=nt.PastInformationCorrection(OTHER_M)),
                                            "correction.model has m=3"),
    # observer
    "observer N string": (lambda: nt.NewtonObserver(M, N="3"), "N must be an integer"),
    "observer iterations None": (lambda: nt.NewtonObserver(M, iterations=None), "iterations"),
    "observer warm_start string": (lambda: nt.NewtonObserver(M, warm_start="no"), "warm_start"),
    "observer tol None": (lambda: nt.NewtonObserver(M, tol=None), "tol"),
    "observer fd_step None": (lambda: nt.NewtonObserver(M, fd_step=None), "fd_step"),
    "observer rcond string": (lambda: nt.NewtonObserver(M, rcond="a"), "rcond"),
    "observer output NaN": (lambda: nt.NewtonObserver(M, output=lambda x: np.nan), "output"),
    "observer output empty": (lambda: nt.NewtonObserver(M, output=lambda x: np.zeros(0)), "output"),
    "observer y string": (lambda: nt.NewtonObserver(M).update("a", 0.0), "y must be"),
    # correction
    "correction Hh string": (lambda: nt.PastInformationCorrection(M, Hh="2"), "Hh must be an integer"),
    "correction Hh None": (lambda: nt.PastInformationCorrection(M, Hh=None), "Hh must be an integer"),
    "correction start None": (lambda: nt.PastInformationCorrection(M, start=None), "start must be"),
    "correction gain_floor string": (lambda: nt.PastInformationCorrection(M, gain_floor="a"), "gain_floor"),
    "correction rcond negative": (lambda: nt.PastInformationCorrection(M, rcond=-1.0), "rcond"),
    "correction rcond string": (lambda: nt.PastInformationCorrection(M, rcond="a"), "rcond"),
    "correction bias_only string": (lambda: nt.PastInformationCorrection(M, bias_only="no"), "bias_only"),
    "correction update k negative": (lambda: nt.PastInformationCorrection(M).update([0, 0], 0.0, -1),
                                     "k must be at least 0"),
    "correction update k 2.5": (lambda: nt.PastInformationCorrection(M).update([0, 0], 0.0, 2.5),
                                "k must be an integer"),
    "correction update k None": (lambda: nt.PastInformationCorrection(M).update([0, 0], 0.0, None),
                                 "k must be an integer"),
    "fit_row NaN": (lambda: fit_row([np.nan, 1.0], [1.0, 2.0]), "a must be finite"),
    "fit_rows NaN": (lambda: fit_rows([[1.0, 2.0]], [[np.inf, 2.0]]), "C must be finite"),
    # dashboards
    "dashboard slider above range": (lambda: CorrectionDashboard(steps=40).update(Hh=1000), "Hh=1000 is outside"),
    "dashboard checkbox string": (lambda: CorrectionDashboard(steps=40).update(bias_only="no"), "bias_only"),
    # examples: Example 1
    "robot ts string": (lambda: rb.flexible_joint_robot(ts="a"), "ts must be a real number"),
    "robot ts None": (lambda: rb.flexible_joint_robot(ts=None), "ts must be a real number"),
    "robot params string": (lambda: rb.flexible_joint_robot(params="a"), "params must be"),
    "robot_plant rtol negative": (lambda: rb.robot_plant(rtol=-1.0), "rtol"),
    "robot_plant atol NaN": (lambda: rb.robot_plant(atol=np.nan), "atol"),
    "RobotParameters k string": (lambda: rb.RobotParameters(k="a"), "k must be"),
    "square_wave steps 0": (lambda: rb.square_wave(0), "steps must be at least 1"),
    "square_wave amplitude NaN": (lambda: rb.square_wave(10, amplitude=np.nan), "amplitude"),
    "robot_reference steps 0": (lambda: rb.robot_reference(0), "steps must be at least 1"),
    "robot_reference extra negative": (lambda: rb.robot_reference(10, extra=-1), "extra"),
    "robot_equilibrium x1 NaN": (lambda: rb.robot_equilibrium(np.nan), "x1 must be finite"),
    "unconstrained_gain Hp 0": (lambda: analysis.unconstrained_gain(rb.linearized_robot(), 0, 2, 1.0, 1.0),
                                "Hp must be at least 1"),
    "smallest_stable_horizon Hp_max 0": (lambda: ex1.smallest_stable_horizon(Hp_max=0), "Hp_max"),
    # examples: Example 2
    "GeLiLeePlant sin_factor string": (lambda: gll.ge_li_lee_plant(sin_factor="a"), "sin_factor"),
    "ge_li_lee_settings soft_output string": (lambda: gll.ge_li_lee_settings(soft_output="yes"),
                                              "soft_output"),
    "innovation_ratio row out of range": (lambda: study2.innovation_ratio(np.zeros((10, 2)), row=5), "row"),
    "run_example2 start after the run": (lambda: study2.run_example2(steps=10, start=20), "start must satisfy"),
    "run_example2 steps 0": (lambda: study2.run_example2(steps=0), "steps must be at least 1"),
    "x1_escape_drive n 1": (lambda: claims2.x1_escape_drive(n=1), "n must be at least 2"),
    "x1_escape_drive x_max 0": (lambda: claims2.x1_escape_drive(x_max=0.0), "x_max must be positive"),
    "x1_escape_drive blend NaN": (lambda: claims2.x1_escape_drive(blend=np.nan), "blend must be finite"),
    # systems and qp
    "double_integrator ts string": (lambda: systems.double_integrator(ts="a"), "ts must be"),
    "exact_horizon NaN counted as exact": (lambda: predictor_study.exact_horizon([0.0, np.nan]), "errors must not"),
    "exact_horizon tol negative": (lambda: predictor_study.exact_horizon([0.0], tol=-1.0), "tol"),
    "check_exact_horizon answer string": (lambda: predictor_study.check_exact_horizon(M, "a"), "answer"),
    "qp_matrices u_prev NaN": (lambda: qp.qp_matrices(S, _pred(), np.nan, np.zeros(3)), "u_prev must be finite"),
    "qp_matrices reference too long": (lambda: qp.qp_matrices(S, _pred(), 0.0, np.zeros(5)),
                                       "reference must hold Hp=3"),
    "qp_matrices settings and prediction disagree": (
        lambda: qp.qp_matrices(nt.MPCSettings(Hp=4, Hu=2), _pred(), 0.0, np.zeros(4)), "prediction has Hp=3"),
}


def _obs(**kw):
    return nt.NewtonObserver(M, **kw)        # m = 2, one output: N = 2, one input per window


def _h_obs():
    return nt.NewtonObserver(M, output=lambda x: [x[0], x[0] * x[1]])


def _run():
    return _sim()


def _lin_mpc(**kw):
    from nmpc_teach.controllers.linear_mpc import LinearMPC
    return LinearMPC(M, S, **kw)


def _lm():
    from nmpc_teach.controllers import linear_mpc
    return linear_mpc


def _controllers():
    import nmpc_teach.controllers
    return nmpc_teach.controllers


def _lc():
    from nmpc_teach.studies import linear_comparison
    return linear_comparison


# second audit: each case below raised a numpy / python-control error that did not name the
# argument, or went through silently, before its check was added
CASES.update({
    # observer: public window methods (the per-update _newton / _evaluate stay unchecked)
    "observer.H x0 too long": (lambda: _obs().H([0.1, 0.2, 0.3], [0.0]), r"x0 must have shape \(2,\)"),
    "observer.window x0 too short": (lambda: _obs().window([0.1], [0.0]), r"x0 must have shape \(2,\)"),
    "observer.jacobian_H x0 too long": (lambda: _obs().jacobian_H([0.1, 0.2, 0.3], [0.0]), "x0 must have"),
    "observer.jacobian_H fd x0 too long": (lambda: _obs(jacobian="finite-difference").jacobian_H(
        [0.1, 0.2, 0.3], [0.0]), "x0 must have"),
    "observer.h x too long": (lambda: _h_obs().h([0.1, 0.2, 0.3]), r"x must have shape \(2,\)"),
    "observer.dh x too long": (lambda: _h_obs().dh([0.1, 0.2, 0.3]), r"x must have shape \(2,\)"),
    "observer.h x NaN": (lambda: _obs().h([np.nan, 0.0]), "x must be finite"),
    "observer.H too many inputs": (lambda: _obs().H([0.1, 0.2], [0.0, 1.0]), r"inputs must be N-1=1"),
    "observer.window no inputs": (lambda: _obs().window([0.1, 0.2], []), r"inputs must be N-1=1"),
    "observer.jacobian_H too many inputs": (lambda: _obs().jacobian_H([0.1, 0.2], [0.0, 1.0, 2.0]),
                                            r"inputs must be N-1=1"),
    "observer.H inputs NaN": (lambda: _obs().H([0.1, 0.2], [np.nan]), "inputs must be"),
    # simulation
    "reference_window Hp 0": (lambda: nt.simulation.reference_window(np.zeros(5), 0, 0),
                              "Hp must be at least 1"),
    "reference_window Hp 2.5": (lambda: nt.simulation.reference_window(np.zeros(5), 0, 2.5),
                                "Hp must be an integer"),
    "reference_window Hp string": (lambda: nt.simulation.reference_window(np.zeros(5), 0, "3"),
                                   "Hp must be an integer"),
    "reference_window k negative": (lambda: nt.simulation.reference_window(np.zeros(5), -3, 2), "k must be"),
    "reference_window reference NaN": (lambda: nt.simulation.reference_window([0.0, np.nan], 0, 2),
                                       "reference must be"),
    "violation unknown signal": (lambda: _run().violation(0.0, 1.0, signal="x"), "signal must be one of"),
    "violation signal t": (lambda: _run().violation(0.0, 1.0, signal="t"), "signal must be one of"),
    "violation lo > hi": (lambda: _run().violation(1.0, 0.0), "lo must be ≤ hi"),
    "violation lo NaN": (lambda: _run().violation(np.nan, 1.0), "lo must be finite"),
    "metrics y_min > y_max": (lambda: _run().metrics(y_min=1.0, y_max=0.0), "lo must be ≤ hi"),
    "rms_error start 1.5": (lambda: _run().rms_error(1.5), "start must be an integer"),
    "max_error stop string": (lambda: _run().max_error(0, "3"), "stop must be an integer"),
    "metrics start 0.5": (lambda: _run().metrics(start=0.5), "start must be an integer"),
    "simulate reference returns a vector": (lambda: _sim(reference=lambda k: [0.1, 0.2]),
                                            "reference.* one number"),
    "simulate reference returns an array": (lambda: _sim(reference=lambda k: np.zeros(3)),
                                            "reference.* one number"),
    "simulate reference returns NaN": (lambda: _sim(reference=lambda k: np.nan if k > 2 else 0.0),
                                       "reference.* non-finite .* k=3"),
    "simulate reference returns inf": (lambda: _sim(reference=lambda k: np.inf), "reference.* non-finite"),
    # correction
    "channel_coefficients x too long": (lambda: nt.correction.channel_coefficients(M, [0.1, 0.2, 0.3]),
                                        r"x must have shape \(2,\)"),
    "channel_coefficients x NaN": (lambda: nt.correction.channel_coefficients(M, [np.nan, 0.2]),
                                   "x must be finite"),
    "channel_coefficients model string": (lambda: nt.correction.channel_coefficients("m", [0.1, 0.2]),
                                          "model must be"),
    "fit_row rcond string": (lambda: fit_row([1.0, 2.0], [1.0, 2.0], rcond="a"), "rcond"),
    "fit_rows bias_only string": (lambda: fit_rows([[1.0, 2.0]], [[1.0, 2.0]], bias_only="no"), "bias_only"),
    # qp enumeration
    "enumeration P of the wrong shape": (lambda: qp.solve_qp_enumeration(np.eye(3), np.zeros(2),
                                                                         np.eye(2), np.ones(2)), r"P must have"),
    "enumeration A of the wrong width": (lambda: qp.solve_qp_enumeration(np.eye(2), np.zeros(2),
                                                                         np.ones((2, 3)), np.ones(3)), "A must have"),
    "enumeration b of the wrong length": (lambda: qp.solve_qp_enumeration(np.eye(2), np.zeros(2),
                                                                          np.eye(2), np.ones(3)), "A must have"),
    "enumeration q matrix": (lambda: qp.solve_qp_enumeration(np.eye(2), np.zeros((2, 2)), np.eye(2),
                                                             np.ones(2)), "q must be"),
    "enumeration P NaN": (lambda: qp.solve_qp_enumeration(np.full((2, 2), np.nan), np.zeros(2), np.eye(2),
                                                          np.ones(2)), "P must be finite"),
    "enumeration b NaN": (lambda: qp.solve_qp_enumeration(np.eye(2), np.zeros(2), np.eye(2),
                                                          [1.0, np.nan]), "b must be finite"),
    "enumeration b inf": (lambda: qp.solve_qp_enumeration(np.eye(2), np.zeros(2), np.eye(2),
                                                          [1.0, np.inf]), "b must be finite"),
    "enumeration tol negative": (lambda: qp.solve_qp_enumeration(np.eye(2), np.zeros(2), np.eye(2),
                                                                 np.ones(2), tol=-1.0), "tol"),
    "enumeration max_active 1.5": (lambda: qp.solve_qp_enumeration(np.eye(2), np.zeros(2), np.eye(2),
                                                                   np.ones(2), max_active=1.5), "max_active"),
    # Example 2 studies: refused before any run
    "horizon_study no horizons": (lambda: mismatch2.horizon_study(Hhs=()), "Hhs must be a non-empty"),
    "horizon_study horizon 0": (lambda: mismatch2.horizon_study(Hhs=(1, 0), steps=10, start=5), "Hhs entry"),
    "mismatch_study no plants": (lambda: mismatch2.mismatch_study(plants={}), "plants must be a non-empty"),
    "mismatch_study no cases": (lambda: mismatch2.mismatch_study(cases=()), "cases must be a non-empty"),
    "mismatch_study bad plant keyword": (lambda: mismatch2.mismatch_study(plants={"p": {"gain": 2}}), "plants"),
    # Example 2's claims map and thresholds: bad grids refused before any run, naming the value
    "claims_map empty sin grid": (lambda: claims2.claims_map(sin_factors=()), r"sin_factors must be a non-empty"),
    "claims_map sin grid a string": (lambda: claims2.claims_map(sin_factors="0 4"), r"sin_factors must be a non-empty"),
    "claims_map sin factor NaN": (lambda: claims2.claims_map(sin_factors=(0.0, np.nan)),
                                  r"sin_factors\[1\] must be a finite number, got nan"),
    "claims_map sin factor string": (lambda: claims2.claims_map(sin_factors=(0.0, "4")),
                                     r"sin_factors\[1\] must be a finite number, got '4'"),
    "claims_map sin grid decreasing": (lambda: claims2.claims_map(sin_factors=(4.0, 2.0)),
                                       r"sin_factors must be increasing, got \[4.0, 2.0\]"),
    "claims_map sin factor twice": (lambda: claims2.claims_map(sin_factors=(1.0, 1.0)), r"sin_factors holds a value twice"),
    "claims_map product factor bool": (lambda: claims2.claims_map(product_factors=(True,)),
                                       r"product_factors\[0\] must be a number or None \(off\), got True"),
    "claims_map product factor inf": (lambda: claims2.claims_map(product_factors=(None, np.inf)),
                                      r"product_factors\[1\] must be a finite number or None \(off\), got inf"),
    "claims_map start after the run": (lambda: claims2.claims_map(steps=100, start=100), "start must satisfy"),
    "claim_thresholds one factor": (lambda: claims2.claim_thresholds(sin_factors=(4.0,)), "at least two values"),
    "claim_thresholds tol 0": (lambda: claims2.claim_thresholds(tol=0.0), "tol must be positive"),
    "claim_thresholds grid not a map": (lambda: claims2.claim_thresholds(grid={}), "grid must be a ClaimsMap"),
    "claim_thresholds product factor NaN": (lambda: claims2.claim_thresholds(product_factor=np.nan), "product_factor"),
    "fold_threshold drive NaN": (lambda: claims2.fold_threshold(drive=np.nan), "drive must be finite"),
    # linear_mpc (python-control)
    "LinearMPC ftol string": (lambda: _lin_mpc(ftol="a"), "ftol must be"),
    "LinearMPC ftol None": (lambda: _lin_mpc(ftol=None), "ftol must be"),
    "LinearMPC maxiter string": (lambda: _lin_mpc(maxiter="a"), "maxiter must be"),
    "LinearMPC constraint_tol None": (lambda: _lin_mpc(constraint_tol=None), "constraint_tol"),
    "LinearMPC warm_start string": (lambda: _lin_mpc(warm_start="no"), "warm_start"),
    "LinearMPC scale_cost string": (lambda: _lin_mpc(scale_cost="no"), "scale_cost"),
    "LinearMPC.solve x too long": (lambda: _lin_mpc().solve([0.1, 0.2, 0.3], 0.0, np.zeros(3)),
                                   r"x must have shape \(2,\)"),
    "LinearMPC.solve reference too short": (lambda: _lin_mpc().solve([0.1, 0.2], 0.0, np.zeros(2)),
                                            "reference must have Hp=3"),
    "LinearMPC.solve u_prev NaN": (lambda: _lin_mpc().solve([0.1, 0.2], np.nan, np.zeros(3)), "u_prev"),
    "LinearMPC.predict_outputs x too long": (lambda: _lin_mpc().predict_outputs([0.1, 0.2, 0.3], 0.0, [0, 0]),
                                             r"x must have shape \(2,\)"),
    "LinearMPC.predict_outputs dU too long": (lambda: _lin_mpc().predict_outputs([0.1, 0.2], 0.0, [0, 0, 0]),
                                              "dU must be Hu=2"),
    "LinearMPC.violation dU NaN": (lambda: _lin_mpc().violation([0.1, 0.2], 0.0, [np.nan, 0]), "dU must be"),
    "LinearMPC.cost reference too long": (lambda: _lin_mpc().cost([0.1, 0.2], 0.0, np.zeros(4), [0, 0]),
                                          "reference must have Hp=3"),
    "Linearization.step x too long": (lambda: _lm().linearize(M).step([0.1, 0.2, 0.3], 0.0),
                                      r"x must have shape \(2,\)"),
    "velocity_form not a Linearization": (lambda: _lm().velocity_form(M), "lin must be a Linearization"),
    "MoveBlocking Hu 0": (lambda: _lm().MoveBlocking(0), "Hu must be at least 1"),
    "MoveBlocking Hu 2.5": (lambda: _lm().MoveBlocking(2.5), "Hu must be an integer"),
    "operating_point model string": (lambda: _lm().operating_point("m", 0.5), "model must be"),
    "operating_point u_guess NaN": (lambda: _lm().operating_point(M, 0.5, u_guess=np.nan), "u_guess"),
    "naive_output_constraint_solve settings dict": (lambda: _controllers().naive_output_constraint_solve(M, {"Hp": 3},
                                                                                                [0.1, 0.2]),
                                                    "settings must be"),
    "move_agreement n 0": (lambda: _lc().move_agreement(M, S, n=0), "n must be at least 1"),
    "move_agreement scale NaN": (lambda: _lc().move_agreement(M, S, scale=np.nan), "scale"),
    "Timed controller string": (lambda: _lc().Timed("abc"), "controller must have"),
    "compare_controllers no controllers": (lambda: _lc().compare_controllers(M, {}, np.zeros(5), 5, [0, 0]),
                                           "controllers must be a non-empty"),
    "compare_controllers controller string": (lambda: _lc().compare_controllers(M, {"a": "b"}, np.zeros(5), 5,
                                                                                [0, 0]), r"controllers\['a'\]"),
    "compare_controllers start after the run": (lambda: _lc().compare_controllers(M, {"ours": _mpc()},
                                                                                  np.zeros(5), 5, [0, 0],
                                                                                  start=5),
                                                "start must be at most 4"),
    "example2_comparison amplitude string": (lambda: _lc().example2_comparison(5, amplitude="a"), "amplitude"),
})

# models checked at the door, the plant's protocol and the bounds' infinities (issue 17): each
# case below was accepted and failed later with a message naming the wrong part (numpy's
# "cannot reshape array of size 3 into shape (2,)", "G must have shape (3, 3)" for a C of
# length 3, "linear must have shape (1, 1)" for C=None, a bare TypeError of the plant), or
# went through silently (a 2x2 C flattened, u_min=inf read as "no bound")
_G2 = lambda x: np.array([0.3, 1.0])              # noqa: E731
_F2 = lambda x: np.array([0.1 * x[0], 0.2 * x[1]])  # noqa: E731


def _inv_x1(x):
    return np.array([1.0 / x[0], 0.5 * x[1]])      # numpy: inf at x1 = 0, with a warning


CASES.update({
    "StrictFeedbackModel f of 3 entries for 2 states": (
        lambda: nt.StrictFeedbackModel(lambda x: np.zeros(3), _G2, [0.0, 1.0]),
        r"f\(x\) must return an array of shape \(2,\) \(C has 2 entries.*got shape \(3,\)"),
    "StrictFeedbackModel g of 3 entries for 2 states": (
        lambda: nt.StrictFeedbackModel(_F2, lambda x: np.ones(3), [0.0, 1.0]),
        r"g\(x\) must return an array of shape \(2,\).*got shape \(3,\)"),
    "StrictFeedbackModel C of 3 entries for a 2-state f": (
        lambda: nt.StrictFeedbackModel(_F2, _G2, [0.0, 1.0, 0.0]),
        r"f\(x\) must return an array of shape \(3,\) \(C has 3 entries.* either f or C"),
    "StrictFeedbackModel C 2x2": (lambda: nt.StrictFeedbackModel(_F2, _G2, np.eye(2)),
                                  r"StrictFeedbackModel is single-input single-output .* got shape \(2, 2\)"),
    "StrictFeedbackModel C None": (lambda: nt.StrictFeedbackModel(_F2, _G2, None), r"C must be one row .* got None"),
    "StrictFeedbackModel C string": (lambda: nt.StrictFeedbackModel(_F2, _G2, "ab"), r"C must be one row"),
    "StrictFeedbackModel f returns a string": (lambda: nt.StrictFeedbackModel(lambda x: "ab", _G2, [0, 1]),
                                               r"f\(x\) must return an array of numbers of shape \(2,\)"),
    "StrictFeedbackModel f raises at zero": (
        lambda: nt.StrictFeedbackModel(lambda x: np.array([1 / float(x[0]), 0.0]), _G2, [0, 1]),
        r"f\(x\) raised ZeroDivisionError.* x_check=zeros\(2\) \(the default\).*pass x_check="),
    "StrictFeedbackModel f inf at zero": (lambda: nt.StrictFeedbackModel(_inv_x1, _G2, [0, 1]),
                                          r"f\(x\) returned a non-finite value at x_check=zeros\(2\).*pass x_check="),
    "StrictFeedbackModel f NaN at the given x_check": (
        lambda: nt.StrictFeedbackModel(lambda x: np.array([np.sqrt(x[0]), 0.0]), _G2, [0, 1], x_check=[-1.0, 0.0]),
        r"f\(x\) returned a non-finite value at x_check=\[-1, 0\]: \[nan, 0\]"),
    "StrictFeedbackModel x_check too long": (lambda: nt.StrictFeedbackModel(_F2, _G2, [0, 1], x_check=[0, 0, 0]),
                                             r"x_check must have shape \(2,\)"),
    "StrictFeedbackModel x_check NaN": (lambda: nt.StrictFeedbackModel(_F2, _G2, [0, 1], x_check=[np.nan, 0]),
                                        "x_check must be finite"),
    "StrictFeedbackModel jacobian not a pair": (
        lambda: nt.StrictFeedbackModel(_F2, _G2, [0, 1], jacobian=lambda x, u: np.eye(2)),
        r"jacobian\(x, u\) must return a pair \(A, B\)"),
    "StrictFeedbackModel jacobian A 3x3": (
        lambda: nt.StrictFeedbackModel(_F2, _G2, [0, 1], jacobian=lambda x, u: (np.eye(3), [0.0, 1.0])),
        r"jacobian\(x, u\)\[0\] \(A\) must be an array of shape \(2, 2\).*got shape \(3, 3\)"),
    "StrictFeedbackModel linear of another size": (
        lambda: nt.StrictFeedbackModel(_F2, _G2, [0, 1], linear=np.eye(3)),
        r"linear must have shape \(2, 2\) \(C has 2 entries"),
    "Model G(x) flat": (lambda: nt.Model(lambda x: np.zeros(2), lambda x: np.eye(2).ravel(), [0, 1], [1, 0]),
                        r"G\(x\) must return an array of shape \(2, 2\).*got shape \(4,\)"),
    "Model b(x) of 3 entries": (lambda: nt.Model(lambda x: np.zeros(2), np.eye(2), lambda x: np.ones(3), [1, 0]),
                                r"b\(x\) must return shape \(2,\) \(one row per state: C has 2 entries.*got shape \(3,\)"),
    "Model constant f for a C of 3": (lambda: nt.Model(np.zeros(2), np.eye(2), [0, 1], [1, 0, 0]),
                                      r"f must have shape \(3,\) \(C has 3 entries: m=3 states\), got shape \(2,\)"),
    "Model constant G flat": (lambda: nt.Model(np.zeros(2), np.ones(4), [0, 1], [1, 0]),
                              r"G must have shape \(2, 2\).*got shape \(4,\)"),
    "Model C of another length than m": (lambda: nt.Model(np.zeros(2), np.eye(2), [0, 1], [1, 0, 0], m=2),
                                         r"C must have m=2 entries \(one per state\), got shape \(3,\)"),
    "Model C 2x3 for 2 states": (lambda: nt.Model(np.zeros(2), np.eye(2), [0, 1], np.ones((2, 3)), m=2),
                                 r"C must have m=2 columns \(one per state\), got shape \(2, 3\)"),
    "Model b(x) with 3 columns for nu=2": (
        lambda: nt.Model(np.zeros(2), np.eye(2), lambda x: np.ones((2, 3)), np.eye(2), nu=2),
        r"b\(x\) must return shape \(2, 2\).*got shape \(2, 3\): 3 columns, that is 3 inputs"),
    "Model constant b with 3 columns for nu=2": (
        lambda: nt.Model(np.zeros(2), np.eye(2), np.ones((2, 3)), np.eye(2), nu=2),
        r"b must have shape \(2, 2\).*got shape \(2, 3\)"),
    "Model G(x) NaN at zero": (lambda: nt.Model(lambda x: np.zeros(2), lambda x: np.log(x[0]) * np.eye(2), [0, 1],
                                                [1, 0]), r"G\(x\) returned a non-finite value.*pass x_check="),
    "LinearModel C 2x3": (lambda: nt.LinearModel(np.eye(2), [0, 1], np.ones((2, 3))),
                          r"LinearModel: C must have 2 columns, shape \(2,\) or \(ny, 2\).*got shape \(2, 3\)"),
    "LinearModel B 3x2": (lambda: nt.LinearModel(np.eye(2), np.ones((3, 2)), [1, 0]),
                          r"LinearModel: B must have 2 rows, shape \(2,\) or \(2, nu\).*got shape \(3, 2\)"),
    # MPCSettings: the wrong infinity, a lower bound above its upper bound (both values named)
    "settings u_min +inf": (lambda: nt.MPCSettings(Hp=3, Hu=2, u_min=np.inf),
                            r"u_min=inf is a lower bound of \+inf, which no value satisfies"),
    "settings du_max -inf": (lambda: nt.MPCSettings(Hp=3, Hu=2, du_max=-np.inf),
                             r"du_max=-inf is an upper bound of -inf"),
    "settings y_max -inf": (lambda: nt.MPCSettings(Hp=3, Hu=2, y_max=-np.inf), r"y_max=-inf is an upper bound"),
    "settings du_min +inf": (lambda: nt.MPCSettings(Hp=3, Hu=2, du_min=np.inf), r"du_min=inf is a lower bound"),
    "settings y_min +inf": (lambda: nt.MPCSettings(Hp=3, Hu=2, y_min=np.inf), r"y_min=inf is a lower bound"),
    "settings u_max -inf": (lambda: nt.MPCSettings(Hp=3, Hu=2, u_max=-np.inf), r"u_max=-inf is an upper bound"),
    "settings du_min above du_max": (lambda: nt.MPCSettings(Hp=3, Hu=2, du_min=-0.1, du_max=-0.2),
                                     r"du_min=-0.1 is above du_max=-0.2"),
    "settings u_min above u_max": (lambda: nt.MPCSettings(Hp=3, Hu=2, u_min=2.0, u_max=1.0),
                                   r"u_min=2.0 is above u_max=1.0: no value satisfies both"),
    # simulate: the plant's call protocol plant(x, u, k)
    "simulate two-argument plant": (lambda: _sim(plant=lambda x, u: M.step(x, u)),
                                    r"plant must be callable as plant\(x, u, k\).*signature \(x, u\): add the step k"),
    "simulate four-argument plant": (lambda: _sim(plant=lambda x, u, k, d: M.step(x, u)),
                                     r"plant must be callable as plant\(x, u, k\).*does not accept"),
    "simulate plant object with __call__(x, u)": (lambda: _sim(plant=_TwoArgumentPlant()),
                                                  r"_TwoArgumentPlant has the signature \(x, u\)"),
    "simulate plant without a signature": (lambda: _sim(plant=_no_signature_plant()),
                                           r"plant must be callable as plant\(x, u, k\).* at step 0 raised TypeError"),
    "DivergenceGuard two-argument plant": (lambda: simulation.DivergenceGuard(lambda x, u: x),
                                           r"plant must be callable as plant\(x, u, k\)"),
    # FullNMPC's starts: at least one, a seed for the random ones
    "FullNMPC starts 0": (lambda: _full(starts=0), r"starts must be"),
    "FullNMPC starts 1.5": (lambda: _full(starts=1.5), r"starts must be"),
    "FullNMPC seed -1": (lambda: _full(seed=-1), r"seed must be"),
})


def _full(**kw):
    from nmpc_teach.controllers.full_nmpc import FullNMPC
    return FullNMPC(M, S, **kw)


class _TwoArgumentPlant:
    def __call__(self, x, u):
        return M.step(x, u)


class _NoSignaturePlant:
    """A plant whose signature inspect cannot read (as some extension callables): the call
    protocol is checked at its first call instead."""
    __signature__ = "unreadable"

    def __call__(self, x, u):
        return M.step(x, u)


def _no_signature_plant():
    with pytest.raises(TypeError):
        inspect.signature(_NoSignaturePlant())
    return _NoSignaturePlant()


@pytest.mark.parametrize("call, match", list(CASES.values()), ids=list(CASES))
def test_bad_input_raises_value_error_naming_it(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("call", [lambda: nt.MPCSettings(Hp="3", Hu=2),
                                  lambda: nt.NewtonObserver(M, warm_start="no"),
                                  lambda: rb.flexible_joint_robot(ts=None)])
def test_a_value_of_the_wrong_kind_is_also_a_type_error(call):
    with pytest.raises(TypeError):
        call()


def test_good_input_of_numpy_types_is_still_accepted():
    s = nt.MPCSettings(Hp=np.int64(3), Hu=np.int32(2), u_min=np.float64(-1.0), soft_output=np.bool_(True),
                       y_max=1.0)
    assert (s.Hp, s.Hu, s.u_min, s.soft_output) == (3, 2, -1.0, True)
    res = nt.simulate(M, nt.NMPC(M, s), np.zeros(5), np.int64(5), [0.1, 0.1], ts=np.float64(0.5))
    np.testing.assert_allclose(res.t, 0.5 * np.arange(5))
    assert nt.PastInformationCorrection(M).update([0.1, 0.1], 0.0, np.int64(0)) is None


def test_dashboard_accepts_the_ends_of_its_ranges_and_rejects_just_outside():
    from nmpc_teach.dashboards import check_control_value
    w = CorrectionDashboard(steps=40).controls["Hh"]
    check_control_value("Hh", w, w.min)
    check_control_value("Hh", w, w.max)
    with pytest.raises(ValueError, match="Hh=.* is outside"):
        check_control_value("Hh", w, w.min - 1)


# -- deliberate behaviour: recorded or named, not hidden ---------------------------------
def test_simulate_names_the_step_at_which_the_plant_diverges():
    def plant(x, u, k):
        return np.array([np.nan, 0.0]) if k == 2 else M.step(x, u)
    with pytest.raises(FloatingPointError, match="non-finite at step 2") as info:
        _sim(plant=plant)
    assert isinstance(info.value, nt.SimulationStopped) and "nmpc_teach.DivergenceGuard(plant" in str(info.value)


def test_a_run_that_blows_up_keeps_its_steps():
    """The steps before a non-finite state are the same as those of the run that did not
    blow up; the last step's status says where and why."""
    full = _sim(steps=5)

    def plant(x, u, k):
        return np.array([np.inf, 0.0]) if k == 3 else M.step(x, u)
    with pytest.raises(nt.SimulationStopped) as info:
        _sim(plant=plant)
    res, err = info.value.result, info.value
    assert err.step == 3 and res.y.shape == (4,) and res.x.shape == (5, 2) and np.isinf(res.x[4, 0])
    np.testing.assert_array_equal(res.u, full.u[:4])
    np.testing.assert_array_equal(res.x[:4], full.x[:4])
    assert list(res.status[:3]) == list(full.status[:3]) and not res.ok[3]
    assert res.status[3].startswith("stopped: the plant state became non-finite at step 3: x(4)=[inf, 0]")


def test_a_controller_that_raises_keeps_the_run_and_its_error_type():
    class Failing:
        def __init__(self):
            self.inner, self.model, self.Hp, self.calls = _mpc(), M, 3, 0

        def step(self, x, u_prev, reference, model=None):
            self.calls += 1
            if self.calls == 3:
                raise RuntimeError("the solver gave up\nsecond line")
            return self.inner.step(x, u_prev, reference)

        def reset(self):
            pass
    with pytest.raises(RuntimeError, match="the solver gave up") as info:
        _sim(controller=Failing())
    res = info.value.result
    assert res.y.shape == (3,) and res.ok[:2].all() and np.isnan(res.u[2]) and np.isnan(res.x[3]).all()
    assert res.status[2] == "stopped: the controller raised RuntimeError: the solver gave up"
    assert any(".result" in note for note in info.value.__notes__)


def test_divergence_guard_is_public():
    assert nt.DivergenceGuard is simulation.DivergenceGuard and "DivergenceGuard" in nt.__all__
    assert "SimulationStopped" in nt.__all__ and issubclass(nt.SimulationStopped, FloatingPointError)


def test_example1_guard_records_divergence_instead_of_raising():
    def plant(x, u, k):
        return np.full(4, np.inf) if k >= 3 else np.asarray(x, dtype=float)
    guard = simulation.DivergenceGuard(plant, limit=10.0)
    x = np.zeros(4)
    for k in range(6):
        x = guard(x, 0.0, k)
    assert guard.diverged_at == 3
    np.testing.assert_array_equal(x, np.zeros(4))          # held, not overflowed



def test_the_plant_check_does_not_call_the_plant_and_a_type_error_inside_it_is_not_relabelled():
    calls = []

    def plant(x, u, k):
        calls.append(k)
        return M.step(x, u)
    _sim(plant=plant)
    assert calls == [0, 1, 2, 3, 4]                         # no extra call to check the protocol

    def broken(x, u, k):
        return M.step(x, u) + "a"                            # a bug inside the plant
    with pytest.raises(TypeError) as info:
        _sim(plant=broken)
    assert not isinstance(info.value, ValueError)


def test_a_model_not_defined_at_zero_constructs_with_x_check():
    model = nt.StrictFeedbackModel(_inv_x1, _G2, [0.0, 1.0], x_check=[1.0, 0.0])
    np.testing.assert_allclose(model.step([2.0, 1.0], 0.5), [0.5 + 0.3, 0.5 + 0.5])
    np.testing.assert_array_equal(model.x_check, [1.0, 0.0])


# -- a model that returns NaN during a run: one outcome on every backend ---------------------
def _sqrt_model(drift=0.0):
    """``x1(k+1) = x1 + drift`` (the prediction of x1 does not depend on u) and
    ``x2(k+1) = 0.5 x2 + 0.1 sqrt(1 − x1) + u``, ``y = x2``: NaN once x1 > 1."""
    return nt.StrictFeedbackModel(lambda x: np.array([x[0] + drift, 0.5 * x[1] + 0.1 * np.sqrt(1.0 - x[0])]),
                                  lambda x: np.array([0.0, 1.0]), [0.0, 1.0], name="sqrt(1 - x1) model")


def _backends(model, **kw):
    from nmpc_teach.controllers.do_mpc import DoMPC
    from nmpc_teach.controllers.full_nmpc import FullNMPC
    s = nt.MPCSettings(Hp=3, Hu=2, u_min=-1.0, u_max=1.0, **kw)
    return {"daqp": nt.NMPC(model, s), "cvxpy": nt.NMPC(model, s, backend="cvxpy"), "FullNMPC": FullNMPC(model, s),
            "iterated": nt.NMPC(model, s.replace(method="linearized"), iterations=3), "DoMPC": DoMPC(model, s)}


def _drifting_plant(x, u, k):
    """The true plant: x1 drifts up by 0.1 a step whatever the input (into the model's NaN region),
    and stays finite there."""
    return np.array([x[0] + 0.1, 0.5 * x[1] + 0.1 * np.sqrt(max(1.0 - x[0], 0.0)) + u])


def test_a_model_returning_nan_mid_run_holds_the_input_with_one_status_on_every_backend():
    model = _sqrt_model()
    for name, ctrl in _backends(model).items():
        with np.errstate(invalid="ignore"):
            res = nt.simulate(_drifting_plant, ctrl, 0.2 * np.ones(8), 8, [0.55, 0.0])
        bad = res.x[:-1, 0] > 1.0
        assert bad.tolist() == [False] * 5 + [True] * 3, name
        assert list(res.status[:5]) == ["optimal"] * 5 and res.ok[:5].all(), name
        for k in np.flatnonzero(bad):
            assert res.du[k] == 0.0 and res.u[k] == res.u[k - 1] and not res.ok[k], (name, k)
            assert res.status[k] == ("model_error: sqrt(1 - x1) model returned a non-finite value at "
                                     f"x=[{res.x[k, 0]:.6g}, {res.x[k, 1]:.6g}]"), (name, k)
        assert res.status[5].startswith("model_error: sqrt(1 - x1) model returned a non-finite value at x=[1.05, ")


@pytest.mark.parametrize("drift, x, status", [
    (0.0, [1.2, 0.1], "model_error: sqrt(1 - x1) model returned a non-finite value at x=[1.2, 0.1]"),
    # finite at x(k) = [0.8, 0.1], not at the next nominal state x1 = 1.1 (x2 = 0.05 + 0.1 sqrt(0.2) + 0.2)
    (0.3, [0.8, 0.1], "model_error: sqrt(1 - x1) model returned a non-finite value at x=[1.1, 0.294721], "
                      "1 step(s) ahead of x(k)=[0.8, 0.1] on the nominal prediction (input held at u(k-1)=0.2)"),
], ids=["at x(k)", "one step ahead of x(k)"])
def test_a_step_where_the_model_is_not_finite_is_the_same_held_step_on_every_backend(drift, x, status):
    for name, ctrl in _backends(_sqrt_model(drift)).items():
        with np.errstate(invalid="ignore"):
            res = ctrl.step(x, 0.2, 0.3)
        assert (res.u, res.du, res.ok, res.status) == (0.2, 0.0, False, status), name
        np.testing.assert_array_equal(res.dU, np.zeros(3 if name == "DoMPC" else 2))   # do-mpc: Hp moves


def test_a_model_error_raises_with_on_infeasible_raise():
    for name, ctrl in _backends(_sqrt_model(), on_infeasible="raise").items():
        with pytest.raises(RuntimeError, match=r"status 'model_error: sqrt\(1 - x1\) model returned"), \
                np.errstate(invalid="ignore"):
            ctrl.step([1.2, 0.1], 0.2, 0.3)


def test_full_nmpc_accepts_a_model_not_finite_at_one_of_its_sample_states():
    """FullNMPC compares its symbolic step with model.step at x_check and three random states of
    [-1, 1]²; at the first of these, x1 = 0.274, sqrt(0.25 − x1) is NaN in both: that sample says
    nothing about the symbols (it used to be reported as "array([..., nan]) instead of
    array([..., nan])", blaming float())."""
    from nmpc_teach.controllers.full_nmpc import FullNMPC
    model = nt.StrictFeedbackModel(lambda x: np.array([0.5 * x[0], np.sqrt(0.25 - x[0])]),
                                   lambda x: np.array([0.3, 1.0]), [0.0, 1.0])
    with np.errstate(invalid="ignore"):
        assert np.isnan(model.step([0.27392337, -0.46042657], 0.0)).any()
    res = FullNMPC(model, nt.MPCSettings(Hp=2, Hu=1)).step([0.0, 0.0], 0.0, 0.1)
    assert res.status == "optimal"


# -- issue 32, "Bookkeeping": settings need no nu=/ny=, and every mismatch names both sides -----
def _two_in_two_out(b=None, **kw):
    """A model of 3 states, 2 outputs; b(x) of shape (3, 2) unless given."""
    return nt.Model(lambda x: np.zeros(3), 0.9 * np.eye(3), b if b is not None else (lambda x: np.ones((3, 2))),
                    np.eye(3)[:2], **kw)


def test_per_channel_bounds_fix_nu_without_nu():
    s = nt.MPCSettings(Hp=10, Hu=3, u_min=[60, 285], u_max=[120, 320])
    assert (s.nu, s.channels_from("nu")) == (2, "u_min has 2 entries")
    np.testing.assert_array_equal(s.channel_bounds("u_min"), [60.0, 285.0])


def test_a_bound_of_one_entry_is_the_one_channel_bound():
    s = nt.MPCSettings(Hp=3, Hu=2, y_max=[0.5])
    assert (s.ny, s.y_max) == (1, 0.5)


def test_a_per_channel_weight_fixes_ny_without_ny():
    s = nt.MPCSettings(Hp=10, Hu=3, Q=[1.0, 2.0])
    assert s.ny == 2 and s.Qm.shape == (20, 20)
    np.testing.assert_array_equal(np.diag(s.Qm)[:4], [1.0, 2.0, 1.0, 2.0])


def test_open_counts_are_taken_from_the_model_by_the_controller():
    model = _two_in_two_out()
    c = nt.NMPC(model, nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.1))
    assert (c.settings.nu, c.settings.ny) == (2, 2)
    # a weight as long as its horizon is one channel's diagonal, or one weight per channel:
    # with Hp = Hu = 2 and a two-output model it is the latter
    c = nt.NMPC(model, nt.MPCSettings(Hp=2, Hu=2, Q=[1.0, 3.0], R=[1.0, 2.0]))
    np.testing.assert_array_equal(np.diag(c.settings.Rm), [1.0, 2.0, 1.0, 2.0])
    res = c.step(np.zeros(3), [0.0, 0.0], np.ones((2, 2)))
    assert res.ok and np.shape(res.u) == (2,)
    # SISO settings stay SISO: nothing changes for a one-input one-output model
    s = nt.MPCSettings(Hp=3, Hu=2, Q=[1.0, 2.0, 3.0])
    assert (s.nu, s.ny, s.Qm.shape) == (1, 1, (3, 3)) and nt.NMPC(M, s).settings is s


def test_two_bounds_for_one_input_model_name_both_sides_and_the_fix():
    one_input = nt.Model(lambda x: np.zeros(3), 0.9 * np.eye(3), lambda x: np.ones(3), np.eye(3)[:2])
    with pytest.raises(ValueError, match=re.escape(
            "u_min has 2 entries (2 inputs), but the model's b(x) returns shape (3,): one input; "
            "for 2 inputs b(x) must return shape (3, 2)")):
        nt.NMPC(one_input, nt.MPCSettings(Hp=10, Hu=3, u_min=[60, 285], u_max=[120, 320]))
    with pytest.raises(ValueError, match=re.escape("the model's b(x) returns shape (3, 3): 3 inputs")):
        nt.NMPC(_two_in_two_out(lambda x: np.ones((3, 3))), nt.MPCSettings(Hp=10, Hu=3, u_min=[60, 285]))
    with pytest.raises(ValueError, match=r"but the model's C has shape \(2, 3\): 2 outputs.*give Q as .*2 entries"):
        nt.NMPC(_two_in_two_out(), nt.MPCSettings(Hp=10, Hu=3, Q=[1, 2, 3]))
    with pytest.raises(ValueError, match=r"u_min has 2 entries .*but the model's B has shape \(3,\)"):
        nt.NMPC(OTHER_M, nt.MPCSettings(Hp=3, Hu=2, u_min=[0, 0]))


def test_mismatches_inside_the_settings_name_both_sides():
    with pytest.raises(ValueError, match=r"u_max has 3 entries \(3 inputs\), but u_min has 2 entries"):
        nt.MPCSettings(Hp=10, Hu=3, u_min=[0, 0], u_max=[1, 2, 3])
    with pytest.raises(ValueError, match=r"Q has 3 entries .*but y_min has 2 entries \(2 outputs\)"):
        nt.MPCSettings(Hp=10, Hu=3, Q=[1, 2, 3], y_min=[0, 0])
    with pytest.raises(ValueError, match=r"pass ny= .*MPCSettings.for_model"):
        nt.MPCSettings(Hp=10, Hu=3, Q=np.ones(20))        # 20 outputs, or 2 outputs stacked
    assert nt.MPCSettings.for_model(_two_in_two_out(), Hp=10, Hu=3, Q=np.ones(20)).ny == 2


def test_model_declared_with_nu_refuses_b_of_another_width_with_the_shape_it_needs():
    with pytest.raises(ValueError, match=re.escape(
            "b(x) must return shape (3, 2) (one row per state, one column per input: nu=2), got shape (3,): "
            "one column")):
        _two_in_two_out(lambda x: np.ones(3), nu=2)
    with pytest.raises(ValueError, match=r"must return shape \(3, 2\).*got shape \(3, 3\): 3 columns"):
        _two_in_two_out(lambda x: np.ones((3, 3)), nu=2)
    assert _two_in_two_out(nu=2).nu == 2


def test_a_b_with_the_wrong_number_of_rows_is_named_as_rows_not_as_a_vector():
    with pytest.raises(ValueError, match=r"b must have shape \(2, 2\) \(one row per state.*got shape \(3, 2\)"):
        nt.Model(lambda x: np.zeros(2), np.eye(2), np.ones((3, 2)), np.eye(2))


def test_a_two_row_c_is_named_by_its_shape():
    with pytest.raises(ValueError, match=r"\(C has shape \(2, 3\): m=3 states\)") as info:
        nt.Model(lambda x: np.zeros(2), np.eye(3), np.ones((3, 2)), np.eye(3)[:2])
    assert "C has 3 entries" not in str(info.value)


@pytest.mark.parametrize("kw, shown", [({"Q": [1, -1], "ny": 2}, "Q=[1, -1]"), ({"R": [1, -1], "nu": 2}, "R=[1, -1]")])
def test_a_weight_that_is_not_psd_is_shown_as_given(kw, shown):
    with pytest.raises(ValueError, match=re.escape(shown)) as info:
        nt.MPCSettings(Hp=10, Hu=3, **kw)
    assert "0." not in str(info.value)           # not the expanded 20 x 20 matrix


def test_a_linearisation_point_where_the_model_is_not_finite_is_refused_naming_it():
    from nmpc_teach.controllers.linear_mpc import LinearMPC
    model = nt.Model(lambda x: np.array([np.log(x[0]), 0.0]), np.eye(2), [0.0, 1.0], [1.0, 0.0],
                     x_check=[1.0, 0.0])
    with pytest.raises(ValueError, match=r"not finite at the linearisation point x_op=\[-1, 0\], u_op=\[0\]: "
                                         r"A, B, c have non-finite entries"):
        LinearMPC(model, nt.MPCSettings(Hp=3, Hu=2), x_op=[-1.0, 0.0])
    assert LinearMPC(model, nt.MPCSettings(Hp=3, Hu=2), x_op=[1.0, 0.0]).lin.A.shape == (2, 2)


def test_an_infeasible_approximation_names_soft_output_on_every_path():
    """The paper's QP on a bilinear model (x+ = x − 0.5 + x·u) whose frozen coefficients admit no
    plan with y ≥ 0.5 while the exact problem does: the step's message, the raised error and
    both backends name the approximation and soft_output=True; FullNMPC solves it."""
    from nmpc_teach.controllers.full_nmpc import FullNMPC
    model = nt.Model(lambda x: np.array([-0.5]), np.eye(1), lambda x: np.array([x[0]]), [1.0], name="bilinear")
    s = nt.MPCSettings(Hp=3, Hu=1, Q=1.0, R=0.1, u_min=-1, u_max=0.4, y_min=0.5)
    for backend in ("daqp", "cvxpy"):
        res = nt.NMPC(model, s, backend=backend).step([1.0], 0.0, 1.0)
        assert res.status == "infeasible" and "approximation" in res.message, backend
        assert "soft_output=True" in res.message and "FullNMPC" in res.message, backend
    with pytest.raises(RuntimeError, match=r"approximation.*soft_output=True"):
        nt.NMPC(model, s.replace(on_infeasible="raise")).step([1.0], 0.0, 1.0)
    assert FullNMPC(model, s).step([1.0], 0.0, 1.0).status == "optimal"
