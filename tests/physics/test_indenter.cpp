// Rigid spherical indenter of LAMMPS's `fix indent` form: force density K (R - r)^2.
#include <gtest/gtest.h>

#include "helpers.hpp"
#include "pdlee/solver/simulation.hpp"

using namespace pdlee;

namespace {
// A glass/epoxy block 6 mm wide, from `bottom` up to y = 0, on a 0.5 mm lattice (elastic bonds),
// and one indenter of R = 1.5 mm, K = 1e17 starting at `center` with `velocity`.
std::string indented_block(const char* bottom, const char* center, const char* velocity, const char* end) {
  return fmt::format(R"({}
target:
  shape: {{type: box, min: [-3 mm, {}, -3 mm], max: [3 mm, 0, 3 mm]}}
  spacing: 0.5 mm
  lattice_origin: [0, 0, 0]
  material: glass_epoxy
indenters:
  - {{center: {}, velocity: {}, radius: 1.5 mm, stiffness: 1e17}}
pd: {{compression: elastic}}
time: {{end: {}}}
)",
                     test::kLaminateMaterials, bottom, center, velocity, end);
}
}  // namespace

TEST(Indenter, ForceOnOneParticleIsKTimesGapSquaredTimesVolume) {
  // one particle (a 1 mm cell at the origin), indenter centre 0.3 mm above it, R = 0.5 mm
  auto yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [-0.5 mm, -0.5 mm, -0.5 mm], max: [0.5 mm, 0.5 mm, 0.5 mm]}}
  spacing: 1 mm
  material: gelcoat
indenters:
  - {{center: [0, 0.3 mm, 0], radius: 0.5 mm, stiffness: 1e17}}
time: {{end: 1 us}}
)",
                          test::kLaminateMaterials);
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  const PdBody& b = sim.body();
  ASSERT_EQ(b.n, 1u);
  const double expect = 1e17 * 0.2e-3 * 0.2e-3 * 1e-9;  // K (R - r)^2 V, pushed along -y (away from the centre)
  EXPECT_NEAR(b.f[1][0] / -expect, 1.0, 1e-12);
  EXPECT_NEAR(sim.indenter_forces()[0].y / expect, 1.0, 1e-12);  // reaction on the indenter, +y
  EXPECT_EQ(b.f[0][0], 0.0);
  EXPECT_NEAR(sim.indenter_energy() / (1e17 * std::pow(0.2e-3, 3) / 3 * 1e-9), 1.0, 1e-12);
}

TEST(Indenter, MovingIndenterEnergyBalanceAndMomentum) {
  // A 6 mm block struck by a 1.5 mm indenter moving at -20 m/s: the work the indenter does equals
  // the change of the body's energy (kinetic + bonds + springs), and the body's momentum equals the
  // impulse of the indenter force.
  Scenario sc = test::scenario(indented_block("-6 mm", "[0, 1.55 mm, 0]", "[0, -20 m/s, 0]", "20 us"));
  Simulation sim(sc);
  const PdBody& b = sim.body();
  double impulse = 0, fprev = 0, peak = 0;
  for (long s = 0; s < sim.time_step().steps; ++s) {
    sim.step();
    const double f = -sim.indenter_forces()[0].y;  // force on the body
    impulse += 0.5 * sim.time_step().dt * (fprev + f);
    fprev = f;
    peak = std::max(peak, std::abs(f));
  }
  ASSERT_GT(peak, 0.0);
  double py = 0;
  for (size_t i = 0; i < b.n; ++i) py += b.mass[i] * b.v[1][i];
  EXPECT_NEAR(py / impulse, 1.0, 1e-9);
  const Energies e = sim.energies();
  EXPECT_GT(sim.external_work(), 0.0);
  std::printf("indenter: peak force %.4g N, work %.4g J, balance error %.3g, momentum/impulse - 1 = %.3g\n", peak,
              sim.external_work(), (e.total() - sim.external_work()) / sim.external_work(), py / impulse - 1);
  EXPECT_NEAR((e.total() - sim.external_work()) / sim.external_work(), 0.0, 0.01);
}

TEST(Indenter, NearListGivesTheFullScansForces) {
  // The indenter sums only over the particles near it, rescanning the body when it or they may have
  // moved a spacing. An indenter ploughing fast and obliquely through a block (many rescans, and
  // particles flung ahead of it): at every step its force and energy equal the sums over all
  // particles of the body's state (a particle left out would change them by its whole share).
  Scenario sc = test::scenario(indented_block("-3 mm", "[-2 mm, 1.2 mm, 0.5 mm]", "[400 m/s, -300 m/s, 0]", "10 us"));
  Simulation sim(sc);
  const PdBody& b = sim.body();
  const auto& in = sc.indenters[0];
  long touching = 0;
  for (long s = 0; s < sim.time_step().steps; ++s) {
    sim.step();
    const Vec3 c = in.center + sim.system().time * in.velocity;
    Vec3 on_body;
    double energy = 0;
    for (size_t i = 0; i < b.n; ++i) {
      const Vec3 d = b.position(i) - c;
      const double r = norm(d);
      if (r >= in.radius || r == 0) continue;
      const double gap = in.radius - r;
      on_body += (in.stiffness * gap * gap * b.volume[i] / r) * d;
      energy += in.stiffness * gap * gap * gap / 3.0 * b.volume[i];
    }
    const Vec3 f = sim.indenter_forces()[0];
    const double scale = norm(on_body);
    if (scale == 0) {
      EXPECT_EQ(norm(f), 0.0) << "step " << s;
      continue;
    }
    ++touching;
    EXPECT_LT(norm(f + on_body) / scale, 1e-12) << "step " << s;
    EXPECT_NEAR(sim.indenter_energy() / energy, 1.0, 1e-12) << "step " << s;
  }
  EXPECT_GT(touching, 20);
  // the list was rebuilt many times, and yet far fewer times than there were steps
  EXPECT_GT(sim.indenter_scans(), 5u);
  EXPECT_LT(sim.indenter_scans(), static_cast<size_t>(sim.time_step().steps) / 2);
  std::printf("indenter near list: %zu scans in %ld steps, %ld touching\n", sim.indenter_scans(), sim.time_step().steps,
              touching);
}
