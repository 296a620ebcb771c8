// MPI domain decomposition of a Simulation (declared in simulation.hpp; issue 13).
//
// Each rank owns the particles in its region of a recursive coordinate bisection
// (parallel/rcb.hpp) and holds copies ("ghosts") of other ranks' particles that come within
// list reach of its own. The store holds the owned particles first, [0, owned), then the
// ghosts, in the order of their source rank. A rank evaluates every listed pair that has an
// owned particle (pairs of two ghosts are not listed, ghosts have no walls) and keeps the
// forces on its own particles; a pair across two ranks is evaluated on both, from the same
// side (exact sums own a pair by its lower id on one level), with the same bits.
//
// With exact sums (forced on) a particle's force is the same integer sum whichever rank adds
// its terms, so results do not depend on the rank count: the tests compare 1, 2, 3 and 4 ranks
// bit for bit. At every list build owned particles that left the region move to their owner
// with their contact histories (keyed by ids), the region is rebalanced every
// `kRebalanceEvery` builds by a cost estimate, and the ghosts are chosen anew: a particle j
// goes to rank b when it lies within r_j + rmax(L) + skin of the bounding box of b's owned
// particles on level L, for some level L (the multilevel grid's reach, so that a few large
// rocks do not widen the shell of every fine particle). Between builds, every step sends the
// ghosts' positions and velocities (72 bytes each).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "rubble/parallel/comm.hpp"
#include "rubble/parallel/rcb.hpp"
#include "rubble/particles/id_index.hpp"
#include "rubble/sim/simulation.hpp"

namespace rubble {

/// Builds between two rebalances of the regions.
constexpr std::size_t kRebalanceEvery = 10;

struct DomainState {
  Comm* comm = nullptr;
  Decomposition dec;
  std::size_t n_owned = 0;
  std::vector<std::vector<Index>> send;    ///< per rank: owned particles it holds as ghosts, in order
  std::vector<std::size_t> recv_begin;     ///< per rank and one more: its ghosts' offset after the owned
  std::size_t builds = 0;
  std::vector<std::vector<std::byte>> arrived; ///< migrants' bytes, read after the compaction
  std::vector<PairHistory> in_pairs;       ///< histories that came with migrants
  std::vector<WallHistory> in_walls;
  IdIndex old_index; ///< every local particle's index at the last build, by id
  Simulation::CommStats stats;
};

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

template <class T> void put(std::vector<std::byte>& out, const T& v) { append_pod(out, v); }

} // namespace

void Simulation::distribute(Comm& comm) {
  if (ready_) throw std::logic_error("distribute: call it before setup()");
  cfg_.exact_sums = true; // the rank-count independence rests on them
  dom_ = std::make_shared<DomainState>();
  dom_->comm = &comm;
}

std::size_t Simulation::owned() const { return dom_ ? dom_->n_owned : ps_.size(); }

const Simulation::CommStats& Simulation::comm_stats() const {
  static const CommStats none{};
  return dom_ ? dom_->stats : none;
}

void Simulation::distribute_initial() {
  DomainState& d = *dom_;
  Comm& comm = *d.comm;
  const std::size_t n = ps_.size();
  // every rank holds the same particles (it read the same file): the regions follow from them
  // alone, computed by each rank for itself, and each keeps its own
  std::vector<Vec3> pts(ps_.x(), ps_.x() + n);
  std::vector<double> wts(n, 1.0);
  d.dec = Decomposition::build(pts, wts, comm.size(), Comm::self());
  const int me = comm.rank();
  for (std::size_t i = 0; i < n; ++i)
    if (d.dec.owner(ps_.x()[i]) != me) ps_.mark_removed(static_cast<Index>(i));
  ps_.compact();
  d.n_owned = ps_.size();
  d.send.assign(static_cast<std::size_t>(comm.size()), {});
  d.recv_begin.assign(static_cast<std::size_t>(comm.size()) + 1, 0);
}

