#include "pdlee/dem/pd_contact.hpp"

#include <cmath>

#include "pdlee/dem/hertz_normal.hpp"
#include "pdlee/dem/mindlin_tangential.hpp"

namespace pdlee {

SpherePdContact::SpherePdContact(const Scenario& sc, const PdBody& b, const std::vector<int>& sphere_material)
    : sphere_material_(sphere_material), nmat_(static_cast<int>(sc.materials.size())) {
  restitution_ = sc.contact.restitution;
  friction_ = sc.contact.friction;
  pair_radius_ = sc.contact.pair_radius;
  clip_ = sc.contact.clip_attraction;
  particle_radius_ = 0.5 * b.spacing;  // lattice constant = PD particle diameter (section 4.2)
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

void SpherePdContact::compute(PdBody& b, std::vector<Sphere>& spheres, double dt) {
  std::unordered_map<uint64_t, Vec3> next;
  elastic_energy_ = 0;
  spring_energy_ = 0;
  double power = 0;  // sum over pairs of (force on the first body) . (its contact point's velocity relative to the second)
  // tangential spring energy 1/2 K_t |xi|^2 of a contact
  auto spring = [](const MindlinTangential& tl, double delta, const Vec3& xi) {
    return 0.5 * 8.0 * tl.Gstar * std::sqrt(tl.Rstar * delta) * dot(xi, xi);
  };
  const double rp = particle_radius_;
  const double beta = HertzNormal::beta_of(restitution_);
  for (size_t s = 0; s < spheres.size(); ++s) {
    Sphere& sp = spheres[s];
    const double reach = sp.radius + rp;
    for (size_t i = 0; i < b.n; ++i) {  // in particle order: the sums do not depend on threads
      const Vec3 xp = b.position(i);
      const Vec3 d = xp - sp.x;
      const double r2 = dot(d, d);
      if (r2 >= reach * reach || r2 == 0) continue;
      const double r = std::sqrt(r2), delta = reach - r;
      const Vec3 n = d / r;  // from the sphere to the particle
      const auto& mp = pair_[sphere_material_[s] * nmat_ + b.material[i]];
      const double Rstar = pair_radius_ ? sp.radius * rp / (sp.radius + rp) : sp.radius;
      const double mstar = sp.mass * b.mass[i] / (sp.mass + b.mass[i]);
      const double lever = sp.radius - 0.5 * delta;
      const Vec3 vp{b.v[0][i], b.v[1][i], b.v[2][i]};
      const Vec3 vc = sp.v + cross(sp.omega, lever * n);  // the sphere's contact point
      const Vec3 vrel = vc - vp;                           // sphere relative to the particle
      const double delta_dot = dot(vrel, n);
      HertzNormal nl{mp.Estar, Rstar, mstar, beta, clip_};
      const double fn = nl.force(delta, delta_dot);
      const Vec3 slip = vrel - dot(vrel, n) * n;
      MindlinTangential tl{mp.Gstar, Rstar, mstar, beta, friction_};
      const uint64_t key = (uint64_t(s) << 40) | uint64_t(i);
      auto it = history_.find(key);
      Vec3 xi = it == history_.end() ? Vec3{} : it->second;
      const Vec3 ft = tl.force(xi, n, slip, delta, std::max(fn, 0.0), dt);  // on the sphere
      next.emplace(key, xi);
      spring_energy_ += spring(tl, delta, xi);
      // Eq. 13/14: the particle gets the pair force, the sphere exactly the opposite and its moment
      const Vec3 on_sphere = ft + (-fn) * n;
      power += dot(on_sphere, vrel);
      sp.force += on_sphere;
      sp.torque += cross(lever * n, ft);
      for (int a = 0; a < 3; ++a) b.f[a][i] -= on_sphere[a];
      elastic_energy_ += 8.0 / 15.0 * mp.Estar * std::sqrt(Rstar) * std::pow(delta, 2.5);
    }
  }
  // Sphere-sphere contact (grain against grain), the same law with both radii finite.
  for (size_t s = 0; s < spheres.size(); ++s)
    for (size_t t = s + 1; t < spheres.size(); ++t) {
      Sphere &a = spheres[s], &c = spheres[t];
      const Vec3 d = c.x - a.x;
      const double r = norm(d), reach = a.radius + c.radius;
      if (r >= reach || r == 0) continue;
      const double delta = reach - r;
      const Vec3 n = d / r;  // from a to c
      const auto& mp = pair_[sphere_material_[s] * nmat_ + sphere_material_[t]];
      const double Rstar = a.radius * c.radius / reach, mstar = a.mass * c.mass / (a.mass + c.mass);
      const double la = a.radius - 0.5 * delta, lc = c.radius - 0.5 * delta;
      const Vec3 vrel = (a.v + cross(a.omega, la * n)) - (c.v + cross(c.omega, (-lc) * n));  // a's contact point relative to c's
      HertzNormal nl{mp.Estar, Rstar, mstar, beta, clip_};
      const double fn = nl.force(delta, dot(vrel, n));
      MindlinTangential tl{mp.Gstar, Rstar, mstar, beta, friction_};
      const uint64_t key = (uint64_t(1) << 63) | (uint64_t(s) << 20) | uint64_t(t);
      auto it = history_.find(key);
      Vec3 xi = it == history_.end() ? Vec3{} : it->second;
      const Vec3 ft = tl.force(xi, n, vrel - dot(vrel, n) * n, delta, std::max(fn, 0.0), dt);  // on a
      next.emplace(key, xi);
      spring_energy_ += spring(tl, delta, xi);
      const Vec3 on_a = ft + (-fn) * n;
      power += dot(on_a, vrel);
      a.force += on_a;
      c.force -= on_a;
      a.torque += cross(la * n, ft);
      c.torque += cross((-lc) * n, -1.0 * ft);
      elastic_energy_ += 8.0 / 15.0 * mp.Estar * std::sqrt(Rstar) * std::pow(delta, 2.5);
    }
  // Sphere-wall contact: R* = R_s, m* = m_s, the wall does not move.
  for (size_t s = 0; s < spheres.size(); ++s)
    for (size_t w = 0; w < walls_.size(); ++w) {
      Sphere& a = spheres[s];
      const double h = dot(a.x - walls_[w].point, walls_[w].normal), delta = a.radius - h;
      if (delta <= 0) continue;
      const Vec3 n = -1.0 * walls_[w].normal;  // from the sphere to the wall
      const auto& mp = pair_[sphere_material_[s] * nmat_ + wall_material_[w]];
      const double lever = a.radius - 0.5 * delta;
      const Vec3 vc = a.v + cross(a.omega, lever * n);
      HertzNormal nl{mp.Estar, a.radius, a.mass, beta, clip_};
      const double fn = nl.force(delta, dot(vc, n));
      MindlinTangential tl{mp.Gstar, a.radius, a.mass, beta, friction_};
      const uint64_t key = (uint64_t(1) << 62) | (uint64_t(s) << 20) | uint64_t(w);
      auto it = history_.find(key);
      Vec3 xi = it == history_.end() ? Vec3{} : it->second;
      const Vec3 ft = tl.force(xi, n, vc - dot(vc, n) * n, delta, std::max(fn, 0.0), dt);
      next.emplace(key, xi);
      spring_energy_ += spring(tl, delta, xi);
      power += dot(ft + (-fn) * n, vc);
      a.force += ft + (-fn) * n;
      a.torque += cross(lever * n, ft);
      elastic_energy_ += 8.0 / 15.0 * mp.Estar * std::sqrt(a.radius) * std::pow(delta, 2.5);
    }
  history_ = std::move(next);
  // trapezoid in time, like the boundary work: the forces of this call act until the next one
  pair_work_ += 0.5 * dt * (pair_power_ + power);
  pair_power_ = power;
}

}  // namespace pdlee
