#include "pdlee/analysis/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "pdlee/core/archive.hpp"
#include "pdlee/core/parallel.hpp"

namespace pdlee {

void compute_fields(const Simulation& sim, Fields& f) {
  const PdBody& b = sim.body();
  const BondedContact bonded = sim.contact().bonded();
  f.bond_energy = observe_bonds(b, sim.scenario().pd.compression, f.damage, f.stress6, f.von_mises,
                                sim.contact().bonded_by_kernel() ? &bonded : nullptr, &f.bonded_contact_energy);
}

BodyGroups body_groups(const PdBody& b) {
  BodyGroups g;
  const size_t nm = static_cast<size_t>(b.nmat);
  std::vector<char> joined(nm * nm, 0);
#pragma omp parallel
  {
    std::vector<char> mine(nm * nm, 0);
#pragma omp for schedule(static) nowait
    for (size_t i = 0; i < b.n; ++i)
      if (!b.mixed_family.empty() && b.mixed_family[i])
        for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k)
          mine[b.material[i] * nm + b.material[b.partner(i, k)]] = 1;
#pragma omp critical
    for (size_t p = 0; p < nm * nm; ++p) joined[p] |= mine[p];
  }
  g.interface_of.assign(nm * nm, -1);
  auto name = [&](size_t m) {
    return m < b.material_names.size() ? b.material_names[m] : "material" + std::to_string(m);
  };
  for (size_t a = 0; a < nm; ++a)
    for (size_t c = a + 1; c < nm; ++c)
      if (joined[a * nm + c] || joined[c * nm + a]) {
        g.interface_of[a * nm + c] = g.interface_of[c * nm + a] = static_cast<int>(g.interface_names.size());
        g.interface_names.push_back(name(a) + "_" + name(c));
      }
  // per lattice column (area dx^2) an offset with n_z > 0 crosses a plane n_z times (as for G_c, constants.cpp)
  double crossings = 0;
  for (const auto& e : b.stencil) crossings += std::max(e.n[2], 0);
  g.cross_bonds_per_area = crossings / (b.spacing * b.spacing);
  g.layer_names = b.layer_names;
  g.layer_particles.assign(g.layer_names.size(), 0);
  if (!g.layer_names.empty())
    for (size_t i = 0; i < b.n; ++i) ++g.layer_particles[b.layer[i]];
  return g;
}

std::vector<size_t> particles_per_material(const PdBody& b) {
  std::vector<size_t> per(b.nmat, 0);
  for (size_t i = 0; i < b.n; ++i) ++per[b.material[i]];
  return per;
}

BrokenBonds count_broken_bonds(const PdBody& b, const BodyGroups& g) {
  // The bond codes in blocks, counted by one vector loop; only a block that
  // holds a broken bond (rare but in a fragmented body) finds its particles and their materials.
  constexpr size_t kBlock = 256;
  BrokenBonds r;
  const size_t ni = g.interface_names.size(), nm = static_cast<size_t>(b.nmat), nb = b.bonds();
  r.per_interface.assign(ni, 0);
  const uint16_t* code = b.bond_code.data();
  const uint32_t* offset = b.bond_offset.data();
  uint64_t total = 0;
#pragma omp parallel reduction(+ : total)
  {
    std::vector<uint64_t> mine(ni, 0);
#pragma omp for schedule(static) nowait
    for (size_t k0 = 0; k0 < nb; k0 += kBlock) {
      const size_t k1 = std::min(nb, k0 + kBlock);
      uint32_t c = 0;
      static_assert(kBondBroken == 0x8000, "the broken bit is the top bit");
      for (size_t k = k0; k < k1; ++k) c += code[k] >> 15;  // the kBondBroken bit
      total += c;
      if (c == 0 || ni == 0 || b.mixed_family.empty()) continue;
      size_t i = static_cast<size_t>(std::upper_bound(offset, offset + b.n + 1, k0) - offset) - 1;  // k0's row
      for (size_t k = k0; k < k1; ++k) {
        if (!(code[k] & kBondBroken)) continue;
        while (offset[i + 1] <= k) ++i;
        if (!b.mixed_family[i]) continue;
        const int f = g.interface_of[b.material[i] * nm + b.material[b.partner(i, k)]];
        if (f >= 0) ++mine[f];
      }
    }
#pragma omp critical
    for (size_t f = 0; f < ni; ++f) r.per_interface[f] += mine[f];
  }
  r.total = total;
  return r;
}

