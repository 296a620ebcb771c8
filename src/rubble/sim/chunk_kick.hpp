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

#include <cstddef>

#include "rubble/core/fixed_point.hpp"
#include "rubble/core/types.hpp"
#include "rubble/core/vec3.hpp"
#include "rubble/neighbor/neighbor_list.hpp"

namespace rubble {

/// The cross-chunk slots of one particle added in slot order (forces.cpp writes them): the one
/// gather that the set-up and the step's second half kick share.
struct CrossGather {
  const Index *gb, *gs;
  const Vec3 *cf, *ct;
  const double *ce, *cr;
  bool energy, roll;
  CrossGather(const NeighborList& nl, bool with_energy, bool with_roll)
      : gb(nl.gather_begin()), gs(nl.gather_slot()), cf(nl.cross_force()), ct(nl.cross_torque()),
        ce(nl.cross_energy()), cr(nl.cross_rolling()), energy(with_energy), roll(with_roll) {}
  /// Adds i's slots to its force f, torque t, strain energy se[i] and rolling magnitude tr.
  void operator()(std::size_t i, Vec3& f, Vec3& t, double* se, double& tr) const {
    for (Index s = gb[i]; s < gb[i + 1]; ++s) {
      f += cf[gs[s]];
      t += ct[gs[s]];
      if (energy) se[i] += ce[gs[s]];
      if (roll) tr += cr[gs[s]];
    }
  }
  /// The same for exact sums: i's slots added to its fixed-point sums x, each rounded to
  /// double once.
  void operator()(std::size_t i, const FixedSums& x, Vec3& f, Vec3& t, double* se, double& tr) const {
    FixedVec3 fs = x.f, ts = x.t;
    Fixed es = x.strain, rs = x.roll;
    for (Index s = gb[i]; s < gb[i + 1]; ++s) {
      fs += to_fixed(cf[gs[s]]);
      ts += to_fixed(ct[gs[s]]);
      if (energy) es += to_fixed(ce[gs[s]]);
      if (roll) rs += to_fixed(cr[gs[s]]);
    }
    f = to_double(fs);
    t = to_double(ts);
    if (energy) se[i] = to_double(es);
    if (roll) tr = to_double(rs);
  }
};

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
  const double* roll_mag;    ///< cdt_edem's rolling torque magnitudes
  const FixedSums* xs;       ///< exact sums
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
  /// Integrates chunk c's particles (Simulation::step, simulation.cpp).
  void operator()(std::size_t c) const;
};

} // namespace rubble
