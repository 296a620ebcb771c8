// Simulation-level unit tests: contact history across sorted rebuilds and run-time removal,
// diagnostics against closed forms, and the forces after setup() (BUG, skipped).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "rubble/io/binary_io.hpp"

#include "rubble/core/random.hpp"
#include "rubble/sim/simulation.hpp"
#include "test_support.hpp"

namespace rubble {
namespace {

using StateById = std::map<ParticleId, std::array<Vec3, 3>>; // x, v, w

StateById state_by_id(const Simulation& s) {
  StateById out;
  const auto& ps = s.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) out[ps.id()[i]] = {ps.x()[i], ps.v()[i], ps.w()[i]};
  return out;
}

/// The largest differences of position, velocity and spin between two runs' particles (by
/// id), and the largest speed and spin of the first.
struct Differences {
  double dx = 0, dv = 0, dw = 0, vmax = 0, wmax = 0;
};
Differences differences(const StateById& a, const StateById& b) {
  Differences d;
  for (const auto& [id, sa] : a) {
    const auto& sb = b.at(id);
    d.dx = std::max(d.dx, norm(sa[0] - sb[0]));
    d.dv = std::max(d.dv, norm(sa[1] - sb[1]));
    d.dw = std::max(d.dw, norm(sa[2] - sb[2]));
    d.vmax = std::max(d.vmax, norm(sa[1]));
    d.wmax = std::max(d.wmax, norm(sa[2]));
  }
  return d;
}

/// Side of the box of add_pile() [m].
constexpr double kPileSide = 6 * 2.1e-3;

/// 144 polydisperse spheres (r = 0.6-1.0 mm, ids 1-144) in a loose 6 x 6 x 4 lattice, moving
/// down at 0.5 m/s with some sideways scatter, in a box of material "rock" open at the top.
void add_pile(Simulation& s) {
  constexpr double kRmin = 0.6e-3, kRmax = 1e-3, kGap = 2.1e-3;
  constexpr int kN = 6;
  s.add_box({0, 0, 0}, {kN * kGap, kN * kGap, 1.0}, "rock", {"top"});
  const CounterRng rng(5);
  std::uint64_t k = 0;
  for (int iz = 0; iz < 4; ++iz)
    for (int iy = 0; iy < kN; ++iy)
      for (int ix = 0; ix < kN; ++ix, ++k) {
        double u[4];
        rng.uniform4(k, u);
        ParticleInit p;
        p.radius = kRmin + (kRmax - kRmin) * u[0];
        p.position = {(ix + 0.5) * kGap, (iy + 0.5) * kGap, (iz + 0.5) * kGap};
        p.velocity = {0.5 * (u[1] - 0.5), 0.5 * (u[2] - 0.5), -0.5};
        s.add_particle(p, "rock");
      }
}

/// The pile of add_pile() in a simulation: friction 0.5, e = 0.3, skin 0.05 mm (a rebuild
/// every ~10 steps), chunk_size 64 (three chunks: cross-chunk slots), set up.
Simulation pile(int sort_every, RollingModel rolling) {
  const MaterialTable t = test::one_material("rock", 5e7, 0.3, 2500.0, 0.3, 0.5, 0.1);
  SimConfig cfg;
  cfg.dt = 4e-6;
  cfg.skin = 0.05e-3;
  cfg.sort_every = sort_every;
  cfg.chunk_size = 64;
  cfg.rolling = rolling;
  Simulation s(t, cfg);
  add_pile(s);
  s.setup();
  return s;
}

/// 144 polydisperse spheres (r = 0.6-1.0 mm) dropped at 0.5 m/s from a loose lattice into a
/// box (pile()).
StateById drop(int sort_every, RollingModel rolling, std::size_t steps, std::size_t* builds) {
  Simulation s = pile(sort_every, rolling);
  s.run(steps);
  const StateById out = state_by_id(s);
  *builds = s.neighbors().stats().builds;
  return out;
}

/// The dropped pile (pile(), a sort at every build) with the given rolling friction, advanced
/// by `run` (with a progress call every `every` steps if > 0) or by single steps.
struct PileRun {
  StateById state;
  std::size_t builds;
  Diagnostics diag;
};
PileRun pile_run(bool single_steps, std::size_t every, RollingModel rolling) {
  Simulation s = pile(1, rolling);
  constexpr std::size_t kSteps = 1000;
  std::size_t calls = 0;
  if (single_steps)
    for (std::size_t k = 0; k < kSteps; ++k) s.step();
  else if (every > 0)
    s.run(kSteps, [&](std::size_t) { ++calls; }, every);
  else
    s.run(kSteps);
  if (every > 0) { // and one at the end
    EXPECT_EQ(calls, (kSteps + every - 1) / every);
  }
  return {state_by_id(s), s.neighbors().stats().builds, s.diagnostics()};
}

// Simulation::run makes the second half kick of one step and the first half kick and drift of
// the next one pass over the particles. Each particle gets the same operations in the same
// order, so 1000 steps of run() must give the bits of 1000 step() calls: positions, velocities,
// spins, the list builds that the displacement check orders (ASSERTed >= 40; a displacement
// lost in the fused pass delays a build and changes the sums' order, which this frictional
// pile amplifies to 1e-12 relative or more within 100 steps, see HistoryAcrossSort) and the
// energies. Progress calls every 7 steps end those steps at a full step; they must not change
// the bits either. Exact equality is the right tolerance: nothing is reassociated.
TEST(Run, FusedKickAndDriftAreBitwiseTheSingleSteps) {
  for (const RollingModel rolling : {RollingModel::CdtEdem, RollingModel::Epsd}) {
    const PileRun one = pile_run(true, 0, rolling);
    const double wmax = differences(one.state, one.state).wmax;
    std::printf("[measured] %s: %zu builds, max spin %.1f rad/s\n", rolling == RollingModel::Epsd ? "epsd" : "cdt_edem",
                one.builds, wmax);
    ASSERT_GE(one.builds, 40u);
    ASSERT_GT(wmax, 10.0); // contacts with friction have spun the spheres up: the springs matter
    for (const std::size_t every : {std::size_t{0}, std::size_t{7}}) {
      const PileRun fused = pile_run(false, every, rolling);
      EXPECT_EQ(fused.builds, one.builds);
      ASSERT_EQ(fused.state.size(), one.state.size());
      std::size_t differ = 0;
      for (const auto& [id, a] : one.state) {
        const auto& b = fused.state.at(id);
        for (int q = 0; q < 3; ++q)
          if (!(a[q] == b[q])) ++differ;
      }
      EXPECT_EQ(differ, 0u) << "every = " << every;
      EXPECT_EQ(fused.diag.kinetic, one.diag.kinetic);
      EXPECT_EQ(fused.diag.elastic, one.diag.elastic);
    }
  }
}

class HistoryAcrossSort : public ::testing::TestWithParam<RollingModel> {};

// A spatial sort at every list build (sort_every = 1) against no sorting at all: the
// contact history (tangential spring, EPSD rolling spring) must follow each pair through the
// reordering, including pairs whose owner changes (the vectors then flip sign). The two runs
// differ only in summation order, i.e. by round-off, which this frictional pile amplifies by
// ~10x per 50 steps; after 1000 steps (~90 rebuilds, ~60 of them with contacts) the measured
// difference is 1e-13 of the largest velocity and spin. A history lost or flipped wrongly at
// one rebuild gives differences of order 1e-1 (measured with the sign-flip bug fixed in
// d949d97). Tolerance 1e-9 relative.
TEST_P(HistoryAcrossSort, SortedAndUnsortedRunsAgree) {
  std::size_t builds_a = 0, builds_b = 0;
  const StateById a = drop(1, GetParam(), 1000, &builds_a);
  const StateById b = drop(0, GetParam(), 1000, &builds_b);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GE(builds_a, 50u);
  const auto [dx, dv, dw, vmax, wmax] = differences(a, b);
  std::printf("[measured] %zu builds: max |dx| = %.2e m, |dv|/vmax = %.2e, |dw|/wmax = %.2e\n", builds_a, dx,
              dv / vmax, dw / wmax);
  ASSERT_GT(wmax, 10.0); // friction has spun the spheres up: the history matters
  EXPECT_LT(dx, 1e-9 * 0.6e-3);
  EXPECT_LT(dv, 1e-9 * vmax);
  EXPECT_LT(dw, 1e-9 * wmax);
}

INSTANTIATE_TEST_SUITE_P(Rebuilds, HistoryAcrossSort, ::testing::Values(RollingModel::None, RollingModel::Epsd),
                         [](const auto& info) {
                           return std::string(info.param == RollingModel::Epsd ? "epsd" : "no_rolling");
                         });

// A sphere held on an incline by static friction (and kept from rolling by an EPSD rolling
// spring, mu_r = 1) keeps its tangential and rolling springs when the store is compacted
// (another particle removed) or grown (one added) at run time, with a sort at every rebuild.
// If the tangential spring were reset, the sphere would slip by about F_t / S_t =
// m g sin(theta) / S_t (computed below, ~4e-7 m) before it sticks again; the test allows 1 %
// of that.
TEST(HistoryAtRunTime, SurvivesRemovalAndAddition) {
  const double theta = std::atan(0.3); // mu_s = 0.5
  const double kE = 1e8, kNu = 0.3, kRho = 2500, kR = 5e-3, kG = 9.81;
  MaterialTable t = test::one_material("rock", kE, kNu, kRho, 0.3, 0.5, 1.0);
  SimConfig cfg;
  cfg.dt = 1e-5;
  cfg.rolling = RollingModel::Epsd;
  cfg.gravity = {kG * std::sin(theta), 0, -kG * std::cos(theta)};
  cfg.skin = 0.5e-3;
  cfg.sort_every = 1;
  Simulation s(t, cfg);
  s.add_plane({0, 0, 0}, {0, 0, 1}, "rock");
  const double e_star = test::hertz_e_star(kE, kNu, kE, kNu);
  const double m = test::sphere_mass(kRho, kR);
  const double delta = std::pow(m * kG * std::cos(theta) / (4.0 / 3.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
  ParticleInit p;
  p.radius = kR;
  p.position = {0, 0, kR - delta};
  s.add_particle(p, "rock"); // id 1: the resting sphere
  // ids 2 and 3: a pair 0.1 mm apart (a list pair, so that the EPSD wall history
  // is carried: see NeighborListBug.WallRollingHistoryKeptWithoutParticlePairs),
  // id 4 alone; all three fall freely far above, forcing rebuilds and sorts
  p.position = {0.1, 0.05, 0.5};
  s.add_particle(p, "rock");
  p.position = {0.1 + 2 * kR + 1e-4, 0.05, 0.5};
  s.add_particle(p, "rock");
  p.position = {0.3, 0.05, 0.5};
  s.add_particle(p, "rock");
  s.setup();
  s.run(10000); // 0.1 s: the start-up transient has decayed
  auto pos = [&] { return s.particles().x()[test::index_of(s.particles(), 1)]; };
  const Vec3 x0 = pos();
  const std::size_t builds0 = s.neighbors().stats().builds;
  s.remove_particle(test::index_of(s.particles(), 4));
  s.run(2000);
  p.position = {0.3, 0.2, 0.4};
  s.add_particle(p, "rock");
  s.run(2000);
  EXPECT_GE(s.neighbors().stats().builds - builds0, 20u); // many rebuilds (and sorts) in between
  const double moved = norm(pos() - x0);
  const double g_star = 1.0 / (2 * 2 * (2 - kNu) * (1 + kNu) / kE);
  const double slip_if_reset = m * kG * std::sin(theta) / (8 * g_star * std::sqrt(kR * delta));
  std::printf("[measured] resting sphere moved %.3e m (a spring reset would slip ~%.3e m)\n", moved, slip_if_reset);
  EXPECT_EQ(s.particles().size(), 4u); // 1, 2, 3 and 5
  EXPECT_EQ(test::index_of(s.particles(), 4), static_cast<Index>(-1));
  EXPECT_LT(moved, 0.01 * slip_if_reset);
}

/// Counts the touching pairs and floor contacts (element 4 of add_box: z = 0) of the last
/// step, and those of them the lists do not hold.
void count_unlisted(const Simulation& s, std::size_t& touching, std::size_t& missing) {
  const auto& ps = s.particles();
  const auto& nl = s.neighbors();
  const std::size_t n = ps.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double cut = ps.radius()[i] + ps.radius()[j];
      if (norm2(ps.x()[i] - ps.x()[j]) >= cut * cut) continue;
      ++touching;
      bool listed = false;
      for (Index k = nl.begin()[i]; k < nl.begin()[i + 1] && !listed; ++k) listed = nl.partner()[k] == j;
      for (Index k = nl.begin()[j]; k < nl.begin()[j + 1] && !listed; ++k) listed = nl.partner()[k] == i;
      missing += !listed;
    }
  for (std::size_t i = 0; i < n; ++i) {
    if (ps.x()[i].z >= ps.radius()[i]) continue;
    bool listed = false;
    for (Index k = nl.wall_begin()[i]; k < nl.wall_begin()[i + 1] && !listed; ++k) listed = nl.wall_element()[k] == 4;
    missing += !listed;
  }
}

/// Removes two particles and adds three above the pile every 7th step, and checks before
/// each change that every touching pair and every wall contact is in the lists.
class ComeAndGo : public StepHook {
public:
  explicit ComeAndGo(double side) : side_(side) {}
  void after_step(Simulation& s) override {
    count_unlisted(s, touching, missing);
    const auto& ps = s.particles();
    const std::size_t n = ps.size();
    if (++step_ % 7 != 0) return;
    // by rank of id, so that both runs remove the same particles whatever their order
    std::vector<std::pair<ParticleId, Index>> by_id(n);
    for (std::size_t i = 0; i < n; ++i) by_id[i] = {ps.id()[i], static_cast<Index>(i)};
    std::sort(by_id.begin(), by_id.end());
    for (int q = 0; q < 2; ++q)
      s.remove_particle(by_id[static_cast<std::size_t>(rng_.uniform(ctr_++) * static_cast<double>(n))].second);
    for (int q = 0; q < 3; ++q) {
      ParticleInit p;
      for (;;) { // a free spot above the pile
        double u[4];
        rng_.uniform4(ctr_++, u);
        p.radius = 0.6e-3 + 0.4e-3 * u[3];
        p.position = {p.radius + (side_ - 2 * p.radius) * u[0], p.radius + (side_ - 2 * p.radius) * u[1],
                      0.012 + 0.006 * u[2]};
        bool free = true;
        for (std::size_t i = 0; i < ps.size() && free; ++i) {
          const double cut = ps.radius()[i] + p.radius;
          free = norm2(ps.x()[i] - p.position) >= cut * cut;
        }
        if (free) break;
      }
      p.velocity = {0, 0, -0.5};
      p.id = next_id_++;
      s.add_particle(p, "rock");
    }
  }
  std::size_t touching = 0, missing = 0;

private:
  double side_;
  std::size_t step_ = 0;
  CounterRng rng_{9};
  std::uint64_t ctr_ = 0;
  ParticleId next_id_ = 1000;
};

/// The pile of drop() with particles coming and going, the lists updated or rebuilt.
StateById come_and_go(bool updates, std::size_t steps, std::size_t* builds, std::size_t* updates_done,
                      std::size_t* missing, std::size_t* touching) {
  const MaterialTable t = test::one_material("rock", 5e7, 0.3, 2500.0, 0.3, 0.5, 0.1);
  SimConfig cfg;
  cfg.dt = 4e-6;
  cfg.skin = 0.05e-3;
  cfg.chunk_size = 64;
  cfg.rolling = RollingModel::Epsd;
  cfg.list_updates = updates;
  cfg.gravity = {0, 0, -100}; // packs the pile within the run: lasting contacts and springs
  Simulation s(t, cfg);
  add_pile(s);
  ComeAndGo hook(kPileSide);
  s.set_step_hook(&hook);
  s.setup();
  s.run(steps);
  const StateById out = state_by_id(s);
  *builds = s.neighbors().stats().builds;
  *updates_done = s.neighbors().stats().updates;
  *missing = hook.missing;
  *touching = hook.touching;
  return out;
}

// Issue 11, item 2: particles removed and added every 7th step update the lists instead of
// rebuilding them. Every touching pair and floor contact must be listed at every step
// (exact), and the run must agree with the same run that rebuilds at every change: both
// lists are exact, so the runs differ by summation order only, which this pile amplifies to
// about 1e-13 in 1000 steps (HistoryAcrossSort); a contact missed, or a history lost or
// misplaced at an update, differs by order 1e-1. Tolerance 1e-9 relative, as there.
TEST(ListUpdates, ParticlesThatComeAndGoKeepTheRunOfFullRebuilds) {
  test::ScopedThreads threads(1);
  std::size_t b_up = 0, b_full = 0, u_up = 0, u_full = 0, miss_up = 0, miss_full = 0, touch = 0, touch_full = 0;
  const StateById a = come_and_go(true, 2000, &b_up, &u_up, &miss_up, &touch);
  const StateById b = come_and_go(false, 2000, &b_full, &u_full, &miss_full, &touch_full);
  std::printf("[measured] updates: %zu builds + %zu updates; rebuilds: %zu builds; %zu touching pairs seen\n", b_up,
              u_up, b_full, touch);
  EXPECT_EQ(miss_up, 0u);
  EXPECT_EQ(miss_full, 0u);
  EXPECT_GT(touch, 10000u); // contacts throughout (measured 13,132 pair-steps)
  EXPECT_GE(u_up, 285u);    // every change (2000 / 7) is an update
  EXPECT_EQ(u_full, 0u);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 144u + 285u); // 144 + 285 x (3 - 2), more where a particle was drawn twice
  const auto [dx, dv, dw, vmax, wmax] = differences(a, b);
  std::printf("[measured] max |dx| = %.2e m, |dv|/vmax = %.2e, |dw|/wmax = %.2e\n", dx, dv / vmax, dw / wmax);
  ASSERT_GT(wmax, 10.0);
  EXPECT_LT(dx, 1e-9 * 0.6e-3);
  EXPECT_LT(dv, 1e-9 * vmax);
  EXPECT_LT(dw, 1e-9 * wmax);
}

/// Checks after every step that every touching pair and floor contact is listed.
class ListedCheck : public StepHook {
public:
  void after_step(Simulation& s) override { count_unlisted(s, touching, missing); }
  std::size_t touching = 0, missing = 0;
};

/// A bed struck by projectiles: 144 spheres of 1 mm resting on the floor of a box, 2.6 mm
/// apart, and six more rolling in at 2 m/s along x, at heights that make them hit the bed's
/// spheres off centre; skin 0.1 mm (a particle at 2 m/s crosses half of it in 6 steps). A few
/// fast particles among many at rest: the case partial builds are for.
MaterialTable struck_bed_materials() { return test::one_material("rock", 5e7, 0.3, 2500.0, 0.3, 0.5, 0.1); }
SimConfig struck_bed_config(bool partial) {
  SimConfig cfg;
  cfg.dt = 4e-6;
  cfg.skin = 0.1e-3;
  cfg.chunk_size = 64;
  cfg.rolling = RollingModel::Epsd;
  cfg.partial_builds = partial;
  return cfg;
}
void add_struck_bed(Simulation& s) {
  const double r = 1e-3, gap = 2.6e-3;
  s.add_box({0, 0, 0}, {0.05, 12 * gap, 0.02}, "rock", {"top"});
  for (int iy = 0; iy < 12; ++iy)
    for (int ix = 0; ix < 12; ++ix) {
      ParticleInit p;
      p.radius = r;
      p.position = {0.012 + ix * gap, (iy + 0.5) * gap, r};
      s.add_particle(p, "rock");
    }
  for (int q = 0; q < 6; ++q) {
    ParticleInit p;
    p.radius = r;
    p.position = {0.002 + 0.001 * q, (2 * q + 0.5) * gap + 0.4 * r, r};
    p.velocity = {2.0, 0, 0};
    s.add_particle(p, "rock");
  }
}
StateById struck_bed(bool partial, std::size_t steps, std::size_t* builds, std::size_t* partial_done, ListedCheck* check) {
  Simulation s(struck_bed_materials(), struck_bed_config(partial));
  add_struck_bed(s);
  if (check) s.set_step_hook(check);
  s.setup();
  s.run(steps);
  *builds = s.neighbors().stats().builds;
  *partial_done = s.neighbors().stats().refreshes;
  return state_by_id(s);
}

// Issue 11: with partial builds, a displacement check that finds a few particles beyond half
// the skin renews those beyond a quarter of it and keeps the others' lists. Every touching
// pair and floor contact must be listed at every step (exact), and the run must equal, up to
// the order of its sums, the run that makes every build a full one. Both lists are exact, so
// the two differ by rounding, amplified by the collisions (measured below); a contact missed
// for a step, or a history lost or misplaced, differs by order 1e-1. Tolerance 1e-9 relative,
// as in the tests above.
TEST(ListUpdates, PartialBuildsKeepTheRunOfFullBuilds) {
  test::ScopedThreads threads(1);
  std::size_t b_part = 0, b_full = 0, partial = 0, partial_full = 0;
  ListedCheck check;
  const StateById a = struck_bed(true, 5000, &b_part, &partial, &check);
  const StateById b = struck_bed(false, 5000, &b_full, &partial_full, nullptr);
  std::printf("[measured] partial builds: %zu builds + %zu partial; full: %zu builds; %zu touching pair-steps\n", b_part,
              partial, b_full, check.touching);
  EXPECT_EQ(check.missing, 0u);
  EXPECT_GT(check.touching, 5000u); // the struck spheres' collisions and every sphere on the floor
  EXPECT_EQ(partial_full, 0u);
  EXPECT_GE(partial, 50u);
  EXPECT_LT(2 * b_part, b_full); // the full builds at most half as many
  ASSERT_EQ(a.size(), b.size());
  const auto [dx, dv, dw, vmax, wmax] = differences(a, b);
  std::printf("[measured] max |dx| = %.2e m, |dv|/vmax = %.2e, |dw|/wmax = %.2e\n", dx, dv / vmax, dw / wmax);
  ASSERT_GT(vmax, 0.1); // still moving (measured 0.24 m/s)
  EXPECT_LT(dx, 1e-9 * 1e-3);
  EXPECT_LT(dv, 1e-9 * vmax);
  EXPECT_LT(dw, 1e-9 * wmax);
}

// A checkpoint between partial builds holds how many particles were renewed since the last
// full build, which decides whether the next displacement check renews or builds: a restored
// run has the same count and continues with the same bits.
TEST(ListUpdates, PartialBuildStateSurvivesARestart) {
  test::ScopedThreads threads(1);
  Simulation a(struck_bed_materials(), struck_bed_config(true));
  add_struck_bed(a);
  a.setup();
  a.run(1500);
  while (a.neighbors().refreshed_since_build() == 0) a.step(); // stop between partial builds
  const std::size_t renewed = a.neighbors().refreshed_since_build(), refreshes = a.neighbors().stats().refreshes;
  BinaryWriter w;
  a.save_state(w);
  a.run(3000);
  Simulation b(struck_bed_materials(), struck_bed_config(true));
  add_struck_bed(b);
  BinaryReader r(w.bytes().data(), w.bytes().size(), "checkpoint");
  b.load_state(r);
  EXPECT_TRUE(r.at_end());
  EXPECT_EQ(b.neighbors().refreshed_since_build(), renewed);
  EXPECT_EQ(b.neighbors().stats().refreshes, refreshes);
  b.run(3000);
  std::printf("[measured] at the checkpoint: %zu particles renewed since the build, %zu partial builds; after: %zu\n",
              renewed, refreshes, a.neighbors().stats().refreshes);
  EXPECT_GT(a.neighbors().stats().refreshes, refreshes + 20); // partial builds after the restart too
  EXPECT_EQ(b.neighbors().stats().refreshes, a.neighbors().stats().refreshes);
  EXPECT_EQ(b.neighbors().stats().builds, a.neighbors().stats().builds);
  const auto [dx, dv, dw, vmax, wmax] = differences(state_by_id(a), state_by_id(b));
  EXPECT_EQ(dx, 0.0);
  EXPECT_EQ(dv, 0.0);
  EXPECT_EQ(dw, 0.0);
}

// Diagnostics against closed forms: two spheres overlapping by delta at rest.
TEST(Diagnostics, EnergiesMomentumAndContactsMatchClosedForms) {
  const double kE = 1e8, kNu = 0.3, kRho = 2500;
  MaterialTable t = test::one_material("rock", kE, kNu, kRho, 0.5, 0.5, 0.0);
  SimConfig cfg;
  cfg.dt = 1e-6;
  cfg.gravity = {0, 0, -9.81};
  Simulation s(t, cfg);
  s.add_plane({0, 0, 0}, {0, 0, 1}, "rock");
  const double r1 = 2e-3, r2 = 3e-3, d12 = 1e-5, dw = 2e-6;
  ParticleInit p;
  p.radius = r1;
  p.position = {0, 0, r1 - dw}; // touches the plane by dw
  p.velocity = {0.5, 0, 0};
  p.angular_velocity = {0, 0, 20};
  s.add_particle(p, "rock");
  p.radius = r2;
  p.position = {r1 + r2 - d12, 0, r1 - dw}; // overlaps sphere 1 by d12 along x
  p.velocity = {-0.25, 0.1, 0};
  p.angular_velocity = {3, 0, 0};
  s.add_particle(p, "rock");
  s.setup();
  const auto d = s.diagnostics();
  const auto& ps = s.particles();
  const double e_star = test::hertz_e_star(kE, kNu, kE, kNu);
  const double rs = r1 * r2 / (r1 + r2);
  // sphere 2 also touches the plane: its bottom is at r1 - dw - r2 < 0
  const double dw2 = r2 - (r1 - dw);
  const double elastic = 8.0 / 15.0 * e_star *
                         (std::sqrt(rs) * std::pow(d12, 2.5) + std::sqrt(r1) * std::pow(dw, 2.5) +
                          std::sqrt(r2) * std::pow(dw2, 2.5));
  EXPECT_LT(test::rel_err(d.elastic, elastic), 1e-12);
  EXPECT_EQ(d.contacts, 1u);
  EXPECT_EQ(d.wall_contacts, 2u);
  double ke = 0, pe = 0;
  Vec3 mom;
  for (Index i = 0; i < ps.size(); ++i) {
    ke += 0.5 * ps.mass()[i] * norm2(ps.v()[i]) + 0.5 * ps.inertia(i) * norm2(ps.w()[i]);
    pe += ps.mass()[i] * 9.81 * ps.x()[i].z;
    mom += ps.mass()[i] * ps.v()[i];
  }
  EXPECT_LT(test::rel_err(d.kinetic, ke), 1e-14);
  EXPECT_LT(test::rel_err(d.gravitational, pe), 1e-14);
  EXPECT_LT(norm(d.momentum - mom), 1e-15 * norm(mom));
  EXPECT_LT(test::rel_err(d.max_overlap_ratio, dw2 / r2), 1e-12); // the largest delta/R_min
}

// Regression (was a bug, fixed): src/rubble/sim/simulation.cpp, Simulation::setup() (line ~175): setup() calls
// compute_forces() but not the cross-chunk gather that step() does after it (the loop over
// nl_.gather_begin()/gather_slot() adding cross_force()/cross_torque() into f and t). Forces
// of pairs whose partner lies in another chunk are therefore missing from f() and t() after
// setup(), and the first half kick of the first step uses them: particles touching across a
// chunk boundary at t = 0 get a wrong first step and momentum is not conserved in it
// (reproduced: two overlapping spheres with chunk_size 1 have f = (-1.638, 0) after setup;
// after one step v = -0.1558 and +0.0776, not +-0.1558).
// Fix: move the gather into a function (e.g. gather_cross_chunk()) and call it after
// compute_forces() both in setup() and in step().
TEST(Simulation, SetupForcesIncludeCrossChunkPairs) {
  const MaterialTable t = test::one_material("rock", 1e8, 0.3, 2500.0, 0.5, 0.5, 0.0);
  for (std::size_t chunk : {std::size_t{2048}, std::size_t{1}}) {
    SimConfig cfg;
    cfg.dt = 1e-6;
    cfg.gravity = {0, 0, 0};
    cfg.chunk_size = chunk;
    cfg.sort_every = 0;
    Simulation s(t, cfg);
    ParticleInit p;
    p.radius = 1e-3;
    s.add_particle(p, "rock");
    p.position = {1.9e-3, 0, 0};
    s.add_particle(p, "rock");
    s.setup();
    const Vec3* f = s.particles().f();
    const double e_star = test::hertz_e_star(1e8, 0.3, 1e8, 0.3);
    const double fn = 4.0 / 3.0 * e_star * std::sqrt(0.5e-3) * std::pow(0.1e-3, 1.5);
    EXPECT_LT(norm(f[0] + f[1]), 1e-12 * fn) << "chunk_size " << chunk;
    EXPECT_LT(test::rel_err(norm(f[1]), fn), 1e-12) << "chunk_size " << chunk;
    s.step();
    const auto& ps = s.particles();
    EXPECT_LT(norm(ps.mass()[0] * ps.v()[0] + ps.mass()[1] * ps.v()[1]), 1e-15) << "chunk_size " << chunk;
  }
}

// The set-up evaluates the initial forces without taking a step: the contact springs are
// read but neither grown nor written. Two spheres overlap while sliding past each other fast
// enough that the tangential dashpot alone exceeds Coulomb's limit; a step would reset the
// spring to xi = -(Ft + eta_t v_t)/S_t != 0 (the Coulomb reset), the set-up must leave it 0.
// The force is that of a zero-length step: |Ft| = mu |Fn| (sliding), along -v_t.
TEST(Simulation, SetupEvaluatesWithoutWritingTheSprings) {
  const double mu = 0.1;
  const MaterialTable t = test::one_material("rock", 1e8, 0.3, 2500.0, 0.5, mu, 0.0);
  SimConfig cfg;
  cfg.dt = 1e-6;
  cfg.gravity = {0, 0, 0};
  Simulation s(t, cfg);
  ParticleInit p;
  p.radius = 1e-3;
  p.velocity = {0, 5, 0};
  s.add_particle(p, "rock");
  p.position = {1.99e-3, 0, 0};
  p.velocity = {0, -5, 0};
  s.add_particle(p, "rock");
  s.setup();
  ASSERT_EQ(s.neighbors().num_pairs(), 1u);
  EXPECT_EQ(norm(s.neighbors().shear()[0]), 0.0);
  const Vec3 f = s.particles().f()[0];
  const double fn = -f.x, ft = std::fabs(f.y);
  EXPECT_GT(fn, 0.0);
  EXPECT_LT(test::rel_err(ft, mu * fn), 1e-12); // sliding at the Coulomb limit
  EXPECT_LT(f.y, 0.0);                          // against i's motion (+y)
  s.step();                                     // a step writes the spring
  EXPECT_GT(norm(s.neighbors().shear()[0]), 0.0);
}

} // namespace
} // namespace rubble

