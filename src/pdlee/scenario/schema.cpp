#include "pdlee/scenario/schema.hpp"

#include <fmt/format.h>

#include "pdlee/analysis/field_table.hpp"
#include "pdlee/dem/contact_law.hpp"
#include "pdlee/render/render.hpp"
#include "pdlee/scenario/scenario.hpp"

namespace pdlee {

namespace {

using KT = KeyType;

KeySpec key(std::string path, KT t, std::string help) {
  KeySpec k;
  k.path = std::move(path);
  k.type = t;
  k.help = std::move(help);
  return k;
}
KeySpec q(std::string path, Dimension d, std::string def, std::string help) {
  auto k = key(std::move(path), KT::Quantity, std::move(help));
  k.dimension = d;
  k.default_value = std::move(def);
  return k;
}
KeySpec req(KeySpec k) {
  k.required = true;
  return k;
}
KeySpec positive(KeySpec k) {
  k.min = 0.0;
  k.min_exclusive = true;
  return k;
}
KeySpec range(KeySpec k, double lo, double hi, bool lo_ex = false, bool hi_ex = false) {
  k.min = lo;
  k.max = hi;
  k.min_exclusive = lo_ex;
  k.max_exclusive = hi_ex;
  return k;
}
KeySpec e(std::string path, std::vector<std::string> choices, std::string def, std::string help) {
  auto k = key(std::move(path), KT::Enum, std::move(help));
  k.choices = std::move(choices);
  k.default_value = std::move(def);
  return k;
}
KeySpec v3(std::string path, Dimension d, std::string help) {
  auto k = key(std::move(path), KT::Vec3, std::move(help));
  k.dimension = d;
  return k;
}
KeySpec def(KeySpec k, std::string d) {
  k.default_value = std::move(d);
  return k;
}

// Region keys are shared by boundary conditions, initial velocities and reports.
void add_region(std::vector<KeySpec>& s, const std::string& p) {
  s.push_back(key(p, KT::Map, "Region selecting particles"));
  s.push_back(
      req(e(p + ".type", {"all", "box", "sphere", "half_space", "layer", "material", "surface"}, "", "Region kind")));
  s.push_back(v3(p + ".min", dim::length, "box: lower corner"));
  s.push_back(v3(p + ".max", dim::length, "box: upper corner"));
  s.push_back(v3(p + ".center", dim::length, "sphere: centre"));
  s.push_back(positive(q(p + ".radius", dim::length, "", "sphere: radius")));
  s.push_back(v3(p + ".point", dim::length, "half_space: a point on the plane"));
  s.push_back(v3(p + ".normal", dim::none, "half_space: outward normal; selects points with (x-point).normal >= 0"));
  s.push_back(key(p + ".layer", KT::String, "layer: layer name (or 0-based index) in the target's layer stack"));
  s.push_back(key(p + ".material", KT::String, "material: material name"));
  s.push_back(positive(q(p + ".depth", dim::length, "",
                         "surface: particles within this depth of the impact surface, the one target.layers are "
                         "measured from (a box's +z face, not its other faces)")));
}

std::vector<KeySpec> build() {
  std::vector<KeySpec> s;
  s.push_back(key("name", KT::String, "Scenario name; names the results folder (default: file name)"));
  s.push_back(key("description", KT::String, "Free text, echoed into the summary"));
  s.push_back(key("include", KT::StringList,
                  "Files merged under this one (e.g. a parameter set): their keys first, this file's keys win, "
                  "maps merge key by key, lists are replaced whole; paths relative to this file "
                  "(to --set include=FILE: to the working folder)"));
  s.push_back(key("derived", KT::Map, "Written by pdlee into resolved.yaml (derived values); ignored on input"));

  s.push_back(key("materials", KT::Map, "Materials by name"));
  s.push_back(req(key("materials.*", KT::Map, "One material")));
  s.push_back(req(positive(q("materials.*.density", dim::density, "", "Mass density"))));
  s.push_back(req(positive(q("materials.*.youngs_modulus", dim::pressure, "", "Young's modulus E (Eq. 3)"))));
  s.push_back(req(
      range(key("materials.*.poisson_ratio", KT::Number, "Poisson's ratio nu (Eq. 3); bond-based PD behaves with 1/4"),
            -1.0, 0.5, true, true)));
  s.push_back(positive(q("materials.*.fracture_energy", dim::fracture_energy, "",
                         "Fracture energy G_c; gives the critical stretch by Eq. 5")));
  s.push_back(positive(key("materials.*.critical_stretch", KT::Number,
                           "Critical stretch s_c given directly (instead of fracture_energy)")));
  s.push_back(positive(q("materials.*.micromodulus", dim::micromodulus, "",
                         "Micromodulus c given directly (overrides pd.micromodulus)")));
  s.push_back(
      def(range(key("materials.*.alpha", KT::Number,
                    "pd.failure: lammps: s0 = s00 - alpha * min stretch, s00 = the critical stretch (LAMMPS peri/pmb)"),
                0.0, 10.0),
          "0.25"));
  s.push_back(range(key("materials.*.compressive_yield_stretch", KT::Number,
                        "s_yc of Eq. 6 (negative); absent = no compressive plateau"),
                    -1.0, 0.0, true, true));

  s.push_back(key("interfaces", KT::List, "Interface (delamination) properties between two materials"));
  s.push_back(req(key("interfaces[].between", KT::StringList, "The two material names")));
  s.push_back(positive(q("interfaces[].fracture_energy", dim::fracture_energy, "",
                         "Interface fracture energy G_int -> interface critical stretch")));
  s.push_back(positive(key("interfaces[].critical_stretch", KT::Number, "Interface critical stretch given directly")));

  s.push_back(req(key("target", KT::Map, "The peridynamic body")));
  s.push_back(req(key("target.shape", KT::Map, "Geometry filled with a simple cubic lattice")));
  s.push_back(req(e("target.shape.type", {"box", "cylinder", "sphere", "half_space_block", "leading_edge"}, "",
                    "Shape kind, and the impact surface its layers are measured from: box (min, max; axis-aligned; "
                    "from the +z face z = max.z down), half_space_block (min, max, normal: the same box, measured from "
                    "the face normal points out of), cylinder (center, radius, height, axis; from the curved "
                    "surface inward), sphere (center, radius; from its surface inward), "
                    "leading_edge (the blade section; from the outer parabola along its normal)")));
  s.push_back(v3("target.shape.min", dim::length, "box / half_space_block: lower corner"));
  s.push_back(v3("target.shape.max", dim::length, "box / half_space_block: upper corner"));
  s.push_back(v3("target.shape.center", dim::length,
                 "cylinder: centre of the base disc (the cylinder extends height from it along axis) / "
                 "sphere: centre"));
  s.push_back(positive(q("target.shape.radius", dim::length, "", "cylinder / sphere radius")));
  s.push_back(positive(q("target.shape.height", dim::length, "", "cylinder height along its axis")));
  s.push_back(e("target.shape.axis", {"x", "y", "z"}, "z", "cylinder axis"));
  s.push_back(def(v3("target.shape.normal", dim::none,
                     "half_space_block: outward normal of the impact face; layer depths are measured from the plane "
                     "normal to it through the box corner farthest along it ([0, 1, 0]: from y = max.y down). "
                     "Not a box key: a box is always measured from +z"),
                  "[0, 0, 1]"));
  s.push_back(positive(q("target.shape.apex_radius", dim::length, "",
                         "leading_edge: radius of curvature at the apex of the outer surface, "
                         "the parabola y = apex_height - x^2/(2 apex_radius)")));
  s.push_back(q("target.shape.apex_height", dim::length, "20 mm", "leading_edge: y of the apex (outer surface)"));
  s.push_back(positive(q("target.shape.half_width", dim::length, "20 mm",
                         "leading_edge: the section spans x in [-half_width, half_width]")));
  s.push_back(
      q("target.shape.y_min", dim::length, "-20 mm", "leading_edge: the section spans y in [y_min, apex_height]"));
  s.push_back(positive(
      q("target.shape.length", dim::length, "40 mm", "leading_edge: extent along the blade (z in [0, length])")));
  s.push_back(positive(
      q("target.shape.thickness", dim::length, "", "leading_edge: shell thickness (default: sum of the layers)")));
  s.push_back(
      req(positive(q("target.spacing", dim::length, "", "Lattice constant = PD particle diameter (section 4.2)"))));
  s.push_back(v3("target.lattice_origin", dim::length,
                 "Put lattice points at this point plus whole multiples of the spacing, boundary points included "
                 "(LAMMPS's `lattice sc`); default: cells centred in the shape's bounding box"));
  s.push_back(def(key("target.horizon", KT::Horizon,
                      "Horizon delta: a length ('1.5 mm') or a multiple of the spacing ('3.0001 dx')"),
                  "3.0001 dx"));
  s.push_back(key("target.material", KT::String, "Material of a single-material body (instead of layers)"));
  s.push_back(key("target.layers", KT::List,
                  "Layer stack, outermost first, measured inward from the shape's impact surface (see "
                  "target.shape.type: a box's +z face); the last layer also takes whatever lies deeper"));
  s.push_back(req(key("target.layers[].material", KT::String, "Material of this layer")));
  s.push_back(req(positive(q("target.layers[].thickness", dim::length, "", "Layer thickness"))));
  s.push_back(key("target.layers[].name", KT::String, "Layer name (default: material name)"));
  s.push_back(key("target.periodic", KT::StringList, "Periodic directions among x, y, z (type box only)"));
  s.push_back(key("target.remove", KT::List, "Regions whose particles are not created (notches, holes)"));
  add_region(s, "target.remove[]");
  s.push_back(key("target.precracks", KT::List, "Initial cracks: bonds crossing these rectangles are never created"));
  s.push_back(req(e("target.precracks[].normal", {"x", "y", "z"}, "", "Axis normal to the crack plane")));
  s.push_back(req(q("target.precracks[].at", dim::length, "", "Position of the crack plane along its normal")));
  s.push_back(req(v3("target.precracks[].min", dim::length,
                     "Lower corner of the crack rectangle (the normal component is ignored)")));
  s.push_back(req(v3("target.precracks[].max", dim::length,
                     "Upper corner of the crack rectangle (the normal component is ignored)")));
  s.push_back(key("target.boundary", KT::List, "Boundary conditions"));
  s.push_back(
      req(e("target.boundary[].type", {"clamped", "velocity", "absorbing"}, "",
            "clamped: u = v = 0; velocity: prescribed velocity; absorbing: a damping layer (sponge) along a cut face, "
            "so that waves leave the section instead of reflecting (docs/blade-model.md)")));
  add_region(s, "target.boundary[].region");
  s.push_back(v3("target.boundary[].velocity", dim::velocity, "velocity: the prescribed velocity"));
  s.push_back(v3("target.boundary[].point", dim::length, "absorbing: a point of the cut face"));
  s.push_back(v3("target.boundary[].normal", dim::none, "absorbing: the face's normal, pointing into the body"));
  s.push_back(
      positive(q("target.boundary[].thickness", dim::length, "", "absorbing: depth of the layer from the face")));
  s.push_back(def(range(key("target.boundary[].damping", KT::Number,
                            "absorbing: peak damping rate D at the face in units of c_p / thickness (c_p = "
                            "sqrt(E / rho) of the particle's material); the rate falls as (1 - d / thickness)^2, so a "
                            "wave that crosses the layer and comes back keeps exp(-D / 3) of its amplitude"),
                        0.0, 1e3, true),
                  "12"));
  s.push_back(def(key("target.boundary[].components", KT::StringList,
                      "Components the condition prescribes (the others move freely), e.g. [y]"),
                  "[x, y, z]"));
  s.push_back(key("target.initial_velocity", KT::List, "Initial velocity fields, applied in order"));
  s.push_back(
      def(e("target.initial_velocity[].type", {"uniform", "pulse"}, "uniform",
            "uniform: v in the region; pulse: v = amplitude*exp(-((x-center).direction/width)^2) along direction"),
          "uniform"));
  add_region(s, "target.initial_velocity[].region");
  s.push_back(v3("target.initial_velocity[].velocity", dim::velocity, "uniform: velocity"));
  s.push_back(v3("target.initial_velocity[].center", dim::length, "pulse: centre"));
  s.push_back(
      v3("target.initial_velocity[].direction", dim::none, "pulse: propagation direction (unit after normalisation)"));
  s.push_back(positive(q("target.initial_velocity[].width", dim::length, "", "pulse: Gaussian width")));
  s.push_back(
      q("target.initial_velocity[].amplitude", dim::velocity, "", "pulse: peak particle velocity along the direction"));

  s.push_back(key("pd", KT::Map, "Peridynamic model options (docs/model.md)"));
  s.push_back(e("pd.micromodulus", choice_names(kMicromodulusChoices), "paper",
                "paper: c = 15E/(pi delta^4 (1+nu)) (Eq. 3); bulk: c = 18K/(pi delta^4)"));
  s.push_back(e("pd.partial_volume", choice_names(kPartialVolumeChoices), "none",
                "Partial-volume factor for bonds cut by the horizon (linear = LAMMPS's)"));
  s.push_back(e("pd.surface_correction", choice_names(kSurfaceCorrectionChoices), "none",
                "Energy-based surface correction (Le & Bobaru 2018)"));
  s.push_back(e("pd.calibration", choice_names(kCalibrationChoices), "none",
                "lattice: scale c and s_c so the discrete lattice has the input E and G_c"));
  s.push_back(e("pd.mass", choice_names(kMassChoices), "cell",
                "Particle mass rho*dx^3 (cell) or rho*pi/6*dx^3 (sphere, Table 3)"));
  s.push_back(e("pd.compression", choice_names(kCompressionChoices), "capped",
                "Bond law below s_yc (Eq. 6): elastic = none; capped = force c*s_yc (as printed); plastic = plastic "
                "stretch state"));
  s.push_back(e("pd.interface_stiffness", choice_names(kInterfaceStiffnessChoices), "series",
                "Micromodulus of bonds joining two materials"));
  s.push_back(e("pd.interface_strength", choice_names(kInterfaceStrengthChoices), "fracture_energy",
                "Interface critical stretch from the interface fracture energy, or the weaker side's"));
  s.push_back(e("pd.failure", choice_names(kFailureChoices), "critical_stretch",
                "critical_stretch: break when s > s_c, before acting; lammps: LAMMPS peri/pmb's s0 rule (issue 3), "
                "after acting"));
  s.push_back(e("pd.contact_rule", choice_names(kContactRuleChoices), "uniform",
                "uniform: every pair repels below pd.contact_distance; lammps: below min(0.9 |X_i - X_j|, 1.35 dx) "
                "(LAMMPS's peri styles)"));
  s.push_back(def(range(key("pd.contact_distance", KT::Number,
                            "Short-range repulsion acts below this distance, in spacings (below 1: neighbours at rest "
                            "must not repel)"),
                        0.0, 1.0, true, true),
                  "0.9"));
  s.push_back(def(range(key("pd.contact_stiffness", KT::Number, "Repulsion stiffness k = factor * c * V_i V_j / delta"),
                        0.0, 1e6, false, false),
                  "15"));

  s.push_back(req(key("time", KT::Map, "Time integration (velocity Verlet)")));
  s.push_back(req(positive(q("time.end", dim::time, "", "End time"))));
  s.push_back(positive(q("time.max_step", dim::time, "", "Largest step allowed (e.g. 1e-8 s as in the paper)")));
  s.push_back(def(
      range(key("time.safety", KT::Number, "Step = safety * stable step (Silling-Askari), unless max_step is smaller"),
            0.0, 2.0, true, false),
      "0.8"));
  s.push_back(positive(
      q("time.step", dim::time, "", "Fixed step; refused when above the stable step unless allow_unstable_step")));
  s.push_back(def(key("time.allow_unstable_step", KT::Bool, "Accept a fixed step above the stable one"), "false"));
  s.push_back(def(range(key("time.energy_tolerance", KT::Number,
                            "The energy guard: the run stops (exit 3) when the total energy exceeds the initial "
                            "energy plus the work done on the body by more than this fraction of the larger of "
                            "the two (docs/reliability.md); 0: no guard"),
                        0.0, 1e9),
                  "0.1"));
  s.push_back(e("time.adaptive", {"paper", "contact_aware"}, "paper",
                "paper: every step is min(max_step, safety x stable, contact limit) (the paper's 1e-8 s cap "
                "throughout); contact_aware: "
                "the same while a sphere is in or near contact, safety x stable otherwise"));
  s.push_back(def(range(key("time.steps_per_contact", KT::Number,
                            "Contact limit: the step resolves each Hertz contact (closed-form duration at the current "
                            "speed) with this many steps"),
                        1.0, 1e9),
                  "100"));
  s.push_back(e("time.stop_when", {"end", "settled"}, "end",
                "end: run to time.end; settled: stop before it once the impact is over (time.settle; summary.json "
                "stop_reason, docs/model.md)"));
  s.push_back(key("time.settle", KT::Map,
                  "When the impact is over (stop_when: settled): every grain clear of the attached body and moving "
                  "away, the laminate's bonds broken in the last `window` at most `break_fraction` of all broken, "
                  "the attached body's kinetic energy at most `kinetic_fraction` of its peak (docs/model.md)"));
  s.push_back(positive(q("time.settle.window", dim::time, "20 us",
                         "The laminate is quiet when the bonds broken in the last `window` are at most "
                         "`break_fraction` of all broken so far")));
  s.push_back(def(range(key("time.settle.break_fraction", KT::Number,
                            "Bonds of the laminate broken in the last `window` over all broken so far (0: none may "
                            "break; bonds between two particles of detached fragments do not count)"),
                        0.0, 1.0, false, true),
                  "0.002"));
  s.push_back(
      def(range(key("time.settle.kinetic_fraction", KT::Number,
                    "Largest kinetic energy of the attached particles (neither clamped, driven, detached nor removed), "
                    "as a fraction of its largest time-series row (1: not checked)"),
                0.0, 1.0, true, false),
          "0.01"));
  s.push_back(def(range(key("time.settle.clearance", KT::Number,
                            "Smallest surface gap between a grain and the attached particles, in spacings (and the "
                            "gap must not be closing)"),
                        0.0, 1e6, false, false),
                  "1"));

  s.push_back(key("output", KT::Map, "What is written to results/<name>/"));
  s.push_back(def(
      range(key("output.interval", KT::Integer, "Steps between snapshots (0 = first and last only)"), 0, 1e12), "0"));
  s.push_back(def(range(key("output.timeseries_interval", KT::Integer,
                            "Steps between timeseries.csv rows (0 = about 100 rows, at most one per 5 steps)"),
                        0, 1e12),
                  "0"));
  s.push_back(def(key("output.snapshots", KT::Bool, "Write VTU snapshots and the .pvd collection"), "true"));
  const std::vector<std::string> fields = field_names();
  std::string all;
  for (const auto& f : fields) all += (all.empty() ? "" : ", ") + f;
  s.push_back(def(
      key("output.fields", KT::StringList, "Point fields in the VTU snapshots (table of fields below), any of: " + all),
      "[" + all + "]"));
  s.push_back(e("output.colormap", colormap_names(), "viridis",
                "The pictures' colour map: viridis (perceptually uniform, readable in grey and with colour-vision "
                "deficiencies) or rainbow (the jet-like map of the paper's figures)"));
  s.push_back(
      key("output.images", KT::List, "PNG pictures (docs/pictures.md: views, sections, colour maps, time sequences)"));
  s.push_back(
      req(e("output.images[].field", fields, "",
            "Field to colour by (table of fields below): a vector by its magnitude, the stress by its von Mises "
            "value; max_contact_force is the largest contact force each particle has felt (Fig. 10)")));
  s.push_back(e("output.images[].view", {"iso", "top", "bottom", "front", "back", "left", "right"}, "",
                "Viewing direction (default: iso; with a section: along its normal, onto the cut face; a view "
                "given with a section must see the cut face, else the scenario is refused)"));
  s.push_back(
      e("output.images[].colormap", colormap_names(), "", "This picture's colour map (default: output.colormap)"));
  s.push_back(key("output.images[].title", KT::String, "Title (default: field and time)"));
  s.push_back(v3("output.images[].section_point", dim::length, "Section view: a point on the cut plane"));
  s.push_back(v3("output.images[].section_normal", dim::none,
                 "Section view: particles with (x-point).normal > 0 are cut away"));
  s.push_back(def(range(key("output.images[].width", KT::Integer, "Picture width in pixels"), 64, 8192), "900"));
  s.push_back(def(range(key("output.images[].height", KT::Integer, "Picture height in pixels"), 64, 8192), "700"));
  s.push_back(key("output.images[].min", KT::Number,
                  "Colour scale minimum (SI; default: the field's fixed range (damage: 0), else 0, or the smallest "
                  "value if one is negative)"));
  s.push_back(key("output.images[].max", KT::Number,
                  "Colour scale maximum (SI; default: the field's fixed range (damage: 1), else the largest value)"));
  s.push_back(key("output.images[].name", KT::String, "File name without extension (default: field, view)"));
  s.push_back(def(key("output.images[].deformed", KT::Bool, "Draw particles at their current positions"), "true"));
  s.push_back(def(key("output.images[].hide_removed", KT::Bool,
                      "Leave out particles with damage above metrics.damage_threshold (the removed material, Fig. 12)"),
                  "false"));
  s.push_back(v3("output.images[].zoom_center", dim::length,
                 "Zoom: draw only the particles in a cube around this point (reference positions)"));
  s.push_back(positive(q("output.images[].zoom_size", dim::length, "", "Zoom: edge of that cube")));
  s.push_back(positive(q("output.images[].at", dim::time, "",
                         "Draw at this time instead of at the end (e.g. during an impact); a list of increasing times "
                         "([2 us, 4 us, 6 us]) draws one montage, a panel per time with one colour range (Fig. 14); "
                         "width and height are then each panel's")));
  s.push_back(def(key("output.images[].show_impactors", KT::Bool, "Draw the DEM spheres (grey, outlined)"), "true"));

  s.push_back(key("indenters", KT::List,
                  "Rigid spherical indenters of LAMMPS's `fix indent` form (force density K (R - r)^2)"));
  s.push_back(req(v3("indenters[].center", dim::length, "Centre at t = 0")));
  s.push_back(def(v3("indenters[].velocity", dim::velocity, "Prescribed velocity of the centre"), "[0, 0, 0]"));
  s.push_back(req(positive(q("indenters[].radius", dim::length, "", "Radius R"))));
  s.push_back(req(positive(q("indenters[].stiffness", dim::indenter_stiffness, "",
                             "K of the force density K (R - r)^2 (N/m^5; LAMMPS's value, e.g. 1e17)"))));
  s.push_back(key("impactors", KT::List, "Rigid DEM spheres (sand grains, Eq. 8-9)"));
  s.push_back(
      req(key("impactors[].material", KT::String, "Material (density, youngs_modulus, poisson_ratio are used)")));
  s.push_back(req(positive(q("impactors[].diameter", dim::length, "", "Diameter"))));
  s.push_back(v3("impactors[].position", dim::length, "Centre at t = 0 (or give `aim`)"));
  s.push_back(key("impactors[].aim", KT::Map,
                  "Aim at a point of the target's surface instead of giving position and velocity: `point` on any "
                  "target, or on a leading edge `offset` and `line`; the line of flight is then moved sideways so that "
                  "the grain first touches the particles' envelope at the aim point, after `gap` / (speed sin(angle)) "
                  "+ `launch_time` (dem/aim.cpp)"));
  s.push_back(req(positive(q("impactors[].aim.speed", dim::velocity, "", "Impact speed"))));
  s.push_back(range(
      q("impactors[].aim.angle", dim::angle, "90 deg", "Impact angle to the surface (90 deg = normal, section 5.4)"),
      1e-3, 1.5707963267948966));
  s.push_back(e("impactors[].aim.line", {"across", "along"}, "across",
                "leading_edge without `point`: plane of impact, across the blade (x-y) or along it (z)"));
  s.push_back(q("impactors[].aim.offset", dim::length, "0",
                "leading_edge without `point`: the aim point, arc length from the apex along the surface (section "
                "5.4.3)"));
  s.push_back(v3("impactors[].aim.point", dim::length,
                 "Aim point on the target's surface, any shape (within 1% of a spacing of a face; moved onto it): a "
                 "box's or half_space_block's faces, a sphere's surface, a cylinder's curved surface or end discs, a "
                 "leading edge's outer or inner surface or cut faces"));
  s.push_back(v3("impactors[].aim.normal", dim::none,
                 "With `point`: the outward normal of the face aimed at (default: that of the only face the point "
                 "lies on; needed on an edge; must be within 1 deg of the face's)"));
  s.push_back(v3("impactors[].aim.direction", dim::none,
                 "With `point`: the direction of the tangential velocity, projected onto the surface (default: +x "
                 "projected onto it, or +y where the normal is within 26 deg of the x axis)"));
  s.push_back(positive(q("impactors[].aim.gap", dim::length, "10 um", "Normal distance to the surface at t = 0")));
  s.push_back(
      range(q("impactors[].aim.launch_time", dim::time, "0", "Time of first contact is delayed by this (free flight)"),
            0.0, 1.0));
  s.push_back(def(v3("impactors[].velocity", dim::velocity, "Velocity at t = 0"), "[0, 0, 0]"));
  s.push_back(def(v3("impactors[].spin", dim::angular_velocity, "Angular velocity at t = 0 (rad/s)"), "[0, 0, 0]"));
  s.push_back(key("walls", KT::List, "Immovable planes that spheres hit with the same contact law (for validation)"));
  s.push_back(req(v3("walls[].point", dim::length, "A point on the plane")));
  s.push_back(req(v3("walls[].normal", dim::none, "Normal pointing to the side where spheres are")));
  s.push_back(req(key("walls[].material", KT::String, "Material (youngs_modulus, poisson_ratio)")));
  s.push_back(
      key("contact", KT::Map, "Sphere-PD contact: Hertz + Mindlin with damping and Coulomb friction (Eq. 10-12)"));
  s.push_back(
      def(range(key("contact.restitution", KT::Number,
                    "Coefficient of restitution e of the damping (1 = elastic), of what contact.restitution_of says: "
                    "each sphere-particle pair (pair, default; with a light PD particle the grain rebounds faster, "
                    "summary.json impactors[].restitution_normal is what it does) or the grain on the target (grain); "
                    "sphere-sphere and sphere-wall contacts always take it per pair"),
                0.0, 1.0, true, false),
          "1"));
  s.push_back(e("contact.restitution_of", {"pair", "grain"}, "pair",
                "What contact.restitution is the restitution of, for sphere-PD contacts. pair: of each "
                "sphere-particle pair, with its m* (as LAMMPS; the grain's rebound is then its own outcome); grain: "
                "of the grain on the target body as a whole: per grain one dashpot on its normal velocity relative to "
                "the body's centre of mass, 2 sqrt(5/6) |beta| sqrt(S m_s) with S the whole contact's stiffness, its "
                "reaction on the body as a whole; the pair forces keep Hertz (docs/model.md)"));
  s.push_back(def(range(key("contact.friction", KT::Number, "Coulomb friction coefficient lambda (Eq. 12)"), 0.0, 10.0),
                  "0.3"));
  s.push_back(e("contact.effective_radius", {"pair", "sphere"}, "pair",
                "R* of a sphere-PD-particle pair: R_s r_p/(R_s + r_p) (pair) or R_s (sphere, flat target)"));
  s.push_back(e("contact.effective_mass", {"pair", "sphere"}, "pair",
                "m* in the damping of a sphere-PD-particle pair: m_s m_p/(m_s + m_p) (pair, as LAMMPS) or m_s (sphere: "
                "the target taken as a "
                "half-space, so that e refers to the grain's rebound)"));
  s.push_back(def(key("contact.clip_attraction", KT::Bool,
                      "Never let the damped normal force pull (contacts push only; the damping is set so that the "
                      "restitution obtained still equals "
                      "contact.restitution). false: the damped force may pull at the end of a contact, as in LAMMPS "
                      "without limit_damping"),
                  "true"));
  // The sub-model choices are the registry's names (dem/contact_law.hpp); the help says what each is.
  s.push_back(e("contact.damping", ContactLaw::names<ContactLaw::Damping>(), "restitution",
                "restitution: damping from e, recovered exactly (method.md option 1); tsuji_lammps2021: LAMMPS "
                "29Sep2021's `damping tsuji` (its e = 0.5 gives 0.616), for side-by-side checks (with tangential: "
                "mindlin_lammps2021)"));
  s.push_back(e("contact.tangential", ContactLaw::names<ContactLaw::Tangential>(), "mindlin",
                "Tangential law (Eq. 11-12). mindlin: history spring, Coulomb cap on the repulsive normal force, "
                "on sliding the spring carries the capped force, contact point at R - delta/2; mindlin_lammps2021: "
                "LAMMPS 29Sep2021's `tangential mindlin` (cap on the magnitude of the total normal force, spring "
                "reset with the damping force, contact point at R), for side-by-side checks"));
  s.push_back(e("contact.averaging", {"spheres_per_particle", "particles_per_sphere"}, "spheres_per_particle",
                "N_k of Eq. 10-11: the pair force on a PD particle is averaged over the spheres touching it (reading "
                "A; one sphere: plain sum), "
                "or over the PD particles touching the sphere (reading B); both sides get the same 1/N_k"));
  s.push_back(e("contact.rolling", ContactLaw::names<ContactLaw::Rolling>(), "none",
                "Rolling resistance. none: off; constant_torque: mu_r R* F_n against the rolling, limited so it "
                "cannot reverse it within a step"));
  s.push_back(def(range(key("contact.rolling_friction", KT::Number,
                            "Rolling resistance coefficient mu_r of rolling: constant_torque"),
                        0.0, 10.0),
                  "0"));
  s.push_back(
      def(range(key("contact.skin", KT::Number,
                    "Skin of the sphere-PD candidate lists, in spacings (rebuilt when something moved half of it)"),
                0.0, 10.0, true, false),
          "0.3"));
  s.push_back(key("metrics", KT::Map, "Reported metrics"));
  s.push_back(def(range(key("metrics.damage_threshold", KT::Number,
                            "Particles with damage above this count as removed (mass loss)"),
                        0.0, 1.0, false, true),
                  "0.8"));
  s.push_back(e("metrics.mass", {"particle", "cell", "sphere"}, "particle",
                "Mass of a particle in mass_removed and detached_mass: particle = its mass in the dynamics "
                "(pd.mass); cell = rho dx^3; sphere = rho pi/6 dx^3 (the paper's Table 3 mass per particle, for "
                "comparisons with its Figs. 16 and 19)"));
  s.push_back(def(range(key("metrics.average_window", KT::Number,
                            "Fraction of time.end at the end of the run over which mean_displacement_free is "
                            "averaged in time (mean_displacement_free_average)"),
                        0.0, 1.0, true, false),
                  "0.2"));
  s.push_back(e("metrics.peaks", {"every_step", "rows"}, "every_step",
                "When the peak_* columns are taken: every_step (the bond kernel sums each particle's virial on the "
                "way, +60-90% bond time, docs/performance.md) or rows (at the time-series rows only, as LAMMPS "
                "computes its stress; for speed comparisons)"));
  return s;
}

}  // namespace

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> s = build();
  return s;
}

