# The omma program end to end (small config).
add_test(NAME cli.pipeline
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_test.sh $<TARGET_FILE:omma>
          ${PROJECT_SOURCE_DIR}/datasets-synthetic/configs)
set_tests_properties(cli.pipeline PROPERTIES TIMEOUT 300)

# omma detect on the real photograph, a synthetic sub-image and bad input.
add_test(NAME cli.detect
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/detect_test.sh $<TARGET_FILE:omma>
          ${OMMA_SHARED_DATA_DIR} ${PROJECT_SOURCE_DIR}/tests/detect/data)
set_tests_properties(cli.detect PROPERTIES TIMEOUT 60)

# Raw images -> detected corners -> calibration, against the corner level.
add_test(NAME cli.raw_pipeline
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/raw_pipeline_test.sh $<TARGET_FILE:omma>
          ${PROJECT_SOURCE_DIR}/datasets-synthetic/configs)
set_tests_properties(cli.raw_pipeline PROPERTIES TIMEOUT 300)

# Every reproducer of the reliability trial: exit 1 and one line (no
# signal, stack trace or hang) or a correct result, inputs never changed.
add_test(NAME cli.reliability
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability_test.sh $<TARGET_FILE:omma>
          ${PROJECT_SOURCE_DIR}/datasets-synthetic/configs)
set_tests_properties(cli.reliability PROPERTIES TIMEOUT 600)