namespace rubble {
namespace {

// Global damping strength g of the Tavares model: a fragment younger than the damping time T
// transmits 1 - g (1 - age / T) of each non-sibling contact force. A sphere pressed into a
// plane at rest (no damping term, v = 0) feels the static Hertz force 4/3 E* sqrt(R) d^1.5:
// scaled by 1 - g at birth, by 1 - g/2 at age T/2, full after T and for a sphere born before
// t = 0 (birth -inf). The same for a pair of unrelated particles (different family).
TEST(FragmentDamping, GlobalStrengthScalesNonSiblingContactsOfYoungFragments) {
  const MaterialTable t = test::one_material("rock", 1e8, 0.25, 2500.0, 0.5, 0.5, 0.0);
  constexpr double kR = 5e-3, kD = 1e-5, kT = 1e-3, kG = 0.5;
  const double estar = 1.0 / ((1 - 0.25 * 0.25) / 1e8 + (1 - 0.25 * 0.25) / 1e8);
  auto force = [&](double age, bool pair) { // forces at setup (t = 0) of a fragment born at -age
    SimConfig cfg;
    cfg.dt = 1e-6;
    cfg.gravity = {0, 0, 0};
    cfg.skin = 1e-4;
    Simulation s(t, cfg);
    auto& ps = s.particles();
    const std::size_t fam = ps.add_id_field("family");
    const std::size_t born = ps.add_state_field("birth_time", -std::numeric_limits<double>::infinity());
    s.enable_strain_energy({0.0});
    s.set_fragment_damping(fam, born, kT, 1.0, kG);
    if (!pair) s.add_plane({0, 0, 0}, {0, 0, 1}, "rock");
    ParticleInit p;
    p.id = 1;
    p.radius = kR;
    p.position = {0, 0, kR - kD};
    s.add_particle(p, "rock");
    if (pair) {
      p.id = 2;
      p.position = {0, 0, -(kR - kD)};
      s.add_particle(p, "rock");
    }
    ps.id_state(fam)[0] = 7; // a fragment of mother 7; the partner (if any) is not a sibling
    ps.state(born)[0] = -age;
    s.setup();
    return std::fabs(ps.f()[0].z);
  };
  // plane: R* = R, overlap d; pair: R* = R/2, overlap 2d
  const double hertz_wall = 4.0 / 3.0 * estar * std::sqrt(kR) * std::pow(kD, 1.5);
  const double hertz_pair = 4.0 / 3.0 * estar * std::sqrt(kR / 2) * std::pow(2 * kD, 1.5);
  for (bool pair : {false, true}) {
    const double h = pair ? hertz_pair : hertz_wall;
    // tolerance: round-off of a handful of operations
    EXPECT_NEAR(force(0.0, pair), (1 - kG) * h, 1e-12 * h) << "at birth";
    EXPECT_NEAR(force(kT / 2, pair), (1 - kG / 2) * h, 1e-12 * h) << "at half the damping time";
    EXPECT_NEAR(force(2 * kT, pair), h, 1e-12 * h) << "after the damping time";
    EXPECT_NEAR(force(std::numeric_limits<double>::infinity(), pair), h, 1e-12 * h) << "an original particle";
  }
}

} // namespace
} // namespace rubble

