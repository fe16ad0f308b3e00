# GoogleTest suite for export/, and the checks of the exports by the tools
# they are for: OpenCV in C++, mrcal and a YAML reader in Python.
add_executable(omma_export_tests export_test.cc)
target_link_libraries(omma_export_tests PRIVATE
  omma_test_support
  omma_export omma_datasets_synthetic omma_warnings opencv_core
  opencv_calib3d GTest::gtest_main)
target_compile_definitions(omma_export_tests PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs"
  OMMA_VERSION="${PROJECT_VERSION}")
# Prefixed so that `ctest -R export` selects this suite.
gtest_discover_tests(omma_export_tests TEST_PREFIX "export."
  DISCOVERY_TIMEOUT 60)

# Writes the calibration the Python checks export and omma's projections
# of rig points through it.
add_executable(omma_export_fixture export_fixture.cc)
target_link_libraries(omma_export_fixture PRIVATE
  omma_test_support
  omma_export omma_datasets_synthetic omma_warnings)
target_compile_definitions(omma_export_fixture PRIVATE
  OMMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/configs")

# check_exports.py exits 77 when its Python module (mrcal, yaml) is
# missing: ctest reports the check as skipped, with the reason.
foreach(check mrcal kalibr cli)
  add_test(NAME export.${check}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.py
            ${check} $<TARGET_FILE:omma> $<TARGET_FILE:omma_export_fixture>)
  set_tests_properties(export.${check} PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()
