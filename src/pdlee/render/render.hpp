#pragma once
// A small particle renderer in the spirit of LAMMPS `dump image`: orthographic view, particles as
// depth-sorted discs coloured by a field, a colour bar stating its range, title and subtitle (view,
// section plane), a scale bar in mm, an axis triad, the DEM spheres with their velocity as an
// arrow; one picture or a montage of several times with one colour range (render_montage).
#include <optional>
#include <string>
#include <vector>

#include "pdlee/core/vec3.hpp"

namespace pdlee {

// viridis: perceptually uniform (the default); rainbow: the jet-like map of the paper's figures.
enum class Colormap { Viridis, Rainbow };
const std::vector<std::string>& colormap_names();      // in enum order: "viridis", "rainbow"
Colormap colormap_from_name(const std::string& name);  // throws std::invalid_argument

struct RenderRequest {
  std::vector<Vec3> positions;
  std::vector<double> values;  // NaN: not drawn (removed material, outside a zoom)
  double particle_diameter = 0;
  // iso, top, bottom, front, back, left, right; empty with a section: look along its normal
  std::string view = "iso";
  std::optional<Vec3> section_point, section_normal;  // particles with (x - point).normal > 0 are cut away
  std::optional<double> vmin, vmax;                   // colour range (default: the data's; from 0 if all >= 0)
  std::string range_note;               // why the range is what it is, under the colour bar (default: from the data)
  std::string title, label;             // label: colour-bar caption, ending with "(unit)" when unit is set
  std::string unit;                     // SI unit of the values: the colour bar picks a prefix (MPa, um) for it
  std::string note;                     // appended to the subtitle (e.g. the zoom)
  std::vector<std::string> categories;  // non-empty: values are indices 0..n-1, legend shows these names
  Colormap colormap = Colormap::Viridis;
  int width = 900, height = 700;  // the picture's; in a montage, each panel's
  // Rigid spheres (sand grains), drawn grey with an outline, in depth order with the particles; in a
  // section view only those the cut plane passes through or that lie on the kept side. A moving one
  // gets an arrow along its velocity (projected; a dot or cross when it moves along the view).
  struct Ball {
    Vec3 centre;
    double radius = 0;
    Vec3 velocity;
  };
  std::vector<Ball> balls;
  bool empty_panel = false;  // montage: a time the run did not reach (title says so; nothing drawn)
};

// Where things landed (for tests): the colour bar's box in pixels and the range it shows (SI).
struct RenderInfo {
  double bar_x0 = 0, bar_y0 = 0, bar_x1 = 0, bar_y1 = 0;
  double vmin = 0, vmax = 0;
  int width = 0, height = 0;
  int columns = 1, rows = 1;
};

// Camera direction (from the scene towards the camera) and up vector for a named view.
void view_basis(const std::string& view, Vec3& toward_camera, Vec3& up);
// Writes a PNG; throws IoError on failure.
RenderInfo render_png(const RenderRequest& r, const std::string& path);
// One PNG of panels (each r.width x r.height, titled with its own title) on a grid of
// ceil(sqrt(n)) columns, with one colour range, framing and colour bar for all, and `title` above.
// The view, section, field and colour settings are the first panel's.
RenderInfo render_montage(const std::vector<RenderRequest>& panels, const std::string& title, const std::string& path);
// The colour map at t in [0, 1] (clamped; NaN -> 0).
void colormap(Colormap m, double t, double& r, double& g, double& b);
// "4.00 us" (with the micro sign): times in titles.
std::string format_time_us(double seconds);
// "section z = 20 mm" for an axis-aligned normal, else the point and the normal.
std::string describe_section(const Vec3& point, const Vec3& normal);

}  // namespace pdlee
