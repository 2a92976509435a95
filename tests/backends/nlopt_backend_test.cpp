// The NLopt backend: options validated before a solve, SLSQP refused above its size limit,
// both AUGLAG local optimizers on known optima, limits, interrupts and failed evaluations
// reported as statuses, time split between our evaluations and the solver.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "testing/test_nlps.hpp"
#include "testing/testing.hpp"
#include "galileo/core/constants.hpp"

namespace galileo {
namespace {

using galileo::testing::contains;

SolverOptions with_backend_options(const std::string& yaml) {
  SolverOptions o;
  o.backend_options = Config::from_yaml_string(yaml, "opts.yaml");
  return o;
}

// min (x0-1)^2 + (x1-2)^2 + (x2-3)^2 + (x3-4)^2 with x1 fixed at 0 by its bounds, the
// equality x0 + x1 + x2 = 3, the range -1.5 <= x0 - x2 <= 5 (lower side active) and
// -10 <= x3 <= 3.5 as a constraint row (upper side active). x2's bounds are +-1e20 ("none").
// By hand: x* = (0.75, 0, 2.25, 3.5), f* = 0.0625 + 4 + 0.5625 + 0.25 = 4.875.
std::unique_ptr<Nlp> MixedConstraintsNlp() {
  testing::SmallNlp::Functions fns;
  const double c[4] = {1, 2, 3, 4};
  fns.f = [c](const double* x) {
    double f = 0;
    for (int i = 0; i < 4; ++i) f += (x[i] - c[i]) * (x[i] - c[i]);
    return f;
  };
  fns.grad = [c](const double* x, double* g) {
    for (int i = 0; i < 4; ++i) g[i] = 2 * (x[i] - c[i]);
  };
  fns.g = [](const double* x, double* g) {
    g[0] = x[0] + x[1] + x[2];
    g[1] = x[0] - x[2];
    g[2] = x[3];
  };
  fns.jac = [](const double*, double* J) {
    const double rows[12] = {1, 1, 1, 0, 1, 0, -1, 0, 0, 0, 0, 1};
    std::copy(rows, rows + 12, J);
  };
  fns.hess = [](const double*, double sigma, const double*, double* H) {
    std::fill(H, H + 16, 0.0);
    for (int i = 0; i < 4; ++i) H[i * 5] = 2 * sigma;
  };
  return std::make_unique<testing::SmallNlp>(
      4, 3, std::vector<double>{-kInfinity, 0, -1e20, -kInfinity},
      std::vector<double>{kInfinity, 0, 1e20, kInfinity}, std::vector<double>{3, -1.5, -10},
      std::vector<double>{3, 5, 3.5}, std::vector<double>{0, 0, 0, 0}, fns);
}
constexpr double kMixedObjective = 4.875;

// min x0^2 + x1^2 with given bounds and linear equalities rows[j] . x = 1.
std::unique_ptr<Nlp> LinearEqualitiesNlp(std::vector<double> xl, std::vector<double> xu,
                                         std::vector<std::vector<double>> rows) {
  testing::SmallNlp::Functions fns;
  fns.f = [](const double* x) { return x[0] * x[0] + x[1] * x[1]; };
  fns.grad = [](const double* x, double* g) {
    g[0] = 2 * x[0];
    g[1] = 2 * x[1];
  };
  fns.g = [rows](const double* x, double* g) {
    for (std::size_t j = 0; j < rows.size(); ++j) g[j] = rows[j][0] * x[0] + rows[j][1] * x[1];
  };
  fns.jac = [rows](const double*, double* J) {
    for (std::size_t j = 0; j < rows.size(); ++j)
      std::copy(rows[j].begin(), rows[j].end(), J + 2 * j);
  };
  fns.hess = [](const double*, double sigma, const double*, double* H) {
    H[0] = H[3] = 2 * sigma;
    H[1] = H[2] = 0;
  };
  const int m = static_cast<int>(rows.size());
  return std::make_unique<testing::SmallNlp>(
      2, m, std::move(xl), std::move(xu), std::vector<double>(m, 1.0), std::vector<double>(m, 1.0),
      std::vector<double>{0, 0}, fns);
}

// Forwards to another NLP; subclasses change one evaluation.
class ForwardingNlp : public Nlp {
 public:
  explicit ForwardingNlp(std::unique_ptr<Nlp> inner) : inner_(std::move(inner)) {}
  int num_variables() const override { return inner_->num_variables(); }
  int num_constraints() const override { return inner_->num_constraints(); }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    inner_->bounds(xl, xu, gl, gu);
  }
  void initial_point(double* x) const override { inner_->initial_point(x); }
  bool objective(const double* x, double* f) override { return inner_->objective(x, f); }
  bool gradient(const double* x, double* g) override { return inner_->gradient(x, g); }
  bool constraints(const double* x, double* g) override { return inner_->constraints(x, g); }
  int jacobian_nonzeros() const override { return inner_->jacobian_nonzeros(); }
  void jacobian_structure(int* r, int* c) const override { inner_->jacobian_structure(r, c); }
  bool jacobian(const double* x, double* v) override { return inner_->jacobian(x, v); }
  int hessian_nonzeros() const override { return inner_->hessian_nonzeros(); }
  void hessian_structure(int* r, int* c) const override { inner_->hessian_structure(r, c); }
  bool hessian(const double* x, double s, const double* l, double* v) override {
    return inner_->hessian(x, s, l, v);
  }

