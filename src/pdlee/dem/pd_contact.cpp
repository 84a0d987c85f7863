#include "pdlee/dem/pd_contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pdlee/core/archive.hpp"

namespace pdlee {

SpherePdContact::SpherePdContact(const Scenario& sc, const PdBody& b, const std::vector<int>& sphere_material)
    : sphere_material_(sphere_material), nmat_(static_cast<int>(sc.materials.size())), law_(sc.contact) {
  pair_radius_ = sc.contact.pair_radius;
  pair_mass_ = sc.contact.pair_mass;
  grain_restitution_ = sc.contact.grain_restitution;
  grain_beta_ = RestitutionDamping::from(sc.contact).beta;
  per_sphere_average_ = sc.contact.averaging == ContactSpec::Averaging::ParticlesPerSphere;
  particle_radius_ = 0.5 * b.spacing;  // lattice constant = PD particle diameter (section 4.2)
  skin_ = sc.contact.skin * b.spacing;
  walls_ = sc.walls;
  for (const auto& w : walls_) wall_material_.push_back(sc.material_index(w.material));
  pair_.resize(size_t(nmat_) * nmat_);
  for (int a = 0; a < nmat_; ++a)
    for (int c = 0; c < nmat_; ++c) {
      const auto &ma = sc.materials[a], &mc = sc.materials[c];
      pair_[a * nmat_ + c] = {
          HertzNormal::effective_modulus(ma.youngs_modulus, ma.poisson_ratio, mc.youngs_modulus, mc.poisson_ratio),
          MindlinTangential::effective_shear_modulus(ma.youngs_modulus, ma.poisson_ratio, mc.youngs_modulus,
                                                     mc.poisson_ratio)};
    }
}

PairProps SpherePdContact::pd_pair(const Sphere& s, int k, int pd_material, double pd_mass) const {
  const auto& mp = pair_[sphere_material_[k] * nmat_ + pd_material];
  const double Rstar = pair_radius_ ? s.radius * particle_radius_ / (s.radius + particle_radius_) : s.radius;
  return {mp.Estar, mp.Gstar, Rstar, pair_mass_ ? s.mass * pd_mass / (s.mass + pd_mass) : s.mass};
}

bool SpherePdContact::needs_rebuild(const PdBody& b, const std::vector<Sphere>& spheres, double pd_moved) {
  if (candidates_.size() != spheres.size() || u_at_build_[0].size() != b.n) return true;
  double moved = 0;
  for (size_t s = 0; s < spheres.size(); ++s) moved = std::max(moved, norm(spheres[s].x - sphere_x_at_build_[s]));
  // pd_drift_ bounds the PD particles' largest displacement since the build from the integrator's
  // per-step bounds; the exact pass runs only when the bound could trigger a rebuild.
  pd_drift_ = pd_moved >= 0 ? pd_drift_ + pd_moved : std::numeric_limits<double>::infinity();
  if (moved + pd_drift_ <= 0.5 * skin_) return false;
  double pd2 = 0;
#pragma omp parallel for reduction(max : pd2)
  for (size_t i = 0; i < b.n; ++i) {
    const double dx = b.u[0][i] - u_at_build_[0][i], dy = b.u[1][i] - u_at_build_[1][i],
                 dz = b.u[2][i] - u_at_build_[2][i];
    pd2 = std::max(pd2, dx * dx + dy * dy + dz * dz);
  }
  pd_drift_ = std::sqrt(pd2);
  return moved + pd_drift_ > 0.5 * skin_;
}

void SpherePdContact::build_lists(const PdBody& b, const std::vector<Sphere>& spheres) {
  ++rebuilds_;
  pd_drift_ = 0;
  candidates_.assign(spheres.size(), {});
  sphere_x_at_build_.resize(spheres.size());
  for (size_t s = 0; s < spheres.size(); ++s) sphere_x_at_build_[s] = spheres[s].x;
  for (int d = 0; d < 3; ++d) u_at_build_[d] = b.u[d];
  if (b.n == 0 || spheres.empty()) return;
  // Cell list over the current positions, cells at least as wide as the largest list radius.
  double h = 0;
  for (const auto& sp : spheres) h = std::max(h, sp.radius + particle_radius_ + skin_);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (size_t i = 0; i < b.n; ++i) {
    const Vec3 p = b.position(i);
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  }
  std::array<long, 3> nc{};
  for (;;) {  // a tiny sphere on a big body: widen the cells so the grid stays O(particles)
    for (int d = 0; d < 3; ++d) nc[d] = static_cast<long>(std::floor((hi[d] - lo[d]) / h)) + 1;
    if (double(nc[0]) * nc[1] * nc[2] <= 4.0 * double(b.n) + 64) break;
    h *= 1.5;
  }
  auto cell = [&](double p, int d) {
    return std::clamp(static_cast<long>(std::floor((p - lo[d]) / h)), 0L, nc[d] - 1);
  };
  const size_t ncell = size_t(nc[0] * nc[1] * nc[2]);
  std::vector<uint32_t> head(ncell + 1, 0), order(b.n);
  std::vector<uint32_t> cid(b.n);
  for (size_t i = 0; i < b.n; ++i) {
    const Vec3 p = b.position(i);
    cid[i] = static_cast<uint32_t>((cell(p.z, 2) * nc[1] + cell(p.y, 1)) * nc[0] + cell(p.x, 0));
    ++head[cid[i] + 1];
  }
  for (size_t c = 0; c < ncell; ++c) head[c + 1] += head[c];
  {
    std::vector<uint32_t> fill(head.begin(), head.end() - 1);
    for (size_t i = 0; i < b.n; ++i) order[fill[cid[i]]++] = static_cast<uint32_t>(i);
  }
  for (size_t s = 0; s < spheres.size(); ++s) {
    const Sphere& sp = spheres[s];
    const double cut = sp.radius + particle_radius_ + skin_;
    std::array<long, 3> c0{}, c1{};
    bool outside = false;
    for (int d = 0; d < 3; ++d) {
      if (sp.x[d] + cut < lo[d] || sp.x[d] - cut > hi[d]) outside = true;
      c0[d] = cell(sp.x[d] - cut, d);
      c1[d] = cell(sp.x[d] + cut, d);
    }
    if (outside) continue;
    auto& list = candidates_[s];
    for (long z = c0[2]; z <= c1[2]; ++z)
      for (long y = c0[1]; y <= c1[1]; ++y)
        for (long x = c0[0]; x <= c1[0]; ++x) {
          const size_t c = size_t((z * nc[1] + y) * nc[0] + x);
          for (uint32_t p = head[c]; p < head[c + 1]; ++p) {
            const uint32_t i = order[p];
            const Vec3 d = b.position(i) - sp.x;
            if (dot(d, d) <= cut * cut) list.push_back(i);
          }
        }
    std::sort(list.begin(), list.end());  // particle order, as a search over all particles would give
  }
}

namespace {

// The body b a sphere (body a) touches, as a contact sees it: its velocity and spin, the velocity
// of its contact point, the inertia the rolling resistance may stop, and how it takes the opposite
// force (and, if it spins, its own torque).
struct ParticleSide {  // a PD particle: no spin; the opposite force is its body force (Eq. 13)
  static constexpr bool spins = false;
  PdBody& b;
  uint32_t i;
  [[nodiscard]] Vec3 v() const { return {b.v[0][i], b.v[1][i], b.v[2][i]}; }
  [[nodiscard]] Vec3 omega() const { return {}; }
  template <class Law>
  [[nodiscard]] Vec3 contact_velocity(const Law& /*law*/, double /*delta*/, Vec3 /*n*/) const {
    return v();
  }
  [[nodiscard]] double rolling_inertia(double ia) const { return ia; }
  void take(Vec3 f_on_a, Vec3 /*tb*/) const {
    for (int a = 0; a < 3; ++a) b.f[a][i] -= f_on_a[a];
  }
};

struct SphereSide {  // another sphere: the contact point lies at -n from its centre
  static constexpr bool spins = true;
  Sphere& s;
  [[nodiscard]] Vec3 v() const { return s.v; }
  [[nodiscard]] Vec3 omega() const { return s.omega; }
  template <class Law>
  [[nodiscard]] Vec3 contact_velocity(const Law& law, double delta, Vec3 n) const {
    return s.v + cross(s.omega, (-law.velocity_lever(s.radius, delta)) * n);
  }
  [[nodiscard]] double rolling_inertia(double ia) const { return ia * s.inertia / (ia + s.inertia); }
  void take(Vec3 f_on_a, Vec3 tb) const {
    s.force -= f_on_a;
    s.torque += tb;
  }
};

struct WallSide {  // an immovable plane
  static constexpr bool spins = false;
  [[nodiscard]] static Vec3 v() { return {}; }
  [[nodiscard]] static Vec3 omega() { return {}; }
  template <class Law>
  [[nodiscard]] static Vec3 contact_velocity(const Law& /*law*/, double /*delta*/, Vec3 /*n*/) {
    return {};
  }
  [[nodiscard]] static double rolling_inertia(double ia) { return ia; }
  static void take(Vec3 /*f_on_a*/, Vec3 /*tb*/) {}
};

}  // namespace

// One contact of sphere a with b at overlap delta along n (from a to b): its history spring, the
// pair law and the torques. Differences in zero vectors (a wall's velocity, a particle's spin) are
// exact: x - 0 = x.
template <class Law, class Other>
SpherePdContact::PairOutcome SpherePdContact::pair(const Law& law, const Sphere& a, const Other& b, const PairProps& pp,
                                                   double delta, Vec3 n, uint64_t key, double dt, History& next,
                                                   bool undamped_normal) const {
  // a's contact point relative to b's
  const Vec3 vrel = (a.v + cross(a.omega, law.velocity_lever(a.radius, delta) * n)) - b.contact_velocity(law, delta, n);
  const auto it = history_.find(key);
  Vec3 xi = it == history_.end() ? Vec3{} : it->second;
  PairOutcome o{undamped_normal ? law.evaluate_undamped_normal(pp, delta, n, vrel, xi, dt)
                                : law.evaluate(pp, delta, n, vrel, xi, dt),
                {},
                {}};
  next.emplace(key, xi);
  const Vec3 roll = law.rolling_torque(pp.Rstar, o.pf.fn, n, a.omega - b.omega(), b.rolling_inertia(a.inertia), dt);
  o.ta = cross((a.radius - 0.5 * delta) * n, o.pf.ft) + roll;                                // Eq. 9's torque, on a
  if constexpr (Other::spins) o.tb = cross((b.s.radius - 0.5 * delta) * n, o.pf.ft) - roll;  // reversed, at -n
  return o;
}

// Gives a and b w times a contact's force and torques (Eq. 13-14: exactly opposite forces), adds
// their power on the bodies' motion and the stored energy; returns the force on a. Always
// inlined: so the torques reach the bodies as directly as before the sub-models, and GCC
// vectorizes and fuses their arithmetic as it did then (the same bits).
template <class Other>
[[gnu::always_inline]] inline Vec3 SpherePdContact::apply(Sphere& a, const Other& b, const PairOutcome& o, double w,
                                                          double& power) {
  const Vec3 f = w * o.pf.on1, ta = w * o.ta;
  double p = dot(f, a.v - b.v()) + dot(ta, a.omega);
  Vec3 tb;
  if constexpr (Other::spins) {
    tb = w * o.tb;
    p += dot(tb, b.omega());
  }
  power += p;
  a.force += f;
  a.torque += ta;
  b.take(f, tb);
  stored_ += w * o.pf.stored;
  return f;
}

void SpherePdContact::compute(PdBody& b, std::vector<Sphere>& spheres, double dt, double pd_moved) {
  if (needs_rebuild(b, spheres, pd_moved)) build_lists(b, spheres);
  law_.visit([&](const auto& law) { compute_with(law, b, spheres, dt); });
}

template <class Law>
void SpherePdContact::compute_with(const Law& law, PdBody& b, std::vector<Sphere>& spheres, double dt) {
  History next;
  stored_ = 0;
  min_gap_ = 0.5 * skin_;
  state_.assign(spheres.size(), {});
  particle_forces_.clear();
  touching_.clear();
  double power = 0;  // rate of work of all pair forces and torques on the bodies they act on
  const double rp = particle_radius_;

  // Sphere-PD pairs. First every pair force, then the N_k of Eq. 10-11, then both sides get
  // the same scaled force, so action and reaction stay exact under either reading.
  // The geometry first (the grain reading needs each grain's contacts before any force).
  touches_.clear();
  for (size_t s = 0; s < spheres.size(); ++s) {
    const Sphere& sp = spheres[s];
    const double reach = sp.radius + rp;
    for (uint32_t i : candidates_[s]) {
      const Vec3 d = b.position(i) - sp.x;
      const double r2 = dot(d, d);
      if (r2 == 0) continue;
      const double r = std::sqrt(r2), delta = reach - r;
      min_gap_ = std::min(min_gap_, -delta);
      if (delta <= 0) continue;
      touches_.push_back({uint32_t(s), i, delta, d / r});  // n from the sphere to the particle
    }
  }
  std::vector<int> per_sphere(spheres.size(), 0);
  std::unordered_map<uint32_t, int> per_particle;
  for (const auto& t : touches_) {
    ++per_sphere[t.s];
    ++per_particle[t.i];
  }
  auto weight = [&](uint32_t s, uint32_t i) { return 1.0 / (per_sphere_average_ ? per_sphere[s] : per_particle[i]); };
  // restitution_of: grain. A dashpot between each grain and the target body as a whole, in parallel
  // with their whole contact (Eq. 10's damping with the grain's mass and the whole contact's
  // stiffness: Kuwabara-Kono on the grain), instead of each pair's damping:
  //  - it acts on the grain's approach to the body, delta_g_dot = (v_s - v_B) . n_g, v_B the body's
  //    mass-weighted mean velocity (its centre of mass), so the part of the approach the body's
  //    elastic give takes up is damped too (a pair's overlap rate misses it);
  //  - n_g = N / |N|, N = sum_k w_k S_k n_k (S_k = 2 E* a_k, w_k the 1/N_k weight);
  //  - eta = 2 sqrt(5/6) |beta| sqrt(S_g m_s), S_g = dF/d delta_g of the whole contact, for Hertz
  //    1.5 F / delta_g (F = sum_k w_k F_e,k n_k . n_g; delta_g the grain's penetration along n_g
  //    past the particles' undeformed places, moved with the body's mean displacement), at most
  //    the pairs' own sum_k w_k S_k (n_k . n_g)^2 (a target without give), which it takes while
  //    delta_g <= 0 (the surface bulging after the leaving grain);
  //  - its reaction acts on the body as a whole, on each particle in proportion to its mass: a
  //    uniform acceleration that does not deform it. Put through the touched particles instead, it
  //    loads the body's give, which stores part of the dashpot's work and gives it back to the grain
  //    (e_n 0.547 for 0.5 on the elastic block of tests/physics/test_restitution.cpp).
  // The pair forces keep their Hertz normal force and Coulomb cap on it, undamped; their tangential
  // damping has m*_k = m_s S_k / S. With clip_attraction the dashpot pulls no harder than F: the
  // total normal force stays >= 0, as one contact's. Power: F_d . (v_s - v_B) (dissipated()).
  std::vector<double> grain_stiffness;  // per grain: sum_k w_k S_k
  std::vector<Vec3> dashpot;            // per grain: the dashpot's force on it
  Vec3 v_body;
  double body_mass = 0;
  if (grain_restitution_ && !touches_.empty()) {
    const size_t ns = spheres.size();
    grain_stiffness.assign(ns, 0.0);
    dashpot.assign(ns, Vec3{});
    Vec3 mv, mu;  // the body's momentum and mass-weighted displacement; serial: the same bits always
    for (size_t i = 0; i < b.n; ++i) {
      const double m = b.mass[i];
      body_mass += m;
      mv += m * Vec3{b.v[0][i], b.v[1][i], b.v[2][i]};
      mu += m * Vec3{b.u[0][i], b.u[1][i], b.u[2][i]};
    }
    v_body = (1.0 / body_mass) * mv;
    const Vec3 u_body = (1.0 / body_mass) * mu;
    std::vector<Vec3> N(ns);
    for (const auto& t : touches_) {
      const PairProps pp = pd_pair(spheres[t.s], int(t.s), b.material[t.i], b.mass[t.i]);
      const double wS = weight(t.s, t.i) * HertzNormal{pp.Estar, pp.Rstar, 0}.tangent_stiffness(t.delta);
      grain_stiffness[t.s] += wS;
      N[t.s] += wS * t.n;
    }
    std::vector<double> F(ns, 0.0), S_rigid(ns, 0.0), depth(ns, -std::numeric_limits<double>::infinity());
    for (const auto& t : touches_) {
      const Sphere& sp = spheres[t.s];
      const PairProps pp = pd_pair(sp, int(t.s), b.material[t.i], b.mass[t.i]);
      const HertzNormal hn{pp.Estar, pp.Rstar, 0};
      const Vec3 ng = N[t.s] / norm(N[t.s]);
      const double w = weight(t.s, t.i), c = dot(t.n, ng);
      F[t.s] += w * hn.elastic(t.delta) * c;
      S_rigid[t.s] += w * hn.tangent_stiffness(t.delta) * c * c;
      // how far back along n_g the grain would move to just touch the undeformed particle:
      // |D + h n_g| = R_s + r_p, D from the grain's centre to the particle's undeformed place
      const Vec3 D = Vec3{b.X[0][t.i], b.X[1][t.i], b.X[2][t.i]} + u_body - sp.x;
      const double L = sp.radius + rp, dn = dot(D, ng), disc = dn * dn - dot(D, D) + L * L;
      if (disc >= 0) depth[t.s] = std::max(depth[t.s], std::sqrt(disc) - dn);
    }
    for (size_t s = 0; s < ns; ++s) {
      if (grain_stiffness[s] == 0) continue;
      const Vec3 ng = N[s] / norm(N[s]);
      const double S_g = depth[s] > 0 ? std::min(S_rigid[s], 1.5 * F[s] / depth[s]) : S_rigid[s];
      double fd = RestitutionDamping::coefficient(grain_beta_, S_g, spheres[s].mass) * dot(spheres[s].v - v_body, ng);
      if (law.clip_attraction) fd = std::max(fd, -F[s]);
      dashpot[s] = -fd * ng;  // fd > 0 pushes the grain back
    }
  }
  struct Rec {
    uint32_t s, i;
    PairOutcome o;
    double delta;
    Vec3 n;
  };
  std::vector<Rec> recs;
  recs.reserve(touches_.size());
  for (const auto& t : touches_) {
    const Sphere& sp = spheres[t.s];
    const uint64_t key = (uint64_t(t.s) << 40) | uint64_t(t.i);
    PairProps pp = pd_pair(sp, int(t.s), b.material[t.i], b.mass[t.i]);
    if (grain_restitution_)
      pp.mstar = sp.mass * HertzNormal{pp.Estar, pp.Rstar, 0}.tangent_stiffness(t.delta) / grain_stiffness[t.s];
    recs.push_back({t.s, t.i, pair(law, sp, ParticleSide{b, t.i}, pp, t.delta, t.n, key, dt, next, grain_restitution_),
                    t.delta, t.n});
  }
  for (const auto& r : recs) {
    const double w = weight(r.s, r.i);
    const ParticleSide particle{b, r.i};
    const Vec3 on_sphere = apply(spheres[r.s], particle, r.o, w, power), vp = particle.v();
    auto& st = state_[r.s];
    ++st.pd_contacts;
    st.max_overlap = std::max(st.max_overlap, r.delta);
    st.pd_force += on_sphere;
    st.normal_force += (w * r.o.pf.fn) * r.n;
    st.target_power -= dot(on_sphere, vp);
    particle_forces_.emplace_back(r.i, -1.0 * on_sphere);
    touching_.emplace_back(r.s, r.i);
  }
  if (!dashpot.empty()) {  // the grains' dashpots, their reactions on the body as a whole
    Vec3 total;
    for (size_t s = 0; s < spheres.size(); ++s) {
      const Vec3 f = dashpot[s];
      spheres[s].force += f;
      auto& st = state_[s];
      st.pd_force += f;
      st.normal_force -= f;  // along -n_g: the normal force along n_g is -f . n_g
      st.target_power -= dot(f, v_body);
      power += dot(f, spheres[s].v - v_body);
      total += f;
    }
    const Vec3 a = (-1.0 / body_mass) * total;  // the body's acceleration from the reactions
#pragma omp parallel for
    for (size_t i = 0; i < b.n; ++i) {
      b.f[0][i] += b.mass[i] * a.x;
      b.f[1][i] += b.mass[i] * a.y;
      b.f[2][i] += b.mass[i] * a.z;
    }
  }

  // Sphere-sphere contact (grain against grain), the same law with both radii finite.
  for (size_t s = 0; s < spheres.size(); ++s)
    for (size_t t = s + 1; t < spheres.size(); ++t) {
      Sphere &a = spheres[s], &c = spheres[t];
      const Vec3 d = c.x - a.x;
      const double r = norm(d), reach = a.radius + c.radius, delta = reach - r;
      min_gap_ = std::min(min_gap_, -delta);
      if (delta <= 0 || r == 0) continue;
      const Vec3 n = d / r;  // from a to c
      const auto& mp = pair_[sphere_material_[s] * nmat_ + sphere_material_[t]];
      const PairProps pp{mp.Estar, mp.Gstar, a.radius * c.radius / reach, a.mass * c.mass / (a.mass + c.mass)};
      const uint64_t key = (uint64_t(1) << 63) | (uint64_t(s) << 20) | uint64_t(t);
      const SphereSide other{c};
      const PairOutcome o = pair(law, a, other, pp, delta, n, key, dt, next);
      apply(a, other, o, 1.0, power);
      state_[s].normal_force += o.pf.fn * n;
      state_[t].normal_force -= o.pf.fn * n;
      for (size_t k : {s, t}) {
        ++state_[k].other_contacts;
        state_[k].max_overlap = std::max(state_[k].max_overlap, delta);
      }
    }
  // Sphere-wall contact: R* = R_s, m* = m_s, the wall does not move.
  for (size_t s = 0; s < spheres.size(); ++s)
    for (size_t w = 0; w < walls_.size(); ++w) {
      Sphere& a = spheres[s];
      const double hgt = dot(a.x - walls_[w].point, walls_[w].normal), delta = a.radius - hgt;
      min_gap_ = std::min(min_gap_, -delta);
      if (delta <= 0) continue;
      const Vec3 n = -1.0 * walls_[w].normal;  // from the sphere to the wall
      const auto& mp = pair_[sphere_material_[s] * nmat_ + wall_material_[w]];
      const PairProps pp{mp.Estar, mp.Gstar, a.radius, a.mass};
      const uint64_t key = (uint64_t(1) << 62) | (uint64_t(s) << 20) | uint64_t(w);
      const PairOutcome o = pair(law, a, WallSide{}, pp, delta, n, key, dt, next);
      apply(a, WallSide{}, o, 1.0, power);
      state_[s].normal_force += o.pf.fn * n;
      ++state_[s].other_contacts;
      state_[s].max_overlap = std::max(state_[s].max_overlap, delta);
    }
  history_ = std::move(next);
  // trapezoid in time, like the boundary work: the forces of this call act until the next one
  pair_work_ += 0.5 * dt * (pair_power_ + power);
  pair_power_ = power;
}

std::vector<std::pair<uint32_t, uint32_t>> SpherePdContact::touching_pairs() const {
  auto t = touching_;
  std::sort(t.begin(), t.end());
  return t;
}

std::vector<std::pair<uint32_t, uint32_t>> SpherePdContact::touching_pairs_brute_force(
    const PdBody& b, const std::vector<Sphere>& spheres) {
  std::vector<std::pair<uint32_t, uint32_t>> t;
  for (size_t s = 0; s < spheres.size(); ++s)
    for (size_t i = 0; i < b.n; ++i) {
      const Vec3 d = b.position(i) - spheres[s].x;
      const double r2 = dot(d, d), reach = spheres[s].radius + 0.5 * b.spacing;
      if (r2 > 0 && r2 < reach * reach) t.emplace_back(uint32_t(s), uint32_t(i));
    }
  return t;
}

void SpherePdContact::state(StateArchive& a) {
  a.tag("sphere_contact");
  a(history_, stored_, pair_work_, pair_power_, min_gap_, state_, particle_forces_, touching_);
  a(candidates_, sphere_x_at_build_, u_at_build_, pd_drift_, rebuilds_);
}

}  // namespace pdlee
