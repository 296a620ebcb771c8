#include "rubble/sim/simulation.hpp"

#include <algorithm>
#include <cstring>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "rubble/contact/hertz_mindlin.hpp"
#include "rubble/contact/sibling.hpp"
#include "rubble/core/error.hpp"
#include "rubble/io/archive.hpp"
#include "rubble/sim/chunk_kick.hpp"
#include "rubble/sim/wall_contact.hpp"

namespace rubble {

namespace {

/// Sum over i in [0, n) of term(i), in fixed chunks so the result does not depend on the
/// thread count.
/// With `exact`, in fixed point, and `reduce` (the sum over MPI ranks) applied to it before it
/// is rounded.
template <class T, class F, class Reduce>
T fixed_order_sum(std::size_t n, F term, bool exact, Reduce reduce) {
  constexpr std::size_t kChunk = 4096;
  const std::size_t nc = (n + kChunk - 1) / kChunk;
  if (exact) { // in fixed point: the same bits in any order (exact_sums)
    using X = decltype(to_fixed(T{}));
    std::vector<X> part(nc, X{});
#pragma omp parallel for schedule(static)
    for (std::size_t c = 0; c < nc; ++c) {
      X s{};
      for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) s += to_fixed(term(i));
      part[c] = s;
    }
    X s{};
    for (const X& p : part) s += p;
    if constexpr (std::is_same_v<X, FixedVec3>) {
      Fixed a[3] = {s.x, s.y, s.z};
      reduce(std::span<Fixed>(a, 3));
      s = {a[0], a[1], a[2]};
    } else {
      reduce(std::span<Fixed>(&s, 1));
    }
    return to_double(s);
  }
  std::vector<T> part(nc, T{});
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < nc; ++c) {
    T s{};
    for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) s += term(i);
    part[c] = s;
  }
  T s{};
  for (const T& p : part) s += p;
  return s;
}

/// Interleaves the low 21 bits of v with two zero bits between each (Morton encoding).
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

} // namespace

double rayleigh_time(double radius, const Material& m) {
  return M_PI * radius * std::sqrt(m.density / m.shear_modulus()) / (0.1631 * m.poisson_ratio + 0.8766);
}

void ChunkKick::operator()(std::size_t c, Vec3* fc, Vec3* tc, bool clear) const {
  const std::size_t i0 = c * chunk_size;
  const std::size_t i1 = std::min(owned, (c + 1) * chunk_size); // MPI: ghosts are not integrated here
  double loss = 0; // in this frame: the per-chunk array is shared (no false sharing)
  Fixed xloss = 0;
  double d2 = 0;
  // the chunk's cross slots first, then each particle (the same sums as a gather per particle)
  if (exact) gather(c, xs);
  else gather(c, i0, fc, tc, strain, roll_mag);
  for (std::size_t i = i0; i < i1; ++i) {
    Vec3 fi, ti, vi = v[i], wi = w[i];
    double tr;
    if (exact) {
      tr = round_sums(xs[i], fi, ti, strain, i, gather.energy, roll);
    } else {
      fi = fc[i - i0];
      ti = tc[i - i0];
      if (clear) fc[i - i0] = tc[i - i0] = Vec3{};
      tr = roll ? roll_mag[i] : 0.0;
    }
    half_kick(vi, wi, fi, ti, inv_mass[i], inv_inertia[i], hdt, g);
    if (roll && tr > 0) {
      const Vec3 w0 = wi;
      wi = apply_rolling_friction(w0, dt * inv_inertia[i] * tr);
      if (audit_roll) {
        const double e = 0.5 * (norm2(w0) - norm2(wi)) / inv_inertia[i];
        if (exact) xloss += to_fixed(e);
        else loss += e;
      }
    }
    if (fuse) { // the next step's first half kick and drift, as at its start
      half_kick(vi, wi, fi, ti, inv_mass[i], inv_inertia[i], hdt, g);
      d2 = std::max(d2, drift(x[i], vi, dt, ref ? ref + i : nullptr));
    } else { // the forces stay for the next step's first half kick (and checkpoints)
      f[i] = fi;
      t[i] = ti;
    }
    v[i] = vi;
    w[i] = wi;
  }
  if (audit_roll) {
    if (exact) xroll_loss[c] = xloss;
    else roll_loss[c] = loss;
  }
  if (fuse) disp2[c] = d2;
}

Simulation::Simulation(MaterialTable materials, SimConfig cfg) : mats_(std::move(materials)), cfg_(cfg) {
  if (!(std::isfinite(cfg_.dt) && cfg_.dt > 0))
    throw InputError(fmt::format("time step = {} s, must be > 0", cfg_.dt));
  if (!(cfg_.skin >= 0)) throw InputError(fmt::format("skin = {} m, must be >= 0", cfg_.skin));
  if (cfg_.chunk_size == 0) throw InputError("chunk_size must be > 0");
  Part world;
  world.name = "world";
  parts_.push_back(world);
}

void Simulation::set_skin(double skin) {
  if (!(skin >= 0)) throw InputError(fmt::format("skin = {} m, must be >= 0", skin));
  cfg_.skin = skin;
  walls_changed_ = true; // the list's configuration changes: a build
}

