# find_package(omma) from an installed prefix builds and runs a consumer.
# A sanitized build installs instrumented libraries: the consumer then links
# the sanitizers' runtimes too (CMake 3.25 does not pass the link options of
# a static library's private dependencies on).
set(consumer_link_flags "")
if(OMMA_SANITIZE)
  set(consumer_link_flags "-fsanitize=address,undefined")
endif()
add_test(NAME install.find_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_COMMAND}
          ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/tests/consumer
          $<TARGET_FILE:omma> ${PROJECT_SOURCE_DIR}/datasets-synthetic/configs
          "${consumer_link_flags}")
set_tests_properties(install.find_package PROPERTIES TIMEOUT 300)
