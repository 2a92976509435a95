// Ipopt (interior point, MUMPS) as a Galileo NLP backend. Ipopt's headers stay in this file.
//
// Options: the generic SolverOptions map to max_iter, tol, constr_viol_tol and
// bound_relax_factor; everything in backend_options passes through to Ipopt after a check
// against Ipopt's own option registry (name, type, range, allowed strings), because Ipopt
// itself only warns about a bad option and carries on. A linear solver whose library is missing
// (HSL's ma27..ma97 without libhsl.so) would make Ipopt 3.11 call exit(1): it is refused here
// instead.
#include <dlfcn.h>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <IpoptConfig.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <galileo/plugin/plugin.hpp>
#include <mutex>
#include <vector>

#include "galileo/core/backend_base.hpp"
#include "galileo/core/error.hpp"

namespace galileo {
namespace {

using Clock = NlpBackendBase::Clock;

// Ipopt's convention for "no bound".
constexpr double kIpoptInf = 1e20;

bool library_loads(const char* name) {
  void* h = dlopen(name, RTLD_LAZY | RTLD_LOCAL);
  if (h == nullptr) return false;
  dlclose(h);
  return true;
}

// Which linear solvers can actually run in this process (see the file comment).
bool linear_solver_available(const std::string& name, std::string* why) {
  if (name == "mumps") return true;
  if (name.size() == 4 && name.compare(0, 2, "ma") == 0) {
    if (library_loads("libhsl.so") || library_loads("libcoinhsl.so")) return true;
    *why = "linear solver '" + name + "' needs the HSL library (libhsl.so), which is not installed";
    return false;
  }
  if (name == "pardiso") {
    if (library_loads("libpardiso.so")) return true;
    *why = "linear solver 'pardiso' needs libpardiso.so, which is not installed";
    return false;
  }
  *why = "linear solver '" + name + "' is not built into this Ipopt";
  return false;
}

class IpoptAdapter final : public Ipopt::TNLP {
 public:
  IpoptAdapter(galileo::TimedNlp& nlp, const SolverOptions& options, Clock::time_point start)
      : nlp_(nlp), options_(options), start_(start) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = nlp_.num_variables();
    m = nlp_.num_constraints();
    nnz_jac = nlp_.jacobian_nonzeros();
    nnz_h = nlp_.hessian_nonzeros();
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    nlp_.bounds(xl, xu, gl, gu);
    auto clip = [](Ipopt::Number* v, int k) {
      for (int i = 0; i < k; ++i) v[i] = std::max(-kIpoptInf, std::min(kIpoptInf, v[i]));
    };
    clip(xl, n);
    clip(xu, n);
    clip(gl, m);
    clip(gu, m);
    return true;
  }

  /// The Nlp's multipliers to start from (Nlp::initial_multipliers); false if it has none.
  bool take_initial_multipliers() {
    lambda_.assign(nlp_.num_constraints(), 0.0);
    z_lower_.assign(nlp_.num_variables(), 0.0);
    z_upper_.assign(nlp_.num_variables(), 0.0);
    if (nlp_.initial_multipliers(lambda_.data(), z_lower_.data(), z_upper_.data())) return true;
    std::fill(lambda_.begin(), lambda_.end(), 0.0);
    std::fill(z_lower_.begin(), z_lower_.end(), 0.0);
    std::fill(z_upper_.begin(), z_upper_.end(), 0.0);
    return false;
  }

