# mobman_identification: motion logs, excitation, estimation (depends on
# model only).

add_library(mobman_identification
  src/motion_log.cc
  src/base_parameters.cc
  src/least_squares.cc
  src/motor_electrics.cc
  src/ceres_estimate.cc
  src/excitation.cc
  src/friction_model.cc
  src/log_conditioning.cc
  src/cross_validation.cc
)
target_include_directories(mobman_identification PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(mobman_identification PROPERTIES EXPORT_NAME identification)
target_compile_features(mobman_identification PUBLIC cxx_std_17)
find_package(Threads REQUIRED)
target_link_libraries(mobman_identification
  PUBLIC mobman_model Eigen3::Eigen
  PRIVATE Ceres::ceres Threads::Threads $<BUILD_INTERFACE:mobman_warnings>)
mobman_precompile(mobman_identification <Eigen/Core> <Eigen/QR> <Eigen/SVD> <Eigen/Eigenvalues>)

if(MOBMAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(mobman_identification_benchmark benchmark/identification_benchmark.cc)
  target_link_libraries(mobman_identification_benchmark PRIVATE mobman_identification
                        benchmark::benchmark mobman_warnings)
  target_compile_definitions(mobman_identification_benchmark PRIVATE
    MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}")
endif()
