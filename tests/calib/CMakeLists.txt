add_executable(omma_calib_tests
  cost_functions_test.cc
  coverage_test.cc
  global_ba_test.cc
  zhang_pairs_test.cc
)
target_link_libraries(omma_calib_tests PRIVATE
  omma_test_support
  omma_calib omma_datasets_synthetic omma_eval omma_warnings Ceres::ceres
  GTest::gtest_main)
target_compile_definitions(omma_calib_tests PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs")
gtest_discover_tests(omma_calib_tests DISCOVERY_TIMEOUT 60)
