# SPDX-License-Identifier: BSD-3-Clause
# FindLDL: SuiteSparse's LDL (a simplicial sparse L D Lᵀ factorisation), as the imported target
# LDL::LDL (how: DlmFindSuiteSparse.cmake), so that what links against it names a target, not
# the path of the library on the building machine.
#
# Defines LDL_FOUND, LDL_INCLUDE_DIR, LDL_LIBRARIES and the imported target LDL::LDL.
include(${CMAKE_CURRENT_LIST_DIR}/DlmFindSuiteSparse.cmake)
dlm_find_suitesparse(LDL ldl.h ldl)
