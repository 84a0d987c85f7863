#!/usr/bin/python3
"""Section 5.5's repeated impacts (scenarios/blade/leading_edge_repeated_impacts.yaml: five 2 mm
grains at 60 m/s, 45 deg along the span, 100 us apart, on the apex) with the paper-replication set,
at a coarse spacing (1 mm) so that it fits in CI: 19,280 particles, and the step in contact set by
the contact limit at 25 steps per Hertz contact (time.max_step 1 us, time.steps_per_contact 25:
about 5,000 steps) instead of the paper's 1e-8 s cap (43,000 steps, 20 minutes on this machine).
The 1 mm records agree with the capped run's to 2% after the first impact; the later ones differ
more (up to 25%), as grains lodge in the crater and meet the next ones there
(docs/studies-repeated-impacts.md). What the paper says of Figs. 28-29 must be there:

  * summary.json `impacts`: five records, one per grain in the order they were launched, each
    taken as the next grain first touched the target (the last at the end of the run), the second
    grain up to 100 us after the first (earlier where it meets debris or the crater's raised lip);
  * the damage and the mass loss grow with the number of impacts: broken bonds and mass removed
    never decrease from one record to the next, and both are larger after the fifth than after the
    first (Fig. 29a: the mass loss after five impacts is above twice that after one);
  * the records are the time series' rows at their steps.

usage: test_repeated_impacts.py PDLEE_BINARY PROJECT_DIR
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check  # noqa: E402

if len(sys.argv) != 3:
    sys.exit(__doc__)
PDLEE, ROOT = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
SCENARIO = os.path.join(ROOT, "scenarios", "blade", "leading_edge_repeated_impacts.yaml")

with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "run")
    # (one thread: under `ctest -j2` two threads would wait at every step's barriers for a core)
    cmd = [PDLEE, "run", SCENARIO, "-o", out, "--no-images", "--progress", "none", "--threads", "1",
           "--set", "target.spacing=1 mm",
           "--set", "time.max_step=1 us", "--set", "time.steps_per_contact=25", "--set", "output.snapshots=false"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    s = json.load(open(os.path.join(out, "summary.json")))
    check(s["status"] == "completed", "the run completed", s["status"])
    check(any("paper_replication" in f for f in s["included_files"]), "the scenario uses the replication set")
    rec = s["impacts"]
    check(len(rec) == 5, "five impacts recorded", len(rec))
    check([r["impactor"] for r in rec] == [0, 1, 2, 3, 4], "in the order of the launch times",
          [r["impactor"] for r in rec])
    check([r["taken"] for r in rec] == ["next_impact"] * 4 + ["end_of_run"], "taken at the next impact, the last at the end",
          [r["taken"] for r in rec])
    for k in range(4):
        check(rec[k]["time"] == rec[k + 1]["first_contact_time"], f"record {k + 1} at grain {k + 2}'s first contact")
    first = [r["first_contact_time"] * 1e6 for r in rec]
    check(all(b > a for a, b in zip(first, first[1:])), "the records follow one another", first)
    # The second grain may first touch debris or the crater's raised lip: earlier than 100 us after
    # the first, not later (the later ones can be held up by grains lodged in the crater).
    check(50 < first[1] - first[0] < 101, "the second grain arrives up to 100 us after the first", first)
    for key in ("broken_bonds", "mass_removed", "removed_particles"):
        v = [r[key] for r in rec]
        check(all(b >= a for a, b in zip(v, v[1:])), f"{key} never decreases over the impacts", v)
    bb, mass = [r["broken_bonds"] for r in rec], [r["mass_removed"] for r in rec]
    check(bb[4] > 1.5 * bb[0], "more damage after five impacts than after one (Fig. 28)", bb)
    check(mass[0] > 0 and mass[4] > 2 * mass[0], "the mass loss after five impacts is above twice that after one "
          "(Fig. 29a)", mass)
    rows = {int(r["step"]): r for r in csv.DictReader(open(os.path.join(out, "timeseries.csv")))}
    for r in rec:
        row = rows.get(r["step"])
        check(row is not None and int(row["broken_bonds"]) == r["broken_bonds"] and
              abs(float(row["mass_removed"]) - r["mass_removed"]) <= 1e-9 * max(r["mass_removed"], 1e-30),
              f"impact {r['impact']}: the record is the time series' row at step {r['step']}")

print("all checks passed")
