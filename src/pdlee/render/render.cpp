#include "pdlee/render/render.hpp"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "pdlee/core/error.hpp"
#include "pdlee/render/viridis_table.hpp"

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

const std::vector<std::string>& colormap_names() {
  static const std::vector<std::string> names = {"viridis", "rainbow"};
  return names;
}

Colormap colormap_from_name(const std::string& name) {
  if (name == "viridis") return Colormap::Viridis;
  if (name == "rainbow") return Colormap::Rainbow;
  throw std::invalid_argument("unknown colour map " + name);
}

void colormap(Colormap m, double t, double& r, double& g, double& b) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  if (m == Colormap::Viridis) {  // linear between the table's 256 entries
    const double s = t * 255.0;
    const int k = std::min(254, static_cast<int>(s));
    const double w = s - k;
    r = kViridis[k][0] * (1 - w) + kViridis[k + 1][0] * w;
    g = kViridis[k][1] * (1 - w) + kViridis[k + 1][1] * w;
    b = kViridis[k][2] * (1 - w) + kViridis[k + 1][2] * w;
    return;
  }
  // Jet-like anchors (dark blue to dark red), as in the paper's contour figures.
  static const double c[9][3] = {{0.00, 0.00, 0.55}, {0.00, 0.10, 1.00}, {0.00, 0.55, 1.00},
                                 {0.05, 0.95, 0.95}, {0.50, 1.00, 0.50}, {0.95, 0.95, 0.05},
                                 {1.00, 0.55, 0.00}, {1.00, 0.10, 0.00}, {0.55, 0.00, 0.00}};
  t *= 8.0;
  const int k = std::min(7, static_cast<int>(t));
  const double w = t - k;
  r = c[k][0] * (1 - w) + c[k + 1][0] * w;
  g = c[k][1] * (1 - w) + c[k + 1][1] * w;
  b = c[k][2] * (1 - w) + c[k + 1][2] * w;
}

std::string format_time_us(double t) {
  const double us = t * 1e6;
  return std::abs(us) < 100 ? fmt::format("{:.2f} \u00b5s", us) : fmt::format("{:.0f} \u00b5s", us);
}

std::string describe_section(const Vec3& p, const Vec3& n) {
  const Vec3 u = normalized(n);
  for (int d = 0; d < 3; ++d)
    if (std::abs(u[d]) > 0.9999) return fmt::format("section {} = {:.4g} mm", "xyz"[d], p[d] * 1e3);
  return fmt::format("section through ({:.4g}, {:.4g}, {:.4g}) mm, normal ({:.3g}, {:.3g}, {:.3g})", p.x * 1e3,
                     p.y * 1e3, p.z * 1e3, u.x, u.y, u.z);
}

