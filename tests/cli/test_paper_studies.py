#!/usr/bin/python3
"""The paper's studies at a coarse spacing (`pdlee study --scale`), with the replication set: each
asserts the trends of section 5 that pdlee reproduces (docs/studies.md says which the paper states
and pdlee does not, and why). One study per invocation, each well under a minute on 2 cores.

usage: test_paper_studies.py PDLEE SRC STUDY     (STUDY: s5_2_velocity, s5_3_size, s5_4_angle, s5_4_3_position)
"""
import csv, os, subprocess, sys, tempfile

sys.path.insert(0, os.path.dirname(__file__))
from checks import check  # noqa: E402

PDLEE, SRC, STUDY = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]), sys.argv[3]
FILE = os.path.join(SRC, "scenarios", "studies", STUDY + ".yaml")

# What each quick study runs: --scale, the cases (--only), the simulated time (the grain has left by
# then: 2 mm at 70 m/s touches from 0.7 to 9.5 us at 0.5 mm, shorter on the coarser lattice).
RUNS = {
    "s5_2_velocity": ["--scale", "2", "--only", "set=replication", "--set", "time.end=12 us"],
    "s5_3_size": ["--scale", "2", "--only", "set=replication", "--only", "size=1,2,5", "--set", "time.end=20 us"],
    "s5_4_angle": ["--scale", "2", "--only", "set=replication", "--only", "angle=30,90", "--set", "time.end=12 us"],
    "s5_4_3_position": ["--scale", "2", "--only", "set=replication", "--only", "angle=30,90", "--set", "time.end=12 us"],
}


def table(out):
    with open(os.path.join(out, "study.csv")) as f:
        return list(csv.DictReader(f))


def series(rows, x, y, **fixed):
    """(x label, y) in the study's order, for the rows whose axes have the fixed labels."""
    return [(r[x], float(r[y])) for r in rows if all(r[k] == v for k, v in fixed.items())]


def increasing(pts, what, strict=True):
    ys = [y for _, y in pts]
    ok = all(b > a for a, b in zip(ys, ys[1:])) if strict else all(b >= a for a, b in zip(ys, ys[1:]))
    check(ok, what + (" (strictly)" if strict else ""), ", ".join(f"{x}: {y:.4g}" for x, y in pts))


with tempfile.TemporaryDirectory() as d:
    out = os.path.join(d, "out")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    # (no pictures, and the stress and force peaks of the rows, 20 steps apart in contact: a third
    # less work than every step's)
    # (a fixed end: shorter than the settle window, the studies' own stop_when: settled cannot apply)
    # (two cases at a time on one thread each: under `ctest -j2` a case on two threads waits at every
    # step's barriers for a core the other test holds, ten times slower)
    p = subprocess.run([PDLEE, "study", FILE, "-o", out, "--jobs", "2", "--threads", "1", "--no-report", "--no-images",
                        "--set", "metrics.peaks=rows",
                        "--set", "time.stop_when=end",
                        *RUNS[STUDY]], capture_output=True, text=True,
                       timeout=600, env=env)
    check(p.returncode == 0, f"{STUDY} runs at a coarse spacing", p.stdout + p.stderr)
    rows = table(out)
    check(all(r["status"] == "completed" for r in rows), "every case completed")
    print("\n".join(f"  {r['case']}: {float(r['mass_removed']) * 1e6:.4g} mg, {r['damaged_particles']} damaged, "
                    f"peak force {float(r['peak_force_per_particle']):.4g} N, {r['wall_seconds']} s" for r in rows))

    if STUDY == "s5_2_velocity":  # section 5.2, Figs. 16-17
        increasing(series(rows, "speed", "mass_removed"), "mass loss rises with velocity (Fig. 16a)")
        increasing(series(rows, "speed", "damaged_particles"), "damage spreads with velocity (Fig. 15)")
        increasing(series(rows, "speed", "mean_displacement_free"), "mean displacement rises with velocity (Fig. 16b)")
        increasing(series(rows, "speed", "peak_force_per_particle"), "max force per particle rises with velocity (Fig. 17b)")

    if STUDY == "s5_3_size":  # section 5.3, Figs. 19-20
        increasing(series(rows, "size", "mass_removed"), "mass loss rises with size (Fig. 19a)")
        increasing(series(rows, "size", "mean_displacement_free"), "mean displacement rises with size (Fig. 19b)")
        increasing(series(rows, "size", "peak_force_per_particle"), "max force per particle rises with size (Fig. 20b)")
        increasing(series(rows, "size", "peak_contact_force"), "the grain's impact force rises with size")

    if STUDY == "s5_4_angle":  # sections 5.4.1-5.4.2, Figs. 23-24
        for line in ("across", "along"):
            increasing(series(rows, "angle", "mass_removed", line=line),
                       f"near-normal impacts erode most, line {line} (Fig. 23a)")
            increasing(series(rows, "angle", "peak_force_per_particle", line=line),
                       f"max force per particle rises with the angle, line {line} (Fig. 24b)")
        m = {(r["angle"], r["line"]): float(r["mass_removed"]) for r in rows}
        check(m[("90", "across")] == m[("90", "along")], "at 90 deg the two lines are the same impact",
              f"{m[('90', 'across')]} vs {m[('90', 'along')]}")
        lo, hi = sorted([m[("30", "across")], m[("30", "along")]])
        check(hi <= 1.5 * lo, "the two lines give similar mass loss at 30 deg (within 50%)", f"{lo} {hi}")

    if STUDY == "s5_4_3_position":  # section 5.4.3, Figs. 26-27
        m = {(r["angle"], r["position"]): float(r["mass_removed"]) for r in rows}
        for a in ("30", "90"):
            check(m[(a, "side")] > 0 and m[(a, "apex")] > 0, f"both positions erode at {a} deg", str(m))
        lo, hi = sorted([m[("30", "apex")], m[("30", "side")]])
        check(hi > 1.25 * lo, "for D = 2 mm the position matters: apex and side differ by more than 25% at 30 deg",
              f"apex {m[('30', 'apex')]}, side {m[('30', 'side')]}")
        increasing([(a, m[(a, "apex")]) for a in ("30", "90")], "on the apex, near-normal impacts erode most")

print(f"{STUDY}: all checks passed")
