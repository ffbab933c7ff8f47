// SPDX-License-Identifier: BSD-3-Clause
// Tests of the method tables: dlm's own tables have the order they claim (ARKODE's own order
// check), every listed name loads, and an unknown name is refused with the list of valid ones.
#include "dlm/internal/butcher_tables.h"

#include <gtest/gtest.h>

#include <iostream>

#include "dlm/error.h"

namespace dlm {
namespace {

TEST(ButcherTables, OwnTablesHaveTheirStatedOrder) {
  const struct {
    const char* name;
    int order;
    int embedded;
  } cases[] = {{"euler", 1, 0}, {"heun", 2, 0}, {"rk4", 4, 0}, {"merson", 4, 3}};
  for (const auto& c : cases) {
    internal::ButcherTableHandle table = MakeButcherTable(c.name);
    int q = 0, p = 0;
    const int flag = ARKodeButcherTable_CheckOrder(table.get(), &q, &p, nullptr);
    std::cout << c.name << ": ARKODE measures order " << q << ", embedding " << p << "\n";
    EXPECT_GE(flag, 0) << c.name;
    EXPECT_EQ(q, c.order) << c.name;
    if (c.embedded > 0) {
      EXPECT_EQ(p, c.embedded) << c.name;
    }
    double weights = 0.0;
    for (int i = 0; i < table->stages; ++i) weights += table->b[i];
    EXPECT_NEAR(weights, 1.0, 1e-15) << c.name;
  }
}

TEST(ButcherTables, EveryListedNameLoads) {
  const std::vector<std::string> names = MethodNames();
  EXPECT_GE(names.size(), 19u);
  for (const std::string& name : names) {
    internal::ButcherTableHandle table = MakeButcherTable(name);
    ASSERT_NE(table, nullptr) << name;
    EXPECT_GE(table->stages, 1) << name;
  }
}

TEST(ButcherTables, UnknownNameListsTheValidOnes) {
  try {
    MakeButcherTable("rk5");
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ReturnCode::kIllInput);
    const std::string what = e.what();
    EXPECT_NE(what.find("'rk5'"), std::string::npos);
    EXPECT_NE(what.find("merson"), std::string::npos);
    EXPECT_NE(what.find("ARKODE_DORMAND_PRINCE_7_4_5"), std::string::npos);
  }
}

}  // namespace
}  // namespace dlm
