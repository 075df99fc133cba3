#include "sim/recorder.h"

#include <unistd.h>

#include <charconv>
#include <cstring>
#include <fstream>
#include <system_error>

#include "sim/palette.h"

namespace uavsim {

namespace fs = std::filesystem;

std::string Fnv1a::hex() const {
  char b[32];
  std::snprintf(b, sizeof b, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return b;
}

namespace {

inline void put(std::string& out, double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);  // shortest form that reads back exactly
  out.append(b, r.ptr);
}
inline void put(std::string& out, long long v) {
  char b[24];
  const auto r = std::to_chars(b, b + sizeof b, v);
  out.append(b, r.ptr);
}

constexpr std::size_t kFlushBytes = 1 << 20;

}  // namespace

void format_rows(const Scene& scene, const SimState& s, std::string& out) {
  for (std::size_t i = 0; i < s.uav.size(); ++i) {
    const KinState& k = s.uav[i];
    const Trend f = scene.model == ModelKind::kPaper ? s.cmd[i] : Trend{};
    put(out, s.t_s);
    out += ',';
    put(out, static_cast<long long>(i));
    for (double v : {k.pos_m.x(), k.pos_m.y(), k.pos_m.z(), k.pitch_rad, k.yaw_rad, k.speed_mps,
                     s.cmd_pitch_rate_rps[i], s.cmd_yaw_rate_rps[i]}) {
      out += ',';
      put(out, v);
    }
    for (int v : {int(f.f_l), int(f.f_pitch), int(f.f_yaw)}) {
      out += ',';
      put(out, static_cast<long long>(v));
    }
    for (double v : {s.target[i].pos_m.x(), s.target[i].pos_m.y(), s.target[i].pos_m.z()}) {
      out += ',';
      put(out, v);
    }
    out += ',';
    out += phase_name(s.mission.phase[i]);
    out += '\n';
  }
}

HashObserver::HashObserver() {
  buf_.reserve(kFlushBytes + 4096);
  fnv_.update(kTrajectoryHeader, std::strlen(kTrajectoryHeader));
}

void HashObserver::on_tick(const Scene& scene, const SimState& s) {
  buf_.clear();
  format_rows(scene, s, buf_);
  fnv_.update(buf_.data(), buf_.size());
}

RunRecorder::RunRecorder(const fs::path& dir) : dir_(dir) {
  std::error_code ec;
  if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec))
    throw InputError("--out: " + dir_.string() + " is a file, not a directory");
  if (!fs::exists(dir_, ec)) {
    if (!fs::create_directories(dir_, ec) || ec)
      throw InputError("--out: cannot create directory " + dir_.string() + ": " + ec.message());
    created_dir_ = true;
  }
  const std::string suffix = ".tmp." + std::to_string(::getpid());
  csv_tmp_ = dir_ / ("trajectory.csv" + suffix);
  events_tmp_ = dir_ / ("events.jsonl" + suffix);
  csv_ = std::fopen(csv_tmp_.c_str(), "wb");
  events_ = csv_ ? std::fopen(events_tmp_.c_str(), "wb") : nullptr;
  if (!csv_ || !events_) {
    const std::string why = std::strerror(errno);
    if (csv_) std::fclose(csv_);
    csv_ = nullptr;
    fs::remove(csv_tmp_, ec);
    if (created_dir_) fs::remove(dir_, ec);
    throw InputError("--out: directory " + dir_.string() + " is not writable: " + why);
  }
  buf_.reserve(kFlushBytes + 4096);
  buf_ = kTrajectoryHeader;
  fnv_.update(buf_.data(), buf_.size());
}

