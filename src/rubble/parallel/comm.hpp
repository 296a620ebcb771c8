#pragma once
/// \file
/// rubble::Comm: the few collectives domain decomposition needs, over an MPI communicator or,
/// in a build without MPI (or a program that never initialised it), over one process: size 1,
/// rank 0, every collective the identity. Engine code calls it unconditionally.
///
/// Every collective must be called by all ranks of the communicator, in the same order, with
/// the same lengths where a length is asked to agree, from the thread that initialised MPI
/// (MPI_THREAD_FUNNELED: OpenMP threads never call it). A message too long for an MPI count is
/// detected by every rank alike, so all ranks throw CommError together and none is left
/// waiting; a wrong argument (a root out of range, send.size() != size()) is the caller's bug
/// and throws before any communication.
///
/// Results that must not depend on the rank count use exact operations only: integer sums
/// (modular, hence associative), 128-bit integer sums, and min / max of doubles (exact; only
/// NaN and the sign of a zero are order-dependent, so callers keep those out).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "rubble/core/error.hpp"

#ifdef RUBBLE_HAVE_MPI
#include <mpi.h>
#endif

namespace rubble {

/// A signed 128-bit integer (a GCC / Clang extension; __extension__ keeps -Wpedantic quiet).
__extension__ typedef __int128 int128;

/// The largest message in bytes one call may move to or from one rank: MPI counts and
/// displacements are int. Larger messages are refused with CommError (not split).
inline constexpr std::size_t kMaxMessageBytes = 2147483647; // INT_MAX

/// An error in a collective: a message over kMaxMessageBytes (thrown by every rank of the
/// communicator alike) or a bad argument (thrown by the rank that passed it).
class CommError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Throws CommError naming `what` when `bytes` exceeds kMaxMessageBytes.
void check_message_bytes(std::size_t bytes, const char* what);

class Comm {
public:
  /// The serial communicator: one process, no MPI behind it.
  Comm() = default;
#ifdef RUBBLE_HAVE_MPI
  /// Wraps `comm` without owning it (the caller frees it after the last use, if at all).
  /// MPI must be initialised.
  explicit Comm(MPI_Comm comm);
  /// The wrapped communicator; MPI_COMM_NULL for the serial one.
  [[nodiscard]] MPI_Comm handle() const { return comm_; }
#endif

  /// All processes: MPI_COMM_WORLD while MPI is initialised (and not finalised), else the
  /// serial communicator. The reference stays valid for the whole program.
  static Comm& world();
  /// This process alone: MPI_COMM_SELF while MPI is initialised, else the serial one. A
  /// computation on `self()` is what one rank would compute holding all the data.
  static Comm& self();
  /// True when MPI is compiled in, initialised and not finalised.
  static bool mpi_active();

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  [[nodiscard]] bool root() const { return rank_ == 0; }
  /// True when no MPI communicator is behind this one (the collectives are the identity).
  [[nodiscard]] bool serial() const;

  void barrier();

  // ---- reductions: every rank gets the result ----
  double max(double v);
  double min(double v);
  /// Elementwise min / max over ranks, in place; every rank passes the same length.
  void min_in_place(std::span<double> v);
  void max_in_place(std::span<double> v);
  std::uint64_t sum(std::uint64_t v); ///< modulo 2^64
  std::int64_t sum(std::int64_t v);   ///< the caller keeps it from overflowing
  /// Exact sum of 128-bit integers (modulo 2^128): integer addition is associative and
  /// commutative, so the result does not depend on the rank count or the reduction order.
  int128 sum(int128 v);
  /// Elementwise exact 128-bit sum over ranks, in place; every rank passes the same length.
  void sum_in_place(std::span<int128> v);
  /// True when `v` is true on any rank.
  bool any(bool v);

  // ---- data movement (bytes) ----
  /// The concatenation of every rank's `local` in rank order, on every rank. `counts`, when
  /// given, receives each rank's byte count.
  std::vector<std::byte> allgatherv(std::span<const std::byte> local,
                                    std::vector<std::size_t>* counts = nullptr);
  /// Every rank's bytes in rank order on rank `root` (MPI_Gatherv); the others get none.
  std::vector<std::byte> gatherv(std::span<const std::byte> local, int root = 0);
  /// send[r] goes to rank r (send.size() must be size()); returns what each rank sent to
  /// this one, indexed by source rank.
  std::vector<std::vector<std::byte>> alltoallv(const std::vector<std::vector<std::byte>>& send);
  /// The same when each rank already knows what it receives: recv_bytes[r] from rank r (the
  /// ghost updates between builds). One MPI call instead of three; a wrong size is a bug.
  std::vector<std::vector<std::byte>> alltoallv(const std::vector<std::vector<std::byte>>& send,
                                                std::span<const std::size_t> recv_bytes);
  /// `data` of rank `root` replaces `data` on every rank (resized to fit).
  void bcast(std::vector<std::byte>& data, int root = 0);

private:
  int rank_ = 0;
  int size_ = 1;
#ifdef RUBBLE_HAVE_MPI
  MPI_Comm comm_ = MPI_COMM_NULL;
#endif
};

/// RAII for MPI in a program's main: initialises MPI with MPI_THREAD_FUNNELED (OpenMP threads
/// inside a rank, MPI calls from the main thread only) unless it is initialised already, and
/// finalises it when destroyed if it initialised it. Without MPI it does nothing.
///
/// By default (Start::when_launched) MPI is initialised only when an MPI launcher started the
/// process (mpirun / mpiexec, srun: their environment variables say so). A program started
/// alone is a world of one rank, which Comm's serial communicator is, and skips the singleton
/// MPI_Init (about half a second with Open MPI 4.1, and a daemon it forks). Start::always
/// initialises in every case.
struct MpiSession {
  enum class Start { when_launched, always };
  MpiSession(int& argc, char**& argv, Start start = Start::when_launched);
  explicit MpiSession(Start start = Start::when_launched);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  /// True when this session initialised MPI (and so finalises it).
  [[nodiscard]] bool owns() const { return owns_; }

  /// Ends all ranks with `code` (MPI_Abort on MPI_COMM_WORLD; std::exit without MPI). For an
  /// error found on some ranks only, where finalising would wait forever for the others.
  [[noreturn]] static void abort(int code);

private:
  void init(int* argc, char*** argv, Start start);
  static bool mpi_initialised_anywhere();
  bool owns_ = false; ///< this session called MPI_Init_thread, so it finalises
};

// ---- packing plain data into byte vectors ----

/// Appends the bytes of `v` (trivially copyable) to `out`.
template <class T> void append_pod(std::vector<std::byte>& out, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

/// Appends the bytes of every element of `v`.
template <class T> void append_pods(std::vector<std::byte>& out, std::span<const T> v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const auto* p = reinterpret_cast<const std::byte*>(v.data());
  out.insert(out.end(), p, p + v.size_bytes());
}

/// Reads a T at `offset` of `in` and advances `offset`; throws InputError when `in` is too
/// short (the bytes came from another program, a file or a rank: never trusted).
template <class T> T read_pod(std::span<const std::byte> in, std::size_t& offset) {
  static_assert(std::is_trivially_copyable_v<T>);
  if (offset > in.size() || in.size() - offset < sizeof(T))
    throw InputError("read_pod: " + std::to_string(sizeof(T)) + " bytes wanted at offset " +
                     std::to_string(offset) + " of a " + std::to_string(in.size()) +
                     "-byte buffer");
  T v;
  std::memcpy(&v, in.data() + offset, sizeof(T));
  offset += sizeof(T);
  return v;
}

} // namespace rubble
