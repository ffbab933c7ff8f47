# SPDX-License-Identifier: BSD-3-Clause
# The installed package: the generated dlm/version.h, install rules for the libraries and every
# public header, and a package config so that a downstream project can write
# find_package(dlm REQUIRED) and link dlm::dlm. Nothing is exported from the build tree (no
# export(PACKAGE)), so a consumer only ever finds an installed prefix.
include(CMakePackageConfigHelpers)
include(GNUInstallDirs)

configure_file(${PROJECT_SOURCE_DIR}/lib/dlm/version.h.in
               ${PROJECT_BINARY_DIR}/include/dlm/version.h @ONLY)
target_include_directories(dlm_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)

set(DLM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/dlm)
# Shared libraries with a SOVERSION (DLM_SHARED_LIBS, the default): a program linked against
# the package keeps running when a compatible dlm is installed over it, and the SOVERSION
# (MAJOR.MINOR before 1.0, as the version compatibility below) says when it would not. One
# library type only: a static twin would compile the library a second time on every build.
install(TARGETS dlm_core dlm_adapters dlm EXPORT dlmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The program and its plot scripts, which it finds relative to itself (apps/cli/plot_scripts.h).
if(TARGET dlm_cli)
  install(TARGETS dlm_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/comparisons/plots/
          DESTINATION ${CMAKE_INSTALL_DATADIR}/dlm/plots FILES_MATCHING PATTERN "*.py")
endif()
# The public headers, and only those: the top level of lib/dlm and adapters/dlm (what
# docs/api.md lists; tests/public_headers_test.py checks both), the generated version and export
# headers. lib/dlm/internal and adapters/dlm/internal are never installed.
file(GLOB DLM_PUBLIC_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/dlm/*.h
     ${PROJECT_SOURCE_DIR}/adapters/dlm/*.h)
install(FILES ${DLM_PUBLIC_HEADERS} ${PROJECT_BINARY_DIR}/include/dlm/version.h
              ${PROJECT_BINARY_DIR}/include/dlm/core_export.h
              ${PROJECT_BINARY_DIR}/include/dlm/adapters_export.h
        DESTINATION include/dlm)
install(EXPORT dlmTargets NAMESPACE dlm:: DESTINATION ${DLM_INSTALL_CMAKEDIR})

# The versions the config asks for: SUNDIALS' minimum is CMakeLists.txt's (both version files
# accept it), and the config checks the major version found against the one built with.
set(DLM_EIGEN3_MIN_VERSION 3.4)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/dlmConfig.cmake.in
  ${PROJECT_BINARY_DIR}/dlmConfig.cmake INSTALL_DESTINATION ${DLM_INSTALL_CMAKEDIR})
# Before 1.0 a minor version may change the API: only the same MAJOR.MINOR is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dlmConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dlmConfig.cmake ${PROJECT_BINARY_DIR}/dlmConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindKLU.cmake ${PROJECT_SOURCE_DIR}/cmake/FindLDL.cmake
              ${PROJECT_SOURCE_DIR}/cmake/DlmFindSuiteSparse.cmake
        DESTINATION ${DLM_INSTALL_CMAKEDIR})

# pkg-config, beside the CMake package: `pkg-config --cflags --libs dlm`. The prefix is found
# from the file's own place (${pcfiledir}), so the package can be installed anywhere.
get_target_property(_dlm_eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(DLM_PC_CFLAGS "")
foreach(dir IN LISTS _dlm_eigen_includes)
  string(APPEND DLM_PC_CFLAGS " -I${dir}")
endforeach()
if(NOT DLM_SUNDIALS_PREFIX STREQUAL "/usr")
  string(APPEND DLM_PC_CFLAGS " -I${DLM_SUNDIALS_PREFIX}/include")
  set(DLM_PC_SUNDIALS_LIBS "-L${DLM_SUNDIALS_PREFIX}/lib -Wl,-rpath,${DLM_SUNDIALS_PREFIX}/lib ")
endif()
string(APPEND DLM_PC_SUNDIALS_LIBS "-lsundials_arkode -lsundials_cvode -lsundials_nvecserial")
# SUNDIALS 7 keeps SUNContext_Create and the logger in a library of their own.
if(DLM_SUNDIALS_VERSION_MAJOR GREATER_EQUAL 7)
  string(APPEND DLM_PC_SUNDIALS_LIBS " -lsundials_core")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/dlm.pc.in ${PROJECT_BINARY_DIR}/dlm.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/dlm.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
# The licence travels with the package (BSD 3-Clause, LICENSE at the top of the source tree).
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
# So do the documents, laid out as in the source tree so that their links hold (README.md, the
# guides docs/*.md and the notes docs/notes/*.md, not the notes' CSVs and figures), and the C
# examples of docs/c_api.md (adapters/examples/*.c with the model headers they include) in
# examples/: each compiles as it is against the installed package (scripts/check_package.sh).
file(GLOB DLM_DOC_PAGES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
file(GLOB DLM_DOC_NOTES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/notes/*.md)
file(GLOB DLM_C_EXAMPLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/adapters/examples/*.c
     ${PROJECT_SOURCE_DIR}/adapters/examples/*.h)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${DLM_DOC_PAGES} DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(FILES ${DLM_DOC_NOTES} DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs/notes)
install(FILES ${DLM_C_EXAMPLES} DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
