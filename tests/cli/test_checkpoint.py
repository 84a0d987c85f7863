#!/usr/bin/python3
"""Checkpoints and --resume (ctest: cli.checkpoint).

usage: test_checkpoint.py PDLEE_BINARY PROJECT_SOURCE_DIR

A run killed with SIGKILL (during a checkpoint write, and at moments the test does not choose)
and resumed, as often as it takes, must end exactly as the uninterrupted run does: the same
final-state SHA-256, summary.json metrics, energies and records, timeseries.csv, impactors.csv,
run.pvd, snapshots and pictures, with 1 and 2 threads. SIGTERM leaves a valid checkpoint and
complete outputs, and the resumed run again ends as the uninterrupted one. A damaged or
truncated newest checkpoint is skipped for the one before; a checkpoint of another scenario, or
none at all, is refused with exit 2. A second Ctrl-C ends the run at once.
"""
import glob
import hashlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

from checks import check

PDLEE = os.path.abspath(sys.argv[1]) if len(sys.argv) == 3 else sys.exit(__doc__)
SRC = os.path.abspath(sys.argv[2])
GRAIN = os.path.join(SRC, "tests", "fixtures", "good", "grain_settles.yaml")
PLATE = os.path.join(SRC, "tests", "fixtures", "good", "fracture_plate.yaml")
os.environ.setdefault("OMP_WAIT_POLICY", "passive")
SUMMARY_KEYS = ["status", "stop_reason", "stop_time", "particles", "bonds", "derived", "metrics", "energy",
                "impactors", "impacts", "settle"]


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def outputs(out, state):
    """What two runs must share: the state's hash, the summary's results, every output file."""
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    files = {}
    for p in sorted(glob.glob(os.path.join(out, "**", "*"), recursive=True)):
        rel = os.path.relpath(p, out)
        if os.path.isfile(p) and rel not in ("summary.json", "resolved.yaml"):
            files[rel] = sha256(p)
    return {"state": sha256(state), "summary": {k: s.get(k) for k in SUMMARY_KEYS}, "files": files}, s


def pdlee(args, env=None, timeout=300):
    return subprocess.run([PDLEE] + args, capture_output=True, text=True, timeout=timeout,
                          env=dict(os.environ, **(env or {})))


def same_as(ref, out, state, label):
    got, s = outputs(out, state)
    check(s["status"] == "completed", f"{label}: completed", s["status"])
    check(got["state"] == ref["state"], f"{label}: final-state SHA-256 as uninterrupted", got["state"])
    for k in SUMMARY_KEYS:
        check(got["summary"][k] == ref["summary"][k], f"{label}: summary.json {k} as uninterrupted",
              f"{got['summary'][k]} vs {ref['summary'][k]}")
    check(sorted(got["files"]) == sorted(ref["files"]), f"{label}: the same files ({len(ref['files'])})",
          set(got["files"]) ^ set(ref["files"]))
    differ = [f for f in ref["files"] if got["files"][f] != ref["files"][f]]
    check(not differ, f"{label}: every output file byte for byte as uninterrupted", differ)
    check(not os.path.exists(os.path.join(out, "checkpoint")), f"{label}: the completed run's checkpoints removed")
    return s


def reference(tmp, scenario, threads, extra=()):
    out = os.path.join(tmp, f"ref_{os.path.basename(scenario)}_{threads}")
    state = out + ".state"
    p = pdlee(["run", scenario, "-o", out, "--threads", str(threads), "--state", state, "--progress", "none",
               "--quiet", *extra])
    check(p.returncode == 0, f"uninterrupted {os.path.basename(scenario)}, {threads} thread(s): exit 0",
          p.stdout + p.stderr)
    return outputs(out, state)[0]


def resume(out, state, threads, label, env=None, extra=()):
    return pdlee(["run", "--resume", out, "--threads", str(threads), "--state", state, "--progress", "none",
                  *extra], env)


