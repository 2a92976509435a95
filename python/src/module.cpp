// galileo._core: the C++ side of the Python package (python/galileo/). The only translation
// unit that sees pybind11. It loads and solves problem files exactly as `galileo solve` does
// (galileo/core/solve_file.hpp); the Python modules give it its friendly shape.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "galileo/core/error.hpp"
#include "galileo/core/output.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#include "galileo/core/solve.hpp"
#include "galileo/core/solve_file.hpp"
#include "galileo/core/version.hpp"
#ifdef GALILEO_HAVE_MPC
#include "galileo/sim/scenario_run.hpp"
#endif

namespace py = pybind11;
namespace fs = std::filesystem;

namespace {

// Where a problem comes from: a file (`path`), or YAML text written by Problem.to_yaml()
// (`text`, named `name` in messages, its relative paths resolved against `base_dir`).
struct Source {
  std::string path, text, name, base_dir;
  std::vector<std::string> overrides;  // `--set KEY=VALUE`, as the command line's
};

// A solve and what it needs to stay valid: the problem's plugin objects live in the host's
// libraries, so the host is destroyed last.
struct Solution {
  std::shared_ptr<galileo::PluginHost> host;
  galileo::ProblemFile file;
  galileo::FileSolve solved;
  galileo::SolveOrigin origin;
  std::string backend;
};

// Solves and MPC runs from several Python threads take turns, loading included: Ipopt's
// linear solver (MUMPS) crashed with two at once, which its backend now prevents itself, and
// no other part promises to be reentrant (the plugin host, the plugins). Taken without
// the GIL, which a solve's callbacks need (a thread waiting here must not hold it); recursive,
// for a controller's MPC update inside a run.
std::unique_lock<std::recursive_mutex> exclusive() {
  static std::recursive_mutex mutex;
  py::gil_scoped_release nogil;
  return std::unique_lock<std::recursive_mutex>(mutex);
}

std::shared_ptr<galileo::PluginHost> make_host(const std::vector<std::string>& plugin_paths) {
  auto host = std::make_shared<galileo::PluginHost>();
  // Prepended in reverse, so that the first given is searched first.
  for (auto it = plugin_paths.rbegin(); it != plugin_paths.rend(); ++it) {
    if (fs::is_directory(*it))
      host->prepend_search_path(*it);
    else
      host->load_library(*it);
  }
  return host;
}

// The source's tree, its overrides applied.
galileo::Config parsed(const Source& s) {
  const galileo::Config root = s.path.empty() ? galileo::Config::from_yaml_string(s.text, s.name)
                                              : galileo::Config::from_yaml_file(s.path);
  galileo::apply_overrides(root, s.overrides);
  return root;
}

galileo::ProblemFile load(const Source& s, galileo::PluginHost& host) {
  if (!s.path.empty()) return galileo::load_problem_file(s.path, host, s.overrides);
  galileo::ProblemFile pf = galileo::load_problem(parsed(s), host, s.base_dir);
  pf.path = s.name;
  pf.overrides = s.overrides;
  return pf;
}

// YAML 1.2's core schema for a scalar's text: null, a boolean, an integer, a float, else text.
py::object scalar_value(const std::string& t) {
  static const std::regex kNull("~|null|Null|NULL|");
  static const std::regex kTrue("true|True|TRUE"), kFalse("false|False|FALSE");
  static const std::regex kInt("[-+]?[0-9]+");
  static const std::regex kFloat(
      "[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?|[-+]?\\.(inf|Inf|INF)|\\.(nan|NaN|"
      "NAN)");
  if (std::regex_match(t, kNull)) return py::none();
  if (std::regex_match(t, kTrue)) return py::bool_(true);
  if (std::regex_match(t, kFalse)) return py::bool_(false);
  if (std::regex_match(t, kInt)) return py::int_(py::str(t));
  if (std::regex_match(t, kFloat)) {
    if (t.find("inf") != std::string::npos || t.find("Inf") != std::string::npos ||
        t.find("INF") != std::string::npos)
      return py::float_(t[0] == '-' ? -HUGE_VAL : HUGE_VAL);
    if (t.find('.') == 0 && (t[1] == 'n' || t[1] == 'N')) return py::float_(std::nan(""));
    return py::float_(std::strtod(t.c_str(), nullptr));
  }
  return py::str(t);
}

py::object to_python(const galileo::Config& c) {
  if (c.is_null()) return py::none();
  if (c.is_scalar()) return scalar_value(c.as_string());
  if (c.is_sequence()) {
    py::list items;
    for (std::size_t i = 0; i < c.size(); ++i) items.append(to_python(c[i]));
    return std::move(items);
  }
  py::dict entries;
  for (const std::string& k : c.keys()) entries[py::str(k)] = to_python(c.at(k));
  return std::move(entries);
}

py::array_t<double> matrix(const std::vector<std::vector<double>>& rows, std::size_t cols) {
  py::array_t<double> a({rows.size(), cols});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < cols; ++j) m(i, j) = j < rows[i].size() ? rows[i][j] : std::nan("");
  return a;
}

