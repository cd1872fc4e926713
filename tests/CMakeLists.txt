# GoogleTest suites, mirroring the source folders.
include(GoogleTest)

add_library(mobman_test_support INTERFACE)
target_include_directories(mobman_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mobman_test_support INTERFACE
  MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}"
  MOBMAN_BINARY="$<TARGET_FILE:mobman>"
  MOBMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One precompiled header for every test program (GoogleTest, GoogleMock and
# the heavy headers most tests include): built with model_test, reused by
# the others, whose compile options are the same.
function(mobman_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mobman_model mobman_test_support
                        GTest::gtest GTest::gmock GTest::gtest_main mobman_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  if(MOBMAN_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    if(name STREQUAL "model_test")
      target_precompile_headers(model_test PRIVATE <gtest/gtest.h> <gmock/gmock.h> <Simbody.h>
                                <Eigen/Core> <nlohmann/json.hpp>)
    else()
      target_precompile_headers(${name} REUSE_FROM model_test)
    endif()
  endif()
endfunction()

mobman_test(model_test
  model/robot_description_test.cc
  model/support_polygon_test.cc
  model/parametric_model_test.cc
  model/plant_test.cc
  model/plant_simulation_test.cc
  model/rotor_model_test.cc model/model_file_test.cc)

mobman_test(studies_test studies/cli_test.cc studies/accuracy_test.cc studies/uub_test.cc
  studies/identify_test.cc studies/identify_real_arm_test.cc
  studies/identify_kuka_test.cc
  studies/excite_test.cc studies/idloop_test.cc studies/fuzzy_command_test.cc
  studies/plan_test.cc studies/navigate_test.cc studies/sweep_test.cc
  studies/reliability_test.cc studies/robustness_test.cc studies/config_schema_test.cc
  studies/parallel_test.cc studies/paper_checks_test.cc studies/replay_test.cc)
target_link_libraries(studies_test PRIVATE mobman_studies GTest::gmock)
target_compile_definitions(studies_test PRIVATE MOBMAN_PROJECT_VERSION="${PROJECT_VERSION}")
add_dependencies(studies_test mobman)

# The full default navigation scenario: slow, but run by CI (ctest -L slow
# selects it, -LE slow leaves it out).
add_executable(navigate_slow_test studies/navigate_slow_test.cc)
target_link_libraries(navigate_slow_test PRIVATE mobman_model mobman_test_support
                      GTest::gtest GTest::gmock GTest::gtest_main mobman_warnings)
add_dependencies(navigate_slow_test mobman)
# COST: the longest tests start first even in a fresh build tree, which has
# no timings of earlier runs (else one of them may start last and leave a
# core idle for its whole length: 135 s instead of about 110 s for the suite).
gtest_discover_tests(navigate_slow_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 1200 LABELS slow COST 30)

add_test(NAME format_check COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
# The study drivers' size limits (DESIGN.md): functions <= 100 lines,
# lambdas <= 30, files <= 700 in studies/src.
add_test(NAME size_check COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check-sizes.py
         ${PROJECT_SOURCE_DIR}/studies/src)
add_test(NAME size_check_finds_breaches COMMAND bash
         ${PROJECT_SOURCE_DIR}/tests/scripts/check_sizes_test.sh)
add_test(NAME licence_check COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-licences.sh
         $<TARGET_FILE:mobman> $<TARGET_FILE:identification_test>
         $<TARGET_FILE:planning_test>)

add_subdirectory(fuzz)

mobman_test(integrators_test integrators/cvode_test.cc integrators/integrator_test.cc)
target_link_libraries(integrators_test PRIVATE mobman_integrators)

mobman_test(control_test control/menn_test.cc control/closed_loop_test.cc control/fuzzy_test.cc
  control/uub_verification_test.cc control/reference_shaper_test.cc
  control/operating_envelope_test.cc)
target_link_libraries(control_test PRIVATE mobman_control)

mobman_test(identification_test identification/motion_log_test.cc
  identification/least_squares_test.cc identification/motor_electrics_test.cc
  identification/ceres_estimate_test.cc identification/excitation_test.cc
  identification/log_conditioning_test.cc)
target_link_libraries(identification_test PRIVATE mobman_identification Ceres::ceres)

mobman_test(planning_test planning/geometry_test.cc planning/scene_test.cc
  planning/roadmap_test.cc planning/elastic_band_test.cc planning/navigator_test.cc
  planning/platform_rules_test.cc planning/arm_planner_test.cc planning/arm_force_loop_test.cc
  planning/cooperative_test.cc planning/arm_solids_test.cc planning/reeds_shepp_test.cc
  planning/local_planner_test.cc planning/navigation_supervisor_test.cc)
target_link_libraries(planning_test PRIVATE mobman_planning GTest::gmock)

# The dependency guard: every package the build used comes from
# scripts/install-deps.sh, and the guard names one left out of its list.
add_test(NAME deps_guard COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scripts/check_deps_test.sh
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(deps_guard PROPERTIES COST 10)

# The log converters (scripts/log_from_csv.py, log_from_rosbag.py).
add_test(NAME log_converters COMMAND /usr/bin/python3
         ${PROJECT_SOURCE_DIR}/tests/scripts/test_converters.py)

# replay.html in a real browser: Debian's headless Chromium through Selenium
# (pytest; tests/browser). install-deps installs chromium, chromium-driver and
# python3-selenium; without them the test is not registered and CMake says so.
if(EXISTS /usr/bin/chromium AND EXISTS /usr/bin/chromedriver)
  add_test(NAME replay_browser COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
           ${PROJECT_SOURCE_DIR}/tests/browser)
  set_tests_properties(replay_browser PROPERTIES TIMEOUT 120 COST 8 ENVIRONMENT
    "PYTHONDONTWRITEBYTECODE=1;MOBMAN_CLI=$<TARGET_FILE:mobman>;MOBMAN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
else()
  message(STATUS "replay_browser test: no /usr/bin/chromium or /usr/bin/chromedriver (scripts/install-deps.sh installs them)")
endif()

# The Python module against the command line (pytest; tests/python).
if(MOBMAN_BUILD_PYTHON)
  add_test(NAME python_bindings COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
           ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_bindings PROPERTIES TIMEOUT 300 COST 20 ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:mobman_python>;PYTHONDONTWRITEBYTECODE=1;MOBMAN_CLI=$<TARGET_FILE:mobman>;MOBMAN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
