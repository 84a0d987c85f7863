#include "pdlee/io/vtu.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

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

struct Array {
  std::string name, type;  // Float64, Float32, Int32, UInt8
  int components;
  std::vector<char> bytes;
};

template <class T>
Array make(const std::string& name, const char* type, int comps, size_t n, auto&& get) {
  Array a{name, type, comps, {}};
  a.bytes.resize(n * comps * sizeof(T));
  T* p = reinterpret_cast<T*>(a.bytes.data());
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < comps; ++c) p[i * comps + c] = static_cast<T>(get(i, c));
  return a;
}

}  // namespace

void write_vtu(const std::string& path, const Simulation& sim, const Fields& f) {
  const PdBody& b = sim.body();
  const size_t n = b.n;
  std::vector<Array> pdata;
  const auto& want = sim.scenario().output.fields;
  auto wanted = [&](const char* name) { return std::find(want.begin(), want.end(), name) != want.end(); };
  pdata.push_back(make<double>("displacement", "Float64", 3, n, [&](size_t i, int c) { return b.u[c][i]; }));
  pdata.push_back(make<double>("velocity", "Float64", 3, n, [&](size_t i, int c) { return b.v[c][i]; }));
  pdata.push_back(make<double>("force", "Float64", 3, n, [&](size_t i, int c) { return b.f[c][i]; }));
  pdata.push_back(make<double>("damage", "Float64", 1, n, [&](size_t i, int) { return f.damage[i]; }));
  pdata.push_back(make<int32_t>("material", "Int32", 1, n, [&](size_t i, int) { return b.material[i]; }));
  pdata.push_back(make<int32_t>("layer", "Int32", 1, n, [&](size_t i, int) { return b.layer[i]; }));
  // Full symmetric tensor, 9 components (ParaView's tensor convention).
  static const int map9[9] = {0, 3, 5, 3, 1, 4, 5, 4, 2};
  pdata.push_back(make<double>("stress", "Float64", 9, n, [&](size_t i, int c) { return f.stress6[map9[c] * n + i]; }));
  pdata.push_back(make<double>("von_mises", "Float64", 1, n, [&](size_t i, int) { return f.von_mises[i]; }));
  pdata.push_back(make<double>("mass", "Float64", 1, n, [&](size_t i, int) { return b.mass[i]; }));
  if (!sim.system().spheres.empty()) {
    std::vector<double> fc(3 * n, 0.0);
    for (const auto& [i, fi] : sim.sphere_contact().particle_forces())
      for (int c = 0; c < 3; ++c) fc[3 * i + c] += fi[c];
    pdata.push_back(make<double>("contact_force", "Float64", 3, n, [&](size_t i, int c) { return fc[3 * i + c]; }));
    pdata.push_back(make<double>("max_contact_force", "Float64", 1, n, [&](size_t i, int) { return sim.max_contact_force()[i]; }));
  }
  std::erase_if(pdata, [&](const Array& a) { return !wanted(a.name.c_str()); });
  Array points = make<double>("Points", "Float64", 3, n, [&](size_t i, int c) { return b.X[c][i] + b.u[c][i]; });
  Array conn = make<int64_t>("connectivity", "Int64", 1, n, [&](size_t i, int) { return static_cast<int64_t>(i); });
  Array offs = make<int64_t>("offsets", "Int64", 1, n, [&](size_t i, int) { return static_cast<int64_t>(i + 1); });
  Array types = make<uint8_t>("types", "UInt8", 1, n, [&](size_t, int) { return 1; });  // VTK_VERTEX

  std::string xml;
  uint64_t offset = 0;
  auto decl = [&](const Array& a) {
    std::string s = fmt::format("        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{}\"/>\n",
                                a.type, a.name, a.components, offset);
    offset += sizeof(uint64_t) + a.bytes.size();
    return s;
  };
  xml += "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  xml += "  <UnstructuredGrid>\n";
  xml += fmt::format("    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:.17g}</DataArray>\n    </FieldData>\n", sim.system().time);
  xml += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n);
  xml += fmt::format("      <PointData{}{}>\n", wanted("damage") ? " Scalars=\"damage\"" : "",
                     wanted("displacement") ? " Vectors=\"displacement\"" : "");
  for (auto& a : pdata) xml += "  " + decl(a);
  // One decl() per statement: decl() advances `offset`, and the operands of a chain of string
  // `+` are not evaluated in a guaranteed order, so the offsets must be taken in the order the
  // arrays are appended below (pdata, points, conn, offs, types).
  xml += "      </PointData>\n      <Points>\n";
  xml += "  " + decl(points);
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
    for (auto& a : pdata) put(a);
    put(points);
    put(conn);
    put(offs);
    put(types);
    o << "\n  </AppendedData>\n</VTKFile>\n";
    if (!o) throw IoError("write failed: " + path);
  }
  std::filesystem::rename(tmp, path);
}

void PvdCollection::add(double time, const std::string& file) {
  entries_.emplace_back(time, file);
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (auto& [t, f] : entries_) s += fmt::format("    <DataSet timestep=\"{:.12g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, f);
  s += "  </Collection>\n</VTKFile>\n";
  write_text_atomic(path_, s);
}

}  // namespace pdlee
