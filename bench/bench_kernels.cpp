// Microbenchmarks of each kernel, mostly on a block of about 100k particles (horizon 3 spacings):
//   bonds, tiled (each bond once) and directed (each bond from both ends, the tested reference);
//   the LAMMPS rule; the tiled kernel on the leading-edge shell and on the compat cylinders; the
//   observers of an output step (shell); the short-range contact (forces on a built list, and the
//   list build, i.e. the neighbour search); the DEM-PD contact of a grain pressed into the block.
// Bonds report ns per directed bond per step (LAMMPS peri/pmb: about 20 ns on this machine), the
// observers ns per directed bond; the others ns per particle or per call.
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <omp.h>

#include "pdlee/dem/pd_contact.hpp"
#include "pdlee/pd/body.hpp"
#include "pdlee/pd/contact.hpp"
#include "pdlee/pd/kernels.hpp"
#include "pdlee/scenario/scenario.hpp"

using namespace pdlee;

namespace {

constexpr double kDx = 0.5e-3;

Scenario block(int n, const std::string& pd = "") {
  const double L = n * kDx;
  return load_scenario_text(fmt::format(R"(
materials:
  glass: {{density: 2540, youngs_modulus: 26 GPa, poisson_ratio: 0.25, fracture_energy: 1000}}
  sand: {{density: 2650, youngs_modulus: 90 GPa, poisson_ratio: 0.2}}
target:
  shape: {{type: box, min: [0, 0, 0], max: [{0}, {0}, {0}]}}
  spacing: {1}
  horizon: 3.0001 dx
  material: glass
impactors:
  - {{material: sand, diameter: 4 mm, position: [{2}, {2}, {3}], velocity: [0, 0, -1]}}
{4}
time: {{end: 1e-6}}
)",
                                        L, kDx, 0.5 * L, L + 2.1e-3, pd),
                            "bench");
}

PdBody sheared_block(const Scenario& sc) {
  PdBody b = build_body(sc);
  for (size_t i = 0; i < b.n; ++i) b.u[0][i] = 1e-7 * b.X[1][i];  // small shear, no breaking
  return b;
}

// kIsRate divides by the elapsed seconds, kInvert flips it: seconds per (value) -> ns per item.
benchmark::Counter ns_per(double items, const benchmark::State& state) {
  return benchmark::Counter(items * static_cast<double>(state.iterations()) * 1e-9,
                            benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

template <class Kernel>
void bonds(benchmark::State& state, const std::string& pd, Kernel kernel) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const Scenario sc = block(static_cast<int>(state.range(0)), pd);
  PdBody b = sheared_block(sc);
  kernel(b);  // (untimed: builds the tiles, or the directed kernel's partner list)
  for (auto _ : state) {
    kernel(b);
    benchmark::DoNotOptimize(b.f[0].data());
  }
  state.counters["particles"] = static_cast<double>(b.n);
  state.counters["bonds"] = static_cast<double>(b.bonds());
  state.counters["ns_per_bond_step"] = ns_per(static_cast<double>(b.bonds()), state);
}

void BM_BondForces(benchmark::State& state) {
  bonds(state, "", [](PdBody& b) { bond_forces(b, Compression::Capped); });
}
void BM_BondForcesDirected(benchmark::State& state) {
  bonds(state, "", [](PdBody& b) { bond_forces_directed(b, Compression::Capped); });
}
void BM_BondForcesLammpsRule(benchmark::State& state) {
  bonds(state, "pd: {failure: lammps, compression: elastic}", [](PdBody& b) { bond_forces_lammps(b, true); });
}

// The leading-edge shell of section 5.1 (157k particles, four materials and their interfaces),
// under its own law or another (the plastic law: no bond yields under the small shear, so this is
// the cost of carrying the set).
void blade_bonds(benchmark::State& state, bool plastic) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  Scenario sc = load_scenario(PDLEE_SOURCE_DIR "/scenarios/blade/leading_edge_sand_impact.yaml");
  if (plastic) sc.pd.compression = Compression::Plastic;
  PdBody b = sheared_block(sc);
  ShortRangeContact list(0.9 * b.spacing, ShortRangeContact::lattice_skin(0.9) * b.spacing);
  list.set_bonded_by_kernel(true, b.spacing);
  const BondedContact bonded = list.bonded();
  bond_forces(b, sc.pd.compression, &bonded);  // (untimed: builds the tiles)
  for (auto _ : state) {
    bond_forces(b, sc.pd.compression, &bonded);
    benchmark::DoNotOptimize(b.f[0].data());
  }
  state.counters["particles"] = static_cast<double>(b.n);
  state.counters["ns_per_bond_step"] = ns_per(static_cast<double>(b.bonds()), state);
}
void BM_BondForcesBlade(benchmark::State& state) { blade_bonds(state, false); }
void BM_BondForcesBladePlastic(benchmark::State& state) { blade_bonds(state, true); }

