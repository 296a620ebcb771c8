#include "rubble/neighbor/neighbor_list.hpp"

#include <algorithm>
#include <atomic>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include <fmt/format.h>

#include "rubble/particles/id_index.hpp"
#include "rubble/particles/particle_store.hpp"

namespace rubble {

namespace {

constexpr std::size_t kBlock = 1024; // particles per block of the parallel list build
constexpr std::size_t kMovedBlock = 128; // moved particles per block of a partial build's search
constexpr int kMaxLevels = NeighborList::Grid::kMaxLevels;
using Grid = NeighborList::Grid;
using Level = NeighborList::GridLevel;

std::uint64_t next_pow2(std::uint64_t v) {
  std::uint64_t p = 1;
  while (p < v) p <<= 1;
  return p;
}

/// Spatial hash of integer cell coordinates (Teschner et al. 2003 primes).
inline std::uint64_t cell_hash(std::int64_t cx, std::int64_t cy, std::int64_t cz, std::uint64_t mask) {
  const auto h = static_cast<std::uint64_t>(cx) * 73856093ull ^ static_cast<std::uint64_t>(cy) * 19349663ull ^
                 static_cast<std::uint64_t>(cz) * 83492791ull;
  return (h ^ (h >> 29)) & mask;
}

/// Finds the stored position of `key` in the sorted range [first, last), or kNone.
Index find_sorted(const Index* first, const Index* last, Index key) {
  const Index* it = std::lower_bound(first, last, key);
  return (it != last && *it == key) ? static_cast<Index>(it - first) : NeighborList::kNone;
}

template <class... V> void release(V&... v) { (std::decay_t<V>().swap(v), ...); }

static_assert(NeighborList::kNone == IdIndex::kNone); // a missing id reads as a missing index

/// Where the pair of particles a and b is stored in the lists (begin, partner): in a's list,
/// or in b's, whose history vectors are then seen from b (sign -1 to see them from a). k is
/// kNone when neither list holds it.
struct StoredPair {
  Index k;
  double sign;
};
StoredPair find_pair(const std::vector<Index>& begin, const std::vector<Index>& partner, Index a, Index b) {
  if (const Index k = find_sorted(&partner[begin[a]], &partner[begin[a + 1]], b); k != NeighborList::kNone)
    return {begin[a] + k, 1.0};
  if (const Index k = find_sorted(&partner[begin[b]], &partner[begin[b + 1]], a); k != NeighborList::kNone)
    return {begin[b] + k, -1.0};
  return {NeighborList::kNone, 1.0};
}

} // namespace

void NeighborList::build(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                         std::span<const Index> new_to_old, LevelBase base) {
  new_wall_version();
  keep_active_history();
  release(x0_); // rewritten below; freeing it first lowers the build's peak memory

  find_pairs(ps, walls, index, base);
  // the search's scratch goes before the histories are carried, which is the build's peak of
  // memory: the blocks' partner lists (copied into partner_), and the grid unless updates
  // will want it. The grid stays if the last build's lists were updated (breakage, feeders,
  // sinks), else it goes (16-20 bytes a particle); an update then rebuilds it
  for (auto& v : block_partners_) release(v);
  for (auto& v : block_walls_) release(v);
  if (stats_.updates == updates_at_build_) {
    release(level_of_, cell_start_, cell_items_, inserted_, aux_start_, aux_items_);
    grid_kept_ = false;
  }
  updates_at_build_ = stats_.updates;
  carry_history(new_to_old, ps, walls);
  // the previous lists are only needed during the carry-over; free them so that resident
  // memory holds one generation of lists, not two
  release(old_begin_, old_partner_, old_wbegin_, old_welem_);
  release(old_shear_, old_roll_, old_wshear_, old_wroll_);
  release(old_wid_);
  build_cross_slots();

  x0_.assign(ps.x(), ps.x() + ps.size());
  refreshed_ = 0;
  ++stats_.builds;
  stats_.pairs = partner_.size();
  stats_.wall_pairs = welem_.size();
  stats_.cross_slots = cross_f_.size();
}

void NeighborList::keep_active_history() {
  // Only pairs with a history (in contact) matter for the carry-over. Keeping just those,
  // in the same CSR shape, roughly halves what the old generation holds during a build.
  // Each particle's kept entries are counted, then copied, on the threads (one thread with
  // push_back, and a branch on each spring that was mispredicted at about every other
  // entry, took a fifth of the drum's builds).
  const std::size_t n = begin_.empty() ? 0 : begin_.size() - 1;
  // from the configuration, not from roll_: with no particle pairs roll_ is empty while the
  // wall contacts still hold rolling springs
  const bool epsd = cfg_.rolling_history;
  const bool pair_roll = epsd && !roll_.empty(), wall_roll = epsd && !wroll_.empty();
  auto active = [](const std::vector<Vec3>& shear, const std::vector<Vec3>& roll, bool with_roll, Index k) {
    return !(shear[k] == Vec3{}) || (with_roll && !(roll[k] == Vec3{}));
  };
  old_begin_.assign(n + 1, 0);
  old_wbegin_.assign(n + 1, 0);
  const auto ni = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static, 2048)
  for (std::ptrdiff_t i = 0; i < ni; ++i) {
    Index c = 0, wc = 0;
    for (Index k = begin_[i]; k < begin_[i + 1]; ++k) c += active(shear_, roll_, pair_roll, k) ? 1 : 0;
    for (Index k = wbegin_[i]; k < wbegin_[i + 1]; ++k) wc += active(wshear_, wroll_, wall_roll, k) ? 1 : 0;
    old_begin_[i + 1] = c;
    old_wbegin_[i + 1] = wc;
  }
  for (std::size_t i = 0; i < n; ++i) {
    old_begin_[i + 1] += old_begin_[i];
    old_wbegin_[i + 1] += old_wbegin_[i];
  }
  const std::size_t np = n > 0 ? old_begin_[n] : 0, nw = n > 0 ? old_wbegin_[n] : 0;
  old_partner_.assign(np, 0);
  old_shear_.assign(np, Vec3{});
  old_roll_.assign(epsd ? np : 0, Vec3{});
  old_welem_.assign(nw, 0);
  old_wid_.assign(nw, 0);
  old_wshear_.assign(nw, Vec3{});
  old_wroll_.assign(epsd ? nw : 0, Vec3{});
  // entries [k0, k1) into [o, o1): each is written at the end, which moves on only when it is
  // kept (the range has room: the counts above)
  auto compact = [](Index k0, Index k1, Index o, Index o1, auto&& kept, auto&& copy) {
    for (Index k = k0; k < k1; ++k) {
      const bool keep = kept(k);
      if (o < o1) copy(o, k);
      o += keep ? 1 : 0;
    }
  };
#pragma omp parallel for schedule(static, 2048)
  for (std::ptrdiff_t i = 0; i < ni; ++i) {
    compact(
        begin_[i], begin_[i + 1], old_begin_[i], old_begin_[i + 1],
        [&](Index k) { return active(shear_, roll_, pair_roll, k); },
        [&](Index o, Index k) {
          old_partner_[o] = partner_[k];
          old_shear_[o] = shear_[k];
          if (epsd) old_roll_[o] = pair_roll ? roll_[k] : Vec3{};
        });
    compact(
        wbegin_[i], wbegin_[i + 1], old_wbegin_[i], old_wbegin_[i + 1],
        [&](Index k) { return active(wshear_, wroll_, wall_roll, k); },
        [&](Index w, Index k) {
          old_welem_[w] = welem_[k];
          old_wid_[w] = wid_[k];
          old_wshear_[w] = wshear_[k];
          if (epsd) old_wroll_[w] = wall_roll ? wroll_[k] : Vec3{};
        });
  }
  if (n == 0) old_begin_.clear(); // "no previous build"
  release(begin_, partner_, wbegin_, welem_, wid_);
  release(shear_, roll_, wshear_, wroll_, cross_f_, cross_t_, cross_e_, cross_r_);
}