Index Simulation::add_particle(ParticleInit p, const std::string& material) {
  p.material = mats_.id(material);
  p.density = mats_[p.material].density;
  return add_particle(p);
}

Index Simulation::add_particle(ParticleInit p) {
  // distributed: every rank makes this call; the owner of the position adds the particle
  if (dom_ && ready_ && !owns_position(p.position)) {
    ps_.skip_id(p.id);
    return NeighborList::kNone;
  }
  if (p.material >= mats_.size())
    throw InputError(fmt::format("particle {}: material index {} does not exist", p.id, p.material));
  if (p.density == 0) p.density = mats_[p.material].density;
  const Index i = ps_.add(p);
  // an empty map means "unchanged since the last build"; new indices are then past its end
  if (!to_last_build_.empty()) to_last_build_.push_back(NeighborList::kNone);
  structure_changed_ = true;
  return i;
}

void Simulation::remove_particle(Index i) {
  if (is_ghost(i)) throw std::logic_error("remove_particle: a ghost is removed on its owner");
  ps_.mark_removed(i);
  structure_changed_ = true;
}

WallElementId Simulation::add_plane(Vec3 point, Vec3 normal, const std::string& material) {
  const double l = norm(normal);
  if (!(l > 0) || !std::isfinite(l)) throw InputError("plane: normal must be a non-zero finite vector");
  WallElement w;
  w.kind = WallKind::Plane;
  w.material = mats_.id(material);
  w.id = next_wall_id_++;
  w.point = point;
  w.normal = (1.0 / l) * normal;
  walls_.push_back(w);
  rest_.push_back(w);
  wall_index_dirty_ = true;
  structure_changed_ = walls_changed_ = true;
  return w.id;
}

WallElementId Simulation::add_triangle(Vec3 a, Vec3 b, Vec3 c, const std::string& material, std::uint32_t group) {
  const Vec3 nrm = cross(b - a, c - a);
  const double l = norm(nrm);
  const double scale = std::max({norm(b - a), norm(c - a), norm(c - b)});
  if (!std::isfinite(l) || !(l > 1e-12 * scale * scale))
    throw InputError(fmt::format("triangle ({}, {}, {}) ({}, {}, {}) ({}, {}, {}): degenerate (zero area) or not finite",
                                 a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z));
  WallElement w;
  w.kind = WallKind::Triangle;
  w.material = mats_.id(material);
  w.id = next_wall_id_++;
  w.group = group == 0 ? next_group_++ : group;
  w.point = a;
  w.b = b;
  w.c = c;
  w.normal = (1.0 / l) * nrm;
  walls_.push_back(w);
  rest_.push_back(w);
  wall_index_dirty_ = true;
  if (wear_on_) wear_.resize(walls_.size());
  structure_changed_ = walls_changed_ = true;
  return w.id;
}

std::uint32_t Simulation::add_plate(const std::array<Vec3, 4>& corners, const std::string& material) {
  return add_mesh({{corners[0], corners[1], corners[2]}, {corners[0], corners[2], corners[3]}}, material);
}

void Simulation::add_box(Vec3 lo, Vec3 hi, const std::string& material, const std::vector<std::string>& open) {
  if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
    throw InputError(fmt::format("box: min ({}, {}, {}) must be below max ({}, {}, {}) in every axis", lo.x,
                                 lo.y, lo.z, hi.x, hi.y, hi.z));
  auto is_open = [&](const char* a, const char* b) {
    return std::find(open.begin(), open.end(), a) != open.end() ||
           (b && std::find(open.begin(), open.end(), b) != open.end());
  };
  for (const auto& o : open) {
    static const char* known[] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "top", "bottom"};
    if (std::find(std::begin(known), std::end(known), o) == std::end(known))
      throw InputError(fmt::format("box: unknown open face '{}' (use xmin xmax ymin ymax zmin zmax top bottom)", o));
  }
  if (!is_open("xmin", nullptr)) add_plane(lo, {1, 0, 0}, material);
  if (!is_open("xmax", nullptr)) add_plane(hi, {-1, 0, 0}, material);
  if (!is_open("ymin", nullptr)) add_plane(lo, {0, 1, 0}, material);
  if (!is_open("ymax", nullptr)) add_plane(hi, {0, -1, 0}, material);
  if (!is_open("zmin", "bottom")) add_plane(lo, {0, 0, 1}, material);
  if (!is_open("zmax", "top")) add_plane(hi, {0, 0, -1}, material);
}

std::vector<RayleighReport> Simulation::rayleigh() const {
  std::vector<double> rmin(mats_.size(), 0);
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    const auto m = ps_.material()[i];
    if (rmin[m] == 0 || ps_.radius()[i] < rmin[m]) rmin[m] = ps_.radius()[i];
  }
  std::vector<RayleighReport> out;
  for (std::size_t m = 0; m < mats_.size(); ++m)
    if (rmin[m] > 0) out.push_back({mats_[static_cast<MaterialId>(m)].name, rmin[m], rayleigh_time(rmin[m], mats_[static_cast<MaterialId>(m)])});
  return out;
}

NeighborConfig Simulation::neighbor_config() const {
  return NeighborConfig{cfg_.skin, cfg_.chunk_size, rolling_has_history(cfg_.rolling), !shear_fraction_.empty(),
                        rolling_is_implicit(cfg_.rolling), cfg_.exact_sums};
}

