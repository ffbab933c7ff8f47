# SPDX-License-Identifier: BSD-3-Clause
# FindKLU: SuiteSparse's KLU sparse LU and the libraries it needs (AMD, COLAMD, BTF,
# SuiteSparse_config), as the imported target KLU::KLU (how: DlmFindSuiteSparse.cmake).
#
# Defines KLU_FOUND, KLU_INCLUDE_DIR, KLU_LIBRARIES and the imported target KLU::KLU.
include(${CMAKE_CURRENT_LIST_DIR}/DlmFindSuiteSparse.cmake)
dlm_find_suitesparse(KLU klu.h klu amd colamd btf suitesparseconfig)
