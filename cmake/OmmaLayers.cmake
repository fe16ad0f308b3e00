# The layers of omma and how they may depend on each other.
#
# Every library folder FOO is built as omma_FOO and exposes exactly one
# include root: a folder in the build tree that holds a link named FOO to
# the source folder, so `#include "FOO/bar.h"` resolves for FOO's own
# sources and for the targets that link omma_FOO, and for nothing else. An
# include of a layer a target does not link fails to compile.
#
# OMMA_LAYER_DEPENDENCIES lists, per folder, the folders its headers and
# sources may include and its target may link (arrows point down): the one
# list of the layers. cmake/CheckLayers.cmake checks every source file's
# includes against it at build time, so an include that points up fails
# the build even when both targets happen to be linked together;
# omma_check_layer_links() checks every target's links at configure time.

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
  "inspect:calib measure image model"
  "plan:calib measure datasets-synthetic image model"
  "eval:measure detect datasets-synthetic image model"
  "cli:plan eval inspect export measure calib detect datasets-synthetic image model"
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

# The library target of a layer folder: omma_<folder> with dashes as
# underscores; the cli folder is the omma program.
function(omma_layer_target folder out)
  if(folder STREQUAL "cli")
    set(${out} omma PARENT_SCOPE)
  else()
    string(REPLACE "-" "_" name "${folder}")
    set(${out} omma_${name} PARENT_SCOPE)
  endif()
endfunction()

# omma_check_layer_links(): fails the configure when a layer's target links
# (PUBLIC, PRIVATE or INTERFACE) the target of a folder that
# OMMA_LAYER_DEPENDENCIES does not list for it. Call it after every layer's
# add_subdirectory().
function(omma_check_layer_links)
  set(folders "")
  foreach(entry IN LISTS OMMA_LAYER_DEPENDENCIES)
    string(REPLACE ":" ";" parts "${entry}")
    list(GET parts 0 folder)
    list(APPEND folders "${folder}")
  endforeach()
  set(violations "")
  foreach(entry IN LISTS OMMA_LAYER_DEPENDENCIES)
    string(REPLACE ":" ";" parts "${entry}")
    list(GET parts 0 folder)
    set(allowed "${folder}")
    list(LENGTH parts n)
    if(n GREATER 1)
      list(GET parts 1 below)
      string(REPLACE " " ";" below "${below}")
      list(APPEND allowed ${below})
    endif()
    omma_layer_target("${folder}" target)
    if(NOT TARGET ${target})
      continue()
    endif()
    get_target_property(links ${target} LINK_LIBRARIES)
    get_target_property(interface ${target} INTERFACE_LINK_LIBRARIES)
    foreach(link IN LISTS links interface)
      foreach(other IN LISTS folders)
        omma_layer_target("${other}" other_target)
        if(link STREQUAL other_target)
          list(FIND allowed "${other}" index)
          if(index EQUAL -1)
            list(JOIN allowed ", " allowed_text)
            list(APPEND violations
                 "${target} links ${link} (${folder} may link: ${allowed_text})")
          endif()
        endif()
      endforeach()
    endforeach()
  endforeach()
  if(violations)
    list(REMOVE_DUPLICATES violations)
    list(JOIN violations "\n  " text)
    message(FATAL_ERROR "links that point up a layer:\n  ${text}")
  endif()
endfunction()
