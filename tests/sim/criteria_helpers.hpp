// The criteria table (sim/criteria.hpp) in the tests: a criterion the table marks met is
// checked; one it marks not met yet is the body of a `[!shouldfail]` test case, which passes
// while the criterion fails and fails as soon as it is met (then mark it met in the table and
// drop the tag).
#pragma once

#include "sim/criteria.hpp"

#include <catch2/catch.hpp>

namespace ars::sim::testing {

/// Checks criterion `id` on a run of its experiment; the table must mark it met.
inline void check_criterion(const std::string& id, const Scenario& s, const Summary& summary) {
  const Criterion& c = criterion(id);
  INFO(c.id << ": " << c.claim(s, summary));
  REQUIRE(c.met_now);  // the table says not met yet: the test case is to be [!shouldfail]
  const Verdict v = c.judge(s, summary);
  INFO("measured: " << v.measured);
  CHECK(v.met);
}

/// The body of the `[!shouldfail]` test case of criterion `id`, which the table marks not met
/// yet: fails while the criterion is not met. When the table marks it met, passes (and so
/// fails the test case), as when the criterion starts being met.
inline void expect_unmet(const std::string& id, const Scenario& s, const Summary& summary) {
  const Criterion& c = criterion(id);
  INFO(c.id << ": " << c.claim(s, summary));
  if (c.met_now) {
    WARN(c.id << " is marked met in the criteria table: drop [!shouldfail] from its test");
    return;
  }
  const Verdict v = c.judge(s, summary);
  INFO("measured: " << v.measured);
  if (v.met) WARN(c.id << " is met now: mark it met in sim/criteria.cpp, drop [!shouldfail]");
  CHECK(v.met);
}

}  // namespace ars::sim::testing