const KeySpec* find_key(const std::string& pattern) {
  for (const auto& k : schema())
    if (k.path == pattern) return &k;
  return nullptr;
}

std::vector<const KeySpec*> children_of(const std::string& parent) {
  std::vector<const KeySpec*> out;
  for (const auto& k : schema()) {
    const std::string& p = k.path;
    std::string prefix = parent.empty() ? "" : parent + ".";
    if (p.size() <= prefix.size() || p.compare(0, prefix.size(), prefix) != 0) continue;
    std::string rest = p.substr(prefix.size());
    if (rest.find('.') == std::string::npos && rest.find("[]") == std::string::npos) out.push_back(&k);
  }
  return out;
}

static const char* type_name(const KeySpec& k) {
  switch (k.type) {
    case KeyType::Quantity: return "quantity";
    case KeyType::Number: return "number";
    case KeyType::Integer: return "integer";
    case KeyType::Bool: return "bool";
    case KeyType::String: return "string";
    case KeyType::Enum: return "choice";
    case KeyType::Vec3: return "3-vector";
    case KeyType::StringList: return "list of strings";
    case KeyType::Map: return "map";
    case KeyType::List: return "list";
    case KeyType::Horizon: return "length or 'N dx'";
  }
  return "?";
}

std::string schema_markdown() {
  std::string out =
      "# Scenario file reference\n\n"
      "Generated by `pdlee schema` from the schema table in `src/pdlee/scenario/schema.cpp`; do not edit.\n\n"
      "Values are SI numbers or strings with units (`2 mm`, `70 m/s`, `7 GPa`, `400 us`, `150 J/m^2`).\n"
      "`*` stands for a name you choose, `[]` for an element of a list.\n\n"
      "| key | type | unit | default | range / choices | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& k : schema()) {
    std::string unit = (k.type == KeyType::Quantity || (k.type == KeyType::Vec3 && !(k.dimension == dim::none)))
                           ? k.dimension.str()
                           : "";
    std::string rng;
    if (!k.choices.empty()) {
      for (size_t i = 0; i < k.choices.size(); ++i) rng += (i ? ", " : "") + std::string("`") + k.choices[i] + "`";
    } else if (k.min || k.max) {
      rng = fmt::format("{}{}, {}{}", k.min_exclusive ? "(" : "[", k.min ? fmt::format("{:g}", *k.min) : "-inf",
                        k.max ? fmt::format("{:g}", *k.max) : "inf", k.max_exclusive ? ")" : "]");
    }
    std::string d = k.required ? "**required**" : (k.default_value.empty() ? "" : "`" + k.default_value + "`");
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.path, type_name(k), unit, d, rng, k.help);
  }
  out +=
      "\n## Fields\n\n"
      "The per-particle fields of `output.fields` (VTU snapshots: each array carries its unit as `units` and its\n"
      "component names; the field data hold `material_names`, `layer_names` and `units`) and of\n"
      "`output.images[].field`, from the field table in `src/pdlee/analysis/field_table.cpp`. With DEM spheres\n"
      "each snapshot also writes `snapshots/grains_step_*.vtu` (series `grains.pvd`: id, radius, mass, velocity,\n"
      "angular_velocity, force, torque per grain). The time-series columns and the summary's metrics (per interface\n"
      "`broken_bonds_<a>_<b>`, `delaminated_area_<a>_<b>`, per layer `damage_layer_<name>` ...) are listed in\n"
      "`docs/outputs.md` (`pdlee columns`).\n\n";
  out += fields_markdown();
  return out;
}

}  // namespace pdlee
