// Neighbour lists: candidate pairs against an O(N^2) brute force, wall candidates against
// the definition, history carried across a rebuild that reorders and compacts the store,
// the wall rolling history without particle pairs (BUG, skipped) and a regression test for
// the cell-stencil overflow.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "rubble/core/random.hpp"
#include "rubble/neighbor/neighbor_list.hpp"
#include "rubble/neighbor/wall_index.hpp"
#include "rubble/particles/particle_store.hpp"
#include "test_support.hpp"

namespace rubble {
namespace {

using Pair = std::pair<ParticleId, ParticleId>;
Pair ordered(ParticleId a, ParticleId b) { return a < b ? Pair{a, b} : Pair{b, a}; }

/// A random polydisperse cloud: radii log-uniform in [r_min, r_max], centres uniform in a
/// cube sized for a solid volume of `fill` times its own (overlaps allowed: the list only
/// looks at distances).
ParticleStore random_cloud(std::size_t n, double r_min, double r_max, std::uint64_t seed, double fill,
                           double& side) {
  ParticleStore ps;
  const CounterRng rng(seed);
  std::vector<double> r(n);
  double vol = 0;
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = r_min * std::pow(r_max / r_min, rng.uniform(2 * i));
    vol += 4.0 / 3.0 * M_PI * r[i] * r[i] * r[i];
  }
  r[0] = r_min; // the extremes are present
  r[1] = r_max;
  side = std::cbrt(vol / fill);
  for (std::size_t i = 0; i < n; ++i) {
    double u[4];
    rng.uniform4(2 * i + 1, u);
    ParticleInit p;
    p.radius = r[i];
    p.density = 2500;
    p.position = {side * u[0], side * u[1], side * u[2]};
    ps.add(p);
  }
  return ps;
}

/// The six faces of the cube [0, side]^3 as planes (ids 1-6) facing inwards.
std::vector<WallElement> cube_walls(double side) {
  std::vector<WallElement> walls;
  const Vec3 nrm[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int k = 0; k < 6; ++k) {
    WallElement w;
    w.id = static_cast<WallElementId>(k + 1);
    w.normal = nrm[k];
    w.point = (k % 2 == 0) ? Vec3{0, 0, 0} : Vec3{side, side, side};
    walls.push_back(w);
  }
  return walls;
}

/// Every stored pair as (owner id, partner id), plus a check that no pair is stored twice.
std::vector<Pair> stored_pairs(const NeighborList& nl, const ParticleStore& ps) {
  std::vector<Pair> out;
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (Index k = nl.begin()[i]; k < nl.begin()[i + 1]; ++k) out.emplace_back(ps.id()[i], ps.id()[nl.partner()[k]]);
  return out;
}

/// Exact test: the list must hold every pair with |x_i - x_j| < r_i + r_j + skin exactly once,
/// and no other pair (the cut is a strict inequality on doubles; with random positions no
/// pair sits within round-off of the cut, so the comparison is exact). Returns the pair count.
std::size_t expect_all_pairs_listed(const NeighborList& nl, const ParticleStore& ps, double skin) {
  std::vector<Pair> got = stored_pairs(nl, ps);
  std::vector<Pair> got_sorted;
  for (auto p : got) got_sorted.push_back(ordered(p.first, p.second));
  std::sort(got_sorted.begin(), got_sorted.end());
  const auto dup = std::adjacent_find(got_sorted.begin(), got_sorted.end());
  EXPECT_TRUE(dup == got_sorted.end()) << "pair " << dup->first << "-" << dup->second << " stored twice";

  std::vector<Pair> want;
  const Vec3* x = ps.x();
  const double* r = ps.radius();
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (std::size_t j = i + 1; j < ps.size(); ++j) {
      const double cut = r[i] + r[j] + skin;
      if (norm2(x[j] - x[i]) < cut * cut) want.push_back(ordered(ps.id()[i], ps.id()[j]));
    }
  std::sort(want.begin(), want.end());
  std::vector<Pair> missing, extra;
  std::set_difference(want.begin(), want.end(), got_sorted.begin(), got_sorted.end(), std::back_inserter(missing));
  std::set_difference(got_sorted.begin(), got_sorted.end(), want.begin(), want.end(), std::back_inserter(extra));
  EXPECT_EQ(missing.size(), 0u) << "first missing pair " << (missing.empty() ? 0 : missing[0].first) << "-"
                                << (missing.empty() ? 0 : missing[0].second);
  EXPECT_EQ(extra.size(), 0u);
  EXPECT_EQ(got.size(), want.size());
  return want.size();
}

class NeighborBruteForce : public ::testing::TestWithParam<int> {}; // parameter: threads

TEST_P(NeighborBruteForce, PolydisperseCloudMatchesAllPairsSearch) {
  test::ScopedThreads threads(GetParam());
  double side = 0;
  const double r_min = 0.1e-3, r_max = 10e-3; // 100:1, 7 grid levels
  ParticleStore ps = random_cloud(3000, r_min, r_max, 11, 1.5, side);
  const double skin = 0.4 * r_min;
  // walls: the six faces of the cube
  const std::vector<WallElement> walls = cube_walls(side);
  NeighborList nl(NeighborConfig{skin, 256, false});
  nl.build(ps, walls, {});
  ASSERT_EQ(nl.num_particles(), ps.size());
  EXPECT_GE(nl.stats().levels, 7u);
  EXPECT_GT(expect_all_pairs_listed(nl, ps, skin), 3000u); // a dense enough cloud to mean something
  const Vec3* x = ps.x();
  const double* r = ps.radius();

  // lists are sorted by partner index (the history carry-over relies on it)
  for (std::size_t i = 0; i < ps.size(); ++i)
    EXPECT_TRUE(std::is_sorted(nl.partner() + nl.begin()[i], nl.partner() + nl.begin()[i + 1]));

  // walls: element w is a candidate of particle i iff -r_i < d < r_i + skin
  std::size_t wall_pairs = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    std::set<Index> listed(nl.wall_element() + nl.wall_begin()[i], nl.wall_element() + nl.wall_begin()[i + 1]);
    EXPECT_EQ(listed.size(), nl.wall_begin()[i + 1] - nl.wall_begin()[i]) << "wall listed twice";
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const double d = dot(x[i] - walls[w].point, walls[w].normal); // signed distance to the plane
      const bool want_w = d > -r[i] && d < r[i] + skin;
      EXPECT_EQ(listed.count(static_cast<Index>(w)) == 1, want_w) << "particle " << i << " wall " << w;
      wall_pairs += want_w;
    }
  }
  EXPECT_GT(wall_pairs, 100u);

  // the chunk kick's release order: chunk c is released at the last chunk whose listed pairs
  // reach into it (the chunk itself at least), every chunk exactly once, ascending within a
  // release point. A coarse level's particle lists partners of lower index, so some chunks wait
  const std::size_t ch = nl.chunk_size(), nc = nl.num_chunks();
  ASSERT_EQ(nc, (ps.size() + ch - 1) / ch);
  std::vector<std::size_t> want_at(nc);
  for (std::size_t c = 0; c < nc; ++c) want_at[c] = c;
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (Index k = nl.begin()[i]; k < nl.begin()[i + 1]; ++k)
      want_at[nl.partner()[k] / ch] = std::max(want_at[nl.partner()[k] / ch], i / ch);
  std::vector<int> seen(nc, 0);
  std::size_t waiting = 0;
  EXPECT_EQ(nl.release_begin()[0], 0u);
  EXPECT_EQ(nl.release_begin()[nc], nc);
  for (std::size_t p = 0; p < nc; ++p) {
    for (Index q = nl.release_begin()[p]; q < nl.release_begin()[p + 1]; ++q) {
      const Index c = nl.release_order()[q];
      ASSERT_LT(c, nc);
      ++seen[c];
      EXPECT_EQ(want_at[c], p) << "chunk " << c;
      if (q > nl.release_begin()[p]) {
        EXPECT_LT(nl.release_order()[q - 1], c);
      }
    }
  }
  for (std::size_t c = 0; c < nc; ++c) {
    EXPECT_EQ(seen[c], 1) << "chunk " << c;
    waiting += want_at[c] > c;
  }
  EXPECT_GE(waiting, 3u) << "no chunk waits for a later one: the test does not test the wait";

  // the gather lists: the cross slots are numbered in list order over the pairs whose partner
  // lies in another chunk; each is one entry (its partner, the slot), the entries sorted by
  // target and then slot, and chunk c's are those whose target lies in c
  std::vector<std::pair<Index, Index>> want; // (target, slot)
  for (std::size_t c = 0; c < nc; ++c)
    for (Index k = nl.begin()[c * ch]; k < nl.begin()[std::min(ps.size(), (c + 1) * ch)]; ++k)
      if (nl.partner()[k] / ch != c) want.emplace_back(nl.partner()[k], static_cast<Index>(want.size()));
  ASSERT_EQ(want.size(), nl.stats().cross_slots);
  std::sort(want.begin(), want.end());
  ASSERT_EQ(nl.gather_begin()[nc], want.size());
  for (std::size_t e = 0; e < want.size(); ++e) {
    EXPECT_EQ(nl.gather_target()[e], want[e].first) << "entry " << e;
    EXPECT_EQ(nl.gather_slot()[e], want[e].second) << "entry " << e;
  }
  for (std::size_t c = 0; c < nc; ++c)
    for (ListOffset e = nl.gather_begin()[c]; e < nl.gather_begin()[c + 1]; ++e)
      EXPECT_EQ(nl.gather_target()[e] / ch, c) << "entry " << e;
  EXPECT_GT(want.size(), 100u);
}