 private:
  std::unique_ptr<Nlp> inner_;
};

// The objective or the constraints cannot be evaluated beyond x0 = 0.5 (as a model hitting a
// NaN). MixedConstraintsNlp's optimum has x0 = 0.75, so every solve gets there.
class FailingNlp final : public ForwardingNlp {
 public:
  FailingNlp(std::unique_ptr<Nlp> inner, bool in_objective)
      : ForwardingNlp(std::move(inner)), in_objective_(in_objective) {}
  bool objective(const double* x, double* f) override {
    if (in_objective_ && x[0] > 0.5) return false;
    return ForwardingNlp::objective(x, f);
  }
  bool constraints(const double* x, double* g) override {
    if (!in_objective_ && x[0] > 0.5) return false;
    return ForwardingNlp::constraints(x, g);
  }
  std::string failure_message() const override {
    return in_objective_ ? "objective model blew up" : "constraint model blew up";
  }

 private:
  bool in_objective_;
};

// Every objective evaluation takes 5 ms, so a time limit falls in the middle of a solve.
class SlowNlp final : public ForwardingNlp {
 public:
  using ForwardingNlp::ForwardingNlp;
  bool objective(const double* x, double* f) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return ForwardingNlp::objective(x, f);
  }
};

class NloptBackendTest : public ::testing::Test {
 protected:
  void SetUp() override { backend_ = host_.make_backend("nlopt", Config::map()); }
  std::string validate(const std::string& yaml) {
    std::string why;
    return backend_->validate(with_backend_options(yaml), &why) ? "" : why;
  }
  SolverSummary solve(Nlp& nlp, const SolverOptions& o, NlpSolution* sol = nullptr) {
    NlpSolution local;
    return backend_->solve(nlp, o, sol != nullptr ? sol : &local);
  }
  PluginHost host_;
  std::shared_ptr<NlpBackend> backend_;
};

TEST_F(NloptBackendTest, IsRegisteredWithNloptsVersion) {
  EXPECT_EQ(backend_->name(), "nlopt");
  bool found = false;
  for (const PluginInfo& p : host_.list()) {
    if (p.kind != "backend" || p.name != "nlopt") continue;
    found = true;
    EXPECT_EQ(p.version.compare(0, 2, "2."), 0) << p.version;
    EXPECT_TRUE(contains(p.description, "SLSQP")) << p.description;
    EXPECT_TRUE(contains(p.description, "AUGLAG")) << p.description;
  }
  EXPECT_TRUE(found);
}

