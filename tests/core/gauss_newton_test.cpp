// The Gauss-Newton Hessian: equal to the exact one where the residuals and constraints are
// linear, the same optimum as the exact Hessian where they are not, and refused for costs
// that are not sums of squares.
#include <gtest/gtest.h>

#include <random>

#include "galileo/core/gauss_newton.hpp"
#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

// Dense lower triangle of a triplet Hessian.
Eigen::MatrixXd dense(Nlp& nlp, const double* x, const std::vector<double>& lambda) {
  const int nnz = nlp.hessian_nonzeros(), n = nlp.num_variables();
  std::vector<int> r(nnz), c(nnz);
  std::vector<double> v(nnz);
  nlp.hessian_structure(r.data(), c.data());
  EXPECT_TRUE(nlp.hessian(x, 0.7, lambda.data(), v.data()));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < nnz; ++k) {
    EXPECT_GE(r[k], c[k]);
    H(r[k], c[k]) += v[k];
  }
  return H;
}

TEST(GaussNewton, EqualsTheExactHessianOnALinearQuadraticProblem) {
  PluginHost host;
  const ProblemFile pf =
      load_problem_file(testing::SourcePath("examples/lqr_fixed_end.yaml"), host);
  LgrTranscription nlp(pf.problem);
  GaussNewtonNlp gn(nlp);
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  std::vector<double> x(nlp.num_variables()), lambda(nlp.num_constraints());
  for (double& v : x) v = normal(rng);
  for (double& v : lambda) v = normal(rng);
  double mismatch = 1;
  ASSERT_TRUE(gn.objective_mismatch(x.data(), &mismatch));
  EXPECT_LT(mismatch, 1e-14);
  const Eigen::MatrixXd exact = dense(nlp, x.data(), lambda), approx = dense(gn, x.data(), lambda);
  EXPECT_GT(exact.norm(), 0.1);  // not trivially zero
  EXPECT_LT((exact - approx).norm(), 1e-12 * exact.norm());
}