py::array_t<double> array1(const std::vector<double>& v) {
  py::array_t<double> a(v.size());
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::list phases(const galileo::Trajectory& t) {
  py::list out;
  for (const galileo::PhaseTrajectory& p : t.phases) {
    py::dict d;
    d["name"] = p.name;
    d["state_names"] = p.state_names;
    d["control_names"] = p.control_names;
    d["time"] = array1(p.t);
    d["states"] = matrix(p.x, p.state_names.size());
    d["controls"] = matrix(p.u, p.control_names.size());
    out.append(d);
  }
  return out;
}

py::list costates(const std::vector<galileo::PhaseCostates>& cs) {
  py::list out;
  for (const galileo::PhaseCostates& c : cs) {
    py::dict d;
    d["name"] = c.name;
    d["names"] = c.names;
    d["time"] = array1(c.t);
    d["costates"] = matrix(c.lambda, c.names.size());
    d["hamiltonian"] = array1(c.hamiltonian);
    out.append(d);
  }
  return out;
}

// What stops a C++ loop that released the GIL and calls back into Python now and then (a
// solve's iterations, a run's status lines and MPC ticks): Ctrl-C, which reaches it when a
// call-back runs the interpreter's pending signal handlers (only the main thread does), or
// an exception of the user's function, raised again once the loop is over. With the GIL.
struct PythonStop {
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> error;

  /// Runs the pending signal handlers; false, and stopped, when one raised.
  bool signals_pass() {
    if (PyErr_CheckSignals() == 0) return true;
    caught(py::error_already_set());
    return false;
  }
  /// A KeyboardInterrupt only stops the loop (status interrupted); another error is kept.
  void caught(py::error_already_set e) {
    if (!e.matches(PyExc_KeyboardInterrupt)) error = std::move(e);
    stop = true;
  }
  void raise_kept() {
    if (error) throw std::move(*error);
  }
};

// A solve's iteration callback: Ctrl-C and the user's on_iteration.
struct IterationBridge {
  py::object callback;  // None or a callable(dict) -> bool | None
  PythonStop python;

  bool operator()(const galileo::IterationInfo& it) {
    py::gil_scoped_acquire gil;
    if (!python.signals_pass()) return false;
    if (callback.is_none()) return true;
    try {
      py::dict d;
      d["iteration"] = it.iteration;
      d["objective"] = it.objective;
      d["primal_infeasibility"] = it.primal_infeasibility;
      d["dual_infeasibility"] = it.dual_infeasibility;
      d["barrier_parameter"] = it.barrier_parameter;
      d["step_size"] = it.step_size;
      d["elapsed_s"] = it.elapsed_s;
      const py::object r = callback(d);
      return r.is_none() || py::bool_(r);  // its truth, as Python's `if` takes it
    } catch (py::error_already_set& e) {
      python.caught(std::move(e));
      return false;
    }
  }
};

std::shared_ptr<Solution> solve(const Source& source, const std::string& backend,
                                const std::string& derivatives, const std::string& guess_dir,
                                const std::shared_ptr<Solution>& guess, bool verbose,
                                const py::object& on_iteration,
                                const std::vector<std::string>& plugin_paths) {
  const auto turn = exclusive();
  auto s = std::make_shared<Solution>();
  s->host = make_host(plugin_paths);
  s->file = load(source, *s->host);
  galileo::ProblemFile& pf = s->file;
  try {
    if (!guess_dir.empty()) {
      galileo::guess_from_run(pf.problem, guess_dir);
    } else if (guess) {
      const galileo::SolveResult& g = guess->solved.result;
      galileo::guess_from_trajectory(pf.problem, g.dense.phases.empty() ? g.trajectory : g.dense);
    }
  } catch (const galileo::Error& e) {
    throw galileo::Error(std::string("guess: ") + e.what());
  }
  galileo::SolverOptions& opts = pf.solver;
  if (!derivatives.empty())
    opts.derivatives = galileo::derivative_strategy_from_string(derivatives);
  opts.verbosity = verbose ? 2 : 1;  // 1: on_iteration is called, the backend prints nothing
  auto nlp_backend = galileo::make_file_backend(*s->host, pf, backend, opts);
  s->backend = backend.empty() ? pf.backend : backend;

  IterationBridge bridge;
  bridge.callback = on_iteration;
  opts.on_iteration = [&bridge](const galileo::IterationInfo& it) { return bridge(it); };
  opts.interrupt = &bridge.python.stop;
  {
    py::gil_scoped_release nogil;
    s->solved = galileo::solve_problem_file(pf, *nlp_backend, opts);
  }
  opts.on_iteration = nullptr;
  opts.interrupt = nullptr;
  bridge.python.raise_kept();
  if (!source.path.empty())
    s->origin.problem_file = fs::absolute(source.path).lexically_normal().string();
  s->origin.overrides = pf.overrides;
  if (!guess_dir.empty())
    s->origin.guess_from = fs::absolute(guess_dir).lexically_normal().string();
  return s;
}

// What a loaded problem is made of (Problem.check()).
py::dict describe(const galileo::ProblemFile& pf) {
  py::dict d;
  d["name"] = pf.problem.name;
  d["backend"] = pf.backend;
  py::list ps;
  for (const galileo::Phase& p : pf.problem.phases) {
    py::dict e;
    e["name"] = p.name;
    e["state_names"] = p.dynamics->state_names();
    e["control_names"] = p.dynamics->control_names();
    ps.append(e);
  }
  d["phases"] = ps;
  std::vector<std::string> params;
  for (const auto& q : pf.problem.parameters) params.push_back(q.name);
  d["parameters"] = params;
  return d;
}

void write_folder(const Solution& s, const std::string& dir) {
  galileo::OutputFolder out(dir);
  galileo::write_file_solve(out, s.solved, s.file.problem, s.origin);
  out.commit();
}

#ifdef GALILEO_HAVE_MPC
// The scenario's path: a file's, or for text a name in base_dir (its relative paths' folder).
std::string scenario_path(const Source& source) {
  return source.path.empty() ? (fs::path(source.base_dir) / (source.name + ".yaml")).string()
                             : source.path;
}

// galileo.mpc.Mpc: a scenario's MPC stepped from Python. It owns a simulation that is never
// run (its model, the planner's state from MuJoCo's), or it borrows a running scenario's MPC
// for a controller (run_scenario's), until that run ends.
struct MpcHandle {
  std::shared_ptr<galileo::PluginHost> host;
  std::unique_ptr<galileo::sim::ScenarioRun> scenario;
  galileo::mpc::Mpc* borrowed = nullptr;
  bool expired = false;
  std::size_t nx = 0;               // the planner's state size
  galileo::mpc::Mpc::Summary last;  // the last update's, for the run that called a controller
  bool updated = false;

  galileo::mpc::Mpc& mpc() {
    if (expired) throw galileo::Error("this MPC belonged to a scenario run that has ended");
    return borrowed != nullptr ? *borrowed : scenario->simulation().mpc();
  }
  galileo::sim::LeggedSimulation& sim() {
    if (!scenario)
      throw galileo::Error("the MPC of a running scenario has no simulation of its own to measure");
    return scenario->simulation();
  }
};

// A scenario run as `galileo mpc` runs it. `on_status` gets the run's status line (the GIL
// taken for it); the interpreter's Ctrl-C is checked there too, about every 0.1 s of
// simulated time.
py::dict run_scenario(const Source& source, std::optional<double> duration,
                      const std::string& backend, const py::object& on_status,
                      const py::object& controller, const std::vector<std::string>& plugin_paths) {
  const auto turn = exclusive();
  auto host = make_host(plugin_paths);
  PythonStop python;
  galileo::sim::ScenarioOverrides overrides;
  overrides.duration = duration;
  overrides.backend = backend;
  overrides.interrupt = &python.stop;
  // A controller gets the running MPC (borrowed until the run ends), the time, the measured
  // state and the command, and updates the MPC itself; its update's summary goes back.
  auto handle = std::make_shared<MpcHandle>();
  const py::object py_handle = py::cast(handle);
  if (!controller.is_none())
    overrides.mpc_step = [&](galileo::mpc::Mpc& mpc, double t, const std::vector<double>& x,
                             const galileo::mpc::Mpc::Command& c) {
      galileo::mpc::Mpc::Summary skipped;
      skipped.skipped = true;
      py::gil_scoped_acquire gil;
      if (python.stop) return skipped;
      handle->borrowed = &mpc;
      handle->nx = x.size();
      handle->updated = false;
      try {
        py::dict command;
        command["forward"] = c.forward;
        command["lateral"] = c.lateral;
        command["yaw_rate"] = c.yaw_rate;
        command["height"] = c.height;
        command["heading"] = c.heading;
        controller(py_handle, t, array1(x), command);
      } catch (py::error_already_set& e) {
        python.caught(std::move(e));
        return skipped;
      }
      return handle->updated ? handle->last : skipped;
    };
  galileo::sim::ScenarioRun run(*host, scenario_path(source), parsed(source), overrides);
  struct Expire {
    MpcHandle& h;
    ~Expire() { h.expired = true; }
  } expire{*handle};
  galileo::sim::ScenarioResult r;
  try {
    py::gil_scoped_release nogil;
    r = run.run([&](const std::string& line) {
      py::gil_scoped_acquire gil;
      if (python.stop || !python.signals_pass() || on_status.is_none()) return;
      try {
        on_status(line);
      } catch (py::error_already_set& e) {
        python.caught(std::move(e));
      }
    });
  } catch (const galileo::Error&) {
    // A controller that raised stopped the run before its first plan: its exception, not
    // the run's "no plan to track", is what to raise.
    python.raise_kept();
    if (python.stop) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
      throw py::error_already_set();
    }
    throw;
  }
  python.raise_kept();
  py::dict d;
  d["status"] = r.status;
  d["summary_json"] = r.summary_json;
  d["log_csv"] = r.log_csv;
  d["exit_code"] = galileo::sim::exit_code(r);
  return d;
}

