"""The numbers of ``python -m nmpc_teach figures --json --fast`` against a stored copy.

``tests/data/figures_fast_reference.json`` is the command's output (without the written
paths) at the commit before the single-formulation refactor (issue 31): one closed loop, one
predictor recursion, one QP definition for any number of inputs and outputs. The refactor
must leave every number of the one-input, one-output runs where it was.
"""

import json
import math
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs" / "_ext"))
import findings  # noqa: E402  (the same cached run as tests/test_cli.py and the site build)

REFERENCE = Path(__file__).resolve().parent / "data" / "figures_fast_reference.json"
RTOL = 1e-12


def differences(reference, current, path=""):
    """Where ``current`` differs from ``reference``, as ``"path: reference != current"`` lines.

    Only what the reference holds is compared: a key only ``current`` has (a number added
    later) is not a difference, a key only the reference has is. Numbers are equal when
    ``|a − b| ≤ RTOL·max(|a|, |b|)`` (so a zero must stay zero), booleans and None exactly;
    strings (notes that quote numbers in words) are not compared.
    """
    out = []
    if isinstance(reference, dict):
        if not isinstance(current, dict):
            return [f"{path}: a dict became {type(current).__name__}"]
        for key, value in reference.items():
            if key not in current:
                out.append(f"{path}/{key}: missing")
            else:
                out += differences(value, current[key], f"{path}/{key}")
    elif isinstance(reference, list):
        if not isinstance(current, list) or len(current) < len(reference):
            return [f"{path}: a list of {len(reference)} became {current!r:.80}"]
        for i, value in enumerate(reference):
            out += differences(value, current[i], f"{path}/{i}")
    elif isinstance(reference, bool) or reference is None:
        if current is not reference:
            out.append(f"{path}: {reference!r} != {current!r}")
    elif isinstance(reference, (int, float)):
        if isinstance(current, bool) or not isinstance(current, (int, float)) or not (
                abs(reference - current) <= RTOL * max(abs(reference), abs(current))
                or (math.isnan(reference) and math.isnan(current))):
            out.append(f"{path}: {reference!r} != {current!r}")
    return out


def test_differences_sees_a_change_and_ignores_a_new_key():
    assert differences({"a": [1.0, {"b": 2.0}], "s": "text"},
                       {"a": [1.0, {"b": 2.0, "new": 5}], "s": "other", "e": 1}) == []
    ref = {"a": [1.0, {"b": 2.0, "c": True}], "d": 0.0}
    assert differences(ref, {"a": [1.0, {"b": 2.0 * (1 + 1e-13), "c": True}], "d": 0.0}) == []
    assert differences(ref, {"a": [1.0, {"b": 2.0 * (1 + 1e-11), "c": True}], "d": 0.0}) != []
    assert differences(ref, {"a": [1.0, {"b": 2.0, "c": False}], "d": 0.0}) == ["/a/1/c: True != False"]
    assert differences(ref, {"a": [1.0, {"b": 2.0, "c": True}], "d": 1e-300}) == ["/d: 0.0 != 1e-300"]
    assert differences(ref, {"a": [1.0], "d": 0.0})[0].startswith("/a: a list of 2")
    assert differences(ref, {"a": [1.0, {"c": True}], "d": 0.0}) == ["/a/1/b: missing"]


@pytest.mark.slow
def test_siso_figures_numbers_equal_the_stored_copy():
    """Every number of the stored ``figures --json --fast`` output (all of it one input and
    one output) is equal to today's to 1e-12 relative, recursing through the JSON.

    Keys present in both are compared: numbers the command gained after the copy was stored
    (helper E's ensemble shares, say) are new keys and do not fail this test; a key the copy
    has and today's output lacks does."""
    saved = os.environ.get("NMPC_TEACH_FAST")
    os.environ["NMPC_TEACH_FAST"] = "1"
    try:
        current = json.loads(findings.figures_text())
    finally:
        if saved is None:
            os.environ.pop("NMPC_TEACH_FAST")
        else:
            os.environ["NMPC_TEACH_FAST"] = saved
    reference = json.loads(REFERENCE.read_text(encoding="utf-8"))
    diff = differences(reference, current)
    assert not diff, f"{len(diff)} numbers moved:\n" + "\n".join(diff[:40])
