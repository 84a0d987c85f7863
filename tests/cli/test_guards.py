#!/usr/bin/python3
"""The numerical guards (ctest: cli.guards).

usage: test_guards.py PDLEE_BINARY PROJECT_SOURCE_DIR

A fixed step three times the stable one (time.allow_unstable_step) used to break every bond and
multiply the energy 68-fold with exit 0: the energy guard stops it within a few steps with exit 3,
naming the step as the likely cause, keeping the last good snapshot and checkpoint, and
summary.json says why. With the energy guard off, the motion guard (no particle moves half a
spacing in a step) stops a step seven times the stable one. The repository's small valid scenarios complete, their energy gain
well inside the tolerance.

Before the run (solver/preflight.hpp): `pdlee check` prints the memory and time a run will take;
`run` refuses a run far beyond the usual (a bare `diameter: 1`, a metre; `time.end=20`, seconds)
without --yes, and one that needs more memory than the machine has; the memory estimate is at
least the measured peak and at most twice it.
"""
import resource
import re
import glob
import json
import os
import subprocess
import sys
import tempfile

from checks import check

PDLEE = os.path.abspath(sys.argv[1]) if len(sys.argv) == 3 else sys.exit(__doc__)
SRC = os.path.abspath(sys.argv[2])
PLATE = os.path.join(SRC, "tests", "fixtures", "good", "fracture_plate.yaml")
UNSTABLE = ["--set", "time.step=8e-7 s", "--set", "time.allow_unstable_step=true"]  # stable: 2.7e-7 s


def run(args, out):
    p = subprocess.run([PDLEE, "run", *args, "-o", out, "--threads", "1", "--progress", "none", "--no-images"],
                       capture_output=True, text=True, timeout=300)
    with open(os.path.join(out, "summary.json")) as f:
        return p, json.load(f)


def main():
    with tempfile.TemporaryDirectory(prefix="pdlee_guards_") as tmp:
        out = os.path.join(tmp, "unstable")
        p, s = run([PLATE, *UNSTABLE, "--checkpoint-steps", "2", "--set", "output.interval=2"], out)
        check(p.returncode == 3, "3x the stable step: exit 3", f"{p.returncode}: {p.stderr}")
        check("guard" in p.stderr and "energy grew" in p.stderr and "times the stable step" in p.stderr,
              "3x the stable step: the message names the energy guard and the step as the likely cause", p.stderr)
        check(s["status"] == "numerical_failure" and "energy grew" in s["failure"]["reason"]
              and "stable step" in s["failure"]["likely_cause"], "summary.json: numerical_failure, and why",
              s.get("failure"))
        steps = s["derived"]["steps_run"]
        check(steps <= 10, f"stopped within a few steps ({steps})")
        check(s["energy_balance"]["largest_gain_fraction"] > 0.1, "summary.json: the gain that tripped it",
              s["energy_balance"])
        with open(os.path.join(out, "run.pvd")) as f:
            listed = [line.split('file="')[1].split('"')[0] for line in f if "file=" in line]
        last = int(listed[-1].split("_")[-1].split(".")[0])
        check(last < steps, f"the last snapshot kept is of a good step ({last} < {steps})", listed)
        ck = sorted(glob.glob(os.path.join(out, "checkpoint", "step_*.ckpt")))
        check(ck and int(ck[-1].split("_")[-1].split(".")[0]) < steps,
              "the last checkpoint kept is of a good step", ck)

        out = os.path.join(tmp, "unstable_no_energy_guard")
        p, s = run([PLATE, *UNSTABLE, "--set", "time.energy_tolerance=0"], out)
        check(p.returncode == 0 and s["energy_balance"]["largest_gain_fraction"] > 1,
              "energy guard off (time.energy_tolerance: 0): runs on, the gain in summary.json",
              f"{p.returncode}: {s['energy_balance']}")
        out = os.path.join(tmp, "far_too_long_a_step")
        p, s = run([PLATE, "--set", "time.step=2e-6 s", "--set", "time.allow_unstable_step=true", "--set",
                    "time.energy_tolerance=0"], out)
        check(p.returncode == 3 and "spacings" in s["failure"]["reason"],
              "7x the stable step, energy guard off: the motion guard stops it, exit 3",
              f"{p.returncode}: {s.get('failure')}")
        check(s["derived"]["steps_run"] <= 5, f"... within a few steps ({s['derived']['steps_run']})")

        for f in sorted(glob.glob(os.path.join(SRC, "tests", "fixtures", "good", "*.yaml"))) + [
                os.path.join(SRC, "scenarios", "compat", "lammps_peri_pmb.yaml")]:
            name = os.path.basename(f)
            p, s = run([f], os.path.join(tmp, name))
            g = s["energy_balance"]["largest_gain_fraction"] or 0
            check(p.returncode == 0 and s["status"] == "completed", f"{name}: completes, no guard trips", p.stderr)
            check(g < s["energy_balance"]["tolerance"] / 3, f"{name}: largest energy gain {g:.2%} of its scale",
                  s["energy_balance"])
        preflight(tmp)
    print("PASS: the guards stop the unstable run and let the valid ones be; the preflight refuses the absurd")