namespace {

// Fixed bands around the plot: title and subtitle above, scale bar and axes below, colour bar right.
constexpr double kTop = 58, kBottom = 48, kBar = 170;
constexpr double kArrow = 52;  // pixels a velocity arrow reaches beyond its grain

struct Basis {
  Vec3 cam, right, upv;
};

Basis basis_of(const RenderRequest& q) {
  Vec3 cam, up;
  if (q.section_normal && q.view.empty()) {
    cam = normalized(*q.section_normal);                         // look at the cut face from the removed side
    up = std::abs(cam.y) > 0.9 ? Vec3{0, 0, 1} : Vec3{0, 1, 0};  // a cut normal to y: z up
  } else {
    view_basis(q.view.empty() ? "iso" : q.view, cam, up);
  }
  Basis b;
  b.cam = cam;
  b.right = normalized(cross(up, cam));
  b.upv = cross(cam, b.right);
  return b;
}

bool shown(const RenderRequest& q, size_t i) {
  if (!std::isfinite(q.values[i])) return false;
  return !(q.section_normal && dot(q.positions[i] - *q.section_point, *q.section_normal) > 0);
}

bool ball_shown(const RenderRequest& q, const RenderRequest::Ball& bl) {
  return !(q.section_normal && dot(bl.centre - *q.section_point, normalized(*q.section_normal)) > bl.radius);
}

// One scale and centre for every panel (a montage compares like with like).
struct Frame {
  double scale = 1, cu = 0, cv = 0;
};

Frame fit(const std::vector<RenderRequest>& qs, const Basis& B, double w, double h) {
  double ulo = 1e300, uhi = -1e300, vlo = 1e300, vhi = -1e300;
  auto add = [&](double u, double v, double r) {
    ulo = std::min(ulo, u - r);
    uhi = std::max(uhi, u + r);
    vlo = std::min(vlo, v - r);
    vhi = std::max(vhi, v + r);
  };
  for (const auto& q : qs) {
    for (size_t i = 0; i < q.positions.size(); ++i)
      if (shown(q, i)) add(dot(q.positions[i], B.right), dot(q.positions[i], B.upv), 0);
    for (const auto& bl : q.balls)  // grains drawn are part of the picture: keep them in the frame
      if (ball_shown(q, bl)) add(dot(bl.centre, B.right), dot(bl.centre, B.upv), bl.radius);
  }
  Frame f;
  if (!(uhi >= ulo)) return f;
  const double pad = qs[0].particle_diameter;
  auto place = [&]() {
    const double du = uhi - ulo + 2 * pad, dv = vhi - vlo + 2 * pad;
    f.scale = std::min(w / std::max(du, 1e-300), h / std::max(dv, 1e-300));
    f.cu = 0.5 * (ulo + uhi);
    f.cv = 0.5 * (vlo + vhi);
  };
  place();
  // room for the velocity arrows (a length in pixels: placed at the first scale, then refitted)
  bool arrows = false;
  for (const auto& q : qs)
    for (const auto& bl : q.balls)
      if (ball_shown(q, bl) && norm(bl.velocity) > 0) {
        const Vec3 c{dot(bl.centre, B.right), dot(bl.centre, B.upv), 0};
        const Vec3 d{dot(bl.velocity, B.right), dot(bl.velocity, B.upv), 0};
        const double reach = bl.radius + (kArrow + 12) / f.scale;
        if (norm(d) > 0.25 * norm(bl.velocity)) add(c.x + reach * d.x / norm(d), c.y + reach * d.y / norm(d), 0);
        arrows = true;
      }
  if (arrows) place();
  return f;
}

struct Range {
  double lo = 0, hi = 1, dlo = 0, dhi = 0;
  bool any = false;
  std::string note;
};

// The colour range of all panels: min/max where given, else the data's, from 0 when no value is
// negative (a magnitude's colour then reads the same in every picture that starts from 0).
Range resolve_range(const std::vector<RenderRequest>& qs) {
  Range R;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& q : qs)
    for (size_t i = 0; i < q.positions.size(); ++i)
      if (shown(q, i)) {
        lo = std::min(lo, q.values[i]);
        hi = std::max(hi, q.values[i]);
        R.any = true;
      }
  const RenderRequest& q = qs[0];
  if (R.any) {
    R.dlo = lo;
    R.dhi = hi;
  }
  R.lo = q.vmin ? *q.vmin : (R.any ? std::min(lo, 0.0) : 0.0);
  R.hi = q.vmax ? *q.vmax : (R.any ? hi : 1.0);
  if (!(R.hi > R.lo)) R.hi = R.lo + (R.lo == 0 ? 1.0 : std::abs(R.lo) * 1e-6);
  if (!q.range_note.empty())
    R.note = q.range_note;
  else if (q.vmin && q.vmax)
    R.note = "range set by min and max";
  else if (q.vmin)
    R.note = "min set; max: largest value";
  else if (q.vmax)
    R.note = R.lo == 0 ? "max set; from 0" : "max set; min: smallest value";
  else
    R.note = R.any && lo >= 0 ? "from 0 to the largest value" : "smallest to largest value";
  return R;
}

// The colour bar shows SI values with a prefix that keeps them between 1 and 1000 (152 MPa, 12 um).
struct UnitScale {
  double factor = 1;
  std::string unit;
};

UnitScale unit_scale(const std::string& unit, double lo, double hi) {
  UnitScale s{1, unit};
  const double m = std::max(std::abs(lo), std::abs(hi));
  if (unit.empty() || unit == "1" || unit == "-" || unit.rfind("kg", 0) == 0 || !(m > 0) || !std::isfinite(m)) return s;
  const int e = std::clamp(static_cast<int>(std::floor(std::log10(m) / 3.0)) * 3, -9, 9);
  static const char* prefix[] = {"n", "\u00b5", "m", "", "k", "M", "G"};
  s.factor = std::pow(10.0, -e);
  s.unit = prefix[(e + 9) / 3] + unit;
  return s;
}

std::string with_unit(const std::string& label, const std::string& unit, const std::string& shown_unit) {
  const std::string tail = "(" + unit + ")";
  if (unit.empty() || label.size() < tail.size() || label.compare(label.size() - tail.size(), tail.size(), tail) != 0)
    return label;
  return label.substr(0, label.size() - tail.size()) + "(" + shown_unit + ")";
}

