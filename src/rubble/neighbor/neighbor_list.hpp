#pragma once
/// \file
/// Contact candidates: a hierarchy of hashed grids, Verlet lists with a skin, contact
/// history carried across rebuilds by id pair, and the fixed chunking that makes the force
/// sum independent of the thread count.
///
/// Grid hierarchy (Ogarko & Luding 2012, "A fast multilevel algorithm for contact detection
/// of arbitrarily polydisperse objects"): level L holds particles with radius in
/// [r_min 2^L, r_min 2^{L+1}); its cell size is 2 r_max(L) + skin. A particle searches its
/// own level and every coarser level, never a finer one, so a 300 mm rock never scans the
/// cells of 3 mm fragments; the fragment finds the rock instead. Cells are hashed, so memory
/// follows the particle count, not the domain volume.
///
/// Each pair is stored once: at the particle of the finer level, or at the lower index (with
/// `owner_by_id`, the lower id) when both are on one level. Lists are sorted by partner index.
///
/// Deterministic force sums: particles are cut into fixed chunks of `chunk_size` consecutive
/// indices (independent of the thread count). A chunk adds pair forces directly to the
/// partners inside the chunk; forces on partners in other chunks go to "cross slots", which
/// are summed per particle afterwards in slot order. Every sum thus has one fixed order.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "rubble/core/types.hpp"
#include "rubble/core/vec3.hpp"
#include "rubble/geometry/wall.hpp"
#include "rubble/neighbor/wall_index.hpp"

namespace rubble {

class ParticleStore;

/// Contact history of one pair, keyed by identity (checkpoints).
struct PairHistory {
  ParticleId owner = 0, partner = 0; ///< the pair as stored (vectors seen from the owner)
  Vec3 shear, rolling;
};
struct WallHistory {
  ParticleId particle = 0;
  WallElementId element = 0;
  Vec3 shear, rolling;
};

struct NeighborConfig {
  double skin = 0.0;            ///< Verlet skin [m]
  std::size_t chunk_size = 2048; ///< particles per force chunk (fixed, not per thread)
  bool rolling_history = false; ///< keep a rolling-spring history per contact (EPSD)
  bool strain_energy = false;   ///< cross slots also carry the partner's strain energy
  bool rolling_magnitude = false; ///< cross slots also carry the partner's rolling torque magnitude (cdt_edem)
  /// On one level a pair is owned by its lower id rather than its lower index, so that which
  /// particle owns a pair (and from which side its contact is evaluated) does not depend on
  /// the numbering: the rule of exact sums (SimConfig::exact_sums) and of MPI ranks.
  bool owner_by_id = false;
};

/// Statistics of the last build, for logs and benchmarks.
struct NeighborStats {
  std::size_t pairs = 0;
  std::size_t wall_pairs = 0;
  std::size_t cross_slots = 0;
  std::size_t levels = 0;
  std::size_t builds = 0;
  std::size_t wall_builds = 0; ///< wall-only rebuilds
  std::size_t updates = 0;     ///< updates for particles that came or went, without a search of all
  /// partial builds: the displacement check's builds that renewed only the particles that had
  /// moved furthest (refresh_moved)
  std::size_t refreshes = 0;
};

/// The levels of radii of the last full build: level L holds r in [rmin 2^L, rmin 2^{L+1}),
/// clamped to [0, nlev). Updates place new particles on these levels, and a restore builds
/// with them, so that a restored list is the list of the run that wrote the checkpoint.
struct LevelBase {
  double rmin = 0; ///< 0: not set (a build takes the smallest radius)
  std::uint32_t nlev = 0;
  /// The levels a build gives particles with radii in [rmin, rmax] (rmax > 0): what MPI ranks
  /// agree on from the global smallest and largest radius.
  static LevelBase of_radii(double rmin, double rmax);
  /// The level of radius r.
  [[nodiscard]] std::uint32_t level(double r) const;
};
/// The levels of exact sums: octaves of radius from 2^-24 m (60 nm) up, 24 of them (to 1 m).
/// With the same levels at every build, which particle of a pair is on the finer level, and so
/// owns the pair and is its contact's first body, depends on the two radii alone: not on the
/// smallest particle present at a build, hence not on when builds happen (a displacement
/// check, particles that came, an MPI rank's exchange). Levels without particles cost nothing.
inline constexpr LevelBase kAbsoluteLevels{0x1p-24, 24};

class NeighborList {
public:
  explicit NeighborList(NeighborConfig cfg = {}) : cfg_(cfg) {}

