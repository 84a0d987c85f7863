#!/usr/bin/python3
"""End-to-end check of what `pdlee run` writes (ctest: cli.run_outputs).

usage: test_run_outputs.py PDLEE_BINARY PROJECT_SOURCE_DIR

Runs tests/fixtures/good/fracture_plate.yaml (a small fracturing 3-layer plate) into a
temporary folder and checks summary.json, timeseries.csv, resolved.yaml (accepted by
`pdlee check`, re-running it reproduces the metrics), run.pvd + every snapshot .vtu (read
with VTK), and the PNG pictures. Then interrupts a longer run with SIGINT and checks that it
exits 130 and leaves every file complete and readable.

Needs Debian's python3 with python3-vtk9, numpy and matplotlib (/usr/bin/python3).
Prints each check; exits non-zero on the first failure.
"""
import csv
import glob
import json
import math
import os
import re
import signal
import struct
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import checks
from checks import check

import numpy as np

try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError as e:  # pragma: no cover
    sys.exit(f"FAIL: cannot import vtk ({e}); run with /usr/bin/python3 (python3-vtk9)")

PDLEE = os.path.abspath(sys.argv[1])
SRC = os.path.abspath(sys.argv[2])
FIXTURE = os.path.join(SRC, "tests", "fixtures", "good", "fracture_plate.yaml")

# What the fixture asks for (keep in sync with fracture_plate.yaml).
BOX_MIN, BOX_MAX = np.zeros(3), np.array([20e-3, 10e-3, 20e-3])
# (stress_sequence: a montage of 2 x 2 panels of 200 x 150 with a 170 px colour bar, 58 px title, 48 px scale bar)
IMAGES = {"damage_iso": (400, 300), "damage_section": (480, 360), "stress_sequence": (2 * 200 + 170, 58 + 2 * 150 + 48)}
MATERIALS = ["gelcoat", "csm", "glass_epoxy"]
LAYERS = 3
LAYER_NAMES = ["gelcoat", "csm", "glass_epoxy"]
# Pairs of materials some bond joins: the 2 mm csm layer is thinner than the 3 mm horizon, so
# gelcoat and glass-epoxy bond across it.
INTERFACES = ["gelcoat_csm", "gelcoat_glass_epoxy", "csm_glass_epoxy"]
# Bonds crossing a lattice plane per unit area (docs/model.md): the offsets of the 3.0001 dx stencil
# with n_z > 0 cross it sum(n_z) = 70 times per lattice column of 1 mm x 1 mm.
CROSS_BONDS_PER_AREA = 70 / 1e-3**2

# Passive OpenMP waiting: on a loaded machine (ctest -j, 2 cores) spinning threads slow a
# multi-threaded run ten-fold. Results do not depend on it.
os.environ.setdefault("OMP_WAIT_POLICY", "passive")

# Point fields of every snapshot: name -> number of components.
FIELDS = {"displacement": 3, "velocity": 3, "force": 3, "damage": 1, "material": 1, "layer": 1,
          "stress": 9, "von_mises": 1, "mass": 1}
TS_COLUMNS = ["time", "step", "dt", "kinetic_energy", "bond_energy", "contact_energy", "released_energy",
              "plastic_energy", "external_work", "total_energy", "broken_bonds", "damaged_particles",
              "mass_removed", "mean_displacement", "max_force_per_particle", "max_von_mises_per_particle"]





def run(args, timeout=60, **kw):
    t0 = time.monotonic()
    p = subprocess.run([PDLEE] + args, capture_output=True, text=True, timeout=timeout, **kw)
    return p, time.monotonic() - t0


def get(d, path):
    for k in path.split("."):
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


