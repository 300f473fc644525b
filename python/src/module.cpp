// torsim._torsim: the C++ side of `import torsim` (pybind11).
//
// What it binds, and nothing more: loading a config (file or YAML text) with
// the CLI's overrides, one run (its variables, coordinates and attributes from
// the same tables the run file is written from, run_record.hpp), a study,
// the plugin registry, and the controller interface for a controller written
// in Python. torsim/__init__.py turns the results into xarray objects.
//
// Threads: a run computes in a thread of its own with the GIL released (two
// Python threads running torsim.run overlap); the calling thread wakes every
// 50 ms to let Python look at its signals, so Ctrl-C stops the run at its
// next step and raises KeyboardInterrupt. Arrays handed to Python own the
// run's buffers (a capsule holds the std::vector): no copy of the series.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "run_record.hpp"
#include "torsim/config.hpp"
#include "torsim/controller.hpp"
#include "torsim/error.hpp"
#include "torsim/registry.hpp"
#include "torsim/run_writer.hpp"
#include "torsim/simulation.hpp"
#include "torsim/stepper.hpp"
#include "run_variables.hpp"
#include "plugins_json.hpp"
#include "progress.hpp"
#include "signals.hpp"
#include "torsim/study.hpp"
#include "sobol.hpp"
#include "torsim/video.hpp"
#include "torsim/view.hpp"

namespace py = pybind11;
using namespace torsim;

namespace {

// ---------------------------------------------------------------- registry

/// One Registry per plugin search path (the config's plugin_path and
/// TORSIM_PLUGIN_PATH), kept for the life of the module: scanning and probing
/// the libraries is done once, as the CLI does once per process.
std::shared_ptr<const Registry> registry_for(const std::vector<std::string>& dirs) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const Registry>> cache;
  std::string key;
  for (const std::string& d : dirs) key += d + '\n';
  const char* env = std::getenv("TORSIM_PLUGIN_PATH");
  key += '\0';
  key += env ? env : "";
  py::gil_scoped_release nogil;  // the probe forks and waits
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, std::make_shared<Registry>(dirs)).first;
  return it->second;
}

std::vector<Override> overrides_of(const std::vector<std::string>& sets) {
  std::vector<Override> o;
  for (const std::string& s : sets) o.push_back(parse_override(s));
  return o;
}

/// A config given as a file (`path`) or as YAML text (`text`, named `name`).
struct Loaded {
  RunConfig config;
  std::shared_ptr<const Registry> registry;
};
Loaded load(const std::optional<std::string>& path, const std::optional<std::string>& text,
            const std::string& name, const std::vector<std::string>& sets) {
  const std::vector<Override> ov = overrides_of(sets);
  Loaded l;
  if (path) {
    l.registry = registry_for(config_plugin_path(*path, ov));
    l.config = load_config(*path, ov, *l.registry);
  } else {
    l.registry = registry_for(config_yaml_plugin_path(*text, name, ov));
    l.config = load_config_yaml(*text, name, ov, *l.registry);
  }
  return l;
}

// ---------------------------------------------------------- YAML → Python

py::object to_python(const YAML::Node& n);
py::dict to_python_map(const YAML::Node& n) {
  py::dict d;
  for (auto it = n.begin(); it != n.end(); ++it) d[py::str(it->first.Scalar())] = to_python(it->second);
  return d;
}

py::object to_python(const YAML::Node& n) {
  if (n.IsMap()) return to_python_map(n);
  if (n.IsSequence()) {
    py::list l;
    for (const YAML::Node& e : n) l.append(to_python(e));
    return l;
  }
  if (!n.IsScalar()) return py::none();
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return py::str(s);  // quoted: text
  if (s == "true") return py::bool_(true);
  if (s == "false") return py::bool_(false);
  if (s == "~" || s == "null") return py::none();
  if (!s.empty() && s.find_first_not_of("+-0123456789") == std::string::npos &&
      s.find_first_of("0123456789") != std::string::npos) {
    try {
      std::size_t used = 0;
      const long long v = std::stoll(s, &used);
      if (used == s.size()) return py::int_(v);
    } catch (const std::exception&) {
    }
  }
  if (s == ".inf" || s == "+.inf") return py::float_(INFINITY);
  if (s == "-.inf") return py::float_(-INFINITY);
  if (s == ".nan") return py::float_(NAN);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (!s.empty() && end == s.c_str() + s.size()) return py::float_(v);
  return py::str(s);
}

py::object param_value(const ParamValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return py::float_(*d);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return py::int_(*i);
  if (const auto* b = std::get_if<bool>(&v)) return py::bool_(*b);
  return py::str(std::get<std::string>(v));
}

// ------------------------------------------------------ a Python controller

