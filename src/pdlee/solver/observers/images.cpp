// The PNG pictures of output.images (render/render.hpp draws them): one with `at` at the first step
// that reaches that time, one with a list of times as a montage once the last is reached (each
// panel's state captured at its step), the rest at the end.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "pdlee/analysis/field_table.hpp"
#include "pdlee/render/render.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace fs = std::filesystem;

namespace pdlee {

// (found by the archive through argument-dependent lookup)
static void state(StateArchive& a, RenderRequest& r) {
  static_assert(sizeof(RenderRequest) == 416 || sizeof(void*) != 8, "a member was added to RenderRequest: add it here");
  a(r.positions, r.values, r.particle_diameter, r.view, r.section_point, r.section_normal, r.vmin, r.vmax);
  a(r.range_note, r.title, r.label, r.unit, r.note, r.categories, r.colormap, r.width, r.height, r.balls);
  a(r.empty_panel);
}

namespace {

// The picture quantity without its unit ("von Mises stress (Pa)" -> "von Mises stress").
std::string quantity_name(const std::string& label) {
  const auto p = label.rfind(" (");
  return p == std::string::npos ? label : label.substr(0, p);
}

// What one image shows of the current state.
RenderRequest make_request(const Simulation& sim, const Fields& f, const FieldSource& src, const ImageSpec& im) {
  const auto& sc = sim.scenario();
  const PdBody& b = sim.body();
  const FieldInfo& field = *find_field(im.field);  // (the loader checked the name)
  RenderRequest r;
  r.positions.resize(b.n);
  r.values.resize(b.n);
  for (size_t i = 0; i < b.n; ++i) {
    r.positions[i] = im.deformed ? b.position(i) : Vec3{b.X[0][i], b.X[1][i], b.X[2][i]};
    const double val = picture_value(field, src, i);
    // removed material (damage above the threshold) is drawn as a gap: NaN values are skipped
    r.values[i] = im.hide_removed && f.damage[i] > sc.damage_threshold ? std::numeric_limits<double>::quiet_NaN() : val;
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
        for (int d = 0; d < 3; ++d) in = in && std::abs(s.x[d] - (*im.zoom_center)[d]) < 0.5 * *im.zoom_size + s.radius;
      if (in) r.balls.push_back({s.x, s.radius, s.v});
    }
  r.view = im.view;
  r.section_point = im.section_point;
  r.section_normal = im.section_normal;
  r.colormap = colormap_from_name(im.colormap);
  r.vmin = im.min;
  r.vmax = im.max;
  if (im.min || im.max) r.range_note = im.min && im.max ? "range set by min and max" : "";
  if (field.range_max > field.range_min) {
    if (!r.vmin) r.vmin = field.range_min;
    if (!r.vmax) r.vmax = field.range_max;
    if (r.range_note.empty())
      r.range_note = fmt::format("{}'s full range{}", field.name, im.min || im.max ? " where not set" : "");
  }
  if (!field.categories.empty()) {
    r.categories = field.categories == "material" ? b.material_names : b.layer_names;
    if (r.categories.empty()) r.categories = {sc.target.material};
    if (!r.vmin) r.vmin = 0.0;
    if (!r.vmax) r.vmax = std::max(1.0, double(r.categories.size() - 1));
  } else if (field.unit != "1") {
    r.unit = std::string(field.unit);
  }
  r.width = im.width;
  r.height = im.height;
  r.label = picture_label(field);
  std::vector<std::string> notes;
  if (im.zoom_center)
    notes.push_back(fmt::format("zoom: {:.3g} mm cube at ({:.3g}, {:.3g}, {:.3g}) mm", *im.zoom_size * 1e3,
                                im.zoom_center->x * 1e3, im.zoom_center->y * 1e3, im.zoom_center->z * 1e3));
  if (im.hide_removed) notes.push_back(fmt::format("damage > {:g} removed", sc.damage_threshold));
  if (!im.deformed) notes.push_back("reference positions");
  for (const auto& n : notes) r.note += (r.note.empty() ? "" : ", ") + n;
  const std::string when = "t = " + format_time_us(sim.system().time);
  if (im.at.size() > 1) {
    r.title = when;  // the panel's; the montage's title is the image's
  } else {
    r.title = im.title.empty() ? fmt::format("{}: {}, {}", sc.name, quantity_name(r.label), when) : im.title;
  }
  return r;
}

class Images : public Observer {
 public:
  void start(Run& run) override { panels_.assign(run.sc.output.images.size(), {}); }
  void step(Run& run) override {
    if (run.last_step || run.failed || !run.opt.write_images) return;
    capture_due(run);
  }
  void finish(Run& run) override {
    if (!run.failed && run.opt.write_images) {
      capture_due(run);  // (a time equal to the end's)
      // the rest at the end: those without a time, a single time the run did not reach (drawn at
      // the end, titled with the end's time), and a montage's unreached times (empty panels)
      const auto& ims = run.sc.output.images;
      std::vector<size_t> now;
      for (size_t k = 0; k < ims.size(); ++k)
        if (ims[k].at.size() <= 1 && panels_[k].empty()) now.push_back(k);
      if (!now.empty()) capture(run, now, std::numeric_limits<double>::infinity());
      for (size_t k = 0; k < ims.size(); ++k)
        if (ims[k].at.size() > 1 && panels_[k].size() < ims[k].at.size()) {
          auto& p = panels_[k];
          RenderRequest empty = p.empty() ? RenderRequest{} : p.back();
          empty.positions.clear();
          empty.values.clear();
          empty.balls.clear();
          empty.empty_panel = true;
          for (size_t j = p.size(); j < ims[k].at.size(); ++j) {
            empty.title = fmt::format("t = {}: not reached (the run ended at {})", format_time_us(ims[k].at[j]),
                                      format_time_us(run.sim.system().time));
            p.push_back(empty);
          }
          if (!p.empty() && p.front().empty_panel) {  // no panel reached: the image's own settings
            RenderRequest q = make_request_empty(run, ims[k]);
            for (auto& e : p) {
              const std::string t = e.title;
              e = q;
              e.title = t;
            }
          }
          const auto t0 = std::chrono::steady_clock::now();
          write(run, k);
          seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
    }
    for (const auto& p : written_) run.files.push_back({"picture", p, ""});
  }
  void state(Run&, StateArchive& a) override {
    a.tag("images");
    a(panels_, written_, seconds_);
  }
  void summarize(const Run&, nlohmann::ordered_json& j) const override {
    for (const auto& p : written_) j["outputs"]["images"].push_back(fs::path(p).filename().string());
    if (!written_.empty()) j["timing"]["images_s"] = seconds_;  // capturing and drawing them (part of observers_s)
  }

 private:
  // Times asked for during the run: each captured at the first step that reaches it.
  void capture_due(Run& run) {
    const double upto = run.sim.system().time * (1 + 1e-12);
    const auto& ims = run.sc.output.images;
    std::vector<size_t> due;
    for (size_t k = 0; k < ims.size(); ++k)
      if (panels_[k].size() < ims[k].at.size() && ims[k].at[panels_[k].size()] <= upto) due.push_back(k);
    if (!due.empty()) capture(run, due, upto);
  }
  // The state of now for the images `which` (a panel each); writes those that are complete.
  void capture(Run& run, const std::vector<size_t>& which, double upto) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto& ims = run.sc.output.images;
    const bool contact = std::any_of(which.begin(), which.end(), [&](size_t k) {
      return ims[k].field == "contact_force";  // (only that field reads the summed contact force)
    });
    const FieldSource src = make_field_source(run.sim, run.sampler.fields(), contact);
    for (size_t k : which) {
      const ImageSpec& im = ims[k];
      // several times may fall in one step: a panel each, all of this state
      do panels_[k].push_back(make_request(run.sim, run.sampler.fields(), src, im));
      while (panels_[k].size() < im.at.size() && im.at[panels_[k].size()] <= upto);
      if (panels_[k].size() >= std::max<size_t>(1, im.at.size())) write(run, k);
    }
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  RenderRequest make_request_empty(Run& run, const ImageSpec& im) {
    const FieldSource src = make_field_source(run.sim, run.sampler.fields(), false);
    RenderRequest q = make_request(run.sim, run.sampler.fields(), src, im);
    q.positions.clear();
    q.values.clear();
    q.balls.clear();
    q.empty_panel = true;
    return q;
  }
  void write(Run& run, size_t k) {
    const ImageSpec& im = run.sc.output.images[k];
    run.subdir("images");
    const std::string p = run.dir + "/images/" + im.name + ".png";
    auto& panels = panels_[k];
    if (im.at.size() > 1) {
      const std::string title = im.title.empty() ? fmt::format("{}: {} at {} times", run.sc.name,
                                                               quantity_name(panels[0].label), panels.size())
                                                 : im.title;
      for (size_t j = 0; j < panels.size(); ++j)  // (a) ... like the paper's Fig. 14 a-f
        panels[j].title = fmt::format("({}) {}", char('a' + j), panels[j].title);
      render_montage(panels, title, p);
    } else {
      render_png(panels[0], p);
    }
    // drawn: keep the panel count (the schedule) and free the particles' copies
    for (auto& q : panels) {
      q.positions = {};
      q.values = {};
    }
    written_.push_back(p);
  }
  std::vector<std::vector<RenderRequest>> panels_;  // per image: the states captured so far
  std::vector<std::string> written_;
  double seconds_ = 0;
};

}  // namespace

std::unique_ptr<Observer> make_image_observer() { return std::make_unique<Images>(); }

}  // namespace pdlee