# ---------------------------------------------------------------------------------------------
def check_summary(s, label):
    for key in ["particles", "bonds", "particles_per_material", "status", "derived.dt_stable", "derived.dt_initial",
                "derived.dt_min", "derived.dt_max", "derived.dt_last", "derived.steps_planned", "derived.steps_run",
                "derived.materials", "derived.interfaces", "metrics.mass_removed",
                "metrics.mean_displacement", "metrics.max_force_per_particle", "metrics.max_von_mises_per_particle",
                "metrics.damaged_particles", "metrics.broken_bonds", "timing.wall_s", "timing.ns_per_bond_step"]:
        check(get(s, key) is not None, f"{label}: summary.json has {key}")
    n = s["particles"]
    check(isinstance(n, int) and n > 0, f"{label}: particles > 0", n)
    check(isinstance(s["bonds"], int) and s["bonds"] > 0, f"{label}: bonds > 0", s["bonds"])
    ppm = s["particles_per_material"]
    check(sorted(ppm) == sorted(MATERIALS), f"{label}: particles_per_material names", list(ppm))
    check(all(isinstance(v, int) and v > 0 for v in ppm.values()), f"{label}: every material has particles", ppm)
    check(sum(ppm.values()) == n, f"{label}: particles == sum of particles_per_material", f"{sum(ppm.values())} vs {n}")
    d = s["derived"]
    check(is_num(d["dt_stable"]) and d["dt_stable"] > 0, f"{label}: derived.dt_stable > 0", d["dt_stable"])
    check(is_num(d["dt_initial"]) and 0 < d["dt_initial"] <= d["dt_stable"],
          f"{label}: 0 < derived.dt_initial <= dt_stable", f"{d['dt_initial']} vs {d['dt_stable']}")
    # a fixed step: every step is dt_initial but the last, shortened to end at time.end (by rounding only)
    for k in ["dt_min", "dt_max", "dt_last"]:
        check(math.isclose(d[k], d["dt_initial"], rel_tol=1e-9), f"{label}: fixed step: derived.{k} == dt_initial",
              f"{d[k]} vs {d['dt_initial']}")
    check(isinstance(d["steps_planned"], int) and d["steps_planned"] > 0, f"{label}: derived.steps_planned > 0",
          d["steps_planned"])
    check(sorted(d["materials"]) == sorted(MATERIALS), f"{label}: derived.materials names", list(d["materials"]))
    for name, q in list(d["materials"].items()) + list(d["interfaces"].items()):
        for k in ["micromodulus", "critical_stretch", "effective_youngs_modulus", "effective_fracture_energy"]:
            if name in d["materials"] or k in q:
                check(is_num(q.get(k)) and q[k] > 0, f"{label}: derived {name}.{k} > 0", q.get(k))
    check(isinstance(d["interfaces"], dict) and len(d["interfaces"]) >= 2, f"{label}: derived.interfaces listed",
          d["interfaces"])
    for pair in ["gelcoat/csm", "csm/glass_epoxy"]:
        check(pair in d["interfaces"], f"{label}: derived.interfaces has {pair}", list(d["interfaces"]))
    m = s["metrics"]
    check(is_num(m["mass_removed"]) and m["mass_removed"] >= 0, f"{label}: metrics.mass_removed >= 0",
          m["mass_removed"])
    check(is_num(m["mean_displacement"]) and m["mean_displacement"] > 0, f"{label}: metrics.mean_displacement > 0",
          m["mean_displacement"])
    check(is_num(m["max_force_per_particle"]) and m["max_force_per_particle"] > 0,
          f"{label}: metrics.max_force_per_particle > 0", m["max_force_per_particle"])
    check(is_num(m["max_von_mises_per_particle"]) and m["max_von_mises_per_particle"] > 0,
          f"{label}: metrics.max_von_mises_per_particle > 0", m["max_von_mises_per_particle"])
    check(isinstance(m["damaged_particles"], int) and 0 <= m["damaged_particles"] <= n,
          f"{label}: 0 <= metrics.damaged_particles <= particles", m["damaged_particles"])
    check(isinstance(m["broken_bonds"], int) and 0 <= m["broken_bonds"] <= s["bonds"],
          f"{label}: 0 <= metrics.broken_bonds <= bonds", m["broken_bonds"])
    t = s["timing"]
    check(is_num(t["wall_s"]) and t["wall_s"] > 0, f"{label}: timing.wall_s > 0", t["wall_s"])
    check(is_num(t["ns_per_bond_step"]) and t["ns_per_bond_step"] > 0, f"{label}: timing.ns_per_bond_step > 0",
          t["ns_per_bond_step"])


def read_timeseries(path, label):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    check(len(rows) >= 3, f"{label}: timeseries.csv has a header and rows", len(rows))
    header = rows[0]
    for c in TS_COLUMNS:
        check(c in header, f"{label}: timeseries.csv has column {c}", header)
    width = len(header)
    check(all(len(r) == width for r in rows[1:]), f"{label}: every timeseries row has {width} fields")
    data = {c: [] for c in header}
    for r in rows[1:]:
        for c, v in zip(header, r):
            data[c].append(float(v))
    check(all(math.isfinite(v) for col in data.values() for v in col), f"{label}: timeseries values are finite")
    t = data["time"]
    check(all(b > a for a, b in zip(t, t[1:])), f"{label}: timeseries time strictly increasing")
    st = data["step"]
    check(all(b > a for a, b in zip(st, st[1:])), f"{label}: timeseries step strictly increasing")
    bb = data["broken_bonds"]
    check(all(b >= a for a, b in zip(bb, bb[1:])), f"{label}: timeseries broken_bonds never decreases")
    return data


def read_pvd(path, label):
    root = ET.parse(path).getroot()
    ds = root.findall("./Collection/DataSet")
    check(len(ds) >= 1, f"{label}: run.pvd lists datasets", len(ds))
    entries = [(float(e.get("timestep")), e.get("file")) for e in ds]
    files = [f for _, f in entries]
    check(len(set(files)) == len(files), f"{label}: run.pvd lists each file once", files)
    times = [t for t, _ in entries]
    check(all(b > a for a, b in zip(times, times[1:])), f"{label}: run.pvd timesteps strictly increasing", times)
    return entries


def read_vtu(path):
    """Reads a .vtu with VTK; any error VTK reports (it only logs them) fails the check."""
    errors = []
    r = vtk.vtkXMLUnstructuredGridReader()
    r.AddObserver("ErrorEvent", lambda obj, ev: errors.append(ev))
    r.SetFileName(path)
    r.Update()
    check(not errors and r.GetErrorCode() == 0, f"VTK reads {os.path.basename(path)} without errors",
          f"{len(errors)} error(s), error code {r.GetErrorCode()}")
    return r, r.GetOutput()


