add_executable(rubble main.cpp demo.cpp bench_cmd.cpp run_cmd.cpp check_cmd.cpp study_cmd.cpp)
target_link_libraries(rubble PRIVATE rubble_core CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(rubble PRIVATE RUBBLE_VERSION="${PROJECT_VERSION}"
                                          RUBBLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}") # bench finds shared/
target_compile_options(rubble PRIVATE -Wall -Wextra)
# the plotting script lives next to the program so `rubble run` finds it
configure_file(${PROJECT_SOURCE_DIR}/scripts/plot_run.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/rubble_plot.py COPYONLY)
configure_file(${PROJECT_SOURCE_DIR}/scripts/study_report.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/rubble_study_report.py COPYONLY)
configure_file(${PROJECT_SOURCE_DIR}/scripts/calibration_plot.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/rubble_calibration_plot.py COPYONLY)
