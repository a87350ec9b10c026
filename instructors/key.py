"""The answer key: every exercise of the notebooks, its solution and its hidden test, once.

Instructor material: this file lives outside the ``nmpc_teach`` package (students install the
package, not this folder), is not built into the site and must stay out of any repository the
students can read (docs/instructors.md: a private copy of the repository).
``python -m nmpc_teach assignments --key instructors/key.py`` and ``grade --key ...`` read it
(:func:`nmpc_teach.coursework.keyfile.load`).

The notebooks' exercise cells (the student's view) leave each answer variable at ``None``
(or a function stub) and end with a visible check (:func:`nmpc_teach.exercises.check`). For every
exercise cell the key holds a right answer, equivalent right answers written another way,
wrong answers with the words the visible check must print for them, and the hidden test the
autograder runs (an otter-grader test function, written here as source).

Each hidden test takes only the declared answers (``my_*``) from the graded kernel: it imports
the package and rebuilds the exercise's system from the exercise's parameters written out
here, so redefining any other name of the notebook cannot change a grade. Its ``tolerance``
says why the bound is what it is. ``tests/test_exercises.py`` runs every right, equivalent and
wrong answer through both the visible check and the hidden test in the suite's one run of each
notebook.
"""

from __future__ import annotations

from nmpc_teach.coursework.keyfile import Exercise

__all__ = ["EXERCISES"]

_BOOL = "a yes/no answer: exactly the measured verdict"

# The answers of the function exercises 01, 02 and 03 ex. 4; their wrong answers in the list
# below are small edits of them (each one mistake a student makes).
_PSI_OMEGA = '''def my_psi_omega(model, x, u_prev, Hp, Hu):
    m = model.m
    xbar, S = np.asarray(x, dtype=float), np.zeros((m, Hu))
    Psi, Omega = [], []
    for j in range(Hp):
        T_j = np.zeros(Hu)
        T_j[: min(j, Hu - 1) + 1] = 1.0
        f, A, b = model.coefficients(xbar)
        S = A @ S + np.outer(b, T_j)
        xbar = f + A @ xbar + b * u_prev
        Psi.append(xbar)
        Omega.append(S)
    return np.concatenate(Psi), np.vstack(Omega)
'''
_STACKED_ROWS = '''def my_stacked_constraints(st, CPsi, COmega, u_prev):
    Hp, Hu = COmega.shape
    L = np.tril(np.ones((Hu, Hu)))
    A, b = [], []

    def rows(M, offset, lo, hi):
        for i in range(M.shape[0]):
            if lo is not None:
                A.append(-M[i])
                b.append(-(lo - offset[i]))
            if hi is not None:
                A.append(M[i])
                b.append(hi - offset[i])

    rows(L, np.full(Hu, u_prev), st.u_min, st.u_max)
    rows(COmega, CPsi, st.y_min, st.y_max)
    rows(np.eye(Hu), np.zeros(Hu), st.du_min, st.du_max)
    return np.array(A).reshape(-1, Hu), np.array(b, dtype=float)
'''
_NEWTON_STEP = '''def my_newton_step(model, Y, inputs, x0):
    x, Phi = np.asarray(x0, dtype=float), np.eye(model.m)
    H, J = [model.C @ x], [model.C @ Phi]
    for u in inputs:
        A, _ = model.jacobian(x, u)
        x, Phi = model.step(x, u), A @ Phi
        H.append(model.C @ x)
        J.append(model.C @ Phi)
    r = np.asarray(Y, dtype=float) - np.array(H)
    return x0 + np.linalg.lstsq(np.array(J), r, rcond=None)[0]
'''

