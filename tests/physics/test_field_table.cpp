// The field table (analysis/field_table.cpp): what a picture colours by, against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"
#include "pdlee/analysis/field_table.hpp"
#include "pdlee/analysis/metrics.hpp"
#include "pdlee/pd/kernels.hpp"
#include "pdlee/solver/simulation.hpp"

using namespace pdlee;

TEST(FieldTable, PicturesShowAVectorsMagnitudeAndTheStressesVonMises) {
  const std::string yaml = fmt::format(R"({}
target:
  shape: {{type: box, min: [0, 0, 0], max: [3 mm, 3 mm, 3 mm]}}
  spacing: 1 mm
  material: gelcoat
time: {{end: 1 us}}
)",
                                       test::kLaminateMaterials);
  Scenario sc = test::scenario(yaml);
  Simulation sim(sc);
  PdBody& b = sim.body();
  // a displacement and a velocity of known length: (1, 2, 2) and (3, 0, 4) -> 3 and 5
  for (int d = 0; d < 3; ++d) {
    b.u[d][0] = 1e-6 * (d == 0 ? 1 : 2);
    b.v[d][1] = d == 0 ? 3.0 : d == 2 ? 4.0 : 0.0;
  }
  Fields f;
  compute_fields(sim, f);
  const FieldSource src = make_field_source(sim, f, false);
  EXPECT_NEAR(picture_value(*find_field("displacement"), src, 0), 3e-6, 1e-18);
  EXPECT_NEAR(picture_value(*find_field("velocity"), src, 1), 5.0, 1e-12);
  // the tensor by its von Mises stress, from the six components written out here
  for (size_t i = 0; i < b.n; ++i) {
    const double xx = f.stress6[i], yy = f.stress6[b.n + i], zz = f.stress6[2 * b.n + i];
    const double xy = f.stress6[3 * b.n + i], yz = f.stress6[4 * b.n + i], xz = f.stress6[5 * b.n + i];
    const double vm = std::sqrt(0.5 * ((xx - yy) * (xx - yy) + (yy - zz) * (yy - zz) + (zz - xx) * (zz - xx)) +
                                3 * (xy * xy + yz * yz + xz * xz));
    EXPECT_NEAR(picture_value(*find_field("stress"), src, i), vm, 1e-9 * (vm + 1)) << i;
  }
  EXPECT_GT(f.von_mises[0], 0.0);  // (the displaced corner is stressed: the comparison is not 0 = 0)
  EXPECT_EQ(picture_label(*find_field("displacement")), "|displacement| (m)");
  EXPECT_EQ(picture_value(*find_field("damage"), src, 0), f.damage[0]);
}
