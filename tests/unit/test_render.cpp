// The pictures: colour bar ends in the colour map's end colours, the range from 0 for a magnitude,
// a montage's size, panels and shared range, and the grain's velocity arrow pointing its way.
#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include "pdlee/render/render.hpp"
#include "pdlee/render/viridis_table.hpp"

using namespace pdlee;

namespace {

struct Png {
  cairo_surface_t* s = nullptr;
  explicit Png(const std::string& path) : s(cairo_image_surface_create_from_png(path.c_str())) {}
  ~Png() { cairo_surface_destroy(s); }
  Png(const Png&) = delete;
  Png& operator=(const Png&) = delete;
  int width() const { return cairo_image_surface_get_width(s); }
  int height() const { return cairo_image_surface_get_height(s); }
  // 0..255 per channel
  void rgb(int x, int y, int& r, int& g, int& b) const {
    const unsigned char* d = cairo_image_surface_get_data(s);
    const uint32_t p = *reinterpret_cast<const uint32_t*>(d + y * cairo_image_surface_get_stride(s) + 4 * x);
    r = (p >> 16) & 255;
    g = (p >> 8) & 255;
    b = p & 255;
  }
};

std::string tmp_png(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("pdlee_test_render_" + name + ".png")).string();
}

// A 10 x 10 sheet of particles in the plane z = 0 with values v(i).
template <class V>
RenderRequest sheet(V&& v) {
  RenderRequest r;
  for (int i = 0; i < 100; ++i) {
    r.positions.push_back({1e-3 * (i % 10), 1e-3 * (i / 10), 0});
    r.values.push_back(v(i));
  }
  r.particle_diameter = 1e-3;
  r.view = "front";
  r.width = 600;
  r.height = 450;
  r.label = "von Mises stress (Pa)";
  r.unit = "Pa";
  return r;
}

// The bar's pixel row y shows the map at the row's centre (to 1 of 255 levels: rounding); t_end:
// the map's end (or middle) the caller means.
void expect_bar_colour(const Png& png, const RenderInfo& info, int y, Colormap m, double t_end, const char* what) {
  const double x = 0.5 * (info.bar_x0 + info.bar_x1);
  const double t = (info.bar_y1 - (y + 0.5)) / (info.bar_y1 - info.bar_y0);
  ASSERT_NEAR(t, t_end, 0.01) << what << ": the row sampled is near that end";
  double er, eg, eb;
  colormap(m, t, er, eg, eb);
  int r, g, b;
  png.rgb(static_cast<int>(x), y, r, g, b);
  EXPECT_NEAR(r, 255 * er, 1.0) << what;
  EXPECT_NEAR(g, 255 * eg, 1.0) << what;
  EXPECT_NEAR(b, 255 * eb, 1.0) << what;
}

}  // namespace

TEST(Render, ViridisIsThePublishedTable) {
  double r, g, b;
  colormap(Colormap::Viridis, 0, r, g, b);
  EXPECT_DOUBLE_EQ(r, 0.267004);
  EXPECT_DOUBLE_EQ(b, 0.329415);
  colormap(Colormap::Viridis, 1, r, g, b);
  EXPECT_DOUBLE_EQ(g, 0.906157);
  colormap(Colormap::Viridis, 128.0 / 255.0, r, g, b);  // entry 128 exactly
  EXPECT_NEAR(r, kViridis[128][0], 1e-12);
  EXPECT_NEAR(g, kViridis[128][1], 1e-12);
  // lightness rises monotonically along the map (perceptual ordering): Rec. 709 luma as a proxy
  double last = -1;
  for (int k = 0; k < 256; ++k) {
    const double y = 0.2126 * kViridis[k][0] + 0.7152 * kViridis[k][1] + 0.0722 * kViridis[k][2];
    EXPECT_GT(y, last) << "entry " << k;
    last = y;
  }
}