  /// Rebuilds the lists for the current positions. `new_to_old[i]` gives the index particle
  /// i had at the previous build (kNone for a new particle); an empty span means the indices
  /// did not change. Contact history is carried over for every pair that persists.
  /// Wall candidates come from `index` (with the parts' current poses).
  /// `base` sets the levels of radii (a restore); by default they come from the smallest radius.
  void build(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
             std::span<const Index> new_to_old, LevelBase base = {});
  /// The same with every wall element a candidate of every particle (small tests).
  void build(const ParticleStore& ps, std::span<const WallElement> walls, std::span<const Index> new_to_old) {
    build(ps, walls, WallIndex{}, new_to_old);
  }
  /// Rebuilds the wall lists of the parts flagged in `parts` (one flag per part; those that
  /// moved since their last search), particle indices unchanged since the last build: every
  /// other part's entry, with its history, stays. A particle that moved delta from its
  /// reference position takes walls within r + skin + delta, which keeps the list valid until
  /// the particle orders a build (delta + skin/2 more at most) or a flagged part moves skin/2
  /// more. Rows stay in element order, so a touching contact is listed, and evaluated, where a
  /// search of every part would put it: the forces do not depend on which parts were searched.
  void rebuild_walls(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                     const std::vector<char>& parts);
  /// Brings the lists up to date after particles were removed or appended, without searching
  /// every particle (breakage, feeders, sinks; issue 11). `kept[k]` is the list index at the
  /// last build or update of the store's particle k, ascending; the particles from kept.size()
  /// on are new and searched for alone, against the grid of the last build (reference
  /// positions) and the particles inserted since. Their reference position is their position
  /// now, which keeps the Verlet rule exact: every particle stays within half the skin of its
  /// reference until the displacement check orders a build. The result is the list that a
  /// build at the reference positions with the same level base gives (pairs, owners, order),
  /// which is what a restore rebuilds. New particles start without history (as in a build).
  void update(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
              std::span<const Index> kept);
  /// Partial build (issue 11): the particles `moved` (ascending indices; those that moved
  /// furthest from their reference positions) get their reference position now and their pairs
  /// and wall candidates searched anew, against the grid of the last build (reference
  /// positions) and the particles inserted or renewed since; every other list entry and every
  /// history of a pair that stays listed are kept. The Verlet rule holds particle by particle
  /// (a pair is listed when |x0_i - x0_j| < r_i + r_j + skin, and nothing moves more than half
  /// the skin from its own reference), so the result is again the list a build at the
  /// reference positions gives, which is what a restore rebuilds. When a crusher's hammers
  /// strike a few particles, a build of every particle's lists is ordered every few steps
  /// though nearly all of them have hardly moved. No MPI ghosts.
  void refresh_moved(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                     std::span<const Index> moved);
  /// Particles renewed by refresh_moved since the last full build (checkpointed: whether the
  /// next check refreshes or builds depends on it).
  [[nodiscard]] std::size_t refreshed_since_build() const { return refreshed_; }
  /// The wall-rebuild, update and partial-build counters (a restart; restore() sets the build
  /// counter).
  void set_counters(std::size_t wall_builds, std::size_t updates, std::size_t refreshes = 0, std::size_t refreshed = 0) {
    stats_.wall_builds = wall_builds;
    stats_.updates = updates;
    stats_.refreshes = refreshes;
    refreshed_ = refreshed;
    updates_at_build_ = updates;
  }
  /// The levels of the last full build.
  [[nodiscard]] LevelBase level_base() const { return {grid_.rmin, static_cast<std::uint32_t>(grid_.nlev)}; }
  /// The wall lists as (counts per particle, element indices), for checkpoints.
  void export_wall_list(std::vector<Index>& counts, std::vector<Index>& elements) const;

