// sim/expect.h: a scene's `expect` block checked against what a run measured.
#pragma once

#include <string>
#include <vector>

#include "sim/metrics.h"
#include "sim/scene.h"

namespace uavsim {

// one expectation, with what was measured
struct ExpectResult {
  std::string figure;    // e.g. "min_separation_m"
  std::string expected;  // e.g. ">= 100"
  std::string measured;  // e.g. "146.4"
  std::string where;     // time and pair or UAV where it happened, when known
  bool pass = false;
};

// Every expectation of scene.expect, in a fixed order. A run that did not complete fails an extra
// "completed" row.
std::vector<ExpectResult> check_expectations(const Scene& scene, const Metrics& m);

// true when every row passes
bool all_pass(const std::vector<ExpectResult>& rows);

}  // namespace uavsim
