# The layer rule (cmake/OmmaLayers.cmake): includes point down. The build
# runs the same check (target omma_check_layers); these tests also show
# that it fails on an upward include.
add_test(NAME layers.includes_point_down
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
add_test(NAME layers.an_upward_include_fails
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/upward
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layers.an_upward_include_fails PROPERTIES
  PASS_REGULAR_EXPRESSION "model/upward.h: #include \"eval/calibration_errors.h\"")
