# mobman_control: the zero-order Sugeno fuzzy engine, MENN, the robust neuro-fuzzy arm and platform controllers
# with their current loops, the closed loop with the plant, the UUB bounds.

add_library(mobman_control
  src/menn.cc
  src/arm_controller.cc
  src/platform_controller.cc
  src/closed_loop.cc
  src/reference_shaper.cc
  src/operating_envelope.cc
  src/uub_bounds.cc
  src/uub_monitor.cc
  src/uub_verification.cc
  src/fuzzy.cc
)
target_include_directories(mobman_control PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(mobman_control PROPERTIES EXPORT_NAME control)
target_compile_features(mobman_control PUBLIC cxx_std_17)
target_link_libraries(mobman_control
  PUBLIC mobman_model mobman_integrators
  PRIVATE $<BUILD_INTERFACE:mobman_warnings>)
mobman_precompile(mobman_control <Eigen/Core> <Eigen/LU>)

if(MOBMAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(mobman_control_benchmark benchmark/fuzzy_benchmark.cc)
  target_link_libraries(mobman_control_benchmark PRIVATE mobman_control benchmark::benchmark
                        mobman_warnings)
endif()