  /// Every non-zero history entry, keyed by ids.
  void export_history(const ParticleStore& ps, std::vector<PairHistory>& pairs,
                      std::vector<WallHistory>& walls) const;
  /// Rebuilds the lists exactly as a build at the store's current positions would, then sets
  /// the history from `pairs` / `walls` and the build counter to `builds` (restart).
  /// `wall_counts`/`wall_elements` (from export_wall_list) replace the rebuilt wall lists
  /// when given, since wall-only rebuilds may have changed them since the last full build.
  /// `base` gives the levels of the original build (level_base()).
  void restore(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
               std::size_t builds, const std::vector<PairHistory>& pair_hist,
               const std::vector<WallHistory>& wall_hist, const std::vector<Index>& wall_counts = {},
               const std::vector<Index>& wall_elements = {}, LevelBase base = {});

  /// The rebuild rule (Verlet): a list stays valid while nothing moved more than half the
  /// skin since its build. `displacement` is the largest displacement of a particle (or of a
  /// machine part's surface) since then [m].
  [[nodiscard]] bool moved_beyond_skin(double displacement) const { return displacement > 0.5 * cfg_.skin; }
  [[nodiscard]] bool moved2_beyond_skin(double displacement2) const {
    return displacement2 > 0.25 * cfg_.skin * cfg_.skin;
  }

  static constexpr Index kNone = 0xffffffffu;

  // CSR pair list
  [[nodiscard]] std::size_t num_particles() const { return begin_.empty() ? 0 : begin_.size() - 1; }
  const ListOffset* begin() const { return begin_.data(); } ///< pairs of particle i: [begin[i], begin[i+1])
  const Index* partner() const { return partner_.data(); }   ///< by list offset: the partner's index
  Vec3* shear() { return shear_.data(); }
  const Vec3* shear() const { return shear_.data(); }
  Vec3* rolling() { return roll_.empty() ? nullptr : roll_.data(); }
  [[nodiscard]] std::size_t num_pairs() const { return partner_.size(); }
  // CSR wall list
  const ListOffset* wall_begin() const { return wbegin_.data(); }
  const WallSlot* wall_element() const { return welem_.data(); } ///< by wall-pair offset
  Vec3* wall_shear() { return wshear_.data(); }
  const Vec3* wall_shear() const { return wshear_.data(); }
  Vec3* wall_rolling() { return wroll_.empty() ? nullptr : wroll_.data(); }
  [[nodiscard]] std::size_t num_wall_pairs() const { return welem_.size(); }
  // chunks and cross slots
  [[nodiscard]] std::size_t chunk_size() const { return cfg_.chunk_size; }
  [[nodiscard]] std::size_t num_chunks() const { return chunk_slot_begin_.empty() ? 0 : chunk_slot_begin_.size() - 1; }
  const ListOffset* chunk_slot_begin() const { return chunk_slot_begin_.data(); }
  /// The gather lists: the cross slots that target each particle, as entries (target, slot)
  /// sorted by target and, for one target, by slot; chunk c's particles are the targets of
  /// entries [gather_begin()[c], gather_begin()[c + 1]). A chunk adds its slots in one loop
  /// over its entries (sim/chunk_kick.hpp): a loop per particle of 0, 1 or 2 slots exited at
  /// a different count each time, a mispredicted branch a particle.
  const ListOffset* gather_begin() const { return gather_begin_.data(); }
  const Index* gather_target() const { return gather_target_.data(); }
  const ListOffset* gather_slot() const { return gather_slot_.data(); }
  /// The chunks in the order they become free: no pair of a chunk after chunk p reads or writes
  /// the particles of chunks release_order()[release_begin()[p] .. release_begin()[p + 1]), so
  /// once chunks 0..p have been evaluated, those chunks' particles may be integrated (the force
  /// loop's chunk kick, sim/chunk_kick.hpp). A chunk is free at the latest chunk whose pairs
  /// reach it, never before itself.
  const Index* release_begin() const { return release_begin_.data(); }
  const Index* release_order() const { return release_order_.data(); }
  /// For each chunk, the chunk at whose end it is free (itself, or a later one whose pairs reach it).
  const Index* release_at() const { return release_at_.data(); }
  Vec3* cross_force() { return cross_f_.data(); }
  const Vec3* cross_force() const { return cross_f_.data(); }
  Vec3* cross_torque() { return cross_t_.data(); }
  const Vec3* cross_torque() const { return cross_t_.data(); }
  double* cross_energy() { return cross_e_.data(); }
  const double* cross_energy() const { return cross_e_.data(); }
  double* cross_rolling() { return cross_r_.data(); }
  const double* cross_rolling() const { return cross_r_.data(); }