def check_vtus(out, entries, s, label, ts=None):
    n = s["particles"]
    on_disk = sorted(os.path.relpath(p, out) for p in glob.glob(os.path.join(out, "snapshots", "*.vtu")))
    check(sorted(f for _, f in entries) == on_disk, f"{label}: run.pvd lists every snapshot .vtu and no other",
          f"pvd {sorted(f for _, f in entries)} vs disk {on_disk}")
    check(s["outputs"]["snapshots"] == len(on_disk), f"{label}: summary outputs.snapshots == number of .vtu",
          f"{s['outputs']['snapshots']} vs {len(on_disk)}")
    ref0 = None
    last = None
    steps_seen = []
    for t, f in entries:
        p = os.path.join(out, f)
        r, g = read_vtu(p)
        what = f"{label}: {f}"
        check(r.GetErrorCode() == 0 and g is not None and g.GetNumberOfPoints() == n,
              f"{what} loads with {n} points", g.GetNumberOfPoints() if g else None)
        check(g.GetNumberOfCells() == n, f"{what} has {n} vertex cells", g.GetNumberOfCells())
        pd = g.GetPointData()
        a = {}
        for name, comps in FIELDS.items():
            arr = pd.GetArray(name)
            check(arr is not None, f"{what} has field {name}")
            check(arr.GetNumberOfTuples() == n and arr.GetNumberOfComponents() == comps,
                  f"{what} field {name}: {n} x {comps}", f"{arr.GetNumberOfTuples()} x {arr.GetNumberOfComponents()}")
            a[name] = vtk_to_numpy(arr).reshape(n, comps) if comps > 1 else vtk_to_numpy(arr).reshape(n)
            check(np.all(np.isfinite(a[name])), f"{what} field {name} finite")
        tv = g.GetFieldData().GetArray("TimeValue")
        check(tv is not None and abs(tv.GetValue(0) - t) <= 1e-9 * max(abs(t), 1e-12),
              f"{what} TimeValue matches run.pvd timestep", f"{tv.GetValue(0) if tv else None} vs {t}")
        dmg = a["damage"]
        check(dmg.min() >= 0.0 and dmg.max() <= 1.0, f"{what} damage within [0, 1]", f"[{dmg.min()}, {dmg.max()}]")
        check(set(np.unique(a["material"])) <= set(range(len(MATERIALS))), f"{what} material ids valid")
        check(set(np.unique(a["layer"])) <= set(range(LAYERS)), f"{what} layer ids valid")
        check(np.all(a["mass"] > 0), f"{what} mass > 0")
        st = a["stress"].reshape(n, 3, 3)
        # von Mises recomputed from the written tensor must equal the written von_mises field
        dev = st - np.trace(st, axis1=1, axis2=2)[:, None, None] / 3.0 * np.eye(3)
        vm = np.sqrt(1.5 * np.einsum("nij,nij->n", dev, dev))
        scale = max(1.0, float(np.max(np.abs(a["von_mises"]))))
        check(np.allclose(vm, a["von_mises"], rtol=1e-9, atol=1e-9 * scale), f"{what} von_mises = von Mises of the stress tensor")
        if t > 0:
            check(np.max(a["von_mises"]) > 0, f"{what} some stress after the start")
        pts = vtk_to_numpy(g.GetPoints().GetData()).reshape(n, 3)
        ref = pts - a["displacement"]
        tol = 1e-12
        check(np.all(ref >= BOX_MIN - tol) and np.all(ref <= BOX_MAX + tol),
              f"{what} reference positions (points - displacement) inside the box")
        if ref0 is None:
            ref0 = ref
            check(np.max(np.abs(a["displacement"])) == 0.0, f"{what} (first) has zero displacement")
            mats0, layer0, mass0 = a["material"].copy(), a["layer"].copy(), a["mass"].copy()
        else:
            err = np.max(np.abs(ref - ref0))
            check(err <= tol, f"{what} points == reference + displacement (same reference as the first)", err)
            check(np.array_equal(a["material"], mats0) and np.array_equal(a["layer"], layer0)
                  and np.array_equal(a["mass"], mass0), f"{what} material/layer/mass unchanged")
        steps_seen.append(int(os.path.basename(f)[5:13]))
        last = (t, a)
    # Material ids agree with particles_per_material.
    counts = np.bincount(mats0, minlength=len(MATERIALS))
    check([int(c) for c in counts] == [s["particles_per_material"][m] for m in MATERIALS],
          f"{label}: snapshot material counts == particles_per_material", list(counts))
    # The last snapshot is the final state: its fields reproduce the summary metrics.
    t, a = last
    m = s["metrics"]
    check(abs(t - m["time"]) <= 1e-9 * m["time"], f"{label}: last snapshot is at metrics.time", f"{t} vs {m['time']}")
    check(steps_seen[-1] == s["derived"]["steps_run"], f"{label}: last snapshot is step steps_run",
          f"{steps_seen[-1]} vs {s['derived']['steps_run']}")
    nd = int(np.count_nonzero(a["damage"] > 0))
    check(nd == m["damaged_particles"], f"{label}: last snapshot damage>0 count == metrics.damaged_particles",
          f"{nd} vs {m['damaged_particles']}")
    thr = m["damage_threshold"]
    ml = float(a["mass"][a["damage"] > thr].sum())
    check(math.isclose(ml, m["mass_removed"], rel_tol=1e-9, abs_tol=1e-15),
          f"{label}: last snapshot mass with damage > threshold == metrics.mass_removed",
          f"{ml} vs {m['mass_removed']}")
    md = float(np.linalg.norm(a["displacement"], axis=1).mean())
    check(math.isclose(md, m["mean_displacement"], rel_tol=1e-9),
          f"{label}: last snapshot mean |u| == metrics.mean_displacement", f"{md} vs {m['mean_displacement']}")
    check(math.isclose(float(a["von_mises"].max()), m["max_von_mises_per_particle"], rel_tol=1e-9),
          f"{label}: last snapshot max von_mises == metrics.max_von_mises_per_particle (the end of the run)")
    check(float(a["von_mises"].max()) <= m["peak_von_mises_per_particle"] * (1 + 1e-9),
          f"{label}: last snapshot von_mises <= metrics.peak_von_mises_per_particle")
    if ts is not None:
        check(math.isclose(float(a["von_mises"].max()), ts["max_von_mises_per_particle"][-1], rel_tol=1e-9),
              f"{label}: last snapshot max von_mises == last timeseries row")
    for k, name in enumerate(LAYER_NAMES):
        mean = float(a["damage"][a["layer"] == k].mean())
        check(math.isclose(mean, m[f"damage_layer_{name}"], rel_tol=1e-9, abs_tol=1e-15),
              f"{label}: metrics.damage_layer_{name} == mean damage of the last snapshot's layer {k}",
              f"{mean} vs {m[f'damage_layer_{name}']}")
    return len(entries)


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(33)
    if len(head) < 33 or head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


