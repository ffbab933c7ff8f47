# SPDX-License-Identifier: BSD-3-Clause
# The GoogleTest suite. Numerical order tests live in numeric/ (docs/style.md "Tests").
find_package(GTest REQUIRED)
include(GoogleTest)

# dlm_add_test(NAME SOURCE...): one test program, its tests registered with ctest.
function(dlm_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dlm_comparisons GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${DLM_WARNINGS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# dlm_add_program_test(NAME SOURCE...): a dlm_add_test that runs the `dlm` program (its path in
# DLM_EXECUTABLE, tests/support/dlm_program.h), built before it.
function(dlm_add_program_test name)
  dlm_add_test(${name} ${ARGN})
  target_compile_definitions(${name} PRIVATE DLM_EXECUTABLE="$<TARGET_FILE:dlm_cli>")
  add_dependencies(${name} dlm_cli)
endfunction()

# dlm_add_core_test(NAME SOURCE...): a test of the library alone, linked with dlm_internal only (it
# builds with DLM_BUILD_COMPARISONS=OFF).
function(dlm_add_core_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dlm_internal GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${DLM_WARNINGS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

dlm_add_core_test(butcher_tables_test butcher_tables_test.cc)
dlm_add_core_test(spd_solver_test spd_solver_test.cc)
dlm_add_core_test(serial_vector_ops_test serial_vector_ops_test.cc)
dlm_add_core_test(sundials_compat_test sundials_compat_test.cc)
dlm_add_core_test(c_api_test c_api_test.cc)
dlm_add_core_test(c_api_failures_test c_api_failures_test.cc)
dlm_add_core_test(cvode_misuse_test cvode_misuse_test.cc)
if(NOT DLM_SANITIZE)
  dlm_add_core_test(spd_solver_no_allocation_test spd_solver_no_allocation_test.cc
                    support/allocation_counter.cc)
  dlm_add_core_test(c_api_no_allocation_test c_api_no_allocation_test.cc
                    support/allocation_counter.cc)
endif()

# The layers' includes run one way: lib <- adapters <- comparisons <- apps/dlm, with apps/cli on
# lib only (scripts/check_layers.py, docs/architecture.md "Layers"). Reads the sources only.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME layers.includes_run_one_way
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
                 ${PROJECT_SOURCE_DIR})
# The README's code blocks are contiguous runs of the example programs built and run below.
add_test(NAME docs.readme_examples
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_readme_examples.py
                 ${PROJECT_SOURCE_DIR})
# The installed headers are the set docs/api.md lists, each compiles alone, and the shared
# libraries export nothing of the internals (scripts/check_public_headers.sh; installs into a
# temporary prefix).
add_test(NAME package.public_headers
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_public_headers.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CXX_COMPILER} ${CMAKE_C_COMPILER})

# Everything below uses the benchmark problems, the baselines or the dlm program.
if(NOT DLM_BUILD_COMPARISONS)
  return()
endif()

dlm_add_test(pendulum_exact_test pendulum_exact_test.cc)
dlm_add_test(mechanical_rhs_test mechanical_rhs_test.cc)
dlm_add_test(one_pass_evaluation_test one_pass_evaluation_test.cc)
dlm_add_test(step_hook_test step_hook_test.cc)
dlm_add_test(multiplier_identities_test multiplier_identities_test.cc)
dlm_add_test(sparse_mechanical_rhs_test sparse_mechanical_rhs_test.cc)
dlm_add_test(sparse_layouts_test sparse_layouts_test.cc)
dlm_add_test(tridiagonal_sweeps_test tridiagonal_sweeps_test.cc)
dlm_add_test(erk_plugin_test erk_plugin_test.cc)
dlm_add_test(plugins_test plugins_test.cc support/plugin_programs.cc)
dlm_add_test(constraint_promises_test numeric/constraint_promises_test.cc)
dlm_add_test(corrector_test numeric/corrector_test.cc)
dlm_add_test(cvode_plugin_test numeric/cvode_plugin_test.cc support/plugin_programs.cc)
dlm_add_test(motion_accuracy_test numeric/motion_accuracy_test.cc)
dlm_add_test(problem_classes_test numeric/problem_classes_test.cc)
dlm_add_test(benchmark_problems_test numeric/benchmark_problems_test.cc)
dlm_add_test(large_problems_test numeric/large_problems_test.cc)
dlm_add_test(adaptive_erk_test numeric/adaptive_erk_test.cc)
dlm_add_test(cvode_adams_test numeric/cvode_adams_test.cc)
dlm_add_test(cvode_projection_test cvode_projection_test.cc)
dlm_add_test(erk_projection_test erk_projection_test.cc)
dlm_add_test(ida_baseline_test ida_baseline_test.cc)
dlm_add_test(ida_one_pass_test ida_one_pass_test.cc)
dlm_add_test(compare_ratios_test compare_ratios_test.cc)
# The experts' hand-written IDA programs (comparisons/experts/): correct at one tolerance.
dlm_add_test(expert_programs_test expert_programs_test.cc)
target_compile_definitions(expert_programs_test PRIVATE
  EXPERT_IDA_ANDREWS="$<TARGET_FILE:expert_ida_andrews>"
  EXPERT_IDA_PENDULUM="$<TARGET_FILE:expert_ida_pendulum>")
add_dependencies(expert_programs_test expert_ida_andrews expert_ida_pendulum)
dlm_add_program_test(cli_test cli_test.cc)
dlm_add_program_test(bench_command_test bench_command_test.cc)
dlm_add_program_test(baseline_setup_test baseline_setup_test.cc)
dlm_add_program_test(bench_rhs_command_test bench_rhs_command_test.cc)
dlm_add_program_test(compare_command_test compare_command_test.cc)

# Counts heap allocations by interposing malloc; sanitizers interpose it themselves.
if(NOT DLM_SANITIZE)
  dlm_add_test(no_allocation_test no_allocation_test.cc support/allocation_counter.cc)
  dlm_add_test(autodiff_system_test autodiff_system_test.cc support/allocation_counter.cc)
  # GCC 12 at -O2 reports -Warray-bounds inside Eigen's SSE packet loads and stores for the
  # 1-element dynamic vectors of the knife-edge and pendulum cases (autodiff_system.h's
  # VelocityConstraintRhs inlined into the test): a false positive — the packet branch is never
  # taken for fewer than 2 entries, Eigen checks the size at run time. Only this test program
  # inlines it with sizes GCC can see; the library itself is compiled with the warning on.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(autodiff_system_test PRIVATE -Wno-array-bounds)
  endif()
  dlm_add_test(tridiagonal_sweeps_no_allocation_test tridiagonal_sweeps_no_allocation_test.cc
               support/allocation_counter.cc)
endif()
if(DLM_SANITIZE)
  dlm_add_test(stepper_conformance_test stepper_conformance_test.cc support/stepper_registry.cc
               support/plugin_programs.cc)
  target_compile_definitions(stepper_conformance_test PRIVATE DLM_NO_ALLOCATION_COUNTER)
  dlm_add_test(constrained_rhs_test constrained_rhs_test.cc)
  target_compile_definitions(constrained_rhs_test PRIVATE DLM_NO_ALLOCATION_COUNTER)
else()
  dlm_add_test(stepper_conformance_test stepper_conformance_test.cc support/stepper_registry.cc
               support/plugin_programs.cc
               support/allocation_counter.cc)
  dlm_add_test(constrained_rhs_test constrained_rhs_test.cc support/allocation_counter.cc)
endif()
if(NOT DLM_SANITIZE)
  dlm_add_test(rank_deficient_no_allocation_test rank_deficient_no_allocation_test.cc
               support/allocation_counter.cc)
endif()
dlm_add_test(c_api_plugins_test c_api_plugins_test.cc)
dlm_add_program_test(progress_test progress_test.cc)
target_link_libraries(progress_test PRIVATE util)  # forkpty (in libc since glibc 2.34)
target_link_libraries(progress_test PRIVATE dlm_cli_support)
dlm_add_program_test(version_test version_test.cc)
# The prefixes that scripts/build_sundials.sh made carry its marker (the optimised builds).
if(EXISTS ${DLM_SUNDIALS_PREFIX}/share/dlm/sundials-build.txt)
  set(_dlm_expect_optimised 1)
else()
  set(_dlm_expect_optimised 0)
endif()
target_compile_definitions(version_test PRIVATE DLM_SUNDIALS_PREFIX="${DLM_SUNDIALS_PREFIX}"
  DLM_EXPECT_OPTIMISED_SUNDIALS=${_dlm_expect_optimised}
  DLM_EXPECT_SUNDIALS_VERSION="${SUNDIALS_VERSION}")
# dlm ensemble; the mpirun test runs when MPI is built in (DLM_WITH_MPI).
dlm_add_program_test(ensemble_test ensemble_test.cc)
target_link_libraries(ensemble_test PRIVATE dlm_app)
if(DLM_WITH_MPI)
  target_compile_definitions(ensemble_test PRIVATE DLM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
dlm_add_test(fault_test fault_test.cc)
dlm_add_test(rank_deficient_test rank_deficient_test.cc)
dlm_add_test(first_order_rank_deficient_test first_order_rank_deficient_test.cc)
dlm_add_test(n_four_bar_test numeric/n_four_bar_test.cc)
dlm_add_program_test(bad_input_test bad_input_test.cc)
target_compile_definitions(bad_input_test PRIVATE
                           DLM_PLOT_DIR="${PROJECT_SOURCE_DIR}/comparisons/plots")
# Simbody as a peer (cmake/DlmSimbody.cmake): built only with Simbody (DLM_WITH_SIMBODY ON, or
# AUTO and found), so that a machine without it (CI) neither builds nor runs them
# (docs/notes/simbody.md).
if(DLM_SIMBODY_BUILT)
  dlm_add_test(simbody_agreement_test numeric/simbody_agreement_test.cc)
  dlm_add_program_test(simbody_cli_test simbody_cli_test.cc)
endif()