/// The controller interface implemented by a Python callable:
/// `fn(fingers, setpoint, object) -> ControllerResult | array (2, 3)`.
/// A Python exception it raises stops the run and is raised again, as it
/// was (type, message, traceback), by torsim.run, at any call, the first
/// included; a non-finite output is status `failed`, as from any plugin.
class PythonController final : public Controller {
 public:
  PythonController(py::object fn, bool object_sensing, std::string name)
      : fn_(std::move(fn)), object_sensing_(object_sensing), name_(std::move(name)) {}
  ~PythonController() override {
    py::gil_scoped_acquire gil;
    fn_ = py::object();
  }
  /// The exception the callable raised, if it did.
  const std::optional<py::error_already_set>& error() const { return error_; }

 private:
  Result do_evaluate(const std::array<FingerSense, 2>& f, const Setpoint& sp,
                     const ObjectSense* object) const override {
    py::gil_scoped_acquire gil;
    Result r;
    try {
      py::tuple fingers = py::make_tuple(py::cast(f[0]), py::cast(f[1]));
      py::object obj = object ? py::cast(*object) : py::none();
      py::object out = fn_(fingers, py::cast(sp), obj);
      if (py::isinstance<Result>(out)) {
        r = out.cast<Result>();
      } else {
        auto u = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(out);
        if (!u || u.ndim() != 2 || u.shape(0) != 2 || u.shape(1) != 3)
          throw PluginError("the Python controller " + name_ +
                            " returned neither a torsim.ControllerResult nor an array of "
                            "shape (2, 3) (the joint torques u_i of each finger)");
        auto a = u.unchecked<2>();
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 3; ++j) r.u[i](j) = a(i, j);
      }
    } catch (py::error_already_set& e) {
      if (!error_) error_ = e;
      throw PluginError("the Python controller " + name_ + " raised " +
                        std::string(py::str(e.type().attr("__name__"))));
    } catch (const py::cast_error& e) {
      throw PluginError("the Python controller " + name_ + " returned a value torsim cannot read (" +
                        e.what() + ")");
    }
    // A non-finite output is the engine's to find, as for any plugin: the run
    // stops with status failed naming it (at t = 0 too).
    return r;
  }
  bool do_uses_object_sensing() const override { return object_sensing_; }

  py::object fn_;
  bool object_sensing_;
  std::string name_;
  mutable std::optional<py::error_already_set> error_;
};

// ------------------------------------------------------------------- a run

/// Runs `work` in a thread of its own with the GIL released; the calling
/// thread looks at Python's signals every 50 ms and sets `stop` when one
/// raised (KeyboardInterrupt), which is raised again once the work stopped.
template <class F>
void compute_interruptibly(F&& work, std::atomic<bool>& stop, bool python_inside) {
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::exception_ptr failure;
  std::optional<py::error_already_set> interrupt;
  std::thread worker([&] {
    auto body = [&] {
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
    };
    if (python_inside) {
      // One thread state for the whole run: each controller call then only
      // takes the GIL (not a new thread state per call).
      py::gil_scoped_acquire state;
      py::gil_scoped_release nogil;
      body();
    } else {
      body();
    }
    std::lock_guard<std::mutex> lock(m);
    done = true;
    cv.notify_all();
  });
  {
    py::gil_scoped_release nogil;
    std::unique_lock<std::mutex> lock(m);
    while (!done) {
      if (cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) break;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (!interrupt && PyErr_CheckSignals() != 0) {
          interrupt.emplace();  // fetches the exception (KeyboardInterrupt)
          stop = true;
        }
      }
      lock.lock();
    }
  }
  worker.join();
  if (interrupt) throw std::move(*interrupt);
  if (failure) std::rethrow_exception(failure);
}

