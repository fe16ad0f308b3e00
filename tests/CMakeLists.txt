# One GoogleTest executable per library folder, each discovered by ctest.
include(GoogleTest)

# Where tests find ../shared/data (the real CALTag photograph); passed as a
# compile definition so no test depends on the working directory.
get_filename_component(OMMA_SHARED_DATA_DIR
  "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

add_subdirectory(model)
add_subdirectory(datasets-synthetic)
add_subdirectory(calib)
add_subdirectory(measure)
add_subdirectory(eval)
add_subdirectory(cli)