double delaminated_area(uint64_t broken_directed, const BodyGroups& g) {
  return g.cross_bonds_per_area > 0 ? 0.5 * static_cast<double>(broken_directed) / g.cross_bonds_per_area : 0.0;
}

std::vector<double> layer_mean_damage(const PdBody& b, const BodyGroups& g, const std::vector<double>& damage) {
  std::vector<double> mean = deterministic_group_sums(
      b.n, g.layer_names.size(), [&](size_t i) { return b.layer[i]; }, [&](size_t i) { return damage[i]; });
  for (size_t l = 0; l < mean.size(); ++l)
    mean[l] = g.layer_particles[l] ? mean[l] / static_cast<double>(g.layer_particles[l]) : 0.0;
  return mean;
}

Sample take_sample(const Simulation& sim, double threshold, const Fields& f, const BodyGroups& g) {
  const PdBody& b = sim.body();
  const MetricMass mass(sim);
  Sample s;
  double max_f2 = 0;  // the largest |f_i|^2
  s.time = sim.system().time;
  s.step = sim.system().step;
  s.dt = sim.time_step().dt;
  s.energy = sim.energies(f.bond_energy, f.bonded_contact_energy);
  s.external_work = sim.external_work();
  const BrokenBonds broken = count_broken_bonds(b, g);
  s.broken_bonds = broken.total;
  s.interface_broken = broken.per_interface;
  for (uint64_t n : broken.per_interface) s.interface_area.push_back(delaminated_area(n, g));
  for (size_t i = 0; i < b.n; ++i) {
    if (f.damage[i] > 0) ++s.damaged_particles;
    if (f.damage[i] > threshold) {
      ++s.removed_particles;
      s.mass_removed += mass(i);
    }
    max_f2 = std::max(max_f2, b.f[0][i] * b.f[0][i] + b.f[1][i] * b.f[1][i] + b.f[2][i] * b.f[2][i]);
    s.max_von_mises = std::max(s.max_von_mises, f.von_mises[i]);
  }
  s.max_force = std::sqrt(max_f2);  // (sqrt is monotone: the largest |f_i|)
  s.mean_displacement =
      deterministic_sum(
          b.n,
          [&](size_t i) { return std::sqrt(b.u[0][i] * b.u[0][i] + b.u[1][i] * b.u[1][i] + b.u[2][i] * b.u[2][i]); }) /
      double(b.n);
  s.layer_damage = layer_mean_damage(b, g, f.damage);
  for (const auto& fi : sim.indenter_forces()) s.indenter_force += fi;
  s.max_contact_force = sim.step_peaks().contact_force;  // (the force call took it)
  double grains = 0;
  for (const auto& sp : sim.system().spheres) grains += sp.mass;
  s.erosion_ratio = grains > 0 ? s.mass_removed / grains : 0.0;
  return s;
}

MetricMass::MetricMass(const Simulation& sim) : b_(sim.body()) {
  const Scenario& sc = sim.scenario();
  if (sc.mass_convention == MassConvention::Particle) return;
  const double shape = sc.mass_convention == MassConvention::Sphere ? std::numbers::pi / 6.0 : 1.0;
  for (const auto& m : sc.materials) per_volume_.push_back(m.density * shape);
}

double mean_free_displacement(const PdBody& b, const std::vector<uint8_t>& constrained, size_t free) {
  if (free == 0) return 0.0;
  return deterministic_sum(
             b.n,
             [&](size_t i) {
               return constrained[i] ? 0.0
                                     : std::sqrt(b.u[0][i] * b.u[0][i] + b.u[1][i] * b.u[1][i] + b.u[2][i] * b.u[2][i]);
             }) /
         double(free);
}

