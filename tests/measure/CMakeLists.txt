# GoogleTest suite for measure/ (and the spot renderer of
# datasets-synthetic that feeds it).
add_executable(omma_measure_tests
  depth_map_test.cc
  far_field_test.cc
  measurement_output_test.cc
  measurement_unit_test.cc
  panorama_test.cc
  spot_centroid_test.cc
  spot_renderer_test.cc
  triangulation_test.cc
)
target_link_libraries(omma_measure_tests PRIVATE
  omma_test_support
  omma_measure omma_datasets_synthetic omma_warnings opencv_imgcodecs
  GTest::gtest_main)
target_compile_definitions(omma_measure_tests PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs"
  OMMA_SCENES_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/scenes")
# Prefixed so that `ctest -R measure` selects this suite.
gtest_discover_tests(omma_measure_tests TEST_PREFIX "measure."
  DISCOVERY_TIMEOUT 60)
