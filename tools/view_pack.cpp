#include "tools/view_pack.h"

#include "sim/input_file.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

namespace uavsim::cli {

namespace fs = std::filesystem;
using nlohmann::json;

#ifndef UAVSIM_VIEWER_BUILD_DIR
#define UAVSIM_VIEWER_BUILD_DIR ""
#endif

fs::path viewer_assets_dir() {
  if (const char* env = std::getenv("UAVSIM_VIEWER_DIR"); env && *env) return env;
  return UAVSIM_VIEWER_BUILD_DIR;
}

std::string base64(const void* data, std::size_t n) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (unsigned{p[i]} << 16) | (unsigned{p[i + 1]} << 8) | p[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < n) {
    const unsigned v = (unsigned{p[i]} << 16) | (i + 1 < n ? unsigned{p[i + 1]} << 8 : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < n ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

template <class T>
std::string b64(const std::vector<T>& v) {
  return base64(v.data(), v.size() * sizeof(T));
}

std::string read_asset(const fs::path& dir, const char* name) {
  const fs::path p = dir / name;
  if (input_file_problem(p) == "no such file")
    throw InputError("view: the viewer's " + p.string() +
                     " is missing; it is built with the rest of uavsim (tools/setup-deps "
                     "installs node and the viewer's packages, tools/build bundles them) or set "
                     "UAVSIM_VIEWER_DIR to a folder holding viewer.js, viewer.css, template.html");
  return read_input_file(p, 64u << 20, "not one of the viewer's files");
}

// each UAV's nearest teammate at one tick: a uniform grid over the tick's bounding box,
// searched ring by ring until no nearer cell can exist (exact)
class Nearest {
 public:
  void tick(const std::vector<Eigen::Vector3d>& p, std::vector<float>& dist,
            std::vector<std::int32_t>& idx) {
    const std::size_t n = p.size();
    dist.assign(n, std::numeric_limits<float>::infinity());
    idx.assign(n, -1);
    if (n < 2) return;
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto& q : p) {
      lo = lo.cwiseMin(q.head<2>());
      hi = hi.cwiseMax(q.head<2>());
    }
    const double side = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1.0});
    const int g = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(n) / 2.0)), 1, 512);
    const double cell = side / g + 1e-9;
    auto cx = [&](double x) { return std::clamp(static_cast<int>((x - lo.x()) / cell), 0, g - 1); };
    auto cy = [&](double y) { return std::clamp(static_cast<int>((y - lo.y()) / cell), 0, g - 1); };
    start_.assign(static_cast<std::size_t>(g) * g + 1, 0);
    for (const auto& q : p) ++start_[static_cast<std::size_t>(cy(q.y())) * g + cx(q.x()) + 1];
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.assign(n, 0);
    fill_ = start_;
    for (std::size_t i = 0; i < n; ++i)
      order_[fill_[static_cast<std::size_t>(cy(p[i].y())) * g + cx(p[i].x())]++] = static_cast<int>(i);
    for (std::size_t i = 0; i < n; ++i) {
      const int x0 = cx(p[i].x()), y0 = cy(p[i].y());
      double best = std::numeric_limits<double>::infinity();
      int who = -1;
      for (int r = 0; r < g; ++r) {
        // every point in ring r is at least (r - 1) cells away horizontally
        if (r >= 2 && (r - 1) * cell > best) break;
        for (int yy = y0 - r; yy <= y0 + r; ++yy) {
          if (yy < 0 || yy >= g) continue;
          for (int xx = x0 - r; xx <= x0 + r; ++xx) {
            if (xx < 0 || xx >= g) continue;
            if (std::max(std::abs(xx - x0), std::abs(yy - y0)) != r) continue;  // ring only
            const std::size_t c = static_cast<std::size_t>(yy) * g + xx;
            for (std::size_t k = start_[c]; k < start_[c + 1]; ++k) {
              const int j = order_[k];
              if (j == static_cast<int>(i)) continue;
              const double d = (p[i] - p[static_cast<std::size_t>(j)]).norm();
              if (d < best || (d == best && j < who)) {
                best = d;
                who = j;
              }
            }
          }
        }
      }
      dist[i] = static_cast<float>(best);
      idx[i] = who;
    }
  }

 private:
  std::vector<std::size_t> start_, fill_;
  std::vector<int> order_;
};