double mean_displacement_of(const PdBody& b, const std::vector<uint8_t>& in) {
  const auto n = static_cast<size_t>(std::count_if(in.begin(), in.end(), [](uint8_t c) { return c != 0; }));
  if (n == 0) return 0.0;
  return deterministic_sum(
             b.n,
             [&](size_t i) {
               return in[i] ? std::sqrt(b.u[0][i] * b.u[0][i] + b.u[1][i] * b.u[1][i] + b.u[2][i] * b.u[2][i]) : 0.0;
             }) /
         double(n);
}

double kinetic_energy_of(const PdBody& b, const std::vector<uint8_t>& in) {
  return deterministic_sum(b.n, [&](size_t i) {
    return in[i] ? 0.5 * b.mass[i] * (b.v[0][i] * b.v[0][i] + b.v[1][i] * b.v[1][i] + b.v[2][i] * b.v[2][i]) : 0.0;
  });
}

double projected_free_displacement(const PdBody& b, const std::vector<uint8_t>& constrained, size_t free,
                                   const std::vector<uint32_t>& fragment_of, double ahead) {
  if (free == 0) return 0.0;
  // each fragment's momentum and mass, then its particles moved on at the fragment's velocity;
  // only a fragment in free flight flies on: one that touches something (the net force on it, its
  // bonds' forces cancelling, is not zero: a loose particle rattling in the crater) stays
  uint32_t nf = 0;
  for (uint32_t f : fragment_of)
    if (f != UINT32_MAX) nf = std::max(nf, f + 1);
  const size_t m = static_cast<size_t>(nf);
  std::vector<double> p(4 * m, 0.0), force(4 * m, 0.0), moved(3 * m, 0.0);
  for (size_t i = 0; i < b.n; ++i) {
    const uint32_t f = fragment_of.empty() ? UINT32_MAX : fragment_of[i];
    if (f == UINT32_MAX) continue;
    for (int d = 0; d < 3; ++d) {
      p[4 * f + d] += b.mass[i] * b.v[d][i];
      moved[3 * f + d] += b.mass[i] * b.u[d][i];
      force[4 * f + d] += b.f[d][i];
      force[4 * f + 3] += std::abs(b.f[d][i]);
    }
    p[4 * f + 3] += b.mass[i];
  }
  for (uint32_t f = 0; f < nf; ++f) {
    // in flight: nothing touches it (the net force, its bonds' forces cancelling, is zero to
    // rounding), its centre of mass has left its place by a spacing and moves on the way it went
    // (a loose particle rattling in the crater, or one heading back into the body, stays)
    const double net = std::abs(force[4 * f]) + std::abs(force[4 * f + 1]) + std::abs(force[4 * f + 2]);
    const Vec3 U = (1.0 / p[4 * f + 3]) * Vec3{moved[3 * f], moved[3 * f + 1], moved[3 * f + 2]};
    const Vec3 P{p[4 * f], p[4 * f + 1], p[4 * f + 2]};
    const bool flying = net <= 1e-9 * force[4 * f + 3] && norm(U) >= b.spacing && dot(U, P) > 0;
    if (!flying) p[4 * f] = p[4 * f + 1] = p[4 * f + 2] = 0;
  }
  return deterministic_sum(b.n,
                           [&](size_t i) {
                             if (constrained[i]) return 0.0;
                             const uint32_t f = fragment_of.empty() ? UINT32_MAX : fragment_of[i];
                             const double k = f == UINT32_MAX ? 0.0 : ahead / p[4 * f + 3];
                             const double x = b.u[0][i] + (f == UINT32_MAX ? 0.0 : k * p[4 * f]);
                             const double y = b.u[1][i] + (f == UINT32_MAX ? 0.0 : k * p[4 * f + 1]);
                             const double z = b.u[2][i] + (f == UINT32_MAX ? 0.0 : k * p[4 * f + 2]);
                             return std::sqrt(x * x + y * y + z * z);
                           }) /
         double(free);
}

uint64_t broken_bonds_of(const PdBody& b, const std::vector<uint8_t>& in) {
  const uint16_t* code = b.bond_code.data();
  uint64_t total = 0;
#pragma omp parallel for reduction(+ : total) schedule(static)
  for (size_t i = 0; i < b.n; ++i) {
    if (!in[i]) continue;
    uint32_t c = 0;
    for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) c += code[k] >> 15;  // the kBondBroken bit
    total += c;
  }
  return total;
}

