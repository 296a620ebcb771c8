# MPI tests (ctest label "mpi", only in a build with MPI): test_mpi_parallel runs under
# mpiexec on 1, 2, 3 and 4 ranks - the collectives of rubble::Comm and the RCB decomposition
# against one rank's (tests/mpi/test_mpi_parallel.cpp). A 2-core CI machine runs 3 and 4 ranks
# only with Open MPI's --oversubscribe (its ranks then yield when idle); Open MPI runs as root
# only when the two OMPI_ALLOW_RUN_AS_ROOT variables say so. One OpenMP thread a rank.
# find_package/include repeat tests/CMakeLists.txt so the block stands alone.
find_package(GTest REQUIRED)
add_executable(test_mpi_parallel test_mpi_parallel.cpp)
target_include_directories(test_mpi_parallel PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(test_mpi_parallel PRIVATE rubble_core GTest::gtest) # its own main
target_compile_options(test_mpi_parallel PRIVATE -Wall -Wextra)

execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE _mpiexec_version
  ERROR_VARIABLE _mpiexec_version)
set(_oversubscribe "")
if(_mpiexec_version MATCHES "Open MPI|OpenRTE")
  set(_oversubscribe --oversubscribe)
endif()
set(_mpi_env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
  ${RUBBLE_TEST_ENV})
foreach(n 1 2 3 4)
  add_test(NAME MpiParallel.ranks${n}
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n} ${_oversubscribe} ${MPIEXEC_PREFLAGS}
            $<TARGET_FILE:test_mpi_parallel> ${MPIEXEC_POSTFLAGS} --expect-ranks=${n})
  set_tests_properties(MpiParallel.ranks${n} PROPERTIES LABELS mpi TIMEOUT 60 PROCESSORS ${n}
    ENVIRONMENT "${_mpi_env}")
endforeach()
