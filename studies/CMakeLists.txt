# The mobman program: study drivers, output writing, plots.
add_library(mobman_studies_io
  src/output.cc)
target_include_directories(mobman_studies_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mobman_studies_io PUBLIC nlohmann_json::nlohmann_json mobman_model PRIVATE mobman_warnings)

add_executable(mobman
  src/main.cc
  src/plant_demo.cc
  src/model_inspect.cc)
target_link_libraries(mobman PRIVATE mobman_model mobman_studies_io CLI11::CLI11 mobman_warnings)
target_compile_definitions(mobman PRIVATE MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}"
  MOBMAN_VERSION="${PROJECT_VERSION}")
