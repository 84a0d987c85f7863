#include "pdlee/io/vtu.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "pdlee/analysis/field_table.hpp"
#include "pdlee/core/archive.hpp"
#include "pdlee/core/error.hpp"

namespace pdlee {

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary);
    if (!o) throw IoError("cannot write " + path);
    o << text;
    if (!o) throw IoError("write failed: " + path);
  }
  std::filesystem::rename(tmp, path);
}

namespace {

// One binary array of the appended data; `units` and the component names are written as the
// array's attributes (ParaView shows the component names; VTK readers ignore `units`).
struct Array {
  std::string name, type;  // Float64, Int32, Int64, UInt8
  int components = 1;
  std::string units;
  std::vector<std::string> component_names;
  std::vector<char> bytes;
};

template <class T>
Array make(const std::string& name, const char* type, int comps, size_t n, auto&& get) {
  Array a{name, type, comps, {}, {}, {}};
  a.bytes.resize(n * comps * sizeof(T));
  T* p = reinterpret_cast<T*>(a.bytes.data());
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < comps; ++c) p[i * comps + c] = static_cast<T>(get(i, c));
  return a;
}

Array with_meta(Array a, std::string units, std::vector<std::string> component_names = {}) {
  a.units = std::move(units);
  a.component_names = std::move(component_names);
  return a;
}

std::vector<std::string> xyz() { return {"x", "y", "z"}; }

// A string array of the field data: VTK's ASCII form, each string's bytes then a 0.
std::string string_array(const std::string& name, const std::vector<std::string>& values) {
  std::string s = fmt::format("      <Array type=\"String\" Name=\"{}\" NumberOfTuples=\"{}\" format=\"ascii\">", name,
                              values.size());
  for (const auto& v : values) {
    for (unsigned char ch : v) s += fmt::format("{} ", int(ch));
    s += "0 ";
  }
  return s + "</Array>\n";
}

struct Piece {
  size_t n = 0;
  double time = 0;
  std::vector<Array> point_data;
  Array points;
  std::vector<std::pair<std::string, std::vector<std::string>>> field_strings;
  std::string point_data_attributes;  // ParaView's default Scalars / Vectors
};

// Points as VTK_VERTEX cells, raw appended binary data; written to a temporary name and renamed, so a
// file on disk is always complete.
void write_piece(const std::string& path, const Piece& p) {
  const size_t n = p.n;
  Array conn = make<int64_t>("connectivity", "Int64", 1, n, [&](size_t i, int) { return static_cast<int64_t>(i); });
  Array offs = make<int64_t>("offsets", "Int64", 1, n, [&](size_t i, int) { return static_cast<int64_t>(i + 1); });
  Array types = make<uint8_t>("types", "UInt8", 1, n, [&](size_t, int) { return 1; });  // VTK_VERTEX
  std::string xml;
  uint64_t offset = 0;
  auto decl = [&](const Array& a) {
    std::string extra;
    if (!a.units.empty()) extra += fmt::format(" units=\"{}\"", a.units);
    for (size_t c = 0; c < a.component_names.size(); ++c)
      extra += fmt::format(" ComponentName{}=\"{}\"", c, a.component_names[c]);
    std::string s = fmt::format(
        "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"{} format=\"appended\" offset=\"{}\"/>\n",
        a.type, a.name, a.components, extra, offset);
    offset += sizeof(uint64_t) + a.bytes.size();
    return s;
  };
  xml += "<?xml version=\"1.0\"?>\n";
  xml += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  xml += "  <UnstructuredGrid>\n    <FieldData>\n";
  xml += fmt::format(
      "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
      "format=\"ascii\">{:.17g}</DataArray>\n",
      p.time);
  for (const auto& [name, values] : p.field_strings) xml += string_array(name, values);
  xml += "    </FieldData>\n";
  xml += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n);
  xml += fmt::format("      <PointData{}>\n", p.point_data_attributes);
  // One decl() per statement: decl() advances `offset`, and the operands of a chain of string `+`
  // are not evaluated in a guaranteed order, so the offsets must be taken in the order the arrays
  // are appended below (point data, points, conn, offs, types).
  for (const auto& a : p.point_data) xml += "  " + decl(a);
  xml += "      </PointData>\n      <Points>\n";
  xml += "  " + decl(p.points);
  xml += "      </Points>\n      <Cells>\n";
  for (const Array* a : {&conn, &offs, &types}) xml += "  " + decl(*a);
  xml += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";
  const std::string tmp = path + ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary);
    if (!o) throw IoError("cannot write " + path);
    o << xml;
    auto put = [&](const Array& a) {
      uint64_t sz = a.bytes.size();
      o.write(reinterpret_cast<const char*>(&sz), sizeof sz);
      o.write(a.bytes.data(), static_cast<std::streamsize>(a.bytes.size()));
    };
    for (const auto& a : p.point_data) put(a);
    put(p.points);
    put(conn);
    put(offs);
    put(types);
    o << "\n  </AppendedData>\n</VTKFile>\n";
    if (!o) throw IoError("write failed: " + path);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

