#!/usr/bin/python3
"""`pdlee study`: the cases of a small study (a grain on a plate, tests/fixtures/good/grain_on_plate.yaml)
run, are tabulated and are not run again; an interrupted study, run again, completes only the
missing cases; --only, --scale and bad study files.

usage: test_study.py PDLEE SRC
"""
import csv, glob, json, os, shutil, signal, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(__file__))
from checks import check  # noqa: E402

PDLEE, SRC = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
PLATE = os.path.join(SRC, "tests", "fixtures", "good", "grain_on_plate.yaml")

STUDY = """study:
  name: plate
  description: a grain on a plate at three speeds and two restitutions
  scenario: {scenario}
  set:
    time.end: {end}
    output.snapshots: false
  axes:
    - name: speed
      key: impactors[0].velocity
      values: {{v30: [10 m/s, 0, -30 m/s], v50: [10 m/s, 0, -50 m/s], v70: [10 m/s, 0, -70 m/s]}}
    - name: e
      key: contact.restitution
      values: [0.5, 0.9]
      label: restitution
  figures:
    - {{y: peak_contact_force_per_particle, unit: N, label: peak contact force, trend: increasing}}
  pictures: [contact_force_top]
"""


def run(args, **kw):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.run([PDLEE, "study", *args], capture_output=True, text=True, timeout=900, env=env, **kw)


def rows(out):
    with open(os.path.join(out, "study.csv")) as f:
        return list(csv.DictReader(f))


def mtimes(out):
    m = {}
    for c in os.listdir(os.path.join(out, "cases")):
        p = os.path.join(out, "cases", c, "summary.json")
        if os.path.exists(p):
            m[c] = os.stat(p).st_mtime_ns
    return m


def write_study(d, end="12 us", name="plate.yaml", text=STUDY):
    p = os.path.join(d, name)
    with open(p, "w") as f:
        f.write(text.format(scenario=PLATE, end=end))
    return p


