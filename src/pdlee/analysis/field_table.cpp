#include "pdlee/analysis/field_table.hpp"

#include <fmt/format.h>

#include <cmath>

#include "pdlee/analysis/metrics.hpp"
#include "pdlee/pd/kernels.hpp"

namespace pdlee {

namespace {

const PdBody& body(const FieldSource& s) { return s.sim.body(); }

// The stress tensor row by row from the observers' six components (xx yy zz xy yz xz).
constexpr int kTensorFromSix[9] = {0, 3, 5, 3, 1, 4, 5, 4, 2};
constexpr std::string_view kTensorNames[9] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};
constexpr std::string_view kVectorNames[3] = {"x", "y", "z"};

std::vector<FieldInfo> make_table() {
  using S = const FieldSource&;
  return {
      {"displacement", 3, "m", "u = x - X, from the reference lattice position", "", false, 0, 0,
       [](S s, size_t i, int c) { return body(s).u[c][i]; }},
      {"velocity", 3, "m/s", "particle velocity", "", false, 0, 0,
       [](S s, size_t i, int c) { return body(s).v[c][i]; }},
      {"force", 3, "N", "total force on the particle at the last step (bonds, contact, grains)", "", false, 0, 0,
       [](S s, size_t i, int c) { return body(s).f[c][i]; }},
      {"damage", 1, "1", "Eq. 7: 1 - intact family volume / initial family volume (0 intact, 1 isolated)", "", false, 0,
       1, [](S s, size_t i, int) { return s.fields.damage[i]; }},
      {"material", 1, "1", "index into the scenario's materials (names in the VTU's field data)", "material", false, 0,
       0, [](S s, size_t i, int) { return double(body(s).material[i]); }},
      {"layer", 1, "1", "index of the target's layer, outermost first (names in the VTU's field data)", "layer", false,
       0, 0, [](S s, size_t i, int) { return double(body(s).layer[i]); }},
      {"stress", 9, "Pa", "virial stress 1/(2 V_i) sum_j (x_j - x_i) (x) f_ij of the bonds, row by row", "", false, 0,
       0, [](S s, size_t i, int c) { return s.fields.stress6[kTensorFromSix[c] * body(s).n + i]; }},
      {"von_mises", 1, "Pa", "von Mises stress of that tensor", "", false, 0, 0,
       [](S s, size_t i, int) { return s.fields.von_mises[i]; }},
      {"mass", 1, "kg", "particle mass (pd.mass)", "", false, 0, 0, [](S s, size_t i, int) { return body(s).mass[i]; }},
      {"contact_force", 3, "N", "force of the DEM spheres on the particle at the last step (Eq. 13)", "", true, 0, 0,
       [](S s, size_t i, int c) { return s.contact_force.empty() ? 0.0 : s.contact_force[3 * i + c]; }},
      {"max_contact_force", 1, "N", "largest magnitude of that force so far (Fig. 10)", "", true, 0, 0,
       [](S s, size_t i, int) { return s.sim.max_contact_force().empty() ? 0.0 : s.sim.max_contact_force()[i]; }},
  };
}

}  // namespace

FieldSource make_field_source(const Simulation& sim, const Fields& fields, bool with_contact_force) {
  FieldSource s{sim, fields, {}};
  if (with_contact_force && !sim.system().spheres.empty()) {
    s.contact_force.assign(3 * sim.body().n, 0.0);
    for (const auto& [i, fi] : sim.sphere_contact().particle_forces())
      for (int c = 0; c < 3; ++c) s.contact_force[3 * i + c] += fi[c];
  }
  return s;
}

const std::vector<FieldInfo>& field_table() {
  static const std::vector<FieldInfo> table = make_table();
  return table;
}

const FieldInfo* find_field(std::string_view name) {
  for (const auto& f : field_table())
    if (f.name == name) return &f;
  return nullptr;
}

std::vector<std::string> field_names() {
  std::vector<std::string> names;
  for (const auto& f : field_table()) names.emplace_back(f.name);
  return names;
}

std::string_view component_name(const FieldInfo& f, int c) {
  if (f.components == 3) return kVectorNames[c];
  if (f.components == 9) return kTensorNames[c];
  return "";
}

double picture_value(const FieldInfo& f, const FieldSource& src, size_t i) {
  if (f.components == 1) return f.value(src, i, 0);
  double q[9];
  for (int c = 0; c < f.components; ++c) q[c] = f.value(src, i, c);
  if (f.components == 3) return std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  const double six[6] = {q[0], q[4], q[8], q[1], q[5], q[2]};  // xx yy zz xy yz xz
  return von_mises(six);
}

std::string picture_label(const FieldInfo& f) {
  if (!f.categories.empty()) return std::string(f.name);
  const std::string unit = f.unit == "1" ? "-" : std::string(f.unit);
  if (f.components == 3) return fmt::format("|{}| ({})", f.name, unit);
  if (f.components == 9) return fmt::format("von Mises {} ({})", f.name, unit);
  return fmt::format("{} ({})", f.name, unit);
}

std::string fields_markdown() {
  std::string s =
      "| field | components | unit | what |\n"
      "|---|---|---|---|\n";
  for (const auto& f : field_table()) {
    std::string comps = f.components == 1 ? "1" : fmt::format("{} (", f.components);
    for (int c = 0; c < f.components && f.components > 1; ++c)
      comps += fmt::format("{}{}", c ? " " : "", component_name(f, c));
    if (f.components > 1) comps += ")";
    s += fmt::format("| `{}` | {} | {} | {}{} |\n", f.name, comps, f.unit, f.description,
                     f.needs_spheres ? " (with DEM spheres only)" : "");
  }
  return s;
}

}  // namespace pdlee
