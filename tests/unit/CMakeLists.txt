add_executable(rubble_unit_tests
  test_materials.cpp
  test_contact_law.cpp
  test_particle_store.cpp
  test_neighbor_list.cpp
  test_xyz_reader.cpp
  test_simulation.cpp
  test_exact_sums.cpp
  test_stl.cpp
  test_motion.cpp
  test_quadratic_fit.cpp
  test_thread_governor.cpp
  test_parallel.cpp
  ../test_environment.cpp
)
target_include_directories(rubble_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(rubble_unit_tests PRIVATE rubble_core GTest::gtest_main ZLIB::ZLIB)
target_compile_options(rubble_unit_tests PRIVATE -Wall -Wextra)
target_compile_definitions(rubble_unit_tests PRIVATE
  RUBBLE_TEST_BED_10K="${RUBBLE_TEST_BED_10K}")
gtest_discover_tests(rubble_unit_tests
  DISCOVERY_TIMEOUT 60
  NO_PRETTY_VALUES # test names without the "# GetParam() = ..." suffix
  PROPERTIES LABELS unit ENVIRONMENT "${RUBBLE_TEST_ENV}" TIMEOUT 120)

# VTK writer: its own executable, because it reads the files back with VTK's reader through
# /usr/bin/python3 (python3-vtk9, from scripts/install-deps.sh); it fails when that is missing.
# Self-contained (GTest found again, no OMP_NUM_THREADS: the writer is single-threaded).
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(test_vtk test_vtk.cpp)
target_link_libraries(test_vtk PRIVATE rubble_core GTest::gtest_main)
target_compile_options(test_vtk PRIVATE -Wall -Wextra)
gtest_discover_tests(test_vtk
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit TIMEOUT 120)

# Analysis (size distributions, fragmentation, stabilisation): its own executable, serial, no
# data files. find_package/include repeat tests/CMakeLists.txt so the block stands alone.
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(test_analysis test_analysis.cpp)
target_link_libraries(test_analysis PRIVATE rubble_core GTest::gtest_main)
target_compile_options(test_analysis PRIVATE -Wall -Wextra)
gtest_discover_tests(test_analysis
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 120)

# Machine geometry: generators and their parameter table, mass properties, OBJ import, STL
# export, the scenario's `generator` geometry. Its own executable, serial; it reads
# docs/scenario.md (the generator table there must match the code), so it gets the source
# folder. find_package/include repeat tests/CMakeLists.txt so the block stands alone.
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(test_generators test_generators.cpp)
target_link_libraries(test_generators PRIVATE rubble_core GTest::gtest_main)
target_compile_options(test_generators PRIVATE -Wall -Wextra)
target_compile_definitions(test_generators PRIVATE RUBBLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_generators
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 120)

# Units and scenario validation: each its own executable, serial. test_scenario compares the
# shipped material library (materials/kghm-copper-ore.yaml) with the built-in one, so it gets
# the source folder. find_package/include repeat tests/CMakeLists.txt so the block stands alone.
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(test_units test_units.cpp)
target_link_libraries(test_units PRIVATE rubble_core GTest::gtest_main)
target_compile_options(test_units PRIVATE -Wall -Wextra)
gtest_discover_tests(test_units
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 120)
add_executable(test_scenario test_scenario.cpp)
target_link_libraries(test_scenario PRIVATE rubble_core GTest::gtest_main)
target_compile_options(test_scenario PRIVATE -Wall -Wextra)
target_compile_definitions(test_scenario PRIVATE RUBBLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_scenario
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 120)

# Tavares breakage model mathematics (src/rubble/breakage/tavares.*): its own executable,
# serial, no data files; Boost.Math headers (libboost-math-dev) come with rubble_core.
# find_package/include repeat tests/CMakeLists.txt so the block stands alone.
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(test_tavares test_tavares.cpp)
target_link_libraries(test_tavares PRIVATE rubble_core GTest::gtest_main)
target_compile_options(test_tavares PRIVATE -Wall -Wextra)
gtest_discover_tests(test_tavares
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 120)

# The fines ledger (src/rubble/breakage/fines_ledger.*): the PSD of the mass below the cut.
add_executable(test_fines_ledger test_fines_ledger.cpp)
target_link_libraries(test_fines_ledger PRIVATE rubble_core GTest::gtest_main)
target_compile_options(test_fines_ledger PRIVATE -Wall -Wextra)
gtest_discover_tests(test_fines_ledger
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 120)
