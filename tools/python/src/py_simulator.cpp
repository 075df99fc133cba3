// tools/python/src/py_simulator.cpp: uavsim.Simulator, a uavsim::Simulator that owns its
// recorders.
//
// Outputs follow one rule: a run that ends (step() returned False, or run() returned) commits
// out_dir as `uavsim run` would write it; a run that raises (an invalid command, the callable's
// exception, KeyboardInterrupt) destroys its RunRecorder uncommitted, which removes the staging
// folder, so out_dir is left as it was.
//
// The GIL is released while C++ runs; the Python controller takes it back inside begin_tick
// only. Ctrl-C during run() is seen between ticks through the progress callback (which takes the
// GIL for PyErr_CheckSignals), stops the run through its stop flag and is raised afterwards.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>

#include "bindings.h"
#include "planner/mission.h"
#include "sim/errors.h"
#include "sim/recorder.h"
#include "sim/sim.h"
#include "sim/world.h"
#ifdef UAVSIM_WITH_RENDER
#include "sim/render/frame_renderer.h"
#endif

namespace uavsim::python {

namespace {

using Clock = std::chrono::steady_clock;

// every event of the run, for Simulator.events()
class EventLog final : public TickObserver {
 public:
  void on_tick(const Scene&, const SimState&) override {}
  void on_event(const Event& e) override { events.push_back(e); }
  std::vector<Event> events;
};

class PySimulator {
 public:
  PySimulator(const PyScene& sc, py::object controller, py::object out_dir, py::object agents,
              bool force, bool record, int threads, const std::string& trajectory,
              int record_every, bool time_stages)
      : scene_(sc.scene), ids_(id_tuple(*scene_)) {
    if (threads < 0 || threads > 1024)
      throw py::value_error("threads: must lie in [0, 1024] (0: every hardware thread), got " +
                            std::to_string(threads));
    if (record_every < 1 || record_every > 1000000)
      throw py::value_error("record_every: must lie in [1, 1000000], got " +
                            std::to_string(record_every));
    TrajectoryFormat format = TrajectoryFormat::kCsv;
    if (!parse_trajectory_format(trajectory, &format))
      throw py::value_error("trajectory: must be \"csv\", \"hdf5\" or \"none\", got \"" +
                            trajectory + "\"");
    std::shared_ptr<Controller> ctl;
    if (!controller.is_none()) {
      ctl = make_py_controller(scene_, controller, agents);
    } else if (!agents.is_none()) {
      throw py::value_error(
          "agents: needs a controller callable to fly them (controller=None flies every UAV "
          "with the scene's own controller)");
    }
    SimOptions so;
    so.controller = ctl;
    so.threads = threads;
    so.time_stages = time_stages;
    if (out_dir.is_none() && (format != TrajectoryFormat::kCsv || record_every != 1))
      throw py::value_error("trajectory and record_every: apply to what out_dir gets; give out_dir");
    if (!out_dir.is_none()) {
      const std::string dir = py::str(py::module_::import("os").attr("fspath")(out_dir));
      RunWriter::Options wo;
      wo.force = force;
      wo.trajectory = format;
      wo.record_every = record_every;
      rec_ = std::make_unique<RunRecorder>(dir, wo);  // InputError (ValueError) on a bad DIR
      so.observers.push_back(rec_.get());
    }
    if (record) {
      mem_ = std::make_unique<MemoryRecorder>(*scene_);
      so.observers.push_back(mem_.get());
    }
    so.observers.push_back(&log_);
    sim_ = std::make_unique<Simulator>(scene_, so);
  }

  bool step() {
    if (sim_->finished()) return false;
    Busy busy(*this);
    bool more = false;
    const auto t0 = Clock::now();
    try {
      py::gil_scoped_release nogil;
      more = sim_->step();
    } catch (const py::error_already_set& e) {
      wall_s_ += seconds_since(t0);
      raised(e);
      throw;
    } catch (...) {
      wall_s_ += seconds_since(t0);
      abandon();
      throw;
    }
    wall_s_ += seconds_since(t0);
    if (!more) commit();
    return more;
  }

  py::object run() {
    if (!sim_->finished()) {
      Busy busy(*this);
      stop_ = false;
      std::optional<py::error_already_set> interrupt;
      double run_wall_s = 0;
      try {
        py::gil_scoped_release nogil;
        const Metrics& m = sim_->run(&stop_, [&](std::int64_t, std::int64_t) {
          py::gil_scoped_acquire gil;
          if (!interrupt && PyErr_CheckSignals() != 0) {
            interrupt.emplace();  // fetches the pending KeyboardInterrupt (or a handler's error)
            stop_ = true;
          }
        });
        run_wall_s = m.wall_time_s;
      } catch (const py::error_already_set& e) {
        raised(e);
        throw;
      } catch (...) {
        abandon();
        throw;
      }
      wall_s_ += run_wall_s;  // the Simulator's own timing, as `uavsim run` reports it
      if (interrupt) {
        abandon();
        throw std::move(*interrupt);
      }
      commit();
    }
    return metrics();
  }