def check_images(out, s, label):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    listed = s["outputs"].get("images", [])
    check(sorted(listed) == sorted(f"{k}.png" for k in IMAGES), f"{label}: summary outputs.images", listed)
    for name, (w, h) in IMAGES.items():
        p = os.path.join(out, "images", name + ".png")
        check(os.path.isfile(p), f"{label}: images/{name}.png exists")
        check(png_size(p) == (w, h), f"{label}: images/{name}.png is a PNG of {w} x {h} (IHDR)", png_size(p))
        img = mpimg.imread(p)
        check(img.shape[0] == h and img.shape[1] == w, f"{label}: images/{name}.png decodes ({img.shape})")
        check(float(img[..., :3].std()) > 0, f"{label}: images/{name}.png is not blank")


def column_table():
    """The rows of `pdlee columns`: (name, summary section or None, 'last row' or 'largest row')."""
    p, _ = run(["columns"])
    check(p.returncode == 0, "pdlee columns exits 0", p.stderr)
    rows = []
    for line in p.stdout.splitlines():
        m = re.match(r"\| `([^`]+)` \| [^|]* \| ([^|]*) \| .* \|$", line)
        if m:
            w = re.match(r"`(\w+)\.[^`]+` \((last row|largest row)\)", m.group(2).strip())
            rows.append((m.group(1), w.group(1) if w else None, w.group(2) if w else None))
    check(len(rows) >= 25, "pdlee columns lists the column table", len(rows))
    return rows


def expand(name):
    if "<interface>" in name:
        return [name.replace("<interface>", x) for x in INTERFACES]
    if "<layer>" in name:
        return [name.replace("<layer>", x) for x in LAYER_NAMES]
    return [name]


def check_column_table(s, ts):
    """Every row of the column table (which docs/outputs.md is, cli.columns_doc_current) reaches
    timeseries.csv in order and summary.json under the same name: the last row's value or the peak."""
    rows = column_table()
    expected = [c for name, _, _ in rows for c in expand(name)]
    check(list(ts) == expected, "timeseries.csv columns == `pdlee columns`, families expanded, in order",
          f"{list(ts)} vs {expected}")
    for name, section, how in rows:
        for c in expand(name):
            if section is None:
                check(c not in s["metrics"] and c not in s["energy"], f"column {c} is not in summary.json")
                continue
            want = ts[c][-1] if how == "last row" else max(ts[c])
            got = s[section].get(c)
            check(is_num(got) and math.isclose(got, want, rel_tol=1e-9, abs_tol=1e-300),
                  f"summary {section}.{c} == the {how} of timeseries {c}", f"{got} vs {want}")


def check_interface_metrics(s, ts):
    m = s["metrics"]
    for x in INTERFACES:
        n = m[f"broken_bonds_{x}"]
        check(isinstance(n, int) and n >= 0, f"metrics.broken_bonds_{x} is a count", n)
        check(math.isclose(m[f"delaminated_area_{x}"], n / (2 * CROSS_BONDS_PER_AREA), rel_tol=1e-12, abs_tol=0),
              f"metrics.delaminated_area_{x} == broken_bonds_{x} / (2 x 70 / dx^2)", m[f"delaminated_area_{x}"])
        col = ts[f"broken_bonds_{x}"]
        check(all(b >= a for a, b in zip(col, col[1:])), f"timeseries broken_bonds_{x} never decreases")
    check(sum(m[f"broken_bonds_{x}"] for x in INTERFACES) <= m["broken_bonds"], "interface bonds <= all broken bonds")
    check(m["broken_bonds_gelcoat_csm"] > 0, "the fixture breaks gelcoat/csm bonds", m["broken_bonds_gelcoat_csm"])


def metrics_of(s):
    return {k: v for k, v in s["metrics"].items()}


