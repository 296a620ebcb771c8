#pragma once
/// \file
/// Damping slot: the dashpot coefficients of the normal and tangential motion
/// (contact/contact_law.hpp).
///   TsujiDamping     EDEM's Hertz-Mindlin damping from the restitution coefficient (Tsuji et
///                    al. 1992): eta_n = -2 sqrt(5/6) beta sqrt(Sn m*), eta_t = -2 sqrt(5/6)
///                    beta sqrt(St m*), beta = ln e / sqrt(ln^2 e + pi^2). Both roots share
///                    sqrt(m* sqrt(R* delta)), so PairParams holds c_n, c_t and the slot needs
///                    one square root.
///   CriticalDamping  the normal motion damped critically, eta = 2 sqrt(Sn m*), capped at
///                    m*/(2 dt), beyond which an explicit dashpot overshoots and feeds energy in
///                    (young sibling fragments, contact/sibling.hpp); no tangential dashpot.
#include <cmath>
#include <string_view>

#include "rubble/contact/contact_law.hpp"

namespace rubble {

struct TsujiDamping {
  static constexpr std::string_view name = "tsuji";
  /// the kinetic energy of the normal approach is energy the spring is still to take up:
  /// the breakage model's collision energy counts it (ContactForces::energy_approach)
  static constexpr bool counts_approach = true;
  RUBBLE_HD static DampingPart eval(const PairParams& p, const ContactGeometry& g, const NormalPart& n,
                                    const LawStep&) {
    const double root = std::sqrt(g.m_eff * n.sqrt_rd);
    return {p.c_n * root, p.c_t * root};
  }
};

struct CriticalDamping {
  static constexpr std::string_view name = "critical";
  /// critically damped, the approach is absorbed by the dashpot and loads no body
  static constexpr bool counts_approach = false;
  RUBBLE_HD static DampingPart eval(const PairParams&, const ContactGeometry& g, const NormalPart& n,
                                    const LawStep& step) {
    const double eta_crit = 2.0 * std::sqrt(n.sn * g.m_eff);
    // the cap as a compare and select rather than std::fmin, which GCC does not vectorize; the
    // same value (a NaN eta_crit gives the cap, as fmin does)
    const double cap = 0.5 * g.m_eff / step.dt;
    return {step.dt > 0 ? (eta_crit < cap ? eta_crit : cap) : eta_crit, 0.0};
  }
};

} // namespace rubble
