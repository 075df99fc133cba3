#include "sim/scene_json.h"

#include <algorithm>
#include <cctype>
#include <string_view>

#include "sim/metrics.h"
#include "sim/scene.h"

namespace uavsim::scene_json {

// the keys of a scene's top level (checked as they arrive, then again by the Reader)
const std::vector<const char*> kTopLevelKeys = {
    "name",     "description", "dt_s",      "duration_s",     "seed",
    "model",    "avoidance",   "controller", "airframe",      "planner",
    "mission",  "uavs",        "priority_order", "terrain",   "obstacles",
    "separation_watch_m",      "expect",    "sweep"};

namespace {


constexpr int kMaxDepth = 64;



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

}  // namespace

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

namespace {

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
// Each element of the top-level `uavs` array that is an object is kept packed (MessagePack, in
// a binary value: about the bytes of its text) once it is complete, not as a tree (about 5x its
// text): a 100 000-UAV scene is then a 20 MB file whose tree fits the budget. element() unpacks
// one for reading; the values are the same (MessagePack keeps every JSON number type exactly).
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
    const std::size_t before = used_;
    json* j = place(json::object(), kObject);
    stack_.push_back({j, {}, 0, before});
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
    const Frame done = std::move(stack_.back());
    stack_.pop_back();
    if (stack_.size() == 2 && stack_[0].key == "uavs" && stack_[1].j->is_array()) {
      // a complete uavs[i]: packed, and charged for its packed bytes instead of its tree
      std::vector<std::uint8_t> bytes = json::to_msgpack(*done.j);
      used_ = done.used_before;
      charge(kScalar + kBinary + bytes.size());
      *done.j = json::binary(std::move(bytes));
    }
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
  // a binary value: its byte container (a vector and a subtype) and malloc's block header
  static constexpr std::size_t kBinary = 48;

  struct Frame {
    json* j;
    std::string key;    // objects: the key being read
    std::size_t n = 0;  // arrays: elements so far
    std::size_t used_before = 0;  // objects: the budget used before this one began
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
        p += '[';
        p += std::to_string(f.n - 1);
        p += ']';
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

}  // namespace

json element(const json& j) {
  if (!j.is_binary()) return j;
  return json::from_msgpack(j.get_binary());
}

json parse_scene_json(const Reader& r, const std::string& text) {
  SceneSax sax(r, text.size());
  if (!json::sax_parse(text, &sax, json::input_format_t::json, /*strict=*/true,
                       /*ignore_comments=*/true))
    r.fail("", "malformed JSON: " + sax.parse_error_text());
  return std::move(sax.root());
}

}  // namespace uavsim::scene_json