namespace rubble {
namespace {

// What a run's outputs read over all ranks, on one process: the live particles (not the
// removed ones) in id order with every field, those reaching into a box, their count and mass.
TEST(Simulation, GatheredParticlesAreTheLiveOnesInIdOrder) {
  const MaterialTable t = test::one_material("rock", 1e8, 0.3, 2500.0, 0.5, 0.5, 0.0);
  Simulation s(t, SimConfig{});
  const ParticleId ids[] = {30, 10, 40, 20};
  for (int k = 0; k < 4; ++k) {
    ParticleInit p;
    p.id = ids[k];
    p.radius = 1e-3 * (k + 1);
    p.position = {0.01 * k, 0, 0};
    (void)s.add_particle(p, "rock");
  }
  s.remove_particle(2); // id 40
  const ParticleStore all = s.gathered_particles();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all.id()[0], 10u);
  EXPECT_EQ(all.id()[1], 20u);
  EXPECT_EQ(all.id()[2], 30u);
  EXPECT_EQ(all.radius()[0], 2e-3); // id 10 was the second, r = 2 mm
  EXPECT_EQ(all.x()[1].x, 0.03);
  EXPECT_EQ(s.live_particles(), 3u);
  // the mass of the three: rho 4/3 pi (1 + 8 + 64) mm^3, to a few roundings
  EXPECT_NEAR(s.live_mass(), 2500.0 * 4.0 / 3.0 * M_PI * 73e-9, 1e-15 * 2500.0 * 4.0 / 3.0 * M_PI * 73e-9 * 4);
  // the box [0.015, 0.027] in x: id 20 (centre 0.03, r 4 mm) reaches into it, id 10 (0.01, 2 mm)
  // does not, and the removed id 40 (0.02) does not count
  const auto near = s.spheres_in_box({0.015, -1, -1}, {0.027, 1, 1});
  ASSERT_EQ(near.size(), 1u);
  EXPECT_EQ(near[0].id, 20u);
  EXPECT_EQ(near[0].r, 4e-3);
}

/// A turntable: a 40 mm plate of 16 x 16 squares (512 triangles, one mesh) turning at 20 rad/s
/// about z, inside a fixed box, with 60 spheres (r = 0.8-1.0 mm) dropped on a 12 mm patch of
/// it: most triangles are far from every sphere. With `lazy` off every wall moves every step.
struct Turntable {
  Simulation sim;
  std::uint32_t part = 0;
  explicit Turntable(bool lazy)
      : sim(test::one_material("rock", 5e7, 0.3, 2500.0, 0.3, 0.5, 0.1), [&] {
          SimConfig c;
          c.dt = 2e-6;
          c.skin = 0.2e-3;
          c.lazy_walls = lazy;
          return c;
        }()) {
    constexpr double kL = 40e-3;
    constexpr int kN = 16;
    sim.add_box({-kL, -kL, -0.01}, {kL, kL, 1.0}, "rock", {"top"});
    part = sim.add_part("table", {MotionLaw{.kind = MotionKind::Rotation, .axis = {0, 0, 1}, .point = {0, 0, 0}, .rate = 20.0}});
    std::vector<std::array<Vec3, 3>> tris;
    const double h = kL / kN;
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) {
        const Vec3 a{-0.5 * kL + i * h, -0.5 * kL + j * h, 0}, b = a + Vec3{h, 0, 0}, c = a + Vec3{h, h, 0},
                   d = a + Vec3{0, h, 0};
        tris.push_back({a, b, c});
        tris.push_back({a, c, d});
      }
    sim.add_mesh(tris, "rock", part);
    const CounterRng rng(13);
    for (std::uint64_t k = 0; k < 60; ++k) {
      double u[4];
      rng.uniform4(k, u);
      ParticleInit p;
      p.radius = 0.8e-3 + 0.2e-3 * u[3];
      // a 5 x 4 x 3 lattice of 2.4 mm over x = 3-15 mm, |y| < 5 mm
      p.position = {3e-3 + 2.4e-3 * static_cast<double>(k % 5) + 0.2e-3 * u[0],
                    -4e-3 + 2.4e-3 * static_cast<double>((k / 5) % 4) + 0.2e-3 * u[1],
                    1.2e-3 + 2.4e-3 * static_cast<double>(k / 20)};
      p.velocity = {0, 0, -0.3};
      sim.add_particle(p, "rock");
    }
  }
};