void Simulation::migrate_out() {
  DomainState& d = *dom_;
  Comm& comm = *d.comm;
  const auto t0 = Clock::now();
  const int R = comm.size(), me = comm.rank();
  const std::size_t n = ps_.size(), no = d.n_owned;
  // every local particle's index at the last build, by id: the history carry-over finds a
  // particle again whether it stayed, came as a migrant or is a ghost again
  d.old_index = IdIndex(ps_, to_last_build_);
  // rebalance by a cost estimate: a particle costs its listed pairs and wall pairs, plus one
  if (d.builds > 0 && d.builds % kRebalanceEvery == 0 && R > 1 && nl_.num_particles() == n) {
    std::vector<Vec3> pts(ps_.x(), ps_.x() + no);
    std::vector<double> wts(no);
    for (std::size_t i = 0; i < no; ++i)
      wts[i] = 1.0 + (nl_.begin()[i + 1] - nl_.begin()[i]) + (nl_.wall_begin()[i + 1] - nl_.wall_begin()[i]);
    d.dec = Decomposition::build(pts, wts, R, comm);
    d.stats.rebalances++;
  }
  d.builds++;
  // the owned particles that left the region, with every history they take part in
  std::vector<std::pair<ParticleId, int>> leaving; // (id, destination), sorted by id
  std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(R));
  std::vector<std::vector<Index>> go(static_cast<std::size_t>(R));
  for (std::size_t i = 0; i < no; ++i) {
    const int o = d.dec.owner(ps_.x()[i]);
    if (o == me) continue;
    go[static_cast<std::size_t>(o)].push_back(static_cast<Index>(i));
    leaving.emplace_back(ps_.id()[i], o);
    ps_.mark_removed(static_cast<Index>(i));
  }
  for (std::size_t i = no; i < n; ++i) ps_.mark_removed(static_cast<Index>(i)); // the ghosts go
  std::sort(leaving.begin(), leaving.end());
  std::vector<std::vector<PairHistory>> hp(static_cast<std::size_t>(R));
  std::vector<std::vector<WallHistory>> hw(static_cast<std::size_t>(R));
  if (!leaving.empty() && nl_.num_particles() == n) {
    std::vector<PairHistory> pairs;
    std::vector<WallHistory> walls;
    nl_.export_history(ps_, pairs, walls);
    auto dest = [&](ParticleId q) {
      auto it = std::lower_bound(leaving.begin(), leaving.end(), std::pair<ParticleId, int>{q, -1});
      return (it != leaving.end() && it->first == q) ? it->second : -1;
    };
    for (const auto& h : pairs) {
      const int a = dest(h.owner), b = dest(h.partner);
      if (a >= 0) hp[static_cast<std::size_t>(a)].push_back(h);
      if (b >= 0 && b != a) hp[static_cast<std::size_t>(b)].push_back(h);
    }
    for (const auto& h : walls)
      if (const int a = dest(h.particle); a >= 0) hw[static_cast<std::size_t>(a)].push_back(h);
  }
  for (int r = 0; r < R; ++r) {
    auto& o = out[static_cast<std::size_t>(r)];
    const auto& g = go[static_cast<std::size_t>(r)];
    put(o, static_cast<std::uint64_t>(g.size()));
    for (const Index i : g) ps_.pack(i, o);
    const auto& p = hp[static_cast<std::size_t>(r)];
    const auto& w = hw[static_cast<std::size_t>(r)];
    put(o, static_cast<std::uint64_t>(p.size()));
    append_pods(o, std::span<const PairHistory>(p));
    put(o, static_cast<std::uint64_t>(w.size()));
    append_pods(o, std::span<const WallHistory>(w));
    if (r != me) d.stats.migrated_bytes += o.size();
  }
  d.arrived = comm.alltoallv(out);
  d.stats.exchange_seconds += since(t0);
}

