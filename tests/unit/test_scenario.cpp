// Unit tests of the scenario loader (src/pdlee/scenario/load.cpp): defaults, units, --set
// overrides, resolved_yaml round trips and error locations.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "pdlee/scenario/scenario.hpp"

using namespace pdlee;

namespace {

// Line numbers matter to the location tests below: line 1 is "name: unit_block".
const char* kLayered = R"(name: unit_block
materials:
  gelcoat:
    density: 1.4 g/cm^3
    youngs_modulus: 7 GPa
    poisson_ratio: 0.33
    fracture_energy: 150 J/m^2
  csm:
    density: 1100 kg/m^3
    youngs_modulus: 3500 MPa
    poisson_ratio: 0.33
    critical_stretch: 0.01
interfaces:
  - {between: [gelcoat, csm], fracture_energy: 150 J/m^2}
target:
  shape: {type: box, min: [0, 0, 0], max: [6 mm, 6 mm, 6 mm]}
  spacing: 1 mm
  layers:
    - {name: skin, material: gelcoat, thickness: 2 mm}
    - {name: core, material: csm, thickness: 4 mm}
  boundary:
    - type: clamped
      region: {type: layer, layer: core}
  initial_velocity:
    - type: uniform
      region: {type: sphere, center: [3 mm, 3 mm, 6 mm], radius: 1.5 mm}
      velocity: [0, 0, -70 m/s]
time:
  end: 2 us
output:
  images:
    - {field: damage, view: iso, section_point: [0, 3 mm, 0], section_normal: [0, 1, 0]}
    - {field: stress, section_point: [0, 3 mm, 0], section_normal: [0, 1, 0], at: [1 us, 1.5 us], colormap: rainbow}
)";

const char* kSingle = R"(materials:
  steel: {density: 7850 kg/m^3, youngs_modulus: 200 GPa, poisson_ratio: 0.25, fracture_energy: 10 kJ/m^2}
target:
  shape: {type: box, min: [0, 0, 0], max: [6 mm, 6 mm, 6 mm]}
  spacing: 1 mm
  material: steel
time:
  end: 2 us
)";

Scenario load(const std::string& text, const std::vector<Override>& ov = {}) {
  return load_scenario_text(text, "cases/unit.yaml", ov);
}

