// The force loop of Simulation (declared in simulation.hpp): contact detection results go to
// the contact law of the run's table row, and small observers collect what the run asked for
// (strain energy for breakage, the energy audit, wear, the machine parts' sums).
//
// Work is split into fixed chunks of particles (independent of the thread count). A pair
// whose partner lies in another chunk writes its reaction to a cross slot, which the
// partner's chunk adds in slot order once no chunk left to evaluate writes it (with step()'s
// second kick: the chunk kick, chunk_kick.hpp), so results are bitwise the same on any number
// of threads.
#include <algorithm>
#include <atomic>
#include <cmath>

#include "rubble/contact/hertz_mindlin.hpp"
#include "rubble/contact/law_table.hpp"
#include "rubble/contact/sibling.hpp"
#include "rubble/core/fixed_point.hpp"
#include "rubble/core/threads.hpp"
#include "rubble/sim/chunk_kick.hpp"
#include "rubble/sim/simulation.hpp"
#include "rubble/sim/wall_contact.hpp"
#include "rubble/sim/young_fragments.hpp"

namespace rubble {

namespace {

/// What one particle collects from its contacts before it is written back: in doubles, or
/// (`exact_sums`) in fixed point, whose sums do not depend on the order of the terms
/// (core/fixed_point.hpp).
template <bool Exact> struct Collected {
  using V = std::conditional_t<Exact, FixedVec3, Vec3>;
  using S = std::conditional_t<Exact, Fixed, double>;
  V f{}, t{};
  S strain = 0; ///< its share of the contacts' energy (strain-energy observer)
  S roll = 0;   ///< cdt_edem's rolling torque magnitude on it
};
/// a += b, for a double sum or an exact one
RUBBLE_HD void add_to(Vec3& a, Vec3 b) { a += b; }
RUBBLE_HD void add_to(double& a, double b) { a += b; }
inline void add_to(FixedVec3& a, Vec3 b) { a += to_fixed(b); }
inline void add_to(Fixed& a, double b) { a += to_fixed(b); }
inline void sub_from(Vec3& a, Vec3 b) { a -= b; }
inline void sub_from(FixedVec3& a, Vec3 b) { a -= to_fixed(b); }

/// Energy a contact dissipates in this step (the energy-audit observer): the law's dashpots
/// and Coulomb sliding, and the work the rolling torques take from the two bodies,
/// -(tau_i . w_i + tau_j . w_j) (the tangential force's torques are part of v_rel). On a wall
/// the reaction -tau_i goes to the part, whose drive work counts it, so the rolling loss
/// there is -tau_i . (w_i - w_part).
RUBBLE_HD double absorbed(const ContactForces& cf, const ContactGeometry& g, double dt) {
  const Vec3 nxft = cross(g.n, cf.force_i + cf.normal_force * g.n);
  const Vec3 roll_i = cf.torque_i - g.arm_i * nxft;
  const double p_roll = is_wall_contact(g) ? dot(roll_i, g.w_rel)
                                           : dot(roll_i, g.w_i) + dot(cf.torque_j - g.arm_j * nxft, g.w_j);
  return (cf.dissipation - p_roll) * dt;
}

/// The observers a run may switch on (the step's `advance` and the young fragments' `on` are
/// the loop's other run-time switches).
struct LoopFlags {
  bool audit, wear;
  bool pairs = true, walls = true; ///< which contacts to evaluate (both, but for the phase timing)
};

// What the loop reads and writes, in small views by role; the pieces below take them by value.
// Every call in the pair loop is inlined (RUBBLE_HD forces it): a call that takes the
// contact's geometry or results by reference and stays out of line forces them into memory,
// and the loop then ran 20-25 % slower (measured with absorbed() left to the compiler).

/// The particles' state.
struct Bodies {
  const Vec3 *x, *v, *w;
  const double *r, *m;
  const MaterialId* mat;
};
/// The pair list and its histories.
struct PairList {
  const ListOffset* begin;
  const Index* partner;
  Vec3 *shear, *roll;
  ListOffset count; ///< listed pairs
};
/// The wall list, its histories and the surfaces.
struct WallList {
  const ListOffset* begin;
  const WallSlot* element;
  Vec3 *shear, *roll;
  const WallElement* wall;
  const ListOffset* vtx_begin; ///< triangles around each welded vertex (CSR)
  const WallSlot* vtx_items;
  const WallElement* rest;     ///< the elements at rest: the contact filter places the neighbours it reads (WallPoses)
};
/// Cross-chunk slots: a pair whose partner lies in another chunk writes its reaction here.
struct CrossSlots {
  Vec3 *force, *torque;
  double *energy, *roll;
  const ListOffset* chunk_begin;
};
/// Per-particle results: force, torque, strain energy, rolling magnitude; with `exact_sums`
/// the same in fixed point (the gather after the loop adds the cross slots and rounds them).
struct Results {
  Vec3 *f, *t; ///< particle i's force and torque at f[i - base], t[i - base]
  double *strain, *roll_mag;
  FixedSums* xs;
  Index base = 0; ///< the first particle of f and t: 0, or a chunk's in its scratch
  /// the sums of particle i, exact or not
  template <bool Exact> [[nodiscard]] auto& force(Index i) const {
    if constexpr (Exact) return xs[i].f;
    else return f[i - base];
  }
  template <bool Exact> [[nodiscard]] auto& torque(Index i) const {
    if constexpr (Exact) return xs[i].t;
    else return t[i - base];
  }
  template <bool Exact> [[nodiscard]] auto& strain_of(Index i) const {
    if constexpr (Exact) return xs[i].strain;
    else return strain[i];
  }
  template <bool Exact> [[nodiscard]] auto& roll_of(Index i) const {
    if constexpr (Exact) return xs[i].roll;
    else return roll_mag[i];
  }
};
/// The material pairs' parameters (nm x nm).
struct PairTable {
  const PairParams* p;
  std::size_t nm;
  bool uniform = false; ///< every entry the same (one material, or materials alike): the tiles broadcast p[0]
  [[nodiscard]] const PairParams* row(MaterialId a) const { return p + a * nm; }
};
/// Machine parts: poses, moving flags, per (chunk, part) force and torque about the origin.
struct PartSums {
  const RigidState* pose;
  const unsigned char* moving;
  Vec3* acc;     ///< per chunk: force and torque of every part, `stride` Vec3 a chunk
  FixedVec3* xacc; ///< the same in fixed point (`exact_sums`)
  std::size_t stride;
  template <bool Exact> [[nodiscard]] auto* at(std::size_t chunk, PartIndex part) const {
    if constexpr (Exact) return xacc + chunk * stride + 2 * part;
    else return acc + chunk * stride + 2 * part;
  }
};
/// Observers that a run may switch on: the energy audit (per chunk) and wear (per wall pair:
/// normal energy, shear energy, Archard volume).
struct Observers {
  double* audit_chunk;
  Fixed* xaudit_chunk; ///< the same in fixed point (`exact_sums`)
  double* wear_slot;
  double archard;
};

/// The chunk kick (chunk_kick.hpp) and when each chunk's particles are free for it
/// (NeighborList::release_order); `done` marks the evaluated chunks.
struct KickSchedule {
  const ChunkKick* kick = nullptr;
  const Index *begin = nullptr, *order = nullptr;
  const Index* at = nullptr; ///< each chunk's release point (NeighborList::release_at)
  unsigned char* done = nullptr;
  /// With a scratch (one process, double sums): each thread's 2 chunk_size Vec3 (forces, then
  /// torques), where a chunk's own sums gather; and the chunks whose evaluating thread
  /// integrates them from its scratch (no other thread claims them)
  Vec3* scratch = nullptr;
  unsigned char* own = nullptr;
};

/// Which thread takes which chunk: each thread first takes, in order, the chunks it took in the
/// last step (`last`: a thread index per chunk), so that a chunk's particles stay in one core's
/// cache from step to step; a thread without such chunks left takes the highest-numbered chunk
/// that nobody took yet. `next` records the takers for the next step; `taken`, zero at the
/// start, marks the chunks taken. A free chunk is integrated (the chunk kick) by the thread
/// that evaluated it, whose cache holds its particles, until the loop's end, where the threads
/// share what is left; `kicked`, zero at the start, marks the chunks integrated.
struct ChunkAffinity {
  const int* last = nullptr;
  int* next = nullptr;
  unsigned char* taken = nullptr;
  unsigned char* kicked = nullptr;
};

/// Sets one of ChunkAffinity's flags: true for the one thread that set it first.
inline bool claim(unsigned char& flag) {
  return std::atomic_ref<unsigned char>(flag).exchange(1, std::memory_order_relaxed) == 0;
}

/// Everything, as compute_forces gathers it.
struct ForceContext {
  std::size_t n = 0, chunk_size = 0, chunks = 0;
  std::size_t owned = 0; ///< MPI: particles [owned, n) are ghosts, whose contacts the audit leaves to their rank
  Bodies bodies{};
  PairList pairs{};
  WallList walls{};
  CrossSlots cross{};
  Results out{};
  PairTable table{};
  PartSums parts{};
  Observers obs{};
  LawStep step;
  YoungFragments young;
  LoopFlags flags{};
  KickSchedule kick{};
  ChunkAffinity affinity{};
};

/// The sibling law with the spring scale and its rate of the contact's age.
RUBBLE_HD ContactForces sibling_law(const PairParams& pp, const ContactGeometry& g, LawStep step,
                                                       double scale, double rate) {
  step.spring_scale = scale;
  step.spring_scale_rate = rate;
  return SiblingLaw::eval(pp, g, step, LawHistory{});
}

/// The touching pairs of a few particles, gathered so that the law runs over them in SIMD
/// lanes (PairTile below). The law is latency-bound on one contact: its chain of square roots
/// and divisions is about 100 cycles, and the out-of-order window overlaps little more than one
/// contact (docs/benchmarks.md, "Contact loop"). A tile evaluates kTile contacts side by side,
/// each with exactly the scalar arithmetic (no reassociation, no contraction: -ffp-contract=off),
/// and its results are then applied in list order, so forces, histories and sums are bitwise
/// those of the one-contact-at-a-time loop.
constexpr int kTile = 32;
/// How far ahead the first pass prefetches a partner's position (list entries).
constexpr int kPrefetchPairs = 16;

struct alignas(64) PairTile {
  // inputs: the pair and its list entry
  // (one entry more: the first pass writes every listed pair before it knows whether it stays)
  // (64-bit, though particle indices and list offsets are 32-bit: with a 32-bit column read in
  // the law's loop GCC vectorizes it 16 lanes at a time, two registers for every double, and
  // the epsd2 tile spilled 760 times to the stack against 147 with these; docs/benchmarks.md)
  std::uint64_t ii[kTile + 1], jj[kTile + 1];
  int lq[kTile + 1]; ///< the lane's particle: its index in pi below
  std::uint64_t kk[kTile + 1];
  std::uint64_t pk[kTile]; ///< the pair's entry of the parameter table (tables that are not uniform)
  // outputs of the law, one lane each (structure of arrays, so the lanes are vectors)
  double fx[kTile], fy[kTile], fz[kTile];    ///< force on i
  double tix[kTile], tiy[kTile], tiz[kTile]; ///< torque on i
  double tjx[kTile], tjy[kTile], tjz[kTile]; ///< torque on j
  double sx[kTile], sy[kTile], sz[kTile];    ///< the tangential spring after the step
  double mx[kTile], my[kTile], mz[kTile];    ///< the rolling spring after the step (models with history)
  double roll_i[kTile], roll_j[kTile];       ///< implicit rolling magnitudes
  double e_i[kTile], e_j[kTile];             ///< strain-energy shares
  double audit[kTile];                       ///< energy absorbed in the step
  // exact_sums: the results above in fixed point, as the low and high halves of the 128-bit
  // value (fixed_limbs), a column per result (kFix*)
  std::uint64_t xl[14][kTile], xh[14][kTile];
  // how the results are applied: the cross slot of a pair whose partner lies in another chunk
  ListOffset slot[kTile + 1];
  static constexpr ListOffset kInChunk = ~ListOffset{0};
  int n = 0;
  // the particles whose pairs are in the tile, in order: where each one's entries end, and
  // whether its list ends in this tile (else it goes on in the next)
  Index pi[kTile];
  int pend[kTile];
  bool pdone[kTile];
  int np = 0;
};

/// A build for any x86-64 (RUBBLE_NATIVE off) compiles the tile loop also for AVX2 and AVX-512
/// and picks one at start-up (GCC's target_clones): with SSE2's two lanes alone the tiles ran
/// slower than one contact at a time (bed_10k 5.1e6 against 6.8e6 PS/s). A native build has
/// the machine's widest vectors already. Results do not depend on the clone: no a*b+c is fused.
#if defined(RUBBLE_TILE_TARGET_CLONES)
#define RUBBLE_TILE_CLONES [[gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
#else
#define RUBBLE_TILE_CLONES
#endif

/// Columns of PairTile::xh / xl.
enum FixColumn : int { kFixF = 0, kFixTi = 3, kFixTj = 6, kFixEi = 9, kFixEj = 10, kFixRi = 11, kFixRj = 12, kFixAudit = 13 };
/// One result of a tile's n lanes split into fixed point, in SIMD lanes.
RUBBLE_TILE_CLONES void fix_column(const double* __restrict a, std::uint64_t* __restrict h, std::uint64_t* __restrict l,
                                   int n) {
  for (int q = 0; q < n; ++q) fixed_limbs(a[q], l[q], h[q]);
}
/// exact_sums: the tile's results in fixed point, those the run uses.
void fix_tile(PairTile& t, bool energy, bool roll, bool audit) {
  const int n = t.n;
  const double* cols[9] = {t.fx, t.fy, t.fz, t.tix, t.tiy, t.tiz, t.tjx, t.tjy, t.tjz};
  for (int c = 0; c < 9; ++c) fix_column(cols[c], t.xh[c], t.xl[c], n);
  if (energy) {
    fix_column(t.e_i, t.xh[kFixEi], t.xl[kFixEi], n);
    fix_column(t.e_j, t.xh[kFixEj], t.xl[kFixEj], n);
  }
  if (roll) {
    fix_column(t.roll_i, t.xh[kFixRi], t.xl[kFixRi], n);
    fix_column(t.roll_j, t.xh[kFixRj], t.xl[kFixRj], n);
  }
  if (audit) fix_column(t.audit, t.xh[kFixAudit], t.xl[kFixAudit], n);
}
/// Lane l's column c in fixed point.
inline Fixed fixed_at(const PairTile& t, int c, int l) { return from_limbs(t.xl[c][l], t.xh[c][l]); }
inline FixedVec3 fixed3_at(const PairTile& t, int c, int l) {
  return {fixed_at(t, c, l), fixed_at(t, c + 1, l), fixed_at(t, c + 2, l)};
}

RUBBLE_HD Vec3 load(const Vec3* a, std::size_t k) { return Vec3{a[k].x, a[k].y, a[k].z}; }
RUBBLE_HD Vec3 choose(bool c, Vec3 a, Vec3 b) { return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z}; }
/// a if c, else b, field by field (a select in each lane)
RUBBLE_HD ContactForces choose(bool c, const ContactForces& a, const ContactForces& b) {
  ContactForces r;
  r.force_i = choose(c, a.force_i, b.force_i);
  r.torque_i = choose(c, a.torque_i, b.torque_i);
  r.torque_j = choose(c, a.torque_j, b.torque_j);
  r.normal_force = c ? a.normal_force : b.normal_force;
  r.energy_n = c ? a.energy_n : b.energy_n;
  r.energy_t = c ? a.energy_t : b.energy_t;
  r.energy_approach = c ? a.energy_approach : b.energy_approach;
  r.dissipation = c ? a.dissipation : b.dissipation;
  r.roll_i = c ? a.roll_i : b.roll_i;
  r.roll_j = c ? a.roll_j : b.roll_j;
  return r;
}

/// The law on lanes [0, n) of a tile: one contact a lane, written so that GCC vectorizes the
/// loop (component loads and stores, no aggregate copies, `advance` a constant). A young
/// sibling pair's lane takes the sibling law, as in the one-contact loop. `Uniform`: every
/// pair has the parameters of table.p[0], which the lanes then share (no materials and no
/// parameters gathered lane by lane: 15 % fewer instructions in the drum's tile).
template <class Law, bool Energy, bool Advance, bool Young, bool Audit, bool Uniform>
[[gnu::noinline]] RUBBLE_TILE_CLONES void eval_tile(const Bodies bodies, const PairList pairs, const PairTable table, LawStep step,
                                 const YoungFragments young, PairTile& __restrict t) {
  constexpr bool kImplicitRoll = Law::rolling::implicit;
  constexpr bool kRollHistory = Law::rolling::has_history;
  step.advance = Advance;
  const int n = t.n;
  const PairParams p0 = table.p[0];
  // the materials' 32-bit ids in a loop of their own, for the reason given at PairTile::ii
  if constexpr (!Uniform)
    for (int l = 0; l < n; ++l) t.pk[l] = std::uint64_t{bodies.mat[t.ii[l]]} * table.nm + bodies.mat[t.jj[l]];
#pragma GCC ivdep
  for (int l = 0; l < n; ++l) {
    const std::uint64_t i = t.ii[l], j = t.jj[l];
    const std::uint64_t k = t.kk[l];
    const Vec3 xi = load(bodies.x, i), xj = load(bodies.x, j);
    const Vec3 d = xj - xi;
    ContactGeometry g;
    touching_sphere_geometry(d, norm2(d), load(bodies.v, i), load(bodies.v, j), load(bodies.w, i), load(bodies.w, j),
                             bodies.r[i], bodies.r[j], bodies.m[i], bodies.m[j], g);
    const PairParams& pp = Uniform ? p0 : table.p[t.pk[l]];
    Vec3 shear = load(pairs.shear, k);
    Vec3 roll = kRollHistory ? load(pairs.roll, k) : Vec3{};
    ContactForces cfo = Law::eval(pp, g, step, LawHistory{&shear, kRollHistory ? &roll : nullptr});
    if constexpr (Young) {
      const double age = young.age(i, j);
      const bool sibling = young.siblings_at(i, j, age);
      // both laws and the scaled contact, then a choice of lanes: a branch around a law would
      // keep GCC from vectorizing the loop
      const ContactForces sib = sibling_law(pp, g, step, young.spring_scale(age), young.spring_rate());
      ContactForces scaled = cfo;
      scale_contact(scaled, young.factor(age), young.factor_rate());
      cfo = choose(sibling, sib, choose(young.global_on & young.young(age), scaled, cfo));
      if (Advance) {
        shear = sibling ? Vec3{} : shear;
        roll = sibling ? Vec3{} : roll;
      }
    }
    // the energy audit's share, in an instantiation of its own (a branch would stop the
    // vectorizer; computed always, it was 25 operations a lane)
    if constexpr (Audit) t.audit[l] = absorbed(cfo, g, step.dt);
    t.fx[l] = cfo.force_i.x, t.fy[l] = cfo.force_i.y, t.fz[l] = cfo.force_i.z;
    t.tix[l] = cfo.torque_i.x, t.tiy[l] = cfo.torque_i.y, t.tiz[l] = cfo.torque_i.z;
    t.tjx[l] = cfo.torque_j.x, t.tjy[l] = cfo.torque_j.y, t.tjz[l] = cfo.torque_j.z;
    t.sx[l] = shear.x, t.sy[l] = shear.y, t.sz[l] = shear.z;
    if constexpr (kRollHistory) t.mx[l] = roll.x, t.my[l] = roll.y, t.mz[l] = roll.z;
    if constexpr (kImplicitRoll) t.roll_i[l] = cfo.roll_i, t.roll_j[l] = cfo.roll_j;
    if constexpr (Energy) {
      const double en = cfo.energy_n + cfo.energy_approach;
      t.e_i[l] = pp.share_n_i * en + pp.share_t_i * cfo.energy_t;
      t.e_j[l] = pp.share_n_j * en + pp.share_t_j * cfo.energy_t;
    }
  }
}

using EvalTile = void (*)(Bodies, PairList, PairTable, LawStep, YoungFragments, PairTile&);
/// The instantiation of eval_tile for a step's `advance`, fragment damping, energy audit and
/// uniform parameters (young fragments, which come with breakage and its several lithologies,
/// take the gathering tile alone).
template <class Law, bool Energy, bool Audit> EvalTile eval_tile_for(bool advance, bool young, bool uniform) {
  if (young)
    return advance ? &eval_tile<Law, Energy, true, true, Audit, false> : &eval_tile<Law, Energy, false, true, Audit, false>;
  if (uniform)
    return advance ? &eval_tile<Law, Energy, true, false, Audit, true> : &eval_tile<Law, Energy, false, false, Audit, true>;
  return advance ? &eval_tile<Law, Energy, true, false, Audit, false> : &eval_tile<Law, Energy, false, false, Audit, false>;
}
template <class Law, bool Energy> EvalTile eval_tile_for(bool advance, bool young, bool audit, bool uniform) {
  return audit ? eval_tile_for<Law, Energy, true>(advance, young, uniform)
               : eval_tile_for<Law, Energy, false>(advance, young, uniform);
}

/// Adds lane l's results to i's sums and to j (or j's cross slot), as the one-contact loop
/// did at the contact, and writes the springs back (its audit share: the caller, in the particles' order).
template <class Law, bool Energy, bool Exact>
[[gnu::always_inline]] inline void apply_lane(const PairTile& t, int l, const PairList pairs, const CrossSlots cross,
                                              const Results out, const LawStep step, Collected<Exact>& acc) {
  constexpr bool kImplicitRoll = Law::rolling::implicit;
  constexpr bool kRollHistory = Law::rolling::has_history;
  const Vec3 f{t.fx[l], t.fy[l], t.fz[l]}, tj{t.tjx[l], t.tjy[l], t.tjz[l]};
  if (step.advance) {
    pairs.shear[t.kk[l]] = Vec3{t.sx[l], t.sy[l], t.sz[l]};
    if constexpr (kRollHistory) pairs.roll[t.kk[l]] = Vec3{t.mx[l], t.my[l], t.mz[l]};
  }
  // the partner's reaction to its cross slot when it lies in another chunk (one pair a slot:
  // its chunk adds it later, in double or in fixed point)
  const ListOffset slot = t.slot[l];
  const bool in_chunk = slot == PairTile::kInChunk;
  if (!in_chunk) {
    cross.force[slot] = -f;
    cross.torque[slot] = tj;
    if constexpr (Energy) cross.energy[slot] = t.e_j[l];
    if constexpr (kImplicitRoll) cross.roll[slot] = t.roll_j[l];
  }
  const Index j = t.jj[l];
  if constexpr (Exact) { // the tile's results in fixed point already (fix_tile)
    const FixedVec3 xf = fixed3_at(t, kFixF, l);
    acc.f += xf;
    acc.t += fixed3_at(t, kFixTi, l);
    if constexpr (kImplicitRoll) acc.roll += fixed_at(t, kFixRi, l);
    if constexpr (Energy) acc.strain += fixed_at(t, kFixEi, l);
    if (in_chunk) {
      FixedSums& sj = out.xs[j];
      sj.f -= xf;
      sj.t += fixed3_at(t, kFixTj, l);
      if constexpr (Energy) sj.strain += fixed_at(t, kFixEj, l);
      if constexpr (kImplicitRoll) sj.roll += fixed_at(t, kFixRj, l);
    }
  } else {
    acc.f += f;
    acc.t += Vec3{t.tix[l], t.tiy[l], t.tiz[l]};
    if constexpr (kImplicitRoll) acc.roll += t.roll_i[l];
    if constexpr (Energy) acc.strain += t.e_i[l];
    if (in_chunk) {
      out.force<false>(j) -= f;
      out.torque<false>(j) += tj;
      if constexpr (Energy) out.strain[j] += t.e_j[l];
      if constexpr (kImplicitRoll) out.roll_mag[j] += t.roll_j[l];
    }
  }
}

/// Listed pairs that do not touch, gathered beside the tile's: their histories are reset in a
/// loop of their own, whose branch (a spring already zero) is nearly always taken the same
/// way. It runs once a tile (flush) or when the list is full, not after each particle: a loop
/// of a few iterations per particle exits at a different count each time. The tile never
/// reads an apart pair's spring. (Their cross slots stay as the chunk's start cleared them.)
struct ApartPairs {
  static constexpr int kCap = 64;
  ListOffset k[kCap + 1];
  int n = 0;
};

/// Resets what the apart pairs left: the contact ended (or never began), so its history
/// restarts from zero, written only where it is non-zero so that the lines of idle pairs stay
/// clean in cache.
template <class Law>
[[gnu::always_inline]] inline void clear_apart(const PairList pairs, const LawStep step, ApartPairs& a) {
  constexpr bool kRollHistory = Law::rolling::has_history;
  if (step.advance)
    for (int q = 0; q < a.n; ++q) {
      const ListOffset k = a.k[q];
      if (!(pairs.shear[k] == Vec3{})) pairs.shear[k] = Vec3{};
      if constexpr (kRollHistory) pairs.roll[k] = Vec3{};
    }
  a.n = 0;
}

/// Clears chunk c's cross slots, which its pairs write (those apart leave theirs zero): one
/// pass over a contiguous range instead of a branch at every apart pair on whether its
/// partner lies in another chunk. The slots' readers, the chunk kicks, all ran in the last step.
template <class Law, bool Energy> void clear_slots(const CrossSlots cross, std::size_t c) {
  const ListOffset s0 = cross.chunk_begin[c], s1 = cross.chunk_begin[c + 1];
  std::fill(cross.force + s0, cross.force + s1, Vec3{});
  std::fill(cross.torque + s0, cross.torque + s1, Vec3{});
  if constexpr (Energy) std::fill(cross.energy + s0, cross.energy + s1, 0.0);
  if constexpr (Law::rolling::implicit) std::fill(cross.roll + s0, cross.roll + s1, 0.0);
}

/// The first pass over a chunk's listed pairs, [first, end)'s entries in one walk, their owner
/// followed without a branch: a loop over each particle's entries exited at a different count
/// each time, a mispredicted branch a particle (bed_200k and the drum 5-6 % faster without it).
/// Each entry's overlap test is on positions and radii alone (velocities, mass and material of
/// j are loaded only for a contact, about half of the listed pairs). Each pair is written both
/// to the tile and to the apart list, and only the count of the one it belongs to moves on: a
/// branch on the test would be mispredicted at about every second pair. The tile's particles
/// are recorded when a list ends (done) and when the tile fills in the middle of one (not
/// done); a particle without pairs, which a half list has often, by a loop rarely entered.
template <class Law, bool Energy, class Flush>
[[gnu::always_inline]] inline void walk_chunk(const Bodies bodies, const PairList pairs,
                                              const LawStep step, Index first, Index end, Index slot, PairTile& t,
                                              ApartPairs& a, FixedSums* xs, Flush& flush, bool pairs_on) {
  ListOffset kl = pairs.begin[first];
  const ListOffset k_end = pairs_on ? pairs.begin[end] : kl; // walls alone (phase timing): no entry
  Index i = first;
  ListOffset next = pairs.begin[i + 1]; // where i's entries end
  Index sl = slot;
  // the counters in registers: stored through the tile, every one of them would be read back
  // at the next pair (the tile's stores may alias them), a chain through memory; flush() reads
  // and resets them in the tile
  int tn = t.n, an = a.n, np = t.np;
  auto sync_flush = [&] {
    t.n = tn;
    t.np = np;
    a.n = an;
    flush();
    tn = t.n;
    np = t.np;
    an = a.n;
  };
  // particle i's record in the tile, counted `counted` times (0 or 1)
  auto record = [&](bool done, int counted = 1) {
    t.pi[np] = i;
    t.pend[np] = tn;
    t.pdone[np] = done;
    np += counted;
    if (np == kTile) sync_flush();
  };
  for (; kl < k_end; ++kl) {
    // the owner: i's list ended at kl (recorded whether it did or not; counted when it did)
    const int ended = kl >= next ? 1 : 0;
    record(true, ended);
    i += static_cast<Index>(ended);
    next = pairs.begin[i + 1];
    while (kl >= next) { // particles without pairs
      record(true);
      ++i;
      next = pairs.begin[i + 1];
    }
    const Vec3 xi = bodies.x[i];
    const double ri = bodies.r[i];
    const Index j = pairs.partner[kl];
    // the partner 16 pairs on: its position and radius, which a large bed has to bring from
    // memory (after the Morton sort a partner above or below lies far away in index)
    const Index jp = pairs.partner[std::min<ListOffset>(kl + kPrefetchPairs, pairs.count - 1)];
    __builtin_prefetch(bodies.x + jp);
    __builtin_prefetch(reinterpret_cast<const char*>(bodies.x + jp) + sizeof(Vec3) - 1);
    __builtin_prefetch(bodies.r + jp);
    // and this partner's velocities and mass, which the tile will read if it touches
    __builtin_prefetch(bodies.v + j);
    __builtin_prefetch(reinterpret_cast<const char*>(bodies.v + j) + sizeof(Vec3) - 1);
    __builtin_prefetch(bodies.w + j);
    __builtin_prefetch(reinterpret_cast<const char*>(bodies.w + j) + sizeof(Vec3) - 1);
    __builtin_prefetch(bodies.m + j);
    // exact sums: the partner's two lines of sums, which apply_lane adds to
    if (xs) {
      __builtin_prefetch(xs + j, 1);
      __builtin_prefetch(reinterpret_cast<const char*>(xs + j) + 64, 1);
    }
    // and its springs, which the tile or the apart pairs' clearing reads
    __builtin_prefetch(pairs.shear + kl);
    if constexpr (Law::rolling::has_history) __builtin_prefetch(pairs.roll + kl);
    const bool cross_chunk = j < first || j >= end;
    const bool touching = spheres_overlap(xi, bodies.x[j], ri, bodies.r[j]);
    const ListOffset my_slot = cross_chunk ? sl : PairTile::kInChunk;
    sl += cross_chunk ? 1 : 0;
    t.ii[tn] = i;
    t.lq[tn] = np;
    t.jj[tn] = j;
    t.kk[tn] = kl;
    t.slot[tn] = my_slot;
    a.k[an] = kl;
    int in = touching ? 1 : 0;
#if defined(__GNUC__)
    // hides the test's outcome from the optimiser, which would otherwise split the loop into a
    // touching and an apart path again, i.e. bring the branch back
    asm("" : "+r"(in));
#endif
    tn += in;
    an += 1 - in;
    if (an == ApartPairs::kCap) {
      a.n = an;
      clear_apart<Law>(pairs, step, a);
      an = 0;
    }
    if (tn == kTile) { // the tile is full in the middle of i's list
      record(false);
      if (tn == kTile) sync_flush(); // (record flushed already when the particles filled too)
    }
  }
  // the last particle with pairs, and those after it without
  for (; i < end; ++i) record(true);
  t.n = tn;
  t.np = np;
  a.n = an;
}

/// Particle i's contacts with the walls of its list; `chunk` is its chunk's index.
template <class Law, bool Energy, bool Exact>
[[gnu::always_inline]] inline void wall_contacts(const Bodies bodies, const WallList walls, const PairTable table,
                                                 const PartSums parts, const Observers obs, const LawStep step,
                                                 const YoungFragments young, const LoopFlags flags, std::size_t chunk,
                                                 typename Collected<Exact>::S* audit, Index i, Collected<Exact>& acc) {
  constexpr bool kImplicitRoll = Law::rolling::implicit;
  constexpr bool kRollHistory = Law::rolling::has_history;
  const Index wk0 = walls.begin[i], wk1 = walls.begin[i + 1];
  if (wk0 == wk1) return;
  // rules in sim/wall_contact.hpp: pass 1 decides which contacts count; pass 2 hands the
  // spring of a contact that just ended to a new one on the same surface (a particle moving
  // from one triangle to the next); pass 3 evaluates the law
  constexpr int kMaxW = 32;
  Uninit<Vec3, kMaxW> hcp; // (a Vec3 array was zeroed at each call: a 768-byte memset, 2 % of the drum)
  double hd[kMaxW];
  bool hon[kMaxW];
  WallContactFilter filter(bodies.r[i]);
  const WallPoses poses{walls.rest, parts.pose, parts.moving};
  auto classify = [&](Index k, Vec3& cp, double& d) {
    return filter.counts(walls.wall, walls.element[k], bodies.x[i], cp, d, walls.vtx_begin, walls.vtx_items, poses);
  };
  const int nh = static_cast<int>(std::min<Index>(wk1 - wk0, kMaxW));
  for (int q = 0; q < nh; ++q) hon[q] = classify(wk0 + q, hcp[q], hd[q]);
  if (step.advance)
    for (int q = 0; q < nh; ++q) {
      const Index kq = wk0 + q;
      if (!hon[q] || !(walls.shear[kq] == Vec3{}) || walls.wall[walls.element[kq]].kind != WallKind::Triangle) continue;
      for (int s2 = 0; s2 < nh; ++s2) {
        const Index ks = wk0 + s2;
        if (hon[s2] || walls.shear[ks] == Vec3{} || walls.wall[walls.element[ks]].group != walls.wall[walls.element[kq]].group) continue;
        walls.shear[kq] = walls.shear[ks];
        walls.shear[ks] = Vec3{};
        if constexpr (kRollHistory) {
          walls.roll[kq] = walls.roll[ks];
          walls.roll[ks] = Vec3{};
        }
        break;
      }
    }
  const double age = young.global_on ? young.age(i) : 0.0;
  const bool young_i = young.global_on && young.young(age);
  const PairParams* row = table.row(bodies.mat[i]);
  for (Index k = wk0; k < wk1; ++k) {
    const int q = static_cast<int>(k - wk0);
    Vec3 cp;
    double d;
    const bool on = q < kMaxW ? (cp = hcp[q], d = hd[q], hon[q]) : classify(k, cp, d);
    if (!on) {
      if (step.advance) {
        walls.shear[k] = Vec3{};
        if constexpr (kRollHistory) walls.roll[k] = Vec3{};
      }
      if (flags.wear) obs.wear_slot[3 * k] = obs.wear_slot[3 * k + 1] = obs.wear_slot[3 * k + 2] = 0;
      continue;
    }
    const WallElement& we = walls.wall[walls.element[k]];
    const bool moves = parts.moving[we.part] != 0;
    const RigidState& pose = parts.pose[we.part];
    ContactGeometry g;
    sphere_wall_geometry(wall_contact_normal(we, bodies.x[i], cp, d), d, bodies.v[i], bodies.w[i], bodies.r[i], bodies.m[i], moves,
                         moves ? point_velocity(pose, cp) : Vec3{}, pose.w, g);
    const PairParams& pw = row[we.material];
    ContactForces cfo = Law::eval(pw, g, step, LawHistory{walls.shear + k, kRollHistory ? walls.roll + k : nullptr});
    if (young_i) scale_contact(cfo, young.factor(age), young.factor_rate());
    if (flags.audit) add_to(*audit, absorbed(cfo, g, step.dt));
    add_to(acc.f, cfo.force_i);
    add_to(acc.t, cfo.torque_i);
    if constexpr (kImplicitRoll) add_to(acc.roll, cfo.roll_i);
    if constexpr (Energy)
      add_to(acc.strain, pw.share_n_i * (cfo.energy_n + cfo.energy_approach) + pw.share_t_i * cfo.energy_t);
    // the part's sums: force, and torque about the origin
    auto* pa = parts.at<Exact>(chunk, we.part);
    sub_from(pa[0], cfo.force_i);
    sub_from(pa[1], cross(bodies.x[i], cfo.force_i) + cfo.torque_i);
    if (flags.wear) {
      const double vn = dot(g.v_rel, g.n);
      const Vec3 vt = g.v_rel - vn * g.n;
      const Vec3 ft = cfo.force_i + cfo.normal_force * g.n;
      double* ws = obs.wear_slot + 3 * k;
      ws[0] = std::fabs(cfo.normal_force * vn) * step.dt;
      ws[1] = std::fabs(dot(ft, vt)) * step.dt;
      ws[2] = obs.archard * std::fabs(cfo.normal_force) * norm(vt) * step.dt;
    }
  }
}

/// A finished particle's sums added to the arrays.
template <bool Exact, bool Energy, bool Roll>
[[gnu::always_inline]] inline void add_sums(const Results out, Index i, const Collected<Exact>& acc) {
  out.force<Exact>(i) += acc.f;
  out.torque<Exact>(i) += acc.t;
  if constexpr (Energy) out.strain_of<Exact>(i) += acc.strain;
  if constexpr (Roll) out.roll_of<Exact>(i) += acc.roll;
}

/// The loop over fixed chunks of particles (ChunkAffinity's schedule; the results do not depend
/// on which thread takes which chunk).
template <class Law, bool Energy, bool Exact> void force_loop(const ForceContext& c) {
  constexpr bool kImplicitRoll = Law::rolling::implicit;
  // the chunk kick: chunks [0, prefix) are evaluated (read and written in the critical section
  // below), and so release_order's entries [0, begin[prefix]) are free
  const KickSchedule ks = c.kick;
  std::size_t prefix = 0;
  // the views are copied inside the parallel region: shared with the threads, a struct is
  // reached through a pointer to this frame
#pragma omp parallel
  {
  const Bodies bodies = c.bodies;
  const PairList pairs = c.pairs;
  const WallList walls = c.walls;
  const CrossSlots cross = c.cross;
  const PairTable table = c.table;
  const PartSums parts = c.parts;
  const Observers obs = c.obs;
  const LawStep step = c.step;
  const YoungFragments young = c.young;
  const LoopFlags flags = c.flags;
  const std::size_t n = c.n, ch = c.chunk_size, nc = c.chunks;
  const std::size_t owned = c.owned;
  PairTile t; // this thread's
  ApartPairs apart;
  const EvalTile eval = eval_tile_for<Law, Energy>(step.advance, young.on, c.flags.audit, table.uniform);
  const ChunkAffinity aff = c.affinity;
  const int me = static_cast<int>(threads::index());
  // integrates free chunk cc unless another thread did, or its evaluating thread integrates it
  // from its scratch (ks.own)
  auto kick = [&](Index cc) {
    if (ks.own && ks.own[cc]) return;
    if (claim(aff.kicked[cc])) (*ks.kick)(cc);
  };
  // integrates the free chunks among release_order's first `limit` that this thread evaluated.
  // `limit` comes from this thread's own critical section, after which the writes of every
  // chunk those need (and their takers in aff.next) are visible to it
  std::size_t kick_from = 0; // release_order's entries below it: integrated, or another thread's
  auto integrate_free = [&](std::size_t limit) {
    for (; kick_from < limit; ++kick_from) {
      const Index cc = ks.order[kick_from];
      if (aff.next[cc] == me) kick(cc);
    }
  };
  // this thread's scratch: a chunk's forces and torques while it is evaluated. When the chunk's
  // end frees it (one level of the grid, the chunks before it done), this thread integrates it
  // from there at once, and its lines never leave the core's cache; else they go to the store's
  // f and t before the chunk counts as done, where the thread that frees it finds them
  Vec3* const sf = ks.scratch ? ks.scratch + 2 * ch * threads::index() : nullptr;
  Vec3* const st = sf ? sf + ch : nullptr;
  // each tile particle's sums while its lanes are applied (flush sets the ones it uses; here,
  // not in the chunk loop, where its initializers cost a 2 KB memset a chunk)
  Collected<Exact> accq[kTile];
  std::size_t mine_from = 0, rest_below = nc; // this thread's next own chunk, and the others' top
  auto next_chunk = [&]() -> std::size_t {
    for (; mine_from < nc; ++mine_from)
      if (aff.last[mine_from] == me && claim(aff.taken[mine_from])) return mine_from++;
    while (rest_below > 0)
      if (claim(aff.taken[--rest_below])) return rest_below;
    return nc;
  };
  for (std::size_t chunk = next_chunk(); chunk < nc; chunk = next_chunk()) {
    aff.next[chunk] = me;
    const Index first = static_cast<Index>(chunk * ch);
    const Index end = static_cast<Index>(std::min(n, (chunk + 1) * ch));
    Results out = c.out; // the chunk's: its forces and torques in the scratch, if there is one
    if (sf) {
      out.f = sf;
      out.t = st;
      out.base = first;
    }
    // (a thread's scratch is zero already: the kick or the copy to the store that emptied it
    // zeroed it as it read it)
    if (!sf)
      for (Index i = first; i < end; ++i) out.force<Exact>(i) = out.torque<Exact>(i) = {};
    if constexpr (Energy)
      for (Index i = first; i < end; ++i) out.strain_of<Exact>(i) = 0;
    if constexpr (kImplicitRoll)
      for (Index i = first; i < end; ++i) out.roll_of<Exact>(i) = 0;
    clear_slots<Law, Energy>(cross, chunk);
    Index slot = cross.chunk_begin[chunk];
    // the chunk's audit sum in this thread's frame, stored once at the end: a sum in the shared
    // per-chunk array, next to the other chunks' sums, was written at every contact from two
    // threads at once (false sharing: a run with the audit gained nothing from 2 threads)
    typename Collected<Exact>::S audit_sum = 0;
    auto* audit = &audit_sum;
    // the pairs of successive particles fill a tile; when it is full (or ends the chunk) the law
    // runs over it, and its results, then each finished particle's walls and sums, are applied
    // in the order of the one-contact loop
    Collected<Exact> acc; // of the particle whose results are being applied
    auto flush = [&] {
      // the apart pairs gathered since the last flush (a loop per particle exited at a
      // different count each time: a mispredicted branch per particle)
      clear_apart<Law>(pairs, step, apart);
      if (t.n > 0) {
        eval(bodies, pairs, table, step, young, t);
        if constexpr (Exact) fix_tile(t, Energy, kImplicitRoll, flags.audit);
      }
      // Each particle's sums take its lanes in order, then its walls. Its sums can be added to
      // the arrays after every lane of the tile is applied, unless a lane's partner is one of the
      // tile's particles listed before that lane's own (a coarse level's lump and its smaller
      // partners): the partner's sums would then take the lane after its own. Without that
      // case the lanes go in one loop of the tile's length, each into its particle's
      // accumulator; a loop per particle exited at a different count each time.
      bool lanes_first = true;
      for (int l = 0; l < t.n; ++l) lanes_first &= !(t.jj[l] < t.ii[l] && t.jj[l] >= t.pi[0]);
      accq[0] = acc; // the first particle's list may have begun in the last tile
      for (int q = 1; q < t.np; ++q) accq[q] = Collected<Exact>{};
      if (lanes_first)
        for (int l = 0; l < t.n; ++l) apply_lane<Law, Energy, Exact>(t, l, pairs, cross, out, step, accq[t.lq[l]]);
      int l = 0;
      for (int q = 0; q < t.np; ++q) {
        if (!lanes_first)
          for (int k = l; k < t.pend[q]; ++k) apply_lane<Law, Energy, Exact>(t, k, pairs, cross, out, step, accq[q]);
        // the audit: the lanes' shares, then the walls' (a pair stored at a ghost, MPI, is in its
        // own rank's audit)
        if (flags.audit && t.pi[q] < owned)
          for (int k = l; k < t.pend[q]; ++k) {
            if constexpr (Exact) *audit += fixed_at(t, kFixAudit, k);
            else *audit += t.audit[k];
          }
        l = t.pend[q];
        if (!t.pdone[q]) continue;
        const Index i = t.pi[q];
        if (flags.walls)
          wall_contacts<Law, Energy, Exact>(bodies, walls, table, parts, obs, step, young, flags, chunk, audit, i, accq[q]);
        add_sums<Exact, Energy, kImplicitRoll>(out, i, accq[q]);
      }
      acc = t.np > 0 && !t.pdone[t.np - 1] ? accq[t.np - 1] : Collected<Exact>{};
      t.n = t.np = 0;
    };
    walk_chunk<Law, Energy>(bodies, pairs, step, first, end, slot, t, apart, Exact ? out.xs : nullptr, flush,
                            flags.pairs);
    flush();
    if (flags.audit) {
      if constexpr (Exact) obs.xaudit_chunk[chunk] = audit_sum;
      else obs.audit_chunk[chunk] = audit_sum;
    }
    if (ks.kick) { // the chunks this one was the last to use are free now
      std::size_t limit = 0;
      auto finish = [&] { // (in the critical section) the chunk is done
        ks.done[chunk] = 1;
        while (prefix < nc && ks.done[prefix]) ++prefix;
        limit = ks.begin[prefix];
      };
      // with a scratch: whether this chunk's end frees it (every chunk before it done, and no
      // later chunk's pairs reach it); then it is this thread's to integrate
      bool mine = false;
      if (sf) {
#pragma omp critical(rubble_chunk_kick)
        {
          mine = prefix == chunk && ks.at[chunk] == chunk;
          if (mine) {
            ks.own[chunk] = 1;
            finish();
          }
        }
      }
      if (mine) {
        (*ks.kick)(chunk, sf, st, true);
      } else {
        if (sf) // its sums to the store first (the scratch left zero), then it counts as done
          for (Index i = first; i < end; ++i) {
            c.out.f[i] = sf[i - first];
            c.out.t[i] = st[i - first];
            sf[i - first] = st[i - first] = Vec3{};
          }
#pragma omp critical(rubble_chunk_kick)
        finish();
      }
      integrate_free(limit);
    }
  }
  // (after this barrier every chunk is evaluated) the chunks still waiting: this thread's, then
  // any that another thread has not reached yet
#pragma omp barrier
  if (ks.kick) {
    const std::size_t all = ks.begin[nc];
    integrate_free(all);
    for (std::size_t k = 0; k < all; ++k) kick(ks.order[k]);
  }
  }
}

using ForceLoop = void (*)(const ForceContext&);
/// One instantiation of the loop per row of the law table, strain-energy setting and kind of
/// sum (double, exact).
template <std::size_t... K> constexpr auto force_loops(std::index_sequence<K...>) {
  return std::array<std::array<ForceLoop, 4>, sizeof...(K)>{
      {{&force_loop<ContactLawRow<K>, false, false>, &force_loop<ContactLawRow<K>, true, false>,
        &force_loop<ContactLawRow<K>, false, true>, &force_loop<ContactLawRow<K>, true, true>}...}};
}

} // namespace

