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

# The engine on R ranks against one process, bit for bit (tests/mpi/bitwise_ranks.sh): a bed
# of two sizes that starts packed and spreads (thousands of migrants), and a turning drum mesh
# with rolling springs that migrate.
foreach(case bed drum)
  add_test(NAME MpiBitwise.${case}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bitwise_ranks.sh $<TARGET_FILE:rubble> ${MPIEXEC_EXECUTABLE}
            "${_oversubscribe} ${MPIEXEC_PREFLAGS}" ${case} 1 2 3 4)
  set_tests_properties(MpiBitwise.${case} PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
    ENVIRONMENT "${_mpi_env}")
endforeach()
# Bad use: more ranks than particles to split, and a scenario run under several ranks: exit 2
# with a message on every rank.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/three.xyz
  "# id x y z radius (SI, metres); box 0 0.01 0 0.01 0 0.01\n1 0.002 0.002 0.002 0.001\n"
  "2 0.006 0.002 0.002 0.001\n3 0.002 0.006 0.002 0.001\n")
add_test(NAME MpiBadUse.more_ranks_than_particles
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit2.sh "more ranks than the domain can be split into"
          ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 4 ${_oversubscribe} ${MPIEXEC_PREFLAGS}
          $<TARGET_FILE:rubble> bench bed ${CMAKE_CURRENT_BINARY_DIR}/three.xyz --steps 5)
add_test(NAME MpiBadUse.scenario_on_two_ranks
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit2.sh "only `rubble bench` is distributed"
          ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${_oversubscribe} ${MPIEXEC_PREFLAGS}
          $<TARGET_FILE:rubble> run ${PROJECT_SOURCE_DIR}/examples/settling-box.yaml
          --out ${CMAKE_CURRENT_BINARY_DIR}/two-ranks-run --set time.end=0.001)
foreach(t more_ranks_than_particles scenario_on_two_ranks)
  set_tests_properties(MpiBadUse.${t} PROPERTIES LABELS mpi TIMEOUT 60 PROCESSORS 2 ENVIRONMENT "${_mpi_env}")
endforeach()