double text_width(cairo_t* cr, const std::string& s) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

// Greedy word wrap to `width` pixels; the font shrinks (to 8 pt) until every line fits.
std::vector<std::string> wrap(cairo_t* cr, const std::string& s, double width, double& size) {
  for (;; size -= 1) {
    cairo_set_font_size(cr, size);
    std::vector<std::string> lines;
    std::string line, word;
    bool fits = true;
    auto flush_word = [&]() {
      if (word.empty()) return;
      const std::string cand = line.empty() ? word : line + " " + word;
      if (!line.empty() && text_width(cr, cand) > width) {
        lines.push_back(line);
        line = word;
      } else {
        line = cand;
      }
      fits = fits && text_width(cr, line) <= width;
      word.clear();
    };
    for (char c : s) {
      if (c == ' ')
        flush_word();
      else
        word += c;
    }
    flush_word();
    if (!line.empty()) lines.push_back(line);
    if (fits || size <= 8) return lines;
  }
}

void show_text(cairo_t* cr, double x, double y, const std::string& s) {
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, s.c_str());
}

// Black text with a white edge: readable on any colour of the picture.
void show_text_edged(cairo_t* cr, double x, double y, const std::string& s) {
  cairo_new_path(cr);
  cairo_move_to(cr, x, y);
  cairo_text_path(cr, s.c_str());
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_set_line_width(cr, 3);
  cairo_stroke_preserve(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_fill(cr);
}

// The grain's velocity: an arrow from its centre (white-edged, so it reads on any colour), or a dot
// (towards the viewer) or a cross (away) in a circle when it moves mostly along the line of sight.
void draw_velocity(cairo_t* cr, const Basis& B, double X, double Y, double rpx, const Vec3& v) {
  const double speed = norm(v);
  if (!(speed > 0)) return;
  const double du = dot(v, B.right) / speed, dv = -dot(v, B.upv) / speed;  // screen y runs down
  const double inplane = std::hypot(du, dv);
  const std::string label = fmt::format("{:.3g} m/s", speed);
  cairo_set_font_size(cr, 12);
  auto stroke_edged = [&](double w) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_set_line_width(cr, w + 2.5);
    cairo_stroke_preserve(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, w);
    cairo_stroke(cr);
  };
  if (inplane < 0.25) {
    const double s = 7;
    cairo_new_path(cr);
    cairo_arc(cr, X, Y, s, 0, 2 * M_PI);
    stroke_edged(1.8);
    if (dot(v, B.cam) > 0) {
      cairo_arc(cr, X, Y, 2.2, 0, 2 * M_PI);
      cairo_fill(cr);
    } else {
      cairo_move_to(cr, X - 0.7 * s, Y - 0.7 * s);
      cairo_line_to(cr, X + 0.7 * s, Y + 0.7 * s);
      cairo_move_to(cr, X + 0.7 * s, Y - 0.7 * s);
      cairo_line_to(cr, X - 0.7 * s, Y + 0.7 * s);
      stroke_edged(1.8);
    }
    show_text_edged(cr, X + s + 4, Y - s, label);
    return;
  }
  const double ux = du / inplane, uy = dv / inplane;
  const double len = rpx + kArrow * (0.25 + 0.75 * inplane);  // shorter when the motion is foreshortened
  const double tx = X + ux * len, ty = Y + uy * len, head = 9;
  cairo_new_path(cr);
  cairo_move_to(cr, X, Y);
  cairo_line_to(cr, tx - ux * head * 0.8, ty - uy * head * 0.8);
  stroke_edged(2.2);
  cairo_move_to(cr, tx, ty);
  cairo_line_to(cr, tx - ux * head - uy * head * 0.45, ty - uy * head + ux * head * 0.45);
  cairo_line_to(cr, tx - ux * head + uy * head * 0.45, ty - uy * head - ux * head * 0.45);
  cairo_close_path(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_fill(cr);
  // label beside the arrow's middle, on the side away from the head's direction of travel
  const double mx = X + ux * (0.5 * len + rpx * 0.5), my = Y + uy * (0.5 * len + rpx * 0.5);
  const double w = text_width(cr, label);
  double lx = mx + (-uy) * 14, ly = my + ux * 14 + 4;
  if (-uy < 0) lx -= w;
  show_text_edged(cr, lx, ly, label);
}

// Particles and grains of one panel, clipped to its plot rectangle.
void draw_scene(cairo_t* cr, const RenderRequest& q, const Basis& B, const Frame& F, double x0, double y0, double x1,
                double y1, const Range& R) {
  std::vector<size_t> idx;
  idx.reserve(q.positions.size());
  for (size_t i = 0; i < q.positions.size(); ++i)
    if (shown(q, i)) idx.push_back(i);
  std::vector<size_t> balls;
  for (size_t k = 0; k < q.balls.size(); ++k)
    if (ball_shown(q, q.balls[k])) balls.push_back(k);
  if (idx.empty() && balls.empty()) return;
  cairo_save(cr);
  cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
  cairo_clip(cr);
  const double xm = 0.5 * (x0 + x1), ym = 0.5 * (y0 + y1);
  auto X = [&](const Vec3& p) { return xm + (dot(p, B.right) - F.cu) * F.scale; };
  auto Y = [&](const Vec3& p) { return ym - (dot(p, B.upv) - F.cv) * F.scale; };
  // particles 0..n-1, then the balls: one depth order for all
  std::vector<double> pd(idx.size() + balls.size());
  double dlo = 1e300, dhi = -1e300;
  for (size_t k = 0; k < idx.size(); ++k) {
    pd[k] = dot(q.positions[idx[k]], B.cam);
    dlo = std::min(dlo, pd[k]);
    dhi = std::max(dhi, pd[k]);
  }
  for (size_t k = 0; k < balls.size(); ++k) {
    const auto& bl = q.balls[balls[k]];
    pd[idx.size() + k] = dot(bl.centre, B.cam) + bl.radius;
  }
  std::vector<size_t> order(pd.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return pd[a] < pd[b]; });  // far first
  // discs of 0.72 diameters close the lattice's diagonal gaps; squares (small) of 1.2 its rows
  const double rad = std::max(0.8, 0.6 * q.particle_diameter * F.scale);
  const double disc = std::max(0.8, 0.72 * q.particle_diameter * F.scale);
  const double dr = dhi > dlo ? dhi - dlo : 1.0;
  for (size_t k : order) {
    if (k >= idx.size()) {
      const auto& bl = q.balls[balls[k - idx.size()]];
      cairo_arc(cr, X(bl.centre), Y(bl.centre), bl.radius * F.scale, 0, 2 * M_PI);
      cairo_set_source_rgb(cr, 0.62, 0.6, 0.55);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
      cairo_set_line_width(cr, 1.5);
      cairo_stroke(cr);
      continue;
    }
    const size_t i = idx[k];
    double r, g, b;
    colormap(q.colormap, (q.values[i] - R.lo) / (R.hi - R.lo), r, g, b);
    const double shade = 0.8 + 0.2 * (pd[k] - dlo) / dr;  // a depth cue: the nearest drawn at the bar's colour
    cairo_set_source_rgb(cr, r * shade, g * shade, b * shade);
    const double px = X(q.positions[i]), py = Y(q.positions[i]);
    if (rad < 2.0)
      cairo_rectangle(cr, px - rad, py - rad, 2 * rad, 2 * rad);
    else
      cairo_arc(cr, px, py, disc, 0, 2 * M_PI);
    cairo_fill(cr);
  }
  for (size_t k : balls) {  // on top of everything, so that it is never hidden
    const auto& bl = q.balls[k];
    draw_velocity(cr, B, X(bl.centre), Y(bl.centre), bl.radius * F.scale, bl.velocity);
  }
  cairo_restore(cr);
}

