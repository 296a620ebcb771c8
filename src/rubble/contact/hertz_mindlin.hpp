#pragma once
/// \file
/// Hertz-Mindlin (no-slip) contact law as EDEM defines it (EDEM Theory Reference Guide;
/// Tsuji et al. 1992 damping; Mindlin & Deresiewicz 1953 tangential stiffness):
///   Fn   = 4/3 E* sqrt(R*) delta^{3/2}                              (Hertz)
///   Sn   = 2 E* sqrt(R* delta)                                        (normal stiffness)
///   Fn^d = -2 sqrt(5/6) beta sqrt(Sn m*) v_n,  beta = ln e / sqrt(ln^2 e + pi^2)
///   St   = 8 G* sqrt(R* delta)                                        (tangential stiffness)
///   Ft   = -St xi - 2 sqrt(5/6) beta sqrt(St m*) v_t  (v_t damping term opposes v_t)
///   |Ft| <= mu_s |Fn + Fn^d|                                         (Coulomb)
/// composed from the slots HertzNormal, TsujiDamping, MindlinTangential and a rolling model
/// (contact/law_table.hpp, HertzMindlin<RM>). The normal force is not clipped at zero unless
/// the pair asks for limit_damping: unclipped, the restitution of a normal impact is exactly e
/// (the damping is fitted to the unclipped law).
#include "rubble/contact/law_table.hpp"

namespace rubble {

/// Evaluates the law for one contact over one step. `shear` (and `roll`, for a rolling model
/// with history) are updated in place; `roll` may be null for a model without history.
template <RollingModel RM>
RUBBLE_HD ContactForces hertz_mindlin(const PairParams& p, const ContactGeometry& g, double dt, Vec3& shear,
                                      Vec3* roll) {
  return HertzMindlin<RM>::eval(p, g, LawStep{dt}, LawHistory{&shear, roll});
}

/// Elastic energy stored in the normal Hertz spring, 8/15 E* sqrt(R*) delta^{5/2} [J].
RUBBLE_HD double hertz_normal_energy(const PairParams& p, const ContactGeometry& g) {
  return (8.0 / 15.0) * p.e_eff * std::sqrt(g.r_eff) * g.overlap * g.overlap * std::sqrt(g.overlap);
}

} // namespace rubble
