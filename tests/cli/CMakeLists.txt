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

# A lab's folder of photographs (no manifest, no truth) -> design, detect,
# calibrate, export; as accurate as the simulator route on the same images.
add_test(NAME cli.photographs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/photographs_test.sh $<TARGET_FILE:omma>
          ${PROJECT_SOURCE_DIR}/datasets-synthetic/configs)
set_tests_properties(cli.photographs PROPERTIES TIMEOUT 300)

# Every README command block runs as written, in order.
add_test(NAME cli.readme
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_test.sh ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:omma>)
set_tests_properties(cli.readme PROPERTIES TIMEOUT 400)

# omma inspect without truth on the small config; the browser test opens
# the report it leaves in the build tree.
set(OMMA_INSPECT_REPORT ${CMAKE_CURRENT_BINARY_DIR}/inspect_report)
add_test(NAME cli.inspect
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/inspect_test.sh $<TARGET_FILE:omma>
          ${PROJECT_SOURCE_DIR}/datasets-synthetic/configs ${OMMA_INSPECT_REPORT})
set_tests_properties(cli.inspect PROPERTIES TIMEOUT 300
  FIXTURES_SETUP inspect_report)
add_test(NAME cli.inspect_browser
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/inspect_browser_test.sh
          ${OMMA_INSPECT_REPORT} 19)
set_tests_properties(cli.inspect_browser PROPERTIES TIMEOUT 120
  FIXTURES_REQUIRED inspect_report SKIP_RETURN_CODE 77)

# Every reproducer of the reliability trial: exit 1 and one line (no
# signal, stack trace or hang) or a correct result, inputs never changed.
add_test(NAME cli.reliability
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability_test.sh $<TARGET_FILE:omma>
          ${PROJECT_SOURCE_DIR}/datasets-synthetic/configs)
set_tests_properties(cli.reliability PROPERTIES TIMEOUT 600)

# scripts/demo's command lines, as written, on the small unit (the README's
# demo runs them on paper-default): a change that breaks a stage of the
# demo fails here.
add_test(NAME cli.demo
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${PROJECT_SOURCE_DIR}
          ${PROJECT_BINARY_DIR})
set_tests_properties(cli.demo PROPERTIES TIMEOUT 300)
