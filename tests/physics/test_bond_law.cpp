// The bond laws of pd/bond_law.hpp in isolation: energy against the integral of the force, the
// lane (AVX-512) forms against the scalar forms bit for bit, the failure rules and the plastic set.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <random>

#include "pdlee/pd/bond_law.hpp"

// GCC 12's avx512fintrin.h leaves the pass-through operand of _mm512_max_pd/_mm512_min_pd
// undefined on purpose, which -Wmaybe-uninitialized reports once the lanes are inspected here.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace pdlee {
namespace {

// Composite Simpson integral of f over [a, b] with n (even) intervals.
template <class F>
double simpson(F&& f, double a, double b, int n) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int k = 1; k < n; ++k) sum += (k % 2 ? 4.0 : 2.0) * f(a + k * h);
  return sum * h / 3.0;
}

template <class Law>
void expect_energy_is_integral(double ys) {
  for (double s : {-6e-3, -2.5e-3, -1e-3, -1e-4, 0.0, 3e-4, 2e-3, 7e-3}) {
    // the integrand has a kink at s_yc: integrate each smooth piece separately
    auto f = [&](double t) { return Law::force_stretch(t, ys); };
    const double lo = std::min(0.0, s), hi = std::max(0.0, s);
    double integral = 0;
    if (ys > lo && ys < hi)
      integral = simpson(f, lo, ys, 2000) + simpson(f, ys, hi, 2000);
    else
      integral = simpson(f, lo, hi, 2000);
    if (s < 0) integral = -integral;
    EXPECT_NEAR(Law::energy(s, ys), integral, 1e-12 * std::max(1e-6, std::abs(integral))) << "s = " << s;
  }
}

TEST(BondLaw, EnergyIsTheIntegralOfTheForceStretch) {
  // elastic: s^2 / 2; capped: the plateau below s_yc = -1e-3 stores s_yc (s - s_yc) more (Eq. 6)
  expect_energy_is_integral<ElasticBond>(-1e-3);
  expect_energy_is_integral<CappedBond>(-1e-3);
  expect_energy_is_integral<CappedBond>(-2.5e-3);
  EXPECT_DOUBLE_EQ(CappedBond::energy(-3e-3, -1e-3), 0.5e-6 + 2e-6);  // closed form: y^2/2 + y (s - y)
  EXPECT_DOUBLE_EQ(CappedBond::force_stretch(-3e-3, -1e-3), -1e-3);
  EXPECT_DOUBLE_EQ(CappedBond::force_stretch(2e-3, -1e-3), 2e-3);
}

