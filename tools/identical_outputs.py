#!/usr/bin/python3
"""Bit-identity check for refactors: the same physics, byte for byte.

usage: identical_outputs.py PDLEE_BINARY OUT.json [--against REF.json] [--cases a,b] [--threads 1,2]

Runs the default blade run (section 5.1), the LAMMPS-compatible in.peri.pmb case and the
fracturing fixture with each thread count, with --state, and records per run the SHA-256 of
the final binary state and of each timeseries.csv column (by name, so columns added later do
not hide a change in the old ones). With --against, every column and state of the reference
must be unchanged; columns only the new run has are listed. Exits 1 on any difference.
"""
import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile

CASES = {
    "blade": "scenarios/blade/leading_edge_sand_impact.yaml",
    "compat": "scenarios/compat/lammps_peri_pmb.yaml",
    "fracture": "tests/fixtures/good/fracture_plate.yaml",
}
SRC = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def sha(data):
    return hashlib.sha256(data).hexdigest()


def run(binary, case, threads, tmp):
    out = os.path.join(tmp, f"{case}_t{threads}")
    state = out + ".state"
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    p = subprocess.run([binary, "run", os.path.join(SRC, CASES[case]), "-o", out, "--threads", str(threads),
                        "--state", state, "--quiet", "--no-images", "--progress", "none"],
                       capture_output=True, text=True, env=env)
    if p.returncode != 0:
        sys.exit(f"{case} --threads {threads}: exit {p.returncode}\n{p.stdout}{p.stderr}")
    with open(state, "rb") as f:
        rec = {"state": sha(f.read())}
    with open(os.path.join(out, "timeseries.csv")) as f:
        rows = [line.rstrip("\n").split(",") for line in f]
    head = rows[0]
    rec["columns"] = {name: sha("\n".join(r[c] for r in rows[1:]).encode()) for c, name in enumerate(head)}
    rec["rows"] = len(rows) - 1
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    rec["metrics"] = s["metrics"]
    return rec


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("out")
    ap.add_argument("--against")
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--threads", default="1,2")
    a = ap.parse_args()
    res = {}
    with tempfile.TemporaryDirectory(prefix="pdlee_ident_") as tmp:
        for case in a.cases.split(","):
            for t in a.threads.split(","):
                key = f"{case}/t{t}"
                res[key] = run(os.path.abspath(a.binary), case, int(t), tmp)
                print(f"{key}: state {res[key]['state'][:16]}, {res[key]['rows']} rows", flush=True)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    if not a.against:
        return
    with open(a.against) as f:
        ref = json.load(f)
    bad = 0
    for key, r in ref.items():
        if key not in res:
            continue
        n = res[key]
        if n["state"] != r["state"]:
            print(f"DIFF {key}: final state"); bad += 1
        if n["rows"] != r["rows"]:
            print(f"DIFF {key}: {n['rows']} rows, reference {r['rows']}"); bad += 1
        for col, h in r["columns"].items():
            if n["columns"].get(col) != h:
                print(f"DIFF {key}: column {col}"); bad += 1
        extra = [c for c in n["columns"] if c not in r["columns"]]
        if extra:
            print(f"{key}: new columns {', '.join(extra)}")
    print("IDENTICAL" if not bad else f"{bad} differences")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
