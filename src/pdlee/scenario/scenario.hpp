#pragma once
// The scenario as plain structs in SI units, with every default resolved.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "pdlee/analysis/field_table.hpp"
#include "pdlee/core/error.hpp"
#include "pdlee/core/vec3.hpp"

namespace pdlee {

struct MaterialSpec {
  std::string name;
  double density = 0, youngs_modulus = 0, poisson_ratio = 0;
  std::optional<double> fracture_energy, critical_stretch, micromodulus, compressive_yield_stretch;
  double alpha = 0.25;  // LAMMPS PMB: s0 = s00 - alpha * (most compressive stretch), pd.failure: lammps
  SourceLocation where;
};

struct InterfaceSpec {
  std::string a, b;
  std::optional<double> fracture_energy, critical_stretch;
  SourceLocation where;
};

struct RegionSpec {
  enum class Type { All, Box, Sphere, HalfSpace, Layer, Material, Surface } type = Type::All;
  Vec3 min, max, center, point, normal{0, 0, 1};
  double radius = 0, depth = 0;
  std::string layer, material;
  SourceLocation where;
};

struct ShapeSpec {
  enum class Type { Box, Cylinder, Sphere, HalfSpaceBlock, LeadingEdge } type = Type::Box;
  Vec3 min, max, center, normal{0, 0, 1};
  double radius = 0, height = 0;
  int axis = 2;
  // leading edge: outer surface y = apex_height - x^2 / (2 apex_radius), |x| <= half_width, y >= y_min, 0 <= z <=
  // length
  double apex_radius = 0, apex_height = 0.02, half_width = 0.02, y_min = -0.02, length = 0.04, thickness = 0;
};

struct LayerSpec {
  std::string name, material;
  double thickness = 0;
  SourceLocation where;  // its thickness's place in the input, and the key
  std::string key;
};

struct BoundarySpec {
  enum class Type { Clamped, Velocity, Absorbing } type = Type::Clamped;
  RegionSpec region;
  Vec3 velocity;
  std::array<bool, 3> components{true, true, true};  // which components are prescribed
  // absorbing: a sponge along a cut face (point, inward normal): within `thickness` of the face the
  // velocity decays at the rate c = damping * c_p / thickness * (1 - d / thickness)^2, c_p = sqrt(E / rho)
  Vec3 point, normal{0, 0, 1};
  double thickness = 0, damping = 12;  // exp(-12 / 3) = 1.8% comes back
};

struct InitialVelocitySpec {
  enum class Type { Uniform, Pulse } type = Type::Uniform;
  RegionSpec region;
  Vec3 velocity, center, direction{0, 0, 1};
  double width = 0, amplitude = 0;
};

// A planar crack present from the start: no bond is created whose reference segment crosses the
// plane x_axis = at inside the rectangle [min, max] (the other two coordinates).
struct PrecrackSpec {
  int axis = 0;
  double at = 0;
  Vec3 min, max;
};

struct TargetSpec {
  ShapeSpec shape;
  double spacing = 0;
  std::optional<Vec3> lattice_origin;  // points at origin + i dx (LAMMPS); default: cells centred in the box
  double horizon = 0;                  // absolute, resolved
  std::string material;
  std::vector<LayerSpec> layers;
  std::array<bool, 3> periodic{false, false, false};
  std::vector<BoundarySpec> boundary;
  std::vector<InitialVelocitySpec> initial_velocity;
  std::vector<RegionSpec> remove;  // particles inside these regions are not created (notches, holes)
  std::vector<PrecrackSpec> precracks;
};

enum class MicromodulusForm { Paper, Bulk };
enum class PartialVolume { None, Linear };
enum class SurfaceCorrection { None, Energy };
enum class Calibration { None, Lattice };
enum class MassMode { Cell, Sphere };
enum class Compression { Elastic, Capped, Plastic };
enum class InterfaceStiffness { Series, Arithmetic, Weaker };
enum class InterfaceStrength { FractureEnergy, Weaker };
// critical_stretch: a bond breaks when s > s_c (before it acts). lammps: LAMMPS peri/pmb's rule,
// s > min(s0_i, s0_j) of the previous step with s0_i = s00 - alpha min_j s_ij (after it acts).
enum class Failure { CriticalStretch, Lammps };
// uniform: contact distance pd.contact_distance for every pair; lammps: min(0.9 |X_i - X_j|, 1.35 dx).
enum class ContactRule { Uniform, Lammps };

// One table per option: the choice's name in the scenario and its value. The schema (choices, docs)
// and the loader both read it, so they cannot disagree; a new choice is one row here.
template <class E>
struct Choice {
  const char* name;
  E value;
};
template <class E, size_t N>
std::vector<std::string> choice_names(const Choice<E> (&choices)[N]) {
  std::vector<std::string> names;
  for (const auto& c : choices) names.emplace_back(c.name);
  return names;
}
inline constexpr Choice<MicromodulusForm> kMicromodulusChoices[] = {{"paper", MicromodulusForm::Paper},
                                                                    {"bulk", MicromodulusForm::Bulk}};
inline constexpr Choice<PartialVolume> kPartialVolumeChoices[] = {{"none", PartialVolume::None},
                                                                  {"linear", PartialVolume::Linear}};
inline constexpr Choice<SurfaceCorrection> kSurfaceCorrectionChoices[] = {{"none", SurfaceCorrection::None},
                                                                          {"energy", SurfaceCorrection::Energy}};
inline constexpr Choice<Calibration> kCalibrationChoices[] = {{"none", Calibration::None},
                                                              {"lattice", Calibration::Lattice}};
inline constexpr Choice<MassMode> kMassChoices[] = {{"cell", MassMode::Cell}, {"sphere", MassMode::Sphere}};
// the bond law below s_yc (pd/bond_law.hpp, with_bond_law maps each to its type)
inline constexpr Choice<Compression> kCompressionChoices[] = {
    {"elastic", Compression::Elastic}, {"capped", Compression::Capped}, {"plastic", Compression::Plastic}};
inline constexpr Choice<InterfaceStiffness> kInterfaceStiffnessChoices[] = {
    {"series", InterfaceStiffness::Series},
    {"arithmetic", InterfaceStiffness::Arithmetic},
    {"weaker", InterfaceStiffness::Weaker}};
inline constexpr Choice<InterfaceStrength> kInterfaceStrengthChoices[] = {
    {"fracture_energy", InterfaceStrength::FractureEnergy}, {"weaker", InterfaceStrength::Weaker}};
inline constexpr Choice<Failure> kFailureChoices[] = {{"critical_stretch", Failure::CriticalStretch},
                                                      {"lammps", Failure::Lammps}};
inline constexpr Choice<ContactRule> kContactRuleChoices[] = {{"uniform", ContactRule::Uniform},
                                                              {"lammps", ContactRule::Lammps}};

struct PdOptions {
  MicromodulusForm micromodulus = MicromodulusForm::Paper;
  PartialVolume partial_volume = PartialVolume::None;
  SurfaceCorrection surface_correction = SurfaceCorrection::None;
  Calibration calibration = Calibration::None;
  MassMode mass = MassMode::Cell;
  Compression compression = Compression::Capped;
  InterfaceStiffness interface_stiffness = InterfaceStiffness::Series;
  InterfaceStrength interface_strength = InterfaceStrength::FractureEnergy;
  Failure failure = Failure::CriticalStretch;
  ContactRule contact_rule = ContactRule::Uniform;
  double contact_distance = 0.9;    // in spacings
  double contact_stiffness = 15.0;  // k = factor * c V_i V_j / delta
};

struct TimeSpec {
  double end = 0;
  std::optional<double> max_step, step;
  double safety = 0.8;
  bool allow_unstable_step = false;
  double energy_tolerance = 0.1;  // the energy guard (solver/run.cpp): relative gain that stops the run; 0: off
  bool contact_aware = false;     // time.adaptive
  double steps_per_contact = 100;
  // time.stop_when: settled: end before `end` once the impact is over (solver/observers/settle.hpp)
  bool stop_when_settled = false;
  double settle_window = 20e-6;           // time.settle.window (s)
  double settle_break_fraction = 0.002;   // time.settle.break_fraction: breaks in the window / all broken
  double settle_kinetic_fraction = 0.01;  // time.settle.kinetic_fraction: of the attached body's peak
  double settle_clearance = 1;            // time.settle.clearance: the grains' gap to the body, in spacings
  SourceLocation step_where, safety_where;
};

struct ImageSpec {
  // view: empty with a section: look along its normal
  std::string field = "damage", view = "iso", title, name;
  std::string colormap = "viridis";  // render/render.hpp colormap_names()
  std::optional<Vec3> section_point, section_normal;
  int width = 900, height = 700;
  std::optional<double> min, max;
  bool deformed = true;
  bool hide_removed = false;
  std::optional<Vec3> zoom_center;
  std::optional<double> zoom_size;
  std::vector<double> at;  // times to draw it, increasing (empty: the end; several: one montage)
  bool show_impactors = true;
};

struct OutputSpec {
  std::vector<std::string> fields = field_names();  // analysis/field_table.hpp
  long interval = 0;
  long timeseries_interval = 0;
  bool snapshots = true;
  std::string colormap = "viridis";  // the images' default
  std::vector<ImageSpec> images;
};

// A rigid spherical indenter of LAMMPS's `fix indent` form: a particle at distance r < R from the
// centre feels the force density K (R - r)^2 outwards (force K (R - r)^2 V_i); the centre moves at
// a prescribed velocity, c(t) = center + velocity * t.
struct IndenterSpec {
  Vec3 center, velocity;
  double radius = 0, stiffness = 0;
};

// A rigid DEM sphere (sand grain, Eq. 8-9), given by position and velocity or by aim (dem/aim.cpp).
struct ImpactorSpec {
  std::string material;
  double diameter = 0;
  Vec3 position, velocity, spin;
  Vec3 aim_point, aim_normal;  // when aimed: the surface point it first touches, and the normal there
  bool aimed = false;
  SourceLocation where;  // the position's (or aim's) place in the input, and its key
  std::string key;
};

// An immovable plane with its own elastic constants (for validation): spheres on the side the
// normal points to touch it.
struct WallSpec {
  Vec3 point, normal{0, 0, 1};
  std::string material;
};

// Sphere-PD contact: Hertz normal + Mindlin tangential with damping and Coulomb friction (Eq. 10-12).
struct ContactSpec {
  enum class Averaging { SpheresPerParticle, ParticlesPerSphere };  // readings (A) and (B) of N_k (method.md)
  double restitution = 1.0, friction = 0.3, rolling_friction = 0.0;
  bool pair_radius = true;  // R* = R_s r_p / (R_s + r_p); false: R* = R_s (flat target)
  bool pair_mass = true;    // m* = m_s m_p / (m_s + m_p); false: m* = m_s (damping only)
  bool clip_attraction = true;
  // contact.restitution_of: grain: e is the grain's on the target as a whole (one dashpot per grain
  // against the body's centre of mass, SpherePdContact); false (pair): e of each sphere-particle pair
  bool grain_restitution = false;
  // The sub-models by their schema names (the registry: dem/contact_law.hpp)
  std::string damping = "restitution", tangential = "mindlin", rolling = "none";
  Averaging averaging = Averaging::SpheresPerParticle;
  double skin = 0.3;  // in spacings
};

// metrics.mass: the mass per particle in the mass metrics: the dynamics' (pd.mass), rho dx^3 or the
// paper's rho pi/6 dx^3 (Table 3).
enum class MassConvention { Particle, Cell, Sphere };

struct Scenario {
  std::string name, description, source_file;
  std::vector<MaterialSpec> materials;
  std::vector<InterfaceSpec> interfaces;
  TargetSpec target;
  std::vector<IndenterSpec> indenters;
  std::vector<ImpactorSpec> impactors;
  std::vector<WallSpec> walls;
  ContactSpec contact;
  PdOptions pd;
  TimeSpec time;
  OutputSpec output;
  double damage_threshold = 0.8;
  MassConvention mass_convention = MassConvention::Particle;  // metrics.mass
  double average_window = 0.2;                                // metrics.average_window, a fraction of time.end
  bool peaks_every_step = true;                               // metrics.peaks
  std::string resolved_yaml;                // the input with all defaults filled (SI), without derived values
  std::vector<std::string> included_files;  // the files `include` merged in, innermost first

  [[nodiscard]] int material_index(const std::string& name) const;
};

struct Override {
  std::string path, value;
};

// Loads and validates a scenario file; throws InputError naming file:line:col and key.
Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides = {});
Scenario load_scenario_text(const std::string& text, const std::string& display_name,
                            const std::vector<Override>& overrides = {});
Override parse_override(const std::string& arg);  // "key.path=value"

}  // namespace pdlee
