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
  /// The box the particles live in (distribute()), if given.
  struct DomainBox {
    bool given = false;
    Vec3 lo, hi;
  } domain;
  /// The lattice of the domain box that every bisection also weighs (kLatticeWeight each), on
  /// one rank of a collective (`add`: this rank adds it).
  void add_lattice(std::vector<Vec3>& pts, std::vector<double>& wts, bool add) const {
    if (!domain.given || !add) return;
    const Vec3 lo = domain.lo, extent = domain.hi - domain.lo;
    constexpr int kN = 8;
    for (int a = 0; a < kN; ++a)
      for (int b = 0; b < kN; ++b)
        for (int c = 0; c < kN; ++c) {
          const Vec3 u{(a + 0.5) / kN, (b + 0.5) / kN, (c + 0.5) / kN};
          pts.push_back({lo.x + u.x * extent.x, lo.y + u.y * extent.y, lo.z + u.z * extent.z});
          wts.push_back(kLatticeWeight);
        }
  }
  /// A lattice point's weight: a particle weighs 1 and more (its pairs).
  static constexpr double kLatticeWeight = 1.0 / 64;
};

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

template <class T> void put(std::vector<std::byte>& out, const T& v) { append_pod(out, v); }

} // namespace

void Simulation::distribute(Comm& comm, Vec3 domain_lo, Vec3 domain_hi) {
  if (ready_) throw std::logic_error("distribute: call it before setup()");
  cfg_.exact_sums = true; // the rank-count independence rests on them
  dom_ = std::make_shared<DomainState>();
  dom_->comm = &comm;
  dom_->domain = {domain_lo.x < domain_hi.x && domain_lo.y < domain_hi.y && domain_lo.z < domain_hi.z, domain_lo, domain_hi};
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
  d.add_lattice(pts, wts, true); // each rank computes alone (Comm::self): each adds it
  d.dec = Decomposition::build(pts, wts, comm.size(), Comm::self());
  const int me = comm.rank();
  for (std::size_t i = 0; i < n; ++i)
    if (d.dec.owner(ps_.x()[i]) != me) ps_.mark_removed(static_cast<Index>(i));
  ps_.compact();
  d.n_owned = ps_.size();
  ghost_begin_ = ghost_end_ = d.n_owned;
  d.send.assign(static_cast<std::size_t>(comm.size()), {});
  d.recv_begin.assign(static_cast<std::size_t>(comm.size()) + 1, 0);
}

void Simulation::migrate_out() {
  DomainState& d = *dom_;
  Comm& comm = *d.comm;
  const auto t0 = Clock::now();
  const int R = comm.size(), me = comm.rank();
  const std::size_t n = ps_.size();
  // owned: [0, ghost_begin_) and the particles added since the last build, [ghost_end_, n)
  auto owned_at = [&](std::size_t k) { return k < ghost_begin_ ? k : k - ghost_begin_ + ghost_end_; };
  const std::size_t no = ghost_begin_ + (n - ghost_end_);
  // every local particle's index at the last build, by id: the history carry-over finds a
  // particle again whether it stayed, came as a migrant or is a ghost again
  d.old_index = IdIndex(ps_, to_last_build_);
  // rebalance by a cost estimate: a particle costs its listed pairs and wall pairs, plus one
  // (the same builds on every rank: the rebalance is a collective)
  if (d.builds > 0 && d.builds % kRebalanceEvery == 0 && R > 1) {
    std::vector<Vec3> pts;
    std::vector<double> wts;
    pts.reserve(no);
    wts.reserve(no);
    const std::size_t nb = nl_.num_particles();
    for (std::size_t k = 0; k < no; ++k) {
      const std::size_t i = owned_at(k);
      if (ps_.removed(static_cast<Index>(i))) continue;
      pts.push_back(ps_.x()[i]);
      wts.push_back(i < nb ? 1.0 + (nl_.begin()[i + 1] - nl_.begin()[i]) + (nl_.wall_begin()[i + 1] - nl_.wall_begin()[i])
                           : 1.0);
    }
    d.add_lattice(pts, wts, comm.root()); // once in the collective
    d.dec = Decomposition::build(pts, wts, R, comm);
    d.stats.rebalances++;
  }
  d.builds++;
  // the owned particles that left the region, with every history they take part in
  std::vector<std::pair<ParticleId, int>> leaving; // (id, destination), sorted by id
  std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(R));
  std::vector<std::vector<Index>> go(static_cast<std::size_t>(R));
  for (std::size_t k = 0; k < no; ++k) {
    const auto i = static_cast<Index>(owned_at(k));
    if (ps_.removed(i)) continue; // removed by a sink or a breakage
    const int o = d.dec.owner(ps_.x()[i]);
    if (o == me) continue;
    go[static_cast<std::size_t>(o)].push_back(i);
    leaving.emplace_back(ps_.id()[i], o);
    ps_.mark_removed(i);
  }
  for (std::size_t i = ghost_begin_; i < ghost_end_; ++i) ps_.mark_removed(static_cast<Index>(i)); // the ghosts go
  ghost_begin_ = ghost_end_ = 0;
  std::sort(leaving.begin(), leaving.end());
  std::vector<std::vector<PairHistory>> hp(static_cast<std::size_t>(R));
  std::vector<std::vector<WallHistory>> hw(static_cast<std::size_t>(R));
  if (!leaving.empty()) { // the list's particles keep their indices until the compaction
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
  ghost_begin_ = ghost_end_ = d.n_owned;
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
  ghost_begin_ = no;
  ghost_end_ = ps_.size();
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
  // what each rank sends is fixed between builds: the sizes need no exchange
  std::vector<std::size_t> expect(static_cast<std::size_t>(R));
  for (int s = 0; s < R; ++s)
    expect[static_cast<std::size_t>(s)] =
        (d.recv_begin[static_cast<std::size_t>(s) + 1] - d.recv_begin[static_cast<std::size_t>(s)]) * 3 * sizeof(Vec3);
  const auto in = comm.alltoallv(out, expect);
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

bool Simulation::root() const { return !dom_ || dom_->comm->root(); }
int Simulation::ranks() const { return dom_ ? dom_->comm->size() : 1; }
bool Simulation::any_rank(bool v) const { return dom_ ? dom_->comm->any(v) : v; }
std::uint64_t Simulation::sum_ranks(std::uint64_t v) const { return reduce_count(v); }
void Simulation::sum_ranks(std::span<std::uint64_t> v) const {
  if (!dom_) return;
  std::vector<int128> w(v.begin(), v.end());
  dom_->comm->sum_in_place(w);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = static_cast<std::uint64_t>(w[k]);
}
std::vector<std::byte> Simulation::gather_bytes(std::span<const std::byte> local, bool everywhere) const {
  if (!dom_) return {local.begin(), local.end()};
  return everywhere ? dom_->comm->allgatherv(local) : dom_->comm->gatherv(local);
}
bool Simulation::changes_pending() const { return any_rank(structure_changed_); }
bool Simulation::owns_position(Vec3 x) const { return !dom_ || dom_->dec.owner(x) == dom_->comm->rank(); }

std::uint64_t Simulation::live_particles() const {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < ps_.size(); ++i)
    if (is_live(i)) ++n;
  return reduce_count(n);
}

