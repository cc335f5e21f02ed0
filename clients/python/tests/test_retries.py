"""Retries: a submit whose answer was lost on a dropped connection, and a
server answering 503 with Retry-After while its disk is full (the server's
fault VFS, PLATOONLAB_FAULT_FILE: docs/api.md "Testing storage faults").
Either way exactly one study is made; the wait is bounded."""

from __future__ import annotations

import json
import socket
import struct
import threading
import time
import urllib.request
from pathlib import Path
from typing import Iterator

import pytest

import platoonlab
from conftest import Server, run_cli


def _read_message(sock: socket.socket) -> bytes:
    """One whole HTTP request or answer (headers and Content-Length body)."""
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(65536)
        if not chunk:
            return data
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    length = 0
    for line in head.split(b"\r\n")[1:]:
        name, _, value = line.partition(b":")
        if name.strip().lower() == b"content-length":
            length = int(value.strip())
    while len(body) < length:
        chunk = sock.recv(65536)
        if not chunk:
            break
        body += chunk
    return head + b"\r\n\r\n" + body


class DroppingProxy:
    """A TCP proxy in front of the server. The first `drops` connections that
    carry a POST have their request delivered to the server and the answer
    read, then the client's connection is reset without the answer; every
    other connection is passed through."""

    def __init__(self, target_port: int, drops: int = 1) -> None:
        self.target_port = target_port
        self.drops = drops
        self.posts = 0
        self.listener = socket.socket()
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(16)
        self.port = self.listener.getsockname()[1]
        self.closed = False
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while not self.closed:
            try:
                conn, _ = self.listener.accept()
            except OSError:
                return
            threading.Thread(target=self._serve, args=(conn,), daemon=True).start()

    def _serve(self, client: socket.socket) -> None:
        upstream = socket.create_connection(("127.0.0.1", self.target_port))
        try:
            while True:
                request = _read_message(client)
                if not request:
                    return
                upstream.sendall(request)
                if request.startswith(b"POST "):
                    self.posts += 1
                    if self.posts <= self.drops:
                        upstream.settimeout(30)
                        answer = upstream.recv(65536)  # the server did the work
                        assert answer.startswith(b"HTTP/1.1 ")
                        client.setsockopt(
                            socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0)
                        )
                        return  # closed with a reset, the answer never sent
                answer = _read_message(upstream)
                client.sendall(answer)
        except OSError:
            return
        finally:
            client.close()
            upstream.close()

    def close(self) -> None:
        self.closed = True
        self.listener.close()


def _studies_named(server: Server, name: str) -> list[dict]:
    with urllib.request.urlopen(f"{server.url}/api/v1/studies?limit=100") as r:
        return [s for s in json.loads(r.read())["studies"] if s["name"] == name]


def test_a_submit_retried_after_a_dropped_connection_makes_one_study(server: Server) -> None:
    proxy = DroppingProxy(int(server.url.rsplit(":", 1)[1]), drops=1)
    try:
        c = platoonlab.Client(f"http://127.0.0.1:{proxy.port}")
        name = f"dropped-{time.time_ns()}"
        study = c.submit(algorithms="SD", mpr=0.5, iterations=10, name=name)
        assert proxy.posts == 2, "the first answer was dropped, the request sent again"
        assert study.replayed, "the retry found the study the first attempt made"
        made = _studies_named(server, name)
        assert [s["id"] for s in made] == [study.id]
        assert study.wait(progress=False, timeout=60).status == "successful"
    finally:
        proxy.close()


def test_a_submit_dropped_every_time_gives_up_naming_the_url(server: Server) -> None:
    proxy = DroppingProxy(int(server.url.rsplit(":", 1)[1]), drops=100)
    try:
        c = platoonlab.Client(f"http://127.0.0.1:{proxy.port}", retry_for=30)
        name = f"dropped-always-{time.time_ns()}"
        with pytest.raises(platoonlab.ConnectionFailed) as e:
            c.submit(algorithms="SD", mpr=0.5, iterations=10, name=name)
        assert f"http://127.0.0.1:{proxy.port}/api/v1/studies" in str(e.value)
        assert 2 <= proxy.posts <= 12
        assert len(_studies_named(server, name)) == 1
    finally:
        proxy.close()


@pytest.fixture(scope="module")
def faulty(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Server, Path]]:
    fault = tmp_path_factory.mktemp("fault") / "fault"
    s = Server("--auth", "off", env={"PLATOONLAB_FAULT_FILE": str(fault)})
    yield s, fault
    fault.unlink(missing_ok=True)
    s.close()


def test_503_with_retry_after_is_retried_until_the_fault_passes(
    faulty: tuple[Server, Path],
) -> None:
    server, fault = faulty
    fault.write_text("xWrite FULL\n")
    with urllib.request.urlopen(f"{server.url}/api/v1/studies") as r:
        assert r.status == 200  # reads go on
    c = platoonlab.Client(server.url, retry_for=40)
    result: dict = {}

    def submit() -> None:
        try:
            result["study"] = c.submit(algorithms="SD", mpr=0.5, iterations=10, name="after the fault")
        except Exception as e:  # handed to the test below
            result["error"] = e

    start = time.monotonic()
    t = threading.Thread(target=submit)
    t.start()
    time.sleep(3)
    assert t.is_alive(), f"the submit should still be retrying: {result}"
    fault.unlink()
    t.join(60)
    assert "error" not in result, result.get("error")
    elapsed = time.monotonic() - start
    assert elapsed >= 3
    study = result["study"]
    assert [s["id"] for s in _studies_named(server, "after the fault")] == [study.id]
    assert study.wait(progress=False, timeout=60).status == "successful"


def test_503_past_the_retry_time_is_raised(faulty: tuple[Server, Path]) -> None:
    server, fault = faulty
    fault.write_text("xWrite FULL\n")
    try:
        c = platoonlab.Client(server.url, retry_for=3)
        start = time.monotonic()
        with pytest.raises(platoonlab.ServiceUnavailable) as e:
            c.submit(algorithms="SD", mpr=0.5, iterations=10, name="never")
        elapsed = time.monotonic() - start
        assert 1.5 <= elapsed < 10, elapsed
        assert e.value.status == 503 and "full" in e.value.detail
    finally:
        fault.unlink()
    assert _studies_named(server, "never") == []


def test_wait_outlives_a_server_restart(tmp_path: Path) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = Server("--auth", "off", port=port)
    try:
        c = platoonlab.Client(server.url, retry_for=60)
        study = c.submit(algorithms="SD", mpr=[0.2, 0.8], iterations=3000, name="restarted")
        end = time.monotonic() + 60
        while study.refresh().iterations_done == 0:  # some chunks committed
            assert time.monotonic() < end, "the study did not start"
            time.sleep(0.05)
        if study.finished:
            pytest.skip("the study finished before the kill (a very fast machine)")
        server.kill9()
        result: dict = {}

        def wait() -> None:
            try:
                result["study"] = study.wait(progress=False, timeout=120)
            except Exception as e:  # handed to the test below
                result["error"] = e

        t = threading.Thread(target=wait)
        t.start()
        time.sleep(1.0)  # wait() meets a refused connection meanwhile
        server.start()
        t.join(150)
        assert "error" not in result, result.get("error")
        assert result["study"].status == "successful"
        # The resumed study's summary is the uninterrupted run's.
        out = tmp_path / "cli.json"
        run_cli("run", "--algorithms", "SD", "--mpr", "0.2,0.8", "--iterations", "3000",
                "--json", str(out))
        assert study.summary() == json.loads(out.read_text())
    finally:
        server.close()