std::shared_ptr<MpcHandle> make_mpc(const Source& source, const std::string& backend,
                                    const std::vector<std::string>& plugin_paths) {
  const auto turn = exclusive();
  auto h = std::make_shared<MpcHandle>();
  h->host = make_host(plugin_paths);
  galileo::sim::ScenarioOverrides overrides;
  overrides.backend = backend;
  h->scenario = std::make_unique<galileo::sim::ScenarioRun>(*h->host, scenario_path(source),
                                                            parsed(source), overrides);
  h->nx = h->sim().initial_planner_state().size();
  return h;
}

// Mpc.update, or with `feedback` Mpc.feedback (the prepared update's second half, else a
// whole update).
py::dict update_mpc(MpcHandle& h, double t, const std::vector<double>& x,
                    const galileo::mpc::Mpc::Command& command, bool feedback) {
  if (x.size() != h.nx)
    throw galileo::Error("Mpc.update: the planner's state has " + std::to_string(h.nx) +
                         " entries (initial_state()), got " + std::to_string(x.size()));
  for (double v : x)
    if (!std::isfinite(v)) throw galileo::Error("Mpc.update: the measured state is not finite");
  if (!std::isfinite(t)) throw galileo::Error("Mpc.update: t is not finite");
  const auto turn = exclusive();
  galileo::mpc::Mpc::Summary s;
  {
    py::gil_scoped_release nogil;
    s = feedback ? h.mpc().feedback(t, x, command) : h.mpc().update(t, x, command);
  }
  h.last = s;
  h.updated = true;
  py::dict d;
  d["status"] = galileo::to_string(s.solver.status);
  d["message"] = s.solver.message;
  d["iterations"] = s.solver.iterations;
  d["objective"] = s.solver.objective;
  d["used"] = s.used;
  d["skipped"] = s.skipped;
  d["build_s"] = s.build_s;
  d["total_s"] = s.total_s;
  d["prepared"] = s.prepared;
  d["prepare_s"] = s.prepare_s;
  return d;
}

