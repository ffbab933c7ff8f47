# SPDX-License-Identifier: BSD-3-Clause
# dlm_cli_support: what the command lines of the dlm program (apps/dlm/) and of comparisons'
# commands (paper, compare, bench, soak) share — CSV files, the progress line, the directory of
# the plot scripts, --param parsing, text escaping. It knows no problem, baseline or command and
# depends on the core only (dlm::Error); headers are included as "apps/cli/<name>.h".
add_library(dlm_cli_support
  csv_file.cc
  progress.cc
  plot_scripts.cc
  param_parse.cc
  text_escape.cc
)
target_include_directories(dlm_cli_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dlm_cli_support PUBLIC dlm_internal)
target_compile_options(dlm_cli_support PRIVATE ${DLM_WARNINGS})
