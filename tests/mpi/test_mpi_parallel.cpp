// rubble::Comm and the RCB decomposition on several MPI ranks (run by mpiexec, see
// CMakeLists.txt): the collectives deliver the right bytes and sums, and the cuts computed
// from points scattered over the ranks are, byte for byte, those one rank computes from the
// whole set (Comm::self()). Every rank runs every test; the test bodies call the collectives
// unconditionally (EXPECT, never ASSERT, before a collective), so a failure on one rank
// cannot leave the others waiting. Rank 0 prints the usual report, the other ranks their
// failures only; the exit status is non-zero on every rank when any rank failed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "parallel_support.hpp"
#include "rubble/parallel/comm.hpp"
#include "rubble/parallel/rcb.hpp"

using namespace rubble;

namespace {

int g_expected_ranks = 0; ///< --expect-ranks=N: the size the launcher was asked for

/// A byte that depends on (a, b, i) and is rarely zero.
std::byte pattern(int a, int b, std::size_t i) {
  return static_cast<std::byte>((a * 131 + b * 31 + static_cast<int>(i) * 7 + 1) % 251);
}

/// Prints the failures of a rank other than 0, with its rank.
class RankFailurePrinter : public ::testing::EmptyTestEventListener {
public:
  explicit RankFailurePrinter(int rank) : rank_(rank) {}
  void OnTestPartResult(const ::testing::TestPartResult& r) override {
    if (r.failed())
      std::fprintf(stderr, "[rank %d] %s:%d: %s\n", rank_, r.file_name() ? r.file_name() : "?",
                   r.line_number(), r.summary());
  }

private:
  int rank_;
};

/// The points of rank r: point i of the global set goes to rank (7 i + i / 13) mod size,
/// except that rank 1 gives its share to rank 0 when there are 3 ranks or more (a rank with
/// no points); odd ranks hold theirs in reverse order.
template <class T> std::vector<T> share(const std::vector<T>& all, int rank, int size) {
  std::vector<T> mine;
  for (std::size_t i = 0; i < all.size(); ++i) {
    int r = static_cast<int>((7 * i + i / 13) % static_cast<std::size_t>(size));
    if (size >= 3 && r == 1) r = 0;
    if (r == rank) mine.push_back(all[i]);
  }
  if (rank % 2 == 1) std::reverse(mine.begin(), mine.end());
  return mine;
}

} // namespace

TEST(MpiComm, WorldHasTheLaunchedRanks) {
  Comm& w = Comm::world();
  EXPECT_TRUE(Comm::mpi_active());
  EXPECT_FALSE(w.serial());
  // not N singletons of one rank each: the launcher's N ranks in one world
  EXPECT_EQ(w.size(), g_expected_ranks);
  EXPECT_EQ(w.root(), w.rank() == 0);
  Comm& s = Comm::self();
  EXPECT_FALSE(s.serial());
  EXPECT_EQ(s.size(), 1);
  EXPECT_EQ(s.rank(), 0);
  w.barrier();
}

TEST(MpiComm, Reductions) {
  Comm& c = Comm::world();
  const int r = c.rank(), n = c.size();
  EXPECT_EQ(c.max(-1.5 * r), 0.0);
  EXPECT_EQ(c.min(-1.5 * r), -1.5 * (n - 1));
  std::vector<double> v{static_cast<double>(r), -static_cast<double>(r), 7.0};
  auto u = v;
  c.min_in_place(v);
  c.max_in_place(u);
  EXPECT_EQ(v, (std::vector<double>{0.0, -(n - 1.0), 7.0}));
  EXPECT_EQ(u, (std::vector<double>{n - 1.0, 0.0, 7.0}));
  // uint64 wraps: every rank adds 2^63 + r
  std::uint64_t want = 0;
  for (int q = 0; q < n; ++q) want += (std::uint64_t{1} << 63) + static_cast<std::uint64_t>(q);
  EXPECT_EQ(c.sum((std::uint64_t{1} << 63) + static_cast<std::uint64_t>(r)), want);
  EXPECT_EQ(c.sum(static_cast<std::int64_t>(-1000000007LL * (r + 1))),
            -1000000007LL * n * (n + 1) / 2);
  EXPECT_TRUE(c.any(r == n - 1));
  EXPECT_FALSE(c.any(false));
  EXPECT_TRUE(c.any(true));
}

