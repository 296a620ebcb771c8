#pragma once
/// \file
/// The OpenMP team, in one place: the calls that differ with and without OpenMP (a build
/// without it runs one thread, and these answer as one thread would).
#include <cstddef>

#ifdef RUBBLE_HAVE_OPENMP
#include <omp.h>
#endif
#if defined(__linux__)
#include <sched.h>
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

/// Gives the calling (initial) thread back every CPU of the OpenMP places, before the program
/// replaces itself with exec. With OMP_PROC_BIND set (true, spread, close), GCC's OpenMP
/// binds the initial thread to the first place as the library loads; an exec keeps that
/// one-place mask, and the new image then builds its places from it: one CPU for every
/// thread (the 20k drum at "--threads 2" ran at the speed of one thread). The places are
/// built from the mask the process was started with, so their union is that mask: a
/// `taskset` or a launcher's binding stays as it was. Returns whether the mask was changed.
inline bool widen_to_all_places() {
#if defined(RUBBLE_HAVE_OPENMP) && defined(__linux__)
  if (omp_get_proc_bind() == omp_proc_bind_false) return false;
  const int places = omp_get_num_places();
  if (places <= 1) return false;
  cpu_set_t all;
  CPU_ZERO(&all);
  int ids[CPU_SETSIZE];
  for (int p = 0; p < places; ++p) {
    const int n = omp_get_place_num_procs(p);
    if (n <= 0 || n > CPU_SETSIZE) continue;
    omp_get_place_proc_ids(p, ids);
    for (int q = 0; q < n; ++q)
      if (ids[q] >= 0 && ids[q] < CPU_SETSIZE) CPU_SET(ids[q], &all);
  }
  return CPU_COUNT(&all) > 0 && sched_setaffinity(0, sizeof all, &all) == 0;
#else
  return false;
#endif
}

} // namespace rubble::threads
