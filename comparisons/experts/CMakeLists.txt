# SPDX-License-Identifier: BSD-3-Clause
# The experts' hand-written IDA programs (C99, SUNDIALS and libm only; no dlm code), built next
# to the dlm program, which runs them in `dlm bench experts` against the project's IDA baseline.
foreach(problem andrews pendulum)
  add_executable(expert_ida_${problem} expert_ida_${problem}.c)
  set_target_properties(expert_ida_${problem} PROPERTIES
    C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_compile_options(expert_ida_${problem} PRIVATE -Wall -Wextra -Wpedantic)
  target_link_libraries(expert_ida_${problem} PRIVATE SUNDIALS::ida m)
endforeach()
