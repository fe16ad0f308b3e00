# A fixture for the link check (omma_check_layer_links): eval linking calib
# and plan linking eval point up the layers, so configuring this project
# must fail naming both (tests/layers/CMakeLists.txt).
cmake_minimum_required(VERSION 3.16)
project(omma_upward_links LANGUAGES NONE)
include("${OMMA_SOURCE_DIR}/cmake/OmmaLayers.cmake")
add_library(omma_calib INTERFACE)
add_library(omma_eval INTERFACE)
add_library(omma_plan INTERFACE)
target_link_libraries(omma_eval INTERFACE omma_calib)
target_link_libraries(omma_plan INTERFACE omma_eval)
omma_check_layer_links()
