"""Sweep and sensitivity studies through the client against a real server:
``submit(sweep=[...])`` and its points with one column per swept key (each
value the CLI's ``run --sweep --json``), ``Study.compare`` against the paired
difference computed from the records, ``submit_sensitivity`` and its document
(the CLI's ``sensitivity.json`` but for provenance), the table and the
tornado plot."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import platoonlab
from conftest import NO_PANDAS, Server, run_cli
from helpers import columns, rows

RT = "hv.reaction_time_s.mean"
CD = "icv.comm_delay_steps"


def test_a_sweep_study_reads_into_one_column_per_swept_key(
    server: Server, tmp_path: Path
) -> None:
    client = platoonlab.Client(server.url)
    study = client.submit(
        "SD", [0, 0.5], 30, seed=5, sweep=[f"{RT}=0.8:1.2:0.4", {"key": CD, "values": [0, 2]}]
    ).wait(progress=False, timeout=120)
    assert study.iterations_total == 2 * 2 * 2 * 30
    cli_json = tmp_path / "cli.json"
    run_cli(
        "run", "--algorithms", "SD", "--mpr", "0,0.5", "--iterations", "30", "--seed", "5",
        "--sweep", f"{RT}=0.8,1.2", "--sweep", f"{CD}=0,2", "--threads", "1",
        "--json", str(cli_json),
    )
    cli = json.loads(cli_json.read_text())
    assert study.summary() == cli
    table = rows(study.points())
    assert f"sweep.{RT}" in columns(study.points()) and f"sweep.{CD}" in columns(study.points())
    assert len(table) == len(cli["points"]) == 8
    for row, point in zip(table, cli["points"]):
        assert row[f"sweep.{RT}"] == point["sweep"][RT]
        assert row[f"sweep.{CD}"] == point["sweep"][CD]
        assert row["crash_rate"] == point["crash_rate"]
    # An integer parameter's values are integers.
    assert all(isinstance(p["sweep"][CD], int) for p in cli["points"])

    # compare: a - b paired by iteration, as the records give it.
    a = platoonlab.point_name("SD", 0.5, {RT: 1.2, CD: 2})
    b = platoonlab.point_name("SD", 0.5, {RT: 0.8, CD: 2})
    assert a == f"SD@0.5@{RT}=1.2@{CD}=2"
    got = study.compare(a, b, "mean_crashes_per_iteration")
    crashes = {}
    for name, rt in (("a", 1.2), ("b", 0.8)):
        recs = study.records("iterations", "SD", 0.5, **{f"sweep.{RT}": rt, f"sweep.{CD}": 2})
        crashes[name] = {r["iteration"]: r["crashes"] for r in recs}
    diffs = [crashes["a"][i] - crashes["b"][i] for i in range(30)]
    assert got["n"] == 30
    assert got["difference"] == pytest.approx(sum(diffs) / 30, abs=1e-12)
    # differences: every point against one baseline, each entry compare's answer.
    diff = study.differences(b, "mean_crashes_per_iteration", mpr=0.5)
    assert diff["baseline"] == b and len(diff["points"]) == 4
    for entry in diff["points"]:
        one = study.compare(entry["point"], b, "mean_crashes_per_iteration")
        assert entry["difference"] == one["difference"] and entry["n"] == one["n"] == 30
    assert any(e["point"] == a and e["difference"] == got["difference"] for e in diff["points"])
    only = study.differences(b, "mean_crashes_per_iteration", mpr=0.5, **{f"sweep.{CD}": 2})
    assert sorted(e["point"] for e in only["points"]) == sorted([a, b])
    with pytest.raises(platoonlab.ValidationError) as err:
        study.compare("SD@0.5", b)
    assert "a" in str(err.value)
    with pytest.raises(ValueError):
        client.submit("SD", 0.5, 5, sweep=["hv.reaction_time_s.mean"])


def test_a_sensitivity_study_answers_the_cli_document(server: Server, tmp_path: Path) -> None:
    client = platoonlab.Client(server.url)
    study = client.submit_sensitivity(
        "SD", 0.5, 50, seed=8, keys=[RT, CD], params={CD: 0}
    ).wait(progress=False, timeout=120)
    assert study.kind == "sensitivity"
    doc = study.sensitivity()
    assert doc["schema"] == "platoonlab.sensitivity/1" and doc["partial"] is False
    run_cli(
        "sensitivity", "--algorithm", "SD", "--mpr", "0.5", "--iterations", "50", "--seed", "8",
        "--keys", f"{RT},{CD}", "--set", f"{CD}=0", "--threads", "1", "--out", str(tmp_path),
    )
    cli = json.loads((tmp_path / "sensitivity.json").read_text())
    strip = ("provenance", "partial", "progress", "study")
    assert {k: v for k, v in doc.items() if k not in strip} == {
        k: v for k, v in cli.items() if k not in strip
    }
    table = rows(study.sensitivity_table())
    # The reaction time down and up, the delay up only (0 is its range's edge).
    assert [(r["key"], r["side"]) for r in table] == [(RT, "down"), (RT, "up"), (CD, "up")]
    up = cli["parameters"][0]["up"]["crash_rate"]
    assert table[1]["crash_rate.difference"] == up["difference"]
    assert [table[1]["crash_rate.ci95.lo"], table[1]["crash_rate.ci95.hi"]] == up["ci95"]
    # A grid study has none.
    grid = client.submit("SD", 0.5, 3).wait(progress=False, timeout=60)
    assert grid.kind == "grid"
    with pytest.raises(platoonlab.NotFound):
        grid.sensitivity()
    with pytest.raises(platoonlab.ValidationError) as err:
        client.submit_sensitivity("SD", 0.5, 10, keys=["hv.nope"])
    assert "keys[0]" in str(err.value)


def test_the_tornado_plot_draws_a_bar_per_moved_side(tmp_path: Path) -> None:
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    e = {"difference": 0.01, "ci95": [0.0, 0.02], "p": 0.1, "n": 9}
    doc = {
        "algorithm": "SD",
        "mpr": 0.5,
        "parameters": [
            {"key": "a", "down": {"value": 1, "crash_rate": e}, "up": {"value": 2, "crash_rate": e}},
            {"key": "b", "down": None, "up": {"value": 2, "crash_rate": {**e, "difference": 0.03}}},
        ],
    }
    ax = platoonlab.plot_tornado(doc, "crash_rate")
    assert len(ax.patches) == 3
    # Bottom to top: the largest change (b's) on top.
    assert [t.get_text() for t in ax.get_yticklabels()] == ["a", "b"]
    ax.figure.savefig(tmp_path / "tornado.png")
    assert (tmp_path / "tornado.png").stat().st_size > 0
    with pytest.raises(ValueError):
        platoonlab.plot_tornado(doc, "nope")
    if NO_PANDAS:
        assert isinstance(platoonlab.sensitivity_rows(doc), list)