RunRecorder::~RunRecorder() {
  if (csv_) std::fclose(csv_);
  if (events_) std::fclose(events_);
  if (!committed_) {
    std::error_code ec;
    fs::remove(csv_tmp_, ec);
    fs::remove(events_tmp_, ec);
    if (created_dir_ && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
  }
}

void RunRecorder::flush() {
  if (!buf_.empty() && std::fwrite(buf_.data(), 1, buf_.size(), csv_) != buf_.size())
    throw std::runtime_error(csv_tmp_.string() + ": write failed: " + std::strerror(errno));
  buf_.clear();
}

void RunRecorder::on_tick(const Scene& scene, const SimState& s) {
  const std::size_t before = buf_.size();
  format_rows(scene, s, buf_);
  fnv_.update(buf_.data() + before, buf_.size() - before);
  if (buf_.size() >= kFlushBytes) flush();
}

void RunRecorder::on_event(const Event& e) {
  nlohmann::json j = {{"t_s", e.t_s}, {"type", e.type}};
  for (auto it = e.data.begin(); it != e.data.end(); ++it) j[it.key()] = it.value();
  const std::string line = j.dump() + "\n";
  if (std::fwrite(line.data(), 1, line.size(), events_) != line.size())
    throw std::runtime_error(events_tmp_.string() + ": write failed");
}

void RunRecorder::commit(const Scene& scene, Metrics& m) {
  flush();
  m.trajectory_hash = fnv_.hex();
  const bool ok = std::fflush(csv_) == 0 && std::fflush(events_) == 0;
  std::fclose(csv_);
  std::fclose(events_);
  csv_ = events_ = nullptr;
  if (!ok) throw std::runtime_error(dir_.string() + ": flushing the outputs failed");
  write_file_atomic(dir_ / "run_scene.json", run_scene_json(scene).dump(2) + "\n");
  write_file_atomic(dir_ / "metrics.json", m.to_json(scene).dump(2) + "\n");
  fs::rename(events_tmp_, dir_ / "events.jsonl");
  fs::rename(csv_tmp_, dir_ / "trajectory.csv");
  committed_ = true;
}

nlohmann::json run_scene_json(const Scene& scene) {
  using nlohmann::json;
  auto v3 = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json j;
  j["scene"] = scene.name;
  j["scene_file"] = scene.file.string();
  j["description"] = scene.description;
  j["dt_s"] = scene.dt_s;
  j["duration_s"] = scene.duration_s;
  j["model"] = model_name(scene.model);
  j["avoidance"] = avoidance_name(scene.avoidance);
  j["seed"] = scene.seed;
  json uavs = json::array();
  for (std::size_t i = 0; i < scene.uavs.size(); ++i) {
    const UavSpec& u = scene.uavs[i];
    const Airframe& a = u.airframe;
    const auto& tg = scene.mission.targets_m[i];
    uavs.push_back({{"id", u.id},
                    {"index", i},
                    {"priority_rank", scene.priority.rank[i]},
                    {"role", i == 0 && scene.mission.has_formation()
                                 ? "leader"
                                 : (scene.mission.has_formation() ? "wingman" : "independent")},
                    {"color", to_hex(uav_color(i))},
                    {"collision_radius_m", a.collision_radius_m},
                    {"speed_min_mps", a.speed_min_mps},
                    {"speed_max_mps", a.speed_max_mps},
                    {"accel_up_mps2", a.accel_up_mps2},
                    {"accel_down_mps2", a.accel_down_mps2},
                    {"pitch_rate_max_rps", a.pitch_rate_max_rps},
                    {"yaw_rate_max_rps", a.yaw_rate_max_rps},
                    {"pitch_limit_rad", a.pitch_limit_rad},
                    {"start_m", v3(u.initial.pos_m)},
                    {"target_m", tg ? v3(*tg) : json()}});
  }
  j["uavs"] = uavs;
  json wps = json::array();
  for (const auto& w : scene.mission.waypoints_m) wps.push_back(v3(w));
  j["waypoints_m"] = wps;
  // where the group disperses: the waypoint of a waypoint-triggered disperse event
  json disperse;
  for (const auto& e : scene.mission.events)
    if (e.action == MissionEvent::Action::kDisperse && e.at_waypoint)
      disperse = v3(scene.mission.waypoints_m[*e.at_waypoint]);
  j["disperse_point_m"] = disperse;
  if (scene.heightmap) {
    const Heightmap& h = *scene.heightmap;
    j["terrain"] = {{"kind", "heightmap"},
                    {"heightmap", fs::absolute(scene.terrain.heightmap).string()},
                    {"origin_m", {h.origin_m.x(), h.origin_m.y()}},
                    {"size_m", {h.size_m.x(), h.size_m.y()}},
                    {"height_min_m", h.height_min_m},
                    {"height_max_m", h.height_max_m}};
  } else {
    j["terrain"] = {{"kind", "flat"}, {"ground_z_m", scene.terrain.ground_z_m}};
  }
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
  j["obstacles"] = obs;
  return j;
}

}  // namespace uavsim
