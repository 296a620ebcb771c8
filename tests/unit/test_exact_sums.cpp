// Exact sums (SimConfig::exact_sums): results that depend on the particles' states and ids
// alone, not on their numbering, chunks, sorting or threads -- what MPI ranks need, since a
// rank holds its particles in an order of its own.
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "rubble/core/fixed_point.hpp"
#include "rubble/core/random.hpp"
#include "rubble/sim/simulation.hpp"
#include "test_support.hpp"

namespace rubble {
namespace {

// The conversion is a fixed function of x that is odd (to_fixed(-x) = -to_fixed(x): a pair's
// reaction is added as -f on one path and as a slot holding -f on the other), exact at the
// unit 2^-80 and accurate to the double's own precision over the range of contact forces.
TEST(FixedPoint, ConversionIsOddExactAndRoundTripsToOneUlp) {
  const CounterRng rng(11);
  for (std::uint64_t k = 0; k < 20000; ++k) {
    double u[4];
    rng.uniform4(k, u);
    // magnitudes from 1e-12 to 1e8 (N, N m, J), both signs
    const double x = (u[0] < 0.5 ? -1.0 : 1.0) * std::pow(10.0, -12.0 + 20.0 * u[1]);
    const Fixed f = to_fixed(x);
    ASSERT_EQ(to_fixed(-x), -f) << x;
    // split and limbs agree
    std::uint64_t lo, hi;
    fixed_limbs(x, lo, hi);
    ASSERT_EQ(from_limbs(lo, hi), f) << x;
    // back to double: within one ulp of x (two roundings of half an ulp: the low half's and
    // the sum's), plus the truncation to 2^-80
    const double back = to_double(f);
    ASSERT_LE(std::fabs(back - x), std::ldexp(std::fabs(x), -52) + 0x1p-80) << x;
  }
  EXPECT_EQ(to_fixed(1.0), Fixed{1} << 80);
  EXPECT_EQ(to_fixed(0x1p-80), Fixed{1});
  EXPECT_EQ(to_fixed(0.75 * 0x1p-80), Fixed{0}); // toward zero
  EXPECT_EQ(to_double(to_fixed(3.25)), 3.25);
  // beyond the range, and NaN, clamp at 2^40
  EXPECT_EQ(to_double(to_fixed(1e300)), 0x1p40);
  EXPECT_EQ(to_double(to_fixed(-1e300)), -0x1p40);
  EXPECT_EQ(std::fabs(to_double(to_fixed(std::nan("")))), 0x1p40);
}

// Sums of the same terms in two orders: the doubles differ (they usually do for 10^4 terms of
// mixed magnitude), the fixed-point sums are the same integer.
TEST(FixedPoint, SumDoesNotDependOnOrder) {
  const CounterRng rng(3);
  std::vector<double> t(10000);
  for (std::size_t k = 0; k < t.size(); ++k) {
    double u[4];
    rng.uniform4(k, u);
    t[k] = (u[0] - 0.5) * std::pow(10.0, -6.0 + 8.0 * u[1]);
  }
  double da = 0, db = 0;
  Fixed fa = 0, fb = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    da += t[k];
    fa += to_fixed(t[k]);
  }
  for (std::size_t k = t.size(); k-- > 0;) {
    db += t[k];
    fb += to_fixed(t[k]);
  }
  EXPECT_NE(da, db); // the double sums depend on the order (else the test shows nothing)
  EXPECT_EQ(fa, fb);
  EXPECT_NEAR(to_double(fa), da, 1e-12 * std::fabs(da) + 1e-12);
}

struct Final {
  std::map<ParticleId, std::array<Vec3, 3>> state; // x, v, w by id
  std::map<ParticleId, double> strain;
  Vec3 paddle_force, paddle_torque;
  double kinetic = 0, elastic = 0, dissipated = 0, wear = 0, drive = 0;
  std::size_t builds = 0;
};

struct Layout {
  bool reversed = false;       // particles added in reverse id order
  std::size_t chunk_size = 2048;
  int sort_every = 10;
  int threads = 1;
  double skin = 0.1e-3;        // the Verlet skin: when lists are built, and which pairs they hold
};

constexpr int kSide = 7, kLayers = 5;
constexpr double kGap = 2.45e-3;

/// 245 spheres of two sizes (0.5-0.6 mm and 1.0-1.2 mm: two grid levels) falling into a box
/// with a paddle (a mesh on a machine part) turning at 30 rad/s through them; friction,
/// rolling friction `rolling`, strain energy, the energy audit and wear on.
Final run(const Layout& lay, bool exact, RollingModel rolling, std::size_t steps) {
  const MaterialTable mats = test::one_material("rock", 5e7, 0.3, 2500.0, 0.4, 0.5, 0.1);
  SimConfig cfg;
  cfg.dt = 2e-6;
  cfg.skin = lay.skin;
  cfg.sort_every = lay.sort_every;
  cfg.chunk_size = lay.chunk_size;
  cfg.rolling = rolling;
  cfg.exact_sums = exact;
  Simulation s(mats, cfg);
  const double side = kSide * kGap;
  s.add_box({0, 0, 0}, {side, side, 1.0}, "rock", {"top"});
  const std::uint32_t part = s.add_part("paddle", {MotionLaw{.kind = MotionKind::Rotation,
                                                             .axis = {0, 0, 1},
                                                             .point = {0.5 * side, 0.5 * side, 0},
                                                             .rate = 30.0}});
  // a vertical blade through the box centre, 0.8 of the side long, 4 mm high
  const double h0 = 0.5e-3, h1 = 4.5e-3, a = 0.4 * side;
  const Vec3 c{0.5 * side, 0.5 * side, 0};
  const Vec3 p0 = c + Vec3{-a, 0, h0}, p1 = c + Vec3{a, 0, h0}, p2 = c + Vec3{a, 0, h1}, p3 = c + Vec3{-a, 0, h1};
  s.add_mesh({{p0, p1, p2}, {p0, p2, p3}}, "rock", part);
  s.enable_strain_energy({0.5});
  s.enable_energy_audit();
  s.enable_wear(1e-9);
  const CounterRng rng(7);
  std::vector<ParticleInit> init;
  for (int iz = 0; iz < kLayers; ++iz)
    for (int iy = 0; iy < kSide; ++iy)
      for (int ix = 0; ix < kSide; ++ix) {
        const auto k = static_cast<std::uint64_t>(init.size());
        double u[4];
        rng.uniform4(k, u);
        ParticleInit p;
        const bool big = u[0] < 0.4;
        p.radius = (big ? 1.0e-3 : 0.5e-3) * (1.0 + 0.2 * u[3]);
        p.position = {(ix + 0.5) * kGap, (iy + 0.5) * kGap, (iz + 0.5) * kGap};
        p.velocity = {0.4 * (u[1] - 0.5), 0.4 * (u[2] - 0.5), -0.5};
        p.id = k + 1;
        init.push_back(p);
      }
  if (lay.reversed)
    for (auto it = init.rbegin(); it != init.rend(); ++it) s.add_particle(*it, "rock");
  else
    for (const auto& p : init) s.add_particle(p, "rock");
  test::ScopedThreads threads(lay.threads);
  s.setup();
  s.run(steps);
  Final f;
  const auto& ps = s.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    f.state[ps.id()[i]] = {ps.x()[i], ps.v()[i], ps.w()[i]};
    f.strain[ps.id()[i]] = s.strain_energy()[i];
  }
  f.paddle_force = s.parts()[part].force;
  f.paddle_torque = s.parts()[part].torque;
  f.drive = s.parts()[part].energy;
  const Diagnostics d = s.diagnostics();
  f.kinetic = d.kinetic;
  f.elastic = d.elastic;
  f.dissipated = s.dissipated();
  for (const auto& w : s.wear()) f.wear += w.volume; // each element's total, summed in element order
  f.builds = s.neighbors().stats().builds;
  return f;
}

