#include "sim/scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <span>
#include <sstream>

#include "planner/formation.h"
#include "sim/input_file.h"
#include "sim/metrics.h"
#include "sim/scene_json.h"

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

constexpr std::uintmax_t kMaxFileBytes = 64u << 20;

using scene_json::Reader;
using scene_json::check_depth;
using scene_json::parse_scene_json;
using scene_json::kTopLevelKeys;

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
  if (!within_world(o.center_m)) r.fail(Reader::join(path, "center_m"), kWithinWorld);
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

// mission.waypoints_m: the lead plane's route, each within 1e8 m of the origin
void read_waypoints(const Reader& r, const json& j, const std::string& path, Mission& m) {
  const json& w = r.array(j, path, "waypoints_m");
  const std::string wp = Reader::join(path, "waypoints_m");
  for (std::size_t k = 0; k < w.size(); ++k) {
    m.waypoints_m.push_back(r.vec<3>(w[k], Reader::idx(wp, k)));
    if (!within_world(m.waypoints_m.back())) r.fail(Reader::idx(wp, k), kWithinWorld);
  }
}

// the mission's radii, speeds, tolerances and turn fractions (each keeps its default if absent)
void read_mission_numbers(const Reader& r, const json& j, const std::string& path, Mission& m) {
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
}

// an event's trigger: exactly one of at_time_s and at_waypoint (an index into waypoints_m)
void read_event_trigger(const Reader& r, const json& e, const std::string& p, const Mission& m,
                        MissionEvent& me) {
  if (e.contains("at_time_s") == e.contains("at_waypoint"))
    r.fail(p, "needs exactly one trigger: at_time_s or at_waypoint");
  if (e.contains("at_time_s")) me.at_time_s = r.num(e, p, "at_time_s", 0, 0, 1e9);
  if (e.contains("at_waypoint")) {
    if (m.waypoints_m.empty())
      r.fail(Reader::join(p, "at_waypoint"), "the mission has no waypoints_m");
    me.at_waypoint = static_cast<int>(r.integer(
        e, p, "at_waypoint", 0, 0, static_cast<std::int64_t>(m.waypoints_m.size()) - 1));
  }
}

// action "lose": the UAV lost (by id, not lost before) and its mode (fly_on or remove)
void read_lose_event(const Reader& r, const json& e, const std::string& p, const Scene& s,
                     MissionEvent& me) {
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
  for (const MissionEvent& o : s.mission.events)
    if (o.action == MissionEvent::Action::kLose && o.uav == me.uav)
      r.fail(Reader::join(p, "uav"), "'" + id + "' is already lost by an earlier event");
  const std::string mode = r.str(e, p, "mode", "fly_on");
  if (mode != "fly_on" && mode != "remove")
    r.fail(Reader::join(p, "mode"), "must be \"fly_on\" (straight and level, the default) or \"remove\" (leaves the world), got \"" + mode + "\"");
  me.remove = mode == "remove";
  me.action = MissionEvent::Action::kLose;
}

