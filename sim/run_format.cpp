#include "sim/run_format.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>

#include "models/demand.h"
#include "sim/input_file.h"
#include "sim/palette.h"
#include "sim/run_format_h5.h"
#include "sim/scene.h"

namespace uavsim {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- trajectory.csv ----

namespace {

constexpr TrajectoryColumn kColumns[] = {
    {"t_s", "s"},          {"uav", ""},
    {"x_m", "m"},          {"y_m", "m"},
    {"z_m", "m"},          {"pitch_rad", "rad"},
    {"yaw_rad", "rad"},    {"speed_mps", "m/s"},
    {"pitch_rate_rps", "rad/s"}, {"yaw_rate_rps", "rad/s"},
    {"f_l", ""},           {"f_pitch", ""},
    {"f_yaw", ""},         {"target_x_m", "m"},
    {"target_y_m", "m"},   {"target_z_m", "m"},
    {"phase", ""}};
constexpr std::size_t kNumColumns = std::size(kColumns);

inline void put(std::string& out, double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);  // shortest form that reads back exactly
  out.append(b, r.ptr);
}
inline void put(std::string& out, int v) {
  char b[16];
  const auto r = std::to_chars(b, b + sizeof b, v);
  out.append(b, r.ptr);
}

}  // namespace

std::span<const TrajectoryColumn> trajectory_columns() { return kColumns; }

const std::string& trajectory_csv_header() {
  static const std::string h = [] {
    std::string s;
    for (const auto& c : kColumns) {
      if (!s.empty()) s += ',';
      s += c.name;
    }
    s += '\n';
    return s;
  }();
  return h;
}

void append_csv_rows(double t_s, std::span<const std::string> uav_field,
                     std::span<const TrajectorySample> rows, std::string& out) {
  UAVSIM_DEMAND(uav_field.size() == rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TrajectorySample& r = rows[i];
    put(out, t_s);
    out += ',';
    out += uav_field[i];
    for (double v : {r.pos_m.x(), r.pos_m.y(), r.pos_m.z(), r.pitch_rad, r.yaw_rad, r.speed_mps,
                     r.pitch_rate_rps, r.yaw_rate_rps}) {
      out += ',';
      put(out, v);
    }
    for (int v : {int(r.f.f_l), int(r.f.f_pitch), int(r.f.f_yaw)}) {
      out += ',';
      put(out, v);
    }
    for (double v : {r.target_m.x(), r.target_m.y(), r.target_m.z()}) {
      out += ',';
      put(out, v);
    }
    out += ',';
    out += phase_name(r.phase);
    out += '\n';
  }
}

// ---- the trajectory hash ----

std::uint64_t hash_word(double v) {
  std::uint64_t w;
  static_assert(sizeof w == sizeof v);
  std::memcpy(&w, &v, sizeof w);
  return w;
}

std::uint64_t hash_uav(const Eigen::Vector3d& p, double pitch, double yaw, double speed,
                       double pitch_rate, double yaw_rate, Trend f, const Eigen::Vector3d& tg,
                       Phase phase) {
  std::uint64_t h = kHashSeed;
  for (double v : {p.x(), p.y(), p.z(), pitch, yaw, speed, pitch_rate, yaw_rate, tg.x(), tg.y(),
                   tg.z()})
    h = hash_fold(h, hash_word(v));
  const std::uint64_t packed = static_cast<std::uint64_t>(static_cast<std::uint8_t>(f.f_l)) |
                               static_cast<std::uint64_t>(static_cast<std::uint8_t>(f.f_pitch)) << 8 |
                               static_cast<std::uint64_t>(static_cast<std::uint8_t>(f.f_yaw)) << 16 |
                               static_cast<std::uint64_t>(phase) << 24;
  return hash_fold(h, packed);
}