namespace {

std::int64_t cell_of(double v, double o, double h) { return static_cast<std::int64_t>(std::floor((v - o) / h)); }

/// Refuses a particle at a non-finite position (the run became unstable).
void check_finite(const ParticleStore& ps, const Vec3* x, std::size_t i) {
  if (!(std::isfinite(x[i].x) && std::isfinite(x[i].y) && std::isfinite(x[i].z)))
    throw std::runtime_error(fmt::format("particle {} has a non-finite position ({}, {}, {}): the simulation became "
                                         "unstable (time step too large for the stiffness, or a particle pushed "
                                         "through a wall)", ps.id()[i], x[i].x, x[i].y, x[i].z));
}

/// The level of radius r with level base rmin and nlev levels.
Index level_for(double r, double rmin, int nlev) {
  const int L = static_cast<int>(std::floor(std::log2(r / rmin) + 1e-12));
  return static_cast<Index>(std::clamp(L, 0, nlev - 1));
}

/// Levels for radii from rmin to rmax.
int levels_for(double rmin, double rmax) {
  return std::min(kMaxLevels, 1 + static_cast<int>(std::floor(std::log2(rmax / rmin) + 1e-12)));
}

/// The levels of radii (the level of every particle in `level_of`), their cell edges
/// (2 rmax + skin) and their share of the bucket table, for the particles [0, n) at
/// positions x; the level base from the smallest radius, or `base` where it is set.
Grid make_levels(const ParticleStore& ps, const Vec3* x, std::size_t n, double skin, std::vector<Index>& level_of,
                 LevelBase base) {
  const double* r = ps.radius();
  Grid g;
  double rmin = std::numeric_limits<double>::max(), rmax = 0;
  g.lo = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  for (std::size_t i = 0; i < n; ++i) {
    if (ps.removed(static_cast<Index>(i))) continue;
    check_finite(ps, x, i);
    rmin = std::min(rmin, r[i]);
    rmax = std::max(rmax, r[i]);
    g.lo.x = std::min(g.lo.x, x[i].x);
    g.lo.y = std::min(g.lo.y, x[i].y);
    g.lo.z = std::min(g.lo.z, x[i].z);
  }
  if (base.rmin > 0) {
    rmin = base.rmin;
    g.nlev = static_cast<int>(base.nlev);
  } else if (rmax > 0) {
    g.nlev = levels_for(rmin, rmax);
  }
  g.rmin = rmax > 0 || base.rmin > 0 ? rmin : 0.0;
  level_of.assign(n, 0);
  auto& lev = g.lev;
  for (std::size_t i = 0; i < n; ++i) {
    if (ps.removed(static_cast<Index>(i))) continue;
    const Index L = level_for(r[i], rmin, g.nlev);
    level_of[i] = L;
    lev[L].count++;
    lev[L].rmax = std::max(lev[L].rmax, r[i]);
  }
  for (int L = 0; L < g.nlev; ++L) {
    lev[L].cell = 2.0 * lev[L].rmax + skin;
    const std::uint64_t t = lev[L].count ? next_pow2(2 * lev[L].count) : 1;
    lev[L].mask = t - 1;
    lev[L].offset = g.nbuckets;
    g.nbuckets += t;
  }
  return g;
}

/// The bucket of a particle on level L at position p.
std::uint64_t bucket_of(const Grid& g, Index L, Vec3 p) {
  const Level& l = g.lev[L];
  return l.offset + cell_hash(cell_of(p.x, g.lo.x, l.cell), cell_of(p.y, g.lo.y, l.cell), cell_of(p.z, g.lo.z, l.cell),
                              l.mask);
}

/// A stable counting sort: item q (key[q] < nkeys; NeighborList::kNone leaves it out) goes to
/// items[start[key[q]] .. start[key[q] + 1]) as value(q), in ascending q.
template <class Value>
void counting_sort(std::span<const Index> key, std::size_t nkeys, Value value, std::vector<Index>& start,
                   std::vector<Index>& items) {
  start.assign(nkeys + 1, 0);
  for (const Index k : key)
    if (k != NeighborList::kNone) start[k + 1]++;
  for (std::size_t b = 0; b < nkeys; ++b) start[b + 1] += start[b];
  items.resize(start[nkeys]);
  std::vector<Index> fill(start.begin(), start.end() - 1);
  for (std::size_t q = 0; q < key.size(); ++q)
    if (key[q] != NeighborList::kNone) items[fill[key[q]]++] = value(q);
}

/// Counting sort by bucket of the particles item(0) .. item(count - 1) (kNone: skipped) at
/// positions x: the particles of bucket b are items[start[b] .. start[b + 1]), in the order given.
template <class Item>
void bucket_sort(const Grid& g, const Vec3* x, const std::vector<Index>& level_of, std::size_t count, Item item,
                 std::vector<Index>& start, std::vector<Index>& items) {
  if (g.nbuckets >= NeighborList::kNone) throw std::runtime_error("too many grid buckets");
  std::vector<Index> bucket(count);
  for (std::size_t q = 0; q < count; ++q) {
    const Index i = item(q);
    bucket[q] = i == NeighborList::kNone ? NeighborList::kNone : static_cast<Index>(bucket_of(g, level_of[i], x[i]));
  }
  counting_sort(bucket, g.nbuckets, item, start, items);
}

/// The particles [0, n) but the removed ones sorted by bucket (bucket_sort).
void sort_into_buckets(const ParticleStore& ps, const Vec3* x, std::size_t n, const Grid& g,
                       const std::vector<Index>& level_of, std::vector<Index>& cell_start,
                       std::vector<Index>& cell_items) {
  bucket_sort(
      g, x, level_of, n,
      [&](std::size_t q) { return ps.removed(static_cast<Index>(q)) ? NeighborList::kNone : static_cast<Index>(q); },
      cell_start, cell_items);
}

/// Appends to `out` the partners j of particle i within r_i + r_j + skin: every j on a
/// higher level, and on i's own level those with j > i (`by_id`: id_j > id_i), each pair once,
/// unsorted.
void pair_candidates(std::size_t i, const ParticleStore& ps, const Grid& g, double skin, bool by_id, std::size_t owned,
                     const std::vector<Index>& level_of, const std::vector<Index>& cell_start,
                     const std::vector<Index>& cell_items, std::vector<Index>& out) {
  const Vec3* x = ps.x();
  const double* r = ps.radius();
  std::array<std::uint64_t, 27> bl{};
  const Vec3 xi = x[i];
  const double ri = r[i];
  const ParticleId* id = ps.id();
  const ParticleId idi = id[i];
  const int Li = static_cast<int>(level_of[i]);
  for (int L = Li; L < g.nlev; ++L) {
    const Level& l = g.lev[L];
    if (l.count == 0) continue;
    // reach <= cell edge, so the candidates lie within one cell of i's own cell; the
    // clamp keeps rounding at an exact cell boundary from widening the range to 4 cells
    const double reach = ri + l.rmax + skin;
    auto span = [&](double v, double o, std::int64_t& a, std::int64_t& b) {
      const std::int64_t c = cell_of(v, o, l.cell);
      a = std::max(c - 1, cell_of(v - reach, o, l.cell));
      b = std::min(c + 1, cell_of(v + reach, o, l.cell));
    };
    std::int64_t x0, x1, y0, y1, z0, z1;
    span(xi.x, g.lo.x, x0, x1);
    span(xi.y, g.lo.y, y0, y1);
    span(xi.z, g.lo.z, z0, z1);
    // each candidate is written at the end of `out`, which moves on only when it is a partner:
    // branches on the tests were mispredicted at about every other candidate (the order of i
    // and j within a bucket, and the distance, are as good as random)
    const bool same_level = L == Li;
    auto test = [&](Index j, Index* at, std::size_t& m) {
      const bool after = same_level ? (by_id ? id[j] > idi : j > i) : true;
      const bool ghosts = i >= owned && j >= owned; // two ghosts: another rank's pair
      const double cut = ri + r[j] + skin;
      const bool near = norm2(x[j] - xi) < cut * cut;
      at[m] = j;
      m += (after & !ghosts & near) ? 1 : 0;
    };
    // room for `count` more candidates, then the list cut to those kept
    auto test_range = [&](std::size_t count, auto&& each) {
      const std::size_t o = out.size();
      out.resize(o + count);
      std::size_t m = 0;
      each(out.data() + o, m);
      out.resize(o + m);
    };
    const auto cells = static_cast<std::size_t>((x1 - x0 + 1) * (y1 - y0 + 1) * (z1 - z0 + 1));
    // a level with fewer particles than cells to visit (the coarse levels of a wide size range:
    // a crusher's few large lumps) is tested particle by particle; its buckets are contiguous,
    // so are its particles. Which way does not change the list: the caller sorts it
    if (l.count <= 2 * cells) {
      const Index s0 = cell_start[l.offset], s1 = cell_start[l.offset + l.mask + 1];
      test_range(s1 - s0, [&](Index* at, std::size_t& m) {
        for (Index s = s0; s < s1; ++s) test(cell_items[s], at, m);
      });
      continue;
    }
    std::size_t nb = 0;
    for (std::int64_t cz = z0; cz <= z1; ++cz)
      for (std::int64_t cy = y0; cy <= y1; ++cy)
        for (std::int64_t cx = x0; cx <= x1; ++cx) bl[nb++] = l.offset + cell_hash(cx, cy, cz, l.mask);
    // hashed cells may collide: a bucket met twice lists its particles twice, and the caller,
    // which sorts a particle's candidates, drops the repeats (cheaper than sorting the 27
    // buckets of every particle, as this did before: a tenth of a build)
    // the non-empty buckets first, without a branch (most are empty, and a branch on each was
    // mispredicted about every other bucket), then their particles
    std::array<Index, 27> first, last;
    std::size_t m = 0, total = 0;
    for (std::size_t q = 0; q < nb; ++q) {
      const Index a = cell_start[bl[q]], e = cell_start[bl[q] + 1];
      first[m] = a;
      last[m] = e;
      total += e - a;
      m += e > a ? 1 : 0;
    }
    test_range(total, [&](Index* at, std::size_t& kept) {
      for (std::size_t q = 0; q < m; ++q)
        for (Index s = first[q]; s < last[q]; ++s) test(cell_items[s], at, kept);
    });
  }
}

} // namespace