// A bar of a round length (1, 2 or 5 x 10^k) near a fifth of the plot width, and the x y z axes.
void draw_scale_and_axes(cairo_t* cr, const Basis& B, const Frame& F, double plot_width, double x, double y) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  // axis triad: x red, y green, z blue; an axis along the line of sight is a dot
  const double ox = x + 22, oy = y - 3, L = 13;
  const char* names[] = {"x", "y", "z"};
  const double col[3][3] = {{0.8, 0.1, 0.1}, {0.1, 0.55, 0.1}, {0.1, 0.2, 0.85}};
  cairo_set_font_size(cr, 11);
  for (int d = 0; d < 3; ++d) {
    Vec3 e;
    e[d] = 1;
    const double du = dot(e, B.right), dv = -dot(e, B.upv);
    cairo_set_source_rgb(cr, col[d][0], col[d][1], col[d][2]);
    cairo_set_line_width(cr, 2);
    if (std::hypot(du, dv) < 0.2) {
      cairo_arc(cr, ox, oy, 2.5, 0, 2 * M_PI);
      cairo_fill(cr);
      show_text(cr, ox + 4, oy + 12, std::string(names[d]) + (dot(e, B.cam) > 0 ? " (out)" : " (in)"));
      continue;
    }
    cairo_move_to(cr, ox, oy);
    cairo_line_to(cr, ox + du * L, oy + dv * L);
    cairo_stroke(cr);
    show_text(cr, ox + du * (L + 5) - 3, oy + dv * (L + 4) + 4, names[d]);
  }
  if (!(F.scale > 0) || !std::isfinite(F.scale)) return;
  const double target = 0.2 * plot_width / F.scale;  // metres
  const double p10 = std::pow(10.0, std::floor(std::log10(target)));
  double len = p10;
  for (double m : {2.0, 5.0, 10.0})
    if (m * p10 <= target) len = m * p10;
  const double px = len * F.scale, bx = x + 80, by = y + 2;
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 3);
  cairo_move_to(cr, bx, by);
  cairo_line_to(cr, bx + px, by);
  cairo_stroke(cr);
  cairo_set_line_width(cr, 1);
  for (double e : {bx, bx + px}) {
    cairo_move_to(cr, e, by - 5);
    cairo_line_to(cr, e, by + 5);
    cairo_stroke(cr);
  }
  const std::string txt =
      len >= 0.99e-4 ? fmt::format("{:g} mm", len * 1e3) : fmt::format("{:g} \u00b5m", std::round(len * 1e9) / 1e3);
  show_text(cr, bx + px + 8, by + 4, txt);
}

