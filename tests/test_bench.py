"""The speed benchmark's own helpers (benchmarks/bench.py is a script, not a test: the timings
themselves are measured by running it)."""

import importlib.util
from pathlib import Path

import ipywidgets as widgets
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_gauge_is_a_positive_time_and_targets_scale_only_up(bench):
    g = bench.gauge()
    assert 0 < g < 10_000
    assert bench.scaled(0.5, bench.NORMAL_GAUGE_MS / 2) == 0.5        # never tightened
    assert bench.scaled(0.5, 2 * bench.NORMAL_GAUGE_MS) == pytest.approx(1.0)


def test_gauged_reruns_a_section_once_when_the_gauge_moves(bench, monkeypatch, capsys):
    readings = iter([10.0, 20.0, 10.0, 10.5])          # moved 100 %, then 5 %
    monkeypatch.setattr(bench, "gauge", lambda: next(readings))
    calls = []
    out = bench.gauged("x", lambda args: calls.append(args) or {"t": len(calls)}, "args")
    assert calls == ["args", "args"] and out == {"t": 2, "gauge_ms": (10.0, 10.5)}
    printed = capsys.readouterr().out
    assert "moved 100 % > 30 %: run again" in printed and "10.5 ms after" in printed


@pytest.mark.parametrize("widget, moved", [
    (widgets.FloatSlider(value=1.0, min=0.0, max=2.0, step=0.5), 1.5),
    (widgets.FloatSlider(value=2.0, min=0.0, max=2.0, step=0.5), 1.5),
    (widgets.Dropdown(options=["a", "b"], value="b"), "a"),
    (widgets.Dropdown(options=[("A", 1), ("B", 2)], value=1), 2),
    (widgets.Checkbox(value=False), True),
])
def test_a_control_moves_one_step_within_its_range(bench, widget, moved):
    assert bench._moved(widget) == moved


def test_the_closing_table_gives_every_section_a_verdict_and_its_gauges(bench, monkeypatch, capsys):
    monkeypatch.setattr(bench, "GAUGES", {"sliders": (52.0, 52.0), "nmpc": (26.0, 30.0), "blocks": (27.0, 28.0)})
    slider = {"worst": 0.8, "worst_at_normal": 0.4, "meets": True}
    summary = {"sliders": {"nb01": slider, "nb10": {**slider, "worst_at_normal": 0.9, "meets": False},
                           "gauge_ms": (52.0, 52.0)},
               "nmpc": {"ratio_full": 25.0, "gauge_ms": (26.0, 30.0)},
               "blocks": {"a": 1e-5, "b": 2e-5, "gauge_ms": (27.0, 28.0)}}
    rows = {r[0]: r for r in bench.summary_rows(summary)}
    assert rows["every slider once"][2].startswith("1 of 2 within, worst 0.90 s")
    assert rows["every slider once"][3] == "MISSES target" and rows["every slider once"][4] == "52.0 / 52.0 ms"
    assert rows["paper's QP vs exact NMPC"][3] == "meets target"
    assert rows["per-step blocks"][3] == "no target"
    bench.print_verdicts(list(rows.values()))
    printed = capsys.readouterr().out
    assert "Every section against its target" in printed and "26.0 / 30.0 ms" in printed


def test_a_time_is_read_at_the_normal_gauge_only_downwards(bench):
    assert bench.at_normal(1.0, 2 * bench.NORMAL_GAUGE_MS) == pytest.approx(0.5)
    assert bench.at_normal(1.0, bench.NORMAL_GAUGE_MS / 2) == 1.0
