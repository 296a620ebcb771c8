#pragma once
/// \file
/// Fragment damping as the force loop and the diagnostics see it
/// (Simulation::set_fragment_damping): which contacts belong to young fragments, and the
/// factor each gets.
#include <algorithm>

#include "rubble/core/hd.hpp"
#include "rubble/core/types.hpp"

namespace rubble {

/// Fragment damping as the loop and the diagnostics see it (Simulation::set_fragment_damping).
struct YoungFragments {
  enum class Kind : unsigned char { Mature, Sibling, Young };
  /// Sibling: the spring scale of SiblingLaw; Young: the factor on the whole contact.
  struct Scale {
    Kind kind = Kind::Mature;
    double s = 1, rate = 0; ///< the factor and its rate [1/s]
  };
  const double* family = nullptr;
  const double* birth = nullptr;
  double time = 0, local = 1, global = 0, now = 0;
  bool on = false, global_on = false;

  [[nodiscard]] RUBBLE_HD Scale pair(Index i, Index j) const {
    if (!on) return {};
    double age = 0;
    if (family[i] != 0 && family[i] == family[j] && (age = now - std::max(birth[i], birth[j])) < time)
      return {Kind::Sibling, 1.0 - local * (1.0 - age / time), local / time};
    if (global_on && (age = now - std::max(birth[i], birth[j])) < time)
      return {Kind::Young, 1.0 - global * (1.0 - age / time), global / time};
    return {};
  }
  [[nodiscard]] RUBBLE_HD Scale wall(Index i) const {
    double age = 0;
    if (global_on && (age = now - birth[i]) < time) return {Kind::Young, 1.0 - global * (1.0 - age / time), global / time};
    return {};
  }
};

} // namespace rubble
