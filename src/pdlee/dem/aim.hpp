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
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

// impactors[].aim at a leading-edge target without aim.point (section 5.4): speed, angle to the
// surface, the plane of impact (across the blade or along it), arc length from the apex, gap and
// launch time.
struct AimSpec {
  double speed = 0, angle = 0, offset = 0, gap = 0, launch_time = 0;
  bool across = true;
};

struct AimedStart {
  Vec3 position, velocity;  // at t = 0
  Vec3 point, normal;       // the aim point on the analytic surface and its outward normal
};

// Start of a sphere of radius rs aimed at the analytic outer surface of a leading_edge shape;
// nullopt if the aim point lies outside the section. aim_at later moves the line of flight onto
// the particles' envelope.
std::optional<AimedStart> aim_start(const ShapeSpec& leading_edge, const AimSpec& aim, double rs);

// impactors[].aim with aim.point, on any target: the aim point on the analytic surface, its outward
// normal n (unit), the direction t of the tangential velocity (unit, normal to n), speed, angle to
// the surface, gap (normal distance at t = 0) and launch time. The leading edge's aim_start is this
// with the point, normal and tangent it finds on the parabola.
struct SurfaceAim {
  Vec3 point, normal, direction;
  double speed = 0, angle = 0, gap = 0, launch_time = 0;
};
AimedStart aim_start(const SurfaceAim& aim, double rs);

// The default aim.direction on a surface of outward normal n: +x projected onto the surface, or +y
// where n is within 26 deg of the x axis (|n_x| >= 0.9), so +x on the faces normal to z and y of a
// box and +y on those normal to x.
Vec3 default_aim_direction(Vec3 n);

struct Touch {
  double t = 0;           // distance along the line to the centre at first touch
  uint32_t particle = 0;  // one of the particles touched first
  Vec3 centre, point;     // centre of the sphere, and the contact point (the mean over the particles touched at once)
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
