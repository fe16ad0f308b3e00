cmake_minimum_required(VERSION 3.16)
project(omma VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OMMA_BUILD_TESTS "Build the GoogleTest suite" ON)
# Unity (jumbo) sources for omma's libraries and program: a fresh build in
# about 40 % of the time, at the price of larger rebuilds after an edit.
# scripts/build turns it on; a developer's own configure leaves it off.
option(OMMA_UNITY_BUILD "Compile each omma library from a few unity sources"
       OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
# Ceres lists the back-ends it was compiled with; the global bundle adjustment
# needs SPARSE_SCHUR with SuiteSparse.
if(NOT "SuiteSparse" IN_LIST CERES_COMPILED_COMPONENTS)
  message(FATAL_ERROR
    "Ceres ${Ceres_VERSION} was built without SuiteSparse (compiled "
    "components: ${CERES_COMPILED_COMPONENTS}); omma's global bundle "
    "adjustment needs SPARSE_SCHUR with SuiteSparse. Install Debian's "
    "libceres-dev, which has it, with scripts/setup.")
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
# cairo (vector boards) has no CMake package; Debian ships its pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-pdf cairo-svg)

# Per-target warnings, never global flags.
add_library(omma_warnings INTERFACE)
target_compile_options(omma_warnings INTERFACE -Wall -Wextra)
target_compile_features(omma_warnings INTERFACE cxx_std_17)

# Sanitizers and fuzzing (docs/reliability.md), on omma's own targets only
# (every one links omma_warnings): scripts/test --sanitize builds with
# OMMA_SANITIZE in build-sanitize/, scripts/fuzz with OMMA_FUZZ (clang) in
# build-fuzz/.
option(OMMA_SANITIZE "Build omma with AddressSanitizer and UBSan" OFF)
option(OMMA_FUZZ "Also build the libFuzzer binary omma_fuzz (clang)" OFF)
if(OMMA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OMMA_FUZZ needs clang (libFuzzer): configure with "
      "-DCMAKE_CXX_COMPILER=clang++; scripts/fuzz does")
  endif()
  set(OMMA_SANITIZE ON)
  target_compile_options(omma_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(OMMA_SANITIZE)
  target_compile_options(omma_warnings INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  target_link_options(omma_warnings INTERFACE -fsanitize=address,undefined)
endif()

# The layers and their include roots; every build checks that no include
# points up a layer.
include(cmake/OmmaLayers.cmake)
add_custom_target(omma_check_layers ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake
  COMMENT "Checking that includes point down the layers"
  VERBATIM)

add_subdirectory(model)
add_subdirectory(image)
add_subdirectory(export)
add_subdirectory(datasets-synthetic)
add_subdirectory(detect)
add_subdirectory(calib)
add_subdirectory(measure)
add_subdirectory(inspect)
add_subdirectory(eval)
add_subdirectory(plan)
add_subdirectory(cli)
omma_check_layer_links()

# The installed package: libraries, headers, the omma program, and a CMake
# package so that find_package(omma) works from the prefix.
install(TARGETS omma_warnings EXPORT ommaTargets)
install(TARGETS omma RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT ommaTargets NAMESPACE omma::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/omma)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/ommaConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ommaConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/omma)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ommaConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ommaConfig.cmake
  ${PROJECT_BINARY_DIR}/ommaConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/omma)

if(OMMA_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
