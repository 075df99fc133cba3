// tools/python/src/py_check.cpp: uavsim.check(): scene files against their expect blocks, as
// `uavsim check` runs them (sim/check.h), with the built-in controllers or a Python one.
//
// The scenes run on worker threads without the GIL (a Python controller takes it in begin_tick),
// while the calling thread waits with the GIL released and polls for Ctrl-C, which only the main
// thread can see. An exception from a scene (the callable's own, an invalid command) stops the
// others and is raised once they are done.
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "bindings.h"
#include "sim/check.h"
#include "sim/parallel.h"

namespace uavsim::python {

namespace {

// a controller whose Python objects are released with the GIL held, wherever it goes out of scope
struct HeldController {
  std::shared_ptr<Controller> ctl;
  HeldController() = default;
  HeldController(const HeldController&) = delete;
  HeldController& operator=(const HeldController&) = delete;
  ~HeldController() {
    if (!ctl) return;
    py::gil_scoped_acquire gil;
    ctl.reset();
  }
};

py::dict case_dict(const CheckCase& c) {
  py::dict d;
  d["scene"] = c.name;
  d["file"] = c.file.string();
  d["loaded"] = c.loaded;
  d["error"] = c.loaded ? py::object(py::none()) : py::object(py::str(c.error));
  d["ran"] = c.ran;
  d["no_expectations"] = c.no_expectations;
  d["pass"] = c.pass;
  py::list rows;
  for (const ExpectResult& r : c.rows) {
    py::dict row;
    row["figure"] = r.figure;
    row["expected"] = r.expected;
    row["measured"] = r.measured;
    row["where"] = r.where;
    row["pass"] = r.pass;
    rows.append(std::move(row));
  }
  d["rows"] = std::move(rows);
  d["trajectory_hash"] = c.ran ? py::object(py::str(c.metrics.trajectory_hash)) : py::none();
  d["metrics"] = c.ran ? json_to_py(c.metrics.to_json_summary()) : py::none();
  d["wall_s"] = c.wall_s;
  d["replay"] = c.replay;
  return d;
}

// (rows, junit xml text)
py::tuple check(const std::vector<std::string>& files, py::handle overrides, py::object controller,
                py::object agents, int jobs) {
  if (jobs < 1 || jobs > 1024)
    throw py::value_error("jobs: must lie in [1, 1024], got " + std::to_string(jobs));
  const bool python = !controller.is_none();
  if (python && jobs != 1)
    throw py::value_error("jobs: a Python controller runs the scenes one at a time (jobs=1)");
  if (!python && !agents.is_none())
    throw py::value_error("agents: needs a controller callable to fly them");
  if (python && !PyCallable_Check(controller.ptr()))
    throw py::type_error("controller: must be a callable obs -> commands, or None");
  const SceneOverrides ov = overrides_from(overrides);

  std::vector<CheckCase> cases(files.size());
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;

  auto one = [&](std::size_t k) -> bool {
    if (stop.load()) return false;
    RunOptions ro;
    ro.stop = &stop;
    try {
      if (!python) {
        cases[k] = check_scene(files[k], ov, ro);
      } else {
        std::shared_ptr<const Scene> sc;
        try {
          sc = std::make_shared<const Scene>(load_scene(files[k], ov));
        } catch (const InputError&) {
          cases[k] = check_scene(files[k], ov, ro);  // fails to load the same way: the error row
          return true;
        }
        HeldController held;
        {
          py::gil_scoped_acquire gil;
          held.ctl = make_py_controller(sc, controller, agents);
        }
        RunOptions with = ro;  // destroyed before `held`, which drops the last reference
        with.controller = held.ctl;
        cases[k] = check_scene(*sc, with);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
      stop = true;
      return false;
    }
    return !(cases[k].loaded && !cases[k].ran);  // interrupted
  };

  std::optional<py::error_already_set> interrupt;
  {
    py::gil_scoped_release nogil;
    std::thread runner([&] {
      parallel_for(files.size(), jobs, one);
      std::lock_guard<std::mutex> lock(mu);
      done = true;
      cv.notify_all();
    });
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mu);
        if (cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return done; })) break;
      }
      py::gil_scoped_acquire gil;
      if (!interrupt && PyErr_CheckSignals() != 0) {
        interrupt.emplace();
        stop = true;
      }
    }
    runner.join();
  }
  if (error) std::rethrow_exception(error);
  if (interrupt) throw std::move(*interrupt);

  py::list rows;
  for (const CheckCase& c : cases) rows.append(case_dict(c));
  return py::make_tuple(rows, junit_xml(cases));
}

}  // namespace

void bind_check(py::module_& m) {
  m.def("_check", &check, py::arg("files"), py::arg("overrides") = py::none(),
        py::arg("controller") = py::none(), py::arg("agents") = py::none(), py::arg("jobs") = 1);
}

}  // namespace uavsim::python
