// The foundation of domain decomposition without mpirun: rubble::Comm as the communicator of
// one process (every collective the identity; in an MPI build MPI is not initialised here, so
// Comm::world() is the serial one) and the byte packing helpers.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "rubble/parallel/comm.hpp"

using namespace rubble;

namespace {

std::vector<std::byte> bytes_of(const std::string& s) {
  std::vector<std::byte> b(s.size());
  std::memcpy(b.data(), s.data(), s.size());
  return b;
}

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