def test_kill_in_checkpoint_write(tmp, ref, threads):
    """SIGKILL halfway through writing a checkpoint, twice (the fault injection PDLEE_FAULT)."""
    label = f"killed in checkpoint writes, {threads} thread(s)"
    out, state = os.path.join(tmp, f"kw{threads}"), os.path.join(tmp, f"kw{threads}.state")
    every = ["--checkpoint-steps", "150"]
    p = pdlee(["run", GRAIN, "-o", out, "--threads", str(threads), "--progress", "none", "--quiet", *every],
              {"PDLEE_FAULT": "kill-in-checkpoint:3"})
    check(p.returncode == -signal.SIGKILL, f"{label}: the run was killed", p.returncode)
    ck = sorted(os.listdir(os.path.join(out, "checkpoint")))
    check(ck == [".step_0000000450.ckpt.tmp", "step_0000000150.ckpt", "step_0000000300.ckpt"],
          f"{label}: two whole checkpoints and the half-written temporary file", ck)
    p = resume(out, state, threads, label, {"PDLEE_FAULT": "kill-in-checkpoint:2"}, every)
    check(p.returncode == -signal.SIGKILL, f"{label}: the resumed run was killed again", p.returncode)
    check("resuming grain_settles at step 300" in p.stdout, f"{label}: resumed at step 300", p.stdout + p.stderr)
    p = resume(out, state, threads, label, None, every)
    check(p.returncode == 0, f"{label}: resumed to the end, exit 0", p.stdout + p.stderr)
    check("resuming grain_settles at step 450" in p.stdout, f"{label}: resumed at step 450", p.stdout)
    s = same_as(ref, out, state, label)
    check(s["resumed"]["from_step"] == 450, f"{label}: summary.json says where it resumed", s.get("resumed"))


