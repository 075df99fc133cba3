// tools/python/src/py_controller.cpp: a Python callable behind the Controller seam.
//
// The simulator decides UAVs one at a time in priority order (planner/controller.h), but a Python
// policy is fastest when it sees the whole swarm at once as numpy arrays. So the callable runs
// once per tick in begin_tick(): the GIL is taken there and only there, the observation is built
// from the tick's C++ buffers, and its answer is converted and checked before any UAV is decided.
// decide() then hands each agent its stored command, and passes every other UAV to the scene's
// own controller (agents=...), which sees the normal Observation: a user's algorithm can fly
// against the paper's planner in one run.
#include <cmath>
#include <type_traits>

#include "bindings.h"
#include "models/model.h"
#include "sim/errors.h"

namespace uavsim::python {

namespace {

std::string type_name(py::handle o) { return py::str(py::type::handle_of(o).attr("__name__")); }

std::string shape_text(const py::array& a) {
  std::string s("(");
  for (py::ssize_t k = 0; k < a.ndim(); ++k) {
    if (k) s.append(", ");
    s.append(std::to_string(a.shape(k)));
  }
  if (a.ndim() == 1) s.append(",");
  s.append(")");
  return s;
}

class PyController final : public Controller {
 public:
  PyController(std::shared_ptr<const Scene> scene, py::object callable, std::vector<int> agents,
               bool all)
      : scene_(std::move(scene)),
        callable_(std::move(callable)),
        agents_(std::move(agents)),
        ids_(id_tuple(*scene_)) {
    const std::size_t n = scene_->size();
    is_agent_.assign(n, 0);
    for (int i : agents_) is_agent_[static_cast<std::size_t>(i)] = 1;
    cmd_.assign(n, Command{});
    no_way_out_.assign(n, 0);
    avoiding_.assign(n, 0);
    // the others fly the scene's controller
    if (!all) {
      builtin_ = scene_->controller.make();
      name_.append("+").append(builtin_->name());  // messages name both deciders
    }
    py::array_t<std::int64_t> idx(static_cast<py::ssize_t>(agents_.size()));
    for (std::size_t k = 0; k < agents_.size(); ++k) idx.mutable_data()[k] = agents_[k];
    idx.attr("setflags")(py::arg("write") = false);
    agent_index_ = std::move(idx);
  }

  const char* name() const override { return name_.c_str(); }

  void reset(const ControllerSetup& setup) override {
    model_ = setup.model;
    if (builtin_) builtin_->reset(setup);
  }

  PredictionGrid grid() const override { return builtin_ ? builtin_->grid() : PredictionGrid{}; }
  // the callable sees no frame prediction; only the built-in may read it
  double frame_ahead_s() const override { return builtin_ ? builtin_->frame_ahead_s() : 0.0; }

  double interaction_radius_m(const KinState& s, const Airframe& a) const override {
    // the callable sees everyone anyway; only the built-in needs its neighbours listed
    return builtin_ ? builtin_->interaction_radius_m(s, a) : 0.0;
  }

  void begin_tick(const TickView& v) override {
    if (builtin_) builtin_->begin_tick(v);
    py::gil_scoped_acquire gil;
    py::dict obs;
    fill_swarm(obs, *scene_, ids_, v.tick, v.t_s, v.states, v.targets, v.phases);
    obs[keys().agents] = agent_index_;
    const py::object out = callable_(obs);  // its exception propagates as it is
    take(out, v);
  }

  Decision decide(const Observation& obs) override {
    const auto i = static_cast<std::size_t>(obs.uav);
    if (!is_agent_[i]) return builtin_->decide(obs);
    Decision d;
    d.command = cmd_[i];
    d.no_way_out = no_way_out_[i] != 0;
    d.avoiding = avoiding_[i] != 0;
    return d;
  }

 private:
  [[noreturn]] void fail(int uav, const TickView& v, const std::string& what) const {
    std::string msg = "controller '" + name_ + "' gave ";  // "python+apf" in mixed mode
    msg.append(where(*scene_, uav, v.tick, v.t_s)).append(" an invalid command: ").append(what);
    throw InputError(msg);
  }

  std::string wanted() const {
    const std::string n = std::to_string(scene_->size()), k = std::to_string(agents_.size());
    std::string s(model_ == ModelKind::kPaper ? "an integer array of trends (-1, 0, 1)"
                                              : "a float array of velocities (m/s)");
    s.append(" of shape (").append(agents_.size() == scene_->size() ? n : k).append(", 3)");
    if (agents_.size() != scene_->size())
      s.append(", rows in agents order, or (").append(n).append(", 3) in scene order");
    return s;
  }