// bytes of the per-sample arrays, as base64, for one kept tick
double bytes_per_sample(std::size_t n) {
  const double raw = 8.0 + static_cast<double>(n) * (12 + 4 + 4 + 4 + 12 + 3 + 1 + 4 + 4);
  return raw * 4.0 / 3.0;
}

json terrain_json(const RunData& run) {
  if (!run.terrain.heightmap) return {{"kind", "flat"}, {"ground_z_m", run.terrain.ground_z_m}};
  const Heightmap& hm = *run.terrain.heightmap;
  // at most 257 x 257 samples: a mesh the browser draws fast
  const int sx = std::max(1, (hm.nx + 255) / 256), sy = std::max(1, (hm.ny + 255) / 256);
  std::vector<int> xs, ys;
  for (int i = 0; i < hm.nx; i += sx) xs.push_back(i);
  if (xs.back() != hm.nx - 1) xs.push_back(hm.nx - 1);
  for (int j = 0; j < hm.ny; j += sy) ys.push_back(j);
  if (ys.back() != hm.ny - 1) ys.push_back(hm.ny - 1);
  std::vector<float> h;
  h.reserve(xs.size() * ys.size());
  for (int j : ys)  // row 0 = the south edge, as Heightmap stores it
    for (int i : xs) h.push_back(static_cast<float>(hm.at(i, j)));
  // a decimated grid keeps the extent only when the last sample is the map's edge (it is)
  return {{"kind", "heightmap"},
          {"nx", xs.size()},
          {"ny", ys.size()},
          {"origin_m", {hm.origin_m.x(), hm.origin_m.y()}},
          {"size_m", {hm.size_m.x(), hm.size_m.y()}},
          {"heights_m", b64(h)}};
}

// decimation: every k-th tick, from --every or from what fits in --max-mb beside the bundle
void choose_decimation(const ViewOptions& opts, std::size_t n, std::size_t T,
                       std::size_t bundle_bytes, ViewPage& page) {
  if (opts.every > 0) {
    page.every = opts.every;
    page.reason = "--every " + std::to_string(opts.every);
  } else {
    const double budget = opts.max_mb * 1e6 - static_cast<double>(bundle_bytes) - 2e6;
    const double need = bytes_per_sample(n) * static_cast<double>(T);
    page.every = std::max(1, static_cast<int>(std::ceil(need / std::max(budget, 1e5))));
    page.reason = "--max-mb " + ParamSpec::number_text(opts.max_mb);
  }
}

// the ticks kept: every k-th, and always the last, so the time range is the run's
std::vector<std::size_t> kept_ticks(std::size_t T, int every) {
  std::vector<std::size_t> keep;
  for (std::size_t k = 0; k < T; k += static_cast<std::size_t>(every)) keep.push_back(k);
  if (keep.back() != T - 1) keep.push_back(T - 1);
  return keep;
}

// the middle of every position in the run, rounded to the metre: positions are stored
// relative to it, so float32 keeps them to the millimetre
Eigen::Vector3d middle_of(const RunData& run) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const TrajectorySample& s : run.samples) {
    lo = lo.cwiseMin(s.pos_m);
    hi = hi.cwiseMax(s.pos_m);
  }
  return ((lo + hi) / 2).array().round();
}

// the per-sample arrays of the page, [kept tick][uav] (x3 for vectors)
struct ViewArrays {
  std::vector<double> t;
  std::vector<float> pos, tgt, pitch, yaw, speed, near_d;
  std::vector<std::int8_t> trend;
  std::vector<std::uint8_t> phase;
  std::vector<std::int32_t> near_i;
};