  // Multipliers (warm_start_init_point) as taken, zeros where the Nlp has none (Ipopt then
  // pushes the bound multipliers off zero, warm_start_mult_bound_push).
  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index, bool init_lambda,
                          Ipopt::Number* lambda) override {
    if (init_z) {
      std::copy(z_lower_.begin(), z_lower_.end(), z_L);
      std::copy(z_upper_.begin(), z_upper_.end(), z_U);
    }
    if (init_lambda) std::copy(lambda_.begin(), lambda_.end(), lambda);
    if (init_x) nlp_.initial_point(x);
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    return nlp_.objective(x, &f);
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    return nlp_.gradient(x, g);
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    return nlp_.constraints(x, g);
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      nlp_.jacobian_structure(rows, cols);
      return true;
    }
    return nlp_.jacobian(x, values);
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number sigma, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      nlp_.hessian_structure(rows, cols);
      return true;
    }
    return nlp_.hessian(x, sigma, lambda, values);
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number obj,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number alpha_pr,
                             Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    const double elapsed = NlpBackendBase::seconds_since(start_);
    if (options_.on_iteration) {
      IterationInfo info{iter, obj, inf_pr, inf_du, mu, alpha_pr, elapsed};
      if (!options_.on_iteration(info)) {
        stop_reason = SolverStatus::kInterrupted;
        return false;
      }
    }
    if (options_.interrupt != nullptr && options_.interrupt->load()) {
      stop_reason = SolverStatus::kInterrupted;
      return false;
    }
    if (elapsed > options_.time_limit_s) {
      stop_reason = SolverStatus::kTimeLimit;
      return false;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number*, const Ipopt::Number* lambda, Ipopt::Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution.x.assign(x, x + n);
    solution.lower_bound_multipliers.assign(z_L, z_L + n);
    solution.upper_bound_multipliers.assign(z_U, z_U + n);
    solution.constraint_multipliers.assign(lambda, lambda + m);
    objective = obj_value;
  }

  NlpSolution solution;
  double objective = std::nan("");
  int iterations = 0;
  SolverStatus stop_reason = SolverStatus::kInterrupted;

 private:
  galileo::TimedNlp& nlp_;
  const SolverOptions& options_;
  Clock::time_point start_;
  std::vector<double> lambda_, z_lower_, z_upper_;  // take_initial_multipliers
};

class IpoptBackend final : public galileo::NlpBackendBase {
 public:
  IpoptBackend() : NlpBackendBase("ipopt") {}

 protected:
  bool check_options(const SolverOptions& options, std::string* error) const override {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    return configure(*app, options, error);
  }

  void do_solve(galileo::TimedNlp& nlp, const SolverOptions& options, Clock::time_point start,
                galileo::BackendRun* run) override {
    // One Ipopt solve at a time in a process: the sequential MUMPS keeps global state, from
    // the first factorization to ~IpoptApplication, and two solves at once crashed in it
    // (DMUMPS_LOAD_INIT). Taken before the application is made, released after it is gone.
    static std::mutex mumps;
    const std::lock_guard<std::mutex> one_at_a_time(mumps);
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    std::string why;
    if (!configure(*app, options, &why)) throw galileo::Error(why);
    if (!evaluates_at_start(nlp)) {
      run->status = SolverStatus::kEvaluationError;
      run->message = "the NLP cannot be evaluated at the initial point";
      return;
    }
    Ipopt::SmartPtr<IpoptAdapter> adapter = new IpoptAdapter(nlp, options, start);
    // An Nlp with multipliers to start from is warm-started, with a small initial barrier
    // (unless the options say otherwise): at Ipopt's default mu_init 0.1 the barrier pushes
    // the warm point back off its active bounds (on the Go1's MPC 13.9 iterations an update
    // against 9.4 at 1e-3).
    const Config& bo = options.backend_options;
    const auto unset = [&](const char* key) { return bo.is_null() || bo.find(key) == nullptr; };
    if (adapter->take_initial_multipliers()) {
      if (unset("warm_start_init_point"))
        app->Options()->SetStringValue("warm_start_init_point", "yes");
      if (unset("mu_init")) app->Options()->SetNumericValue("mu_init", 1e-3);
    }
    Ipopt::ApplicationReturnStatus rc;
    try {
      rc = app->OptimizeTNLP(GetRawPtr(adapter));
    } catch (const std::exception& e) {
      rc = Ipopt::NonIpopt_Exception_Thrown;
      why = e.what();
    }
    run->iterations = adapter->iterations;
    if (IsValid(app->Statistics())) run->iterations = app->Statistics()->IterationCount();
    run->status = map_status(rc, adapter->stop_reason);
    run->message = describe(rc) + (why.empty() ? "" : ": " + why);
    if (!adapter->solution.x.empty()) {
      run->objective = adapter->objective;
      run->solution = std::move(adapter->solution);
    }
  }

