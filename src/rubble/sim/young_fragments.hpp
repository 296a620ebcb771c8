#pragma once
/// \file
/// Fragment damping as the force loop and the diagnostics see it
/// (Simulation::set_fragment_damping): which contacts belong to young fragments, and the
/// factor each gets. A run without fragment damping pays one test of a loop-invariant flag
/// per contact.
#include <algorithm>
#include <cstddef>

#include "rubble/core/hd.hpp"
#include "rubble/core/types.hpp"

namespace rubble {

struct YoungFragments {
  const ParticleId* family = nullptr; ///< per particle: the id of the mother it broke from (0: none)
  const double* birth = nullptr;  ///< per particle: when it was born [s]
  double time = 0;    ///< the damping time [s]
  double local = 1;   ///< local strength: sibling springs rise from 1 - local to 1 over `time`
  double global = 0;  ///< global strength: other contacts of a young fragment transmit 1 - global (1 - age/time)
  double now = 0;     ///< [s]
  bool on = false;        ///< fragment damping set
  bool global_on = false; ///< on and global > 0

  /// Whether i and j are young siblings, their contact being of age `age` (age(i, j)). Without
  /// short cuts, so that the force loop's SIMD lanes need no branch.
  [[nodiscard]] RUBBLE_HD bool siblings_at(std::size_t i, std::size_t j, double age) const {
    return (family[i] != 0) & (family[i] == family[j]) & (age < time);
  }
  /// Whether i and j are young siblings; sets the age of their contact (the younger one's).
  [[nodiscard]] RUBBLE_HD bool siblings(std::size_t i, std::size_t j, double& age) const {
    age = this->age(i, j);
    return siblings_at(i, j, age);
  }
  /// The sibling law's spring scale at that age, and its rate [1/s].
  [[nodiscard]] RUBBLE_HD double spring_scale(double age) const { return 1.0 - local * (1.0 - age / time); }
  [[nodiscard]] RUBBLE_HD double spring_rate() const { return local / time; }
  /// The age of a contact between i and j (the younger body's), or of i's with a wall.
  [[nodiscard]] RUBBLE_HD double age(std::size_t i, std::size_t j) const { return now - std::max(birth[i], birth[j]); }
  [[nodiscard]] RUBBLE_HD double age(std::size_t i) const { return now - birth[i]; }
  /// Whether a contact of that age is scaled by the global strength, and by what (and its rate).
  [[nodiscard]] RUBBLE_HD bool young(double age) const { return age < time; }
  [[nodiscard]] RUBBLE_HD double factor(double age) const { return 1.0 - global * (1.0 - age / time); }
  [[nodiscard]] RUBBLE_HD double factor_rate() const { return global / time; }
};

} // namespace rubble
