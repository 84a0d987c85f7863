#pragma once
// A small particle renderer in the spirit of LAMMPS `dump image`: orthographic view, particles as
// depth-sorted discs coloured by a field, colour bar with ticks, title, optional cut plane.
#include <optional>
#include <string>
#include <vector>

#include "pdlee/core/vec3.hpp"

namespace pdlee {

struct RenderRequest {
  std::vector<Vec3> positions;
  std::vector<double> values;
  double particle_diameter = 0;
  std::string view = "iso";  // iso, top, bottom, front, back, left, right
  std::optional<Vec3> section_point, section_normal;
  std::optional<double> vmin, vmax;
  std::string title, label;             // label: colour-bar caption with unit
  std::vector<std::string> categories;  // non-empty: values are indices 0..n-1, legend shows these names
  int width = 900, height = 700;
  // Rigid spheres (sand grains), drawn grey with an outline, in depth order with the particles; in a
  // section view only those the cut plane passes through or that lie on the kept side.
  struct Ball {
    Vec3 centre;
    double radius = 0;
  };
  std::vector<Ball> balls;
};

// Camera direction (from the scene towards the camera) and up vector for a named view.
void view_basis(const std::string& view, Vec3& toward_camera, Vec3& up);
// Writes a PNG; throws IoError on failure.
void render_png(const RenderRequest& r, const std::string& path);
// Jet-like colour map, t in [0, 1].
void colormap(double t, double& r, double& g, double& b);

}  // namespace pdlee
