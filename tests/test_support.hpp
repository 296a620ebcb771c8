#pragma once
/// \file
/// Small helpers shared by the unit and verification tests.
#include <cmath>
#include <ostream>
#include <numbers>
#include <string>

#include "rubble/core/threads.hpp"
#include "rubble/materials/material.hpp"
#include "rubble/sim/simulation.hpp"

namespace rubble {
/// Lets GoogleTest print vectors in failure messages.
inline void PrintTo(const Vec3& v, std::ostream* os) { *os << "(" << v.x << ", " << v.y << ", " << v.z << ")"; }
} // namespace rubble

namespace rubble::test {

/// Sets the OpenMP thread count for the lifetime of the object, restoring it afterwards.
/// Without OpenMP it does nothing (the code then runs serially whatever is asked).
class ScopedThreads {
public:
  explicit ScopedThreads(int n) : old_(static_cast<int>(threads::team_size())) { threads::set_team_size(n); }
  ~ScopedThreads() { threads::set_team_size(old_); }
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

private:
  int old_;
};

/// A table with one material `name` that interacts with itself with {e, mu_s, mu_r}.
inline MaterialTable one_material(const std::string& name, double E, double nu, double rho, double e,
                                  double mu_s = 0.0, double mu_r = 0.0) {
  MaterialTable t;
  t.add({name, E, nu, rho});
  t.set_pair(name, name, {e, mu_s, mu_r});
  return t;
}

/// Mass of a sphere.
inline double sphere_mass(double rho, double r) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

/// Hertz effective modulus E* of two materials, computed here from the definition and not
/// through the library.
inline double hertz_e_star(double E1, double nu1, double E2, double nu2) {
  return 1.0 / ((1.0 - nu1 * nu1) / E1 + (1.0 - nu2 * nu2) / E2);
}

/// Relative error |a - b| / |b|.
inline double rel_err(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

/// Current index of the particle with id `id` (indices change when the store is sorted).
inline Index index_of(const ParticleStore& ps, ParticleId id) {
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.id()[i] == id) return static_cast<Index>(i);
  return static_cast<Index>(-1);
}

} // namespace rubble::test