double Simulation::live_mass() const {
  const double* m = ps_.mass();
  if (cfg_.exact_sums) {
    Fixed s = 0;
    for (std::size_t i = 0; i < ps_.size(); ++i)
      if (is_live(i)) s += to_fixed(m[i]);
    reduce_exact({&s, 1});
    return to_double(s);
  }
  double s = 0; // one process (no ghosts), in store order
  for (std::size_t i = 0; i < ps_.size(); ++i)
    if (is_live(i)) s += m[i];
  return s;
}

std::vector<Simulation::Sphere> Simulation::spheres_in_box(Vec3 lo, Vec3 hi) const {
  std::vector<Sphere> mine;
  const Vec3* x = ps_.x();
  const double* r = ps_.radius();
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    if (!is_live(i)) continue;
    if (x[i].x + r[i] < lo.x || x[i].x - r[i] > hi.x || x[i].y + r[i] < lo.y || x[i].y - r[i] > hi.y ||
        x[i].z + r[i] < lo.z || x[i].z - r[i] > hi.z)
      continue;
    mine.push_back({ps_.id()[i], x[i], r[i]});
  }
  if (!dom_) return mine;
  static_assert(sizeof(Sphere) == 40);
  std::vector<Sphere> all = gather_all(std::span<const Sphere>(mine));
  std::sort(all.begin(), all.end(), [](const Sphere& a, const Sphere& b) { return a.id < b.id; });
  return all;
}

ParticleStore Simulation::gathered_particles(bool everywhere) const {
  std::vector<std::byte> mine;
  for (std::size_t i = 0; i < ps_.size(); ++i)
    if (is_live(i)) ps_.pack(static_cast<Index>(i), mine);
  ParticleStore all = ps_.empty_like();
  const std::vector<std::byte> bytes = gather_bytes(mine, everywhere);
  all.reserve(bytes.size() / std::max<std::size_t>(1, ps_.packed_bytes()));
  std::size_t off = 0;
  while (off < bytes.size()) (void)all.unpack(bytes, off);
  std::vector<Index> perm(all.size());
  for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = static_cast<Index>(k);
  const ParticleId* id = all.id();
  std::sort(perm.begin(), perm.end(), [&](Index a, Index b) { return id[a] < id[b]; });
  all.permute(perm);
  return all;
}

const ParticleStore& Simulation::output_particles(std::optional<ParticleStore>& keep) const {
  if (!dom_) return ps_;
  keep = gathered_particles();
  return *keep;
}

void Simulation::gather_history(std::vector<PairHistory>& pairs, std::vector<WallHistory>& walls) const {
  std::vector<PairHistory> p;
  std::vector<WallHistory> w;
  nl_.export_history(ps_, p, w);
  // to rank 0, which writes the checkpoint
  pairs = gather_all(std::span<const PairHistory>(p), false);
  walls = gather_all(std::span<const WallHistory>(w), false);
  auto key = [](const PairHistory& h) { return std::pair{h.owner, h.partner}; };
  std::sort(pairs.begin(), pairs.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  pairs.erase(std::unique(pairs.begin(), pairs.end(), [&](const auto& a, const auto& b) { return key(a) == key(b); }),
              pairs.end());
  std::sort(walls.begin(), walls.end(), [](const WallHistory& a, const WallHistory& b) {
    return std::pair{a.particle, a.element} < std::pair{b.particle, b.element};
  });
}

void Simulation::restart_distributed(const std::vector<PairHistory>& pairs, const std::vector<WallHistory>& walls) {
  // every rank read all particles, as at set-up: the regions follow from them alone
  auto fresh = std::make_shared<DomainState>();
  fresh->comm = dom_->comm;
  fresh->domain = dom_->domain;
  dom_ = fresh;
  ghost_begin_ = ghost_end_ = 0;
  distribute_initial();
  nl_ = NeighborList(neighbor_config());
  to_last_build_.clear();
  structure_changed_ = walls_changed_ = true;
  rebuild_lists();
  nl_.import_history(ps_, pairs, walls);
  ready_ = true;
}

} // namespace rubble