std::string hash_text(std::uint64_t h) {
  char b[32];
  std::snprintf(b, sizeof b, "state64:%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string q = "\"";
  for (char c : text) {
    if (c == '"') q += '"';
    q += c;
  }
  q += '"';
  return q;
}

const char* trajectory_format_name(TrajectoryFormat f) {
  switch (f) {
    case TrajectoryFormat::kCsv:
      return "csv";
    case TrajectoryFormat::kHdf5:
      return "hdf5";
    case TrajectoryFormat::kNone:
      return "none";
  }
  return "?";
}

bool parse_trajectory_format(std::string_view s, TrajectoryFormat* out) {
  for (TrajectoryFormat f : {TrajectoryFormat::kCsv, TrajectoryFormat::kHdf5, TrajectoryFormat::kNone})
    if (s == trajectory_format_name(f)) {
      *out = f;
      return true;
    }
  return false;
}

// ---- events.jsonl ----

std::string event_line(const Event& e) {
  json j = {{"t_s", e.t_s}, {"type", e.type}};
  for (auto it = e.data.begin(); it != e.data.end(); ++it) j[it.key()] = it.value();
  return j.dump() + "\n";
}

// ---- run_scene.json ----

namespace {

// [x, y, z]
json v3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// the controller's type and every parameter's resolved value
json controller_json(const Scene& scene) {
  json c = {{"type", scene.controller.type}};
  const ControllerInfo* info = find_controller(scene.controller.type);
  const std::vector<double> values = scene.controller.resolved();
  for (std::size_t k = 0; info && k < info->params.size(); ++k) c[info->params[k].key] = values[k];
  return c;
}

// one object per UAV: id, index, priority rank, role, colour, airframe limits, start, target;
// into e (whose keys, when it held the last UAV's, are reused)
void uav_json(const Scene& scene, std::size_t i, json& e) {
  const UavSpec& u = scene.uavs[i];
  const Airframe& a = u.airframe;
  const auto& tg = scene.mission.targets_m[i];
  e["id"] = u.id;
  e["index"] = i;
  e["priority_rank"] = scene.priority.rank[i];
  e["role"] = i == 0 && scene.mission.has_formation()
                  ? "leader"
                  : (scene.mission.has_formation() ? "wingman" : "independent");
  e["color"] = to_hex(uav_color(i));
  e["collision_radius_m"] = a.collision_radius_m;
  e["speed_min_mps"] = a.speed_min_mps;
  e["speed_max_mps"] = a.speed_max_mps;
  e["accel_up_mps2"] = a.accel_up_mps2;
  e["accel_down_mps2"] = a.accel_down_mps2;
  e["pitch_rate_max_rps"] = a.pitch_rate_max_rps;
  e["yaw_rate_max_rps"] = a.yaw_rate_max_rps;
  e["pitch_limit_rad"] = a.pitch_limit_rad;
  e["start_m"] = v3(u.initial.pos_m);
  e["target_m"] = tg ? v3(*tg) : json();
}

// where the group disperses: the waypoint of a waypoint-triggered disperse event (else null)
json disperse_point_json(const Scene& scene) {
  json disperse;
  for (const auto& e : scene.mission.events)
    if (e.action == MissionEvent::Action::kDisperse && e.at_waypoint)
      disperse = v3(scene.mission.waypoints_m[*e.at_waypoint]);
  return disperse;
}

// flat ground, or the heightmap (its absolute path, extent and height range)
json scene_terrain_json(const Scene& scene) {
  if (!scene.heightmap) return {{"kind", "flat"}, {"ground_z_m", scene.terrain.ground_z_m}};
  const Heightmap& h = *scene.heightmap;
  return {{"kind", "heightmap"},
          {"heightmap", fs::absolute(scene.terrain.heightmap).string()},
          {"origin_m", {h.origin_m.x(), h.origin_m.y()}},
          {"size_m", {h.size_m.x(), h.size_m.y()}},
          {"height_min_m", h.height_min_m},
          {"height_max_m", h.height_max_m}};
}

// one object per obstacle, with the keys of its type
json obstacles_json(const Scene& scene) {
  json obs = json::array();
  for (const auto& o : scene.obstacles) {
    switch (o.type) {
      case Obstacle::Type::kSphere:
        obs.push_back({{"type", "sphere"}, {"center_m", v3(o.center_m)}, {"radius_m", o.radius_m}});
        break;
      case Obstacle::Type::kBox:
        obs.push_back({{"type", "box"},
                       {"center_m", v3(o.center_m)},
                       {"half_extents_m", v3(o.half_extents_m)}});
        break;
      case Obstacle::Type::kCylinder:
        obs.push_back({{"type", "cylinder"},
                       {"center_m", {o.center_m.x(), o.center_m.y()}},
                       {"radius_m", o.radius_m},
                       {"z_min_m", o.z_min_m},
                       {"z_max_m", o.z_max_m}});
        break;
    }
  }
  return obs;
}

// run_scene.json but its uavs array (null in its place)
json run_scene_head(const Scene& scene) {
  json j;
  j["scene"] = scene.name;
  j["scene_file"] = scene.file.string();
  j["description"] = scene.description;
  j["dt_s"] = scene.dt_s;
  j["duration_s"] = scene.duration_s;
  j["model"] = model_name(scene.model);
  j["avoidance"] = avoidance_name(scene.avoidance);
  j["seed"] = scene.seed;
  j["controller"] = controller_json(scene);
  j["uavs"] = nullptr;
  json wps = json::array();
  for (const auto& w : scene.mission.waypoints_m) wps.push_back(v3(w));
  j["waypoints_m"] = wps;
  j["disperse_point_m"] = disperse_point_json(scene);
  j["mission"] = {{"cruise_speed_mps", scene.mission.cruise_speed_mps},
                  {"waypoint_radius_m", scene.mission.waypoint_radius_m},
                  {"arrival_radius_m", scene.mission.arrival_radius_m},
                  {"loiter_radius_m", scene.mission.loiter_radius_m}};
  j["terrain"] = scene_terrain_json(scene);
  j["obstacles"] = obstacles_json(scene);
  return j;
}

}  // namespace

json run_scene_json(const Scene& scene) {
  json j = run_scene_head(scene);
  json uavs = json::array();
  for (std::size_t i = 0; i < scene.uavs.size(); ++i) {
    json e;
    uav_json(scene, i, e);
    uavs.push_back(std::move(e));
  }
  j["uavs"] = std::move(uavs);
  return j;
}

std::string run_scene_json_text(const Scene& scene) {
  return dump_with_array(run_scene_head(scene), "uavs", scene.uavs.size(),
                         [&](std::size_t i, json& e) { uav_json(scene, i, e); }) +
         "\n";
}

std::string dump_with_array(const json& top, const std::string& key, std::size_t n,
                            const std::function<void(std::size_t, json&)>& element) {
  UAVSIM_DEMAND(top.is_object() && top.contains(key) && top.at(key).is_null());
  std::string text = top.dump(2);
  // a top-level key starts its own line, two spaces in (strings hold no raw line breaks, so
  // this cannot match inside one)
  const std::string mark = "\n  " + json(key).dump() + ": null";
  const std::size_t at = text.find(mark);
  UAVSIM_DEMAND(at != std::string::npos);
  std::string array;
  if (n == 0) {
    array = "[]";
  } else {
    // what basic_json::dump(2) does for an array two spaces in, element by element, with its
    // own serializer (so the bytes are its bytes): each element four spaces in
    nlohmann::detail::serializer<json> out(nlohmann::detail::output_adapter<char>(array), ' ');
    json e;  // reused: an element's keys are allocated once, not once per UAV
    array = "[\n";
    for (std::size_t i = 0; i < n; ++i) {
      element(i, e);
      array += "    ";
      out.dump(e, true, false, 2, 4);
      array += i + 1 < n ? ",\n" : "\n";
    }
    array += "  ]";
  }
  text.replace(at + mark.size() - 4, 4, array);
  return text;
}

// ---- reading ----

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& where, const std::string& what) {
  throw InputError(file.string() + ": " + where + ": " + what);
}

