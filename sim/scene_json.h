// sim/scene_json.h: the JSON side of the scene reader: a reader that names the file and the key
// path in every message (unknown keys with a "did you mean", ranges with their open or closed
// bounds), and the streaming (SAX) parse that refuses a bad file where the problem appears,
// within a memory budget (docs/reliability.md). sim/scene.cpp holds the per-block readers that
// turn its values into a Scene.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <span>
#include <string>
#include <vector>

#include "models/params.h"
#include "sim/errors.h"

namespace uavsim::scene_json {

using json = nlohmann::json;
namespace fs = std::filesystem;

// the keys of a scene's top level (checked as they arrive, then again by the Reader)
extern const std::vector<const char*> kTopLevelKeys;

// "KEY: unknown key; did you mean ...? valid keys here: ..."
std::string unknown_key_message(const std::string& key, const std::vector<const char*>& allowed);

// Reads one scene file, keeping the file name for every message.
class Reader {
 public:
  explicit Reader(fs::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& msg) const {
    throw InputError(file_.string() + ": " + (path.empty() ? "" : path + ": ") + msg);
  }

  // a model-side validate() result, "<field>: <what is valid>", reported at path.field
  void fail_on(const std::string& path, const std::string& err) const {
    if (err.empty()) return;
    const auto colon = err.find(':');
    fail(join(path, err.substr(0, colon)), err.substr(colon + 2));
  }

  // unknown keys are errors: they are usually typos
  void keys(const json& j, const std::string& path,
            std::initializer_list<const char*> allowed) const {
    keys(j, path, std::vector<const char*>(allowed));
  }
  void keys(const json& j, const std::string& path, const std::vector<const char*>& allowed) const {
    if (!j.is_object())
      fail(path.empty() ? "(top level)" : path, "must be an object, got " + kind(j));
    for (auto it = j.begin(); it != j.end(); ++it) unknown_key(path, it.key(), allowed);
  }
  // refuses `key` at `path` unless it is one of `allowed`, suggesting the closest valid one
  void unknown_key(const std::string& path, const std::string& key,
                   const std::vector<const char*>& allowed) const {
    for (const char* a : allowed)
      if (key == a) return;
    fail(join(path, key), unknown_key_message(key, allowed));
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string idx(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }
  static std::string kind(const json& j) {
    if (j.is_string()) return "a string";
    if (j.is_boolean()) return "a boolean";
    if (j.is_number()) return "a number";
    if (j.is_array()) return "an array";
    if (j.is_object()) return "an object";
    return "null";
  }

  double num(const json& j, const std::string& path) const {
    if (!j.is_number())
      fail(path, "must be a number, got " + kind(j) +
                     (j.is_string() ? " (NaN and infinities are not accepted)" : ""));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "must be a finite number");
    return v;
  }

  // a number in [lo, hi] (bounds inclusive unless open_lo / open_hi)
  double num(const json& obj, const std::string& path, const char* key, double def, double lo,
             double hi, bool open_lo = false, bool open_hi = false) const {
    if (!obj.contains(key)) return def;
    const std::string p = join(path, key);
    const double v = num(obj.at(key), p);
    const ParamSpec range{key, "", def, lo, hi, open_lo, open_hi, ""};
    if (!range.in_range(v))
      fail(p, "is " + ParamSpec::number_text(v) + "; must lie in " + range.range_text());
    return v;
  }

  // a number described by a parameter table row
  double param(const json& obj, const std::string& path, const ParamSpec& spec) const {
    return num(obj, path, spec.key, spec.default_value, spec.lo, spec.hi, spec.lo_open,
               spec.hi_open);
  }

  // an object whose keys are exactly a table's (plus `extra`), each parsed and range-checked;
  // `values` starts as the defaults (or earlier values) and ends with what the object set
  void params(const json& j, const std::string& path, std::span<const ParamSpec> specs,
              std::vector<double>& values, std::initializer_list<const char*> extra = {}) const {
    std::vector<const char*> allowed(extra);
    for (const ParamSpec& p : specs) allowed.push_back(p.key);
    keys(j, path, allowed);
    for (std::size_t k = 0; k < specs.size(); ++k)
      if (j.contains(specs[k].key)) values[k] = param(j, path, specs[k]);
  }

  std::int64_t integer(const json& obj, const std::string& path, const char* key, std::int64_t def,
                       std::int64_t lo, std::int64_t hi) const {
    if (!obj.contains(key)) return def;
    const std::string p = join(path, key);
    const json& j = obj.at(key);
    if (!j.is_number_integer()) fail(p, "must be a whole number, got " + kind(j));
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      fail(p, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    const std::int64_t v = j.get<std::int64_t>();
    if (v < lo || v > hi)
      fail(p, "is " + std::to_string(v) + "; must lie in [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
    return v;
  }

  std::string str(const json& obj, const std::string& path, const char* key,
                  const std::string& def) const {
    if (!obj.contains(key)) return def;
    const json& j = obj.at(key);
    if (!j.is_string()) fail(join(path, key), "must be a string, got " + kind(j));
    return j.get<std::string>();
  }

  bool boolean(const json& obj, const std::string& path, const char* key, bool def) const {
    if (!obj.contains(key)) return def;
    const json& j = obj.at(key);
    if (!j.is_boolean()) fail(join(path, key), "must be true or false, got " + kind(j));
    return j.get<bool>();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vec(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != N)
      fail(path, "must be an array of " + std::to_string(N) + " numbers, got " +
                     (j.is_array() ? std::to_string(j.size()) + " elements" : kind(j)));
    Eigen::Matrix<double, N, 1> v;
    for (int k = 0; k < N; ++k) v[k] = num(j[k], idx(path, k));
    return v;
  }

  const json& array(const json& obj, const std::string& path, const char* key) const {
    const json& j = obj.at(key);
    if (!j.is_array()) fail(join(path, key), "must be an array, got " + kind(j));
    return j;
  }

  const fs::path& file() const { return file_; }

 private:
  fs::path file_;
};

// Bracket depth outside strings, checked before parsing so absurd nesting is refused up front.
void check_depth(const Reader& r, const std::string& text);

// the scene file's JSON tree, parsed as a stream (sim/scene_json.cpp says what it refuses early)
json parse_scene_json(const Reader& r, const std::string& text);

// an element of the parsed tree's `uavs` array as JSON (parse_scene_json keeps them packed)
json element(const json& j);

}  // namespace uavsim::scene_json