  // The callable's answer -> cmd_ (and the flags) for every agent, or InputError naming the
  // first UAV affected. The answer is the commands, or a dict of them and the Decision flags:
  // {"commands": ..., "no_way_out": ..., "avoiding": ...}, each flag a bool array with a row
  // per agent (agents order) or per UAV (scene order), all false when not given.
  void take(const py::object& answer, const TickView& v) {
    const int first = agents_.front();
    std::fill(no_way_out_.begin(), no_way_out_.end(), 0);
    std::fill(avoiding_.begin(), avoiding_.end(), 0);
    py::object out = answer;
    if (py::isinstance<py::dict>(answer)) {
      const auto d = py::reinterpret_borrow<py::dict>(answer);
      for (const auto& kv : d) {
        const std::string key = py::isinstance<py::str>(kv.first)
                                    ? py::cast<std::string>(kv.first)
                                    : std::string(py::str(py::repr(kv.first)));
        if (key != "commands" && key != "no_way_out" && key != "avoiding")
          fail(first, v,
               "its answer has the key '" + key + "'; valid: commands, no_way_out, avoiding");
      }
      if (!d.contains("commands")) fail(first, v, "its answer (a dict) has no 'commands'");
      out = d["commands"];
      if (d.contains("no_way_out")) take_flags(d["no_way_out"], "no_way_out", no_way_out_, v);
      if (d.contains("avoiding")) take_flags(d["avoiding"], "avoiding", avoiding_, v);
    }
    if (out.is_none()) fail(first, v, "the callable returned None; want " + wanted());
    py::array a;
    if (py::isinstance<py::array>(out)) {
      a = py::reinterpret_borrow<py::array>(out);
    } else {
      a = py::reinterpret_steal<py::array>(
          as_array(out.ptr()));  // numpy's own conversion (lists, tuples, ...)
      if (!a) {
        PyErr_Clear();
        fail(first, v,
             "the callable returned a " + type_name(out) +
                 " that numpy cannot make an array of; want " + wanted());
      }
    }
    const char kind = a.dtype().kind();
    const bool paper = model_ == ModelKind::kPaper;
    const bool int_kind = kind == 'i' || kind == 'u';
    if (paper ? !int_kind : !(int_kind || kind == 'f'))
      fail(first, v,
           "its commands are of dtype " + std::string(py::str(a.dtype())) + "; want " + wanted());
    const auto n = static_cast<py::ssize_t>(scene_->size());
    const auto k = static_cast<py::ssize_t>(agents_.size());
    if (a.ndim() != 2 || a.shape(1) != 3 || (a.shape(0) != k && a.shape(0) != n)) {
      // too few rows: the first UAV without one is named
      int uav = first;
      if (a.ndim() == 2 && a.shape(1) == 3 && a.shape(0) < k)
        uav = agents_[static_cast<std::size_t>(a.shape(0))];
      fail(uav, v, "the commands have shape " + shape_text(a) + "; want " + wanted());
    }
    const py::ssize_t rows = a.shape(0);
    auto row_of = [&](std::size_t j) { return row(rows, j); };
    if (paper) {
      // unsigned arrays are read as unsigned, so a huge value is not wrapped into a valid one
      if (kind == 'u')
        take_trends<std::uint64_t>(a, row_of, v);
      else
        take_trends<std::int64_t>(a, row_of, v);
    } else {
      const auto t = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
      if (!t) throw py::error_already_set();
      const double* p = t.data();
      for (std::size_t j = 0; j < agents_.size(); ++j) {
        const double* r = p + 3 * row_of(j);
        Command c;
        c.vel_mps = Eigen::Vector3d(r[0], r[1], r[2]);
        if (const std::string e = check_command(model_, c); !e.empty()) fail(agents_[j], v, e);
        cmd_[static_cast<std::size_t>(agents_[j])] = c;
      }
    }
  }

