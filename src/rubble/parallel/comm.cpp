#include "rubble/parallel/comm.hpp"

#include <cstdlib>
#include <numeric>

namespace rubble {

void check_message_bytes(std::size_t bytes, const char* what) {
  if (bytes > kMaxMessageBytes)
    throw CommError(std::string(what) + ": " + std::to_string(bytes) + " bytes exceed the " +
                    std::to_string(kMaxMessageBytes) +
                    " bytes one MPI message can hold (MPI counts are int)");
}

#ifdef RUBBLE_HAVE_MPI

namespace {

/// The MPI reduction of 128-bit integers: unsigned (wrapping, so never undefined) and through
/// memcpy (MPI's buffers need not be 16-byte aligned).
void int128_sum_op(void* in, void* inout, int* len, MPI_Datatype*) {
  __extension__ typedef unsigned __int128 u128;
  const auto* a = static_cast<const std::byte*>(in);
  auto* b = static_cast<std::byte*>(inout);
  for (int i = 0; i < *len; ++i) {
    u128 x, y;
    std::memcpy(&x, a + 16 * i, 16);
    std::memcpy(&y, b + 16 * i, 16);
    y += x;
    std::memcpy(b + 16 * i, &y, 16);
  }
}

/// A 16-byte datatype and the commutative sum over it, freed at the end of the call. A
/// contiguous type (not pairs of uint64) so that MPI never splits a value between segments.
class Int128Sum {
public:
  Int128Sum() {
    MPI_Type_contiguous(16, MPI_BYTE, &type_);
    MPI_Type_commit(&type_);
    MPI_Op_create(&int128_sum_op, /*commute=*/1, &op_);
  }
  ~Int128Sum() {
    MPI_Op_free(&op_);
    MPI_Type_free(&type_);
  }
  Int128Sum(const Int128Sum&) = delete;
  Int128Sum& operator=(const Int128Sum&) = delete;
  [[nodiscard]] MPI_Datatype type() const { return type_; }
  [[nodiscard]] MPI_Op op() const { return op_; }

private:
  MPI_Datatype type_ = MPI_DATATYPE_NULL;
  MPI_Op op_ = MPI_OP_NULL;
};

/// Byte counts and displacements as MPI wants them; the caller checked the total.
void int_counts(const std::vector<std::uint64_t>& counts, std::vector<int>& c,
                std::vector<int>& displs) {
  c.resize(counts.size());
  displs.resize(counts.size());
  std::uint64_t at = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    c[r] = static_cast<int>(counts[r]);
    displs[r] = static_cast<int>(at);
    at += counts[r];
  }
}

} // namespace

Comm::Comm(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

bool Comm::mpi_active() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  return initialized && !finalized;
}

Comm& Comm::world() {
  if (mpi_active()) {
    static Comm world(MPI_COMM_WORLD);
    return world;
  }
  static Comm serial;
  return serial;
}

Comm& Comm::self() {
  if (mpi_active()) {
    static Comm self(MPI_COMM_SELF);
    return self;
  }
  static Comm serial;
  return serial;
}

bool Comm::serial() const { return comm_ == MPI_COMM_NULL; }

void Comm::barrier() {
  if (!serial()) MPI_Barrier(comm_);
}

double Comm::max(double v) {
  if (!serial()) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, comm_);
  return v;
}

double Comm::min(double v) {
  if (!serial()) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MIN, comm_);
  return v;
}

void Comm::min_in_place(std::span<double> v) {
  if (serial() || v.empty()) return;
  check_message_bytes(v.size_bytes(), "Comm::min_in_place");
  MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_MIN, comm_);
}

void Comm::max_in_place(std::span<double> v) {
  if (serial() || v.empty()) return;
  check_message_bytes(v.size_bytes(), "Comm::max_in_place");
  MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_MAX, comm_);
}

std::uint64_t Comm::sum(std::uint64_t v) {
  if (!serial()) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_UINT64_T, MPI_SUM, comm_);
  return v;
}

std::int64_t Comm::sum(std::int64_t v) {
  if (!serial()) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT64_T, MPI_SUM, comm_);
  return v;
}

int128 Comm::sum(int128 v) {
  sum_in_place(std::span<int128>(&v, 1));
  return v;
}

void Comm::sum_in_place(std::span<int128> v) {
  if (serial() || v.empty()) return;
  check_message_bytes(v.size_bytes(), "Comm::sum_in_place");
  const Int128Sum sum;
  MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), sum.type(), sum.op(), comm_);
}

bool Comm::any(bool v) {
  int x = v ? 1 : 0;
  if (!serial()) MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_INT, MPI_LOR, comm_);
  return x != 0;
}