TEST_F(NloptBackendTest, AcceptsEveryOption) {
  EXPECT_EQ(validate("{algorithm: auglag, local_algorithm: mma, slsqp_max_variables: 50, "
                     "xtol_rel: 1e-6, ftol_rel: 1e-7, ftol_abs: 1e-9}"),
            "");
  EXPECT_EQ(validate("{algorithm: slsqp}"), "");
  EXPECT_EQ(validate("{}"), "");
}

TEST_F(NloptBackendTest, RefusesUnknownOptionsWithASuggestion) {
  const std::string e = validate("{algoritm: slsqp}");
  EXPECT_TRUE(contains(e, "unknown NLopt option 'algoritm'")) << e;
  EXPECT_TRUE(contains(e, "did you mean 'algorithm'")) << e;
  EXPECT_TRUE(contains(e, "opts.yaml:1:")) << e;
}

TEST_F(NloptBackendTest, RefusesBadValues) {
  const std::string alg = validate("{algorithm: cobyla}");
  EXPECT_TRUE(contains(alg, "valid: auto, slsqp, auglag")) << alg;
  const std::string local = validate("{local_algorithm: lbgfs}");
  EXPECT_TRUE(contains(local, "did you mean 'lbfgs'")) << local;
  EXPECT_TRUE(contains(validate("{xtol_rel: -1}"), "must be > 0")) << validate("{xtol_rel: -1}");
  EXPECT_TRUE(contains(validate("{ftol_abs: 0}"), "must be > 0"));
  EXPECT_TRUE(contains(validate("{ftol_rel: small}"), "expected a number"));
  EXPECT_TRUE(contains(validate("{slsqp_max_variables: many}"), "expected an integer"));
  EXPECT_TRUE(contains(validate("{slsqp_max_variables: 0}"), "must be >= 1"));
}

TEST_F(NloptBackendTest, RefusesBadGenericOptions) {
  SolverOptions o;
  o.tolerance = -1;
  std::string why;
  EXPECT_FALSE(backend_->validate(o, &why));
  EXPECT_TRUE(contains(why, "tolerance")) << why;
}

TEST_F(NloptBackendTest, SolveRefusesWhatValidateRefuses) {
  testing::KnownProblem kp = testing::Hs071();
  const SolverOptions o = with_backend_options("{algoritm: slsqp}");
  std::string why;
  ASSERT_FALSE(backend_->validate(o, &why));
  const SolverSummary s = solve(*kp.nlp, o);
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem);
  EXPECT_EQ(s.message, why);
  EXPECT_EQ(s.iterations, 0);
  EXPECT_EQ(s.backend, "nlopt");
}

TEST_F(NloptBackendTest, SlsqpIsRefusedAboveItsSizeLimit) {
  testing::KnownProblem kp = testing::Hs071();
  const SolverSummary s =
      solve(*kp.nlp, with_backend_options("{algorithm: slsqp, slsqp_max_variables: 3}"));
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem);
  EXPECT_TRUE(contains(s.message, "4 variables")) << s.message;
  EXPECT_TRUE(contains(s.message, "slsqp_max_variables = 3")) << s.message;
  EXPECT_TRUE(contains(s.message, "algorithm: auglag")) << s.message;
  EXPECT_TRUE(contains(s.message, "ipopt")) << s.message;
  EXPECT_EQ(s.iterations, 0);
}