  // a Decision flag for every agent from a bool array, its rows as the commands' (row())
  void take_flags(const py::object& o, const char* name, std::vector<std::uint8_t>& flag,
                  const TickView& v) {
    const int first = agents_.front();
    const auto n = static_cast<py::ssize_t>(scene_->size());
    const auto k = static_cast<py::ssize_t>(agents_.size());
    const std::string want =
        std::string("want a bool array of shape (") + std::to_string(k) +
        (k != n ? ",) in agents order or (" + std::to_string(n) + ",) in scene order"
                : std::string(",)"));
    auto a = py::reinterpret_steal<py::array>(as_array(o.ptr()));
    if (!a) {
      PyErr_Clear();
      fail(first, v, std::string("its ") + name + " is a " + type_name(o) + "; " + want);
    }
    if (a.dtype().kind() != 'b')
      fail(first, v,
           std::string("its ") + name + " is of dtype " + std::string(py::str(a.dtype())) + "; " +
               want);
    if (a.ndim() != 1 || (a.shape(0) != k && a.shape(0) != n))
      fail(first, v, std::string("its ") + name + " has shape " + shape_text(a) + "; " + want);
    const auto t = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!t) throw py::error_already_set();
    for (std::size_t j = 0; j < agents_.size(); ++j)
      flag[static_cast<std::size_t>(agents_[j])] = t.data()[row(a.shape(0), j)] ? 1 : 0;
  }

  // agent j's row in an answer of `rows` rows (the commands, a flag): in agents order when there
  // is one per agent, else in scene order
  py::ssize_t row(py::ssize_t rows, std::size_t j) const {
    return rows == static_cast<py::ssize_t>(agents_.size()) ? static_cast<py::ssize_t>(j)
                                                            : agents_[j];
  }

  template <class T, class RowOf>
  void take_trends(const py::array& a, const RowOf& row_of, const TickView& v) {
    const auto t = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!t) throw py::error_already_set();
    const T* p = t.data();
    static const char* const field[3] = {"f_l", "f_pitch", "f_yaw"};
    for (std::size_t j = 0; j < agents_.size(); ++j) {
      const T* r = p + 3 * row_of(j);
      // a value that does not fit the trend's int8 is named as it was given, in the words
      // check_command uses for the ones that do
      for (int e = 0; e < 3; ++e)
        if (r[e] > T(127) || (std::is_signed_v<T> && r[e] < T(-128)))
          fail(agents_[j], v,
               std::string(field[e]) + " is " + std::to_string(r[e]) +
                   "; each trend entry must be -1, 0 or 1 (eq. 5)");
      Command c;
      c.f = Trend{static_cast<std::int8_t>(r[0]), static_cast<std::int8_t>(r[1]),
                  static_cast<std::int8_t>(r[2])};
      if (const std::string e = check_command(model_, c); !e.empty()) fail(agents_[j], v, e);
      cmd_[static_cast<std::size_t>(agents_[j])] = c;
    }
  }

  static PyObject* as_array(PyObject* o) {
    // np.asarray(o): pybind11's array::ensure without its flags
    return py::detail::npy_api::get().PyArray_FromAny_(o, nullptr, 0, 0, 0, nullptr);
  }

  std::shared_ptr<const Scene> scene_;
  py::object callable_;
  std::vector<int> agents_;  // scene indices, in the order the callable's rows follow
  std::vector<std::uint8_t> is_agent_;
  py::tuple ids_;
  py::object agent_index_;
  std::unique_ptr<Controller> builtin_;  // flies the non-agents (null when all are agents)
  ModelKind model_ = ModelKind::kPaper;
  std::vector<Command> cmd_;     // this tick's, per UAV (agents only)
  // and its Decision flags (the answer's no_way_out and avoiding; false when not given)
  std::vector<std::uint8_t> no_way_out_, avoiding_;
  std::string name_ = "python";  // "python", or "python+apf" when the built-in flies the others
};

}  // namespace

std::shared_ptr<Controller> make_py_controller(std::shared_ptr<const Scene> scene,
                                               py::object callable, py::handle agents) {
  if (py::isinstance<py::str>(callable))
    throw py::type_error(
        "controller: a built-in is chosen by the scene: load_scene(path, controller='" +
        py::cast<std::string>(callable) + "'); here give a callable or None");
  if (!PyCallable_Check(callable.ptr()))
    throw py::type_error(
        "controller: must be a callable obs -> commands (or a dict of commands, no_way_out and "
        "avoiding; or None for the scene's own), got " +
        type_name(callable));
  std::vector<int> idx;
  bool all = agents.is_none();
  if (all) {
    for (std::size_t i = 0; i < scene->size(); ++i) idx.push_back(static_cast<int>(i));
  } else {
    idx = agent_indices(*scene, agents);
    all = idx.size() == scene->size();
  }
  return std::make_shared<PyController>(std::move(scene), std::move(callable), std::move(idx), all);
}

}  // namespace uavsim::python
