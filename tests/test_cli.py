"""``python -m nmpc_teach figures``: the headless reproduction an instructor runs."""

import json
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs" / "_ext"))
import findings  # noqa: E402  (docs/_ext: the site's findings, which run this same command)


@pytest.fixture(scope="module")
def run():
    """``python -m nmpc_teach figures --out docs/_generated/figures --json --fast``, run once for
    this test and the suite's site build (docs/_ext/findings.py runs it, one process at a time,
    and keeps its output under a key of the package's source: a code change runs it again;
    a failing command raises with its stderr)."""
    saved = os.environ.get("NMPC_TEACH_FAST")
    os.environ["NMPC_TEACH_FAST"] = "1"
    try:
        text = findings.figures_text()
    finally:
        if saved is None:
            os.environ.pop("NMPC_TEACH_FAST")
        else:
            os.environ["NMPC_TEACH_FAST"] = saved
    return findings.OUT / "figures", json.loads(text, parse_constant=_no_nan)


def _no_nan(name):
    raise AssertionError(f"the JSON holds {name}: strict parsers refuse it")


def test_writes_every_paper_figure_and_the_notebook_figures(run):
    out, data = run
    names = {p.split("/")[-1] for p in data["paths"]}
    for fig in ("fig2_example1.png", "fig3_example1.png", "fig4.png", "fig5a.png", "fig5b.png"):
        assert fig in names
    from nmpc_teach.__main__ import DASHBOARDS
    assert {f"{stem}.png" for stem, _ in DASHBOARDS} <= names      # every notebook's dashboard
    assert {n[2:4] for n in names if n.startswith("nb")} == {f"{i:02d}" for i in range(1, 12)}
    for p in data["paths"]:
        with open(p, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_metrics_are_the_ones_the_notebooks_report(run):
    _, data = run
    ex1, ex2 = data["metrics"]["example1_fig2_fig3"], data["metrics"]["example2_fig4_fig5"]
    assert {"rms_error", "max_error", "u_min", "u_max", "input_coefficient"} <= set(ex1)
    assert "unconstrained.with.rms_after" in ex2 and "output.without.y_violation_after" in ex2
    assert all(isinstance(v, float) for v in ex1.values())


def test_the_metrics_are_printed_once_and_stderr_holds_no_table(run):
    """The command prints its metrics on stdout only: its stderr (kept beside the JSON by
    docs/_ext/findings.py) has no line of Example 1's or Example 2's metrics."""
    err = (findings.OUT / "figures.json.stderr").read_text(encoding="utf-8")
    import re
    assert not re.search(r"^\s*(rms_error|found_Hp|steps|reference_abs_max)\s*=", err, re.M), err[:2000]
    assert "input.with.rms_after" not in err and "rms_after" not in err, err[:2000]


def test_table_output_and_bad_arguments(tmp_path):
    from nmpc_teach.__main__ import _table, main
    text = _table({"group": {"a": 1.5, "b": float("nan")}})
    assert "group" in text and "1.5" in text and "nan" in text
    with pytest.raises(SystemExit):
        main(["figures"])          # --out is required
    with pytest.raises(SystemExit):
        main(["nonsense"])


def test_claims_are_printed_with_verdicts_that_follow_the_metrics(run):
    _, data = run
    ex2 = data["metrics"]["example2_fig4_fig5"]
    figs = [c["figure"] for c in data["claims"]]
    assert figs == ["Fig. 4", "Fig. 5a", "Fig. 5b", "Fig. 5b", "Fig. 5b", "Fig. 4"]
    assert data["claims"][-1]["reading"] == "significantly"
    fig4, fig5a = data["claims"][0], data["claims"][1]
    assert fig4["without"] == ex2["unconstrained.without.rms_after"] and fig4["with_"] == ex2["unconstrained.with.rms_after"]
    assert fig4["holds"] == (fig4["with_"] < fig4["without"])
    assert fig5a["holds"] == (ex2["output.with.y_violation_after"] < ex2["output.without.y_violation_after"])


def test_every_claim_carries_its_share_over_the_perturbed_ensemble(run):
    from nmpc_teach.__main__ import ENSEMBLE_MEMBERS
    from nmpc_teach.studies.shares import ensemble_verdict, wilson_interval
    _, data = run
    for c in data["claims"]:
        e = c["ensemble"]
        assert e["members"] == ENSEMBLE_MEMBERS[True] == len(e["seeds"]) and (e["steps"], e["start"]) == (300, 100)
        assert 0 <= e["holding"] <= e["members"] and e["share"] == e["holding"] / e["members"]
        assert e["interval"] == list(wilson_interval(e["holding"], e["members"]))
        assert e["verdict"] == ensemble_verdict(e["holding"], e["members"])
        assert e["perturbation"] == 1e-13 and len(set(e["seeds"])) == e["members"]
        assert e["without"]["lowest"] <= e["without"]["median"] <= e["without"]["highest"]
    # the Fig. 4 readings share their values: the ratio reading can only hold where the plain one does
    plain, ratio = data["claims"][0]["ensemble"], data["claims"][-1]["ensemble"]
    assert plain["with"] == ratio["with"] and ratio["holding"] <= plain["holding"]


def test_unflatten_inverts_flatten():
    from nmpc_teach.__main__ import _flatten, _unflatten
    d = {"a": {"b": 1.0, "c": {"d": 2.0}}, "e": 3.0}
    assert _unflatten(_flatten(d)) == d


def test_thresholds_are_reported_per_claim(run):
    _, data = run
    limits = data["thresholds"]
    assert {"Fig. 4", "Fig. 5a", "Fig. 5b", "fold", "steps", "start"} <= set(limits)
    assert (limits["steps"], limits["start"]) == (300, 100)          # --fast
    for fig in ("Fig. 4", "Fig. 5a", "Fig. 5b"):
        t = limits[fig]
        assert {"threshold", "fails_from", "changes", "note", "flickers"} <= set(t)
        assert "holds at all" not in t["note"]
        assert t["threshold"] is None or 0.0 <= t["threshold"] <= 5.0
    assert 1.9 < limits["fold"] < 2.1
