"""The server's problem+json answers as the client's exceptions, with the
server's words, the offending field and its limit; tokens; the server's own
lists (algorithms, limits)."""

from __future__ import annotations

import json
import socket
import time
import urllib.request

import pytest

import platoonlab
from conftest import Server


def _get(url: str, token: str | None = None) -> dict:
    req = urllib.request.Request(url)
    if token:
        req.add_header("Authorization", f"Bearer {token}")
    with urllib.request.urlopen(req) as r:
        return json.loads(r.read())


def test_limits_and_algorithms_are_the_servers(client: platoonlab.Client, server: Server) -> None:
    assert client.limits() == _get(f"{server.url}/api/v1/limits")
    raw = _get(f"{server.url}/api/v1/algorithms")
    algorithms = client.algorithms()
    assert [a["name"] for a in algorithms] == [a["name"] for a in raw["algorithms"]]
    for a in algorithms:
        prefix = a["name"].lower() + "."
        assert a["parameters"] == [p for p in raw["parameters"] if p["key"].startswith(prefix)]
    sd = next(a for a in algorithms if a["name"] == "SD")
    assert "sd.time_headway_s" in [p["key"] for p in sd["parameters"]]
    params = client.parameters()
    keys = [r["key"] for r in (params if isinstance(params, list) else params.to_dict("records"))]
    assert keys == [p["key"] for p in raw["parameters"]]


def test_a_bad_field_is_a_validation_error_naming_it(client: platoonlab.Client) -> None:
    with pytest.raises(platoonlab.ValidationError) as e:
        client.submit(
            algorithms=["SD"], mpr={"from": 0, "to": 1, "step": 0}, iterations=10,
            params={"sd.time_headway_s": -1},
        )
    err = e.value
    assert err.status == 400 and err.title == "Bad Request"
    assert err.field == "mpr.step"
    assert err.fields == ["mpr.step", "params.sd.time_headway_s"]
    assert "valid range" in err.detail
    assert "params.sd.time_headway_s" in str(err) and "POST http://127.0.0.1:" in str(err)
    with pytest.raises(platoonlab.ValidationError) as e2:
        client.submit(algorithms=["XX"], mpr=0.5, iterations=10)
    assert e2.value.field == "algorithms"
    with pytest.raises(ValueError, match="mpr"):
        client.submit(algorithms=["SD"], mpr="0:1", iterations=10)


def test_a_study_beyond_the_cost_limit_is_an_admission_error(client: platoonlab.Client) -> None:
    with pytest.raises(platoonlab.AdmissionError) as e:
        client.submit(
            algorithms=["SD"], mpr=[0.5], iterations=1000000,
            params={"time.dt_s": 0.001, "platoon.n_vehicles": 64},
        )
    err = e.value
    assert err.status == 422
    assert err.limit == "max_study_cost"
    assert err.allowed == client.limits()["max_study_cost"]
    assert err.predicted is not None and err.predicted > err.allowed
    assert "iterations" in (err.parameters or "")
    assert err.limits and err.limits[0]["limit"] == "max_study_cost"


def test_an_unknown_study_is_not_found(client: platoonlab.Client) -> None:
    with pytest.raises(platoonlab.NotFound) as e:
        client.study(987654)
    assert e.value.status == 404 and e.value.request_id


def test_an_idempotency_key_reused_for_another_request_is_a_conflict(
    client: platoonlab.Client,
) -> None:
    key = f"reuse-{time.time_ns()}"
    first = client.submit(algorithms="SD", mpr=0.5, iterations=5, idempotency_key=key)
    again = client.submit(algorithms="SD", mpr=0.5, iterations=5, idempotency_key=key)
    assert again.id == first.id and again.replayed and not first.replayed
    with pytest.raises(platoonlab.Conflict) as e:
        client.submit(algorithms="SD", mpr=0.5, iterations=6, idempotency_key=key)
    assert e.value.status == 422 and key in e.value.detail


def test_connection_refused_names_the_url() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    c = platoonlab.Client(f"http://127.0.0.1:{port}")
    start = time.monotonic()
    with pytest.raises(platoonlab.ConnectionFailed) as e:
        c.limits()
    assert time.monotonic() - start < 5
    assert f"http://127.0.0.1:{port}/api/v1/limits" in str(e.value)
    assert "refused" in str(e.value)
    assert isinstance(e.value, ConnectionError)


def test_tokens_with_auth_on(auth_server: Server, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("PLATOONLAB_TOKEN", raising=False)
    with pytest.raises(platoonlab.AuthError) as e:
        platoonlab.Client(auth_server.url).limits()
    assert e.value.status == 401
    with pytest.raises(platoonlab.AuthError):
        platoonlab.Client(auth_server.url, token="not-a-token").limits()
    alice = platoonlab.Client(auth_server.url, token=auth_server.tokens["alice"])
    assert alice.limits()["max_study_iterations"] == 2000
    # The token from the environment.
    monkeypatch.setenv("PLATOONLAB_TOKEN", auth_server.tokens["bob"])
    bob = platoonlab.Client(auth_server.url)
    study = alice.submit(algorithms="SD", mpr=[0.5], iterations=1000, name="alice's")
    assert study["owner"] == "alice"
    assert bob.study(study.id)["owner"] == "alice"  # anyone may read
    with pytest.raises(platoonlab.AuthError) as forbidden:
        bob.study(study.id).cancel()
    assert forbidden.value.status == 403 and "alice" in forbidden.value.detail


def test_a_quota_without_retry_after_is_raised_at_once(auth_server: Server) -> None:
    alice = platoonlab.Client(auth_server.url, token=auth_server.tokens["alice"])
    start = time.monotonic()
    with pytest.raises(platoonlab.QuotaError) as e:
        alice.submit(algorithms=["SD", "DB"], mpr=[0.5], iterations=1001)
    assert time.monotonic() - start < 2
    assert e.value.status == 429
    assert "2002" in e.value.detail and "2000" in e.value.detail


def test_studies_pages_through_every_matching_study(auth_server: Server) -> None:
    alice = platoonlab.Client(auth_server.url, token=auth_server.tokens["alice"])
    bob = platoonlab.Client(auth_server.url, token=auth_server.tokens["bob"])
    made = []
    for i in range(5):  # one at a time: at most 4 active studies per user
        made.append(alice.submit(algorithms="SD", mpr=0.5, iterations=3, name=f"page {i}")
                    .wait(progress=False, timeout=60).id)
    bob.submit(algorithms="SD", mpr=0.5, iterations=3, name="bob's").wait(progress=False, timeout=60)
    listed = [s.id for s in alice.studies(owner="alice", page_size=2)]
    everyone = [s["id"] for s in _get(f"{auth_server.url}/api/v1/studies?owner=alice&limit=100",
                                      auth_server.tokens["alice"])["studies"]]
    assert listed == everyone and len(listed) >= 5  # three pages or more of 2
    assert listed[:5] == made[::-1]  # newest first
    assert all(s["owner"] == "alice" for s in alice.studies(owner="alice", page_size=3))
    successful = [s.id for s in bob.studies(status="successful", page_size=1)]
    assert set(made) <= set(successful)
    assert all(s.status == "successful" for s in bob.studies(status="successful"))
    with pytest.raises(platoonlab.ValidationError) as e:
        list(alice.studies(status="finished"))
    assert e.value.field == "status"