// fills the arrays from the kept ticks, positions relative to origin, with each UAV's nearest
// teammate at each kept tick
ViewArrays sample_arrays(const RunData& run, const std::vector<std::size_t>& keep,
                         const Eigen::Vector3d& origin) {
  const std::size_t n = run.uav_count(), M = keep.size();
  ViewArrays a;
  a.t.resize(M);
  for (auto* v : {&a.pos, &a.tgt}) v->resize(M * n * 3);
  for (auto* v : {&a.pitch, &a.yaw, &a.speed, &a.near_d}) v->resize(M * n);
  a.trend.resize(M * n * 3);
  a.phase.resize(M * n);
  a.near_i.resize(M * n);
  Nearest nearest;
  std::vector<Eigen::Vector3d> p(n);
  std::vector<float> nd;
  std::vector<std::int32_t> ni;
  for (std::size_t m = 0; m < M; ++m) {
    const std::size_t k = keep[m];
    a.t[m] = run.t_s[k];
    for (std::size_t i = 0; i < n; ++i) {
      const TrajectorySample& s = run.at(k, i);
      const std::size_t o = m * n + i;
      p[i] = s.pos_m;
      for (int c = 0; c < 3; ++c) {
        a.pos[3 * o + c] = static_cast<float>(s.pos_m[c] - origin[c]);
        a.tgt[3 * o + c] = static_cast<float>(s.target_m[c] - origin[c]);
      }
      a.pitch[o] = static_cast<float>(s.pitch_rad);
      a.yaw[o] = static_cast<float>(s.yaw_rad);
      a.speed[o] = static_cast<float>(s.speed_mps);
      a.trend[3 * o] = s.f.f_l;
      a.trend[3 * o + 1] = s.f.f_pitch;
      a.trend[3 * o + 2] = s.f.f_yaw;
      a.phase[o] = static_cast<std::uint8_t>(s.phase);
    }
    nearest.tick(p, nd, ni);
    std::copy(nd.begin(), nd.end(), a.near_d.begin() + static_cast<std::ptrdiff_t>(m * n));
    std::copy(ni.begin(), ni.end(), a.near_i.begin() + static_cast<std::ptrdiff_t>(m * n));
  }
  return a;
}

// the run's events, each an object with its time, type and data
json events_json(const RunData& run) {
  json events = json::array();
  for (const Event& e : run.events) {
    json j = {{"t_s", e.t_s}, {"type", e.type}};
    for (auto it = e.data.begin(); it != e.data.end(); ++it) j[it.key()] = it.value();
    events.push_back(std::move(j));
  }
  return events;
}

// the UAVs' ids, colours, roles, collision radii and airframe limits, as arrays in d
void add_uavs(const RunData& run, json& d) {
  json ids = json::array(), colors = json::array(), roles = json::array(), radii = json::array(),
       air = json::array();
  for (const RunUav& u : run.uavs) {
    ids.push_back(u.id);
    char hex[8];
    std::snprintf(hex, sizeof hex, "#%02x%02x%02x", u.rgb[0], u.rgb[1], u.rgb[2]);
    colors.push_back(hex);
    roles.push_back(u.role);
    radii.push_back(u.collision_radius_m);
    air.push_back({{"speed_min_mps", u.speed_min_mps},
                   {"speed_max_mps", u.speed_max_mps},
                   {"pitch_rate_max_rps", u.pitch_rate_max_rps},
                   {"yaw_rate_max_rps", u.yaw_rate_max_rps},
                   {"pitch_limit_rad", u.pitch_limit_rad}});
  }
  d["ids"] = ids;
  d["colors"] = colors;
  d["roles"] = roles;
  d["collision_radius_m"] = radii;
  d["airframe"] = air;
}