/// A numpy array owning `data` (moved into a capsule): no copy.
py::array owning_array(std::vector<double>&& data, const std::vector<std::size_t>& shape) {
  auto* held = new std::vector<double>(std::move(data));
  py::capsule owner(held, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  std::vector<py::ssize_t> sh(shape.begin(), shape.end());
  return py::array_t<double>(sh, held->data(), owner);
}

/// A run as torsim/__init__.py's _dataset() takes it: the file's coordinates,
/// variables and attributes (the variables moved out of r.samples).
py::dict run_dict(RunResult& r, const RunMetadata& meta, const RunConfig& cfg) {
  py::dict result;
  py::list coords;
  for (RunCoordinate& c : run_coordinates(r)) {
    py::dict attrs;
    if (c.units) {
      attrs["units"] = c.units;
      attrs["long_name"] = c.long_name;
      const std::size_t n = c.values.size();
      if (c.integer) {  // an index (finger, joint): integers, as the file holds them
        py::array_t<std::int64_t> idx(static_cast<py::ssize_t>(n));
        for (std::size_t k = 0; k < n; ++k) idx.mutable_at(k) = static_cast<std::int64_t>(c.values[k]);
        coords.append(py::make_tuple(c.name, idx, attrs));
      } else {
        coords.append(py::make_tuple(c.name, owning_array(std::move(c.values), {n}), attrs));
      }
    } else {
      attrs["long_name"] = c.long_name;
      py::list labels;
      for (const char* s : c.labels) labels.append(py::str(s));
      coords.append(py::make_tuple(c.name, labels, attrs));
    }
  }
  std::vector<RunVariable> vars;
  {
    py::gil_scoped_release nogil;
    vars = run_variables(r);
    r.samples = {};  // the variables hold the series now: one copy in memory, not two
  }
  const bool single = cfg.output.single.value_or(false);
  const auto& keep = cfg.output.variables;
  py::list variables;
  for (RunVariable& v : vars) {
    if (keep && std::find(keep->begin(), keep->end(), v.name) == keep->end()) continue;
    py::dict attrs;
    attrs["units"] = v.units;
    attrs["long_name"] = v.long_name;
    std::string dims;
    for (const std::string& d : v.dims) dims += (dims.empty() ? "" : " ") + d;
    attrs["dimensions"] = dims;  // as in the file
    py::array data = owning_array(std::move(v.data), v.shape);
    if (single) data = data.attr("astype")("float32");  // the file's precision
    variables.append(py::make_tuple(v.name, py::tuple(py::cast(v.dims)), data, attrs));
  }
  py::dict attrs;
  py::module_ np = py::module_::import("numpy");
  for (const RunAttribute& a : run_attributes(r, meta)) {
    if (a.type == RunAttribute::Type::Text)
      attrs[a.name] = py::str(a.text);
    else if (a.type == RunAttribute::Type::Real)
      attrs[a.name] = np.attr("float64")(a.real);
    else
      attrs[a.name] = np.attr("int64")(a.integer);
  }
  result["coords"] = coords;
  result["variables"] = variables;
  result["attrs"] = attrs;
  return result;
}

py::dict run(const std::optional<std::string>& path, const std::optional<std::string>& text,
             const std::string& name, const std::vector<std::string>& sets,
             const std::optional<std::string>& output, py::object controller,
             bool object_sensing, const std::string& controller_name, const std::string& history) {
  Loaded l = load(path, text, name, sets);
  const RunConfig& cfg = l.config;
  if (!cfg.output.series)
    throw ConfigError(name + ": output.series: false records per-run summaries only, which is "
                             "for studies (torsim.study); a run holds the time series");
  std::string out;
  if (output) {
    out = *output;
    output_target(out);  // a folder or device is refused before the run
    const std::filesystem::path parent = std::filesystem::path(out).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
  }
  std::shared_ptr<PythonController> py_ctrl;
  std::optional<Simulation> sim;
  const std::string ctrl_label = "python:" + controller_name;
  if (!controller.is_none()) {
    py_ctrl = std::make_shared<PythonController>(controller, object_sensing, controller_name);
    sim.emplace(build_simulation(cfg, *l.registry, ControllerOverride{py_ctrl, ctrl_label}));
  } else {
    sim.emplace(build_simulation(cfg, *l.registry));
  }
  std::atomic<bool> stop{false};
  RunResult r;
  RunOptions ro;
  ro.stop = &stop;
  try {
    compute_interruptibly([&] { r = run_simulation(*sim, ro); }, stop, py_ctrl != nullptr);
  } catch (...) {
    // The controller's first call (the initial sample) is not inside the
    // integration: its exception comes out here, raised as it was.
    if (py_ctrl && py_ctrl->error()) throw py::error_already_set(*py_ctrl->error());
    throw;
  }
  if (py_ctrl && py_ctrl->error()) throw py::error_already_set(*py_ctrl->error());

  RunMetadata meta;
  meta.config_yaml = to_yaml(sim->config);
  meta.plugins = loaded_plugins(cfg, *l.registry, py_ctrl ? ctrl_label : "");
  meta.output = cfg.output;
  meta.history = history;
  if (output) {
    py::gil_scoped_release nogil;
    write_run_file(out, r, meta);
  }

  return run_dict(r, meta, cfg);
}


// ------------------------------------------------------------ stepping

/// torsim.Simulation's C++ side: a Stepper with the Python controller (if
/// any), the state and the current sample by name.
class PyStepper {
 public:
  PyStepper(const std::optional<std::string>& path, const std::optional<std::string>& text,
            const std::string& name, const std::vector<std::string>& sets, py::object controller,
            bool object_sensing, const std::string& controller_name)
      : name_(name) {
    Loaded l = load(path, text, name, sets);
    registry_ = l.registry;
    std::optional<ControllerOverride> ctl;
    if (!controller.is_none()) {
      py_ctrl_ = std::make_shared<PythonController>(controller, object_sensing, controller_name);
      ctl_label_ = "python:" + controller_name;
      ctl = ControllerOverride{py_ctrl_, ctl_label_};
    }
    guarded([&] { stepper_ = std::make_unique<Stepper>(l.config, registry_, ctl); });
  }
  ~PyStepper() {
    py::gil_scoped_release nogil;  // the run thread may call the Python controller
    stepper_.reset();
  }

  void reset() {
    guarded([&] { stepper_->reset(); });
  }
  long advance_to(double t) {
    if (!std::isfinite(t)) throw Error("advance_to: t must be a finite time [s]");
    if (stepper_->finished())
      throw Error(std::string("the run has ended at t = ") + std::to_string(stepper_->status_time()) +
                  " s (status " + to_string(stepper_->status()) + "): reset() to start again");
    std::optional<py::error_already_set> interrupt;
    long n = 0;
    guarded([&] {
      n = stepper_->advance_to(t, [&] {
        py::gil_scoped_acquire gil;
        if (!interrupt && PyErr_CheckSignals() != 0) interrupt.emplace();
        return interrupt.has_value();
      });
    });
    if (interrupt) throw std::move(*interrupt);
    return n;
  }
  double time() const { return stepper_->time(); }
  bool finished() const { return stepper_->finished(); }
  std::string status() const { return to_string(stepper_->status()); }
  double status_time() const { return stepper_->status_time(); }
  std::string status_message() const { return stepper_->status_message(); }
  double end_time() const { return stepper_->config().t_end; }
  double output_dt() const { return stepper_->config().output_dt; }

  /// The current sample: every run-file variable at time().
  py::dict sample() const {
    const Sample& s = stepper_->sample();
    detail::Derived d;
    detail::derive(s, stepper_->simulation().hand->params(), d);
    d.initial_energy = stepper_->initial_energy();
    auto size_of = [](const std::string& dim) {  // the file's own dimension table
      for (const Dimension& x : run_dimensions())
        if (dim == x.name) return static_cast<py::ssize_t>(x.size);
      throw Error("no run dimension '" + dim + "'");
    };
    py::dict out;
    for (const detail::VariableSpec& v : detail::variable_specs()) {
      std::vector<py::ssize_t> shape;
      for (std::size_t k = 1; k < v.dims.size(); ++k) shape.push_back(size_of(v.dims[k]));
      py::array_t<double> a(shape);
      v.fill(s, d, a.mutable_data());
      out[v.name] = shape.empty() ? py::object(py::float_(*a.data())) : py::object(a);
    }
    return out;
  }

  /// The state by name (copies).
  py::dict state() const {
    const Eigen::VectorXd& y = stepper_->state();
    py::dict out;
    for (const Field& f : fields()) {
      py::array_t<double> a(f.shape);
      std::copy(y.data() + f.offset, y.data() + f.offset + f.size, a.mutable_data());
      out[f.name.c_str()] = f.shape.empty() ? py::object(py::float_(y(f.offset))) : py::object(a);
    }
    return out;
  }
  /// Sets the named fields (the others kept); each checked by name.
  void set_state(const py::dict& values) {
    Eigen::VectorXd y = stepper_->state();
    const std::vector<Field> fs = fields();
    bool work_given = false;
    for (auto item : values) {
      const std::string key = py::str(item.first);
      auto f = std::find_if(fs.begin(), fs.end(), [&](const Field& x) { return x.name == key; });
      if (f == fs.end()) {
        std::string names;
        for (const Field& x : fs) names += (names.empty() ? "" : ", ") + x.name;
        throw Error("set_state: no state field '" + key + "' (the fields: " + names + ")");
      }
      py::array_t<double, py::array::c_style | py::array::forcecast> a;
      try {
        a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(item.second);
      } catch (const py::error_already_set&) {
      }
      if (!a) throw Error("set_state: " + key + " must be numbers");
      std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
      if (shape != f->shape) {
        auto text = [](const std::vector<py::ssize_t>& sh) {
          std::string t = "(";
          for (std::size_t k = 0; k < sh.size(); ++k) t += (k ? ", " : "") + std::to_string(sh[k]);
          return t + (sh.size() == 1 ? ",)" : ")");
        };
        throw Error("set_state: " + key + " must have shape " + text(f->shape) + ", got " +
                    text(shape));
      }
      for (py::ssize_t k = 0; k < a.size(); ++k) {
        if (!std::isfinite(a.data()[k]))
          throw Error("set_state: " + key + " has a non-finite entry (" + std::to_string(k) + ")");
        y(f->offset + k) = a.data()[k];
      }
      if (key == "setpoint_work") work_given = true;
    }
    const double n = y.segment<4>(StateLayout::quat).norm();
    if (std::abs(n - 1) > 1e-9)
      throw Error("set_state: object_quaternion must have norm 1, got " + std::to_string(n));
    guarded([&] { stepper_->set_state(y, work_given); });
  }

  py::dict setpoint() const {
    const Setpoint sp = stepper_->setpoint();
    py::dict d;
    d["position"] = py::cast(Eigen::Vector3d(sp.position));
    d["attitude"] = sp.attitude;
    d["torsion"] = py::make_tuple(sp.torsion[0], sp.torsion[1]);
    d["grasp_force"] = sp.grasp_force;
    return d;
  }
  void set_setpoint(py::object position, py::object attitude, py::object torsion,
                    py::object grasp_force, double ramp, const std::string& shape) {
    ScheduleEntry e;
    auto number = [](py::handle v, const char* what) {
      double x = 0;
      try {
        x = v.cast<double>();
      } catch (const py::cast_error&) {
        throw Error(std::string("set_setpoint: ") + what + " must be a number");
      }
      if (!std::isfinite(x)) throw Error(std::string("set_setpoint: ") + what + " must be finite");
      return x;
    };
    auto vector = [&](py::handle v, std::size_t n, const char* what) {
      std::vector<double> out;
      try {
        for (py::handle x : v) out.push_back(number(x, what));
      } catch (const py::error_already_set&) {
        out.clear();
      }
      if (out.size() != n)
        throw Error(std::string("set_setpoint: ") + what + " must be " + std::to_string(n) +
                    " numbers");
      return out;
    };
    if (!position.is_none()) {
      const std::vector<double> p = vector(position, 3, "position");
      e.position_offset = Vec3(p[0], p[1], p[2]) - stepper_->simulation().initial_setpoint.position;
    }
    if (!attitude.is_none()) e.attitude = number(attitude, "attitude");
    if (!torsion.is_none()) {
      const std::vector<double> q = vector(torsion, 2, "torsion");
      e.torsion = std::array<double, 2>{q[0], q[1]};
    }
    if (!grasp_force.is_none()) {
      e.grasp_force = number(grasp_force, "grasp_force");
      if (*e.grasp_force < 0) throw Error("set_setpoint: grasp_force must be >= 0 [N]");
    }
    if (!(ramp >= 0 && ramp <= 1e6)) throw Error("set_setpoint: ramp must be in [0, 1e6] s");
    e.ramp = ramp;
    if (shape == "min-jerk")
      e.shape = RampShape::MinJerk;
    else if (shape != "linear")
      throw Error("set_setpoint: shape must be 'linear' or 'min-jerk', got '" + shape + "'");
    guarded([&] { stepper_->set_setpoint(e); });
  }
  void set_controller(py::object controller, bool object_sensing, const std::string& controller_name,
                      const std::optional<std::string>& plugin_yaml) {
    std::optional<ControllerOverride> ctl;
    std::optional<PluginChoice> choice;
    std::shared_ptr<PythonController> py_ctrl;
    std::string label;
    if (!controller.is_none()) {
      py_ctrl = std::make_shared<PythonController>(controller, object_sensing, controller_name);
      label = "python:" + controller_name;
      ctl = ControllerOverride{py_ctrl, label};
    } else if (plugin_yaml) {
      // the block validated as the config's own would be: loaded with it
      const RunConfig c = load_config_yaml(to_yaml(stepper_->config()), name_,
                                           {parse_override("controller=" + *plugin_yaml)},
                                           *registry_);
      choice = c.controller;
    }
    guarded([&] { stepper_->set_controller(ctl, choice); });
    py_ctrl_ = py_ctrl;
    ctl_label_ = label;
  }

  /// The samples so far as a run file's content (torsim.run's form).
  py::dict result() const {
    RunResult r = stepper_->result();
    RunMetadata meta;
    meta.config_yaml = to_yaml(stepper_->config());
    meta.plugins = loaded_plugins(stepper_->config(), *registry_, ctl_label_);
    meta.output = stepper_->config().output;
    return run_dict(r, meta, stepper_->config());
  }

 private:
  struct Field {
    std::string name;
    int offset;
    int size;
    std::vector<py::ssize_t> shape;
  };
  std::vector<Field> fields() const {
    const StateLayout& l = stepper_->simulation().hand->layout();
    std::vector<Field> f = {{"q", StateLayout::q, 6, {2, 3}},
                            {"object_position", StateLayout::x, 3, {3}},
                            {"object_quaternion", StateLayout::quat, 4, {4}},
                            {"qdot", StateLayout::qd, 6, {2, 3}},
                            {"object_velocity", StateLayout::xd, 3, {3}},
                            {"object_omega", StateLayout::w, 3, {3}}};
    for (const PluginKindInfo& k : kPluginKinds) {
      const int n = l.size_of(k.kind);
      if (n == 0) continue;
      // each contact's states are contiguous, contact 2's right after contact 1's
      f.push_back({std::string(k.name) + "_state", l.at(k.kind, 0), 2 * n, {2, n}});
    }
    f.push_back({"dissipated", l.dissipated, 1, {}});
    f.push_back({"setpoint_work", l.work, 1, {}});
    return f;
  }
  /// Runs `work` with the GIL released (the run thread may call the Python
  /// controller); a Python exception the controller raised comes out as it was.
  template <class F>
  void guarded(F&& work) {
    try {
      py::gil_scoped_release nogil;
      work();
    } catch (...) {
      if (py_ctrl_ && py_ctrl_->error()) throw py::error_already_set(*py_ctrl_->error());
      throw;
    }
    if (py_ctrl_ && py_ctrl_->error()) throw py::error_already_set(*py_ctrl_->error());
  }

  std::string name_;
  std::shared_ptr<const Registry> registry_;
  std::shared_ptr<PythonController> py_ctrl_;
  std::string ctl_label_;
  std::unique_ptr<Stepper> stepper_;
};

// ----------------------------------------------------------------- a study

/// `spec_file`: the study file, or with `spec_text` the name of that text
/// (its relative base: from the working directory).
py::dict study(const std::string& spec_file, const std::optional<std::string>& spec_text,
               const std::string& output, int jobs,
               const std::vector<std::string>& sets, bool resume, long shard_k, long shard_n,
               const std::string& isolation, const std::string& cache, double run_timeout,
               double run_memory, bool retry_failed, bool progress, bool quiet,
               const std::string& history, const std::string& round_command, long refine_round) {
  if (jobs < 0) throw Error("jobs must be at least 1 (or None for all cores), got " + std::to_string(jobs));
  if (shard_n < 1 || shard_k < 1 || shard_k > shard_n)
    throw Error("shard expects (K, N) with 1 <= K <= N, got (" + std::to_string(shard_k) + ", " +
                std::to_string(shard_n) + ")");
  if (retry_failed && !resume) throw Error("retry_failed goes with resume=True");
  StudyOptions o;
  if (isolation == "thread")
    o.isolation = StudyOptions::Isolation::Thread;
  else if (isolation != "process")
    throw Error("isolation expects 'process' or 'thread', got '" + isolation + "'");
  if (o.isolation == StudyOptions::Isolation::Thread && (run_timeout >= 0 || run_memory >= 0))
    throw Error("run_timeout and run_memory need isolation='process' (a thread cannot be stopped)");
  const StudySpec spec = spec_text ? load_study_text(*spec_text, spec_file, ".") : load_study(spec_file);
  std::shared_ptr<const Registry> reg = registry_for(study_plugin_path(spec, overrides_of(sets)));
  output_target(output);
  const std::filesystem::path parent = std::filesystem::path(output).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  o.output = output;
  o.jobs = jobs;
  o.sets = overrides_of(sets);
  o.resume = resume;
  o.shard_k = shard_k;
  o.shard_n = shard_n;
  o.cache = cache;
  o.run_timeout = run_timeout;
  o.run_memory_mb = run_memory;
  o.retry_failed = retry_failed;
  if ((!round_command.empty() || refine_round >= 0) && spec.combine != "refine")
    throw Error("round_command and refine_round are for a combine: refine study, not combine: " +
                spec.combine);
  o.round_command = round_command;
  o.refine_round = refine_round;
  if (!quiet) o.progress = app::study_progress_printer(progress);
  o.history = history;
  StudyReport rep;
  {
    // SIGINT/SIGTERM stop the study after the runs in progress, keeping what
    // is done; Python's handlers come back when it returns.
    app::StopOnSignals signals;
    o.stop = signals.flag();
    o.stop_signal = signals.signal();
    py::gil_scoped_release nogil;
    rep = run_study(spec, o, *reg);
  }
  py::dict d;
  d["total"] = rep.total;
  d["run"] = rep.run;
  d["skipped"] = rep.skipped;
  d["failed"] = rep.failed;
  d["crashed"] = rep.crashed;
  d["timed_out"] = rep.timed_out;
  d["out_of_memory"] = rep.out_of_memory;
  d["retried"] = rep.retried;
  d["cached"] = rep.cached;
  d["interrupted"] = rep.interrupted;
  d["finished_before"] = rep.finished_before;
  d["signal"] = rep.signal;
  d["wall_seconds"] = rep.wall_seconds;
  d["computed_here"] = rep.computed_here;
  return d;
}

// --------------------------------------------------------------- plugins

/// The registry's JSON (the same as `torsim plugins --json`), parsed by torsim/__init__.py.
std::string registry_json(const std::optional<std::string>& kind) {
  if (kind && !plugin_kind_named(*kind))
    throw Error("unknown plugin kind '" + *kind + "' (" + plugin_kind_names() + ")");
  return app::plugins_json(*registry_for({}), kind.value_or(""));
}

}  // namespace

