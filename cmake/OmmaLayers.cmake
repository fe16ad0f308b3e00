# The layers of omma and how they may depend on each other.
#
# Every library folder FOO is built as omma_FOO and exposes exactly one
# include root: a folder in the build tree that holds a link named FOO to
# the source folder, so `#include "FOO/bar.h"` resolves for FOO's own
# sources and for the targets that link omma_FOO, and for nothing else. An
# include of a layer a target does not link fails to compile.
#
# OMMA_LAYER_DEPENDENCIES lists, per folder, the folders its headers and
# sources may include (arrows point down); cmake/CheckLayers.cmake checks
# every source file against it at build time, so an include that points up
# also fails the build when both targets happen to be linked together.

# The install folders matter to a configure only: cmake/CheckLayers.cmake
# includes this file in script mode, where GNUInstallDirs would warn.
if(NOT CMAKE_SCRIPT_MODE_FILE)
  include(GNUInstallDirs)
endif()

set(OMMA_LAYER_DEPENDENCIES
  "model:"
  "image:model"
  "datasets-synthetic:image model"
  "detect:image model"
  "calib:model"
  "measure:image model"
  "export:model"
  "eval:measure calib detect datasets-synthetic image model"
  "plan:eval measure datasets-synthetic image model"
  "cli:plan eval export measure calib detect datasets-synthetic image model"
)

# omma_expose_folder(target folder [PRIVATE]): target's include root is a
# link to ${PROJECT_SOURCE_DIR}/folder; PUBLIC unless PRIVATE is given (the
# executable). The target is a unity build when OMMA_UNITY_BUILD is on. A library is also installed with its headers
# (include/omma/<folder>/*.h) into the exported package "omma"
# (cmake/ommaConfig.cmake.in).
function(omma_expose_folder target folder)
  set(root "${PROJECT_BINARY_DIR}/include/${folder}")
  file(MAKE_DIRECTORY "${root}")
  if(NOT EXISTS "${root}/${folder}")
    file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${folder}" "${root}/${folder}"
         SYMBOLIC)
  endif()
  set(scope PUBLIC)
  if(ARGV2 STREQUAL "PRIVATE")
    set(scope PRIVATE)
  endif()
  target_include_directories(${target} ${scope}
    $<BUILD_INTERFACE:${root}>
    $<INSTALL_INTERFACE:include/omma>)
  # Eight sources per unity file keep both cores busy on the larger folders.
  set_target_properties(${target} PROPERTIES
    UNITY_BUILD ${OMMA_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 8)
  if(scope STREQUAL "PUBLIC")
    install(TARGETS ${target} EXPORT ommaTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(DIRECTORY "${PROJECT_SOURCE_DIR}/${folder}/"
      DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/omma/${folder}
      FILES_MATCHING PATTERN "*.h")
  endif()
endfunction()
