// The report's table of active constraints: with many inner-loop cases (the shipped Fig. 3 job
// has 96, up to 8 rows each) it lists every row of (38) and the specifications, the inner rows
// with the largest multipliers, and counts the rest in one line.
#include "sim/tune/report.hpp"

#include <catch2/catch.hpp>

#include <fmt/format.h>

#include <string>

using namespace ars::tune;
using Catch::Matchers::Contains;

TEST_CASE("the active-constraint table lists the largest inner multipliers and counts the rest",
          "[report]") {
  TuningResult t;
  auto add = [&](const std::string& name, double g, double lambda) {
    t.constraint_names.push_back(name);
    t.g.push_back(g);
    t.g_upper.push_back(1 - 1e-7);
    t.lambda.push_back(lambda);
  };
  add("38b", 0.5, 0);                 // inactive: not listed
  add("38a", 0.8999, 2e-3);           // active
  add("spec rotor <= 1", 0.9995, 0);  // within 1e-3: active
  // 30 cases of 3 rows: row 1 inactive (0.9), rows 2 and 3 at 0.99947 (the slow poles) with
  // multipliers j * 1e-5 (case 30, row 3 the largest).
  for (int c = 1; c <= 30; ++c)
    for (int r = 1; r <= 3; ++r)
      add(fmt::format("inner case {} |lambda_{}| <= 1", c, r), r == 1 ? 0.9 : 0.99947,
          r == 1 ? 0 : (2 * c + r) * 1e-5);
  const std::string s = active_constraints_table(t);
  INFO(s);
  CHECK_THAT(s, Contains("| 38a |"));
  CHECK_THAT(s, Contains("| spec rotor <= 1 |"));
  CHECK_FALSE(s.find("| 38b |") != std::string::npos);
  CHECK_THAT(s, Contains("of the inner loop's 60 active rows the 8 with the largest"));
  // The eight largest: cases 30..27, rows 3 and 2 (a cell's '|' escaped).
  for (int c = 27; c <= 30; ++c)
    for (int r = 2; r <= 3; ++r)
      CHECK_THAT(s, Contains(fmt::format("| inner case {} \\|lambda_{}\\| <= 1 |", c, r)));
  CHECK_FALSE(s.find("inner case 26 \\|lambda_3") != std::string::npos);
  CHECK_FALSE(s.find("lambda_1") != std::string::npos);
  // The rest: 52 rows of cases 1..26, the largest multiplier case 26 row 3's, 55e-5.
  CHECK_THAT(s, Contains("| 52 more inner-loop rows, of 26 cases | 0.99947 to 0.99947 | 1 | at "
                         "most 5.500e-04 |"));
  // 2 + 8 + 1 table rows and the header's two lines.
  size_t lines = 0;
  for (char ch : s) lines += ch == '\n';
  CHECK(lines == 2 + 2 + 2 + 8 + 1 + 1);
}
