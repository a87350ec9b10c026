"""The exercise check helper (nmpc_teach.exercises, once nmpc_teach.check: the old name still
works): one line per verdict, a message for what is off, never a raise."""

import numpy as np
import pytest

from nmpc_teach import exercises as c


def _said(capsys):
    return capsys.readouterr().out


def test_a_pass_a_fail_and_their_messages(capsys):
    assert c.check("Exercise 1", lambda: True) is True
    assert _said(capsys) == "check: True — Exercise 1 is right\n"
    assert c.check("Exercise 1", lambda: (False, "too big"), "a hint") is False
    assert _said(capsys) == "check: False — Exercise 1: too big\n"
    assert c.check("Exercise 1", lambda: False, "a hint") is False
    assert _said(capsys) == "check: False — Exercise 1: a hint\n"
    assert c.check("Exercise 2", lambda: "measured 0.1") is True
    assert _said(capsys) == "check: True — Exercise 2 is right: measured 0.1\n"
    # the failure message of a passing tuple is not shown
    c.check("Exercise 2", lambda: (True, "would be off"))
    assert _said(capsys) == "check: True — Exercise 2 is right\n"


def test_an_exception_is_a_message_not_a_traceback(capsys):
    def bad():
        raise AssertionError("not quite: too long")
    assert c.check("Exercise 3", bad) is False
    assert _said(capsys) == "check: False — Exercise 3: not quite: too long\n"
    assert c.check("Exercise 3", lambda: 1 / 0) is False
    assert "could not be checked (ZeroDivisionError: division by zero)" in _said(capsys)
    assert c.check("Exercise 3", lambda: c.as_integer("six", "my_n")) is False
    assert "my_n must be an integer, got 'six'" in _said(capsys)


def test_long_verdicts_are_wrapped(capsys):
    c.check("Exercise 1", lambda: (False, "word " * 60))
    lines = _said(capsys).splitlines()
    assert len(lines) > 1 and all(len(line) <= c.WIDTH for line in lines)


def test_as_array_takes_any_form_with_the_right_number_of_entries():
    col = np.arange(4.0).reshape(4, 1)
    for form in (np.arange(4.0), [0, 1, 2, 3], [[0], [1], [2], [3]], col.T):
        np.testing.assert_array_equal(c.as_array(form, (4, 1)), col)
    with pytest.raises(c.Off, match=r"must have 4 entries \(a 4 × 1 matrix\), got shape \(3,\)"):
        c.as_array(np.ones(3), (4, 1))
    with pytest.raises(c.Off, match="must be numbers"):
        c.as_array("abc", (4, 1))


def test_as_labels_reads_plain_text():
    want = c.as_labels(["u(k) ≤ 1", "y(k+5) ≤ 1.2"])
    assert want == ["u(k)<=1", "y(k+5)<=1.2"]
    assert c.as_labels(("y(k+5)<=1.2", "U(k+0) <= 1")) == want
    assert c.as_labels("u(k+0) <= 1, y(k+5) <= 1.2") == want
    assert c.as_labels(["Δu(k+0) ≥ −0.8"]) == c.as_labels(["du(k+0) >= -0.8"])
    assert c.as_labels(["u(k+0) ≥ 1"]) != c.as_labels(["u(k+0) ≤ 1"])
    with pytest.raises(c.Off, match="must be a list of strings"):
        c.as_labels(42)


@pytest.mark.parametrize("reader, good, value, bad", [
    (c.as_bool, np.True_, True, "True"), (c.as_bool, False, False, 1),
    (c.as_integer, 6.0, 6, 6.5), (c.as_integer, np.int64(2), 2, True),
    (c.as_number, np.float64(0.5), 0.5, float("nan")), (c.as_number, 3, 3.0, "3"),
])
def test_scalar_readers(reader, good, value, bad):
    got = reader(good)
    assert got == value and type(got) is type(value)
    with pytest.raises(c.Off, match="my_x must be"):
        reader(bad, "my_x")


def test_matches_names_the_shape_the_worst_entry_and_never_the_reference():
    from nmpc_teach.check import Off, matches
    want = np.array([[1.0, 2.0], [3.0, 40.0]])
    assert matches(want + 1e-12, want, "Ω")
    with pytest.raises(Off, match=r"Ω has shape \(2,\), expected \(2, 2\)"):
        matches([1.0, 2.0], want, "Ω")
    got = want.copy()
    got[1, 0] += 0.5
    got[0, 1] += 0.1
    with pytest.raises(Off) as err:
        matches(got, want, "Ω")
    msg = str(err.value)
    assert "Ω[1, 0] is off by 5.00e-01" in msg and "2 of 4 entries are off" in msg
    assert "40" not in msg and "3.0" not in msg                 # the reference is not shown
    with pytest.raises(Off, match="not finite"):
        matches([[1, 2], [np.nan, 4]], want, "Ω")


def test_near_says_which_way_and_by_how_much():
    from nmpc_teach.check import Off, near
    assert near(1.01, 1.0, "the ratio")
    with pytest.raises(Off, match=r"the ratio is too high: off by 20 %"):
        near(1.2, 1.0, "the ratio")
    with pytest.raises(Off, match="too low"):
        near(0.5, 1.0)
    with pytest.raises(Off, match="finite number"):
        near("1", 1.0)


def test_check_function_is_quiet_on_a_stub_and_a_check_once_written(capsys):
    from nmpc_teach.check import FAILED, PASSED, check_function, matches

    def stub(x):
        raise NotImplementedError("write it")

    assert check_function("Exercise 2", lambda: matches(stub(1), [1.0]), "my_f") is None
    out = capsys.readouterr().out
    assert "my_f is not written yet" in out and "check:" not in out and check_function.last is None
    assert check_function("Exercise 2", lambda: matches([1.0], [1.0]), "my_f") is None
    assert PASSED in capsys.readouterr().out and check_function.last is True
    check_function("Exercise 2", lambda: matches([2.0], [1.0]), "my_f")
    assert FAILED in capsys.readouterr().out and check_function.last is False

    def broken(x):
        return x["a"]

    check_function("Exercise 2", lambda: broken(1), "my_f")
    out = capsys.readouterr().out
    assert check_function.last is False
    assert FAILED in out and "TypeError" in out


def test_the_old_name_is_the_same_helper():
    """Notebooks handed out before the rename import nmpc_teach.check: the same objects."""
    import nmpc_teach.check as old
    assert old.__all__ == c.__all__
    for name in [*c.__all__, "PASSED", "FAILED", "WIDTH"]:
        assert getattr(old, name) is getattr(c, name), name
