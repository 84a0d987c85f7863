#pragma once
// Contact of rigid DEM spheres with the PD particles and with each other (Eq. 10-14, reading (A) of method.md:
// every PD particle is a contact sphere of its lattice diameter; the pair force acts on the PD
// particle as its body force (Eq. 13) and exactly the opposite force and its moment act on the
// sphere). Issue 4 work in progress: brute-force search, no averaging switch, no aiming.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "pdlee/dem/sphere.hpp"
#include "pdlee/pd/body.hpp"

namespace pdlee {

class SpherePdContact {
 public:
  SpherePdContact() = default;
  SpherePdContact(const Scenario& sc, const PdBody& b, const std::vector<int>& sphere_material);
  // Adds the pair forces to b.f and to the spheres' force and torque (which the caller zeroes).
  void compute(PdBody& b, std::vector<Sphere>& spheres, double dt);
  [[nodiscard]] double elastic_energy() const { return elastic_energy_; }  // Hertz (8/15) E* sqrt(R*) delta^(5/2)
  [[nodiscard]] size_t active() const { return history_.size(); }
  // Energy lost in damping and friction so far: minus the work of all pair forces on the relative
  // motion, minus the elastic energy (Hertz + tangential springs) still stored.
  [[nodiscard]] double dissipated() const { return -pair_work_ - elastic_energy_ - spring_energy_; }
  [[nodiscard]] double stored() const { return elastic_energy_ + spring_energy_; }

 private:
  struct MaterialPair {
    double Estar, Gstar;
  };
  std::vector<MaterialPair> pair_;  // sphere material x PD material
  std::vector<int> sphere_material_;
  std::vector<WallSpec> walls_;
  std::vector<int> wall_material_;
  int nmat_ = 0;
  double restitution_ = 1, friction_ = 0, particle_radius_ = 0;
  bool pair_radius_ = true, clip_ = false;
  std::unordered_map<uint64_t, Vec3> history_;  // tangential springs, one per (sphere, particle) contact
  double elastic_energy_ = 0, spring_energy_ = 0, pair_work_ = 0, pair_power_ = 0;
};

}  // namespace pdlee