void NeighborList::find_pairs(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                              LevelBase base) {
  const std::size_t n = ps.size();
  const double skin = cfg_.skin;
  grid_ = make_levels(ps, ps.x(), n, skin, level_of_, base);
  inserted_.clear();
  const Grid& g = grid_;
  stats_.levels = static_cast<std::size_t>(g.nlev);
  sort_into_buckets(ps, ps.x(), n, g, level_of_, cell_start_, cell_items_);
  grid_kept_ = true;

  // per-particle search, in fixed blocks
  const std::size_t nblocks = (n + kBlock - 1) / kBlock;
  block_partners_.resize(nblocks);
  block_walls_.resize(nblocks);
  begin_.assign(n + 1, 0);
  wbegin_.assign(n + 1, 0);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t blk = 0; blk < nblocks; ++blk) {
    auto& out = block_partners_[blk];
    auto& wout = block_walls_[blk];
    out.clear();
    wout.clear();
    std::vector<Index> scratch;
    const std::size_t i_end = std::min(n, (blk + 1) * kBlock);
    for (std::size_t i = blk * kBlock; i < i_end; ++i) {
      if (ps.removed(static_cast<Index>(i))) continue;
      const std::size_t first = out.size();
      pair_candidates(i, ps, g, skin, cfg_.owner_by_id, owned_, level_of_, cell_start_, cell_items_, out);
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
      out.erase(std::unique(out.begin() + static_cast<std::ptrdiff_t>(first), out.end()), out.end());
      begin_[i + 1] = static_cast<Index>(out.size() - first);
      const std::size_t wfirst = wout.size();
      if (i < owned_) find_walls(ps.x()[i], ps.radius()[i], 0.0, walls, index, scratch, wout);
      wbegin_[i + 1] = static_cast<Index>(wout.size() - wfirst);
    }
  }
  gather_pair_blocks(n);
  gather_wall_blocks(n, walls);
}

void NeighborList::gather_pair_blocks(std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    begin_[i + 1] += begin_[i];
    wbegin_[i + 1] += wbegin_[i];
  }
  partner_.resize(begin_[n]);
  const std::size_t nblocks = (n + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static)
  for (std::size_t blk = 0; blk < nblocks; ++blk)
    std::copy(block_partners_[blk].begin(), block_partners_[blk].end(), partner_.begin() + begin_[blk * kBlock]);
}

void NeighborList::gather_wall_blocks(std::size_t n, std::span<const WallElement> walls) {
  welem_.resize(wbegin_[n]);
  wid_.resize(wbegin_[n]);
  const std::size_t nblocks = (n + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static)
  for (std::size_t blk = 0; blk < nblocks; ++blk) {
    const std::size_t i0 = blk * kBlock;
    std::copy(block_walls_[blk].begin(), block_walls_[blk].end(), welem_.begin() + wbegin_[i0]);
    for (Index k = wbegin_[i0]; k < wbegin_[std::min(n, i0 + kBlock)]; ++k) wid_[k] = walls[welem_[k]].id;
  }
}

