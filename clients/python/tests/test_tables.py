"""Fields a newer server adds flow into the tables without a change here: a
summary point with a sweep and a new measure, a CSV with a column the
schema does not know (the documents of a real server are tested in
test_study.py)."""

from __future__ import annotations

import io

import platoonlab
from conftest import NO_PANDAS
from helpers import columns, rows
from platoonlab import tables

POINT = {
    "algorithm": "SD", "mpr": 0.5, "iterations": 10, "crashes": 3,
    "crash_rate": 0.03, "crash_rate_ci95": [0.01, 0.05],
    "sweep": {"hv.reaction_time_s.mean": 1.2},
    "min_headway_s": {"mean": 0.9, "p5": 0.2, "ci95": [0.8, 1.0]},
    "by_car": [{"car": 2, "crashes": 1, "probability": 0.1, "ci95": [0.02, 0.4]}],
}


def test_new_members_of_a_point_become_columns() -> None:
    study = platoonlab.Study(platoonlab.Client("http://127.0.0.1:9"), {"id": 1})
    doc = {"points": [POINT, {**POINT, "sweep": {"hv.reaction_time_s.mean": 1.4}}]}
    got = rows(study.points(doc))  # nothing is sent: the document is given
    assert columns(study.points(doc)) == [
        "algorithm", "mpr", "iterations", "crashes", "crash_rate", "crash_rate_ci95.lo",
        "crash_rate_ci95.hi", "sweep.hv.reaction_time_s.mean", "min_headway_s.mean",
        "min_headway_s.p5", "min_headway_s.ci95.lo", "min_headway_s.ci95.hi",
    ]
    assert [r["sweep.hv.reaction_time_s.mean"] for r in got] == [1.2, 1.4]
    cars = rows(study.by_car(doc))
    assert [(r["point"], r["sweep.hv.reaction_time_s.mean"], r["car"], r["ci95.hi"]) for r in cars] == [
        (0, 1.2, 2, 0.4), (1, 1.4, 2, 0.4)
    ]


def test_a_csv_column_the_schema_does_not_know_is_inferred() -> None:
    types = {"algorithm": "string", "iteration": "integer", "min_ttc_s": "number?"}
    text = io.StringIO(
        "algorithm,iteration,min_ttc_s,placement,new_count,new_flag\n"
        "SD,0,,front,3,true\n"
        "DB,1,0.25,back,4,false\n"
    )
    got = rows(tables.read_csv(text, types))
    assert got == [
        {"algorithm": "SD", "iteration": 0, "min_ttc_s": None, "placement": "front",
         "new_count": 3, "new_flag": True},
        {"algorithm": "DB", "iteration": 1, "min_ttc_s": 0.25, "placement": "back",
         "new_count": 4, "new_flag": False},
    ]
    if NO_PANDAS:
        assert isinstance(tables.read_csv(io.StringIO("a\n1\n"), {}), list)


def test_a_path_prefix_is_kept_in_front_of_paths_and_next_links() -> None:
    http = platoonlab.Client("https://lab.example/platoonlab/")._http
    assert http.base_url == "https://lab.example/platoonlab" and http.port == 443
    assert http.target("/api/v1/studies", {"limit": 2, "owner": None}) == (
        "/platoonlab/api/v1/studies?limit=2"
    )
    # The server's next links name its own paths; the prefix goes in front.
    assert http.target("/api/v1/studies?limit=2&cursor=5") == "/platoonlab/api/v1/studies?limit=2&cursor=5"
    assert http.target("/api/v1/x", {"mpr": 0.1, "purge": True}) == "/platoonlab/api/v1/x?mpr=0.1&purge=true"
