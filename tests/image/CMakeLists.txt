# GoogleTest suite for image/.
add_executable(omma_image_tests figure_test.cc png_codec_test.cc
  raw_image_test.cc)
target_link_libraries(omma_image_tests PRIVATE
  omma_test_support
  omma_image omma_warnings opencv_imgproc opencv_imgcodecs PNG::PNG GTest::gtest_main)
# Prefixed so that `ctest -R image` selects this suite.
gtest_discover_tests(omma_image_tests TEST_PREFIX "image." DISCOVERY_TIMEOUT 60)
