#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pdlee/geometry/regions.hpp"
#include "pdlee/geometry/shapes.hpp"
#include "pdlee/pd/body.hpp"
#include "pdlee/pd/surface_correction.hpp"

namespace pdlee {

namespace {

double base_micromodulus(const MaterialSpec& m, const PdOptions& o, double delta) {
  if (m.micromodulus) return *m.micromodulus;
  return o.micromodulus == MicromodulusForm::Paper ? micromodulus_paper(m.youngs_modulus, m.poisson_ratio, delta)
                                                   : micromodulus_bulk(m.youngs_modulus, m.poisson_ratio, delta);
}

// Critical stretch for a given fracture energy: Eq. 5, or the lattice plane sum when calibrated.
double stretch_for_energy(double G, double c, const PdOptions& o, const PdBody& b) {
  if (o.calibration == Calibration::Lattice) return std::sqrt(G / (c * b.sums.plane_energy_per_c_sc2));
  return critical_stretch_from_energy(G, c, b.horizon);
}

// Does the reference segment from particle p along xi cross one of the precrack rectangles?
bool crosses_precrack(const std::vector<PrecrackSpec>& cracks, const PdBody& b, size_t p, const StencilEntry& e) {
  const Vec3 a{b.X[0][p], b.X[1][p], b.X[2][p]};
  for (const auto& c : cracks) {
    const int ax = c.axis;
    const double s0 = a[ax] - c.at, s1 = a[ax] + e.xi[ax] - c.at;
    if ((s0 < 0) == (s1 < 0)) continue;
    const double t = s0 / (s0 - s1);
    bool inside = true;
    for (int d = 0; d < 3; ++d) {
      if (d == ax) continue;
      const double x = a[d] + t * e.xi[d];
      inside = inside && x >= c.min[d] && x <= c.max[d];
    }
    if (inside) return true;
  }
  return false;
}

}  // namespace

void build_pair_table(const Scenario& sc, PdBody& b) {
  const int nm = static_cast<int>(sc.materials.size());
  const PdOptions& o = sc.pd;
  b.nmat = nm;
  b.pair.assign(nm * nm, BondParams{});
  b.derived.clear();
  const bool calibrate = o.calibration == Calibration::Lattice;
  // Interior bonds are scaled by 1/uniaxial_ratio by the lattice calibration (in c) or by the
  // energy surface correction (in the per-bond factor); either way the bulk has the continuum E.
  const double bulk_scale =
      (calibrate || o.surface_correction == SurfaceCorrection::Energy) ? 1.0 / b.sums.uniaxial_ratio : 1.0;
  std::vector<BondParams> own(nm);
  for (int a = 0; a < nm; ++a) {
    const auto& m = sc.materials[a];
    BondParams p;
    // The lattice calibration targets the input E itself: c = 12 E / (pi delta^4) is the PMB
    // micromodulus with that Young's modulus (bond-based PD has nu = 1/4 whatever the input nu).
    const double c0 = calibrate && !m.micromodulus ? micromodulus_paper(m.youngs_modulus, 0.25, b.horizon)
                                                   : base_micromodulus(m, o, b.horizon);
    p.c = c0 * (calibrate ? bulk_scale : 1.0);
    if (m.fracture_energy) p.critical_stretch = stretch_for_energy(*m.fracture_energy, p.c, o, b);
    if (m.critical_stretch) p.critical_stretch = *m.critical_stretch;
    if (m.compressive_yield_stretch && o.compression != Compression::Elastic)
      p.yield_stretch = *m.compressive_yield_stretch;
    own[a] = p;
  }
  auto effective = [&](const BondParams& p, DerivedPair& d) {
    d.micromodulus = p.c;
    d.critical_stretch = p.critical_stretch;
    d.yield_stretch = p.yield_stretch;
    const double g = o.surface_correction == SurfaceCorrection::Energy ? bulk_scale : 1.0;  // interior bond factor
    d.effective_youngs_modulus = b.sums.uniaxial_ratio * g * pmb_youngs_modulus(p.c, b.horizon);
    d.effective_fracture_energy =
        std::isfinite(p.critical_stretch)
            ? g * p.c * p.critical_stretch * p.critical_stretch * b.sums.plane_energy_per_c_sc2
            : std::numeric_limits<double>::infinity();
  };
  for (int a = 0; a < nm; ++a)
    for (int c = 0; c < nm; ++c) {
      BondParams p;
      if (a == c) {
        p = own[a];
      } else {
        const auto &pa = own[a], &pc = own[c];
        switch (o.interface_stiffness) {
          case InterfaceStiffness::Series: p.c = 2 * pa.c * pc.c / (pa.c + pc.c); break;  // equal halves in series
          case InterfaceStiffness::Arithmetic: p.c = 0.5 * (pa.c + pc.c); break;
          case InterfaceStiffness::Weaker: p.c = std::min(pa.c, pc.c); break;
        }
        p.critical_stretch = std::min(pa.critical_stretch, pc.critical_stretch);
        const InterfaceSpec* is = nullptr;
        for (const auto& i : sc.interfaces)
          if ((i.a == sc.materials[a].name && i.b == sc.materials[c].name) ||
              (i.b == sc.materials[a].name && i.a == sc.materials[c].name))
            is = &i;
        if (is && o.interface_strength == InterfaceStrength::FractureEnergy) {
          if (is->fracture_energy) p.critical_stretch = stretch_for_energy(*is->fracture_energy, p.c, o, b);
          if (is->critical_stretch) p.critical_stretch = *is->critical_stretch;
        }
        p.yield_stretch = std::max(pa.yield_stretch, pc.yield_stretch);  // the weaker side yields first
      }
      p.contact_k = o.contact_stiffness * p.c / b.horizon;
      b.pair[a * nm + c] = p;
      if (c < a) continue;
      DerivedPair d;
      d.a = a;
      d.b = c;
      d.name = a == c ? sc.materials[a].name : sc.materials[a].name + "/" + sc.materials[c].name;
      effective(p, d);
      if (a == c && sc.materials[a].fracture_energy) d.input_fracture_energy = *sc.materials[a].fracture_energy;
      for (const auto& i : sc.interfaces)
        if (a != c &&
            ((i.a == sc.materials[a].name && i.b == sc.materials[c].name) ||
             (i.b == sc.materials[a].name && i.a == sc.materials[c].name)) &&
            i.fracture_energy)
          d.input_fracture_energy = *i.fracture_energy;
      b.derived.push_back(d);
    }
}

PdBody build_body(const Scenario& sc) {
  const TargetSpec& t = sc.target;
  PdBody b;
  b.spacing = t.spacing;
  b.horizon = t.horizon;
  b.periodic = t.periodic;
  b.stencil = make_stencil(t.spacing, t.horizon, sc.pd.partial_volume);
  if (b.stencil.size() >= 0x7FFF)
    throw InputError({sc.source_file}, "target.horizon", "horizon too large for the stencil");
  b.sums = lattice_sums(b.stencil, t.spacing, t.horizon);
  for (const auto& m : sc.materials) b.material_names.push_back(m.name);
  for (const auto& l : t.layers) b.layer_names.push_back(l.name);
  build_pair_table(sc, b);

  SourceLocation where{sc.source_file};
  LatticeFill L = fill_lattice(t, where);
  const int single = t.layers.empty() ? sc.material_index(t.material) : -1;
  auto layer_of = [&](size_t p) { return t.layers.empty() ? 0 : layer_at_depth(t.layers, L.depth[p]); };
  auto material_of = [&](int lay) { return t.layers.empty() ? single : sc.material_index(t.layers[lay].material); };
  if (!t.remove.empty()) {  // notches and holes: drop those lattice points before any bond exists
    size_t keep = 0;
    for (size_t p = 0; p < L.cell.size(); ++p) {
      const Vec3 x = L.origin + t.spacing * Vec3{double(L.cell[p][0]), double(L.cell[p][1]), double(L.cell[p][2])};
      if (removed_by_target(sc, x, L.depth[p])) continue;
      L.cell[keep] = L.cell[p];
      L.depth[keep] = L.depth[p];
      ++keep;
    }
    L.cell.resize(keep);
    L.depth.resize(keep);
    if (keep == 0) throw InputError(where, "target.remove", "the removal regions remove every particle");
  }
  b.origin = L.origin;
  b.dims = L.dims;
  const int reach = static_cast<int>(std::floor(t.horizon / t.spacing + 1e-9));
  for (int d = 0; d < 3; ++d)
    if (t.periodic[d] && L.dims[d] <= 2 * reach)
      throw InputError(where, "target.periodic",
                       fmt::format("periodic direction {} has {}; more than twice the horizon ({} cells) is needed",
                                   "xyz"[d], counted(L.dims[d], "lattice cell"), 2 * reach));
  const size_t n = L.cell.size();
  b.n = n;
  for (int d = 0; d < 3; ++d) {
    b.X[d].resize(n);
    b.u[d].assign(n, 0.0);
    b.v[d].assign(n, 0.0);
    b.f[d].assign(n, 0.0);
  }
  b.mass.resize(n);
  b.volume.resize(n);
  b.material.resize(n);
  b.layer.resize(n);
  b.depth = L.depth;
  b.material32.resize(n);
  b.released_energy.assign(n, 0.0);
  b.plastic_work.assign(n, 0.0);
  const double V = t.spacing * t.spacing * t.spacing;
  for (size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) b.X[d][i] = L.origin[d] + L.cell[i][d] * t.spacing;
    const int lay = layer_of(i);
    const int mat = material_of(lay);
    b.layer[i] = static_cast<uint8_t>(lay);
    b.material[i] = static_cast<uint8_t>(mat);
    b.material32[i] = mat;
    b.volume[i] = V;
    // Table 3's masses are rho * pi/6 * d^3 (sphere); the default is the cell, rho * dx^3.
    const double shape = sc.pd.mass == MassMode::Sphere ? std::numbers::pi / 6.0 : 1.0;
    b.mass[i] = sc.materials[mat].density * V * shape;
  }
  // A layer no particle centre falls in is not in the body: a coating that silently vanished.
  if (!t.layers.empty()) {
    std::vector<size_t> count(t.layers.size(), 0);
    for (size_t i = 0; i < n; ++i) ++count[b.layer[i]];
    for (size_t l = 0; l < t.layers.size(); ++l)
      if (count[l] == 0)
        throw InputError(t.layers[l].where, t.layers[l].key,
                         fmt::format("layer '{}' ({:.4g} mm thick) holds no particle at the spacing {:.4g} mm: make it "
                                     "thicker or the spacing finer",
                                     t.layers[l].name, t.layers[l].thickness * 1e3, t.spacing * 1e3));
  }
  // Report only the materials and pairs the PD particles use: a material given for the DEM grains
  // alone (sand) has a pair-table row, but listing "sand/gelcoat" as an interface reads as if sand
  // were part of the target. b.pair itself keeps every row; the kernels index it by material.
  std::vector<char> used(sc.materials.size(), 0);
  for (size_t i = 0; i < n; ++i) used[b.material[i]] = 1;
  std::erase_if(b.derived, [&](const DerivedPair& d) { return !used[d.a] || !used[d.b]; });

