# The mobman program: study drivers, output writing, plots. The commands are
# a library so the tests can reach their configuration types.
add_library(mobman_studies
  src/commands.cc
  src/output.cc
  src/plant_demo.cc
  src/model_inspect.cc
  src/accuracy.cc
  src/accuracy_command.cc
  src/accuracy_events.cc
  src/accuracy_report.cc
  src/accuracy_scenarios.cc
  src/yaml_config.cc
  src/uub.cc
  src/uub_command.cc
  src/uub_config.cc
  src/uub_report.cc
  src/uub_run.cc
  src/uub_replay.cc
  src/parallel.cc
  src/identify.cc
  src/identify_command.cc
  src/identify_report.cc
  src/excite.cc
  src/idloop.cc
  src/fuzzy_command.cc
  src/scenario.cc
  src/plan.cc
  src/navigation.cc
  src/navigation_run.cc
  src/paper_checks.cc
  src/navigate.cc
  src/navigate_report.cc
  src/envelope_json.cc
  src/replay.cc
  src/replay_page.cc
  src/trajectory_csv.cc
  src/view_command.cc
  src/sweep.cc
  src/sweep_aggregate.cc
  src/sweep_spec.cc
  ${CMAKE_CURRENT_BINARY_DIR}/provenance.cc)
# Installed as include/mobman/studies/, included as <mobman/studies/X.h>
# (the headers include each other by their names, which resolve next to the
# including header).
target_include_directories(mobman_studies PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(mobman_studies PROPERTIES EXPORT_NAME studies)
# The version and the git commit, regenerated at every build (the file is
# rewritten only when its text changes): config.json's version and commit.
add_custom_target(mobman_provenance
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/provenance.cc -DVERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/provenance.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/provenance.cc
  COMMENT "provenance: version ${PROJECT_VERSION} and the git commit"
  VERBATIM)
add_dependencies(mobman_studies mobman_provenance)
target_link_libraries(mobman_studies
  PUBLIC nlohmann_json::nlohmann_json mobman_model mobman_integrators mobman_control mobman_planning mobman_identification CLI11::CLI11
         yaml-cpp
  PRIVATE $<BUILD_INTERFACE:mobman_warnings>)
mobman_precompile(mobman_studies <CLI/CLI.hpp> <nlohmann/json.hpp> <yaml-cpp/yaml.h> <Simbody.h>
                  <Eigen/Core>)

add_executable(mobman src/main.cc)
target_link_libraries(mobman PRIVATE mobman_studies mobman_warnings)

if(MOBMAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(mobman_identify_benchmark benchmark/identify_benchmark.cc)
  target_link_libraries(mobman_identify_benchmark PRIVATE mobman_studies benchmark::benchmark
                        mobman_warnings)
  target_compile_definitions(mobman_identify_benchmark PRIVATE
    MOBMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_executable(mobman_limits_benchmark benchmark/limits_benchmark.cc)
  target_link_libraries(mobman_limits_benchmark PRIVATE mobman_studies benchmark::benchmark
                        mobman_warnings)
  target_compile_definitions(mobman_limits_benchmark PRIVATE
    MOBMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