// the caps on what load_run reads (memory is the user's; these only stop absurd inputs)
constexpr std::uintmax_t kMaxJsonBytes = 64u << 20;                        // run_scene, metrics
constexpr std::uintmax_t kMaxEventsBytes = std::uintmax_t{1} << 30;         // events.jsonl
constexpr std::uintmax_t kMaxTrajectoryBytes = std::uintmax_t{16} << 30;    // trajectory.csv

// a regular file's bytes (sim/input_file.h): a FIFO or a device is refused before it is opened
std::string read_regular_file(const fs::path& p, std::uintmax_t max_bytes) {
  return read_input_file(p, max_bytes, "", "file not found");
}

// json accessors: every one names the key path on failure
struct JsonCtx {
  fs::path file;
  [[noreturn]] void bad(const std::string& key, const std::string& what) const {
    fail(file, "key " + key, what);
  }
  const json& get(const json& obj, const std::string& path, const char* key) const {
    if (!obj.is_object() || !obj.contains(key)) bad(path + key, "missing");
    return obj[key];
  }
  double num(const json& v, const std::string& key) const {
    if (!v.is_number()) bad(key, "expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) bad(key, "expected a finite number");
    return d;
  }
  double num(const json& obj, const std::string& path, const char* key) const {
    return num(get(obj, path, key), path + key);
  }
  double positive(const json& obj, const std::string& path, const char* key) const {
    const double d = num(obj, path, key);
    if (!(d > 0)) bad(path + key, "must be > 0");
    return d;
  }
  std::string str(const json& obj, const std::string& path, const char* key) const {
    const json& v = get(obj, path, key);
    if (!v.is_string()) bad(path + key, "expected a string");
    return v.get<std::string>();
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const json& v, const std::string& key) const {
    if (!v.is_array() || v.size() != N)
      bad(key, "expected an array of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) out[i] = num(v[i], key + "[" + std::to_string(i) + "]");
    return out;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const json& obj, const std::string& path, const char* key) const {
    return vec<N>(get(obj, path, key), path + key);
  }
};

std::array<unsigned char, 3> parse_hex_color(const JsonCtx& c, const std::string& s,
                                             const std::string& key) {
  auto hex = [](char ch) -> int {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
  };
  if (s.size() != 7 || s[0] != '#') c.bad(key, "expected \"#rrggbb\", got \"" + s + "\"");
  std::array<unsigned char, 3> rgb{};
  for (int i = 0; i < 3; ++i) {
    const int hi = hex(s[1 + 2 * i]), lo = hex(s[2 + 2 * i]);
    if (hi < 0 || lo < 0) c.bad(key, "expected \"#rrggbb\", got \"" + s + "\"");
    rgb[i] = static_cast<unsigned char>(hi * 16 + lo);
  }
  return rgb;
}

void read_terrain(const JsonCtx& c, const json& t, RunTerrain& out) {
  const std::string kind = c.str(t, "terrain.", "kind");
  if (kind == "flat") {
    out.ground_z_m = c.num(t, "terrain.", "ground_z_m");
    return;
  }
  if (kind != "heightmap")
    c.bad("terrain.kind", "expected \"flat\" or \"heightmap\", got \"" + kind + "\"");
  out.heightmap_file = c.str(t, "terrain.", "heightmap");
  const Eigen::Vector2d origin = c.vec<2>(t, "terrain.", "origin_m");
  const Eigen::Vector2d size = c.vec<2>(t, "terrain.", "size_m");
  if (!(size.x() > 0 && size.y() > 0)) c.bad("terrain.size_m", "both sizes must be > 0");
  const double h0 = c.num(t, "terrain.", "height_min_m");
  const double h1 = c.num(t, "terrain.", "height_max_m");
  if (!(h1 > h0)) c.bad("terrain.height_max_m", "must be > height_min_m");
  try {
    // the simulator's own decoder: every heightmap a scene accepts, the renderer reads
    out.heightmap = load_heightmap_png(out.heightmap_file, origin, size, h0, h1);
  } catch (const std::runtime_error& e) {
    c.bad("terrain.heightmap", e.what());
  }
}

Obstacle read_obstacle(const JsonCtx& c, const json& o, const std::string& p) {
  const std::string type = c.str(o, p, "type");
  Obstacle ob;
  if (type == "sphere") {
    ob.type = Obstacle::Type::kSphere;
    ob.center_m = c.vec<3>(o, p, "center_m");
    ob.radius_m = c.positive(o, p, "radius_m");
  } else if (type == "box") {
    ob.type = Obstacle::Type::kBox;
    ob.center_m = c.vec<3>(o, p, "center_m");
    ob.half_extents_m = c.vec<3>(o, p, "half_extents_m");
  } else if (type == "cylinder") {
    ob.type = Obstacle::Type::kCylinder;
    const Eigen::Vector2d xy = c.vec<2>(o, p, "center_m");
    ob.center_m = {xy.x(), xy.y(), 0};
    ob.radius_m = c.positive(o, p, "radius_m");
    ob.z_min_m = c.num(o, p, "z_min_m");
    ob.z_max_m = c.num(o, p, "z_max_m");
  } else {
    c.bad(p + "type", "expected \"sphere\", \"box\" or \"cylinder\", got \"" + type + "\"");
  }
  return ob;
}

void read_run_scene_json(const fs::path& file, RunData& run) {
  const JsonCtx c{file};
  const json& j = run.scene_json;
  if (!j.is_object()) fail(file, "top level", "expected a JSON object");
  run.scene_name = c.str(j, "", "scene");
  run.dt_s = c.positive(j, "", "dt_s");
  run.duration_s = c.num(j, "", "duration_s");
  if (run.duration_s < 0) c.bad("duration_s", "must be >= 0");

  const json& uavs = c.get(j, "", "uavs");
  if (!uavs.is_array() || uavs.empty()) c.bad("uavs", "expected a non-empty array");
  run.uavs.resize(uavs.size());
  std::vector<bool> seen(uavs.size(), false);
  for (std::size_t k = 0; k < uavs.size(); ++k) {
    const json& u = uavs[k];
    const std::string p = "uavs[" + std::to_string(k) + "].";
    const double idx = c.num(u, p, "index");
    if (idx < 0 || idx >= static_cast<double>(uavs.size()) || idx != std::floor(idx))
      c.bad(p + "index", "must be an integer in 0.." + std::to_string(uavs.size() - 1));
    const auto i = static_cast<std::size_t>(idx);
    if (seen[i]) c.bad(p + "index", "duplicate index " + std::to_string(i));
    seen[i] = true;
    RunUav& info = run.uavs[i];
    info.index = i;
    info.id = c.str(u, p, "id");
    info.role = c.str(u, p, "role");
    if (info.role != "leader" && info.role != "wingman" && info.role != "independent")
      c.bad(p + "role",
            "expected \"leader\", \"wingman\" or \"independent\", got \"" + info.role + "\"");
    info.leader = info.role == "leader";
    if (u.contains("priority_rank")) {
      const double rank = c.num(u, p, "priority_rank");
      if (rank < 0 || rank >= static_cast<double>(uavs.size()) || rank != std::floor(rank))
        c.bad(p + "priority_rank", "must be an integer in 0.." + std::to_string(uavs.size() - 1));
      info.priority_rank = static_cast<int>(rank);
    }
    info.rgb = parse_hex_color(c, c.str(u, p, "color"), p + "color");
    info.collision_radius_m = c.positive(u, p, "collision_radius_m");
    info.speed_min_mps = c.num(u, p, "speed_min_mps");
    info.speed_max_mps = c.num(u, p, "speed_max_mps");
    info.pitch_rate_max_rps = c.num(u, p, "pitch_rate_max_rps");
    info.yaw_rate_max_rps = c.num(u, p, "yaw_rate_max_rps");
    info.pitch_limit_rad = c.num(u, p, "pitch_limit_rad");
    info.start_m = c.vec<3>(u, p, "start_m");
    const json& tgt = c.get(u, p, "target_m");
    if (!tgt.is_null()) info.target_m = c.vec<3>(tgt, p + "target_m");
  }

  const json& wps = c.get(j, "", "waypoints_m");
  if (!wps.is_array()) c.bad("waypoints_m", "expected an array of [x,y,z]");
  for (std::size_t k = 0; k < wps.size(); ++k)
    run.waypoints_m.push_back(c.vec<3>(wps[k], "waypoints_m[" + std::to_string(k) + "]"));
  if (j.contains("disperse_point_m") && !j["disperse_point_m"].is_null())
    run.disperse_point_m = c.vec<3>(j["disperse_point_m"], "disperse_point_m");
  if (j.contains("mission")) {  // runs before the mission block was written lack it
    const json& m = j["mission"];
    run.loiter_radius_m = c.positive(m, "mission.", "loiter_radius_m");
    run.arrival_radius_m = c.positive(m, "mission.", "arrival_radius_m");
  }
  read_terrain(c, c.get(j, "", "terrain"), run.terrain);
  if (j.contains("obstacles")) {
    const json& obs = j["obstacles"];
    if (!obs.is_array()) c.bad("obstacles", "expected an array");
    for (std::size_t k = 0; k < obs.size(); ++k)
      run.obstacles.push_back(read_obstacle(c, obs[k], "obstacles[" + std::to_string(k) + "]."));
  }
}

void read_run_scene(const fs::path& file, const std::string& text, RunData& run) {
  try {
    run.scene_json = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, out_of_range (1e999)
    fail(file, "invalid JSON", e.what());
  }
  read_run_scene_json(file, run);
}

// name of csv column k, for messages
std::string column_name(std::size_t k) { return kColumns[k].name; }

// Splits trajectory.csv into records of fields (RFC 4180: a field in double quotes may hold
// commas, newlines and doubled quotes; only the uav column is ever quoted by the writer).
class CsvCursor {
 public:
  explicit CsvCursor(std::string_view text) : t_(text) {}
  bool done() const { return pos_ >= t_.size(); }
  std::size_t line() const { return line_; }
  // reads one record into fields (views into the text, or into `unquoted` for a quoted field);
  // false at the end. Throws InputError (via the callback's file) on an unterminated quote.
  template <std::size_t N>
  std::size_t record(std::array<std::string_view, N>& fields, std::string& unquoted,
                     const fs::path& file) {
    std::size_t n = 0;
    start_line_ = line_;
    while (true) {
      std::string_view f;
      if (pos_ < t_.size() && t_[pos_] == '"') {
        unquoted.clear();
        ++pos_;
        while (true) {
          if (pos_ >= t_.size())
            fail(file, "line " + std::to_string(start_line_), "unterminated quoted field");
          const char c = t_[pos_++];
          if (c == '"') {
            if (pos_ < t_.size() && t_[pos_] == '"') {
              unquoted += '"';
              ++pos_;
              continue;
            }
            break;
          }
          if (c == '\n') ++line_;
          unquoted += c;
        }
        f = unquoted;
      } else {
        const std::size_t b = pos_;
        while (pos_ < t_.size() && t_[pos_] != ',' && t_[pos_] != '\n') ++pos_;
        f = t_.substr(b, pos_ - b);
        if (!f.empty() && f.back() == '\r' && (pos_ >= t_.size() || t_[pos_] == '\n'))
          f.remove_suffix(1);
      }
      if (n < N) fields[n] = f;
      ++n;
      if (pos_ >= t_.size()) break;
      const char sep = t_[pos_++];
      if (sep == '\n') {
        ++line_;
        break;
      }
      if (sep != ',')
        fail(file, "line " + std::to_string(start_line_), "text after a quoted field");
    }
    return n;
  }
  std::size_t record_line() const { return start_line_; }

 private:
  std::string_view t_;
  std::size_t pos_ = 0, line_ = 1, start_line_ = 1;
};

void read_trajectory_csv(const fs::path& file, const std::string& text, RunData& run) {
  const std::size_t n = run.uavs.size();
  const std::string& header_nl = trajectory_csv_header();
  const std::string_view header = std::string_view(header_nl).substr(0, header_nl.size() - 1);
  if (text.empty()) fail(file, "line 1", "empty file (expected the header)");
  {
    std::string_view first = std::string_view(text).substr(0, text.find('\n'));
    if (!first.empty() && first.back() == '\r') first.remove_suffix(1);
    if (first != header)
      fail(file, "line 1", "header must be exactly \"" + std::string(header) + "\"");
  }
  CsvCursor cur(std::string_view(text).substr(std::min(text.size(), text.find('\n') + 1)));
  run.samples.reserve(text.size() / 120);  // rows are ~120-160 bytes
  // the uav column holds the id (or, in runs written before ids, the scene index)
  std::vector<std::string> index_text(n);
  for (std::size_t i = 0; i < n; ++i) index_text[i] = std::to_string(i);
  std::array<std::string_view, kNumColumns> f;
  std::array<double, kNumColumns> v{};
  std::string unquoted;
  std::size_t row = 0;
  while (!cur.done()) {
    const std::size_t cols = cur.record(f, unquoted, file);
    const std::string where = "line " + std::to_string(cur.record_line() + 1);
    if (cols == 1 && f[0].empty()) continue;  // a blank line
    if (cols != kNumColumns)
      fail(file, where,
           "expected " + std::to_string(kNumColumns) + " fields, got " + std::to_string(cols));
    const std::size_t expect_uav = row % n;
    if (f[1] != run.uavs[expect_uav].id && f[1] != index_text[expect_uav])
      fail(file, where,
           "uav is \"" + std::string(f[1]) + "\", expected \"" + run.uavs[expect_uav].id +
               "\" (rows must be ordered by tick, then by the UAVs of run_scene.json in order)");
    for (std::size_t k = 0; k + 1 < kNumColumns; ++k) {
      if (k == 1) continue;
      const char* b = f[k].data();
      const char* e = b + f[k].size();
      const auto [p, ec] = std::from_chars(b, e, v[k]);
      if (ec != std::errc() || p != e || !std::isfinite(v[k]))
        fail(file, where,
             "column " + column_name(k) + " is not a finite number: \"" + std::string(f[k]) +
                 "\"");
    }
    if (expect_uav == 0) {
      if (!run.t_s.empty() && !(v[0] > run.t_s.back()))
        fail(file, where, "t_s must increase from tick to tick");
      run.t_s.push_back(v[0]);
    } else if (v[0] != run.t_s.back()) {
      fail(file, where, "t_s differs from the other rows of the same tick");
    }
    TrajectorySample smp;
    smp.pos_m = {v[2], v[3], v[4]};
    smp.pitch_rad = v[5];
    smp.yaw_rad = v[6];
    smp.speed_mps = v[7];
    smp.pitch_rate_rps = v[8];
    smp.yaw_rate_rps = v[9];
    for (int k = 0; k < 3; ++k)
      if (v[10 + k] != -1 && v[10 + k] != 0 && v[10 + k] != 1)
        fail(file, where, "column " + column_name(10 + k) + " must be -1, 0 or 1");
    smp.f = Trend{static_cast<std::int8_t>(v[10]), static_cast<std::int8_t>(v[11]),
                  static_cast<std::int8_t>(v[12])};
    smp.target_m = {v[13], v[14], v[15]};
    if (!parse_phase(f[16], &smp.phase))
      fail(file, where,
           "phase must be assemble, formation, disperse or loiter, got \"" + std::string(f[16]) +
               "\"");
    run.samples.push_back(smp);
    ++row;
  }
  if (row == 0) fail(file, "line 2", "no data rows");
  if (row % n != 0)
    fail(file, "line " + std::to_string(cur.line()),
         "last tick is incomplete (" + std::to_string(row % n) + " of " + std::to_string(n) +
             " uavs)");
}

int index_of_id(const RunData& run, const std::string& id) {
  for (const RunUav& u : run.uavs)
    if (u.id == id) return static_cast<int>(u.index);
  return -1;
}

void read_events(const fs::path& file, const std::string& text, RunData& run) {
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    const std::string_view line = std::string_view(text).substr(pos, e - pos);
    pos = e + 1;
    ++line_no;
    if (line.empty()) continue;
    const std::string where = "line " + std::to_string(line_no);
    json j;
    try {
      j = json::parse(line);
    } catch (const json::exception& err) {
      fail(file, where, std::string("invalid JSON: ") + err.what());
    }
    if (!j.is_object() || !j.contains("t_s") || !j["t_s"].is_number() || !j.contains("type") ||
        !j["type"].is_string())
      fail(file, where, "expected an object with a number t_s and a string type");
    Event ev;
    ev.t_s = j["t_s"].get<double>();
    ev.type = j["type"].get<std::string>();
    j.erase("t_s");
    j.erase("type");
    ev.data = std::move(j);
    run.events.push_back(std::move(ev));
  }
}

}  // namespace

