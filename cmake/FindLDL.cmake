# FindLDL: SuiteSparse's LDL (a simplicial sparse L D Lᵀ factorisation). SuiteSparse 5.x (Debian
# 12) ships neither a CMake config nor pkg-config files; SuiteSparse 7 ships a config, which is
# preferred when present.
#
# Defines LDL_FOUND, LDL_INCLUDE_DIR, LDL_LIBRARY and the imported target LDL::LDL, so that
# what links against it names a target, not the path of the library on the building machine.
find_package(LDL CONFIG QUIET NO_MODULE)
if(TARGET SuiteSparse::LDL)
  if(NOT TARGET LDL::LDL)
    add_library(LDL::LDL INTERFACE IMPORTED)
    target_link_libraries(LDL::LDL INTERFACE SuiteSparse::LDL)
  endif()
  set(LDL_FOUND TRUE)
  return()
endif()

find_path(LDL_INCLUDE_DIR ldl.h PATH_SUFFIXES suitesparse)
find_library(LDL_LIBRARY NAMES ldl)
mark_as_advanced(LDL_INCLUDE_DIR LDL_LIBRARY)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(LDL REQUIRED_VARS LDL_LIBRARY LDL_INCLUDE_DIR)

if(LDL_FOUND AND NOT TARGET LDL::LDL)
  add_library(LDL::LDL UNKNOWN IMPORTED)
  set_target_properties(LDL::LDL PROPERTIES
    IMPORTED_LOCATION "${LDL_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${LDL_INCLUDE_DIR}")
endif()
