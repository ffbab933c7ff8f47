# SPDX-License-Identifier: BSD-3-Clause
# The dlm program: its own commands (run, ensemble), the simulation flags they share, and main,
# which also registers the commands comparisons/ contributes (paper, compare, bench, soak). The
# commands are a library, dlm_app, so that tests can link them; the program is dlm_cli (output
# name dlm, in the top of the build tree). Headers are included as "apps/dlm/<name>.h"; nothing
# below this folder includes one (docs/architecture.md "Layers").
add_library(dlm_app
  run_command.cc
  simulation_flags.cc
  ensemble.cc
  ensemble_report.cc
  ensemble_command.cc
)
target_include_directories(dlm_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dlm_app PUBLIC dlm_comparisons dlm_cli_support CLI11::CLI11)
target_compile_options(dlm_app PRIVATE ${DLM_WARNINGS})

# dlm ensemble across processes with MPI (Debian's libopenmpi-dev) when found; without it (or
# with -DDLM_WITH_MPI=OFF) on threads only.
find_package(Threads REQUIRED)
find_package(MPI COMPONENTS CXX)
option(DLM_WITH_MPI "Run dlm ensemble across MPI ranks when started by mpirun" ${MPI_CXX_FOUND})
target_link_libraries(dlm_app PUBLIC Threads::Threads)
if(DLM_WITH_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "DLM_WITH_MPI is ON but no MPI was found: install libopenmpi-dev and "
                        "openmpi-bin, or configure with -DDLM_WITH_MPI=OFF (threads only)")
  endif()
  target_sources(dlm_app PRIVATE ensemble_mpi.cc)
  target_link_libraries(dlm_app PRIVATE MPI::MPI_CXX)
else()
  target_sources(dlm_app PRIVATE ensemble_mpi_off.cc)
endif()

add_executable(dlm_cli dlm_main.cc)
set_target_properties(dlm_cli PROPERTIES OUTPUT_NAME dlm
                                         RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(dlm_cli PRIVATE dlm_app)
target_compile_options(dlm_cli PRIVATE ${DLM_WARNINGS})
# The plot scripts beside the program, where it looks for them (apps/cli/plot_scripts.h):
# <dir of dlm>/share/dlm/plots in the build tree, <prefix>/share/dlm/plots when installed
# (cmake/DlmPackage.cmake).
add_custom_command(TARGET dlm_cli POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/comparisons/plots
          $<TARGET_FILE_DIR:dlm_cli>/share/dlm/plots
  COMMENT "Copying the plot scripts beside dlm")
