// The foundation of domain decomposition without mpirun: rubble::Comm as the communicator of
// one process (every collective the identity; in an MPI build MPI is not initialised here, so
// Comm::world() is the serial one), the byte packing helpers, and the recursive coordinate
// bisection (rubble/parallel/rcb.hpp) on one rank. tests/mpi runs the same on 1-4 ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "parallel_support.hpp"
#include "rubble/parallel/comm.hpp"
#include "rubble/parallel/rcb.hpp"

using namespace rubble;

namespace {

std::vector<std::byte> bytes_of(const std::string& s) {
  std::vector<std::byte> b(s.size());
  std::memcpy(b.data(), s.data(), s.size());
  return b;
}

/// The weight of each part's points.
std::vector<double> loads(const Decomposition& d, const std::vector<Vec3>& p,
                          const std::vector<double>& w) {
  std::vector<double> l(static_cast<std::size_t>(d.parts()), 0.0);
  for (std::size_t i = 0; i < p.size(); ++i)
    l[static_cast<std::size_t>(d.owner(p[i]))] += w.empty() ? 1.0 : w[i];
  return l;
}

/// The regions that hold x (they partition space, so exactly one).
int regions_holding(const Decomposition& d, Vec3 x) {
  int n = 0;
  for (int q = 0; q < d.parts(); ++q) n += d.region(q).contains(x) ? 1 : 0;
  return n;
}

// The bound on a part's load. The cut search refines the bin holding the weighted median
// until the bin holds one point (1000 distinct points: after 2-3 rounds of 256 bins), so a
// cut misses its target by at most half that point's weight w. A part's load passes through
// the cuts above it; the cut above a node of c parts moves each of its parts' shares by
// e / c, so the error is at most w/2 * (1 + 1/2 + 1/4) < w for up to 7 parts. For unit
// weights and 1000 points in 7 parts that is 1 point in 143, 0.7 % of a share, inside the
// 2 % the decomposition promises.
double load_bound(double wmax) { return wmax; }

} // namespace

