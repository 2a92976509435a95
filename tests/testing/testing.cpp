#include "testing/testing.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/config.hpp"
#include "galileo/core/tape_derivatives.hpp"
#include "galileo/testing/gtest.hpp"

namespace galileo::testing {

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return pos == std::string::npos ? text : text.replace(pos, from.size(), to);
}

std::size_t StartStateIndex(const Problem& p) {
  for (std::size_t i = 0; i < p.fixed_states.size(); ++i)
    if (p.fixed_states[i].point.phase == 0 && p.fixed_states[i].point.side == EventSide::kStart)
      return i;
  ADD_FAILURE() << "no fixed start state";
  return 0;
}

const char* const kNanRampPhases = R"(
phases:
  - name: ramp
    dynamics: {type: nan_above, threshold: 0.5}
    segments: 4
    degree: 3
    duration: 1.0
    initial_state: [0]
    final_state: [1]
    running_cost: {type: quadratic, control_weights: [1]}
)";

void ExpectDynamicsDerivatives(const Dynamics& dyn, const Manifold& manifold,
                               const std::vector<double>& x, const std::vector<double>& u,
                               double tolerance) {
  CheckReport report;
  report.subject = "dynamics on " + manifold.name();
  check_dynamics_at(dyn, manifold, x, u, tolerance, &report);
  ExpectPasses(report);
}

void ExpectTapedDerivatives(const std::function<void(const Taped*, Taped*)>& f_taped,
                            const std::function<void(const Jet1*, Jet1*)>& f_jet1,
                            const std::function<void(const Jet2*, Jet2*)>& f_jet2,
                            const std::function<void(const double*, double*)>& f_double, int nz,
                            int nout, const std::vector<double>& z, const std::vector<double>& w) {
  CheckReport report;
  report.subject = "taped derivatives";
  check_taped_derivatives(ScalarFunction{f_double, f_jet1, f_jet2, f_taped, nz, nout}, z, w, "",
                          &report);
  ExpectPasses(report);
}

void ExpectManifoldInvariants(const Manifold& m, int samples, double radius, double tol,
                              const std::vector<std::vector<double>>& special) {
  CheckOptions o;
  o.samples = samples;
  o.radius = radius;
  o.tolerance = tol;
  o.special_steps = special;
  ExpectPasses(check_manifold(m, o));
}

namespace {

double scale_of(double v) { return std::max(1.0, std::fabs(v)); }

}  // namespace

