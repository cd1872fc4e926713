# mobman_identification: motion logs, excitation, estimation (depends on
# model only).

add_library(mobman_identification
  src/motion_log.cc
  src/base_parameters.cc
  src/least_squares.cc
  src/motor_electrics.cc
)
target_include_directories(mobman_identification PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(mobman_identification PUBLIC cxx_std_17)
target_link_libraries(mobman_identification
  PUBLIC mobman_model Eigen3::Eigen
  PRIVATE mobman_warnings)
