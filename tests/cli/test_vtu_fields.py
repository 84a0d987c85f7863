#!/usr/bin/python3
"""The VTU snapshots as a new user opens them (ctest: cli.vtu_fields).

usage: test_vtu_fields.py PDLEE_BINARY PROJECT_SOURCE_DIR

Runs tests/fixtures/good/grain_on_plate.yaml (a 2 mm grain on a gelcoat plate) and reads the last
snapshot with VTK: every point array carries the unit and component names of the field table that
`pdlee schema` prints; the field data name the materials and layers by index and list the units;
the stress tensor's nine components are in the order they are named (checked against the von Mises
array computed independently here); the grains are a series of their own (grains.pvd) with the
fixture's radius and mass (closed form rho 4/3 pi R^3). Exits non-zero on the first failure.
"""
import math
import os
import re
import subprocess
import sys
import tempfile

from checks import check
import xml.etree.ElementTree as ET

try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError as e:
    sys.exit(f"FAIL: cannot import vtk ({e}); run with /usr/bin/python3 (python3-vtk9)")

PDLEE = os.path.abspath(sys.argv[1]) if len(sys.argv) == 3 else sys.exit(__doc__)
SRC = os.path.abspath(sys.argv[2])
FIXTURE = os.path.join(SRC, "tests", "fixtures", "good", "grain_on_plate.yaml")




def header(path):
    """The XML part of a raw-appended VTU file, as an element tree."""
    with open(path, "rb") as f:
        data = f.read()
    head = data[: data.index(b"<AppendedData")].decode() + "</VTKFile>"
    return ET.fromstring(head.replace("<VTKFile", "<VTKFile", 1))


def read(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def pvd_files(path):
    return [(float(d.get("timestep")), d.get("file")) for d in ET.parse(path).getroot().iter("DataSet")]


def field_table():
    """The fields section of `pdlee schema`: name -> (components, unit)."""
    out = subprocess.run([PDLEE, "schema"], capture_output=True, text=True, check=True).stdout
    table = {}
    for line in out[out.index("## Fields"):].splitlines():
        m = re.match(r"\| `(\w+)` \| (\d+)[^|]*\| ([^|]+) \|", line)
        if m:
            table[m.group(1)] = (int(m.group(2)), m.group(3).strip())
    return table


def strings(fd, name):
    a = fd.GetAbstractArray(name)
    return [a.GetValue(i) for i in range(a.GetNumberOfValues())] if a is not None else None


def main():
    fields = field_table()
    check(len(fields) >= 10 and fields["stress"] == (9, "Pa") and fields["displacement"] == (3, "m"),
          "pdlee schema lists the field table", str(fields))
    with tempfile.TemporaryDirectory(prefix="pdlee_vtu_") as out:
        p = subprocess.run([PDLEE, "run", FIXTURE, "-o", out, "--quiet", "--no-images", "--progress", "none"],
                           capture_output=True, text=True, timeout=300)
        check(p.returncode == 0, "grain_on_plate runs", p.stdout + p.stderr)
        snaps = pvd_files(os.path.join(out, "run.pvd"))
        last = os.path.join(out, snaps[-1][1])
        root = header(last)
        point_data = root.find("UnstructuredGrid/Piece/PointData")
        arrays = {a.get("Name"): a for a in point_data.iter("DataArray")}
        check(set(arrays) == set(fields), "every field of the table is in the snapshot (the default output.fields)",
              f"{sorted(arrays)} vs {sorted(fields)}")
        for name, a in arrays.items():
            comps, unit = fields[name]
            check(a.get("units") == unit and int(a.get("NumberOfComponents")) == comps,
                  f"{name}: units=\"{unit}\", {comps} components, as the table says", str(a.attrib))
        grid = read(last)
        pd, fd = grid.GetPointData(), grid.GetFieldData()
        st = pd.GetArray("stress")
        names = [st.GetComponentName(c) for c in range(9)]
        check(names == ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"], "stress components named row by row", names)
        s = vtk_to_numpy(st)
        check(abs(s[:, 1] - s[:, 3]).max() == 0 and abs(s[:, 2] - s[:, 6]).max() == 0 and abs(s[:, 5] - s[:, 7]).max() == 0,
              "stress is symmetric in the named order")
        vm = vtk_to_numpy(pd.GetArray("von_mises"))
        xx, yy, zz, xy, yz, xz = s[:, 0], s[:, 4], s[:, 8], s[:, 1], s[:, 5], s[:, 2]
        mine = ((0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3 * (xy ** 2 + yz ** 2 + xz ** 2)) ** 0.5)
        check(vm.max() > 0 and abs(mine - vm).max() <= 1e-9 * vm.max(), "von Mises from the named components = von_mises",
              f"max {vm.max():.4g} Pa, largest difference {abs(mine - vm).max():.3g}")
        for c, n in enumerate("xyz"):
            check(pd.GetArray("displacement").GetComponentName(c) == n, f"displacement component {c} is {n}")
        check(strings(fd, "material_names") == ["sand", "gelcoat"], "field data: material names by index",
              strings(fd, "material_names"))
        mat = vtk_to_numpy(pd.GetArray("material"))
        check(set(mat.tolist()) == {1}, "the plate's particles are material 1 = gelcoat", set(mat.tolist()))
        check(strings(fd, "layer_names") == ["gelcoat"], "field data: the layer names", strings(fd, "layer_names"))
        units = strings(fd, "units")
        check(units is not None and f"stress: Pa" in units and len(units) == len(arrays), "field data: the units", units)
        grains = pvd_files(os.path.join(out, "grains.pvd"))
        check([t for t, _ in grains] == [t for t, _ in snaps], "grains.pvd has a snapshot for each of run.pvd's")
        g = read(os.path.join(out, grains[0][1]))
        check(g.GetNumberOfPoints() == 1, "one grain")
        gp = g.GetPointData()
        R, rho = 1e-3, 2650.0
        radius = vtk_to_numpy(gp.GetArray("radius"))[0]
        mass = vtk_to_numpy(gp.GetArray("mass"))[0]
        check(abs(radius - R) <= 1e-15, "grain radius = 1 mm", radius)
        check(abs(mass - rho * 4 / 3 * math.pi * R ** 3) <= 1e-12 * mass, "grain mass = rho 4/3 pi R^3", mass)
        v0 = vtk_to_numpy(gp.GetArray("velocity"))[0]
        check(abs(v0[0] - 10) < 1e-9 and abs(v0[2] + 50) < 1e-9, "first grain snapshot: the launch velocity", v0)
        for name in ["angular_velocity", "force", "torque"]:
            check(gp.GetArray(name) is not None and gp.GetArray(name).GetNumberOfComponents() == 3, f"grain {name}")
        gh = header(os.path.join(out, grains[0][1]))
        check(all(a.get("units") for a in gh.find("UnstructuredGrid/Piece/PointData").iter("DataArray")),
              "every grain array carries its unit")
    print("PASS: VTU fields carry units, component and category names; the grains are a series")


if __name__ == "__main__":
    main()