// collision episodes from the collision / collision_end events
void index_collisions(RunData& run) {
  run.collisions.clear();
  const double t_end = run.t_s.empty() ? 0.0 : run.t_s.back();
  for (const Event& e : run.events) {
    const bool begin = e.type == "collision", end = e.type == "collision_end";
    if (!begin && !end) continue;
    CollisionEpisode c;
    const json* kind_j = e.data.contains("kind") ? &e.data["kind"] : nullptr;
    if (kind_j && !kind_j->is_string()) continue;  // not a kind this reader knows: not drawn
    const std::string kind = kind_j ? kind_j->get<std::string>() : "uav";
    const json* idx = e.data.contains("uav_index") ? &e.data["uav_index"] : nullptr;
    const json* ids = e.data.contains("uavs") ? &e.data["uavs"] : nullptr;
    if (kind == "uav" && idx && idx->is_array() && idx->size() == 2 &&
        (*idx)[0].is_number_integer() && (*idx)[1].is_number_integer()) {
      c.kind = CollisionEpisode::Kind::kUav;
      c.uav_a = (*idx)[0].get<int>();
      c.uav_b = (*idx)[1].get<int>();
      if (c.uav_a > c.uav_b) std::swap(c.uav_a, c.uav_b);
      if (c.uav_b >= static_cast<int>(run.uavs.size())) continue;
    } else if (kind == "uav" && ids && ids->is_array() && ids->size() == 2 &&
               (*ids)[0].is_string() && (*ids)[1].is_string()) {
      c.kind = CollisionEpisode::Kind::kUav;
      c.uav_a = index_of_id(run, (*ids)[0].get<std::string>());
      c.uav_b = index_of_id(run, (*ids)[1].get<std::string>());
      if (c.uav_a > c.uav_b) std::swap(c.uav_a, c.uav_b);
    } else if ((kind == "terrain" || kind == "obstacle") && e.data.contains("uav") &&
               e.data["uav"].is_string()) {
      c.kind = kind == "terrain" ? CollisionEpisode::Kind::kTerrain
                                 : CollisionEpisode::Kind::kObstacle;
      c.uav_a = index_of_id(run, e.data["uav"].get<std::string>());
      if (kind == "obstacle" && e.data.contains("obstacle") &&
          e.data["obstacle"].is_number_integer()) {
        const auto k = e.data["obstacle"].get<std::int64_t>();
        if (k >= 0 && k < static_cast<std::int64_t>(run.obstacles.size()))
          c.obstacle = static_cast<int>(k);
      }
    } else {
      continue;  // a kind this reader does not know: not drawn
    }
    if (c.uav_a < 0 || (c.kind == CollisionEpisode::Kind::kUav && c.uav_b < 0)) continue;
    if (begin) {
      c.t_begin_s = e.t_s;
      c.t_end_s = t_end;
      run.collisions.push_back(c);
      continue;
    }
    // the latest open episode of the same pair ends here
    for (auto it = run.collisions.rbegin(); it != run.collisions.rend(); ++it) {
      if (it->kind == c.kind && it->uav_a == c.uav_a && it->uav_b == c.uav_b &&
          it->obstacle == c.obstacle && it->t_end_s == t_end && it->t_begin_s <= e.t_s) {
        it->t_end_s = e.t_s;
        break;
      }
    }
  }
}

