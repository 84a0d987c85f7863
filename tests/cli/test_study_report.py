#!/usr/bin/python3
"""tools/study_report.py on synthetic study folders (ctest: cli.study_report).

usage: test_study_report.py PROJECT_SOURCE_DIR

Builds `pdlee study` folders by hand in a temporary directory (study.json, study.csv, impacts.csv
and small PNGs written with zlib alone) and checks what the report tool makes of them:
  - a two-panel velocity study (Figs. 15-17 form) with a pending case, a completed case without
    its picture and a NaN cell: the plots, the montage and report.md are written; the report's table
    has every case with the metrics in display units (kg -> mg, Pa -> MPa, m -> um); the plotted
    points (plots/plot_data.json) leave the pending case out; the trend verdicts are right for a
    strictly increasing, an increasing-with-ties, a strictly decreasing, a non-monotone and an
    opposite line, with Spearman's rho +1 / -1 where the line is strictly monotone; --check-trends
    exits 1 on it and 0 once the two offending lines are made monotone;
  - an angle study (x in degrees from radians, a series axis of named variants);
  - a single-case study on a categorical axis; a repeated-impact study (x = impact, impacts.csv);
  - without matplotlib (an import blocker on PYTHONPATH): exit 3 with the install hint, report.md
    written without images, and --check-trends still judging;
  - a folder without study.json and a plot naming no axis: exit 2 with the file named.
Exits non-zero on the first failure.
"""
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

from checks import check

SRC = os.path.abspath(sys.argv[1]) if len(sys.argv) == 2 else sys.exit(__doc__)
TOOL = os.path.join(SRC, "tools", "study_report.py")
PY = sys.executable or "/usr/bin/python3"

sys.path.insert(0, os.path.join(SRC, "tools"))
import study_report  # noqa: E402  (the unit table, tested directly)