  /// Positions at the last build (for the skin criterion).
  const Vec3* reference_positions() const { return x0_.data(); }

  [[nodiscard]] const NeighborStats& stats() const { return stats_; }
  /// Names the wall lists' current content: it changes (to a value no list of any NeighborList
  /// has had) whenever they may have changed (a build, a wall rebuild, an update, a restore),
  /// so that a cache of what they hold knows when to refresh.
  [[nodiscard]] std::uint64_t wall_list_version() const { return wall_version_; }
  [[nodiscard]] const NeighborConfig& config() const { return cfg_; }
  /// MPI ranks: the particles from index `n` on are ghosts (copies of other ranks' particles).
  /// The next builds list no pair of two ghosts and give ghosts no wall candidates, so that
  /// every contact is evaluated for a particle this rank owns. Default: none are ghosts.
  void set_owned(std::size_t n) { owned_ = n; }
  /// Sets the history of every listed pair and wall contact named in `pairs` / `walls` (by
  /// ids, as export_history() writes them; a pair stored the other way round takes the vectors
  /// with the sign flipped), after a build: the histories that came with particles from other
  /// ranks. Entries whose contact is not listed are skipped (the pair separated beyond the skin).
  void import_history(const ParticleStore& ps, const std::vector<PairHistory>& pairs,
                      const std::vector<WallHistory>& walls);
  /// Bytes held by all arrays (capacity).
  [[nodiscard]] std::size_t bytes() const;

  /// The grid of the last build: one hashed cell grid per level of radii, all in one bucket
  /// table, cells counted from the lowest particle corner. Kept after the build for updates.
  struct GridLevel {
    double cell = 0;        ///< cell edge: 2 rmax + skin
    double rmax = 0;        ///< largest radius on the level
    std::uint64_t mask = 0; ///< buckets on the level - 1 (a power of 2)
    std::size_t offset = 0; ///< first bucket of the level in the shared bucket table
    std::size_t count = 0;  ///< particles on the level
  };
  struct Grid {
    static constexpr int kMaxLevels = 24;
    std::array<GridLevel, kMaxLevels> lev{};
    int nlev = 1;
    double rmin = 0; ///< level base
    Vec3 lo;
    std::size_t nbuckets = 0;
  };

private:
  void keep_active_history();
  /// The histories named by id set on the listed contacts (import_history, restore). `strict`:
  /// a contact not listed, or a particle not present, is an error (a checkpoint's); else skipped.
  void set_history(const ParticleStore& ps, const std::vector<PairHistory>& pairs, const std::vector<WallHistory>& walls,
                   bool strict);
  /// The level of radius r on the grid's levels.
  [[nodiscard]] Index level_of_radius(double r) const;
  /// Appends to `out` the (owner, partner) pairs of particle i (new, or renewed by
  /// refresh_moved) with the grid's particles and with the inserted ones, except those searched
  /// in the same call with a higher index, which find i themselves: the particles from
  /// `first_searched` on, and those `searched` marks (when given). A pair may come twice (two
  /// cells in reach that hash to one bucket): the caller sorts the pairs and drops repeats.
  void new_particle_pairs(const ParticleStore& ps, Index i, std::vector<std::pair<Index, Index>>& out,
                          std::vector<std::uint64_t>& buckets, std::size_t first_searched,
                          const std::vector<char>* searched = nullptr) const;
  /// The inserted particles (inserted_) in buckets of the grid's levels at their reference
  /// positions (aux_*), for new_particle_pairs.
  void index_inserted(const ParticleStore& ps);
  /// update()'s second half: the store's particles from nk on are new; their pairs and wall
  /// candidates go into the lists (the grid rebuilt first if the last build let it go).
  void insert_new(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                  std::size_t nk);
  /// The pair and wall candidates of every particle (CSR begin_/partner_, wbegin_/welem_/wid_)
  /// from a multi-level hashed grid, searched in fixed blocks of particles.
  void find_pairs(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                  LevelBase base = {});
  /// Appends the wall candidates of particle i (reach r + skin + extra) to out, in element
  /// order; `parts` (when given): of the parts flagged alone.
  void find_walls(Vec3 x, double r, double extra, std::span<const WallElement> walls, const WallIndex& index,
                  std::vector<Index>& scratch, std::vector<Index>& out, const std::vector<char>* parts = nullptr) const;
  /// A wall rebuild's search: each particle's wall candidates (of the flagged parts, when given)
  /// into block_walls_, in fixed blocks of particles, and their number at count[i + 1].
  void wall_candidates_in_blocks(const ParticleStore& ps, std::span<const WallElement> walls, const WallIndex& index,
                                 const std::vector<char>* parts, std::vector<Index>& count);
  /// Wall rows written anew, entry by entry (a wall rebuild of some parts, a partial build).
  struct WallRows {
    std::vector<Index> begin, elem;
    std::vector<WallElementId> id;
    std::vector<Vec3> shear, roll;
  };
  /// Appends element e to the rows, with the history of the current entry of e among the
  /// current entries [k0, k1) (one row), if there is one.
  void add_wall_entry(WallRows& rows, std::span<const WallElement> walls, Index e, Index k0, Index k1) const;
  /// Appends the current entry k, history and all.
  void keep_wall_entry(WallRows& rows, Index k) const;
  /// The rows in place of the current wall lists.
  void adopt_wall_rows(WallRows& rows);
  /// begin_ and wbegin_ from per-particle counts to offsets, and partner_ from the per-block
  /// partners at those offsets.
  void gather_pair_blocks(std::size_t n);
  /// welem_ and wid_ from the per-block wall candidates, at the offsets of wbegin_.
  void gather_wall_blocks(std::size_t n, std::span<const WallElement> walls);
  void carry_history(std::span<const Index> new_to_old, const ParticleStore& ps,
                     std::span<const WallElement> walls);
  void build_cross_slots();

