# find_package(omma) from an installed prefix builds and runs a consumer.
add_test(NAME install.find_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_COMMAND}
          ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/tests/consumer
          $<TARGET_FILE:omma> ${PROJECT_SOURCE_DIR}/datasets-synthetic/configs)
set_tests_properties(install.find_package PROPERTIES TIMEOUT 300)
