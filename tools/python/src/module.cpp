// tools/python/src/module.cpp: the _uavsim extension: scenes, the name tables, errors.
// The Python package (tools/python/uavsim/) wraps it; users import uavsim, not _uavsim.

#include "bindings.h"
#include "models/kinematics.h"
#include "models/model.h"
#include "planner/mission.h"
#include "sim/atomic_file.h"
#include "sim/cpu_check.h"
#include "sim/errors.h"
#include "sim/run_format.h"
#include "sim/sweep.h"
#include "tools/cli_common.h"

#ifndef UAVSIM_VERSION
#define UAVSIM_VERSION "0"
#endif

namespace uavsim::python {

namespace {

// Target::Kind has no name table in C++; these follow its enumerators in order
constexpr const char* kTargetKinds[] = {"velocity", "slot", "area", "loiter"};
static_assert(static_cast<int>(Target::Kind::kVelocity) == 0 &&
              static_cast<int>(Target::Kind::kSlot) == 1 &&
              static_cast<int>(Target::Kind::kArea) == 2 &&
              static_cast<int>(Target::Kind::kLoiter) == 3);

py::tuple phase_names() {
  // phase_name()'s table, in enumerator order, as far as parse_phase reads each name back
  std::vector<std::string> names;
  for (int k = 0; k < 256; ++k) {
    Phase p{};
    const char* name = phase_name(static_cast<Phase>(k));
    if (!parse_phase(name, &p) || static_cast<int>(p) != k) break;
    names.emplace_back(name);
  }
  return py::cast(names);
}

py::array_t<std::int8_t> trend_table() {
  const auto& t = all_trends();
  py::array_t<std::int8_t> a({static_cast<py::ssize_t>(t.size()), py::ssize_t{3}});
  std::int8_t* p = a.mutable_data();
  for (std::size_t k = 0; k < t.size(); ++k) {
    p[3 * k] = t[k].f_l;
    p[3 * k + 1] = t[k].f_pitch;
    p[3 * k + 2] = t[k].f_yaw;
  }
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

PyScene load(py::object path, py::handle overrides) {
  const std::string file = py::str(py::module_::import("os").attr("fspath")(path));
  const SceneOverrides ov = overrides_from(overrides);
  try {
    return PyScene{std::make_shared<const Scene>(load_scene(file, ov))};
  } catch (const InputError& e) {
    // an override's message names its command-line flag: name the keyword given instead
    static const char* const flags[][2] = {{"--dt:", "dt_s:"},
                                           {"--duration:", "duration_s:"},
                                           {"--model:", "model:"},
                                           {"--avoidance:", "avoidance:"},
                                           {"--controller:", "controller:"},
                                           {"--seed:", "seed:"}};
    const std::string what = e.what();
    for (const auto& f : flags)
      if (what.rfind(f[0], 0) == 0)
        throw InputError(std::string(f[1]).append(what.substr(std::string(f[0]).size())));
    throw;
  }
}

py::list uav_ids(const PyScene& s) {
  py::list l;
  for (const auto& u : s.scene->uavs) l.append(u.id);
  return l;
}

py::dict airframe_dict(const Airframe& a) {
  py::dict d;
  for (const auto& f : airframe_fields()) d[f.spec.key] = a.*f.member;
  return d;
}

py::object sweep_dict(const PyScene& s) {
  if (!s.scene->sweep) return py::none();
  const SweepSpec& w = *s.scene->sweep;
  py::dict d;
  d["position_jitter_m"] =
      py::make_tuple(w.position_jitter_m.x(), w.position_jitter_m.y(), w.position_jitter_m.z());
  d["yaw_jitter_deg"] = w.yaw_jitter_deg;
  d["speed_jitter_mps"] = w.speed_jitter_mps;
  d["min_start_separation_m"] = w.min_start_separation_m;
  d["min_time_to_conflict_s"] = w.min_time_to_conflict_s;
  d["runs"] = w.runs;
  return d;
}

}  // namespace

}  // namespace uavsim::python

PYBIND11_MODULE(_uavsim, m) {
  using namespace uavsim;
  using namespace uavsim::python;
  // a build for AVX2 on a CPU without it: an ImportError that says so, before anything uses it
  if (const std::string e = cpu_mismatch(); !e.empty()) throw py::import_error(e);
  m.doc() = "uavsim's C++ core (pybind11); import uavsim instead";
  m.attr("__version__") = UAVSIM_VERSION;

  // user input errors are ValueError (the message names the file, key path and what is valid);
  // outputs that cannot be written are OSError
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

#ifdef UAVSIM_WITH_RENDER
  m.attr("HAS_RENDER") = true;
#else
  m.attr("HAS_RENDER") = false;  // -DUAVSIM_RENDER=OFF: Simulator.render() raises
#endif
  m.attr("TRENDS") = trend_table();
  m.attr("PHASES") = phase_names();
  m.attr("TARGET_KINDS") =
      py::make_tuple(kTargetKinds[0], kTargetKinds[1], kTargetKinds[2], kTargetKinds[3]);
  {
    py::list names;
    for (const ModelInfo& mi : models()) names.append(mi.name);
    m.attr("MODELS") = py::tuple(names);
  }
  {
    py::list cols;
    for (const TrajectoryColumn& c : trajectory_columns())
      cols.append(py::make_tuple(c.name, c.unit));
    m.attr("TRAJECTORY_COLUMNS") = py::tuple(cols);
  }

  m.def("controllers", [] {
    py::list out;
    for (const ControllerInfo& c : builtin_controllers())
      out.append(py::make_tuple(c.name, c.description));
    return out;
  });

  py::class_<PyScene>(m, "Scene",
                      "A loaded, validated scene (uavsim.load_scene). Immutable; shared by every "
                      "Simulator made from it.")
      .def_property_readonly("name", [](const PyScene& s) { return s.scene->name; })
      .def_property_readonly("description", [](const PyScene& s) { return s.scene->description; })
      .def_property_readonly("file", [](const PyScene& s) { return s.scene->file.string(); })
      .def_property_readonly("uav_ids", &uav_ids)
      .def_property_readonly("size", [](const PyScene& s) { return s.scene->size(); })
      .def_property_readonly("dt_s", [](const PyScene& s) { return s.scene->dt_s; })
      .def_property_readonly("duration_s", [](const PyScene& s) { return s.scene->duration_s; })
      .def_property_readonly("ticks", [](const PyScene& s) { return s.scene->ticks(); })
      .def_property_readonly("seed", [](const PyScene& s) { return s.scene->seed; })
      .def_property_readonly("model", [](const PyScene& s) { return model_name(s.scene->model); })
      .def_property_readonly("avoidance",
                             [](const PyScene& s) { return avoidance_name(s.scene->avoidance); })
      .def_property_readonly("controller",
                             [](const PyScene& s) { return s.scene->controller.type; })
      .def_property_readonly("has_formation",
                             [](const PyScene& s) { return s.scene->mission.has_formation(); })
      .def_property_readonly("priority_order",
                             [](const PyScene& s) { return s.scene->priority.order; })
      .def_property_readonly(
          "collision_radius_m",
          [](const PyScene& s) {
            py::array_t<double> a(static_cast<py::ssize_t>(s.scene->size()));
            for (std::size_t i = 0; i < s.scene->size(); ++i)
              a.mutable_data()[i] = s.scene->uavs[i].airframe.collision_radius_m;
            return a;
          },
          "R_o of every UAV (m), scene order")
      .def(
          "airframe",
          [](const PyScene& s, py::ssize_t i) {
            if (i < 0 || i >= static_cast<py::ssize_t>(s.scene->size()))
              throw py::index_error("airframe: no UAV " + std::to_string(i));
            return airframe_dict(s.scene->uavs[static_cast<std::size_t>(i)].airframe);
          },
          py::arg("i"),
          "UAV i's airframe limits (Table 1 keys and units, as scene files name them)")
      .def_property_readonly("sweep", &sweep_dict,
                             "the scene's sweep block (jitter ranges), or None")
      .def(
          "variant",
          [](const PyScene& s, std::uint64_t seed) {
            // the same jitter `uavsim sweep` applies; not validated (see infeasibility, validate)
            return PyScene{std::make_shared<const Scene>(make_variant(*s.scene, seed))};
          },
          py::arg("seed"),
          "The sweep variant of this seed (`uavsim run --variant SEED`): starts jittered within "
          "the sweep block. ValueError when the scene has no sweep block.")
      .def(
          "infeasibility",
          [](const PyScene& s) { return infeasibility(*s.scene, sweep_spec(*s.scene)); },
          "'' when the starts are feasible under the sweep block's rules, else why not")
      .def(
          "validate", [](const PyScene& s) { validate_scene(*s.scene); },
          "Raises ValueError when the scene breaks an invariant (a variant's overlapping starts)")
      .def(
          "to_dict", [](const PyScene& s) { return json_to_py(run_scene_json(*s.scene)); },
          "the resolved scene, as run_scene.json holds it")
      .def("__repr__", [](const PyScene& s) {
        std::string r("<uavsim.Scene '");
        r.append(s.scene->name).append("': ").append(std::to_string(s.scene->size()));
        r.append(" UAVs, model ").append(model_name(s.scene->model)).append(", controller ");
        r.append(s.scene->controller.type).append(">");
        return r;
      });

  m.def(
      "load_plugin",
      [](py::object path) {
        const std::string file = py::str(py::module_::import("os").attr("fspath")(path));
        try {
          cli::load_plugins({file});
        } catch (const InputError& e) {
          // its message names the command-line flag
          std::string what = e.what();
          if (what.rfind("--plugin ", 0) == 0)
            what = std::string("load_plugin: ").append(what.substr(9));
          throw InputError(what);
        }
      },
      py::arg("path"),
      "Loads the controllers of a C++ plugin (a shared library exporting "
      "uavsim_plugin_register, as for `--plugin`); scenes may then name them. Loading the same "
      "file twice does nothing.");
  m.def("_load_scene", &load, py::arg("path"), py::arg("overrides") = py::none());
  m.def(
      "_write_file_atomic",
      [](const std::string& path, const std::string& text) { write_file_atomic(path, text); },
      py::arg("path"), py::arg("text"));

  bind_simulator(m);
  bind_check(m);
}