TEST(Render, ColourBarEndsAreTheMapsEndsAndMagnitudesStartAtZero) {
  for (Colormap m : {Colormap::Viridis, Colormap::Rainbow}) {
    RenderRequest r = sheet([](int i) { return 2e6 + 1e6 * i; });  // all positive: 2 to 101 MPa
    r.colormap = m;
    const std::string p = tmp_png(m == Colormap::Viridis ? "bar_viridis" : "bar_rainbow");
    const RenderInfo info = render_png(r, p);
    EXPECT_EQ(info.vmin, 0.0) << "a non-negative quantity's colours start at 0";
    EXPECT_EQ(info.vmax, 101e6);
    Png png(p);
    ASSERT_EQ(png.width(), 600);
    ASSERT_EQ(png.height(), 450);
    ASSERT_GT(info.bar_y1 - info.bar_y0, 100);
    expect_bar_colour(png, info, static_cast<int>(info.bar_y1) - 1, m, 0.0, "bar bottom: the map's first colour");
    expect_bar_colour(png, info, static_cast<int>(info.bar_y0), m, 1.0, "bar top: the map's last colour");
    expect_bar_colour(png, info, static_cast<int>(0.5 * (info.bar_y0 + info.bar_y1)), m, 0.5, "bar middle");
  }
  // a negative value: the range starts at the smallest; min and max given: those
  RenderRequest r = sheet([](int i) { return -5.0 + i; });
  EXPECT_EQ(render_png(r, tmp_png("bar_negative")).vmin, -5.0);
  r.vmin = -10;
  r.vmax = 10;
  const RenderInfo info = render_png(r, tmp_png("bar_set"));
  EXPECT_EQ(info.vmin, -10.0);
  EXPECT_EQ(info.vmax, 10.0);
}

TEST(Render, MontageHasAPanelPerTimeAndOneRange) {
  std::vector<RenderRequest> panels;
  for (int k = 0; k < 6; ++k) {
    RenderRequest r = sheet([k](int i) { return (k + 1) * 1e-3 * i; });  // panel k peaks at (k + 1) * 0.099
    r.width = 300;
    r.height = 200;
    r.title = "t = " + format_time_us((k + 1) * 1e-6);
    panels.push_back(r);
  }
  panels[5].empty_panel = true;  // a time the run did not reach
  panels[5].positions.clear();
  panels[5].values.clear();
  const std::string p = tmp_png("montage");
  const RenderInfo info = render_montage(panels, "six times", p);
  EXPECT_EQ(info.columns, 3);
  EXPECT_EQ(info.rows, 2);
  EXPECT_DOUBLE_EQ(info.vmax, 5 * 1e-3 * 99) << "one range: the largest of the drawn panels";
  EXPECT_EQ(info.vmin, 0.0);
  Png png(p);
  ASSERT_EQ(png.width(), 3 * 300 + 170);
  ASSERT_EQ(png.height(), 58 + 2 * 200 + 48);
  // every drawn panel has particles in its plot area; the unreached one is blank there
  for (int k = 0; k < 6; ++k) {
    const int px = (k % 3) * 300, py = 58 + (k / 3) * 200;
    int coloured = 0;
    for (int y = py + 30; y < py + 190; y += 2)
      for (int x = px + 12; x < px + 290; x += 2) {
        int r, g, b;
        png.rgb(x, y, r, g, b);
        coloured += (r < 200 || g < 200 || b < 200);
      }
    if (k < 5)
      EXPECT_GT(coloured, 500) << "panel " << k;
    else
      EXPECT_EQ(coloured, 0) << "the unreached panel";
  }
}

namespace {

// Centroid of the pixels `pick` selects.
template <class Pick>
bool centroid(const Png& png, Pick&& pick, double& cx, double& cy, int& count) {
  double sx = 0, sy = 0;
  count = 0;
  for (int y = 60; y < png.height() - 50; ++y)
    for (int x = 0; x < png.width() - 170; ++x) {
      int r, g, b;
      png.rgb(x, y, r, g, b);
      if (pick(r, g, b)) {
        sx += x;
        sy += y;
        ++count;
      }
    }
  if (count == 0) return false;
  cx = sx / count;
  cy = sy / count;
  return true;
}

}  // namespace