def preflight(tmp):
    blade = os.path.join(SRC, "scenarios", "blade", "leading_edge_sand_impact.yaml")
    coarse = ["--set", "target.spacing=1 mm"]
    p = subprocess.run([PDLEE, "check", blade, *coarse, "--set", "impactors[0].diameter=1"], capture_output=True,
                       text=True)
    check(p.returncode == 0 and "memory: about" in p.stdout and "bare number is in metres" in p.stdout,
          "check: prints the memory and time, and warns of a 1 m grain", p.stdout[-400:])
    # (the memory limit first: should the refusal fail, the test stops before the 416 GB run)
    for label, sets, says in [  # (the blade at 0.5 mm needs about 309 MB: more than a job limited to 100 MB)
            ("PDLEE_MEMORY_LIMIT=1e8", [], "more than the 0.1 GB available"),
            ("a 1 m grain", ["impactors[0].diameter=1"], "bare number is in metres"),
            ("time.end=20", ["time.end=20"], "would take about"),
            ("0.04 mm spacing", ["target.spacing=0.04 mm"], "the run needs about")]:
        args = [PDLEE, "run", *([PLATE] if label == "time.end=20" else [blade, *coarse]), "-o",
                os.path.join(tmp, "pre"), "--progress", "none"]
        for x in sets:
            args += ["--set", x]
        t0 = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
        env = dict(os.environ, PDLEE_MEMORY_LIMIT="1e8") if label.startswith("PDLEE_MEMORY") else None
        if label.startswith("PDLEE_MEMORY"):
            args = [PDLEE, "run", blade, "-o", os.path.join(tmp, "pre"), "--progress", "none"]
        p = subprocess.run(args, capture_output=True, text=True, timeout=120, env=env)
        check(p.returncode == 2 and says in p.stderr, f"run with {label}: refused, exit 2, says why", p.stderr)
        check(resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - t0 < 20, f"run with {label}: refused at once")
    # the estimate against the measured peak (GNU time's maximum resident set)
    for f, sets in [(PLATE, []), (blade, ["target.spacing=1 mm", "time.end=0.1 us"])]:
        args = [f, "--progress", "none", "--no-images", "--no-checkpoints"]
        for x in sets:
            args += ["--set", x]
        p = subprocess.run(["/usr/bin/time", "-f", "maxrss %M", PDLEE, "run", *args, "-o", os.path.join(tmp, "rss"),
                            "--threads", "1"], capture_output=True, text=True, timeout=300)
        rss = int(re.search(r"maxrss (\d+)", p.stderr).group(1)) * 1024
        est = re.search(r"memory: about (\d+) MB", p.stdout)
        check(est is not None, f"{os.path.basename(f)}: run prints its memory estimate", p.stdout[:300])
        est = int(est.group(1)) * 1e6
        check(rss <= est <= 2 * rss, f"{os.path.basename(f)}: estimate {est / 1e6:.0f} MB against a peak of "
              f"{rss / 1e6:.0f} MB: at least it, at most twice")


if __name__ == "__main__":
    main()