namespace {

double lerp_angle(double a, double b, double u) {
  const double d = std::remainder(b - a, 2 * std::numbers::pi);
  return a + u * d;
}

}  // namespace

RunData run_data_for(const Scene& scene) {
  RunData run;
  run.scene_json = run_scene_json(scene);
  // through the same reader as a file: one definition of what run_scene.json means
  read_run_scene_json(scene.file.string() + " (in memory)", run);
  return run;
}

std::uint64_t trajectory_hash(const RunData& run) {
  std::uint64_t h = kHashSeed;
  for (std::size_t k = 0; k < run.tick_count(); ++k) {
    h = hash_fold(h, hash_word(run.t_s[k]));
    for (std::size_t i = 0; i < run.uav_count(); ++i) h = hash_fold(h, hash_uav(run.at(k, i)));
  }
  return h;
}

double RunTerrain::min_z_m() const {
  if (!heightmap) return ground_z_m;
  return *std::min_element(heightmap->z_m.begin(), heightmap->z_m.end());
}

RunData parse_run(const RunFiles& files) {
  RunData run;
  run.dir = files.dir;
  read_run_scene(files.dir / "run_scene.json", files.run_scene_json, run);
  if (files.trajectory_csv)
    read_trajectory_csv(files.dir / "trajectory.csv", *files.trajectory_csv, run);
  else
    read_trajectory_h5(files.dir / "trajectory.h5", run);
  if (files.events_jsonl) read_events(files.dir / "events.jsonl", *files.events_jsonl, run);
  index_collisions(run);
  if (files.metrics_json) {
    try {
      run.metrics = json::parse(*files.metrics_json);
    } catch (const json::exception& e) {
      fail(files.dir / "metrics.json", "invalid JSON", e.what());
    }
  }
  return run;
}

