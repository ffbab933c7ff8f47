// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The explicit Runge–Kutta methods that dlm's stepping layer offers by name: its own fixed-step
/// methods of docs/method.md §5 (euler, heun, rk4, merson) and each ERK table built into ARKODE 6.4
/// by its enumerator name (e.g. ARKODE_DORMAND_PRINCE_7_4_5).
#ifndef DLM_BUTCHER_TABLES_H_
#define DLM_BUTCHER_TABLES_H_

#include <cstdio>  // before arkode_butcher.h, which uses FILE without including it

#include <arkode/arkode_butcher.h>

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace dlm {
namespace internal {

/// Frees a Butcher table with ARKodeButcherTable_Free.
struct ButcherTableDeleter {
  void operator()(ARKodeButcherTable table) const { ARKodeButcherTable_Free(table); }
};
/// An owned Butcher table.
using ButcherTableHandle =
    std::unique_ptr<std::remove_pointer_t<ARKodeButcherTable>, ButcherTableDeleter>;

}  // namespace internal

/// All method names accepted by MakeButcherTable, dlm's own first.
std::vector<std::string> MethodNames();

/// A new table for `name`. dlm's own tables:
///   euler   c = 0;                        b = 1                          (order 1)
///   heun    c = 0, 1;  a21 = 1;            b = 1/2, 1/2                   (order 2)
///   rk4     c = 0, 1/2, 1/2, 1;            b = 1/6, 1/3, 1/3, 1/6         (order 4)
///   merson  c = 0, 1/3, 1/3, 1/2, 1;       b = 1/6, 0, 0, 2/3, 1/6        (order 4, embedded 3:
///           d = 1/10, 0, 3/10, 2/5, 1/5)
/// Throws Error(kIllInput) for an unknown name, listing the valid ones.
internal::ButcherTableHandle MakeButcherTable(const std::string& name);

}  // namespace dlm

#endif  // DLM_BUTCHER_TABLES_H_
