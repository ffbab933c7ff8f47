# SPDX-License-Identifier: BSD-3-Clause
# Simbody 3.7 as a multibody peer (docs/notes/simbody.md): the solvers simbody-cartesian and
# simbody-pin of `dlm run` and `dlm compare` (comparisons/baselines/simbody_*.cc) and their test.
# DLM_WITH_SIMBODY is ON, OFF or AUTO (the default): ON when DLM_SIMBODY_PREFIX (default
# /opt/dlm/simbody-3.7, the prefix of scripts/build_simbody.sh) holds Simbody's CMake config,
# decided again at every configure (a build tree configured before Simbody was built picks it
# up); -DDLM_WITH_SIMBODY=ON fails without Simbody, OFF leaves it out. Without it the
# solvers do not exist (comparisons/baselines/simbody_off.cc) and the test is not built, so that
# machines without Simbody (CI) build and test everything else.
set(DLM_SIMBODY_PREFIX /opt/dlm/simbody-3.7 CACHE PATH
    "Prefix of the Simbody 3.7 to compare with (scripts/build_simbody.sh installs it there)")
set(DLM_WITH_SIMBODY AUTO CACHE STRING
    "Build the Simbody solvers simbody-cartesian and simbody-pin: ON, OFF or AUTO (when found)")
set_property(CACHE DLM_WITH_SIMBODY PROPERTY STRINGS AUTO ON OFF)
set(_dlm_simbody_config ${DLM_SIMBODY_PREFIX}/lib/cmake/simbody/SimbodyConfig.cmake)
if(DLM_WITH_SIMBODY STREQUAL "AUTO")
  if(EXISTS ${_dlm_simbody_config})
    set(_dlm_with_simbody ON)
  else()
    set(_dlm_with_simbody OFF)
  endif()
elseif(DLM_WITH_SIMBODY)
  set(_dlm_with_simbody ON)
else()
  set(_dlm_with_simbody OFF)
endif()
# For tests/CMakeLists.txt: whether the Simbody tests are built.
set(DLM_SIMBODY_BUILT ${_dlm_with_simbody})

if(_dlm_with_simbody)
  find_package(Simbody 3.7 REQUIRED CONFIG PATHS ${DLM_SIMBODY_PREFIX} NO_DEFAULT_PATH)
  message(STATUS "dlm: Simbody ${Simbody_VERSION} from ${DLM_SIMBODY_PREFIX}: the solvers "
                 "simbody-cartesian and simbody-pin are built")
  target_sources(dlm_comparisons PRIVATE comparisons/baselines/simbody_model.cc
                                         comparisons/baselines/simbody_stepper.cc)
  # Simbody's headers as system headers: dlm's warnings are not for them.
  target_include_directories(dlm_comparisons SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
  target_link_libraries(dlm_comparisons PRIVATE ${Simbody_LIBRARIES})
  # libSimTKmath exports the N_V*, Dense*, Band* functions of the old SUNDIALS it bundles for
  # CPodes. The dynamic linker binds a symbol to the first library in the program's NEEDED list
  # that defines it, and CMake puts Simbody before libsundials_core: SUNDIALS' own calls then
  # land in Simbody's copies and crash. SUNDIALS' libraries go first on the link line
  # (link options precede the libraries), so they win for every caller.
  if(TARGET SUNDIALS::core_shared)
    set(_dlm_sundials_first core)
  else()
    set(_dlm_sundials_first generic)
  endif()
  # (--no-as-needed: there, before any object, nothing is needed yet.)
  target_link_options(dlm_comparisons INTERFACE "LINKER:--push-state,--no-as-needed")
  foreach(_lib IN ITEMS ${_dlm_sundials_first} nvecserial arkode cvode ida)
    target_link_options(dlm_comparisons INTERFACE "$<TARGET_FILE:SUNDIALS::${_lib}_shared>")
  endforeach()
  target_link_options(dlm_comparisons INTERFACE "LINKER:--pop-state")
  list(APPEND CMAKE_INSTALL_RPATH ${DLM_SIMBODY_PREFIX}/lib)
else()
  if(EXISTS ${_dlm_simbody_config})
    set(_dlm_simbody_why "DLM_WITH_SIMBODY=OFF")
  else()
    set(_dlm_simbody_why "no Simbody in ${DLM_SIMBODY_PREFIX}; scripts/build_simbody.sh builds it")
  endif()
  message(STATUS "dlm: without Simbody (${_dlm_simbody_why}): no solvers simbody-cartesian, "
                 "simbody-pin")
  target_sources(dlm_comparisons PRIVATE comparisons/baselines/simbody_off.cc)
endif()
