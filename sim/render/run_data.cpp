// sim/render/run_data.cpp: run-directory reader (csv via from_chars so large runs load fast).
#include "sim/render/run_data.h"

#include <lodepng.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

namespace uavsim::render {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kCsvHeader =
    "t_s,uav,x_m,y_m,z_m,pitch_rad,yaw_rad,speed_mps,pitch_rate_rps,yaw_rate_rps,f_l,f_pitch,f_yaw,"
    "target_x_m,target_y_m,target_z_m,phase";
constexpr std::size_t kCsvColumns = 17;

// name of csv column k (0-based), cut from the header
std::string_view column_name(std::size_t k) {
  std::string_view h = kCsvHeader;
  for (std::size_t i = 0; i < k; ++i) h = h.substr(h.find(',') + 1);
  return h.substr(0, h.find(','));
}

[[noreturn]] void fail(const fs::path& file, const std::string& where, const std::string& what) {
  throw RenderInputError(file.string() + ": " + where + ": " + what);
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw RenderInputError(p.string() + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return std::move(ss).str();
}

// ---- json helpers: every accessor names the key path on failure ----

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
    double d = v.get<double>();
    if (!std::isfinite(d)) bad(key, "expected a finite number");
    return d;
  }
  double num(const json& obj, const std::string& path, const char* key) const {
    return num(get(obj, path, key), path + key);
  }
  double positive(const json& obj, const std::string& path, const char* key) const {
    double d = num(obj, path, key);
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
    int hi = hex(s[1 + 2 * i]), lo = hex(s[2 + 2 * i]);
    if (hi < 0 || lo < 0) c.bad(key, "expected \"#rrggbb\", got \"" + s + "\"");
    rgb[i] = static_cast<unsigned char>(hi * 16 + lo);
  }
  return rgb;
}

void load_heightmap(const JsonCtx& c, const json& t, Terrain& out) {
  const std::string png = c.str(t, "terrain.", "heightmap");
  out.origin_m = c.vec<2>(t, "terrain.", "origin_m");
  out.size_m = c.vec<2>(t, "terrain.", "size_m");
  if (!(out.size_m.x() > 0 && out.size_m.y() > 0))
    c.bad("terrain.size_m", "both sizes must be > 0");
  const double h0 = c.num(t, "terrain.", "height_min_m");
  const double h1 = c.num(t, "terrain.", "height_max_m");
  if (!(h1 >= h0)) c.bad("terrain.height_max_m", "must be >= height_min_m");
  std::vector<unsigned char> px;
  unsigned w = 0, h = 0;
  // decode as 16-bit grey whatever the file's own depth (8-bit values are scaled by lodepng)
  unsigned err = lodepng::decode(px, w, h, png, LCT_GREY, 16);
  if (err) {
    c.bad("terrain.heightmap", "cannot decode \"" + png + "\": " + lodepng_error_text(err));
  }
  if (w < 2 || h < 2) c.bad("terrain.heightmap", "\"" + png + "\" must be at least 2 x 2 pixels");
  out.heightmap = true;
  out.w = w;
  out.h = h;
  out.height_m.resize(std::size_t{w} * h);
  for (unsigned r = 0; r < h; ++r) {
    const unsigned j = h - 1 - r;  // png row 0 is the north edge; our row 0 is the south edge
    for (unsigned i = 0; i < w; ++i) {
      const std::size_t k = 2 * (std::size_t{r} * w + i);
      const double v = (px[k] << 8 | px[k + 1]) / 65535.0;
      out.height_m[std::size_t{j} * w + i] = h0 + v * (h1 - h0);
    }
  }
}

void load_scene(const fs::path& file, RunData& run) {
  JsonCtx c{file};
  json j;
  try {
    j = json::parse(read_file(file));
  } catch (const json::parse_error& e) {
    fail(file, "invalid JSON", e.what());
  }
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
    if (idx < 0 || idx >= static_cast<double>(uavs.size()) || idx != std::floor(idx)) {
      c.bad(p + "index", "must be an integer in 0.." + std::to_string(uavs.size() - 1));
    }
    const auto i = static_cast<std::size_t>(idx);
    if (seen[i]) c.bad(p + "index", "duplicate index " + std::to_string(i));
    seen[i] = true;
    UavInfo& info = run.uavs[i];
    info.index = i;
    info.id = c.str(u, p, "id");
    info.role = c.str(u, p, "role");
    if (info.role != "leader" && info.role != "wingman" && info.role != "independent") {
      c.bad(p + "role",
            "expected \"leader\", \"wingman\" or \"independent\", got \"" + info.role + "\"");
    }
    info.leader = info.role == "leader";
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
  for (std::size_t k = 0; k < wps.size(); ++k) {
    run.waypoints_m.push_back(c.vec<3>(wps[k], "waypoints_m[" + std::to_string(k) + "]"));
  }
  if (j.contains("disperse_point_m") && !j["disperse_point_m"].is_null()) {
    run.disperse_point_m = c.vec<3>(j["disperse_point_m"], "disperse_point_m");
  }

  const json& t = c.get(j, "", "terrain");
  const std::string kind = c.str(t, "terrain.", "kind");
  if (kind == "flat") {
    run.terrain.ground_z_m = c.num(t, "terrain.", "ground_z_m");
  } else if (kind == "heightmap") {
    load_heightmap(c, t, run.terrain);
  } else {
    c.bad("terrain.kind", "expected \"flat\" or \"heightmap\", got \"" + kind + "\"");
  }

  if (j.contains("obstacles")) {
    const json& obs = j["obstacles"];
    if (!obs.is_array()) c.bad("obstacles", "expected an array");
    for (std::size_t k = 0; k < obs.size(); ++k) {
      const std::string p = "obstacles[" + std::to_string(k) + "].";
      const json& o = obs[k];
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
      run.obstacles.push_back(ob);
    }
  }
}

