# mobman_model: robot description, Simbody plant with DC-motor electrics,
# parametric (scalar-templated) rigid-body model, queries.

add_library(mobman_model
  src/robot_description.cc
  src/plant.cc
  src/plant_forces.cc
  src/parametric_model.cc
  src/support_polygon.cc
  src/nominal_model.cc
  src/input_limits.cc
)
target_include_directories(mobman_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(mobman_model PUBLIC cxx_std_17)
target_link_libraries(mobman_model
  PUBLIC mobman_simbody Eigen3::Eigen
  PRIVATE mobman_urdfdom yaml-cpp mobman_warnings)
target_compile_definitions(mobman_model PRIVATE MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}")
mobman_precompile(mobman_model <Simbody.h> <Eigen/Core> <Eigen/Geometry> <yaml-cpp/yaml.h>)

if(MOBMAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(mobman_model_benchmark benchmark/model_benchmark.cc)
  target_link_libraries(mobman_model_benchmark PRIVATE mobman_model benchmark::benchmark mobman_warnings)
  target_compile_definitions(mobman_model_benchmark PRIVATE
    MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}")
endif()