void NeighborList::find_walls(Vec3 x, double r, double extra, std::span<const WallElement> walls,
                              const WallIndex& index, std::vector<Index>& scratch, std::vector<Index>& out,
                              const std::vector<char>* parts) const {
  if (walls.empty()) return;
  const double skin = cfg_.skin + extra;
  scratch.clear();
  if (index.num_elements() == walls.size()) {
    index.candidates(x, r + skin, scratch, parts);
  } else { // no index (tests that hand in bare walls): every element (of the parts asked for)
    for (std::size_t w = 0; w < walls.size(); ++w)
      if (!parts || (*parts)[walls[w].part]) scratch.push_back(static_cast<Index>(w));
  }
  for (const Index w : scratch) {
    const WallElement& we = walls[w];
    if (beyond_triangle_plane(we, x, r + skin)) continue; // no candidate, without its closest point
    Vec3 c;
    Feature f;
    const double d = wall_distance(we, x, c, f);
    if (wall_candidate(we, d, r, skin)) out.push_back(w);
  }
}

void NeighborList::new_wall_version() {
  static std::atomic<std::uint64_t> next{1};
  wall_version_ = next.fetch_add(1, std::memory_order_relaxed);
}

void NeighborList::wall_candidates_in_blocks(const ParticleStore& ps, std::span<const WallElement> walls,
                                             const WallIndex& index, const std::vector<char>* parts,
                                             std::vector<Index>& count) {
  const std::size_t n = ps.size();
  const Vec3* x = ps.x();
  const double* r = ps.radius();
  const std::size_t nblocks = (n + kBlock - 1) / kBlock;
  block_walls_.resize(nblocks);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t blk = 0; blk < nblocks; ++blk) {
    auto& wout = block_walls_[blk];
    wout.clear();
    std::vector<Index> scratch;
    for (std::size_t i = blk * kBlock; i < std::min(n, (blk + 1) * kBlock); ++i) {
      const std::size_t first = wout.size();
      // reach r + skin + the particle's displacement since its reference position
      if (i < owned_) find_walls(x[i], r[i], norm(x[i] - x0_[i]), walls, index, scratch, wout, parts);
      count[i + 1] = static_cast<Index>(wout.size() - first);
    }
  }
}

void NeighborList::rebuild_walls(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                                 const std::vector<char>& parts) {
  new_wall_version();
  const std::size_t n = ps.size();
  if (num_particles() != n) throw std::logic_error("rebuild_walls: particles changed since the last build");
  // the flagged parts' candidates of each particle, in fixed blocks, as a full wall rebuild
  std::vector<Index> count(n + 1, 0);
  wall_candidates_in_blocks(ps, walls, index, &parts, count);
  const std::size_t nblocks = block_walls_.size();
  // each row: the other parts' entries as they were, merged by element with the new ones; a new
  // entry takes the history of the entry of its element, if the row had one
  WallRows rows;
  rows.begin.assign(n + 1, 0);
  for (std::size_t blk = 0; blk < nblocks; ++blk) {
    const std::vector<Index>& cand = block_walls_[blk];
    std::size_t c = 0;
    for (std::size_t i = blk * kBlock; i < std::min(n, (blk + 1) * kBlock); ++i) {
      const Index k0 = wbegin_[i], k1 = wbegin_[i + 1];
      const std::size_t c1 = c + count[i + 1];
      for (Index k = k0; k < k1; ++k) {
        const Index e = welem_[k];
        if (parts[walls[e].part]) continue;
        for (; c < c1 && cand[c] < e; ++c) add_wall_entry(rows, walls, cand[c], k0, k1);
        keep_wall_entry(rows, k);
      }
      for (; c < c1; ++c) add_wall_entry(rows, walls, cand[c], k0, k1);
      rows.begin[i + 1] = static_cast<Index>(rows.elem.size());
    }
  }
  adopt_wall_rows(rows);
  for (auto& v : block_walls_) release(v);
  ++stats_.wall_builds;
  stats_.wall_pairs = welem_.size();
}

void NeighborList::add_wall_entry(WallRows& rows, std::span<const WallElement> walls, Index e, Index k0, Index k1) const {
  Index from = kNone;
  for (Index k = k0; k < k1 && from == kNone; ++k)
    if (welem_[k] == e) from = k;
  rows.elem.push_back(e);
  rows.id.push_back(walls[e].id);
  rows.shear.push_back(from != kNone ? wshear_[from] : Vec3{});
  if (cfg_.rolling_history) rows.roll.push_back(from != kNone && !wroll_.empty() ? wroll_[from] : Vec3{});
}

void NeighborList::keep_wall_entry(WallRows& rows, Index k) const {
  rows.elem.push_back(welem_[k]);
  rows.id.push_back(wid_[k]);
  rows.shear.push_back(wshear_[k]);
  if (cfg_.rolling_history) rows.roll.push_back(!wroll_.empty() ? wroll_[k] : Vec3{});
}

void NeighborList::adopt_wall_rows(WallRows& rows) {
  wbegin_.swap(rows.begin);
  welem_.swap(rows.elem);
  wid_.swap(rows.id);
  wshear_.swap(rows.shear);
  wroll_.swap(rows.roll);
}

void NeighborList::export_wall_list(std::vector<Index>& counts, std::vector<Index>& elements) const {
  const std::size_t n = num_particles();
  counts.resize(n);
  for (std::size_t i = 0; i < n; ++i) counts[i] = wbegin_[i + 1] - wbegin_[i];
  elements = welem_;
}

void NeighborList::carry_history(std::span<const Index> new_to_old, const ParticleStore& ps,
                                 std::span<const WallElement> /*walls*/) {
  const std::size_t n = ps.size();
  const std::size_t old_n = old_begin_.empty() ? 0 : old_begin_.size() - 1;
  const bool epsd = cfg_.rolling_history;
  shear_.assign(partner_.size(), Vec3{});
  wshear_.assign(welem_.size(), Vec3{});
  roll_.assign(epsd ? partner_.size() : 0, Vec3{});
  wroll_.assign(epsd ? welem_.size() : 0, Vec3{});
  if (old_n == 0) return;
  auto old_index = [&](std::size_t i) -> Index {
    if (!new_to_old.empty()) return new_to_old[i];
    return i < old_n ? static_cast<Index>(i) : kNone;
  };
  const bool old_epsd = !old_roll_.empty();
  const bool old_wall_epsd = !old_wroll_.empty();

#pragma omp parallel for schedule(static, 1024)
  for (std::size_t i = 0; i < n; ++i) {
    const Index oi = old_index(i);
    if (oi == kNone) continue;
    for (Index k = begin_[i]; k < begin_[i + 1]; ++k) {
      const Index oj = old_index(partner_[k]);
      if (oj == kNone) continue;
      // the pair may have been stored at either side before. History vectors are stored as
      // seen from the owning particle (relative motion of owner w.r.t. partner), so a pair
      // whose owner changed (a sort swapped the indices) gets them with the sign flipped.
      const auto [ok, sign] = find_pair(old_begin_, old_partner_, oi, oj);
      if (ok == kNone) continue;
      shear_[k] = sign * old_shear_[ok];
      if (epsd && old_epsd) roll_[k] = sign * old_roll_[ok];
    }
    for (Index k = wbegin_[i]; k < wbegin_[i + 1]; ++k) {
      for (Index ok = old_wbegin_[oi]; ok < old_wbegin_[oi + 1]; ++ok) {
        if (old_wid_[ok] != wid_[k]) continue;
        wshear_[k] = old_wshear_[ok];
        if (epsd && old_wall_epsd) wroll_[k] = old_wroll_[ok];
        break;
      }
    }
  }
}

