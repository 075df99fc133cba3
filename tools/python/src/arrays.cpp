// tools/python/src/arrays.cpp: numpy arrays and Python values from the simulator's C++ data.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "bindings.h"
#include "models/kinematics.h"

namespace uavsim::python {

const Keys& keys() {
  static const Keys* k = new Keys();  // never freed (see bindings.h)
  return *k;
}

py::object json_to_py(const nlohmann::json& j) {
  using V = nlohmann::json::value_t;
  switch (j.type()) {
    case V::null:
      return py::none();
    case V::boolean:
      return py::bool_(j.get<bool>());
    case V::number_integer:
      return py::int_(j.get<std::int64_t>());
    case V::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case V::number_float:
      return py::float_(j.get<double>());
    case V::string:
      return py::str(j.get_ref<const std::string&>());
    case V::array: {
      py::list l;
      for (const auto& e : j) l.append(json_to_py(e));
      return l;
    }
    case V::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = json_to_py(it.value());
      return d;
    }
    case V::binary:
    case V::discarded:
      break;
  }
  return py::none();
}

namespace {

py::array_t<double> column(std::size_t n) {
  return py::array_t<double>(static_cast<py::ssize_t>(n));
}
py::array_t<double> rows3(std::size_t n) {
  return py::array_t<double>({static_cast<py::ssize_t>(n), py::ssize_t{3}});
}

}  // namespace

void fill_swarm(py::dict& d, const Scene& scene, py::handle ids, std::int64_t tick, double t_s,
                std::span<const KinState> states, std::span<const Target> targets,
                std::span<const Phase> phases) {
  const Keys& k = keys();
  const std::size_t n = states.size();
  auto pos = rows3(n), vel = rows3(n), tpos = rows3(n), tvel = rows3(n);
  auto pitch = column(n), yaw = column(n), speed = column(n), prate = column(n), yrate = column(n);
  auto tspeed = column(n), tradius = column(n);
  py::array_t<std::int64_t> kind(static_cast<py::ssize_t>(n)), phase(static_cast<py::ssize_t>(n));
  double *pp = pos.mutable_data(), *pv = vel.mutable_data(), *ptp = tpos.mutable_data(),
         *ptv = tvel.mutable_data();
  double *pt = pitch.mutable_data(), *py_ = yaw.mutable_data(), *ps = speed.mutable_data(),
         *ppr = prate.mutable_data(), *pyr = yrate.mutable_data(), *pts = tspeed.mutable_data(),
         *ptr = tradius.mutable_data();
  std::int64_t *pk = kind.mutable_data(), *pph = phase.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const KinState& s = states[i];
    const Target& tg = targets[i];
    const Eigen::Vector3d v = s.speed_mps * heading_vector(s.pitch_rad, s.yaw_rad);
    for (int c = 0; c < 3; ++c) {
      pp[3 * i + c] = s.pos_m[c];
      pv[3 * i + c] = v[c];
      ptp[3 * i + c] = tg.pos_m[c];
      ptv[3 * i + c] = tg.vel_mps[c];
    }
    pt[i] = s.pitch_rad;
    py_[i] = s.yaw_rad;
    ps[i] = s.speed_mps;
    ppr[i] = s.pitch_rate_rps;
    pyr[i] = s.yaw_rate_rps;
    pts[i] = tg.speed_mps;
    ptr[i] = tg.radius_m;
    pk[i] = static_cast<std::int64_t>(tg.kind);
    pph[i] = static_cast<std::int64_t>(phases[i]);
  }
  d[k.t_s] = py::float_(t_s);
  d[k.tick] = py::int_(tick);
  d[k.dt_s] = py::float_(scene.dt_s);
  d[k.ids] = ids;
  d[k.pos_m] = std::move(pos);
  d[k.pitch_rad] = std::move(pitch);
  d[k.yaw_rad] = std::move(yaw);
  d[k.speed_mps] = std::move(speed);
  d[k.vel_mps] = std::move(vel);
  d[k.pitch_rate_rps] = std::move(prate);
  d[k.yaw_rate_rps] = std::move(yrate);
  d[k.target_m] = std::move(tpos);
  d[k.target_vel_mps] = std::move(tvel);
  d[k.target_speed_mps] = std::move(tspeed);
  d[k.target_radius_m] = std::move(tradius);
  d[k.target_kind] = std::move(kind);
  d[k.phase] = std::move(phase);
}

py::tuple id_tuple(const Scene& scene) {
  py::tuple t(scene.size());
  for (std::size_t i = 0; i < scene.size(); ++i) t[i] = py::str(scene.uavs[i].id);
  return t;
}