  NeighborConfig cfg_;
  std::size_t owned_ = ~std::size_t{0}; ///< particles [owned_, n) are ghosts (set_owned)
  NeighborStats stats_;
  std::uint64_t wall_version_ = 0;
  void new_wall_version();
  std::vector<Index> begin_, partner_;
  std::vector<Vec3> shear_, roll_;
  std::vector<Index> wbegin_, welem_;
  std::vector<WallElementId> wid_;
  std::vector<Vec3> wshear_, wroll_;
  // previous build, for history carry-over
  std::vector<Index> old_begin_, old_partner_, old_wbegin_, old_welem_;
  std::vector<Vec3> old_shear_, old_roll_, old_wshear_, old_wroll_;
  std::vector<WallElementId> old_wid_;
  std::vector<std::vector<Index>> block_partners_, block_walls_;
  std::vector<Vec3> x0_; ///< positions at the last build
  std::vector<Index> chunk_slot_begin_, gather_begin_, gather_target_, gather_slot_;
  std::vector<Index> release_begin_, release_order_; ///< chunks by when they are free (release_begin())
  std::vector<Index> release_at_;                    ///< each chunk's release point (release_at())
  std::vector<Vec3> cross_f_, cross_t_;
  std::vector<double> cross_e_, cross_r_;
  // the grid of the last build, kept for updates (indices renumbered when particles go;
  // kNone for a particle that went), and the particles inserted since, with their levels
  Grid grid_;
  std::vector<Index> level_of_, cell_start_, cell_items_, inserted_;
  // inserted_ in the grid's buckets (index_inserted): items by bucket, per level their count
  // and largest radius
  std::vector<Index> aux_start_, aux_items_;
  std::array<std::size_t, Grid::kMaxLevels> aux_count_{};
  std::array<double, Grid::kMaxLevels> aux_rmax_{};
  bool grid_kept_ = false;          ///< the grid arrays hold the last build's grid
  std::size_t updates_at_build_ = 0; ///< stats_.updates at the last build
  std::size_t refreshed_ = 0;        ///< particles renewed by refresh_moved since the last build
};

} // namespace rubble
