// NlpBackendBase: what every backend gets from it, checked on a toy backend whose do_solve
// does what each test tells it to.
#include "galileo/core/backend_base.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>

#include "galileo/core/error.hpp"
#include "testing/test_nlps.hpp"

namespace galileo {
namespace {

// Options: `step` (a number >= 0); anything else is refused, as a real backend does.
class ToyBackend final : public NlpBackendBase {
 public:
  ToyBackend() : NlpBackendBase("toy") {}
  std::function<void(TimedNlp&, const SolverOptions&, BackendRun*)> body;
  double seen_step = kNaN;
  int runs = 0;

 protected:
  bool check_options(const SolverOptions& options, std::string* error) const override {
    try {
      const Config& bo = options.backend_options;
      for (const std::string& key : bo.keys())
        if (key != "step") bo.find(key)->fail("unknown toy option '" + key + "'");
      if (const Config* s = bo.find("step"); s != nullptr && s->as_double() < 0)
        s->fail("step must be >= 0");
    } catch (const Error& e) {
      *error = e.what();
      return false;
    }
    return true;
  }
  void do_solve(TimedNlp& nlp, const SolverOptions& options, Clock::time_point,
                BackendRun* run) override {
    ++runs;
    const Config* s = options.backend_options.find("step");
    seen_step = s != nullptr ? s->as_double() : kNaN;
    if (body) body(nlp, options, run);
  }
};

std::shared_ptr<ToyBackend> make_toy(const std::string& params_yaml) {
  const Config params = Config::from_yaml_string(params_yaml, "problem.yaml");
  return std::static_pointer_cast<ToyBackend>(make_backend<ToyBackend>(params));
}

// The toy's "solver": one evaluation at the start point, reported as converged.
void stay_at_start(TimedNlp& nlp, const SolverOptions&, BackendRun* run) {
  run->solution.x.resize(nlp.num_variables());
  nlp.initial_point(run->solution.x.data());
  double f = 0;
  ASSERT_TRUE(nlp.objective(run->solution.x.data(), &f));
  run->status = SolverStatus::kSuccess;
  run->message = "stayed";
  run->iterations = 1;
}

TEST(NlpBackendBase, ParametersAreDefaultOptionsThatASolveOverrides) {
  testing::KnownProblem qp = testing::ConvexQp();
  auto toy = make_toy("{type: toy, step: 2}");
  toy->body = stay_at_start;
  SolverOptions o;
  EXPECT_TRUE(toy->solve(*qp.nlp, o, nullptr).converged());
  EXPECT_EQ(toy->seen_step, 2.0);
  o.backend_options = Config::from_yaml_string("{step: 3}");
  EXPECT_TRUE(toy->solve(*qp.nlp, o, nullptr).converged());
  EXPECT_EQ(toy->seen_step, 3.0);
  EXPECT_TRUE(make_toy("{type: toy}")->validate(SolverOptions(), nullptr));
}

TEST(NlpBackendBase, ABadParameterIsAnErrorAtItsPlaceInTheFile) {
  try {
    make_toy("{type: toy,\n  stp: 2}");
    FAIL() << "a misspelled parameter was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("problem.yaml:2:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown toy option 'stp'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(make_toy("{type: toy, step: -1}"), Error);
}

TEST(NlpBackendBase, RefusedOptionsAreAStatusAndTheSolverDoesNotRun) {
  testing::KnownProblem qp = testing::ConvexQp();
  auto toy = make_toy("{}");
  SolverOptions o;
  o.backend_options = Config::from_yaml_string("{step: -1}");
  std::string why;
  EXPECT_FALSE(toy->validate(o, &why));
  EXPECT_NE(why.find("step must be >= 0"), std::string::npos) << why;
  const SolverSummary s = toy->solve(*qp.nlp, o, nullptr);
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem);
  EXPECT_EQ(s.message, why);
  EXPECT_EQ(s.n_variables, qp.nlp->num_variables());
  EXPECT_EQ(s.backend, "toy");
  SolverOptions generic;
  generic.tolerance = -1;
  EXPECT_EQ(toy->solve(*qp.nlp, generic, nullptr).status, SolverStatus::kInvalidProblem);
  EXPECT_EQ(toy->runs, 0);
}

TEST(NlpBackendBase, ExceptionsFromTheSolverAreStatuses) {
  testing::KnownProblem qp = testing::ConvexQp();
  auto toy = make_toy("{}");
  toy->body = [](TimedNlp&, const SolverOptions&, BackendRun*) {
    throw Error("a refused structure");
  };
  SolverSummary s = toy->solve(*qp.nlp, SolverOptions(), nullptr);
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem);
  EXPECT_EQ(s.message, "a refused structure");
  toy->body = [](TimedNlp&, const SolverOptions&, BackendRun*) {
    throw std::runtime_error("lost");
  };
  s = toy->solve(*qp.nlp, SolverOptions(), nullptr);
  EXPECT_EQ(s.status, SolverStatus::kFailure);
  EXPECT_NE(s.message.find("toy failed: lost"), std::string::npos) << s.message;
  toy->body = [](TimedNlp&, const SolverOptions&, BackendRun*) { throw 42; };
  s = toy->solve(*qp.nlp, SolverOptions(), nullptr);
  EXPECT_EQ(s.status, SolverStatus::kFailure);
  EXPECT_TRUE(std::isnan(s.objective));
}

TEST(NlpBackendBase, FillsTheFinalPointsObjectiveViolationAndTimes) {
  testing::KnownProblem qp = testing::ConvexQp();
  Nlp& nlp = *qp.nlp;
  std::vector<double> x0(nlp.num_variables());
  nlp.initial_point(x0.data());
  double f0 = 0;
  ASSERT_TRUE(nlp.objective(x0.data(), &f0));
  auto toy = make_toy("{}");
  toy->body = stay_at_start;
  NlpSolution sol;
  const SolverSummary s = toy->solve(nlp, SolverOptions(), &sol);
  EXPECT_EQ(s.objective, f0);
  EXPECT_EQ(s.max_constraint_violation, max_constraint_violation(nlp, x0.data()));
  EXPECT_EQ(sol.x, x0);
  EXPECT_EQ(s.iterations, 1);
  EXPECT_EQ(s.message, "stayed");
  EXPECT_GT(s.evaluation_time_s, 0.0);
  EXPECT_LE(s.evaluation_time_s, s.wall_time_s);
  EXPECT_NEAR(s.evaluation_time_s + s.solver_time_s, s.wall_time_s, 1e-12);

  // What the solver says it evaluated at its final point is kept, not evaluated again.
  toy->body = [](TimedNlp& n, const SolverOptions& o, BackendRun* run) {
    stay_at_start(n, o, run);
    run->objective = 7.0;
    run->max_constraint_violation = 0.5;
  };
  const SolverSummary own = toy->solve(nlp, SolverOptions(), nullptr);
  EXPECT_EQ(own.objective, 7.0);
  EXPECT_EQ(own.max_constraint_violation, 0.5);
}

// An NLP whose every evaluation fails, saying where.
class FailingNlp final : public ForwardingNlp {
 public:
  using ForwardingNlp::ForwardingNlp;
  bool objective(const double*, double*) override { return false; }
  std::string failure_message() const override { return "phase 0, segment 1, point 2: NaN"; }
};

// An NLP whose objective throws (a model's bug), as a plugin's may.
class ThrowingNlp final : public ForwardingNlp {
 public:
  using ForwardingNlp::ForwardingNlp;
  bool objective(const double*, double*) override { throw std::runtime_error("model bug"); }
};

TEST(NlpBackendBase, AFinalPointWhereTheModelThrowsIsReportedNotThrown) {
  testing::KnownProblem qp = testing::ConvexQp();
  ThrowingNlp throwing(*qp.nlp);
  auto toy = make_toy("{}");
  toy->body = [](TimedNlp& nlp, const SolverOptions&, BackendRun* run) {
    run->solution.x.resize(nlp.num_variables());
    nlp.initial_point(run->solution.x.data());
    run->status = SolverStatus::kEvaluationError;
    run->message = "the objective threw";
  };
  SolverSummary s;
  ASSERT_NO_THROW(s = toy->solve(throwing, SolverOptions(), nullptr));
  EXPECT_EQ(s.status, SolverStatus::kEvaluationError);
  EXPECT_TRUE(std::isnan(s.objective));
}

TEST(NlpBackendBase, AnEvaluationFailureNamesItsPlaceOnce) {
  testing::KnownProblem qp = testing::ConvexQp();
  FailingNlp failing(*qp.nlp);
  auto toy = make_toy("{}");
  toy->body = [](TimedNlp& nlp, const SolverOptions&, BackendRun* run) {
    double f = 0;
    EXPECT_FALSE(nlp.objective(nullptr, &f));
    run->status = SolverStatus::kEvaluationError;
    run->message = "the objective failed";
  };
  SolverSummary s = toy->solve(failing, SolverOptions(), nullptr);
  EXPECT_EQ(s.status, SolverStatus::kEvaluationError);
  EXPECT_EQ(s.message, "the objective failed: phase 0, segment 1, point 2: NaN");
  toy->body = [](TimedNlp& nlp, const SolverOptions&, BackendRun* run) {
    run->status = SolverStatus::kEvaluationError;
    run->message = "failed at " + nlp.failure_message();
  };
  s = toy->solve(failing, SolverOptions(), nullptr);
  EXPECT_EQ(s.message, "failed at phase 0, segment 1, point 2: NaN");
}

}  // namespace
}  // namespace galileo