void Simulation::rebuild_pair_table() {
  nmat_ = mats_.size();
  pair_table_.assign(nmat_ * nmat_, PairParams{});
  pair_defined_.assign(nmat_ * nmat_, 0);
  for (MaterialId a = 0; a < nmat_; ++a)
    for (MaterialId b = 0; b < nmat_; ++b) {
      if (!mats_.has_pair(a, b)) continue;
      const auto& c = mats_.pair(a, b);
      const auto& ma = mats_[a];
      const auto& mb = mats_[b];
      pair_table_[a * nmat_ + b] = make_pair_params(ma.youngs_modulus, ma.poisson_ratio, mb.youngs_modulus,
                                                   mb.poisson_ratio, c.restitution, c.sliding_friction,
                                                   c.rolling_friction);
      pair_table_[a * nmat_ + b].limit_damping = cfg_.limit_damping;
      if (!shear_fraction_.empty()) {
        PairParams& pp = pair_table_[a * nmat_ + b];
        const double ca = hertz_compliance(ma.youngs_modulus, ma.poisson_ratio);
        const double cb = hertz_compliance(mb.youngs_modulus, mb.poisson_ratio);
        pp.share_n_i = ca / (ca + cb);
        pp.share_n_j = cb / (ca + cb);
        pp.share_t_i = pp.share_n_i * shear_fraction_[a];
        pp.share_t_j = pp.share_n_j * shear_fraction_[b];
      }
      pair_defined_[a * nmat_ + b] = 1;
    }
  // every pair of materials that can meet must be defined: a missing pair names both
  std::vector<unsigned char> used(nmat_, 0), wall_used(nmat_, 0);
  for (std::size_t i = 0; i < ps_.size(); ++i) used[ps_.material()[i]] = 1;
  for (const auto& w : walls_) wall_used[w.material] = 1;
  for (MaterialId a = 0; a < nmat_; ++a) {
    if (!used[a]) continue;
    for (MaterialId b = 0; b < nmat_; ++b)
      if ((used[b] || wall_used[b]) && !pair_defined_[a * nmat_ + b]) (void)mats_.pair(a, b); // throws
  }
  // (PairParams is doubles and one 64-bit integer: no padding for memcmp to trip on)
  pair_table_uniform_ = !pair_table_.empty() && std::all_of(pair_table_.begin(), pair_table_.end(), [&](const PairParams& p) {
    return std::memcmp(&p, pair_table_.data(), sizeof(PairParams)) == 0;
  });
}

void Simulation::enable_strain_energy(std::vector<double> shear_fraction) {
  if (shear_fraction.size() != mats_.size())
    throw InputError(fmt::format("strain energy: {} shear fractions for {} materials", shear_fraction.size(), mats_.size()));
  shear_fraction_ = std::move(shear_fraction);
  structure_changed_ = walls_changed_ = true; // the list's configuration changes: a build
}

void Simulation::set_fragment_damping(std::size_t family_field, std::size_t birth_field, double time,
                                      double local_strength, double global_strength) {
  fragment_damping_ = {true, family_field, birth_field, time, local_strength, global_strength};
}

void Simulation::setup() {
  rebuild_pair_table();
  if (cfg_.skin == 0) {
    double rmin = 0;
    for (std::size_t i = 0; i < ps_.size(); ++i) rmin = (rmin == 0) ? ps_.radius()[i] : std::min(rmin, ps_.radius()[i]);
    cfg_.skin = default_skin(rmin);
  }
  double tmin = 0;
  std::string which;
  for (const auto& r : rayleigh())
    if (tmin == 0 || r.t_rayleigh < tmin) {
      tmin = r.t_rayleigh;
      which = r.material;
    }
  if (tmin > 0 && cfg_.dt > cfg_.max_rayleigh_fraction * tmin && !cfg_.force_dt)
    throw InputError(fmt::format(
        "time step {:.4g} s exceeds {:.0f} % of the smallest Rayleigh time {:.4g} s ({} at its smallest "
        "radius); the largest allowed step is {:.4g} s. Lower the step or force it.",
        cfg_.dt, 100 * cfg_.max_rayleigh_fraction, tmin, which, cfg_.max_rayleigh_fraction * tmin));
  if (dom_) distribute_initial(); // each rank keeps its own particles
  nl_ = NeighborList(neighbor_config());
  structure_changed_ = true;
  to_last_build_.clear();
  move_parts(time_);
  rebuild_lists();
  // the initial evaluation is not a step: it reads the contact springs but neither grows nor
  // writes them, so after n steps a spring holds n dt of tangential motion (LAMMPS's setup
  // does the same: no history update)
  evaluate_forces();
  finish_parts_step(false);
  ready_ = true;
}

void Simulation::evaluate_forces(ForceParts which) {
  compute_forces(false, which);
  const bool roll = rolling_is_implicit(cfg_.rolling);
  const CrossGather gather(nl_, !shear_fraction_.empty(), roll);
  Vec3* f = ps_.f();
  Vec3* t = ps_.t();
  double* se = strain_.data();
  const std::size_t n = ps_.size(), ch = nl_.chunk_size(), nc = nl_.num_chunks();
  const bool exact = cfg_.exact_sums;
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < nc; ++c) {
    if (exact) {
      gather(c, xsums_.data());
      for (std::size_t i = c * ch; i < std::min(n, (c + 1) * ch); ++i)
        round_sums(xsums_[i], f[i], t[i], se, i, gather.energy, roll);
    } else {
      gather(c, c * ch, f + c * ch, t + c * ch, se, roll_mag_.data());
    }
  }
}

