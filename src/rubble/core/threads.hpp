#pragma once
/// \file
/// The OpenMP team, in one place: the calls that differ with and without OpenMP (a build
/// without it runs one thread, and these answer as one thread would).
#include <cstddef>

#ifdef RUBBLE_HAVE_OPENMP
#include <omp.h>
#endif

namespace rubble::threads {

/// This thread's number in the current parallel region's team (0 outside one, or without OpenMP).
inline std::size_t index() {
#ifdef RUBBLE_HAVE_OPENMP
  return static_cast<std::size_t>(omp_get_thread_num());
#else
  return 0;
#endif
}

/// The most threads that the next parallel region will have (1 without OpenMP).
inline std::size_t team_size() {
#ifdef RUBBLE_HAVE_OPENMP
  return static_cast<std::size_t>(omp_get_max_threads());
#else
  return 1;
#endif
}

/// Sets the team size of the parallel regions that follow (n >= 1; ignored without OpenMP).
inline void set_team_size(int n) {
#ifdef RUBBLE_HAVE_OPENMP
  if (n > 0) omp_set_num_threads(n);
#else
  (void)n;
#endif
}

} // namespace rubble::threads
