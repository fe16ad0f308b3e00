# Fuzz targets for every loader and the CALTag detector (fuzz_targets.h).
# The ordinary build replays the checked-in corpus through them (ctest
# fuzz.replay); -DOMMA_FUZZ=ON with clang also builds the libFuzzer binary
# omma_fuzz that scripts/fuzz runs.
add_library(omma_fuzz_targets STATIC fuzz_targets.cc)
target_link_libraries(omma_fuzz_targets
  PUBLIC omma_test_support
  PRIVATE omma_model omma_image omma_datasets_synthetic omma_detect
          omma_measure omma_eval opencv_core omma_warnings)

add_executable(omma_fuzz_replay replay_main.cc)
target_link_libraries(omma_fuzz_replay PRIVATE omma_fuzz_targets omma_warnings)
add_test(NAME fuzz.replay
  COMMAND omma_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(fuzz.replay PROPERTIES TIMEOUT 120)

if(OMMA_FUZZ)
  add_executable(omma_fuzz fuzz_main.cc)
  target_link_libraries(omma_fuzz PRIVATE omma_fuzz_targets omma_warnings)
  target_link_options(omma_fuzz PRIVATE -fsanitize=fuzzer)
endif()