# ---------------------------------------------------------------------------------------------
def test_full_run(tmp):
    out = os.path.join(tmp, "run")
    p, dt = run(["run", FIXTURE, "-o", out, "--threads", "1", "--progress", "none"])
    print(p.stdout + p.stderr)
    check(p.returncode == 0, f"pdlee run fixture exits 0 ({dt:.2f} s)", p.returncode)
    for f in ["summary.json", "timeseries.csv", "resolved.yaml", "run.pvd"]:
        check(os.path.isfile(os.path.join(out, f)), f"{f} written")
    leftovers = glob.glob(os.path.join(out, "**", "*.tmp"), recursive=True)
    check(not leftovers, "no temporary files left", leftovers)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    check(s["status"] == "completed", "summary status completed", s["status"])
    check_summary(s, "run")
    check(s["metrics"]["broken_bonds"] > 0, "the fixture breaks bonds", s["metrics"]["broken_bonds"])
    check(s["metrics"]["damaged_particles"] > 0, "the fixture damages particles", s["metrics"]["damaged_particles"])
    check(s["derived"]["steps_run"] == s["derived"]["steps_planned"], "steps_run == steps_planned")
    ts = read_timeseries(os.path.join(out, "timeseries.csv"), "run")
    check(ts["time"][0] == 0.0 and ts["step"][0] == 0, "timeseries starts at t = 0, step 0")
    check(int(ts["step"][-1]) == s["derived"]["steps_run"], "last timeseries row is the last step")
    check(math.isclose(ts["time"][-1], s["metrics"]["time"], rel_tol=1e-9), "last timeseries time == metrics.time")
    check(int(ts["broken_bonds"][-1]) == s["metrics"]["broken_bonds"], "metrics.broken_bonds == last timeseries row",
          f"{s['metrics']['broken_bonds']} vs {ts['broken_bonds'][-1]}")
    check(int(ts["damaged_particles"][-1]) == s["metrics"]["damaged_particles"],
          "metrics.damaged_particles == last timeseries row")
    check(math.isclose(ts["mass_removed"][-1], s["metrics"]["mass_removed"], rel_tol=1e-9, abs_tol=1e-15),
          "metrics.mass_removed == last timeseries row")
    check(math.isclose(ts["mean_displacement"][-1], s["metrics"]["mean_displacement"], rel_tol=1e-9),
          "metrics.mean_displacement == last timeseries row")
    # max_*: the last row (the end of the run); peak_*: every step's peak, at least every row's value
    for name in ("force", "von_mises", "contact_force"):
        mx, pk = f"max_{name}_per_particle", f"peak_{name}_per_particle"
        check(math.isclose(ts[mx][-1], s["metrics"][mx], rel_tol=1e-9, abs_tol=1e-300),
              f"metrics.{mx} == last timeseries row")
        check(all(b >= a * (1 - 1e-9) for a, b in zip(ts[mx], ts[pk])), f"timeseries {pk} >= {mx} on every row")
        check(all(b >= a for a, b in zip(ts[pk], ts[pk][1:])), f"timeseries {pk} never decreases")
        check(math.isclose(ts[pk][-1], s["metrics"][pk], rel_tol=1e-9, abs_tol=1e-300),
              f"metrics.{pk} == last timeseries row")
    check(s["metrics"]["mass_convention"] == "particle", "metrics.mass_convention names the default")
    check(all(math.isclose(v, s["derived"]["dt_initial"], rel_tol=1e-5) for v in ts["dt"]),
          "timeseries dt == derived.dt_initial")
    check_column_table(s, ts)
    check_interface_metrics(s, ts)
    entries = read_pvd(os.path.join(out, "run.pvd"), "run")
    nsnap = check_vtus(out, entries, s, "run", ts)
    check(nsnap >= 3, "at least 3 snapshots written", nsnap)
    check_images(out, s, "run")
    for root, _, files in os.walk(out):
        for f in files:
            path = os.path.join(root, f)
            if os.path.dirname(os.path.relpath(path, out)) != "snapshots":
                check(path in p.stdout, f"the console lists {os.path.relpath(path, out)}")
    check(f"run.pvd ({nsnap} snapshots)" in p.stdout, "the console lists run.pvd with the number of snapshots")

    # resolved.yaml: accepted by `pdlee check`, and running it reproduces the run.
    resolved = os.path.join(out, "resolved.yaml")
    p, _ = run(["check", resolved])
    check(p.returncode == 0, "pdlee check resolved.yaml exits 0", p.stdout + p.stderr)
    check(f"particles: {s['particles']}" in p.stdout, "pdlee check resolved.yaml reports the same particle count")
    out2 = os.path.join(tmp, "rerun")
    p, dt = run(["run", resolved, "-o", out2, "--threads", "2", "--progress", "none", "--quiet", "--no-images",
                 "--set", "output.snapshots=false"])
    check(p.returncode == 0, f"pdlee run resolved.yaml exits 0 ({dt:.2f} s)", p.stdout + p.stderr)
    with open(os.path.join(out2, "summary.json")) as f:
        s2 = json.load(f)
    # Counts must match exactly; floats to 1e-9 relative. resolved.yaml prints SI values with 12
    # significant digits (fmt_si in src/pdlee/scenario/load.cpp), so '3.0001 dx' = 0.0030001000000000003 m
    # comes back as 0.0030001 m and the re-run differs in the last bits; a note says so.
    for k in ["particles", "bonds", "particles_per_material"]:
        check(s2[k] == s[k], f"re-running resolved.yaml gives the same {k}", f"{s2[k]} vs {s[k]}")
    m1, m2 = metrics_of(s), metrics_of(s2)
    check(sorted(m1) == sorted(m2), "re-running resolved.yaml gives the same metric names")
    for k in ["broken_bonds", "damaged_particles", "removed_particles"]:
        check(m2[k] == m1[k], f"re-run of resolved.yaml: metrics.{k} identical", f"{m2[k]} vs {m1[k]}")
    for k in m1:
        if isinstance(m1[k], str):  # (metrics.mass_convention)
            check(m2[k] == m1[k], f"re-run of resolved.yaml: metrics.{k} identical", f"{m2[k]} vs {m1[k]}")
            continue
        check(math.isclose(m2[k], m1[k], rel_tol=1e-9, abs_tol=1e-300),
              f"re-run of resolved.yaml: metrics.{k} equal (1e-9 relative)", f"{m2[k]} vs {m1[k]}")
    for k in ["dt_stable", "dt_initial", "steps_planned", "horizon", "spacing"]:
        check(math.isclose(s2["derived"][k], s["derived"][k], rel_tol=1e-9),
              f"re-run of resolved.yaml: derived.{k} equal (1e-9 relative)")
    for k in s["energy"]:
        check(math.isclose(s2["energy"][k], s["energy"][k], rel_tol=1e-9, abs_tol=1e-12),
              f"re-run of resolved.yaml: energy.{k} equal (1e-9 relative)")
    if m1 != m2 or s["energy"] != s2["energy"]:
        diff = {k: (m1[k], m2[k]) for k in m1 if m1[k] != m2[k]}
        print(f"note: re-running resolved.yaml is not bit-identical (values are written with 12 significant "
              f"digits, src/pdlee/scenario/load.cpp fmt_si): {diff}")
    check(not os.path.exists(os.path.join(out2, "images")), "--no-images writes no pictures (and no images/ folder)")
    check(not os.path.exists(os.path.join(out2, "snapshots")) and not os.path.exists(os.path.join(out2, "run.pvd")),
          "output.snapshots: false writes no snapshots/ folder and no run.pvd")


def start_and_interrupt(args, out, after_s, label, sig=signal.SIGINT):
    """Starts pdlee, waits until it has begun the run (run.pvd written: the SIGINT handler is in
    place by then), sends SIGINT after_s seconds after the start and waits for it to end."""
    t0 = time.monotonic()
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    pvd = os.path.join(out, "run.pvd")
    while not os.path.exists(pvd) and proc.poll() is None and time.monotonic() - t0 < 30:
        time.sleep(0.01)
    time.sleep(max(0.0, after_s - (time.monotonic() - t0)))
    check(proc.poll() is None, f"{label}: still running when SIGINT is sent ({time.monotonic() - t0:.2f} s)",
          proc.poll())
    proc.send_signal(sig)
    try:
        so, se = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        check(False, f"{label}: ends within 30 s of SIGINT")
    return proc.returncode, so, se, time.monotonic() - t0


