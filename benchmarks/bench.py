"""Benchmark: one controller step and whole closed loops, three ways, in one run.

Run from the repository root::

    python benchmarks/bench.py            # everything (about a minute)
    python benchmarks/bench.py --quick    # fewer samples and steps

It prints, measured in this run on this machine:

1. For the same QP (eq. 7 with the bounds 8-10) at Hu = 2 / Hp = 3 and Hu = 10 / Hp = 30,
   on one linear plant: the median time of one controller step and of one closed-loop run
   for

   * ``cvxpy``: :class:`nmpc_teach.NMPC` with ``backend="cvxpy"`` (the DPP problem
     re-solved each step by Clarabel);
   * ``fast``: :class:`nmpc_teach.NMPC` with ``backend="daqp"`` (the default: the same QP
     as explicit matrices handed to DAQP, :mod:`nmpc_teach.controllers.fastqp`);
   * ``python-control``: :class:`nmpc_teach.controllers.linear_mpc.LinearMPC`, python-control's
     ``OptimalControlProblem.compute_trajectory`` in velocity form (state ``[x; u(k-1)]``,
     input Δu). The plant is linear, so its linearisation is exact and all three solve the
     same QP;
   * ``pc, QP start``: the same ``LinearMPC`` with ``initial_guess="qp"`` (SLSQP started at
     the paper's QP plan on the same linearisation, python-control's own ``initial_guess``),
     with its speed-up over the previous-plan start and the largest ΔU difference.

   the ratios (fast vs python-control, fast vs cvxpy) and the largest ΔU difference
   between the paths over the same sampled states.
2. Example 1 (flexible-joint robot, 60 s at ts = 0.01 = 6000 steps, Newton observer) and
   Example 2 (Ge-Li-Lee, 1500 steps, past-information correction from k = 500): the whole
   closed loop with each backend, the share of the time spent in the observer / the
   correction / the controller, and the largest difference in u between the backends.
   (python-control is not run here: it predicts with one fixed linearisation, so it is a
   different controller on these nonlinear plants and cannot use the corrected model.)
3. Each per-step block alone on fixed data (``--only blocks``): the observer update, the
   predictor, the QP solve and the whole controller step of Example 1, the correction
   update of Example 2, and the predictor of the linear plant at Hp = 3 and 30, so that
   one sees whether the Python blocks or the QP dominate a step.
4. Each notebook's slider callback at its default settings (``--only dashboards``).
5. The exact NMPC the paper approximates (``--only nmpc``): on Example 2's model (15) with
   Fig. 5b's input bound (Hp = 3, Hu = 2), the time per step of the paper's one QP, the
   iterated QP (2 and 5 Gauss–Newton iterations), the exact NMPC (CasADi + IPOPT,
   :class:`nmpc_teach.controllers.full_nmpc.FullNMPC`), do-mpc's ``MPC`` and python-control's linear MPC,
   each stepping through the same states of one closed loop in order (so warm starts work as
   in a loop), the ratios to the paper's QP, and how far each first move is from the exact
   NMPC's.
6. Notebook 10's estimators (``--only estimators``): one update of the Newton observer
   (N = 4, 8), our EKF, do-mpc's EKF and MHE on the same recorded Example 1 outputs, each in
   its own loop, as a ratio to the Newton observer; and one update of Section IV's
   correction and of the offset-free disturbance estimator on recorded Example 2 states.

7. Several inputs and outputs (``--only mimo``, notebook 09): one step of the quadruple tank
   (P+, Hp = 30, Hu = 3, pump and level bounds) and of python-control's aircraft problem, for
   the paper's one QP, the exact NMPC and python-control (``LinearMPC`` on the tank; the
   example's own ``OptimalControlProblem`` on the aircraft), each stepping through the states
   of one closed loop in order, as ratios to the paper's QP, with the largest difference of
   the first move from the exact NMPC's (python-control on the first few states only: it
   takes seconds a step).

9. Every slider once (``--only sliders``): each control of each dashboard moved one step from
   its default (a slider by its step, a dropdown to its next option, a checkbox toggled), the
   time from the change to the new image, per dashboard the median and the worst beside the
   gauges taken before and after that dashboard, the worst as read at the normal gauge, against
   the target of 0.5 s scaled by the gauge.
10. Each notebook's Run All at full length (``--only notebooks``): every notebook executed top to
   bottom in a fresh kernel (nbclient, ``NMPC_TEACH_FAST=0``), its total and its slowest cells,
   against the target of 20 s scaled by the gauge.

Every section prints the machine gauge before and after it: the best of five runs of
``sum(range(10**6))`` (about 26 ms when these 2-core machines run at their normal speed, up to
several times that when they are throttled). A section whose gauge moved by more than 30 %
while it ran is run once more, and the steadier run is reported, so that the two halves of a
ratio are measured at one machine speed. Targets in seconds are scaled by the gauge against
its normal reading (:data:`NORMAL_GAUGE_MS`).

8. A fine scan of the claims on all cores against one core (``--only scan``): the same
   :func:`nmpc_teach.studies.claims_scan.fine_scan` run with ``n_jobs=1`` and with
   ``n_jobs=-1`` (joblib), its wall times, the speed-up and whether the numbers agree.

Timings are medians of repeated runs; other processes on the machine move them, the
ratios much less. The report ends with one table: every section run, its target (or none),
what this run measured, whether it meets the target, and the gauges around the section.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings

import numpy as np

import nmpc_teach as nt

TARGETS = {
    "step_vs_python_control": 50.0,   # fast step at least 50x faster than python-control's
    "step_vs_cvxpy": 10.0,            # ... and 10x faster than cvxpy-per-step
    "example1_s": 1.5,                # Example 1, 60 s with observer, whole run
    "example2_s": 0.5,                # Example 2, 1500 steps with correction, whole run
    "qp_vs_full_nmpc": 20.0,          # the paper's QP step at least 20x faster than the exact NMPC
}


#: The gauge on these machines at their normal speed (ms); targets in seconds scale with it.
NORMAL_GAUGE_MS = 26.0
SLIDER_TARGET_S = 0.5          # change -> new image, every control of every dashboard
NOTEBOOK_TARGET_S = 20.0       # a notebook's Run All at full length


#: The gauges (ms) before and after each section, as reported (filled by :func:`gauged`).
GAUGES = {}


# -- helpers ----------------------------------------------------------------------------
def gauge():
    """The machine gauge: the best of five runs of ``sum(range(10**6))``, in milliseconds."""
    import timeit
    return 1e3 * min(timeit.repeat("sum(range(10**6))", number=1, repeat=5))


def scaled(target_s, gauge_ms):
    """A target in seconds at the normal gauge, scaled to a slower machine (never tightened)."""
    return target_s * max(1.0, gauge_ms / NORMAL_GAUGE_MS)


def gauged(name, section, args):
    """Run ``section(args)`` between two gauges; once more if the gauge moved by over 30 %.

    Returns the section's result; prints the gauges (and the re-run, if any)."""
    runs = []
    for attempt in range(2):
        before = gauge()
        out = section(args)
        after = gauge()
        moved = max(before, after) / min(before, after) - 1.0
        runs.append((moved, before, after, out))
        print(f"  [gauge {name}: {before:.1f} ms before, {after:.1f} ms after"
              + (f"; moved {100 * moved:.0f} % > 30 %: run again]" if moved > 0.3 and attempt == 0
                 else "]"))
        if moved <= 0.3:
            break
    moved, before, after, out = min(runs, key=lambda r: r[0])
    GAUGES[name] = (before, after)
    if isinstance(out, dict):
        out = {**out, "gauge_ms": (before, after)}
    return out
