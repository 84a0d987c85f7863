#!/usr/bin/python3
"""The numerical guards (ctest: cli.guards).

usage: test_guards.py PDLEE_BINARY PROJECT_SOURCE_DIR

A fixed step three times the stable one (time.allow_unstable_step) used to break every bond and
multiply the energy 68-fold with exit 0: the energy guard stops it within a few steps with exit 3,
naming the step as the likely cause, keeping the last good snapshot and checkpoint, and
summary.json says why. With the energy guard off, the motion guard (no particle moves half a
spacing in a step) stops a step seven times the stable one. The repository's small valid scenarios complete, their energy gain
well inside the tolerance.
"""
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
    print("PASS: the guards stop the unstable run and let the valid ones be")


if __name__ == "__main__":
    main()