void NeighborList::build_cross_slots() {
  const std::size_t n = num_particles();
  const std::size_t ch = cfg_.chunk_size;
  const std::size_t nc = (n + ch - 1) / ch;
  chunk_slot_begin_.assign(nc + 1, 0);
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < nc; ++c) {
    const Index a = static_cast<Index>(c * ch), b = static_cast<Index>(std::min(n, (c + 1) * ch));
    Index cnt = 0;
    for (Index k = begin_[a]; k < begin_[b]; ++k) cnt += (partner_[k] < a || partner_[k] >= b);
    chunk_slot_begin_[c + 1] = cnt;
  }
  for (std::size_t c = 0; c < nc; ++c) chunk_slot_begin_[c + 1] += chunk_slot_begin_[c];
  const std::size_t nslots = chunk_slot_begin_[nc];
  cross_f_.assign(nslots, Vec3{});
  cross_t_.assign(nslots, Vec3{});
  cross_e_.assign(cfg_.strain_energy ? nslots : 0, 0.0);
  cross_r_.assign(cfg_.rolling_magnitude ? nslots : 0, 0.0);
  std::vector<Index> target(nslots);
  // the last chunk that reads or writes each chunk's particles: the chunk itself, or one whose
  // pairs reach into it (their partners' state is read, their reactions go to its cross slots)
  std::vector<Index> last_user(nc);
  for (std::size_t c = 0; c < nc; ++c) last_user[c] = static_cast<Index>(c);
  for (std::size_t c = 0; c < nc; ++c) {
    const Index a = static_cast<Index>(c * ch), b = static_cast<Index>(std::min(n, (c + 1) * ch));
    Index s = chunk_slot_begin_[c];
    for (Index k = begin_[a]; k < begin_[b]; ++k) {
      const Index j = partner_[k];
      if (j < a || j >= b) {
        target[s++] = j;
        Index& u = last_user[j / ch];
        u = std::max(u, static_cast<Index>(c));
      }
    }
  }
  // gather lists: for each target particle, its slots in ascending slot order; then the
  // entries' targets and each chunk's first entry
  auto self = [](std::size_t q) { return static_cast<Index>(q); };
  std::vector<Index> first;
  counting_sort(target, n, self, first, gather_slot_);
  gather_target_.resize(nslots);
  for (std::size_t i = 0; i < n; ++i)
    std::fill(gather_target_.begin() + first[i], gather_target_.begin() + first[i + 1], static_cast<Index>(i));
  gather_begin_.resize(nc + 1);
  for (std::size_t c = 0; c <= nc; ++c) gather_begin_[c] = first[std::min(n, c * ch)];
  // chunks by the chunk after whose end they are free, ascending within each
  counting_sort(last_user, nc, self, release_begin_, release_order_);
  release_at_ = std::move(last_user);
}

Index NeighborList::level_of_radius(double r) const { return level_for(r, grid_.rmin, grid_.nlev); }

void NeighborList::index_inserted(const ParticleStore& ps) {
  // the inserted particles (new since the build, or renewed) in buckets of the grid's levels
  // and cells at their reference positions: the grid's own buckets cannot grow, and a search
  // of every inserted particle by every searched one grew as their square
  const double* r = ps.radius();
  aux_count_.fill(0);
  aux_rmax_.fill(0.0);
  for (const Index i : inserted_) {
    aux_count_[level_of_[i]]++;
    aux_rmax_[level_of_[i]] = std::max(aux_rmax_[level_of_[i]], r[i]);
  }
  bucket_sort(grid_, x0_.data(), level_of_, inserted_.size(), [&](std::size_t q) { return inserted_[q]; }, aux_start_,
              aux_items_); // index order in a bucket
}

void NeighborList::new_particle_pairs(const ParticleStore& ps, Index i, std::vector<std::pair<Index, Index>>& out,
                                      std::vector<std::uint64_t>& buckets, std::size_t first_searched,
                                      const std::vector<char>* searched) const {
  // Owners as in a build: the particle on the finer level, on one level the lower index (or
  // id). The test is the build's: |x0_i - x0_j| < r_i + r_j + skin, which is symmetric to the
  // bit. Which partners are found does not depend on the buckets visited, only on that test.
  const Vec3* x0 = x0_.data();
  const double* r = ps.radius();
  const double skin = cfg_.skin;
  const Vec3 xi = x0[i];
  const double ri = r[i];
  const Index Li = level_of_[i];
  const bool by_id = cfg_.owner_by_id;
  const ParticleId* id = ps.id();
  // each candidate is written at the end of `out`, which moves on only for a partner (as in
  // the build's pair_candidates: a branch on the distance was mispredicted at about every
  // other candidate); `ok` is false for a candidate that is no partner whatever its distance
  auto consider = [&](Index j, bool ok, std::pair<Index, Index>* at, std::size_t& m) {
    const double cut = ri + r[j] + skin;
    const bool near = norm2(x0[j] - xi) < cut * cut;
    const bool j_owns = level_of_[j] < Li || (level_of_[j] == Li && (by_id ? id[j] < id[i] : j < i));
    at[m] = {j_owns ? j : i, j_owns ? i : j};
    m += (ok & near) ? 1 : 0;
  };
  const Grid& g = grid_;
  for (int L = 0; L < g.nlev; ++L) {
    const Level& l = g.lev[L];
    const std::size_t nmain = l.count, naux = aux_count_[L];
    if (nmain == 0 && naux == 0) continue;
    // the cells within reach of i (the inserted particles' radii may exceed the level's
    // largest at the build); a grid whose particles on this level are fewer than those cells
    // is scanned particle by particle (i may be far larger than the level's cells: a big
    // fragment among fine debris)
    const double reach = ri + std::max(l.rmax, aux_rmax_[L]) + skin;
    std::int64_t lo[3], hi[3];
    const double v[3] = {xi.x, xi.y, xi.z}, o[3] = {g.lo.x, g.lo.y, g.lo.z};
    double cells = 1;
    for (int a = 0; a < 3; ++a) {
      lo[a] = cell_of(v[a] - reach, o[a], l.cell);
      hi[a] = cell_of(v[a] + reach, o[a], l.cell);
      cells *= static_cast<double>(hi[a] - lo[a] + 1);
    }
    const bool all_main = cells >= static_cast<double>(nmain), all_aux = cells >= static_cast<double>(naux);
    const std::size_t b0 = l.offset, b1 = l.offset + l.mask + 1;
    // hashed cells may collide: a bucket met twice gives its pairs twice, and the callers,
    // which sort the pairs, drop the repeats (sorting the buckets of every particle to visit
    // each once cost more)
    if (!all_main || !all_aux) {
      buckets.clear();
      for (std::int64_t cz = lo[2]; cz <= hi[2]; ++cz)
        for (std::int64_t cy = lo[1]; cy <= hi[1]; ++cy)
          for (std::int64_t cx = lo[0]; cx <= hi[0]; ++cx) buckets.push_back(b0 + cell_hash(cx, cy, cz, l.mask));
    }
    // the level's items of one bucket table (all of them, or those of the buckets in reach),
    // each given to `visit` with room for it at the end of `out`
    auto scan = [&](const std::vector<Index>& start, const std::vector<Index>& items, bool all, auto&& visit) {
      std::size_t total = 0;
      if (all) total = start[b1] - start[b0];
      else
        for (const std::uint64_t b : buckets) total += start[b + 1] - start[b];
      const std::size_t first = out.size();
      out.resize(first + total);
      std::pair<Index, Index>* at = out.data() + first;
      std::size_t m = 0;
      if (all)
        for (Index s = start[b0]; s < start[b1]; ++s) visit(items[s], at, m);
      else
        for (const std::uint64_t b : buckets)
          for (Index s = start[b]; s < start[b + 1]; ++s) visit(items[s], at, m);
      out.resize(first + m);
    };
    // the grid's particles at their reference positions (kNone: gone, or renewed since; tested
    // as i itself, which is no partner)
    if (nmain > 0) scan(cell_start_, cell_items_, all_main, [&](Index j, std::pair<Index, Index>* at, std::size_t& m) {
        consider(j != kNone ? j : i, j != kNone, at, m);
      });
    // the particles inserted or renewed since the build (index_inserted); one searched in this
    // call with a higher index finds i itself
    if (naux > 0) scan(aux_start_, aux_items_, all_aux, [&](Index j, std::pair<Index, Index>* at, std::size_t& m) {
        const bool later = j > i && (j >= first_searched || (searched && (*searched)[j]));
        consider(j, j != i && !later, at, m);
      });
  }
}

