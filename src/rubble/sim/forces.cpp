// The force loop of Simulation (declared in simulation.hpp): contact detection results go to
// the contact law of the run's table row, and small observers collect what the run asked for
// (strain energy for breakage, the energy audit, wear, the machine parts' sums).
//
// Work is split into fixed chunks of particles (independent of the thread count). A pair
// whose partner lies in another chunk writes its reaction to a cross slot, which the
// partner's chunk adds in slot order afterwards (step() fuses that with its second kick), so
// results are bitwise the same on any number of threads.
#include <algorithm>
#include <cmath>

#include "rubble/contact/hertz_mindlin.hpp"
#include "rubble/contact/law_table.hpp"
#include "rubble/contact/sibling.hpp"
#include "rubble/sim/simulation.hpp"
#include "rubble/sim/wall_contact.hpp"
#include "rubble/sim/young_fragments.hpp"

namespace rubble {

namespace {

/// What one particle collects from its contacts before it is written back.
struct Collected {
  Vec3 f, t;
  double strain = 0; ///< its share of the contacts' energy (strain-energy observer)
  double roll = 0;   ///< cdt_edem's rolling torque magnitude on it
};

/// Energy a contact dissipates in this step: the law's dashpots and Coulomb sliding, and the
/// work the rolling torques take from the two bodies, -(tau_i . w_i + tau_j . w_j) (the
/// tangential force's torques are part of v_rel). On a wall the reaction -tau_i goes to the
/// part, whose drive work counts it, so the rolling loss there is -tau_i . (w_i - w_part).
double absorbed(const ContactForces& cf, const ContactGeometry& g, double dt) {
  const Vec3 nxft = cross(g.n, cf.force_i + cf.normal_force * g.n);
  const Vec3 roll_i = cf.torque_i - g.arm_i * nxft;
  const double p_roll = is_wall_contact(g) ? dot(roll_i, g.w_rel)
                                           : dot(roll_i, g.w_i) + dot(cf.torque_j - g.arm_j * nxft, g.w_j);
  return (cf.dissipation - p_roll) * dt;
}

/// Everything the loop reads and writes, gathered once per evaluation.
struct ForceContext {
  std::size_t n = 0, ch = 0, nc = 0, np = 0, nm = 0;
  const Vec3 *x = nullptr, *v = nullptr, *w = nullptr;
  Vec3 *f = nullptr, *t = nullptr;
  const double *r = nullptr, *m = nullptr;
  const MaterialId* mat = nullptr;
  const Index *beg = nullptr, *partner = nullptr;
  Vec3 *shear = nullptr, *roll = nullptr;
  const Index *wbeg = nullptr, *welem = nullptr;
  Vec3 *wshear = nullptr, *wroll = nullptr;
  // cross slots: force, torque, strain energy, rolling magnitude
  Vec3 *cf = nullptr, *ct = nullptr;
  double *ce = nullptr, *cr = nullptr;
  const Index* slot0 = nullptr;
  const PairParams* table = nullptr;
  const WallElement* wall = nullptr;
  const Index *vb = nullptr, *vi = nullptr;
  double* strain = nullptr;   ///< per particle (strain-energy observer)
  double* roll_mag = nullptr; ///< per particle (implicit rolling)
  // machine parts: poses, moving flags, per (chunk, part) force and torque about the origin
  const RigidState* pose = nullptr;
  const unsigned char* moving = nullptr;
  Vec3* part_acc = nullptr;
  // energy audit: per chunk
  bool audit = false;
  double* audit_chunk = nullptr;
  // wear: per wall pair normal energy, shear energy, Archard volume
  bool wear = false;
  double* wear_slot = nullptr;
  double archard = 0;
  LawStep step;
  YoungFragments young;
};

template <class Law, bool Energy>
void pair_contacts(const ForceContext& c, std::size_t chunk, Index i, Index a, Index b, Index& slot,
                               Collected& acc) {
  constexpr bool kImplicitRoll = Law::rolling::implicit;
  constexpr bool kRollHistory = Law::rolling::has_history;
  const PairParams* row = c.table + c.mat[i] * c.nm;
  const Vec3 xi = c.x[i];
  const double ri = c.r[i];
  for (Index k = c.beg[i]; k < c.beg[i + 1]; ++k) {
    const Index j = c.partner[k];
    const bool cross_chunk = j < a || j >= b;
    ContactGeometry g;
    // the overlap test first, on positions and radii alone: velocities, mass and material of
    // j are loaded only for a contact (about half of the listed pairs)
    if (!spheres_overlap(xi, c.x[j], ri, c.r[j]) ||
        !sphere_sphere_geometry(xi, c.x[j], c.v[i], c.v[j], c.w[i], c.w[j], ri, c.r[j], c.m[i], c.m[j], g)) {
      // contact ended (or never began): its history restarts from zero. Written only when
      // non-zero so that the lines of idle pairs stay clean in cache.
      if (c.step.advance) {
        if (!(c.shear[k] == Vec3{})) c.shear[k] = Vec3{};
        if constexpr (kRollHistory) c.roll[k] = Vec3{};
      }
      if (cross_chunk) {
        c.cf[slot] = c.ct[slot] = Vec3{};
        if constexpr (Energy) c.ce[slot] = 0;
        if constexpr (kImplicitRoll) c.cr[slot] = 0;
        ++slot;
      }
      continue;
    }
    const PairParams& pp = row[c.mat[j]];
    ContactForces cfo;
    const YoungFragments::Scale ys = c.young.pair(i, j);
    if (ys.kind == YoungFragments::Kind::Sibling) {
      if (c.step.advance) {
        c.shear[k] = Vec3{};
        if constexpr (kRollHistory) c.roll[k] = Vec3{};
      }
      LawStep st = c.step;
      st.spring_scale = ys.s;
      st.spring_scale_rate = ys.rate;
      cfo = SiblingLaw::eval(pp, g, st, LawHistory{});
    } else {
      cfo = Law::eval(pp, g, c.step, LawHistory{c.shear + k, kRollHistory ? c.roll + k : nullptr});
      if (ys.kind == YoungFragments::Kind::Young) scale_contact(cfo, ys.s, ys.rate);
    }
    if (c.audit) c.audit_chunk[chunk] += absorbed(cfo, g, c.step.dt);
    acc.f += cfo.force_i;
    acc.t += cfo.torque_i;
    if constexpr (kImplicitRoll) acc.roll += cfo.roll_i;
    double ej = 0;
    if constexpr (Energy) {
      const double en = cfo.energy_n + cfo.energy_approach;
      acc.strain += pp.share_n_i * en + pp.share_t_i * cfo.energy_t;
      ej = pp.share_n_j * en + pp.share_t_j * cfo.energy_t;
    }
    if (cross_chunk) {
      c.cf[slot] = -cfo.force_i;
      c.ct[slot] = cfo.torque_j;
      if constexpr (Energy) c.ce[slot] = ej;
      if constexpr (kImplicitRoll) c.cr[slot] = cfo.roll_j;
      ++slot;
    } else {
      c.f[j] -= cfo.force_i;
      c.t[j] += cfo.torque_j;
      if constexpr (Energy) c.strain[j] += ej;
      if constexpr (kImplicitRoll) c.roll_mag[j] += cfo.roll_j;
    }
  }
}

template <class Law, bool Energy>
void wall_contacts(const ForceContext& c, std::size_t chunk, Index i, Collected& acc) {
  constexpr bool kImplicitRoll = Law::rolling::implicit;
  constexpr bool kRollHistory = Law::rolling::has_history;
  const Index wk0 = c.wbeg[i], wk1 = c.wbeg[i + 1];
  if (wk0 == wk1) return;
  // rules in sim/wall_contact.hpp: pass 1 decides which contacts count; pass 2 hands the
  // spring of a contact that just ended to a new one on the same surface (a particle moving
  // from one triangle to the next); pass 3 evaluates the law
  constexpr int kMaxW = 32;
  Vec3 hcp[kMaxW];
  double hd[kMaxW];
  bool hon[kMaxW];
  WallContactFilter filter(c.r[i]);
  auto classify = [&](Index k, Vec3& cp, double& d) { return filter.counts(c.wall, c.welem[k], c.x[i], cp, d, c.vb, c.vi); };
  const int nh = static_cast<int>(std::min<Index>(wk1 - wk0, kMaxW));
  for (int q = 0; q < nh; ++q) hon[q] = classify(wk0 + q, hcp[q], hd[q]);
  if (c.step.advance)
    for (int q = 0; q < nh; ++q) {
      const Index kq = wk0 + q;
      if (!hon[q] || !(c.wshear[kq] == Vec3{}) || c.wall[c.welem[kq]].kind != WallKind::Triangle) continue;
      for (int s2 = 0; s2 < nh; ++s2) {
        const Index ks = wk0 + s2;
        if (hon[s2] || c.wshear[ks] == Vec3{} || c.wall[c.welem[ks]].group != c.wall[c.welem[kq]].group) continue;
        c.wshear[kq] = c.wshear[ks];
        c.wshear[ks] = Vec3{};
        if constexpr (kRollHistory) {
          c.wroll[kq] = c.wroll[ks];
          c.wroll[ks] = Vec3{};
        }
        break;
      }
    }
  const YoungFragments::Scale ys = c.young.wall(i);
  for (Index k = wk0; k < wk1; ++k) {
    const int q = static_cast<int>(k - wk0);
    Vec3 cp;
    double d;
    const bool on = q < kMaxW ? (cp = hcp[q], d = hd[q], hon[q]) : classify(k, cp, d);
    if (!on) {
      if (c.step.advance) {
        c.wshear[k] = Vec3{};
        if constexpr (kRollHistory) c.wroll[k] = Vec3{};
      }
      if (c.wear) c.wear_slot[3 * k] = c.wear_slot[3 * k + 1] = c.wear_slot[3 * k + 2] = 0;
      continue;
    }
    const WallElement& we = c.wall[c.welem[k]];
    const bool moves = c.moving[we.part] != 0;
    const RigidState& pose = c.pose[we.part];
    ContactGeometry g;
    sphere_wall_geometry(wall_contact_normal(we, c.x[i], cp, d), d, c.v[i], c.w[i], c.r[i], c.m[i], moves,
                         moves ? point_velocity(pose, cp) : Vec3{}, pose.w, g);
    const PairParams& pw = c.table[c.mat[i] * c.nm + we.material];
    ContactForces cfo = Law::eval(pw, g, c.step, LawHistory{c.wshear + k, kRollHistory ? c.wroll + k : nullptr});
    if (ys.kind == YoungFragments::Kind::Young) scale_contact(cfo, ys.s, ys.rate);
    if (c.audit) c.audit_chunk[chunk] += absorbed(cfo, g, c.step.dt);
    acc.f += cfo.force_i;
    acc.t += cfo.torque_i;
    if constexpr (kImplicitRoll) acc.roll += cfo.roll_i;
    if constexpr (Energy) acc.strain += pw.share_n_i * (cfo.energy_n + cfo.energy_approach) + pw.share_t_i * cfo.energy_t;
    // the part's sums: force, and torque about the origin
    Vec3* pa = c.part_acc + 2 * (chunk * c.np + we.part);
    pa[0] -= cfo.force_i;
    pa[1] -= cross(c.x[i], cfo.force_i) + cfo.torque_i;
    if (c.wear) {
      const double vn = dot(g.v_rel, g.n);
      const Vec3 vt = g.v_rel - vn * g.n;
      const Vec3 ft = cfo.force_i + cfo.normal_force * g.n;
      double* ws = c.wear_slot + 3 * k;
      ws[0] = std::fabs(cfo.normal_force * vn) * c.step.dt;
      ws[1] = std::fabs(dot(ft, vt)) * c.step.dt;
      ws[2] = c.archard * std::fabs(cfo.normal_force) * norm(vt) * c.step.dt;
    }
  }
}

template <class Law, bool Energy> void force_loop(const ForceContext& c) {
  constexpr bool kImplicitRoll = Law::rolling::implicit;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t chunk = 0; chunk < c.nc; ++chunk) {
    const Index a = static_cast<Index>(chunk * c.ch);
    const Index b = static_cast<Index>(std::min(c.n, (chunk + 1) * c.ch));
    for (Index i = a; i < b; ++i) c.f[i] = c.t[i] = Vec3{};
    if constexpr (Energy)
      for (Index i = a; i < b; ++i) c.strain[i] = 0;
    if constexpr (kImplicitRoll)
      for (Index i = a; i < b; ++i) c.roll_mag[i] = 0;
    Index slot = c.slot0[chunk];
    for (Index i = a; i < b; ++i) {
      Collected acc;
      pair_contacts<Law, Energy>(c, chunk, i, a, b, slot, acc);
      wall_contacts<Law, Energy>(c, chunk, i, acc);
      c.f[i] += acc.f;
      c.t[i] += acc.t;
      if constexpr (Energy) c.strain[i] += acc.strain;
      if constexpr (kImplicitRoll) c.roll_mag[i] += acc.roll;
    }
  }
}

using ForceLoop = void (*)(const ForceContext&);
/// One instantiation of the loop per row of the law table and strain-energy setting.
template <std::size_t... K> constexpr auto force_loops(std::index_sequence<K...>) {
  return std::array<std::array<ForceLoop, 2>, sizeof...(K)>{
      {{&force_loop<ContactLawRow<K>, false>, &force_loop<ContactLawRow<K>, true>}...}};
}

} // namespace