YoungFragments Simulation::young_fragments() const {
  YoungFragments y;
  const FragmentDamping& fd = fragment_damping_;
  if (!fd.on) return y;
  y.on = true;
  y.family = ps_.id_state(fd.family);
  y.birth = ps_.state(fd.birth);
  y.time = fd.time;
  y.local = fd.local;
  y.global = fd.global;
  y.global_on = fd.global > 0;
  y.now = time_;
  return y;
}

void Simulation::prepare_force_arrays() {
  const std::size_t n = ps_.size();
  if (!shear_fraction_.empty()) strain_.resize(n);
  if (rolling_is_implicit(cfg_.rolling)) roll_mag_.resize(n);
  if (cfg_.exact_sums) xsums_.resize(n);
}

void Simulation::compute_forces(bool advance, ForceParts which, const ChunkKick* kick) {
  prepare_force_arrays();
  ForceContext c;
  c.n = ps_.size();
  c.owned = owned();
  c.chunk_size = nl_.chunk_size();
  c.chunks = nl_.num_chunks();
  c.bodies = {ps_.x(), ps_.v(), ps_.w(), ps_.radius(), ps_.mass(), ps_.material()};
  c.pairs = {nl_.begin(), nl_.partner(), nl_.shear(), nl_.rolling(), static_cast<ListOffset>(nl_.num_pairs())};
  c.walls = {nl_.wall_begin(), nl_.wall_element(), nl_.wall_shear(), nl_.wall_rolling(), walls_.data(),
             vtx_begin_.data(), vtx_items_.data(), rest_.data()};
  c.cross = {nl_.cross_force(), nl_.cross_torque(), nl_.cross_energy(), nl_.cross_rolling(), nl_.chunk_slot_begin()};
  const bool energy = !shear_fraction_.empty();
  const bool exact = cfg_.exact_sums;
  c.out = {ps_.f(), ps_.t(), strain_.data(), roll_mag_.data(), xsums_.data()};
  c.table = {pair_table_.data(), nmat_, pair_table_uniform_};
  const std::size_t np = parts_.size();
  copy_part_states(part_pose_, part_moving_);
  // each chunk's sums apart from the next chunk's by more than a cache line (3 Vec3 = 72 bytes),
  // so that two threads never write one line
  part_stride_ = 2 * np + 3;
  if (exact) xpart_acc_.assign(c.chunks * part_stride_, FixedVec3{});
  else part_acc_.assign(c.chunks * part_stride_, Vec3{});
  c.parts = {part_pose_.data(), part_moving_.data(), part_acc_.data(), xpart_acc_.data(), part_stride_};
  if (audit_on_) {
    if (exact) xaudit_chunk_.assign(c.chunks, 0);
    else audit_chunk_.assign(c.chunks, 0.0);
  }
  if (wear_on_) wear_slot_.resize(3 * nl_.num_wall_pairs());
  c.obs = {audit_chunk_.data(), xaudit_chunk_.data(), wear_slot_.data(), archard_};
  c.step.dt = cfg_.dt;
  c.step.advance = advance;
  c.young = young_fragments();
  c.flags = {audit_on_, wear_on_, which != ForceParts::Walls, which != ForceParts::Pairs};
  if (kick) {
    chunk_done_.assign(c.chunks, 0);
    c.kick = {kick, nl_.release_begin(), nl_.release_order(), nl_.release_at(), chunk_done_.data()};
    if (!exact && !dom_) { // one process (MPI: a chunk's ghosts keep their sums in the store)
      // zero between chunks: every chunk's use of it ends in the kick or the copy that zero it
      // (what resize adds is zero too)
      force_scratch_.resize(2 * c.chunk_size * threads::team_size());
      chunk_own_.assign(c.chunks, 0);
      c.kick.scratch = force_scratch_.data();
      c.kick.own = chunk_own_.data();
    }
  }
  // the chunks' takers: round robin at first (or when the chunks or the team change), then
  // the last step's
  const int team = static_cast<int>(threads::team_size());
  if (chunk_thread_.size() != c.chunks || chunk_team_ != team) {
    chunk_thread_.resize(c.chunks);
    for (std::size_t k = 0; k < c.chunks; ++k) chunk_thread_[k] = static_cast<int>(k % static_cast<std::size_t>(team));
    chunk_team_ = team;
  }
  chunk_thread_next_.resize(c.chunks); // (every chunk is taken once in the loop, which writes its taker here)
  chunk_taken_.assign(c.chunks, 0);
  chunk_kicked_.assign(c.chunks, 0);
  c.affinity = {chunk_thread_.data(), chunk_thread_next_.data(), chunk_taken_.data(), chunk_kicked_.data()};
  static constexpr auto kLoops = force_loops(std::make_index_sequence<kNumContactLaws>{});
  kLoops[static_cast<std::size_t>(cfg_.rolling)][(energy ? 1 : 0) + (exact ? 2 : 0)](c);
  chunk_thread_.swap(chunk_thread_next_);
}

} // namespace rubble
