# cmake -DSOURCE_DIR=... -DSTAMP=... -P CheckLayers.cmake
# Fails when a file of a library folder includes a folder that
# OMMA_LAYER_DEPENDENCIES (cmake/OmmaLayers.cmake) does not allow it.
cmake_policy(SET CMP0007 NEW)
include("${CMAKE_CURRENT_LIST_DIR}/OmmaLayers.cmake")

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
  # A listing of source files to check, not a list of sources to build.
  file(GLOB_RECURSE files "${SOURCE_DIR}/${folder}/*.h"
                          "${SOURCE_DIR}/${folder}/*.cc")
  foreach(file IN LISTS files)
    file(STRINGS "${file}" includes REGEX "^#include \"[^\"]+\"")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^#include \"([^/\"]+)/.*$" "\\1" target "${line}")
      if(target STREQUAL line)
        continue()  # an include without a folder
      endif()
      list(FIND allowed "${target}" index)
      if(index EQUAL -1)
        file(RELATIVE_PATH relative "${SOURCE_DIR}" "${file}")
        list(APPEND violations
             "${relative}: ${line} (${folder} may include: ${allowed})")
      endif()
    endforeach()
  endforeach()
endforeach()

if(violations)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "includes that point up a layer:\n  ${text}")
endif()
if(STAMP)
  file(TOUCH "${STAMP}")
endif()