// Between list searches a step moves only the moving walls the lists hold; the neighbours that
// the edge and vertex rule reads beside them it places where it reads them (WallPoses). That
// must be exactly the run that moves every wall at every step: the same bits for every particle
// and the part's force and torque. The lazy run must really have moved few of the 512
// triangles, the listed ones alone, and walls() must hand out every triangle at the part's pose
// afterwards.
TEST(Walls, PlacingOnlyTheWallsInUseIsBitwiseEveryWallEveryStep) {
  Turntable lazy(true), eager(false);
  for (Turntable* t : {&lazy, &eager}) {
    t->sim.setup();
    t->sim.run(3000);
  }
  const StateById sl = state_by_id(lazy.sim), se = state_by_id(eager.sim);
  std::size_t differ = 0;
  for (const auto& [id, a] : sl) differ += a != se.at(id) ? 1 : 0;
  EXPECT_EQ(differ, 0u) << "of " << sl.size() << " particles";
  const Part& pl = lazy.sim.parts()[lazy.part];
  const Part& pe = eager.sim.parts()[eager.part];
  EXPECT_EQ(pl.force, pe.force);
  EXPECT_EQ(pl.torque, pe.torque);
  EXPECT_EQ(lazy.sim.neighbors().stats().wall_builds, eager.sim.neighbors().stats().wall_builds);
  EXPECT_GE(lazy.sim.neighbors().stats().wall_builds, 3u); // steps with and without a wall search
  // the spheres rest on the table: it carries about their weight (60 spheres of 0.8-1 mm)
  EXPECT_LT(pl.force.z, -0.5 * 60 * 2500 * 4.0 / 3.0 * M_PI * std::pow(0.8e-3, 3) * 9.81);
  EXPECT_GT(lazy.sim.walls_in_use(), 0u);
  EXPECT_LT(lazy.sim.walls_in_use(), 512u / 4);
  std::set<Index> listed(lazy.sim.neighbors().wall_element(),
                         lazy.sim.neighbors().wall_element() + lazy.sim.neighbors().num_wall_pairs());
  EXPECT_EQ(lazy.sim.walls_in_use(), listed.size()); // (the table is the only part that moves)
  const auto& rest = lazy.sim.rest_walls();
  const auto& now = lazy.sim.walls();
  std::size_t off_pose = 0;
  for (std::size_t e = 0; e < now.size(); ++e) {
    if (rest[e].part != lazy.part) continue;
    const RigidState& q = pl.pose;
    off_pose += !(now[e].point == q.rot * rest[e].point + q.d && now[e].b == q.rot * rest[e].b + q.d &&
                  now[e].c == q.rot * rest[e].c + q.d && now[e].normal == q.rot * rest[e].normal);
  }
  EXPECT_EQ(off_pose, 0u);
}

} // namespace
} // namespace rubble