std::pair<double, double> Simulation::time_force_parts(int reps) {
  if (!ready_) setup();
  using Clock = std::chrono::steady_clock;
  auto timed = [&](ForceParts which) {
    const auto t0 = Clock::now();
    for (int k = 0; k < reps; ++k) compute_forces(false, which);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const double pairs = timed(ForceParts::Pairs), walls = timed(ForceParts::Walls);
  evaluate_forces(); // the forces of the current state again
  return {pairs, walls};
}

void Simulation::apply_permutation(std::span<const Index> perm) {
  ps_.permute(perm);
  const std::size_t built = nl_.num_particles();
  std::vector<Index> m(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) {
    if (!to_last_build_.empty()) m[k] = to_last_build_[perm[k]];
    else m[k] = perm[k] < built ? perm[k] : NeighborList::kNone;
  }
  to_last_build_.swap(m);
}

void Simulation::spatial_sort() {
  const std::size_t n = ps_.size();
  if (n < 2) return;
  const Vec3* x = ps_.x();
  Vec3 lo = x[0];
  double rmin = ps_.radius()[0];
  for (std::size_t i = 1; i < n; ++i) {
    lo = {std::min(lo.x, x[i].x), std::min(lo.y, x[i].y), std::min(lo.z, x[i].z)};
    rmin = std::min(rmin, ps_.radius()[i]);
  }
  const double h = 2.0 * rmin + cfg_.skin;
  std::vector<std::pair<std::uint64_t, Index>> key(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    auto q = [&](double v, double o) { return static_cast<std::uint64_t>(std::max(0.0, std::floor((v - o) / h))); };
    key[i] = {spread3(q(x[i].x, lo.x)) | spread3(q(x[i].y, lo.y)) << 1 | spread3(q(x[i].z, lo.z)) << 2,
              static_cast<Index>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<Index> perm(n);
  for (std::size_t k = 0; k < n; ++k) perm[k] = key[k].second;
  apply_permutation(perm);
}

void Simulation::rebuild_lists() {
  // MPI: the ghosts go and the particles that left this rank's region are sent to their owner
  // (marked removed here, compacted below); those that came are appended after the compaction,
  // the ghosts after the sort
  if (dom_) migrate_out();
  if (ps_.removed_count() > 0) {
    std::vector<Index> keep;
    keep.reserve(ps_.size());
    for (std::size_t i = 0; i < ps_.size(); ++i)
      if (!ps_.removed(static_cast<Index>(i))) keep.push_back(static_cast<Index>(i));
    apply_permutation(keep);
    ps_.compact(); // clears the (now empty) removal marks
  }
  if (dom_) migrate_in();
  const std::size_t builds = nl_.stats().builds;
  if (cfg_.sort_every > 0 && builds % static_cast<std::size_t>(cfg_.sort_every) == 0) spatial_sort();
  if (structure_changed_) rebuild_pair_table(); // new particles may bring new material pairs
  ensure_wall_index();
  // exact sums: the same levels at every build and on every rank, so that a pair's owner is
  // a function of its radii and ids (kAbsoluteLevels)
  const LevelBase base = cfg_.exact_sums ? kAbsoluteLevels : LevelBase{};
  if (dom_) {
    add_ghosts(base);
    nl_.set_owned(owned());
  }
  sync_walls();
  nl_.build(ps_, walls_, wall_index_, to_last_build_, base);
  if (dom_) import_migrant_history();
  mark_parts_built();
  to_last_build_.clear();
  structure_changed_ = false;
  walls_changed_ = false;
}

void Simulation::refresh_lists() {
  // Particles came or went since the lists were built (breakage, feeders, sinks). Unless the
  // walls or the contact model changed too, the lists are updated for them alone: the new
  // particles are searched for against the last build's grid, the removed ones dropped
  // (NeighborList::update). A build follows when the displacement check asks for one.
  const std::size_t nb = nl_.num_particles();
  // distributed: a build with its exchange (by rule 3 of docs/mpi.md the results are the same)
  bool incremental = !dom_ && cfg_.list_updates && !walls_changed_ && nb > 0 && nb <= ps_.size();
  for (std::size_t k = 0; incremental && k < to_last_build_.size(); ++k)
    incremental = to_last_build_[k] == (k < nb ? static_cast<Index>(k) : NeighborList::kNone);
  if (!incremental) {
    rebuild_lists();
    return;
  }
  std::vector<Index> kept;
  kept.reserve(nb);
  for (std::size_t i = 0; i < nb; ++i)
    if (!ps_.removed(static_cast<Index>(i))) kept.push_back(static_cast<Index>(i));
  ps_.compact(); // keeps the order: survivors, then the new particles that stay
  rebuild_pair_table(); // new particles may bring new material pairs
  ensure_wall_index();
  sync_walls();
  nl_.update(ps_, walls_, wall_index_, kept);
  to_last_build_.clear();
  structure_changed_ = false;
}

bool Simulation::refresh_moved_lists() {
  // Partial builds (issue 11): after a hammer's blow a few particles cross half the skin while
  // nearly all the others have hardly moved. Those beyond a quarter of the skin are renewed
  // (reference position, pairs, wall candidates), the rest keep their lists; every particle
  // then has a quarter of the skin or more still to go. A full build instead when they are many
  // (more than a quarter of the particles: renewing costs about what a build does) or when the
  // particles renewed since the last build exceed half of all: the grid of the last build then
  // holds few of the particles where they are, and a build also restores the spatial sort's
  // order. The rule reads only what a checkpoint holds (positions, references, the count
  // renewed), so a restart decides the same. Not with MPI ranks (their exchange goes with the
  // builds), nor when particles or walls changed since the lists were last made.
  if (!cfg_.partial_builds || dom_ || structure_changed_ || walls_changed_ || !to_last_build_.empty()) return false;
  const std::size_t n = ps_.size();
  if (n == 0 || nl_.num_particles() != n || ps_.removed_count() > 0) return false;
  const Vec3* x = ps_.x();
  const Vec3* x0 = nl_.reference_positions();
  const double skin = nl_.config().skin;
  const double quarter2 = 0.0625 * skin * skin;
  std::vector<Index>& moved = moved_scratch_;
  moved.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (norm2(x[i] - x0[i]) > quarter2) moved.push_back(static_cast<Index>(i));
  const std::size_t renewed = nl_.refreshed_since_build() + moved.size();
  if (moved.empty() || 4 * moved.size() > n || 2 * renewed > n) return false;
  ensure_wall_index();
  sync_walls();
  nl_.refresh_moved(ps_, walls_, wall_index_, moved);
  return true;
}

void Simulation::step(bool fuse_next) {
  if (!ready_) setup();
  // phase timing (benchmarks): `lap(slot)` adds the time since the last lap to slot
  using Clock = std::chrono::steady_clock;
  Clock::time_point last = timing_ ? Clock::now() : Clock::time_point{};
  auto lap = [&](double& slot) {
    if (!timing_) return;
    const Clock::time_point now = Clock::now();
    slot += std::chrono::duration<double>(now - last).count();
    last = now;
  };
  if (changes_pending()) refresh_lists(); // particles added or removed between steps
  lap(times_.lists);
  const std::size_t n = owned(); // MPI: ghosts move with their owner's updates
  const double dt = cfg_.dt, hdt = 0.5 * dt;
  const Vec3 g = cfg_.gravity;
  Vec3* x = ps_.x();
  Vec3* v = ps_.v();
  Vec3* w = ps_.w();
  const Vec3* f = ps_.f();
  const Vec3* t = ps_.t();
  const double* im = ps_.inv_mass();
  const double* ii = ps_.inv_inertia();

  // 1. half kick and drift (velocity Verlet), tracking displacement since the list build
  const Vec3* x0 = nl_.reference_positions();
  const bool have_ref = nl_.num_particles() == ps_.size();
  double disp2 = 0;
  if (drifted_) { // the last step's second kick made this one's first kick and drift (run())
    disp2 = drifted_disp2_;
    drifted_ = false;
  } else {
    // dynamic, as the second kick below and the force loop: a static split leaves a thread
    // waiting for one that another process descheduled (issue 11: on bed_10k with two busy
    // processes beside it, --threads 2 went from 2.0e6 to 3.5e6 PS/s; quiet, from 9.4e6 to 1.2e7,
    // as five 2048-particle chunks no longer split 3:2)
#pragma omp parallel for reduction(max : disp2) schedule(dynamic, 1024)
    for (std::size_t i = 0; i < n; ++i) {
      half_kick(v[i], w[i], f[i], t[i], im[i], ii[i], hdt, g);
      disp2 = std::max(disp2, drift(x[i], v[i], dt, have_ref ? x0 + i : nullptr));
    }
  }
  lap(times_.drift);
  // 2. machine parts to their pose at the end of the step (hinges drift like particles)
  hinge_drift();
  pose_parts(static_cast<double>(steps_ + 1) * dt);
  // 3. neighbour lists when a particle moved more than half the skin, or particles came/went;
  //    wall lists alone when a machine part moved more than half the skin (MPI: on any rank,
  //    and the ghosts' new positions and velocities otherwise). The walls move to the new poses
  //    first: all of them for a search, else only those the lists hold
  if (dom_) disp2 = reduce_max(disp2);
  const bool build = !have_ref || nl_.moved2_beyond_skin(disp2);
  const bool wall_build = any_moving_ && nl_.moved_beyond_skin(part_displacement());
  place_walls(build || wall_build || !cfg_.lazy_walls);
  lap(times_.parts);
  // a partial build (refresh_moved_lists) leaves the parts' reference poses as they were: the
  // walls that moved half the skin are searched after it as after no build
  const bool full_build = build && !refresh_moved_lists();
  if (full_build) rebuild_lists();
  else {
    if (dom_) update_ghosts();
    if (wall_build) rebuild_moved_part_walls();
  }
  lap(times_.lists);
  // 4. contact forces; 5. as each chunk's particles are free (no pair still to be evaluated
  //    reads or writes them), the loop adds their cross-chunk sums in slot order and makes
  //    their second half kick (chunk_kick.hpp)
  prepare_force_arrays();
  const bool exact = cfg_.exact_sums;
  const bool roll = rolling_is_implicit(cfg_.rolling);
  const bool audit_roll = roll && audit_on_;
  const std::size_t nc = nl_.num_chunks();
  if (audit_roll) {
    if (exact) xroll_loss_chunk_.assign(nc, 0);
    else roll_loss_chunk_.assign(nc, 0.0);
  }
  // run(): the next step's first half kick and drift in the same pass, when nothing looks at the
  // particles in between (no hook; one process, whose lists need no exchange before the drift)
  const bool fuse = fuse_next && hook_ == nullptr && !dom_;
  if (fuse) disp2_chunk_.assign(nc, 0.0);
  const ChunkKick kick{ps_.x(), ps_.v(), ps_.w(), ps_.f(), ps_.t(), ps_.inv_mass(), ps_.inv_inertia(),
                       strain_.data(), roll_mag_.data(), xsums_.data(),
                       fuse && nl_.num_particles() == ps_.size() ? nl_.reference_positions() : nullptr,
                       CrossGather(nl_, !shear_fraction_.empty(), roll), nl_.chunk_size(), owned(), dt, hdt, g,
                       roll, audit_roll, exact, fuse, roll_loss_chunk_.data(), xroll_loss_chunk_.data(),
                       disp2_chunk_.data()};
  compute_forces(true, ForceParts::All, &kick);
  lap(times_.forces);
  if (fuse) {
    double next_disp2 = 0;
    for (double d : disp2_chunk_) next_disp2 = std::max(next_disp2, d);
    drifted_ = true;
    drifted_disp2_ = next_disp2;
  }
  lap(times_.gather);
  // 6. part forces, hinge kick, drive power, wear; the contacts' absorbed energy
  finish_parts_step(true);
  // the chunks' absorbed energies in chunk order, or (exact sums) summed exactly, over ranks too
  auto add_work = [&](const std::vector<Fixed>& xchunks, const std::vector<double>& chunks) {
    if (exact) {
      Fixed a = 0;
      for (Fixed c : xchunks) a += c;
      reduce_exact({&a, 1});
      contact_work_ += to_double(a);
    } else {
      for (double a : chunks) contact_work_ += a;
    }
  };
  if (audit_on_) add_work(xaudit_chunk_, audit_chunk_);
  if (audit_roll) add_work(xroll_loss_chunk_, roll_loss_chunk_);
  ++steps_;
  time_ = static_cast<double>(steps_) * dt; // no drift from summing dt
  lap(times_.finish);
  if (hook_) {
    hook_->after_step(*this);
    // particles the hook added or removed get their lists now, at a fixed point of the step,
    // so a checkpoint written between steps never holds pending changes
    if (changes_pending()) refresh_lists();
    if (replacing_) {
      replaced_work_ += energy_before_replacement_ - mechanical_energy();
      replacing_ = false;
    }
    lap(times_.hook);
  }
  if (timing_) times_.steps++;

}

void Simulation::begin_replacement() {
  if (!audit_on_ || replacing_ || !ready_) return;
  replacing_ = true;
  energy_before_replacement_ = mechanical_energy();
}

double Simulation::mechanical_energy() const {
  const Diagnostics d = diagnostics();
  return d.kinetic + d.gravitational + d.elastic;
}

void Simulation::run(std::size_t nsteps, const std::function<void(std::size_t)>& progress, std::size_t every) {
  if (!ready_) setup();
  for (std::size_t s = 1; s <= nsteps; ++s) {
    const bool report = progress && every > 0 && (s % every == 0 || s == nsteps);
    step(s < nsteps && !report); // the last step, and one before a progress call, end at a full step
    if (report) progress(s);
  }
}

template <class Archive> void Simulation::serialize_state(Archive& ar) {
  constexpr bool reading = Archive::reading;
  if constexpr (!reading)
    if (structure_changed_ || !ready_)
      throw std::logic_error("save_state: particles were added or removed since the last step");
  ar(time_);
  ar.template as<std::uint64_t>(steps_);
  ar(cfg_.skin);
  // the list: reference positions, build counter and every contact history by id
  std::vector<Vec3> x0;
  std::uint64_t builds = 0;
  std::vector<PairHistory> ph;
  std::vector<WallHistory> wh;
  if constexpr (!reading) {
    builds = nl_.stats().builds;
    if (dom_) {
      // distributed: one process's checkpoint, particles by id, that any rank count reads;
      // the lists count as built now (with exact sums, when they were built changes nothing)
      ParticleStore all = gathered_particles();
      all.serialize(ar);
      x0.assign(all.x(), all.x() + all.size());
      gather_history(ph, wh);
    } else {
      ps_.serialize(ar);
      x0.assign(nl_.reference_positions(), nl_.reference_positions() + ps_.size());
      nl_.export_history(ps_, ph, wh);
    }
  } else {
    ps_.serialize(ar);
  }
  ar.vec(x0);
  if constexpr (reading)
    if (x0.size() != ps_.size()) ar.fail("list reference positions do not match the particles");
  ar(builds);
  // the levels of radii of the last build: particles inserted since are on them (update())
  LevelBase base;
  std::uint64_t nlev = 0;
  if constexpr (!reading) {
    base = nl_.level_base();
    nlev = base.nlev;
  }
  ar(base.rmin);
  ar(nlev);
  // the other counters, so that summary.json's `lists` reads the same after a restart
  std::uint64_t wall_builds = 0, updates = 0;
  if constexpr (!reading) {
    wall_builds = nl_.stats().wall_builds;
    updates = nl_.stats().updates;
  }
  ar(wall_builds);
  ar(updates);
  // partial builds: their count, and the particles renewed since the last build, which decide
  // whether the next displacement check builds or renews (refresh_moved_lists)
  std::uint64_t refreshes = 0, refreshed = 0;
  if constexpr (!reading) {
    refreshes = nl_.stats().refreshes;
    refreshed = nl_.refreshed_since_build();
  }
  ar(refreshes);
  ar(refreshed);
  if constexpr (reading) {
    if (nlev > NeighborList::Grid::kMaxLevels || !(base.rmin >= 0)) ar.fail("implausible list levels");
    base.nlev = static_cast<std::uint32_t>(nlev);
  }
  static_assert(kNoPadding<PairHistory, ParticleId, ParticleId, Vec3, Vec3>); // raw structs: no padding
  static_assert(kNoPadding<WallHistory, ParticleId, WallElementId, Vec3, Vec3>);
  ar.vec(ph);
  ar.vec(wh);
  // the walls, field by field; reading checks them against the scenario's
  const std::uint64_t nw = ar.count(walls_.size());
  std::vector<WallElement> read;
  if constexpr (reading) {
    if (nw > 100000000) ar.fail("implausible wall count");
    read.resize(nw);
  }
  if constexpr (!reading) sync_walls(); // a step may have placed only the walls in use
  for (auto& e : reading ? read : walls_) serialize(ar, e);
  if constexpr (reading) {
    if (read.size() != walls_.size()) ar.fail(fmt::format("{} walls in the checkpoint, {} in the scenario", read.size(), walls_.size()));
    for (std::size_t k = 0; k < read.size(); ++k)
      if (read[k].id != walls_[k].id || read[k].material != walls_[k].material) ar.fail("walls differ from the scenario's");
    for (std::size_t k = 0; k < read.size(); ++k) { // adjacency and parts come from the scenario
      read[k].part = walls_[k].part;
      std::copy(std::begin(walls_[k].nbr), std::end(walls_[k].nbr), std::begin(read[k].nbr));
      std::copy(std::begin(walls_[k].vtx), std::end(walls_[k].vtx), std::begin(read[k].vtx));
    }
    walls_ = std::move(read);
  }
  serialize_parts(ar);
  std::vector<Index> wall_counts, wall_elems; // none: built at the restart
  if constexpr (!reading)
    if (!dom_) nl_.export_wall_list(wall_counts, wall_elems);
  ar.vec(wall_counts);
  ar.vec(wall_elems);
  if constexpr (reading) {
    // after the read: the materials, then the lists
    for (std::size_t i = 0; i < ps_.size(); ++i)
      if (ps_.material()[i] >= mats_.size()) ar.fail("particle material outside the material table");
    rebuild_pair_table();
    if (dom_) { // each rank keeps its region's particles and builds its lists now
      restart_distributed(ph, wh);
      nl_.set_counters(wall_builds, updates, refreshes, 0); // MPI: no partial builds
      return;
    }
    // the lists are rebuilt at the positions of the original last build, so they, the cross
    // slots and the next rebuild time are exactly those of the run that wrote the checkpoint
    nl_ = NeighborList(neighbor_config());
    std::vector<Vec3> now(ps_.x(), ps_.x() + ps_.size());
    std::copy(x0.begin(), x0.end(), ps_.x());
    // the wall index at the cell size of the original run: only the pair lists are rebuilt
    // here, the wall lists come from the checkpoint
    ensure_wall_index();
    try {
      nl_.restore(ps_, walls_, wall_index_, builds, ph, wh, wall_counts, wall_elems, base);
      nl_.set_counters(wall_builds, updates, refreshes, refreshed);
    } catch (const std::runtime_error& e) {
      ar.fail(e.what());
    }
    std::copy(now.begin(), now.end(), ps_.x());
    to_last_build_.clear();
    structure_changed_ = walls_changed_ = false;
    ready_ = true;
  }
}

template void Simulation::serialize_state(Writer&);
template void Simulation::serialize_state(Reader&);

void Simulation::save_state(BinaryWriter& w) const {
  Writer ar(w);
  const_cast<Simulation*>(this)->serialize_state(ar); // a Writer only reads
}

void Simulation::load_state(BinaryReader& r) {
  Reader ar(r);
  serialize_state(ar);
}

Diagnostics Simulation::diagnostics() const {
  Diagnostics d;
  const std::size_t n = owned(); // MPI: this rank's particles, then the sum over ranks
  const Vec3* x = ps_.x();
  const Vec3* v = ps_.v();
  const Vec3* w = ps_.w();
  const double* m = ps_.mass();
  const double* ii = ps_.inv_inertia();
  const Vec3 g = cfg_.gravity;
  const bool exact = cfg_.exact_sums;
  auto reduce = [this](std::span<Fixed> s) { reduce_exact(s); };
  d.kinetic = fixed_order_sum<double>(
      n, [&](std::size_t i) { return 0.5 * m[i] * norm2(v[i]) + 0.5 * norm2(w[i]) / ii[i]; }, exact, reduce);
  d.gravitational =
      fixed_order_sum<double>(n, [&](std::size_t i) { return -m[i] * dot(g, x[i]); }, exact, reduce);
  d.momentum = fixed_order_sum<Vec3>(n, [&](std::size_t i) { return m[i] * v[i]; }, exact, reduce);
  // contact energies and counts, walking the lists: each spring's energy with the factor its
  // contact has in the force loop (young fragments), so the audit balances
  const double* r = ps_.radius();
  const MaterialId* mat = ps_.material();
  if (nl_.num_particles() != ps_.size()) return d;
  const Index* beg = nl_.begin();
  const Index* partner = nl_.partner();
  const Vec3* shear = nl_.shear();
  const Vec3* wshear = nl_.wall_shear();
  // the parts' poses, from which the wall filter places the neighbours of a listed element
  // that a lazily placed step left where they were (WallPoses)
  std::vector<RigidState> part_pose;
  std::vector<unsigned char> part_moving;
  copy_part_states(part_pose, part_moving);
  const WallPoses poses{rest_.data(), part_pose.data(), part_moving.data()};
  const YoungFragments young = young_fragments();
  // St |xi|^2 / 2 with St = 8 G* sqrt(R* delta)
  auto tangential = [](const PairParams& p, const ContactGeometry& g, Vec3 xi) {
    return 0.5 * MindlinTangential::stiffness(p, std::sqrt(g.r_eff * g.overlap)) * norm2(xi);
  };
  struct Sums {
    double elastic = 0, max_ratio = 0;
    Fixed xelastic = 0; // exact_sums
    std::size_t contacts = 0, wall_contacts = 0;
    void add(double e, bool exact) {
      if (exact) xelastic += to_fixed(e);
      else elastic += e;
    }
  };
  constexpr std::size_t kChunk = 4096;
  const std::size_t nc = (n + kChunk - 1) / kChunk;
  std::vector<Sums> part(nc);
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < nc; ++c) {
    Sums& s = part[c];
    for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      for (Index k = beg[i]; k < beg[i + 1]; ++k) {
        const Index j = partner[k];
        ContactGeometry g;
        if (!sphere_sphere_geometry(x[i], x[j], v[i], v[j], w[i], w[j], r[i], r[j], 1.0, 1.0, g)) continue;
        const PairParams& pp = pair_table_[mat[i] * nmat_ + mat[j]];
        const double un = hertz_normal_energy(pp, g);
        double age = 0;
        if (young.on && young.siblings(static_cast<Index>(i), j, age))
          s.add(young.spring_scale(age) * un, exact); // no tangential spring
        else if (young.global_on && young.young(age = young.age(static_cast<Index>(i), j)))
          s.add(young.factor(age) * (un + tangential(pp, g, shear[k])), exact);
        else
          s.add(un + tangential(pp, g, shear[k]), exact);
        s.contacts++;
        s.max_ratio = std::max(s.max_ratio, g.overlap / std::min(r[i], r[j]));
      }
      // the contacts the force loop counts: an edge or vertex of a mesh once (wall_contact.hpp),
      // with the neighbours of a listed element placed as the force loop places them
      WallContactFilter filter(r[i]);
      const double age_i = young.global_on ? young.age(static_cast<Index>(i)) : 0.0;
      const double factor_i = young.global_on && young.young(age_i) ? young.factor(age_i) : 1.0;
      for (Index k = nl_.wall_begin()[i]; k < nl_.wall_begin()[i + 1]; ++k) {
        const Index e = nl_.wall_element()[k];
        const WallElement& we = walls_[e];
        Vec3 cp;
        double gap;
        if (!filter.counts(walls_.data(), e, x[i], cp, gap, vtx_begin_.data(), vtx_items_.data(), poses)) continue;
        ContactGeometry g;
        sphere_wall_geometry(wall_contact_normal(we, x[i], cp, gap), gap, v[i], w[i], r[i], m[i], false, {}, {}, g);
        const PairParams& pw = pair_table_[mat[i] * nmat_ + we.material];
        s.add(factor_i * (hertz_normal_energy(pw, g) + tangential(pw, g, wshear[k])), exact);
        s.wall_contacts++;
        s.max_ratio = std::max(s.max_ratio, g.overlap / r[i]);
      }
    }
  }
  Fixed xelastic = 0;
  for (const Sums& s : part) {
    d.elastic += s.elastic;
    xelastic += s.xelastic;
    d.contacts += s.contacts;
    d.wall_contacts += s.wall_contacts;
    d.max_overlap_ratio = std::max(d.max_overlap_ratio, s.max_ratio);
  }
  if (exact) {
    reduce_exact({&xelastic, 1});
    d.elastic = to_double(xelastic);
  }
  if (dom_) {
    d.contacts = reduce_count(d.contacts);
    d.wall_contacts = reduce_count(d.wall_contacts);
    d.max_overlap_ratio = reduce_max(d.max_overlap_ratio);
  }
  return d;
}

} // namespace rubble
