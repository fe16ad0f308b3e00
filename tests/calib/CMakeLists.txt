add_executable(omma_calib_tests
  caltag_detector_test.cc
  global_ba_test.cc
  subimage_extraction_test.cc
  zhang_pairs_test.cc
)
target_link_libraries(omma_calib_tests PRIVATE
  omma_calib omma_datasets_synthetic omma_eval omma_warnings opencv_imgproc
  opencv_imgcodecs GTest::gtest_main)
target_compile_definitions(omma_calib_tests PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs"
  OMMA_SHARED_DATA_DIR="${OMMA_SHARED_DATA_DIR}")
gtest_discover_tests(omma_calib_tests DISCOVERY_TIMEOUT 60)

# Speed of sub-image extraction (scripts/bench-subimages); not a test.
add_executable(omma_subimage_bench subimage_extraction_bench.cc)
target_link_libraries(omma_subimage_bench PRIVATE
  omma_calib omma_datasets_synthetic omma_warnings opencv_imgproc)
target_compile_definitions(omma_subimage_bench PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs")