with tempfile.TemporaryDirectory() as d:
    study = write_study(d)
    out = os.path.join(d, "out")

    # --list: the product of the axes, the last varying fastest, with their overrides
    p = run([study, "--list"])
    check(p.returncode == 0, "--list exits 0", p.stderr)
    names = [l for l in p.stdout.splitlines() if not l.startswith(" ")]
    check(names == [f"speed={s}__e={e}" for s in ("v30", "v50", "v70") for e in ("0.5", "0.9")],
          "six cases, named axis=label", str(names))
    check("--set impactors[0].velocity=[10 m/s, 0, -50 m/s]" in p.stdout, "a list value is passed as flow YAML")

    p = run([study, "-o", out, "--jobs", "2"])
    check(p.returncode == 0, "the study runs (exit 0)", p.stdout + p.stderr)
    r = rows(out)
    check(len(r) == 6 and all(x["status"] == "completed" for x in r), "study.csv: six completed cases")
    check([x["speed"] for x in r] == ["v30", "v30", "v50", "v50", "v70", "v70"], "study.csv: the axis labels")
    f = {(x["speed"], x["e"]): float(x["peak_contact_force_per_particle"]) for x in r}
    check(f[("v30", "0.5")] < f[("v50", "0.5")] < f[("v70", "0.5")], "a faster grain pushes harder (a real metric)",
          str(f))
    # each case is the scenario run with the case's overrides: compare with a direct run
    direct = os.path.join(d, "direct")
    q = subprocess.run([PDLEE, "run", PLATE, "-o", direct, "-q", "--set", "time.end=12 us",
                        "--set", "impactors[0].velocity=[10 m/s, 0, -50 m/s]", "--set", "contact.restitution=0.9",
                        "--set", "output.snapshots=false", "--no-images"], capture_output=True, text=True)
    check(q.returncode == 0, "the direct run exits 0", q.stderr)
    sd = json.load(open(os.path.join(direct, "summary.json")))["metrics"]
    sc = json.load(open(os.path.join(out, "cases", "speed=v50__e=0.9", "summary.json")))["metrics"]
    check(sd["broken_bonds"] == sc["broken_bonds"] and sd["mass_removed"] == sc["mass_removed"],
          "a case gives what `pdlee run --set` gives", f"{sd['broken_bonds']} vs {sc['broken_bonds']}")
    m = json.load(open(os.path.join(out, "study.json")))
    check([a["name"] for a in m["axes"]] == ["speed", "e"] and len(m["cases"]) == 6, "study.json: axes and cases")
    check(m["axes"][1]["values"][0]["numeric"] == 0.5, "study.json: a numeric axis value")
    check(os.path.exists(os.path.join(out, "cases", "speed=v70__e=0.5", "images", "contact_force_top.png")),
          "each case draws its pictures")

    # run again: nothing runs
    before = mtimes(out)
    p = run([study, "-o", out])
    check(p.returncode == 0 and "6 done before" in p.stdout, "a second run finds all six done", p.stdout)
    check(mtimes(out) == before, "and runs none of them again")

    # a new value on an axis runs only the new cases; a changed common key reruns all
    write_study(d, text=STUDY.replace("values: [0.5, 0.9]", "values: [0.5, 0.9, 0.3]"))
    p = run([study, "-o", out])
    after = mtimes(out)
    check(p.returncode == 0 and "6 done before" in p.stdout, "a third restitution: six done before", p.stdout)
    check(all(after[c] == before[c] for c in before) and len(after) == 9, "only the three new cases run")

    # a study beside this one copies the runs it has of the very same scenario instead of repeating them
    beside = write_study(d, name="beside.yaml", text=STUDY.replace("values: [0.5, 0.9]", "values: [0.9, 0.7]").replace(
        ", v70: [10 m/s, 0, -70 m/s]", ""))
    o4 = os.path.join(d, "beside")
    p = run([beside, "-o", o4, "--no-report"])
    check(p.returncode == 0 and p.stdout.count(", copied") == 2 and "2 copied from the studies beside it" in p.stdout,
          "a study beside it: its two cases of the same scenario are copied", p.stdout + p.stderr)
    r4 = {x["case"]: x for x in rows(o4)}
    check(len(r4) == 4 and all(x["status"] == "completed" for x in r4.values()), "and all four complete")
    for c in ("speed=v30__e=0.9", "speed=v50__e=0.9"):
        rec = json.load(open(os.path.join(o4, "cases", c, "study_case.json")))
        check(rec.get("reused_from") == os.path.join("..", "out", "cases", c), "study_case.json names the source",
              str(rec))
    check(r4["speed=v50__e=0.7"]["mass_removed"] != "" and not os.path.exists(
        os.path.join(out, "cases", "speed=v50__e=0.7")), "the new restitution ran here")
    o5 = os.path.join(d, "beside_all")
    p = run([beside, "-o", o5, "--no-report", "--no-reuse"])
    check(p.returncode == 0 and "copied" not in p.stdout and len(rows(o5)) == 4, "--no-reuse runs every case",
          p.stdout + p.stderr)
    check(json.load(open(os.path.join(o5, "cases", "speed=v30__e=0.9", "summary.json")))["metrics"] ==
          json.load(open(os.path.join(out, "cases", "speed=v30__e=0.9", "summary.json")))["metrics"],
          "and the run gives the copy's metrics (the copy is what a run gives)")

    # the cores of a finished case go to the case still running, and its answers do not change
    hand = os.path.join(d, "handoff.yaml")
    with open(hand, "w") as f:
        f.write(f"""study:
  name: handoff
  scenario: {PLATE}
  set: {{output.snapshots: false}}
  axes:
    - {{name: length, key: time.end, values: {{short: 2 us, long: 1 ms}}}}  # (long enough to outlast the study noticing the short one: it polls every 0.1 s)
""")
    o6 = os.path.join(os.path.dirname(d), os.path.basename(d) + "_handoff")  # (not beside the others)
    p = run([hand, "-o", o6, "--jobs", "2", "--no-report", "--no-images"])
    check(p.returncode == 0, "a short and a long case, two at a time", p.stdout + p.stderr)
    long_sum = json.load(open(os.path.join(o6, "cases", "length=long", "summary.json")))
    cores = os.cpu_count() or 1
    if cores >= 2:
        check(long_sum["timing"]["threads"] == cores, f"the long case ends on all {cores} cores",
              str(long_sum["timing"]["threads"]))
    direct1 = os.path.join(d, "direct1")
    q = subprocess.run([PDLEE, "run", PLATE, "-o", direct1, "-q", "--threads", "1", "--set", "time.end=1 ms",
                        "--set", "output.snapshots=false", "--no-images"], capture_output=True, text=True)
    check(q.returncode == 0, "the long case run on one thread", q.stderr)
    same = json.load(open(os.path.join(direct1, "summary.json")))
    check(same["metrics"] == long_sum["metrics"] and same["energy"] == long_sum["energy"],
          "a case whose threads changed mid-run gives the one-thread run's metrics and energies")
    check(open(os.path.join(direct1, "timeseries.csv")).read() ==
          open(os.path.join(o6, "cases", "length=long", "timeseries.csv")).read(), "and its time series")
    shutil.rmtree(o6, ignore_errors=True)

    # --only and --scale
    o2 = os.path.join(d, "only")
    p = run([study, "-o", o2, "--only", "speed=v30", "--only", "e=0.5,0.3", "--scale", "2"])
    check(p.returncode == 0 and len(rows(o2)) == 2, "--only keeps the cases with those values", p.stdout + p.stderr)
    res = open(os.path.join(o2, "cases", "speed=v30__e=0.3", "resolved.yaml")).read()
    check("spacing: 0.001" in res, "--scale 2 doubles the spacing", res[:400])
    s2 = json.load(open(os.path.join(o2, "cases", "speed=v30__e=0.3", "summary.json")))
    s1 = json.load(open(os.path.join(out, "cases", "speed=v30__e=0.3", "summary.json")))
    check(abs(s2["derived"]["horizon"] / s2["derived"]["spacing"] - s1["derived"]["horizon"] / s1["derived"]["spacing"])
          < 1e-9, "--scale keeps the horizon in spacings")
    check(s2["particles"] < s1["particles"] / 4, "--scale 2: fewer particles, same plate",
          f"{s2['particles']} vs {s1['particles']}")

    # interrupted: SIGINT once the first case is done; running again completes only the others
    o3 = os.path.join(d, "interrupted")
    slow = write_study(d, end="120 us", name="slow.yaml")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.Popen([PDLEE, "study", slow, "-o", o3, "--jobs", "1", "--no-report"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    first = os.path.join(o3, "cases", "speed=v30__e=0.5", "summary.json")

    def completed(path):  # (a running case's summary.json says "running")
        try:
            with open(path) as f:
                return json.load(f).get("status") == "completed"
        except (OSError, ValueError):
            return False

    t0 = time.time()
    while not completed(first) and time.time() - t0 < 600:
        time.sleep(0.05)
    p = run([slow, "-o", o3, "--no-report"])
    check(p.returncode == 4 and "another pdlee study is running" in p.stderr,
          "a second study in the same folder is refused while the first runs", p.stdout + p.stderr)

    def running_case():  # a case under way (its handler of signals is in place once it says so)
        for path in glob.glob(os.path.join(o3, "cases", "*", "summary.json")):
            try:
                with open(path) as f:
                    if json.load(f).get("status") == "running":
                        return path
            except (OSError, ValueError):
                pass
        return None

    while running_case() is None and proc.poll() is None and time.time() - t0 < 600:
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    out3, err3 = proc.communicate(timeout=600)
    check(proc.returncode == 130, "an interrupted study exits 130", f"{proc.returncode}: {out3} {err3}")
    r = rows(o3)
    done = [x["case"] for x in r if x["status"] == "completed"]
    check(0 < len(done) < 6, f"study.csv: {len(done)} completed, the rest not", str([x["status"] for x in r]))
    check(all(x["mass_removed"] == "" for x in r if x["status"] != "completed"),
          "the unfinished cases have no metrics in study.csv")
    cut = [x["case"] for x in r if x["status"] == "interrupted"]
    check(len(cut) == 1, "the case running at the interrupt is interrupted", str([x["status"] for x in r]))
    cut_dir = os.path.join(o3, "cases", cut[0])
    check(glob.glob(os.path.join(cut_dir, "checkpoint", "step_*.ckpt")), "... and left a checkpoint")
    before = mtimes(o3)
    p = run([slow, "-o", o3, "--no-report"])
    check(p.returncode == 0 and f"{len(done)} done before" in p.stdout, "running it again: the finished ones are done",
          p.stdout + p.stderr)
    check(f"{cut[0]}: resuming its interrupted run from its checkpoint" in p.stdout,
          "the interrupted case resumes from its checkpoint", p.stdout)
    with open(os.path.join(cut_dir, "study_case.json")) as f:
        check(json.load(f).get("resumed") is True, "its study_case.json says resumed")
    with open(os.path.join(cut_dir, "summary.json")) as f:
        check(json.load(f)["resumed"]["from_step"] > 0, "its summary.json says from which step")
    after = mtimes(o3)
    check(all(after[c] == before[c] for c in done), "and are not run again")
    check(len(rows(o3)) == 6 and all(x["status"] == "completed" for x in rows(o3)), "all six complete")

    # bad study files: file:line and key, exit 2
    def bad(text, want, what):
        p = run([write_study(d, name="bad.yaml", text=text), "--list"])
        check(p.returncode == 2 and want in p.stderr and "bad.yaml:" in p.stderr, what, p.stderr)

    bad(STUDY.replace("  figures:", "  figure:"), "unknown key 'figure'", "an unknown key is named")
    bad(STUDY.replace("key: contact.restitution", "key: contact.restitutio"), "restitutio",
        "a key the scenario does not have is refused before anything runs")
    bad(STUDY.replace("[contact_force_top]", "[nope]"), "no picture named 'nope'", "an unknown picture is named")
    bad(STUDY.replace("values: [0.5, 0.9]", "values: [0.5, 0.5]"), "two values are labelled",
        "two values with one label are refused")
    bad(STUDY.replace("- name: e", "- name: speed"), "two axes have this name", "two axes with one name")
    bad(STUDY.replace("trend: increasing", "trend: up"), "increasing or decreasing", "an unknown trend")
    p = run([study, "--only", "e=0.7", "--list"])
    check(p.returncode == 2 and "no value '0.7'" in p.stderr, "--only with an unknown value", p.stderr)

print("study: all checks passed")