  py::object metrics() const { return json_to_py(metrics_json()); }

  py::dict state() const {
    const SimState& s = sim_->state();
    const Scene& sc = *scene_;
    const Keys& k = keys();
    // the targets and phases at t_s, as the next tick's targets stage will compute them (on a
    // copy of the mission state: the run is not touched). SimState::target still holds the
    // previous tick's, one tick behind the positions.
    MissionState ms = s.mission;
    targets_.resize(sc.size());
    update_mission(sc.mission, sim_->formation_limits(), s.uav, s.t_s, sc.dt_s, ms, targets_,
                   &sim_->world());
    py::dict d;
    fill_swarm(d, sc, ids_, s.tick, s.t_s, s.uav, targets_, ms.phase);
    const std::size_t n = sc.size();
    py::array_t<std::int8_t> cmd({static_cast<py::ssize_t>(n), py::ssize_t{3}});
    py::array_t<double> vel({static_cast<py::ssize_t>(n), py::ssize_t{3}});
    py::array_t<double> clear(static_cast<py::ssize_t>(n));
    py::array_t<bool> contact(static_cast<py::ssize_t>(n));
    std::int8_t* pc = cmd.mutable_data();
    double* pv = vel.mutable_data();
    double* pcl = clear.mutable_data();
    bool* pin = contact.mutable_data();
    for (std::size_t i = 0; i < n; ++i) {
      const Trend f = recorded_trend(sc.model, s.cmd[i]);
      pc[3 * i] = f.f_l;
      pc[3 * i + 1] = f.f_pitch;
      pc[3 * i + 2] = f.f_yaw;
      for (int c = 0; c < 3; ++c) pv[3 * i + c] = s.cmd[i].vel_mps[c];
      pcl[i] = sim_->world().height_above_terrain(s.uav[i].pos_m);
      pin[i] = s.terrain_contact.size() > i && s.terrain_contact[i] != 0;
    }
    for (const auto& [a, b] : s.pairs_in_contact) pin[a] = pin[b] = true;
    for (const auto& [u, o] : s.obstacle_contacts) pin[u] = true;
    d[k.cmd] = std::move(cmd);
    d[k.cmd_vel_mps] = std::move(vel);
    d[k.terrain_clearance_m] = std::move(clear);
    d[k.in_contact] = std::move(contact);
    return d;
  }

  py::list events(std::size_t start) const {
    py::list out;
    for (std::size_t k = start; k < log_.events.size(); ++k) {
      const Event& e = log_.events[k];
      py::dict d;
      d["t_s"] = e.t_s;
      d["type"] = e.type;
      if (e.data.is_object())
        for (auto it = e.data.begin(); it != e.data.end(); ++it)
          d[py::str(it.key())] = json_to_py(it.value());
      out.append(std::move(d));
    }
    return out;
  }

  std::string trajectory_hash() const { return sim_->trajectory_hash(); }
  const StageTimer& timer() const { return sim_->state().timer; }
  bool finished() const { return sim_->finished(); }
  std::int64_t tick() const { return sim_->state().tick; }
  double t_s() const { return sim_->state().t_s; }
  PyScene scene() const { return PyScene{scene_}; }
  std::string controller_name() const { return sim_->controller().name(); }

#ifdef UAVSIM_WITH_RENDER
  py::array_t<std::uint8_t> render(std::optional<double> t_s, int width, int height,
                                   const std::string& camera, double trail_s, bool spheres) {
    if (!mem_)
      throw py::value_error(
          "render: this Simulator keeps no record of its run; make it with record=True");
    const RunData& run = mem_->run();
    if (run.tick_count() == 0)
      throw py::value_error("render: nothing recorded yet; call step() first");
    render::RenderOptions o;
    o.width = width;
    o.height = height;
    o.camera = camera;
    o.trail_s = trail_s;
    o.spheres = spheres;
    // the renderer frames the camera over the run it is given, so it is rebuilt when the run grew
    // or the options changed
    if (!renderer_ || renderer_ticks_ != run.tick_count() || width != r_opts_.width ||
        height != r_opts_.height || camera != r_opts_.camera || trail_s != r_opts_.trail_s ||
        spheres != r_opts_.spheres) {
      renderer_.reset();
      renderer_ = std::make_unique<render::FrameRenderer>(run, o);  // InputError on bad options
      renderer_ticks_ = run.tick_count();
      r_opts_ = o;
    }
    render::Image img;
    renderer_->render(t_s.value_or(run.t_end_s()), img);
    py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(img.height),
                                   static_cast<py::ssize_t>(img.width), py::ssize_t{3}});
    std::uint8_t* p = out.mutable_data();
    const std::size_t px =
        static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
    for (std::size_t k = 0; k < px; ++k) {
      p[3 * k] = img.rgba[4 * k];
      p[3 * k + 1] = img.rgba[4 * k + 1];
      p[3 * k + 2] = img.rgba[4 * k + 2];
    }
    return out;
  }
#endif

