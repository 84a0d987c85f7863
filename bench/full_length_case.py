#!/usr/bin/python3
"""Runs a study case again to its full time.end (time.stop_when: end instead of settled): the
comparison of docs/studies-settling.md.

usage: bench/full_length_case.py CASE_DIR OUT [THREADS]
  CASE_DIR  a case folder of `pdlee study` (its study_case.json holds the scenario and overrides)
  OUT       the output folder of the full-length run
"""
import json, os, subprocess, sys

if len(sys.argv) < 3:
    sys.exit(__doc__)
case, out = sys.argv[1], sys.argv[2]
threads = sys.argv[3] if len(sys.argv) > 3 else "1"
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
rec = json.load(open(os.path.join(case, "study_case.json")))
args = [os.path.join(root, "build", "pdlee"), "run", rec["scenario"], "-o", out, "--progress", "none",
        "--threads", threads, "--no-images"]
for o in rec["overrides"]:
    args += ["--set", o]
sys.exit(subprocess.call(args + ["--set", "time.stop_when=end"]))