TEST(BondLaw, FailureRulesBreakPastTheThresholdOnly) {
  EXPECT_TRUE(ElasticBond::breaks(1.0000001e-3, 1e-3));
  EXPECT_FALSE(ElasticBond::breaks(1e-3, 1e-3));                        // s > s_c, not >=
  EXPECT_DOUBLE_EQ(ElasticBond::released_stretch(1.3e-3, 1e-3), 1e-3);  // own rule: what it held at s_c
  EXPECT_TRUE(LammpsBond::breaks(2e-3, 1.5e-3, 3e-3));                  // against min(s0_i, s0_j)
  EXPECT_FALSE(LammpsBond::breaks(2e-3, 2.5e-3, 3e-3));
  EXPECT_DOUBLE_EQ(LammpsBond::released_stretch(1.3e-3, 1e-3), 1.3e-3);  // LAMMPS: at its stretch
  EXPECT_DOUBLE_EQ(LammpsBond::next_s0(5e-4, 0.25, -2e-3), 1e-3);
  static_assert(ElasticBond::breaks_before_acting && !LammpsBond::breaks_before_acting);
  // 1/2 c s_b^2 |xi| V V w, half of it per end
  EXPECT_DOUBLE_EQ(half_released_energy(2.0, 3.0, 5.0, 0.5, 7.0), 0.25 * 2 * 9 * 5 * 0.5 * 7);
  EXPECT_DOUBLE_EQ(half_bond_energy(2.0, 0.5, 3.0, 5.0), 0.5 * 5 * 2 * 0.5 * 3);
  EXPECT_DOUBLE_EQ(bond_force_magnitude(2.0, 3.0, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(LinearRepulsion::force_magnitude(4.0, 1.0, 0.75), 1.0);
  EXPECT_DOUBLE_EQ(LinearRepulsion::energy(4.0, 1.0, 0.75), 0.125);
}

TEST(PlasticBond, YieldHoldsTheElasticStretchAtTheYieldStretchAndBooksItsWork) {
  const double ys = -1e-3;
  double sp = 0, work = 0;
  // loading to s = -4e-3 in steps: the elastic part stops at s_yc, the set takes the rest
  for (int k = 1; k <= 40; ++k) {
    const double s = -1e-4 * k;
    const auto y = PlasticBond::yield(s, sp, ys);
    EXPECT_EQ(y.sp, round_to_float(y.sp)) << "the set is a float value";
    EXPECT_EQ(y.elastic, s - y.sp);
    EXPECT_GE(y.elastic, ys - 1e-9) << s;
    EXPECT_GE(y.work, 0.0);
    sp = y.sp;
    work += y.work;
  }
  EXPECT_NEAR(sp, -3e-3, 1e-9);
  EXPECT_NEAR(work, 1e-3 * 3e-3, 1e-12);  // |s_yc| |s_p| per unit c: the plateau's work
  // unloading is elastic about the set: no further work, the set stays
  const auto y = PlasticBond::yield(0.0, sp, ys);
  EXPECT_NEAR(y.elastic, 3e-3, 1e-9);
  EXPECT_EQ(y.sp, sp);
  EXPECT_EQ(y.work, 0.0);
}

TEST(BondLaw, WithBondLawMapsEachCompressionChoiceToItsType) {
  EXPECT_TRUE(with_bond_law(Compression::Elastic, [](auto l) { return std::is_same_v<decltype(l), ElasticBond>; }));
  EXPECT_TRUE(with_bond_law(Compression::Capped, [](auto l) { return std::is_same_v<decltype(l), CappedBond>; }));
  EXPECT_TRUE(with_bond_law(Compression::Plastic, [](auto l) { return std::is_same_v<decltype(l), PlasticBond>; }));
}

#ifdef PDLEE_LANES
std::array<double, 8> lanes_of(Lanes v) {
  std::array<double, 8> a;
  _mm512_storeu_pd(a.data(), v.v);
  return a;
}
Lanes lanes_from(const std::array<double, 8>& a) { return Lanes(_mm512_loadu_pd(a.data())); }
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The tiles and the rows must compute one law: each lane of the vector form equals the scalar
// form to the bit (the one exception, the repulsion energy, is summed in two orders on purpose).
template <class Law>
void expect_lanes_match_scalar(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> st(-8e-3, 8e-3), pos(0.1, 3.0);
  for (int rep = 0; rep < 200; ++rep) {
    std::array<double, 8> s, ys, cvv, w, r0;
    for (int t = 0; t < 8; ++t) {
      s[t] = st(rng);
      ys[t] = -std::abs(st(rng));
      cvv[t] = pos(rng);
      w[t] = pos(rng);
      r0[t] = pos(rng);
    }
    const auto sf = lanes_of(Law::force_stretch(lanes_from(s), lanes_from(ys)));
    const auto g = lanes_of(Law::energy(lanes_from(s), lanes_from(ys)));
    const auto fm = lanes_of(bond_force_magnitude(lanes_from(cvv), lanes_from(sf), lanes_from(w)));
    const auto he = lanes_of(half_bond_energy(lanes_from(cvv), lanes_from(w), lanes_from(g), lanes_from(r0)));
    LaneMask brk = 0;
    if constexpr (Law::breaks_before_acting)
      brk = Law::breaks(lanes_from(s), lanes_from(ys));
    else
      brk = Law::breaks(lanes_from(s), lanes_from(ys), lanes_from(r0));
    for (int t = 0; t < 8; ++t) {
      EXPECT_TRUE(same_bits(sf[t], Law::force_stretch(s[t], ys[t])));
      EXPECT_TRUE(same_bits(g[t], Law::energy(s[t], ys[t])));
      EXPECT_TRUE(same_bits(fm[t], bond_force_magnitude(cvv[t], sf[t], w[t])));
      EXPECT_TRUE(same_bits(he[t], half_bond_energy(cvv[t], w[t], g[t], r0[t])));
      if constexpr (Law::breaks_before_acting)
        EXPECT_EQ(((brk >> t) & 1) != 0, Law::breaks(s[t], ys[t]));
      else
        EXPECT_EQ(((brk >> t) & 1) != 0, Law::breaks(s[t], ys[t], r0[t]));
      const double k = cvv[t], d0 = r0[t], r = w[t];
      EXPECT_TRUE(same_bits(lanes_of(LinearRepulsion::force_magnitude(Lanes(k), Lanes(d0), Lanes(r)))[t],
                            LinearRepulsion::force_magnitude(k, d0, r)));
      EXPECT_NEAR(lanes_of(LinearRepulsion::energy(Lanes(k), Lanes(d0), Lanes(r)))[t],
                  LinearRepulsion::energy(k, d0, r), 1e-15 * LinearRepulsion::energy(k, d0, r));
    }
  }
}

TEST(BondLaw, LanesGiveTheScalarFormsBitsForEveryLaw) {
  std::mt19937_64 rng(42);
  expect_lanes_match_scalar<ElasticBond>(rng);
  expect_lanes_match_scalar<CappedBond>(rng);
  expect_lanes_match_scalar<LammpsBond>(rng);
  expect_lanes_match_scalar<PlasticBond>(rng);
}

// The plastic law's yield (its set, elastic stretch and work) in the tiles is the rows', to the bit.
TEST(BondLaw, LanesGiveTheScalarYieldsBits) {
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> st(-8e-3, 8e-3);
  size_t moved = 0;
  for (int rep = 0; rep < 200; ++rep) {
    std::array<double, 8> s, sp, ys;
    for (int t = 0; t < 8; ++t) {
      s[t] = st(rng);
      sp[t] = round_to_float(-std::abs(st(rng)));
      ys[t] = -std::abs(st(rng));
    }
    const auto v = PlasticBond::yield(lanes_from(s), lanes_from(sp), lanes_from(ys));
    for (int t = 0; t < 8; ++t) {
      const auto y = PlasticBond::yield(s[t], sp[t], ys[t]);
      EXPECT_TRUE(same_bits(lanes_of(v.sp)[t], y.sp));
      EXPECT_TRUE(same_bits(lanes_of(v.elastic)[t], y.elastic));
      EXPECT_TRUE(same_bits(lanes_of(v.work)[t], y.work));
      moved += y.sp != sp[t];
    }
  }
  EXPECT_GT(moved, 100u) << "sets moved";
}
#endif

}  // namespace
}  // namespace pdlee
