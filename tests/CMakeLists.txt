# One GoogleTest executable per library folder, each discovered by ctest.
include(GoogleTest)

# Where tests find ../shared/data (the real CALTag photograph); passed as a
# compile definition so no test depends on the working directory. A
# checkout elsewhere can point to it with -DOMMA_SHARED_DATA_DIR=...;
# without it the tests that need the photograph are skipped and say so.
get_filename_component(OMMA_DEFAULT_SHARED_DATA_DIR
  "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(OMMA_SHARED_DATA_DIR "${OMMA_DEFAULT_SHARED_DATA_DIR}" CACHE PATH
  "Folder holding caltag-real/ (the real CALTag photograph)")
if(NOT EXISTS "${OMMA_SHARED_DATA_DIR}/caltag-real/test1.png")
  message(WARNING "${OMMA_SHARED_DATA_DIR}/caltag-real/test1.png not found: "
    "the real-photograph tests will be skipped")
endif()

# Test helpers are included as "tests/<folder>/<name>.h".
add_library(omma_test_support INTERFACE)
target_include_directories(omma_test_support INTERFACE ${PROJECT_SOURCE_DIR})

add_subdirectory(layers)
add_subdirectory(model)
add_subdirectory(image)
add_subdirectory(datasets-synthetic)
add_subdirectory(detect)
add_subdirectory(calib)
add_subdirectory(measure)
add_subdirectory(inspect)
add_subdirectory(eval)
add_subdirectory(plan)
add_subdirectory(export)
add_subdirectory(cli)
add_subdirectory(install)
add_subdirectory(fuzz)
