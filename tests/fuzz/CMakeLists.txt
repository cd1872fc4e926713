# Fuzz targets for every reader of user input (docs/reliability.md). The
# targets are a library so the ordinary and sanitized test builds replay
# their seeds and regression inputs; with MOBMAN_FUZZ (clang) they are also
# linked with libFuzzer as mobman_fuzz, which scripts/fuzz.sh runs.
add_library(mobman_fuzz_targets STATIC fuzz_targets.cc)
target_include_directories(mobman_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(mobman_fuzz_targets PUBLIC mobman_studies PRIVATE mobman_warnings)
target_compile_definitions(mobman_fuzz_targets PRIVATE MOBMAN_DATA_DIR="${MOBMAN_DATA_DIR}")

if(MOBMAN_FUZZ)
  add_executable(mobman_fuzz libfuzzer_main.cc)
  target_link_libraries(mobman_fuzz PRIVATE mobman_fuzz_targets mobman_warnings)
  target_link_options(mobman_fuzz PRIVATE -fsanitize=fuzzer)
endif()

if(MOBMAN_BUILD_TESTS)
  add_executable(fuzz_replay_test replay_test.cc)
  target_link_libraries(fuzz_replay_test PRIVATE mobman_fuzz_targets GTest::gtest
                        GTest::gtest_main mobman_warnings)
  target_compile_definitions(fuzz_replay_test PRIVATE MOBMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(fuzz_replay_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
