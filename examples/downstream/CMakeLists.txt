# SPDX-License-Identifier: BSD-3-Clause
# A downstream project: what a user of the installed dlm package writes. Configure it with
# CMAKE_PREFIX_PATH set to the prefix dlm was installed into (scripts/check_package.sh does).
cmake_minimum_required(VERSION 3.18)
project(dlm_downstream LANGUAGES C CXX)

find_package(dlm REQUIRED)

add_executable(pendulum_downstream main.cc)
target_compile_features(pendulum_downstream PRIVATE cxx_std_17)
target_link_libraries(pendulum_downstream PRIVATE dlm::dlm)

# The C++ plugins on the program's own ERKStep, ARKStep and CVODE, dense and sparse.
add_executable(plugins_downstream plugins.cc)
target_compile_features(plugins_downstream PRIVATE cxx_std_17)
target_link_libraries(plugins_downstream PRIVATE dlm::dlm)

# The C programs of the source tree's adapters/examples (ERKStep, CVODE, ARKStep, a sparse
# chain), compiled here as a user's C99 program against the installed <dlm/dlm_c.h>.
set(DLM_C_EXAMPLES ${CMAKE_CURRENT_SOURCE_DIR}/../../adapters/examples)
foreach(example c_pendulum c_cvode_pendulum c_arkstep_pendulum c_chain_sparse)
  add_executable(${example}_downstream ${DLM_C_EXAMPLES}/${example}.c)
  set_target_properties(${example}_downstream PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
  target_link_libraries(${example}_downstream PRIVATE dlm::dlm m)
endforeach()