def median_time(fn, repeats):
    """Median wall time of ``fn()`` over ``repeats`` calls (seconds)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


class Timed:
    """Wrap a loop block (observer / correction / controller) and add up its call time."""

    def __init__(self, inner, method):
        self._inner, self._method, self.seconds, self.calls = inner, method, 0.0, 0
        self._fn = getattr(inner, method)

    def __getattr__(self, name):
        if name == self._method:
            return self._call
        return getattr(self._inner, name)

    def _call(self, *args, **kwargs):
        t0 = time.perf_counter()
        out = self._fn(*args, **kwargs)
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        return out


def fmt_t(seconds):
    if seconds != seconds:   # NaN
        return "—"
    if seconds < 1e-3:
        return f"{seconds * 1e6:8.1f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:8.2f} ms"
    return f"{seconds:8.3f} s "


def ratio(a, b):
    return a / b if b > 0 else float("nan")


def verdict(ok):
    return "meets target" if ok else "MISSES target"


# -- 1. the same QP three ways ----------------------------------------------------------
def bench_plant():
    """A stable 3-state linear plant (fixed numbers), output y = x1."""
    A = np.array([[1.0, 0.1, 0.0], [-0.05, 0.95, 0.1], [0.0, -0.1, 0.9]])
    B = np.array([0.0, 0.0, 0.1])
    C = np.array([1.0, 0.0, 0.0])
    return nt.LinearModel(A, B, C, name="bench plant")


def bench_settings(Hp, Hu):
    """Diagonal weights and hard bounds (what python-control's LinearMPC supports).

    The output bound is ±1.2 at Hp = 30; at Hp = 3 it is ±3, because a 3-step horizon
    cannot brake this plant in time: with ±1.2 most steps would be infeasible (input held).
    """
    y_lim = 3.0 if Hp <= 3 else 1.2
    return nt.MPCSettings(Hp=Hp, Hu=Hu, Q=10.0, R=0.1, u_min=-2.0, u_max=2.0, du_min=-0.3,
                          du_max=0.3, y_min=-y_lim, y_max=y_lim)


def bench_reference(steps, Hp):
    k = np.arange(steps + Hp + 1)
    return np.where((k // 60) % 2 == 0, 1.0, -1.0)   # square wave: bounds become active


def make_controllers(model, settings, with_pc):
    ctrls = {"cvxpy": lambda: nt.NMPC(model, settings, backend="cvxpy"),
             "fast": lambda: nt.NMPC(model, settings, backend="daqp")}
    if with_pc:
        from nmpc_teach.controllers.linear_mpc import LinearMPC
        ctrls["python-control"] = lambda: LinearMPC(model, settings)
        ctrls["pc, QP start"] = lambda: LinearMPC(model, settings, initial_guess="qp")
    return ctrls


def sample_states(model, settings, steps):
    """States, inputs and reference windows along a closed loop of the fast path."""
    ref = bench_reference(steps, settings.Hp)
    res = nt.simulate(model, nt.NMPC(model, settings), ref, steps, np.zeros(model.m))
    u_prev = np.concatenate([[0.0], res.u[:-1]])
    wins = [nt.simulation.reference_window(ref, k, settings.Hp) for k in range(steps)]
    return list(zip(res.x[:-1], u_prev, wins)), ref


def bench_qp(Hp, Hu, args):
    model, settings = bench_plant(), bench_settings(Hp, Hu)
    n_samples = 30 if args.quick else 100
    loop_steps = 60 if args.quick else 200
    samples, ref = sample_states(model, settings, n_samples)
    ctrls = make_controllers(model, settings, not args.no_python_control)
    step_t, plans, loop_t = {}, {}, {}
    for name, make in ctrls.items():
        ctrl = make()
        ctrl.step(*samples[0])                      # first solve: cvxpy compiles here
        times, dUs = [], []
        is_pc = name in ("python-control", "pc, QP start")
        reps = 1 if is_pc else 5
        slow_pc = is_pc and Hp > 3                        # about a second a step
        for x, u_prev, r in (samples[:20] if slow_pc else samples):
            best = float("inf")
            for _ in range(reps):                   # best of a few per state, then median
                t0 = time.perf_counter()
                res = ctrl.step(x, u_prev, r)
                best = min(best, time.perf_counter() - t0)
            times.append(best)
            dUs.append(np.asarray(res.dU, float) if res.ok else None)
        step_t[name], plans[name] = statistics.median(times), dUs
        loop_reps = 1 if is_pc else (2 if name == "cvxpy" else 5)
        steps = 20 if slow_pc else loop_steps
        t = median_time(lambda: nt.simulate(model, make(), ref, steps, np.zeros(model.m)), loop_reps)
        loop_t[name] = (t, steps)

    def max_diff(a, b):
        d = [float(np.abs(p - q).max()) for p, q in zip(plans[a], plans[b])
             if p is not None and q is not None]
        both_failed = sum(p is None and q is None for p, q in zip(plans[a], plans[b]))
        one_failed = sum((p is None) != (q is None) for p, q in zip(plans[a], plans[b]))
        return (max(d) if d else float("nan")), both_failed, one_failed

    print(f"\n== Same QP, Hu = {Hu}, Hp = {Hp} (linear 3-state plant, bounds on u, Δu, y; "
          f"{len(samples)} sampled states{', python-control on the first 20' if Hp > 3 else ''}) ==")
    act = sum(p is not None and (bool(np.any(np.abs(np.abs(p) - 0.3) < 1e-7))
                                 or bool(np.any(np.abs(np.abs(u0 + np.cumsum(p)) - 2.0) < 1e-7)))
              for p, (_, u0, _) in zip(plans["fast"], samples))
    print(f"  fast path: {sum(p is None for p in plans['fast'])} infeasible sampled steps, "
          f"{act} with a bound on u or Δu active")
    print(f"{'path':>16} {'median step':>14} {'closed loop':>14} {'loop steps':>11}")
    for name in ctrls:
        t, steps = loop_t[name]
        print(f"{name:>16} {fmt_t(step_t[name]):>14} {fmt_t(t):>14} {steps:>11d}")
    out = {"Hp": Hp, "Hu": Hu, "step": step_t, "loop": loop_t}
    r_cv = ratio(step_t["cvxpy"], step_t["fast"])
    at_target = (Hp, Hu) == (3, 2)        # the targets are set for the paper's horizons

    def target(key):
        return f"[target ≥ {TARGETS[key]:.0f}x]" if at_target else "(no target at these horizons)"

    print(f"  step: fast is {r_cv:6.1f}x faster than cvxpy   {target('step_vs_cvxpy')}")
    out["ratio_cvxpy"] = r_cv
    if "python-control" in ctrls:
        r_pc = ratio(step_t["python-control"], step_t["fast"])
        print(f"  step: fast is {r_pc:6.1f}x faster than python-control   "
              f"{target('step_vs_python_control')}")
        print(f"  step: cvxpy is {ratio(step_t['python-control'], step_t['cvxpy']):6.1f}x faster "
              f"than python-control")
        out["ratio_pc"] = r_pc
        lp = ratio(loop_t["python-control"][0] / loop_t["python-control"][1],
                   loop_t["fast"][0] / loop_t["fast"][1])
        print(f"  loop (per step): fast is {lp:6.1f}x faster than python-control, "
              f"{ratio(loop_t['cvxpy'][0], loop_t['fast'][0]):6.1f}x faster than cvxpy")
    d, bf, of = max_diff("fast", "cvxpy")
    print(f"  largest |ΔU_fast − ΔU_cvxpy|          = {d:.2e}  (both failed: {bf}, only one: {of}; "
          f"Clarabel's default tolerances)")
    out["du_cvxpy"] = d
    # the same cvxpy problem with an active-set solver inside cvxpy, and the cost gap
    act = nt.NMPC(model, settings.replace(solver="DAQP"), backend="cvxpy",
                  solver_options={"primal_tol": 1e-10})
    ipm, fast = nt.NMPC(model, settings, backend="cvxpy"), nt.NMPC(model, settings)
    d_act, gap = 0.0, 0.0
    for x, u_prev, r in samples:
        a, b, c = fast.step(x, u_prev, r), act.step(x, u_prev, r), ipm.step(x, u_prev, r)
        if a.ok and b.ok and c.ok:
            d_act = max(d_act, float(np.abs(a.dU - b.dU).max()))
            gap = max(gap, (a.cost - c.cost) / (1.0 + abs(c.cost)))
    print(f"  largest |ΔU_fast − ΔU_cvxpy(DAQP)|    = {d_act:.2e}  (the cvxpy problem solved by an "
          f"active-set solver; where Clarabel differs more, a bound is weakly active and its "
          f"cost is not lower: largest relative cost excess of the fast path = {gap:.1e})")
    out["du_cvxpy_daqp"] = d_act
    if "python-control" in ctrls:
        d2, bf2, of2 = max_diff("fast", "python-control")
        print(f"  largest |ΔU_fast − ΔU_python-control| = {d2:.2e}  (both failed: {bf2}, only one: "
              f"{of2}; SLSQP with finite-difference gradients)")
        out["du_pc"] = d2
    if "pc, QP start" in ctrls:           # python-control's own initial_guess: the QP's plan
        r_start = ratio(step_t["python-control"], step_t["pc, QP start"])
        d3, bf3, of3 = max_diff("python-control", "pc, QP start")
        print(f"  python-control started at the paper's QP plan (initial_guess='qp') is {r_start:5.1f}x faster "
              f"per step than from the previous plan; largest |ΔU difference| = {d3:.2e} (both failed: {bf3}, "
              f"only one: {of3})")
        out["ratio_pc_qp_start"], out["du_pc_qp_start"] = r_start, d3
    return out


# -- 2. the examples --------------------------------------------------------------------
def run_loop(build, backend):
    """Run one closed loop built by ``build(backend)``; return (seconds, result, timers)."""
    kwargs, timers = build(backend)
    t0 = time.perf_counter()
    res = nt.simulate(**kwargs)
    return time.perf_counter() - t0, res, timers


def report_example(section, build, target, args, note):
    reps = 1 if args.quick else 3
    results = {}
    for backend in ("daqp", "cvxpy"):
        n = reps if backend == "daqp" else 1
        runs = [run_loop(build, backend) for _ in range(n)]
        runs.sort(key=lambda r: r[0])
        results[backend] = runs[len(runs) // 2]
    steps = results["daqp"][1].u.size
    print(f"\n== {section} ({steps} steps{note}) ==")
    print(f"{'backend':>10} {'whole run':>12} {'per step':>12}   time inside the blocks")
    for backend, (t, res, timers) in results.items():
        share = "  ".join(f"{k} {fmt_t(v.seconds / max(v.calls, 1)).strip()}/call ({100 * v.seconds / t:4.1f}%)"
                          for k, v in timers.items())
        print(f"{backend:>10} {fmt_t(t):>12} {fmt_t(t / steps):>12}   {share}")
    t_fast, t_cv = results["daqp"][0], results["cvxpy"][0]
    res_f = results["daqp"][1]
    u_f, u_c = res_f.u, results["cvxpy"][1].u
    fin = np.isfinite(u_f) & np.isfinite(u_c)
    print(f"  fast is {ratio(t_cv, t_fast):5.1f}x faster than cvxpy over the whole run; "
          f"steps not ok: fast {int((~res_f.ok).sum())}, cvxpy {int((~results['cvxpy'][1].ok).sum())}")
    d, n = replay_difference(build, res_f)
    print(f"  same inputs (x̂, u(k−1), model, Υ of {n} steps of the fast run, replayed): "
          f"largest |ΔU_fast − ΔU_cvxpy| = {d:.2e}")
    print(f"  closed loops: largest |u_fast − u_cvxpy| = {float(np.abs(u_f[fin] - u_c[fin]).max()):.2e} "
          f"(max |u| = {float(np.abs(u_f[fin]).max()):.3g}; the loops drift apart where the plant "
          f"amplifies rounding-level differences)")
    if args.quick:
        print(f"  (quick mode: shortened run; the target of {target} s is for the full run)")
    else:
        print(f"  target: whole run under {target} s — {verdict(t_fast < target)} ({t_fast:.3f} s)")
    return {"fast_s": t_fast, "cvxpy_s": t_cv, "steps": steps}


def replay_difference(build, res, max_steps=300):
    """Largest ΔU difference of the two backends on the same inputs, along ``res``."""
    kwargs, timers = build("daqp")
    ctrl = timers["controller"]._inner
    Hp = ctrl.Hp
    fast = nt.NMPC(ctrl.model, ctrl.settings, backend="daqp")
    slow = nt.NMPC(ctrl.model, ctrl.settings, backend="cvxpy")
    ks = [k for k in range(res.u.size) if np.all(np.isfinite(res.x_hat[k]))]
    ks = ks[:: max(1, len(ks) // max_steps)]
    worst = 0.0
    for k in ks:
        u_prev = res.u[k - 1] if k > 0 else 0.0
        r = nt.simulation.reference_window(kwargs["reference"], k, Hp)
        kw = {} if res.models[k] is None else {"model": res.models[k]}
        a = fast.step(res.x_hat[k], u_prev, r, **kw)
        b = slow.step(res.x_hat[k], u_prev, r, **kw)
        if a.ok != b.ok:
            return float("inf"), len(ks)
        if a.ok:
            worst = max(worst, float(np.abs(a.dU - b.dU).max()))
    return worst, len(ks)


def example1_builder(steps):
    from nmpc_teach.examples import robot

    model = robot.flexible_joint_robot(0.01)
    settings = (robot.robot_settings() if hasattr(robot, "robot_settings")
                else nt.MPCSettings(Hp=3, Hu=2, Q=1000.0, R=100.0))
    ref = robot.robot_reference(steps, 0.01, extra=settings.Hp + 1)
    nt.NewtonObserver(model, iterations=2, initial_guess=0.1)   # raises while a stub

    def build(backend):
        obs = Timed(nt.NewtonObserver(model, iterations=2, initial_guess=0.1), "update")
        mpc = Timed(nt.NMPC(model, settings, backend=backend), "step")
        return (dict(plant=model, controller=mpc, reference=ref, steps=steps, x0=np.zeros(4),
                     observer=obs, output=model.output, ts=0.01),
                {"observer": obs, "controller": mpc})
    return build


def example2_builder(steps):
    from nmpc_teach.examples import ge_li_lee as gl

    model = gl.ge_li_lee_model()
    settings = (gl.ge_li_lee_settings("unconstrained") if hasattr(gl, "ge_li_lee_settings")
                else nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.1))
    ref = gl.ge_li_lee_reference
    x0 = getattr(gl, "GE_LI_LEE_X0", (0.1, 0.1))
    nt.PastInformationCorrection(model, Hh=1, start=500)          # raises while a stub

    def build(backend):
        corr = Timed(nt.PastInformationCorrection(model, Hh=1, start=min(500, steps // 3)), "update")
        mpc = Timed(nt.NMPC(model, settings, backend=backend), "step")
        return (dict(plant=gl.ge_li_lee_plant(), controller=mpc, reference=ref, steps=steps,
                     x0=x0, correction=corr),
                {"correction": corr, "controller": mpc})
    return build


def bench_examples(args):
    out = {}
    steps1 = 1500 if args.quick else 6000
    out["example1"] = report_example("Example 1: flexible-joint robot, Newton observer",
                                     example1_builder(steps1), TARGETS["example1_s"], args, ", ts = 0.01 s")
    steps2 = 500 if args.quick else 1500
    out["example2"] = report_example("Example 2: Ge-Li-Lee, past-information correction",
                                     example2_builder(steps2), TARGETS["example2_s"], args,
                                     f", correction from k = {min(500, steps2 // 3)}")
    return out


# -- 3. the per-step Python blocks -----------------------------------------------------------
def best_time(fn, number, repeats=5):
    """Best of ``repeats`` of the mean time of ``number`` calls of ``fn()`` (seconds)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def bench_blocks(args):
    """Each block of one closed-loop step alone, on fixed data: is the QP the largest?"""
    from nmpc_teach.examples import ge_li_lee as gl
    from nmpc_teach.examples import robot
    from nmpc_teach.predictor import propagate

    number = 200 if args.quick else 1000
    rows = []
    robot_model = robot.flexible_joint_robot(0.01)
    x_r = np.array([0.3, 0.1, 1.6, 0.05])
    obs = nt.NewtonObserver(robot_model, iterations=2, initial_guess=0.1)
    xk, u = x_r.copy(), 0.02
    for _ in range(obs.N):
        obs.update(robot_model.output(xk), u)
        xk = robot_model.step(xk, u)
    y_next = robot_model.output(xk)
    rows.append(("Example 1: observer.update (N = 4, 2 Newton steps)",
                 best_time(lambda: obs.update(y_next, u), number)))
    s1 = robot.robot_settings()
    rows.append(("Example 1: predictor (robot, Hp = 3, Hu = 2)",
                 best_time(lambda: propagate(robot_model, x_r, u, s1.Hp, s1.Hu, s1.method), number)))
    mpc = nt.NMPC(robot_model, s1)
    pred = propagate(robot_model, x_r, u, s1.Hp, s1.Hu, s1.method)
    ref = np.full(s1.Hp, 0.5)
    if getattr(mpc, "fast", None) is not None:
        rows.append(("Example 1: QP alone (FastQP.solve)",
                     best_time(lambda: mpc.fast.solve(pred, u, ref), number)))
    rows.append(("Example 1: whole controller step",
                 best_time(lambda: (mpc.reset(), mpc.step(x_r, u, ref)), number)))
    gm = gl.ge_li_lee_model()
    corr = nt.PastInformationCorrection(gm, Hh=1, start=0)
    x_g = np.array([0.2, -0.1])
    corr.update(x_g, 0.1, 0)
    x_g2 = gm.step(x_g, 0.1) + np.array([0.01, -0.02])
    k = iter(range(1, 10 ** 9))
    rows.append(("Example 2: correction.update (Hh = 1)",
                 best_time(lambda: corr.update(x_g2, 0.1, next(k)), number)))
    lin = bench_plant()
    for Hp, Hu in ((3, 2), (30, 10)):
        rows.append((f"linear plant: predictor (Hp = {Hp}, Hu = {Hu})",
                     best_time(lambda: propagate(lin, np.array([0.1, -0.2, 0.3]), 0.1, Hp, Hu), number)))
    print("\n== Per-step blocks alone (best of 5 means, fixed data) ==")
    for name, t in rows:
        print(f"  {name:<52} {fmt_t(t)}")
    return dict(rows)


def bench_dashboards(args):
    """Each notebook's slider callback at its default settings (median of repeated redraws)."""
    import time

    from nmpc_teach.__main__ import DASHBOARDS, _load

    repeats = 3 if args.quick else 7
    rows = []
    for stem, dotted in DASHBOARDS:
        dash = _load(dotted)()
        dash.update()                       # the first draw, outside the timing
        times = []
        for _ in range(repeats):
            dash._cache.clear()             # the study runs again: a redraw at a new setting
            t0 = time.perf_counter()
            dash.update()
            times.append(time.perf_counter() - t0)
        rows.append((stem, float(np.median(times))))
    g = gauge()
    target = scaled(SLIDER_TARGET_S, g)
    print(f"\n== Slider callbacks at their defaults (median redraw, its runs not cached; target "
          f"{SLIDER_TARGET_S} s at the normal gauge, {target:.2f} s at {g:.1f} ms) ==")
    for name, t in rows:
        print(f"  {name:<52} {fmt_t(t)}  {verdict(t <= target)}")
    return dict(rows)


# -- 6. the estimators of notebook 10 --------------------------------------------------------
def bench_estimators(args):
    """Each estimator's update per step on the same recorded data, as a ratio to the Newton
    observer's (each in its own loop over the whole record, as a closed loop runs it)."""
    from nmpc_teach.estimators import DoMPCEKF, DoMPCMHE, ExtendedKalmanFilter
    from nmpc_teach.examples import ge_li_lee as gl
    from nmpc_teach.studies import alternatives as alt
    from nmpc_teach.studies import offset_free as of

    steps = 100 if args.quick else 400
    run = alt.estimator_run("full state", steps, 0.01, 1e-4)
    ys, us = run.result.y, run.result.u
    model = nt.examples.flexible_joint_robot(0.01)
    Q, R = np.diag(alt.EKF_Q), 1e-8
    builds = {"Newton N=4": lambda: nt.NewtonObserver(model),
              "Newton N=8": lambda: nt.NewtonObserver(model, N=8),
              "EKF (ours)": lambda: ExtendedKalmanFilter(model, Q=Q, R=R, x0=0.0),
              "EKF (do-mpc)": lambda: DoMPCEKF(model, Q=Q, R=R, x0=0.0),
              "MHE (do-mpc)": lambda: DoMPCMHE(model, n_horizon=10, Q=max(alt.EKF_Q), R=R, x0=0.0)}

    def per_update(obs):
        t0 = time.perf_counter()
        for k in range(steps):
            obs.update(ys[k], us[k - 1] if k else 0.0)
        return (time.perf_counter() - t0) / steps

    rows = {name: min(per_update(build()) for _ in range(1 if "do-mpc" in name else 3))
            for name, build in builds.items()}
    print(f"\n== Estimators of notebook 10: one update, Example 1 ({steps} recorded steps, σ = 1e-4) ==")
    base = rows["Newton N=4"]
    for name, t in rows.items():
        print(f"  {name:<30} {fmt_t(t)}   {t / base:7.2f}x the Newton observer (N = 4)")
    gm = gl.ge_li_lee_model()
    res = nt.simulate(gl.ge_li_lee_plant(), nt.NMPC(gm, gl.ge_li_lee_settings()), gl.ge_li_lee_reference,
                      steps, [0.1, 0.1])
    corrs = {"Sec. IV, Hh=1": lambda: nt.PastInformationCorrection(gm, Hh=1),
             "Sec. IV, Hh=5": lambda: nt.PastInformationCorrection(gm, Hh=5),
             "offset-free, gain 0.3": lambda: nt.DisturbanceEstimator(gm, gain=0.3),
             "offset-free, Kalman": lambda: nt.DisturbanceEstimator(gm, covariances=of.KALMAN_COVARIANCES)}

    def per_correction(corr):
        t0 = time.perf_counter()
        for k in range(steps):
            corr.update(res.x[k], res.u[k - 1] if k else 0.0, k)
        return (time.perf_counter() - t0) / steps

    crow = {name: min(per_correction(build()) for _ in range(3)) for name, build in corrs.items()}
    print(f"\n== Corrections of notebook 10: one update, Example 2 ({steps} recorded steps) ==")
    base = crow["Sec. IV, Hh=1"]
    for name, t in crow.items():
        print(f"  {name:<30} {fmt_t(t)}   {t / base:7.2f}x Section IV with Hh = 1")
    return {"estimators": rows, "corrections": crow}


# -- 5. the exact NMPC ---------------------------------------------------------------------
def bench_nmpc(args):
    from nmpc_teach.examples import ge_li_lee_model, ge_li_lee_plant, ge_li_lee_reference, ge_li_lee_settings
    from nmpc_teach.controllers.full_nmpc import FullNMPC
    from nmpc_teach.studies.full_comparison import DoMPC

    model, settings = ge_li_lee_model(), ge_li_lee_settings("input")
    steps = 100 if args.quick else 400
    res = nt.simulate(ge_li_lee_plant(), nt.NMPC(model, settings), ge_li_lee_reference, steps,
                      [0.1, 0.1])
    u_prev = np.concatenate([[0.0], res.u[:-1]])
    samples = [(res.x[k], u_prev[k], nt.simulation.reference_window(ge_li_lee_reference, k, settings.Hp))
               for k in range(steps)]
    lin = settings.replace(method="linearized")
    ctrls = {"paper's QP": lambda: nt.NMPC(model, settings),
             "iterated QP x2": lambda: nt.NMPC(model, lin, iterations=2),
             "iterated QP x5": lambda: nt.NMPC(model, lin, iterations=5),
             "exact NMPC (IPOPT)": lambda: FullNMPC(model, settings),
             "do-mpc (Hu = Hp)": lambda: DoMPC(model, settings)}
    if not args.no_python_control:
        from nmpc_teach.controllers.linear_mpc import LinearMPC
        ctrls["python-control (linear)"] = lambda: LinearMPC(model, settings)
    times, moves = {}, {}
    for name, make in ctrls.items():
        ctrl = make()
        ctrl.step(*samples[0])
        ctrl.reset()
        t, du = [], []
        for x, u, r in samples:
            t0 = time.perf_counter()
            out = ctrl.step(x, u, r)
            t.append(time.perf_counter() - t0)
            du.append(out.du if out.ok else np.nan)
        times[name], moves[name] = statistics.median(t), np.array(du)
    base, exact = times["paper's QP"], moves["exact NMPC (IPOPT)"]
    print(f"\n== The exact NMPC and its approximations: Example 2's model (15), Hp = 3, Hu = 2, "
          f"|u| ≤ 0.5, {steps} states of one closed loop in order ==")
    print(f"{'controller':>26} {'median step':>12} {'× paper QP':>11} {'max |Δu − Δu_exact|':>21}")
    for name in ctrls:
        d = float(np.nanmax(np.abs(moves[name] - exact)))
        print(f"{name:>26} {fmt_t(times[name]):>12} {ratio(times[name], base):>11.1f} {d:>21.2e}")
    r_full = ratio(times["exact NMPC (IPOPT)"], base)
    print(f"  the paper's QP is {r_full:.1f}x faster than the exact NMPC   "
          f"({verdict(r_full >= TARGETS['qp_vs_full_nmpc'])}, ≥ {TARGETS['qp_vs_full_nmpc']:.0f}x); "
          f"do-mpc frees all Hp inputs, so its moves differ by design")
    return {"times": times, "ratio_full": r_full}


# -- 7. several inputs and outputs ---------------------------------------------------------
def _mimo_rows(title, ctrls, samples, n_slow, slow):
    """Time each controller over ``samples`` in order (the ``slow`` ones over the first
    ``n_slow``); print and return the medians, ratios and first-move gaps to the exact NMPC."""
    times, moves = {}, {}
    for name, make in ctrls.items():
        ctrl = make()
        use = samples[:n_slow] if name in slow else samples
        ctrl.step(*use[0])
        ctrl.reset()
        t, du = [], []
        for x, u, r in use:
            t0 = time.perf_counter()
            out = ctrl.step(x, u, r)
            t.append(time.perf_counter() - t0)
            du.append(np.asarray(out.du, float) if out.ok else np.full(2, np.nan))
        times[name], moves[name] = statistics.median(t), np.array(du)
    base, exact = times["paper's QP"], moves["exact NMPC (IPOPT)"]
    print(f"\n== {title} ==")
    print(f"{'controller':>28} {'states':>7} {'median step':>12} {'× paper QP':>11} {'max |Δu − Δu_exact|':>21}")
    for name in ctrls:
        m = moves[name]
        d = float(np.nanmax(np.abs(m - exact[:len(m)])))
        print(f"{name:>28} {len(m):>7} {fmt_t(times[name]):>12} {ratio(times[name], base):>11.1f} {d:>21.2e}")
    return {"times": times, "ratio_full": ratio(times["exact NMPC (IPOPT)"], base)}


def bench_mimo(args):
    from nmpc_teach.controllers.full_nmpc import FullNMPC
    from nmpc_teach.controllers.linear_mpc import LinearMPC
    from nmpc_teach.examples import aircraft as ac
    from nmpc_teach.examples import quadruple_tank as qt
    from nmpc_teach.studies import aircraft as sa
    from nmpc_teach.studies import mimo

    steps, n_slow = (20, 2) if args.quick else (60, 5)
    model, settings = qt.quadruple_tank_model("P+"), qt.quadruple_tank_settings()
    run = mimo.tank_run(sa.PAPER, "P+", steps)
    u_prev = np.vstack([run.u[:1] * 0 + np.array(qt.OPERATING_POINTS["P+"]["v"]), run.u[:-1]])
    samples = [(run.x[k], u_prev[k], run.reference[k]) for k in range(steps)]
    x0, v0 = run.x[0], u_prev[0]
    ctrls = {"paper's QP": lambda: nt.NMPC(model, settings),
             "exact NMPC (IPOPT)": lambda: FullNMPC(model, settings)}
    if not args.no_python_control:
        ctrls["python-control (linear)"] = lambda: LinearMPC(model, settings, x_op=x0, u_op=v0)
        ctrls["python-control, QP start"] = lambda: LinearMPC(model, settings, x_op=x0, u_op=v0,
                                                              initial_guess="qp")
    tank = _mimo_rows(f"Quadruple tank P+ (2 pumps, 2 levels), Hp = 30, Hu = 3, {steps} states of one loop",
                      ctrls, samples, n_slow, {"python-control (linear)", "python-control, QP start"})

    reg = sa.aircraft_loop(sa.regulation_controller(), steps, regulation=True)
    ref = sa.regulation_reference()
    u_prev = np.vstack([np.zeros((1, 2)), reg.u[:-1]])
    samples = [(np.r_[reg.x[k], u_prev[k]], u_prev[k], ref) for k in range(steps)]
    ctrls = {"paper's QP": sa.regulation_controller,
             "exact NMPC (IPOPT)": lambda: FullNMPC(sa.regulation_model(), sa.regulation_controller().settings)}
    if not args.no_python_control:
        ocp = sa.python_control_problem()

        class _Example:                                   # the example's own solve, as a step
            def step(self, z, u, r):
                res = ocp.compute_trajectory(z[:5], print_summary=False)
                u0 = np.asarray(res.inputs)[:, 0]
                return type("R", (), {"ok": bool(res.success), "du": u0 - u})()

            def reset(self):
                pass
        ctrls["python-control (example)"] = _Example
    air = _mimo_rows(f"Aircraft (2 inputs, 4 outputs), python-control's problem ({ac.HORIZON} time points), "
                     f"{steps} states", ctrls, samples, n_slow, {"python-control (example)"})
    return {"tank": tank, "aircraft": air}


def bench_scan(args):
    import os
    from nmpc_teach.studies.claims_scan import MAP_CLAIMS, fine_scan

    steps, start = (150, 75) if args.quick else (600, 200)
    kw = dict(names=MAP_CLAIMS, factors=(1.5, 2.0, 2.5, 3.0), steps=steps, start=start, tol=0.05)
    t0 = time.perf_counter()
    fine_scan(names=("Fig. 5a",), factors=(1.5, 3.0), steps=20, start=10, tol=None, n_jobs=-1)
    t_pool = time.perf_counter() - t0          # starting joblib's workers (each imports the package)
    t0 = time.perf_counter()
    one = fine_scan(n_jobs=1, **kw)
    t_one = time.perf_counter() - t0
    t0 = time.perf_counter()
    every = fine_scan(n_jobs=-1, **kw)
    t_all = time.perf_counter() - t0
    same = {n: s.points for n, s in one.scans.items()} == {n: s.points for n, s in every.scans.items()}
    print(f"\n== A fine scan of the claims ({one.runs} runs of {steps} steps, factors 1.5–3, to 0.05): "
          f"one core against all {os.cpu_count()} (joblib) ==")
    print(f"  starting the workers (once per session, not counted): {t_pool:.1f} s")
    print(f"  one core {t_one:.1f} s, all cores {t_all:.1f} s: speed-up {t_one / t_all:.2f}x; "
          f"the same numbers: {same}")
    return {"one_core": t_one, "all_cores": t_all, "speedup": t_one / t_all, "same": same, "pool_start": t_pool}


def _moved(widget):
    """A control's value one step from its current one (the next option, the toggle, a slider
    step up, or down at its maximum)."""
    if hasattr(widget, "options") and widget.options:
        opts = [o[1] if isinstance(o, tuple) else o for o in widget.options]
        return opts[(opts.index(widget.value) + 1) % len(opts)]
    if isinstance(widget.value, bool):
        return not widget.value
    step = getattr(widget, "step", None) or (widget.max - widget.min) / 10
    up = widget.value + step
    return up if up <= widget.max else widget.value - step


def at_normal(seconds, gauge_ms):
    """A time measured at ``gauge_ms``, read at the normal gauge (never made slower)."""
    return seconds * min(1.0, NORMAL_GAUGE_MS / gauge_ms)


def bench_sliders(args):
    """Every control of every dashboard moved once: change -> new image, median and worst.

    Each dashboard is timed between two gauges; its worst move is judged against the target
    scaled by their mean, and also printed as read at the normal gauge."""
    from nmpc_teach.__main__ import DASHBOARDS, _load

    rows = {}
    print(f"\n== Every slider once: change to new image (target {SLIDER_TARGET_S} s at the normal "
          f"gauge of {NORMAL_GAUGE_MS:.0f} ms, scaled by the gauge around each dashboard) ==")
    print(f"  {'dashboard':<18} {'median':>9} {'worst':>9} {'worst control':<16} {'gauge':>13} "
          f"{'worst at normal':>15} {'target':>8}  verdict")
    for stem, dotted in DASHBOARDS:
        dash = _load(dotted)()
        dash.update()                       # the first draw, outside the timing
        defaults = dash.values()
        times = {}
        before = gauge()
        for name, widget in dash.controls.items():
            values = {**defaults, name: _moved(widget)}
            t0 = time.perf_counter()
            dash.update(**values)
            times[name] = time.perf_counter() - t0
            dash.update(**defaults)         # back, outside the timing
        after = gauge()
        g = 0.5 * (before + after)
        target = scaled(SLIDER_TARGET_S, g)
        worst = max(times, key=times.get)
        med = float(np.median(list(times.values())))
        ok = times[worst] <= target
        rows[stem] = {"median": med, "worst": times[worst], "worst_control": worst, "gauge_ms": (before, after),
                      "worst_at_normal": at_normal(times[worst], g), "target": target, "meets": ok}
        print(f"  {stem:<18} {fmt_t(med):>9} {fmt_t(times[worst]):>9} {worst:<16} "
              f"{before:5.1f}/{after:5.1f} ms {fmt_t(at_normal(times[worst], g)):>15} {target:7.2f} s  "
              f"{verdict(ok)}")
    met = sum(r["meets"] for r in rows.values())
    print(f"  {met} of {len(rows)} dashboards answer every control within the target")
    return rows


def bench_notebooks(args):
    """Each notebook's Run All at full length in a fresh kernel: total and slowest cells."""
    import os
    from pathlib import Path

    import nbformat
    from nbclient import NotebookClient

    folder = Path(__file__).resolve().parents[1] / "notebooks"
    g = gauge()
    target = scaled(NOTEBOOK_TARGET_S, g)
    print(f"\n== Run All at full length (target {NOTEBOOK_TARGET_S:.0f} s at the normal gauge, "
          f"{target:.1f} s at {g:.1f} ms) ==")
    env = {**os.environ, "NMPC_TEACH_FAST": "0", "NMPC_TEACH_PROGRESS": "0"}
    env.pop("MPLBACKEND", None)
    rows = {}
    saved = dict(os.environ)
    os.environ.clear()
    os.environ.update(env)                  # the kernel inherits this process's environment
    try:
        for path in sorted(folder.glob("[0-9][0-9]-*.ipynb")):
            nb = nbformat.read(path, as_version=4)
            client = NotebookClient(nb, timeout=600, kernel_name="python3",
                                    resources={"metadata": {"path": str(folder)}})
            t0 = time.perf_counter()
            client.execute()
            total = time.perf_counter() - t0
            cells = []
            for i, cell in enumerate(nb.cells):
                ex = cell.get("metadata", {}).get("execution", {})
                if "shell.execute_reply" in ex and "iopub.execute_input" in ex:
                    from datetime import datetime
                    t = (datetime.fromisoformat(ex["shell.execute_reply"].replace("Z", "+00:00"))
                         - datetime.fromisoformat(ex["iopub.execute_input"].replace("Z", "+00:00")))
                    cells.append((t.total_seconds(), i))
            cells.sort(reverse=True)
            rows[path.stem] = {"total": total, "slowest": cells[:3], "meets": total <= target}
            slow = ", ".join(f"cell {i} {t:.1f} s" for t, i in cells[:3])
            print(f"  {path.stem:<36} {total:6.1f} s  {verdict(total <= target)}  (slowest: {slow})")
    finally:
        os.environ.clear()
        os.environ.update(saved)
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer samples and shorter runs")
    p.add_argument("--no-python-control", action="store_true", help="skip python-control's MPC")
    p.add_argument("--only", choices=("qp", "examples", "blocks", "dashboards", "nmpc", "estimators", "mimo",
                                        "scan", "sliders", "notebooks"),
                   help="run one part only (notebooks run only when asked)")
    args = p.parse_args(argv)
    import cvxpy
    import daqp  # noqa: F401
    import control
    print(f"nmpc_teach {nt.__version__}, cvxpy {cvxpy.__version__}, control {control.__version__}, "
          f"numpy {np.__version__}, python {sys.version.split()[0]}")
    print(f"machine gauge (best of 5 x sum(range(10**6))): {gauge():.1f} ms; normal here: "
          f"{NORMAL_GAUGE_MS:.0f} ms")
    warnings.simplefilter("ignore", category=UserWarning)   # python-control's failed-solve warning
    summary = {}
    if args.only in (None, "qp"):
        summary["qp"] = gauged("qp", lambda a: [bench_qp(3, 2, a), bench_qp(30, 10, a)], args)
        small = summary["qp"][0]
        print("\n== Targets at Hu = 2, Hp = 3 ==")
        print(f"  fast vs cvxpy:          {small['ratio_cvxpy']:6.1f}x  "
              f"({verdict(small['ratio_cvxpy'] >= TARGETS['step_vs_cvxpy'])}, ≥ {TARGETS['step_vs_cvxpy']:.0f}x)")
        if "ratio_pc" in small:
            print(f"  fast vs python-control: {small['ratio_pc']:6.1f}x  "
                  f"({verdict(small['ratio_pc'] >= TARGETS['step_vs_python_control'])}, "
                  f"≥ {TARGETS['step_vs_python_control']:.0f}x)")
    if args.only in (None, "examples"):
        summary.update(gauged("examples", bench_examples, args))
    if args.only in (None, "blocks"):
        summary["blocks"] = gauged("blocks", bench_blocks, args)
    if args.only in (None, "dashboards"):
        summary["dashboards"] = gauged("dashboards", bench_dashboards, args)
    if args.only in (None, "nmpc"):
        summary["nmpc"] = gauged("nmpc", bench_nmpc, args)
    if args.only in (None, "estimators"):
        summary["estimators"] = gauged("estimators", bench_estimators, args)
    if args.only in (None, "mimo"):
        summary["mimo"] = gauged("mimo", bench_mimo, args)
    if args.only in (None, "scan"):
        summary["scan"] = gauged("scan", bench_scan, args)
    if args.only in (None, "sliders"):
        summary["sliders"] = gauged("sliders", bench_sliders, args)
    if args.only == "notebooks":
        summary["notebooks"] = gauged("notebooks", bench_notebooks, args)
    print_verdicts(summary_rows(summary, args.quick))
    return summary


def summary_rows(summary, quick=False):
    """One row per section run: ``(section, target, measured, verdict, gauges)``.

    A target in seconds is scaled by the section's mean gauge (:func:`scaled`); a section
    without a target says so; quick mode's shortened runs get no verdict on a full-run target."""
    rows = []

    def add(section, target, measured, ok, key):
        g = GAUGES.get(key)
        gauges = f"{g[0]:.1f} / {g[1]:.1f} ms" if g else "—"
        rows.append((section, target, measured, "no target" if ok is None else verdict(ok), gauges))

    def mean_gauge(key):
        g = GAUGES.get(key, (NORMAL_GAUGE_MS, NORMAL_GAUGE_MS))
        return 0.5 * (g[0] + g[1])

    if "qp" in summary:
        small = summary["qp"][0]
        add("QP step: fast vs cvxpy", f"≥ {TARGETS['step_vs_cvxpy']:.0f}x", f"{small['ratio_cvxpy']:.1f}x",
            small["ratio_cvxpy"] >= TARGETS["step_vs_cvxpy"], "qp")
        if "ratio_pc" in small:
            add("QP step: fast vs python-control", f"≥ {TARGETS['step_vs_python_control']:.0f}x",
                f"{small['ratio_pc']:.1f}x", small["ratio_pc"] >= TARGETS["step_vs_python_control"], "qp")
    for name, key in (("example1", "example1_s"), ("example2", "example2_s")):
        if name in summary:
            t, target = summary[name]["fast_s"], scaled(TARGETS[key], mean_gauge("examples"))
            add(f"{name.replace('example', 'Example ')}: whole run", f"≤ {target:.2f} s",
                f"{t:.3f} s", None if quick else t <= target, "examples")
    if "blocks" in summary:
        add("per-step blocks", "—", f"{len(summary['blocks']) - 1} blocks", None, "blocks")
    if "dashboards" in summary:
        target = scaled(SLIDER_TARGET_S, mean_gauge("dashboards"))
        times = {k: v for k, v in summary["dashboards"].items() if k != "gauge_ms"}
        met = sum(t <= target for t in times.values())
        add("redraw at the defaults", f"≤ {target:.2f} s each", f"{met} of {len(times)} within",
            met == len(times), "dashboards")
    if "nmpc" in summary:
        r = summary["nmpc"]["ratio_full"]
        add("paper's QP vs exact NMPC", f"≥ {TARGETS['qp_vs_full_nmpc']:.0f}x", f"{r:.1f}x",
            r >= TARGETS["qp_vs_full_nmpc"], "nmpc")
    for key, section in (("estimators", "estimators and corrections (nb10)"), ("mimo", "tank and aircraft (nb09)"),
                         ("scan", "claims scan, one core vs all")):
        if key in summary:
            add(section, "—", "ratios above", None, key)
    if "sliders" in summary:
        dashes = {k: v for k, v in summary["sliders"].items() if k != "gauge_ms"}
        met = sum(r["meets"] for r in dashes.values())
        worst = max(dashes.values(), key=lambda r: r["worst_at_normal"])
        add("every slider once", f"≤ {SLIDER_TARGET_S} s at normal", f"{met} of {len(dashes)} within, "
            f"worst {worst['worst_at_normal']:.2f} s at normal", met == len(dashes), "sliders")
    if "notebooks" in summary:
        nbs = {k: v for k, v in summary["notebooks"].items() if k != "gauge_ms"}
        met = sum(r["meets"] for r in nbs.values())
        add("Run All at full length", f"≤ {NOTEBOOK_TARGET_S:.0f} s at normal", f"{met} of {len(nbs)} within",
            met == len(nbs), "notebooks")
    return rows


def print_verdicts(rows):
    """The closing table: every section's target, measured value, verdict and gauges."""
    if not rows:
        return
    print(f"\n== Every section against its target (gauge before / after the section; normal "
          f"{NORMAL_GAUGE_MS:.0f} ms) ==")
    w = max(len(r[0]) for r in rows)
    for section, target, measured, result, gauges in rows:
        print(f"  {section:<{w}}  {target:<20} {measured:<36} {result:<14} {gauges}")


if __name__ == "__main__":
    main()
