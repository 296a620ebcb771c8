# End-to-end tests (ctest label "regression"): they run the real `rubble` program on scenario
# files in temporary folders and check what it writes - restart exactness, checkpoint
# refusal, signals, mass balance, every shipped example, `rubble check` and `rubble psd`, and
# the VTK output read back with VTK's own reader (/usr/bin/python3 with python3-vtk9).
# Each rubble run is given --threads 1, so ctest -j2 keeps a 2-core machine at two runs.
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(test_regression
  test_restart.cpp
  test_mass_balance.cpp
  test_examples.cpp
  test_psd_cli.cpp
  test_bench_cli.cpp
  test_vtk_output.cpp
  test_breakage_run.cpp
  test_breakage_mass.cpp
  test_machine_run.cpp
  test_replicates.cpp
  test_study.cpp
  test_calibration.cpp
  test_bad_inputs.cpp
  test_affinity.cpp
)
target_link_libraries(test_regression PRIVATE rubble_core GTest::gtest_main)
target_compile_options(test_regression PRIVATE -Wall -Wextra)
target_compile_definitions(test_regression PRIVATE
  RUBBLE_EXE="$<TARGET_FILE:rubble>"
  RUBBLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_regression rubble)
gtest_discover_tests(test_regression
  DISCOVERY_TIMEOUT 60
  NO_PRETTY_VALUES # test names without the "# GetParam() = ..." suffix
  PROPERTIES LABELS regression ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE" TIMEOUT 300)

# The study report (scripts/study_report.py) on a synthetic study folder with known numbers:
# Table 7 means and spreads, the section 3.3 stabilisation time, relative mass, kWh/t.
add_test(NAME StudyReport.SyntheticStudy COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/regression/test_study_report.py)
set_tests_properties(StudyReport.SyntheticStudy PROPERTIES LABELS regression TIMEOUT 120)