 private:
  // one call at a time: the GIL is released while C++ runs, so a second Python thread could
  // otherwise step the same simulator concurrently
  struct Busy {
    explicit Busy(PySimulator& s) : sim(s) {
      if (sim.busy_)
        throw std::runtime_error(
            "Simulator: already running (step() or run() called from another thread, or from "
            "inside its own controller)");
      sim.busy_ = true;
    }
    ~Busy() { sim.busy_ = false; }
    PySimulator& sim;
  };

  static double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }

  // the run raised: nothing is written (the recorder's staging folder goes with it)
  void abandon() { rec_.reset(); }
  // the callable raised
  void raised(const py::error_already_set& e) {
    stop_reason_ = "controller raised ";
    stop_reason_.append(py::str(e.type().attr("__name__")));
    abandon();
  }

  // the run ended: its outputs are committed, and its metrics kept as metrics.json has them
  void commit() {
    Metrics m = sim_->state().metrics;
    m.wall_time_s = wall_s_;
    if (rec_) {
      rec_->commit(*scene_, m);
      rec_.reset();
    }
    final_ = m.to_json(*scene_);
  }

  nlohmann::json metrics_json() const {
    if (final_) return *final_;
    // so far: the figures finish() fills at the end, from the state
    const SimState& s = sim_->state();
    Metrics m = s.metrics;
    if (!sim_->finished()) {
      m.ticks = s.tick;
      m.sim_time_s = s.t_s;
      m.trajectory_hash = hash_text(s.hash);
      m.completed = false;
      m.stop_reason = "running";
    }
    if (!stop_reason_.empty()) m.stop_reason = stop_reason_;
    m.wall_time_s = wall_s_;
    return m.to_json(*scene_);
  }

  std::shared_ptr<const Scene> scene_;
  py::tuple ids_;
  mutable std::vector<Target> targets_;  // state()'s scratch
  std::string stop_reason_;  // when the callable raised: what, instead of the C++ reason
  std::unique_ptr<RunRecorder> rec_;
  std::unique_ptr<MemoryRecorder> mem_;
  EventLog log_;
#ifdef UAVSIM_WITH_RENDER
  std::unique_ptr<render::FrameRenderer> renderer_;  // reads mem_'s run: destroyed before it
  std::size_t renderer_ticks_ = 0;
  render::RenderOptions r_opts_;
#endif
  std::optional<nlohmann::json> final_;
  double wall_s_ = 0;  // inside step() and run()
  std::atomic<bool> stop_{false};
  bool busy_ = false;
  std::unique_ptr<Simulator> sim_;  // observes the recorders above: destroyed first
};

// stage_times()'s docstring, its stage names from stage_name() (the one list of them)
const std::string& stage_times_doc() {
  static const std::string doc = [] {
    std::string d =
        "Wall time per stage so far (time_stages=True): {stage: {'seconds': total, 'runs': "
        "times it ran}}, the stages in tick order: ";
    for (std::size_t k = 0; k < kStageCount; ++k)
      d += std::string(k ? ", " : "") + stage_name(static_cast<Stage>(k));
    return d + ".";
  }();
  return doc;
}

}  // namespace

