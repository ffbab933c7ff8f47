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
install(TARGETS dlm_core dlm_adapters dlm EXPORT dlmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# By directory, so that headers added later are installed without touching this list. The
# targets' INSTALL_INTERFACE include directory is "include".
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/dlm ${PROJECT_SOURCE_DIR}/adapters/dlm
        DESTINATION include FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/include/dlm/version.h DESTINATION include/dlm)
install(EXPORT dlmTargets NAMESPACE dlm:: DESTINATION ${DLM_INSTALL_CMAKEDIR})

# The minimum versions the config asks for: keep them equal to the find_package calls in
# CMakeLists.txt.
set(DLM_SUNDIALS_MIN_VERSION 6.4)
set(DLM_EIGEN3_MIN_VERSION 3.4)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/dlmConfig.cmake.in
  ${PROJECT_BINARY_DIR}/dlmConfig.cmake INSTALL_DESTINATION ${DLM_INSTALL_CMAKEDIR})
# Before 1.0 a minor version may change the API: only the same MAJOR.MINOR is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dlmConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dlmConfig.cmake ${PROJECT_BINARY_DIR}/dlmConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindKLU.cmake ${PROJECT_SOURCE_DIR}/cmake/FindLDL.cmake
        DESTINATION ${DLM_INSTALL_CMAKEDIR})
