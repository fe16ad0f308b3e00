# The layer rule (cmake/OmmaLayers.cmake): includes and links point down.
# The build runs the include check (target omma_check_layers) and the
# configure the link check; these tests also show that each fails on an
# upward include or link.
add_test(NAME layers.includes_point_down
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
add_test(NAME layers.an_upward_include_fails
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/upward
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layers.an_upward_include_fails PROPERTIES
  PASS_REGULAR_EXPRESSION "model/upward.h: #include \"eval/calibration_errors.h\"")
add_test(NAME layers.plan_including_eval_fails
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/plan_includes_eval
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layers.plan_including_eval_fails PROPERTIES
  PASS_REGULAR_EXPRESSION "plan/upward.h: #include \"eval/calibration_errors.h\"")
add_test(NAME layers.eval_including_calib_fails
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/eval_includes_calib
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layers.eval_including_calib_fails PROPERTIES
  PASS_REGULAR_EXPRESSION "eval/upward.h: #include \"calib/global_ba.h\"")
# No library function longer than 80 lines (scripts/long-functions).
add_test(NAME style.long_functions
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/long-functions)

# Configuring a project whose targets link up the layers fails, naming
# each link.
add_test(NAME layers.upward_links_fail
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/upward_links
          -B ${CMAKE_CURRENT_BINARY_DIR}/upward_links
          -DOMMA_SOURCE_DIR=${PROJECT_SOURCE_DIR})
set_tests_properties(layers.upward_links_fail PROPERTIES
  PASS_REGULAR_EXPRESSION "omma_plan links omma_eval.*omma_eval links omma_calib")
