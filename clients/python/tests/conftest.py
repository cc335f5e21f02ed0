"""Real `platoonlab serve` processes for the client's tests.

The binary is $PLATOONLAB_BINARY (ctest passes the one the build made), else
build/platoonlab of the repository. Each server gets a free loopback port
(``--listen 127.0.0.1:0``, the port read from its "dashboard at" line), a
database in a temporary directory, and is stopped with SIGTERM at the end.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Iterator, Optional

import pytest

REPO = Path(__file__).resolve().parents[3]
CLIENT_DIR = REPO / "clients" / "python"

NO_PANDAS = os.environ.get("PLATOONLAB_NO_PANDAS", "").strip() not in ("", "0")


def binary() -> str:
    path = os.environ.get("PLATOONLAB_BINARY") or str(REPO / "build" / "platoonlab")
    if not os.access(path, os.X_OK):
        pytest.fail(f"no platoonlab binary at {path} (build it, or set PLATOONLAB_BINARY)")
    return path


def run_cli(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    """The CLI with ``args``; its stdout and stderr as text."""
    proc = subprocess.run(
        [binary(), *args], capture_output=True, text=True, timeout=300
    )
    if check and proc.returncode != 0:
        raise AssertionError(
            f"platoonlab {' '.join(args)} exited {proc.returncode}: {proc.stderr}"
        )
    return proc


class Server:
    """One ``platoonlab serve`` on 127.0.0.1 with its own database."""

    def __init__(
        self,
        *args: str,
        env: Optional[dict[str, str]] = None,
        users: tuple[str, ...] = (),
        port: int = 0,
    ) -> None:
        self.dir = Path(tempfile.mkdtemp(prefix="platoonlab-py-"))
        self.db = str(self.dir / "t.sqlite")
        self.tokens: dict[str, str] = {}
        for user in users:
            out = run_cli("token", "create", "--db", self.db, "--user", user).stdout
            self.tokens[user] = out.strip().splitlines()[-1].strip()
        self.args = list(args)
        self.port = port
        self.env = {**os.environ, **(env or {})}
        self.proc: Optional[subprocess.Popen[str]] = None
        self.url = ""
        self.start()

    def start(self) -> None:
        argv = [binary(), "serve", "--listen", f"127.0.0.1:{self.port}", "--db", self.db]
        if "--workers" not in self.args:
            argv += ["--workers", "2"]
        argv += self.args
        self.log = open(self.dir / "server.log", "a")
        self.proc = subprocess.Popen(
            argv, stdout=subprocess.PIPE, stderr=self.log, text=True, env=self.env
        )
        found: list[str] = []

        def read() -> None:
            assert self.proc is not None and self.proc.stdout is not None
            for line in self.proc.stdout:
                m = re.search(r"dashboard at (http://127\.0\.0\.1:\d+)/", line)
                if m and not found:
                    found.append(m.group(1))

        threading.Thread(target=read, daemon=True).start()
        end = time.monotonic() + 60
        while not found:
            if self.proc.poll() is not None:
                raise RuntimeError(f"platoonlab serve exited {self.proc.returncode}: {self.log_text()}")
            if time.monotonic() > end:
                raise RuntimeError("platoonlab serve printed no address in 60 s")
            time.sleep(0.02)
        self.url = found[0]

    def kill9(self) -> None:
        assert self.proc is not None
        self.proc.kill()
        self.proc.wait()
        self.log.close()

    def log_text(self) -> str:
        try:
            return (self.dir / "server.log").read_text()[-4000:]
        except OSError:
            return ""

    def stop(self) -> None:
        if self.log.closed:
            return
        if self.proc is not None and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()

    def close(self) -> None:
        self.stop()
        for p in sorted(self.dir.rglob("*"), reverse=True):
            p.unlink() if p.is_file() else p.rmdir()
        self.dir.rmdir()


@pytest.fixture(scope="session")
def server() -> Iterator[Server]:
    """Auth off (loopback): everyone is the local admin."""
    s = Server("--auth", "off")
    yield s
    s.close()


@pytest.fixture(scope="session")
def auth_server() -> Iterator[Server]:
    """Auth on, tokens for alice and bob; at most 2000 iterations per study."""
    s = Server("--auth", "on", "--max-study-iterations", "2000", users=("alice", "bob"))
    yield s
    s.close()


@pytest.fixture()
def client(server: Server):  # type: ignore[no-untyped-def]
    import platoonlab

    c = platoonlab.Client(server.url)
    yield c
    c.close()


def python() -> str:
    """The interpreter running the tests (/usr/bin/python3 under ctest)."""
    return sys.executable


# One study and its twin on the command line: the same algorithms, MPRs,
# iterations, seed and parameter.
TWIN = dict(
    algorithms=["SD", "DB", "SMC"],
    mpr="0:1:0.25",
    iterations=40,
    seed=11,
    params={"sd.time_headway_s": 1.2},
)
TWIN_CLI = [
    "run", "--algorithms", "SD,DB,SMC", "--mpr", "0:1:0.25", "--iterations", "40",
    "--seed", "11", "--set", "sd.time_headway_s=1.2",
]


class Twin:
    def __init__(self, study, json_path: Path, db_path: Path) -> None:  # type: ignore[no-untyped-def]
        self.study = study
        self.json_path = json_path
        self.db_path = db_path


@pytest.fixture(scope="session")
def twin(server: Server, tmp_path_factory: pytest.TempPathFactory) -> Twin:
    import platoonlab

    out = tmp_path_factory.mktemp("cli")
    json_path, db_path = out / "summary.json", out / "records.sqlite"
    run_cli(*TWIN_CLI, "--threads", "1", "--json", str(json_path), "--db", str(db_path))
    study = platoonlab.Client(server.url).submit(name="twin", **TWIN).wait(progress=False, timeout=120)
    return Twin(study, json_path, db_path)