INSTANTIATE_TEST_SUITE_P(Threads, NeighborBruteForce, ::testing::Values(1, 2),
                         [](const auto& info) { return "threads" + std::to_string(info.param); });

// A crusher's size range: many small particles and a few large lumps, so that the coarse
// levels hold fewer particles than the cells a search would visit and are tested particle by
// particle (find_pairs), beside the bucket search of the fine levels. The list must still be
// exactly the all-pairs one, with a skin as large as the default of a fast machine (3 r_min).
TEST(NeighborListSearch, FewLargeAmongManySmallMatchesAllPairsSearch) {
  ParticleStore ps;
  const CounterRng rng(29);
  const double side = 0.3, r_small = 7e-3;
  for (std::size_t i = 0; i < 1500; ++i) {
    double u[4];
    rng.uniform4(i, u);
    ParticleInit p;
    // 1480 fragments of 7-14 mm, then 20 lumps of 60-140 mm: the top levels hold a few each
    p.radius = i < 1480 ? r_small * (1 + u[3]) : 60e-3 + 80e-3 * u[3];
    p.density = 2500;
    p.position = {side * u[0], side * u[1], side * u[2]};
    ps.add(p);
  }
  const double skin = 3 * r_small;
  NeighborList nl(NeighborConfig{skin, 256, false});
  nl.build(ps, {}, {});
  EXPECT_GE(nl.stats().levels, 4u);
  EXPECT_GT(expect_all_pairs_listed(nl, ps, skin), 1500u);
}