void NeighborList::insert_new(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                              std::size_t nk) {
  const std::size_t n = ps.size();
  const bool epsd = cfg_.rolling_history;
  if (!grid_kept_) { // the build let the grid go: the survivors' grid at their reference positions
    grid_ = make_levels(ps, x0_.data(), nk, cfg_.skin, level_of_, level_base());
    sort_into_buckets(ps, x0_.data(), nk, grid_, level_of_, cell_start_, cell_items_);
    inserted_.clear();
    grid_kept_ = true;
  }
  // the new particles' reference positions, levels, pairs and wall candidates
  std::vector<std::pair<Index, Index>> added;
  std::vector<std::uint64_t> buckets;
  std::vector<Index> wscratch, wnew;
  std::vector<Index> wcount(n - nk, 0);
  for (std::size_t i = nk; i < n; ++i) {
    x0_.push_back(ps.x()[i]);
    level_of_.push_back(level_of_radius(ps.radius()[i]));
  }
  for (std::size_t i = nk; i < n; ++i) inserted_.push_back(static_cast<Index>(i));
  index_inserted(ps);
  for (std::size_t i = nk; i < n; ++i) {
    new_particle_pairs(ps, static_cast<Index>(i), added, buckets, nk);
    const std::size_t before = wnew.size();
    find_walls(ps.x()[i], ps.radius()[i], 0.0, walls, index, wscratch, wnew);
    wcount[i - nk] = static_cast<Index>(wnew.size() - before);
  }
  // the added pairs into the lists: an owner's new partners are all new particles, so they
  //    follow its old ones
  std::sort(added.begin(), added.end());
  added.erase(std::unique(added.begin(), added.end()), added.end()); // (buckets met twice)
  std::vector<Index> nb(n + 1, 0);
  for (std::size_t i = 0; i < nk; ++i) nb[i + 1] = begin_[i + 1] - begin_[i];
  for (const auto& [o, p] : added) nb[o + 1]++;
  for (std::size_t i = 0; i < n; ++i) nb[i + 1] += nb[i];
  std::vector<Index> np(nb[n]);
  std::vector<Vec3> ns(nb[n], Vec3{}), nr(epsd ? nb[n] : 0, Vec3{});
  std::vector<Index> fill(n);
  for (std::size_t i = 0; i < n; ++i) {
    fill[i] = nb[i];
    if (i >= nk) continue;
    for (Index q = begin_[i]; q < begin_[i + 1]; ++q, ++fill[i]) {
      np[fill[i]] = partner_[q];
      ns[fill[i]] = shear_[q];
      if (epsd) nr[fill[i]] = roll_[q];
    }
  }
  for (const auto& [o, p] : added) np[fill[o]++] = p;
  begin_.swap(nb);
  partner_.swap(np);
  shear_.swap(ns);
  roll_.swap(nr);
  // walls: the new particles' rows follow the survivors'
  wbegin_.resize(n + 1);
  for (std::size_t i = nk; i < n; ++i) wbegin_[i + 1] = wbegin_[i] + wcount[i - nk];
  welem_.insert(welem_.end(), wnew.begin(), wnew.end());
  for (const Index e : wnew) wid_.push_back(walls[e].id);
  wshear_.resize(welem_.size(), Vec3{});
  if (epsd) wroll_.resize(welem_.size(), Vec3{});
}

void NeighborList::update(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                          std::span<const Index> kept) {
  new_wall_version();
  const std::size_t old_n = num_particles(), n = ps.size(), nk = kept.size();
  if (old_n == 0 || nk > n || ps.removed_count() > 0)
    throw std::logic_error("NeighborList::update: no list to update, or the store holds removed particles");
  for (std::size_t k = 0; k < nk; ++k)
    if (kept[k] >= old_n || (k > 0 && kept[k] <= kept[k - 1]))
      throw std::logic_error("NeighborList::update: survivors must keep their order");
  const bool epsd = cfg_.rolling_history;
  // 1. the survivors' lists, renumbered (order kept, so every list stays sorted)
  std::vector<Index> to_new(old_n, kNone);
  for (std::size_t k = 0; k < nk; ++k) to_new[kept[k]] = static_cast<Index>(k);
  const bool dropped = nk < old_n;
  if (dropped) {
    std::size_t w = 0, ww = 0;
    std::vector<Index> nb(nk + 1, 0), nwb(nk + 1, 0);
    for (std::size_t k = 0; k < nk; ++k) {
      const Index i = kept[k];
      for (Index q = begin_[i]; q < begin_[i + 1]; ++q) {
        const Index j = to_new[partner_[q]];
        if (j == kNone) continue;
        partner_[w] = j;
        shear_[w] = shear_[q];
        if (epsd) roll_[w] = roll_[q];
        ++w;
      }
      nb[k + 1] = static_cast<Index>(w);
      for (Index q = wbegin_[i]; q < wbegin_[i + 1]; ++q, ++ww) {
        welem_[ww] = welem_[q];
        wid_[ww] = wid_[q];
        wshear_[ww] = wshear_[q];
        if (epsd) wroll_[ww] = wroll_[q];
      }
      nwb[k + 1] = static_cast<Index>(ww);
      x0_[k] = x0_[i];
      if (grid_kept_) level_of_[k] = level_of_[i];
    }
    partner_.resize(w);
    shear_.resize(w);
    if (epsd) roll_.resize(w);
    welem_.resize(ww);
    wid_.resize(ww);
    wshear_.resize(ww);
    if (epsd) wroll_.resize(ww);
    begin_.swap(nb);
    wbegin_.swap(nwb);
    if (grid_kept_) {
      for (Index& it : cell_items_)
        if (it != kNone) it = to_new[it];
      std::size_t keep = 0;
      for (const Index j : inserted_)
        if (to_new[j] != kNone) inserted_[keep++] = to_new[j];
      inserted_.resize(keep);
    }
  }
  x0_.resize(nk);
  if (grid_kept_) level_of_.resize(nk);
  // 2. the new particles, if any (sinks only remove: the lists are complete already)
  if (n > nk) insert_new(ps, walls, index, nk);
  build_cross_slots();
  ++stats_.updates;
  stats_.pairs = partner_.size();
  stats_.wall_pairs = welem_.size();
  stats_.cross_slots = cross_f_.size();
}

