#pragma once
/// \file
/// Contact between two fragments of one breakage while they are still young (the "global
/// damping time" of the Tavares model). Fragments are packed inside their mother and
/// overlap at birth; the full Hertz force on those overlaps would throw them apart with
/// energy the collision never gave. For a young sibling pair rubble therefore uses SiblingLaw
/// (contact/law_table.hpp), which
///   * scales the Hertz spring by `scale` in [0, 1] (rising from 1 - local damping strength
///     at birth to 1 at the end of the damping time; ScaledHertzNormal),
///   * damps the normal motion critically, eta = 2 sqrt(S_n m*), so the stored energy is
///     dissipated while the overlap relaxes instead of turning into kinetic energy; capped at
///     eta = m* / (2 dt), beyond which an explicit dashpot overshoots and feeds energy in (small
///     stiff fragments at a step near the Rayleigh limit: measured, bench/README.md;
///     CriticalDamping),
///   * and transmits no tangential or rolling force (NoTangential).
/// Its dissipation is the dashpot's eta v_n^2 less the work the rising spring does on the
/// overlap, scale_rate U_n (U_n of the unscaled spring), so the energy audit balances.
/// docs/breakage.md explains the choice.
#include "rubble/contact/law_table.hpp"

namespace rubble {

RUBBLE_HD ContactForces sibling_contact(const PairParams& p, const ContactGeometry& g, double scale, double dt,
                                        double scale_rate = 0) {
  LawStep step{dt};
  step.spring_scale = scale;
  step.spring_scale_rate = scale_rate;
  return SiblingLaw::eval(p, g, step, LawHistory{});
}

} // namespace rubble
