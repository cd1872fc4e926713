# mobman_planning: scene and sensing, the PRM roadmap in the Reeds-Shepp
# metric (OMPL), the fuzzy elastic band of the platform, the arm's reactive
# planner, the cooperative planner and the dynamic-window baseline.

# OMPL's config gives no target and names Boost -dev libraries in
# OMPL_LIBRARIES (ENVIRONMENT pitfall 4): link the one libompl.so.
find_package(ompl REQUIRED)
find_library(MOBMAN_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS} REQUIRED)

add_library(mobman_planning
  src/geometry.cc
  src/scene.cc
  src/reeds_shepp.cc
  src/roadmap.cc
  src/elastic_band.cc
  src/local_planner.cc
  src/navigator.cc
  src/navigation_supervisor.cc
  src/arm_planner.cc
  src/arm_clearance.cc
  src/cooperative.cc
  src/multibody_stability.cc
)
target_include_directories(mobman_planning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(mobman_planning PROPERTIES EXPORT_NAME planning)
target_include_directories(mobman_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_compile_features(mobman_planning PUBLIC cxx_std_17)
target_link_libraries(mobman_planning
  PUBLIC mobman_control Eigen3::Eigen
  PRIVATE ${MOBMAN_OMPL_LIBRARY} nlohmann_json::nlohmann_json $<BUILD_INTERFACE:mobman_warnings>)
mobman_precompile(mobman_planning <Eigen/Core>)

if(MOBMAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(mobman_planning_benchmark benchmark/planning_benchmark.cc)
  target_link_libraries(mobman_planning_benchmark PRIVATE mobman_planning benchmark::benchmark
                        mobman_warnings)
  target_compile_definitions(mobman_planning_benchmark PRIVATE
    MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}")
endif()