TEST_F(NloptBackendTest, RefusesProblemsThatCannotBeSolved) {
  std::unique_ptr<Nlp> crossed = LinearEqualitiesNlp({0, 2}, {1, 1}, {{1, 1}});
  const SolverSummary s = solve(*crossed, SolverOptions{});
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem);
  EXPECT_TRUE(contains(s.message, "variable x[1] has lower bound 2")) << s.message;

  // Three equalities on two unknowns.
  std::unique_ptr<Nlp> over = LinearEqualitiesNlp({-kInfinity, -kInfinity}, {kInfinity, kInfinity},
                                                  {{1, 0}, {0, 1}, {1, 1}});
  const SolverSummary o = solve(*over, SolverOptions{});
  EXPECT_EQ(o.status, SolverStatus::kInvalidProblem);
  EXPECT_TRUE(contains(o.message, "3 equality constraints but 2 free variables")) << o.message;

  // A fixed variable leaves one unknown for one equality: x = (0, 1) exactly.
  std::unique_ptr<Nlp> pinned = LinearEqualitiesNlp({0, -kInfinity}, {0, kInfinity}, {{1, 1}});
  NlpSolution sol;
  const SolverSummary p = solve(*pinned, SolverOptions{}, &sol);
  ASSERT_EQ(p.status, SolverStatus::kSuccess) << p.message;
  EXPECT_EQ(sol.x[0], 0.0);
  EXPECT_NEAR(sol.x[1], 1.0, 1e-8);
}

TEST_F(NloptBackendTest, AutoPicksAuglagAboveTheSlsqpLimit) {
  testing::KnownProblem kp = testing::Hs071();
  const SolverSummary s = solve(*kp.nlp, with_backend_options("{slsqp_max_variables: 3}"));
  EXPECT_TRUE(contains(s.message, "AUGLAG")) << s.message;
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_NEAR(s.objective, kp.objective, 1e-6 * kp.objective);

  testing::KnownProblem small = testing::Hs071();
  EXPECT_TRUE(contains(solve(*small.nlp, SolverOptions{}).message, "SLSQP"));
}

TEST_F(NloptBackendTest, SlsqpFindsTheKnownMinimizers) {
  testing::KnownProblem lp = testing::LinearProgram();
  NlpSolution sol;
  SolverSummary s = solve(*lp.nlp, SolverOptions{}, &sol);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_NEAR(sol.x[0], 3.0, 1e-7);
  EXPECT_NEAR(sol.x[1], 1.0, 1e-7);

  testing::KnownProblem bls = testing::BoundedLeastSquares();
  s = solve(*bls.nlp, SolverOptions{}, &sol);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_NEAR(sol.x[0], 0.5, 1e-7);
  EXPECT_NEAR(sol.x[1], 0.25, 1e-6);
  EXPECT_NEAR(s.objective, bls.objective, 1e-8);
}

// Fixed variables, an equality, both sides of ranged rows and "no bound" at 1e20, for each
// algorithm.
TEST_F(NloptBackendTest, EveryAlgorithmMapsTheConstraintsRight) {
  for (const char* opts :
       {"{algorithm: slsqp}", "{algorithm: auglag}", "{algorithm: auglag, local_algorithm: mma}"}) {
    SCOPED_TRACE(opts);
    std::unique_ptr<Nlp> nlp = MixedConstraintsNlp();
    NlpSolution sol;
    const SolverSummary s = solve(*nlp, with_backend_options(opts), &sol);
    ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
    EXPECT_NEAR(s.objective, kMixedObjective, 1e-6 * kMixedObjective);
    EXPECT_LT(s.max_constraint_violation, 1e-6);
    ASSERT_EQ(sol.x.size(), 4u);
    EXPECT_EQ(sol.x[1], 0.0);
    EXPECT_NEAR(sol.x[0], 0.75, 1e-4);
    EXPECT_NEAR(sol.x[2], 2.25, 1e-4);
    EXPECT_NEAR(sol.x[3], 3.5, 1e-4);
  }
}

