#include "sim/expect.h"

#include <cmath>
#include <cstdio>

namespace uavsim {

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "none";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

std::vector<ExpectResult> check_expectations(const Scene& s, const Metrics& m) {
  std::vector<ExpectResult> out;
  if (!m.completed)
    out.push_back({"completed", "true", "false (" + m.stop_reason + ")", "", false});
  // the table's rows, in its order
  for (const MetricDef& d : metric_defs()) {
    if (!d.expect_key) continue;
    const std::optional<double> want = s.expect.get(d.expect_key);
    if (!want) continue;
    const MetricValue v = d.value(m);
    ExpectResult r;
    r.figure = d.key;
    r.where = d.where ? d.where(m, s) : "";
    switch (d.op) {
      case ExpectOp::kAtMost:
        r.expected = "<= " + (d.integral ? std::to_string(static_cast<long long>(*want)) : num(*want));
        r.pass = v.has && v.v <= *want;
        break;
      case ExpectOp::kAtLeast:
        r.expected = ">= " + num(*want);
        r.pass = v.has && v.v >= *want;
        break;
      case ExpectOp::kAllArrive:
        r.expected = std::to_string(m.expected_arrivals());
        r.pass = m.all_arrived();
        break;
      case ExpectOp::kNone:
        continue;
    }
    if (!v.has)
      r.measured = std::string(d.key) == "assembly_time_s" || std::string(d.key) == "reassembly_time_s" ? "never" : "none";
    else
      r.measured = d.integral ? std::to_string(static_cast<long long>(std::llround(v.v))) : num(v.v);
    if (d.op != ExpectOp::kAllArrive && std::string(d.key) != "min_separation_m" &&
        std::string(d.key) != "collisions")
      r.where.clear();
    out.push_back(std::move(r));
  }
  return out;
}

bool all_pass(const std::vector<ExpectResult>& rows) {
  for (const auto& r : rows)
    if (!r.pass) return false;
  return true;
}

}  // namespace uavsim
