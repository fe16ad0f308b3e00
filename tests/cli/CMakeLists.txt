# The omma program end to end (small config).
add_test(NAME cli.pipeline
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_test.sh $<TARGET_FILE:omma>
          ${PROJECT_SOURCE_DIR}/datasets-synthetic/configs)
set_tests_properties(cli.pipeline PROPERTIES TIMEOUT 300)
