# SPDX-License-Identifier: BSD-3-Clause
# dlm_find_suitesparse(NAME HEADER LIBRARY...): the body of FindKLU.cmake and FindLDL.cmake, one
# SuiteSparse package NAME (KLU, LDL) found as the imported target NAME::NAME. SuiteSparse 7 ships
# a CMake config (its target SuiteSparse::NAME), which is preferred when present; SuiteSparse 5.x
# (Debian 12) ships neither a config nor pkg-config files, so HEADER is looked for (also below
# suitesparse/) and each LIBRARY by name, the package's own first and then those it needs.
#
# Sets, in the calling Find module, NAME_FOUND and (without a config) NAME_INCLUDE_DIR and
# NAME_LIBRARIES; the libraries are cached as NAME_<library>_LIBRARY.
function(dlm_find_suitesparse name header)
  find_package(${name} CONFIG QUIET NO_MODULE)
  if(TARGET SuiteSparse::${name})
    if(NOT TARGET ${name}::${name})
      add_library(${name}::${name} INTERFACE IMPORTED)
      target_link_libraries(${name}::${name} INTERFACE SuiteSparse::${name})
    endif()
    set(${name}_FOUND TRUE PARENT_SCOPE)
    return()
  endif()

  find_path(${name}_INCLUDE_DIR ${header} PATH_SUFFIXES suitesparse)
  mark_as_advanced(${name}_INCLUDE_DIR)
  set(libraries "")
  set(required "")
  foreach(library IN LISTS ARGN)
    find_library(${name}_${library}_LIBRARY NAMES ${library})
    mark_as_advanced(${name}_${library}_LIBRARY)
    list(APPEND required ${name}_${library}_LIBRARY)
    if(${name}_${library}_LIBRARY)
      list(APPEND libraries ${${name}_${library}_LIBRARY})
    endif()
  endforeach()

  include(FindPackageHandleStandardArgs)
  find_package_handle_standard_args(${name} REQUIRED_VARS ${name}_INCLUDE_DIR ${required})
  if(${name}_FOUND AND NOT TARGET ${name}::${name})
    add_library(${name}::${name} INTERFACE IMPORTED)
    set_target_properties(${name}::${name} PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${${name}_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "${libraries}")
  endif()
  set(${name}_FOUND ${${name}_FOUND} PARENT_SCOPE)
  set(${name}_INCLUDE_DIR ${${name}_INCLUDE_DIR} PARENT_SCOPE)
  set(${name}_LIBRARIES ${libraries} PARENT_SCOPE)
endfunction()
