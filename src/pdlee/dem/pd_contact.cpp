#include "pdlee/dem/pd_contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>


namespace pdlee {

SpherePdContact::SpherePdContact(const Scenario& sc, const PdBody& b, const std::vector<int>& sphere_material)
    : sphere_material_(sphere_material), nmat_(static_cast<int>(sc.materials.size())), law_(sc.contact) {
  pair_radius_ = sc.contact.pair_radius;
  pair_mass_ = sc.contact.pair_mass;
  per_sphere_average_ = sc.contact.averaging == ContactSpec::Averaging::ParticlesPerSphere;
  particle_radius_ = 0.5 * b.spacing;  // lattice constant = PD particle diameter (section 4.2)
  skin_ = sc.contact.skin * b.spacing;
  walls_ = sc.walls;
  for (const auto& w : walls_) wall_material_.push_back(sc.material_index(w.material));
  pair_.resize(size_t(nmat_) * nmat_);
  for (int a = 0; a < nmat_; ++a)
    for (int c = 0; c < nmat_; ++c) {
      const auto &ma = sc.materials[a], &mc = sc.materials[c];
      pair_[a * nmat_ + c] = {HertzNormal::effective_modulus(ma.youngs_modulus, ma.poisson_ratio, mc.youngs_modulus, mc.poisson_ratio),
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
    const double dx = b.u[0][i] - u_at_build_[0][i], dy = b.u[1][i] - u_at_build_[1][i], dz = b.u[2][i] - u_at_build_[2][i];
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
    for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], p[d]); hi[d] = std::max(hi[d], p[d]); }
  }
  std::array<long, 3> nc{};
  for (;;) {  // a tiny sphere on a big body: widen the cells so the grid stays O(particles)
    for (int d = 0; d < 3; ++d) nc[d] = static_cast<long>(std::floor((hi[d] - lo[d]) / h)) + 1;
    if (double(nc[0]) * nc[1] * nc[2] <= 4.0 * double(b.n) + 64) break;
    h *= 1.5;
  }
  auto cell = [&](double p, int d) { return std::clamp(static_cast<long>(std::floor((p - lo[d]) / h)), 0L, nc[d] - 1); };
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

void SpherePdContact::compute(PdBody& b, std::vector<Sphere>& spheres, double dt, double pd_moved) {
  if (needs_rebuild(b, spheres, pd_moved)) build_lists(b, spheres);
  law_.visit([&](const auto& law) { compute_with(law, b, spheres, dt); });
}