TEST(Comm, SerialCommunicatorIsTheIdentity) {
  Comm c; // the communicator of one process, whatever the build
  EXPECT_TRUE(c.serial());
  EXPECT_EQ(c.size(), 1);
  EXPECT_EQ(c.rank(), 0);
  EXPECT_TRUE(c.root());
  c.barrier();
  EXPECT_EQ(c.max(-2.5), -2.5);
  EXPECT_EQ(c.min(3.25), 3.25);
  EXPECT_EQ(c.sum(std::numeric_limits<std::uint64_t>::max()),
            std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(c.sum(std::int64_t{-7}), -7);
  EXPECT_TRUE(c.any(true));
  EXPECT_FALSE(c.any(false));
  std::vector<double> v{1.0, -2.0};
  c.min_in_place(v);
  c.max_in_place(v);
  EXPECT_EQ(v, (std::vector<double>{1.0, -2.0}));

  const auto msg = bytes_of("rubble");
  std::vector<std::size_t> counts{99, 98};
  EXPECT_EQ(c.allgatherv(msg, &counts), msg);
  EXPECT_EQ(counts, (std::vector<std::size_t>{6}));
  EXPECT_EQ(c.alltoallv({msg}), (std::vector<std::vector<std::byte>>{msg}));
  EXPECT_THROW(c.alltoallv({msg, msg}), CommError); // two messages for one rank
  auto b = msg;
  c.bcast(b);
  EXPECT_EQ(b, msg);
  EXPECT_THROW(c.bcast(b, 1), CommError);
}

TEST(Comm, WorldAndSelfAreSerialWithoutMpiInit) {
  EXPECT_FALSE(Comm::mpi_active()); // nothing here initialises MPI
  EXPECT_TRUE(Comm::world().serial());
  EXPECT_EQ(Comm::world().size(), 1);
  EXPECT_TRUE(Comm::self().serial());
  EXPECT_EQ(Comm::self().rank(), 0);
  // a session not started by a launcher leaves MPI alone (no singleton init)
  const MpiSession session;
  EXPECT_FALSE(session.owns());
  EXPECT_FALSE(Comm::mpi_active());
}

TEST(Comm, Int128SumKeepsAllBits) {
  Comm c;
  // both 64-bit halves set, and negative: a sum that went through 64 bits would lose them
  const int128 big = (static_cast<int128>(0x0123456789abcdefULL) << 64) | 0xfedcba9876543210ULL;
  EXPECT_TRUE(c.sum(big) == big);
  EXPECT_TRUE(c.sum(-big) == -big);
  std::vector<int128> v{big, -big, 1};
  c.sum_in_place(v);
  EXPECT_TRUE(v[0] == big && v[1] == -big && v[2] == 1);
}

TEST(Comm, MessagesOverAnMpiCountAreRefused) {
  EXPECT_NO_THROW(check_message_bytes(kMaxMessageBytes, "test"));
  try {
    check_message_bytes(kMaxMessageBytes + 1, "Comm::bcast");
    FAIL() << "2^31 bytes accepted";
  } catch (const CommError& e) {
    EXPECT_NE(std::string(e.what()).find("Comm::bcast: 2147483648 bytes"), std::string::npos)
        << e.what();
  }
}

TEST(Comm, PodsRoundTripAndShortBuffersThrow) {
  std::vector<std::byte> buf;
  append_pod(buf, std::int32_t{-5});
  append_pod(buf, 2.5);
  const std::vector<std::uint16_t> three{1, 2, 65535};
  append_pods(buf, std::span<const std::uint16_t>(three));
  ASSERT_EQ(buf.size(), 4u + 8u + 6u);
  std::size_t at = 0;
  EXPECT_EQ(read_pod<std::int32_t>(buf, at), -5);
  EXPECT_EQ(read_pod<double>(buf, at), 2.5);
  for (std::uint16_t x : three) EXPECT_EQ(read_pod<std::uint16_t>(buf, at), x);
  EXPECT_EQ(at, buf.size());
  EXPECT_THROW(read_pod<std::uint8_t>(buf, at), InputError);
  std::size_t bad = buf.size() + 1;
  EXPECT_THROW(read_pod<std::uint8_t>(buf, bad), InputError);
}

TEST(Rcb, EqualWeightsEveryPointOneOwnerLoadsWithinOnePoint) {
  const auto p = test::random_points(1000, 11);
  for (int parts : {2, 3, 4, 7}) {
    SCOPED_TRACE(parts);
    const auto d = Decomposition::build(p, {}, parts, Comm::self());
    EXPECT_EQ(d.parts(), parts);
    EXPECT_EQ(d.cuts().size(), static_cast<std::size_t>(parts - 1));
    for (const Vec3& x : p) ASSERT_EQ(regions_holding(d, x), 1);
    const auto l = loads(d, p, {});
    const double share = 1000.0 / parts;
    for (double li : l) {
      EXPECT_LE(std::abs(li - share), load_bound(1.0)) << li << " of " << share;
      EXPECT_LE(std::abs(li - share), 0.02 * share);
    }
  }
}

TEST(Rcb, EachCutIsAlongTheLongestExtent) {
  // a 1.5 x 1 x 0.5 box: the root cuts x near 0.75 (the median of uniform x), and its
  // children, 0.75 x 1 x 0.5 each, cut y near 0.5. The sample medians scatter by about
  // 0.5 * extent / sqrt(points): 0.024 and 0.022; 0.1 is four times that.
  auto p = test::random_points(1000, 11);
  for (Vec3& x : p) x.x *= 0.75;
  const auto d = Decomposition::build(p, {}, 4, Comm::self());
  const auto c = d.cuts();
  EXPECT_EQ(c[0].axis, 0);
  EXPECT_NEAR(c[0].position, 0.75, 0.1);
  EXPECT_EQ(c[1].axis, 1);
  EXPECT_EQ(c[2].axis, 1);
  EXPECT_NEAR(c[1].position, 0.5, 0.1);
  EXPECT_NEAR(c[2].position, 0.5, 0.1);
}

TEST(Rcb, WeightedLoadsWithinOneHeavyPoint) {
  const auto p = test::random_points(1000, 12);
  const auto w = test::random_weights(1000, 12);
  const double total = std::accumulate(w.begin(), w.end(), 0.0);
  const double wmax = *std::max_element(w.begin(), w.end());
  ASSERT_EQ(wmax, 10.0);
  for (int parts : {2, 3, 4, 7}) {
    SCOPED_TRACE(parts);
    const auto d = Decomposition::build(p, w, parts, Comm::self());
    const auto l = loads(d, p, w);
    for (double li : l) EXPECT_LE(std::abs(li - total / parts), load_bound(wmax)) << li;
  }
}

TEST(Rcb, WeightsMoveTheCut) {
  // weight x on x uniform in [0, 2): the weight below c grows as c^2, half of it lies below
  // sqrt(2) (the unweighted median is 1). The sample's weighted median scatters by about
  // 0.03 for 1000 points; 0.1 is three times that.
  const auto p = test::random_points(1000, 18);
  std::vector<double> w;
  for (const Vec3& x : p) w.push_back(x.x);
  const auto d = Decomposition::build(p, w, 2, Comm::self());
  EXPECT_EQ(d.cuts()[0].axis, 0);
  EXPECT_NEAR(d.cuts()[0].position, std::sqrt(2.0), 0.1);
}

TEST(Rcb, AHeavyPointGetsAPartOfItsOwn) {
  // the weight share would put no point below the first cut (the heavy point at the
  // bottom) or too few above it (at the top): the cut moves so every part gets a point
  const double heavy = 1e6;
  const std::vector<Vec3> bottom{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  for (const auto& w : {std::vector<double>{heavy, 1, 1}, std::vector<double>{1, 1, heavy}}) {
    const auto d = Decomposition::build(bottom, w, 3, Comm::self());
    std::vector<int> owners;
    for (const Vec3& x : bottom) owners.push_back(d.owner(x));
    EXPECT_EQ(owners, (std::vector<int>{0, 1, 2})) << w[0];
  }
}

TEST(Rcb, OwnerAgreesWithRegionEverywhereAndOnTheCuts) {
  const auto p = test::random_points(1000, 13);
  const auto d = Decomposition::build(p, {}, 7, Comm::self());
  // query points outside the points' box too (regions are infinite at the outside)
  const CounterRng rng(99, 3);
  for (std::uint64_t i = 0; i < 2000; ++i) {
    double u[4];
    rng.uniform4(i, u);
    const Vec3 x{-1 + 4 * u[0], -1 + 3 * u[1], -1 + 2.5 * u[2]};
    ASSERT_TRUE(d.region(d.owner(x)).contains(x));
    ASSERT_EQ(regions_holding(d, x), 1);
  }
  // a point exactly on the root cut belongs above it
  const RcbCut root = d.cuts()[0];
  Vec3 on{1.0, 0.5, 0.25};
  (root.axis == 0 ? on.x : root.axis == 1 ? on.y : on.z) = root.position;
  EXPECT_GE(d.owner(on), root.lo_parts);
  EXPECT_EQ(coord(d.region(d.owner(on)).lo, root.axis), root.position);
  EXPECT_EQ(regions_holding(d, on), 1);
  // the outermost regions reach infinity
  EXPECT_EQ(d.region(0).lo.x, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.region(6).hi.x, std::numeric_limits<double>::infinity());
  EXPECT_THROW((void)d.region(7), InputError);
}

TEST(Rcb, CutsDoNotDependOnThePointOrder) {
  auto p = test::random_points(1000, 14);
  auto w = test::random_weights(1000, 14);
  const auto a = Decomposition::build(p, w, 5, Comm::self()).serialize();
  std::reverse(p.begin(), p.end());
  std::reverse(w.begin(), w.end());
  for (std::size_t i = 0; i + 3 < p.size(); i += 4) { // and a shuffle
    std::swap(p[i], p[i + 3]);
    std::swap(w[i], w[i + 3]);
  }
  EXPECT_EQ(Decomposition::build(p, w, 5, Comm::self()).serialize(), a);
}

TEST(Rcb, SerializeRoundTripAndCorruptBytes) {
  const auto p = test::random_points(1000, 15);
  const auto d = Decomposition::build(p, {}, 7, Comm::self());
  const auto bytes = d.serialize();
  EXPECT_EQ(bytes.size(), 12u + 6u * 16u);
  const auto back = Decomposition::deserialize(bytes);
  EXPECT_TRUE(back == d);
  EXPECT_EQ(back.serialize(), bytes);
  for (const Vec3& x : p) ASSERT_EQ(back.owner(x), d.owner(x));

  auto truncated = bytes;
  truncated.pop_back();
  EXPECT_THROW((void)Decomposition::deserialize(truncated), InputError);
  auto magic = bytes;
  magic[0] = std::byte{0};
  EXPECT_THROW((void)Decomposition::deserialize(magic), InputError);
  auto lo_parts = bytes; // the root's lo_parts (after magic, parts, count and its axis)
  const std::int32_t four = 4;
  std::memcpy(lo_parts.data() + 16, &four, 4);
  EXPECT_THROW((void)Decomposition::deserialize(lo_parts), InputError);

  const Decomposition one; // one part: everything at 0
  EXPECT_EQ(one.owner({1e300, -1e300, 0}), 0);
  EXPECT_TRUE(Decomposition::deserialize(one.serialize()) == one);
  EXPECT_TRUE(Decomposition::build(p, {}, 1, Comm::self()) == one);
}

TEST(Rcb, TooManyPartsIsAClearError) {
  const auto p = test::random_points(5, 16);
  const auto expect_error = [](auto&& build, const char* what) {
    try {
      build();
      ADD_FAILURE() << what << ": no error";
    } catch (const DecompositionError& e) {
      const InputError& as_input = e; // the program's exit 2
      EXPECT_NE(std::string(as_input.what()).find("more ranks than the domain can be split into"),
                std::string::npos)
          << e.what();
    }
  };
  expect_error([&] { (void)Decomposition::build(p, {}, 6, Comm::self()); }, "6 parts, 5 points");
  EXPECT_NO_THROW((void)Decomposition::build(p, {}, 5, Comm::self()));
  const std::vector<Vec3> same(10, Vec3{1, 2, 3});
  expect_error([&] { (void)Decomposition::build(same, {}, 2, Comm::self()); }, "identical");
  // four points, three at one place: 3 parts cannot each get one
  const std::vector<Vec3> stack{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {1, 0, 0}};
  expect_error([&] { (void)Decomposition::build(stack, {}, 3, Comm::self()); }, "stack");
  EXPECT_NO_THROW((void)Decomposition::build(stack, {}, 2, Comm::self()));
}

TEST(Rcb, BadPointsAndWeightsAreRefused) {
  const auto p = test::random_points(10, 17);
  EXPECT_THROW((void)Decomposition::build(p, std::vector<double>(9, 1.0), 2, Comm::self()),
               InputError);
  auto w = std::vector<double>(10, 1.0);
  w[3] = -1;
  EXPECT_THROW((void)Decomposition::build(p, w, 2, Comm::self()), InputError);
  EXPECT_THROW((void)Decomposition::build(p, std::vector<double>(10, 0.0), 2, Comm::self()),
               InputError);
  auto q = p;
  q[4].y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)Decomposition::build(q, {}, 2, Comm::self()), InputError);
  EXPECT_THROW((void)Decomposition::build(p, {}, 0, Comm::self()), InputError);
}
