# GoogleTest suite for model/. OpenCV (cv::projectPoints as the reference
# distortion model) and Ceres (ceres::Jet autodiff of the camera model) are
# test-only dependencies of this executable.
add_executable(omma_model_tests
  board_test.cc
  calibration_test.cc
  camera_unit_test.cc
  caltag_codes_test.cc
  dataset_test.cc
  eye_parameters_test.cc
  file_io_test.cc
  html_test.cc
  kb4_lens_test.cc
  lens_fit_test.cc
  lens_models_test.cc
  observations_test.cc
  opencv_lens_test.cc
  pose_test.cc
  shell_layout_test.cc
  statistics_test.cc
)
target_link_libraries(omma_model_tests PRIVATE
  omma_test_support
  omma_model omma_warnings Ceres::ceres ${OpenCV_LIBS} GTest::gtest_main)
# Prefixed so that `ctest -R model` selects this suite.
gtest_discover_tests(omma_model_tests TEST_PREFIX "model." DISCOVERY_TIMEOUT 60)