// The observers of an output step (damage, virial stress, bond energy: one pass over the tiles) on
// the leading-edge shell.
void BM_ObserveBonds(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const Scenario sc = load_scenario(PDLEE_SOURCE_DIR "/scenarios/blade/leading_edge_sand_impact.yaml");
  PdBody b = sheared_block(sc);
  bond_forces(b, sc.pd.compression);  // builds the tiles
  std::vector<double> damage, s6, vm;
  for (auto _ : state) benchmark::DoNotOptimize(observe_bonds(b, sc.pd.compression, damage, s6, vm));
  state.counters["ns_per_bond"] = ns_per(static_cast<double>(b.bonds()), state);
}

// The compat cylinders of bench/compare_lammps.sh (3.5k, 26k, 105k particles; range 0 = 0, 1, 2),
// own mode's law: short lattice runs and few chunks (the hardest to share between threads).
void BM_BondForcesCylinder(benchmark::State& state) {
  static const char* kScenario[] = {"lammps_peri_pmb", "lammps_peri_pmb_26k", "lammps_peri_pmb_105k"};
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const Scenario sc =
      load_scenario(fmt::format(PDLEE_SOURCE_DIR "/scenarios/compat/{}.yaml", kScenario[state.range(0)]));
  PdBody b = sheared_block(sc);
  bond_forces(b, Compression::Elastic);  // (untimed: builds the tiles)
  for (auto _ : state) {
    bond_forces(b, Compression::Elastic);
    benchmark::DoNotOptimize(b.f[0].data());
  }
  state.counters["particles"] = static_cast<double>(b.n);
  state.counters["chunks"] = static_cast<double>(b.tiles.chunk_offset.size() - 1);
  state.counters["ns_per_bond_step"] = ns_per(static_cast<double>(b.bonds()), state);
}

// Short-range repulsion on a built list (the per-step cost: the list is valid, no rebuild), with
// the bonded pairs in the list (range 2 = 0: the plastic law's case) or left to the bond kernel (1).
void BM_ShortRangeContact(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  PdBody b = sheared_block(block(static_cast<int>(state.range(0))));
  ShortRangeContact c(0.9 * kDx, ShortRangeContact::lattice_skin(0.9) * kDx);
  c.set_bonded_by_kernel(state.range(2) != 0, kDx);
  c.build(b);
  for (auto _ : state) {
    c.compute(b, 0.0);
    benchmark::DoNotOptimize(b.f[0].data());
  }
  state.counters["candidates_per_particle"] = static_cast<double>(c.candidate_pairs()) / static_cast<double>(b.n);
  state.counters["ns_per_particle"] = ns_per(static_cast<double>(b.n), state);
}

// The neighbour search: one build of the short-range contact list (cell list of the current positions).
void BM_ShortRangeContactBuild(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  PdBody b = sheared_block(block(static_cast<int>(state.range(0))));
  ShortRangeContact c(0.9 * kDx, ShortRangeContact::lattice_skin(0.9) * kDx);
  for (auto _ : state) {
    c.build(b);
    benchmark::DoNotOptimize(c.candidate_pairs());
  }
  state.counters["ns_per_particle"] = ns_per(static_cast<double>(b.n), state);
}

// DEM-PD contact: a 4 mm sand grain pressed 0.1 mm into the top face (Hertz-Mindlin pair law,
// per-grain candidate list, action and reaction).
void BM_SpherePdContact(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const Scenario sc = block(static_cast<int>(state.range(0)));
  PdBody b = sheared_block(sc);
  int sand = 0;
  for (size_t m = 0; m < sc.materials.size(); ++m)
    if (sc.materials[m].name == "sand") sand = static_cast<int>(m);
  SpherePdContact contact(sc, b, {sand});
  const double R = 2e-3, top = state.range(0) * kDx;
  std::vector<Sphere> grain(1);
  grain[0].radius = R;
  grain[0].mass = 2650 * 4.0 / 3.0 * 3.14159265358979 * R * R * R;
  grain[0].inertia = 0.4 * grain[0].mass * R * R;
  grain[0].x = {0.5 * top, 0.5 * top, top + R - 1e-4};
  grain[0].v = {0, 0, -1};
  size_t pairs = 0;
  for (auto _ : state) {
    grain[0].force = grain[0].torque = Vec3{};
    contact.compute(b, grain, 1e-8, 0.0);  // the body at rest: the list stays valid
    pairs = contact.particle_forces().size();
    benchmark::DoNotOptimize(grain[0].force);
  }
  state.counters["particles_touched"] = static_cast<double>(pairs);
  state.counters["ns_per_call"] = ns_per(1.0, state);
}

}  // namespace

BENCHMARK(BM_BondForces)->Args({46, 1})->Args({46, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BondForcesBlade)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BondForcesBladePlastic)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BondForcesCylinder)->ArgsProduct({{0, 1, 2}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ObserveBonds)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BondForcesDirected)->Args({46, 1})->Args({46, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BondForcesLammpsRule)->Args({46, 1})->Args({46, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ShortRangeContact)
    ->Args({46, 1, 0})
    ->Args({46, 2, 0})
    ->Args({46, 1, 1})
    ->Args({46, 2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ShortRangeContactBuild)->Args({46, 1})->Args({46, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SpherePdContact)->Args({46, 1})->Unit(benchmark::kMicrosecond)->UseRealTime();

BENCHMARK_MAIN();
