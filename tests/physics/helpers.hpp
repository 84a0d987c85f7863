#pragma once
#include <fmt/format.h>

#include <string>
#include <utility>
#include <vector>

#include "pdlee/pd/body.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee::test {

// Materials of Table 3 (paper) with the project's fracture-energy defaults (materials.md).
inline const char* kLaminateMaterials = R"(
materials:
  gelcoat: {density: 1400 kg/m^3, youngs_modulus: 7 GPa, poisson_ratio: 0.33, fracture_energy: 150 J/m^2}
  csm: {density: 1100 kg/m^3, youngs_modulus: 3.5 GPa, poisson_ratio: 0.33, fracture_energy: 1000 J/m^2}
  glass_epoxy: {density: 2540 kg/m^3, youngs_modulus: 26 GPa, poisson_ratio: 0.25, fracture_energy: 1000 J/m^2}
interfaces:
  - {between: [gelcoat, csm], fracture_energy: 150 J/m^2}
  - {between: [csm, glass_epoxy], fracture_energy: 500 J/m^2}
)";

// The laminate's materials, each with its own compressive yield stretch s_yc (Eq. 6).
inline std::string with_yield_stretches(double gelcoat, double csm, double glass_epoxy) {
  std::string m = kLaminateMaterials;
  for (const auto& [name, s] : {std::pair{"gelcoat", gelcoat}, {"csm", csm}, {"glass_epoxy", glass_epoxy}}) {
    const std::string key = fmt::format("  {}: {{", name);
    m.replace(m.find(key), key.size(), fmt::format("{}compressive_yield_stretch: {}, ", key, s));
  }
  return m;
}

// Where the PD target of grains_yaml sits: one gelcoat particle (1 mm lattice) at (c, c, c).
constexpr double kLoneParticle = 1.0005;

// 2 mm sand grains, a gelcoat wall z = 0 and a PD target of one free gelcoat particle at
// kLoneParticle, far from the wall. Each grain is the rest of its flow map (position, velocity,
// ...); contact and time are flow maps too; particle goes inside `target:` (indent two spaces).
inline std::string grains_yaml(const std::vector<std::string>& grains, const std::string& contact,
                               const std::string& time, const std::string& particle = "") {
  std::string list;
  for (const auto& g : grains) list += fmt::format("  - {{material: sand, diameter: 2 mm, {}}}\n", g);
  return fmt::format(R"(materials:
  sand: {{density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
  gelcoat: {{density: 1400, youngs_modulus: 7 GPa, poisson_ratio: 0.33}}
target:
  shape: {{type: box, min: [1, 1, 1], max: [1.001, 1.001, 1.001]}}
  spacing: 1 mm
  material: gelcoat
{}
impactors:
{}walls:
  - {{point: [0, 0, 0], normal: [0, 0, 1], material: gelcoat}}
contact: {{{}}}
time: {{{}}}
)",
                     particle, list, contact, time);
}

// One 2 mm sand grain and the gelcoat wall z = 0 of grains_yaml (the PD particle is far away).
inline std::string grain_on_wall_yaml(const std::string& impactor, const std::string& contact,
                                      const std::string& time) {
  return grains_yaml({impactor}, contact, time);
}

inline Scenario scenario(const std::string& yaml) { return load_scenario_text(yaml, "test.yaml"); }

// A box of nx x ny x nz cells of the given material. target_extra goes inside `target:` (indent
// two spaces), top_extra at the top level (pd:, time:, ...).
inline std::string box_yaml(int nx, int ny, int nz, double dx, const std::string& material,
                            const std::string& target_extra = "", const std::string& top_extra = "",
                            const std::string& horizon = "3.0001 dx") {
  return fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [{}, {}, {}]}}
  spacing: {}
  horizon: {}
  material: {}
{}
{}
)",
                     kLaminateMaterials, nx * dx, ny * dx, nz * dx, dx, horizon, material, target_extra,
                     top_extra.find("time:") == std::string::npos ? top_extra + "\ntime: {end: 1e-6}" : top_extra);
}

// Marks every bond for which cut(i, j) holds broken (both directed copies: the rows of i and j).
template <class Cut>
void break_bonds(PdBody& b, Cut&& cut) {
  for (size_t i = 0; i < b.n; ++i)
    for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k)
      if (cut(i, b.partner(i, k))) b.bond_code[k] |= kBondBroken;
  b.invalidate_tiles();
}

}  // namespace pdlee::test
