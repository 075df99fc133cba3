// sim/number_text.h: numbers in output files (sweep.json/csv, study.json/csv): exact text, and
// JSON null where a figure is not finite (JSON has no infinity).
#pragma once

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

namespace uavsim {

// the shortest decimal text that reads back as exactly v (std::to_chars)
inline std::string exact_text(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// v, or null when it is infinite or NaN
inline nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace uavsim
