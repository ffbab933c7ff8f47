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

# The chain through the C API (the public dlm::dlm, as a user's program links it) against
# `dlm run` on the same chain, which it runs.
add_executable(c_api_chain_cost c_api_chain_cost.cc)
target_link_libraries(c_api_chain_cost PRIVATE dlm::dlm)
target_include_directories(c_api_chain_cost PRIVATE ${PROJECT_SOURCE_DIR}/adapters/examples)
target_compile_definitions(c_api_chain_cost PRIVATE DLM_EXECUTABLE="$<TARGET_FILE:dlm_cli>")
target_compile_options(c_api_chain_cost PRIVATE ${DLM_WARNINGS})
add_dependencies(c_api_chain_cost dlm_cli)

# The CVODE plugin's violations and steps against CVODE with projection (not timed tests:
# docs/notes/cvode_plugin_levels.md). The user programs are the tests' (support/plugin_programs).
add_executable(cvode_plugin_levels cvode_plugin_levels.cc
               ${PROJECT_SOURCE_DIR}/tests/support/plugin_programs.cc)
target_link_libraries(cvode_plugin_levels PRIVATE dlm_comparisons)
target_include_directories(cvode_plugin_levels PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(cvode_plugin_levels PRIVATE ${DLM_WARNINGS})
