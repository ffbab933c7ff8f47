# SPDX-License-Identifier: BSD-3-Clause
# dlm: discrete Lagrange multipliers for constrained dynamics on SUNDIALS integrators.
cmake_minimum_required(VERSION 3.18)
project(dlm VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(DLM_BUILD_TESTS "Build the GoogleTest suite" ON)
# OFF: the library (dlm_core, dlm_adapters) and its core and adapter tests only — no CLI11, no
# IDA, no benchmark problems, baselines or `dlm` program (docs/architecture.md "1. Layers").
option(DLM_BUILD_COMPARISONS "Build the dlm program, the comparisons and their tests" ON)
# The installed libraries are shared, with a SOVERSION (cmake/DlmPackage.cmake says why).
option(DLM_SHARED_LIBS "Build dlm_core and dlm_adapters as shared libraries" ON)
if(DLM_SHARED_LIBS)
  set(DLM_LIBRARY_TYPE SHARED)
else()
  set(DLM_LIBRARY_TYPE STATIC)
endif()
option(DLM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
set(DLM_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

if(DLM_SANITIZE)
  add_compile_options(-fsanitize=${DLM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${DLM_SANITIZE})
endif()

# SUNDIALS: 6.4 or 7.x, selected with -DDLM_SUNDIALS_PREFIX (docs/install.md "Supported SUNDIALS
# versions"). By default the optimised 7.1.1 that `scripts/quickstart.sh deps` builds from Debian's
# source package into a private prefix when present (what new users have), else the optimised
# 6.4.1 beside it, else Debian 12's packaged 6.4.1 in /usr (compiled without optimisation,
# docs/sundials.md "Debian's build"). The version differences live in one adapter header,
# adapters/dlm/internal/sundials_compat.h. The libraries are linked with an RPATH to that prefix,
# in the build tree and when installed.
set(_dlm_sundials_prefix /usr)
foreach(_dlm_candidate /opt/dlm/sundials-7.1.1 /opt/dlm/sundials-6.4.1)
  if(EXISTS ${_dlm_candidate}/lib/cmake/sundials/SUNDIALSConfig.cmake)
    set(_dlm_sundials_prefix ${_dlm_candidate})
    break()
  endif()
endforeach()
set(DLM_SUNDIALS_PREFIX ${_dlm_sundials_prefix} CACHE PATH
    "Prefix of the SUNDIALS (6.4 or 7.x) to build against (default: /opt/dlm/sundials-7.1.1, else /opt/dlm/sundials-6.4.1, else /usr)")
if(DLM_BUILD_COMPARISONS)
  set(_dlm_sundials_components arkode cvode ida sunlinsolklu)
else()
  set(_dlm_sundials_components arkode cvode)
endif()
# Supported: 6.4 and 7.1 or later 7.x. A plain minimum, because a range cannot pass both version
# files: 6.4.1's is SameMajorVersion (it refuses a range whose ends differ in major version, such
# as 6.4...<8), 7.1.1's AnyNewerVersion (it accepts 8.0 too). The rest is checked here.
set(DLM_SUNDIALS_MIN_VERSION 6.4)
find_package(SUNDIALS ${DLM_SUNDIALS_MIN_VERSION} REQUIRED COMPONENTS ${_dlm_sundials_components}
             PATHS ${DLM_SUNDIALS_PREFIX} NO_DEFAULT_PATH)
message(STATUS "dlm: SUNDIALS ${SUNDIALS_VERSION} from ${SUNDIALS_DIR}")
if(SUNDIALS_VERSION VERSION_GREATER_EQUAL 8 OR
   (SUNDIALS_VERSION VERSION_GREATER_EQUAL 7 AND SUNDIALS_VERSION VERSION_LESS 7.1))
  message(FATAL_ERROR "dlm: SUNDIALS ${SUNDIALS_VERSION} in ${DLM_SUNDIALS_PREFIX} is not "
          "supported: dlm builds against 6.4 or 7.1 and later 7.x (docs/install.md)")
endif()
string(REPLACE "." ";" _dlm_sundials_version_parts "${SUNDIALS_VERSION}")
list(GET _dlm_sundials_version_parts 0 DLM_SUNDIALS_VERSION_MAJOR)
list(GET _dlm_sundials_version_parts 1 DLM_SUNDIALS_VERSION_MINOR)
list(GET _dlm_sundials_version_parts 2 DLM_SUNDIALS_VERSION_PATCH)
if(NOT DLM_SUNDIALS_PREFIX STREQUAL "/usr")
  list(APPEND CMAKE_INSTALL_RPATH ${DLM_SUNDIALS_PREFIX}/lib)
endif()
# The installed dlm finds its libraries relative to itself, the libraries each other likewise.
include(GNUInstallDirs)
list(APPEND CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}" "$ORIGIN")
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(KLU REQUIRED)
find_package(LAPACK REQUIRED)
# SuiteSparse LDL (same package as KLU), for the allocation-free sparse Cholesky back end.
find_package(LDL REQUIRED)
find_package(Boost 1.74 REQUIRED)
if(DLM_BUILD_COMPARISONS)
  find_package(CLI11 REQUIRED)
endif()

set(DLM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
# SUNDIALS 7 deprecates the ERKStep/ARKStep forms of the shared ARKODE functions: the tree uses
# none of them (sundials_compat.h), and a new use stops the build.
if(DLM_SUNDIALS_VERSION_MAJOR GREATER_EQUAL 7)
  add_compile_options(-Werror=deprecated-declarations)
endif()

# Each layer of the library is compiled once, as an object library with hidden symbols, and
# linked twice: into the installed shared libraries (dlm_core, dlm_adapters), which export only
# what the public headers declare (DLM_CORE_EXPORT, DLM_ADAPTERS_EXPORT; docs/api.md), and into
# the static dlm_internal, which the tests, the comparisons and the dlm program use with the
# internal headers (lib/dlm/internal, adapters/dlm/internal; never installed).
include(GenerateExportHeader)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# The core: models, multipliers, solvers. Depends on Eigen only.
add_library(dlm_core_objects OBJECT
  lib/dlm/error.cc
  lib/dlm/formulation.cc
  lib/dlm/mechanical_system.cc
  lib/dlm/multiplier_options.cc
  lib/dlm/dense_cholesky.cc
  lib/dlm/minimum_norm_solver.cc
  lib/dlm/least_squares_solver.cc
  lib/dlm/complete_orthogonal_solver.cc
  lib/dlm/dense_lu.cc
  lib/dlm/stepped_rhs.cc
  lib/dlm/dense_multiplier_kernel.cc
  lib/dlm/mechanical_rhs.cc
  lib/dlm/first_order_system.cc
  lib/dlm/first_order_rhs.cc
  lib/dlm/derivative_check.cc
  lib/dlm/spd_solver.cc
  lib/dlm/spd_solver_dense.cc
  lib/dlm/spd_solver_klu.cc
  lib/dlm/spd_solver_cholesky.cc
  lib/dlm/spd_solver_banded.cc
  lib/dlm/block_diagonal_mass.cc
  lib/dlm/product_plan.cc
  lib/dlm/sparse_mechanical_rhs.cc
  lib/dlm/tridiagonal_sweeps.cc
  lib/dlm/augmented_mechanical_rhs.cc
  lib/dlm/constrained_rhs.cc
)
target_include_directories(dlm_core_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lib
                                                  ${PROJECT_BINARY_DIR}/include)
target_link_libraries(dlm_core_objects PUBLIC Eigen3::Eigen KLU::KLU LAPACK::LAPACK LDL::LDL)
# Boost is used inside the core only: no installed header includes it, consumers do not need it.
target_link_libraries(dlm_core_objects PRIVATE Boost::headers)
target_compile_options(dlm_core_objects PRIVATE ${DLM_WARNINGS})
generate_export_header(dlm_core_objects BASE_NAME dlm_core
                       EXPORT_FILE_NAME ${PROJECT_BINARY_DIR}/include/dlm/core_export.h)
add_library(dlm_core ${DLM_LIBRARY_TYPE} $<TARGET_OBJECTS:dlm_core_objects>)
target_include_directories(dlm_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/lib> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(dlm_core PUBLIC Eigen3::Eigen)
target_link_libraries(dlm_core PUBLIC KLU::KLU LAPACK::LAPACK LDL::LDL)

# Glue to the SUNDIALS integrators.
add_library(dlm_adapters_objects OBJECT
  adapters/dlm/butcher_tables.cc
  adapters/dlm/sundials_compat.cc
  adapters/dlm/sundials_handles.cc
  adapters/dlm/sundials_flags.cc
  adapters/dlm/sundials_build_info.cc
  adapters/dlm/callback_guard.cc
  adapters/dlm/step_hook.cc
  adapters/dlm/erk_fixed_step_driver.cc
  adapters/dlm/growth_monitor.cc
  adapters/dlm/erk_setup.cc
  adapters/dlm/serial_vector_ops.cc
  adapters/dlm/erk_adaptive_driver.cc
  adapters/dlm/plugin_link.cc
  adapters/dlm/user_data_registry.cc
  adapters/dlm/erk_plugin.cc
  adapters/dlm/arkstep_plugin.cc
  adapters/dlm/cvode_corrector.cc
  adapters/dlm/cvode_plugin.cc
  adapters/dlm/cvode_adams_driver.cc
  adapters/dlm/run_clock.cc
  adapters/dlm/stepper.cc
  adapters/dlm/start_phase.cc
  adapters/dlm/c_callback_system.cc
  adapters/dlm/c_api.cc
  adapters/dlm/c_messages.cc
)
# The Eigen serial-vector operations (adapters/dlm/internal/serial_vector_ops.h): defined for that one
# file only, so that switching them recompiles nothing else. On by default, on Debian's
# unoptimised SUNDIALS and on the optimised one alike: faster on both (docs/notes/vector_ops.md).
set(_dlm_eigen_vector_ops_default ON)
option(DLM_EIGEN_VECTOR_OPS "Replace six SUNDIALS serial-vector operations by Eigen ones"
       ${_dlm_eigen_vector_ops_default})
if(DLM_EIGEN_VECTOR_OPS)
  set(_dlm_eigen_vector_ops 1)
else()
  set(_dlm_eigen_vector_ops 0)
endif()
set_source_files_properties(adapters/dlm/serial_vector_ops.cc PROPERTIES
  COMPILE_DEFINITIONS DLM_EIGEN_VECTOR_OPS=${_dlm_eigen_vector_ops})
# The build recorded with every measurement (comparisons/drivers/machine_info.h).
string(TOUPPER "${CMAKE_BUILD_TYPE}" _dlm_build_type)
set_source_files_properties(comparisons/drivers/machine_info.cc PROPERTIES COMPILE_DEFINITIONS
  "DLM_BUILD_FLAGS=\"${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_dlm_build_type}}\"")
target_include_directories(dlm_adapters_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/adapters)
target_link_libraries(dlm_adapters_objects PUBLIC dlm_core_objects SUNDIALS::arkode SUNDIALS::cvode)
target_compile_options(dlm_adapters_objects PRIVATE ${DLM_WARNINGS})
generate_export_header(dlm_adapters_objects BASE_NAME dlm_adapters
                       EXPORT_FILE_NAME ${PROJECT_BINARY_DIR}/include/dlm/adapters_export.h)
add_library(dlm_adapters ${DLM_LIBRARY_TYPE} $<TARGET_OBJECTS:dlm_adapters_objects>)
target_include_directories(dlm_adapters PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/adapters> $<INSTALL_INTERFACE:include>)
target_link_libraries(dlm_adapters PUBLIC dlm_core SUNDIALS::arkode SUNDIALS::cvode)

# The same objects as one static library, internals included, for the tests, the comparisons
# and the dlm program.
add_library(dlm_internal STATIC)
target_link_libraries(dlm_internal PUBLIC dlm_core_objects dlm_adapters_objects)

add_library(dlm INTERFACE)
target_link_libraries(dlm INTERFACE dlm_core dlm_adapters)
add_library(dlm::dlm ALIAS dlm)
# A consumer of the exported targets compiles as C++17 at least (the headers need it).
target_compile_features(dlm_core PUBLIC cxx_std_17)
target_compile_features(dlm_adapters PUBLIC cxx_std_17)
target_compile_features(dlm INTERFACE cxx_std_17)
# The ABI changes with the minor version before 1.0 (as the package's version compatibility).
set_target_properties(dlm_core dlm_adapters PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

if(DLM_BUILD_COMPARISONS)

# What the command lines of dlm and of comparisons' commands share (apps/cli/): CSV files, the
# progress line, the plot scripts' directory, --param parsing. On the core only.
add_subdirectory(apps/cli)

# Benchmark problems, references, the run logic (drivers/simulation.h) and the commands that
# compare and measure (paper, compare, bench, soak).
add_library(dlm_comparisons
  comparisons/problems/problem.cc
  comparisons/problems/pendulum.cc
  comparisons/problems/pendulum_exact.cc
  comparisons/problems/inclined_line.cc
  comparisons/problems/double_pendulum.cc
  comparisons/problems/rotating_wire.cc
  comparisons/problems/knife_edge.cc
  comparisons/problems/circle_flow.cc
  comparisons/problems/andrews.cc
  comparisons/problems/caraxis.cc
  comparisons/problems/chain.cc
  comparisons/problems/slider_crank.cc
  comparisons/problems/n_four_bar.cc
  comparisons/problems/chain3d.cc
  comparisons/problems/net.cc
  comparisons/problems/problem_registry.cc
  comparisons/drivers/simulation.cc
  comparisons/drivers/paper_command.cc
  comparisons/drivers/bench_command.cc
  comparisons/drivers/bench_support.cc
  comparisons/drivers/bench_ida.cc
  comparisons/drivers/soak_command.cc
  comparisons/drivers/bench_rhs_command.cc
  comparisons/drivers/bench_experts_command.cc
  comparisons/drivers/chain_floor.cc
  comparisons/drivers/stable_step.cc
  comparisons/drivers/compare_command.cc
  comparisons/drivers/bench_cvpendulum_command.cc
  comparisons/drivers/compare_setup.cc
  comparisons/drivers/compare_runs.cc
  comparisons/drivers/compare_ratios.cc
  comparisons/drivers/machine_info.cc
  comparisons/baselines/cvode_projection.cc
  comparisons/baselines/manifold_projection.cc
  comparisons/baselines/dense_projection.cc
  comparisons/baselines/sparse_projection.cc
  comparisons/baselines/erk_projection.cc
  comparisons/baselines/ida_baseline.cc
  comparisons/baselines/baseline_stepper.cc
  comparisons/baselines/ida_options.cc
  comparisons/baselines/baseline_setup.cc
  comparisons/baselines/ida_residual.cc
  comparisons/baselines/ida_pattern.cc
  comparisons/baselines/ida_jacobian.cc
)
target_include_directories(dlm_comparisons PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/comparisons)
target_link_libraries(dlm_comparisons PUBLIC dlm_internal Boost::headers CLI11::CLI11)
target_link_libraries(dlm_comparisons PRIVATE dlm_cli_support)
target_link_libraries(dlm_comparisons PUBLIC SUNDIALS::cvode)
target_link_libraries(dlm_comparisons PUBLIC SUNDIALS::ida SUNDIALS::sunlinsolklu KLU::KLU)
target_compile_definitions(dlm_comparisons PRIVATE DLM_VERSION="${PROJECT_VERSION}")
target_compile_options(dlm_comparisons PRIVATE ${DLM_WARNINGS})
# Simbody as a peer when present (DLM_WITH_SIMBODY; cmake/DlmSimbody.cmake).
include(DlmSimbody)

# The dlm program (apps/dlm/): main, run, ensemble and the flags they share, above comparisons/.
add_subdirectory(apps/dlm)
# The experts' hand-written IDA programs that `dlm bench experts` measures the baseline against.
add_subdirectory(comparisons/experts)

# SUNDIALS' own cvPendulum_dns with a timer, against the selected SUNDIALS, beside dlm for
# `dlm bench cvpendulum` (scripts/build_cvpendulum.sh: takes the example from Debian's source
# package, so it needs apt-get source; not part of ALL).
add_custom_target(cvpendulum
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/build_cvpendulum.sh ${DLM_SUNDIALS_PREFIX}
          ${CMAKE_BINARY_DIR}/cvpendulum
  COMMENT "Building SUNDIALS' cvPendulum_dns with a timer (scripts/build_cvpendulum.sh)"
  VERBATIM)
endif()  # DLM_BUILD_COMPARISONS

if(DLM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DLM_BUILD_BENCHMARKS AND DLM_BUILD_COMPARISONS)
  add_subdirectory(benchmarks)
endif()

# Example programs, built and run as tests.
add_executable(erk_plugin_example adapters/examples/erk_plugin_pendulum.cc)
target_link_libraries(erk_plugin_example PRIVATE dlm::dlm)
if(DLM_BUILD_TESTS)
  add_test(NAME example.erk_plugin COMMAND erk_plugin_example)
endif()

# The C API examples, one per integrator and a sparse model: C99 programs (the header must
# compile as C), each run as a test that fails when its violation exceeds the stated bound.
foreach(example c_pendulum c_cvode_pendulum c_cvode_tolerance_loop c_arkstep_pendulum
                c_chain_sparse)
  add_executable(${example}_example adapters/examples/${example}.c)
  set_target_properties(${example}_example PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                      C_EXTENSIONS OFF)
  target_compile_options(${example}_example PRIVATE -Wall -Wextra -Wpedantic)
  target_link_libraries(${example}_example PRIVATE dlm::dlm m)
  if(DLM_BUILD_TESTS)
    add_test(NAME example.${example} COMMAND ${example}_example)
  endif()
endforeach()
if(DLM_BUILD_TESTS)
  # The tolerance loop's second set-up: Adams with the fixed-point solver.
  add_test(NAME example.c_cvode_tolerance_loop_adams COMMAND c_cvode_tolerance_loop_example adams)
endif()
# Install rules, package config and dlm/version.h (cmake/DlmPackage.cmake).
include(DlmPackage)
# The Doxygen API reference, target doc (cmake/DlmDoc.cmake).
include(DlmDoc)
# libFuzzer targets of the command line and the parameter parsing (scripts/fuzz.sh).
option(DLM_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(DLM_BUILD_FUZZERS AND DLM_BUILD_COMPARISONS)
  add_subdirectory(fuzz)
endif()
