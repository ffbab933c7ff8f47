# FindKLU: SuiteSparse's KLU sparse LU and the libraries it needs (AMD, COLAMD, BTF,
# SuiteSparse_config). SuiteSparse 5.x (Debian 12) ships neither a CMake config nor pkg-config
# files; SuiteSparse 7 ships a config, which is preferred when present.
#
# Defines KLU_FOUND, KLU_INCLUDE_DIR, KLU_LIBRARIES and the imported target KLU::KLU.
find_package(KLU CONFIG QUIET NO_MODULE)
if(TARGET SuiteSparse::KLU)
  if(NOT TARGET KLU::KLU)
    add_library(KLU::KLU INTERFACE IMPORTED)
    target_link_libraries(KLU::KLU INTERFACE SuiteSparse::KLU)
  endif()
  set(KLU_FOUND TRUE)
  return()
endif()

find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse)
set(_klu_components klu amd colamd btf suitesparseconfig)
set(KLU_LIBRARIES "")
foreach(_c IN LISTS _klu_components)
  find_library(KLU_${_c}_LIBRARY NAMES ${_c})
  mark_as_advanced(KLU_${_c}_LIBRARY)
  list(APPEND _klu_required KLU_${_c}_LIBRARY)
  if(KLU_${_c}_LIBRARY)
    list(APPEND KLU_LIBRARIES ${KLU_${_c}_LIBRARY})
  endif()
endforeach()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(KLU REQUIRED_VARS KLU_INCLUDE_DIR ${_klu_required})
mark_as_advanced(KLU_INCLUDE_DIR)

if(KLU_FOUND AND NOT TARGET KLU::KLU)
  add_library(KLU::KLU INTERFACE IMPORTED)
  set_target_properties(KLU::KLU PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${KLU_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${KLU_LIBRARIES}")
endif()