EXERCISES = [
    # 00: measured on the demo's window (300 steps from k = 150): violation 0.069 without, 0.039 with.
    Exercise("00-start-here.ipynb", "e3b133ef", "exercise_1", {"my_answer": "True"},
             ({"my_answer": "np.True_"},), (({"my_answer": "False"}, "says otherwise"),
                                            ({"my_answer": "'True'"}, "must be True or False")),
             '''def test_exercise_1(my_answer):
    from nmpc_teach.exercises import as_bool
    from nmpc_teach.examples import ge_li_lee_plant
    from nmpc_teach.studies import example2
    from nmpc_teach.variants import drawn
    p = {"frequency": 0.05, **drawn("00-start-here", "exercise_1", VARIANT_SEED)}
    c = example2.compare_correction(ge_li_lee_plant(blend=0.0, frequency=p["frequency"]), "output", 300, 150)
    helps = c.with_.metrics["y_violation_after"] < c.without.metrics["y_violation_after"]
    assert as_bool(my_answer) is bool(helps), f"the measurement at frequency {p['frequency']:g} says otherwise"''', _BOOL),
    # 01 ex. 1: column 0 of Omega for Hp = 2, Hu = 1 is [B; AB + B] (eq. 5 for a linear model).
    Exercise("01-predictor.ipynb", "67529a6a", "exercise_1",
             {"my_Omega": "np.vstack([B, A @ B + B]).reshape(4, 1)"},
             ({"my_Omega": "np.concatenate([B.ravel(), (A @ B + B).ravel()])"},
              {"my_Omega": "(np.vstack([B, A @ B + B])).tolist()"}),
             (({"my_Omega": "np.vstack([B, A @ B]).reshape(4, 1)"}, "block j of column 0"),
              ({"my_Omega": "np.ones(3)"}, "must have 4 entries")),
             '''def test_exercise_1(my_Omega):
    import numpy as np
    from nmpc_teach.exercises import as_array
    from nmpc_teach.examples import systems
    from nmpc_teach.variants import drawn
    p = {"ts": 0.5, **drawn("01-predictor", "exercise_1", VARIANT_SEED)}
    lin = systems.double_integrator(ts=p["ts"])      # the notebook's system (cell bd0e2dd2)
    A, B = lin.A, lin.B
    want = np.vstack([B, A @ B + B])
    assert np.allclose(as_array(my_Omega, want.shape), want, rtol=1e-9, atol=1e-12), "not column 0 of Omega"''',
             "Ω is a sum of matrix products: equal to round-off (relative 1e-9)"),
    # 01 ex. 2: u(k) -> x3(k+1) -> x1(k+2) (linear c13) -> sin x1 in x1(k+3): affine up to 2.
    Exercise("01-predictor.ipynb", "f9049bdb", "exercise_2", {"my_answer": "2"}, ({"my_answer": "2.0"},),
             (({"my_answer": "3"}, "too long"), ({"my_answer": "1"}, "too short"),
              ({"my_answer": "'two'"}, "must be an integer")),
             '''def test_exercise_2(my_answer):
    from nmpc_teach.exercises import as_integer
    assert as_integer(my_answer) == 2, "x(k+j) is affine in the inputs up to j = 2 for this model"''',
             "an integer: exactly the horizon measured by nonaffinity"),
    # 01 ex. 3: the two ratios, computed as the exercise says (measured: 4.03 and 2.00).
    Exercise("01-predictor.ipynb", "46f9aacd", "exercise_3",
             {"ratio_linearized": "(lambda e: e(0.02) / e(0.01))(lambda s: nt.prediction_error("
                                  "m15, np.full(2, 0.5), 0.2, 2, 2, method='linearized', scale=s)[1])",
              "ratio_paper": "(lambda e: e(0.02) / e(0.01))(lambda s: nt.prediction_error("
                             "m15, np.full(2, 0.5), 0.2, 2, 2, method='paper', scale=s)[1])"},
             ({"ratio_linearized": "4.0", "ratio_paper": "2.0"},),
             (({"ratio_linearized": "2.0", "ratio_paper": "4.0"}, "expected about 4"),
              ({"ratio_paper": "None"}, "ratio_paper must be a finite number")),
             '''def test_exercise_3(ratio_linearized, ratio_paper):
    from nmpc_teach.exercises import as_number
    assert 3.5 < as_number(ratio_linearized) < 4.5, "the linearized error is O(scale^2): ratio about 4"
    assert 1.7 < as_number(ratio_paper) < 2.3, "the paper predictor's error is O(scale): ratio about 2"''',
             "'about 4' and 'about 2': the ratio of an O(s^2) and an O(s) error up to the next order's "
             "share at these scales (measured 4.03 and 2.00); the bands 3.5-4.5 and 1.7-2.3 keep the two "
             "orders apart"),
    # 01 ex. 4: Ψ and Ω by the sensitivity recursion (the right answer) or by products of the frozen
    # A_j (the equivalent one); the hidden test draws three models (a linear one, two strict-feedback
    # ones the notebook never shows), states and horizons from a seed and compares with nt.predict.
    Exercise("01-predictor.ipynb", "ex4-my-psi-omega", "exercise_4",
             {"my_psi_omega": _PSI_OMEGA},
             ({"my_psi_omega": '''def my_psi_omega(model, x, u_prev, Hp, Hu):
    xs, As, bs = [np.asarray(x, dtype=float)], [], []
    for j in range(Hp):
        f, A, b = model.coefficients(xs[-1])
        As.append(A)
        bs.append(b)
        xs.append(f + A @ xs[-1] + b * u_prev)
    m = xs[0].size
    Omega = np.zeros((Hp * m, Hu))
    for j in range(1, Hp + 1):
        for p in range(j):
            g = bs[p]
            for i in range(p + 1, j):
                g = As[i] @ g
            Omega[(j - 1) * m : j * m, : min(p, Hu - 1) + 1] += g[:, None]
    return np.concatenate(xs[1:]), Omega
'''},),
             (({"my_psi_omega": _PSI_OMEGA.replace("T_j[: min(j, Hu - 1) + 1]", "T_j[min(j, Hu - 1)]")},
               "linear: Ω[7, 0] is off by"),                    # Δu(k+q) moves only u(k+q)
              ({"my_psi_omega": _PSI_OMEGA.replace("coefficients(xbar)", "coefficients(x)")},
               "form (2), nonlinear in xₘ₋₁: Ψ[10] is off by"),  # coefficients frozen at x(k)
              ({"my_psi_omega": _PSI_OMEGA.replace("np.vstack(Omega)", "np.array(Omega)")},
               "linear: Ω has shape (4, 2, 2), expected (8, 2)"),
              ({"my_psi_omega": _PSI_OMEGA.replace("A @ xbar + b * u_prev", "A @ xbar")},
               "linear: Ψ[7] is off by")),                      # the nominal inputs at 0
             '''def test_exercise_4(my_psi_omega):
    import numpy as np
    import nmpc_teach as nt
    rng = np.random.default_rng(2026)
    A = rng.normal(size=(3, 3))
    A *= 0.9 / np.max(np.abs(np.linalg.eigvals(A)))
    a, c = rng.uniform(0.3, 0.9, 4), rng.uniform(0.5, 1.5, 4)
    models = [
        nt.LinearModel(A, rng.normal(size=3), rng.normal(size=3)),
        nt.StrictFeedbackModel(lambda x: a * np.sin(x + np.roll(x, 1)), lambda x: c * (1 + 0.3 * np.cos(x)),
                               C=[1.0, 0.0, 0.0, 0.0], linear=0.5 * np.eye(4)),
        nt.StrictFeedbackModel(lambda x: np.array([0.8 * np.tanh(x[0] * x[1]), 0.3 * x[0] ** 2]),
                               lambda x: np.array([0.7, 1.0 + 0.2 * x[0]]), C=[0.0, 1.0]),
    ]
    for model in models:
        Hp = int(rng.integers(3, 8))
        for Hu in (1, Hp, int(rng.integers(2, Hp))):
            x, u_prev = rng.uniform(-1, 1, model.m), float(rng.uniform(-1, 1))
            try:
                Psi, Omega = my_psi_omega(model, x, u_prev, Hp, Hu)
            except NotImplementedError:
                raise AssertionError("my_psi_omega raises NotImplementedError: write it first") from None
            want = nt.predict(model, x, u_prev, Hp, Hu)
            where = f"a {model.m}-state {model.name} model with Hp = {Hp}, Hu = {Hu}"
            for got, ref, name in ((Psi, want.Psi, "Ψ"), (Omega, want.Omega, "Ω")):
                assert np.shape(got) == ref.shape, f"{name} has shape {np.shape(got)} on {where}"
                assert np.allclose(got, ref, rtol=1e-8, atol=1e-10), f"{name} is wrong on {where}"''',
             "Ψ and Ω are sums of matrix products: equal to round-off (relative 1e-8) on every drawn system; "
             "a function that returns this notebook's numbers fails on the drawn ones"),
    # 02 ex. 1: with |du| <= 2 the input bound replaces the rate bound (measured with plane_solution).
    Exercise("02-constrained-qp.ipynb", "ce1c96e3", "exercise_1", {"my_active": '["u(k) ≤ 1", "y(k+5) ≤ 1.2"]'},
             ({"my_active": '("y(k+5)<=1.2", "u(k+0) <= 1")'}, {"my_active": '"u(k)<=1, y(k+5) <= 1.2"'}),
             (({"my_active": '["y(k+5) ≤ 1.2", "Δu(k) ≤ 0.8"]'},
               "not active at the optimum: Δu(k) ≤ 0.8; 1 active row missing (an input bound (8))"),
              ({"my_active": "[]"}, "2 active rows missing (an input bound (8), an output bound (9))"),
              ({"my_active": "42"}, "must be a list of strings")),
             '''def test_exercise_1(my_active):
    import numpy as np
    from nmpc_teach.exercises import as_labels
    from nmpc_teach.examples import systems
    from nmpc_teach.studies.qp_plane import default_plane_settings, plane_solution
    from nmpc_teach.variants import drawn
    du = {"du_bound": 2.0, **drawn("02-constrained-qp", "exercise_1", VARIANT_SEED)}["du_bound"]
    model = systems.double_integrator(ts=0.5)        # the notebook's system and state (cell 53f6a752)
    got = plane_solution(model, default_plane_settings(du_min=-du, du_max=du), np.zeros(2), 0.0, 1.0).active
    assert as_labels(my_active) == as_labels(got), "not the active rows of (11) at the optimum"''',
             "a set of rows: exactly the active set, compared as plain text (<= for ≤, spaces ignored)"),
    # 02 ex. 2: y(k+1) = x1 + 0.5 x2 + 0.125 u >= 1.375 > 1.2 for |u| <= 1.
    Exercise("02-constrained-qp.ipynb", "9847fe06", "exercise_2", {"my_x0": "np.array([1.0, 1.0])"},
             ({"my_x0": "[2, 0]"},),
             (({"my_x0": "np.array([0.0, 0.0])"}, "can still be brought below 1.2"),
              ({"my_x0": "np.zeros(3)"}, "must have 2 entries")),
             '''def test_exercise_2(my_x0):
    import numpy as np
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_array
    from nmpc_teach.examples import systems
    from nmpc_teach.studies.qp_plane import default_plane_settings
    model, s = systems.double_integrator(ts=0.5), default_plane_settings()
    r = nt.NMPC(model, s).step(as_array(my_x0, (2,)), 0.0, np.ones(s.Hp))
    assert r.status == "infeasible", f"the QP is {r.status!r} from this state"''',
             "the QP's own verdict at the state: infeasible or not"),
    # 02 ex. 3: measured difference 1e-9 at penalty 1 and 10, 0.0104 at 0.01.
    Exercise("02-constrained-qp.ipynb", "4b576e90", "exercise_3", {"my_penalty": "0.01"},
             ({"my_penalty": "1 / 200"},),
             (({"my_penalty": "10.0"}, "still agree"), ({"my_penalty": "'low'"}, "must be a finite number")),
             '''def test_exercise_3(my_penalty):
    import numpy as np
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_number
    from nmpc_teach.examples import systems
    from nmpc_teach.studies.qp_plane import default_plane_settings
    model, s = systems.double_integrator(ts=0.5), default_plane_settings(Hp=5)   # cells 53f6a752, 71139ba3
    x, u_prev, ref = np.zeros(2), 0.0, np.ones(s.Hp)
    hard = nt.NMPC(model, s, backend="cvxpy").step(x, u_prev, ref)
    s3 = s.replace(soft_output=True, soft_penalty=as_number(my_penalty))
    d = np.abs(nt.NMPC(model, s3, backend="cvxpy").step(x, u_prev, ref).dU - hard.dU).max()
    assert d > 1e-4, f"the soft and hard solutions agree (difference {d:.1e})"''',
             "an exact penalty reproduces the hard solution to the solver's accuracy (1e-9 measured); "
             "a difference above 1e-4 is a different solution"),
    # 02 ex. 4: the rows of (11) in the order of qp.stacked_constraints (a loop over elements, or
    # stacked blocks interleaved); the hidden test draws six settings (horizons, bounds present or
    # absent) and predictions of a linear model from a seed and compares with qp.stacked_constraints.
    Exercise("02-constrained-qp.ipynb", "ex4-my-stacked-constraints", "exercise_4",
             {"my_stacked_constraints": _STACKED_ROWS},
             ({"my_stacked_constraints": '''def my_stacked_constraints(st, CPsi, COmega, u_prev):
    Hu = COmega.shape[1]
    blocks = [
        (np.tril(np.ones((Hu, Hu))), u_prev * np.ones(Hu), st.u_min, st.u_max),
        (COmega, CPsi, st.y_min, st.y_max),
        (np.eye(Hu), np.zeros(Hu), st.du_min, st.du_max),
    ]
    A, b = np.zeros((0, Hu)), np.zeros(0)
    for M, offset, lo, hi in blocks:
        sides = [(-1.0, lo), (1.0, hi)]
        sides = [(sign, v) for sign, v in sides if v is not None]
        if not sides:
            continue
        Ms = np.stack([sign * M for sign, _ in sides], axis=1).reshape(-1, Hu)
        bs = np.stack([sign * (v - offset) for sign, v in sides], axis=1).reshape(-1)
        A, b = np.vstack([A, Ms]), np.concatenate([b, bs])
    return A, b
'''},),
             (({"my_stacked_constraints": _STACKED_ROWS.replace("np.tril(np.ones((Hu, Hu)))", "np.eye(Hu)")},
               "section 1: A[2, 0] is off by"),                 # u(k+i) taken as Δu(k+i)
              ({"my_stacked_constraints": _STACKED_ROWS.replace("A.append(-M[i])", "A.append(M[i])")},
               "section 1: A[12, 0] is off by"),                # lower rows not negated
              ({"my_stacked_constraints": _STACKED_ROWS.replace("COmega, CPsi,", "COmega, np.zeros(Hp),")},
               "y_min = 0.5 (section 3): b[12] is off by"),     # the output rows without CΨ
              ({"my_stacked_constraints": _STACKED_ROWS.replace("np.array(A).reshape(-1, Hu)", "np.array(A).T")},
               "section 1: A has shape (2, 18), expected (18, 2)")),
             '''def test_exercise_4(my_stacked_constraints):
    import numpy as np
    import nmpc_teach as nt
    from nmpc_teach import qp
    rng = np.random.default_rng(2026)
    A = rng.normal(size=(3, 3))
    A *= 0.95 / np.max(np.abs(np.linalg.eigvals(A)))
    model = nt.LinearModel(A, rng.normal(size=3), rng.normal(size=3))
    for trial in range(6):
        Hp = int(rng.integers(2, 9))
        Hu = int(rng.integers(1, Hp + 1))
        bounds = {}
        for lo, hi in (("u_min", "u_max"), ("y_min", "y_max"), ("du_min", "du_max")):
            if trial == 0 or rng.uniform() < 0.75:
                bounds[lo] = float(-rng.uniform(0.1, 2.0))
            if trial == 0 or rng.uniform() < 0.75:
                bounds[hi] = float(rng.uniform(0.1, 2.0))
        st = nt.MPCSettings(Hp=Hp, Hu=Hu, Q=1.0, R=0.1, **bounds)
        x, u_prev = rng.uniform(-1, 1, 3), float(rng.uniform(-1, 1))
        pred = nt.predict(model, x, u_prev, Hp, Hu)
        try:
            A_got, b_got = my_stacked_constraints(st, pred.CPsi, pred.COmega, u_prev)
        except NotImplementedError:
            raise AssertionError("my_stacked_constraints raises NotImplementedError: write it first") from None
        A_want, b_want = qp.stacked_constraints(st, pred, u_prev)
        where = f"Hp = {Hp}, Hu = {Hu}, bounds {sorted(bounds)}"
        assert np.shape(A_got) == A_want.shape, f"A has shape {np.shape(A_got)} with {where}"
        assert np.shape(b_got) == b_want.shape, f"b has shape {np.shape(b_got)} with {where}"
        assert np.allclose(A_got, A_want, rtol=1e-9, atol=1e-12), f"A is wrong with {where}"
        assert np.allclose(b_got, b_want, rtol=1e-9, atol=1e-12), f"b is wrong with {where}"''',
             "A and b are sums and differences of the prediction's entries: equal to round-off "
             "(relative 1e-9) on every drawn setting; a function that returns this notebook's rows fails "
             "on the drawn ones"),
    # 03 ex. 1: max error at 5, 6, 7 iterations: 2.1e-6, 3.8e-12, 2.3e-14 (150 steps); 1.8e-4, 9.5e-9 (600).
    Exercise("03-newton-observer.ipynb", "5d07da14", "exercise_1", {"my_iterations": "6"},
             ({"my_iterations": "6.0"},),
             (({"my_iterations": "5"}, "still above 1e-7"), ({"my_iterations": "7"}, "fewer iterations are enough"),
              ({"my_iterations": "'6'"}, "must be an integer")),
             '''def test_exercise_1(my_iterations):
    from nmpc_teach.exercises import as_integer
    assert as_integer(my_iterations) == 6, "not the smallest number of iterations below 1e-7"''',
             "an integer: exactly the smallest count the observer study measures (5: 2e-6, 6: 4e-12)"),
    # 03 ex. 3: x4 error 29 rad/s at noise 1e-4 (33 at 600 steps), linear: 1 rad/s near 3.4e-6.
    Exercise("03-newton-observer.ipynb", "bff5b8a9", "exercise_3", {"my_noise": "4e-6"},
             ({"my_noise": "np.float64(5e-6)"},),
             (({"my_noise": "1e-6"}, "stays below 1 rad/s"), ({"my_noise": "2e-5"}, "already at half")),
             '''def test_exercise_3(my_noise):
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_number
    from nmpc_teach.studies.observer import observer_study
    steps = 150 if nt.fast_mode() else 600           # the notebook's STEPS
    n = as_number(my_noise)
    e4 = lambda s: observer_study("robot", iterations=2, noise=s, steps=steps).max_error[3]
    assert e4(n) > 1 > e4(n / 2), "the x4 error must pass 1 rad/s between half your noise and your noise"''',
             "'to within a factor of 2', as the exercise asks: the x4 error passes 1 rad/s between "
             "half the answer and the answer, measured on the same run length"),
    # 03 ex. 4: one Newton step with the chain-rule Jacobian (the right answer) or central differences
    # of the whole H and a pseudo-inverse (the equivalent: measured within 1e-10 on the small system,
    # 3e-7 (relative 5e-8) on the ill-conditioned robot); the hidden test draws three models, windows
    # with N = m and N = m + 2, and guesses from a seed.
    Exercise("03-newton-observer.ipynb", "ex4-my-newton-step", "exercise_4",
             {"my_newton_step": _NEWTON_STEP},
             ({"my_newton_step": '''def my_newton_step(model, Y, inputs, x0):
    def H(z):
        out = [model.C @ z]
        for u in inputs:
            z = model.step(z, u)
            out.append(model.C @ z)
        return np.array(out)

    x0 = np.asarray(x0, dtype=float)
    J = np.zeros((len(inputs) + 1, x0.size))
    for i in range(x0.size):
        e = np.zeros(x0.size)
        e[i] = 1e-5 * max(1.0, abs(x0[i]))
        J[:, i] = (H(x0 + e) - H(x0 - e)) / (2 * e[i])
    return x0 + np.linalg.pinv(J) @ (np.asarray(Y, dtype=float) - H(x0))
'''},),
             (({"my_newton_step": _NEWTON_STEP.replace("x0 + np.linalg", "x0 - np.linalg")},
               "small system, N = 3: x0[0] is off by"),          # the step's sign
              ({"my_newton_step": _NEWTON_STEP.replace("lstsq(np.array(J), r, rcond=None)[0]",
                                                       "solve(np.array(J), r)")},
               "could not be checked (LinAlgError"),              # an inverse: N > m fails
              ({"my_newton_step": _NEWTON_STEP.replace("A @ Phi", "Phi")},
               "small system, N = 3: x0[1] is off by"),           # no chain rule
              ({"my_newton_step": _NEWTON_STEP.replace("return x0 +", "return x +")},
               "small system, N = 3: x0[2] is off by")),          # steps from x(k), not x(k-N+1)
             '''def test_exercise_4(my_newton_step):
    import numpy as np
    import nmpc_teach as nt
    rng = np.random.default_rng(2026)
    A = rng.normal(size=(3, 3))
    A *= 0.9 / np.max(np.abs(np.linalg.eigvals(A)))
    a, c = rng.uniform(0.2, 0.6, 4), rng.uniform(0.5, 1.0, 4)
    models = [
        nt.LinearModel(A, rng.normal(size=3), rng.normal(size=3)),
        nt.StrictFeedbackModel(lambda x: a * np.sin(x + np.roll(x, -1)), lambda x: c * (1 + 0.2 * np.cos(x)),
                               C=[1.0, 0.0, 0.0, 0.0], linear=0.6 * np.eye(4)),
        nt.StrictFeedbackModel(lambda x: np.array([0.5 * np.tanh(x[1]) + 0.2 * x[0], 0.3 * np.sin(x[0])]),
                               lambda x: np.array([0.8 + 0.1 * np.cos(x[0]), 1.0]), C=[1.0, 0.0]),
    ]
    for model in models:
        for N in (model.m, model.m + 2):
            x = rng.uniform(-1, 1, model.m)
            inputs = rng.uniform(-1, 1, N - 1)
            Y = [model.output(x)]
            for u in inputs:
                x = model.step(x, u)
                Y.append(model.output(x))
            x0 = rng.uniform(-1, 1, model.m)
            try:
                got = my_newton_step(model, np.array(Y), inputs, x0)
            except NotImplementedError:
                raise AssertionError("my_newton_step raises NotImplementedError: write it first") from None
            want = nt.NewtonObserver(model, N=N, iterations=1).solve(np.array(Y), inputs, x0)[0]
            where = f"a {model.m}-state {model.name} model with N = {N}"
            assert np.shape(got) == want.shape, f"the step has shape {np.shape(got)} on {where}"
            assert np.allclose(got, want, rtol=1e-6, atol=1e-8), f"the step is wrong on {where}"''',
             "one least-squares step: a Jacobian by central differences moves it by less than the relative "
             "1e-6 accepted (5e-8 measured on the robot); a wrong Jacobian, sign or start by order 1"),
    # 04 ex. 1: constant reference 0.3: RMS 3.8e-3 with, 7.2e-2 without the correction.
    Exercise("04-past-information-correction.ipynb", "ex1-constant-reference", "exercise_1",
             {"my_reference": "0.3", "my_answer": "True"}, ({"my_reference": "np.float64(0.3)"},),
             (({"my_answer": "False"}, "say otherwise"), ({"my_reference": "'flat'"}, "must be a finite number")),
             '''def test_exercise_1(my_reference, my_answer):
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_bool, as_number
    from nmpc_teach.studies.correction import known_mismatch_run
    steps = 80 if nt.fast_mode() else 200            # the notebook's STEPS
    r = as_number(my_reference)
    with_ = known_mismatch_run(Hh=1, start=20, steps=steps, reference=r).result.rms_error(21)
    without = known_mismatch_run(Hh=1, start=20, steps=steps, reference=r, correct=False).result.rms_error(21)
    assert as_bool(my_answer) == bool(with_ < without), "the runs at this constant reference say otherwise"''',
             "a yes/no answer, checked against the two runs at the student's constant reference"),
    # 04 ex. 2: Hh = 2 transitions determine constant df, dg; Hh = 1 cannot.
    Exercise("04-past-information-correction.ipynb", "1b37aace", "exercise_2", {"my_Hh": "2"},
             ({"my_Hh": "2.0"},),
             (({"my_Hh": "1"}, "still off by"), ({"my_Hh": "3"}, "a smaller Hh is enough"),
              ({"my_Hh": "2.5"}, "must be an integer")),
             '''def test_exercise_2(my_Hh):
    from nmpc_teach.exercises import as_integer
    assert as_integer(my_Hh) == 2, "two transitions with different inputs determine constant df, dg"''',
             "an integer: exactly the smallest Hh whose estimate is at round-off (Hh = 1 is off by 0.3)"),
    # 04 ex. 3: plant gain 0.05 is below the guard's floor 0.1 (guard fired 60 of 60 steps in fast mode);
    # -0.7 is below the slider but its gain 0.3 is above the floor (no guard); -0.5 is in the slider's range.
    Exercise("04-past-information-correction.ipynb", "e43a61c2", "exercise_3", {"my_dg2": "-0.95"},
             ({"my_dg2": "-0.92"},),
             (({"my_dg2": "-0.5"}, "inside the slider's range"), ({"my_dg2": "-0.7"}, "the guard did not act"),
              ({"my_dg2": "'-0.95'"}, "must be a finite number")),
             '''def test_exercise_3(my_dg2):
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_number
    from nmpc_teach.studies.correction import known_mismatch_run
    steps = 80 if nt.fast_mode() else 200            # the notebook's STEPS
    dg2 = as_number(my_dg2)
    assert dg2 < -0.6, "inside the slider's range"
    assert known_mismatch_run(dg2=dg2, Hh=2, start=20, steps=steps).correction.guard_count > 0, "the guard did not act"''',
             "the exercise's two conditions: below -0.6 and at least one step on which the guard acted"),
    # 04 ex. 4: Section IV's least squares of every row (a function). Exact (lstsq on exact data):
    # the key's function equals PastInformationCorrection (guard off) to round-off on the hidden
    # systems and recovers their constant corrections for Hh >= 2; u as every row's channel, or every
    # stored transition instead of the last Hh, is off at Hh = 1 (the minimum-norm split).
    Exercise("04-past-information-correction.ipynb", "ex4-ls-correction", "exercise_4",
             {"my_ls_correction": '''def my_ls_correction(model, xs, us, Hh):
    xs, us = np.asarray(xs, dtype=float), np.asarray(us, dtype=float).reshape(-1)
    k, m = len(xs) - 1, xs.shape[1]
    newest = range(k, k - Hh, -1)
    A = np.array([xs[j] - model.step(xs[j - 1], us[j - 1]) for j in newest])
    C = np.array([np.append(xs[j - 1][1:], us[j - 1]) for j in newest])
    df, dg = np.empty(m), np.empty(m)
    for i in range(m):
        B = np.column_stack([np.ones(Hh), C[:, i]])
        df[i], dg[i] = np.linalg.lstsq(B, A[:, i], rcond=None)[0]
    return df, dg'''},
             ({"my_ls_correction": '''def my_ls_correction(model, xs, us, Hh):
    # the pseudo-inverse gives the same minimum-norm solution; the channels from model.channel
    pairs = [(xs[j], xs[j - 1], us[j - 1]) for j in range(len(xs) - 1, len(xs) - 1 - Hh, -1)]
    A = np.array([x - model.step(xp, u) for x, xp, u in pairs])
    C = np.array([model.channel(xp, u) for x, xp, u in pairs])
    X = [np.linalg.pinv(np.column_stack([np.ones(Hh), C[:, i]])) @ A[:, i] for i in range(A.shape[1])]
    return np.array([x[0] for x in X]), np.array([x[1] for x in X])'''},),
             (({"my_ls_correction": '''def my_ls_correction(model, xs, us, Hh):
    # wrong: u as the channel of every row
    newest = range(len(xs) - 1, len(xs) - 1 - Hh, -1)
    A = np.array([xs[j] - model.step(xs[j - 1], us[j - 1]) for j in newest])
    B = np.column_stack([np.ones(Hh), [us[j - 1] for j in newest]])
    X = np.linalg.lstsq(B, A, rcond=None)[0]
    return X[0], X[1]'''}, "off by"),
              ({"my_ls_correction": '''def my_ls_correction(model, xs, us, Hh):
    # wrong: every stored transition, not the last Hh
    pairs = [(xs[j], xs[j - 1], us[j - 1]) for j in range(1, len(xs))]
    A = np.array([x - model.step(xp, u) for x, xp, u in pairs])
    C = np.array([model.channel(xp, u) for x, xp, u in pairs])
    X = [np.linalg.lstsq(np.column_stack([np.ones(len(C)), C[:, i]]), A[:, i], rcond=None)[0]
         for i in range(A.shape[1])]
    return np.array([x[0] for x in X]), np.array([x[1] for x in X])'''}, "(Hh = 1)"),
              ({"my_ls_correction": "def my_ls_correction(model, xs, us, Hh):\n    return 0.1, -0.3\n"},
               "could not be checked")),
             '''def test_exercise_4(my_ls_correction):
    import numpy as np
    import nmpc_teach as nt
    from nmpc_teach.correction import PastInformationCorrection
    from nmpc_teach.examples.systems import form2_example, small_strict_feedback
    rng = np.random.default_rng(2026)
    A4 = rng.normal(size=(4, 4))
    A4 *= 0.9 / np.max(np.abs(np.linalg.eigvals(A4)))
    systems = [small_strict_feedback(), form2_example(1, a=0.3),
               nt.LinearModel(A4, rng.normal(size=4), [1.0, 0.0, 0.0, 0.0])]
    for model in systems:
        m = model.m
        df, dg = rng.uniform(-0.2, 0.2, m), rng.uniform(-0.2, 0.2, m)
        plant = model.corrected(df, dg)
        xs, us = [rng.uniform(-0.5, 0.5, m)], rng.uniform(-1.0, 1.0, 7)
        for u in us:
            xs.append(plant.step(xs[-1], u))
        for Hh in (1, 3, 6):
            ref = PastInformationCorrection(model, Hh=Hh, gain_floor=None, gain_ceiling=None)
            for j, x in enumerate(xs):
                ref.observe(x, us[j - 1] if j else 0.0)
            want = np.concatenate(ref.estimate()[:2])
            try:
                got = my_ls_correction(model, list(xs), us.copy(), Hh)
            except NotImplementedError:
                raise AssertionError("my_ls_correction raises NotImplementedError: write it first") from None
            got = np.concatenate([np.reshape(got[0], -1), np.reshape(got[1], -1)])
            assert got.shape == want.shape, f"{model.name}: (df, dg) must have {m} entries each"
            assert np.allclose(got, want, rtol=1e-8, atol=1e-10), f"{model.name}, Hh = {Hh}: off"
            if Hh > 1:   # constant corrections and varied channels: the truth, recovered
                assert np.allclose(got, np.concatenate([df, dg]), atol=1e-8), f"{model.name}: not recovered"''',
             "a function, compared with PastInformationCorrection (guard off) to 1e-8 relative on three "
             "systems, corrections and states the notebook never shows (seed 2026), at Hh = 1, 3 and 6, and "
             "the known constant corrections recovered to 1e-8 for Hh >= 2"),
    # 05 ex. 1: continuous plant, Hp = 16: RMS 4.3e-4 (1000 steps), 6.7e-4 (6000 steps).
    Exercise("05-example1-flexible-joint-robot.ipynb", "72a7cdbb", "exercise_1", {"my_answer": "True"},
             ({"my_answer": "np.True_"},),
             (({"my_answer": "False"}, "says otherwise"), ({"my_answer": "1"}, "must be True or False")),
             '''def test_exercise_1(my_answer):
    from nmpc_teach.exercises import as_bool
    assert as_bool(my_answer) is True, "Hp = 16 tracks the continuous plant (RMS error below 0.01)"''', _BOOL),
    # 05 ex. 2: the worst spectral radius over the angles 0 and 1.25 rad is smallest near R = 0.5 (0.9939 on
    # the grid); R = 1 gives 0.9969 (more than 1e-3 above), R = 0.1 is unstable (> 1).
    Exercise("05-example1-flexible-joint-robot.ipynb", "0926afe4", "exercise_2", {"my_R": "0.5"},
             ({"my_R": "np.float64(1 / 2)"},),
             (({"my_R": "1.0"}, "more than 0.001 above"), ({"my_R": "0.1"}, "more than 0.001 above"),
              ({"my_R": "[0.5]"}, "must be a finite number")),
             '''def test_exercise_2(my_R):
    import numpy as np
    from nmpc_teach.exercises import as_number
    from nmpc_teach.studies.example1 import closed_loop_spectral_radius
    rho = lambda R: max(closed_loop_spectral_radius(3, 2, 1000.0, R, a) for a in (0.0, 1.25))
    best = min(rho(r) for r in np.logspace(-3, 3, 121))
    assert rho(as_number(my_R)) <= best + 1e-3, "the spectral radius is more than 0.001 above the best"''',
             "as the exercise states it: within 0.001 of the smallest spectral radius on the grid of 121 "
             "R values from 1e-3 to 1e3 (R = 0.45, one grid step away, is 0.0012 above it: the bound "
             "asks for the optimum, not its neighbourhood)"),
    # 05 ex. 3: the exact entry by following u(k) through (14) linearised at 0 (the y(k+3) coefficient
    # ts^3 c5 c10 reaches y(k+4) three ways); the wrong one is the y(k+3) coefficient itself.
    Exercise("05-example1-flexible-joint-robot.ipynb", "2bb1deb4", "exercise_3",
             {"my_coefficient": 'lambda c, ts: ts**4 * c["c4"] * c["c10"] '
                                '+ ts**3 * c["c5"] * c["c10"] * (3 + ts * (c["c3"] + c["c9"]))'},
             ({"my_coefficient": 'lambda c, ts: ts**4 * c["c4"] * c["c10"]'},),
             (({"my_coefficient": 'lambda c, ts: ts**3 * c["c5"] * c["c10"]'}, "more than 10 % away"),
              ({"my_coefficient": "3.0"}, "could not be checked")),
             '''def test_exercise_3(my_coefficient):
    import numpy as np
    import nmpc_teach as nt
    from nmpc_teach.examples import flexible_joint_robot, robot_constants
    c, ts = robot_constants(), 0.01
    CO = nt.predict(flexible_joint_robot(ts), np.zeros(4), 0.0, 4, 4).COmega
    assert np.isclose(float(my_coefficient(c, ts)), CO[3, 0] - CO[3, 1], rtol=0.1), "more than 10 % away"''',
             "the exercise asks for the main term t_s^4 c4 c10 'plus a smaller term': within 10 % of the "
             "entry of C Omega (the main term alone is within 10 %, the y(k+3) coefficient is not)"),
    # 05 ex. 4: the closed loop with observer and correction (a function). Exact: the key's loop gives
    # nt.simulate's inputs to round-off on the hidden cases (Example 2's model with a known mismatch and
    # input bounds; notebook 03's three-state system with the observer; the double integrator whose
    # output bound makes the QP infeasible on some steps, where the input is held: tests/test_build_it_05.py
    # counts them). A loop that never asks the correction, or starts the reference window at r(k), is off.
    Exercise("05-example1-flexible-joint-robot.ipynb", "ex4-closed-loop", "exercise_4",
             {"my_closed_loop": '''def my_closed_loop(plant, mpc, reference, steps, x0, observer=None, correction=None):
    x, u_prev, us = np.asarray(x0, dtype=float), 0.0, []
    for k in range(steps):
        y = plant.output(x)
        x_hat = x if observer is None else observer.update(y, u_prev)
        u = u_prev
        if x_hat is not None:
            model = None if correction is None else correction.update(x_hat, u_prev, k)
            res = mpc.step(x_hat, u_prev, reference[k + 1 : k + 1 + mpc.Hp], model=model)
            if res.ok:
                u = res.u
        us.append(u)
        x, u_prev = plant.step(x, u), u
    return np.array(us)'''},
             ({"my_closed_loop": '''def my_closed_loop(plant, mpc, reference, steps, x0, observer=None, correction=None):
    # the same loop with the controller's own hold (StepResult.u is u(k-1) when not solved)
    x, u, us = np.array(x0, dtype=float), 0.0, np.zeros(steps)
    for k in range(steps):
        x_hat = observer.update(plant.output(x), u) if observer else x
        if x_hat is not None:
            kw = {}
            if correction:
                kw["model"] = correction.update(x_hat, u, k)
            u = mpc.step(x_hat, u, reference[k + 1 : k + 1 + mpc.Hp], **kw).u
        us[k] = u
        x = plant.step(x, u)
    return us'''},),
             (({"my_closed_loop": '''def my_closed_loop(plant, mpc, reference, steps, x0, observer=None, correction=None):
    # wrong: the correction is never asked
    x, u_prev, us = np.asarray(x0, dtype=float), 0.0, []
    for k in range(steps):
        x_hat = x if observer is None else observer.update(plant.output(x), u_prev)
        u = u_prev
        if x_hat is not None:
            res = mpc.step(x_hat, u_prev, reference[k + 1 : k + 1 + mpc.Hp])
            u = res.u if res.ok else u_prev
        us.append(u)
        x, u_prev = plant.step(x, u), u
    return np.array(us)'''}, "off by"),
              ({"my_closed_loop": '''def my_closed_loop(plant, mpc, reference, steps, x0, observer=None, correction=None):
    # wrong: the reference window starts at r(k), not r(k+1)
    x, u_prev, us = np.asarray(x0, dtype=float), 0.0, []
    for k in range(steps):
        x_hat = x if observer is None else observer.update(plant.output(x), u_prev)
        u = u_prev
        if x_hat is not None:
            model = None if correction is None else correction.update(x_hat, u_prev, k)
            res = mpc.step(x_hat, u_prev, reference[k : k + mpc.Hp], model=model)
            u = res.u if res.ok else u_prev
        us.append(u)
        x, u_prev = plant.step(x, u), u
    return np.array(us)'''}, "off by"),
              ({"my_closed_loop": "def my_closed_loop(plant, mpc, reference, steps, x0, observer=None, "
                                   "correction=None):\n    return np.zeros(steps + 1)\n"}, "has shape")),
             '''def test_exercise_4(my_closed_loop):
    import numpy as np
    import nmpc_teach as nt
    from nmpc_teach.correction import PastInformationCorrection
    from nmpc_teach.examples import ge_li_lee_model, ge_li_lee_settings
    from nmpc_teach.examples.systems import double_integrator, small_strict_feedback
    rng = np.random.default_rng(2026)
    m2, m3, di = ge_li_lee_model(), small_strict_feedback(), double_integrator(0.1)
    cases = [  # plant, model, settings, observer?, correction Hh (or None), steps, reference
        (m2.corrected(rng.uniform(-0.1, 0.1, 2), [0.0, rng.uniform(-0.3, 0.3)]), m2,
         ge_li_lee_settings("input"), False, 1, 40, 0.5 * np.sin(np.arange(60) / 6.0)),
        (m3.corrected(rng.uniform(-0.05, 0.05, 3), [0.0, 0.0, rng.uniform(-0.2, 0.2)]), m3,
         nt.MPCSettings(Hp=4, Hu=2, Q=1.0, R=0.1, u_min=-1.0, u_max=1.0), True, 2, 40,
         0.3 * np.cos(np.arange(60) / 5.0)),
        (di, di, nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.01, du_min=-0.1, du_max=0.1, y_max=1.0),
         False, None, 30, np.ones(40)),
    ]
    for plant, model, s, observe, Hh, steps, r in cases:
        x0 = rng.uniform(-0.2, 0.2, model.m)
        def blocks():
            return {"observer": nt.NewtonObserver(model) if observe else None,
                    "correction": None if Hh is None else PastInformationCorrection(model, Hh=Hh, start=5)}
        want = nt.simulate(plant, nt.NMPC(model, s), r, steps, x0, **blocks()).u
        try:
            got = my_closed_loop(plant, nt.NMPC(model, s), r, steps, x0, **blocks())
        except NotImplementedError:
            raise AssertionError("my_closed_loop raises NotImplementedError: write it first") from None
        got = np.asarray(got, dtype=float).reshape(-1)
        assert got.shape == want.shape, f"{model.name}: {steps} inputs expected, got {got.shape}"
        assert np.allclose(got, want, rtol=1e-8, atol=1e-10), f"{model.name}: not the inputs of nt.simulate"''',
             "a function, compared with nt.simulate's inputs to 1e-8 relative on three systems, settings and "
             "initial states the notebook never shows (seed 2026): with and without the observer, with and "
             "without Section IV's correction, and with infeasible steps where the input is held"),
    # 06 ex. 1: with blend 0 the RMS ratio with/without follows rho = 2 sin(w/2) and crosses 1 near w = 0.97
    # on the dashboard's window (200 steps from k = 100 fast, 400 from k = 200): 0.94 at 0.88, 1.09 at 1.08.
    Exercise("06-example2-model-correction.ipynb", "7ad37c16", "exercise_1", {"my_frequency": "1.0"},
             ({"my_frequency": "0.95"},),
             (({"my_frequency": "0.5"}, "still helps 15 % above"), ({"my_frequency": "2.0"}, "already hurts"),
              ({"my_frequency": "'one'"}, "must be a finite number")),
             '''def test_exercise_1(my_frequency):
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_number
    from nmpc_teach.examples import ge_li_lee_plant
    from nmpc_teach.studies import example2 as study
    from nmpc_teach.variants import drawn
    p = {"Hh": 1, **drawn("06-example2-model-correction", "exercise_1", VARIANT_SEED)}
    steps, start = (200, 100) if nt.fast_mode() else (400, 200)      # the dashboard's window
    def ratio(w):
        c = study.compare_correction(ge_li_lee_plant(blend=0.0, frequency=w), "unconstrained", steps, start,
                                     Hh=p["Hh"])
        return c.with_.metrics["rms_after"] / c.without.metrics["rms_after"]
    w = as_number(my_frequency)
    assert ratio(0.85 * w) < 1 < ratio(1.15 * w), f"the crossing (Hh = {p['Hh']}) is not within 15 % of this frequency"''',
             "within 15 % of the crossing, as the exercise asks: the correction helps at 0.85 w and hurts "
             "at 1.15 w on the dashboard's window"),
    # 06 ex. 2: additive mismatch only: largest violation 0.100 -> 0.023 (300 steps), 0.100 -> 0.005 (1500).
    Exercise("06-example2-model-correction.ipynb", "2037b333", "exercise_2", {"my_plant": "dict(blend=0.0)"},
             ({"my_plant": '{"blend": 0}'},),
             (({"my_plant": "dict()"}, "not below the one without"),
              ({"my_plant": "dict(colour=1)"}, "could not be checked")),
             '''def test_exercise_2(my_plant):
    import nmpc_teach as nt
    from nmpc_teach.examples import ge_li_lee_plant
    from nmpc_teach.studies import example2 as study
    steps, start = (300, 100) if nt.fast_mode() else (1500, 500)     # the notebook's STEPS, START
    c = study.compare_correction(ge_li_lee_plant(**my_plant), "output", steps, start)
    assert c.with_.metrics["y_violation_after"] < c.without.metrics["y_violation_after"], \
        "the largest violation with the correction is not below the one without"''',
             "the claim itself: the largest violation with the correction below the one without"),
    # 07 ex. 1: worst difference 2.5e-5 at ftol 1e-8 and 2e-8, 2.7e-3 at 5e-8 and 1e-7, 4.1e-3 at 1e-6.
    Exercise("07-linear-mpc-comparison.ipynb", "1d13197d", "exercise_1", {"my_ftol": "1e-8"},
             ({"my_ftol": "10 ** -8"},),
             (({"my_ftol": "1e-7"}, "do not agree to 1e-4"), ({"my_ftol": "1e-9"}, "still agree at 10 ×"),
              ({"my_ftol": "'1e-8'"}, "must be a finite number")),
             '''def test_exercise_1(my_ftol):
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_number
    from nmpc_teach.studies import linear_comparison as lc
    plant = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0], name="double integrator")
    free = nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.01)                 # the notebook's (cell 2db663e6)
    f = as_number(my_ftol)
    assert lc.move_agreement(plant, free, ftol=f, n=4).worst < 1e-4 <= \
        lc.move_agreement(plant, free, ftol=10 * f, n=4).worst, "not the largest ftol within a factor of 10"''',
             "'to within a factor of 10', as the exercise asks: agreement to 1e-4 at the answer, none at 10 "
             "times it"),
    # 07 ex. 2: Hp = 3 with |du| <= 0.1 cannot brake before y = 1: both fail from step 15 on.
    Exercise("07-linear-mpc-comparison.ipynb", "348135fd", "exercise_2",
             {"my_settings": "nt.MPCSettings(Hp=3, Hu=2, Q=1.0, R=0.01, du_min=-0.1, du_max=0.1, y_max=1.0)"},
             ({"my_settings": "nt.MPCSettings(Hp=3, Hu=2, Q=1, R=0.01, du_min=-0.1, du_max=0.1, y_max=1)"},),
             (({"my_settings": "nt.MPCSettings(Hp=6, Hu=2, Q=1.0, R=0.01)"}, "never failed"),
              ({"my_settings": "'Hp=3'"}, "could not be checked")),
             '''def test_exercise_2(my_settings):
    import numpy as np
    import nmpc_teach as nt
    from nmpc_teach.controllers import LinearMPC
    plant = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0], name="double integrator")
    res_pc = nt.simulate(plant, LinearMPC(plant, my_settings), np.ones(60), 30, [0.0, 0.0])
    res_ours = nt.simulate(plant, nt.NMPC(plant, my_settings), np.ones(60), 30, [0.0, 0.0])
    failed = np.array([str(s).startswith("failed") for s in res_pc.status])
    assert failed.any() and np.all(res_pc.du[failed] == 0), "python-control's MPC never failed, or moved there"
    assert np.array_equal(failed, [str(s) == "infeasible" for s in res_ours.status]), "not the same steps infeasible"''',
             "the exercise's three conditions, each exact: a failure, the input held there, and the same "
             "steps infeasible for our NMPC"),
    # 07 ex. 3: RMS 0.060 at y_op = 0.5 against 0.069 at the origin (60 steps); 0.188 vs 0.212 (100).
    Exercise("07-linear-mpc-comparison.ipynb", "9414af7b", "exercise_3", {"my_y_op": "0.5"},
             ({"my_y_op": "np.float64(0.5)"},),
             (({"my_y_op": "0.0"}, "not smaller than at the origin"), ({"my_y_op": "'half'"}, "must be a finite number")),
             '''def test_exercise_3(my_y_op):
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_number
    from nmpc_teach.studies import linear_comparison as lc
    mine = lc.example2_comparison(60 if nt.fast_mode() else 100, case="output", y_op=as_number(my_y_op))
    assert mine.row("linear @ op. point").rms_error < mine.row("linear @ origin").rms_error, \
        "the RMS error is not smaller than at the origin"''',
             "the exercise's comparison itself: a smaller RMS error than at the origin on the same run"),
    # 08 ex. 1: |Δu_n − Δu_exact| of the linearised iteration at Section 1's state: 6.3e-6 at
    # n = 5, 9.4e-7 at n = 6 (iteration_table).
    Exercise("08-full-nmpc-comparison.ipynb", "a8d0c023", "exercise_1", {"my_n": "6"}, ({"my_n": "6.0"},),
             (({"my_n": "5"}, "more are needed"), ({"my_n": "7"}, "within 1e-6 already"),
              ({"my_n": "'six'"}, "must be an integer")),
             '''def test_exercise_1(my_n):
    import numpy as np
    from nmpc_teach.exercises import as_integer
    from nmpc_teach.examples import ge_li_lee_model, ge_li_lee_settings
    from nmpc_teach.studies import full_comparison as fc
    iters = fc.iteration_study(ge_li_lee_model(), ge_li_lee_settings("input"), np.array([0.8, -0.5]), 0.2,
                               np.array([0.6, -0.4, 0.7]), n_max=8)    # the notebook's (cell a8d0c006)
    d = dict(zip(iters.iterations, iters.linearized))
    n = as_integer(my_n)
    assert d[n] < 1e-6 <= d.get(n - 1, np.inf), "not the smallest n within 1e-6"''',
             "the exercise's threshold 1e-6 on the notebook's own iteration table"),
    # 08 ex. 2: do-mpc equals the exact NMPC with Hu = Hp to about 1e-8 (formulation_table).
    Exercise("08-full-nmpc-comparison.ipynb", "a8d0c024", "exercise_2", {"my_answer": "True"},
             ({"my_answer": "np.True_"},),
             (({"my_answer": "False"}, "says otherwise"), ({"my_answer": "'yes'"}, "must be True or False")),
             '''def test_exercise_2(my_answer):
    from nmpc_teach.exercises import as_bool
    assert as_bool(my_answer) is True, "do-mpc gives the exact NMPC's first move when Hu = Hp"''', _BOOL),
    # 09 ex. 1: python-control's six time points charge x_0 ... x_4 and u_0 ... u_4, so Hp = Hu = 4:
    # first move (-1.657584, 6) equal to the stage-cost QP's to 1e-9; Hp = 3 gives u1 = -1.909, Hp = 5 -0.024.
    Exercise("09-several-inputs-and-outputs.ipynb", "a09e0001", "exercise_1", {"my_Hp": "4"},
             ({"my_Hp": "4.0"}, {"my_Hp": "np.int64(4)"}),
             (({"my_Hp": "5"}, "counts a state python-control does not charge"),
              ({"my_Hp": "3"}, "misses a state python-control charges"),
              ({"my_Hp": "12"}, "between 1 and 8"), ({"my_Hp": "'four'"}, "must be an integer")),
             '''def test_exercise_1(my_Hp):
    import numpy as np
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_integer
    from nmpc_teach.examples import aircraft as ac
    from nmpc_teach.studies import aircraft
    H = as_integer(my_Hp)
    s = aircraft.regulation_controller().settings.replace(Hp=H, Hu=H)
    ref = aircraft.regulation_reference()
    res = nt.NMPC(aircraft.regulation_model(), s).step(np.zeros(7), np.zeros(2), ref)
    exact = ac.stage_cost_problem().solve(np.zeros(5))[:2]
    assert np.max(np.abs(np.asarray(res.u) - exact)) < 1e-6, "not python-control's first move"''',
             "the first move of the paper's QP against the exact solution of python-control's problem to 1e-6 "
             "(both exact QP solutions, agreeing to about 1e-9); the neighbouring horizons are 0.25 and 1.6 away"),
    # 09 ex. 2: the zeros at the steady state of (3.15, 3.15) V at P+ are -0.05625 and +0.012759 1/s.
    Exercise("09-several-inputs-and-outputs.ipynb", "a09e0002", "exercise_2",
             {"my_zero": "float(qt.zero_closed_form(qt.steady_state([3.15, 3.15], qt.tank_parameters('P+')),"
                         " qt.tank_parameters('P+')).real.max())"},
             ({"my_zero": "0.01276"}, {"my_zero": "np.float64(0.0128)"}),
             (({"my_zero": "-0.0562"}, "it is positive"), ({"my_zero": "0.013"}, "too high"),
              ({"my_zero": "0.0125"}, "too low"), ({"my_zero": "'0.0128'"}, "must be a finite number")),
             '''def test_exercise_2(my_zero):
    from nmpc_teach.exercises import as_number
    from nmpc_teach.examples import quadruple_tank as qt
    from nmpc_teach.variants import drawn
    v = {"v1": 3.15, "v2": 3.15, **drawn("09-several-inputs-and-outputs", "exercise_2", VARIANT_SEED)}
    p = qt.tank_parameters("P+")
    h = qt.steady_state([v["v1"], v["v2"]], p)
    want = float(qt.transmission_zeros(*qt.linearization(h, p)).real.max())
    assert abs(as_number(my_zero) - want) <= 1e-4, "not the positive zero to 1e-4"''',
             "1e-4 1/s on a zero of 0.0128: three significant digits pass; Johansson's printed 0.013 (from time "
             "constants rounded to seconds) is 2.4e-4 away and does not"),
    # 09 ex. 3: a1 sqrt(2 g 14) = g1 k1 v1 + (1 - g2) k2 v2, a2 sqrt(2 g 14) = (1 - g1) k1 v1 + g2 k2 v2 at P-:
    # v = (3.2848, 3.0673) V.
    Exercise("09-several-inputs-and-outputs.ipynb", "a09e0003", "exercise_3",
             {"my_v": "np.linalg.solve([[0.7 * 3.33, 0.4 * 3.35], [0.3 * 3.33, 0.6 * 3.35]],"
                      " [0.071 * (2 * 981 * 14) ** 0.5, 0.057 * (2 * 981 * 14) ** 0.5])"},
             ({"my_v": "[3.28483, 3.06733]"}, {"my_v": "(3.28483, 3.06733)"}),
             (({"my_v": "[3.0, 3.0]"}, "do not hold both levels at 14 cm"), ({"my_v": "[-1, 3]"}, "negative"),
              ({"my_v": "[3.28]"}, "must have 2 entries")),
             '''def test_exercise_3(my_v):
    import numpy as np
    from nmpc_teach.exercises import as_array
    from nmpc_teach.examples import quadruple_tank as qt
    from nmpc_teach.variants import drawn
    t = {"h1": 14.0, "h2": 14.0, **drawn("09-several-inputs-and-outputs", "exercise_3", VARIANT_SEED)}
    h = qt.steady_state(as_array(my_v, (2,)), qt.tank_parameters("P-"))
    assert np.all(np.abs(h[:2] - [t["h1"], t["h2"]]) < 1e-3), \
        f"the steady state of these voltages is not h1 = {t['h1']:g}, h2 = {t['h2']:g} cm"''',
             "1e-3 cm on the steady levels: five significant digits of the voltages pass, three (3.28, 3.07) "
             "miss by 0.018 cm"),
    # 09 ex. 4: the one-step weight (a number, a per-channel vector or a channels x channels matrix) on
    # every step of a time-major stack is I_H kron W (the package's stacked_weight); channel-major
    # stacking (W kron I_H) puts channel 1's weight on the first H entries instead.
    Exercise("09-several-inputs-and-outputs.ipynb", "a09e0004", "exercise_4",
             {"my_stack_weights": """def my_stack_weights(W, channels, H):
    W = np.asarray(W, dtype=float)
    if W.ndim == 0:
        W = W * np.eye(channels)
    elif W.ndim == 1:
        W = np.diag(W)
    return np.kron(np.eye(H), W)
"""},
             ({"my_stack_weights": """def my_stack_weights(W, channels, H):
    W = np.asarray(W, dtype=float)
    block = np.diag(W) if W.ndim == 1 else W * np.eye(channels) if W.ndim == 0 else W
    n = channels * H
    out = np.zeros((n, n))
    for j in range(0, n, channels):
        out[j:j + channels, j:j + channels] = block
    return out
"""},),
             (({"my_stack_weights": """def my_stack_weights(W, channels, H):
    W = np.asarray(W, dtype=float)
    block = np.diag(W) if W.ndim == 1 else W * np.eye(channels) if W.ndim == 0 else W
    return np.kron(block, np.eye(H))
"""}, "entries are off"),
              ({"my_stack_weights": """def my_stack_weights(W, channels, H):
    W = np.asarray(W, dtype=float)
    return np.diag(W) if W.ndim == 1 else W * np.eye(channels) if W.ndim == 0 else W
"""}, "has shape")),
             '''def test_exercise_4(my_stack_weights):
    import numpy as np
    from nmpc_teach.settings import stacked_weight
    rng = np.random.default_rng(2026)
    for _ in range(5):
        c, H = int(rng.integers(2, 5)), int(rng.integers(2, 6))
        M = rng.normal(size=(c, c))
        for W in (float(rng.uniform(0.1, 3.0)), rng.uniform(0.1, 3.0, c), M @ M.T + 0.1 * np.eye(c)):
            try:
                got = np.asarray(my_stack_weights(W, c, H), dtype=float)
            except NotImplementedError:
                raise AssertionError("my_stack_weights raises NotImplementedError: write it first") from None
            want = stacked_weight(W, c, H, "W")
            assert got.shape == want.shape, f"shape {got.shape} for {c} channels over {H} steps, not {want.shape}"
            assert np.allclose(got, want, rtol=1e-12, atol=1e-14), f"not the stacked weight ({c} channels, H = {H})"''',
             "a matrix of sums and products of the weights: equal to round-off (relative 1e-12), on 15 weights "
             "of 2-4 channels over 2-5 steps drawn from seed 2026 (the notebook uses 2 channels)"),
    # 10 ex. 1: rho_0.5(w) = 1 at cos w = 1 - 0.5/2: w* = arccos(0.75) = 0.7227 rad/step. Measured one-step
    # prediction-error ratios at w* -/+ 0.2 on the additive plant: 0.833, 1.111 (160 steps from k = 80),
    # 0.832, 1.105 (300 from k = 150); theory 0.834, 1.107. pi/3 (the alpha = 1 edge) gives rho 1.155.
    Exercise("10-textbook-alternatives.ipynb", "a10e0001", "exercise_1",
             {"my_omega_star": "np.arccos(1 - 0.5 / 2)"},
             ({"my_omega_star": "0.7227"}, {"my_omega_star": "np.float64(0.723)"}),
             (({"my_omega_star": "np.pi / 3"}, "already hurts there, the edge is lower"),
              ({"my_omega_star": "0.5"}, "still helps there, the edge is higher"),
              ({"my_omega_star": "41.41"}, "between 0 and π"),
              ({"my_omega_star": "'0.72'"}, "must be a finite number")),
             '''def test_exercise_1(my_omega_star):
    import numpy as np
    import nmpc_teach as nt
    from nmpc_teach.exercises import as_number
    from nmpc_teach.disturbance import filtered_error_ratio
    from nmpc_teach.examples.ge_li_lee import ge_li_lee_plant
    from nmpc_teach.studies import offset_free as of
    from nmpc_teach.variants import drawn
    a = {"alpha": 0.5, **drawn("10-textbook-alternatives", "exercise_1", VARIANT_SEED)}["alpha"]
    steps, start = (160, 80) if nt.fast_mode() else (240, 120)     # the notebook's STEPS_2, START_2
    w = as_number(my_omega_star)
    rho = lambda v: filtered_error_ratio(v, a)
    assert 1e-3 < w <= np.pi - 1e-3 and rho(w - 1e-3) < 1 < rho(w + 1e-3), f"rho_{a:g} does not pass 1 within 1e-3"
    ratio = lambda d: of.prediction_error_ratio(of.correction_run(
        f"offset-free, gain {a:g}", ge_li_lee_plant(blend=0.0, frequency=w + d), "unconstrained", steps, start))
    assert ratio(-0.2) < 1 < ratio(0.2), "the measured ratios at w -/+ 0.2 do not bracket 1"''',
             "the exercise's 1e-3 rad/step: rho_0.5 (the theory function, not helping_band) must pass 1 within "
             "1e-3 of the answer (three decimals of arccos(0.75) are enough; pi/3, the alpha = 1 edge, is 0.32 "
             "away); then the notebook's measurement: the one-step prediction-error ratio on the additive plant "
             "below 1 at w - 0.2 and above 1 at w + 0.2 (measured 0.83 and 1.11, theory 0.834 and 1.107)"),
    # 10 ex. 2: q = Q_d/R_e = 0.001^2/0.01^2 = 0.01, p = (q + sqrt(q^2 + 4q))/2 = 0.1051, L = p/(p+1) = 0.0951
    # (steady_state_gain, from the Riccati equation: 0.09512). Slips: q (0.01), p (0.105), the gain of the
    # standard deviations' ratio q = 0.1 (0.270).
    Exercise("10-textbook-alternatives.ipynb", "a10e0002", "exercise_2",
             {"my_alpha": "(lambda q: (lambda p: p / (p + 1))((q + (q ** 2 + 4 * q) ** 0.5) / 2))"
                          "(0.001 ** 2 / 0.01 ** 2)"},
             ({"my_alpha": "0.095"}, {"my_alpha": "np.float64(0.0951)"}),
             (({"my_alpha": "0.105"}, "that is p"), ({"my_alpha": "0.01"}, "that is q"),
              ({"my_alpha": "0.27"}, "square the standard deviations"), ({"my_alpha": "0.5"}, "above the Kalman gain"),
              ({"my_alpha": "'0.095'"}, "must be a finite number")),
             '''def test_exercise_2(my_alpha):
    from nmpc_teach.exercises import as_number
    from nmpc_teach.disturbance import steady_state_gain
    from nmpc_teach.variants import drawn
    n = {"sigma_eta": 0.001, "sigma_e": 0.01, **drawn("10-textbook-alternatives", "exercise_2", VARIANT_SEED)}
    L = float(steady_state_gain(1.0, n["sigma_eta"] ** 2, n["sigma_e"] ** 2)[0, 0])
    assert abs(as_number(my_alpha) - L) < 1e-3, "not the steady-state Kalman gain to within 1e-3"''',
             "the exercise's 1e-3 against the Riccati equation's gain (0.0951): three decimals of the closed form "
             "pass; p itself (0.105, 0.010 away) and the gain of the standard deviations' ratio (0.270) do not"),
    # 10 ex. 3: RMS error of x4 at sigma = 1e-3 (after 10 steps): Newton N=4 85.6, Newton N=8 2.31,
    # EKF (ours) 0.137 (50 steps); 101, 3.11, 0.105 (80 steps): the EKF by a factor of 17 or more.
    Exercise("10-textbook-alternatives.ipynb", "a10e0003", "exercise_3", {"my_estimator": '"EKF (ours)"'},
             ({"my_estimator": '"ekf(ours)"'}, {"my_estimator": '"EKF"'}),
             (({"my_estimator": '"Newton N=8"'}, "does not have the smallest x4 error"),
              ({"my_estimator": '"MHE (do-mpc)"'}, "must be one of"), ({"my_estimator": "3"}, "must be one of")),
             '''def test_exercise_3(my_estimator):
    import nmpc_teach as nt
    from nmpc_teach.studies import alternatives as alt
    steps = 50 if nt.fast_mode() else 80             # the notebook's STEPS_1
    plain = lambda name: "".join(name.lower().split())
    names = {plain(n): n for n in alt.ESTIMATORS[:3]} | {"ekf": "EKF (ours)"}
    assert isinstance(my_estimator, str) and plain(my_estimator) in names, "not one of the three estimators"
    t3 = alt.estimator_table([alt.estimator_run(n, steps, 0.01, 1e-3) for n in alt.ESTIMATORS[:3]])
    assert names[plain(my_estimator)] == t3["RMS error x4"].idxmin(), "not the smallest RMS error of x4"''',
             "a name: exactly the estimator with the smallest RMS error of x4 in the three runs re-measured at "
             "sigma = 1e-3 on the notebook's run length (spaces and case ignored, EKF for EKF (ours))"),
    # 10 ex. 4: z = x(k) - F(x(k-1), u(k-1)), d <- d + alpha pinv(E) (z - E d) (DisturbanceEstimator,
    # kind="state"). The wrongs: no filter (d = pinv(E) z, right only for alpha = 1) and E ignored
    # (right only for E = I: with E = e2 the estimate has the state's shape).
    Exercise("10-textbook-alternatives.ipynb", "a10e0004", "exercise_4",
             {"my_offset_free_update": """def my_offset_free_update(model, d_hat, x, x_prev, u_prev, alpha, E):
    z = np.asarray(x, dtype=float) - model.step(x_prev, u_prev)
    return d_hat + alpha * np.linalg.pinv(E) @ (z - E @ d_hat)
"""},
             ({"my_offset_free_update": """def my_offset_free_update(model, d_hat, x, x_prev, u_prev, alpha, E):
    z = x - model.step(x_prev, u_prev)
    fit = np.linalg.lstsq(E, z, rcond=None)[0]        # E+ z: the least-squares disturbance
    return (1 - alpha) * d_hat + alpha * fit
"""},),
             (({"my_offset_free_update": """def my_offset_free_update(model, d_hat, x, x_prev, u_prev, alpha, E):
    z = x - model.step(x_prev, u_prev)
    return np.linalg.pinv(E) @ z
"""}, "is off by"),
              ({"my_offset_free_update": """def my_offset_free_update(model, d_hat, x, x_prev, u_prev, alpha, E):
    return d_hat + alpha * (x - model.step(x_prev, u_prev) - d_hat)
"""}, "has shape")),
             '''def test_exercise_4(my_offset_free_update):
    import numpy as np
    import nmpc_teach as nt
    rng = np.random.default_rng(2026)
    for trial in range(4):
        m = int(rng.integers(2, 5))
        A = rng.normal(size=(m, m))
        A *= 0.9 / np.max(np.abs(np.linalg.eigvals(A)))
        a = rng.uniform(0.1, 0.4, m)
        f = lambda x, a=a: a * np.sin(x)
        g = lambda x, m=m: np.r_[np.full(m - 1, 0.5), 1.0 + 0.2 * np.cos(x[0])]
        model = (nt.LinearModel(A, rng.normal(size=m), rng.normal(size=m)) if trial % 2 else
                 nt.StrictFeedbackModel(f=f, g=g, C=np.eye(m)[0], linear=0.5 * np.tril(A)))
        E = (np.eye(m), np.eye(m)[:, [m - 1]], rng.normal(size=(m, 2)), rng.normal(size=(m, 1)))[trial]
        alpha = float(rng.uniform(0.1, 1.5))
        pkg = nt.DisturbanceEstimator(model, gain=alpha, direction=E)
        xs, us = rng.normal(size=(8, m)), rng.normal(size=8)
        d = pkg.d_hat.copy()
        for k in range(8):
            pkg.update(xs[k], us[k - 1] if k else 0.0, k)
            if k:
                try:
                    d = np.asarray(my_offset_free_update(model, d, xs[k], xs[k - 1], us[k - 1], alpha, E), float)
                except NotImplementedError:
                    raise AssertionError("my_offset_free_update raises NotImplementedError: write it first") from None
                assert d.shape == pkg.d_hat.shape, f"d_hat has shape {d.shape}, not {pkg.d_hat.shape} (E is {E.shape})"
                assert np.allclose(d, pkg.d_hat, rtol=1e-9, atol=1e-12), f"d_hat({k}) is off (m = {m}, E {E.shape})"''',
             "sums and products of the residual: equal to round-off (relative 1e-9), on four models (2-4 states, "
             "linear and strict-feedback), directions (all rows, one row, random m x 2 and m x 1), gains and "
             "random states drawn from seed 2026; the notebook uses model (15) with E = I and E = e2, gain 0.3"),
    # 11 ex. 1: the tangent split of the Euler step x + ts a(x): G(x) = I + ts da/dx, f(x) = x + ts a(x) - G(x) x.
    # The wrongs: G without the identity (the step is still right, G is not) and f without x - G(x) x.
    Exercise("11-model-your-own-system.ipynb", "a11e0001", "exercise_1",
             {"my_tangent_split": """def my_tangent_split(drift, jacobian, ts):
    def G(x):
        return np.eye(len(x)) + ts * np.asarray(jacobian(x), dtype=float)

    def f(x):
        return np.asarray(x, dtype=float) + ts * np.asarray(drift(x), dtype=float) - G(x) @ x

    return f, G
"""},
             ({"my_tangent_split": """def my_tangent_split(drift, jacobian, ts):
    G = lambda x: np.identity(np.size(x)) + ts * np.asarray(jacobian(x))
    f = lambda x: np.asarray(x) + ts * np.asarray(drift(x)) - G(x).dot(x)
    return f, G
"""},),
             (({"my_tangent_split": """def my_tangent_split(drift, jacobian, ts):
    G = lambda x: ts * np.asarray(jacobian(x))
    f = lambda x: np.asarray(x) + ts * np.asarray(drift(x)) - G(x) @ x
    return f, G
"""}, "G(x)["),
              ({"my_tangent_split": """def my_tangent_split(drift, jacobian, ts):
    G = lambda x: np.eye(len(x)) + ts * np.asarray(jacobian(x))
    f = lambda x: ts * np.asarray(drift(x))
    return f, G
"""}, "the step[")),
             '''def test_exercise_1(my_tangent_split):
    import numpy as np
    systems = [
        (lambda x: np.array([x[1], -np.sin(x[0]) - 0.2 * x[1]]),
         lambda x: np.array([[0.0, 1.0], [-np.cos(x[0]), -0.2]]), 2),
        (lambda x: np.array([x[0] * (1 - x[1]), x[1] * (x[0] - 1)]),
         lambda x: np.array([[1 - x[1], -x[0]], [x[1], x[0] - 1]]), 2),
        (lambda x: np.array([-x[0] + x[1] * x[2], -x[1] + x[0] ** 2, np.sin(x[2]) * x[0]]),
         lambda x: np.array([[-1.0, x[2], x[1]], [2 * x[0], -1.0, 0.0],
                             [np.sin(x[2]), 0.0, np.cos(x[2]) * x[0]]]), 3),
    ]
    rng = np.random.default_rng(2026)
    for drift, jacobian, m in systems:
        ts = float(rng.uniform(0.01, 0.3))
        try:
            f, G = my_tangent_split(drift, jacobian, ts)
        except NotImplementedError:
            raise AssertionError("my_tangent_split raises NotImplementedError: write it first") from None
        for _ in range(4):
            x = rng.normal(size=m)
            Gx = np.asarray(G(x), dtype=float)
            assert Gx.shape == (m, m), f"G(x) has shape {Gx.shape}, not ({m}, {m})"
            assert np.allclose(Gx, np.eye(m) + ts * jacobian(x), rtol=1e-10, atol=1e-12), "G(x) is not I + ts da/dx"
            step = np.asarray(f(x), dtype=float) + Gx @ x
            assert np.allclose(step, x + ts * drift(x), rtol=1e-10, atol=1e-12), "f(x) + G(x) x is not the Euler step"''',
             "sums and products of the drift and its Jacobian: equal to round-off (relative 1e-10), on three ODEs "
             "(a damped pendulum, Lotka-Volterra, a 3-state polynomial-trigonometric system), sampling periods and "
             "states drawn from seed 2026; the notebook checks it on the CSTR"),
    # 11 ex. 2: the CSTR's linearisation at the middle steady state (q = 100, Tc = 300) has the eigenvalues
    # -0.4542 and 2.8344 1/min: a deviation grows e-fold in 1/2.8344 = 0.3528 min; 1/0.4542 = 2.20 min is the
    # stable mode's time constant.
    Exercise("11-model-your-own-system.ipynb", "a11e0002", "exercise_2",
             {"my_minutes": "1 / np.linalg.eigvals(A_c).real.max()"},
             ({"my_minutes": "0.3528"}, {"my_minutes": "np.float64(0.353)"}),
             (({"my_minutes": "2.2017"}, "stable mode"), ({"my_minutes": "-0.3528"}, "a time is positive"),
              ({"my_minutes": "0.5"}, "not within 1 %"), ({"my_minutes": "'0.35'"}, "must be a finite number")),
             '''def test_exercise_2(my_minutes):
    import numpy as np
    from scipy.optimize import fsolve
    from nmpc_teach.check import as_number
    V, rho, Cp, dH, E_R, k0, UA, Tf, CAf = 100.0, 1000.0, 0.239, 5e4, 8750.0, 7.2e10, 5e4, 350.0, 1.0
    beta, gamma, q, Tc = dH / (rho * Cp), UA / (V * rho * Cp), 100.0, 300.0
    k = lambda T: k0 * np.exp(-E_R / T)
    rhs = lambda x: [q / V * (CAf - x[0]) - k(x[1]) * x[0],
                     q / V * (Tf - x[1]) + beta * k(x[1]) * x[0] + gamma * (Tc - x[1])]
    CA, T = fsolve(rhs, [0.5, 350.0], xtol=1e-13)
    dk = k(T) * E_R / T ** 2
    A = np.array([[-q / V - k(T), -dk * CA], [beta * k(T), -q / V + beta * dk * CA - gamma]])
    rate = np.linalg.eigvals(A).real.max()
    assert abs(as_number(my_minutes) * rate - 1) < 0.01, "not within 1 % of 1/lambda of the unstable mode"''',
             "the exercise's 1 %: four significant digits (0.3528) and three (0.353) pass; the stable mode's "
             "2.20 min and 0.5 min do not"),
    # 11 ex. 3: with everything in f the paper's hard QP at x = (0.45, 354), u(k-1) = (100, 300), T <= 359 K is
    # infeasible; soft_output=True solves it with a slack of 5.28 K on its (wrong) prediction, FullNMPC solves
    # the exact problem without one; iterations=10 on the hard bound gives no plan today (it starts from a
    # solved QP) or, where the iteration starts from the soft plan, the exact plan (no slack either way).
    Exercise("11-model-your-own-system.ipynb", "a11e0003", "exercise_3", {"my_remedy": '"soft_output"'},
             ({"my_remedy": '"Soft_Output"'}, {"my_remedy": '" soft_output= "'}),
             (({"my_remedy": '"iterations"'}, "iterations gives no solved plan with a slack"),
              ({"my_remedy": '"FullNMPC"'}, "FullNMPC gives no solved plan with a slack"),
              ({"my_remedy": '"newton"'}, "must be one of"), ({"my_remedy": "3"}, "must be one of")),
             '''def test_exercise_3(my_remedy):
    import numpy as np
    import nmpc_teach as nt
    plain = lambda name: str(name).strip().lower().rstrip("=").strip()
    assert isinstance(my_remedy, str) and plain(my_remedy) in ("iterations", "soft_output", "fullnmpc"), \\
        "not one of the three remedies"
    V, beta, gamma, k0, E_R, Tf, CAf, ts = 100.0, 5e4 / 239.0, 5e4 / 23900.0, 7.2e10, 8750.0, 350.0, 1.0, 0.05
    k = lambda T: k0 * np.exp(-E_R / T)
    f = lambda x: x + ts * np.array([-k(x[1]) * x[0], beta * k(x[1]) * x[0] - gamma * x[1]])
    b = lambda x: ts * np.array([[(CAf - x[0]) / V, 0 * x[0]], [(Tf - x[1]) / V, gamma + 0 * x[1]]])
    model = nt.Model(f, np.zeros((2, 2)), b, np.eye(2), x_check=np.array([0.5, 350.0]))
    s = nt.MPCSettings.for_model(model, Hp=10, Hu=3, Q=[400.0, 0.25], R=[1 / 400, 0.25], u_min=[60.0, 285.0],
                                 u_max=[140.0, 315.0], du_min=[-10.0, -5.0], du_max=[10.0, 5.0],
                                 y_max=[np.inf, 359.0])
    options = {"iterations": nt.NMPC(model, s, iterations=10),
               "soft_output": nt.NMPC(model, s.replace(soft_output=True)), "fullnmpc": nt.FullNMPC(model, s)}
    x, u, r = np.array([0.45, 354.0]), np.array([100.0, 300.0]), np.tile([0.4999, 350.0], 10)
    steps = {name: c.step(x, u, r) for name, c in options.items()}
    slacked = {name for name, res in steps.items() if res.ok and res.slack > 1e-6}
    assert slacked == {"soft_output"}, "the re-measured slacks are not the notebook's"
    assert plain(my_remedy) in slacked, f"{my_remedy} gives no solved plan with a slack"''',
             "a name: exactly the one remedy whose solved first step has a slack, re-measured on the notebook's "
             "all-in-f CSTR, state and settings (case, spaces and a trailing '=' ignored)"),
]