TEST(MpiComm, Int128SumEqualsTheSerialSum) {
  Comm& c = Comm::world();
  const int n = c.size();
  // values with both 64-bit halves set (the low halves carry into the high ones), of both
  // signs, and one past 2^100
  const auto value = [](int rank, int k) {
    const int128 hi = static_cast<int128>(0x7000000000000000LL + 977 * rank + k) << 64;
    const int128 lo = static_cast<int128>(0xffffffffffffff00ULL + static_cast<unsigned>(rank));
    const int128 v = hi + lo;
    return k == 1 ? -v : k == 2 ? (static_cast<int128>(1) << 100) + rank : v;
  };
  std::vector<int128> mine(3), want(3, 0);
  for (int k = 0; k < 3; ++k) {
    mine[static_cast<std::size_t>(k)] = value(c.rank(), k);
    for (int q = 0; q < n; ++q) want[static_cast<std::size_t>(k)] += value(q, k);
  }
  EXPECT_TRUE(c.sum(mine[0]) == want[0]);
  c.sum_in_place(mine);
  for (int k = 0; k < 3; ++k)
    EXPECT_TRUE(mine[static_cast<std::size_t>(k)] == want[static_cast<std::size_t>(k)]) << k;
}

TEST(MpiComm, AllgathervConcatenatesInRankOrder) {
  Comm& c = Comm::world();
  const int n = c.size();
  const auto length = [](int r) { return r == 1 ? std::size_t{0} : std::size_t(5 + 3 * r); };
  std::vector<std::byte> mine(length(c.rank()));
  for (std::size_t i = 0; i < mine.size(); ++i) mine[i] = pattern(c.rank(), 0, i);
  std::vector<std::size_t> counts;
  const auto all = c.allgatherv(mine, &counts);
  std::vector<std::byte> want;
  std::vector<std::size_t> want_counts;
  for (int r = 0; r < n; ++r) {
    for (std::size_t i = 0; i < length(r); ++i) want.push_back(pattern(r, 0, i));
    want_counts.push_back(length(r));
  }
  EXPECT_EQ(all, want);
  EXPECT_EQ(counts, want_counts);
  EXPECT_EQ(c.allgatherv(mine), want); // without counts
}

// gatherv: rank 0 gets what allgatherv gives every rank; the others get nothing (frames and
// checkpoints gather the particles on the rank that writes them only).
TEST(MpiComm, GathervConcatenatesInRankOrderOnTheRootOnly) {
  Comm& c = Comm::world();
  const int n = c.size();
  const auto length = [](int r) { return r == 1 ? std::size_t{0} : std::size_t(5 + 3 * r); };
  std::vector<std::byte> mine(length(c.rank()));
  for (std::size_t i = 0; i < mine.size(); ++i) mine[i] = pattern(c.rank(), 0, i);
  std::vector<std::byte> want;
  for (int r = 0; r < n; ++r)
    for (std::size_t i = 0; i < length(r); ++i) want.push_back(pattern(r, 0, i));
  const auto got = c.gatherv(mine);
  if (c.root()) EXPECT_EQ(got, want);
  else EXPECT_TRUE(got.empty());
  EXPECT_THROW((void)c.gatherv(mine, n), CommError); // a root out of range: the caller's bug
}

TEST(MpiComm, AlltoallvDeliversEachMessageToItsRank) {
  Comm& c = Comm::world();
  const int n = c.size(), me = c.rank();
  const auto length = [](int from, int to) { return std::size_t((from * 7 + to * 3) % 11); };
  std::vector<std::vector<std::byte>> send(static_cast<std::size_t>(n));
  for (int to = 0; to < n; ++to)
    for (std::size_t i = 0; i < length(me, to); ++i)
      send[static_cast<std::size_t>(to)].push_back(pattern(me, to, i));
  const auto got = c.alltoallv(send);
  EXPECT_EQ(got.size(), static_cast<std::size_t>(n));
  for (int from = 0; from < n && from < static_cast<int>(got.size()); ++from) {
    std::vector<std::byte> want;
    for (std::size_t i = 0; i < length(from, me); ++i) want.push_back(pattern(from, me, i));
    EXPECT_EQ(got[static_cast<std::size_t>(from)], want) << "from rank " << from;
  }
  EXPECT_THROW(c.alltoallv({}), CommError); // no message for any rank: the caller's bug
}