void ExpectNlpDerivatives(Nlp& nlp, const std::vector<double>& x, double tolerance) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  const double h = 1e-6;
  std::vector<double> grad(n), g(m), xp(x);
  ASSERT_TRUE(nlp.gradient(x.data(), grad.data())) << nlp.failure_message();
  // Dense Jacobian from triplets.
  const int nnz = nlp.jacobian_nonzeros();
  std::vector<int> jr(nnz), jc(nnz);
  std::vector<double> jv(nnz);
  nlp.jacobian_structure(jr.data(), jc.data());
  ASSERT_TRUE(nlp.jacobian(x.data(), jv.data()));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
  for (int k = 0; k < nnz; ++k) J(jr[k], jc[k]) += jv[k];

  std::vector<double> gp(m), gm(m);
  for (int c = 0; c < n; ++c) {
    xp = x;
    xp[c] = x[c] + h;
    double fp = 0, fm = 0;
    ASSERT_TRUE(nlp.objective(xp.data(), &fp));
    ASSERT_TRUE(nlp.constraints(xp.data(), gp.data()));
    xp[c] = x[c] - h;
    ASSERT_TRUE(nlp.objective(xp.data(), &fm));
    ASSERT_TRUE(nlp.constraints(xp.data(), gm.data()));
    const double fd = (fp - fm) / (2 * h);
    EXPECT_NEAR(grad[c], fd, tolerance * scale_of(fd)) << "gradient " << nlp.variable_name(c);
    for (int r = 0; r < m; ++r) {
      const double d = (gp[r] - gm[r]) / (2 * h);
      EXPECT_NEAR(J(r, c), d, tolerance * scale_of(d))
          << "Jacobian " << nlp.constraint_name(r) << " / " << nlp.variable_name(c);
    }
  }

  // Hessian of sigma f + lambda' g against differences of the exact gradient and Jacobian.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  std::vector<double> lambda(m);
  for (double& l : lambda) l = dist(rng);
  const double sigma = 0.7;
  const int hnz = nlp.hessian_nonzeros();
  std::vector<int> hr(hnz), hc(hnz);
  std::vector<double> hv(hnz);
  nlp.hessian_structure(hr.data(), hc.data());
  ASSERT_TRUE(nlp.hessian(x.data(), sigma, lambda.data(), hv.data())) << nlp.failure_message();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < hnz; ++k) {
    ASSERT_GE(hr[k], hc[k]) << "Hessian structure must be lower triangular";
    H(hr[k], hc[k]) += hv[k];
    if (hr[k] != hc[k]) H(hc[k], hr[k]) += hv[k];
  }
  auto lagrangian_gradient = [&](const std::vector<double>& at, Eigen::VectorXd* out) {
    std::vector<double> gr(n), vals(nnz);
    ASSERT_TRUE(nlp.gradient(at.data(), gr.data()));
    ASSERT_TRUE(nlp.jacobian(at.data(), vals.data()));
    *out = Eigen::Map<Eigen::VectorXd>(gr.data(), n) * sigma;
    for (int k = 0; k < nnz; ++k) (*out)(jc[k]) += lambda[jr[k]] * vals[k];
  };
  Eigen::VectorXd lp, lm;
  for (int c = 0; c < n; ++c) {
    xp = x;
    xp[c] = x[c] + h;
    lagrangian_gradient(xp, &lp);
    xp[c] = x[c] - h;
    lagrangian_gradient(xp, &lm);
    for (int r = 0; r < n; ++r) {
      const double d = (lp(r) - lm(r)) / (2 * h);
      EXPECT_NEAR(H(r, c), d, tolerance * scale_of(d))
          << "Hessian " << nlp.variable_name(r) << " / " << nlp.variable_name(c);
    }
  }
}

void ExpectTranscriptionDerivatives(
    const Problem& problem, double tolerance,
    const std::function<void(LgrTranscription&, const std::vector<double>&)>& also) {
  for (const DerivativeStrategy s :
       {DerivativeStrategy::kTaped, DerivativeStrategy::kDenseForward}) {
    LgrTranscription::Options options;
    options.derivatives = s;
    LgrTranscription nlp(problem, options);
    std::vector<double> x(nlp.num_variables());
    nlp.initial_point(x.data());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] += 0.1 * std::sin(3.0 * i + 1.0);
    SCOPED_TRACE(to_string(s));
    ExpectNlpDerivatives(nlp, x, tolerance);
    if (also) also(nlp, x);
  }
}

ProblemFile LoadProblem(const std::string& yaml, PluginHost& host) {
  const Config root = Config::from_yaml_string(yaml, "test.yaml");
  return load_problem(root, host, SourcePath("tests"));
}

SolveResult SolveYaml(const std::string& yaml, PluginHost& host) {
  ProblemFile pf = LoadProblem(yaml, host);
  auto backend = host.make_backend(pf.backend, pf.backend_params);
  std::string why;
  EXPECT_TRUE(backend->validate(pf.solver, &why)) << why;
  return solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
}

std::string SourcePath(const std::string& relative) {
  return std::string(GALILEO_SOURCE_DIR) + "/" + relative;
}

std::string GalileoExecutable() { return std::string(GALILEO_BINARY_DIR) + "/bin/galileo"; }

SolverOptions StrictIpoptOptions(double tolerance) {
  SolverOptions o;
  o.tolerance = tolerance;
  o.constraint_tolerance = tolerance;
  o.backend_options = Config::from_yaml_string("{bound_relax_factor: 0}");
  return o;
}

}  // namespace galileo::testing
