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
add_test(NAME MpiBadUse.study_on_two_ranks
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit2.sh "`rubble run` and `rubble bench` are distributed"
          ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${_oversubscribe} ${MPIEXEC_PREFLAGS}
          $<TARGET_FILE:rubble> study ${PROJECT_SOURCE_DIR}/studies/doroszuk-krol-2022/study.yaml --profile quick
          --out ${CMAKE_CURRENT_BINARY_DIR}/two-ranks-study)
# a checkpoint of another scenario, on 2 ranks: every rank refuses it alike
add_test(NAME MpiBadUse.checkpoint_of_another_scenario
  COMMAND bash -c "set -e; '$<TARGET_FILE:rubble>' run '${PROJECT_SOURCE_DIR}/examples/hopper-discharge.yaml' --quiet \
    --set time.end=0.002 --set output.vtk=false --set output.plots=false --out '${CMAKE_CURRENT_BINARY_DIR}/ckpt-hopper'; \
    exec bash '${CMAKE_CURRENT_SOURCE_DIR}/expect_exit2.sh' 'checkpoint was written by a different scenario' \
    '${MPIEXEC_EXECUTABLE}' ${MPIEXEC_NUMPROC_FLAG} 2 ${_oversubscribe} ${MPIEXEC_PREFLAGS} '$<TARGET_FILE:rubble>' run \
    '${PROJECT_SOURCE_DIR}/examples/settling-box.yaml' --restart '${CMAKE_CURRENT_BINARY_DIR}/ckpt-hopper/checkpoint.rbk' \
    --out '${CMAKE_CURRENT_BINARY_DIR}/ckpt-refused'")
# a one-process checkpoint without exact sums, continued under mpirun (which has them): refused
# with the way out, by `run` and by `check` alike
add_test(NAME MpiBadUse.checkpoint_without_exact_sums
  COMMAND bash -c "set -e; '$<TARGET_FILE:rubble>' run '${PROJECT_SOURCE_DIR}/examples/settling-box.yaml' --quiet \
    --set time.end=0.002 --set output.vtk=false --set output.plots=false --out '${CMAKE_CURRENT_BINARY_DIR}/ckpt-double'; \
    for cmd in 'run --out ${CMAKE_CURRENT_BINARY_DIR}/ckpt-double-refused' check; do \
      bash '${CMAKE_CURRENT_SOURCE_DIR}/expect_exit2.sh' \
      'the checkpoint was written without exact sums, so it continues on one process' \
      '${MPIEXEC_EXECUTABLE}' ${MPIEXEC_NUMPROC_FLAG} 2 ${_oversubscribe} ${MPIEXEC_PREFLAGS} '$<TARGET_FILE:rubble>' \$cmd \
      '${PROJECT_SOURCE_DIR}/examples/settling-box.yaml' --restart '${CMAKE_CURRENT_BINARY_DIR}/ckpt-double/checkpoint.rbk'; \
      done")
foreach(t more_ranks_than_particles study_on_two_ranks checkpoint_of_another_scenario checkpoint_without_exact_sums)
  set_tests_properties(MpiBadUse.${t} PROPERTIES LABELS mpi TIMEOUT 60 PROCESSORS 2 ENVIRONMENT "${_mpi_env}")
endforeach()

# Whole scenarios under `rubble run` on R ranks against one process with exact sums, bit for
# bit, and a run saved on one rank count and continued on another (tests/mpi/scenario_ranks.sh):
# the settling box (a feeder), the hopper (a feeder and a sink through the slot), the hammer
# crusher with Tavares breakage (a feeder, hinged hammers, fragments, fines), and the inclined
# plane (a calibration stand: a tilting plate, a measurement that ends the run).
add_test(NAME MpiScenario.settling_box
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scenario_ranks.sh $<TARGET_FILE:rubble> ${MPIEXEC_EXECUTABLE}
          "${_oversubscribe} ${MPIEXEC_PREFLAGS}" ${PROJECT_SOURCE_DIR}/examples/settling-box.yaml 0.2 0.1 "1 2 3 4" 2:3)
