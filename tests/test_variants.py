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
