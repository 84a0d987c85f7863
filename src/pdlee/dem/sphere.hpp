#pragma once
// Rigid DEM spheres (Eq. 8-9). Contact with the PD body arrives with the DEM issue; the System
// already holds them so that kernels add into shared force arrays.
#include <vector>

#include "pdlee/core/vec3.hpp"

namespace pdlee {

struct Sphere {
  double radius = 0, mass = 0, inertia = 0;
  Vec3 x, v, omega, force, torque;
};

}  // namespace pdlee
