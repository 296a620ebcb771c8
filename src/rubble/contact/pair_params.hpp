#pragma once
/// \file
/// Parameters of one material pair, precomputed once from the material table so the
/// inner loop does no lookups or divisions it can avoid.
#include <cmath>
#include <cstdint>

#include "rubble/core/hd.hpp"

namespace rubble {

struct PairParams {
  double e_eff = 0;     ///< E* = [ (1-nu_i^2)/E_i + (1-nu_j^2)/E_j ]^-1 [Pa]
  double g_eff = 0;     ///< G* = [ 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j ]^-1 [Pa]
  double beta = 0;      ///< ln e / sqrt(ln^2 e + pi^2), <= 0
  double mu_s = 0;      ///< sliding friction
  double mu_r = 0;      ///< rolling friction
  // derived once so the inner loop needs one square root for both damping terms:
  // eta_n = c_n sqrt(m* sqrt(R* delta)), eta_t = c_t sqrt(m* sqrt(R* delta))
  double c_n = 0;       ///< -2 sqrt(5/6) beta sqrt(2 E*)
  double c_t = 0;       ///< -2 sqrt(5/6) beta sqrt(8 G*)
  // strain-energy accounting (breakage): the contact's elastic energy goes to the two bodies
  // in proportion to their compliances (1 - nu^2)/E; the tangential part is weighted by each
  // receiving material's shear-energy fraction C_t. Zero when no model needs it.
  double share_n_i = 0, share_t_i = 0; ///< to body i: share_i, share_i C_t,i
  double share_n_j = 0, share_t_j = 0; ///< to body j: share_j, share_j C_t,j
  /// The normal force may not turn attractive: the dashpot's pull at the end of a collision is
  /// cut at zero (LAMMPS `limit_damping`, LIGGGHTS `limitForce`). Off by default: with it a
  /// normal impact's restitution is no longer exactly e.
  /// 0 or 1; an integer of 64 bits, as wide as the doubles, so that the force loop's SIMD tiles
  /// gather it with them (a byte-wide flag stopped GCC from vectorizing the law).
  std::int64_t limit_damping = 0;
};

/// Compliance of a material in the Hertz contact, (1 - nu^2)/E [1/Pa].
RUBBLE_HD double hertz_compliance(double E, double nu) { return (1.0 - nu * nu) / E; }

/// E* = [ (1-nu_1^2)/E_1 + (1-nu_2^2)/E_2 ]^-1 [Pa], Hertz's effective modulus of a pair.
RUBBLE_HD double effective_modulus(double E1, double nu1, double E2, double nu2) {
  return 1.0 / (hertz_compliance(E1, nu1) + hertz_compliance(E2, nu2));
}

/// G* = [ 2(2-nu_1)(1+nu_1)/E_1 + 2(2-nu_2)(1+nu_2)/E_2 ]^-1 [Pa], Mindlin's effective shear
/// modulus of a pair.
RUBBLE_HD double effective_shear_modulus(double E1, double nu1, double E2, double nu2) {
  return 1.0 / (2.0 * (2.0 - nu1) * (1.0 + nu1) / E1 + 2.0 * (2.0 - nu2) * (1.0 + nu2) / E2);
}

/// EDEM / Tsuji damping ratio from the restitution coefficient:
/// beta = ln e / sqrt(ln^2 e + pi^2). With Hertz stiffness and the 2 sqrt(5/6) factor of
/// the Hertz-Mindlin law this reproduces e exactly for a normal impact (tested).
RUBBLE_HD double damping_beta(double e) {
  if (e >= 1.0) return 0.0;
  if (e <= 0.0) return -1.0; // limit of the formula as e -> 0 (ln e -> -inf)
  const double le = std::log(e);
  return le / std::sqrt(le * le + M_PI * M_PI);
}

/// Effective moduli of a pair (Hertz contact of two elastic spheres; Mindlin shear).
RUBBLE_HD PairParams make_pair_params(double E1, double nu1, double E2, double nu2, double e,
                                      double mu_s, double mu_r) {
  PairParams p;
  p.e_eff = effective_modulus(E1, nu1, E2, nu2);
  p.g_eff = effective_shear_modulus(E1, nu1, E2, nu2);
  p.beta = damping_beta(e);
  p.mu_s = mu_s;
  p.mu_r = mu_r;
  constexpr double two_sqrt_five_sixths = 1.8257418583505538; // 2 sqrt(5/6)
  p.c_n = -two_sqrt_five_sixths * p.beta * std::sqrt(2.0 * p.e_eff);
  p.c_t = -two_sqrt_five_sixths * p.beta * std::sqrt(8.0 * p.g_eff);
  return p;
}

} // namespace rubble
