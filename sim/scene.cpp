#include "sim/scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <span>
#include <sstream>

#include "planner/formation.h"
#include "sim/input_file.h"
#include "sim/metrics.h"

namespace uavsim {

using nlohmann::json;
namespace fs = std::filesystem;

std::optional<double> Expectations::get(const std::string& key) const {
  const auto it = want.find(key);
  return it == want.end() ? std::nullopt : std::optional<double>(it->second);
}

std::int64_t Scene::ticks() const {
  return static_cast<std::int64_t>(std::llround(duration_s / dt_s));
}

namespace {

constexpr int kMaxDepth = 64;
constexpr std::uintmax_t kMaxFileBytes = 64u << 20;

// the keys of a scene's top level (checked as they arrive, then again by the Reader)
const std::vector<const char*> kTopLevelKeys = {
    "name",     "description", "dt_s",      "duration_s",     "seed",
    "model",    "avoidance",   "controller", "airframe",      "planner",
    "mission",  "uavs",        "priority_order", "terrain",   "obstacles",
    "separation_watch_m",      "expect",    "sweep"};

// optimal string alignment distance (Levenshtein plus adjacent transpositions), ignoring case:
// "yaw_dge" is one edit from "yaw_deg"
std::size_t edit_distance(std::string_view a, std::string_view b) {
  auto low = [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> d((n + 1) * (m + 1));
  auto at = [&](std::size_t i, std::size_t k) -> std::size_t& { return d[i * (m + 1) + k]; };
  for (std::size_t i = 0; i <= n; ++i) at(i, 0) = i;
  for (std::size_t k = 0; k <= m; ++k) at(0, k) = k;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t k = 1; k <= m; ++k) {
      const std::size_t cost = low(a[i - 1]) == low(b[k - 1]) ? 0 : 1;
      at(i, k) = std::min({at(i - 1, k) + 1, at(i, k - 1) + 1, at(i - 1, k - 1) + cost});
      if (i > 1 && k > 1 && low(a[i - 1]) == low(b[k - 2]) && low(a[i - 2]) == low(b[k - 1]))
        at(i, k) = std::min(at(i, k), at(i - 2, k - 2) + 1);
    }
  return at(n, m);
}

// "unknown key; did you mean `yaw_deg`? valid keys here: id, position_m, ..." (the suggestion
// only when one valid key is close: within a third of the longer name, at least 1, at most 3
// edits; or the typed key is a prefix of exactly one valid key, like dt for dt_s)
std::string unknown_key_message(const std::string& key, const std::vector<const char*>& allowed) {
  std::string list, best;
  std::size_t best_d = std::string::npos;
  int prefixed = 0;
  std::string prefix_of;
  for (const char* a : allowed) {
    list += std::string(list.empty() ? "" : ", ") + a;
    const std::string_view v(a);
    const std::size_t d = edit_distance(key, v);
    if (d < best_d) {
      best_d = d;
      best = a;
    }
    if (key.size() >= 2 && v.size() > key.size() && v.substr(0, key.size()) == key) {
      ++prefixed;
      prefix_of = a;
    }
  }
  const std::size_t limit =
      std::clamp<std::size_t>(std::max(key.size(), best.size()) / 3, 1, 3);
  std::string hint;
  if (best_d <= limit)
    hint = best;
  else if (prefixed == 1)
    hint = prefix_of;
  std::string msg = "unknown key; ";
  if (!hint.empty()) msg.append("did you mean `").append(hint).append("`? ");
  return msg.append("valid keys here: ").append(list);
}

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
void check_depth(const Reader& r, const std::string& text) {
  int depth = 0, line = 1;
  bool in_str = false, esc = false;
  for (char c : text) {
    if (c == '\n') ++line;
    if (in_str) {
      if (esc)
        esc = false;
      else if (c == '\\')
        esc = true;
      else if (c == '"')
        in_str = false;
      continue;
    }
    if (c == '"')
      in_str = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth)
        r.fail("", "nesting deeper than " + std::to_string(kMaxDepth) + " levels at line " +
                       std::to_string(line) + "; a scene needs a handful");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

// Builds the scene's JSON tree event by event (nlohmann's SAX interface) so that some errors are
// found as they arrive, before the rest of the file is built into memory:
//   - an unknown top-level key (`{"zz": [...60 MB...]}` fails at "zz");
//   - a key given twice in one object (nlohmann's own parser keeps the last one silently);
//   - more than kMaxUavs UAVs;
//   - a tree that would take more memory than a scene of this size can need: each value costs
//     what nlohmann's containers allocate for it (estimated below, on the high side), and the
//     total may not exceed 1.5 x the file + 32 MiB. With the file's own bytes, and what the
//     estimate misses (vector growth, malloc's slack), that keeps the peak while reading any
//     scene under 4 x its size + 64 MB (tests/faults: Item5_Memory).
class SceneSax : public nlohmann::json_sax<json> {
 public:
  SceneSax(const Reader& r, std::size_t text_bytes)
      : r_(r), budget_(text_bytes + text_bytes / 2 + (std::size_t{32} << 20)) {}

  json& root() { return root_; }
  const std::string& parse_error_text() const { return error_; }

  bool null() override { return put(json(nullptr), kScalar); }
  bool boolean(bool v) override { return put(json(v), kScalar); }
  bool number_integer(number_integer_t v) override { return put(json(v), kScalar); }
  bool number_unsigned(number_unsigned_t v) override { return put(json(v), kScalar); }
  bool number_float(number_float_t v, const string_t&) override { return put(json(v), kScalar); }
  bool string(string_t& v) override {
    const std::size_t heap = v.size() > 15 ? v.size() + 17 : 0;
    return put(json(std::move(v)), kScalar + heap);
  }
  bool binary(binary_t&) override { return put(json(nullptr), kScalar); }  // not in JSON text

  bool start_object(std::size_t) override {
    json* j = place(json::object(), kObject);
    stack_.push_back({j, {}, 0});
    return true;
  }
  bool key(string_t& k) override {
    Frame& f = stack_.back();
    if (f.j->contains(k)) r_.fail(path_with(k), "duplicate key; a JSON object gives each key once "
                                                "(the later value would silently replace the earlier)");
    if (stack_.size() == 1) r_.unknown_key("", k, kTopLevelKeys);
    charge(kMember + (k.size() > 15 ? k.size() + 17 : 0));
    f.key = k;
    slot_ = &(*f.j)[k];
    return true;
  }
  bool end_object() override {
    stack_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override {
    json* j = place(json::array(), kArray);
    stack_.push_back({j, {}, 0});
    return true;
  }
  bool end_array() override {
    stack_.pop_back();
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    // parse_error, and out_of_range for numbers beyond double (1e999)
    error_ = e.what();
    if (const auto b = error_.find("] "); error_.rfind("[json.exception", 0) == 0 && b != std::string::npos)
      error_ = error_.substr(b + 2);
    return false;
  }

 private:
  // what nlohmann's tree costs per value (64-bit libstdc++, with malloc's 16 bytes a block): a
  // json is 16 bytes, held in a vector that may be twice too long; an object is a std::map (48
  // bytes) whose every member is a 96-byte node; an array a std::vector (24 bytes)
  static constexpr std::size_t kScalar = 32, kObject = 32 + 64, kMember = 112, kArray = 32 + 40;

  struct Frame {
    json* j;
    std::string key;    // objects: the key being read
    std::size_t n = 0;  // arrays: elements so far
  };

  void charge(std::size_t bytes) {
    used_ += bytes;
    if (used_ > budget_)
      r_.fail("", "too large for a scene: its values would take more than " +
                      std::to_string(budget_ >> 20) +
                      " MiB in memory (a scene file may take 1.5x its size + 32 MiB); at " +
                      path_with(""));
  }

  // where the next value goes; counts array elements (and refuses a UAV too many)
  json* place(json&& v, std::size_t cost) {
    charge(cost);
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Frame& f = stack_.back();
    if (f.j->is_object()) {
      *slot_ = std::move(v);
      return slot_;
    }
    ++f.n;
    if (stack_.size() == 2 && stack_[0].key == "uavs" && f.n > kMaxUavs)
      r_.fail("uavs", "holds more than " + std::to_string(kMaxUavs) + " UAVs; at most " +
                          std::to_string(kMaxUavs) + " are supported");
    f.j->push_back(std::move(v));
    return &f.j->back();
  }
  bool put(json&& v, std::size_t cost) {
    place(std::move(v), cost);
    return true;
  }

  // the key path of the value being read (plus `key` inside the innermost object)
  std::string path_with(const std::string& key) const {
    std::string p;
    for (std::size_t k = 0; k < stack_.size(); ++k) {
      const Frame& f = stack_[k];
      const bool last = k + 1 == stack_.size();
      if (f.j->is_object()) {
        const std::string& name = last ? key : f.key;
        if (name.empty()) continue;
        if (!p.empty()) p += '.';
        p += name;
      } else if (f.n > 0) {
        p += "[" + std::to_string(f.n - 1) + "]";
      }
    }
    return p.empty() ? "(top level)" : p;
  }

  const Reader& r_;
  json root_;
  std::vector<Frame> stack_;
  json* slot_ = nullptr;
  std::size_t used_ = 0, budget_;
  std::string error_;
};

json parse_scene_json(const Reader& r, const std::string& text) {
  SceneSax sax(r, text.size());
  if (!json::sax_parse(text, &sax, json::input_format_t::json, /*strict=*/true,
                       /*ignore_comments=*/true))
    r.fail("", "malformed JSON: " + sax.parse_error_text());
  return std::move(sax.root());
}

void read_airframe(const Reader& r, const json& j, const std::string& path, Airframe& a) {
  const auto fields = airframe_fields();
  std::vector<double> values = values_of(fields, a);
  r.params(j, path, specs_of(fields), values);
  a = from_values(fields, std::span<const double>(values), a);
  // cross-field rules (speed_min <= speed_init <= speed_max)
  r.fail_on(path, a.validate());
}

// "controller": {"type": NAME, ...its parameters}; the legacy "planner" block holds the apf's
void read_controller(const Reader& r, const json& root, ControllerSpec& spec) {
  const json* cj = root.contains("controller") ? &root.at("controller") : nullptr;
  const json* pj = root.contains("planner") ? &root.at("planner") : nullptr;
  if (cj) {
    if (!cj->is_object()) r.fail("controller", "must be an object, got " + Reader::kind(*cj));
    spec.type = r.str(*cj, "controller", "type", "apf");
  }
  const ControllerInfo* info = find_controller(spec.type);
  if (!info)
    r.fail("controller.type",
           "unknown controller '" + spec.type + "'; built-in: " + controller_names() +
               " (`uavsim controllers` lists them)");
  std::vector<double> values;
  for (const ParamSpec& p : info->params) values.push_back(p.default_value);
  if (pj) {
    if (spec.type != "apf")
      r.fail("planner", "holds parameters of the apf controller, but controller.type is '" +
                            spec.type + "'; move them into the controller block or drop them");
    r.params(*pj, "planner", info->params, values);
  }
  if (cj) {
    if (pj)
      for (const ParamSpec& p : info->params)
        if (cj->contains(p.key) && pj->contains(p.key))
          r.fail(Reader::join("controller", p.key),
                 "is also given in the planner block; give it once");
    r.params(*cj, "controller", info->params, values, {"type"});
  }
  if (info->validate) r.fail_on(cj ? "controller" : "planner", info->validate(values));
  spec.values = std::move(values);
}

FormationDef read_formation(const Reader& r, const json& j, const std::string& path,
                            int n_wingmen) {
  r.keys(j, path, {"shape", "spacing_m", "angle_deg", "slots_body_m"});
  FormationDef f;
  if (j.contains("slots_body_m")) {
    if (j.contains("shape"))
      r.fail(Reader::join(path, "shape"), "give either shape or slots_body_m, not both");
    const json& s = r.array(j, path, "slots_body_m");
    const std::string sp = Reader::join(path, "slots_body_m");
    for (std::size_t k = 0; k < s.size(); ++k)
      f.slots_body_m.push_back(r.vec<3>(s[k], Reader::idx(sp, k)));
    if (static_cast<int>(f.slots_body_m.size()) != n_wingmen)
      r.fail(sp, "has " + std::to_string(f.slots_body_m.size()) + " slots; the scene has " +
                     std::to_string(n_wingmen) + " wingmen (uavs[1..])");
    f.name = "custom";
    return f;
  }
  if (!j.contains("shape")) r.fail(path, "needs a shape (or slots_body_m)");
  f.name = r.str(j, path, "shape", "v");
  const double spacing = r.num(j, path, "spacing_m", 200.0, 0, 1e6, true);
  const double angle = r.num(j, path, "angle_deg", 45.0, 0, 90, true);
  const auto& names = formation_shape_names();
  if (std::find(names.begin(), names.end(), f.name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    r.fail(Reader::join(path, "shape"), "unknown shape '" + f.name + "'; valid: " + list);
  }
  f.spacing_m = spacing;
  f.angle_deg = angle;
  const std::string err = make_slots(f.name, n_wingmen, spacing, angle, f.slots_body_m);
  if (!err.empty()) r.fail(Reader::join(path, "shape"), err);
  return f;
}

void check_formation(const Reader& r, const Scene& s, const FormationDef& f,
                     const std::string& path) {
  double rmax = 0;
  for (const auto& u : s.uavs) rmax = std::max(rmax, u.airframe.collision_radius_m);
  const double d = min_slot_separation(f.slots_body_m);
  if (d < 2 * rmax) {
    std::ostringstream os;
    os << "infeasible formation: two members would be " << d
       << " m apart; slots must be at least 2 R_o = " << 2 * rmax << " m apart";
    r.fail(path, os.str());
  }
}

TerrainSpec read_terrain(const Reader& r, const json& j, const std::string& path,
                         std::optional<Heightmap>& hm) {
  r.keys(j, path,
         {"ground_z_m", "heightmap", "origin_m", "size_m", "height_min_m", "height_max_m"});
  TerrainSpec t;
  t.ground_z_m = r.num(j, path, "ground_z_m", 0.0, -1e5, 1e5);
  if (!j.contains("heightmap")) {
    for (const char* k : {"origin_m", "size_m", "height_min_m", "height_max_m"})
      if (j.contains(k))
        r.fail(Reader::join(path, k), "only valid together with terrain.heightmap");
    return t;
  }
  if (j.contains("ground_z_m"))
    r.fail(Reader::join(path, "ground_z_m"), "give either ground_z_m or heightmap");
  t.kind = TerrainSpec::Kind::kHeightmap;
  const std::string rel = r.str(j, path, "heightmap", "");
  if (rel.empty()) r.fail(Reader::join(path, "heightmap"), "must name a PNG file");
  t.heightmap = fs::path(rel).is_absolute() ? fs::path(rel) : r.file().parent_path() / rel;
  for (const char* k : {"size_m", "height_max_m"})
    if (!j.contains(k)) r.fail(Reader::join(path, k), "is required with a heightmap");
  const Eigen::Vector2d origin = j.contains("origin_m")
                                     ? r.vec<2>(j.at("origin_m"), Reader::join(path, "origin_m"))
                                     : Eigen::Vector2d::Zero();
  const Eigen::Vector2d size = r.vec<2>(j.at("size_m"), Reader::join(path, "size_m"));
  if (size.x() <= 0 || size.y() <= 0 || size.maxCoeff() > 1e7)
    r.fail(Reader::join(path, "size_m"), "both extents must lie in (0, 1e7] m");
  const double h0 = r.num(j, path, "height_min_m", 0.0, -1e5, 1e5);
  const double h1 = r.num(j, path, "height_max_m", 0.0, -1e5, 1e5);
  if (!(h1 > h0)) r.fail(Reader::join(path, "height_max_m"), "must be greater than height_min_m");
  try {
    hm = load_heightmap_png(t.heightmap, origin, size, h0, h1);
  } catch (const std::runtime_error& e) {
    r.fail(Reader::join(path, "heightmap"), e.what());
  }
  return t;
}

Obstacle read_obstacle(const Reader& r, const json& j, const std::string& path) {
  r.keys(j, path, {"type", "center_m", "radius_m", "half_extents_m", "z_min_m", "z_max_m"});
  Obstacle o;
  const std::string type = r.str(j, path, "type", "");
  auto need = [&](const char* k) {
    if (!j.contains(k)) r.fail(Reader::join(path, k), "is required for a " + type);
  };
  auto refuse = [&](std::initializer_list<const char*> ks) {
    for (const char* k : ks)
      if (j.contains(k)) r.fail(Reader::join(path, k), "does not apply to a " + type);
  };
  need("center_m");
  if (type == "sphere") {
    refuse({"half_extents_m", "z_min_m", "z_max_m"});
    need("radius_m");
    o.type = Obstacle::Type::kSphere;
    o.center_m = r.vec<3>(j.at("center_m"), Reader::join(path, "center_m"));
    o.radius_m = r.num(j, path, "radius_m", 0, 0, 1e6, true);
  } else if (type == "box") {
    refuse({"radius_m", "z_min_m", "z_max_m"});
    need("half_extents_m");
    o.type = Obstacle::Type::kBox;
    o.center_m = r.vec<3>(j.at("center_m"), Reader::join(path, "center_m"));
    o.half_extents_m = r.vec<3>(j.at("half_extents_m"), Reader::join(path, "half_extents_m"));
    if (o.half_extents_m.minCoeff() <= 0)
      r.fail(Reader::join(path, "half_extents_m"), "every half extent must be > 0");
  } else if (type == "cylinder") {
    refuse({"half_extents_m"});
    need("radius_m");
    need("z_max_m");
    o.type = Obstacle::Type::kCylinder;
    const Eigen::Vector2d c = r.vec<2>(j.at("center_m"), Reader::join(path, "center_m"));
    o.center_m << c.x(), c.y(), 0.0;
    o.radius_m = r.num(j, path, "radius_m", 0, 0, 1e6, true);
    o.z_min_m = r.num(j, path, "z_min_m", 0.0, -1e5, 1e5);
    o.z_max_m = r.num(j, path, "z_max_m", 0.0, -1e5, 1e5);
    if (!(o.z_max_m > o.z_min_m))
      r.fail(Reader::join(path, "z_max_m"), "must be greater than z_min_m");
  } else {
    r.fail(Reader::join(path, "type"), "must be \"sphere\", \"box\" or \"cylinder\"");
  }
  if (o.center_m.cwiseAbs().maxCoeff() > 1e8)
    r.fail(Reader::join(path, "center_m"), "must lie within 1e8 m of the origin");
  if (o.half_extents_m.maxCoeff() > 1e6)
    r.fail(Reader::join(path, "half_extents_m"), "every half extent must be <= 1e6 m");
  return o;
}

// every key is a row of the metrics table (sim/metrics.h)
void read_expect(const Reader& r, const json& j, const std::string& path, Expectations& e) {
  std::vector<const char*> allowed;
  for (const MetricDef& d : metric_defs())
    if (d.expect_key) allowed.push_back(d.expect_key);
  r.keys(j, path, allowed);
  for (const MetricDef& d : metric_defs()) {
    if (!d.expect_key || !j.contains(d.expect_key)) continue;
    if (d.op == ExpectOp::kAllArrive) {
      if (r.boolean(j, path, d.expect_key, true)) e.want[d.expect_key] = 1;
    } else if (d.integral) {
      e.want[d.expect_key] = static_cast<double>(r.integer(j, path, d.expect_key, 0, 0, 1000000000));
    } else {
      e.want[d.expect_key] = r.num(j, path, d.expect_key, 0, 0, 1e9);
    }
  }
}

SweepSpec read_sweep(const Reader& r, const json& j, const std::string& path) {
  r.keys(j, path,
         {"position_jitter_m", "yaw_jitter_deg", "speed_jitter_mps", "min_start_separation_m",
          "min_time_to_conflict_s", "runs"});
  SweepSpec s;
  if (j.contains("position_jitter_m")) {
    s.position_jitter_m =
        r.vec<3>(j.at("position_jitter_m"), Reader::join(path, "position_jitter_m"));
    if (s.position_jitter_m.minCoeff() < 0 || s.position_jitter_m.maxCoeff() > 1e6)
      r.fail(Reader::join(path, "position_jitter_m"), "each jitter must lie in [0, 1e6] m");
  }
  s.yaw_jitter_deg = r.num(j, path, "yaw_jitter_deg", 0.0, 0, 180);
  s.speed_jitter_mps = r.num(j, path, "speed_jitter_mps", 0.0, 0, 1e4);
  s.min_start_separation_m = r.num(j, path, "min_start_separation_m", 0.0, 0, 1e7);
  s.min_time_to_conflict_s = r.num(j, path, "min_time_to_conflict_s", 0.0, 0, 1e5);
  s.runs = static_cast<int>(r.integer(j, path, "runs", 100, 1, 1000000));
  return s;
}

void read_mission(const Reader& r, const json& j, const std::string& path, Scene& s) {
  r.keys(
      j, path,
      {"formation", "waypoints_m", "waypoint_radius_m", "cruise_speed_mps", "assembly_tolerance_m",
       "assembly_speed_tolerance_mps", "arrival_radius_m", "loiter_radius_m", "events",
       "turn_speed_margin_mps", "turn_rate_fraction", "turn_accel_fraction"});
  Mission& m = s.mission;
  const int n_wing = static_cast<int>(s.uavs.size()) - 1;
  if (j.contains("formation")) {
    const std::string fp = Reader::join(path, "formation");
    m.formations.push_back(read_formation(r, j.at("formation"), fp, n_wing));
    check_formation(r, s, m.formations.back(), fp);
  }
  if (j.contains("waypoints_m")) {
    const json& w = r.array(j, path, "waypoints_m");
    const std::string wp = Reader::join(path, "waypoints_m");
    for (std::size_t k = 0; k < w.size(); ++k) {
      m.waypoints_m.push_back(r.vec<3>(w[k], Reader::idx(wp, k)));
      if (m.waypoints_m.back().cwiseAbs().maxCoeff() > 1e8)
        r.fail(Reader::idx(wp, k), "must lie within 1e8 m of the origin");
    }
  }
  m.waypoint_radius_m = r.num(j, path, "waypoint_radius_m", m.waypoint_radius_m, 0, 1e6, true);
  m.cruise_speed_mps = r.num(j, path, "cruise_speed_mps", m.cruise_speed_mps, 0, 1e7, true);
  m.assembly_tolerance_m =
      r.num(j, path, "assembly_tolerance_m", m.assembly_tolerance_m, 0, 1e6, true);
  m.assembly_speed_tolerance_mps =
      r.num(j, path, "assembly_speed_tolerance_mps", m.assembly_speed_tolerance_mps, 0, 1e6, true);
  m.arrival_radius_m = r.num(j, path, "arrival_radius_m", m.arrival_radius_m, 0, 1e7, true);
  m.loiter_radius_m = r.num(j, path, "loiter_radius_m", m.loiter_radius_m, 0, 1e7, true);
  m.turn_speed_margin_mps =
      r.num(j, path, "turn_speed_margin_mps", m.turn_speed_margin_mps, 0, 1e6);
  m.turn_rate_fraction = r.num(j, path, "turn_rate_fraction", m.turn_rate_fraction, 0, 1, true);
  m.turn_accel_fraction = r.num(j, path, "turn_accel_fraction", m.turn_accel_fraction, 0, 1, true);
  if (m.has_formation() && m.waypoints_m.empty())
    r.fail(Reader::join(path, "waypoints_m"),
           "a formation needs at least one waypoint for the lead plane");

  if (j.contains("events")) {
    const json& ev = r.array(j, path, "events");
    const std::string ep = Reader::join(path, "events");
    for (std::size_t k = 0; k < ev.size(); ++k) {
      const std::string p = Reader::idx(ep, k);
      const json& e = ev[k];
      r.keys(e, p, {"at_time_s", "at_waypoint", "action", "formation", "uav", "mode"});
      MissionEvent me;
      if (e.contains("at_time_s") == e.contains("at_waypoint"))
        r.fail(p, "needs exactly one trigger: at_time_s or at_waypoint");
      if (e.contains("at_time_s")) me.at_time_s = r.num(e, p, "at_time_s", 0, 0, 1e9);
      if (e.contains("at_waypoint")) {
        if (m.waypoints_m.empty())
          r.fail(Reader::join(p, "at_waypoint"), "the mission has no waypoints_m");
        me.at_waypoint = static_cast<int>(r.integer(
            e, p, "at_waypoint", 0, 0, static_cast<std::int64_t>(m.waypoints_m.size()) - 1));
      }
      const std::string action = r.str(e, p, "action", "");
      if (action != "lose")
        for (const char* key : {"uav", "mode"})
          if (e.contains(key))
            r.fail(Reader::join(p, key), "only applies to action \"lose\"");
      if (action == "lose") {
        if (e.contains("formation"))
          r.fail(Reader::join(p, "formation"), "does not apply to action \"lose\"");
        if (!e.contains("uav"))
          r.fail(Reader::join(p, "uav"), "is required for action \"lose\" (the id of the UAV lost)");
        const std::string id = r.str(e, p, "uav", "");
        std::string ids;
        for (std::size_t i = 0; i < s.uavs.size(); ++i) {
          if (s.uavs[i].id == id) me.uav = static_cast<int>(i);
          if (i < 12) ids += (ids.empty() ? "" : ", ") + s.uavs[i].id;
        }
        if (s.uavs.size() > 12) ids += ", ...";
        if (me.uav < 0)
          r.fail(Reader::join(p, "uav"), "names no UAV: '" + id + "' (the scene's ids: " + ids + ")");
        for (const MissionEvent& o : m.events)
          if (o.action == MissionEvent::Action::kLose && o.uav == me.uav)
            r.fail(Reader::join(p, "uav"), "'" + id + "' is already lost by an earlier event");
        const std::string mode = r.str(e, p, "mode", "fly_on");
        if (mode != "fly_on" && mode != "remove")
          r.fail(Reader::join(p, "mode"), "must be \"fly_on\" (straight and level, the default) or \"remove\" (leaves the world), got \"" + mode + "\"");
        me.remove = mode == "remove";
        me.action = MissionEvent::Action::kLose;
      } else if (action == "disperse") {
        me.action = MissionEvent::Action::kDisperse;
        if (e.contains("formation"))
          r.fail(Reader::join(p, "formation"), "does not apply to action \"disperse\"");
      } else if (action == "formation") {
        if (!m.has_formation())
          r.fail(Reader::join(p, "action"), "a formation change needs mission.formation first");
        if (!e.contains("formation"))
          r.fail(Reader::join(p, "formation"), "is required for action \"formation\"");
        const std::string fp = Reader::join(p, "formation");
        m.formations.push_back(read_formation(r, e.at("formation"), fp, n_wing));
        check_formation(r, s, m.formations.back(), fp);
        me.action = MissionEvent::Action::kFormation;
        me.formation = static_cast<int>(m.formations.size()) - 1;
      } else {
        r.fail(Reader::join(p, "action"), "must be \"disperse\", \"formation\" or \"lose\"");
      }
      m.events.push_back(me);
    }
  }
}

}  // namespace

void apply_overrides(Scene& s, const SceneOverrides& ov) {
  if (ov.dt_s) {
    if (!std::isfinite(*ov.dt_s) || *ov.dt_s <= 0 || *ov.dt_s > 1.0)
      throw InputError("--dt: must lie in (0, 1] seconds");
    s.dt_s = *ov.dt_s;
  }
  if (ov.duration_s) {
    if (!std::isfinite(*ov.duration_s) || *ov.duration_s <= 0 || *ov.duration_s > 1e6)
      throw InputError("--duration: must lie in (0, 1e6] seconds");
    s.duration_s = *ov.duration_s;
  }
  if (ov.model && !parse_model(*ov.model, &s.model))
    throw InputError("--model: must be \"paper\" or \"pointmass\", got \"" + *ov.model + "\"");
  if (ov.controller && *ov.controller != s.controller.type) {
    if (!find_controller(*ov.controller))
      throw InputError("--controller: unknown controller '" + *ov.controller +
                       "'; built-in: " + controller_names() + " (`uavsim controllers` lists them)");
    // the scene's parameters belong to its own controller: another one starts from its defaults
    s.controller = ControllerSpec{*ov.controller, {}};
    s.controller.values = s.controller.resolved();
  }
  if (ov.avoidance && !parse_avoidance(*ov.avoidance, &s.avoidance))
    throw InputError(std::string("--avoidance: must be one of ") + avoidance_names() + ", got \"" +
                     *ov.avoidance + "\"");
  if (ov.seed) s.seed = *ov.seed;
  if (s.ticks() < 1) throw InputError("--duration: must cover at least one tick of dt_s");
  if (s.ticks() > 100'000'000)
    throw InputError("--duration: more than 1e8 ticks; raise --dt or shorten it");
}

void validate_scene(const Scene& s) {
  const Reader r(s.file);
  const Mission& m = s.mission;
  for (std::size_t i = 0; i < s.uavs.size(); ++i) {
    const UavSpec& u = s.uavs[i];
    const std::string p = Reader::idx("uavs", i);
    const Airframe& a = u.airframe;
    if (u.initial.speed_mps < a.speed_min_mps || u.initial.speed_mps > a.speed_max_mps)
      r.fail(p + ".speed_mps", "must lie within the airframe's [speed_min_mps, speed_max_mps]");
    if (std::abs(u.initial.pitch_rad) > a.pitch_limit_rad)
      r.fail(p + ".pitch_deg", "must lie within the airframe's pitch_limit_rad");
    for (std::size_t j = 0; j < i; ++j) {
      const double d = (u.initial.pos_m - s.uavs[j].initial.pos_m).norm();
      const double need = a.collision_radius_m + s.uavs[j].airframe.collision_radius_m;
      if (d < need) {
        std::ostringstream os;
        os << "starts " << d << " m from uavs[" << j << "] ('" << s.uavs[j].id
           << "'): their collision spheres overlap (need >= " << need << " m)";
        r.fail(p + ".position_m", os.str());
      }
    }
    // the cruise and orbit must be flyable by everyone: the lead plane flies the route at the
    // cruise speed; a wingman must also be able to fly faster and slower than its slot, which
    // moves at about that speed (the leader has no slot, so the margin is not asked of it)
    const double margin = m.turn_speed_margin_mps;
    const std::string who = p + " ('" + u.id + "')";
    if (m.has_formation() && i > 0 &&
        (m.cruise_speed_mps < a.speed_min_mps + margin ||
         m.cruise_speed_mps > a.speed_max_mps - margin)) {
      std::ostringstream os;
      os << "is " << m.cruise_speed_mps << " m/s; must lie in [" << a.speed_min_mps + margin
         << ", " << a.speed_max_mps - margin << "] m/s so that the wingman " << who
         << " can fly faster and slower than its slot (its speed range [" << a.speed_min_mps
         << ", " << a.speed_max_mps << "] m/s narrowed by mission.turn_speed_margin_mps = "
         << margin << " m/s at each end)";
      r.fail("mission.cruise_speed_mps", os.str());
    }
    if ((!m.has_formation() || i == 0) &&
        (m.cruise_speed_mps < a.speed_min_mps || m.cruise_speed_mps > a.speed_max_mps)) {
      std::ostringstream os;
      os << "is " << m.cruise_speed_mps << " m/s; must lie within the speed range ["
         << a.speed_min_mps << ", " << a.speed_max_mps << "] m/s of "
         << (m.has_formation() ? "the lead plane " : "") << who;
      r.fail("mission.cruise_speed_mps", os.str());
    }
    const double turn_r = m.cruise_speed_mps / a.yaw_rate_max_rps;
    if (m.loiter_radius_m < 1.25 * turn_r) {
      std::ostringstream os;
      os << "must be at least " << 1.25 * turn_r << " m: 1.25 x the turn radius of " << p
         << " at the cruise speed (cruise_speed_mps / yaw_rate_max_rps = " << turn_r << " m)";
      r.fail("mission.loiter_radius_m", os.str());
    }
  }
  bool disperses = !m.has_formation();
  for (const auto& e : m.events)
    disperses = disperses || e.action == MissionEvent::Action::kDisperse;
  if (disperses) {
    for (std::size_t i = 0; i < s.uavs.size(); ++i)
      if (!m.targets_m[i])
        r.fail(Reader::idx("uavs", i) + ".target_m",
               "is required: the mission disperses (every UAV flies to its own target area)");
  }
}

Scene parse_scene(const std::string& text, const fs::path& file, const SceneOverrides& ov) {
  const Reader r(file);
  check_depth(r, text);
  const json root = parse_scene_json(r, text);
  r.keys(root, "", kTopLevelKeys);

  Scene s;
  s.file = file;
  s.name = r.str(root, "", "name", file.stem().string());
  s.description = r.str(root, "", "description", "");
  s.dt_s = r.num(root, "", "dt_s", s.dt_s, 0, 1.0, true);
  s.duration_s = r.num(root, "", "duration_s", s.duration_s, 0, 1e6, true);
  s.seed = static_cast<std::uint64_t>(r.integer(root, "", "seed", 1, 0, INT64_MAX));
  {
    const std::string model = r.str(root, "", "model", "paper");
    if (!parse_model(model, &s.model)) r.fail("model", "must be one of " + model_names());
    const std::string av = r.str(root, "", "avoidance", "priority");
    if (!parse_avoidance(av, &s.avoidance))
      r.fail("avoidance", std::string("must be one of ") + avoidance_names());
  }
  s.separation_watch_m = r.num(root, "", "separation_watch_m", s.separation_watch_m, 0, 1e7, true);
  read_controller(r, root, s.controller);

  Airframe base;
  if (root.contains("airframe")) read_airframe(r, root.at("airframe"), "airframe", base);

  // uavs, in priority order by default
  if (!root.contains("uavs")) r.fail("uavs", "is required: an array of UAVs, the lead plane first");
  const json& ua = r.array(root, "", "uavs");
  if (ua.empty()) r.fail("uavs", "must hold at least one UAV");
  if (ua.size() > kMaxUavs)
    r.fail("uavs", "holds " + std::to_string(ua.size()) + " UAVs; at most " +
                       std::to_string(kMaxUavs) + " are supported");
  std::map<std::string, int> ids;
  for (std::size_t i = 0; i < ua.size(); ++i) {
    const std::string p = Reader::idx("uavs", i);
    const json& u = ua[i];
    r.keys(u, p, {"id", "position_m", "yaw_deg", "pitch_deg", "speed_mps", "target_m", "airframe"});
    UavSpec spec;
    spec.id = r.str(u, p, "id", "uav" + std::to_string(i));
    if (spec.id.empty()) r.fail(p + ".id", "must not be empty");
    if (auto [it, fresh] = ids.emplace(spec.id, static_cast<int>(i)); !fresh)
      r.fail(p + ".id",
             "duplicate id '" + spec.id + "' (also uavs[" + std::to_string(it->second) + "])");
    spec.airframe = base;
    if (u.contains("airframe")) read_airframe(r, u.at("airframe"), p + ".airframe", spec.airframe);
    if (!u.contains("position_m")) r.fail(p + ".position_m", "is required");
    spec.initial.pos_m = r.vec<3>(u.at("position_m"), p + ".position_m");
    if (spec.initial.pos_m.cwiseAbs().maxCoeff() > 1e8)
      r.fail(p + ".position_m", "must lie within 1e8 m of the origin");
    spec.initial.yaw_rad =
        wrap_angle(r.num(u, p, "yaw_deg", 0.0, -360, 360) * std::numbers::pi / 180);
    spec.initial.pitch_rad = r.num(u, p, "pitch_deg", 0.0, -89, 89) * std::numbers::pi / 180;
    spec.initial.speed_mps = r.num(u, p, "speed_mps", spec.airframe.speed_init_mps, 0, 1e7, true);
    s.mission.targets_m.push_back(u.contains("target_m") ? std::optional<Eigen::Vector3d>(r.vec<3>(
                                                               u.at("target_m"), p + ".target_m"))
                                                         : std::nullopt);
    if (s.mission.targets_m.back() && s.mission.targets_m.back()->cwiseAbs().maxCoeff() > 1e8)
      r.fail(p + ".target_m", "must lie within 1e8 m of the origin");
    s.uavs.push_back(spec);
  }

  // explicit priority order
  s.priority = Priority::by_index(static_cast<int>(s.uavs.size()));
  if (root.contains("priority_order")) {
    const json& po = r.array(root, "", "priority_order");
    if (po.size() != s.uavs.size())
      r.fail("priority_order",
             "must list every UAV id exactly once (" + std::to_string(s.uavs.size()) + " ids)");
    std::vector<int> order;
    std::set<int> seen;
    for (std::size_t k = 0; k < po.size(); ++k) {
      const std::string p = Reader::idx("priority_order", k);
      if (!po[k].is_string()) r.fail(p, "must be a UAV id string");
      const auto it = ids.find(po[k].get<std::string>());
      if (it == ids.end()) r.fail(p, "unknown UAV id '" + po[k].get<std::string>() + "'");
      if (!seen.insert(it->second).second) r.fail(p, "id '" + it->first + "' is listed twice");
      order.push_back(it->second);
    }
    s.priority = Priority::from_order(order);
  }

  if (root.contains("mission")) read_mission(r, root.at("mission"), "mission", s);
  if (root.contains("terrain"))
    s.terrain = read_terrain(r, root.at("terrain"), "terrain", s.heightmap);
  if (root.contains("obstacles")) {
    const json& ob = r.array(root, "", "obstacles");
    for (std::size_t k = 0; k < ob.size(); ++k)
      s.obstacles.push_back(read_obstacle(r, ob[k], Reader::idx("obstacles", k)));
  }
  if (root.contains("expect")) read_expect(r, root.at("expect"), "expect", s.expect);
  if (root.contains("sweep")) s.sweep = read_sweep(r, root.at("sweep"), "sweep");

  validate_scene(s);
  // the tick count, named by the file's keys (apply_overrides names the flags)
  if (s.ticks() < 1) r.fail("duration_s", "must cover at least one tick of dt_s");
  if (s.ticks() > 100'000'000)
    r.fail("duration_s", "is more than 1e8 ticks of dt_s; raise dt_s or shorten it");
  apply_overrides(s, ov);
  return s;
}

Scene load_scene(const fs::path& file, const SceneOverrides& ov) {
  // a regular file only (a FIFO must not block, /dev/zero must not fill memory), size checked
  // before a byte is read
  if (const std::string why = input_file_problem(file); why == "is a directory")
    throw InputError(file.string() + ": is a directory, not a scene file");
  const std::string text =
      read_input_file(file, kMaxFileBytes, "not a scene file: scenes are far smaller",
                      "no such scene file");
  return parse_scene(text, file, ov);
}

}  // namespace uavsim
