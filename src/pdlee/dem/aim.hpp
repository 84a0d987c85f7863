#pragma once
// Aiming a DEM sphere at a point of the target's surface (section 5.4): the PD particles' envelope
// (spheres of radius dx/2 on the lattice) lies up to dx/2 below or above the analytic surface the
// aim point is on, which at oblique incidence shifts the first touch along the surface by
// depth / tan(angle). The line of flight is therefore moved, sideways only, until the first touch
// with the particles lies where the aim point is (up to the envelope's depth there).
#include <cstdint>
#include <optional>

#include "pdlee/core/vec3.hpp"
#include "pdlee/pd/body.hpp"

namespace pdlee {

struct Touch {
  double t = 0;      // distance along the line to the centre at first touch
  uint32_t particle = 0;  // one of the particles touched first
  Vec3 centre, point;  // centre of the sphere, and the contact point (the mean over the particles touched at once)
};

// First touch of a sphere of radius rs moving from c0 along the unit vector d with the particles
// of b (contact radius dx/2 each), at their current positions; nullopt if it misses them all.
std::optional<Touch> first_touch(const PdBody& b, Vec3 c0, Vec3 d, double rs);

struct AimResult {
  Vec3 centre_at_touch, contact_point;
  double miss = 0;  // |contact point - aim point|
};

// Line through the sphere centre (direction d) whose first touch is nearest the aim point p on the
// surface of outward normal n; nullopt if no line near p touches the body.
std::optional<AimResult> aim_at(const PdBody& b, Vec3 p, Vec3 n, Vec3 d, double rs);

}  // namespace pdlee