 private:
  // Ipopt 3.11 with MUMPS frees memory twice (an abort) when it stops before its first
  // factorization, which is what it does on an NLP it cannot evaluate at the starting
  // point: such an NLP is an evaluation error found here, before Ipopt runs.
  static bool evaluates_at_start(galileo::Nlp& nlp) {
    const int n = nlp.num_variables(), m = nlp.num_constraints();
    std::vector<double> x(n), grad(n), g(m), jac(nlp.jacobian_nonzeros());
    nlp.initial_point(x.data());
    double f = 0.0;
    return nlp.objective(x.data(), &f) && nlp.gradient(x.data(), grad.data()) &&
           nlp.constraints(x.data(), g.data()) && nlp.jacobian(x.data(), jac.data());
  }

  // Applies generic and pass-through options; false with a reason on the first bad one.
  static bool configure(Ipopt::IpoptApplication& app, const SolverOptions& options,
                        std::string* error) {
    if (!options.is_valid(error)) return false;
    if (app.Initialize("") != Ipopt::Solve_Succeeded) {  // "" keeps Ipopt from reading ./ipopt.opt
      *error = "Ipopt failed to initialize";
      return false;
    }
    Ipopt::OptionsList& o = *app.Options();
    o.SetStringValue("sb", "yes");
    o.SetIntegerValue("print_level", options.verbosity >= 2 ? 5 : 0);
    o.SetIntegerValue("max_iter", options.max_iterations);
    o.SetNumericValue("tol", options.tolerance);
    o.SetNumericValue("constr_viol_tol", options.constraint_tolerance);
    // Ipopt relaxes every bound by this factor (default 1e-8) and measures the violation on
    // the relaxed problem: a "success" at constraint_tolerance 1e-12 left an inequality
    // 1.5e-8 violated. Tighter tolerances relax less.
    o.SetNumericValue("bound_relax_factor", std::min(1e-8, options.constraint_tolerance));
    // Gauss-Newton arrives as the Nlp's Hessian (see solve_problem); limited-memory is
    // Ipopt's own L-BFGS.
    if (options.hessian == galileo::HessianStrategy::kLimitedMemory)
      o.SetStringValue("hessian_approximation", "limited-memory");
    const auto& registered = app.RegOptions()->RegisteredOptionsList();
    const auto read = [&](const std::string& key, const Config& v) {
      auto it = registered.find(key);
      if (it == registered.end()) {
        std::vector<std::string> names;
        for (const auto& kv : registered) names.push_back(kv.first);
        v.fail("unknown Ipopt option '" + key + "'" + galileo::did_you_mean(key, names));
      }
      const Ipopt::RegisteredOption& reg = *it->second;
      bool ok = false;
      switch (reg.Type()) {
        case Ipopt::OT_Number: {
          const double d = v.as_double();
          if (!reg.IsValidNumberSetting(d))
            v.fail("value " + v.as_string() + " is out of range for Ipopt option '" + key + "'");
          ok = o.SetNumericValue(key, d);
          break;
        }
        case Ipopt::OT_Integer: {
          const int i = v.as_int();
          if (!reg.IsValidIntegerSetting(i))
            v.fail("value " + v.as_string() + " is out of range for Ipopt option '" + key + "'");
          ok = o.SetIntegerValue(key, i);
          break;
        }
        case Ipopt::OT_String: {
          const std::string str = v.as_string();
          if (!reg.IsValidStringSetting(str)) {
            std::string valid;
            for (const auto& e : reg.GetValidStrings())
              valid += (valid.empty() ? "" : ", ") + e.value_;
            v.fail("'" + str + "' is not a valid value of Ipopt option '" + key +
                   "' (valid: " + valid + ")");
          }
          if (key == "linear_solver") {
            std::string why;
            if (!linear_solver_available(str, &why)) v.fail(why + "; available here: mumps");
          }
          ok = o.SetStringValue(key, str);
          break;
        }
        default:
          v.fail("Ipopt option '" + key + "' has an unknown type");
      }
      if (!ok) v.fail("Ipopt refused option '" + key + "'");
    };
    return galileo::read_backend_options(options, read, error);
  }

