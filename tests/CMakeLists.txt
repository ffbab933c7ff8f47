# The GoogleTest suite. Numerical order tests live in numeric/ (style.md).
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

dlm_add_test(pendulum_exact_test pendulum_exact_test.cc)
dlm_add_test(mechanical_rhs_test mechanical_rhs_test.cc)
dlm_add_test(step_hook_test step_hook_test.cc)
dlm_add_test(butcher_tables_test butcher_tables_test.cc)
dlm_add_test(multiplier_identities_test multiplier_identities_test.cc)
dlm_add_test(erk_plugin_test erk_plugin_test.cc)
dlm_add_test(constraint_promises_test numeric/constraint_promises_test.cc)
dlm_add_test(motion_accuracy_test numeric/motion_accuracy_test.cc)
dlm_add_test(problem_classes_test numeric/problem_classes_test.cc)
dlm_add_test(adaptive_erk_test numeric/adaptive_erk_test.cc)
dlm_add_test(cvode_projection_test cvode_projection_test.cc)
dlm_add_test(ida_baseline_test ida_baseline_test.cc)
dlm_add_test(cli_test cli_test.cc)
target_compile_definitions(cli_test PRIVATE DLM_EXECUTABLE="$<TARGET_FILE:dlm_cli>")
add_dependencies(cli_test dlm_cli)

# Counts heap allocations by interposing malloc; sanitizers interpose it themselves.
if(NOT DLM_SANITIZE)
  dlm_add_test(no_allocation_test no_allocation_test.cc)
  dlm_add_test(autodiff_system_test autodiff_system_test.cc)
endif()
