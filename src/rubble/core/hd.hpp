#pragma once
/// \file
/// Host/device annotation. Contact laws and small math helpers carry RUBBLE_HD so the
/// same header can be compiled into the OpenMP loop and, later, into a CUDA kernel.
#if defined(__CUDACC__)
#define RUBBLE_HD __host__ __device__ __forceinline__
#elif defined(__GNUC__)
// forced as on the device: a composed contact law is a chain of small calls that must fold
// into the force loop (left to GCC's heuristics, the law's slots stayed calls in the large
// loop and it ran 20-25 % slower)
#define RUBBLE_HD inline __attribute__((always_inline))
#else
#define RUBBLE_HD inline
#endif