  static SolverStatus map_status(Ipopt::ApplicationReturnStatus rc, SolverStatus stop_reason) {
    switch (rc) {
      case Ipopt::Solve_Succeeded:
      case Ipopt::Feasible_Point_Found:
        return SolverStatus::kSuccess;
      case Ipopt::Solved_To_Acceptable_Level:
        return SolverStatus::kAcceptable;
      case Ipopt::Infeasible_Problem_Detected:
        return SolverStatus::kInfeasible;
      case Ipopt::Diverging_Iterates:
        return SolverStatus::kUnbounded;
      case Ipopt::User_Requested_Stop:
        return stop_reason;
      case Ipopt::Maximum_Iterations_Exceeded:
        return SolverStatus::kMaxIterations;
      case Ipopt::Maximum_CpuTime_Exceeded:
        return SolverStatus::kTimeLimit;
      case Ipopt::Search_Direction_Becomes_Too_Small:
      case Ipopt::Restoration_Failed:
      case Ipopt::Error_In_Step_Computation:
        return SolverStatus::kNumericalError;
      case Ipopt::Invalid_Number_Detected:
        return SolverStatus::kEvaluationError;
      case Ipopt::Not_Enough_Degrees_Of_Freedom:
      case Ipopt::Invalid_Problem_Definition:
      case Ipopt::Invalid_Option:
        return SolverStatus::kInvalidProblem;
      default:
        return SolverStatus::kFailure;
    }
  }

  static std::string describe(Ipopt::ApplicationReturnStatus rc) {
    switch (rc) {
      case Ipopt::Solve_Succeeded:
        return "optimal solution found";
      case Ipopt::Solved_To_Acceptable_Level:
        return "solved to acceptable level";
      case Ipopt::Infeasible_Problem_Detected:
        return "converged to a point of local infeasibility: the problem may be infeasible";
      case Ipopt::Search_Direction_Becomes_Too_Small:
        return "search direction becomes too small";
      case Ipopt::Diverging_Iterates:
        return "iterates diverging: the problem may be unbounded";
      case Ipopt::User_Requested_Stop:
        return "stopped on request (interrupt, callback or time limit)";
      case Ipopt::Feasible_Point_Found:
        return "feasible point found";
      case Ipopt::Maximum_Iterations_Exceeded:
        return "maximum number of iterations exceeded";
      case Ipopt::Restoration_Failed:
        return "restoration phase failed";
      case Ipopt::Error_In_Step_Computation:
        return "error in step computation";
      case Ipopt::Maximum_CpuTime_Exceeded:
        return "maximum CPU time exceeded";
      case Ipopt::Not_Enough_Degrees_Of_Freedom:
        return "not enough degrees of freedom (more equality constraints than variables)";
      case Ipopt::Invalid_Problem_Definition:
        return "invalid problem definition";
      case Ipopt::Invalid_Option:
        return "invalid option";
      case Ipopt::Invalid_Number_Detected:
        return "a model returned a non-finite number";
      default:
        return "Ipopt failed (status " + std::to_string(static_cast<int>(rc)) + ")";
    }
  }
};

}  // namespace
}  // namespace galileo

GALILEO_PLUGIN(registrar) {
  registrar.add_backend(
      "ipopt", IPOPT_VERSION, "Ipopt interior-point NLP solver (MUMPS); options pass through",
      [](const galileo::Config& p) { return galileo::make_backend<galileo::IpoptBackend>(p); });
}
