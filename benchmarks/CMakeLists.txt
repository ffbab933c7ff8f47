# SPDX-License-Identifier: BSD-3-Clause
# Google Benchmark programs. Each prints, at the end of its run, ratios against a baseline
# measured in the same run.
find_package(benchmark REQUIRED)

add_executable(step_cost_benchmark step_cost_benchmark.cc)
target_link_libraries(step_cost_benchmark PRIVATE dlm_comparisons benchmark::benchmark)
target_compile_options(step_cost_benchmark PRIVATE ${DLM_WARNINGS})

add_executable(spd_solver_benchmark spd_solver_benchmark.cc)
target_link_libraries(spd_solver_benchmark PRIVATE dlm_comparisons benchmark::benchmark)
target_compile_options(spd_solver_benchmark PRIVATE ${DLM_WARNINGS})
# support/rod_matrices.h: the rod matrices tests/spd_solver_no_allocation_test.cc uses too.
target_include_directories(spd_solver_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)

add_executable(chain_rhs_cost chain_rhs_cost.cc)
target_link_libraries(chain_rhs_cost PRIVATE dlm_comparisons)
target_compile_options(chain_rhs_cost PRIVATE ${DLM_WARNINGS})

add_executable(plugin_step_cost plugin_step_cost.cc)
target_link_libraries(plugin_step_cost PRIVATE dlm_comparisons)
target_compile_options(plugin_step_cost PRIVATE ${DLM_WARNINGS})

add_executable(rank_loss_cost rank_loss_cost.cc)
target_link_libraries(rank_loss_cost PRIVATE dlm_comparisons)
target_compile_options(rank_loss_cost PRIVATE ${DLM_WARNINGS})

# The CVODE plugin's violations and steps against CVODE with projection (not timed tests:
# docs/notes/cvode_plugin_levels.md). The user programs are the tests' (support/plugin_programs).
add_executable(cvode_plugin_levels cvode_plugin_levels.cc
               ${PROJECT_SOURCE_DIR}/tests/support/plugin_programs.cc)
target_link_libraries(cvode_plugin_levels PRIVATE dlm_comparisons)
target_include_directories(cvode_plugin_levels PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(cvode_plugin_levels PRIVATE ${DLM_WARNINGS})
add_executable(zz_diag zz_diag.cc ${PROJECT_SOURCE_DIR}/tests/support/plugin_programs.cc)
target_link_libraries(zz_diag PRIVATE dlm_comparisons)
target_include_directories(zz_diag PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_executable(zz_diag2 zz_diag2.cc)
target_link_libraries(zz_diag2 PRIVATE dlm_comparisons)