def test_kill_anywhere(tmp, ref, threads):
    """SIGKILL from outside as soon as a new checkpoint appears (anywhere in the step after it),
    resumed until the run completes."""
    label = f"killed from outside, {threads} thread(s)"
    out, state = os.path.join(tmp, f"ka{threads}"), os.path.join(tmp, f"ka{threads}.state")
    args = ["run", GRAIN, "-o", out, "--threads", str(threads), "--progress", "none", "--quiet",
            "--checkpoint-steps", "97", "--state", state]
    kills, last = 0, ""
    for attempt in range(40):
        proc = subprocess.Popen([PDLEE] + args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        while proc.poll() is None:
            ck = sorted(glob.glob(os.path.join(out, "checkpoint", "step_*.ckpt")))
            if ck and ck[-1] != last:
                last = ck[-1]
                proc.kill()
                kills += 1
                break
            time.sleep(0.002)
        so, se = proc.communicate()
        if proc.returncode == 0:
            break
        # (a kill may land after the run completed and removed its checkpoints: the next
        # --resume then finds the completed summary and says so, exit 0)
        check(proc.returncode == -signal.SIGKILL, f"{label}: attempt {attempt} ended by the kill", se)
        args = ["run", "--resume", out, "--threads", str(threads), "--progress", "none", "--quiet",
                "--checkpoint-steps", "97", "--state", state]
    check(kills >= 3, f"{label}: killed {kills} times before it completed")
    same_as(ref, out, state, label)


def test_damaged_checkpoints(tmp, ref):
    """The newest checkpoint damaged, then truncated: the one before it is taken; both bad: refused."""
    out, state = os.path.join(tmp, "dmg"), os.path.join(tmp, "dmg.state")
    p = pdlee(["run", GRAIN, "-o", out, "--threads", "1", "--progress", "none", "--quiet", "--checkpoint-steps",
               "200"], {"PDLEE_FAULT": "kill-in-checkpoint:4"})
    check(p.returncode == -signal.SIGKILL, "damaged: the run was killed", p.returncode)
    newest, older = sorted(glob.glob(os.path.join(out, "checkpoint", "step_*.ckpt")))[::-1]
    with open(newest, "r+b") as f:  # one byte of the state changed
        f.seek(os.path.getsize(newest) // 2)
        b = f.read(1)
        f.seek(-1, 1)
        f.write(bytes([b[0] ^ 0x40]))
    p = resume(out, state, 1, "damaged", None, ["--no-checkpoints"])
    check(p.returncode == 0, "damaged newest checkpoint: resumed, exit 0", p.stdout + p.stderr)
    check("skipped" in p.stderr and "checksum does not match" in p.stderr and os.path.basename(newest) in p.stderr,
          "damaged newest checkpoint: a warning names it and the checksum", p.stderr)
    check("resuming grain_settles at step 400" in p.stdout, "damaged newest checkpoint: the one before is taken",
          p.stdout)
    same_as(ref, out, state, "resumed from the older checkpoint")

    out = os.path.join(tmp, "trunc")
    p = pdlee(["run", GRAIN, "-o", out, "--threads", "1", "--progress", "none", "--quiet", "--checkpoint-steps",
               "200"], {"PDLEE_FAULT": "kill-in-checkpoint:4"})
    newest, older = sorted(glob.glob(os.path.join(out, "checkpoint", "step_*.ckpt")))[::-1]
    os.truncate(newest, os.path.getsize(newest) - 1000)
    p = resume(out, state, 1, "truncated", None, ["--no-checkpoints"])
    check(p.returncode == 0 and "truncated" in p.stderr, "truncated newest checkpoint: skipped, resumed", p.stderr)
    out = os.path.join(tmp, "bad")
    p = pdlee(["run", GRAIN, "-o", out, "--threads", "1", "--progress", "none", "--quiet", "--checkpoint-steps",
               "200"], {"PDLEE_FAULT": "kill-in-checkpoint:4"})
    newest, older = sorted(glob.glob(os.path.join(out, "checkpoint", "step_*.ckpt")))[::-1]
    os.truncate(older, 100)
    with open(newest, "r+b") as f:
        f.write(b"NOTPDLEE")
    p = resume(out, state, 1, "both bad")
    check(p.returncode == 2, "every checkpoint unreadable: exit 2", p.returncode)
    check("cannot resume" in p.stderr and os.path.basename(older) in p.stderr and os.path.basename(newest) in p.stderr,
          "every checkpoint unreadable: the message names each file and why", p.stderr)


def test_refusals(tmp):
    out = os.path.join(tmp, "refuse")
    p = pdlee(["run", GRAIN, "-o", out, "--threads", "1", "--progress", "none", "--quiet", "--checkpoint-steps",
               "200"], {"PDLEE_FAULT": "kill-in-checkpoint:2"})
    p = pdlee(["run", GRAIN, "--resume", out, "--set", "contact.friction=0.4", "--progress", "none"])
    check(p.returncode == 2, "a checkpoint of another scenario: exit 2", p.returncode)
    check("another scenario" in p.stderr and "friction" in p.stderr,
          "another scenario: the message names the line that differs", p.stderr)
    empty = os.path.join(tmp, "no_checkpoint")
    p = pdlee(["run", GRAIN, "-o", empty, "--threads", "1", "--progress", "none", "--quiet", "--no-checkpoints",
               "--set", "time.end=5 us"])
    check(p.returncode == 0, "a short run without checkpoints", p.stderr)
    p = pdlee(["run", "--resume", empty, "--progress", "none"])
    check(p.returncode == 0 and "nothing to resume" in p.stdout, "--resume of a completed run: exit 0, says so",
          p.stdout + p.stderr)
    summary = os.path.join(empty, "summary.json")
    with open(summary) as f:
        s = json.load(f)
    s["status"] = "interrupted"  # (as a run interrupted with --no-checkpoints leaves it)
    with open(summary, "w") as f:
        json.dump(s, f)
    p = pdlee(["run", "--resume", empty, "--progress", "none"])
    check(p.returncode == 2 and "no checkpoint" in p.stderr, "--resume without a checkpoint: exit 2, says so",
          p.stderr)
    p = pdlee(["run", "--resume", os.path.join(tmp, "nowhere"), "--progress", "none"])
    check(p.returncode == 2 and "holds no run" in p.stderr, "--resume of a folder without a run: exit 2", p.stderr)


def test_result_folders(tmp):
    """A rerun into a folder never mixes two runs' files; an interrupted run with a checkpoint is
    not overwritten without --overwrite; a killed run's summary.json says it was running."""
    out = os.path.join(tmp, "folder")
    p = pdlee(["run", GRAIN, "-o", out, "--threads", "1", "--progress", "none", "--quiet", "--checkpoint-steps",
               "200"], {"PDLEE_FAULT": "kill-in-checkpoint:3"})
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    check(s["status"] == "running" and "--resume" in s["note"],
          "a killed run's summary.json says running, and how to resume", s)
    p = pdlee(["run", GRAIN, "-o", out, "--threads", "1", "--progress", "none", "--quiet"])
    check(p.returncode == 2 and "--resume" in p.stderr and "--overwrite" in p.stderr,
          "a fresh run into a folder with an interrupted run's checkpoint: refused, exit 2", p.stderr)
    p = pdlee(["run", GRAIN, "-o", out, "--threads", "1", "--progress", "none", "--overwrite", "--set",
               "output.interval=400", "--no-images"])
    check(p.returncode == 0 and "replacing the earlier run" in p.stdout, "--overwrite: replaces it", p.stdout)
    p = pdlee(["run", GRAIN, "-o", out, "--threads", "1", "--progress", "none", "--quiet", "--set",
               "time.end=5 us", "--no-images"])
    check(p.returncode == 0, "a shorter rerun into the same folder", p.stderr)
    with open(os.path.join(out, "run.pvd")) as f:
        listed = sorted(line.split('file="')[1].split('"')[0] for line in f if "file=" in line)
    on_disk = sorted(os.path.relpath(v, out) for v in glob.glob(os.path.join(out, "snapshots", "step_*.vtu")))
    check(listed == on_disk, "the rerun's folder holds only its own snapshots", f"{on_disk} vs {listed}")
    check(not os.path.exists(os.path.join(out, "checkpoint")), "... and no earlier checkpoint")


def wait_for(proc, path, t0, limit=30):
    while not os.path.exists(path) and proc.poll() is None and time.monotonic() - t0 < limit:
        time.sleep(0.01)


def test_sigterm(tmp):
    """SIGTERM (a cluster's time limit): exit 143 with a checkpoint of the last step and complete
    outputs; resumed, the run ends as the uninterrupted one."""
    extra = ["--set", "time.end=300 us", "--set", "output.interval=200", "--no-images"]
    ref = reference(tmp, PLATE, 1, extra)
    out, state = os.path.join(tmp, "term"), os.path.join(tmp, "term.state")
    t0 = time.monotonic()
    proc = subprocess.Popen([PDLEE, "run", PLATE, "-o", out, "--threads", "1", "--progress", "none", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for(proc, os.path.join(out, "run.pvd"), t0)
    time.sleep(0.3)
    check(proc.poll() is None, "SIGTERM: the run is still going when it is sent", proc.poll())
    proc.send_signal(signal.SIGTERM)
    so, se = proc.communicate(timeout=60)
    check(proc.returncode == 143, "SIGTERM: exit 143", f"{proc.returncode}: {se}")
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    steps = s["derived"]["steps_run"]
    check(s["status"] == "interrupted", "SIGTERM: summary.json says interrupted", s["status"])
    ck = glob.glob(os.path.join(out, "checkpoint", "*"))
    check(ck == [os.path.join(out, "checkpoint", f"step_{steps:010d}.ckpt")],
          "SIGTERM: one checkpoint, of the last step run", ck)
    with open(os.path.join(out, "timeseries.csv")) as f:
        rows = [line.rstrip("\n").split(",") for line in f]
    check(all(len(r) == len(rows[0]) for r in rows) and int(rows[-1][rows[0].index("step")]) == steps,
          "SIGTERM: the time series is whole, its last row the last step", rows[-1][:3])
    with open(os.path.join(out, "run.pvd")) as f:
        listed = [line.split('file="')[1].split('"')[0] for line in f if "file=" in line]
    check(listed and all(os.path.isfile(os.path.join(out, v)) for v in listed),
          f"SIGTERM: run.pvd lists {len(listed)} snapshots, all on disk")
    check(not glob.glob(os.path.join(out, "**", "*.tmp"), recursive=True), "SIGTERM: no temporary file left")
    p = resume(out, state, 1, "after SIGTERM", None, extra[-1:])
    check(p.returncode == 0, "after SIGTERM: resumed to the end", p.stdout + p.stderr)
    same_as(ref, out, state, "resumed after SIGTERM")


def test_second_signal(tmp):
    """A second Ctrl-C ends the run at once (exit 130); the files on disk are whole."""
    out = os.path.join(tmp, "twice")
    t0 = time.monotonic()
    proc = subprocess.Popen([PDLEE, "run", PLATE, "-o", out, "--threads", "1", "--progress", "none", "--set",
                             "time.end=2 ms"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for(proc, os.path.join(out, "run.pvd"), t0)
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=30)
    check(proc.returncode == 130, "two Ctrl-C: exit 130", proc.returncode)
    with open(os.path.join(out, "timeseries.csv")) as f:
        rows = [line for line in f]
    check(rows and all(r.endswith("\n") and r.count(",") == rows[0].count(",") for r in rows),
          f"two Ctrl-C: timeseries.csv holds whole rows ({len(rows)})")
    check(not glob.glob(os.path.join(out, "checkpoint", "step_*.ckpt.tmp")), "two Ctrl-C: no checkpoint half-named")


def main():
    with tempfile.TemporaryDirectory(prefix="pdlee_ckpt_") as tmp:
        refs = {n: reference(tmp, GRAIN, n) for n in (1, 2)}
        check(refs[1]["state"] == refs[2]["state"], "uninterrupted: 1 and 2 threads give the same state")
        for n in (1, 2):
            test_kill_in_checkpoint_write(tmp, refs[n], n)
            test_kill_anywhere(tmp, refs[n], n)
        test_damaged_checkpoints(tmp, refs[1])
        test_refusals(tmp)
        test_result_folders(tmp)
        test_sigterm(tmp)
        test_second_signal(tmp)
    print("PASS: killed, terminated and damaged runs resume to the uninterrupted results")


if __name__ == "__main__":
    main()