// The colour bar (or the legend of a categorical field) in the band x0..x1, y0..y1: caption above,
// wrapped to fit; ticks at its ends and between; under it the range with its unit and why.
void draw_colorbar(cairo_t* cr, const RenderRequest& q, const Range& R, double x0, double y0, double y1,
                   RenderInfo& info) {
  const UnitScale us = unit_scale(q.unit, R.lo, R.hi);
  const double width = kBar - 20;
  double size = 12;
  const auto lines = wrap(cr, with_unit(q.label, q.unit, us.unit), width, size);
  cairo_set_source_rgb(cr, 0, 0, 0);
  double y = y0 + size;
  for (const auto& l : lines) {
    show_text(cr, x0, y, l);
    y += size + 3;
  }
  cairo_set_font_size(cr, 12);
  const double bx = std::round(x0 + 4), bw = 22;
  if (!q.categories.empty()) {
    for (size_t c = 0; c < q.categories.size(); ++c) {
      double r, g, b;
      colormap(q.colormap, (double(c) - R.lo) / (R.hi - R.lo), r, g, b);
      const double sy = y + 4 + 26.0 * double(c);
      cairo_set_source_rgb(cr, r, g, b);
      cairo_rectangle(cr, bx, sy, bw, 18);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      show_text(cr, bx + bw + 6, sy + 14, q.categories[c]);
    }
    return;
  }
  // on whole pixels, a row each in the colour of its centre (no blending of antialiased steps)
  const double by0 = std::round(y + 4), by1 = std::round(y1 - 44);
  if (by1 - by0 < 20) return;
  for (double row = by0; row < by1; row += 1) {
    double r, g, b;
    colormap(q.colormap, (by1 - (row + 0.5)) / (by1 - by0), r, g, b);
    cairo_set_source_rgb(cr, r, g, b);
    cairo_rectangle(cr, bx, row, bw, 1);
    cairo_fill(cr);
  }
  info.bar_x0 = bx;
  info.bar_x1 = bx + bw;
  info.bar_y0 = by0;
  info.bar_y1 = by1;
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, bx - 0.5, by0 - 0.5, bw + 1, by1 - by0 + 1);  // on the pixels around the bar
  cairo_stroke(cr);
  for (int t = 0; t <= 5; ++t) {
    const double val = (R.lo + (R.hi - R.lo) * t / 5.0) * us.factor;
    const double ty = by1 - (by1 - by0) * t / 5.0;
    cairo_move_to(cr, bx + bw, ty);
    cairo_line_to(cr, bx + bw + 5, ty);
    cairo_stroke(cr);
    show_text(cr, bx + bw + 8, ty + 4, fmt::format("{:.3g}", std::abs(val) < 1e-12 ? 0.0 : val));
  }
  cairo_set_font_size(cr, 10);
  const std::string u = us.unit.empty() || us.unit == "1" ? "" : " " + us.unit;
  show_text(cr, x0, by1 + 16, fmt::format("colours: {:.3g} to {:.3g}{}", R.lo * us.factor, R.hi * us.factor, u));
  if (R.any)
    show_text(cr, x0, by1 + 28, fmt::format("data: {:.3g} to {:.3g}{}", R.dlo * us.factor, R.dhi * us.factor, u));
  double nsize = 10;
  const auto note = wrap(cr, R.note, width, nsize);
  if (!note.empty()) show_text(cr, x0, by1 + 40, note[0]);
}

