// tools/python/src/bindings.h: what the translation units of the _uavsim extension share.
//
// The bindings are thin: a Scene handle, a Simulator that owns its recorders, a Controller that
// calls a Python callable once per tick with the whole swarm as numpy arrays, and the scene
// check. Names, units and frames are the C++ ones (pos_m, yaw_rad; x east, y north, z up).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>  // in every unit alike: its casters must not differ between them

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "planner/controller.h"
#include "sim/scene.h"

namespace uavsim::python {

namespace py = pybind11;

// a loaded scene, shared with every Simulator made from it (const: never changed after loading)
struct PyScene {
  std::shared_ptr<const Scene> scene;
};

// ---- arrays.cpp: numpy in and out ----

// a JSON value as the Python object json.loads would give
py::object json_to_py(const nlohmann::json& j);

// the dict keys, made once (interned) so a tick does not build key strings. Never freed: they
// would be released after the interpreter is gone.
struct Keys {
  py::str t_s{"t_s"}, tick{"tick"}, dt_s{"dt_s"}, ids{"ids"}, agents{"agents"};
  py::str pos_m{"pos_m"}, pitch_rad{"pitch_rad"}, yaw_rad{"yaw_rad"}, speed_mps{"speed_mps"};
  py::str vel_mps{"vel_mps"}, pitch_rate_rps{"pitch_rate_rps"}, yaw_rate_rps{"yaw_rate_rps"};
  py::str target_m{"target_m"}, target_vel_mps{"target_vel_mps"};
  py::str target_speed_mps{"target_speed_mps"}, target_radius_m{"target_radius_m"};
  py::str target_kind{"target_kind"}, phase{"phase"};
  py::str cmd{"cmd"}, cmd_vel_mps{"cmd_vel_mps"}, terrain_clearance_m{"terrain_clearance_m"};
  py::str in_contact{"in_contact"};
};
const Keys& keys();

// Fills `d` with the swarm's arrays (see the obs docs in uavsim/__init__.py): t_s, tick, dt_s,
// pos_m, pitch_rad, yaw_rad, speed_mps, vel_mps, pitch_rate_rps, yaw_rate_rps, target_m,
// target_vel_mps, target_speed_mps, target_radius_m, target_kind, phase. Fresh arrays each call
// (a controller may keep them); ids is the scene's (static) tuple.
void fill_swarm(py::dict& d, const Scene& scene, py::handle ids, std::int64_t tick, double t_s,
                std::span<const KinState> states, std::span<const Target> targets,
                std::span<const Phase> phases);

// the scene's ids as a tuple of str
py::tuple id_tuple(const Scene& scene);

// "UAV 'wing3' (uavs[3]) at tick 12 (t = 1.2 s)": how sim/stages.cpp names a UAV and a tick
std::string where(const Scene& scene, int uav, std::int64_t tick, double t_s);

// UAV ids (str) or scene indices (int) -> scene indices, in the order given; ValueError naming
// an unknown id or a repeated one
std::vector<int> agent_indices(const Scene& scene, py::handle agents);

// scene overrides from a dict of the CLI flags' names (dt_s, duration_s, model, avoidance,
// controller, seed); TypeError for an unknown key or a wrong type
SceneOverrides overrides_from(py::handle kwargs);

// ---- py_controller.cpp ----

// A Python callable deciding once per tick for the whole swarm (or for `agents`, the scene's
// own controller flying the others). See PyController in py_controller.cpp.
std::shared_ptr<Controller> make_py_controller(std::shared_ptr<const Scene> scene,
                                               py::object callable, py::handle agents);

// ---- the module's parts ----
void bind_simulator(py::module_& m);
void bind_check(py::module_& m);

}  // namespace uavsim::python