std::string where(const Scene& scene, int uav, std::int64_t tick, double t_s) {
  char b[96];
  std::snprintf(b, sizeof b, "' (uavs[%d]) at tick %lld (t = %g s)", uav,
                static_cast<long long>(tick), t_s);
  std::string s("UAV '");
  s.append(scene.uavs[static_cast<std::size_t>(uav)].id).append(b);
  return s;
}

std::vector<int> agent_indices(const Scene& scene, py::handle agents) {
  if (py::isinstance<py::str>(agents))
    throw py::type_error("agents: give a list of UAV ids, not one string (e.g. agents=['" +
                         py::cast<std::string>(agents) + "'])");
  std::vector<int> out;
  std::vector<std::uint8_t> seen(scene.size(), 0);
  for (py::handle a : py::iter(agents)) {
    int i = -1;
    if (py::isinstance<py::str>(a)) {
      const auto id = py::cast<std::string>(a);
      for (std::size_t k = 0; k < scene.size(); ++k)
        if (scene.uavs[k].id == id) i = static_cast<int>(k);
      if (i < 0) {
        std::string ids;
        for (const auto& u : scene.uavs) ids.append(ids.empty() ? "" : ", ").append(u.id);
        throw py::value_error("agents: no UAV '" + id + "' in scene '" + scene.name +
                              "'; its UAVs are " + ids);
      }
    } else if (PyLong_Check(a.ptr()) && !PyBool_Check(a.ptr())) {
      const long long v = py::cast<long long>(a);
      if (v < 0 || v >= static_cast<long long>(scene.size()))
        throw py::value_error("agents: index " + std::to_string(v) + " is outside 0.." +
                              std::to_string(scene.size() - 1));
      i = static_cast<int>(v);
    } else {
      throw py::type_error(
          "agents: each entry must be a UAV id (str) or a scene index (int), got " +
          std::string(py::str(py::type::handle_of(a).attr("__name__"))));
    }
    if (seen[static_cast<std::size_t>(i)])
      throw py::value_error("agents: UAV '" + scene.uavs[static_cast<std::size_t>(i)].id +
                            "' is named twice");
    seen[static_cast<std::size_t>(i)] = 1;
    out.push_back(i);
  }
  if (out.empty())
    throw py::value_error("agents: empty; name at least one UAV id (or pass None for all)");
  return out;
}

namespace {

double number_arg(const char* key, py::handle v) {
  if (PyBool_Check(v.ptr()) || !(PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr())))
    throw py::type_error(std::string(key) + ": must be a number, got " +
                         std::string(py::str(py::type::handle_of(v).attr("__name__"))));
  return py::cast<double>(v);
}

std::string str_arg(const char* key, py::handle v) {
  if (!py::isinstance<py::str>(v))
    throw py::type_error(std::string(key) + ": must be a str, got " +
                         std::string(py::str(py::type::handle_of(v).attr("__name__"))));
  return py::cast<std::string>(v);
}

}  // namespace

SceneOverrides overrides_from(py::handle kwargs) {
  SceneOverrides ov;
  if (kwargs.is_none()) return ov;
  for (auto item : py::cast<py::dict>(kwargs)) {
    const auto key = py::cast<std::string>(item.first);
    const py::handle v = item.second;
    if (v.is_none()) continue;
    if (key == "dt_s") {
      ov.dt_s = number_arg("dt_s", v);
    } else if (key == "duration_s") {
      ov.duration_s = number_arg("duration_s", v);
    } else if (key == "model") {
      ov.model = str_arg("model", v);
    } else if (key == "avoidance") {
      ov.avoidance = str_arg("avoidance", v);
    } else if (key == "controller") {
      ov.controller = str_arg("controller", v);
    } else if (key == "seed") {
      if (PyBool_Check(v.ptr()) || !PyLong_Check(v.ptr()))
        throw py::type_error("seed: must be an int, got " +
                             std::string(py::str(py::type::handle_of(v).attr("__name__"))));
      const py::int_ big = py::reinterpret_borrow<py::int_>(v);
      if (big < py::int_(0) || big > py::int_(INT64_MAX))
        throw py::value_error("seed: must be an integer in [0, 9223372036854775807], got " +
                              std::string(py::str(v)));
      ov.seed = py::cast<std::uint64_t>(v);
    } else {
      throw py::type_error("unknown scene override '" + key +
                           "'; valid: dt_s, duration_s, model, avoidance, controller, seed");
    }
  }
  return ov;
}

}  // namespace uavsim::python