void NeighborList::refresh_moved(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                                 std::span<const Index> moved) {
  const std::size_t n = ps.size();
  if (num_particles() != n || ps.removed_count() > 0 || owned_ < n)
    throw std::logic_error("NeighborList::refresh_moved: the lists do not match the particles (or MPI ghosts)");
  for (std::size_t k = 0; k < moved.size(); ++k)
    if (moved[k] >= n || (k > 0 && moved[k] <= moved[k - 1]))
      throw std::logic_error("NeighborList::refresh_moved: the moved particles must be ascending indices");
  new_wall_version();
  const bool epsd = cfg_.rolling_history;
  if (!grid_kept_) { // the build let the grid go: every particle's grid at its reference position
    grid_ = make_levels(ps, x0_.data(), n, cfg_.skin, level_of_, level_base());
    sort_into_buckets(ps, x0_.data(), n, grid_, level_of_, cell_start_, cell_items_);
    inserted_.clear();
    grid_kept_ = true;
  }
  std::vector<char> is_moved(n, 0);
  for (const Index i : moved) is_moved[i] = 1;
  // 1. each moved particle out of its grid cell (unless inserted or renewed since the grid was
  //    made: then it is in inserted_), to its reference position now, and into inserted_
  for (const Index i : moved) {
    const std::uint64_t b = bucket_of(grid_, level_of_[i], x0_[i]);
    for (Index s = cell_start_[b]; s < cell_start_[b + 1]; ++s)
      if (cell_items_[s] == i) {
        cell_items_[s] = kNone;
        break;
      }
    x0_[i] = ps.x()[i];
  }
  {
    std::vector<Index> merged;
    merged.reserve(inserted_.size() + moved.size());
    std::set_union(inserted_.begin(), inserted_.end(), moved.begin(), moved.end(), std::back_inserter(merged));
    inserted_.swap(merged);
  }
  index_inserted(ps);
  // 2. their pairs, as (owner, partner), found in fixed blocks of the moved particles on the
  //    threads (which pairs are found does not depend on the blocks or on the order), then
  //    grouped by owner with a counting sort, each owner's partners ascending: what a sort of
  //    all the pairs gave, without its n log n (a sort and one thread were half of a partial
  //    build of the drum)
  const std::size_t nblocks = (moved.size() + kMovedBlock - 1) / kMovedBlock;
  std::vector<std::vector<std::pair<Index, Index>>> found(nblocks);
#pragma omp parallel
  {
    std::vector<std::uint64_t> buckets;
#pragma omp for schedule(dynamic, 1)
    for (std::size_t b = 0; b < nblocks; ++b)
      for (std::size_t k = b * kMovedBlock; k < std::min(moved.size(), (b + 1) * kMovedBlock); ++k)
        new_particle_pairs(ps, moved[k], found[b], buckets, n, &is_moved);
  }
  std::vector<Index> add_begin(n + 1, 0); // owner o's new partners from add_partner[add_begin[o]] on
  for (const auto& f : found)
    for (const auto& pr : f) add_begin[pr.first + 1]++;
  for (std::size_t o = 0; o < n; ++o) add_begin[o + 1] += add_begin[o];
  std::vector<Index> add_partner(add_begin[n]);
  {
    std::vector<Index> at(add_begin.begin(), add_begin.end() - 1);
    for (const auto& f : found)
      for (const auto& pr : f) add_partner[at[pr.first]++] = pr.second;
  }
  found = {};
  // each owner's partners ascending, each once (a bucket met twice gave its pairs twice):
  // add_partner[add_begin[o], add_begin[o] + add_count[o])
  const auto no = static_cast<std::ptrdiff_t>(n);
  std::vector<Index> add_count(n);
#pragma omp parallel for schedule(static, 2048)
  for (std::ptrdiff_t o = 0; o < no; ++o) {
    const auto first = add_partner.begin() + add_begin[o], last = add_partner.begin() + add_begin[o + 1];
    if (last - first > 1) std::sort(first, last);
    add_count[o] = static_cast<Index>(std::unique(first, last) - first);
  }
  // 3. the pair lists: every pair without a moved particle as it was, the moved particles'
  //    pairs merged in by partner (lists stay sorted); a pair that stays listed keeps its
  //    history (its owner is the same: levels, indices and ids did not change). Each owner's
  //    entries are counted, then written, on the threads
  std::vector<Index> nb(n + 1, 0);
#pragma omp parallel for schedule(static, 2048)
  for (std::ptrdiff_t o = 0; o < no; ++o) {
    Index c = add_count[o];
    if (!is_moved[o])
      for (Index q = begin_[o]; q < begin_[o + 1]; ++q) c += is_moved[partner_[q]] ? 0 : 1;
    nb[o + 1] = c;
  }
  for (std::size_t o = 0; o < n; ++o) nb[o + 1] += nb[o];
  std::vector<Index> np(nb[n]);
  std::vector<Vec3> ns(nb[n], Vec3{}), nr(epsd ? nb[n] : 0, Vec3{});
  bool counts_agree = true;
#pragma omp parallel for schedule(static, 2048) reduction(&& : counts_agree)
  for (std::ptrdiff_t o = 0; o < no; ++o) {
    Index w = nb[o];
    Index q = begin_[o];
    const Index q1 = begin_[o + 1];
    auto take_old = [&](Index from) {
      np[w] = partner_[from];
      ns[w] = shear_[from];
      if (epsd) nr[w] = roll_[from];
      ++w;
    };
    for (Index a = add_begin[o]; a < add_begin[o] + add_count[o]; ++a) {
      const Index p = add_partner[a];
      if (!is_moved[o])
        for (; q < q1 && partner_[q] < p; ++q)
          if (!is_moved[partner_[q]]) take_old(q);
      const Index old = find_sorted(partner_.data() + begin_[o], partner_.data() + q1, p);
      if (old != kNone) take_old(begin_[o] + old);
      else {
        np[w] = p;
        ++w; // a new pair: no history
      }
    }
    if (!is_moved[o])
      for (; q < q1; ++q)
        if (!is_moved[partner_[q]]) take_old(q);
    counts_agree = counts_agree && w == nb[o + 1];
  }
  if (!counts_agree) throw std::logic_error("NeighborList::refresh_moved: list counts disagree");
  begin_.swap(nb);
  partner_.swap(np);
  shear_.swap(ns);
  roll_.swap(nr);
  // 4. the wall lists: the moved particles' candidates anew (within r + skin of where they are
  //    now, as a build's), the history kept per element; the others' rows as they were
  std::vector<Index> wscratch, wcand;
  WallRows rows;
  rows.begin.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Index k0 = wbegin_[i], k1 = wbegin_[i + 1];
    if (!is_moved[i]) {
      for (Index k = k0; k < k1; ++k) keep_wall_entry(rows, k);
    } else {
      wcand.clear();
      find_walls(ps.x()[i], ps.radius()[i], 0.0, walls, index, wscratch, wcand);
      for (const Index e : wcand) add_wall_entry(rows, walls, e, k0, k1);
    }
    rows.begin[i + 1] = static_cast<Index>(rows.elem.size());
  }
  adopt_wall_rows(rows);
  build_cross_slots();
  ++stats_.refreshes;
  refreshed_ += moved.size();
  stats_.pairs = partner_.size();
  stats_.wall_pairs = welem_.size();
  stats_.cross_slots = cross_f_.size();
}

