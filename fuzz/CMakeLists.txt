# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets (clang only; configure with -DDLM_BUILD_FUZZERS=ON
# -DDLM_SANITIZE=fuzzer-no-link,address,undefined). scripts/fuzz.sh builds and runs them.
foreach(target cli_fuzz param_fuzz)
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE dlm_comparisons)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(cli_fuzz PRIVATE dlm_app)
target_link_libraries(param_fuzz PRIVATE dlm_cli_support)
