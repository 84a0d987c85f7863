// The PNG pictures of output.images: those with `at` at the first step that reaches it, the rest at
// the end (render/render.hpp draws them).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "pdlee/analysis/field_table.hpp"
#include "pdlee/render/render.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace fs = std::filesystem;

namespace pdlee {

namespace {

// Draws the pictures whose time has come: `due(image)` says which.
template <class Due>
void write_images(const Simulation& sim, const Fields& f, const std::string& dir, std::vector<std::string>& written,
                  Due&& due) {
  const auto& sc = sim.scenario();
  const PdBody& b = sim.body();
  // (due() marks a picture drawn: it is called once per picture, below)
  const bool contact = std::any_of(sc.output.images.begin(), sc.output.images.end(),
                                   [](const ImageSpec& im) { return im.field == "contact_force"; });
  const FieldSource src = make_field_source(sim, f, contact);
  for (const auto& im : sc.output.images) {
    if (!due(im)) continue;
    const FieldInfo& field = *find_field(im.field);  // (the loader checked the name)
    RenderRequest r;
    r.positions.resize(b.n);
    r.values.resize(b.n);
    for (size_t i = 0; i < b.n; ++i) {
      r.positions[i] = im.deformed ? b.position(i) : Vec3{b.X[0][i], b.X[1][i], b.X[2][i]};
      const double val = picture_value(field, src, i);
      // removed material (damage above the threshold) is drawn as a gap: NaN values are skipped
      r.values[i] =
          im.hide_removed && f.damage[i] > sc.damage_threshold ? std::numeric_limits<double>::quiet_NaN() : val;
      if (im.zoom_center) {
        const Vec3 X{b.X[0][i], b.X[1][i], b.X[2][i]};
        for (int d = 0; d < 3; ++d)
          if (std::abs(X[d] - (*im.zoom_center)[d]) > 0.5 * *im.zoom_size)
            r.values[i] = std::numeric_limits<double>::quiet_NaN();
      }
    }
    r.particle_diameter = b.spacing;
    if (im.show_impactors)
      for (const auto& s : sim.system().spheres) {
        bool in = true;  // in a zoomed picture, only the grains inside the window
        if (im.zoom_center)
          for (int d = 0; d < 3; ++d)
            in = in && std::abs(s.x[d] - (*im.zoom_center)[d]) < 0.5 * *im.zoom_size + s.radius;
        if (in) r.balls.push_back({s.x, s.radius});
      }
    r.view = im.view;
    r.section_point = im.section_point;
    r.section_normal = im.section_normal;
    r.vmin = im.min;
    r.vmax = im.max;
    if (field.range_max > field.range_min) {
      if (!r.vmin) r.vmin = field.range_min;
      if (!r.vmax) r.vmax = field.range_max;
    }
    if (!field.categories.empty()) {
      r.categories = field.categories == "material" ? b.material_names : b.layer_names;
      if (r.categories.empty()) r.categories = {sc.target.material};
      if (!r.vmin) r.vmin = 0.0;
      if (!r.vmax) r.vmax = std::max(1.0, double(r.categories.size() - 1));
    }
    r.width = im.width;
    r.height = im.height;
    r.label = picture_label(field);
    r.title = im.title.empty() ? fmt::format("{}: {} at t = {:.4g} s", sc.name, r.label, sim.system().time) : im.title;
    const std::string p = dir + "/images/" + im.name + ".png";
    render_png(r, p);
    written.push_back(p);
  }
}

class Images : public Observer {
 public:
  void start(Run& run) override { drawn_.assign(run.sc.output.images.size(), 0); }
  void step(Run& run) override {
    if (run.last_step || run.failed) return;
    // pictures asked for at a time during the run: drawn at the first step that reaches it
    const double upto = run.sim.system().time * (1 + 1e-12);
    draw(run, [&](const ImageSpec& im) { return !drawn(run, im) && im.at && *im.at <= upto; });
  }
  void finish(Run& run) override {
    if (!run.failed) draw(run, [&](const ImageSpec& im) { return !drawn(run, im); });
    for (const auto& p : written_) run.files.push_back({"picture", p, ""});
  }
  void summarize(const Run&, nlohmann::ordered_json& j) const override {
    for (const auto& p : written_) j["outputs"]["images"].push_back(fs::path(p).filename().string());
  }

 private:
  char& drawn(const Run& run, const ImageSpec& im) { return drawn_[&im - run.sc.output.images.data()]; }
  // Draws the pictures `pending` names (images/ is made for the first).
  template <class Pending>
  void draw(Run& run, Pending&& pending) {
    const auto& ims = run.sc.output.images;
    if (!run.opt.write_images || std::none_of(ims.begin(), ims.end(), pending)) return;
    run.subdir("images");
    write_images(run.sim, run.sampler.fields(), run.dir, written_, [&](const ImageSpec& im) {
      if (!pending(im)) return false;
      drawn(run, im) = 1;
      return true;
    });
  }
  std::vector<char> drawn_;
  std::vector<std::string> written_;
};

}  // namespace

std::unique_ptr<Observer> make_image_observer() { return std::make_unique<Images>(); }

}  // namespace pdlee
