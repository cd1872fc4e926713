# mobman_model: robot description, Simbody plant with DC-motor electrics,
# parametric (scalar-templated) rigid-body model, queries.

# libmobman_data.so: where the shipped data is, found relative to this
# library's own file (a shared library so that it is the installed prefix's
# file, not the program's, that dladdr names; model/src/data_directory.cc).
file(RELATIVE_PATH MOBMAN_DATA_FROM_LIBDIR "/${CMAKE_INSTALL_LIBDIR}" "/${MOBMAN_INSTALL_DATADIR}")
add_library(mobman_data SHARED src/data_directory.cc)
target_include_directories(mobman_data PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(mobman_data PUBLIC cxx_std_17)
target_compile_definitions(mobman_data PRIVATE MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}"
  MOBMAN_DATA_FROM_LIBDIR="${MOBMAN_DATA_FROM_LIBDIR}")
target_link_libraries(mobman_data PRIVATE $<BUILD_INTERFACE:mobman_warnings>)
set_target_properties(mobman_data PROPERTIES EXPORT_NAME data OUTPUT_NAME mobman_data)

add_library(mobman_model
  src/robot_description.cc
  src/plant.cc
  src/plant_forces.cc
  src/plant_switching.cc
  src/parametric_model.cc
  src/support_polygon.cc
  src/nominal_model.cc
  src/input_limits.cc
  src/format.cc
  src/model_file.cc
  src/atomic_file.cc
  src/interrupt.cc
)
target_include_directories(mobman_model PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(mobman_model PUBLIC cxx_std_17)
target_link_libraries(mobman_model
  PUBLIC mobman_simbody Eigen3::Eigen mobman_data
  PRIVATE mobman_urdfdom yaml-cpp $<BUILD_INTERFACE:mobman_warnings>)
set_target_properties(mobman_model PROPERTIES EXPORT_NAME model)
mobman_precompile(mobman_model <Simbody.h> <Eigen/Core> <Eigen/Geometry> <yaml-cpp/yaml.h>)

if(MOBMAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(mobman_model_benchmark benchmark/model_benchmark.cc)
  target_link_libraries(mobman_model_benchmark PRIVATE mobman_model benchmark::benchmark mobman_warnings)
  target_compile_definitions(mobman_model_benchmark PRIVATE
    MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}")
endif()