RunData load_run(const fs::path& dir) {
  std::error_code ec;
  if (const std::string why = input_file_problem(dir); why != "is a directory") {
    if (why == "no such file") throw InputError(dir.string() + ": no such run directory");
    if (why.empty()) throw InputError(dir.string() + ": not a directory (a run directory is expected)");
    throw InputError(dir.string() + ": " + why + " (a run directory is expected)");
  }
  // a file is read when it is there in any form (a FIFO named events.jsonl is refused, not
  // skipped); symlink_status: a dangling or looping symlink is there too
  auto present = [&](const char* name) { return fs::exists(fs::symlink_status(dir / name, ec)); };
  RunFiles files;
  files.dir = dir;
  files.run_scene_json = read_regular_file(dir / "run_scene.json", kMaxJsonBytes);
  // trajectory.csv is named when neither it nor trajectory.h5 is there
  if (present("trajectory.csv") || !present("trajectory.h5"))
    files.trajectory_csv = read_regular_file(dir / "trajectory.csv", kMaxTrajectoryBytes);
  else
    require_regular_file(dir / "trajectory.h5", "file not found");
  if (present("events.jsonl"))
    files.events_jsonl = read_regular_file(dir / "events.jsonl", kMaxEventsBytes);
  if (present("metrics.json"))
    files.metrics_json = read_regular_file(dir / "metrics.json", kMaxJsonBytes);
  return parse_run(files);
}

void sample_at(const RunData& run, double t_s, std::vector<TrajectorySample>& out) {
  const std::size_t n = run.uav_count();
  out.resize(n);
  const auto& ts = run.t_s;
  if (t_s <= ts.front() || ts.size() == 1) {
    for (std::size_t i = 0; i < n; ++i) out[i] = run.at(0, i);
    return;
  }
  if (t_s >= ts.back()) {
    for (std::size_t i = 0; i < n; ++i) out[i] = run.at(ts.size() - 1, i);
    return;
  }
  // first tick with t > t_s, so ts[k-1] <= t_s < ts[k]
  const auto k = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t_s) - ts.begin());
  const double u = (t_s - ts[k - 1]) / (ts[k] - ts[k - 1]);
  for (std::size_t i = 0; i < n; ++i) {
    const TrajectorySample& a = run.at(k - 1, i);
    const TrajectorySample& b = run.at(k, i);
    TrajectorySample& o = out[i];
    o = a;
    if (u == 0) continue;
    o.pos_m = a.pos_m + u * (b.pos_m - a.pos_m);
    o.pitch_rad = a.pitch_rad + u * (b.pitch_rad - a.pitch_rad);
    o.yaw_rad = lerp_angle(a.yaw_rad, b.yaw_rad, u);
    o.speed_mps = a.speed_mps + u * (b.speed_mps - a.speed_mps);
    o.pitch_rate_rps = a.pitch_rate_rps + u * (b.pitch_rate_rps - a.pitch_rate_rps);
    o.yaw_rate_rps = a.yaw_rate_rps + u * (b.yaw_rate_rps - a.yaw_rate_rps);
  }
}