// The InputError that loading `text` throws (fails the test when none is thrown).
InputError load_error(const std::string& text, const std::vector<Override>& ov = {}) {
  try {
    (void)load(text, ov);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError(SourceLocation{}, "", "none");
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

double resolved_number(const YAML::Node& root, const std::string& a, const std::string& b) {
  return root[a][b].as<double>();
}

}  // namespace

TEST(ScenarioLoad, UnitsAreParsedToSI) {
  const Scenario sc = load(kLayered);
  ASSERT_EQ(sc.materials.size(), 2u);
  EXPECT_EQ(sc.materials[0].name, "gelcoat");
  EXPECT_DOUBLE_EQ(sc.materials[0].density, 1400.0);  // 1.4 g/cm^3
  EXPECT_DOUBLE_EQ(sc.materials[0].youngs_modulus, 7e9);
  EXPECT_DOUBLE_EQ(sc.materials[0].poisson_ratio, 0.33);
  ASSERT_TRUE(sc.materials[0].fracture_energy.has_value());
  EXPECT_DOUBLE_EQ(*sc.materials[0].fracture_energy, 150.0);
  EXPECT_FALSE(sc.materials[0].critical_stretch.has_value());
  EXPECT_DOUBLE_EQ(sc.materials[1].youngs_modulus, 3.5e9);  // 3500 MPa
  ASSERT_TRUE(sc.materials[1].critical_stretch.has_value());
  EXPECT_DOUBLE_EQ(*sc.materials[1].critical_stretch, 0.01);
  EXPECT_DOUBLE_EQ(sc.target.spacing, 1e-3);
  EXPECT_DOUBLE_EQ(sc.target.shape.max.x, 6e-3);
  ASSERT_EQ(sc.target.layers.size(), 2u);
  EXPECT_DOUBLE_EQ(sc.target.layers[1].thickness, 4e-3);
  ASSERT_EQ(sc.target.initial_velocity.size(), 1u);
  EXPECT_DOUBLE_EQ(sc.target.initial_velocity[0].velocity.z, -70.0);
  EXPECT_DOUBLE_EQ(sc.target.initial_velocity[0].region.radius, 1.5e-3);
  EXPECT_DOUBLE_EQ(sc.time.end, 2e-6);
  ASSERT_EQ(sc.interfaces.size(), 1u);
  EXPECT_DOUBLE_EQ(*sc.interfaces[0].fracture_energy, 150.0);
  EXPECT_DOUBLE_EQ(*load(kSingle).materials[0].fracture_energy, 1e4);  // 10 kJ/m^2
}

TEST(ScenarioLoad, HorizonAsLengthOrMultipleOfSpacing) {
  EXPECT_DOUBLE_EQ(load(kSingle).target.horizon, 3.0001e-3);  // default 3.0001 dx
  EXPECT_DOUBLE_EQ(load(replace(kSingle, "spacing: 1 mm", "spacing: 1 mm\n  horizon: 4 dx")).target.horizon, 4e-3);
  EXPECT_DOUBLE_EQ(load(replace(kSingle, "spacing: 1 mm", "spacing: 1 mm\n  horizon: 2.5 mm")).target.horizon, 2.5e-3);
}

TEST(ScenarioLoad, DefaultsAreFilledInResolvedYaml) {
  const Scenario sc = load(kSingle);
  EXPECT_EQ(sc.name, "unit");  // from the file name
  EXPECT_EQ(sc.pd.compression, Compression::Capped);
  EXPECT_EQ(sc.pd.micromodulus, MicromodulusForm::Paper);
  EXPECT_DOUBLE_EQ(sc.time.safety, 0.8);
  EXPECT_DOUBLE_EQ(sc.damage_threshold, 0.8);
  EXPECT_FALSE(sc.time.step.has_value());

  const YAML::Node r = YAML::Load(sc.resolved_yaml);
  EXPECT_EQ(r["name"].as<std::string>(), "unit");
  EXPECT_EQ(r["pd"]["compression"].as<std::string>(), "capped");
  EXPECT_EQ(r["pd"]["micromodulus"].as<std::string>(), "paper");
  EXPECT_EQ(r["pd"]["partial_volume"].as<std::string>(), "none");
  EXPECT_DOUBLE_EQ(resolved_number(r, "pd", "contact_distance"), 0.9);
  EXPECT_DOUBLE_EQ(resolved_number(r, "time", "safety"), 0.8);
  EXPECT_FALSE(r["time"]["allow_unstable_step"].as<bool>());
  EXPECT_DOUBLE_EQ(resolved_number(r, "metrics", "damage_threshold"), 0.8);
  EXPECT_EQ(r["output"]["interval"].as<long>(), 0);
  EXPECT_TRUE(r["output"]["snapshots"].as<bool>());
  // Values are SI numbers: units and 'dx' are gone.
  EXPECT_DOUBLE_EQ(resolved_number(r, "target", "horizon"), 3.0001e-3);
  EXPECT_DOUBLE_EQ(resolved_number(r, "target", "spacing"), 1e-3);
  EXPECT_DOUBLE_EQ(r["materials"]["steel"]["youngs_modulus"].as<double>(), 2e11);
  EXPECT_DOUBLE_EQ(r["target"]["shape"]["max"][2].as<double>(), 6e-3);
  // Optional keys without a default stay absent.
  EXPECT_FALSE(r["time"]["step"]);
  EXPECT_FALSE(r["materials"]["steel"]["critical_stretch"]);

  // Per-element defaults inside lists, and the layer name defaulting to its material.
  const Scenario l =
      load(replace(replace(kLayered, "{name: core, material: csm", "{material: csm"), "layer: core}", "layer: csm}"));
  EXPECT_EQ(l.target.layers[1].name, "csm");
  const YAML::Node rl = YAML::Load(l.resolved_yaml);
  EXPECT_EQ(rl["target"]["layers"][1]["name"].as<std::string>(), "csm");
  EXPECT_EQ(rl["output"]["images"][0]["width"].as<int>(), 900);
  EXPECT_EQ(rl["output"]["images"][0]["view"].as<std::string>(), "iso");
  EXPECT_FALSE(rl["output"]["images"][1]["view"]) << "a section without a view looks along its normal";
  EXPECT_EQ(rl["output"]["colormap"].as<std::string>(), "viridis");
  EXPECT_EQ(rl["target"]["initial_velocity"][0]["type"].as<std::string>(), "uniform");
}

TEST(ScenarioLoad, ResolvedYamlReloadsToTheSameScenario) {
  for (const char* text : {kLayered, kSingle}) {
    const Scenario a = load(text);
    const Scenario b = load_scenario_text(a.resolved_yaml, "resolved.yaml");
    EXPECT_EQ(b.name, a.name);
    ASSERT_EQ(b.materials.size(), a.materials.size());
    for (size_t i = 0; i < a.materials.size(); ++i) {
      EXPECT_EQ(b.materials[i].name, a.materials[i].name);
      EXPECT_EQ(b.materials[i].density, a.materials[i].density);
      EXPECT_EQ(b.materials[i].youngs_modulus, a.materials[i].youngs_modulus);
      EXPECT_EQ(b.materials[i].poisson_ratio, a.materials[i].poisson_ratio);
      EXPECT_EQ(b.materials[i].fracture_energy, a.materials[i].fracture_energy);
      EXPECT_EQ(b.materials[i].critical_stretch, a.materials[i].critical_stretch);
    }
    ASSERT_EQ(b.interfaces.size(), a.interfaces.size());
    EXPECT_EQ(b.target.spacing, a.target.spacing);
    EXPECT_EQ(b.target.horizon, a.target.horizon);
    EXPECT_EQ(b.target.material, a.target.material);
    EXPECT_EQ(b.target.shape.type, a.target.shape.type);
    EXPECT_EQ(b.target.shape.max.x, a.target.shape.max.x);
    ASSERT_EQ(b.target.layers.size(), a.target.layers.size());
    for (size_t i = 0; i < a.target.layers.size(); ++i) {
      EXPECT_EQ(b.target.layers[i].name, a.target.layers[i].name);
      EXPECT_EQ(b.target.layers[i].thickness, a.target.layers[i].thickness);
    }
    ASSERT_EQ(b.target.boundary.size(), a.target.boundary.size());
    ASSERT_EQ(b.target.initial_velocity.size(), a.target.initial_velocity.size());
    for (size_t i = 0; i < a.target.initial_velocity.size(); ++i) {
      EXPECT_EQ(b.target.initial_velocity[i].velocity.z, a.target.initial_velocity[i].velocity.z);
      EXPECT_EQ(b.target.initial_velocity[i].region.radius, a.target.initial_velocity[i].region.radius);
    }
    EXPECT_EQ(b.pd.compression, a.pd.compression);
    EXPECT_EQ(b.pd.contact_stiffness, a.pd.contact_stiffness);
    EXPECT_EQ(b.time.end, a.time.end);
    EXPECT_EQ(b.time.safety, a.time.safety);
    EXPECT_EQ(b.damage_threshold, a.damage_threshold);
    ASSERT_EQ(b.output.images.size(), a.output.images.size());
    for (size_t i = 0; i < a.output.images.size(); ++i) {
      EXPECT_EQ(b.output.images[i].name, a.output.images[i].name);
      EXPECT_EQ(b.output.images[i].section_point.has_value(), a.output.images[i].section_point.has_value());
      EXPECT_EQ(b.output.images[i].view, a.output.images[i].view);
      EXPECT_EQ(b.output.images[i].at, a.output.images[i].at);
      EXPECT_EQ(b.output.images[i].colormap, a.output.images[i].colormap);
    }
    // Loading the resolved file again changes nothing more.
    EXPECT_EQ(b.resolved_yaml, a.resolved_yaml);
  }
}

TEST(ScenarioOverride, ParseOverride) {
  const Override o = parse_override("time.end=5 us");
  EXPECT_EQ(o.path, "time.end");
  EXPECT_EQ(o.value, "5 us");
  EXPECT_EQ(parse_override("output.images.0.name=a=b").value, "a=b");  // only the first '=' splits
  try {
    (void)parse_override("nonsense");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected --set key.path=value"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)parse_override("=1"), InputError);
}

TEST(ScenarioOverride, OverridesReplaceAndAddValues) {
  const Scenario sc =
      load(kLayered, {parse_override("time.end=5 us"), parse_override("target.spacing=0.5 mm"),
                      parse_override("pd.compression=elastic"), parse_override("materials.csm.density=1200 kg/m^3")});
  EXPECT_DOUBLE_EQ(sc.time.end, 5e-6);
  EXPECT_DOUBLE_EQ(sc.target.spacing, 5e-4);
  EXPECT_DOUBLE_EQ(sc.target.horizon, 3.0001 * 5e-4);  // 'dx' follows the new spacing
  EXPECT_EQ(sc.pd.compression, Compression::Elastic);  // pd: was absent from the file
  EXPECT_DOUBLE_EQ(sc.materials[1].density, 1200.0);
  // The resolved file records the overridden values.
  const YAML::Node r = YAML::Load(sc.resolved_yaml);
  EXPECT_DOUBLE_EQ(r["time"]["end"].as<double>(), 5e-6);
  EXPECT_EQ(r["pd"]["compression"].as<std::string>(), "elastic");
}

TEST(ScenarioOverride, ListIndices) {
  const Scenario sc = load(kLayered, {parse_override("target.layers.0.thickness=1 mm"),
                                      parse_override("target.initial_velocity.0.velocity.2=-20 m/s"),
                                      parse_override("output.images.0.view=top")});
  EXPECT_DOUBLE_EQ(sc.target.layers[0].thickness, 1e-3);
  EXPECT_DOUBLE_EQ(sc.target.layers[1].thickness, 4e-3);  // untouched
  EXPECT_DOUBLE_EQ(sc.target.initial_velocity[0].velocity.z, -20.0);
  EXPECT_DOUBLE_EQ(sc.target.initial_velocity[0].velocity.x, 0.0);
  EXPECT_EQ(sc.output.images[0].view, "top");
  // A whole list element replaced by a flow map.
  const Scenario b = load(kLayered, {parse_override("target.layers.1={material: gelcoat, thickness: 3 mm, name: back}"),
                                     parse_override("target.boundary.0.region.layer=back")});
  EXPECT_EQ(b.target.layers[1].name, "back");
  EXPECT_EQ(b.target.layers[1].material, "gelcoat");
}

TEST(ScenarioOverride, ErrorsNameTheOverride) {
  InputError e = load_error(kSingle, {parse_override("target.spacing=-1")});
  EXPECT_EQ(e.key(), "target.spacing");
  EXPECT_EQ(e.where().line, 0);
  EXPECT_EQ(e.where().origin, "--set target.spacing");
  EXPECT_NE(std::string(e.what()).find("cases/unit.yaml (--set target.spacing): error: key 'target.spacing'"),
            std::string::npos)
      << e.what();

  e = load_error(kSingle, {parse_override("target.spcing=1mm")});
  EXPECT_EQ(e.key(), "target.spcing");
  EXPECT_NE(std::string(e.what()).find("did you mean 'spacing'"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("(--set target.spcing)"), std::string::npos) << e.what();

  // The origin is the path as typed, even where the key is reported with list brackets.
  e = load_error(kLayered, {parse_override("target.layers.0.thickness=-1 mm")});
  EXPECT_EQ(e.key(), "target.layers[0].thickness");
  EXPECT_EQ(e.where().origin, "--set target.layers.0.thickness");

  e = load_error(kLayered, {parse_override("target.layers.7.thickness=1 mm")});
  EXPECT_NE(std::string(e.what()).find("past the end"), std::string::npos) << e.what();
  e = load_error(kLayered, {parse_override("target.layers.123456789012345678901234567890.thickness=1 mm")});
  EXPECT_NE(std::string(e.what()).find("past the end"), std::string::npos) << e.what();
  e = load_error(kLayered, {parse_override("time.end=[1")});
  EXPECT_NE(std::string(e.what()).find("cannot read value"), std::string::npos) << e.what();
  e = load_error(kLayered, {parse_override("target.shape.min.0.x=1")});
  EXPECT_NE(std::string(e.what()).find("holds a single value"), std::string::npos) << e.what();
}

TEST(ScenarioErrors, LocationOfANestedKey) {
  // Line 26 of kLayered: "      region: {type: sphere, center: [3 mm, 3 mm, 6 mm], radius: 1.5 mm}".
  const std::string bad = replace(kLayered, "radius: 1.5 mm}", "radius: -1.5 mm}");
  InputError e = load_error(bad);
  EXPECT_EQ(e.key(), "target.initial_velocity[0].region.radius");
  EXPECT_EQ(e.where().file, "cases/unit.yaml");
  EXPECT_EQ(e.where().line, 26);
  EXPECT_EQ(e.where().column, 66);  // the value "-1.5 mm"
  EXPECT_EQ(
      std::string(e.what()).rfind("cases/unit.yaml:26:66: error: key 'target.initial_velocity[0].region.radius': ", 0),
      0u)
      << e.what();

  // Block style: line 10 "    youngs_modulus: 3500 MPa", value at column 21.
  e = load_error(replace(kLayered, "youngs_modulus: 3500 MPa", "youngs_modulus: 3500 kg"));
  EXPECT_EQ(e.key(), "materials.csm.youngs_modulus");
  EXPECT_EQ(e.where().line, 10);
  EXPECT_EQ(e.where().column, 21);

  // A missing required key points at the key of the map that lacks it ("csm:" on line 8).
  e = load_error(replace(kLayered, "    density: 1100 kg/m^3\n", ""));
  EXPECT_EQ(e.key(), "materials.csm.density");
  EXPECT_EQ(e.where().line, 8);
  EXPECT_EQ(e.where().column, 3);
}

TEST(ScenarioErrors, DidYouMean) {
  InputError e =
      load_error(replace(kLayered, "    poisson_ratio: 0.33\n    critical", "    poison_ratio: 0.33\n    critical"));
  EXPECT_EQ(e.key(), "materials.csm.poison_ratio");
  EXPECT_EQ(e.where().line, 11);
  EXPECT_NE(std::string(e.what()).find("unknown key; did you mean 'poisson_ratio'?"), std::string::npos) << e.what();

  e = load_error(replace(kLayered, "material: csm", "material: cms"));
  EXPECT_NE(std::string(e.what()).find("unknown material 'cms'; did you mean 'csm'?"), std::string::npos) << e.what();

  e = load_error(std::string(kSingle) + "pd: {compression: cappd}\n");
  EXPECT_EQ(e.key(), "pd.compression");
  EXPECT_NE(std::string(e.what()).find("did you mean 'capped'?"), std::string::npos) << e.what();

  e = load_error(replace(kLayered, "layer: core}", "layer: coer}"));
  EXPECT_NE(std::string(e.what()).find("did you mean 'core'?"), std::string::npos) << e.what();

  // Nothing close: no suggestion, only the list.
  e = load_error(std::string(kSingle) + "zzzzzz: 1\n");
  EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("(allowed: name, description"), std::string::npos) << e.what();
}

TEST(ScenarioErrors, MalformedYamlIsAnInputError) {
  InputError e = load_error("materials: {a: [1, 2}\n");
  EXPECT_EQ(e.where().line, 1);
  EXPECT_NE(std::string(e.what()).find("YAML syntax"), std::string::npos) << e.what();
  e = load_error("");
  EXPECT_EQ(e.where().line, 0);
  EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  e = load_error("- a\n- b\n");
  EXPECT_NE(std::string(e.what()).find("must be a map"), std::string::npos) << e.what();
  // A scalar list with a stray bracket used to escape as a yaml-cpp exception.
  e = load_error(replace(kSingle, "  material: steel", "  material: steel\n  periodic: \"x]\""));
  EXPECT_EQ(e.key(), "target.periodic");
  EXPECT_EQ(e.where().line, 7);
  e = load_error(replace(kSingle, "  spacing: 1 mm", "  spacing: 1 mm\n  spacing: 2 mm"));
  EXPECT_EQ(e.where().line, 6);
  EXPECT_NE(std::string(e.what()).find("given twice (first at line 5)"), std::string::npos) << e.what();
}

TEST(ScenarioErrors, GeometryErrorsHaveALine) {
  InputError e = load_error(replace(kSingle, "  material: steel", "  material: steel\n  periodic: [x]"));
  EXPECT_EQ(e.key(), "target.periodic");
  EXPECT_EQ(e.where().line, 7);
  e = load_error(replace(kSingle, "  material: steel", "  material: steel\n  remove: [{type: all}]"));
  EXPECT_EQ(e.key(), "target.remove");
  EXPECT_EQ(e.where().line, 7);
  e = load_error(replace(kSingle, "max: [6 mm, 6 mm, 6 mm]", "max: [6 mm, 6 mm, 6 um]"));
  EXPECT_EQ(e.key(), "target.shape");
  EXPECT_EQ(e.where().line, 4);
  // Periodic with enough cells is fine.
  EXPECT_NO_THROW((void)load(replace(replace(kSingle, "max: [6 mm, 6 mm, 6 mm]", "max: [7 mm, 6 mm, 6 mm]"),
                                     "  material: steel", "  material: steel\n  periodic: [x]")));
}

// --- include: parameter sets merged under a scenario ----------------------------------------------
namespace {

struct IncludeDir {
  std::filesystem::path dir;
  IncludeDir() {
    dir = std::filesystem::temp_directory_path() /
          ("pdlee_include_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir / "sets");
  }
  ~IncludeDir() { std::filesystem::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

// A parameter set: two materials, an interface and pd options; line 3 is gelcoat's density.
const char* kSet = R"(# a parameter set
materials:
  gelcoat: {density: 1400 kg/m^3, youngs_modulus: 7 GPa, poisson_ratio: 0.33, critical_stretch: 5e-4, alpha: 0.25}
  csm: {density: 1100 kg/m^3, youngs_modulus: 3.5 GPa, poisson_ratio: 0.33, critical_stretch: 6e-4}
pd: {failure: lammps, compression: elastic, contact_distance: 0.8}
)";

const char* kUsesSet = R"(include: sets/replication.yaml
materials:
  csm: {critical_stretch: 7e-4}
  sand: {density: 2650 kg/m^3, youngs_modulus: 90 GPa, poisson_ratio: 0.2}
target:
  shape: {type: box, min: [0, 0, 0], max: [4 mm, 4 mm, 4 mm]}
  spacing: 1 mm
  layers:
    - {name: skin, material: gelcoat, thickness: 2 mm}
    - {name: core, material: csm, thickness: 2 mm}
pd: {contact_distance: 0.7}
time: {end: 1 us}
)";

}  // namespace

TEST(Include, MergesUnderTheScenarioWhichWins) {
  IncludeDir d;
  d.write("sets/replication.yaml", kSet);
  const Scenario sc = load_scenario(d.write("case.yaml", kUsesSet));
  ASSERT_EQ(sc.materials.size(), 3u);
  EXPECT_EQ(sc.materials[0].name, "gelcoat");  // the included file's keys come first
  EXPECT_EQ(sc.materials[2].name, "sand");
  EXPECT_DOUBLE_EQ(*sc.materials[0].critical_stretch, 5e-4);
  EXPECT_DOUBLE_EQ(*sc.materials[1].critical_stretch, 7e-4);  // the scenario's value wins ...
  EXPECT_DOUBLE_EQ(sc.materials[1].density, 1100);            // ... and the rest of the map stays
  EXPECT_EQ(sc.pd.failure, Failure::Lammps);
  EXPECT_EQ(sc.pd.compression, Compression::Elastic);
  EXPECT_DOUBLE_EQ(sc.pd.contact_distance, 0.7);
  ASSERT_EQ(sc.included_files.size(), 1u);
  EXPECT_NE(sc.included_files[0].find("sets/replication.yaml"), std::string::npos);
  // resolved.yaml stands alone: it runs again without the include and gives the same scenario
  EXPECT_EQ(sc.resolved_yaml.find("include"), std::string::npos);
  const Scenario again = load_scenario_text(sc.resolved_yaml, "resolved.yaml");
  EXPECT_EQ(again.resolved_yaml, sc.resolved_yaml);
}

TEST(Include, SetIncludeReplacesTheFileAndSetStillWins) {
  IncludeDir d;
  d.write("sets/replication.yaml", kSet);
  const std::string other =
      d.write("sets/other.yaml", replace(kSet, "critical_stretch: 5e-4", "critical_stretch: 9e-4"));
  const std::string path = d.write("case.yaml", kUsesSet);
  const Scenario sc = load_scenario(path, {{"include", other}, {"materials.gelcoat.alpha", "0.1"}});
  EXPECT_DOUBLE_EQ(*sc.materials[0].critical_stretch, 9e-4);
  EXPECT_DOUBLE_EQ(sc.materials[0].alpha, 0.1);
}

TEST(Include, NestedAndLaterFilesWin) {
  IncludeDir d;
  d.write("sets/base.yaml", kSet);
  d.write("sets/replication.yaml", "include: base.yaml\npd: {contact_distance: 0.6}\n");
  d.write("sets/tweak.yaml", "materials:\n  gelcoat: {alpha: 0.5}\n");
  const std::string text =
      replace(kUsesSet, "include: sets/replication.yaml", "include: [sets/replication.yaml, sets/tweak.yaml]");
  const Scenario sc = load_scenario(d.write("case.yaml", replace(text, "pd: {contact_distance: 0.7}\n", "")));
  EXPECT_DOUBLE_EQ(sc.pd.contact_distance, 0.6);  // base.yaml is found next to replication.yaml
  EXPECT_EQ(sc.pd.failure, Failure::Lammps);
  EXPECT_DOUBLE_EQ(sc.materials[0].alpha, 0.5);
  EXPECT_EQ(sc.included_files.size(), 3u);
}

TEST(Include, ErrorsNameTheFileTheValueCameFrom) {
  IncludeDir d;
  d.write("sets/replication.yaml", replace(kSet, "density: 1400 kg/m^3", "density: -1400 kg/m^3"));
  const std::string path = d.write("case.yaml", kUsesSet);
  try {
    (void)load_scenario(path);
    ADD_FAILURE() << "negative density in the included file was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().file.find("sets/replication.yaml"), std::string::npos) << e.what();
    EXPECT_EQ(e.where().line, 3) << e.what();
    EXPECT_EQ(e.key(), "materials.gelcoat.density");
  }
  // a value the scenario gives is still located in the scenario
  d.write("sets/replication.yaml", kSet);
  try {
    (void)load_scenario(d.write("case.yaml", replace(kUsesSet, "critical_stretch: 7e-4", "critical_stretch: -7e-4")));
    ADD_FAILURE() << "negative critical stretch was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().file.find("case.yaml"), std::string::npos) << e.what();
    EXPECT_EQ(e.where().line, 3) << e.what();
  }
}

TEST(Include, MissingCyclicAndDuplicateAreRefused) {
  IncludeDir d;
  const std::string path = d.write("case.yaml", kUsesSet);
  auto error_of = [&](const std::string& p) -> std::string {
    try {
      (void)load_scenario(p);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string missing = error_of(path);
  EXPECT_NE(missing.find("case.yaml:1:"), std::string::npos) << missing;
  EXPECT_NE(missing.find("cannot open the included file"), std::string::npos) << missing;
  d.write("sets/replication.yaml", "include: ../case.yaml\n");
  EXPECT_NE(error_of(path).find("includes itself"), std::string::npos) << error_of(path);
  d.write("sets/replication.yaml", std::string(kSet) + "pd: {failure: critical_stretch}\n");
  const std::string dup = error_of(path);
  EXPECT_NE(dup.find("replication.yaml:6:"), std::string::npos) << dup;
  EXPECT_NE(dup.find("given twice"), std::string::npos) << dup;
  d.write("sets/replication.yaml", "- a list\n");
  EXPECT_NE(error_of(path).find("must be a map"), std::string::npos) << error_of(path);
}
