#pragma once
/// \file
/// Point sets for the tests of the domain decomposition (tests/unit/test_parallel.cpp and the
/// MPI tests): reproducible, from counter-based random numbers.
#include <cstdint>
#include <vector>

#include "rubble/core/random.hpp"
#include "rubble/core/vec3.hpp"

namespace rubble::test {

/// n points uniform in [0, 2) x [0, 1) x [0, 0.5) (distinct extents, so the first cuts are
/// along x, then the axes alternate).
inline std::vector<Vec3> random_points(std::size_t n, std::uint64_t seed) {
  const CounterRng rng(seed, 1);
  std::vector<Vec3> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    double u[4];
    rng.uniform4(i, u);
    p[i] = {2.0 * u[0], u[1], 0.5 * u[2]};
  }
  return p;
}

/// Weights in [0.5, 1.5) and, at every 200th point, a heavy one of 10.
inline std::vector<double> random_weights(std::size_t n, std::uint64_t seed) {
  const CounterRng rng(seed, 2);
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = i % 200 == 7 ? 10.0 : 0.5 + rng.uniform(i);
  return w;
}

} // namespace rubble::test
