"""A study's life through the client against a real server: submit, wait,
summary, points, records, trajectory, claims, cancel; each result against an
independent source (the CLI's --json and --db, the server's own CSV, the CLI's
trace)."""

from __future__ import annotations

import csv
import io
import json
import math
import sqlite3
import sys
import urllib.request

import pytest

import platoonlab
from conftest import NO_PANDAS, TWIN, Server, Twin, run_cli
from helpers import columns, plain, rows


def test_tables_are_dataframes_with_pandas_and_lists_without(twin: Twin) -> None:
    points = twin.study.points()
    if NO_PANDAS:
        assert isinstance(points, list) and isinstance(points[0], dict)
        assert not platoonlab.have_pandas()
        assert "pandas" not in sys.modules, "PLATOONLAB_NO_PANDAS=1 must not import pandas"
    else:
        import pandas

        assert isinstance(points, pandas.DataFrame)
        assert platoonlab.have_pandas()


def test_summary_equals_cli_run_json(twin: Twin) -> None:
    study = twin.study
    assert study.status == "successful" and study.progress == 100
    assert study.iterations_done == study.iterations_total == 3 * 5 * 40
    cli = json.loads(twin.json_path.read_text())
    got = study.summary()
    assert got == cli
    assert "partial" not in got
    # Asked again: If-None-Match, 304, the same document.
    assert study.summary() is got


def test_points_carry_every_member_of_the_summary_points(twin: Twin) -> None:
    summary = twin.study.summary()
    table = rows(twin.study.points())
    assert len(table) == len(summary["points"]) == 15
    for row, point in zip(table, summary["points"]):
        for key, value in point.items():
            if key == "by_car":
                assert not any(c.startswith("by_car") for c in row)
            elif key.endswith("ci95"):
                assert [row[key + ".lo"], row[key + ".hi"]] == value
            elif isinstance(value, dict):
                for sub, v in value.items():
                    got = row[f"{key}.{sub}"]
                    assert got == v or (isinstance(got, list) and list(got) == v)
            else:
                assert plain(row[key]) == value, key
    assert [(r["algorithm"], r["mpr"]) for r in table] == [
        (a, m) for a in TWIN["algorithms"] for m in (0.0, 0.25, 0.5, 0.75, 1.0)
    ]


def test_by_car_has_a_row_per_point_and_follower(twin: Twin) -> None:
    summary = twin.study.summary()
    table = rows(twin.study.by_car())
    followers = summary["config"]["platoon.n_vehicles"] - 1
    assert len(table) == len(summary["points"]) * followers
    for r in table:
        src = summary["points"][r["point"]]
        car = next(c for c in src["by_car"] if c["car"] == r["car"])
        assert (r["algorithm"], r["mpr"]) == (src["algorithm"], src["mpr"])
        assert (r["crashes"], r["probability"]) == (car["crashes"], car["probability"])
        assert [r["ci95.lo"], r["ci95.hi"]] == car["ci95"]


def _cli_rows(db: str, table: str, order: str) -> list[dict]:
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    con.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in con.execute(f"SELECT * FROM {table} ORDER BY {order}")]
    finally:
        con.close()


def _server_csv(server: Server, study_id: int, kind: str, query: str = "") -> list[dict]:
    with urllib.request.urlopen(
        f"{server.url}/api/v1/studies/{study_id}/{kind}?format=csv{query}"
    ) as r:
        return list(csv.DictReader(io.StringIO(r.read().decode())))


def _same(value, text: str) -> bool:  # type: ignore[no-untyped-def]
    if text == "":
        return value is None
    if isinstance(value, bool):
        return text == ("true" if value else "false")
    if isinstance(value, int):
        return value == int(text)
    if isinstance(value, float):
        return value == float(text)
    return value == text


@pytest.mark.parametrize("kind", ["iterations", "crashes"])
def test_records_equal_the_servers_csv_and_the_cli_records(
    twin: Twin, server: Server, kind: str
) -> None:
    table = twin.study.iterations() if kind == "iterations" else twin.study.crashes()
    got = rows(table)
    assert got, "the study has records"
    # The server's CSV, read with the csv module: every cell.
    csv_rows = _server_csv(server, twin.study.id, kind)
    assert columns(table) == list(csv_rows[0])
    assert len(got) == len(csv_rows)
    for g, c in zip(got, csv_rows):
        for name, text in c.items():
            assert _same(g[name], text), (name, g[name], text)
    # The CLI's SQLite records of the same study: every stored column.
    order = "algorithm, mpr_index, iteration" + (", car" if kind == "crashes" else "")
    cli = _cli_rows(str(twin.db_path), kind, order)
    assert len(cli) == len(got)
    for g, c in zip(got, cli):
        for name, value in c.items():
            if name != "study_id":
                assert g[name] == value, (name, g[name], value)
    # Types from the server's OpenAPI schema.
    if not NO_PANDAS:
        dtypes = {c: str(t) for c, t in table.dtypes.items()}
        assert dtypes["algorithm"] == "object" and dtypes["mpr"] == "float64"
        assert dtypes["iteration"] == "int64" and dtypes["energy_loss_j"] == "float64"
        if kind == "iterations":
            assert dtypes["stream_seed"] == "int64" and dtypes["layout"] == "object"
    else:
        first = got[0]
        assert isinstance(first["iteration"], int) and isinstance(first["mpr"], float)


