#!/usr/bin/python3
"""Plots bench/compare_lammps.sh's runs: ns per directed bond-step of LAMMPS, pdlee's LAMMPS-
compatible mode and pdlee's own mode at 1 and 2 threads/ranks (medians, with each run as a dot),
each code's 2-against-1 speed-up (medians as bars, the fastest runs as diamonds) with the issue's
targets, and the peak RSS of the one-thread runs.

    bench/plot_compare.py RUNS.csv OUT.png

RUNS.csv columns: problem, code (lammps|compat|own), threads, ns_per_bond_step, peak_rss_kb.
Needs Debian's python3-matplotlib (/usr/bin/python3).
"""
import csv
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CODES = [("lammps", "LAMMPS peri/pmb", "#7f7f7f"), ("compat", "pdlee, LAMMPS-compatible", "#1f77b4"),
         ("own", "pdlee, own mode", "#d62728")]


def main(path, out):
    runs = {}
    problems = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["problem"], row["code"], int(row["threads"]))
            runs.setdefault(key, []).append((float(row["ns_per_bond_step"]), float(row["peak_rss_kb"])))
            if row["problem"] not in problems:
                problems.append(row["problem"])
    med = {k: statistics.median(v[0] for v in vals) for k, vals in runs.items()}
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6), gridspec_kw={"width_ratios": [2.2, 1.2, 1.2]})
    # ns per bond-step, grouped by problem and thread count
    width = 0.13
    for ci, (code, label, colour) in enumerate(CODES):
        for ti, threads in enumerate((1, 2)):
            xs, ys = [], []
            for pi, p in enumerate(problems):
                x = pi + (ci - 1) * 2 * width + (ti - 0.5) * width
                if (p, code, threads) not in med:
                    continue
                xs.append(x)
                ys.append(med[(p, code, threads)])
                ax[0].scatter([x] * len(runs[(p, code, threads)]), [v[0] for v in runs[(p, code, threads)]], s=6, color="k", zorder=3)
            ax[0].bar(xs, ys, width, color=colour, alpha=1.0 if threads == 1 else 0.55,
                      label=f"{label}, {threads} thread{'s' if threads > 1 else ''}" if code != "lammps" else f"{label}, {threads} rank{'s' if threads > 1 else ''}")
    for pi, p in enumerate(problems):
        for threads in (1, 2):
            if (p, "lammps", threads) in med and (p, "own", threads) in med:
                r = med[(p, "lammps", threads)] / med[(p, "own", threads)]
                x = pi + 2 * width + (threads - 1.5) * width
                ax[0].annotate(f"{r:.0f}x", (x, med[(p, "own", threads)]), textcoords="offset points", xytext=(0, 3),
                               ha="center", fontsize=7, color="#d62728")
    ax[0].set_yscale("log")
    ax[0].set_ylim(top=max(med.values()) * 8)  # (room for the legend)
    ax[0].set_xticks(range(len(problems)), [f"{p} particles" for p in problems])
    ax[0].set_ylabel("ns per directed bond-step (median)")
    ax[0].set_title("Throughput on the same problem (lower is faster)")
    ax[0].legend(fontsize=7, ncol=2, loc="upper right")
    ax[0].grid(axis="y", which="both", alpha=0.3)
    # 2 threads against 1
    for ci, (code, label, colour) in enumerate(CODES):
        xs, ys = [], []
        for pi, p in enumerate(problems):
            if (p, code, 1) in med and (p, code, 2) in med:
                xs.append(pi + (ci - 1) * 0.25)
                ys.append(med[(p, code, 1)] / med[(p, code, 2)])
        ax[1].bar(xs, ys, 0.25, color=colour, label=label)
        # the fastest runs' ratio: on a shared machine interference only slows a run down
        fast = [min(v[0] for v in runs[(p, code, 1)]) / min(v[0] for v in runs[(p, code, 2)])
                for p in problems if (p, code, 1) in runs and (p, code, 2) in runs]
        ax[1].scatter(xs, fast, marker="D", s=22, color="white", edgecolors="k", zorder=3,
                      label="fastest runs" if ci == 0 else None)
    ax[1].axhline(2.0, color="k", lw=0.8, ls=":")
    for pi, p in enumerate(problems):
        target = 1.6 if pi == 0 else 1.8
        ax[1].plot([pi - 0.45, pi + 0.45], [target, target], color="k", lw=1.2)
    ax[1].set_xticks(range(len(problems)), problems)
    ax[1].set_ylim(1.0, max([2.2] + [b.get_height() + 0.1 for b in ax[1].patches]))
    ax[1].set_ylabel("speed-up, 2 threads/ranks against 1 (bars: medians)")
    ax[1].legend(fontsize=7, loc="lower right")
    ax[1].set_title("Two cores (black: issue 5 targets)")
    ax[1].grid(axis="y", alpha=0.3)
    # peak RSS of the one-thread runs
    for ci, (code, label, colour) in enumerate(CODES):
        xs, ys = [], []
        for pi, p in enumerate(problems):
            if (p, code, 1) in runs:
                xs.append(pi + (ci - 1) * 0.25)
                ys.append(statistics.median(v[1] for v in runs[(p, code, 1)]) / 1024)
        ax[2].bar(xs, ys, 0.25, color=colour, label=label)
        if code == "own":
            for x, y in zip(xs, ys):
                p = problems[round(x - (ci - 1) * 0.25)]
                l = statistics.median(v[1] for v in runs[(p, "lammps", 1)]) / 1024
                ax[2].annotate(f"{y / l:.2f}", (x, y), textcoords="offset points", xytext=(0, 3), ha="center", fontsize=7, color="#d62728")
    ax[2].set_xticks(range(len(problems)), problems)
    ax[2].set_ylabel("peak RSS, 1 thread/rank (MB)")
    ax[2].set_title("Memory (red: share of LAMMPS's)")
    ax[2].grid(axis="y", alpha=0.3)
    fig.suptitle("pdlee against LAMMPS on LAMMPS's in.peri.pmb (bench/compare_lammps.sh, this 2-core machine)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