/// Number of particles whose position, velocity or spin differ in any bit.
std::size_t differing(const Final& a, const Final& b) {
  std::size_t n = 0;
  for (const auto& [id, sa] : a.state) {
    const auto& sb = b.state.at(id);
    n += (sa[0] != sb[0] || sa[1] != sb[1] || sa[2] != sb[2]) ? 1 : 0;
  }
  return n;
}

class ExactSums : public ::testing::TestWithParam<RollingModel> {};

// The same particles numbered in reverse, cut into chunks of 32 instead of 2048, sorted at
// every list build instead of every tenth, with a skin of 0.25 mm instead of 0.1 mm (lists built
// at other steps, holding other pairs), on 2 threads instead of 1: with exact sums every
// position, velocity, spin, strain energy, the paddle's force, torque and drive work, the
// energies, the audit and the wear are the same bits. Without them the same change moves the
// results (round-off, then the chaos of a granular flow), which shows that the comparison
// sees the order of the sums.
TEST_P(ExactSums, ResultsDoNotDependOnNumberingChunksSortingSkinOrThreads) {
  constexpr std::size_t kSteps = 1500;
  const Layout a{}, b{.reversed = true, .chunk_size = 32, .sort_every = 1, .threads = 2, .skin = 0.25e-3};
  const Final ea = run(a, true, GetParam(), kSteps), eb = run(b, true, GetParam(), kSteps);
  ASSERT_EQ(ea.state.size(), eb.state.size());
  ASSERT_GE(ea.builds, 5u); // the lists were rebuilt (and b sorted) several times
  ASSERT_NE(ea.builds, eb.builds); // at other steps
  EXPECT_EQ(differing(ea, eb), 0u);
  EXPECT_EQ(ea.strain, eb.strain);
  EXPECT_EQ(ea.paddle_force, eb.paddle_force);
  EXPECT_EQ(ea.paddle_torque, eb.paddle_torque);
  EXPECT_EQ(ea.drive, eb.drive);
  EXPECT_EQ(ea.kinetic, eb.kinetic);
  EXPECT_EQ(ea.elastic, eb.elastic);
  EXPECT_EQ(ea.dissipated, eb.dissipated);
  EXPECT_EQ(ea.wear, eb.wear);
  EXPECT_GT(ea.wear, 0.0);       // the paddle met particles
  EXPECT_GT(ea.elastic, 0.0);    // and there are contacts
  const Final da = run(a, false, GetParam(), kSteps), db = run(b, false, GetParam(), kSteps);
  const std::size_t moved = differing(da, db);
  std::printf("[measured] %zu builds; double sums: %zu of %zu particles differ between the layouts\n", ea.builds,
              moved, da.state.size());
  EXPECT_GT(moved, 0u);
  // exact and double sums agree as physics: within the spread that the order alone makes
  EXPECT_NEAR(ea.kinetic, da.kinetic, 0.2 * da.kinetic);
}

INSTANTIATE_TEST_SUITE_P(Rolling, ExactSums,
                         ::testing::Values(RollingModel::None, RollingModel::Epsd, RollingModel::CdtEdem),
                         [](const auto& info) {
                           switch (info.param) {
                           case RollingModel::Epsd: return std::string("epsd");
                           case RollingModel::CdtEdem: return std::string("cdt_edem");
                           default: return std::string("no_rolling");
                           }
                         });

} // namespace
} // namespace rubble
