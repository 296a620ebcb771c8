# Test suite. Two executables, one per label:
#   rubble_unit_tests          (ctest label "unit")          - tests/unit
#   rubble_verification_tests  (ctest label "verification")  - tests/verification
# and, in a build with MPI, test_mpi_parallel under mpiexec (label "mpi") - tests/mpi.
# Every GoogleTest case becomes one ctest test (gtest_discover_tests), so `ctest -j2`
# spreads them over the cores. Both executables start every test at one OpenMP thread
# (test_environment.cpp), so two tests running side by side do not oversubscribe a 2-core CI
# machine; the tests whose result could depend on the thread count run at 1 and 2 threads
# themselves. OMP_WAIT_POLICY=PASSIVE lets idle threads sleep instead of spinning, which
# keeps the 2-thread tests fast when ctest runs another test beside them.
find_package(GTest REQUIRED)
include(GoogleTest)

# Reference particle bed read by the xyz reader test. A checkout with shared/ uses its own
# copy; otherwise the workstation path. The test skips (with a message) if the file is absent.
if(EXISTS "${PROJECT_SOURCE_DIR}/shared/bench/beds/bed_10k.xyz.gz")
  set(_bed "${PROJECT_SOURCE_DIR}/shared/bench/beds/bed_10k.xyz.gz")
else()
  set(_bed "/work/shared/bench/beds/bed_10k.xyz.gz")
endif()
set(RUBBLE_TEST_BED_10K "${_bed}" CACHE FILEPATH "bed_10k.xyz.gz used by the xyz reader test")

set(RUBBLE_TEST_ENV "OMP_WAIT_POLICY=PASSIVE")

add_subdirectory(unit)
add_subdirectory(verification)
add_subdirectory(regression)
if(RUBBLE_ENABLE_MPI)
  add_subdirectory(mpi)
endif()