/// Antisymmetric test history of the pair (a seen from b): f(a, b) = -f(b, a), as the law's
/// shear and rolling vectors are (relative motion of the owner with respect to the partner).
Vec3 hist(ParticleId a, ParticleId b, double salt) {
  auto g = [&](double p, double q) {
    return Vec3{std::sin(p + 2 * q + salt), std::cos(3 * p - q * salt), 0.1 * p - 0.01 * q * q};
  };
  const double pa = static_cast<double>(a), pb = static_cast<double>(b);
  return g(pa, pb) - g(pb, pa);
}
Vec3 wall_hist(ParticleId a, WallElementId w) {
  return Vec3{static_cast<double>(a), 0.5 * static_cast<double>(w), -static_cast<double>(a * w)};
}

/// An update as breakage, feeders and sinks make them: each particle goes with probability
/// `share`, then `count` newcomers of 0.5 r_min to 3 r_max (beyond the levels' radii at both
/// ends) come anywhere in the cube of edge `side`; their ids go to `newcomers` when given.
void remove_and_add(ParticleStore& ps, NeighborList& nl, const std::vector<WallElement>& walls, const CounterRng& rng,
                    std::uint64_t& ctr, ParticleId& next_id, double share, int count, double r_min, double r_max,
                    double side, std::set<ParticleId>* newcomers) {
  std::vector<Index> kept;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (rng.uniform(ctr++) < share) ps.mark_removed(static_cast<Index>(i));
    else kept.push_back(static_cast<Index>(i));
  }
  ps.compact();
  for (int q = 0; q < count; ++q) {
    double u[4];
    rng.uniform4(ctr++, u);
    ParticleInit p;
    p.id = next_id++;
    p.radius = 0.5 * r_min * std::pow(6 * r_max / r_min, u[3]); // 0.1 .. 15 mm
    p.density = 2500;
    p.position = {side * u[0], side * u[1], side * u[2]};
    ps.add(p);
    if (newcomers) newcomers->insert(p.id);
  }
  nl.update(ps, walls, {}, kept);
}

/// Every listed pair's springs and every wall entry's shear set to values of its ids.
void set_histories_by_id(NeighborList& nl, const ParticleStore& ps) {
  for (std::size_t i = 0; i < ps.size(); ++i) {
    for (Index k = nl.begin()[i]; k < nl.begin()[i + 1]; ++k) {
      nl.shear()[k] = hist(ps.id()[i], ps.id()[nl.partner()[k]], 0.0);
      nl.rolling()[k] = hist(ps.id()[i], ps.id()[nl.partner()[k]], 1.0);
    }
    for (Index k = nl.wall_begin()[i]; k < nl.wall_begin()[i + 1]; ++k)
      nl.wall_shear()[k] = wall_hist(ps.id()[i], nl.wall_element()[k] + 1);
  }
}

// Exact test: a rebuild after a permutation of the store (and a compaction) must hand every
// surviving pair and wall contact its own history, with the sign flipped where the pair's
// owner changed. The history values are synthetic, keyed by ids, so the comparison is
// exact (==).
TEST(NeighborHistory, SurvivesReorderAndCompaction) {
  test::ScopedThreads threads(2);
  double side = 0;
  ParticleStore ps = random_cloud(2500, 0.5e-3, 2.0e-3, 5, 0.5, side);
  std::vector<WallElement> walls(1);
  walls[0].id = 42;
  walls[0].normal = {0, 0, 1};
  walls[0].point = {0, 0, 0.5 * side};
  NeighborList nl(NeighborConfig{0.2e-3, 128, /*rolling_history=*/true});
  nl.build(ps, walls, {});
  for (std::size_t i = 0; i < ps.size(); ++i) {
    for (Index k = nl.begin()[i]; k < nl.begin()[i + 1]; ++k) {
      nl.shear()[k] = hist(ps.id()[i], ps.id()[nl.partner()[k]], 0.0);
      nl.rolling()[k] = hist(ps.id()[i], ps.id()[nl.partner()[k]], 1.0);
    }
    for (Index k = nl.wall_begin()[i]; k < nl.wall_begin()[i + 1]; ++k) {
      nl.wall_shear()[k] = wall_hist(ps.id()[i], 42);
      nl.wall_rolling()[k] = -1.0 * wall_hist(ps.id()[i], 42);
    }
  }
  const std::size_t pairs_before = nl.num_pairs();
  ASSERT_GT(pairs_before, 2000u);
  ASSERT_GT(nl.num_wall_pairs(), 100u);

  // 1. a random permutation (as a spatial sort does): new index k holds old index perm[k]
  std::vector<Index> perm(ps.size());
  for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = static_cast<Index>(k);
  const CounterRng rng(77);
  for (std::size_t k = perm.size() - 1; k > 0; --k)
    std::swap(perm[k], perm[static_cast<std::size_t>(rng.uniform(k) * static_cast<double>(k + 1))]);
  ps.permute(perm);
  nl.build(ps, walls, perm);
  // 2. drop every 7th particle (compaction keeps the order of the rest)
  std::vector<Index> keep;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (i % 7 == 3) ps.mark_removed(static_cast<Index>(i));
    else keep.push_back(static_cast<Index>(i));
  }
  ps.compact();
  ASSERT_EQ(ps.size(), keep.size());
  nl.build(ps, walls, keep);

  std::size_t flipped = 0, checked = 0;
  std::set<ParticleId> removed_ids;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    for (Index k = nl.begin()[i]; k < nl.begin()[i + 1]; ++k) {
      const ParticleId a = ps.id()[i], b = ps.id()[nl.partner()[k]];
      ASSERT_EQ(nl.shear()[k], hist(a, b, 0.0)) << "pair " << a << "-" << b;
      ASSERT_EQ(nl.rolling()[k], hist(a, b, 1.0)) << "pair " << a << "-" << b;
      flipped += a > b; // original owners had the lower id (ids follow the initial order
                        // on one level); a pair now owned by the higher id was flipped
      ++checked;
    }
    for (Index k = nl.wall_begin()[i]; k < nl.wall_begin()[i + 1]; ++k) {
      ASSERT_EQ(nl.wall_shear()[k], wall_hist(ps.id()[i], 42));
      ASSERT_EQ(nl.wall_rolling()[k], -1.0 * wall_hist(ps.id()[i], 42));
    }
  }
  EXPECT_GT(checked, pairs_before / 2); // most pairs survive the compaction
  EXPECT_GT(flipped, checked / 10);     // and many changed owner
}