namespace {

/// Every rank's byte count of a gather, on every rank (so that every rank refuses a message too
/// long alike).
std::vector<std::uint64_t> gather_counts(std::uint64_t mine, MPI_Comm comm, int ranks, const char* what) {
  std::vector<std::uint64_t> n(static_cast<std::size_t>(ranks));
  MPI_Allgather(&mine, 1, MPI_UINT64_T, n.data(), 1, MPI_UINT64_T, comm);
  check_message_bytes(std::accumulate(n.begin(), n.end(), std::uint64_t{0}), what);
  return n;
}

/// The exchange of alltoallv once each rank knows what it sends (sn) and receives (rn).
std::vector<std::vector<std::byte>> exchange(const std::vector<std::vector<std::byte>>& send,
                                             const std::vector<std::uint64_t>& sn,
                                             const std::vector<std::uint64_t>& rn, MPI_Comm comm) {
  const std::size_t p = send.size();
  std::vector<int> sc, sd, rc, rd;
  int_counts(sn, sc, sd);
  int_counts(rn, rc, rd);
  std::vector<std::byte> sbuf(std::accumulate(sn.begin(), sn.end(), std::uint64_t{0})),
      rbuf(std::accumulate(rn.begin(), rn.end(), std::uint64_t{0}));
  for (std::size_t r = 0; r < p; ++r)
    if (!send[r].empty()) std::memcpy(sbuf.data() + sd[r], send[r].data(), send[r].size());
  MPI_Alltoallv(sbuf.data(), sc.data(), sd.data(), MPI_BYTE, rbuf.data(), rc.data(), rd.data(), MPI_BYTE, comm);
  std::vector<std::vector<std::byte>> out(p);
  for (std::size_t r = 0; r < p; ++r) out[r].assign(rbuf.begin() + rd[r], rbuf.begin() + rd[r] + rc[r]);
  return out;
}

} // namespace

std::vector<std::byte> Comm::allgatherv(std::span<const std::byte> local,
                                        std::vector<std::size_t>* counts) {
  if (serial()) {
    if (counts) counts->assign(1, local.size());
    return {local.begin(), local.end()};
  }
  const std::uint64_t mine = local.size();
  const auto n = gather_counts(mine, comm_, size_, "Comm::allgatherv (all ranks together)");
  std::vector<int> c, displs;
  int_counts(n, c, displs);
  std::vector<std::byte> out(std::accumulate(n.begin(), n.end(), std::uint64_t{0}));
  MPI_Allgatherv(local.data(), static_cast<int>(mine), MPI_BYTE, out.data(), c.data(),
                 displs.data(), MPI_BYTE, comm_);
  if (counts) counts->assign(n.begin(), n.end());
  return out;
}

std::vector<std::byte> Comm::gatherv(std::span<const std::byte> local, int root) {
  if (root < 0 || root >= size_) throw CommError("Comm::gatherv: root " + std::to_string(root) + " out of range");
  if (serial()) return {local.begin(), local.end()};
  const std::uint64_t mine = local.size();
  const auto n = gather_counts(mine, comm_, size_, "Comm::gatherv (all ranks together)");
  std::vector<int> c, displs;
  int_counts(n, c, displs);
  std::vector<std::byte> out(rank_ == root ? std::accumulate(n.begin(), n.end(), std::uint64_t{0}) : 0);
  MPI_Gatherv(local.data(), static_cast<int>(mine), MPI_BYTE, out.data(), c.data(), displs.data(), MPI_BYTE, root,
              comm_);
  return out;
}

std::vector<std::vector<std::byte>> Comm::alltoallv(
    const std::vector<std::vector<std::byte>>& send) {
  if (send.size() != static_cast<std::size_t>(size_))
    throw CommError("Comm::alltoallv: " + std::to_string(send.size()) + " messages for " +
                    std::to_string(size_) + " ranks");
  if (serial()) return send;
  const auto p = static_cast<std::size_t>(size_);
  std::vector<std::uint64_t> sn(p), rn(p);
  for (std::size_t r = 0; r < p; ++r) sn[r] = send[r].size();
  MPI_Alltoall(sn.data(), 1, MPI_UINT64_T, rn.data(), 1, MPI_UINT64_T, comm_);
  const std::uint64_t stotal = std::accumulate(sn.begin(), sn.end(), std::uint64_t{0});
  const std::uint64_t rtotal = std::accumulate(rn.begin(), rn.end(), std::uint64_t{0});
  // each rank knows its own totals only: agree before anyone throws
  if (any(stotal > kMaxMessageBytes || rtotal > kMaxMessageBytes))
    throw CommError("Comm::alltoallv: some rank sends or receives more than " +
                    std::to_string(kMaxMessageBytes) + " bytes (MPI counts are int); this rank "
                    "sends " + std::to_string(stotal) + " and receives " +
                    std::to_string(rtotal));
  return exchange(send, sn, rn, comm_);
}