TEST_F(NloptBackendTest, AuglagWithLbfgsSolvesKnownProblems) {
  for (auto make : {testing::ConvexQp, testing::Hs071, testing::BoundedLeastSquares}) {
    testing::KnownProblem kp = make();
    SCOPED_TRACE(kp.name);
    const SolverSummary s = solve(*kp.nlp, with_backend_options("{algorithm: auglag}"));
    ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
    EXPECT_TRUE(contains(s.message, "AUGLAG")) << s.message;
    EXPECT_NEAR(s.objective, kp.objective, 1e-7 * std::max(1.0, std::fabs(kp.objective)));
    EXPECT_LT(s.max_constraint_violation, 1e-6);
  }
}

TEST_F(NloptBackendTest, AuglagWithMmaSolvesKnownProblems) {
  for (auto make : {testing::LinearProgram, testing::ConvexQp, testing::Hs071}) {
    testing::KnownProblem kp = make();
    SCOPED_TRACE(kp.name);
    const SolverSummary s =
        solve(*kp.nlp, with_backend_options("{algorithm: auglag, local_algorithm: mma}"));
    ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
    EXPECT_NEAR(s.objective, kp.objective, 1e-6 * std::max(1.0, std::fabs(kp.objective)));
    EXPECT_LT(s.max_constraint_violation, 1e-6);
  }
}

TEST_F(NloptBackendTest, InfeasibleAndUnboundedAreStatuses) {
  testing::KnownProblem inf = testing::InfeasibleProblem();
  const SolverSummary si = solve(*inf.nlp, SolverOptions{});
  EXPECT_EQ(si.status, SolverStatus::kInfeasible) << si.message;
  EXPECT_TRUE(contains(si.message, "may be infeasible")) << si.message;
  EXPECT_GT(si.max_constraint_violation, 1.0);

  for (const char* opts : {"{}", "{algorithm: auglag, local_algorithm: mma}"}) {
    SCOPED_TRACE(opts);
    testing::KnownProblem unb = testing::UnboundedProblem();
    const SolverSummary su = solve(*unb.nlp, with_backend_options(opts));
    EXPECT_EQ(su.status, SolverStatus::kUnbounded) << su.message;
    EXPECT_LT(su.objective, -1e20);
  }
}

TEST_F(NloptBackendTest, IterationLimitIsAStatus) {
  for (const char* opts : {"{algorithm: slsqp}", "{algorithm: auglag}"}) {
    SCOPED_TRACE(opts);
    testing::KnownProblem kp = testing::Hs071();
    SolverOptions o = with_backend_options(opts);
    o.max_iterations = 3;
    const SolverSummary s = solve(*kp.nlp, o);
    EXPECT_EQ(s.status, SolverStatus::kMaxIterations) << s.message;
    EXPECT_EQ(s.iterations, 3);
  }
  testing::KnownProblem kp = testing::Hs071();
  SolverOptions o;
  o.max_iterations = 0;
  NlpSolution sol;
  const SolverSummary s = solve(*kp.nlp, o, &sol);
  EXPECT_EQ(s.status, SolverStatus::kMaxIterations);
  EXPECT_EQ(s.iterations, 0);
  EXPECT_EQ(sol.x, (std::vector<double>{1, 5, 5, 1}));
}

TEST_F(NloptBackendTest, TimeLimitIsAStatus) {
  testing::KnownProblem kp = testing::Hs071();
  SolverOptions o;
  o.time_limit_s = 1e-9;
  EXPECT_EQ(solve(*kp.nlp, o).status, SolverStatus::kTimeLimit);

  // Mid-solve: two or three 5 ms evaluations fit; SLSQP needs 6 on hs071, AUGLAG dozens.
  for (const char* opts : {"{algorithm: slsqp}", "{algorithm: auglag}"}) {
    SCOPED_TRACE(opts);
    SlowNlp slow(testing::Hs071().nlp);
    o = with_backend_options(opts);
    o.time_limit_s = 0.012;
    const SolverSummary s = solve(slow, o);
    EXPECT_EQ(s.status, SolverStatus::kTimeLimit) << s.message;
    EXPECT_GT(s.iterations, 0);
    EXPECT_LT(s.wall_time_s, 0.5);
  }
}

