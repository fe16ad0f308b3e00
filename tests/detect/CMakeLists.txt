# GoogleTest suite for detect/: the CALTag detector (on the real photograph
# and synthetic sub-images), sub-image extraction and image-set detection.
add_executable(omma_detect_tests
  caltag_detector_test.cc
  image_set_detection_test.cc
  subimage_extraction_test.cc
)
target_link_libraries(omma_detect_tests PRIVATE
  omma_test_support
  omma_detect omma_datasets_synthetic omma_warnings opencv_imgproc
  opencv_imgcodecs GTest::gtest_main)
target_compile_definitions(omma_detect_tests PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs"
  OMMA_SHARED_DATA_DIR="${OMMA_SHARED_DATA_DIR}")
# Prefixed so that `ctest -R detect` selects this suite.
gtest_discover_tests(omma_detect_tests TEST_PREFIX "detect."
  DISCOVERY_TIMEOUT 60)

# Speed of sub-image extraction (scripts/bench-subimages); not a test.
add_executable(omma_subimage_bench subimage_extraction_bench.cc)
target_link_libraries(omma_subimage_bench PRIVATE
  omma_test_support
  omma_detect omma_datasets_synthetic omma_warnings opencv_imgproc)
target_compile_definitions(omma_subimage_bench PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs")