// Mpc.prepare: (whether it prepared, why not).
py::tuple prepare_mpc(MpcHandle& h, double t, const galileo::mpc::Mpc::Command& command) {
  if (!std::isfinite(t)) throw galileo::Error("Mpc.prepare: t is not finite");
  const auto turn = exclusive();
  std::string why;
  bool prepared = false;
  {
    py::gil_scoped_release nogil;
    prepared = h.mpc().prepare(t, command, &why);
  }
  return py::make_tuple(prepared, why);
}

py::dict mpc_plan(MpcHandle& h) {
  const galileo::mpc::Mpc::Plan& p = h.mpc().plan();
  py::dict d;
  d["valid"] = p.valid;
  d["t0"] = p.t0;
  d["first_number"] = p.first_number;
  d["phase_start"] = array1(p.phase_start);
  const std::size_t feet = p.stance.empty() ? 0 : p.stance[0].size();
  py::array_t<bool> stance({p.stance.size(), feet});
  auto m = stance.mutable_unchecked<2>();
  for (std::size_t i = 0; i < p.stance.size(); ++i)
    for (std::size_t j = 0; j < feet; ++j) m(i, j) = p.stance[i][j];
  d["stance"] = stance;
  d["phases"] = phases(p.dense);
  return d;
}

py::tuple sample_mpc(MpcHandle& h, double t) {
  std::vector<double> x, u;
  std::vector<bool> stance;
  if (!h.mpc().sample(t, &x, &u, &stance))
    throw galileo::Error("the MPC has no plan yet: update() first");
  return py::make_tuple(array1(x), array1(u), stance);
}
#endif

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "Galileo's C++ core (use the galileo package)";
  m.attr("__version__") = GALILEO_VERSION;
  // Bad input: the command line's "galileo: error: ..." message, file positions and all.
  py::register_exception<galileo::Error>(m, "Error", PyExc_ValueError);

  py::class_<Source>(m, "Source")
      .def(py::init<>())
      .def_readwrite("path", &Source::path)
      .def_readwrite("text", &Source::text)
      .def_readwrite("name", &Source::name)
      .def_readwrite("base_dir", &Source::base_dir)
      .def_readwrite("overrides", &Source::overrides);

  py::class_<Solution, std::shared_ptr<Solution>>(m, "Solution")
      .def("summary_json",
           [](const Solution& s) {
             return galileo::summary_json(s.solved.result, s.file.problem, s.origin);
           })
      .def("report", [](const Solution& s) { return s.solved.result.summary.full_report(); })
      .def("phases", [](const Solution& s) { return phases(s.solved.result.trajectory); })
      .def("dense_phases", [](const Solution& s) { return phases(s.solved.result.dense); })
      .def("costates", [](const Solution& s) { return costates(s.solved.result.costates); })
      .def("parameter_values",
           [](const Solution& s) { return s.solved.result.trajectory.parameters; })
      .def("durations", [](const Solution& s) { return s.solved.result.durations; })
      .def("mesh_history",
           [](const Solution& s) {
             return s.solved.refined ? galileo::mesh_history_json(*s.solved.refined)
                                     : std::string();
           })
      .def_readonly("backend", &Solution::backend)
      .def("write", &write_folder, py::arg("dir"), py::call_guard<py::gil_scoped_release>());

  m.def("solve", &solve, py::arg("source"), py::arg("backend"), py::arg("derivatives"),
        py::arg("guess_dir"), py::arg("guess"), py::arg("verbose"), py::arg("on_iteration"),
        py::arg("plugin_paths"));
  m.def(
      "describe",
      [](const Source& s, const std::vector<std::string>& plugin_paths) {
        auto host = make_host(plugin_paths);
        return describe(load(s, *host));
      },
      py::arg("source"), py::arg("plugin_paths"));
  m.def(
      "read_tree", [](const Source& s) { return to_python(parsed(s)); }, py::arg("source"));
  m.def(
      "plugins_json",
      [](const std::vector<std::string>& plugin_paths) {
        auto host = make_host(plugin_paths);
        const auto plugins = host->list();
        return galileo::plugins_json(plugins, host->problems(), host->search_path());
      },
      py::arg("plugin_paths"));