TEST_F(NloptBackendTest, CallbackAndInterruptStopTheSolve) {
  for (const char* opts : {"{algorithm: slsqp}", "{algorithm: auglag}"}) {
    SCOPED_TRACE(opts);
    testing::KnownProblem kp = testing::Hs071();
    SolverOptions o = with_backend_options(opts);
    std::vector<IterationInfo> seen;
    o.on_iteration = [&](const IterationInfo& it) {
      seen.push_back(it);
      return seen.size() < 3;
    };
    const SolverSummary s = solve(*kp.nlp, o);
    EXPECT_EQ(s.status, SolverStatus::kInterrupted) << s.message;
    ASSERT_EQ(seen.size(), 3u);
    for (std::size_t k = 0; k < seen.size(); ++k) {
      if (k > 0) EXPECT_GT(seen[k].iteration, seen[k - 1].iteration);
      if (k > 0) EXPECT_GE(seen[k].elapsed_s, seen[k - 1].elapsed_s);
      EXPECT_LT(seen[k].iteration, s.iterations);
      EXPECT_TRUE(std::isfinite(seen[k].objective));
      EXPECT_GE(seen[k].primal_infeasibility, 0.0);
      EXPECT_TRUE(std::isnan(seen[k].dual_infeasibility));
      EXPECT_TRUE(std::isnan(seen[k].barrier_parameter));
      EXPECT_TRUE(std::isnan(seen[k].step_size));
    }
    // Both start with the gradient at (1, 5, 5, 1): f = 16, and x^T x = 52 misses 40 by 12.
    EXPECT_NEAR(seen[0].objective, 16.0, 1e-12);
    EXPECT_NEAR(seen[0].primal_infeasibility, 12.0, 1e-12);
  }

  std::atomic<bool> stop{true};
  SolverOptions o;
  o.interrupt = &stop;
  testing::KnownProblem kp = testing::Hs071();
  const SolverSummary s = solve(*kp.nlp, o);
  EXPECT_EQ(s.status, SolverStatus::kInterrupted);
  EXPECT_EQ(s.iterations, 0);
}

TEST_F(NloptBackendTest, FailedEvaluationIsAStatus) {
  for (const char* opts : {"{algorithm: slsqp}", "{algorithm: auglag}"}) {
    for (bool in_objective : {true, false}) {
      SCOPED_TRACE(std::string(opts) + (in_objective ? " objective" : " constraints"));
      FailingNlp nlp(MixedConstraintsNlp(), in_objective);
      NlpSolution sol;
      const SolverSummary s = solve(nlp, with_backend_options(opts), &sol);
      EXPECT_EQ(s.status, SolverStatus::kEvaluationError) << s.message;
      EXPECT_TRUE(contains(s.message, nlp.failure_message())) << s.message;
      ASSERT_EQ(sol.x.size(), 4u);  // the last good point, inside the evaluable region
      EXPECT_LE(sol.x[0], 0.5);
    }
  }
}

TEST_F(NloptBackendTest, SummaryAccountsForTime) {
  ProblemFile pf = load_problem_file(testing::SourcePath("examples/van_der_pol.yaml"), host_);
  const SolveResult r = solve_problem(pf.problem, *backend_, pf.solver);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  EXPECT_GT(r.summary.evaluation_time_s, 0.0);
  EXPECT_GT(r.summary.solver_time_s, 0.0);
  EXPECT_NEAR(r.summary.evaluation_time_s + r.summary.solver_time_s, r.summary.wall_time_s, 1e-9);
  EXPECT_LT(r.summary.max_constraint_violation, 1e-8);
  EXPECT_EQ(r.summary.n_variables, static_cast<int>(r.solution.x.size()));
  EXPECT_GT(r.summary.iterations, 0);
}

}  // namespace
}  // namespace galileo