def test_interrupt(tmp, sig=signal.SIGINT):
    """SIGINT (Ctrl-C) or SIGTERM (a cluster's time limit): the step ends, every file is complete,
    exit 128 + the signal."""
    name = signal.Signals(sig).name
    out = os.path.join(tmp, "interrupted_" + name)
    args = [PDLEE, "run", FIXTURE, "-o", out, "--threads", "1", "--progress", "none",
            "--set", "time.end=2 ms", "--set", "output.interval=100"]
    rc, so, se, dt = start_and_interrupt(args, out, 1.5, "long run", sig)
    print(so + se)
    check(rc == 128 + sig, f"{name}: exit code {128 + sig} ({dt:.2f} s)", rc)
    check("interrupted" in se, f"{name}: says it was interrupted on stderr")
    leftovers = glob.glob(os.path.join(out, "**", "*.tmp"), recursive=True)
    check(not leftovers, "interrupt: no temporary files left", leftovers)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    check(s["status"] == "interrupted", "interrupt: summary.json status interrupted", s["status"])
    check(0 < s["derived"]["steps_run"] < s["derived"]["steps_planned"], "interrupt: 0 < steps_run < steps_planned",
          f"{s['derived']['steps_run']} of {s['derived']['steps_planned']}")
    check_summary(s, "interrupt")
    ts = read_timeseries(os.path.join(out, "timeseries.csv"), "interrupt")
    check(int(ts["step"][-1]) == s["derived"]["steps_run"], "interrupt: last timeseries row is the last step run")
    check(int(ts["broken_bonds"][-1]) == s["metrics"]["broken_bonds"],
          "interrupt: metrics.broken_bonds == last timeseries row")
    p, _ = run(["check", os.path.join(out, "resolved.yaml")])
    check(p.returncode == 0, "interrupt: resolved.yaml accepted by pdlee check", p.stdout + p.stderr)
    entries = read_pvd(os.path.join(out, "run.pvd"), "interrupt")
    check_vtus(out, entries, s, "interrupt", ts)
    check_images(out, s, "interrupt")
    # Every file left in the folder is one of the known outputs.
    known = {"summary.json", "timeseries.csv", "resolved.yaml", "run.pvd"}
    for root, _, files in os.walk(out):
        for f in files:
            rel = os.path.relpath(os.path.join(root, f), out)
            check(rel in known or rel.startswith("snapshots/step_") and rel.endswith(".vtu")
                  or rel.startswith("images/") and rel.endswith(".png")
                  or rel == f"checkpoint/step_{s['derived']['steps_run']:010d}.ckpt",
                  f"interrupt: {rel} is a known output (the checkpoint: of the last step)")


def test_interrupt_on_snapshot_step(tmp):
    """With output.interval = 1 every step is a snapshot step, so the interrupt always lands on
    one: the final snapshot must not be written (and listed in run.pvd) a second time."""
    out = os.path.join(tmp, "interrupted_every_step")
    args = [PDLEE, "run", FIXTURE, "-o", out, "--threads", "1", "--progress", "none", "--quiet", "--no-images",
            "--set", "time.end=2 ms", "--set", "output.interval=1", "--set", "target.shape.max=[4 mm, 10 mm, 4 mm]"]
    rc, _, se, _ = start_and_interrupt(args, out, 0.25, "every-step run")
    check(rc == 130, "every-step run: SIGINT gives exit code 130", f"{rc}: {se}")
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    check(s["status"] == "interrupted", "every-step run: status interrupted", s["status"])
    entries = read_pvd(os.path.join(out, "run.pvd"), "every-step run")
    on_disk = sorted(os.path.relpath(p, out) for p in glob.glob(os.path.join(out, "snapshots", "*.vtu")))
    check(sorted(f for _, f in entries) == on_disk, "every-step run: run.pvd lists every .vtu once",
          f"{len(entries)} entries, {len(on_disk)} files")
    check(s["outputs"]["snapshots"] == len(on_disk) == s["derived"]["steps_run"] + 1,
          "every-step run: outputs.snapshots == files == steps_run + 1",
          f"{s['outputs']['snapshots']}, {len(on_disk)}, {s['derived']['steps_run'] + 1}")
    for _, f in (entries[0], entries[-1]):
        r, g = read_vtu(os.path.join(out, f))
        check(r.GetErrorCode() == 0 and g.GetNumberOfPoints() == s["particles"], f"every-step run: {f} loads")