// Exact test (issue 11, item 2): removing particles and appending new ones with update()
// gives the list that a build at the reference positions with the same levels gives: the
// same pairs, owners and order, the same wall candidates, every survivor's history kept and
// the new particles' zero. That is what a restart rebuilds, so restarts stay exact. The new
// particles span radii below the smallest (clamped to level 0) and above the largest of
// the build, and arrive in two batches, between updates that only remove, while the
// survivors have moved (less than half the skin) from their reference positions.
TEST(NeighborUpdate, EqualsABuildAtTheReferencePositions) {
  double side = 0;
  const double r_min = 0.2e-3, r_max = 5e-3, skin = 0.1e-3;
  ParticleStore ps = random_cloud(2500, r_min, r_max, 21, 1.2, side);
  const std::vector<WallElement> walls = cube_walls(side);
  NeighborList nl(NeighborConfig{skin, 256, /*rolling_history=*/true});
  nl.build(ps, walls, {});
  set_histories_by_id(nl, ps);
  const CounterRng rng(5);
  std::uint64_t ctr = 0;
  ParticleId next_id = 100000;
  std::set<ParticleId> newcomers;
  // four updates: removals alone (no grid kept yet), removals and 300 new particles (the grid
  // rebuilt from the reference positions), removals alone again (the grid kept), and both
  for (int batch = 0; batch < 4; ++batch) {
    // the survivors drift by up to 0.45 skin from their reference positions
    for (std::size_t i = 0; i < ps.size(); ++i) {
      double u[4];
      rng.uniform4(ctr++, u);
      ps.x()[i] = nl.reference_positions()[i] + 0.26 * skin * Vec3{2 * u[0] - 1, 2 * u[1] - 1, 2 * u[2] - 1};
    }
    remove_and_add(ps, nl, walls, rng, ctr, next_id, 0.1, batch % 2 == 1 ? 300 : 0, r_min, r_max, side, &newcomers);
  }
  EXPECT_EQ(nl.stats().builds, 1u);
  EXPECT_EQ(nl.stats().updates, 4u);

  // the reference: a build at the reference positions with the same level base
  ParticleStore ref = ps;
  std::copy(nl.reference_positions(), nl.reference_positions() + ps.size(), ref.x());
  NeighborList full(NeighborConfig{skin, 256, true});
  full.build(ref, walls, WallIndex{}, {}, nl.level_base());
  ASSERT_EQ(full.num_particles(), nl.num_particles());
  ASSERT_EQ(full.num_pairs(), nl.num_pairs());
  ASSERT_GT(nl.num_pairs(), 3000u);
  const std::size_t n = ps.size();
  EXPECT_TRUE(std::equal(nl.begin(), nl.begin() + n + 1, full.begin()));
  EXPECT_TRUE(std::equal(nl.partner(), nl.partner() + nl.num_pairs(), full.partner()));
  ASSERT_EQ(full.num_wall_pairs(), nl.num_wall_pairs());
  EXPECT_TRUE(std::equal(nl.wall_begin(), nl.wall_begin() + n + 1, full.wall_begin()));
  EXPECT_TRUE(std::equal(nl.wall_element(), nl.wall_element() + nl.num_wall_pairs(), full.wall_element()));
  // histories: the survivors' by id, the newcomers' zero
  std::size_t with_newcomer = 0, kept_history = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (Index k = nl.begin()[i]; k < nl.begin()[i + 1]; ++k) {
      const ParticleId a = ps.id()[i], b = ps.id()[nl.partner()[k]];
      if (newcomers.count(a) || newcomers.count(b)) {
        ASSERT_EQ(nl.shear()[k], Vec3{});
        ++with_newcomer;
      } else {
        ASSERT_EQ(nl.shear()[k], hist(a, b, 0.0)) << "pair " << a << "-" << b;
        ASSERT_EQ(nl.rolling()[k], hist(a, b, 1.0));
        ++kept_history;
      }
    }
    for (Index k = nl.wall_begin()[i]; k < nl.wall_begin()[i + 1]; ++k)
      ASSERT_EQ(nl.wall_shear()[k], newcomers.count(ps.id()[i]) ? Vec3{} : wall_hist(ps.id()[i], nl.wall_element()[k] + 1));
  }
  EXPECT_GT(with_newcomer, 500u); // the newcomers found partners, small and large
  EXPECT_GT(kept_history, 2000u);
  // cross slots agree with the rebuilt list's
  EXPECT_EQ(nl.stats().cross_slots, full.stats().cross_slots);
  ASSERT_EQ(nl.num_chunks(), full.num_chunks());
  EXPECT_TRUE(std::equal(nl.gather_begin(), nl.gather_begin() + nl.num_chunks() + 1, full.gather_begin()));
  const std::size_t entries = full.gather_begin()[full.num_chunks()];
  EXPECT_TRUE(std::equal(nl.gather_target(), nl.gather_target() + entries, full.gather_target()));
  EXPECT_TRUE(std::equal(nl.gather_slot(), nl.gather_slot() + entries, full.gather_slot()));
}

