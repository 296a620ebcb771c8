#include "rubble/sim/simulation.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "rubble/contact/hertz_mindlin.hpp"
#include "rubble/contact/sibling.hpp"
#include "rubble/core/error.hpp"
#include "rubble/io/archive.hpp"
#include "rubble/sim/wall_contact.hpp"

namespace rubble {

namespace {

/// Sum over i in [0, n) of term(i), in fixed chunks so the result does not depend on the
/// thread count.
template <class T, class F> T fixed_order_sum(std::size_t n, F term) {
  constexpr std::size_t kChunk = 4096;
  const std::size_t nc = (n + kChunk - 1) / kChunk;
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

Simulation::Simulation(MaterialTable materials, SimConfig cfg) : mats_(std::move(materials)), cfg_(cfg) {
  if (!(std::isfinite(cfg_.dt) && cfg_.dt > 0))
    throw InputError(fmt::format("time step = {} s, must be > 0", cfg_.dt));
  if (!(cfg_.skin >= 0)) throw InputError(fmt::format("skin = {} m, must be >= 0", cfg_.skin));
  if (cfg_.chunk_size == 0) throw InputError("chunk_size must be > 0");
  Part world;
  world.name = "world";
  parts_.push_back(world);
}

Index Simulation::add_particle(ParticleInit p, const std::string& material) {
  p.material = mats_.id(material);
  p.density = mats_[p.material].density;
  return add_particle(p);
}

Index Simulation::add_particle(ParticleInit p) {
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
  structure_changed_ = true;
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
  structure_changed_ = true;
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
                        rolling_is_implicit(cfg_.rolling)};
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
      if (!shear_fraction_.empty()) {
        PairParams& pp = pair_table_[a * nmat_ + b];
        const double ca = (1 - ma.poisson_ratio * ma.poisson_ratio) / ma.youngs_modulus;
        const double cb = (1 - mb.poisson_ratio * mb.poisson_ratio) / mb.youngs_modulus;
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
}

void Simulation::enable_strain_energy(std::vector<double> shear_fraction) {
  if (shear_fraction.size() != mats_.size())
    throw InputError(fmt::format("strain energy: {} shear fractions for {} materials", shear_fraction.size(), mats_.size()));
  shear_fraction_ = std::move(shear_fraction);
  structure_changed_ = true;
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
  nl_ = NeighborList(neighbor_config());
  structure_changed_ = true;
  to_last_build_.clear();
  move_parts(time_);
  rebuild_lists();
  // the initial evaluation is not a step: it leaves the contact springs at zero (a step of
  // zero length), so after n steps a spring holds n dt of tangential motion (LAMMPS's setup
  // does the same: no history update)
  const double dt = cfg_.dt;
  cfg_.dt = 0;
  compute_forces();
  cfg_.dt = dt;
  gather_cross_chunk();
  finish_parts_step(false);
  ready_ = true;
}

void Simulation::gather_cross_chunk() {
  // step() does the same sum fused with its second half kick
  const std::size_t n = ps_.size();
  Vec3* f = ps_.f();
  Vec3* t = ps_.t();
  const Index* gb = nl_.gather_begin();
  const Index* gs = nl_.gather_slot();
  const Vec3* cf = nl_.cross_force();
  const Vec3* ct = nl_.cross_torque();
  const double* ce = nl_.cross_energy();
  double* se = strain_.data();
  const bool energy = !shear_fraction_.empty();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    for (Index s = gb[i]; s < gb[i + 1]; ++s) {
      f[i] += cf[gs[s]];
      t[i] += ct[gs[s]];
      if (energy) se[i] += ce[gs[s]];
    }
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
  if (ps_.removed_count() > 0) {
    std::vector<Index> keep;
    keep.reserve(ps_.size());
    for (std::size_t i = 0; i < ps_.size(); ++i)
      if (!ps_.removed(static_cast<Index>(i))) keep.push_back(static_cast<Index>(i));
    apply_permutation(keep);
    ps_.compact(); // clears the (now empty) removal marks
  }
  const std::size_t builds = nl_.stats().builds;
  if (cfg_.sort_every > 0 && builds % static_cast<std::size_t>(cfg_.sort_every) == 0) spatial_sort();
  if (structure_changed_) rebuild_pair_table(); // new particles may bring new material pairs
  ensure_wall_index();
  nl_.build(ps_, walls_, wall_index_, to_last_build_);
  mark_parts_built();
  to_last_build_.clear();
  structure_changed_ = false;
}

template <RollingModel RM, bool Energy> void Simulation::compute_forces_impl() {
  const std::size_t n = ps_.size();
  const std::size_t ch = nl_.chunk_size();
  const std::size_t nc = nl_.num_chunks();
  const Vec3* x = ps_.x();
  const Vec3* v = ps_.v();
  const Vec3* w = ps_.w();
  Vec3* f = ps_.f();
  Vec3* t = ps_.t();
  const double* r = ps_.radius();
  const double* m = ps_.mass();
  const MaterialId* mat = ps_.material();
  const Index* beg = nl_.begin();
  const Index* partner = nl_.partner();
  Vec3* shear = nl_.shear();
  Vec3* roll = nl_.rolling();
  const Index* wbeg = nl_.wall_begin();
  const Index* welem = nl_.wall_element();
  Vec3* wshear = nl_.wall_shear();
  Vec3* wroll = nl_.wall_rolling();
  Vec3* cf = nl_.cross_force();
  Vec3* ct = nl_.cross_torque();
  const Index* slot0 = nl_.chunk_slot_begin();
  const PairParams* table = pair_table_.data();
  const std::size_t nm = nmat_;
  const WallElement* wall = walls_.data();
  const double dt = cfg_.dt;
  if constexpr (Energy) strain_.resize(n);
  double* se = strain_.data();
  double* ce = nl_.cross_energy();
  constexpr bool kImplicitRoll = Rolling<RM>::implicit;
  if constexpr (kImplicitRoll) roll_mag_.resize(n);
  double* rm = roll_mag_.data();
  double* cr = nl_.cross_rolling();
  const bool fd = fragment_damping_.on; // with or without strain-energy accounting
  const double* fam = fd ? ps_.state(fragment_damping_.family) : nullptr;
  const double* born = fd ? ps_.state(fragment_damping_.birth) : nullptr;
  const double fd_time = fragment_damping_.time, fd_local = fragment_damping_.local, now = time_;
  const bool fd_global = fd && fragment_damping_.global > 0;
  const double fd_gs = fragment_damping_.global;
  // global damping strength: a contact of a young fragment (not with a sibling) transmits
  // 1 - strength x (1 - age / time) of its force and torques, on both bodies
  auto young_scale = [&](ContactForces& c, double age) {
    if (!(age < fd_time)) return;
    const double s = 1.0 - fd_gs * (1.0 - age / fd_time);
    c.force_i = s * c.force_i;
    c.torque_i = s * c.torque_i;
    c.torque_j = s * c.torque_j;
    c.roll_i *= s;
    c.roll_j *= s;
    c.normal_force *= s;
  };
  const Index* vb = vtx_begin_.data();
  const Index* vi = vtx_items_.data();
  // machine parts: poses, and per-chunk force/torque sums (added in chunk order afterwards)
  const std::size_t np = parts_.size();
  part_pose_.resize(np);
  part_moving_.resize(np);
  for (std::size_t p = 0; p < np; ++p) {
    part_pose_[p] = parts_[p].pose;
    part_moving_[p] = parts_[p].moving ? 1 : 0;
  }
  const RigidState* pose = part_pose_.data();
  const unsigned char* pmov = part_moving_.data();
  part_acc_.assign(2 * nc * np, Vec3{});
  const bool audit = audit_on_;
  if (audit) audit_chunk_.assign(nc, 0.0);
  double* aud = audit_chunk_.data();
  // energy a contact dissipates in this step: the law's dashpots and Coulomb sliding, and the
  // work the rolling torques take from the two bodies, -(tau_i . w_i + tau_j . w_j) (the
  // tangential force's torques are part of v_rel). On a wall the reaction -tau_i goes to the
  // part, whose drive work counts it, so the rolling loss there is -tau_i . (w_i - w_part).
  auto absorbed = [dt](const ContactForces& cf, const ContactGeometry& g) {
    const Vec3 nxft = cross(g.n, cf.force_i + cf.normal_force * g.n);
    const Vec3 roll_i = cf.torque_i - g.arm_i * nxft;
    const double p_roll = is_wall_contact(g) ? dot(roll_i, g.w_rel)
                                             : dot(roll_i, g.w_i) + dot(cf.torque_j - g.arm_j * nxft, g.w_j);
    return (cf.dissipation - p_roll) * dt;
  };
  Vec3* pacc = part_acc_.data();
  const bool wear = wear_on_;
  if (wear) wear_slot_.resize(3 * nl_.num_wall_pairs());
  double* ws = wear_slot_.data();
  const double archard = archard_;

#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t c = 0; c < nc; ++c) {
    const Index a = static_cast<Index>(c * ch);
    const Index b = static_cast<Index>(std::min(n, (c + 1) * ch));
    for (Index i = a; i < b; ++i) f[i] = t[i] = Vec3{};
    if constexpr (Energy)
      for (Index i = a; i < b; ++i) se[i] = 0;
    if constexpr (kImplicitRoll)
      for (Index i = a; i < b; ++i) rm[i] = 0;
    Index slot = slot0[c];
    for (Index i = a; i < b; ++i) {
      Vec3 fi{}, ti{};
      double ei = 0, roll_i = 0;
      const PairParams* row = table + mat[i] * nm;
      const Vec3 xi = x[i];
      const double ri = r[i];
      for (Index k = beg[i]; k < beg[i + 1]; ++k) {
        const Index j = partner[k];
        const bool cross = j < a || j >= b;
        ContactGeometry g;
        // the overlap test first, on positions and radii alone: velocities, mass and
        // material of j are loaded only for a contact (about half of the listed pairs)
        if (!spheres_overlap(xi, x[j], ri, r[j]) ||
            !sphere_sphere_geometry(xi, x[j], v[i], v[j], w[i], w[j], ri, r[j], m[i], m[j], g)) {
          // contact ended (or never began): its history restarts from zero. Written only
          // when non-zero so that the lines of idle pairs stay clean in cache.
          if (!(shear[k] == Vec3{})) shear[k] = Vec3{};
          if constexpr (Rolling<RM>::has_history) roll[k] = Vec3{};
          if (cross) {
            cf[slot] = ct[slot] = Vec3{};
            if constexpr (Energy) ce[slot] = 0;
            if constexpr (kImplicitRoll) cr[slot] = 0;
            ++slot;
          }
          continue;
        }
        const PairParams& pp = row[mat[j]];
        ContactForces cfo;
        double age = 0;
        if (fd && fam[i] != 0 && fam[i] == fam[j] && (age = now - std::max(born[i], born[j])) < fd_time) {
          shear[k] = Vec3{};
          if constexpr (Rolling<RM>::has_history) roll[k] = Vec3{};
          cfo = sibling_contact(pp, g, 1.0 - fd_local * (1.0 - age / fd_time), dt);
        } else {
          cfo = hertz_mindlin<RM>(pp, g, dt, shear[k], roll ? roll + k : nullptr);
          if (fd_global) young_scale(cfo, now - std::max(born[i], born[j]));
        }
        if (audit) aud[c] += absorbed(cfo, g);
        fi += cfo.force_i;
        ti += cfo.torque_i;
        if constexpr (kImplicitRoll) roll_i += cfo.roll_i;
        double ej = 0;
        if constexpr (Energy) {
          const double en = cfo.energy_n + cfo.energy_approach;
          ei += pp.share_n_i * en + pp.share_t_i * cfo.energy_t;
          ej = pp.share_n_j * en + pp.share_t_j * cfo.energy_t;
        }
        if (cross) {
          cf[slot] = -cfo.force_i;
          ct[slot] = cfo.torque_j;
          if constexpr (Energy) ce[slot] = ej;
          if constexpr (kImplicitRoll) cr[slot] = cfo.roll_j;
          ++slot;
        } else {
          f[j] -= cfo.force_i;
          t[j] += cfo.torque_j;
          if constexpr (Energy) se[j] += ej;
          if constexpr (kImplicitRoll) rm[j] += cfo.roll_j;
        }
      }
      // wall contacts (rules in sim/wall_contact.hpp): pass 1 decides which count; pass 2
      // hands the spring of a contact that just ended to a new one on the same surface (a
      // particle moving from one triangle to the next); pass 3 evaluates the law
      const Index wk0 = wbeg[i], wk1 = wbeg[i + 1];
      if (wk0 != wk1) {
        constexpr int kMaxW = 32;
        Vec3 hcp[kMaxW];
        double hd[kMaxW];
        bool hon[kMaxW];
        WallContactFilter filter(r[i]);
        auto classify = [&](Index k, Vec3& cp, double& d) { return filter.counts(wall, welem[k], x[i], cp, d, vb, vi); };
        const int nh = static_cast<int>(std::min<Index>(wk1 - wk0, kMaxW));
        for (int q = 0; q < nh; ++q) hon[q] = classify(wk0 + q, hcp[q], hd[q]);
        for (int q = 0; q < nh; ++q) {
          const Index kq = wk0 + q;
          if (!hon[q] || !(wshear[kq] == Vec3{}) || wall[welem[kq]].kind != WallKind::Triangle) continue;
          for (int s2 = 0; s2 < nh; ++s2) {
            const Index ks = wk0 + s2;
            if (hon[s2] || wshear[ks] == Vec3{} || wall[welem[ks]].group != wall[welem[kq]].group) continue;
            wshear[kq] = wshear[ks];
            wshear[ks] = Vec3{};
            if constexpr (Rolling<RM>::has_history) {
              wroll[kq] = wroll[ks];
              wroll[ks] = Vec3{};
            }
            break;
          }
        }
        for (Index k = wk0; k < wk1; ++k) {
          const int q = static_cast<int>(k - wk0);
          Vec3 cp;
          double d;
          const bool on = q < kMaxW ? (cp = hcp[q], d = hd[q], hon[q]) : classify(k, cp, d);
          if (!on) {
            wshear[k] = Vec3{};
            if constexpr (Rolling<RM>::has_history) wroll[k] = Vec3{};
            if (wear) ws[3 * k] = ws[3 * k + 1] = ws[3 * k + 2] = 0;
            continue;
          }
          const WallElement& we = wall[welem[k]];
          ContactGeometry g;
          g.n = we.kind == WallKind::Plane ? -we.normal : (1.0 / d) * (cp - x[i]);
          g.overlap = r[i] - d;
          g.r_eff = r[i];
          g.m_eff = m[i];
          g.r_i = r[i];
          // contact point on the wall surface; a centre pushed behind a plane keeps a zero arm
          g.arm_i = std::max(d, 0.0);
          g.v_rel = v[i] + cross(w[i], g.arm_i * g.n);
          g.w_rel = g.w_i = w[i];
          if (pmov[we.part]) {
            const RigidState& ps = pose[we.part];
            g.v_rel -= point_velocity(ps, cp);
            g.w_j = ps.w;
            g.w_rel -= ps.w;
          }
          const PairParams& pw = row[we.material];
          ContactForces cfo = hertz_mindlin<RM>(pw, g, dt, wshear[k], wroll ? wroll + k : nullptr);
          if (fd_global) young_scale(cfo, now - born[i]);
          if (audit) aud[c] += absorbed(cfo, g);
          fi += cfo.force_i;
          ti += cfo.torque_i;
          if constexpr (kImplicitRoll) roll_i += cfo.roll_i;
          if constexpr (Energy) ei += pw.share_n_i * (cfo.energy_n + cfo.energy_approach) + pw.share_t_i * cfo.energy_t;
          Vec3* acc = pacc + 2 * (c * np + we.part);
          acc[0] -= cfo.force_i;
          acc[1] -= cross(x[i], cfo.force_i) + cfo.torque_i;
          if (wear) {
            const double vn = dot(g.v_rel, g.n);
            const Vec3 vt = g.v_rel - vn * g.n;
            const Vec3 ft = cfo.force_i + cfo.normal_force * g.n;
            ws[3 * k] = std::fabs(cfo.normal_force * vn) * dt;
            ws[3 * k + 1] = std::fabs(dot(ft, vt)) * dt;
            ws[3 * k + 2] = archard * std::fabs(cfo.normal_force) * norm(vt) * dt;
          }
        }
      }
      f[i] += fi;
      t[i] += ti;
      if constexpr (Energy) se[i] += ei;
      if constexpr (kImplicitRoll) rm[i] += roll_i;
    }
  }
}

template <std::size_t... M> constexpr auto Simulation::force_loops(std::index_sequence<M...>) {
  return std::array<std::array<ForceLoop, 2>, sizeof...(M)>{
      {{&Simulation::compute_forces_impl<static_cast<RollingModel>(M), false>,
        &Simulation::compute_forces_impl<static_cast<RollingModel>(M), true>}...}};
}

void Simulation::compute_forces() {
  // one instantiation of the loop per rolling model and strain-energy setting, indexed by both
  static constexpr auto kLoops = force_loops(std::make_index_sequence<kNumRollingModels>{});
  (this->*kLoops[static_cast<std::size_t>(cfg_.rolling)][shear_fraction_.empty() ? 0 : 1])();
}

void Simulation::step() {
  if (!ready_) setup();
  const std::size_t n = ps_.size();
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
  const bool have_ref = nl_.num_particles() == n;
  double disp2 = 0;
#pragma omp parallel for reduction(max : disp2) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    v[i] += hdt * (im[i] * f[i] + g);
    w[i] += (hdt * ii[i]) * t[i];
    x[i] += dt * v[i];
    if (have_ref) disp2 = std::max(disp2, norm2(x[i] - x0[i]));
  }
  // 2. machine parts to their pose at the end of the step (hinges drift like particles)
  hinge_drift();
  move_parts(static_cast<double>(steps_ + 1) * dt);
  // 3. neighbour lists when a particle moved more than half the skin, or particles came/went;
  //    wall lists alone when a machine part moved more than half the skin
  if (structure_changed_ || !have_ref || disp2 > 0.25 * cfg_.skin * cfg_.skin) rebuild_lists();
  else if (any_moving_ && part_displacement() > 0.5 * cfg_.skin) {
    nl_.rebuild_walls(ps_, walls_, wall_index_);
    mark_parts_built();
  }
  // 4. contact forces
  compute_forces();
  // 5. cross-chunk sums in slot order, then the second half kick
  const std::size_t nn = ps_.size();
  Vec3* fw = ps_.f();
  Vec3* tw = ps_.t();
  x = ps_.x(); // arrays may have moved in a rebuild
  v = ps_.v();
  w = ps_.w();
  im = ps_.inv_mass();
  ii = ps_.inv_inertia();
  const Index* gb = nl_.gather_begin();
  const Index* gs = nl_.gather_slot();
  const Vec3* cf = nl_.cross_force();
  const Vec3* ct = nl_.cross_torque();
  const double* ce = nl_.cross_energy();
  double* se = strain_.data();
  const bool energy = !shear_fraction_.empty();
  // cdt_edem's rolling friction, a dry friction on each body's spin applied implicitly over the
  // whole step after the kick (Rolling<CdtEdem>); the rotational energy it takes goes to the
  // audit, summed per chunk in chunk order
  const bool roll = rolling_is_implicit(cfg_.rolling);
  const double* rm = roll_mag_.data();
  const double* cr = nl_.cross_rolling();
  const std::size_t ch = nl_.chunk_size(), nc = nl_.num_chunks();
  const bool audit_roll = roll && audit_on_;
  if (audit_roll) roll_loss_chunk_.assign(nc, 0.0);
  double* rloss = roll_loss_chunk_.data();
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t i1 = std::min(nn, (c + 1) * ch);
    for (std::size_t i = c * ch; i < i1; ++i) {
      double tr = roll ? rm[i] : 0.0;
      for (Index s = gb[i]; s < gb[i + 1]; ++s) {
        fw[i] += cf[gs[s]];
        tw[i] += ct[gs[s]];
        if (energy) se[i] += ce[gs[s]];
        if (roll) tr += cr[gs[s]];
      }
      v[i] += hdt * (im[i] * fw[i] + g);
      w[i] += (hdt * ii[i]) * tw[i];
      if (roll && tr > 0) {
        const Vec3 w0 = w[i];
        w[i] = apply_rolling_friction(w0, dt * ii[i] * tr);
        if (audit_roll) rloss[c] += 0.5 * (norm2(w0) - norm2(w[i])) / ii[i];
      }
    }
  }
  // 6. part forces, hinge kick, drive power, wear; the contacts' absorbed energy
  finish_parts_step(true);
  if (audit_on_)
    for (double a : audit_chunk_) contact_work_ += a;
  if (audit_roll)
    for (double a : roll_loss_chunk_) contact_work_ += a;
  ++steps_;
  time_ = static_cast<double>(steps_) * dt; // no drift from summing dt
  if (hook_) {
    hook_->after_step(*this);
    // particles the hook added or removed get their lists now, at a fixed point of the step,
    // so a checkpoint written between steps never holds pending changes
    if (structure_changed_) rebuild_lists();
  }

}