// An MPC's next cycle: the residual structure of an earlier Gauss-Newton NLP of the same
// shape is reused and gives the matrix a fresh one gives; another shape is built anew.
TEST(GaussNewton, ReusesTheStructureOfAnEarlierNlpOfTheSameShape) {
  PluginHost host;
  std::string text = testing::ReadFile(testing::SourcePath("examples/lqr_fixed_end.yaml"));
  const auto load = [&](const std::string& from, const std::string& to) {
    return testing::LoadProblem(testing::Replaced(text, from, to), host);
  };
  const ProblemFile first = testing::LoadProblem(text, host);
  LgrTranscription first_nlp(first.problem);
  const GaussNewtonNlp like(first_nlp);
  const ProblemFile same = load("state_weights: [1]", "state_weights: [3]");
  LgrTranscription nlp(same.problem);
  GaussNewtonNlp reused(nlp, &like), fresh(nlp);
  EXPECT_TRUE(reused.reused_structure());
  EXPECT_FALSE(fresh.reused_structure());
  std::vector<double> x(nlp.num_variables()), lambda(nlp.num_constraints(), 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::cos(static_cast<double>(i));
  const Eigen::MatrixXd a = dense(reused, x.data(), lambda), b = dense(fresh, x.data(), lambda);
  EXPECT_GT(b.norm(), 0.1);
  EXPECT_EQ((a - b).norm(), 0.0);
  // Compared, the structure is reused, but the inner NLPs' ids differ: so does its own.
  EXPECT_NE(reused.structure_id(), like.structure_id());
  // Over a transcription that reused first_nlp's sparsity the ids tell, and agree.
  LgrTranscription nlp_like(same.problem, &first_nlp);
  GaussNewtonNlp by_id(nlp_like, &like);
  EXPECT_TRUE(by_id.reused_structure());
  EXPECT_NE(like.structure_id(), 0u);
  EXPECT_EQ(by_id.structure_id(), like.structure_id());
  EXPECT_EQ((dense(by_id, x.data(), lambda) - b).norm(), 0.0);

  const ProblemFile other = load("segments: 1", "segments: 2");
  LgrTranscription other_nlp(other.problem);
  GaussNewtonNlp built(other_nlp, &like), alone(other_nlp);
  EXPECT_FALSE(built.reused_structure());
  EXPECT_NE(built.structure_id(), like.structure_id());
  std::vector<double> y(other_nlp.num_variables(), 0.5), mu(other_nlp.num_constraints(), 0.0);
  EXPECT_EQ((dense(built, y.data(), mu) - dense(alone, y.data(), mu)).norm(), 0.0);
}

TEST(GaussNewton, ReachesTheExactHessiansOptimumOnANonlinearProblem) {
  // Hypersensitive problem: x' = -x^3 + u, J* = 1.3308069049 (Rao and Mease
  // 2000; closed form from both boundary layers' value functions).
  PluginHost host;
  ProblemFile pf = load_problem_file(testing::SourcePath("examples/hypersensitive.yaml"), host);
  auto ipopt = host.make_backend("ipopt", Config::map());
  const SolveResult exact = solve_problem(pf.problem, *ipopt, pf.solver, 1);
  ASSERT_EQ(exact.summary.status, SolverStatus::kSuccess);
  for (HessianStrategy h : {HessianStrategy::kGaussNewton, HessianStrategy::kLimitedMemory}) {
    SolverOptions o = pf.solver;
    o.hessian = h;
    o.tolerance = 1e-8;
    const SolveResult r = solve_problem(pf.problem, *ipopt, o, 1);
    ASSERT_TRUE(r.summary.converged()) << to_string(h) << ": " << r.summary.message;
    EXPECT_NEAR(r.summary.objective, exact.summary.objective, 1e-6) << to_string(h);
    EXPECT_NEAR(r.summary.objective, 1.3308069049, 2e-6) << to_string(h);
  }
}

TEST(GaussNewton, IsRefusedForCostsThatAreNotSumsOfSquares) {
  PluginHost host;
  ProblemFile pf = load_problem_file(testing::SourcePath("examples/brachistochrone.yaml"), host);
  auto ipopt = host.make_backend("ipopt", Config::map());
  pf.solver.hessian = HessianStrategy::kGaussNewton;
  try {
    solve_problem(pf.problem, *ipopt, pf.solver, 1);
    FAIL() << "a minimum-time problem was solved with a Gauss-Newton Hessian";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sum of squares"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("duration at "), std::string::npos)
        << "the term is not named: " << e.what();
  }
  // A linear cost that vanishes at the guess (x = 0 throughout) is still no sum of squares.
  ProblemFile linear = testing::LoadProblem(
      "solver: {hessian: gauss-newton}\n"
      "phases: [{name: p, dynamics: integrator, segments: 1, degree: 2, duration: 1, "
      "initial_state: [0],"
      " running_cost: [{type: quadratic, control_weights: [1]}, {type: linear, state_coefficients: "
      "[1]}]}]\n",
      host);
  try {
    solve_problem(linear.problem, *ipopt, linear.solver, 1);
    FAIL() << "a linear cost was solved with a Gauss-Newton Hessian";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("linear at "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("phase 'p'"), std::string::npos) << e.what();
  }
}

TEST(GaussNewton, IsReadFromTheProblemFileAndCheckedThere) {
  PluginHost host;
  const std::string phase =
      "phases: [{name: p, dynamics: integrator, segments: 1, degree: 2, duration: 1,"
      " initial_state: [1], running_cost: {type: quadratic, state_weights: [1]}}]\n";
  EXPECT_EQ(testing::LoadProblem("solver: {hessian: gauss-newton}\n" + phase, host).solver.hessian,
            HessianStrategy::kGaussNewton);
  try {
    testing::LoadProblem("solver: {hessian: gauss_newton}\n" + phase, host);
    FAIL() << "an unknown Hessian strategy was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'gauss-newton'"), std::string::npos)
        << e.what();
  }
}

TEST(GaussNewton, BackendsWithTheirOwnCurvatureRefuseTheOtherStrategies) {
  PluginHost host;
  int checked = 0;
  for (const std::string& name : host.available(PluginKind::kBackend)) {
    auto backend = host.make_backend(name, Config::map());
    for (HessianStrategy h : {HessianStrategy::kGaussNewton, HessianStrategy::kLimitedMemory}) {
      SolverOptions o;
      o.hessian = h;
      std::string why;
      const bool ok = backend->validate(o, &why);
      // Ipopt has both; ocp_sqp takes the Gauss-Newton matrix as its Hessian, the others
      // build their own curvature.
      const bool accepts =
          name == "ipopt" || (name == "ocp_sqp" && h == HessianStrategy::kGaussNewton);
      EXPECT_EQ(ok, accepts) << name << ", " << to_string(h) << ": " << why;
      if (!ok) EXPECT_NE(why.find(to_string(h)), std::string::npos) << why;
    }
    ++checked;
  }
  EXPECT_GE(checked, 1);
}

}  // namespace
}  // namespace galileo
