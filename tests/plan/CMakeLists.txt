# GoogleTest suite for plan/.
add_executable(omma_plan_tests
  plan_test.cc
)
target_link_libraries(omma_plan_tests PRIVATE
  omma_test_support
  omma_plan omma_inspect omma_eval omma_calib omma_warnings GTest::gtest_main)
target_compile_definitions(omma_plan_tests PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs")
# Prefixed so that `ctest -R plan` selects this suite.
gtest_discover_tests(omma_plan_tests TEST_PREFIX "plan." DISCOVERY_TIMEOUT 60)