def test_record_filters_and_cursor_pages(twin: Twin, server: Server) -> None:
    study = twin.study
    sd = rows(study.iterations(algorithm="SD", mpr=0.5))
    assert len(sd) == 40 and {(r["algorithm"], r["mpr"]) for r in sd} == {("SD", 0.5)}
    # JSON pages of 7 following `next`: the same records as the CSV.
    paged = list(study.records("iterations", page_size=7))
    everything = rows(study.iterations())
    assert len(paged) == len(everything) == 600
    assert [plain_row(p) for p in paged] == everything
    crashes = list(study.records("crashes", algorithm="DB", page_size=5))
    assert crashes == [
        r for r in rows(study.crashes()) if r["algorithm"] == "DB"
    ] and len(crashes) > 5


def plain_row(r: dict) -> dict:
    return {k: plain(v) for k, v in r.items()}


def test_trajectory_equals_cli_trace(twin: Twin) -> None:
    traj = twin.study.trajectory("SD", 0.5, 3)
    assert traj["algorithm"] == "SD" and traj["iteration"] == 3
    samples = rows(traj.samples)
    trace = run_cli(
        "trace", "--algorithm", "SD", "--mpr", "0.5", "--iteration", "3", "--seed",
        str(TWIN["seed"]), "--set", "sd.time_headway_s=1.2", "--csv", "-",
    ).stdout
    cli = list(csv.reader(io.StringIO(trace)))
    assert cli[0] == ["t_s", "car", "type", "x_m", "v_mps", "a_mps2", "a_des_mps2", "gap_m", "crash"]
    assert len(samples) == len(cli) - 1 > 100
    for s, c in zip(samples, cli[1:]):
        assert s["car"] == int(c[1]) and s["type"] == c[2]
        assert s["crash"] == (c[8] == "1")
        for name, text in zip(["t", "x", "v", "a", "a_des", "gap"], [c[0], *c[3:8]]):
            if text == "":
                assert s[name] is None
            else:  # the CLI prints 6 decimals
                assert math.isclose(s[name], float(text), abs_tol=5.1e-7), (name, s[name], text)
    crash_rows = rows(traj.crashes)
    if not NO_PANDAS:  # with or without a crash, the columns of the schema
        assert columns(traj.crashes) == [
            "car", "time_s", "impact_speed_mps", "energy_loss_j", "striker_type", "struck_type",
            "delta_v_front_mps", "delta_v_rear_mps", "injury_risk",
        ]
    recorded = [
        r for r in rows(twin.study.crashes(algorithm="SD", mpr=0.5)) if r["iteration"] == 3
    ]
    assert [r["car"] for r in crash_rows] == [r["car"] for r in recorded]
    assert [r["energy_loss_j"] for r in crash_rows] == [r["energy_loss_j"] for r in recorded]


def test_claims_table_is_the_claims_document(twin: Twin) -> None:
    doc = twin.study.claims_document()
    assert doc["schema"] == "platoonlab.claims/1"
    table = rows(twin.study.claims())
    assert [r["id"] for r in table] == [c["id"] for c in doc["claims"]]
    for r, c in zip(table, doc["claims"]):
        assert r["verdict"] == c["verdict"] and r["text"] == c["text"]
        for reading, v in (c.get("readings") or {}).items():
            assert r[f"readings.{reading}.verdict"] == v["verdict"]


def test_wait_shows_a_progress_line_on_a_terminal(
    client: platoonlab.Client, monkeypatch: pytest.MonkeyPatch
) -> None:
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    tty = Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    study = client.submit(algorithms="SD", mpr=0.5, iterations=30).wait(progress=True, timeout=120)
    assert study.status == "successful"
    text = tty.getvalue()
    assert f"study {study.id}" in text and "100% 30/30 successful" in text and text.endswith("\n")


def test_cancel_dismisses_a_running_study_and_wait_raises(client: platoonlab.Client) -> None:
    study = client.submit(algorithms=["SD"], mpr=[0.5], iterations=200000, name="to cancel")
    assert study.status in ("accepted", "running")
    study.cancel()
    assert study.status == "dismissed"
    with pytest.raises(platoonlab.StudyFailed) as e:
        study.wait(progress=False, timeout=60)
    assert e.value.status == "dismissed" and e.value.study is study
    assert study.iterations_done < study.iterations_total
    # Cancelling again answers with the dismissed study; its claims are a 409.
    assert study.cancel().status == "dismissed"
    with pytest.raises(platoonlab.Conflict) as c:
        study.claims()
    assert c.value.status == 409 and "dismissed" in c.value.detail
    study.cancel(purge=True)
    assert rows(study.iterations()) == []


def test_cancel_of_a_finished_study_is_a_conflict(twin: Twin) -> None:
    with pytest.raises(platoonlab.Conflict) as e:
        twin.study.cancel()
    assert e.value.status == 409 and "successful" in e.value.detail
    assert twin.study.refresh().status == "successful"
