// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// DLM_SHORT_LOOPS, an attribute for functions whose loops run over the few nonzeros of one row
/// or column of J (the sparse multipliers and the fused tridiagonal sweeps): such loops are too
/// short for vector code, GCC's vectorised versions (with their set-up and remainder) cost more
/// instructions than they save, so GCC is told not to vectorise them. Empty for other compilers.
#ifndef DLM_SHORT_LOOPS_H_
#define DLM_SHORT_LOOPS_H_

#if defined(__GNUC__) && !defined(__clang__)
#define DLM_SHORT_LOOPS __attribute__((optimize("no-tree-vectorize")))
#else
#define DLM_SHORT_LOOPS
#endif

#endif  // DLM_SHORT_LOOPS_H_
