// SPDX-License-Identifier: BSD-3-Clause
// dlm's own Butcher tables and ARKODE's built-in ones by name.
#include "dlm/internal/butcher_tables.h"

#include <arkode/arkode_butcher_erk.h>

#include <sstream>

#include "dlm/error.h"

namespace dlm {
namespace {

// The enumerators of ARKODE_ERKTableID in SUNDIALS 6.4 (arkode_butcher_erk.h).
const char* const kArkodeErkNames[] = {
    "ARKODE_HEUN_EULER_2_1_2",      "ARKODE_BOGACKI_SHAMPINE_4_2_3",
    "ARKODE_ARK324L2SA_ERK_4_2_3",  "ARKODE_ZONNEVELD_5_3_4",
    "ARKODE_ARK436L2SA_ERK_6_3_4",  "ARKODE_SAYFY_ABURUB_6_3_4",
    "ARKODE_CASH_KARP_6_4_5",       "ARKODE_FEHLBERG_6_4_5",
    "ARKODE_DORMAND_PRINCE_7_4_5",  "ARKODE_ARK548L2SA_ERK_8_4_5",
    "ARKODE_VERNER_8_5_6",          "ARKODE_FEHLBERG_13_7_8",
    "ARKODE_KNOTH_WOLKE_3_3",       "ARKODE_ARK437L2SA_ERK_7_3_4",
    "ARKODE_ARK548L2SAb_ERK_8_4_5",
};

struct OwnTable {
  const char* name;
  int stages;
  int order;
  int embedded_order;  // 0: no embedding
  std::vector<double> c, A, b, d;  // A row-major s×s, strictly lower triangular
};

const std::vector<OwnTable>& OwnTables() {
  static const std::vector<OwnTable> tables = {
      {"euler", 1, 1, 0, {0.0}, {0.0}, {1.0}, {}},
      {"heun", 2, 2, 0, {0.0, 1.0}, {0.0, 0.0, 1.0, 0.0}, {0.5, 0.5}, {}},
      {"rk4", 4, 4, 0, {0.0, 0.5, 0.5, 1.0},
       {0.0, 0.0, 0.0, 0.0,  //
        0.5, 0.0, 0.0, 0.0,  //
        0.0, 0.5, 0.0, 0.0,  //
        0.0, 0.0, 1.0, 0.0},
       {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6}, {}},
      {"merson", 5, 4, 3, {0.0, 1.0 / 3, 1.0 / 3, 0.5, 1.0},
       {0.0,     0.0,     0.0,      0.0, 0.0,  //
        1.0 / 3, 0.0,     0.0,      0.0, 0.0,  //
        1.0 / 6, 1.0 / 6, 0.0,      0.0, 0.0,  //
        1.0 / 8, 0.0,     3.0 / 8,  0.0, 0.0,  //
        0.5,     0.0,     -1.5,     2.0, 0.0},
       {1.0 / 6, 0.0, 0.0, 2.0 / 3, 1.0 / 6},
       {0.1, 0.0, 0.3, 0.4, 0.2}},
  };
  return tables;
}

}  // namespace

std::vector<std::string> MethodNames() {
  std::vector<std::string> names;
  for (const OwnTable& t : OwnTables()) names.emplace_back(t.name);
  for (const char* n : kArkodeErkNames) names.emplace_back(n);
  return names;
}

internal::ButcherTableHandle MakeButcherTable(const std::string& name) {
  for (const OwnTable& t : OwnTables()) {
    if (name != t.name) continue;
    ARKodeButcherTable table = ARKodeButcherTable_Create(
        t.stages, t.order, t.embedded_order, const_cast<double*>(t.c.data()),
        const_cast<double*>(t.A.data()), const_cast<double*>(t.b.data()),
        t.d.empty() ? nullptr : const_cast<double*>(t.d.data()));
    if (table == nullptr) throw Error(ReturnCode::kInternal, "ARKODE refused the table " + name);
    return internal::ButcherTableHandle(table);
  }
  for (const char* n : kArkodeErkNames) {
    if (name != n) continue;
    ARKodeButcherTable table = ARKodeButcherTable_LoadERKByName(n);
    if (table == nullptr) throw Error(ReturnCode::kInternal, "ARKODE has no table " + name);
    return internal::ButcherTableHandle(table);
  }
  std::ostringstream os;
  os << "unknown method '" << name << "'; valid methods:";
  for (const std::string& n : MethodNames()) os << ' ' << n;
  throw Error(ReturnCode::kIllInput, os.str());
}

}  // namespace dlm
