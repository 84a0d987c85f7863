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
#include "pdlee/dem/sphere.hpp"
#include "pdlee/io/checkpoint.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

class Simulation;

class ImpactorLog {
 public:
  ImpactorLog(const Simulation& sim, const std::string& dir);  // dir empty: no file
  // Its state for checkpoints; reading it continues dir/impactors.csv where the checkpoint left it.
  void state(class StateArchive& a, const std::string& dir);
  void update(const Simulation& sim);  // after every step
  [[nodiscard]] nlohmann::ordered_json summary(const Simulation& sim) const;

  struct Track {
    Vec3 v0, w0, dir0;  // initial velocity and spin, the direction of flight
    Vec3 aim_normal;    // aimed: the outward surface normal at the aim point (else zero)
    // The emergent restitution: the velocity before the first contact and after the last one, and
    // the normal impulse of the first contact episode (its direction is the mean contact normal).
    Vec3 v_free, v_in, v_out, first_normal_impulse;
    double peak_force = 0, contact_time = 0, t_first = -1, t_last = -1;
    double max_penetration = 0, max_overlap = 0, work_on_target = 0, power = 0;
    Vec3 x_first;
    double overlap_first = 0;
    int contacts = 0;  // separate contact episodes
    bool touching = false;
    // penetration (Fig. 4): the approach along the line of flight since first contact, plus the
    // overlap at that first step
    [[nodiscard]] double penetration(Vec3 x) const { return overlap_first + dot(x - x_first, dir0); }
    void state(class StateArchive& a);  // (member by member: a flag is checked, not copied)
  };
  [[nodiscard]] const std::vector<Track>& tracks() const { return tracks_; }

  // How the grain came back (after the last contact ended): e_n = -v_n,out / v_n,in along the
  // outward normal (the aim normal when aimed, else the mean contact normal of the first contact),
  // e_t = v_t,out . t / |v_t,in| along the incoming tangential direction t, and |v_out| / |v_in|.
  // Numbers only when rebounded, NaN otherwise (and e_t NaN for a shot along the normal).
  struct Rebound {
    std::string status;  // rebounded, in_contact (at the end of the run), moving_in, no_contact
    Vec3 normal;         // outward, the one e_n refers to (zero without contact)
    double e_n, e_t, speed_ratio;
  };
  [[nodiscard]] static Rebound rebound(const Track& t);

  // What one row of the impactor key table (solver/observers/columns.cpp) reads.
  struct Row {
    const Track& track;
    const Sphere& sphere;
    const ImpactorSpec& spec;
    Vec3 predicted_contact;  // aimed: the first touch on the particles' envelope
    Rebound rebound;
  };

 private:
  void row(const Simulation& sim, size_t k);
  std::vector<Track> tracks_;
  ResumableFile csv_;
  double next_free_row_ = 0, free_row_every_ = 0;
};

}  // namespace pdlee