/// A unit vector along v.
Vec3 unit(Vec3 v) { return (1.0 / norm(v)) * v; }

/// Every listed pair and wall entry with its history, by ids (the pair as stored: owner first).
std::map<std::pair<ParticleId, ParticleId>, std::pair<Vec3, Vec3>> pairs_by_id(NeighborList& nl, const ParticleStore& ps) {
  std::map<std::pair<ParticleId, ParticleId>, std::pair<Vec3, Vec3>> m;
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (Index k = nl.begin()[i]; k < nl.begin()[i + 1]; ++k)
      m[{ps.id()[i], ps.id()[nl.partner()[k]]}] = {nl.shear()[k], nl.rolling() ? nl.rolling()[k] : Vec3{}};
  return m;
}
std::map<std::pair<ParticleId, Index>, Vec3> walls_by_id(const NeighborList& nl, const ParticleStore& ps) {
  std::map<std::pair<ParticleId, Index>, Vec3> m;
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (Index k = nl.wall_begin()[i]; k < nl.wall_begin()[i + 1]; ++k) m[{ps.id()[i], nl.wall_element()[k]}] = nl.wall_shear()[k];
  return m;
}

// Issue 11: a partial build renews the particles that moved furthest (their reference
// positions, pairs and wall candidates) and keeps every other entry. After four of them,
// mixed with two updates (removals and newcomers), the lists must be exactly those of a
// build at the reference positions (pairs, owners, order, wall rows, cross slots), and every
// pair or wall entry listed before and after a partial build must keep its history, bit for
// bit; one listed anew starts from zero. A missed pair, a pair found twice or under the other
// owner, or a history moved to the wrong entry fails the comparison.
TEST(NeighborRefresh, EqualsABuildAtTheRenewedReferencePositions) {
  double side = 0;
  const double r_min = 0.2e-3, r_max = 5e-3, skin = 0.1e-3;
  ParticleStore ps = random_cloud(2500, r_min, r_max, 23, 1.2, side);
  const std::vector<WallElement> walls = cube_walls(side);
  NeighborList nl(NeighborConfig{skin, 256, /*rolling_history=*/true});
  nl.build(ps, walls, {});
  set_histories_by_id(nl, ps);
  const CounterRng rng(7);
  std::uint64_t ctr = 0;
  ParticleId next_id = 200000;
  std::size_t renewed = 0, kept_pairs = 0, new_pairs = 0, kept_walls = 0;
  for (int batch = 0; batch < 6; ++batch) {
    if (batch == 2 || batch == 4) { // an update between partial builds: 5 % go, 200 come
      remove_and_add(ps, nl, walls, rng, ctr, next_id, 0.05, 200, r_min, r_max, side, nullptr);
      continue;
    }
    // most particles creep (up to 0.2 skin from their reference), one in ten moves 0.3-0.5 skin
    std::vector<Index> moved;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      double u[4];
      rng.uniform4(ctr++, u);
      const Vec3 dir = unit(Vec3{2 * u[0] - 1, 2 * u[1] - 1, 2 * u[2] - 1 + 1e-3});
      const bool fast = u[3] < 0.1;
      const double dist = fast ? (0.3 + 2 * u[3]) * skin : 0.2 * skin * u[3];
      ps.x()[i] = nl.reference_positions()[i] + dist * dir;
      if (fast) moved.push_back(static_cast<Index>(i));
    }
    const auto pairs_before = pairs_by_id(nl, ps);
    const auto walls_before = walls_by_id(nl, ps);
    nl.refresh_moved(ps, walls, {}, moved);
    renewed += moved.size();
    for (const Index i : moved) ASSERT_EQ(nl.reference_positions()[i], ps.x()[i]);
    for (const auto& [key, h] : pairs_by_id(nl, ps)) {
      const auto it = pairs_before.find(key);
      if (it == pairs_before.end()) {
        ASSERT_EQ(h.first, Vec3{}) << "new pair " << key.first << "-" << key.second;
        ++new_pairs;
      } else {
        ASSERT_EQ(h, it->second) << "pair " << key.first << "-" << key.second;
        ++kept_pairs;
      }
    }
    for (const auto& [key, h] : walls_by_id(nl, ps)) {
      const auto it = walls_before.find(key);
      ASSERT_EQ(h, it == walls_before.end() ? Vec3{} : it->second);
      kept_walls += it != walls_before.end() && !(h == Vec3{});
    }
  }
  EXPECT_EQ(nl.stats().builds, 1u);
  EXPECT_EQ(nl.stats().updates, 2u);
  EXPECT_EQ(nl.stats().refreshes, 4u);
  EXPECT_EQ(nl.refreshed_since_build(), renewed);
  EXPECT_GT(renewed, 900u);     // 4 x 10 % of ~2,500
  EXPECT_GT(new_pairs, 20u);    // the renewed found partners they did not have (measured 41)
  EXPECT_GT(kept_pairs, 10000u);
  EXPECT_GT(kept_walls, 20u);
  std::printf("[measured] %zu renewed, %zu pairs kept, %zu new, %zu wall histories kept\n", renewed, kept_pairs, new_pairs,
              kept_walls);

  ParticleStore ref = ps;
  std::copy(nl.reference_positions(), nl.reference_positions() + ps.size(), ref.x());
  NeighborList full(NeighborConfig{skin, 256, true});
  full.build(ref, walls, WallIndex{}, {}, nl.level_base());
  const std::size_t n = ps.size();
  ASSERT_EQ(full.num_particles(), n);
  ASSERT_EQ(full.num_pairs(), nl.num_pairs());
  EXPECT_TRUE(std::equal(nl.begin(), nl.begin() + n + 1, full.begin()));
  EXPECT_TRUE(std::equal(nl.partner(), nl.partner() + nl.num_pairs(), full.partner()));
  // the wall rows: a renewed particle's at its reference position, the others' from the last
  // search that saw them, within r + skin at the same (fixed) walls: the same rows
  ASSERT_EQ(full.num_wall_pairs(), nl.num_wall_pairs());
  EXPECT_TRUE(std::equal(nl.wall_begin(), nl.wall_begin() + n + 1, full.wall_begin()));
  EXPECT_TRUE(std::equal(nl.wall_element(), nl.wall_element() + nl.num_wall_pairs(), full.wall_element()));
  EXPECT_EQ(nl.stats().cross_slots, full.stats().cross_slots);
  ASSERT_EQ(nl.num_chunks(), full.num_chunks());
  EXPECT_TRUE(std::equal(nl.gather_begin(), nl.gather_begin() + nl.num_chunks() + 1, full.gather_begin()));
  const std::size_t entries = full.gather_begin()[full.num_chunks()];
  EXPECT_TRUE(std::equal(nl.gather_target(), nl.gather_target() + entries, full.gather_target()));
  EXPECT_TRUE(std::equal(nl.gather_slot(), nl.gather_slot() + entries, full.gather_slot()));
}

