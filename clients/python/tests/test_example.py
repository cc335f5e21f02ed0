"""The worked example (examples/paper_figure.py) and the README's three lines
of Python, run headless against the test server; the venv install of the
README, offline."""

from __future__ import annotations

import csv
import math
import os
import re
import shutil
import statistics
import subprocess
from pathlib import Path

import pytest

import platoonlab
from conftest import CLIENT_DIR, NO_PANDAS, REPO, Server, python
from helpers import rows

needs_plotting = pytest.mark.skipif(
    NO_PANDAS, reason="the example and the README's lines draw with pandas and matplotlib"
)

PNG = b"\x89PNG\r\n\x1a\n"


def _env(server: Server, tmp: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    env.update(
        PLATOONLAB_URL=server.url,
        MPLBACKEND="Agg",
        PYTHONPATH=str(CLIENT_DIR / "src"),
        PYTHONDONTWRITEBYTECODE="1",
        MPLCONFIGDIR=str(tmp / "matplotlib"),
    )
    return env


@needs_plotting
def test_paper_figure_example(server: Server, tmp_path: Path) -> None:
    out = tmp_path / "fig"
    proc = subprocess.run(
        [python(), str(CLIENT_DIR / "examples" / "paper_figure.py"), "--algorithms", "SD,DB,SMC",
         "--mpr", "0:1:0.2", "--iterations", "60", "--seed", "5", "--compare", "SD,DB",
         "--out", str(out)],
        capture_output=True, text=True, env=_env(server, tmp_path), timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    for name in ("crash_rate_vs_mpr.png", "paired_SD_vs_DB.png"):
        data = (out / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000, name
    m = re.search(r"^study (\d+): SD - DB", proc.stdout, re.M)
    assert m, proc.stdout
    study = platoonlab.Client(server.url).study(int(m.group(1)))
    # The paired comparison, recomputed here from the records.
    followers = study["config"]["platoon.n_vehicles"] - 1
    by = {(r["algorithm"], r["mpr"], r["iteration"]): r for r in rows(study.iterations())}
    with open(out / "paired_SD_vs_DB.csv") as f:
        table = list(csv.DictReader(f))
    assert [float(r["mpr"]) for r in table] == study["mpr"]
    for r in table:
        mpr = float(r["mpr"])
        d = [
            (by[("SD", mpr, j)]["crashes"] - by[("DB", mpr, j)]["crashes"]) / followers
            for j in range(60)
        ]
        assert by[("SD", mpr, 7)]["stream_seed"] == by[("DB", mpr, 7)]["stream_seed"]
        assert int(r["n"]) == 60
        assert math.isclose(float(r["difference"]), statistics.fmean(d), abs_tol=1e-12)
        half = 1.96 * statistics.stdev(d) / math.sqrt(60)
        assert math.isclose(float(r["ci95_hi"]) - float(r["ci95_lo"]), 2 * half, abs_tol=1e-12)
    # MPR 0: every car is an HV, the algorithms do not matter: no difference.
    assert float(table[0]["difference"]) == 0 and float(table[0]["ci95_hi"]) == 0


def _readme_python() -> str:
    """The README's Python lines after the quick start."""
    text = (REPO / "README.md").read_text()
    start = text.index("## Quick start")
    m = re.search(r"```python\n(.*?)```", text[start:], re.S)
    assert m, "the README shows Python after the quick start"
    return m.group(1)


@needs_plotting
def test_readme_lines_submit_a_study_and_plot_it(server: Server, tmp_path: Path) -> None:
    code = _readme_python()
    lines = [line for line in code.splitlines() if line.strip()]
    assert len(lines) == 3, lines
    assert "http://127.0.0.1:8080" in code and "iterations=1000" in code
    code = code.replace("http://127.0.0.1:8080", server.url).replace("iterations=1000", "iterations=20")
    png = tmp_path / "readme.png"
    script = code + f"\nimport matplotlib.pyplot as plt\nplt.gcf().savefig({str(png)!r})\n"
    proc = subprocess.run([python(), "-c", script], capture_output=True, text=True,
                          env=_env(server, tmp_path), timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes().startswith(PNG)


@pytest.mark.skipif(NO_PANDAS, reason="the install does not depend on pandas: run once")
def test_venv_install_works_offline(server: Server, tmp_path: Path) -> None:
    # A copy, so that the build leaves nothing in the source tree.
    src = tmp_path / "python"
    shutil.copytree(CLIENT_DIR, src, ignore=shutil.ignore_patterns("__pycache__", "build", "*.egg-info"))
    env_dir = tmp_path / "env"
    offline = {
        **{k: v for k, v in os.environ.items() if not k.startswith("PIP_")},
        "PIP_NO_INDEX": "1",  # nothing may come from an index
        "PIP_DISABLE_PIP_VERSION_CHECK": "1",
        "http_proxy": "http://127.0.0.1:9", "https_proxy": "http://127.0.0.1:9",
        "PYTHONDONTWRITEBYTECODE": "1",
    }
    offline.pop("PYTHONPATH", None)
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(env_dir)],
                   check=True, env=offline, timeout=120)
    proc = subprocess.run([str(env_dir / "bin" / "pip"), "install", "--no-build-isolation", str(src)],
                          capture_output=True, text=True, env=offline, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    check = (
        "import sys, pathlib, platoonlab\n"
        "f = pathlib.Path(platoonlab.__file__)\n"
        "assert f.is_relative_to(sys.prefix), f\n"
        "assert (f.parent / 'py.typed').exists()\n"
        f"print(platoonlab.Client({server.url!r}).limits()['max_study_iterations'])\n"
    )
    run = subprocess.run([str(env_dir / "bin" / "python"), "-c", check], capture_output=True,
                         text=True, env=offline, cwd=tmp_path, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == str(platoonlab.Client(server.url).limits()["max_study_iterations"])