void Simulation::run(std::size_t nsteps, const std::function<void(std::size_t)>& progress, std::size_t every) {
  if (!ready_) setup();
  for (std::size_t s = 1; s <= nsteps; ++s) {
    step();
    if (progress && every > 0 && (s % every == 0 || s == nsteps)) progress(s);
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
  ps_.serialize(ar);
  // the list: reference positions, build counter and every contact history by id
  std::vector<Vec3> x0;
  std::uint64_t builds = 0;
  std::vector<PairHistory> ph;
  std::vector<WallHistory> wh;
  if constexpr (!reading) {
    x0.assign(nl_.reference_positions(), nl_.reference_positions() + ps_.size());
    builds = nl_.stats().builds;
    nl_.export_history(ps_, ph, wh);
  }
  ar.vec(x0);
  if constexpr (reading)
    if (x0.size() != ps_.size()) ar.fail("list reference positions do not match the particles");
  ar(builds);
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
  std::vector<Index> wall_counts, wall_elems;
  if constexpr (!reading) nl_.export_wall_list(wall_counts, wall_elems);
  ar.vec(wall_counts);
  ar.vec(wall_elems);
  if constexpr (reading) {
    // after the read: the materials, then the lists
    for (std::size_t i = 0; i < ps_.size(); ++i)
      if (ps_.material()[i] >= mats_.size()) ar.fail("particle material outside the material table");
    rebuild_pair_table();
    // the lists are rebuilt at the positions of the original last build, so they, the cross
    // slots and the next rebuild time are exactly those of the run that wrote the checkpoint
    nl_ = NeighborList(neighbor_config());
    std::vector<Vec3> now(ps_.x(), ps_.x() + ps_.size());
    std::copy(x0.begin(), x0.end(), ps_.x());
    // the wall index at the cell size of the original run: only the pair lists are rebuilt
    // here, the wall lists come from the checkpoint
    ensure_wall_index();
    try {
      nl_.restore(ps_, walls_, wall_index_, builds, ph, wh, wall_counts, wall_elems);
    } catch (const std::runtime_error& e) {
      ar.fail(e.what());
    }
    std::copy(now.begin(), now.end(), ps_.x());
    to_last_build_.clear();
    structure_changed_ = false;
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
  const std::size_t n = ps_.size();
  const Vec3* x = ps_.x();
  const Vec3* v = ps_.v();
  const Vec3* w = ps_.w();
  const double* m = ps_.mass();
  const double* ii = ps_.inv_inertia();
  const Vec3 g = cfg_.gravity;
  d.kinetic = fixed_order_sum<double>(n, [&](std::size_t i) {
    return 0.5 * m[i] * norm2(v[i]) + 0.5 * norm2(w[i]) / ii[i];
  });
  d.gravitational = fixed_order_sum<double>(n, [&](std::size_t i) { return -m[i] * dot(g, x[i]); });
  d.momentum = fixed_order_sum<Vec3>(n, [&](std::size_t i) { return m[i] * v[i]; });
  // contact energies and counts, walking the lists
  const double* r = ps_.radius();
  const MaterialId* mat = ps_.material();
  if (nl_.num_particles() != n) return d;
  const Index* beg = nl_.begin();
  const Index* partner = nl_.partner();
  for (std::size_t i = 0; i < n; ++i) {
    for (Index k = beg[i]; k < beg[i + 1]; ++k) {
      const Index j = partner[k];
      const double dist = norm(x[j] - x[i]);
      const double ov = r[i] + r[j] - dist;
      if (ov <= 0) continue;
      ContactGeometry cg;
      cg.overlap = ov;
      cg.r_eff = r[i] * r[j] / (r[i] + r[j]);
      d.elastic += hertz_normal_energy(pair_table_[mat[i] * nmat_ + mat[j]], cg);
      d.contacts++;
      d.max_overlap_ratio = std::max(d.max_overlap_ratio, ov / std::min(r[i], r[j]));
    }
    // the contacts the force loop counts: an edge or vertex of a mesh once (wall_contact.hpp)
    WallContactFilter filter(r[i]);
    for (Index k = nl_.wall_begin()[i]; k < nl_.wall_begin()[i + 1]; ++k) {
      const Index e = nl_.wall_element()[k];
      const WallElement& we = walls_[e];
      Vec3 cp;
      double dd;
      if (!filter.counts(walls_.data(), e, x[i], cp, dd, vtx_begin_.data(), vtx_items_.data())) continue;
      ContactGeometry cg;
      cg.overlap = r[i] - dd;
      cg.r_eff = r[i];
      d.elastic += hertz_normal_energy(pair_table_[mat[i] * nmat_ + we.material], cg);
      d.wall_contacts++;
      d.max_overlap_ratio = std::max(d.max_overlap_ratio, cg.overlap / r[i]);
    }
  }
  return d;
}

} // namespace rubble
