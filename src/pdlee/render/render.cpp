#include "pdlee/render/render.hpp"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "pdlee/core/error.hpp"

namespace pdlee {

void view_basis(const std::string& view, Vec3& cam, Vec3& up) {
  // y is up (the blade's apex points to +y and grains arrive along -y); z runs along the blade.
  up = {0, 1, 0};
  if (view == "top") {
    cam = {0, 1, 0};
    up = {0, 0, -1};
  } else if (view == "bottom") {
    cam = {0, -1, 0};
    up = {0, 0, 1};
  } else if (view == "front")
    cam = {0, 0, 1};
  else if (view == "back")
    cam = {0, 0, -1};
  else if (view == "left")
    cam = {-1, 0, 0};
  else if (view == "right")
    cam = {1, 0, 0};
  else
    cam = normalized(Vec3{1, 0.8, 1.2});
}

void colormap(double t, double& r, double& g, double& b) {
  // Jet-like anchors (dark blue to dark red), as in the paper's contour figures.
  static const double c[9][3] = {{0.00, 0.00, 0.55}, {0.00, 0.10, 1.00}, {0.00, 0.55, 1.00},
                                 {0.05, 0.95, 0.95}, {0.50, 1.00, 0.50}, {0.95, 0.95, 0.05},
                                 {1.00, 0.55, 0.00}, {1.00, 0.10, 0.00}, {0.55, 0.00, 0.00}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 8.0;
  const int k = std::min(7, static_cast<int>(t));
  const double w = t - k;
  r = c[k][0] * (1 - w) + c[k + 1][0] * w;
  g = c[k][1] * (1 - w) + c[k + 1][1] * w;
  b = c[k][2] * (1 - w) + c[k + 1][2] * w;
}

void render_png(const RenderRequest& q, const std::string& path) {
  Vec3 cam, up;
  if (q.section_normal) {
    cam = normalized(*q.section_normal);                         // look at the cut face from the removed side
    up = std::abs(cam.y) > 0.9 ? Vec3{0, 0, 1} : Vec3{0, 1, 0};  // a cut normal to y: z up
  } else {
    view_basis(q.view, cam, up);
  }
  Vec3 right = normalized(cross(up, cam));
  Vec3 upv = cross(cam, right);

  std::vector<size_t> idx;
  idx.reserve(q.positions.size());
  for (size_t i = 0; i < q.positions.size(); ++i) {
    if (q.section_normal && dot(q.positions[i] - *q.section_point, *q.section_normal) > 0) continue;
    if (!std::isfinite(q.values[i])) continue;
    idx.push_back(i);
  }
  const int W = q.width, H = q.height;
  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
  cairo_t* cr = cairo_create(surf);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  double vmin = q.vmin.value_or(0), vmax = q.vmax.value_or(1);
  if (!idx.empty()) {
    if (!q.vmin) {
      vmin = q.values[idx[0]];
      for (auto i : idx) vmin = std::min(vmin, q.values[i]);
    }
    if (!q.vmax) {
      vmax = q.values[idx[0]];
      for (auto i : idx) vmax = std::max(vmax, q.values[i]);
    }
  }
  if (!(vmax > vmin)) vmax = vmin + (vmin == 0 ? 1.0 : std::abs(vmin) * 1e-6);

  // Plot area: left margin 30, right 150 for the colour bar, top 60 for the title.
  const double x0 = 30, x1 = W - 150, y0 = 60, y1 = H - 30;
  if (!idx.empty()) {
    double ulo = 1e300, uhi = -1e300, vlo = 1e300, vhi = -1e300, dlo = 1e300, dhi = -1e300;
    std::vector<double> pu(idx.size()), pv(idx.size()), pd(idx.size());
    for (size_t k = 0; k < idx.size(); ++k) {
      const Vec3& p = q.positions[idx[k]];
      pu[k] = dot(p, right);
      pv[k] = dot(p, upv);
      pd[k] = dot(p, cam);
      ulo = std::min(ulo, pu[k]);
      uhi = std::max(uhi, pu[k]);
      vlo = std::min(vlo, pv[k]);
      vhi = std::max(vhi, pv[k]);
      dlo = std::min(dlo, pd[k]);
      dhi = std::max(dhi, pd[k]);
    }
    for (const auto& bl : q.balls) {  // grains drawn are part of the picture: keep them in the frame
      if (q.section_normal && dot(bl.centre - *q.section_point, *q.section_normal) > bl.radius) continue;
      const double u = dot(bl.centre, right), v = dot(bl.centre, upv);
      ulo = std::min(ulo, u - bl.radius);
      uhi = std::max(uhi, u + bl.radius);
      vlo = std::min(vlo, v - bl.radius);
      vhi = std::max(vhi, v + bl.radius);
    }
    const double pad = q.particle_diameter;
    const double scale = std::min((x1 - x0) / (uhi - ulo + 2 * pad), (y1 - y0) / (vhi - vlo + 2 * pad));
    const double cu = 0.5 * (ulo + uhi), cv = 0.5 * (vlo + vhi);
    const double xm = 0.5 * (x0 + x1), ym = 0.5 * (y0 + y1);
    // particles 0..n-1, then the balls: one depth order for all
    std::vector<size_t> balls;
    for (size_t k = 0; k < q.balls.size(); ++k) {
      const auto& bl = q.balls[k];
      if (q.section_normal && dot(bl.centre - *q.section_point, *q.section_normal) > bl.radius) continue;
      balls.push_back(k);
      pd.push_back(dot(bl.centre, cam) + bl.radius);
    }
    std::vector<size_t> order(idx.size() + balls.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return pd[a] < pd[b]; });  // far first
    const double rad = std::max(0.8, 0.6 * q.particle_diameter * scale);
    const double dr = dhi > dlo ? dhi - dlo : 1.0;
    for (size_t k : order) {
      if (k >= idx.size()) {
        const auto& bl = q.balls[balls[k - idx.size()]];
        const double X = xm + (dot(bl.centre, right) - cu) * scale, Y = ym - (dot(bl.centre, upv) - cv) * scale;
        cairo_arc(cr, X, Y, bl.radius * scale, 0, 2 * M_PI);
        cairo_set_source_rgb(cr, 0.62, 0.6, 0.55);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
        cairo_set_line_width(cr, 1.5);
        cairo_stroke(cr);
        continue;
      }
      double r, g, b;
      colormap((q.values[idx[k]] - vmin) / (vmax - vmin), r, g, b);
      const double shade = 0.7 + 0.3 * (pd[k] - dlo) / dr;  // nearer is brighter
      cairo_set_source_rgb(cr, r * shade, g * shade, b * shade);
      const double X = xm + (pu[k] - cu) * scale, Y = ym - (pv[k] - cv) * scale;
      if (rad < 2.0)
        cairo_rectangle(cr, X - rad, Y - rad, 2 * rad, 2 * rad);
      else
        cairo_arc(cr, X, Y, rad, 0, 2 * M_PI);
      cairo_fill(cr);
    }
  }
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  const double bx = W - 120, bw = 22, by0 = y0 + 10, by1 = y1 - 10;
  if (!q.categories.empty()) {
    // Categorical legend: one swatch per name.
    for (size_t c = 0; c < q.categories.size(); ++c) {
      double r, g, b;
      colormap((double(c) - vmin) / (vmax - vmin), r, g, b);
      const double y = by0 + 26.0 * double(c);
      cairo_set_source_rgb(cr, r, g, b);
      cairo_rectangle(cr, bx, y, bw, 18);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_move_to(cr, bx + bw + 6, y + 14);
      cairo_show_text(cr, q.categories[c].c_str());
    }
  } else {
    // Colour bar with ticks.
    for (int st = 0; st < 256; ++st) {
      double r, g, b;
      colormap(st / 255.0, r, g, b);
      cairo_set_source_rgb(cr, r, g, b);
      const double ya = by1 - (by1 - by0) * (st + 1) / 256.0, yb = by1 - (by1 - by0) * st / 256.0;
      cairo_rectangle(cr, bx, ya, bw, yb - ya + 0.5);
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, bx, by0, bw, by1 - by0);
    cairo_stroke(cr);
    for (int t = 0; t <= 5; ++t) {
      const double val = vmin + (vmax - vmin) * t / 5.0;
      const double y = by1 - (by1 - by0) * t / 5.0;
      cairo_move_to(cr, bx + bw, y);
      cairo_line_to(cr, bx + bw + 5, y);
      cairo_stroke(cr);
      cairo_move_to(cr, bx + bw + 8, y + 4);
      cairo_show_text(cr, fmt::format("{:.3g}", val).c_str());
    }
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, bx - 10, by0 - 12);
  cairo_show_text(cr, q.label.c_str());
  cairo_set_font_size(cr, 17);
  cairo_move_to(cr, 20, 32);
  cairo_show_text(cr, q.title.c_str());
  cairo_set_font_size(cr, 11);
  cairo_move_to(cr, 20, H - 10);
  cairo_show_text(cr, (q.section_normal ? std::string("section view") : "view: " + q.view).c_str());
  cairo_surface_flush(surf);
  const std::string tmp = path + ".tmp.png";
  const auto st = cairo_surface_write_to_png(surf, tmp.c_str());
  cairo_destroy(cr);
  cairo_surface_destroy(surf);
  if (st != CAIRO_STATUS_SUCCESS) throw IoError(fmt::format("cannot write {}: {}", path, cairo_status_to_string(st)));
  std::rename(tmp.c_str(), path.c_str());
}

}  // namespace pdlee
