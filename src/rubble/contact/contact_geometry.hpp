#pragma once
/// \file
/// What detection hands to a contact law: the geometry and kinematics of one contact.
/// The same struct serves particle-particle and particle-wall contacts; for a wall the
/// "j" side is the wall (infinite mass and radius, its velocity already in v_rel).
#include <algorithm>
#include <cmath>

#include "rubble/core/vec3.hpp"

namespace rubble {

struct ContactGeometry {
  Vec3 n;              ///< unit normal pointing from body i to body j
  double overlap = 0;  ///< delta = R_i + R_j - distance (> 0 in contact) [m]
  double r_eff = 0;    ///< R* = R_i R_j / (R_i + R_j); R_i for a wall [m]
  double m_eff = 0;    ///< m* = m_i m_j / (m_i + m_j); m_i for a wall [kg]
  double r_i = 0;      ///< radius of i (rolling torque arm, EDEM convention) [m]
  double r_j = 0;      ///< radius of j; 0 for a wall [m]
  double arm_i = 0;    ///< distance from centre of i to the contact point [m]
  double arm_j = 0;    ///< distance from centre of j to the contact point [m]
  Vec3 v_rel;          ///< velocity of i's surface relative to j's at the contact point [m/s]
  Vec3 w_rel;          ///< omega_i - omega_j; for a wall omega_i minus the wall's spin [rad/s]
  Vec3 w_i;            ///< omega_i [rad/s]
  Vec3 w_j;            ///< omega_j; for a wall its part's spin (zero if fixed) [rad/s]
};

/// Forces and torques that a law returns. Force on j is -force_i.
struct ContactForces {
  Vec3 force_i;
  Vec3 torque_i;
  Vec3 torque_j;
  double normal_force = 0; ///< signed normal force magnitude (repulsive > 0) [N]
  double energy_n = 0;     ///< elastic energy of the normal spring, 8/15 E* sqrt(R*) delta^{5/2} [J]
  double energy_t = 0;     ///< elastic energy of the tangential spring, St |xi|^2 / 2 [J]
  double energy_approach = 0; ///< kinetic energy of the normal approach, m* v_n^2 / 2 while v_n > 0 [J]
  double dissipation = 0;  ///< power the contact dissipates now: damping, Coulomb sliding, rolling resistance [W]
  /// Rolling torque magnitudes that the integrator applies against each body's own spin
  /// (cdt_edem: see Rolling<CdtEdem>); not part of torque_i / torque_j [N m].
  double roll_i = 0, roll_j = 0;
};

/// True when two spheres overlap: the test of sphere_sphere_geometry alone, in the same
/// arithmetic, so a caller can skip loading the rest of a pair that does not touch.
RUBBLE_HD bool spheres_overlap(Vec3 xi, Vec3 xj, double ri, double rj) {
  const double rs = ri + rj;
  return !(norm2(xj - xi) >= rs * rs); // NaN counts as touching, as there

}

/// The geometry of two spheres known to touch (spheres_overlap), from d = x_j - x_i and its
/// squared length: sphere_sphere_geometry without its test, so that a loop over contacts
/// already tested has no branch here (the force loop's SIMD tiles, sim/forces.cpp).
RUBBLE_HD void touching_sphere_geometry(Vec3 d, double dist2, Vec3 vi, Vec3 vj, Vec3 wi, Vec3 wj, double ri, double rj,
                                        double mi, double mj, ContactGeometry& g) {
  const double rs = ri + rj;
  const double dist = std::sqrt(dist2);
  const double inv = 1.0 / dist;
  g.n = inv * d;
  g.overlap = rs - dist;
  // R* = ri rj / (ri + rj) and m* = mi mj / (mi + mj) with one division
  const double ms = mi + mj;
  const double inv_rm = 1.0 / (rs * ms);
  g.r_eff = ri * rj * ms * inv_rm;
  g.m_eff = mi * mj * rs * inv_rm;
  g.r_i = ri;
  g.r_j = rj;
  g.arm_i = ri - 0.5 * g.overlap;
  g.arm_j = rj - 0.5 * g.overlap;
  // surface velocities at the contact point: v + omega x (arm * n), with j's arm along -n
  g.v_rel = (vi - vj) + cross(g.arm_i * wi + g.arm_j * wj, g.n);
  g.w_rel = wi - wj;
  g.w_i = wi;
  g.w_j = wj;
}

/// Builds the geometry of a sphere-sphere contact. Returns false if not touching.
RUBBLE_HD bool sphere_sphere_geometry(Vec3 xi, Vec3 xj, Vec3 vi, Vec3 vj, Vec3 wi, Vec3 wj,
                                      double ri, double rj, double mi, double mj,
                                      ContactGeometry& g) {
  const Vec3 d = xj - xi;
  const double dist2 = norm2(d);
  const double rs = ri + rj;
  if (dist2 >= rs * rs) return false;
  touching_sphere_geometry(d, dist2, vi, vj, wi, wj, ri, rj, mi, mj, g);
  return true;
}

/// Builds the geometry of a sphere's contact with a wall surface. `n` is the unit normal from
/// the centre toward the surface, `gap` the centre's distance to the contact point (<= 0 for
/// a centre pushed behind a plane: its arm is then zero); for a moving wall `v_wall` is the
/// wall's velocity at the contact point and `w_wall` its spin.
RUBBLE_HD void sphere_wall_geometry(Vec3 n, double gap, Vec3 v, Vec3 w, double r, double m, bool wall_moves,
                                    Vec3 v_wall, Vec3 w_wall, ContactGeometry& g) {
  g.n = n;
  g.overlap = r - gap;
  g.r_eff = r;
  g.m_eff = m;
  g.r_i = r;
  g.arm_i = std::max(gap, 0.0);
  g.v_rel = v + cross(w, g.arm_i * g.n);
  g.w_rel = g.w_i = w;
  if (wall_moves) {
    g.v_rel -= v_wall;
    g.w_j = w_wall;
    g.w_rel -= w_wall;
  }
}

} // namespace rubble
