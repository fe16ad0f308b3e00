add_executable(omma_datasets_synthetic_tests
  board_printer_test.cc
  corner_simulator_test.cc
  exposure_planner_test.cc
  raw_renderer_test.cc
  scene_renderer_test.cc
  scene_test.cc
  sensor_model_test.cc
  synthetic_config_test.cc
  synthetic_dataset_test.cc
  unit_generator_test.cc
)
target_link_libraries(omma_datasets_synthetic_tests PRIVATE
  omma_test_support
  omma_datasets_synthetic omma_image omma_warnings opencv_imgcodecs opencv_imgproc
  GTest::gtest_main)
target_compile_definitions(omma_datasets_synthetic_tests PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs"
  OMMA_SCENES_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/scenes")
gtest_discover_tests(omma_datasets_synthetic_tests DISCOVERY_TIMEOUT 60)