  // Bonds by lattice lookup: a dense grid of the bounding box maps lattice cells to particles.
  std::vector<int32_t> grid(size_t(L.dims[0]) * L.dims[1] * L.dims[2], -1);
  auto gidx = [&](int i, int j, int k) { return (size_t(k) * L.dims[1] + j) * L.dims[0] + i; };
  for (size_t p = 0; p < n; ++p) grid[gidx(L.cell[p][0], L.cell[p][1], L.cell[p][2])] = static_cast<int32_t>(p);
  b.bond_offset.resize(n + 1);
  b.bond_offset[0] = 0;
  b.family_volume.assign(n, 0.0);
  size_t total = 0;
  // The partners from the lattice instead of stored (PdBody::partner) where no axis wraps (then the
  // neighbour's linear cell is the particle's plus the stencil entry's offset), unless the box's cell
  // map would rival the partner list.
  const bool wraps = t.periodic[0] || t.periodic[1] || t.periodic[2];
  const bool lattice_partners = !wraps && grid.size() + n < n * b.stencil.size() / 4;
  if (lattice_partners) {
    b.cell_of.resize(n);
    for (size_t p = 0; p < n; ++p) b.cell_of[p] = static_cast<uint32_t>(gidx(L.cell[p][0], L.cell[p][1], L.cell[p][2]));
    b.stencil_step.resize(b.stencil.size());
    for (size_t s = 0; s < b.stencil.size(); ++s)
      b.stencil_step[s] = (int64_t(b.stencil[s].n[2]) * L.dims[1] + b.stencil[s].n[1]) * L.dims[0] + b.stencil[s].n[0];
    b.cell_particle.assign(grid.begin(), grid.end());  // (-1 -> UINT32_MAX)
  } else
    b.bond_j.reserve(n * b.stencil.size());
  b.bond_code.reserve(n * b.stencil.size());  // (an upper bound: no reallocation, untouched pages cost nothing)
  for (size_t p = 0; p < n; ++p) {
    for (size_t s = 0; s < b.stencil.size(); ++s) {
      int c[3];
      bool ok = true;
      for (int d = 0; d < 3; ++d) {
        c[d] = L.cell[p][d] + b.stencil[s].n[d];
        if (c[d] < 0 || c[d] >= L.dims[d]) {
          if (!t.periodic[d]) {
            ok = false;
            break;
          }
          c[d] = (c[d] + L.dims[d]) % L.dims[d];
        }
      }
      if (!ok) continue;
      int32_t q = grid[gidx(c[0], c[1], c[2])];
      if (q < 0) continue;
      if (!t.precracks.empty() && crosses_precrack(t.precracks, b, p, b.stencil[s])) continue;
      if (!lattice_partners)
        b.bond_j.push_back(static_cast<uint32_t>(q));
      else if (int64_t(b.cell_of[p]) + b.stencil_step[s] !=
               int64_t(gidx(c[0], c[1], c[2])))  // (cannot happen without a wrap)
        throw std::logic_error("pdlee: the lattice's partner map disagrees with the grid");
      b.bond_code.push_back(static_cast<uint16_t>(s));
      if (sc.pd.surface_correction == SurfaceCorrection::Energy)
        b.bond_scale.push_back(static_cast<float>(b.stencil[s].volume_factor));
      b.family_volume[p] += b.volume[q];
      ++total;
    }
    if (total > 0xFFFFFFF0u) throw InputError(where, "target.spacing", "more than 4e9 bonds");
    b.bond_offset[p + 1] = static_cast<uint32_t>(total);
  }
  b.mixed_family.assign(n, 0);
  for (size_t p = 0; p < n; ++p)
    for (uint32_t k = b.bond_offset[p]; k < b.bond_offset[p + 1]; ++k)
      if (b.material[b.partner(p, k)] != b.material[p]) b.mixed_family[p] = 1;
  if (sc.pd.surface_correction == SurfaceCorrection::Energy) apply_surface_correction(b);
  if (sc.pd.failure == Failure::Lammps) {
    b.s0.assign(n, std::numeric_limits<double>::infinity());
    b.s0_next.assign(n, std::numeric_limits<double>::infinity());
    for (const auto& m : sc.materials) b.alpha.push_back(m.alpha);
  }
  return b;
}

}  // namespace pdlee
