// models/params.h: one table per family of tunable numbers (airframe limits, controller
// parameters). A row names the key (the same in code, scene files and run_scene.json), its unit,
// its default, its valid range and a line of documentation. The scene reader parses and range-
// checks every key from the table, run_scene.json writes every key back from it, and the scene
// README's tables are the same rows. Cross-field rules (speed_min <= speed_max) stay in each
// struct's validate().
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

namespace uavsim {

// one tunable number
struct ParamSpec {
  const char* key;  // e.g. "horizon_s"
  const char* unit;  // e.g. "s", "m", "1/s", "" (dimensionless)
  double default_value;
  double lo, hi;     // valid range
  bool lo_open = false, hi_open = false;  // (lo, ...] or [..., hi)
  const char* doc;   // one line

  bool in_range(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  // "(0, 60]", "(0, 1.5707963267948966)": the exact bounds, open or closed
  std::string range_text() const {
    // appended piecewise: gcc 12's -Wrestrict misfires on "literal" + std::string (PR 105329)
    std::string s(1, lo_open ? '(' : '[');
    s.append(number_text(lo)).append(", ").append(number_text(hi)).push_back(hi_open ? ')' : ']');
    return s;
  }
  // shortest text that reads back as exactly v
  static std::string number_text(double v) {
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
  }
};

// a ParamSpec bound to a double member of T: get and set by table instead of by hand
template <class T>
struct Field {
  ParamSpec spec;
  double T::*member;
};

template <class T>
std::vector<ParamSpec> specs_of(std::span<const Field<T>> fields) {
  std::vector<ParamSpec> out;
  out.reserve(fields.size());
  for (const auto& f : fields) out.push_back(f.spec);
  return out;
}

// the values of `t`'s fields, in table order
template <class T>
std::vector<double> values_of(std::span<const Field<T>> fields, const T& t) {
  std::vector<double> out;
  out.reserve(fields.size());
  for (const auto& f : fields) out.push_back(t.*f.member);
  return out;
}

// a T with its fields set from `values` (table order; values.size() == fields.size())
template <class T>
T from_values(std::span<const Field<T>> fields, std::span<const double> values, T t = {}) {
  for (std::size_t k = 0; k < fields.size() && k < values.size(); ++k)
    t.*fields[k].member = values[k];
  return t;
}

// "<key>: is V; must lie in RANGE" for the first field out of range, else ""
template <class T>
std::string check_ranges(std::span<const Field<T>> fields, const T& t) {
  for (const auto& f : fields) {
    const double v = t.*f.member;
    if (f.spec.in_range(v)) continue;
    std::string e(f.spec.key);
    e.append(": is ").append(ParamSpec::number_text(v)).append("; must be a finite number in ");
    e.append(f.spec.range_text());
    return e;
  }
  return {};
}

}  // namespace uavsim