// ---- writing ----

namespace {

constexpr const char* kStagePrefix = ".uavsim-stage-";
constexpr const char* kLockName = ".uavsim.lock";
// the files a run owns, in the order they are moved into place: run_scene.json first (any of a
// run's files in a folder then means run_scene.json is there: foreign_entry relies on it) and
// metrics.json last (its presence marks a complete set)
constexpr const char* kRunFiles[] = {"run_scene.json", "trajectory.csv", "trajectory.h5",
                                     "events.jsonl", "metrics.json"};
constexpr std::size_t kCsvFlushBytes = 1 << 20;
// what later steps derive from a run's data; stale once a new run replaces it
constexpr const char* kDerived[] = {"frames", "plots", "video.mp4", "video.gif", "view.html"};

bool process_alive(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// the pid in NAME<sep>PID[-N...] after `prefix`, or -1
long pid_after(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0) return -1;
  long pid = -1;
  const char* b = name.data() + prefix.size();
  const auto r = std::from_chars(b, name.data() + name.size(), pid);
  return r.ec == std::errc() && r.ptr != b ? pid : -1;
}

// staging folders and temp files left by processes that died (kill -9) before they committed
void remove_stale_temps(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    long pid = pid_after(name, kStagePrefix);
    for (const char* f : kRunFiles) {
      if (pid >= 0) break;
      // older layouts: NAME.tmp.PID (trajectory, events) and NAME.tmp-PID-N (whole-file writes)
      pid = pid_after(name, std::string(f) + ".tmp.");
      if (pid < 0) pid = pid_after(name, std::string(f) + ".tmp-");
    }
    if (pid >= 0 && pid != ::getpid() && !process_alive(pid)) fs::remove_all(e.path(), ec);
  }
}

bool holds_a_run(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(dir / "metrics.json", ec) || fs::exists(dir / "run_scene.json", ec) ||
         fs::exists(dir / "trajectory.csv", ec) || fs::exists(dir / "trajectory.h5", ec);
}

// the first entry that is neither part of a run nor ours, or "" when there is none
std::string foreign_entry(const fs::path& dir) {
  if (holds_a_run(dir)) return "";  // a run directory: its other files are the user's business
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(kStagePrefix, 0) == 0 || name == kLockName) continue;
    // another run may have committed here while this looked (two runs creating one new --out):
    // what it moved in arrives run_scene.json first, so a second look tells its files apart
    return holds_a_run(dir) ? "" : name;
  }
  return "";
}

std::string os_reason(int err) {
  // "no space left on device", as the issue and users read it
  std::string s = std::strerror(err);
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

[[noreturn]] void write_failed(const fs::path& user_path, int err) {
  throw OutputError(os_reason(err) + " writing " + user_path.string());
}

// closes f, flushing it to disk; false (errno set) when any of it failed
bool close_synced(std::FILE* f) {
  bool ok = std::fflush(f) == 0;
  int err = errno;
  if (ok && ::fsync(::fileno(f)) != 0 && errno != EINVAL && errno != EROFS) {
    ok = false;
    err = errno;
  }
  if (std::fclose(f) != 0 && ok) {
    ok = false;
    err = errno;
  }
  errno = err;
  return ok;
}

struct DirLock {
  int fd = -1;
  explicit DirLock(const fs::path& dir) {
    fd = ::open((dir / kLockName).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd >= 0) ::flock(fd, LOCK_EX);
  }
  ~DirLock() {
    if (fd >= 0) ::close(fd);  // releases the lock; the empty lock file stays (harmless)
  }
};

}  // namespace

RunWriter::RunWriter(const fs::path& dir, const Options& opts, const std::string& flag)
    : opts_(opts), dir_(dir), flag_(flag) {
  UAVSIM_DEMAND(opts.record_every >= 1);
  try {
    open();
  } catch (...) {
    // nothing of this writer stays: its staging folder, the folders it created
    discard();
    throw;
  }
}

