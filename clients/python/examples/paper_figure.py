#!/usr/bin/env python3
"""The paper's crash rate against MPR, and a paired comparison of two
algorithms, from one study on a PlatoonLab server.

    python3 clients/python/examples/paper_figure.py --url http://127.0.0.1:8080 --out fig/
    python3 clients/python/examples/paper_figure.py --study 7 --compare SD,TKED --out fig/

Submits the paper's design (DB, SD, SMC, TKED x MPR 0:1:0.1; or reads study
--study), waits for it, and writes into --out:

* crash_rate_vs_mpr.png: each algorithm's crash rate (crashes / (iterations x
  followers), the paper's "average crash rate") with its 95 % interval, from
  the summary's points;
* paired_A_vs_B.csv and .png: at every MPR, the difference of the two
  algorithms' crash rates estimated from the per-iteration records, paired by
  iteration (iteration j is the same platoon for every algorithm: the same
  stream seed), with its 95 % interval and p-value, beside the half-width an
  unpaired comparison of the same records would have.

Needs pandas and matplotlib (Debian: python3-pandas, python3-matplotlib).
docs/python.md walks through it.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

import platoonlab  # noqa: E402


def paired_comparison(iterations: pd.DataFrame, a: str, b: str, followers: int) -> pd.DataFrame:
    """Per MPR: the crash rates of `a` and `b` and their paired difference.

    Each iteration's crash rate is its crashes / followers; the difference is
    taken iteration by iteration (both algorithms ran the same platoons), so
    its spread is that of the differences, not of the two samples.
    """
    rate = iterations.assign(rate=iterations["crashes"] / followers)
    wide = rate.pivot_table(index=["mpr", "iteration"], columns="algorithm",
                            values=["rate", "stream_seed"], aggfunc="first")
    seeds = wide["stream_seed"]
    if not (seeds[a] == seeds[b]).all():
        raise SystemExit(f"{a} and {b} did not run the same platoons (stream seeds differ)")
    rows = []
    for mpr, group in wide["rate"].groupby(level="mpr"):
        ra, rb = group[a], group[b]
        d = ra - rb
        n = len(d)
        mean = d.mean()
        se = d.std(ddof=1) / math.sqrt(n) if n > 1 else math.nan
        se_unpaired = math.sqrt(ra.var(ddof=1) / n + rb.var(ddof=1) / n) if n > 1 else math.nan
        if se > 0:
            p = math.erfc(abs(mean / se) / math.sqrt(2))
        else:
            p = 1.0 if mean == 0 else 0.0
        rows.append({
            "mpr": mpr, "n": n, f"crash_rate_{a}": ra.mean(), f"crash_rate_{b}": rb.mean(),
            "difference": mean, "ci95_lo": mean - 1.96 * se, "ci95_hi": mean + 1.96 * se,
            "p": p, "unpaired_ci95_halfwidth": 1.96 * se_unpaired,
        })
    return pd.DataFrame(rows)


def crash_rate_figure(points: pd.DataFrame, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for algorithm, p in points.groupby("algorithm", sort=False):
        p = p.sort_values("mpr")
        line, = ax.plot(p["mpr"], p["crash_rate"], marker="o", ms=3, label=algorithm)
        ax.fill_between(p["mpr"], p["crash_rate_ci95.lo"], p["crash_rate_ci95.hi"],
                        color=line.get_color(), alpha=0.2, lw=0)
    ax.set_xlabel("market penetration rate of ICVs (MPR)")
    ax.set_ylabel("average crash rate")
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(title="algorithm")
    ax.set_title("Crash rate against MPR (95 % intervals)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def paired_figure(paired: pd.DataFrame, a: str, b: str, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.axhline(0, color="0.5", lw=0.8)
    ax.errorbar(paired["mpr"], paired["difference"],
                yerr=[paired["difference"] - paired["ci95_lo"], paired["ci95_hi"] - paired["difference"]],
                fmt="o", capsize=3, label="paired 95 % interval")
    ax.errorbar(paired["mpr"] + 0.012, paired["difference"], yerr=paired["unpaired_ci95_halfwidth"],
                fmt="none", ecolor="0.6", capsize=2, label="unpaired, same records")
    ax.set_xlabel("MPR")
    ax.set_ylabel(f"crash rate {a} - {b}")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", default=None, help="the server (default PLATOONLAB_URL or http://127.0.0.1:8080)")
    ap.add_argument("--study", type=int, help="use this study instead of submitting one")
    ap.add_argument("--algorithms", default="DB,SD,SMC,TKED")
    ap.add_argument("--mpr", default="0:1:0.1")
    ap.add_argument("--iterations", type=int, default=1000, help="per (algorithm, MPR) point")
    ap.add_argument("--seed", type=int, default=42)
    ap.add_argument("--compare", default="SD,DB", help="the two algorithms to compare, A,B (A - B)")
    ap.add_argument("--out", type=Path, default=Path("."))
    args = ap.parse_args(argv)

    client = platoonlab.Client(args.url)
    if args.study is not None:
        study = client.study(args.study)
    else:
        study = client.submit(algorithms=args.algorithms, mpr=args.mpr,
                              iterations=args.iterations, seed=args.seed, name="paper figure")
        print(f"submitted study {study.id}", file=sys.stderr)
    study.wait()

    args.out.mkdir(parents=True, exist_ok=True)
    summary = study.summary()
    points = study.points(summary)
    crash_rate_figure(points, args.out / "crash_rate_vs_mpr.png")

    a, b = [x.strip() for x in args.compare.split(",")]
    for x in (a, b):
        if x not in study["algorithms"]:
            raise SystemExit(f"--compare: study {study.id} has no {x} (it has {','.join(study['algorithms'])})")
    followers = int(summary["config"]["platoon.n_vehicles"]) - 1
    records = study.iterations()
    records = records[records["algorithm"].isin([a, b])]
    paired = paired_comparison(records, a, b, followers)
    stem = f"paired_{a}_vs_{b}"
    paired.to_csv(args.out / f"{stem}.csv", index=False, float_format="%.17g")
    paired_figure(paired, a, b, args.out / f"{stem}.png")

    with pd.option_context("display.width", 120, "display.float_format", "{:.4f}".format):
        print(f"study {study.id}: {a} - {b}, crash rate, paired by iteration")
        print(paired.to_string(index=False))
    halfwidth = (paired["ci95_hi"] - paired["ci95_lo"]) / 2
    resolved = halfwidth > 0
    if resolved.any():
        narrower = (paired["unpaired_ci95_halfwidth"][resolved] / halfwidth[resolved]).median()
        print(f"the paired interval is {narrower:.1f}x narrower than the unpaired one (median over MPRs)")
    print(f"wrote {args.out / 'crash_rate_vs_mpr.png'}, {args.out / (stem + '.csv')}, {args.out / (stem + '.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