def test_grain(tmp):
    """A DEM grain: impactors.csv, summary impactors, contact-force fields, adaptive dt."""
    out = os.path.join(tmp, "grain")
    r, _ = run(["run", os.path.join(SRC, "tests", "fixtures", "good", "grain_on_plate.yaml"), "-o", out, "--progress", "none"],
               timeout=300)
    check(r.returncode == 0, "grain run exits 0", r.stderr[-2000:])
    s = json.load(open(os.path.join(out, "summary.json")))
    imp = s.get("impactors", [])
    check(len(imp) == 1, "summary.json has one impactor")
    g = imp[0]
    for k in ["peak_contact_force", "contact_duration", "max_penetration", "rebound_velocity", "restitution", "work_on_target",
              "kinetic_energy_lost", "first_contact_time", "max_overlap"]:
        check(k in g, f"impactor key {k}")
    check(g["peak_contact_force"] > 10 and 1e-6 < g["contact_duration"] < 11e-6, "grain touched: force and duration plausible",
          f"{g['peak_contact_force']} N, {g['contact_duration']} s")
    # 12 us: the grain leaves at 46 m/s with a loose particle riding on it, still in contact, so no
    # restitution is claimed (docs/outputs.md, impactors[]): a status and nulls, never a number
    check(g["rebound_velocity"][2] > 0, "grain moving away", str(g["rebound_velocity"]))
    check(g["rebound_status"] == "in_contact" and all(g[k] is None for k in
          ["restitution_normal", "restitution_tangential", "speed_ratio", "restitution"]),
          "grain still in contact at the end: rebound_status in_contact, restitution null", str(g))
    check(0 < g["work_on_target"] < g["kinetic_energy_lost"], "work on target below the grain's lost energy")
    rows = list(csv.DictReader(open(os.path.join(out, "impactors.csv"))))
    touching = [x for x in rows if int(x["pd_contacts"]) > 0]
    check(len(touching) >= 200, "impactors.csv: every step in contact written (>= 200 rows)", str(len(touching)))
    check(max(float(x["normal_force"]) for x in touching) <= g["peak_contact_force"] * (1 + 1e-9), "impactors.csv force <= peak")
    pen = [float(x["penetration"]) for x in touching]
    check(abs(max(pen) - g["max_penetration"]) <= 1e-9 * max(pen) + 1e-15, "impactors.csv penetration peak = max_penetration")
    dts = {float(x["dt"]) for x in rows}
    check(len(dts) >= 2 and min(dts) <= 1e-8 * (1 + 1e-6) and max(dts) > 2e-8, "contact-aware: fine steps in contact, PD steps outside",
          str(sorted(dts)[:3]) + " ... " + str(max(dts)))
    ts = list(csv.DictReader(open(os.path.join(out, "timeseries.csv"))))
    check(abs(float(ts[-1]["time"]) - 12e-6) < 1e-15, "the run ends exactly at time.end", ts[-1]["time"])
    entries = read_pvd(os.path.join(out, "run.pvd"), "grain run")
    _, grid = read_vtu(os.path.join(out, entries[-1][1]))
    pd = grid.GetPointData()
    check(pd.GetArray("contact_force") is not None and pd.GetArray("contact_force").GetNumberOfComponents() == 3,
          "VTU has contact_force (3 components)")
    mx = vtk_to_numpy(pd.GetArray("max_contact_force"))
    check(mx.max() > 1 and (mx > 0).sum() >= 4, "VTU max_contact_force: the touched particles", f"max {mx.max()}, {(mx > 0).sum()} > 0")
    for name in ["contact_force_top", "damage_section", "stress_during"]:
        check(png_size(os.path.join(out, "images", name + ".png")) == (400, 300), f"picture {name}.png")
    check(len(s["outputs"]["images"]) == 3, "summary lists the 3 pictures once each", str(s["outputs"]["images"]))
    check(s["outputs"].get("impactors") == "impactors.csv", "summary outputs.impactors")
    check(os.path.join(out, "impactors.csv") in r.stdout, "the console lists impactors.csv")
    d = s["derived"]
    check("steps_planned" not in d, "the step adapts: no derived.steps_planned", list(d))
    check(d["dt_min"] <= 1e-8 * (1 + 1e-6) and d["dt_max"] > 2e-8, "derived.dt_min: the contact cap; dt_max: PD steps",
          f"{d['dt_min']}, {d['dt_max']}")
    check(d["dt_min"] <= d["dt_last"] <= d["dt_max"] and d["dt_min"] <= d["dt_initial"] <= d["dt_max"],
          "derived.dt_initial and dt_last within [dt_min, dt_max]")
    check(math.isclose(d["dt_min"], min(dts), rel_tol=1e-5) and math.isclose(d["dt_max"], max(dts), rel_tol=1e-5),
          "derived.dt_min / dt_max == the extremes of impactors.csv's dt (every step in contact and some others)")


def test_peaks_every_step(tmp):
    """The peaks per particle are taken at every step: the same whichever steps are rows."""
    grain = os.path.join(SRC, "tests", "fixtures", "good", "grain_on_plate.yaml")
    got = {}
    for every in (0, 1):  # the default rows (every 20 steps in contact), every step
        out = os.path.join(tmp, f"peaks{every}")
        r, _ = run(["run", grain, "-o", out, "--progress", "none", "--no-images", "--set", "output.snapshots=false",
                    "--set", f"output.timeseries_interval={every}"], timeout=300)
        check(r.returncode == 0, f"grain run, output.timeseries_interval={every}, exits 0", r.stderr[-2000:])
        got[every] = (json.load(open(os.path.join(out, "summary.json")))["metrics"],
                      list(csv.DictReader(open(os.path.join(out, "timeseries.csv")))))
    (sparse, rows_sparse), (dense, rows_dense) = got[0], got[1]
    check(len(rows_dense) > 2 * len(rows_sparse), "every step a row: more rows", f"{len(rows_dense)} vs {len(rows_sparse)}")
    for name in ("force", "von_mises", "contact_force"):
        pk, mx = f"peak_{name}_per_particle", f"max_{name}_per_particle"
        check(sparse[pk] > 0 and math.isclose(sparse[pk], dense[pk], rel_tol=1e-10),
              f"metrics.{pk} does not depend on output.timeseries_interval", f"{sparse[pk]} vs {dense[pk]}")
        best = max(float(x[mx]) for x in rows_dense)
        check(math.isclose(best, dense[pk], rel_tol=1e-9), f"every step a row: metrics.{pk} == the largest {mx}",
              f"{best} vs {dense[pk]}")
    # metrics.peaks: rows takes the peaks at the rows only (as LAMMPS does its stress): the largest
    # row value, at or below the every-step peak, and the physics unchanged
    out = os.path.join(tmp, "peaks_rows")
    r, _ = run(["run", grain, "-o", out, "--progress", "none", "--no-images", "--set", "output.snapshots=false",
                "--set", "metrics.peaks=rows"], timeout=300)
    check(r.returncode == 0, "grain run, metrics.peaks=rows, exits 0", r.stderr[-2000:])
    rows_only = json.load(open(os.path.join(out, "summary.json")))["metrics"]
    rows_rows = list(csv.DictReader(open(os.path.join(out, "timeseries.csv"))))
    for name in ("force", "von_mises", "contact_force"):
        pk, mx = f"peak_{name}_per_particle", f"max_{name}_per_particle"
        best = max(float(x[mx]) for x in rows_rows)
        check(math.isclose(best, rows_only[pk], rel_tol=1e-9), f"metrics.peaks=rows: {pk} == the largest row {mx}",
              f"{best} vs {rows_only[pk]}")
        check(rows_only[pk] <= dense[pk] * (1 + 1e-12), f"metrics.peaks=rows: {pk} at most the every-step peak",
              f"{rows_only[pk]} vs {dense[pk]}")
    check(rows_only["broken_bonds"] == sparse["broken_bonds"] and rows_only["mass_removed"] == sparse["mass_removed"],
          "metrics.peaks=rows changes no physics", f"{rows_only['broken_bonds']} vs {sparse['broken_bonds']}")


