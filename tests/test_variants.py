"""A variant per student: stable seeds, draws that differ between students, the notebook's own
values without a variant, and the kernel's lookup (the grader's environment, the session's file)."""

import json

import nbformat
import pytest

from nmpc_teach import variants

from key_for_tests import KEY


def test_the_seed_is_stable_per_student_and_assignment_and_differs_between_them():
    a = variants.seed_for("s001", "06-example2-model-correction")
    assert a == variants.seed_for(" s001 ", "06-example2-model-correction") and 0 <= a < 2 ** 32
    assert a != variants.seed_for("s002", "06-example2-model-correction")
    assert a != variants.seed_for("s001", "00-start-here")
    with pytest.raises(ValueError, match="non-empty string"):
        variants.seed_for("", "00-start-here")


def test_every_rule_names_an_exercise_of_the_key_and_draws_several_values():
    exercises = {(e.notebook[:-len(".ipynb")], e.name): e for e in KEY.exercises}
    for (assignment, name), rule in variants.RULES.items():
        assert (assignment, name) in exercises, f"a rule for {assignment} {name}, which the key does not have"
        assert exercises[assignment, name].variant, f"{assignment} {name}: the key does not say what varies"
        draws = [json.dumps(variants.drawn(assignment, name, variants.seed_for(f"s{i}", assignment)))
                 for i in range(40)]
        assert len(set(draws)) >= 3, f"{assignment} {name}: 40 students share {set(draws)}"
    for ex in KEY.exercises:
        assert ex.variant or ex.same_for_all, f"{ex.label}: the key must say why it is the same for everyone"


def test_no_seed_no_rule_or_a_bad_seed():
    assert variants.drawn("06-example2-model-correction", "exercise_1", None) == {}
    assert variants.drawn("99-none", "exercise_1", 3) == {}
    with pytest.raises(ValueError, match="non-negative integer"):
        variants.drawn("06-example2-model-correction", "exercise_1", -1)


def test_parameters_are_the_notebooks_own_without_a_variant(monkeypatch, capsys):
    monkeypatch.delenv(variants.VARIANT_ENV, raising=False)
    monkeypatch.delenv("JPY_SESSION_NAME", raising=False)
    assert variants.parameters("exercise_1", Hh=1) == {"Hh": 1}
    assert capsys.readouterr().out == ""


def test_parameters_follow_the_graders_environment(monkeypatch, capsys):
    seed = variants.seed_for("s7", "06-example2-model-correction")
    monkeypatch.setenv(variants.VARIANT_ENV, json.dumps({"assignment": "06-example2-model-correction",
                                                         "seed": seed}))
    got = variants.parameters("exercise_1", Hh=1)
    assert got == {"Hh": 1, **variants.drawn("06-example2-model-correction", "exercise_1", seed)}
    assert f"your variant of exercise 1: Hh = {got['Hh']}" in capsys.readouterr().out
    assert variants.parameters("exercise_2", y=3) == {"y": 3}          # no rule: the notebook's values
    with pytest.raises(ValueError, match="does not name"):
        variants.parameters("exercise_1", frequency=1.0)


def test_parameters_follow_the_sessions_notebook(tmp_path, monkeypatch):
    monkeypatch.delenv(variants.VARIANT_ENV, raising=False)
    nb = nbformat.v4.new_notebook()
    seed = variants.seed_for("s9", "00-start-here")
    nb.metadata["nmpc_teach"] = {"variant": {"assignment": "00-start-here", "student": "s9", "seed": seed}}
    nbformat.write(nb, tmp_path / "mine.ipynb")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("JPY_SESSION_NAME", "some/folder/mine.ipynb")   # relative to the server's root
    assert variants.current() == nb.metadata["nmpc_teach"]["variant"]
    assert variants.parameters("exercise_1", frequency=0.05)["frequency"] == \
        variants.drawn("00-start-here", "exercise_1", seed)["frequency"]


# -- the exercises whose answer is computed from the drawn parameters (a number, a matrix, a set of
# rows): each student's own answer (computed here another way than the hidden test computes it, or
# for 02's rows as measured) scores, a classmate's does not

def _tank_zero(p):
    """Johansson's closed form (the hidden test takes the linearisation's transmission zeros)."""
    from nmpc_teach.examples import quadruple_tank as qt
    tank = qt.tank_parameters("P+")
    return {"my_zero": float(qt.zero_closed_form(qt.steady_state([p["v1"], p["v2"]], tank), tank).real.max())}


def _tank_voltages(p):
    """The two lower-tank balances, linear in v (the hidden test integrates nothing: it takes the
    steady state of the voltages)."""
    import numpy as np
    from nmpc_teach.examples import quadruple_tank as qt
    tank = qt.tank_parameters("P-")
    (g1, g2), (k1, k2), (a1, a2) = tank.gamma, tank.k, tank.a[:2]
    out = [a * (2 * tank.g * h) ** 0.5 for a, h in ((a1, p["h1"]), (a2, p["h2"]))]
    return {"my_v": np.linalg.solve([[g1 * k1, (1 - g2) * k2], [(1 - g1) * k1, g2 * k2]], out)}