#ifdef GALILEO_HAVE_MPC
  m.def("run_scenario", &run_scenario, py::arg("source"), py::arg("duration"), py::arg("backend"),
        py::arg("on_status"), py::arg("controller"), py::arg("plugin_paths"));
  py::class_<galileo::mpc::Mpc::Command>(m, "MpcCommand")
      .def(py::init<>())
      .def_readwrite("forward", &galileo::mpc::Mpc::Command::forward)
      .def_readwrite("lateral", &galileo::mpc::Mpc::Command::lateral)
      .def_readwrite("yaw_rate", &galileo::mpc::Mpc::Command::yaw_rate)
      .def_readwrite("height", &galileo::mpc::Mpc::Command::height)
      .def_readwrite("heading", &galileo::mpc::Mpc::Command::heading);
  py::class_<MpcHandle, std::shared_ptr<MpcHandle>>(m, "Mpc")
      .def(py::init(&make_mpc), py::arg("source"), py::arg("backend"), py::arg("plugin_paths"))
      .def("update", &update_mpc, py::arg("t"), py::arg("x"), py::arg("command"),
           py::arg("feedback") = false)
      .def("prepare", &prepare_mpc, py::arg("t"), py::arg("command"))
      .def("plan", &mpc_plan)
      .def("sample", &sample_mpc, py::arg("t"))
      .def("initial_state", [](MpcHandle& h) { return array1(h.sim().initial_planner_state()); })
      .def(
          "planner_state",
          [](MpcHandle& h, const std::vector<double>& qpos, const std::vector<double>& qvel) {
            return array1(h.sim().planner_state(qpos, qvel));
          },
          py::arg("qpos"), py::arg("qvel"))
      .def("num_feet", [](MpcHandle& h) { return h.mpc().num_feet(); });
  m.attr("has_mpc") = true;
#else
  m.attr("has_mpc") = false;
#endif
  m.def(
      "write_files",
      [](const std::string& dir, const std::map<std::string, std::string>& files) {
        galileo::OutputFolder out(dir);
        for (const auto& [name, text] : files) out.write(name, text);
        out.commit();
      },
      py::arg("dir"), py::arg("files"), py::call_guard<py::gil_scoped_release>());
  m.def(
      "check_plugin_paths",
      [](const std::vector<std::string>& plugin_paths) { make_host(plugin_paths); },
      py::arg("plugin_paths"));
}