void RunWriter::open() {
  std::error_code ec;
  const fs::file_status st = fs::status(dir_, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError(flag_ + " " + dir_.string() + ": is a file, not a directory");
  if (!fs::exists(st)) {
    // remember the topmost folder this creates, so a failed run leaves no empty chain behind
    fs::path top = dir_;
    while (top.has_parent_path() && top.parent_path() != top &&
           !fs::exists(top.parent_path(), ec))
      top = top.parent_path();
    created_dir_ = true;
    created_top_ = top;
    fs::create_directories(dir_, ec);
    // another process creating the same folder at the same moment is success (EEXIST)
    if (!fs::is_directory(dir_)) {
      const int err = ec ? ec.value() : ENOTDIR;
      if (err == ENOSPC || err == EDQUOT)
        throw OutputError(os_reason(err) + " creating " + dir_.string());
      throw InputError(flag_ + " " + dir_.string() + ": cannot create directory: " +
                       os_reason(err));
    }
  }
  if (::access(dir_.c_str(), W_OK | X_OK) != 0)
    throw InputError(flag_ + " " + dir_.string() + ": directory is not writable: " +
                     os_reason(errno));
  if (!opts_.force) {
    if (const std::string f = foreign_entry(dir_); !f.empty())
      throw InputError(flag_ + " " + dir_.string() + ": holds files that are not a uavsim run (" +
                       f + "); give an empty or new directory, or add --force");
  }
  remove_stale_temps(dir_);
  static std::atomic<unsigned> counter{0};
  staging_ = dir_ / (kStagePrefix + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++));
  if (!fs::create_directory(staging_, ec) || ec) {
    const int err = ec ? ec.value() : EEXIST;
    if (err == ENOSPC || err == EDQUOT) throw OutputError(os_reason(err) + " writing " + dir_.string());
    throw InputError(flag_ + " " + dir_.string() + ": cannot write there: " + os_reason(err));
  }
  events_ = std::fopen((staging_ / "events.jsonl").c_str(), "wb");
  if (events_ && opts_.trajectory == TrajectoryFormat::kCsv) {
    csv_ = std::fopen((staging_ / "trajectory.csv").c_str(), "wb");
    if (csv_) csv_buf_ = trajectory_csv_header();
  }
  if (!events_ || (opts_.trajectory == TrajectoryFormat::kCsv && !csv_)) {
    const int err = errno;
    if (err == ENOSPC || err == EDQUOT)
      write_failed(dir_ / (events_ ? "trajectory.csv" : "events.jsonl"), err);
    throw InputError(flag_ + " " + dir_.string() + ": directory is not writable: " +
                     os_reason(err));
  }
  if (opts_.trajectory == TrajectoryFormat::kHdf5) {
    try {
      h5_ = std::make_unique<H5TrajectoryWriter>(staging_ / "trajectory.h5",
                                                 dir_ / "trajectory.h5");
    } catch (const OutputError& e) {
      throw InputError(flag_ + " " + dir_.string() + ": " + e.what());
    }
  }
}

void RunWriter::discard() {
  h5_.reset();
  if (csv_) std::fclose(csv_);
  if (events_) std::fclose(events_);
  csv_ = events_ = nullptr;
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  if (created_dir_) {
    // only folders this writer made, and only when nothing else landed in them
    for (fs::path p = dir_;; p = p.parent_path()) {
      if (!fs::is_empty(p, ec) || !fs::remove(p, ec)) break;
      if (p == created_top_ || !p.has_parent_path()) break;
    }
  }
}

RunWriter::~RunWriter() {
  if (committed_) {
    h5_.reset();
    return;
  }
  discard();
}

void RunWriter::flush_csv() {
  if (!csv_buf_.empty() && std::fwrite(csv_buf_.data(), 1, csv_buf_.size(), csv_) != csv_buf_.size())
    write_failed(dir_ / "trajectory.csv", errno);
  csv_buf_.clear();
}

void RunWriter::append_tick(double t_s, std::span<const std::string> ids,
                            std::span<const TrajectorySample> rows) {
  if (ids_.empty()) ids_.assign(ids.begin(), ids.end());
  switch (opts_.trajectory) {
    case TrajectoryFormat::kCsv:
      if (csv_ids_.empty())
        for (const std::string& id : ids) csv_ids_.push_back(csv_field(id));
      append_csv_rows(t_s, csv_ids_, rows, csv_buf_);
      if (csv_buf_.size() >= kCsvFlushBytes) flush_csv();
      break;
    case TrajectoryFormat::kHdf5:
      h5_->append(t_s, rows);
      break;
    case TrajectoryFormat::kNone:
      break;
  }
}

void RunWriter::append_event(const Event& e) {
  const std::string line = event_line(e);
  if (std::fwrite(line.data(), 1, line.size(), events_) != line.size())
    write_failed(dir_ / "events.jsonl", errno);
}

void RunWriter::write_staged(const char* name, std::string_view bytes) {
  std::FILE* f = std::fopen((staging_ / name).c_str(), "wb");
  if (!f) write_failed(dir_ / name, errno);
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int err = errno;
  if (!close_synced(f) || !ok) write_failed(dir_ / name, ok ? errno : err);
}

std::vector<std::string> RunWriter::commit(std::string_view run_scene, std::string_view metrics) {
  UAVSIM_DEMAND(!committed_ && events_);
  // everything complete on disk first: a full disk fails here, with the old set untouched
  if (csv_) {
    flush_csv();
    std::FILE* csv = csv_;
    csv_ = nullptr;
    if (!close_synced(csv)) write_failed(dir_ / "trajectory.csv", errno);
  }
  if (h5_) {
    h5_->close(ids_, opts_.record_every);
    h5_.reset();
  }
  std::FILE* events = events_;
  events_ = nullptr;
  if (!close_synced(events)) write_failed(dir_ / "events.jsonl", errno);
  write_staged("run_scene.json", run_scene);
  write_staged("metrics.json", metrics);

  // then the switch, under a lock so two runs committing at once do not interleave. The old
  // metrics.json goes first: should the process die between two renames (SIGKILL), the folder
  // holds no metrics.json, which readers take as an incomplete set, never as a complete one.
  DirLock lock(dir_);
  if (::unlink((dir_ / "metrics.json").c_str()) != 0 && errno != ENOENT)
    throw OutputError(os_reason(errno) + " replacing " + (dir_ / "metrics.json").string());
  std::vector<std::string> removed;
  std::error_code ec;
  if (holds_a_run(dir_)) {
    for (const char* d : kDerived) {
      if (!fs::exists(dir_ / d, ec)) continue;
      const bool folder = fs::is_directory(dir_ / d, ec);
      fs::remove_all(dir_ / d, ec);
      removed.emplace_back(folder ? std::string(d) + "/" : std::string(d));
    }
  }
  for (const char* f : kRunFiles) {
    // a file of the earlier set that this run does not write (trajectory.h5 after a CSV run)
    // goes, so the directory never mixes two runs
    if (!fs::exists(staging_ / f, ec)) {
      fs::remove(dir_ / f, ec);
      continue;
    }
    if (::rename((staging_ / f).c_str(), (dir_ / f).c_str()) != 0)
      throw OutputError(os_reason(errno) + " moving " + (dir_ / f).string() + " into place");
  }
  committed_ = true;
  fs::remove(staging_, ec);
  return removed;
}

}  // namespace uavsim