void Simulation::migrate_in() {
  DomainState& d = *dom_;
  const std::size_t built = nl_.num_particles();
  if (to_last_build_.empty()) { // identity so far: spell it out before appending
    to_last_build_.resize(ps_.size());
    for (std::size_t k = 0; k < ps_.size(); ++k) to_last_build_[k] = k < built ? static_cast<Index>(k) : NeighborList::kNone;
  }
  d.in_pairs.clear();
  d.in_walls.clear();
  for (const auto& buf : d.arrived) {
    std::size_t off = 0;
    const std::span<const std::byte> in(buf);
    const auto np = read_pod<std::uint64_t>(in, off);
    for (std::uint64_t k = 0; k < np; ++k) {
      const Index i = ps_.unpack(in, off);
      to_last_build_.push_back(d.old_index(ps_.id()[i]));
      d.stats.migrated++;
    }
    const auto nh = read_pod<std::uint64_t>(in, off);
    for (std::uint64_t k = 0; k < nh; ++k) d.in_pairs.push_back(read_pod<PairHistory>(in, off));
    const auto nw = read_pod<std::uint64_t>(in, off);
    for (std::uint64_t k = 0; k < nw; ++k) d.in_walls.push_back(read_pod<WallHistory>(in, off));
  }
  d.arrived.clear();
  d.n_owned = ps_.size();
}

void Simulation::add_ghosts(LevelBase base) {
  DomainState& d = *dom_;
  Comm& comm = *d.comm;
  const auto t0 = Clock::now();
  const int R = comm.size(), me = comm.rank();
  const std::size_t no = d.n_owned;
  const auto nlev = static_cast<std::size_t>(std::max<std::uint32_t>(base.nlev, 1));
  // the bounding box and largest radius of the owned particles on each level, of every rank
  constexpr std::size_t kBox = 7; // lo xyz, hi xyz, rmax
  std::vector<double> mine(nlev * kBox);
  for (std::size_t L = 0; L < nlev; ++L) {
    double* b = &mine[L * kBox];
    b[0] = b[1] = b[2] = std::numeric_limits<double>::max();
    b[3] = b[4] = b[5] = -std::numeric_limits<double>::max();
    b[6] = -1; // no particle on this level
  }
  const Vec3* x = ps_.x();
  const double* r = ps_.radius();
  for (std::size_t i = 0; i < no; ++i) {
    double* b = &mine[(base.nlev > 0 ? base.level(r[i]) : 0) * kBox];
    b[0] = std::min(b[0], x[i].x), b[1] = std::min(b[1], x[i].y), b[2] = std::min(b[2], x[i].z);
    b[3] = std::max(b[3], x[i].x), b[4] = std::max(b[4], x[i].y), b[5] = std::max(b[5], x[i].z);
    b[6] = std::max(b[6], r[i]);
  }
  const std::vector<std::byte> all = comm.allgatherv(std::as_bytes(std::span<const double>(mine)));
  std::vector<double> boxes(all.size() / sizeof(double));
  std::memcpy(boxes.data(), all.data(), all.size());
  // each owned particle to every rank whose level boxes, grown by the reach, hold it
  const double skin = cfg_.skin;
  for (auto& s : d.send) s.clear();
  std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(R));
  for (int b = 0; b < R; ++b) {
    if (b == me) continue;
    auto& list = d.send[static_cast<std::size_t>(b)];
    const double* bb = &boxes[static_cast<std::size_t>(b) * nlev * kBox];
    for (std::size_t i = 0; i < no; ++i) {
      for (std::size_t L = 0; L < nlev; ++L) {
        const double* q = bb + L * kBox;
        if (q[6] < 0) continue;
        const double reach = q[6] + skin + r[i];
        if (x[i].x >= q[0] - reach && x[i].x <= q[3] + reach && x[i].y >= q[1] - reach && x[i].y <= q[4] + reach &&
            x[i].z >= q[2] - reach && x[i].z <= q[5] + reach) {
          list.push_back(static_cast<Index>(i));
          break;
        }
      }
    }
    auto& o = out[static_cast<std::size_t>(b)];
    o.reserve(list.size() * ps_.packed_bytes());
    for (const Index i : list) ps_.pack(i, o);
    d.stats.ghost_bytes += o.size();
  }
  const auto in = comm.alltoallv(out);
  const std::size_t built = nl_.num_particles();
  if (to_last_build_.empty()) {
    to_last_build_.resize(ps_.size());
    for (std::size_t k = 0; k < ps_.size(); ++k) to_last_build_[k] = k < built ? static_cast<Index>(k) : NeighborList::kNone;
  }
  d.recv_begin.assign(static_cast<std::size_t>(R) + 1, 0);
  for (int s = 0; s < R; ++s) {
    const auto& buf = in[static_cast<std::size_t>(s)];
    std::size_t off = 0;
    const std::span<const std::byte> bytes(buf);
    while (off < buf.size()) {
      const Index i = ps_.unpack(bytes, off);
      to_last_build_.push_back(d.old_index(ps_.id()[i]));
    }
    d.recv_begin[static_cast<std::size_t>(s) + 1] = ps_.size() - no;
  }
  d.stats.ghosts = ps_.size() - no;
  d.stats.exchange_seconds += since(t0);
}