void NeighborList::export_history(const ParticleStore& ps, std::vector<PairHistory>& pairs,
                                  std::vector<WallHistory>& walls) const {
  const ParticleId* id = ps.id();
  // rolling springs: the pair and the wall arrays each by their own size (a lone particle on a
  // plate has wall springs and no pairs)
  const bool epsd = !roll_.empty(), wepsd = !wroll_.empty();
  for (std::size_t i = 0; i + 1 < begin_.size(); ++i) {
    for (Index k = begin_[i]; k < begin_[i + 1]; ++k) {
      const Vec3 rl = epsd ? roll_[k] : Vec3{};
      if (shear_[k] == Vec3{} && rl == Vec3{}) continue;
      pairs.push_back({id[i], id[partner_[k]], shear_[k], rl});
    }
    for (Index k = wbegin_[i]; k < wbegin_[i + 1]; ++k) {
      const Vec3 rl = wepsd ? wroll_[k] : Vec3{};
      if (wshear_[k] == Vec3{} && rl == Vec3{}) continue;
      walls.push_back({id[i], wid_[k], wshear_[k], rl});
    }
  }
}

void NeighborList::restore(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                           std::size_t builds, const std::vector<PairHistory>& pair_hist,
                           const std::vector<WallHistory>& wall_hist, const std::vector<Index>& wall_counts,
                           const std::vector<Index>& wall_elements, LevelBase base) {
  *this = NeighborList(cfg_);
  build(ps, walls, index, {}, base); // a new wall-list version (build) before anyone reads them
  stats_.builds = builds;
  if (!wall_counts.empty() || !wall_elements.empty()) {
    const std::size_t n = ps.size();
    if (wall_counts.size() != n) throw std::runtime_error("checkpoint wall list does not match the particles");
    wbegin_.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) wbegin_[i + 1] = wbegin_[i] + wall_counts[i];
    if (wbegin_[n] != wall_elements.size()) throw std::runtime_error("checkpoint wall list is inconsistent");
    welem_ = wall_elements;
    wid_.resize(welem_.size());
    for (std::size_t k = 0; k < welem_.size(); ++k) {
      if (welem_[k] >= walls.size()) throw std::runtime_error("checkpoint wall list names a missing element");
      wid_[k] = walls[welem_[k]].id;
    }
    wshear_.assign(welem_.size(), Vec3{});
    wroll_.assign(cfg_.rolling_history ? welem_.size() : 0, Vec3{});
    stats_.wall_pairs = welem_.size();
  }
  set_history(ps, pair_hist, wall_hist, true);
}

LevelBase LevelBase::of_radii(double rmin, double rmax) {
  return {rmin, static_cast<std::uint32_t>(levels_for(rmin, rmax))};
}

std::uint32_t LevelBase::level(double r) const { return level_for(r, rmin, static_cast<int>(nlev)); }

void NeighborList::import_history(const ParticleStore& ps, const std::vector<PairHistory>& pairs,
                                  const std::vector<WallHistory>& walls) {
  if (pairs.empty() && walls.empty()) return;
  set_history(ps, pairs, walls, false);
}

void NeighborList::set_history(const ParticleStore& ps, const std::vector<PairHistory>& pairs,
                               const std::vector<WallHistory>& walls, bool strict) {
  const IdIndex index_of(ps);
  const bool epsd = !roll_.empty(), wepsd = !wroll_.empty();
  auto missing = [strict](const char* what) {
    if (strict) throw std::runtime_error(what);
  };
  for (const auto& h : pairs) {
    const Index i = index_of(h.owner), j = index_of(h.partner);
    if (i == kNone || j == kNone) {
      missing("checkpoint history names a particle that does not exist");
      continue;
    }
    // stored at either side (a checkpoint of a distributed run lists each pair as its rank did)
    const auto [k, sign] = find_pair(begin_, partner_, i, j);
    if (k == kNone) {
      missing("checkpoint history pair is not in the rebuilt list");
      continue;
    }
    shear_[k] = sign * h.shear;
    if (epsd) roll_[k] = sign * h.rolling;
  }
  for (const auto& h : walls) {
    const Index i = index_of(h.particle);
    if (i == kNone) {
      missing("checkpoint wall history names a particle that does not exist");
      continue;
    }
    bool found = false;
    for (Index k = wbegin_[i]; k < wbegin_[i + 1] && !found; ++k)
      if (wid_[k] == h.element) {
        wshear_[k] = h.shear;
        if (wepsd) wroll_[k] = h.rolling;
        found = true;
      }
    if (!found) missing("checkpoint wall history is not in the rebuilt list");
  }
}

std::size_t NeighborList::bytes() const {
  auto vb = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = vb(begin_) + vb(partner_) + vb(shear_) + vb(roll_) + vb(wbegin_) + vb(welem_) + vb(wid_) +
                  vb(wshear_) + vb(wroll_) + vb(old_begin_) + vb(old_partner_) + vb(old_shear_) +
                  vb(old_roll_) + vb(old_wbegin_) + vb(old_welem_) + vb(old_wid_) + vb(old_wshear_) +
                  vb(old_wroll_) + vb(x0_) + vb(chunk_slot_begin_) + vb(gather_begin_) + vb(gather_target_) + vb(gather_slot_) +
                  vb(release_begin_) + vb(release_order_) + vb(release_at_) +
                  vb(cross_f_) + vb(cross_t_) + vb(cross_e_) + vb(cross_r_) + vb(level_of_) + vb(cell_start_) + vb(cell_items_) + vb(inserted_) + vb(aux_start_) + vb(aux_items_);
  for (const auto& v : block_partners_) b += vb(v);
  for (const auto& v : block_walls_) b += vb(v);
  return b;
}

} // namespace rubble
