#include "pdlee/solver/simulation.hpp"

#include <omp.h>

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "pdlee/core/archive.hpp"
#include "pdlee/dem/aim.hpp"
#include "pdlee/dem/hertz_normal.hpp"
#include "pdlee/geometry/regions.hpp"

namespace pdlee {

bool time_step_adapts(const Scenario& sc) { return !sc.impactors.empty() && !sc.time.step; }

TimeStepInfo choose_time_step(const Scenario& sc, double stable) {
  TimeStepInfo t;
  t.stable = stable;
  double dt;
  if (!std::isfinite(stable))
    throw InputError(sc.time.step_where, "time.step",
                     "the body has no stiffness (no bonds and no repulsion), so there is no stable step to choose");
  if (sc.time.step) {
    dt = *sc.time.step;
    t.rule = "fixed (time.step)";
    if (sc.time.max_step && dt > *sc.time.max_step)
      throw InputError(sc.time.step_where, "time.step",
                       fmt::format("the fixed step {:.4g} s exceeds time.max_step {:.4g} s", dt, *sc.time.max_step));
    if (dt > stable && !sc.time.allow_unstable_step)
      throw InputError(sc.time.step_where, "time.step",
                       fmt::format("step {:.4g} s is above the stable step {:.4g} s (Silling-Askari, from the stiffest "
                                   "particle's bonds); velocity Verlet would diverge. Use at most {:.4g} s, or set "
                                   "time.allow_unstable_step: true to run it anyway",
                                   dt, stable, stable));
  } else {
    if (sc.time.safety > 1 && !sc.time.allow_unstable_step)
      throw InputError(sc.time.safety_where, "time.safety",
                       fmt::format("safety {:g} puts the step above the stable one; use at most 1, or set "
                                   "time.allow_unstable_step: true to run it anyway",
                                   sc.time.safety));
    dt = sc.time.safety * stable;
    t.rule = "safety x stable";
    if (sc.time.max_step && *sc.time.max_step < dt) {
      dt = *sc.time.max_step;
      t.rule = "time.max_step";
    }
  }
  // A whole number of steps that ends exactly at time.end, never above the chosen step.
  t.steps = static_cast<long>(std::ceil(sc.time.end / dt * (1 - 1e-12)));
  if (t.steps < 1) t.steps = 1;
  t.dt = sc.time.end / static_cast<double>(t.steps);
  return t;
}

Simulation::Simulation(const Scenario& sc) : Simulation(sc, build_body(sc)) {}

Simulation::Simulation(const Scenario& sc, PdBody body) : sc_(sc) {
  sys_.body = std::move(body);
  setup();
}

void Simulation::setup() {
  PdBody& b = sys_.body;
  const double dc = sc_.pd.contact_distance * b.spacing;
  contact_ = sc_.pd.contact_rule == ContactRule::Lammps
                 ? ShortRangeContact::lammps(
                       b.spacing, ShortRangeContact::lattice_skin(ShortRangeContact::kLammpsDistance) * b.spacing)
                 : ShortRangeContact(dc, ShortRangeContact::lattice_skin(sc_.pd.contact_distance) * b.spacing);
  // The tiled bond kernels (every law) repel crushed bonded pairs themselves.
  contact_.set_bonded_by_kernel(true, b.spacing);
  ts_ = choose_time_step(sc_, stable_time_step(b));
  apply_initial_conditions();
  add_spheres();
  refuse_starting_overlaps();
  if (!sys_.spheres.empty()) {
    sphere_contact_ = SpherePdContact(sc_, b, sphere_material_);
    std::vector<bool> seen(sc_.materials.size(), false);
    for (size_t i = 0; i < b.n; ++i) seen[b.material[i]] = true;
    for (const auto& w : sc_.walls) seen[sc_.material_index(w.material)] = true;
    for (size_t m = 0; m < seen.size(); ++m)
      if (seen[m]) target_materials_.push_back(static_cast<int>(m));
    adaptive_ = time_step_adapts(sc_);
  }
  dt_base_ = ts_.dt;
  dt_free_ = std::min(sc_.time.safety * ts_.stable, sc_.time.end);
  compute_forces(0.0);
  if (adaptive_) {
    // the first step's value, for reports: the run may change it
    const double c = contact_limit();
    if (sc_.time.contact_aware && !contact_near()) {
      ts_.dt = dt_free_;
      ts_.rule = "safety x stable (contact_aware, no contact near)";
    } else if (c < ts_.dt) {
      ts_.dt = c;
      ts_.rule = "contact limit (time.steps_per_contact)";
    }
    ts_.steps = static_cast<long>(std::ceil(sc_.time.end / ts_.dt * (1 - 1e-12)));
  }
}

void Simulation::apply_initial_conditions() {
  PdBody& b = sys_.body;
  // Initial velocity fields, in order.
  for (const auto& iv : sc_.target.initial_velocity) {
    for (uint32_t i : select_region(iv.region, b, sc_)) {
      Vec3 v = iv.velocity;
      if (iv.type == InitialVelocitySpec::Type::Pulse) {
        const double xi = dot(Vec3{b.X[0][i], b.X[1][i], b.X[2][i]} - iv.center, iv.direction) / iv.width;
        v = iv.amplitude * std::exp(-xi * xi) * iv.direction;
      }
      for (int d = 0; d < 3; ++d) b.v[d][i] = v[d];
    }
  }
  // Boundary conditions: later entries win where regions overlap.
  std::vector<int> owner(b.n, -1);
  std::vector<double> rate(b.n, 0.0);
  for (size_t k = 0; k < sc_.target.boundary.size(); ++k) {
    const auto& bc = sc_.target.boundary[k];
    if (bc.type == BoundarySpec::Type::Absorbing) {
      // A sponge: the rate grows quadratically towards the face, so that the layer's impedance
      // changes smoothly and a wave entering it is damped out instead of reflected (overlapping
      // sponges take the larger rate).
      for (uint32_t i : select_region(bc.region, b, sc_)) {
        const double d = dot(Vec3{b.X[0][i], b.X[1][i], b.X[2][i]} - bc.point, bc.normal);
        if (d >= bc.thickness) continue;
        const auto& m = sc_.materials[b.material[i]];
        const double w = 1.0 - std::max(d, 0.0) / bc.thickness;
        rate[i] = std::max(rate[i], bc.damping * std::sqrt(m.youngs_modulus / m.density) / bc.thickness * w * w);
      }
      continue;
    }
    for (uint32_t i : select_region(bc.region, b, sc_)) owner[i] = static_cast<int>(k);
  }
  for (size_t i = 0; i < b.n; ++i)
    if (rate[i] > 0 && owner[i] < 0) {  // (a constrained particle needs no damping)
      sponge_.push_back(static_cast<uint32_t>(i));
      sponge_rate_.push_back(rate[i]);
    }
  for (size_t i = 0; i < b.n; ++i) {
    if (owner[i] < 0) continue;
    const auto& bc = sc_.target.boundary[owner[i]];
    if (bc.type == BoundarySpec::Type::Clamped) {
      clamped_.push_back(static_cast<uint32_t>(i));
      for (int d = 0; d < 3; ++d) b.v[d][i] = 0;
    } else {
      driven_.push_back(static_cast<uint32_t>(i));
      driven_v_.push_back(bc.velocity);
      driven_mask_.push_back(bc.components);
      for (int d = 0; d < 3; ++d)
        if (bc.components[d]) b.v[d][i] = bc.velocity[d];
    }
  }
}

void Simulation::add_spheres() {
  const PdBody& b = sys_.body;
  // DEM spheres (Eq. 8-9): solid spheres, I = 2/5 m R^2
  for (const auto& im : sc_.impactors) {
    Sphere sp;
    const int m = sc_.material_index(im.material);
    sp.radius = 0.5 * im.diameter;
    sp.mass = sc_.materials[m].density * 4.0 / 3.0 * std::numbers::pi * std::pow(sp.radius, 3);
    sp.inertia = 0.4 * sp.mass * sp.radius * sp.radius;
    sp.x = im.position;
    sp.v = im.velocity;
    if (im.aimed && norm(im.velocity) > 0) {
      // aim at the particles' envelope, not the analytic surface: same speed, angle and gap
      const Vec3 d = normalized(im.velocity);
      if (const auto a = aim_at(b, im.aim_point, im.aim_normal, d, sp.radius)) {
        const Vec3 c_analytic = im.aim_point + sp.radius * im.aim_normal;
        sp.x = a->centre_at_touch - dot(c_analytic - im.position, d) * d;  // the same run-up distance
        aim_contact_.push_back(a->contact_point);
      } else {
        aim_contact_.push_back(im.aim_point);
      }
    } else {
      aim_contact_.push_back(im.position);
    }
    sp.omega = im.spin;
    sys_.spheres.push_back(sp);
    sphere_material_.push_back(m);
  }
}

// A grain that starts inside the target, another grain or a wall is fired off by the overlap's
// force (a grain 1 mm deep in a plate did 5.2 J of work from 0.005 J of kinetic energy): such a
// start cannot be meant, so it is refused before the first step, naming the grain and the overlap.
void Simulation::refuse_starting_overlaps() const {
  const PdBody& b = sys_.body;
  const auto& sp = sys_.spheres;
  const double rp = 0.5 * b.spacing;  // the particles' contact radius (SpherePdContact)
  const auto refuse = [&](size_t k, const std::string& what, double overlap) {
    const ImpactorSpec& im = sc_.impactors[k];
    throw InputError(im.where, im.key,
                     fmt::format("impactor {} starts overlapping {} by {:.4g} mm (its sphere, radius {:.4g} mm, "
                                 "must start clear of it: move it back along its velocity, or aim it)",
                                 k, what, overlap * 1e3, sp[k].radius * 1e3));
  };
  for (size_t k = 0; k < sp.size(); ++k) {
    const double reach = sp[k].radius + rp;
    double deepest = 0;
    size_t at = 0;
    for (size_t i = 0; i < b.n; ++i) {
      const double o = reach - norm(b.position(i) - sp[k].x);
      if (o > deepest) {
        deepest = o;
        at = i;
      }
    }
    if (deepest > 0) refuse(k, fmt::format("the target (particle {})", at), deepest);
    for (size_t j = 0; j < k; ++j) {
      const double o = sp[k].radius + sp[j].radius - norm(sp[k].x - sp[j].x);
      if (o > 0) refuse(k, fmt::format("impactor {}", j), o);
    }
    for (size_t w = 0; w < sc_.walls.size(); ++w) {
      const WallSpec& wall = sc_.walls[w];
      const double o = sp[k].radius - dot(sp[k].x - wall.point, normalized(wall.normal));
      if (o > 0) refuse(k, fmt::format("wall {}", w), o);
    }
  }
}

double Simulation::contact_limit() const {
  // Johnson's closed-form contact duration (HertzNormal::contact_time)
  auto t_hertz = [](double Estar, double Rstar, double mstar, double v) {
    return v > 0 ? HertzNormal{Estar, Rstar, mstar}.contact_time(v) : std::numeric_limits<double>::infinity();
  };
  auto estar = [&](int a, int c) {
    const auto &ma = sc_.materials[a], &mc = sc_.materials[c];
    return HertzNormal::effective_modulus(ma.youngs_modulus, ma.poisson_ratio, mc.youngs_modulus, mc.poisson_ratio);
  };
  double t = std::numeric_limits<double>::infinity();
  const auto& sp = sys_.spheres;
  for (size_t s = 0; s < sp.size(); ++s) {
    const double v = norm(sp[s].v);
    for (int m : target_materials_)
      t = std::min(t, t_hertz(estar(sphere_material_[s], m), sp[s].radius, sp[s].mass, v));
    for (size_t q = s + 1; q < sp.size(); ++q)
      t = std::min(t, t_hertz(estar(sphere_material_[s], sphere_material_[q]),
                              sp[s].radius * sp[q].radius / (sp[s].radius + sp[q].radius),
                              sp[s].mass * sp[q].mass / (sp[s].mass + sp[q].mass), norm(sp[s].v - sp[q].v)));
  }
  return t / sc_.time.steps_per_contact;
}

bool Simulation::contact_near() const {
  if (sys_.spheres.empty()) return false;
  if (sphere_contact_.active() > 0) return true;
  // Within three free steps at the fastest closing speed: spheres against each other count twice.
  double vs = 0, vp2 = 0;
  for (const auto& sp : sys_.spheres) vs = std::max(vs, norm(sp.v));
  const PdBody& b = sys_.body;
#pragma omp parallel for reduction(max : vp2)
  for (size_t i = 0; i < b.n; ++i)
    vp2 = std::max(vp2, b.v[0][i] * b.v[0][i] + b.v[1][i] * b.v[1][i] + b.v[2][i] * b.v[2][i]);
  return sphere_contact_.min_gap() <= 3.0 * (2.0 * vs + std::sqrt(vp2)) * dt_free_;
}

namespace {

// Half kick v += h f / m, then (dt > 0) drift u += dt v and f = 0 (for the force call that follows:
// each thread clears what it has just read), for particles [lo, hi); returns the largest |dt v|^2
// (0 without drift). Flat restrict pointers, so that the loop vectorises (through the
// body's arrays GCC cannot rule out aliasing).
double kick_range(size_t lo, size_t hi, double h, double dt, const double* __restrict mass, double* __restrict fx,
                  double* __restrict fy, double* __restrict fz, double* __restrict vx, double* __restrict vy,
                  double* __restrict vz, double* __restrict ux, double* __restrict uy, double* __restrict uz) {
  double moved2 = 0;
  if (dt > 0) {
#pragma omp simd reduction(max : moved2)
    for (size_t i = lo; i < hi; ++i) {
      const double im = h / mass[i];
      const double ax = vx[i] + im * fx[i], ay = vy[i] + im * fy[i], az = vz[i] + im * fz[i];
      vx[i] = ax;
      vy[i] = ay;
      vz[i] = az;
      fx[i] = fy[i] = fz[i] = 0.0;
      ux[i] += dt * ax;
      uy[i] += dt * ay;
      uz[i] += dt * az;
      moved2 = std::max(moved2, (dt * ax) * (dt * ax) + (dt * ay) * (dt * ay) + (dt * az) * (dt * az));
    }
  } else {
#pragma omp simd
    for (size_t i = lo; i < hi; ++i) {
      const double im = h / mass[i];
      vx[i] += im * fx[i];
      vy[i] += im * fy[i];
      vz[i] += im * fz[i];
    }
  }
  return moved2;
}

// (each thread kicks its share: the particles of the bond chunks it runs first)
double kick(PdBody& b, double h, double dt) {
  double moved2 = 0;
#pragma omp parallel reduction(max : moved2)
  {
    const auto [lo, hi] =
        b.thread_share(static_cast<size_t>(omp_get_thread_num()), static_cast<size_t>(omp_get_num_threads()));
    moved2 = kick_range(lo, hi, h, dt, b.mass.data(), b.f[0].data(), b.f[1].data(), b.f[2].data(), b.v[0].data(),
                        b.v[1].data(), b.v[2].data(), b.u[0].data(), b.u[1].data(), b.u[2].data());
  }
  return moved2;
}

// The second half kick as the bond kernel's closing work (ChunkWork); with `peaks` (one slot of
// two per thread) also the step's largest |f_i|^2 and, with the kernel's virial sums s6, the
// largest von Mises stress, clearing s6 for the next step (each thread its own share, once every
// bond is in).
struct HalfKick {
  PdBody* b;
  double h;
  double* peaks = nullptr;
  double* s6 = nullptr;
  static void run(void* ctx, size_t lo, size_t hi) {
    const auto* k = static_cast<const HalfKick*>(ctx);
    PdBody& b = *k->b;
    kick_range(lo, hi, k->h, 0.0, b.mass.data(), b.f[0].data(), b.f[1].data(), b.f[2].data(), b.v[0].data(),
               b.v[1].data(), b.v[2].data(), b.u[0].data(), b.u[1].data(), b.u[2].data());
    if (!k->peaks) return;
    double f2 = 0, vm = 0;
    const double *fx = b.f[0].data(), *fy = b.f[1].data(), *fz = b.f[2].data();
#pragma omp simd reduction(max : f2)
    for (size_t i = lo; i < hi; ++i) f2 = std::max(f2, fx[i] * fx[i] + fy[i] * fy[i] + fz[i] * fz[i]);
    {  // (the kernel summed the virial into s6 whenever peaks are asked for)
      double* s6 = k->s6;
      const size_t n = b.n;
      for (size_t i = lo; i < hi; ++i) {
        const double inv = 0.5 / b.volume[i];  // sigma_i = 1/(2 V_i) sum_j (x_j - x_i) (x) f_ij, as observe_bonds
        double q[6];
        for (size_t c = 0; c < 6; ++c) {
          q[c] = s6[c * n + i] * inv;
          s6[c * n + i] = 0.0;
        }
        vm = std::max(vm, von_mises(q));
      }
    }
    double* slot = k->peaks + 2 * static_cast<size_t>(omp_get_thread_num());
    slot[0] = std::max(slot[0], f2);
    slot[1] = std::max(slot[1], vm);
  }
};

}  // namespace

void Simulation::compute_forces(double t, double moved, double then_kick) {
  PdBody& b = sys_.body;
  double clock = omp_get_wtime();
  auto lap = [&clock](double& phase) {
    const double now = omp_get_wtime();
    phase += now - clock;
    clock = now;
  };
  if (then_kick == 0)  // (in a step the first half kick has cleared them)
    for (int d = 0; d < 3; ++d) std::fill(b.f[d].begin(), b.f[d].end(), 0.0);
  const BondedContact bonded = contact_.bonded();
  const BondedContact* by_kernel = contact_.bonded_by_kernel() ? &bonded : nullptr;
  // The forces that touch few particles come first (they depend on positions and velocities only),
  // so that the bond kernel's parallel region can end with the second half kick: the short-range
  // contact's list (rebuilt when needed), the indenters, the grains. The kernel runs the list's rows
  // and its pairs broken since the build chunk by chunk (ChunkWork; without tiles there are no
  // such pairs: only the tiled kernel's breaks join them); the bonds it breaks join the broken
  // pairs from the next step on: a bond breaks stretched, far from touching (past a positive
  // critical stretch; under the LAMMPS rule s0 < 0 only where all the particle's bonds were
  // stretched the step before, and touching needs a stretch below -0.1).
  contact_.prepare(b, moved);
  lap(phases_.short_range_contact);
  if (!sc_.indenters.empty()) indenter_forces_at(t, moved);
  lap(phases_.indenters);
  if (!sys_.spheres.empty()) {
    for (auto& sp : sys_.spheres) sp.force = sp.torque = Vec3{};
    sphere_contact_.compute(b, sys_.spheres, ts_.dt, moved);
    if (max_contact_force_.size() != b.n) max_contact_force_.assign(b.n, 0.0);
    step_peaks_.contact_force = 0;
    for (const auto& [i, f] : sphere_contact_.particle_forces()) {
      const double fi = norm(f);
      max_contact_force_[i] = std::max(max_contact_force_[i], fi);
      step_peaks_.contact_force = std::max(step_peaks_.contact_force, fi);
    }
  }
  lap(phases_.spheres);
  const ChunkWork rows{[](void* c, size_t i0, size_t i1) {
                         auto* s = static_cast<Simulation*>(c);
                         // (broken pairs, which write to both ends, exist only with the tiled kernel's
                         // bonded contact; the rows' kernel, which runs this on thread shares, has none)
                         s->contact_.add_chunk_rows(s->sys_.body, i0, i1);
                       },
                       this};
  HalfKick kick{&b, then_kick};
  const ChunkWork then = then_kick > 0 ? ChunkWork{&HalfKick::run, &kick} : ChunkWork{};
  // The step's peaks (track_peaks), taken by the second half kick; the virial by the tiled kernel.
  const bool peaks = track_peaks_ && then_kick > 0;
  double* s6 = nullptr;
  if (peaks) {
    peak_slots_.assign(2 * static_cast<size_t>(omp_get_max_threads()), 0.0);
    kick.peaks = peak_slots_.data();
    if (stress6_.size() != 6 * b.n) stress6_.assign(6 * b.n, 0.0);  // (then the kick clears it after each use)
    kick.s6 = s6 = stress6_.data();
  }
  if (sc_.pd.failure == Failure::Lammps) {
    // LAMMPS builds the bonds after its set-up force call: that call leaves s0 at +inf.
    broken_total_ += bond_forces_lammps(b, /*update_s0=*/bonds_exist_, by_kernel, rows, then, s6);
    bonds_exist_ = true;
  } else
    broken_total_ += bond_forces(b, sc_.pd.compression, by_kernel, rows, then, s6);
  if (peaks) {
    double f2 = 0, vm = 0;
    for (size_t k = 0; k < peak_slots_.size(); k += 2) {
      f2 = std::max(f2, peak_slots_[k]);
      vm = std::max(vm, peak_slots_[k + 1]);
    }
    step_peaks_.force = std::sqrt(f2);
    step_peaks_.von_mises = vm;
  }
  lap(phases_.bonds);  // (with the contact list's rows and the second half kick)
  contact_.take_broken(b);
  lap(phases_.short_range_contact);
}

void Simulation::indenter_forces_at(double t, double moved) {
  // fix indent's sphere: force density K (R - r)^2 along the outward radius for r < R, i.e. the
  // force K (R - r)^2 V_i; potential K (R - r)^3 / 3 V_i.
  PdBody& b = sys_.body;
  const size_t nk = sc_.indenters.size();
  indenter_force_.assign(nk, Vec3{});
  indenter_energy_ = 0;
  indenter_power_ = 0;
  // Only the particles near an indenter can touch it: a particle within R of the centre now was
  // within R + skin of the centre at the last scan while it and the centre have moved less than the
  // skin together since. The scan over all particles then runs every skin / (largest speed x dt)
  // steps, not every step; the sums run over the near list in index order, on one thread (the
  // particles left out add nothing).
  const double skin = b.spacing;
  auto center = [&](size_t k) { return sc_.indenters[k].center + t * sc_.indenters[k].velocity; };
  indenter_drift_ = moved >= 0 ? indenter_drift_ + moved : std::numeric_limits<double>::infinity();
  bool scan = indenter_near_.size() != nk;
  for (size_t k = 0; k < nk && !scan; ++k) scan = indenter_drift_ + norm(center(k) - indenter_near_center_[k]) >= skin;
  if (scan) {
    indenter_near_.assign(nk, {});
    indenter_near_center_.resize(nk);
    indenter_drift_ = 0;
    ++indenter_scans_;
    constexpr size_t kBlock = 4096;  // (the scan in fixed blocks, joined in order)
    const size_t nblock = (b.n + kBlock - 1) / kBlock;
    std::vector<std::vector<uint32_t>> found(nblock);
    for (size_t k = 0; k < nk; ++k) {
      const double reach = sc_.indenters[k].radius + skin, reach2 = reach * reach;
      const Vec3 c = indenter_near_center_[k] = center(k);
#pragma omp parallel for schedule(static) if (nblock > 1)
      for (size_t blk = 0; blk < nblock; ++blk) {
        found[blk].clear();
        for (size_t i = blk * kBlock; i < std::min(b.n, (blk + 1) * kBlock); ++i) {
          const Vec3 d = b.position(i) - c;
          if (dot(d, d) < reach2) found[blk].push_back(static_cast<uint32_t>(i));
        }
      }
      for (const auto& f : found) indenter_near_[k].insert(indenter_near_[k].end(), f.begin(), f.end());
    }
  }
  for (size_t k = 0; k < nk; ++k) {
    const auto& in = sc_.indenters[k];
    const Vec3 c = center(k);
    Vec3 on_body;
    for (const uint32_t i : indenter_near_[k]) {
      const Vec3 d = b.position(i) - c;
      const double r2 = dot(d, d);
      if (r2 >= in.radius * in.radius) continue;
      const double r = std::sqrt(r2);
      if (r == 0) continue;
      const double gap = in.radius - r;
      const Vec3 f = (in.stiffness * gap * gap * b.volume[i] / r) * d;
      for (int a = 0; a < 3; ++a) b.f[a][i] += f[a];
      on_body += f;
      indenter_energy_ += in.stiffness * gap * gap * gap / 3.0 * b.volume[i];
    }
    indenter_force_[k] = -1.0 * on_body;
    indenter_power_ += dot(on_body, in.velocity);
  }
}

void Simulation::step(double t_end) {
  PdBody& b = sys_.body;
  if (adaptive_) {
    if (sc_.time.contact_aware && !contact_near()) {
      ts_.dt = dt_free_;
      ts_.rule = "safety x stable (contact_aware, no contact near)";
    } else {
      const double c = contact_limit();
      ts_.dt = std::min(dt_base_, c);
      ts_.rule = c < dt_base_ ? "contact limit (time.steps_per_contact)" : "max_step / safety x stable";
    }
    // land on t_end: a step that would leave a sliver behind is shortened to end there
    const double left = t_end - sys_.time;
    if (left < ts_.dt * (1 + 1e-9))
      ts_.dt = left;
    else if (left < 1.5 * ts_.dt)
      ts_.dt = 0.5 * left;
  }
  const double dt = ts_.dt, h = 0.5 * dt;
  const double start = omp_get_wtime();
  // Velocity Verlet: half kick + drift, forces, half kick (spheres too, Eq. 8-9).
  for (auto& sp : sys_.spheres) {
    sp.v += (h / sp.mass) * sp.force;
    sp.omega += (h / sp.inertia) * sp.torque;
    sp.x += dt * sp.v;
  }
  // The driven particles' reaction force does work on the body (booked): the first half of the
  // step, with the old force (before the kick clears it).
  double work = 0;
  for (size_t k = 0; k < driven_.size(); ++k)
    for (int d = 0; d < 3; ++d)
      if (driven_mask_[k][d]) work -= b.f[d][driven_[k]] * driven_v_[k][d] * h;
  // the largest displacement of this step, squared (for the contact list); the forces are now 0
  double moved2 = kick(b, h, dt);
  // Constraints: clamped particles stay at rest at their reference place; driven ones move at
  // their prescribed velocity from t = 0.
  const double t1 = sys_.time + dt;
  for (uint32_t i : clamped_)
    for (int d = 0; d < 3; ++d) {
      b.u[d][i] = 0;
      b.v[d][i] = 0;
    }
  for (size_t k = 0; k < driven_.size(); ++k) {
    const uint32_t i = driven_[k];
    double m2 = 0;
    for (int d = 0; d < 3; ++d) {
      if (driven_mask_[k][d]) {  // (a free component is integrated like any particle)
        b.u[d][i] = driven_v_[k][d] * t1;
        b.v[d][i] = driven_v_[k][d];
      }
      m2 += (dt * b.v[d][i]) * (dt * b.v[d][i]);  // this step's displacement, driven or free
    }
    moved2 = std::max(moved2, m2);
  }
  const double power_before = indenter_power_;
  last_motion_ = std::sqrt(moved2);
  for (const auto& sp : sys_.spheres) last_motion_ = std::max(last_motion_, dt * norm(sp.v));
  phases_.integrate += omp_get_wtime() - start;
  compute_forces(t1, std::sqrt(moved2), /*then_kick=*/h);  // (with the second half kick)
  const double resume = omp_get_wtime();
  work += 0.5 * dt * (power_before + indenter_power_);  // the moving indenters push on the body
  for (auto& sp : sys_.spheres) {
    sp.v += (h / sp.mass) * sp.force;
    sp.omega += (h / sp.inertia) * sp.torque;
  }
  for (uint32_t i : clamped_)
    for (int d = 0; d < 3; ++d) b.v[d][i] = 0;
  for (size_t k = 0; k < driven_.size(); ++k) {
    const uint32_t i = driven_[k];
    for (int d = 0; d < 3; ++d) {
      if (!driven_mask_[k][d]) continue;
      work -= b.f[d][i] * driven_v_[k][d] * h;
      b.v[d][i] = driven_v_[k][d];
    }
  }
  // The constraint force is minus the internal force on a driven particle (its acceleration is
  // zero), so its power is -f . v. Clamped particles do not move: no work.
  external_work_ += work;
  // Absorbing layers: dv/dt = -c v over the step, exactly (v *= exp(-c dt)); the kinetic energy
  // taken out is booked so that the energy balance still closes.
  double absorbed = 0;
  const long ns = static_cast<long>(sponge_.size());
  if (ns > 0 && dt != sponge_dt_) {
    sponge_factor_.resize(sponge_.size());
    for (size_t k = 0; k < sponge_.size(); ++k) sponge_factor_[k] = std::exp(-sponge_rate_[k] * dt);
    sponge_dt_ = dt;
  }
#pragma omp parallel for reduction(+ : absorbed) schedule(static)
  for (long k = 0; k < ns; ++k) {
    const uint32_t i = sponge_[k];
    const double f = sponge_factor_[k];
    double v2 = 0;
    for (int d = 0; d < 3; ++d) {
      v2 += b.v[d][i] * b.v[d][i];
      b.v[d][i] *= f;
    }
    absorbed += 0.5 * b.mass[i] * v2 * (1.0 - f * f);
  }
  absorbed_energy_ += absorbed;
  phases_.integrate += omp_get_wtime() - resume;
  sys_.time = t1;
  ++sys_.step;
}

Energies Simulation::energies() const { return energies(bond_energy(sys_.body, sc_.pd.compression)); }

Energies Simulation::energies(double known_bond_energy, double known_bonded_contact) const {
  Energies e;
  const PdBody& b = sys_.body;
  e.kinetic = kinetic_energy(b);
  e.bond = known_bond_energy;
  e.contact = std::isnan(known_bonded_contact) ? contact_.energy(b) : contact_.energy(b, false) + known_bonded_contact;
  double rel = 0, pl = 0;
  for (size_t i = 0; i < b.n; ++i) {
    rel += b.released_energy[i];
    pl += b.plastic_work[i];
  }
  e.released = rel;
  e.plastic = pl;
  e.indenter = indenter_energy_;
  for (const auto& sp : sys_.spheres)
    e.kinetic += 0.5 * sp.mass * dot(sp.v, sp.v) + 0.5 * sp.inertia * dot(sp.omega, sp.omega);
  e.contact += sphere_contact_.stored();
  e.dissipated = sphere_contact_.dissipated();
  e.absorbed = absorbed_energy_;
  return e;
}

namespace {

// The body's state: what the steps change. The lattice, materials and bond lists are the
// scenario's and are built again; the checkpoint holds the particles' motion, which bonds broke,
// the plastic sets, the energies booked per particle, the LAMMPS rule's s0, and the tiles' copy
// of the intact bonds (their masks; the tiles' layout is built again, from the same body).
void body_state(StateArchive& a, PdBody& b) {
  a.tag("body");
  a.expect(b.n, "particle count");
  a.expect(b.bonds(), "directed bond count");
  for (int d = 0; d < 3; ++d) a(b.u[d], b.v[d], b.f[d]);
  std::vector<uint32_t> broken;  // (bonds do not heal: the built body's broken ones are among these)
  if (!a.reading())
    for (size_t k = 0; k < b.bonds(); ++k)
      if (b.bond_code[k] & kBondBroken) broken.push_back(static_cast<uint32_t>(k));
  a(broken);
  if (a.reading())
    for (uint32_t k : broken) {
      if (k >= b.bonds()) throw CheckpointError("a broken bond beyond the body's bonds");
      b.bond_code[k] |= kBondBroken;
    }
  a.sparse(b.bond_plastic, b.bonds());
  a.sparse(b.released_energy, b.n);
  a.sparse(b.plastic_work, b.n);
  a(b.s0);
  BondTiles& t = b.tiles;
  a.expect(t.built, "bond tiles' presence");
  if (t.built) {
    a.expect(t.entry.size(), "bond tile count");
    std::vector<uint8_t> mask(t.entry.size()), flags(t.entry.size());
    for (size_t e = 0; e < t.entry.size(); ++e) {
      mask[e] = t.entry[e].mask;
      flags[e] = t.entry[e].flags;
    }
    a(mask, flags);
    for (size_t e = 0; a.reading() && e < t.entry.size(); ++e) {
      t.entry[e].mask = mask[e];
      t.entry[e].flags = flags[e];
    }
    a.sparse(t.plastic, kTile * t.entry.size());
    a(t.generation, t.broken_log);
  }
}

}  // namespace

void Simulation::state(StateArchive& a) {
  a.tag("simulation");
  body_state(a, sys_.body);
  a.tag("grains");
  a.expect(sys_.spheres.size(), "grain count");
  a(sys_.spheres, sys_.time, sys_.step, ts_.dt, ts_.steps);
  contact_.state(a);
  if (!sys_.spheres.empty()) sphere_contact_.state(a);
  a.tag("books");
  a.sparse(max_contact_force_, sys_.body.n);
  a(sponge_factor_, sponge_dt_, absorbed_energy_, external_work_);
  a(indenter_force_, indenter_energy_, indenter_power_, indenter_near_, indenter_near_center_, indenter_drift_,
    indenter_scans_);
  a(broken_total_, bonds_exist_, step_peaks_);  // (not phases_: timings are of this process)
}

}  // namespace pdlee
