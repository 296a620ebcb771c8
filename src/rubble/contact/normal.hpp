#pragma once
/// \file
/// Normal slot: the elastic normal force (contact/contact_law.hpp).
///   HertzNormal        Fn = 4/3 E* sqrt(R*) delta^{3/2} = 2/3 Sn delta, Sn = 2 E* sqrt(R* delta)
///                      (Hertz 1882; EDEM's Hertz-Mindlin).
///   ScaledHertzNormal  the same spring times LawStep::spring_scale (young sibling fragments,
///                      contact/sibling.hpp).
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
    return n;
  }
};

struct ScaledHertzNormal {
  static constexpr std::string_view name = "hertz_scaled";
  RUBBLE_HD static NormalPart eval(const PairParams& p, const ContactGeometry& g, const LawStep& step) {
    NormalPart n;
    n.sqrt_rd = std::sqrt(g.r_eff * g.overlap);
    n.sn = 2.0 * p.e_eff * n.sqrt_rd;
    n.fn_el = step.spring_scale * (2.0 / 3.0) * n.sn * g.overlap;
    n.energy_unscaled = 0.4 * (2.0 / 3.0) * n.sn * g.overlap * g.overlap;
    return n;
  }
};

} // namespace rubble