def write_png(path, w, h, rgb):
    """A w x h RGB PNG of a horizontal gradient towards `rgb` (no PIL: zlib and struct)."""
    rows = b"".join(b"\x00" + bytes(int(c * (0.4 + 0.6 * x / (w - 1))) for x in range(w) for c in rgb) for _ in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    return struct.unpack(">II", head[16:24])


def case_name(axes):
    return "__".join(f"{k}={re.sub(r'[^A-Za-z0-9._-]', '_', v)}" for k, v in axes)


def make_study(out, meta, axes, cases, metrics, pictures=(), with_png=None, impacts=None, json_status=None):
    """axes: [(name, label, unit, [(label, numeric SI or None)])]; cases: [({axis: label}, status)];
    metrics: {case name: {metric: SI value or '' or 'nan'}}; impacts: {case name: [{metric: value}]};
    json_status: the status study.json gives every case (as written before the runs), study.csv
    having the real one."""
    os.makedirs(out, exist_ok=True)
    jaxes = [{"name": n, "label": lab, "unit": u, "values": [{"label": v, "text": v, "numeric": num} for v, num in vals]}
             for n, lab, u, vals in axes]
    num_of = {n: dict(vals) for n, _, _, vals in axes}
    jcases = []
    for ax, status in cases:
        name = case_name([(n, ax[n]) for n, _, _, _ in axes])
        jcases.append({"name": name, "dir": f"cases/{name}", "axes": ax,
                       "numeric": {n: num_of[n][ax[n]] for n in ax}, "status": status})
    j = dict(meta, axes=jaxes, pictures=list(pictures),
             cases=[dict(c, status=json_status or c["status"]) for c in jcases])
    with open(os.path.join(out, "study.json"), "w") as f:
        json.dump(j, f, indent=1)
    keys = sorted({k for m in metrics.values() for k in m})
    with open(os.path.join(out, "study.csv"), "w") as f:
        f.write(",".join(["case"] + [n for n, _, _, _ in axes] + ["status", "wall_seconds"] + keys) + "\n")
        for c in jcases:
            m = metrics.get(c["name"], {})
            done = c["status"] in ("completed", "interrupted") and c["name"] in metrics
            f.write(",".join([c["name"]] + [c["axes"][n] for n, _, _, _ in axes] + [c["status"], "12.5" if done else ""]
                             + [str(m.get(k, "")) if done else "" for k in keys]) + "\n")
    if impacts:
        ikeys = sorted({k for recs in impacts.values() for r in recs for k in r})
        with open(os.path.join(out, "impacts.csv"), "w") as f:
            f.write(",".join(["case"] + [n for n, _, _, _ in axes] + ["impact"] + ikeys) + "\n")
            for c in jcases:
                for i, r in enumerate(impacts.get(c["name"], [])):
                    f.write(",".join([c["name"]] + [c["axes"][n] for n, _, _, _ in axes] + [str(i + 1)]
                                     + [str(r.get(k, "")) for k in ikeys]) + "\n")
    for k, c in enumerate(jcases):
        if with_png is not None and with_png(c):
            for p in pictures:
                write_png(os.path.join(out, c["dir"], "images", p + ".png"), 60, 40, (40 + 25 * k % 200, 90, 200))
    return jcases


def run(out, *flags, env=None):
    p = subprocess.run([PY, TOOL, out, *flags], capture_output=True, text=True, timeout=300, env=env)
    return p.returncode, p.stdout + p.stderr


def table(md, title):
    """The markdown table under the heading `title`: (header cells, rows of cells)."""
    sec = md.split(f"## {title}\n", 1)[1]
    lines = [ln for ln in sec.split("\n## ")[0].splitlines() if ln.startswith("|")]
    split = [[c.strip() for c in re.split(r"(?<!\\)\|", ln)[1:-1]] for ln in lines]
    return split[0], split[2:]


# ---------------------------------------------------------------------------------------------
# units: what the plots and the table divide by

for unit, factor in [("mg", 1e-6), ("kg", 1.0), ("g", 1e-3), ("um", 1e-6), ("µm", 1e-6), ("mm", 1e-3),
                     ("mm^2", 1e-6), ("mm2", 1e-6), ("m^2", 1.0), ("MPa", 1e6), ("GPa", 1e9), ("N", 1.0),
                     ("m/s", 1.0), ("km/h", 1 / 3.6), ("deg", math.pi / 180), ("rad", 1.0), ("us", 1e-6),
                     ("ms", 1e-3), ("", 1.0), ("-", 1.0), ("%", 0.01), ("J/m^2", 1.0), ("mJ", 1e-3)]:
    got = study_report.unit_factor(unit)
    check(got is not None and abs(got - factor) <= 1e-12 * factor, f"unit {unit!r} is {factor:g} SI", f"got {got}")
check(study_report.unit_factor("furlong") is None, "an unknown unit is reported as unknown")
check(study_report.pretty_unit("um") == "µm" and study_report.pretty_unit("mm^2") == "mm²"
      and study_report.pretty_unit("deg") == "°", "units are shown as µm, mm², °")

tmp = tempfile.mkdtemp(prefix="pdlee-study-report-")
print(f"study folders in {tmp} (removed when every check passes, unless PDLEE_KEEP_TMP is set)")

# ---------------------------------------------------------------------------------------------
# A: velocity x parameter set (panels), as section 5.2

SPEEDS = [("30 m/s", 30.0), ("50 m/s", 50.0), ("70 m/s", 70.0), ("100 m/s", 100.0), ("120 m/s", 120.0)]
SETS = [("replication", None), ("literature", None)]
META_A = {"name": "s5_2_velocity", "description": "Impact velocity effect (section 5.2, Figs. 15-17)",
          "study_file": "scenarios/studies/s5_2_velocity.yaml", "scenario": "../blade/leading_edge_sand_impact.yaml",
          "scale": 2.0, "plot": {"x": "speed", "series": [], "panels": "set"},
          "figures": [
              {"y": "mass_removed", "unit": "mg", "label": "total mass loss", "paper": "Fig. 16a", "trend": "increasing"},
              {"y": "mean_displacement_free", "unit": "um", "label": "mean displacement", "paper": "Fig. 16b",
               "trend": "increasing"},
              {"y": "max_von_mises_per_particle", "unit": "MPa", "label": "max stress per particle", "paper": "Fig. 17a",
               "trend": "decreasing"},
              {"y": "peak_force_per_particle", "unit": "N", "label": "max force per particle", "paper": "Fig. 17b",
               "trend": "increasing"},
              {"y": "erosion_ratio", "unit": "", "label": "erosion ratio", "paper": "", "trend": None}]}
# per (set, speed index): mass mg, displacement um, stress MPa, force N, status; the interrupted case
# has metrics (of its part of the run) that would break every trend of its panel if it were plotted
VALUES_A = {"replication": [(1, 2, 80, 10, "completed"), (2, 3, 60, 20, "completed"), (4, 5, 50, 30, "completed"),
                            (8, 9, 40, 40, "completed"), (None, None, None, None, "pending")],
            "literature": [(0.5, 6, 90, 15, "completed"), (0.5, 4, 70, 12, "completed"), (1.5, 2, 70, 30, "completed"),
                           (0.1, 0.1, 99, 1, "interrupted"), (None, None, None, None, "failed")]}


def study_a(out, fixed=False):
    cases, metrics = [], {}
    for st, _ in SETS:
        for k, (sp, _) in enumerate(SPEEDS):
            mass, disp, mises, force, status = VALUES_A[st][k]
            cases.append(({"speed": sp, "set": st}, status))
            if mass is not None:
                if fixed and st == "literature" and k < 3:
                    force = [15, 20, 30][k]
                    disp = [2, 4, 6][k]
                metrics[case_name([("speed", sp), ("set", st)])] = {
                    "mass_removed": mass * 1e-6, "mean_displacement_free": disp * 1e-6,
                    "max_von_mises_per_particle": mises * 1e6, "peak_force_per_particle": float(force),
                    "erosion_ratio": "nan" if k == 1 else 0.1 * k, "rebound_speed": 20.0}
    return make_study(out, META_A, [("speed", "impact velocity", "m/s", SPEEDS), ("set", "parameter set", "", SETS)],
                      cases, metrics, pictures=["damage_top"],
                      with_png=lambda c: c["status"] == "completed" and c["name"] != "speed=50_m_s__set=replication")


A = os.path.join(tmp, "a")
cases_a = study_a(A)
rc, log = run(A)
check(rc == 0, "velocity study: study_report exits 0", log[-2000:])
for f in ["fig16a_mass_removed", "fig16b_mean_displacement_free", "fig17a_max_von_mises_per_particle",
          "fig17b_peak_force_per_particle", "erosion_ratio", "figures", "pictures_damage_top"]:
    size = png_size(os.path.join(A, "plots", f + ".png"))
    check(size is not None and size[0] > 300 and size[1] > 200, f"plots/{f}.png is a PNG", f"size {size}")
w1 = png_size(os.path.join(A, "plots", "fig16a_mass_removed.png"))[0]
mw, mh = png_size(os.path.join(A, "plots", "pictures_damage_top.png"))
check(mw > mh, "the montage has the four speeds along and the two sets down (wider than tall)", f"{mw} x {mh}")
md = open(os.path.join(A, "report.md")).read()
check(md.startswith("# s5_2_velocity\n") and "Impact velocity effect" in md and "s5_2_velocity.yaml" in md
      and "leading_edge_sand_impact.yaml" in md and "scale: 2" in md, "the report names the study, its file, scenario, scale")
head, rows = table(md, "Cases")
check(len(rows) == 10 and sorted(r[0].strip("`") for r in rows) == sorted(c["name"] for c in cases_a),
      "the cases table has every case, the pending, failed and interrupted ones too", f"{[r[0] for r in rows]}")
col = {h: i for i, h in enumerate(head)}
check("total mass loss (mg)" in col and "max stress per particle (MPa)" in col and "mean displacement (µm)" in col
      and "impact velocity (m/s)" in col, "the table's metric columns are in the figures' display units", f"{head}")
byname = {r[0].strip("`"): r for r in rows}
r = byname["speed=70_m_s__set=replication"]
check(r[col["impact velocity (m/s)"]] == "70" and r[col["total mass loss (mg)"]] == "4"
      and r[col["max stress per particle (MPa)"]] == "50" and r[col["mean displacement (µm)"]] == "5"
      and r[col["status"]] == "completed" and r[col["wall time (s)"]] == "12.5",
      "a completed case's row: 70 m/s, 4 mg, 50 MPa, 5 µm, 12.5 s", f"{r}")
r = byname["speed=120_m_s__set=replication"]
check(r[col["status"]] == "pending" and r[col["total mass loss (mg)"]] == "", "the pending case is listed with no metrics", f"{r}")
check(byname["speed=120_m_s__set=literature"][col["status"]] == "failed", "the failed case is listed as failed")
r = byname["speed=100_m_s__set=literature"]
check(r[col["status"]] == "interrupted" and r[col["total mass loss (mg)"]] == "0.1",
      "the interrupted case is listed with its partial metrics", f"{r}")
check(byname["speed=50_m_s__set=replication"][col["erosion ratio"]] == "", "a NaN cell is left empty")
for f in ["fig16a_mass_removed", "figures", "pictures_damage_top"]:
    check(f"](plots/{f}.png)" in md, f"report.md embeds plots/{f}.png")
check("speed=50_m_s__set=replication: no cases/speed=50_m_s__set=replication/images/damage_top.png" in md
      and "speed=120_m_s__set=replication: no cases/speed=120_m_s__set=replication/images/damage_top.png (pending)" in md,
      "the montage's missing pictures are noted (a completed case's and the pending one's)")

data = json.load(open(os.path.join(A, "plots", "plot_data.json")))
pan = {p["panel"]: p["lines"] for p in data["fig16a_mass_removed"]["panels"]}
check(set(pan) == {"replication", "literature"} and len(pan["replication"]) == 1 and len(pan["literature"]) == 1,
      "Fig. 16a: one line in each of the two panels")
rep = pan["replication"][0]["points"]
lit = pan["literature"][0]["points"]
check([p[0] for p in rep] == [30, 50, 70, 100] and all(abs(p[1] - q) < 1e-9 for p, q in zip(rep, [1, 2, 4, 8])),
      "Fig. 16a replication: x in m/s, y in mg", f"{rep}")
check([p[0] for p in lit] == [30, 50, 70], "Fig. 16a literature: the interrupted 100 m/s and the failed 120 m/s cases are not plotted",
      f"{lit}")
er = {p["panel"]: p["lines"] for p in data["erosion_ratio"]["panels"]}
check([p[0] for p in er["replication"][0]["points"]] == [30, 70, 100], "a NaN metric drops only that point")

head, rows = table(md, "Trends")
col = {h: i for i, h in enumerate(head)}
verdict = {(r[col["figure"]], r[col["panel"]]): r for r in rows}
check(len(rows) == 8, "Trends: a row per stated-trend figure and panel (4 x 2), none for the trendless one", f"{len(rows)}")
rho = {k: float(r[col["Spearman ρ"]]) for k, r in verdict.items() if r[col["Spearman ρ"]] != "-"}


def v(fig, panel):
    return verdict[(fig, f"parameter set: {panel}")]


r = v("Fig. 16a", "replication")
check("follows (strictly)" in r[col["verdict"]] and r[col["Spearman ρ"]] == "1" and r[col["strictly monotone"]] == "yes",
      "strictly increasing mass: follows (strictly), rho = 1", f"{r}")
r = v("Fig. 16a", "literature")
check("follows (with ties)" in r[col["verdict"]] and r[col["strictly monotone"]] == "no" and r[col["monotone"]] == "yes"
      and r[col["points"]] == "3", "increasing with a tie (0.5, 0.5, 1.5 mg): follows (with ties), 3 points", f"{r}")
check(abs(rho[("Fig. 16a", "parameter set: literature")] - math.sqrt(3) / 2) < 1e-3,
      "Spearman with a tie: average ranks (1.5, 1.5, 3) give rho = sqrt(3)/2 = 0.866")
r = v("Fig. 17a", "replication")
check("follows (strictly)" in r[col["verdict"]] and r[col["Spearman ρ"]] == "-1", "strictly decreasing stress: follows, rho = -1", f"{r}")
r = v("Fig. 17b", "literature")
check(r[col["verdict"]].startswith("✗") and "not monotone" in r[col["verdict"]] and r[col["monotone"]] == "no",
      "force 15, 12, 30 N against a stated increase: does not follow (not monotone)", f"{r}")
rho = float(r[col["Spearman ρ"]])
check(abs(rho - 0.5) < 1e-9, "its Spearman rho is 0.5 (ranks 2,1,3 against 1,2,3)", f"{rho}")
r = v("Fig. 16b", "literature")
check("opposite" in r[col["verdict"]] and r[col["Spearman ρ"]] == "-1", "displacement 6, 4, 2 µm against a stated increase: the opposite trend", f"{r}")

rc, log = run(A, "--check-trends")
check(rc == 1, "--check-trends exits 1 when a stated trend does not hold", f"rc {rc}\n{log[-1500:]}")
check(re.search(r"FAIL Fig\. 17b: peak_force_per_particle increasing \[parameter set: literature\]", log) is not None
      and log.count("FAIL") == 2, "--check-trends prints the two failing lines", log[-1500:])

A2 = os.path.join(tmp, "a2")
study_a(A2, fixed=True)
rc, log = run(A2, "--check-trends")
check(rc == 0 and "FAIL" not in log, "--check-trends exits 0 once every line follows its trend", f"rc {rc}\n{log[-1500:]}")

# ---------------------------------------------------------------------------------------------
# C: angle (degrees from radians) x position variants as series

ANG = [(f"{d} deg", math.radians(d)) for d in (15, 30, 45, 60, 75, 90)]
POS = [("apex", None), ("side", None)]
C = os.path.join(tmp, "c")
cases, metrics = [], {}
for p, _ in POS:
    for k, (a, _) in reversed(list(enumerate(ANG))):  # (study.json's order is not the x order)
        cases.append(({"angle": a, "position": p}, "completed"))
        metrics[case_name([("angle", a), ("position", p)])] = {"mass_removed": (k + 1) * (1e-6 if p == "apex" else 2e-6)}
make_study(C, {"name": "s5_5_position", "description": "", "study_file": "x.yaml", "scenario": "s.yaml", "scale": 1,
               "plot": {"x": "angle", "series": ["position"], "panels": None},
               "figures": [{"y": "mass_removed", "unit": "mg", "label": "total mass loss", "paper": "Fig. 26a", "trend": "increasing"}]},
           [("angle", "impact angle", "deg", ANG), ("position", "impact position", "", POS)], cases, metrics,
           pictures=["damage_top"], with_png=lambda c: True, json_status="pending")
rc, log = run(C, "--check-trends")
check(rc == 0 and log.count("ok  ") == 2, "angle study: --check-trends exits 0 (both positions increase, cases listed "
      "pending in study.json but completed in study.csv)", log[-1500:])
lines = json.load(open(os.path.join(C, "plots", "plot_data.json")))["fig26a_mass_removed"]["panels"][0]["lines"]
check([ln["label"] for ln in lines] == ["apex", "side"], "a line per position, labelled by the variant", f"{[ln['label'] for ln in lines]}")
check(all(abs(p[0] - d) < 1e-9 for p, d in zip(lines[0]["points"], (15, 30, 45, 60, 75, 90))),
      "x in degrees (from the axis' radians)", f"{lines[0]['points']}")
mw, mh = png_size(os.path.join(C, "plots", "pictures_damage_top.png"))
check(mw > 2 * mh, "the angle montage: six angles along, two positions down", f"{mw} x {mh}")
md = open(os.path.join(C, "report.md")).read()
check("| `angle=15_deg__position=apex` | 15 | apex |" in md, "the table shows the angle as 15 (the header says °)")

# ---------------------------------------------------------------------------------------------
# D: one case on a categorical axis

D = os.path.join(tmp, "d")
make_study(D, {"name": "one", "description": "one case", "study_file": "", "scenario": "s.yaml", "scale": 1,
               "plot": {"x": "position", "series": [], "panels": None},
               "figures": [{"y": "crater_depth", "unit": "mm", "label": "crater depth", "paper": "", "trend": "increasing"}]},
           [("position", "impact position", "", [("apex", None)])], [({"position": "apex"}, "completed")],
           {}, pictures=["damage_top", "stress_side"], with_png=lambda c: True, json_status="pending")
os.remove(os.path.join(D, "study.csv"))  # (a study still at its first case)
with open(os.path.join(D, "cases", "position=apex", "summary.json"), "w") as f:
    json.dump({"status": "completed", "metrics": {"crater_depth": 2e-4, "mass_convention": "sphere"},
               "impactors": [{"restitution_normal": 0.5}], "timing": {"wall_s": 3.25}}, f)
os.remove(os.path.join(D, "cases", "position=apex", "images", "stress_side.png"))  # a picture the scenario lacks
rc, log = run(D, "--check-trends")
check(rc == 0 and "too few points" in log and "n=1" in log,
      "a single case read from its summary.json: runs, the trend has too few points to judge", log[-1500:])
pts = json.load(open(os.path.join(D, "plots", "plot_data.json")))["crater_depth"]["panels"][0]["lines"][0]["points"]
check(pts == [[0.0, 0.2, "position=apex"]], "a categorical x sits at its index; y in mm", f"{pts}")
md = open(os.path.join(D, "report.md")).read()
check("(no case has this picture yet)" in md and "no cases/position=apex/images/stress_side.png" in md,
      "a picture no case has is reported, not drawn")

# ---------------------------------------------------------------------------------------------
# F: repeated impacts (x = impact, impacts.csv), Figs. 28-29

F = os.path.join(tmp, "f")
SP = [("60 m/s", 60.0), ("80 m/s", 80.0)]
imp = {"speed=60_m_s": [{"mass_removed": 1e-6 * n, "mean_displacement_free": 1e-6 * n} for n in (1, 2, 3, 4, 5)],
       "speed=80_m_s": [{"mass_removed": 2e-6 * n, "mean_displacement_free": 1e-6 * n * (-1) ** n} for n in (1, 2, 3, 4, 5)]}
make_study(F, {"name": "s5_6_repeated", "description": "five impacts", "study_file": "", "scenario": "s.yaml", "scale": 1,
               "plot": {"x": "impact", "series": [], "panels": None},
               "figures": [{"y": "mass_removed", "unit": "mg", "label": "total mass loss", "paper": "Fig. 29a", "trend": "increasing"},
                           {"y": "mean_displacement_free", "unit": "um", "label": "mean displacement", "paper": "Fig. 29b",
                            "trend": "increasing"}]},
           [("speed", "impact velocity", "m/s", SP)], [({"speed": "60 m/s"}, "completed"), ({"speed": "80 m/s"}, "completed")],
           {k: v[-1] for k, v in imp.items()}, pictures=["damage_top"], with_png=lambda c: True, impacts=imp)
rc, log = run(F, "--check-trends")
check(rc == 1 and log.count("FAIL") == 1 and re.search(r"FAIL Fig\. 29b.*\[80 m/s\]", log) is not None,
      "impacts: the alternating displacement of one case fails, the rest follow", log[-1500:])
lines = json.load(open(os.path.join(F, "plots", "plot_data.json")))["fig29a_mass_removed"]["panels"][0]["lines"]
check([ln["label"] for ln in lines] == ["60 m/s", "80 m/s"] and [p[0] for p in lines[1]["points"]] == [1, 2, 3, 4, 5]
      and abs(lines[1]["points"][4][1] - 10) < 1e-9, "a line per case against the impact number, y in mg", f"{lines}")
check(png_size(os.path.join(F, "plots", "fig29a_mass_removed.png")) is not None, "plots/fig29a_mass_removed.png written")

# ---------------------------------------------------------------------------------------------
# G: without matplotlib

block = os.path.join(tmp, "block", "matplotlib")
os.makedirs(block)
with open(os.path.join(block, "__init__.py"), "w") as f:
    f.write("raise ImportError('blocked by test_study_report.py')\n")
env = dict(os.environ, PYTHONPATH=os.path.dirname(block))
G = os.path.join(tmp, "g")
study_a(G)
rc, log = run(G, env=env)
check(rc == 3 and "python3-matplotlib" in log, "without matplotlib: exit 3 with the install hint", f"rc {rc}\n{log[-800:]}")
md = open(os.path.join(G, "report.md")).read()
check("![" not in md and "python3-matplotlib" in md and len(table(md, "Cases")[1]) == 10 and "✗" in md,
      "without matplotlib: report.md has the table and trends, no images")
check(not os.path.exists(os.path.join(G, "plots", "figures.png")), "without matplotlib: no plots")
rc, log = run(G, "--check-trends", env=env)
check(rc == 1 and log.count("FAIL") == 2, "without matplotlib: --check-trends still judges (exit 1)", f"rc {rc}\n{log[-800:]}")

# ---------------------------------------------------------------------------------------------
# H: bad folders

rc, log = run(os.path.join(tmp, "nothing"))
check(rc == 2 and "study.json: not found" in log, "no study.json: exit 2 naming it", log[-500:])
H = os.path.join(tmp, "h")
study_a(H)
j = json.load(open(os.path.join(H, "study.json")))
j["plot"]["x"] = "sped"
json.dump(j, open(os.path.join(H, "study.json"), "w"))
rc, log = run(H)
check(rc == 2 and "plot.x 'sped' is not an axis" in log and "study.json" in log, "plot.x naming no axis: exit 2", log[-500:])

if not os.environ.get("PDLEE_KEEP_TMP"):  # (set it to look at the folders and their plots)
    shutil.rmtree(tmp)
print(f"all {__import__('checks').count} checks passed")