YoungFragments Simulation::young_fragments() const {
  YoungFragments y;
  const FragmentDamping& fd = fragment_damping_;
  if (!fd.on) return y;
  y.on = true;
  y.family = ps_.state(fd.family);
  y.birth = ps_.state(fd.birth);
  y.time = fd.time;
  y.local = fd.local;
  y.global = fd.global;
  y.global_on = fd.global > 0;
  y.now = time_;
  return y;
}

void Simulation::compute_forces(bool advance) {
  ForceContext c;
  c.n = ps_.size();
  c.ch = nl_.chunk_size();
  c.nc = nl_.num_chunks();
  c.x = ps_.x();
  c.v = ps_.v();
  c.w = ps_.w();
  c.f = ps_.f();
  c.t = ps_.t();
  c.r = ps_.radius();
  c.m = ps_.mass();
  c.mat = ps_.material();
  c.beg = nl_.begin();
  c.partner = nl_.partner();
  c.shear = nl_.shear();
  c.roll = nl_.rolling();
  c.wbeg = nl_.wall_begin();
  c.welem = nl_.wall_element();
  c.wshear = nl_.wall_shear();
  c.wroll = nl_.wall_rolling();
  c.cf = nl_.cross_force();
  c.ct = nl_.cross_torque();
  c.ce = nl_.cross_energy();
  c.cr = nl_.cross_rolling();
  c.slot0 = nl_.chunk_slot_begin();
  c.table = pair_table_.data();
  c.nm = nmat_;
  c.wall = walls_.data();
  c.vb = vtx_begin_.data();
  c.vi = vtx_items_.data();
  const bool energy = !shear_fraction_.empty();
  if (energy) strain_.resize(c.n);
  c.strain = strain_.data();
  if (rolling_is_implicit(cfg_.rolling)) roll_mag_.resize(c.n);
  c.roll_mag = roll_mag_.data();
  c.np = parts_.size();
  part_pose_.resize(c.np);
  part_moving_.resize(c.np);
  for (std::size_t p = 0; p < c.np; ++p) {
    part_pose_[p] = parts_[p].pose;
    part_moving_[p] = parts_[p].moving ? 1 : 0;
  }
  c.pose = part_pose_.data();
  c.moving = part_moving_.data();
  part_acc_.assign(2 * c.nc * c.np, Vec3{});
  c.part_acc = part_acc_.data();
  c.audit = audit_on_;
  if (c.audit) audit_chunk_.assign(c.nc, 0.0);
  c.audit_chunk = audit_chunk_.data();
  c.wear = wear_on_;
  if (c.wear) wear_slot_.resize(3 * nl_.num_wall_pairs());
  c.wear_slot = wear_slot_.data();
  c.archard = archard_;
  c.step.dt = cfg_.dt;
  c.step.advance = advance;
  c.young = young_fragments();
  static constexpr auto kLoops = force_loops(std::make_index_sequence<kNumContactLaws>{});
  kLoops[static_cast<std::size_t>(cfg_.rolling)][energy ? 1 : 0](c);
}

} // namespace rubble