// A wall rebuild of some parts alone keeps the other parts' entries (and histories) as they
// were and gives the flagged parts' entries as a search of every element of those parts finds
// them (within r + skin + the particle's displacement from its reference), each with the
// history of the entry of its element before; each row stays in element order, so contacts
// are evaluated in the same order.
TEST(NeighborRefresh, WallRebuildOfSomePartsKeepsTheOthersAndSearchesThoseAnew) {
  double side = 0;
  const double skin = 0.1e-3;
  ParticleStore ps = random_cloud(2500, 0.2e-3, 5e-3, 29, 1.2, side);
  std::vector<WallElement> walls = cube_walls(side);
  for (std::size_t e = 0; e < walls.size(); ++e) walls[e].part = static_cast<PartIndex>(e % 3); // parts 0, 1, 2
  NeighborList nl(NeighborConfig{skin, 256, true});
  nl.build(ps, walls, {});
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (Index k = nl.wall_begin()[i]; k < nl.wall_begin()[i + 1]; ++k)
      nl.wall_shear()[k] = wall_hist(ps.id()[i], nl.wall_element()[k] + 1);
  // the particles move by up to 0.4 skin, and the walls of part 1 move 0.6 skin inward, so
  // that part 1's rows change
  const CounterRng rng(3);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    double u[4];
    rng.uniform4(i, u);
    ps.x()[i] += 0.4 * skin * unit(Vec3{2 * u[0] - 1, 2 * u[1] - 1, 2 * u[2] - 1 + 1e-3});
  }
  for (WallElement& w : walls)
    if (w.part == 1) w.point += (0.6 * skin) * w.normal * -1.0;
  NeighborList some = nl;
  some.rebuild_walls(ps, walls, WallIndex{}, std::vector<char>{0, 1, 0});
  std::size_t moved_rows = 0, kept = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    std::vector<std::pair<Index, Vec3>> want;
    bool changed = false;
    for (Index k = nl.wall_begin()[i]; k < nl.wall_begin()[i + 1]; ++k) {
      const bool part1 = walls[nl.wall_element()[k]].part == 1;
      changed |= part1;
      if (!part1) want.emplace_back(nl.wall_element()[k], nl.wall_shear()[k]);
    }
    const double reach = skin + norm(ps.x()[i] - nl.reference_positions()[i]);
    for (std::size_t e = 0; e < walls.size(); ++e) {
      if (walls[e].part != 1) continue;
      Vec3 c;
      Feature f;
      if (!wall_candidate(walls[e], wall_distance(walls[e], ps.x()[i], c, f), ps.radius()[i], reach)) continue;
      Vec3 h{};
      for (Index k = nl.wall_begin()[i]; k < nl.wall_begin()[i + 1]; ++k)
        if (nl.wall_element()[k] == e) h = nl.wall_shear()[k];
      want.emplace_back(static_cast<Index>(e), h);
      changed = true;
    }
    std::sort(want.begin(), want.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::pair<Index, Vec3>> got;
    for (Index k = some.wall_begin()[i]; k < some.wall_begin()[i + 1]; ++k) got.emplace_back(some.wall_element()[k], some.wall_shear()[k]);
    ASSERT_EQ(got, want) << "particle " << i;
    kept += got.size();
    moved_rows += changed;
  }
  EXPECT_GT(moved_rows, 50u); // rows with part-1 entries before or after
  EXPECT_GT(kept, 200u);
  EXPECT_EQ(some.stats().wall_builds, 1u);
}