add_test(NAME MpiScenario.hopper
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scenario_ranks.sh $<TARGET_FILE:rubble> ${MPIEXEC_EXECUTABLE}
          "${_oversubscribe} ${MPIEXEC_PREFLAGS}" ${PROJECT_SOURCE_DIR}/examples/hopper-discharge.yaml 0.4 0.2 "2 3 4" 2:0)
add_test(NAME MpiScenario.hammer_crusher
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scenario_ranks.sh $<TARGET_FILE:rubble> ${MPIEXEC_EXECUTABLE}
          "${_oversubscribe} ${MPIEXEC_PREFLAGS}" ${PROJECT_SOURCE_DIR}/examples/machines/hammer-crusher.yaml 0.36 0.2
          "1 2 3 4 2x2" 4:2 --set breakage.log=true)
# a calibration stand: the inclined plane's onset measurement (every rank's particles, gathered)
add_test(NAME MpiScenario.inclined_plane
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scenario_ranks.sh $<TARGET_FILE:rubble> ${MPIEXEC_EXECUTABLE}
          "${_oversubscribe} ${MPIEXEC_PREFLAGS}" ${PROJECT_SOURCE_DIR}/studies/calibration/inclined-plane.yaml 3 1.5
          "2 3" 2:0)
foreach(t settling_box hopper hammer_crusher inclined_plane)
  set_tests_properties(MpiScenario.${t} PROPERTIES LABELS mpi TIMEOUT 600 PROCESSORS 2 ENVIRONMENT "${_mpi_env}")
endforeach()

# `rubble check` under mpirun: the distributed set-up on every rank, one report (rank 0's) with
# the cost on the ranks
add_test(NAME MpiCheck.ReportsOnceWithTheRanks
  COMMAND bash -c "out=$('${MPIEXEC_EXECUTABLE}' ${MPIEXEC_NUMPROC_FLAG} 2 ${_oversubscribe} ${MPIEXEC_PREFLAGS} \
    '$<TARGET_FILE:rubble>' check '${PROJECT_SOURCE_DIR}/examples/hopper-discharge.yaml') || exit 1; echo \"$out\"; \
    [ $(grep -c 'is valid' <<< \"$out\") = 1 ] && grep -q 'on 2 ranks: about' <<< \"$out\"")
set_tests_properties(MpiCheck.ReportsOnceWithTheRanks PROPERTIES LABELS mpi TIMEOUT 120 PROCESSORS 2
  ENVIRONMENT "${_mpi_env}")

# `rubble study --ranks 2`: the paper's study (quick profile) with every run on 2 MPI ranks;
# every run completes and records 2 ranks, and the study records its ranks per run
add_test(NAME MpiStudy.QuickProfileWithEachRunOnTwoRanks
  COMMAND bash -c "set -e; out='${CMAKE_CURRENT_BINARY_DIR}/study-ranks2'; rm -rf \"$out\"; \\
    '$<TARGET_FILE:rubble>' study '${PROJECT_SOURCE_DIR}/studies/doroszuk-krol-2022/study.yaml' --profile quick \\
      --cores 2 --ranks 2 --out \"$out\" --quiet; \\
    /usr/bin/python3 - \"$out\" <<'PY'
import glob, json, sys
out = sys.argv[1]
st = json.load(open(out + '/study.json'))
assert st['ranks_per_run'] == 2, st['ranks_per_run']
runs = glob.glob(out + '/runs/*/summary.json')
assert len(runs) >= 5, runs
for f in runs:
    s = json.load(open(f))
    assert s['ranks'] == 2 and s['completed'], (f, s['ranks'], s['completed'])
print(len(runs), 'runs on 2 ranks each, all completed')
PY")
set_tests_properties(MpiStudy.QuickProfileWithEachRunOnTwoRanks PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
  ENVIRONMENT "${_mpi_env}")
add_test(NAME MpiBadUse.study_ranks_without_mpiexec
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit2.sh "no mpiexec on PATH"
          /usr/bin/env PATH=/nonexistent $<TARGET_FILE:rubble> study
          ${PROJECT_SOURCE_DIR}/studies/doroszuk-krol-2022/study.yaml --profile quick --ranks 2
          --out ${CMAKE_CURRENT_BINARY_DIR}/study-no-mpiexec)
set_tests_properties(MpiBadUse.study_ranks_without_mpiexec PROPERTIES LABELS mpi TIMEOUT 60)
