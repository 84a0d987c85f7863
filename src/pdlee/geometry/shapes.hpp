#pragma once
// Shapes filled with a simple cubic lattice (section 4.2: lattice constant = PD particle diameter),
// layer depth measured inward from the impact surface, and regions that select particles.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pdlee/core/vec3.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

struct LatticeFill {
  Vec3 origin;                               // centre of lattice cell (0,0,0)
  std::array<int, 3> dims{0, 0, 0};          // lattice cells of the bounding box
  std::vector<std::array<int32_t, 3>> cell;  // lattice coordinates of each particle
  std::vector<double> depth;                 // inward distance from the impact surface
  std::vector<uint8_t> surface_mask;         // unused until bonds are known
};

// Inside test and inward depth for every shape.
// tol > 0 counts points within tol of the boundary as inside (lattices with a given origin put
// points exactly on it; LAMMPS's regions include them).
bool inside_shape(const ShapeSpec& s, Vec3 p, double tol = 0.0);
inline constexpr double kBoundaryTolerance = 1e-9;  // in spacings
double surface_depth(const ShapeSpec& s, Vec3 p);
// Closest point on the leading edge's outer parabola y = h - x^2/(2R), and inward distance.
double leading_edge_depth(const ShapeSpec& s, double x, double y, double* nx = nullptr, double* ny = nullptr);

// A face of a shape's surface that a point lies on (impactors[].aim.point): its outward normal at
// the point, the point moved onto it, and its name for messages ("the face z = max.z").
struct SurfaceFace {
  std::string name;
  Vec3 normal, point;
};
// Every face of the shape whose distance from p is at most tol and whose extent holds p (within
// tol): none off the surface, one on a face, two or three on an edge or corner. Box and
// half_space_block: the six faces; sphere: its surface; cylinder: the curved surface and the two
// end discs; leading_edge: the outer parabola, the inner surface at `thickness`, the end faces
// z = 0 and z = length, the side cuts x = +-half_width and the bottom cut y = y_min.
std::vector<SurfaceFace> surface_faces_at(const ShapeSpec& s, Vec3 p, double tol);

// Axis-aligned bounding box of a shape, and the lattice that tiles it: cells of size dx centred
// in the box, a remainder below half a cell dropped (at least one cell per axis).
void shape_bounding_box(const ShapeSpec& s, Vec3& lo, Vec3& hi);
struct LatticeBox {
  Vec3 lo, hi, origin;
  std::array<double, 3> cells{1, 1, 1};  // as doubles: the caller checks the size before converting
};
LatticeBox lattice_box(const ShapeSpec& s, double dx, const std::optional<Vec3>& lattice_origin = std::nullopt);

// Fills the bounding box of the shape on the lattice. Throws InputError if nothing is inside.
LatticeFill fill_lattice(const TargetSpec& t, const SourceLocation& where);
// How many points fill_lattice would give, without storing them (the memory estimate): exact for
// up to 2e7 cells in the bounding box, else from a sample of its planes.
size_t estimate_lattice_points(const TargetSpec& t, const SourceLocation& where);

// Layer index for a depth (the innermost layer extends to the back of the body).
int layer_at_depth(const std::vector<LayerSpec>& layers, double depth);

}  // namespace pdlee