void write_vtu(const std::string& path, const Simulation& sim, const Fields& f) {
  const PdBody& b = sim.body();
  const auto& want = sim.scenario().output.fields;
  const FieldSource src =
      make_field_source(sim, f, std::find(want.begin(), want.end(), std::string("contact_force")) != want.end());
  const bool spheres = !sim.system().spheres.empty();
  Piece p;
  p.n = b.n;
  p.time = sim.system().time;
  std::vector<std::string> units;
  for (const FieldInfo& fi : field_table()) {
    if (std::find(want.begin(), want.end(), fi.name) == want.end() || (fi.needs_spheres && !spheres)) continue;
    const std::string name(fi.name);
    auto get = [&](size_t i, int c) { return fi.value(src, i, c); };
    Array a = fi.categories.empty() ? make<double>(name, "Float64", fi.components, b.n, get)
                                    : make<int32_t>(name, "Int32", fi.components, b.n, get);
    std::vector<std::string> comps;
    for (int c = 0; c < fi.components && fi.components > 1; ++c) comps.emplace_back(component_name(fi, c));
    p.point_data.push_back(with_meta(std::move(a), std::string(fi.unit), comps));
    units.push_back(fmt::format("{}: {}", fi.name, fi.unit));
  }
  p.points = make<double>("Points", "Float64", 3, b.n, [&](size_t i, int c) { return b.X[c][i] + b.u[c][i]; });
  // the integer fields' names by index, and each array's unit, as field data
  const auto& sc = sim.scenario();
  std::vector<std::string> materials;
  for (const auto& m : sc.materials) materials.push_back(m.name);
  p.field_strings = {
      {"material_names", materials},
      {"layer_names", b.layer_names.empty() ? std::vector<std::string>{sc.target.material} : b.layer_names},
      {"units", units}};
  auto wanted = [&](const char* name) { return std::find(want.begin(), want.end(), name) != want.end(); };
  p.point_data_attributes = fmt::format("{}{}", wanted("damage") ? " Scalars=\"damage\"" : "",
                                        wanted("displacement") ? " Vectors=\"displacement\"" : "");
  write_piece(path, p);
}

void write_grains_vtu(const std::string& path, const Simulation& sim) {
  const auto& s = sim.system().spheres;
  Piece p;
  p.n = s.size();
  p.time = sim.system().time;
  auto vec = [&](const char* name, const char* unit, auto&& get) {
    p.point_data.push_back(with_meta(
        make<double>(name, "Float64", 3, s.size(), [&](size_t i, int c) { return get(s[i])[c]; }), unit, xyz()));
  };
  p.point_data.push_back(
      with_meta(make<int32_t>("id", "Int32", 1, s.size(), [](size_t i, int) { return int(i); }), "1"));
  p.point_data.push_back(
      with_meta(make<double>("radius", "Float64", 1, s.size(), [&](size_t i, int) { return s[i].radius; }), "m"));
  p.point_data.push_back(
      with_meta(make<double>("mass", "Float64", 1, s.size(), [&](size_t i, int) { return s[i].mass; }), "kg"));
  vec("velocity", "m/s", [](const Sphere& g) { return g.v; });
  vec("angular_velocity", "rad/s", [](const Sphere& g) { return g.omega; });
  vec("force", "N", [](const Sphere& g) { return g.force; });
  vec("torque", "N m", [](const Sphere& g) { return g.torque; });
  std::vector<std::string> units;
  for (const auto& a : p.point_data) units.push_back(a.name + ": " + a.units);
  p.field_strings = {{"units", units}};
  p.points = make<double>("Points", "Float64", 3, s.size(), [&](size_t i, int c) { return s[i].x[c]; });
  p.point_data_attributes = " Scalars=\"radius\" Vectors=\"velocity\"";
  write_piece(path, p);
}

void PvdCollection::add(double time, const std::string& file) {
  entries_.emplace_back(time, file);
  write();
}

void PvdCollection::state(StateArchive& a) {
  a(entries_);
  if (a.reading()) write();
}

void PvdCollection::write() const {
  std::string s =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  "
      "<Collection>\n";
  for (const auto& [t, f] : entries_)
    s += fmt::format("    <DataSet timestep=\"{:.12g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, f);
  s += "  </Collection>\n</VTKFile>\n";
  write_text_atomic(path_, s);
}

}  // namespace pdlee
