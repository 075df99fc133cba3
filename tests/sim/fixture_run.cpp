// tests/sim/render/fixture_run.cpp: the synthetic run directory (analytic paths, exact format).
#include "tests/sim/fixture_run.h"

#include <lodepng.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/palette.h"

namespace uavsim::testing {
namespace {

constexpr double kTau_s = 4.0;
constexpr double kSpeed_mps = 150.0;

Eigen::Vector3d slot(const FixtureOptions& o, int k) {
  if (k == 0) return Eigen::Vector3d::Zero();
  const int j = (k + 1) / 2;
  const double side = (k % 2 == 1) ? 1.0 : -1.0;
  Eigen::Vector3d s(-150.0 * j, side * 150.0 * j, 0);
  // collide: wingman 2 sits 60 m to the right of wingman 1
  if (o.collide && k == 2) s = slot(o, 1) + Eigen::Vector3d(0, -60, 0);
  return s;
}

Eigen::Vector3d start_offset(int k) {
  if (k == 0) return Eigen::Vector3d::Zero();
  return Eigen::Vector3d(-300.0 - 50 * k, (k % 2 == 1 ? 1 : -1) * 200.0, -40.0 * k);
}

Eigen::Vector3d velocity(const FixtureOptions&, int k, double t_s) {
  return Eigen::Vector3d(kSpeed_mps, 0, 0) - start_offset(k) * (std::exp(-t_s / kTau_s) / kTau_s);
}

// shortest round-trip form, as the simulator writes
std::string fmt(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string vec(const Eigen::Vector3d& v) {
  // appended piecewise: gcc 12's -Wrestrict misfires on "literal" + std::string (PR 105329)
  std::string s = "[";
  s.append(fmt(v.x())).append(",").append(fmt(v.y())).append(",").append(fmt(v.z())).append("]");
  return s;
}

const char* phase_at(const FixtureOptions& o, double t_s) {
  if (t_s < 0.3 * o.duration_s) return "assemble";
  if (t_s < 0.8 * o.duration_s) return "formation";
  return "disperse";
}

}  // namespace

Eigen::Vector3d fixture_position(const FixtureOptions& o, int uav, double t_s) {
  const Eigen::Vector3d lead(kSpeed_mps * t_s, 0, 1000);
  return lead + slot(o, uav) + start_offset(uav) * std::exp(-t_s / kTau_s);
}

void write_fixture_run(const std::filesystem::path& dir, const FixtureOptions& o) {
  std::filesystem::create_directories(dir);
  const int n = o.uavs;
  const Eigen::Vector3d disperse(kSpeed_mps * o.duration_s + 1500, 0, 1000);
  // run_scene.json
  {
    std::ofstream f(dir / "run_scene.json");
    f << "{\"scene\":\"render_fixture\",\"dt_s\":" << fmt(o.dt_s)
      << ",\"duration_s\":" << fmt(o.duration_s)
      << ",\"model\":\"paper\",\"avoidance\":\"priority\",\"uavs\":[";
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d start = fixture_position(o, k, 0);
      f << (k ? "," : "") << "{\"id\":\"";
      if (k == 0)
        f << "lead";
      else
        f << 'w' << k;
      f << "\",\"index\":" << k << ",\"role\":\"" << (k == 0 ? "leader" : "wingman")
        << "\",\"color\":\"" << to_hex(uav_color(std::size_t(k)))
        << "\",\"collision_radius_m\":50,\"speed_min_mps\":100,\"speed_max_mps\":300,"
           "\"pitch_rate_max_rps\":0.5236,\"yaw_rate_max_rps\":0.5236,\"pitch_limit_rad\":0.7854,"
        << "\"start_m\":" << vec(start)
        << ",\"target_m\":" << (k == 0 ? "null" : vec(disperse + Eigen::Vector3d(0, 400.0 * k, 0)))
        << "}";
    }
    f << "],\"waypoints_m\":[" << vec({kSpeed_mps * o.duration_s * 0.5, 0, 1000}) << ","
      << vec({kSpeed_mps * o.duration_s, 0, 1000}) << "],\"disperse_point_m\":" << vec(disperse);
    if (o.heightmap) {
      // 65 x 33 pixels, a hill in the middle of the route
      const unsigned w = 65, h = 33;
      std::vector<unsigned char> px(std::size_t(w) * h * 2);
      for (unsigned r = 0; r < h; ++r) {
        for (unsigned i = 0; i < w; ++i) {
          const double u = (i - 32.0) / 10.0, v = (r - 16.0) / 8.0;
          const auto val = static_cast<unsigned>(std::lround(65535 * std::exp(-(u * u + v * v))));
          px[2 * (r * w + i)] = static_cast<unsigned char>(val >> 8);
          px[2 * (r * w + i) + 1] = static_cast<unsigned char>(val & 255);
        }
      }
      const auto png = std::filesystem::absolute(dir / "heightmap.png");
      if (lodepng::encode(png.string(), px, w, h, LCT_GREY, 16))
        throw std::runtime_error("heightmap encode");
      f << ",\"terrain\":{\"kind\":\"heightmap\",\"heightmap\":\"" << png.string()
        << "\",\"origin_m\":[-2000,-4000],\"size_m\":[" << fmt(kSpeed_mps * o.duration_s + 4000)
        << ",8000],\"height_min_m\":0,\"height_max_m\":700}";
    } else {
      f << ",\"terrain\":{\"kind\":\"flat\",\"ground_z_m\":0}";
    }
    f << ",\"obstacles\":[";
    if (o.obstacles) {
      f << "{\"type\":\"sphere\",\"center_m\":[1000,900,600],\"radius_m\":150},"
           "{\"type\":\"box\",\"center_m\":[2000,-900,300],\"half_extents_m\":[100,150,300]},"
           "{\"type\":\"cylinder\",\"center_m\":[500,-1200],\"radius_m\":120,\"z_min_m\":0,\"z_max_"
           "m\":900}";
    }
    f << "]}\n";
  }
  // trajectory.csv, rows by tick then uav
  double min_sep = 1e300;
  std::vector<std::string> events;
  {
    std::ofstream f(dir / "trajectory.csv");
    f << "t_s,uav,x_m,y_m,z_m,pitch_rad,yaw_rad,speed_mps,pitch_rate_rps,yaw_rate_rps,f_l,f_pitch,"
         "f_yaw,"
         "target_x_m,target_y_m,target_z_m,phase\n";
    const auto ticks = static_cast<long>(std::lround(o.duration_s / o.dt_s));
    for (long i = 0; i <= ticks; ++i) {
      const double t = double(i) * o.dt_s;
      const char* ph = phase_at(o, t);
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d p = fixture_position(o, k, t);
        const Eigen::Vector3d v = velocity(o, k, t);
        const double speed = v.norm();
        const Eigen::Vector3d lead = fixture_position(o, 0, t);
        Eigen::Vector3d target =
            k == 0 ? Eigen::Vector3d(kSpeed_mps * o.duration_s, 0, 1000) : lead + slot(o, k);
        if (std::string(ph) == "disperse") target = disperse;
        f << fmt(t) << ',';
        if (k == 0)
          f << "lead";
        else
          f << 'w' << k;
        f << ',' << fmt(p.x()) << ',' << fmt(p.y()) << ',' << fmt(p.z())
          << ',' << fmt(std::asin(v.z() / speed)) << ',' << fmt(std::atan2(v.y(), v.x())) << ','
          << fmt(speed) << ",0,0,0,0,0," << fmt(target.x()) << ',' << fmt(target.y()) << ','
          << fmt(target.z()) << ',' << ph << '\n';
        for (int j = 0; j < k; ++j)
          min_sep = std::min(min_sep, (p - fixture_position(o, j, t)).norm());
      }
    }
  }
  {
    std::ofstream f(dir / "metrics.json");
    f << "{\"min_separation_m\":" << fmt(min_sep) << ",\"collisions\":" << (o.collide ? 1 : 0)
      << "}\n";
  }
  {
    std::ofstream f(dir / "events.jsonl");
    if (o.collide)
      f << "{\"t_s\":0,\"type\":\"collision\",\"kind\":\"uav\",\"uavs\":[\"w1\",\"w2\"],"
           "\"uav_index\":[1,2],\"separation_m\":60}\n";
  }
}

}  // namespace uavsim::testing
