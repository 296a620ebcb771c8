add_library(rubble_core STATIC
  rubble/analysis/size_distribution.cpp
  rubble/analysis/stabilisation.cpp
  rubble/materials/material.cpp
  rubble/particles/particle_store.cpp
  rubble/neighbor/neighbor_list.cpp
  rubble/sim/simulation.cpp
  rubble/sim/forces.cpp
  rubble/sim/distributed.cpp
  rubble/io/xyz_reader.cpp
  rubble/io/progress.cpp
  rubble/io/vtk_writer.cpp
  rubble/core/units.cpp
  rubble/io/yaml_node.cpp
  rubble/io/scenario.cpp
  rubble/io/scenario_machine.cpp
  rubble/io/atomic_file.cpp
  rubble/feed/feeder.cpp
  rubble/study/scenario_run.cpp
  rubble/breakage/tavares.cpp
  rubble/breakage/breakage_model.cpp
  rubble/breakage/fines_ledger.cpp
  rubble/analysis/measurements.cpp
  rubble/geometry/stl.cpp
  rubble/geometry/motion.cpp
  rubble/neighbor/wall_index.cpp
  rubble/sim/parts.cpp
  rubble/study/machine.cpp
  rubble/study/study.cpp
  rubble/study/process.cpp
  rubble/study/calibrate.cpp
  rubble/study/quadratic_fit.cpp
  rubble/geometry/obj.cpp
  rubble/geometry/generators.cpp
  rubble/geometry/generator_table.cpp
  rubble/geometry/mass_properties.cpp
  rubble/parallel/comm.cpp
  rubble/parallel/rcb.cpp
)
target_include_directories(rubble_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR})
target_link_libraries(rubble_core PUBLIC fmt::fmt yaml-cpp Boost::headers PRIVATE ZLIB::ZLIB
  tinyobjloader::tinyobjloader_double # OBJ import, double coordinates (TINYOBJLOADER_USE_DOUBLE)
  NLopt::nlopt) # rubble calibrate: BOBYQA, Nelder-Mead, COBYLA
# -fno-math-errno: sqrt compiles to one instruction (no errno branch); rubble never reads errno
# after math calls. No -ffast-math: results must not depend on reassociation.
target_compile_options(rubble_core PRIVATE -Wall -Wextra -Wpedantic -fno-math-errno)
if(RUBBLE_ENABLE_OPENMP)
  target_link_libraries(rubble_core PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(rubble_core PUBLIC RUBBLE_HAVE_OPENMP=1)
else()
  # the pragmas stay in the code; without OpenMP they are ignored
  target_compile_options(rubble_core PRIVATE -Wno-unknown-pragmas)
endif()
if(RUBBLE_ENABLE_MPI)
  # everything that links rubble_core sees RUBBLE_HAVE_MPI and MPI's headers; code that
  # calls MPI does so under #ifdef RUBBLE_HAVE_MPI (the build without MPI keeps working)
  target_link_libraries(rubble_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(rubble_core PUBLIC RUBBLE_HAVE_MPI=1)
endif()
