#pragma once
/// \file
/// Normal slot: the elastic normal force (contact/contact_law.hpp).
///   HertzNormal        Fn = 4/3 E* sqrt(R*) delta^{3/2} = 2/3 Sn delta, Sn = 2 E* sqrt(R* delta)
///                      (Hertz 1882; EDEM's Hertz-Mindlin).
///   ScaledHertzNormal  the same spring times LawStep::spring_scale (young sibling fragments,
///                      contact/sibling.hpp), its stiffness capped at m*/(4 dt^2) for stability.
#include <cmath>
#include <string_view>

#include "rubble/contact/contact_law.hpp"

namespace rubble {

struct HertzNormal {
  static constexpr std::string_view name = "hertz";
  RUBBLE_HD static NormalPart eval(const PairParams& p, const ContactGeometry& g, const LawStep&) {
    NormalPart n;
    n.sqrt_rd = std::sqrt(g.r_eff * g.overlap);
    n.sn = 2.0 * p.e_eff * n.sqrt_rd;
    n.fn_el = (2.0 / 3.0) * n.sn * g.overlap;
    n.energy_unscaled = 0.4 * n.fn_el * g.overlap;
    n.energy = n.energy_unscaled;
    return n;
  }
};

struct ScaledHertzNormal {
  static constexpr std::string_view name = "hertz_scaled";
  /// The tangent stiffness of the scaled spring is held at or below kappa m* / dt^2 (omega dt
  /// <= sqrt(kappa) = 0.5 for one contact): beyond the overlap where the scaled Hertz spring
  /// reaches it, the spring goes on linearly with that slope. Fragments are packed inside their
  /// mother and overlap their siblings by up to their radius, where the Hertz stiffness is
  /// far above that of any impact the time step was chosen for; an explicit step is unstable
  /// once omega dt nears 2 (a fragment with several siblings sums their stiffnesses), and small
  /// fragments then blew up (bench/README.md, "The time step"). With kappa = 1/4 a fragment
  /// stays stable with up to about 16 sibling contacts of its own mass. The cap changes the
  /// spring only where it would otherwise be unstable; an impact's contact is never a sibling
  /// contact.
  static constexpr double kappa = 0.25;
  RUBBLE_HD static NormalPart eval(const PairParams& p, const ContactGeometry& g, const LawStep& step) {
    NormalPart n;
    n.sqrt_rd = std::sqrt(g.r_eff * g.overlap);
    n.sn = 2.0 * p.e_eff * n.sqrt_rd;
    const double s = step.spring_scale;
    const double k_cap = step.dt > 0 ? kappa * g.m_eff / (step.dt * step.dt) : HUGE_VAL;
    if (s * n.sn <= k_cap) {
      n.energy_unscaled = (4.0 / 15.0) * n.sn * g.overlap * g.overlap;
      n.fn_el = s * (2.0 / 3.0) * n.sn * g.overlap;
      n.energy = s * n.energy_unscaled;
      return n;
    }
    // the overlap delta_c where s 2 E* sqrt(R* delta_c) = k_cap, its force and energy per unit s
    const double src = k_cap / (2.0 * s * p.e_eff); // sqrt(R* delta_c)
    const double dc = src * src / g.r_eff;
    const double f1 = (4.0 / 3.0) * p.e_eff * src * dc, u1 = (8.0 / 15.0) * p.e_eff * src * dc * dc;
    const double d = g.overlap - dc;
    n.fn_el = s * f1 + k_cap * d;
    // dU/ds with delta_c(s): the terms through delta_c cancel, as s 2 E* sqrt(R* delta_c) = k_cap
    n.energy_unscaled = u1 + f1 * d;
    n.energy = s * n.energy_unscaled + 0.5 * k_cap * d * d;
    return n;
  }
};

} // namespace rubble