def test_settled_stop(tmp):
    """time.stop_when: settled: the run ends when the impact is over; the summary says why and when,
    and the last row, snapshot and pictures are of the stop."""
    fixture = os.path.join(SRC, "tests", "fixtures", "good", "grain_settles.yaml")
    out = os.path.join(tmp, "settles")
    r, _ = run(["run", fixture, "-o", out, "--progress", "none"], timeout=300)
    check(r.returncode == 0, "settling run exits 0", r.stderr[-2000:])
    s = json.load(open(os.path.join(out, "summary.json")))
    end = 400e-6
    check(s["status"] == "completed" and s["stop_reason"] == "settled", "summary: completed, stop_reason settled",
          f"{s['status']}, {s['stop_reason']}")
    st = s["settle"]
    check(st["settled_time"] == s["stop_time"] and 0 < s["stop_time"] < 0.25 * end,
          "summary: stop_time == settle.settled_time, long before time.end", f"{s['stop_time']} vs {st}")
    check(math.isclose(st["window"], 3e-6) and math.isclose(st["kinetic_fraction"], 0.01) and
          math.isclose(st["break_fraction"], 0.002) and math.isclose(st["clearance"], 0.5e-3),
          "summary: settle holds the criterion's values (clearance in metres)", str(st))
    check(s["stop_time"] - st["last_bond_break_time"] > 0 and st["broken_bonds_in_window"] <=
          st["break_fraction"] * s["metrics"]["broken_bonds"], "summary: the window's breaks within break_fraction",
          str(st))
    check(st["kinetic_energy_attached"] <= st["kinetic_fraction"] * st["peak_kinetic_energy_attached"],
          "summary: the attached body's energy below its fraction of the peak", str(st))
    check(s["impactors"][0]["rebound_status"] == "rebounded", "the grain has rebounded at the stop",
          s["impactors"][0]["rebound_status"])
    check("settled: the impact is over" in r.stdout, "the console says the run settled", r.stdout[-600:])
    ts = read_timeseries(os.path.join(out, "timeseries.csv"), "settling run")
    check(math.isclose(ts["time"][-1], s["stop_time"], rel_tol=1e-9) and s["metrics"]["time"] == s["stop_time"],
          "the last row and metrics.time are the stop's", f"{ts['time'][-1]} vs {s['stop_time']}")
    check(s["metrics"]["broken_bonds"] == ts["broken_bonds"][-1], "metrics: the last row's")
    entries = read_pvd(os.path.join(out, "run.pvd"), "settling run")
    check(math.isclose(entries[-1][0], s["stop_time"], rel_tol=1e-9), "the last snapshot is the stop's",
          f"{entries[-1][0]} vs {s['stop_time']}")
    check(sorted(s["outputs"]["images"]) == ["damage_section.png", "stress_sequence.png"],
          "the pictures are drawn at the stop (the montage's 300 us panel not reached)", str(s["outputs"]["images"]))
    # the same scenario to time.end: stop_reason time_end and no settle part (nothing watched)
    out = os.path.join(tmp, "to_end")
    r, _ = run(["run", fixture, "-o", out, "--progress", "none", "--no-images", "--set", "output.snapshots=false",
                "--set", "time.stop_when=end", "--set", "time.end=8 us"], timeout=300)
    check(r.returncode == 0, "the same run to time.end exits 0", r.stderr[-2000:])
    s = json.load(open(os.path.join(out, "summary.json")))
    check(s["stop_reason"] == "time_end" and math.isclose(s["stop_time"], 8e-6, rel_tol=1e-12) and "settle" not in s,
          "stop_when: end: stop_reason time_end at time.end, no settle part", f"{s['stop_reason']} {s['stop_time']}")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    check(os.path.isfile(FIXTURE), f"fixture {FIXTURE} exists")
    with tempfile.TemporaryDirectory(prefix="pdlee_cli_") as tmp:
        t0 = time.monotonic()
        test_full_run(tmp)
        t1 = time.monotonic()
        test_interrupt(tmp)
        test_interrupt(tmp, signal.SIGTERM)
        t2 = time.monotonic()
        test_interrupt_on_snapshot_step(tmp)
        t3 = time.monotonic()
        test_grain(tmp)
        test_peaks_every_step(tmp)
        test_settled_stop(tmp)
        t4 = time.monotonic()
    print(f"PASS: {checks.count} checks (full run {t1 - t0:.1f} s, interrupt {t2 - t1:.1f} s, "
          f"interrupt on a snapshot step {t3 - t2:.1f} s, grain, peaks and settling {t4 - t3:.1f} s)")


if __name__ == "__main__":
    main()
