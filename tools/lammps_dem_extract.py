#!/usr/bin/env python3
"""Reduce per-step output of tests/compat/dem/in.dem.collision (files dem.<case>.dat) to one CSV row per case.

usage: lammps_dem_extract.py OUT.csv dem.CASE1.dat [dem.CASE2.dat ...]

Columns (SI units; see tests/compat/dem/README.md for the sign conventions):
  case, e_input, vn, vt, mu, dt       parameters of the run (from the file's '# params' line)
  contact_duration                    time between the two zero crossings of the overlap, linear between steps
  peak_normal_force                   max normal force on atom 1 (elastic + damping, repulsive positive)
  peak_overlap                        max overlap over the output steps
  rebound_vn                          (v1 - v2) . n after contact, n = unit (x1 - x2) at the end-of-contact
                                      crossing; positive = separating
  rebound_vt                          vy1 - vy2 after contact (global y, centre velocities)
  spin1, spin2                        omega_z of atoms 1 and 2 after contact
  peak_tangential_force               max |F_t| on atom 1
  xgt                                 tangential damping multiplier x_gamma,t
  sep_ny                              y component of n at the end-of-contact crossing (tilt of the line of centres)
"""
import sys

import numpy as np

COLUMNS = ["case", "e_input", "vn", "vt", "mu", "dt", "contact_duration", "peak_normal_force", "peak_overlap",
           "rebound_vn", "rebound_vt", "spin1", "spin2", "peak_tangential_force", "xgt", "sep_ny"]


def read_case(path):
    names, params, rows = None, None, []
    with open(path) as f:
        for line in f:
            if line.startswith("# TimeStep"):
                names = [w[2:] if w.startswith("v_") else w for w in line[2:].split()]
            elif line.startswith("# params"):
                params = dict(kv.split("=", 1) for kv in line.split()[2:])
            elif line.strip() and not line.startswith("#"):
                rows.append([float(w) for w in line.split()])
    if names is None or params is None:
        sys.exit(f"{path}: missing '# TimeStep' header or '# params' line")
    data = np.array(rows)
    return params, {n: data[:, i] for i, n in enumerate(names)}


def crossing(t, d, i):
    """Time where d crosses zero between rows i-1 and i (linear interpolation) and the interpolation weight."""
    w = d[i - 1] / (d[i - 1] - d[i])
    return t[i - 1] + w * (t[i] - t[i - 1]), w


def reduce_case(path):
    p, c = read_case(path)
    t, d = c["t"], c["delta"]
    touching = d > 0.0
    idx = np.flatnonzero(touching)
    if idx.size == 0:
        sys.exit(f"{path}: no contact")
    i0, i1 = idx[0], idx[-1] + 1
    if not touching[i0:i1].all():
        sys.exit(f"{path}: more than one contact")
    if i0 == 0 or i1 > 0.9 * (len(t) - 1):
        sys.exit(f"{path}: contact not inside the run (rows {i0}..{i1} of {len(t)}); raise nsteps")
    t_start, _ = crossing(t, d, i0)
    t_end, w = crossing(t, d, i1)
    n = np.array([c["nx"][i1 - 1] + w * (c["nx"][i1] - c["nx"][i1 - 1]),
                  c["ny"][i1 - 1] + w * (c["ny"][i1] - c["ny"][i1 - 1])])
    n /= np.linalg.norm(n)
    dv = np.array([c["vx1"][-1] - c["vx2"][-1], c["vy1"][-1] - c["vy2"][-1]])
    return {"case": p["case"], "e_input": float(p["coef"]), "vn": float(p["vn"]), "vt": float(p["vt"]),
            "mu": float(p["mu"]), "dt": float(p["dt"]), "contact_duration": t_end - t_start,
            "peak_normal_force": c["fn"].max(), "peak_overlap": d.max(), "rebound_vn": dv @ n,
            "rebound_vt": dv[1], "spin1": c["wz1"][-1], "spin2": c["wz2"][-1],
            "peak_tangential_force": c["ft"].max(), "xgt": float(p["xgt"]), "sep_ny": n[1]}


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    with open(argv[1], "w") as out:
        out.write(",".join(COLUMNS) + "\n")
        for path in argv[2:]:
            r = reduce_case(path)
            out.write(",".join(r[k] if isinstance(r[k], str) else "%.10g" % r[k] for k in COLUMNS) + "\n")


if __name__ == "__main__":
    main(sys.argv)
