#pragma once
// Contact of rigid DEM spheres with the PD particles, with each other and with walls (Eq. 10-14,
// reading (A) of method.md: every PD particle is a contact sphere of its lattice diameter; the pair
// force acts on the PD particle as its body force (Eq. 13) and exactly the opposite force and its
// moment act on the sphere (Eq. 14 read as Newton's third law)).
//
// Candidates: per sphere, the PD particles within R_s + r_p + skin, found on a cell list of the
// current positions and kept in particle order (so sums do not depend on how they were found). The
// lists are rebuilt only when a sphere's displacement plus the largest PD displacement since the
// last build exceeds half the skin: then no particle outside a list can touch its sphere.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "pdlee/dem/contact_law.hpp"
#include "pdlee/dem/sphere.hpp"
#include "pdlee/pd/body.hpp"

namespace pdlee {

// Per sphere, after each force call: what it touches and how hard.
struct SphereContactState {
  int pd_contacts = 0;      // PD particles touching it
  int other_contacts = 0;   // spheres and walls touching it
  double max_overlap = 0;   // deepest pair overlap (m)
  Vec3 pd_force;            // total force of the PD particles on it (N)
  double target_power = 0;  // rate of work of its contact forces on the PD particles (W)
  Vec3 normal_force;        // sum of its contacts' normal forces F_n n, n from it to what it touches (N)
};

class SpherePdContact {
 public:
  SpherePdContact() = default;
  SpherePdContact(const Scenario& sc, const PdBody& b, const std::vector<int>& sphere_material);
  // Adds the pair forces to b.f and to the spheres' force and torque (which the caller zeroes).
  // pd_moved: a bound on how far any PD particle moved since the previous call (negative: unknown).
  void compute(PdBody& b, std::vector<Sphere>& spheres, double dt, double pd_moved = -1);

  [[nodiscard]] double elastic_energy() const { return stored_; }
  [[nodiscard]] size_t active() const { return history_.size(); }
  // Energy lost in damping, friction and rolling resistance so far: minus the work of all pair
  // forces and torques on the relative motion, minus the elastic energy still stored.
  [[nodiscard]] double dissipated() const { return -pair_work_ - stored_; }
  [[nodiscard]] double stored() const { return stored_; }
  // Smallest surface gap between a sphere and anything it could touch (PD particles, spheres,
  // walls), a lower bound: at most skin/2 when nothing is listed. Negative while in contact.
  [[nodiscard]] double min_gap() const { return min_gap_; }
  [[nodiscard]] const std::vector<SphereContactState>& sphere_states() const { return state_; }
  // Force of the spheres on each touched PD particle at the last call (particle index, N).
  [[nodiscard]] const std::vector<std::pair<uint32_t, Vec3>>& particle_forces() const { return particle_forces_; }
  // The (sphere, particle) pairs in contact at the last call, sorted; and the same found by
  // looking at every particle (for tests).
  [[nodiscard]] std::vector<std::pair<uint32_t, uint32_t>> touching_pairs() const;
  static std::vector<std::pair<uint32_t, uint32_t>> touching_pairs_brute_force(const PdBody& b,
                                                                               const std::vector<Sphere>& spheres);
  [[nodiscard]] size_t rebuilds() const { return rebuilds_; }
  [[nodiscard]] const ContactLaw& law() const { return law_; }
  [[nodiscard]] PairProps pd_pair(const Sphere& s, int sphere_index, int pd_material, double pd_mass) const;
  // The contact histories, candidate lists and energy books, for checkpoints.
  void state(class StateArchive& a);

 private:
  using History = std::unordered_map<uint64_t, Vec3>;  // tangential springs, one per contact
  // What one contact gives its bodies before the 1/N_k scaling: the pair force, the torques on a and b.
  struct PairOutcome {
    PairForce pf;
    Vec3 ta, tb;
  };
  bool needs_rebuild(const PdBody& b, const std::vector<Sphere>& spheres, double pd_moved);
  void build_lists(const PdBody& b, const std::vector<Sphere>& spheres);
  template <class Law>
  void compute_with(const Law& law, PdBody& b, std::vector<Sphere>& spheres, double dt);
  template <class Law, class Other>
  PairOutcome pair(const Law& law, const Sphere& a, const Other& b, const PairProps& pp, double delta, Vec3 n,
                   uint64_t key, double dt, History& next, bool undamped_normal = false) const;
  template <class Other>
  Vec3 apply(Sphere& a, const Other& b, const PairOutcome& o, double w, double& power);
  struct MaterialPair {
    double Estar, Gstar;
  };
  std::vector<MaterialPair> pair_;  // material x material
  std::vector<int> sphere_material_;
  std::vector<WallSpec> walls_;
  std::vector<int> wall_material_;
  int nmat_ = 0;
  ContactLaw law_;
  double particle_radius_ = 0, skin_ = 0;
  bool pair_radius_ = true, pair_mass_ = true, per_sphere_average_ = false, grain_restitution_ = false;
  double grain_beta_ = 0;  // restitution_of: grain: the restitution damping's beta (from e)
  History history_;
  double stored_ = 0, pair_work_ = 0, pair_power_ = 0, min_gap_ = 0;
  std::vector<SphereContactState> state_;
  std::vector<std::pair<uint32_t, Vec3>> particle_forces_;
  std::vector<std::pair<uint32_t, uint32_t>> touching_;
  // a call's sphere-PD contacts before their forces (kept to reuse the storage)
  struct Touch {
    uint32_t s, i;
    double delta;
    Vec3 n;
  };
  std::vector<Touch> touches_;
  // candidate lists
  std::vector<std::vector<uint32_t>> candidates_;
  std::vector<Vec3> sphere_x_at_build_;
  std::array<std::vector<double>, 3> u_at_build_;
  double pd_drift_ = 0;  // a bound on the PD particles' largest displacement since the build
  size_t rebuilds_ = 0;
};

}  // namespace pdlee