void bind_simulator(py::module_& m) {
  py::class_<PySimulator>(m, "Simulator", R"doc(
Simulator(scene, controller=None, out_dir=None, agents=None, *, force=False, record=False)

One run of a scene (uavsim.load_scene). The tick loop is the C++ one: same scene, same bytes,
same trajectory hash as `uavsim run`.

controller  None: the scene's own controller (its "controller" block; `uavsim.controllers()`
            lists them). A callable: called once per tick as controller(obs) -> commands with
            the whole swarm in `obs` (a dict of numpy arrays; help(uavsim) lists them), returning
            an (N, 3) integer array of trends in {-1, 0, 1} (paper model) or an (N, 3) float
            array of velocities in m/s, inertial frame (point-mass model). Checked every tick:
            a wrong shape or dtype, a trend outside {-1, 0, 1} or a non-finite velocity raises
            ValueError naming the UAV and the tick. The callable's own exceptions propagate.
agents      with a callable: the UAV ids (or scene indices) it flies; the scene's controller
            flies the rest. The callable then returns (len(agents), 3) rows in agents order (or
            (N, 3) rows in scene order, of which the agents' rows are used). obs["agents"] holds
            their scene indices.
out_dir     writes trajectory.csv, events.jsonl, metrics.json and run_scene.json there, exactly
            as `uavsim run --out` does, when the run ends (step() returns False, run() returns).
            A run that raises (an invalid command, an exception in the callable, Ctrl-C) writes
            nothing and leaves out_dir as it was.
force       write into a non-empty out_dir that holds no uavsim run.
record      keep the run in memory, for render().
threads     worker threads for the tick (0, the default: every hardware thread). The run is
            byte-identical for any number. A Python controller is called from one thread.
trajectory  what out_dir gets as the trajectory: "csv" (trajectory.csv, the default), "hdf5"
            (trajectory.h5) or "none", as `uavsim run --trajectory`.
record_every  record every K-th tick (and the last), as `uavsim run --record-every`.
time_stages   time every stage of every tick (stage_times()), as `uavsim run --stage-times`.
)doc")
      .def(py::init<const PyScene&, py::object, py::object, py::object, bool, bool, int,
                    const std::string&, int, bool>(),
           py::arg("scene"), py::arg("controller") = py::none(), py::arg("out_dir") = py::none(),
           py::arg("agents") = py::none(), py::kw_only(), py::arg("force") = false,
           py::arg("record") = false, py::arg("threads") = 0, py::arg("trajectory") = "csv",
           py::arg("record_every") = 1, py::arg("time_stages") = false)
      .def("step", &PySimulator::step,
           "Runs one tick. Returns False once the run is over (the final row was recorded); "
           "out_dir is written then.")
      .def("run", &PySimulator::run,
           "Runs to the end and returns the metrics (the dict metrics.json holds). Ctrl-C stops "
           "it at the end of a tick and raises KeyboardInterrupt (nothing written).")
      .def("state", &PySimulator::state,
           "The swarm now, as numpy arrays: the observation's keys (the state at t_s, the rates "
           "of the tick that led here, the targets and phases at t_s as the next tick computes "
           "them) plus cmd (N, 3) int8 trends and cmd_vel_mps (N, 3) "
           "(point mass) of the last tick, terrain_clearance_m (N,) (inf where no terrain is "
           "below) and in_contact (N,) bool (touching a teammate, terrain or an obstacle).")
      .def("metrics", &PySimulator::metrics,
           "The metrics so far (after the run: exactly metrics.json's contents).")
      .def("events", &PySimulator::events, py::arg("start") = 0,
           "The run's events (as events.jsonl has them) from index `start` on: dicts with t_s, "
           "type and the event's fields.")
      .def(
          "stage_times",
          [](const PySimulator& p) {
            const StageTimer& t = p.timer();
            if (!t.on)
              throw std::runtime_error("stage_times: the simulator was made without time_stages=True");
            py::dict d;
            for (std::size_t k = 0; k < kStageCount; ++k) {
              const Stage s = static_cast<Stage>(k);
              py::dict one;
              one["seconds"] = t.seconds_of(s);
              one["runs"] = t.runs_of(s);
              d[stage_name(s)] = one;
            }
            return d;
          },
          stage_times_doc().c_str())
      .def("trajectory_hash", &PySimulator::trajectory_hash,
           "'state64:<16 hex>' over the ticks so far: what `uavsim run` prints at the end.")
#ifdef UAVSIM_WITH_RENDER
      .def("render", &PySimulator::render, py::arg("t_s") = py::none(), py::arg("width") = 640,
           py::arg("height") = 480, py::arg("camera") = "overview", py::arg("trail_s") = 20.0,
           py::arg("spheres") = false,
           "An RGB frame (height, width, 3) uint8 of the recorded run at t_s (default: the last "
           "recorded tick) through the OSMesa renderer (`uavsim render`'s). Needs record=True.")
#else
      .def(
          "render",
          [](PySimulator&, py::args, py::kwargs) {
            throw std::runtime_error(
                "render: this uavsim was built without the renderer (-DUAVSIM_RENDER=OFF)");
          },
          "Not available: built without the renderer (-DUAVSIM_RENDER=OFF).")
#endif
      .def_property_readonly("finished", &PySimulator::finished)
      .def_property_readonly("tick", &PySimulator::tick)
      .def_property_readonly("t_s", &PySimulator::t_s)
      .def_property_readonly("scene", &PySimulator::scene)
      .def_property_readonly("controller_name", &PySimulator::controller_name);
}

}  // namespace uavsim::python