TEST(Render, VelocityArrowPointsTheGrainsWay) {
  // a grain alone, seen from the front (x right, y up, z towards the viewer)
  auto draw = [](Vec3 v, const std::string& name, double& bx, double& by, double& ax, double& ay, int& dark) {
    RenderRequest r;
    r.view = "front";
    r.particle_diameter = 1e-4;
    r.width = 600;
    r.height = 450;
    r.balls.push_back({{0, 0, 0}, 1e-3, v});
    const std::string p = tmp_png(name);
    render_png(r, p);
    Png png(p);
    int n;
    ASSERT_TRUE(centroid(
        png,
        [](int r_, int g, int b) {
          return std::abs(r_ - 158) <= 1 && std::abs(g - 153) <= 1 && std::abs(b - 140) <= 1;
        },
        bx, by, n))
        << "the grain's grey";
    ASSERT_TRUE(centroid(
        png, [](int r_, int g, int b) { return r_ < 20 && g < 20 && b < 20; }, ax, ay, dark))
        << "the arrow's black";
  };
  double bx, by, ax, ay;
  int dark;
  draw({70, 0, 0}, "arrow_px", bx, by, ax, ay, dark);
  EXPECT_GT(ax - bx, 30) << "+x: the arrow to the right";
  draw({-70, 0, 0}, "arrow_mx", bx, by, ax, ay, dark);
  EXPECT_LT(ax - bx, -30) << "-x: to the left";
  draw({0, -70, 0}, "arrow_my", bx, by, ax, ay, dark);
  EXPECT_GT(ay - by, 30) << "-y: downwards on the picture";
  const int arrow = dark;
  draw({0, 0, 70}, "arrow_pz", bx, by, ax, ay, dark);
  EXPECT_LT(std::hypot(ax - bx, ay - by), 20) << "along the line of sight: a mark on the grain";
  EXPECT_LT(dark, arrow) << "no long arrow";
}

TEST(Render, NamesTimesAndSections) {
  EXPECT_EQ(format_time_us(4e-6), "4.00 \u00b5s");
  EXPECT_EQ(format_time_us(400e-6), "400 \u00b5s");
  EXPECT_EQ(describe_section({0, 0, 0.02}, {0, 0, 1}), "section z = 20 mm");
  EXPECT_EQ(describe_section({0.001, 0, 0}, {-2, 0, 0}), "section x = 1 mm");
  EXPECT_EQ(colormap_from_name("rainbow"), Colormap::Rainbow);
  EXPECT_THROW(colormap_from_name("jet"), std::invalid_argument);
}

TEST(Render, LongCaptionsWrapInsideThePicture) {
  // A caption wider than the colour bar's band: wrapped (and if need be shrunk), never cut off at
  // the picture's right edge.
  RenderRequest r = sheet([](int i) { return 1.0 * i; });
  r.label = "the largest contact force any grain has exerted on this particle so far (N)";
  r.unit = "N";
  const std::string p = tmp_png("long_caption");
  const RenderInfo info = render_png(r, p);
  Png png(p);
  int inked = 0;  // dark pixels in the last 6 columns, above the bar (where the caption is)
  for (int y = 0; y < static_cast<int>(info.bar_y0) - 2; ++y)
    for (int x = png.width() - 6; x < png.width(); ++x) {
      int cr, cg, cb;
      png.rgb(x, y, cr, cg, cb);
      inked += cr < 128;
    }
  EXPECT_EQ(inked, 0) << "the caption runs to the right edge";
  EXPECT_GT(info.bar_y0, 58 + 3 * 12) << "wrapped onto several lines above the bar";
}