def _kalman_gain(p):
    """The scalar Riccati equation's closed form (the hidden test calls steady_state_gain)."""
    q = (p["sigma_eta"] / p["sigma_e"]) ** 2
    pp = (q + (q * q + 4 * q) ** 0.5) / 2
    return {"my_alpha": pp / (pp + 1)}


def _omega_column(p):
    """Ω's one column for Hp = 2, Hu = 1, [B; AB + B], with the double integrator written out
    (the hidden test takes systems.double_integrator)."""
    import numpy as np
    ts = p["ts"]
    A, B = np.array([[1.0, ts], [0.0, 1.0]]), np.array([ts * ts / 2, ts])
    return {"my_Omega": np.r_[B, A @ B + B].reshape(4, 1)}


def _band_edge(p):
    """ρ_α(ω) = 1 solved by hand: cos ω* = 1 − α/2 (the hidden test reads filtered_error_ratio and
    the closed loop)."""
    import math
    return {"my_omega_star": math.acos(1 - p["alpha"] / 2)}


#: 02 ex. 1's active rows at the optimum per rate bound, as measured with
#: plane_solution at x = 0, u(k-1) = 0, r = 1 (the hidden test recomputes them)
ACTIVE_ROWS = {0.3: ["y(k+5) ≤ 1.2", "Δu(k) ≤ 0.3"], 0.5: ["y(k+5) ≤ 1.2", "Δu(k) ≤ 0.5"],
               0.8: ["y(k+5) ≤ 1.2", "Δu(k) ≤ 0.8"], 1.0: ["u(k) ≤ 1", "y(k+5) ≤ 1.2", "Δu(k) ≤ 1"],
               2.0: ["u(k) ≤ 1", "y(k+5) ≤ 1.2"]}


def _active_rows(p):
    return {"my_active": ACTIVE_ROWS[p["du_bound"]]}


NUMBER_VARIANTS = {
    ("02-constrained-qp", "exercise_1"): (_active_rows, {"du_bound": 2.0}),
    ("01-predictor", "exercise_1"): (_omega_column, {"ts": 0.5}),
    ("09-several-inputs-and-outputs", "exercise_2"): (_tank_zero, {"v1": 3.15, "v2": 3.15}),
    ("09-several-inputs-and-outputs", "exercise_3"): (_tank_voltages, {"h1": 14.0, "h2": 14.0}),
    ("10-textbook-alternatives", "exercise_1"): (_band_edge, {"alpha": 0.5}),
    ("10-textbook-alternatives", "exercise_2"): (_kalman_gain, {"sigma_eta": 0.001, "sigma_e": 0.01}),
}


def _hidden(ex, seed):
    namespace = {}
    exec(ex.hidden_test(seed), namespace)
    return namespace[f"test_{ex.name}"]


def _scores(ex, seed, answer):
    try:
        _hidden(ex, seed)(**answer)
    except AssertionError:
        return 0
    return 1


@pytest.mark.parametrize("where", list(NUMBER_VARIANTS), ids=lambda w: f"{w[0][:2]}-{w[1]}")
def test_a_number_variant_scores_its_own_answer_and_not_a_classmates(where):
    assignment, name = where
    answer, defaults = NUMBER_VARIANTS[where]
    (ex,) = [e for e in KEY.exercises if e.notebook == f"{assignment}.ipynb" and e.name == name]
    assert where in variants.RULES and ex.variant and not ex.same_for_all
    assert _scores(ex, None, answer(defaults)) == 1, "the printed question's answer (no variant)"
    seeds = {s: variants.seed_for(s, assignment) for s in (f"s{i:03d}" for i in range(12))}
    drawn = {s: {**defaults, **variants.drawn(assignment, name, seed)} for s, seed in seeds.items()}
    assert len({json.dumps(d, sort_keys=True) for d in drawn.values()}) >= 3
    pairs = 0
    for s, seed in seeds.items():
        assert _scores(ex, seed, answer(drawn[s])) == 1, f"{s}'s own answer for {drawn[s]}"
        for t in seeds:
            if drawn[t] != drawn[s]:
                assert _scores(ex, seed, answer(drawn[t])) == 0, f"{s} ({drawn[s]}) with {t}'s answer"
                pairs += 1
    assert pairs > 0


@pytest.mark.parametrize("where", list(NUMBER_VARIANTS), ids=lambda w: f"{w[0][:2]}-{w[1]}")
def test_every_two_values_a_rule_can_draw_are_told_apart(where):
    """Not only the twelve students above: any two different draws give answers the hidden test
    tells apart (so no two students can share an answer by luck)."""
    assignment, name = where
    answer, defaults = NUMBER_VARIANTS[where]
    (ex,) = [e for e in KEY.exercises if e.notebook == f"{assignment}.ipynb" and e.name == name]
    options = {}
    for seed in range(300):
        d = {**defaults, **variants.drawn(assignment, name, seed)}
        options.setdefault(json.dumps(d, sort_keys=True), seed)
    assert len(options) >= 5
    for key_a, seed_a in options.items():
        for key_b, seed_b in options.items():
            want = int(key_a == key_b)
            assert _scores(ex, seed_a, answer(json.loads(key_b))) == want, (key_a, key_b)