Detached detached_fragments(const PdBody& b, const std::vector<uint8_t>& anchor, const MetricMass& mass,
                            std::vector<uint8_t>* in_body, std::vector<uint32_t>* fragment_of) {
  // union-find over the intact bonds (each from its lower end), the root the lower index
  std::vector<uint32_t> up(b.n);
  for (size_t i = 0; i < b.n; ++i) up[i] = static_cast<uint32_t>(i);
  auto root = [&](uint32_t i) {
    while (up[i] != i) i = up[i] = up[up[i]];  // (path halving)
    return i;
  };
  for (size_t i = 0; i < b.n; ++i)
    for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
      if (b.bond_code[k] & kBondBroken) continue;
      const uint32_t j = b.partner(i, k);
      if (j <= i) continue;
      const uint32_t ri = root(static_cast<uint32_t>(i)), rj = root(j);
      if (ri != rj) up[std::max(ri, rj)] = std::min(ri, rj);
    }
  std::vector<uint32_t> size(b.n, 0);
  std::vector<uint8_t> body(b.n, 0);
  bool anchored = false;
  for (size_t i = 0; i < b.n; ++i) {
    const uint32_t r = root(static_cast<uint32_t>(i));
    ++size[r];
    if (!anchor.empty() && anchor[i]) body[r] = 1, anchored = true;
  }
  if (!anchored && b.n > 0) {
    uint32_t big = 0;
    for (uint32_t r = 0; r < b.n; ++r)
      if (size[r] > size[big]) big = r;
    body[big] = 1;
  }
  Detached d;
  if (in_body) in_body->assign(b.n, 0);
  if (fragment_of) fragment_of->assign(b.n, UINT32_MAX);
  uint32_t fragments = 0;
  for (size_t i = 0; i < b.n; ++i)
    if (!body[up[i]]) {  // (after root() on every particle, up[i] is its root)
      ++d.particles;
      d.mass += mass(i);
      if (fragment_of) {  // (a root is its fragment's lowest particle: numbered when first met)
        auto& f = (*fragment_of)[up[i]];
        if (f == UINT32_MAX) f = fragments++;
        (*fragment_of)[i] = f;
      }
    } else if (in_body) {
      (*in_body)[i] = 1;
    }
  return d;
}

double crater_depth(const PdBody& b, const std::vector<double>& damage, double threshold) {
  std::vector<uint32_t> todo;
  std::vector<uint8_t> seen(b.n, 0);
  for (size_t i = 0; i < b.n; ++i)
    if (damage[i] > threshold && b.depth[i] < b.spacing) {
      todo.push_back(static_cast<uint32_t>(i));
      seen[i] = 1;
    }
  if (todo.empty()) return 0.0;
  double deepest = 0;
  while (!todo.empty()) {
    const uint32_t i = todo.back();
    todo.pop_back();
    deepest = std::max(deepest, b.depth[i]);
    for (uint32_t k = b.bond_offset[i]; k < b.bond_offset[i + 1]; ++k) {
      const uint32_t j = b.partner(i, k);
      if (!seen[j] && damage[j] > threshold) {
        seen[j] = 1;
        todo.push_back(j);
      }
    }
  }
  return deepest + 0.5 * b.spacing;
}

void state(StateArchive& a, Sample& s) {
  static_assert(sizeof(Sample) == 352 || sizeof(void*) != 8, "a member was added to Sample: add it here");
  a(s.time, s.dt, s.step, s.energy, s.external_work, s.broken_bonds, s.damaged_particles, s.removed_particles);
  a(s.mass_removed, s.mean_displacement, s.max_force, s.max_von_mises, s.indenter_force, s.interface_broken);
  a(s.interface_area, s.layer_damage, s.max_contact_force, s.peak_force, s.peak_von_mises, s.peak_contact_force);
  a(s.mean_displacement_free, s.mean_displacement_free_average, s.detached_mass, s.detached_particles);
  a(s.crater_depth, s.erosion_ratio, s.mean_displacement_attached, s.kinetic_energy_attached);
  a(s.mean_displacement_free_projected);
}

}  // namespace pdlee
