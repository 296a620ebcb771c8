// ParticleStore: validation, derived mass and inertia, removal/compaction and permutation
// keeping every field with its id.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rubble/core/error.hpp"
#include "rubble/particles/particle_store.hpp"
#include "test_support.hpp"

namespace rubble {
namespace {

ParticleInit make(double r, double x, ParticleId id = 0) {
  ParticleInit p;
  p.radius = r;
  p.density = 2000;
  p.position = {x, 2 * x, 3 * x};
  p.velocity = {-x, 0.5, 0};
  p.angular_velocity = {0, 0, 10 * x};
  p.material = static_cast<MaterialId>(id % 3);
  p.id = id;
  return p;
}

/// Every per-particle value that must travel with the id.
struct Row {
  Vec3 x, v, w, f, t;
  double r, m, im, ii, s;
  MaterialId mat;
};
Row row(const ParticleStore& ps, Index i, std::size_t field) {
  return {ps.x()[i], ps.v()[i], ps.w()[i], ps.f()[i], ps.t()[i], ps.radius()[i], ps.mass()[i],
          ps.inv_mass()[i], ps.inv_inertia()[i], ps.state(field)[i], ps.material()[i]};
}
void expect_same(const Row& a, const Row& b, ParticleId id) {
  EXPECT_EQ(a.x, b.x) << "id " << id;
  EXPECT_EQ(a.v, b.v) << "id " << id;
  EXPECT_EQ(a.w, b.w) << "id " << id;
  EXPECT_EQ(a.f, b.f) << "id " << id;
  EXPECT_EQ(a.t, b.t) << "id " << id;
  EXPECT_EQ(a.r, b.r) << "id " << id;
  EXPECT_EQ(a.m, b.m) << "id " << id;
  EXPECT_EQ(a.im, b.im) << "id " << id;
  EXPECT_EQ(a.ii, b.ii) << "id " << id;
  EXPECT_EQ(a.s, b.s) << "id " << id;
  EXPECT_EQ(a.mat, b.mat) << "id " << id;
}

TEST(ParticleStore, AddAssignsIdsAndDerivesMassAndInertia) {
  ParticleStore ps;
  EXPECT_EQ(ps.add(make(1e-3, 0.1)), 0u);
  EXPECT_EQ(ps.add(make(2e-3, 0.2)), 1u);
  EXPECT_EQ(ps.add(make(3e-3, 0.3, 10)), 2u); // explicit id
  EXPECT_EQ(ps.add(make(1e-3, 0.4)), 3u);     // continues after the largest id
  EXPECT_EQ(ps.id()[0], 1u);
  EXPECT_EQ(ps.id()[1], 2u);
  EXPECT_EQ(ps.id()[2], 10u);
  EXPECT_EQ(ps.id()[3], 11u);
  EXPECT_EQ(ps.add(make(1e-3, 0.5, 5)), 4u); // a free lower id is fine
  // mass rho 4/3 pi r^3, inertia of a solid sphere 2/5 m r^2 (1e-15: one rounding each)
  for (Index i = 0; i < ps.size(); ++i) {
    const double r = ps.radius()[i];
    const double m = 2000 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    EXPECT_LT(test::rel_err(ps.mass()[i], m), 1e-15);
    EXPECT_LT(test::rel_err(ps.inertia(i), 0.4 * m * r * r), 1e-15);
    EXPECT_LT(test::rel_err(ps.inv_mass()[i], 1 / m), 1e-15);
  }
}

// A distributed run: a rank that does not add a particle skips its id, so that the next id is
// the one every other rank hands out (ids 1, 2 added, 3 skipped, 4 added; an explicit id 20
// skipped moves the counter past it, as add() would).
TEST(ParticleStore, SkippedIdsAreTheIdsAddWouldHaveGiven) {
  ParticleStore ps, all;
  for (int k = 0; k < 4; ++k) {
    (void)all.add(make(1e-3, 0.1 * k));
    if (k == 2) ps.skip_id();
    else (void)ps.add(make(1e-3, 0.1 * k));
  }
  ASSERT_EQ(ps.size(), 3u);
  EXPECT_EQ(ps.id()[2], all.id()[3]);
  EXPECT_EQ(ps.id()[2], 4u);
  ps.skip_id(20);
  (void)all.add(make(1e-3, 0.5, 20));
  EXPECT_EQ(ps.next_id(), all.next_id());
  EXPECT_EQ(ps.next_id(), 21u);
}

// empty_like: the fields and the id counter without the particles; a packed particle
// unpacks into it with every field.
TEST(ParticleStore, EmptyLikeTakesPackedParticlesWithEveryField) {
  ParticleStore ps;
  const std::size_t f = ps.add_state_field("damage", 0.25);
  const std::size_t g = ps.add_id_field("family");
  (void)ps.add(make(1e-3, 0.1));
  (void)ps.add(make(2e-3, 0.2));
  ps.state(f)[1] = 0.75;
  ps.id_state(g)[1] = 7;
  ParticleStore copy = ps.empty_like();
  EXPECT_EQ(copy.size(), 0u);
  EXPECT_EQ(copy.next_id(), ps.next_id());
  EXPECT_EQ(copy.state_names(), ps.state_names());
  EXPECT_EQ(copy.id_field_names(), ps.id_field_names());
  std::vector<std::byte> bytes;
  ps.pack(1, bytes);
  std::size_t off = 0;
  const Index i = copy.unpack(bytes, off);
  EXPECT_EQ(off, bytes.size());
  expect_same(row(copy, i, f), row(ps, 1, f), 2);
  EXPECT_EQ(copy.id()[i], 2u);
  EXPECT_EQ(copy.id_state(g)[i], 7u);
  (void)copy.add(make(1e-3, 0.3)); // a new particle gets the state field's fill
  EXPECT_EQ(copy.state(f)[1], 0.25);
}

TEST(ParticleStore, RejectsInvalidParticles) {
  ParticleStore ps;
  ps.add(make(1e-3, 0.1, 7));
  auto msg = [&](const ParticleInit& p) {
    try {
      ps.add(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg(make(1e-3, 0.2, 7)).find("id 7 used twice"), std::string::npos);
  EXPECT_NE(msg(make(-1e-3, 0.2)).find("radius"), std::string::npos);
  EXPECT_NE(msg(make(0.0, 0.2)).find("radius"), std::string::npos);
  auto p = make(1e-3, 0.2);
  p.density = 0;
  EXPECT_NE(msg(p).find("density"), std::string::npos);
  p = make(1e-3, 0.2);
  p.position.y = NAN;
  EXPECT_NE(msg(p).find("non-finite"), std::string::npos);
  p = make(1e-3, 0.2);
  p.velocity.z = INFINITY;
  EXPECT_NE(msg(p).find("non-finite"), std::string::npos);
  EXPECT_EQ(ps.size(), 1u);
}

TEST(ParticleStore, RemoveCompactAndPermuteKeepFieldsWithIds) {
  ParticleStore ps;
  const std::size_t field = ps.add_state_field("damage", -1.0);
  for (int k = 0; k < 20; ++k) ps.add(make(1e-3 * (1 + k % 4), 0.01 * k));
  EXPECT_EQ(ps.state(field)[5], -1.0); // filled
  EXPECT_EQ(ps.add_state_field("damage"), field); // same name, same slot
  EXPECT_THROW((void)ps.state_field("energy"), InputError);
  for (Index i = 0; i < ps.size(); ++i) {
    ps.f()[i] = {1.0 * i, 0, 0};
    ps.t()[i] = {0, 2.0 * i, 0};
    ps.state(field)[i] = 0.5 * i;
  }
  std::vector<Row> before(ps.size() + 1);
  for (Index i = 0; i < ps.size(); ++i) before[ps.id()[i]] = row(ps, i, field);

  // remove every third particle
  for (Index i = 0; i < ps.size(); i += 3) ps.mark_removed(i);
  ps.mark_removed(0); // marking twice counts once
  EXPECT_EQ(ps.removed_count(), 7u);
  EXPECT_TRUE(ps.removed(3));
  EXPECT_EQ(ps.compact(), 7u);
  EXPECT_EQ(ps.size(), 13u);
  EXPECT_EQ(ps.removed_count(), 0u);
  ParticleId prev = 0;
  for (Index i = 0; i < ps.size(); ++i) {
    EXPECT_NE((ps.id()[i] - 1) % 3, 0u) << "removed particle " << ps.id()[i] << " still there";
    EXPECT_GT(ps.id()[i], prev); // order of the rest kept
    prev = ps.id()[i];
    EXPECT_FALSE(ps.removed(i));
    expect_same(row(ps, i, field), before[ps.id()[i]], ps.id()[i]);
  }
  EXPECT_EQ(ps.compact(), 0u);

  // permute: new index k holds old index perm[k]
  std::vector<Index> perm(ps.size());
  for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = static_cast<Index>((5 * k + 3) % perm.size());
  std::vector<ParticleId> ids_before(ps.id(), ps.id() + ps.size());
  ps.mark_removed(static_cast<Index>(perm[4])); // a mark travels with its particle
  ps.permute(perm);
  for (Index k = 0; k < ps.size(); ++k) {
    EXPECT_EQ(ps.id()[k], ids_before[perm[k]]);
    expect_same(row(ps, k, field), before[ps.id()[k]], ps.id()[k]);
  }
  EXPECT_TRUE(ps.removed(4));
  EXPECT_EQ(ps.removed_count(), 1u);

  // ids are never reused: the next automatic id is above every id ever given
  const Index i = ps.add(make(1e-3, 1.0));
  EXPECT_EQ(ps.id()[i], 21u);
  EXPECT_EQ(ps.state(field)[i], -1.0);
}

// Ids given out of order (a written state after a spatial sort) are checked against the ids
// in the store by lookup; a compaction drops ids, which may then be given again.
TEST(ParticleStore, UnorderedIdsAreCheckedAfterCompaction) {
  ParticleStore ps;
  for (ParticleId id : {10u, 5u, 3u, 8u}) ps.add(make(1e-3, 0.1, id));
  EXPECT_EQ(ps.size(), 4u);
  EXPECT_THROW(ps.add(make(1e-3, 0.1, 5)), InputError);
  ps.mark_removed(1); // id 5
  EXPECT_EQ(ps.compact(), 1u);
  EXPECT_NO_THROW(ps.add(make(1e-3, 0.1, 5)));
  EXPECT_THROW(ps.add(make(1e-3, 0.1, 3)), InputError);
  EXPECT_THROW(ps.add(make(1e-3, 0.1, 5)), InputError);
  const Index i = ps.add(make(1e-3, 0.1)); // no id: the next after the largest
  EXPECT_EQ(ps.id()[i], 11u);
  EXPECT_THROW(ps.add(make(1e-3, 0.1, 11)), InputError);
}

// A written state's ids come in the order of its spatial sort, so every id is checked against
// the ids known: dense ids (1..n, as rubble numbers them) in a bitmap of n bits, which the
// store's bytes count. 44 bytes a particle in a hash set were a tenth of the 1M bed's 400-byte
// budget (issue 11, item 5). Ids far apart still work, in a hash set.
TEST(ParticleStore, KnownIdsCostABitEachAndFarIdsStillWork) {
  constexpr ParticleId n = 100000;
  ParticleStore up, down;
  for (ParticleId k = 1; k <= n; ++k) {
    up.add(make(1e-3, 0.1, k));         // ascending: nothing to check
    down.add(make(1e-3, 0.1, n + 1 - k)); // descending: each id checked
  }
  // the bitmap: n / 8 bytes and a word
  EXPECT_LE(down.bytes() - up.bytes(), n / 8 + 8);
  EXPECT_GE(down.bytes() - up.bytes(), n / 8);
  EXPECT_THROW(down.add(make(1e-3, 0.1, 777)), InputError);
  EXPECT_THROW(down.add(make(1e-3, 0.1, n)), InputError);
  // an id far beyond the others turns the bitmap into a hash set; every check still holds
  down.add(make(1e-3, 0.1, 1'000'000'000'000'000ull));
  EXPECT_THROW(down.add(make(1e-3, 0.1, 1'000'000'000'000'000ull)), InputError);
  EXPECT_THROW(down.add(make(1e-3, 0.1, 42)), InputError);
  EXPECT_NO_THROW(down.add(make(1e-3, 0.1, n + 5)));
  EXPECT_THROW(down.add(make(1e-3, 0.1, n + 5)), InputError);
  EXPECT_EQ(down.size(), n + 2);
}

} // namespace
} // namespace rubble
