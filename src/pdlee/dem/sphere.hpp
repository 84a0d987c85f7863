#pragma once
// Rigid DEM spheres (Eq. 8-9): integrated by Simulation::step, in contact through SpherePdContact.

#include <vector>

#include "pdlee/core/vec3.hpp"

namespace pdlee {

struct Sphere {
  double radius = 0, mass = 0, inertia = 0;
  Vec3 x, v, omega, force, torque;
};

}  // namespace pdlee