void Simulation::import_migrant_history() {
  nl_.import_history(ps_, dom_->in_pairs, dom_->in_walls);
  dom_->in_pairs.clear();
  dom_->in_walls.clear();
}

void Simulation::update_ghosts() {
  DomainState& d = *dom_;
  Comm& comm = *d.comm;
  if (comm.size() == 1) return;
  const auto t0 = Clock::now();
  const int R = comm.size();
  Vec3* x = ps_.x();
  Vec3* v = ps_.v();
  Vec3* w = ps_.w();
  std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(R));
  for (int b = 0; b < R; ++b) {
    auto& o = out[static_cast<std::size_t>(b)];
    const auto& list = d.send[static_cast<std::size_t>(b)];
    o.resize(list.size() * 3 * sizeof(Vec3));
    auto* p = reinterpret_cast<Vec3*>(o.data());
    for (std::size_t k = 0; k < list.size(); ++k) {
      p[3 * k] = x[list[k]];
      p[3 * k + 1] = v[list[k]];
      p[3 * k + 2] = w[list[k]];
    }
    d.stats.update_bytes += o.size();
  }
  const auto in = comm.alltoallv(out);
  for (int s = 0; s < R; ++s) {
    const auto& buf = in[static_cast<std::size_t>(s)];
    const std::size_t g0 = d.n_owned + d.recv_begin[static_cast<std::size_t>(s)];
    const std::size_t ng = d.recv_begin[static_cast<std::size_t>(s) + 1] - d.recv_begin[static_cast<std::size_t>(s)];
    if (buf.size() != ng * 3 * sizeof(Vec3))
      throw std::runtime_error(fmt::format("ghost update from rank {}: {} bytes for {} ghosts", s, buf.size(), ng));
    const auto* p = reinterpret_cast<const Vec3*>(buf.data());
    for (std::size_t k = 0; k < ng; ++k) {
      x[g0 + k] = p[3 * k];
      v[g0 + k] = p[3 * k + 1];
      w[g0 + k] = p[3 * k + 2];
    }
  }
  d.stats.updates++;
  d.stats.exchange_seconds += since(t0);
}

void Simulation::reduce_exact(std::span<Fixed> v) const {
  if (dom_) dom_->comm->sum_in_place(v);
}
double Simulation::reduce_max(double v) const { return dom_ ? dom_->comm->max(v) : v; }
std::uint64_t Simulation::reduce_count(std::uint64_t v) const { return dom_ ? dom_->comm->sum(v) : v; }

std::vector<Simulation::ParticleRecord> Simulation::gather_particles() const {
  const std::size_t no = owned();
  std::vector<ParticleRecord> mine(no);
  for (std::size_t i = 0; i < no; ++i)
    mine[i] = {ps_.id()[i], ps_.x()[i], ps_.v()[i], ps_.w()[i], ps_.radius()[i], ps_.mass()[i]};
  std::vector<ParticleRecord> all;
  if (dom_) {
    const auto bytes = dom_->comm->allgatherv(std::as_bytes(std::span<const ParticleRecord>(mine)));
    all.resize(bytes.size() / sizeof(ParticleRecord));
    std::memcpy(all.data(), bytes.data(), bytes.size());
  } else {
    all = std::move(mine);
  }
  std::sort(all.begin(), all.end(), [](const ParticleRecord& a, const ParticleRecord& b) { return a.id < b.id; });
  return all;
}

std::uint64_t Simulation::total_particles() const { return reduce_count(owned()); }

} // namespace rubble