template <class Law>
void SpherePdContact::compute_with(const Law& law, PdBody& b, std::vector<Sphere>& spheres, double dt) {
  std::unordered_map<uint64_t, Vec3> next;
  stored_ = 0;
  min_gap_ = 0.5 * skin_;
  state_.assign(spheres.size(), {});
  particle_forces_.clear();
  touching_.clear();
  double power = 0;  // rate of work of all pair forces and torques on the bodies they act on
  const double rp = particle_radius_;

  // Sphere-PD pairs. First every pair force, then the N_k of Eq. 10-11, then both sides get
  // the same scaled force, so action and reaction stay exact under either reading.
  struct Rec {
    uint32_t s, i;
    PairForce pf;
    Vec3 n, torque;
    double delta;
  };
  std::vector<Rec> recs;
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
      const Vec3 n = d / r;  // from the sphere to the particle
      const PairProps pp = pd_pair(sp, int(s), b.material[i], b.mass[i]);
      const Vec3 vp{b.v[0][i], b.v[1][i], b.v[2][i]};
      const Vec3 vrel = sp.v + cross(sp.omega, law.velocity_lever(sp.radius, delta) * n) - vp;  // sphere's contact point relative to the particle
      const uint64_t key = (uint64_t(s) << 40) | uint64_t(i);
      auto it = history_.find(key);
      Vec3 xi = it == history_.end() ? Vec3{} : it->second;
      Rec rec{uint32_t(s), i, law.evaluate(pp, delta, n, vrel, xi, dt), n, {}, delta};
      rec.torque = cross((sp.radius - 0.5 * delta) * n, rec.pf.ft) +
                   law.rolling_torque(pp.Rstar, rec.pf.fn, n, sp.omega, sp.inertia, dt);  // PD particles do not rotate
      next.emplace(key, xi);
      recs.push_back(rec);
    }
  }
  std::vector<int> per_sphere(spheres.size(), 0);
  std::unordered_map<uint32_t, int> per_particle;
  for (const auto& r : recs) { ++per_sphere[r.s]; ++per_particle[r.i]; }
  for (const auto& r : recs) {
    const double w = 1.0 / (per_sphere_average_ ? per_sphere[r.s] : per_particle[r.i]);
    Sphere& sp = spheres[r.s];
    const Vec3 on_sphere = w * r.pf.on1, torque = w * r.torque;
    const Vec3 vp{b.v[0][r.i], b.v[1][r.i], b.v[2][r.i]};
    power += dot(on_sphere, sp.v - vp) + dot(torque, sp.omega);
    sp.force += on_sphere;
    sp.torque += torque;
    // Eq. 13: the particle gets the pair force as its body force; Eq. 14: the sphere the opposite
    for (int a = 0; a < 3; ++a) b.f[a][r.i] -= on_sphere[a];
    stored_ += w * r.pf.stored;
    auto& st = state_[r.s];
    ++st.pd_contacts;
    st.max_overlap = std::max(st.max_overlap, r.delta);
    st.pd_force += on_sphere;
    st.target_power -= dot(on_sphere, vp);
    particle_forces_.emplace_back(r.i, -1.0 * on_sphere);
    touching_.emplace_back(r.s, r.i);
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
      const Vec3 vrel = (a.v + cross(a.omega, law.velocity_lever(a.radius, delta) * n)) -
                        (c.v + cross(c.omega, (-law.velocity_lever(c.radius, delta)) * n));  // a's contact point relative to c's
      const uint64_t key = (uint64_t(1) << 63) | (uint64_t(s) << 20) | uint64_t(t);
      auto it = history_.find(key);
      Vec3 xi = it == history_.end() ? Vec3{} : it->second;
      const PairForce pf = law.evaluate(pp, delta, n, vrel, xi, dt);
      next.emplace(key, xi);
      const double ia = a.inertia * c.inertia / (a.inertia + c.inertia);
      const Vec3 roll = law.rolling_torque(pp.Rstar, pf.fn, n, a.omega - c.omega, ia, dt);  // on a; -roll on c
      const Vec3 ta = cross((a.radius - 0.5 * delta) * n, pf.ft) + roll;
      const Vec3 tc = cross((c.radius - 0.5 * delta) * n, pf.ft) - roll;  // the same friction force, reversed, at -n
      power += dot(pf.on1, a.v - c.v) + dot(ta, a.omega) + dot(tc, c.omega);
      a.force += pf.on1;
      c.force -= pf.on1;
      a.torque += ta;
      c.torque += tc;
      stored_ += pf.stored;
      ++state_[s].other_contacts;
      ++state_[t].other_contacts;
      state_[s].max_overlap = std::max(state_[s].max_overlap, delta);
      state_[t].max_overlap = std::max(state_[t].max_overlap, delta);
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
      const Vec3 vc = a.v + cross(a.omega, law.velocity_lever(a.radius, delta) * n);
      const uint64_t key = (uint64_t(1) << 62) | (uint64_t(s) << 20) | uint64_t(w);
      auto it = history_.find(key);
      Vec3 xi = it == history_.end() ? Vec3{} : it->second;
      const PairForce pf = law.evaluate(pp, delta, n, vc, xi, dt);
      next.emplace(key, xi);
      const Vec3 ta = cross((a.radius - 0.5 * delta) * n, pf.ft) + law.rolling_torque(pp.Rstar, pf.fn, n, a.omega, a.inertia, dt);
      power += dot(pf.on1, a.v) + dot(ta, a.omega);
      a.force += pf.on1;
      a.torque += ta;
      stored_ += pf.stored;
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

std::vector<std::pair<uint32_t, uint32_t>> SpherePdContact::touching_pairs_brute_force(const PdBody& b, const std::vector<Sphere>& spheres) {
  std::vector<std::pair<uint32_t, uint32_t>> t;
  for (size_t s = 0; s < spheres.size(); ++s)
    for (size_t i = 0; i < b.n; ++i) {
      const Vec3 d = b.position(i) - spheres[s].x;
      const double r2 = dot(d, d), reach = spheres[s].radius + 0.5 * b.spacing;
      if (r2 > 0 && r2 < reach * reach) t.emplace_back(uint32_t(s), uint32_t(i));
    }
  return t;
}

}  // namespace pdlee