std::string subtitle(const RenderRequest& q) {
  std::string s = q.section_normal && q.view.empty() ? "view along the section normal" : "view: " + q.view;
  if (q.section_normal) s += ", " + describe_section(*q.section_point, *q.section_normal);
  if (!q.note.empty()) s += ", " + q.note;
  return s;
}

// Draws `panels` on a grid (one panel without a panel title when alone) and writes the PNG.
RenderInfo render(const std::vector<RenderRequest>& panels, const std::string& title, bool montage,
                  const std::string& path) {
  const RenderRequest& q0 = panels.at(0);
  RenderInfo info;
  const int n = static_cast<int>(panels.size());
  info.columns = montage ? static_cast<int>(std::ceil(std::sqrt(double(n)) - 1e-9)) : 1;
  info.rows = (n + info.columns - 1) / info.columns;
  const double pw = montage ? q0.width : q0.width - kBar, ph = montage ? q0.height : q0.height - kTop - kBottom;
  info.width = montage ? static_cast<int>(info.columns * pw + kBar) : q0.width;
  info.height = montage ? static_cast<int>(kTop + info.rows * ph + kBottom) : q0.height;
  const double ptop = montage ? 24 : 0;  // a montage panel's title band
  const double inner_w = pw - 16, inner_h = ph - ptop - 6;

  const Basis B = basis_of(q0);
  const Frame F = fit(panels, B, inner_w, inner_h);
  const Range R = resolve_range(panels);
  info.vmin = R.lo;
  info.vmax = R.hi;

  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, info.width, info.height);
  cairo_t* cr = cairo_create(surf);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  for (int k = 0; k < n; ++k) {
    const RenderRequest& q = panels[k];
    const double px = (k % info.columns) * pw, py = kTop + (k / info.columns) * ph;
    const double x0 = px + 8, y0 = py + ptop, x1 = x0 + inner_w, y1 = y0 + inner_h;
    if (!q.empty_panel) draw_scene(cr, q, B, F, x0, y0, x1, y1, R);
    if (montage) {
      cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
      cairo_set_line_width(cr, 1);
      cairo_rectangle(cr, px + 0.5, py + 0.5, pw - 1, ph - 1);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      double size = 13;
      const auto lines = wrap(cr, q.title, pw - 16, size);
      if (!lines.empty()) show_text(cr, px + 8, py + 17, lines[0]);
    }
  }
  draw_colorbar(cr, q0, R, info.width - kBar + 12, kTop, info.height - kBottom + 30, info);
  draw_scale_and_axes(cr, B, F, inner_w, 10, info.height - kBottom + 22);
  cairo_set_source_rgb(cr, 0, 0, 0);
  double size = 17;
  const auto tl = wrap(cr, title, info.width - 30, size);
  if (!tl.empty()) show_text(cr, 14, 26, tl[0]);
  size = 12;
  const auto sl = wrap(cr, subtitle(q0), info.width - 30, size);
  if (!sl.empty()) show_text(cr, 14, 46, sl[0]);

  cairo_surface_flush(surf);
  const std::string tmp = path + ".tmp.png";
  const auto st = cairo_surface_write_to_png(surf, tmp.c_str());
  cairo_destroy(cr);
  cairo_surface_destroy(surf);
  if (st != CAIRO_STATUS_SUCCESS) throw IoError(fmt::format("cannot write {}: {}", path, cairo_status_to_string(st)));
  std::rename(tmp.c_str(), path.c_str());
  return info;
}

}  // namespace

RenderInfo render_png(const RenderRequest& q, const std::string& path) { return render({q}, q.title, false, path); }

RenderInfo render_montage(const std::vector<RenderRequest>& panels, const std::string& title, const std::string& path) {
  if (panels.empty()) throw std::invalid_argument("render_montage: no panels");
  return render(panels, title, true, path);
}

}  // namespace pdlee