# -- variants: what a student's variant draws (the rules: nmpc_teach.variants.RULES), and for every other
# exercise why it is the same for everyone (a concept, a label, the student's own choice) or what could vary.
_VARIANTS = {
    ("00-start-here.ipynb", "exercise_1"): "the additive mismatch's frequency (0.05 to 2.5 rad/step): the "
                                           "verdict is True up to 0.8, False from 1.2",
    ("06-example2-model-correction.ipynb", "exercise_1"): "the past horizon Hh (1, 2 or 3): the crossing moves "
                                                          "from about 0.97 to 0.66 and 0.52 rad/step",
    ("01-predictor.ipynb", "exercise_1"): "the double integrator's sampling period ts (0.1 to 2 s): "
                                          "Omega's column [B; AB + B] changes with it",
    ("02-constrained-qp.ipynb", "exercise_1"): "the rate bound |du| <= b (b = 0.3, 0.5, 0.8, 1 or 2): five "
                                               "different active sets (the bound b is in the labels)",
    ("09-several-inputs-and-outputs.ipynb", "exercise_2"): "the steady state's pump voltages (six pairs from "
                                                           "2.6 to 3.6 V): the zero moves from 0.0115 to 0.0155 "
                                                           "1/s, every two more than 2e-4 apart (the check: 1e-4)",
    ("09-several-inputs-and-outputs.ipynb", "exercise_3"): "the two target levels (12 to 16 cm each): the "
                                                           "voltages move by about 0.25 V a centimetre",
    ("10-textbook-alternatives.ipynb", "exercise_1"): "the filter constant alpha (0.2 to 1.5): the band edge "
                                                      "moves from 0.45 to 1.32 rad/step; the measured ratios "
                                                      "at w* -/+ 0.2 bracket 1 at each (0.82-0.87, 1.05-1.22)",
    ("10-textbook-alternatives.ipynb", "exercise_2"): "the two standard deviations (six pairs): the gain moves "
                                                      "from 0.039 to 0.39, every two at least 0.009 apart (the "
                                                      "check: 1e-3)",
}
_FUNCTION = ("a function: its hidden test calls it on systems, states and settings drawn from a seed that "
             "the notebook never shows, so a classmate's numbers are worth nothing")
