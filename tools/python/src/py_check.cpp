// tools/python/src/py_check.cpp: uavsim.check(): scene files against their expect blocks, as
// `uavsim check` runs them (sim/check.h), with the built-in controllers or a Python one.
//
// The scenes run on worker threads without the GIL (a Python controller takes it in begin_tick),
// while the calling thread waits with the GIL released and polls for Ctrl-C, which only the main
// thread can see. An exception from a scene (the callable's own, an invalid command) stops the
// others and is raised once they are done.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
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

// the arguments' checks, in order (jobs, then the controller and agents); true: a Python
// controller flies the scenes
bool check_args(int jobs, const py::object& controller, const py::object& agents) {
  if (jobs < 1 || jobs > 1024)
    throw py::value_error("jobs: must lie in [1, 1024], got " + std::to_string(jobs));
  const bool python = !controller.is_none();
  if (python && jobs != 1)
    throw py::value_error("jobs: a Python controller runs the scenes one at a time (jobs=1)");
  if (!python && !agents.is_none())
    throw py::value_error("agents: needs a controller callable to fly them");
  if (python && !PyCallable_Check(controller.ptr()))
    throw py::type_error("controller: must be a callable obs -> commands, or None");
  return python;
}

// one scene flown by the Python controller (a scene that does not load gives its error row)
CheckCase check_with_python(const std::string& file, const SceneOverrides& ov,
                            const RunOptions& ro, const py::object& controller,
                            const py::object& agents) {
  std::shared_ptr<const Scene> sc;
  try {
    sc = std::make_shared<const Scene>(load_scene(file, ov));
  } catch (const InputError&) {
    return check_scene(file, ov, ro);  // fails to load the same way: the error row
  }
  HeldController held;
  {
    py::gil_scoped_acquire gil;
    held.ctl = make_py_controller(sc, controller, agents);
  }
  RunOptions with = ro;  // destroyed before `held`, which drops the last reference
  with.controller = held.ctl;
  return check_scene(*sc, with);
}

// what check()'s worker threads share with the thread that waits for them
struct CheckJob {
  CheckJob(const std::vector<std::string>& f, const SceneOverrides& o, const py::object& c,
           const py::object& a, bool py)
      : files(f), ov(o), controller(c), agents(a), python(py), cases(f.size()) {}
  const std::vector<std::string>& files;
  const SceneOverrides& ov;
  const py::object& controller;  // None: the built-in controllers
  const py::object& agents;
  const bool python;  // a Python controller flies the scenes
  std::vector<CheckCase> cases;
  std::atomic<bool> stop{false};
  std::exception_ptr error;  // the first exception from a scene
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;  // every scene finished or skipped
  std::optional<py::error_already_set> interrupt;  // Ctrl-C seen while waiting: raised after
};

// scene k into job.cases[k]; false when it was not run to the end (stopped, or it raised:
// then the exception is kept and the others stop)
bool check_one(CheckJob& job, std::size_t k) {
  if (job.stop.load()) return false;
  RunOptions ro;
  ro.stop = &job.stop;
  try {
    if (!job.python)
      job.cases[k] = check_scene(job.files[k], job.ov, ro);
    else
      job.cases[k] = check_with_python(job.files[k], job.ov, ro, job.controller, job.agents);
  } catch (...) {
    std::lock_guard<std::mutex> lock(job.mu);
    if (!job.error) job.error = std::current_exception();
    job.stop = true;
    return false;
  }
  return !(job.cases[k].loaded && !job.cases[k].ran);  // interrupted
}

// runs every scene on `jobs` worker threads with the GIL released, polling for Ctrl-C every
// 20 ms (which stops the scenes and is kept in job.interrupt)
void run_polling_for_interrupt(CheckJob& job, int jobs) {
  py::gil_scoped_release nogil;
  std::thread runner([&] {
    parallel_for(job.files.size(), jobs, [&](std::size_t k) { return check_one(job, k); });
    std::lock_guard<std::mutex> lock(job.mu);
    job.done = true;
    job.cv.notify_all();
  });
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(job.mu);
      if (job.cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return job.done; })) break;
    }
    py::gil_scoped_acquire gil;
    if (!job.interrupt && PyErr_CheckSignals() != 0) {
      job.interrupt.emplace();
      job.stop = true;
    }
  }
  runner.join();
}

// (rows, junit xml text)
py::tuple check(const std::vector<std::string>& files, py::handle overrides, py::object controller,
                py::object agents, int jobs) {
  const bool python = check_args(jobs, controller, agents);
  const SceneOverrides ov = overrides_from(overrides);
  CheckJob job(files, ov, controller, agents, python);
  run_polling_for_interrupt(job, jobs);
  if (job.error) std::rethrow_exception(job.error);
  if (job.interrupt) throw std::move(*job.interrupt);

  py::list rows;
  for (const CheckCase& c : job.cases) rows.append(case_dict(c));
  return py::make_tuple(rows, junit_xml(job.cases));
}

}  // namespace

void bind_check(py::module_& m) {
  m.def("_check", &check, py::arg("files"), py::arg("overrides") = py::none(),
        py::arg("controller") = py::none(), py::arg("agents") = py::none(), py::arg("jobs") = 1);
}

}  // namespace uavsim::python
