# GoogleTest suite for inspect/.
add_executable(omma_inspect_tests
  inspection_test.cc
)
target_link_libraries(omma_inspect_tests PRIVATE
  omma_test_support
  omma_inspect omma_eval omma_calib omma_datasets_synthetic omma_warnings
  GTest::gtest_main)
target_compile_definitions(omma_inspect_tests PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs")
# Prefixed so that `ctest -R inspect` selects this suite.
gtest_discover_tests(omma_inspect_tests TEST_PREFIX "inspect."
  DISCOVERY_TIMEOUT 60)
