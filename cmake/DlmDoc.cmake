# SPDX-License-Identifier: BSD-3-Clause
# The API reference: `cmake --build build --target doc` runs Doxygen (Debian's doxygen) over the
# public headers with docs/Doxyfile.in, HTML in build/doc/html. Any Doxygen warning fails the
# target. Defined only when Doxygen is found.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DLM_DOC_OUTPUT_DIR ${PROJECT_BINARY_DIR}/doc)
  configure_file(${PROJECT_SOURCE_DIR}/docs/Doxyfile.in ${PROJECT_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(doc
    COMMAND Doxygen::doxygen ${PROJECT_BINARY_DIR}/Doxyfile
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMENT "Doxygen: API reference in ${DLM_DOC_OUTPUT_DIR}/html (warnings are errors)"
    VERBATIM)
endif()
