# mobman_integrators: CVODE on Simbody systems.
#
# libmobman_cvode.so wraps the static SUNDIALS libraries and exports only
# mobman::cvode (ENVIRONMENT pitfalls 2-3: Simbody's private copy of old
# SUNDIALS N_V* symbols would otherwise bind in place of the real ones).
find_library(SUNDIALS_CVODE_A NAMES libsundials_cvode.a REQUIRED)
find_library(SUNDIALS_NVECSERIAL_A NAMES libsundials_nvecserial.a REQUIRED)
find_library(SUNDIALS_SUNMATRIXDENSE_A NAMES libsundials_sunmatrixdense.a REQUIRED)
find_library(SUNDIALS_SUNLINSOLDENSE_A NAMES libsundials_sunlinsoldense.a REQUIRED)

add_library(mobman_cvode SHARED src/cvode_core.cc)
target_include_directories(mobman_cvode PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(mobman_cvode PUBLIC cxx_std_17)
# The error taxonomy's header (header only, model/include/mobman/model/errors.h).
target_include_directories(mobman_cvode PRIVATE ${PROJECT_SOURCE_DIR}/model/include)
set_target_properties(mobman_cvode PROPERTIES CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON
                      EXPORT_NAME cvode)
target_link_libraries(mobman_cvode PRIVATE $<BUILD_INTERFACE:mobman_warnings> Eigen3::Eigen
  -Wl,--start-group ${SUNDIALS_CVODE_A} ${SUNDIALS_SUNLINSOLDENSE_A}
  ${SUNDIALS_SUNMATRIXDENSE_A} ${SUNDIALS_NVECSERIAL_A} -Wl,--end-group m)
target_link_options(mobman_cvode PRIVATE -Wl,--exclude-libs,ALL -Wl,-Bsymbolic)

add_library(mobman_integrators src/simbody_cvode.cc src/integrator.cc src/trajectory.cc
  src/work_precision.cc)
target_include_directories(mobman_integrators PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(mobman_integrators PROPERTIES EXPORT_NAME integrators)
target_link_libraries(mobman_integrators PUBLIC mobman_cvode mobman_model PRIVATE $<BUILD_INTERFACE:mobman_warnings>)
mobman_precompile(mobman_integrators <Simbody.h> <Eigen/Core>)

if(MOBMAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(mobman_integrators_benchmark benchmark/integrators_benchmark.cc)
  target_link_libraries(mobman_integrators_benchmark PRIVATE mobman_integrators benchmark::benchmark mobman_warnings)
  target_compile_definitions(mobman_integrators_benchmark PRIVATE MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}")
endif()
