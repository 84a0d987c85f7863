#pragma once
// Observables of each DEM impactor (Fig. 4 and section 5 of the seed paper): contact force against
// time and penetration depth, velocity and spin, peak force, contact duration, rebound and
// restitution, work done on the target. Written to impactors.csv (every step with contact) and
// to summary.json's `impactors`.
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pdlee/core/vec3.hpp"

namespace pdlee {

class Simulation;

class ImpactorLog {
 public:
  ImpactorLog(const Simulation& sim, const std::string& dir);  // dir empty: no file
  void update(const Simulation& sim);                          // after every step
  [[nodiscard]] nlohmann::ordered_json summary(const Simulation& sim) const;

  struct Track {
    Vec3 v0, w0, dir0, normal;  // initial velocity, its direction, the normal the restitution refers to
    double peak_force = 0, contact_time = 0, t_first = -1, t_last = -1;
    double max_penetration = 0, max_overlap = 0, work_on_target = 0, power = 0;
    Vec3 x_first;
    double overlap_first = 0;
    int contacts = 0;  // separate contact episodes
    bool touching = false;
    // penetration (Fig. 4): the approach along the line of flight since first contact, plus the
    // overlap at that first step
    [[nodiscard]] double penetration(Vec3 x) const { return overlap_first + dot(x - x_first, dir0); }
  };
  [[nodiscard]] const std::vector<Track>& tracks() const { return tracks_; }

 private:
  void row(const Simulation& sim, size_t k);
  std::vector<Track> tracks_;
  std::ofstream csv_;
  double next_free_row_ = 0, free_row_every_ = 0;
};

}  // namespace pdlee