void load_trajectory(const fs::path& file, RunData& run) {
  const std::string text = read_file(file);
  const std::size_t n = run.uavs.size();
  std::size_t pos = 0, line_no = 0;
  auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    line = std::string_view(text).substr(pos, e - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = e + 1;
    ++line_no;
    return true;
  };
  std::string_view line;
  if (!next_line(line)) fail(file, "line 1", "empty file (expected the header)");
  if (line != kCsvHeader) {
    fail(file, "line 1", "header must be exactly \"" + std::string(kCsvHeader) + "\"");
  }
  // rough reservation so big runs do not reallocate repeatedly
  run.samples.reserve(text.size() / 120);
  std::array<std::string_view, kCsvColumns> f;
  std::array<double, kCsvColumns - 1> v{};
  std::size_t row = 0;
  while (next_line(line)) {
    if (line.empty()) continue;
    const std::string where = "line " + std::to_string(line_no);
    std::size_t cols = 0, s = 0;
    while (true) {
      std::size_t comma = line.find(',', s);
      if (cols < kCsvColumns)
        f[cols] = line.substr(s, comma == std::string_view::npos ? comma : comma - s);
      ++cols;
      if (comma == std::string_view::npos) break;
      s = comma + 1;
    }
    if (cols != kCsvColumns) {
      fail(file, where,
           "expected " + std::to_string(kCsvColumns) + " fields, got " + std::to_string(cols));
    }
    for (std::size_t k = 0; k + 1 < kCsvColumns; ++k) {
      const char* b = f[k].data();
      const char* e = b + f[k].size();
      auto [p, ec] = std::from_chars(b, e, v[k]);
      if (ec != std::errc() || p != e || !std::isfinite(v[k])) {
        fail(file, where,
             "column " + std::string(column_name(k)) + " is not a finite number: \"" +
                 std::string(f[k]) + "\"");
      }
    }
    const std::size_t expect_uav = row % n;
    if (v[1] != static_cast<double>(expect_uav)) {
      fail(file, where,
           "uav is " + std::string(f[1]) + ", expected " + std::to_string(expect_uav) +
               " (rows must be ordered by tick, then by uav 0.." + std::to_string(n - 1) + ")");
    }
    if (expect_uav == 0) {
      if (!run.t_s.empty() && !(v[0] > run.t_s.back())) {
        fail(file, where, "t_s must increase from tick to tick");
      }
      run.t_s.push_back(v[0]);
    } else if (v[0] != run.t_s.back()) {
      fail(file, where, "t_s differs from the other rows of the same tick");
    }
    UavSample smp;
    smp.pos_m = {v[2], v[3], v[4]};
    smp.pitch_rad = v[5];
    smp.yaw_rad = v[6];
    smp.speed_mps = v[7];
    smp.pitch_rate_rps = v[8];
    smp.yaw_rate_rps = v[9];
    smp.target_m = {v[13], v[14], v[15]};
    if (!uavsim::parse_phase(f[16], &smp.phase)) {
      fail(file, where,
           "phase must be assemble, formation, disperse or loiter, got \"" + std::string(f[16]) +
               "\"");
    }
    run.samples.push_back(smp);
    ++row;
  }
  if (row == 0) fail(file, "line 2", "no data rows");
  if (row % n != 0) {
    fail(file, "line " + std::to_string(line_no),
         "last tick is incomplete (" + std::to_string(row % n) + " of " + std::to_string(n) +
             " uavs)");
  }
}

double lerp_angle(double a, double b, double u) {
  double d = std::remainder(b - a, 2 * std::numbers::pi);
  return a + u * d;
}

}  // namespace

RunData load_run_dir(const fs::path& dir) {
  RunData run;
  run.dir = dir;
  const fs::path scene = dir / "run_scene.json", traj = dir / "trajectory.csv";
  if (!fs::is_regular_file(scene)) throw RenderInputError(scene.string() + ": file not found");
  if (!fs::is_regular_file(traj)) throw RenderInputError(traj.string() + ": file not found");
  load_scene(scene, run);
  load_trajectory(traj, run);
  return run;
}

void sample_at(const RunData& run, double t_s, std::vector<UavSample>& out) {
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
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t_s) - ts.begin());
  const double u = (t_s - ts[k - 1]) / (ts[k] - ts[k - 1]);
  for (std::size_t i = 0; i < n; ++i) {
    const UavSample& a = run.at(k - 1, i);
    const UavSample& b = run.at(k, i);
    UavSample& o = out[i];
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

}  // namespace uavsim::render