std::vector<std::vector<std::byte>> Comm::alltoallv(const std::vector<std::vector<std::byte>>& send,
                                                    std::span<const std::size_t> recv_bytes) {
  if (send.size() != static_cast<std::size_t>(size_) || recv_bytes.size() != send.size())
    throw CommError("Comm::alltoallv: " + std::to_string(send.size()) + " messages and " +
                    std::to_string(recv_bytes.size()) + " sizes for " + std::to_string(size_) + " ranks");
  if (serial()) return send;
  std::vector<std::uint64_t> sn(send.size()), rn(recv_bytes.begin(), recv_bytes.end());
  for (std::size_t r = 0; r < send.size(); ++r) sn[r] = send[r].size();
  const std::uint64_t stotal = std::accumulate(sn.begin(), sn.end(), std::uint64_t{0});
  const std::uint64_t rtotal = std::accumulate(rn.begin(), rn.end(), std::uint64_t{0});
  if (stotal > kMaxMessageBytes || rtotal > kMaxMessageBytes)
    throw CommError("Comm::alltoallv: more than " + std::to_string(kMaxMessageBytes) + " bytes (MPI counts are int)");
  return exchange(send, sn, rn, comm_);
}

void Comm::bcast(std::vector<std::byte>& data, int root) {
  if (root < 0 || root >= size_)
    throw CommError("Comm::bcast: root " + std::to_string(root) + " of " +
                    std::to_string(size_) + " ranks");
  if (serial()) return;
  std::uint64_t n = data.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, root, comm_);
  check_message_bytes(n, "Comm::bcast"); // every rank has the root's size: all refuse alike
  if (rank_ != root) data.resize(n);
  MPI_Bcast(data.data(), static_cast<int>(n), MPI_BYTE, root, comm_);
}

namespace {

/// True when a launcher (mpirun / mpiexec of Open MPI or MPICH, srun with PMI or PMIx) started
/// this process. A process started alone needs no MPI: its world has one rank, which the serial
/// communicator is, and a singleton MPI_Init costs about half a second (Open MPI 4.1).
bool started_by_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE",
                        "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

} // namespace

void MpiSession::init(int* argc, char*** argv, Start start) {
  if (mpi_initialised_anywhere()) return;
  if (start == Start::when_launched && !started_by_launcher()) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  owns_ = true;
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    owns_ = false;
    throw CommError("MPI provides thread level " + std::to_string(provided) +
                    ", below MPI_THREAD_FUNNELED that OpenMP threads inside a rank need");
  }
}

bool MpiSession::mpi_initialised_anywhere() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  return initialized != 0;
}

MpiSession::~MpiSession() {
  if (!owns_) return;
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

void MpiSession::abort(int code) {
  if (Comm::mpi_active()) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

#else // no MPI: one process, every collective the identity

bool Comm::mpi_active() { return false; }
Comm& Comm::world() {
  static Comm serial;
  return serial;
}
Comm& Comm::self() { return world(); }
bool Comm::serial() const { return true; }
void Comm::barrier() {}
double Comm::max(double v) { return v; }
double Comm::min(double v) { return v; }
void Comm::min_in_place(std::span<double>) {}
void Comm::max_in_place(std::span<double>) {}
std::uint64_t Comm::sum(std::uint64_t v) { return v; }
std::int64_t Comm::sum(std::int64_t v) { return v; }
int128 Comm::sum(int128 v) { return v; }
void Comm::sum_in_place(std::span<int128>) {}
bool Comm::any(bool v) { return v; }

std::vector<std::byte> Comm::allgatherv(std::span<const std::byte> local,
                                        std::vector<std::size_t>* counts) {
  if (counts) counts->assign(1, local.size());
  return {local.begin(), local.end()};
}

std::vector<std::vector<std::byte>> Comm::alltoallv(const std::vector<std::vector<std::byte>>& send,
                                                    std::span<const std::size_t> recv_bytes) {
  if (send.size() != 1 || recv_bytes.size() != 1)
    throw CommError("Comm::alltoallv: " + std::to_string(send.size()) + " messages for 1 rank");
  return send;
}

std::vector<std::byte> Comm::gatherv(std::span<const std::byte> local, int root) {
  if (root != 0) throw CommError("Comm::gatherv: root " + std::to_string(root) + " of 1 rank");
  return {local.begin(), local.end()};
}

std::vector<std::vector<std::byte>> Comm::alltoallv(
    const std::vector<std::vector<std::byte>>& send) {
  if (send.size() != 1)
    throw CommError("Comm::alltoallv: " + std::to_string(send.size()) + " messages for 1 rank");
  return send;
}

void Comm::bcast(std::vector<std::byte>&, int root) {
  if (root != 0) throw CommError("Comm::bcast: root " + std::to_string(root) + " of 1 rank");
}

void MpiSession::init(int*, char***, Start) {}
bool MpiSession::mpi_initialised_anywhere() { return false; }
MpiSession::~MpiSession() = default;
void MpiSession::abort(int code) { std::exit(code); }

#endif

MpiSession::MpiSession(int& argc, char**& argv, Start start) { init(&argc, &argv, start); }
MpiSession::MpiSession(Start start) { init(nullptr, nullptr, start); }

} // namespace rubble
