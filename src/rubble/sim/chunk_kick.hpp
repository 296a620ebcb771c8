// The integration that follows a step's contact forces, one chunk of particles at a time:
// the cross-chunk slots added in slot order, the second half kick, cdt_edem's implicit
// rolling friction, and (run()'s fused pass) the next step's first half kick and drift.
//
// The force loop runs it for a chunk as soon as no chunk still to be evaluated reads or
// writes that chunk's particles (NeighborList::release_order), so the chunk's forces,
// positions and velocities are still in the core's cache. Each particle gets the same
// operations in the same order as in a pass of its own after the loop, so the bits do not
// depend on when, or on which thread, a chunk is integrated.
#pragma once

#include <algorithm>
#include <cstddef>

#include "rubble/core/fixed_point.hpp"
#include "rubble/core/types.hpp"
#include "rubble/core/vec3.hpp"
#include "rubble/neighbor/neighbor_list.hpp"

namespace rubble {

/// The cross-chunk slots added to their particles, in slot order for each: the one gather that
/// the set-up and the step's second half kick share.
struct CrossGather {
  static constexpr ListOffset kPrefetchSlots = 32;
  const ListOffset* gb; ///< each chunk's first gather entry
  const Index *gt, *gs; ///< each entry's target particle and slot
  const Vec3 *cf, *ct;
  const double *ce, *cr;
  bool energy, roll;
  CrossGather(const NeighborList& nl, bool with_energy, bool with_roll)
      : gb(nl.gather_begin()), gt(nl.gather_target()), gs(nl.gather_slot()), cf(nl.cross_force()),
        ct(nl.cross_torque()), ce(nl.cross_energy()), cr(nl.cross_rolling()), energy(with_energy), roll(with_roll) {}
  /// Adds chunk c's slots to its particles' forces fc and torques tc (of the chunk's particles
  /// from i0 on: particle i's at fc[i - i0]), strain energies se and rolling magnitudes rm, in
  /// one loop over the chunk's entries (each particle's in slot order).
  void operator()(std::size_t c, std::size_t i0, Vec3* fc, Vec3* tc, double* se, double* rm) const {
    const ListOffset e1 = gb[c + 1];
    for (ListOffset e = gb[c]; e < e1; ++e) {
      const Index i = gt[e], s = gs[e];
      // the slot kPrefetchSlots entries on: the other chunk wrote it, and a large bed has it
      // in memory by now, not in this core's cache
      const Index sp = gs[std::min<ListOffset>(e + kPrefetchSlots, e1 - 1)];
      __builtin_prefetch(cf + sp);
      __builtin_prefetch(ct + sp);
      fc[i - i0] += cf[s];
      tc[i - i0] += ct[s];
      if (energy) se[i] += ce[s];
      if (roll) rm[i] += cr[s];
    }
  }
  /// The same for exact sums: the slots added to the particles' fixed-point sums x.
  void operator()(std::size_t c, FixedSums* x) const {
    for (ListOffset e = gb[c]; e < gb[c + 1]; ++e) {
      const Index i = gt[e], s = gs[e];
      x[i].f += to_fixed(cf[s]);
      x[i].t += to_fixed(ct[s]);
      if (energy) x[i].strain += to_fixed(ce[s]);
      if (roll) x[i].roll += to_fixed(cr[s]);
    }
  }
};

/// Particle i's exact sums rounded to double once: its force f, torque t, strain energy se[i]
/// (when `energy`) and rolling magnitude (returned; 0 without `roll`).
inline double round_sums(const FixedSums& x, Vec3& f, Vec3& t, double* se, std::size_t i, bool energy, bool roll) {
  f = to_double(x.f);
  t = to_double(x.t);
  if (energy) se[i] = to_double(x.strain);
  return roll ? to_double(x.roll) : 0.0;
}

/// A half kick of one particle: gravity and the force on v, the torque on w. The first kick,
/// the second and the fused pass all call it, so they do the same operations in the same
/// order (the fused pass's bitwise equality rests on it).
inline void half_kick(Vec3& v, Vec3& w, Vec3 f, Vec3 t, double inv_mass, double inv_inertia, double hdt, Vec3 g) {
  v += hdt * (inv_mass * f + g);
  w += (hdt * inv_inertia) * t;
}

/// The drift of one particle after its first half kick; returns its squared displacement since
/// the list build at x0 (0 without one).
inline double drift(Vec3& x, Vec3 v, double dt, const Vec3* x0) {
  x += dt * v;
  return x0 ? norm2(x - *x0) : 0.0;
}

/// What the chunk kick reads and writes (Simulation::step fills it after the step's list
/// work, when no array moves any more).
struct ChunkKick {
  Vec3 *x, *v, *w, *f, *t;
  const double *inv_mass, *inv_inertia;
  double* strain;            ///< per particle (strain-energy observer), or null
  double* roll_mag;          ///< cdt_edem's rolling torque magnitudes
  FixedSums* xs;             ///< exact sums
  const Vec3* ref;           ///< the list's reference positions, for the fused drift's displacement
  CrossGather gather;
  std::size_t chunk_size = 0, owned = 0;
  double dt = 0, hdt = 0;
  Vec3 g{};
  bool roll = false, audit_roll = false, exact = false;
  bool fuse = false;         ///< also the next step's first half kick and drift (forces not written back)
  double* roll_loss;         ///< per chunk: the energy the rolling friction took
  Fixed* xroll_loss;         ///< the same in fixed point (exact sums)
  double* disp2;             ///< per chunk: the fused drift's largest squared displacement
  /// Integrates chunk c's particles (Simulation::step, simulation.cpp), whose forces and
  /// torques are in fc and tc (the chunk's first particle's at fc[0]): f and t of the store, or
  /// the force loop's scratch of the chunk. `clear`: fc and tc are zeroed as they are read (the
  /// scratch, which the loop's next chunk on this thread finds zero: a pass of its own over it
  /// at each chunk's start was about 1 % of a step)
  void operator()(std::size_t c, Vec3* fc, Vec3* tc, bool clear = false) const;
  void operator()(std::size_t c) const { (*this)(c, f + c * chunk_size, t + c * chunk_size); }
};

} // namespace rubble