// one of mission.events: its trigger and its action (disperse, formation: a new formation
// appended to the mission's, or lose)
MissionEvent read_event(const Reader& r, const json& e, const std::string& p, Scene& s,
                        int n_wing) {
  Mission& m = s.mission;
  r.keys(e, p, {"at_time_s", "at_waypoint", "action", "formation", "uav", "mode"});
  MissionEvent me;
  read_event_trigger(r, e, p, m, me);
  const std::string action = r.str(e, p, "action", "");
  if (action != "lose")
    for (const char* key : {"uav", "mode"})
      if (e.contains(key))
        r.fail(Reader::join(p, key), "only applies to action \"lose\"");
  if (action == "lose") {
    read_lose_event(r, e, p, s, me);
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
  return me;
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
  if (j.contains("waypoints_m")) read_waypoints(r, j, path, m);
  read_mission_numbers(r, j, path, m);
  if (m.has_formation() && m.waypoints_m.empty())
    r.fail(Reader::join(path, "waypoints_m"),
           "a formation needs at least one waypoint for the lead plane");

  if (j.contains("events")) {
    const json& ev = r.array(j, path, "events");
    const std::string ep = Reader::join(path, "events");
    for (std::size_t k = 0; k < ev.size(); ++k)
      m.events.push_back(read_event(r, ev[k], Reader::idx(ep, k), s, n_wing));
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

namespace {

// Which earlier UAV's collision sphere a UAV's starting sphere overlaps: cells 2 x the largest
// radius wide (an overlapping pair lies in neighbouring cells), every UAV's cell in one sorted
// array, so a 100 000-UAV scene is checked in about linear time, in 16 bytes a UAV, with the
// answer of the all-pairs loop (the lowest such index).
class StartOverlaps {
 public:
  explicit StartOverlaps(const std::vector<UavSpec>& uavs) : uavs_(uavs) {
    for (const UavSpec& u : uavs) cell_m_ = std::max(cell_m_, 2 * u.airframe.collision_radius_m);
    if (!(cell_m_ > 0)) return;  // radii 0: spheres never overlap (d < 0 is impossible)
    cell_m_ = std::max(cell_m_, 1.0);  // positions lie within 1e8 m: indices fit an int64
    by_cell_.reserve(uavs.size());
    for (std::size_t i = 0; i < uavs.size(); ++i)
      by_cell_.push_back({key(uavs[i].initial.pos_m, 0, 0, 0), static_cast<int>(i)});
    std::sort(by_cell_.begin(), by_cell_.end());
  }
  // the lowest j < i whose sphere overlaps uavs[i]'s, or -1
  int first_overlap(std::size_t i) const {
    if (by_cell_.empty()) return -1;
    const UavSpec& u = uavs_[i];
    int first = -1;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint64_t c = key(u.initial.pos_m, dx, dy, dz);
          for (auto it = std::lower_bound(by_cell_.begin(), by_cell_.end(), std::pair{c, -1});
               it != by_cell_.end() && it->first == c && it->second < static_cast<int>(i); ++it) {
            const UavSpec& o = uavs_[static_cast<std::size_t>(it->second)];
            if ((first < 0 || it->second < first) &&
                (u.initial.pos_m - o.initial.pos_m).norm() <
                    u.airframe.collision_radius_m + o.airframe.collision_radius_m)
              first = it->second;
          }
        }
    return first;
  }

 private:
  // the cell of p, offset by (dx, dy, dz) cells, each index modulo 2^21, packed in 63 bits
  // (cells that share a key only add candidates: the distance test decides)
  std::uint64_t key(const Eigen::Vector3d& p, int dx, int dy, int dz) const {
    auto part = [&](double x, int d) {
      const auto c = static_cast<std::int64_t>(std::floor(x / cell_m_)) + d;
      return static_cast<std::uint64_t>(c) & ((std::uint64_t{1} << 21) - 1);
    };
    return part(p.x(), dx) << 42 | part(p.y(), dy) << 21 | part(p.z(), dz);
  }
  const std::vector<UavSpec>& uavs_;
  double cell_m_ = 0;
  std::vector<std::pair<std::uint64_t, int>> by_cell_;  // (cell, index), sorted
};

}  // namespace

void validate_scene(const Scene& s) {
  const Reader r(s.file);
  const Mission& m = s.mission;
  StartOverlaps overlaps(s.uavs);
  for (std::size_t i = 0; i < s.uavs.size(); ++i) {
    const UavSpec& u = s.uavs[i];
    const std::string p = Reader::idx("uavs", i);
    const Airframe& a = u.airframe;
    if (u.initial.speed_mps < a.speed_min_mps || u.initial.speed_mps > a.speed_max_mps)
      r.fail(p + ".speed_mps", "must lie within the airframe's [speed_min_mps, speed_max_mps]");
    if (std::abs(u.initial.pitch_rad) > a.pitch_limit_rad)
      r.fail(p + ".pitch_deg", "must lie within the airframe's pitch_limit_rad");
    if (const int j = overlaps.first_overlap(i); j >= 0) {
      const auto uj = static_cast<std::size_t>(j);
      const double d = (u.initial.pos_m - s.uavs[uj].initial.pos_m).norm();
      const double need = a.collision_radius_m + s.uavs[uj].airframe.collision_radius_m;
      std::ostringstream os;
      os << "starts " << d << " m from uavs[" << j << "] ('" << s.uavs[uj].id
         << "'): their collision spheres overlap (need >= " << need << " m)";
      r.fail(p + ".position_m", os.str());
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

namespace {

// the top-level scalars: name, timing, seed, model, avoidance, the controller
void read_top_level(const Reader& r, const json& root, Scene& s) {
  s.name = r.str(root, "", "name", s.file.stem().string());
  s.description = r.str(root, "", "description", "");
  s.dt_s = r.num(root, "", "dt_s", s.dt_s, 0, 1.0, true);
  s.duration_s = r.num(root, "", "duration_s", s.duration_s, 0, 1e6, true);
  s.seed = static_cast<std::uint64_t>(r.integer(root, "", "seed", 1, 0, INT64_MAX));
  const std::string model = r.str(root, "", "model", "paper");
  if (!parse_model(model, &s.model)) r.fail("model", "must be one of " + model_names());
  const std::string av = r.str(root, "", "avoidance", "priority");
  if (!parse_avoidance(av, &s.avoidance))
    r.fail("avoidance", std::string("must be one of ") + avoidance_names());
  s.separation_watch_m = r.num(root, "", "separation_watch_m", s.separation_watch_m, 0, 1e7, true);
  read_controller(r, root, s.controller);
}

// uavs[i]: its spec (on the scene's base airframe) and its target area into s.mission; its id
// joins `ids` (id -> index), a duplicate refused
UavSpec read_uav(const Reader& r, const json& u, const std::string& p, std::size_t i,
                 const Airframe& base, std::map<std::string, int>& ids, Scene& s) {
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
  if (!within_world(spec.initial.pos_m)) r.fail(p + ".position_m", kWithinWorld);
  spec.initial.yaw_rad =
      wrap_angle(r.num(u, p, "yaw_deg", 0.0, -360, 360) * std::numbers::pi / 180);
  spec.initial.pitch_rad = r.num(u, p, "pitch_deg", 0.0, -89, 89) * std::numbers::pi / 180;
  spec.initial.speed_mps =
      r.num(u, p, kStartSpeed.key, spec.airframe.speed_init_mps, kStartSpeed.lo, kStartSpeed.hi,
            kStartSpeed.lo_open, kStartSpeed.hi_open);
  s.mission.targets_m.push_back(u.contains("target_m") ? std::optional<Eigen::Vector3d>(r.vec<3>(
                                                             u.at("target_m"), p + ".target_m"))
                                                       : std::nullopt);
  if (s.mission.targets_m.back() && !within_world(*s.mission.targets_m.back()))
    r.fail(p + ".target_m", kWithinWorld);
  return spec;
}

// the uavs array, in priority order by default; returns id -> index
// Each entry is released from the tree once read, so the tree shrinks as the scene grows.
std::map<std::string, int> read_uavs(const Reader& r, json& root, const Airframe& base,
                                     Scene& s) {
  if (!root.contains("uavs")) r.fail("uavs", "is required: an array of UAVs, the lead plane first");
  r.array(root, "", "uavs");
  json& ua = root["uavs"];
  if (ua.empty()) r.fail("uavs", "must hold at least one UAV");
  if (ua.size() > kMaxUavs)
    r.fail("uavs", "holds " + std::to_string(ua.size()) + " UAVs; at most " +
                       std::to_string(kMaxUavs) + " are supported");
  std::map<std::string, int> ids;
  s.uavs.reserve(ua.size());
  s.mission.targets_m.reserve(ua.size());
  for (std::size_t i = 0; i < ua.size(); ++i) {
    s.uavs.push_back(read_uav(r, scene_json::element(ua[i]), Reader::idx("uavs", i), i, base, ids, s));
    ua[i] = nullptr;
  }
  return ids;
}

// priority_order: every UAV id exactly once (default: the uavs array's order)
Priority read_priority_order(const Reader& r, const json& root,
                             const std::map<std::string, int>& ids, std::size_t n_uavs) {
  if (!root.contains("priority_order")) return Priority::by_index(static_cast<int>(n_uavs));
  const json& po = r.array(root, "", "priority_order");
  if (po.size() != n_uavs)
    r.fail("priority_order",
           "must list every UAV id exactly once (" + std::to_string(n_uavs) + " ids)");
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
  return Priority::from_order(order);
}

// the world and what the scene asks of itself: mission, terrain, obstacles, expect, sweep
void read_blocks(const Reader& r, const json& root, Scene& s) {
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
}

// the scene from its parsed tree (which it consumes)
Scene scene_from_tree(json root, const fs::path& file, const SceneOverrides& ov) {
  const Reader r(file);
  r.keys(root, "", kTopLevelKeys);

  Scene s;
  s.file = file;
  read_top_level(r, root, s);
  Airframe base;
  if (root.contains("airframe")) read_airframe(r, root.at("airframe"), "airframe", base);
  const std::map<std::string, int> ids = read_uavs(r, root, base, s);
  s.priority = read_priority_order(r, root, ids, s.uavs.size());
  read_blocks(r, root, s);

  validate_scene(s);
  // the tick count, named by the file's keys (apply_overrides names the flags)
  if (s.ticks() < 1) r.fail("duration_s", "must cover at least one tick of dt_s");
  if (s.ticks() > 100'000'000)
    r.fail("duration_s", "is more than 1e8 ticks of dt_s; raise dt_s or shorten it");
  apply_overrides(s, ov);
  return s;
}

json parse_tree(const fs::path& file, const std::string& text) {
  const Reader r(file);
  check_depth(r, text);
  return parse_scene_json(r, text);
}

}  // namespace

Scene parse_scene(const std::string& text, const fs::path& file, const SceneOverrides& ov) {
  return scene_from_tree(parse_tree(file, text), file, ov);
}

Scene load_scene(const fs::path& file, const SceneOverrides& ov) {
  // a regular file only (a FIFO must not block, /dev/zero must not fill memory), size checked
  // before a byte is read
  if (const std::string why = input_file_problem(file); why == "is a directory")
    throw InputError(file.string() + ": is a directory, not a scene file");
  std::string text =
      read_input_file(file, kMaxFileBytes, "not a scene file: scenes are far smaller",
                      "no such scene file");
  json root = parse_tree(file, text);
  std::string().swap(text);  // the text is done with before the tree is read
  return scene_from_tree(std::move(root), file, ov);
}

}  // namespace uavsim