// A particle that is new at a rebuild (kNone in new_to_old) starts with zero history.
TEST(NeighborHistory, NewParticlesStartWithZeroHistory) {
  ParticleStore ps;
  ParticleInit p;
  p.density = 2500;
  p.radius = 1e-3;
  p.position = {0, 0, 0};
  ps.add(p);
  p.position = {1.9e-3, 0, 0};
  ps.add(p);
  NeighborList nl(NeighborConfig{0.2e-3, 2048, false});
  nl.build(ps, {}, {});
  ASSERT_EQ(nl.num_pairs(), 1u);
  nl.shear()[0] = {1, 2, 3};
  p.radius = 1e-3;
  p.position = {0, 1.9e-3, 0}; // touches particle 1
  ps.add(p);
  nl.build(ps, {}, {}); // empty map: old indices unchanged, index 3 is new
  ASSERT_EQ(nl.num_pairs(), 2u); // 1-2, 1-4 (2-4 are 2.7 mm apart, beyond the 2.2 mm cut)
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (Index k = nl.begin()[i]; k < nl.begin()[i + 1]; ++k) {
      const bool old_pair = ps.id()[i] == 1 && ps.id()[nl.partner()[k]] == 2;
      const Vec3 want = old_pair ? Vec3{1, 2, 3} : Vec3{};
      EXPECT_EQ(nl.shear()[k], want) << ps.id()[i] << "-" << ps.id()[nl.partner()[k]];
    }
}

// Regression (was a bug, fixed): src/rubble/neighbor/neighbor_list.cpp: whether the EPSD rolling history of WALL
// contacts is carried over a rebuild is decided from the PARTICLE-pair rolling array:
//  - carry_history: `const bool old_epsd = !old_roll_.empty();` gated the wall part too
//    (`if (epsd && old_epsd) wroll_[k] = ...`); the working tree now has old_wall_epsd;
//  - keep_active_history (added in e8ae1ab): `const bool epsd = !roll_.empty();` decides
//    whether old_wroll_ is filled at all.
// When there is no particle-particle candidate pair (roll_ has size 0: a lone sphere, a
// dilute start, a few spheres on a chute) - and, in e8ae1ab as committed, whenever no pair
// carries a non-zero history - the EPSD rolling springs of all wall contacts are reset to zero
// at every rebuild. Seen in a simulation: a sphere held on an incline by EPSD (mu_r = 1,
// tan theta = 0.6 mu_s) rolls away at ~3.5 mm/s as soon as another particle's motion
// triggers rebuilds, and stays put (2.6e-13 m) otherwise (HistoryAtRunTime in
// test_simulation.cpp failed against e8ae1ab for this reason).
// Fix: decide both from the configuration, `const bool epsd = cfg_.rolling_history;` in
// keep_active_history, and `!old_wroll_.empty()` (not old_roll_) for the wall part of
// carry_history.
TEST(NeighborList, WallRollingHistoryKeptWithoutParticlePairs) {
  ParticleStore ps;
  ParticleInit p;
  p.density = 2500;
  p.radius = 1e-3;
  p.position = {0, 0, 0.999e-3};
  ps.add(p);
  std::vector<WallElement> walls(1);
  walls[0].id = 1;
  walls[0].normal = {0, 0, 1};
  NeighborList nl(NeighborConfig{0.2e-3, 2048, /*rolling_history=*/true});
  nl.build(ps, walls, {});
  ASSERT_EQ(nl.num_pairs(), 0u);
  ASSERT_EQ(nl.num_wall_pairs(), 1u);
  nl.wall_shear()[0] = {1e-7, 0, 0};
  nl.wall_rolling()[0] = {0, 2e-6, 0};
  nl.build(ps, walls, {}); // nothing moved
  EXPECT_EQ(nl.wall_shear()[0], (Vec3{1e-7, 0, 0}));
  EXPECT_EQ(nl.wall_rolling()[0], (Vec3{0, 2e-6, 0}));
}

// Regression test (found while writing this suite, fixed in 08b3b9c): NeighborList::find_pairs
// gathered the cells of the range cell_of(x - reach) .. cell_of(x + reach) per axis into a
// 27-entry stack array. reach = r_i + r_max(L) + skin equals the cell edge when r_i is the
// largest radius of its level, so the range is two cells wide and covers 4 cells whenever
// (x - reach - lo)/h rounds to just below an integer - the usual case for the particle that
// defines the grid origin lo. Up to 64 entries were written (stack buffer overflow, SIGSEGV in
// Release, e.g. for two equal spheres head-on). Both cases below crashed; a regression shows
// up as a crash (the test process dies) or as a wrong pair count.
TEST(NeighborListRegression, LargestSphereOfLevelAtGridOrigin) {
  {
    ParticleStore ps;
    ParticleInit p;
    p.density = 2500;
    p.radius = 0.01;
    p.position = {0.3, 0.7, 0.5}; // x - reach - lo rounds below -reach in all three axes
    ps.add(p);
    NeighborList nl(NeighborConfig{0.001, 2048, false});
    nl.build(ps, {}, {});
    EXPECT_EQ(nl.num_pairs(), 0u);
  }
  {
    // Chung & Ooi test 1 geometry: two equal spheres 0.05 mm apart
    ParticleStore ps;
    ParticleInit p;
    p.density = 2800;
    p.radius = 0.01;
    p.position = {-(0.01 + 2.5e-5), 0, 0};
    ps.add(p);
    p.position = {0.01 + 2.5e-5, 0, 0};
    ps.add(p);
    NeighborList nl(NeighborConfig{0.001, 2048, false});
    nl.build(ps, {}, {});
    EXPECT_EQ(nl.num_pairs(), 1u);
  }
}



