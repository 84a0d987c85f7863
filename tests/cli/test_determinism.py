#!/usr/bin/python3
"""Thread-count determinism (ctest: cli.thread_determinism).

usage: test_determinism.py PDLEE_BINARY PROJECT_SOURCE_DIR

Runs the fracturing fixture tests/fixtures/good/fracture_plate.yaml with --threads 1, 2 and 3
and --state, and checks that the three final binary states (displacements, velocities, bond
states) have the same SHA-256, that bonds did break, and that summary.json's metrics,
energies, derived values and counts are identical, as are the timeseries.csv files.
Prints each check; exits non-zero on the first failure.
"""
import hashlib
import json
import os
import subprocess
import sys
import tempfile

from checks import check
import time

PDLEE = os.path.abspath(sys.argv[1]) if len(sys.argv) == 3 else sys.exit(__doc__)
SRC = os.path.abspath(sys.argv[2])
FIXTURE = os.path.join(SRC, "tests", "fixtures", "good", "fracture_plate.yaml")
THREADS = [1, 2, 3]

# Passive OpenMP waiting: on a loaded machine (ctest -j, 2 cores) spinning threads slow a
# multi-threaded run ten-fold. Results do not depend on it.
os.environ.setdefault("OMP_WAIT_POLICY", "passive")




def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def main():
    check(os.path.isfile(FIXTURE), f"fixture {FIXTURE} exists")
    runs = {}
    with tempfile.TemporaryDirectory(prefix="pdlee_det_") as tmp:
        for n in THREADS:
            out = os.path.join(tmp, f"t{n}")
            state = os.path.join(tmp, f"t{n}.state")
            t0 = time.monotonic()
            p = subprocess.run([PDLEE, "run", FIXTURE, "-o", out, "--threads", str(n), "--state", state,
                                "--progress", "none", "--quiet", "--no-images"],
                               capture_output=True, text=True, timeout=120)
            dt = time.monotonic() - t0
            check(p.returncode == 0, f"--threads {n}: pdlee run exits 0 ({dt:.2f} s)", p.stdout + p.stderr)
            check(os.path.isfile(state) and os.path.getsize(state) > 0, f"--threads {n}: state file written")
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
            check(s["timing"]["threads"] == n, f"--threads {n}: summary timing.threads == {n}", s["timing"]["threads"])
            with open(os.path.join(out, "timeseries.csv")) as f:
                series = f.read()
            runs[n] = {"sha": sha256(state), "size": os.path.getsize(state), "summary": s, "series": series}
            print(f"   --threads {n}: state {runs[n]['size']} bytes, sha256 {runs[n]['sha']}, "
                  f"{s['metrics']['broken_bonds']} broken bonds")

    ref = runs[THREADS[0]]
    check(ref["summary"]["status"] == "completed", "run completed", ref["summary"]["status"])
    check(ref["summary"]["metrics"]["broken_bonds"] > 0, "bonds did break", ref["summary"]["metrics"]["broken_bonds"])
    check(ref["summary"]["metrics"]["damaged_particles"] > 0, "particles were damaged")
    for n in THREADS[1:]:
        r = runs[n]
        check(r["sha"] == ref["sha"], f"state SHA-256 with --threads {n} == --threads {THREADS[0]}",
              f"{r['sha']} vs {ref['sha']}")
        for key in ["status", "particles", "bonds", "particles_per_material", "derived", "metrics", "energy"]:
            check(r["summary"][key] == ref["summary"][key],
                  f"summary {key} with --threads {n} == --threads {THREADS[0]}",
                  f"{r['summary'][key]} vs {ref['summary'][key]}")
        check(r["series"] == ref["series"], f"timeseries.csv with --threads {n} == --threads {THREADS[0]}")
    print(f"PASS: thread counts {THREADS} give bit-identical states and summaries")


if __name__ == "__main__":
    main()
