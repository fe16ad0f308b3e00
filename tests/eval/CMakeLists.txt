# GoogleTest suite for eval/.
add_executable(omma_eval_tests
  calibration_errors_test.cc
  calibration_report_test.cc
  comparison_test.cc
  depth_evaluation_test.cc
  detection_errors_test.cc
  distance_experiment_test.cc
)
target_link_libraries(omma_eval_tests PRIVATE
  omma_test_support
  omma_eval omma_calib omma_warnings GTest::gtest_main)
target_compile_definitions(omma_eval_tests PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs")
# Prefixed so that `ctest -R eval` selects this suite.
gtest_discover_tests(omma_eval_tests TEST_PREFIX "eval." DISCOVERY_TIMEOUT 60)