/// A soup of `n` random triangles of up to 1 cm in a 10 cm cube, as elements of part 0.
std::vector<WallElement> triangle_soup(int n, std::uint64_t seed) {
  const CounterRng rng(seed);
  std::vector<WallElement> soup;
  for (int t = 0; t < n; ++t) {
    double u[4], w[4], z[4];
    rng.uniform4(3 * t, u);
    rng.uniform4(3 * t + 1, w);
    rng.uniform4(3 * t + 2, z);
    WallElement e;
    e.kind = WallKind::Triangle;
    e.id = static_cast<WallElementId>(t + 1);
    e.point = {0.1 * u[0], 0.1 * u[1], 0.1 * u[2]};
    e.b = e.point + Vec3{0.01 * (w[0] - 0.5), 0.01 * (w[1] - 0.5), 0.01 * (w[2] - 0.5)};
    e.c = e.point + Vec3{0.01 * (z[0] - 0.5), 0.01 * (z[1] - 0.5), 0.01 * (z[2] - 0.5)};
    e.normal = cross(e.b - e.point, e.c - e.point);
    e.normal = (1.0 / norm(e.normal)) * e.normal;
    soup.push_back(e);
  }
  return soup;
}

/// Checks that every element within `reach` of a query point is a candidate, and that the
/// candidates come sorted and once each, for 2000 random points in and around the soup.
/// Returns the mean number of candidates a query.
/// With `pose`, the query points are the soup's box at that pose and `walls` are the elements
/// there (a part that moved).
double check_candidates(const WallIndex& index, const std::vector<WallElement>& walls, int soup,
                        const RigidState& pose = RigidState{}) {
  const CounterRng rng(99);
  std::vector<Index> out;
  std::size_t total = 0;
  for (int q = 0; q < 2000; ++q) {
    double u[4];
    rng.uniform4(q, u);
    const Vec3 x = pose.rot * Vec3{0.12 * u[0] - 0.01, 0.12 * u[1] - 0.01, 0.12 * u[2] - 0.01} + pose.d;
    const double reach = 0.001 + 0.004 * u[3];
    out.clear();
    index.candidates(x, reach, out);
    total += out.size();
    EXPECT_TRUE(std::is_sorted(out.begin(), out.end()));
    EXPECT_EQ(std::adjacent_find(out.begin(), out.end()), out.end());
    for (int e = 0; e < soup; ++e) {
      Feature f;
      const Vec3 cp = closest_point_on_triangle(x, walls[e].point, walls[e].b, walls[e].c, f);
      if (norm(cp - x) <= reach) {
        EXPECT_TRUE(std::binary_search(out.begin(), out.end(), static_cast<Index>(e))) << "query " << q << " element " << e;
      }
    }
  }
  return static_cast<double>(total) / 2000.0;
}


// The wall index's two ways to store a part's cells, the dense table of a small box and the
// sorted keys of a large one, both find every triangle within reach of a point (brute force
// over the soup); a query on the dense table finds the same few candidates, far fewer than all.
TEST(WallIndex, DenseTableAndSortedKeysFindEveryTriangleWithinReach) {
  const int soup = 300;
  std::vector<WallElement> walls = triangle_soup(soup, 5);
  WallIndex dense;
  dense.build(walls, 1, 0.005);
  ASSERT_TRUE(dense.dense(0)); // a 10 cm box of 5 mm cells: 24^3 cells for some 2,000 entries
  const double per_query_dense = check_candidates(dense, walls, soup);
  // one more triangle 100 m away makes the box 2e4 cells a side: only the keys are kept
  WallElement far = walls[0];
  far.point = far.point + Vec3{100, 100, 100};
  far.b = far.b + Vec3{100, 100, 100};
  far.c = far.c + Vec3{100, 100, 100};
  walls.push_back(far);
  WallIndex keys;
  keys.build(walls, 1, 0.005);
  ASSERT_FALSE(keys.dense(0));
  const double per_query_keys = check_candidates(keys, walls, soup);
  // a query of reach <= 5 mm visits at most 3^3 cells of 5 mm: a small share of the 300
  EXPECT_LT(per_query_dense, 0.25 * soup);
  EXPECT_LT(per_query_keys, 0.25 * soup);
}

// A part that has turned and moved: its grid stays in the rest frame, and a query (whose far
// parts go first by their bounding sphere at the current pose) must still find every triangle
// within reach of the point, where the triangles are now. A query at the part's old place
// finds none of them.
TEST(WallIndex, AMovedPartsTrianglesAreFoundWhereTheyAreNow) {
  const int soup = 300;
  std::vector<WallElement> rest = triangle_soup(soup, 5);
  for (auto& e : rest) e.part = 1;
  WallIndex index;
  index.build(rest, 2, 0.005);
  RigidState pose;
  pose.rot = rotation_matrix(Vec3{1, 2, 3} * (1 / std::sqrt(14.0)), 0.7);
  pose.d = {0.4, -0.3, 0.2};
  index.set_pose(1, pose);
  std::vector<WallElement> now = rest;
  for (auto& e : now) {
    e.point = pose.rot * e.point + pose.d;
    e.b = pose.rot * e.b + pose.d;
    e.c = pose.rot * e.c + pose.d;
  }
  EXPECT_LT(check_candidates(index, now, soup, pose), 0.25 * soup);
  std::vector<Index> out;
  index.candidates(Vec3{0.05, 0.05, 0.05}, 0.005, out); // the soup's centre at rest: 0.3 m from it now
  EXPECT_TRUE(out.empty());
}

} // namespace
} // namespace rubble