// the page's data: the run's scene, metrics, events and UAVs, and the kept samples as base64
json view_data(const RunData& run, const ViewPage& page, const ViewArrays& a,
               const Eigen::Vector3d& origin) {
  json d;
  d["format"] = "uavsim-view/1";
  d["generator"] = "uavsim " UAVSIM_VERSION;
  d["run_dir"] = run.dir.string();
  d["scene"] = run.scene_json;
  d["metrics"] = run.metrics;
  d["events"] = events_json(run);
  d["n"] = run.uav_count();
  add_uavs(run, d);
  d["decimation"] = {{"every", page.every}, {"ticks_in_run", run.tick_count()},
                     {"samples", page.samples}, {"reason", page.reason}};
  d["origin_m"] = {origin.x(), origin.y(), origin.z()};
  d["t_s"] = b64(a.t);
  d["pos_m"] = b64(a.pos);
  d["pitch_rad"] = b64(a.pitch);
  d["yaw_rad"] = b64(a.yaw);
  d["speed_mps"] = b64(a.speed);
  d["target_m"] = b64(a.tgt);
  d["trend"] = b64(a.trend);
  d["phase"] = b64(a.phase);
  json names = json::array();
  for (Phase ph : kAllPhases)
    names.push_back(phase_name(ph));
  d["phase_names"] = names;
  d["nearest_m"] = b64(a.near_d);
  d["nearest_idx"] = b64(a.near_i);
  d["terrain"] = terrain_json(run);
  d["obstacles"] = run.scene_json.value("obstacles", json::array());
  return d;
}

// JSON text safe inside <script>: no "<" at all, so no "</script>" can end it early
std::string script_safe(const std::string& data) {
  std::string safe;
  safe.reserve(data.size());
  for (char c : data) {
    if (c == '<')
      safe += "\\u003c";
    else
      safe += c;
  }
  return safe;
}

// the page: the template with its three placeholder lines, in whatever order it has them,
// replaced by the CSS, the data and the JS
void fill_template(const std::string& tmpl, const std::string& css, const std::string& js,
                   const std::string& safe, const fs::path& assets, std::string& html) {
  html.reserve(tmpl.size() + js.size() + css.size() + safe.size() + 256);
  std::istringstream lines(tmpl);
  int found = 0;
  for (std::string line; std::getline(lines, line);) {
    const std::string_view l = std::string_view(line).substr(line.find_first_not_of(" \t") == std::string::npos ? line.size() : line.find_first_not_of(" \t"));
    if (l.rfind("<!--UAVSIM_CSS-->", 0) == 0) {
      html.append("<style>\n").append(css).append("\n</style>\n");
      ++found;
    } else if (l.rfind("<!--UAVSIM_DATA-->", 0) == 0) {
      html.append("<script id=\"uavsim-data\" type=\"application/json\">").append(safe).append("</script>\n");
      ++found;
    } else if (l.rfind("<!--UAVSIM_JS-->", 0) == 0) {
      html.append("<script>\n").append(js).append("\n</script>\n");
      ++found;
    } else {
      html.append(line).append("\n");
    }
  }
  if (found != 3)
    throw InputError("view: " + (assets / "template.html").string() +
                     " lacks a placeholder line (<!--UAVSIM_CSS-->, <!--UAVSIM_DATA-->, <!--UAVSIM_JS-->)");
}

}  // namespace

void validate_view_options(const ViewOptions& o) {
  if (o.every < 0 || o.every > 1000000)
    throw InputError("--every: must be a whole number in [1, 1000000] (0 or absent: from --max-mb), got " +
                     std::to_string(o.every));
  if (!std::isfinite(o.max_mb) || o.max_mb < 1 || o.max_mb > 4096)
    throw InputError("--max-mb: must be a number in [1, 4096], got " + ParamSpec::number_text(o.max_mb));
}

ViewPage pack_view(const RunData& run, const ViewOptions& opts, const fs::path& assets) {
  validate_view_options(opts);
  const std::string tmpl = read_asset(assets, "template.html");
  const std::string js = read_asset(assets, "viewer.js");
  const std::string css = read_asset(assets, "viewer.css");
  ViewPage page;
  choose_decimation(opts, run.uav_count(), run.tick_count(), js.size() + css.size(), page);
  const std::vector<std::size_t> keep = kept_ticks(run.tick_count(), page.every);
  page.samples = keep.size();
  const Eigen::Vector3d origin = middle_of(run);
  const ViewArrays arrays = sample_arrays(run, keep, origin);
  const std::string safe = script_safe(view_data(run, page, arrays, origin).dump());
  fill_template(tmpl, css, js, safe, assets, page.html);
  return page;
}

}  // namespace uavsim::cli