TEST(MpiComm, BcastFromAnyRoot) {
  Comm& c = Comm::world();
  for (int root : {0, c.size() - 1}) {
    std::vector<std::byte> b(static_cast<std::size_t>(3 + c.rank()), std::byte{0});
    if (c.rank() == root)
      for (std::size_t i = 0; i < b.size(); ++i) b[i] = pattern(root, 9, i);
    c.bcast(b, root);
    std::vector<std::byte> want(static_cast<std::size_t>(3 + root));
    for (std::size_t i = 0; i < want.size(); ++i) want[i] = pattern(root, 9, i);
    EXPECT_EQ(b, want) << "root " << root;
  }
}

TEST(MpiRcb, ScatteredPointsGiveTheCutsOfOneRank) {
  Comm& c = Comm::world();
  const auto all = test::random_points(3000, 21);
  const auto all_w = test::random_weights(3000, 21);
  const auto mine = share(all, c.rank(), c.size());
  const auto mine_w = share(all_w, c.rank(), c.size());
  for (int parts : {2, 3, 4, 7, c.size()}) {
    for (bool weighted : {false, true}) {
      SCOPED_TRACE(testing::Message() << parts << " parts, weighted " << weighted);
      using Weights = std::span<const double>;
      const Weights w = weighted ? Weights(mine_w) : Weights(); // empty: weight 1 each
      const Weights aw = weighted ? Weights(all_w) : Weights();
      const auto spread = Decomposition::build(mine, w, parts, c);
      const auto alone = Decomposition::build(all, aw, parts, Comm::self());
      const auto bytes = spread.serialize();
      EXPECT_EQ(bytes, alone.serialize());
      // and every rank has the same bytes
      std::vector<std::size_t> counts;
      const auto every = c.allgatherv(bytes, &counts);
      std::size_t at = 0;
      for (std::size_t r = 0; r < counts.size(); ++r) {
        EXPECT_EQ(counts[r], bytes.size()) << "rank " << r;
        EXPECT_TRUE(counts[r] == bytes.size() &&
                    std::memcmp(every.data() + at, bytes.data(), bytes.size()) == 0)
            << "rank " << r;
        at += counts[r];
      }
      // the points each part owns, summed over ranks, are the single rank's counts
      std::vector<std::uint64_t> owned(static_cast<std::size_t>(parts), 0), want(owned);
      for (const Vec3& x : mine) ++owned[static_cast<std::size_t>(spread.owner(x))];
      for (const Vec3& x : all) ++want[static_cast<std::size_t>(alone.owner(x))];
      for (std::size_t q = 0; q < owned.size(); ++q) EXPECT_EQ(c.sum(owned[q]), want[q]);
    }
  }
}

TEST(MpiRcb, TooManyPartsThrowsOnEveryRank) {
  Comm& c = Comm::world();
  const auto all = test::random_points(40, 22);
  const auto mine = share(all, c.rank(), c.size());
  EXPECT_THROW((void)Decomposition::build(mine, {}, 41, c), DecompositionError);
  EXPECT_NO_THROW((void)Decomposition::build(mine, {}, 40, c));
  std::vector<double> w(mine.size(), 1.0);
  if (c.rank() == c.size() - 1 && !w.empty()) w[0] = -1; // one bad weight on one rank
  if (c.rank() == c.size() - 1 && w.empty()) w.push_back(1); // or a count mismatch there
  EXPECT_THROW((void)Decomposition::build(mine, w, 2, c), InputError);
  c.barrier(); // every rank got here: none was left inside a collective
}

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv, MpiSession::Start::always);
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--expect-ranks=", 0) == 0) g_expected_ranks = std::atoi(a.c_str() + 15);
  }
  Comm& world = Comm::world();
  if (!world.root()) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new RankFailurePrinter(world.rank()));
  }
  const int rc = RUN_ALL_TESTS();
  return world.any(rc != 0) ? 1 : 0;
}