_SAME_FOR_ALL = {
    ("01-predictor.ipynb", "exercise_4"): _FUNCTION,
    ("02-constrained-qp.ipynb", "exercise_4"): _FUNCTION,
    ("03-newton-observer.ipynb", "exercise_4"): _FUNCTION,
    ("04-past-information-correction.ipynb", "exercise_4"): _FUNCTION,
    ("05-example1-flexible-joint-robot.ipynb", "exercise_4"): _FUNCTION,
    ("09-several-inputs-and-outputs.ipynb", "exercise_4"): _FUNCTION,
    ("10-textbook-alternatives.ipynb", "exercise_4"): _FUNCTION,
    ("11-model-your-own-system.ipynb", "exercise_1"): _FUNCTION,
    ("01-predictor.ipynb", "exercise_2"): "a concept (the model's structure); could vary which state is "
                                          "nonlinear (form2_example(nonlinear_in=...))",
    ("01-predictor.ipynb", "exercise_3"): "a concept: the two error orders (ratios 4 and 2)",
    ("02-constrained-qp.ipynb", "exercise_2"): "the student's choice of a state; could vary the output bound",
    ("02-constrained-qp.ipynb", "exercise_3"): "could vary the output bound (the exact-penalty threshold moves)",
    ("03-newton-observer.ipynb", "exercise_1"): "could vary the observer's system or starting error",
    ("03-newton-observer.ipynb", "exercise_3"): "could vary the iteration count or the 1 rad/s threshold",
    ("04-past-information-correction.ipynb", "exercise_1"): "the student's choice of a reference",
    ("04-past-information-correction.ipynb", "exercise_2"): "a concept: two unknowns need two transitions",
    ("04-past-information-correction.ipynb", "exercise_3"): "could vary the guard's gain_floor",
    ("05-example1-flexible-joint-robot.ipynb", "exercise_1"): "a yes/no concept",
    ("05-example1-flexible-joint-robot.ipynb", "exercise_2"): "could vary Hp, Hu or the two angles",
    ("05-example1-flexible-joint-robot.ipynb", "exercise_3"): "a formula in the robot's constants",
    ("06-example2-model-correction.ipynb", "exercise_2"): "the student's choice of a plant (any valid example)",
    ("07-linear-mpc-comparison.ipynb", "exercise_1"): "could vary the settings (Hp, R) of the comparison",
    ("07-linear-mpc-comparison.ipynb", "exercise_2"): "the student's choice of settings",
    ("07-linear-mpc-comparison.ipynb", "exercise_3"): "the student's choice of an operating point",
    ("08-full-nmpc-comparison.ipynb", "exercise_1"): "could vary the state x_k and the reference r_k",
    ("08-full-nmpc-comparison.ipynb", "exercise_2"): "a yes/no concept",
    ("09-several-inputs-and-outputs.ipynb", "exercise_1"): "a concept: python-control's horizon",
    ("10-textbook-alternatives.ipynb", "exercise_3"): "a label (the EKF wins at every noise level tried)",
    ("11-model-your-own-system.ipynb", "exercise_2"): "could vary the operating point (q, Tc) or E/R",
    ("11-model-your-own-system.ipynb", "exercise_3"): "a concept: a soft bound on a wrong prediction",
}


def _with_variant(e):
    from dataclasses import replace
    where = (e.notebook, e.name)
    return replace(e, variant=_VARIANTS.get(where, e.variant), same_for_all=_SAME_FOR_ALL.get(where, e.same_for_all))


EXERCISES = [_with_variant(e) for e in EXERCISES]
