// Microbenchmark of the PD bond kernel: a block of about 100k particles, horizon 3 spacings.
// Reports ns per directed bond per step (LAMMPS peri/pmb: about 20 ns on this machine).
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <omp.h>

#include "pdlee/pd/body.hpp"
#include "pdlee/pd/kernels.hpp"
#include "pdlee/scenario/scenario.hpp"

using namespace pdlee;

static Scenario block(int n) {
  const double dx = 0.5e-3, L = n * dx;
  return load_scenario_text(fmt::format(R"(
materials: {{glass: {{density: 2540, youngs_modulus: 26 GPa, poisson_ratio: 0.25, fracture_energy: 1000}}}}
target:
  shape: {{type: box, min: [0, 0, 0], max: [{0}, {0}, {0}]}}
  spacing: {1}
  horizon: 3.0001 dx
  material: glass
time: {{end: 1e-6}}
)", L, dx), "bench");
}

static void BM_BondForces(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  Scenario sc = block(static_cast<int>(state.range(0)));
  PdBody b = build_body(sc);
  for (size_t i = 0; i < b.n; ++i) b.u[0][i] = 1e-7 * b.X[1][i];  // small shear, no breaking
  for (auto _ : state) {
    bond_forces(b, Compression::Capped);
    benchmark::DoNotOptimize(b.f[0].data());
  }
  state.counters["particles"] = static_cast<double>(b.n);
  state.counters["bonds"] = static_cast<double>(b.bonds());
  // kIsRate divides by the elapsed seconds, kInvert flips it: seconds per (value) -> ns per bond-step.
  state.counters["ns_per_bond_step"] = benchmark::Counter(static_cast<double>(b.bonds()) * static_cast<double>(state.iterations()) * 1e-9,
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BondForces)->Args({46, 1})->Args({46, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