PYBIND11_MODULE(_torsim, m) {
  m.doc() = "The C++ core of torsim (use the `torsim` package, not this module).";

  // Exceptions: torsim.Error and its kinds, with the CLI's messages.
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<ConfigError> config_error(m, "ConfigError", error.ptr());
  static py::exception<PluginError> plugin_error(m, "PluginError", error.ptr());
  static py::object oom_bases = py::make_tuple(error, py::handle(PyExc_MemoryError));
  static py::exception<OutOfMemoryError> oom(m, "OutOfMemoryError", oom_bases.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const OutOfMemoryError& e) {
      PyErr_SetString(oom.ptr(), e.what());
    } catch (const ConfigError& e) {
      PyErr_SetString(config_error.ptr(), e.what());
    } catch (const PluginError& e) {
      PyErr_SetString(plugin_error.ptr(), e.what());
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  py::class_<FingerSense>(m, "FingerSense",
                          "What a controller knows about one finger: joint data and kinematics.")
      .def_readonly("q", &FingerSense::q, "joint angles [rad], (3,)")
      .def_readonly("qdot", &FingerSense::qdot, "joint velocities [rad/s], (3,)")
      .def_readonly("tip", &FingerSense::tip, "fingertip centre x_0i [m], (3,)")
      .def_readonly("tip_velocity", &FingerSense::tip_velocity, "dx_0i/dt [m/s], (3,)")
      .def_readonly("J0", &FingerSense::J0, "dx_0i/dq_i [m], (3, 3)")
      .def_readonly("J_omega", &FingerSense::J_omega, "J_omega_i [1], (3, 3)");
  py::class_<Setpoint>(m, "Setpoint", "The task's setpoints at one instant and their rates.")
      .def_readonly("position", &Setpoint::position, "x_d [m], (3,)")
      .def_readonly("attitude", &Setpoint::attitude, "theta_d [rad]")
      .def_readonly("torsion", &Setpoint::torsion, "q_13d, q_23d [rad]")
      .def_readonly("grasp_force", &Setpoint::grasp_force, "f_d [N]")
      .def_readonly("position_rate", &Setpoint::position_rate, "dx_d/dt [m/s], (3,)")
      .def_readonly("attitude_rate", &Setpoint::attitude_rate, "dtheta_d/dt [rad/s]")
      .def_readonly("torsion_rate", &Setpoint::torsion_rate, "dq_i3d/dt [rad/s]")
      .def_readonly("grasp_force_rate", &Setpoint::grasp_force_rate, "df_d/dt [N/s]");
  py::class_<ObjectSense>(m, "ObjectSense",
                          "The object's true state (only for a controller that senses it).")
      .def_readonly("position", &ObjectSense::position, "x [m], (3,)")
      .def_readonly("velocity", &ObjectSense::velocity, "dx/dt [m/s], (3,)")
      .def_readonly("R", &ObjectSense::R, "attitude (r_X, r_Y, r_Z), (3, 3)")
      .def_readonly("omega", &ObjectSense::omega, "omega [rad/s], (3,)");
  py::class_<Controller::Result>(m, "ControllerResult",
                                 "What a controller returns: the joint torques, its potential, "
                                 "the power its damping absorbs and dV/dt through the setpoints.")
      .def(py::init([](const Eigen::Matrix<double, 2, 3, Eigen::RowMajor>& u, double potential,
                       double dissipation, double potential_rate) {
             Controller::Result r;
             r.u[0] = u.row(0).transpose();
             r.u[1] = u.row(1).transpose();
             r.potential = potential;
             r.dissipation = dissipation;
             r.potential_rate = potential_rate;
             return r;
           }),
           py::arg("u"), py::arg("potential") = 0.0, py::arg("dissipation") = 0.0,
           py::arg("potential_rate") = 0.0)
      .def_property_readonly("u",
                             [](const Controller::Result& r) {
                               Eigen::Matrix<double, 2, 3, Eigen::RowMajor> u;
                               u.row(0) = r.u[0].transpose();
                               u.row(1) = r.u[1].transpose();
                               return u;
                             })
      .def_readonly("potential", &Controller::Result::potential)
      .def_readonly("dissipation", &Controller::Result::dissipation)
      .def_readonly("potential_rate", &Controller::Result::potential_rate);

  m.def("run", &run, py::arg("path"), py::arg("text"), py::arg("name"), py::arg("sets"),
        py::arg("output"), py::arg("controller"), py::arg("object_sensing"),
        py::arg("controller_name"), py::arg("history"));
  m.def("study", &study);
  m.def("sobol_points", [](int dims, long n, bool scramble, std::uint64_t seed) {
    std::vector<double> u = sobol_points(dims, n, scramble, seed);
    return owning_array(std::move(u), {static_cast<std::size_t>(n), static_cast<std::size_t>(dims)});
  });
  // The runs a study expands to, without running them (what torsim.study would run).
  m.def("expand_study", [](const std::string& spec_file, const std::optional<std::string>& spec_text) {
    const StudySpec spec =
        spec_text ? load_study_text(*spec_text, spec_file, ".") : load_study(spec_file);
    std::vector<StudyRun> runs;
    {
      py::gil_scoped_release nogil;
      runs = expand_study(spec, 1, 1);
    }
    py::dict d;
    py::list keys, numeric;
    for (const StudyAxis& a : spec.axes) {
      keys.append(a.key);
      numeric.append(a.numeric);
    }
    const std::size_t n = runs.size();
    py::array_t<std::int64_t> index(static_cast<py::ssize_t>(n)), point(static_cast<py::ssize_t>(n)),
        matrix(static_cast<py::ssize_t>(n)), row(static_cast<py::ssize_t>(n));
    py::list values;
    for (std::size_t k = 0; k < n; ++k) {
      index.mutable_at(k) = runs[k].index;
      point.mutable_at(k) = runs[k].point;
      matrix.mutable_at(k) = runs[k].sobol_matrix;
      row.mutable_at(k) = runs[k].sobol_row;
    }
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      if (spec.axes[a].numeric) {
        py::array_t<double> v(static_cast<py::ssize_t>(n));
        for (std::size_t k = 0; k < n; ++k) v.mutable_at(k) = std::stod(runs[k].values[a]);
        values.append(v);
      } else {
        py::list v;
        for (std::size_t k = 0; k < n; ++k) v.append(runs[k].values[a]);
        values.append(v);
      }
    }
    d["keys"] = keys;
    d["numeric"] = numeric;
    d["run"] = index;
    d["point"] = point;
    d["sobol_matrix"] = matrix;
    d["sobol_row"] = row;
    d["values"] = values;
    d["combine"] = spec.combine;
    return d;
  });
  py::class_<PyStepper>(m, "Stepper")
      .def(py::init<const std::optional<std::string>&, const std::optional<std::string>&,
                    const std::string&, const std::vector<std::string>&, py::object, bool,
                    const std::string&>())
      .def("reset", &PyStepper::reset)
      .def("advance_to", &PyStepper::advance_to)
      .def_property_readonly("time", &PyStepper::time)
      .def_property_readonly("finished", &PyStepper::finished)
      .def_property_readonly("status", &PyStepper::status)
      .def_property_readonly("status_time", &PyStepper::status_time)
      .def_property_readonly("status_message", &PyStepper::status_message)
      .def_property_readonly("end_time", &PyStepper::end_time)
      .def_property_readonly("output_dt", &PyStepper::output_dt)
      .def("sample", &PyStepper::sample)
      .def("state", &PyStepper::state)
      .def("set_state", &PyStepper::set_state)
      .def("setpoint", &PyStepper::setpoint)
      .def("set_setpoint", &PyStepper::set_setpoint)
      .def("set_controller", &PyStepper::set_controller)
      .def("result", &PyStepper::result);
  m.def("plugins_json", &registry_json, py::arg("kind") = py::none());
  m.def("load_config", [](const std::optional<std::string>& path,
                          const std::optional<std::string>& text, const std::string& name,
                          const std::vector<std::string>& sets) {
    Loaded l = load(path, text, name, sets);
    py::dict d = to_python_map(YAML::Load(to_yaml(l.config)));
    // Plugin parameters typed by their declaration (a real written "10" is 10.0).
    auto typed = [](py::dict block, const PluginChoice& p) {
      py::dict params;
      for (const auto& [k, v] : p.params.values()) params[py::str(k)] = param_value(v);
      block["params"] = params;
    };
    py::dict contact = d["contact"];
    typed(contact["normal"], l.config.normal);
    typed(contact["torsion"], l.config.torsion);
    typed(contact["tangential"], l.config.tangential);
    typed(d["controller"], l.config.controller);
    typed(d["integrator"], l.config.integrator);
    return d;
  });
  m.def("view", [](const std::string& input, const std::string& output, long run, double fps,
                   const std::vector<long>& runs, bool all_runs) {
    ViewOptions o;
    o.input = input;
    o.output = output;
    o.run = run;
    o.fps = fps;
    o.runs = runs;
    o.all_runs = all_runs;
    ViewReport r;
    {
      py::gil_scoped_release nogil;
      r = write_view_page(o);
    }
    py::dict d;
    d["output"] = r.output;
    d["frames"] = r.frames;
    d["bytes"] = r.bytes;
    d["seconds"] = r.seconds;
    return d;
  });
  m.def("film", [](const std::string& page, const std::string& video, const std::string& frames,
                   int width, int height, double fps) {
    VideoOptions o;
    o.page = page;
    o.video = video;
    o.frames_dir = frames;
    o.width = width;
    o.height = height;
    o.fps = fps;
    VideoReport r;
    {
      py::gil_scoped_release nogil;
      r = render_video(o);
    }
    py::dict d;
    d["frames"] = r.frames;
    d["duration"] = r.duration;
    d["seconds"] = r.seconds;
    return d;
  });
  m.def("run_variable_names", &run_variable_names);
  m.def("standard_variables", &standard_variables);
  m.attr("version") = TORSIM_VERSION_STRING;
  m.attr("git_commit") = git_commit();
  m.attr("api_version") = kApiVersion;
  m.attr("sample_bytes") = sizeof(Sample);  // one recorded sample in memory (tests)
}
