// Once the structure has been analysed, nothing allocates inside an iteration. The
// Riccati recursion, whole interior-point solves after the first, the condensing and
// expansion after the first, and the SQP backend's iterations after its first run here with
// allocation forbidden. This executable compiles the backend's sources itself, with
// EIGEN_RUNTIME_NO_MALLOC, so that Eigen's heap check fires inside them (an assertion: NDEBUG
// is off here), and it replaces operator new to count what the standard library allocates
// (std::vector, std::string, streams).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "galileo/core/gauss_newton.hpp"
#include "galileo/core/plugin_registry.hpp"
#include "galileo/core/transcription.hpp"
#include "galileo/qp/fixed_variables.hpp"
#include "galileo/qp/ocp_ipm.hpp"
#include "backends/qp/ocp_qp_fixtures.hpp"
#include "galileo/qp/riccati.hpp"
#include "galileo/qp/stage_condenser.hpp"
#include "testing/testing.hpp"
#include "galileo/core/constants.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "no_allocation_test must be compiled with EIGEN_RUNTIME_NO_MALLOC (tests/CMakeLists.txt)"
#endif
#ifdef NDEBUG
#error "no_allocation_test needs assertions: Eigen's heap check is one"
#endif

namespace {

thread_local bool t_counting = false;  // in a guarded region, outside the Nlp's evaluations
thread_local long t_news = 0;
const char* volatile g_region = nullptr;

// Eigen's check aborts; say in which region first.
extern "C" void name_the_region(int) {
  if (const char* r = g_region) std::fprintf(stderr, "\nheap allocation inside: %s\n", r);
}
const bool kHandlerInstalled = std::signal(SIGABRT, name_the_region) != SIG_ERR;

}  // namespace

void* operator new(std::size_t n) {
  if (t_counting) ++t_news;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

// GALILEO_PLUGIN's registration function in ocp_sqp_backend.cpp, compiled into this test:
// what PluginHost finds in the plugin library.
extern "C" const void* galileo_register_plugins;

namespace galileo::qp {
namespace {

// Between its construction and stop(), Eigen's heap allocations abort and operator new is
// counted.
class Forbidden {
 public:
  explicit Forbidden(const char* region) {
    EXPECT_TRUE(kHandlerInstalled);
    g_region = region;
    t_news = 0;
    Eigen::internal::set_is_malloc_allowed(false);
    t_counting = true;
  }
  ~Forbidden() {
    if (g_region != nullptr) stop();
  }
  /// The number of operator new calls in the region.
  long stop() {
    t_counting = false;
    Eigen::internal::set_is_malloc_allowed(true);
    g_region = nullptr;
    return t_news;
  }
};

// The Nlp's evaluations are the transcription's (core's) business, not the backend's: they
// run with allocation allowed, and the region goes on after them.
class Unguarded {
 public:
  Unguarded() : was_(t_counting) {
    if (was_) {
      t_counting = false;
      Eigen::internal::set_is_malloc_allowed(true);
    }
  }
  ~Unguarded() {
    if (was_) {
      Eigen::internal::set_is_malloc_allowed(false);
      t_counting = true;
    }
  }

 private:
  bool was_;
};

class UnguardedNlp final : public ForwardingNlp {
 public:
  using ForwardingNlp::ForwardingNlp;
  bool objective(const double* x, double* f) override {
    Unguarded u;
    return ForwardingNlp::objective(x, f);
  }
  bool gradient(const double* x, double* g) override {
    Unguarded u;
    return ForwardingNlp::gradient(x, g);
  }
  bool constraints(const double* x, double* g) override {
    Unguarded u;
    return ForwardingNlp::constraints(x, g);
  }
  bool jacobian(const double* x, double* v) override {
    Unguarded u;
    return ForwardingNlp::jacobian(x, v);
  }
  bool hessian(const double* x, double s, const double* l, double* v) override {
    if (before_hessian) before_hessian();
    Unguarded u;
    return ForwardingNlp::hessian(x, s, l, v);
  }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    if (before_bounds) before_bounds();
    ForwardingNlp::bounds(xl, xu, gl, gu);
  }
  std::function<void()> before_hessian, before_bounds;
};

// Stage 2's second control enters nothing: its Riccati pivot is zero.
void idle_control(OcpQp* qp) {
  OcpQpStage& s = qp->stages[2];
  s.R.row(1).setZero();
  s.R.col(1).setZero();
  s.S.row(1).setZero();
  s.B.col(1).setZero();
  s.r[1] = 0.0;
}

OcpQp random_lq(std::mt19937& rng, bool eliminate_x0, int ng_max) {
  testing::Sizes z;
  z.N = 8;
  z.nx_min = 2;
  z.nu_min = 2;
  z.eliminate_x0 = eliminate_x0;
  z.ng_max = ng_max;
  return testing::random_lq(rng, z);
}

double dynamics_residual(const OcpQp& qp, const OcpQpSolution& s) {
  double r = 0.0;
  for (int k = 0; k < qp.horizon(); ++k) {
    const OcpQpStage& q = qp.stages[k];
    r = std::max(r, (q.A * s.x[k] + q.B * s.u[k] + q.b - s.x[k + 1]).lpNorm<Eigen::Infinity>());
  }
  return r;
}

// The check is live: a std::vector counts, and an Eigen temporary inside the backend's
// sources (objective() evaluates its products into temporaries) aborts.
TEST(NoAllocationDeathTest, TheCheckCatchesAllocations) {
  Forbidden f("a vector");
  std::vector<int> v(3);
  EXPECT_EQ(f.stop(), 1);
  std::mt19937 rng(2);
  const OcpQp qp = random_lq(rng, false, 0);
  OcpQpSolution s;
  s.resize(qp);
  EXPECT_DEATH(
      {
        Forbidden g("objective()");
        std::printf("%g\n", objective(qp, s));
      },
      "heap allocation is forbidden");
}

TEST(NoAllocation, InTheRiccatiFactorizationAndSolve) {
  std::mt19937 rng(11);
  for (bool eliminate_x0 : {false, true}) {
    SCOPED_TRACE(eliminate_x0 ? "x0 eliminated" : "x0 free");
    OcpQp qp = random_lq(rng, eliminate_x0, 0);
    const std::vector<Eigen::MatrixXd> H = testing::hessians(qp);
    std::vector<Eigen::VectorXd> g, b;
    for (const OcpQpStage& s : qp.stages) {
      g.emplace_back(s.nu() + s.nx());
      g.back() << s.r, s.q;
      b.push_back(s.b);
    }
    Riccati riccati(qp);
    OcpQpSolution sol;
    sol.resize(qp);
    Riccati::Summary sum;
    sum.message.reserve(Riccati::kMessageCapacity);
    Forbidden f("Riccati::factorize and solve");
    for (int repeat = 0; repeat < 2; ++repeat) {
      riccati.factorize(qp, H, &sum);
      riccati.solve(qp, g, b, &sol);
    }
    const Riccati::Summary by_value = riccati.factorize(qp, H);  // no message when it works
    EXPECT_EQ(f.stop(), 0);
    EXPECT_EQ(sum.status, Riccati::Status::kOk) << sum.message;
    EXPECT_EQ(by_value.status, Riccati::Status::kOk);
    EXPECT_LT(dynamics_residual(qp, sol), 1e-10);
  }
  // A failed pivot: the regularized attempts and their message, in the room reserved for it.
  OcpQp qp = random_lq(rng, false, 0);
  idle_control(&qp);
  const std::vector<Eigen::MatrixXd> H = testing::hessians(qp);
  Riccati riccati(qp);
  Riccati::Summary sum;
  sum.message.reserve(Riccati::kMessageCapacity);
  Forbidden f("Riccati::factorize, regularized");
  riccati.factorize(qp, H, &sum);
  EXPECT_EQ(f.stop(), 0);
  EXPECT_EQ(sum.status, Riccati::Status::kRegularized) << sum.message;
  EXPECT_NE(sum.message.find("regularization"), std::string::npos) << sum.message;
}

// A stage QP with bounds and rows around a feasible trajectory, some sides tight, x0 fixed.
OcpQp constrained_qp(std::mt19937& rng) {
  OcpQp qp = random_lq(rng, false, 3);
  std::uniform_real_distribution<double> unif(0, 1);
  Eigen::VectorXd x = testing::random_matrix(rng, qp.stages[0].nx(), 1);
  qp.stages[0].lbx = qp.stages[0].ubx = x;
  auto around = [&](const Eigen::VectorXd& v, Eigen::VectorXd* lo, Eigen::VectorXd* hi) {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      const double kind = unif(rng);
      (*lo)[i] = kind < 0.3 ? -kInfinity : v[i] - (kind < 0.45 ? 0.0 : unif(rng));
      (*hi)[i] = kind > 0.8 ? kInfinity : v[i] + (kind > 0.65 ? 0.0 : unif(rng));
    }
  };
  for (int k = 0; k <= qp.horizon(); ++k) {
    OcpQpStage& s = qp.stages[k];
    const Eigen::VectorXd u = testing::random_matrix(rng, s.nu(), 1);
    around(u, &s.lbu, &s.ubu);
    if (k > 0) around(x, &s.lbx, &s.ubx);
    around(s.C * x + s.D * u, &s.lg, &s.ug);
    if (k < qp.horizon()) x = s.A * x + s.B * u + s.b;
  }
  return qp;
}

// Every number of two solutions, exactly.
bool identical(const OcpQpSolution& a, const OcpQpSolution& b) {
  for (std::size_t k = 0; k < a.u.size(); ++k)
    if (a.u[k] != b.u[k] || a.x[k] != b.x[k] || a.pi[k] != b.pi[k] || a.lam_u[k] != b.lam_u[k] ||
        a.lam_x[k] != b.lam_x[k] || a.lam_g[k] != b.lam_g[k])
      return false;
  return true;
}

TEST(NoAllocation, InInteriorPointSolvesAfterTheFirst) {
  std::mt19937 rng(5);
  struct Case {
    const char* name;
    OcpQp qp;
    OcpIpm::Status expected;
  };
  std::vector<Case> cases;
  for (int i = 0; i < 3; ++i)
    cases.push_back({"bounds and rows", constrained_qp(rng), OcpIpm::Status::kSolved});
  cases.push_back({"unconstrained", random_lq(rng, false, 0), OcpIpm::Status::kSolved});
  OcpQp infeasible = constrained_qp(rng);
  for (OcpQpStage& s : infeasible.stages) {
    if (s.ng() == 0 || s.nu() == 0) continue;
    // A control both in [1, 2] (its bounds) and in [-2, -1] (a row).
    s.lbu[0] = 1.0;
    s.ubu[0] = 2.0;
    s.C.row(0).setZero();
    s.D.row(0).setZero();
    s.D(0, 0) = 1.0;
    s.lg[0] = -2.0;
    s.ug[0] = -1.0;
    break;
  }
  cases.push_back({"infeasible", infeasible, OcpIpm::Status::kInfeasible});
  OcpQp regularized = random_lq(rng, false, 0);
  idle_control(&regularized);
  cases.push_back({"regularized recursion", regularized, OcpIpm::Status::kSolved});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    OcpIpm::Options o;
    o.tol_stationarity = o.tol_feasibility = o.tol_complementarity = 1e-10;
    OcpIpm ipm(c.qp, o);
    OcpQpSolution first, z;
    OcpIpm::Summary sum;
    sum.message.reserve(OcpIpm::kMessageCapacity);
    ipm.solve(c.qp, &first, &sum);  // sizes the solution
    const OcpIpm::Summary first_sum = sum;
    z = first;
    Forbidden f("OcpIpm::solve");
    ipm.solve(c.qp, &z, &sum);
    EXPECT_EQ(f.stop(), 0);
    EXPECT_EQ(sum.status, c.expected) << sum.message;
    EXPECT_GT(sum.iterations, 0);
    // The same cold start, the same numbers: nothing carried over from the first solve.
    EXPECT_EQ(sum.iterations, first_sum.iterations);
    EXPECT_EQ(sum.message, first_sum.message);
    EXPECT_TRUE(identical(z, first));
  }
}

// The elimination of fixed variables as an MPC's horizon moves along its contacts: which
// controls are fixed changes, their number does not. After the first QP of that many, the
// pattern's update, the reduction, the warm start's restriction, the solve and the expansion
// allocate nothing.
TEST(NoAllocation, InTheEliminationAsItsPatternMoves) {
  std::mt19937 rng(9);
  const OcpQp base = random_lq(rng, false, 0);
  auto fixing = [&](int which) {
    OcpQp qp = base;
    qp.stages[0].lbx = qp.stages[0].ubx = Eigen::VectorXd::Constant(qp.stages[0].nx(), 0.2);
    for (OcpQpStage& st : qp.stages)
      if (st.nu() >= 2) st.lbu[which] = st.ubu[which] = 0.1 * (which + 1);
    return qp;
  };
  const OcpQp a = fixing(0), b = fixing(1);
  FixedVariables elim(a);
  elim.reduce(a);
  OcpIpm::Options o;
  o.warm_start = true;
  OcpIpm ipm(elim.reduced(), o);
  OcpQpSolution reduced, full;
  OcpIpm::Summary sum;
  sum.message.reserve(OcpIpm::kMessageCapacity);
  ipm.solve(elim.reduced(), &reduced, &sum);
  ASSERT_EQ(sum.status, OcpIpm::Status::kSolved) << sum.message;
  elim.expand(a, reduced, &full);
  for (const OcpQp* qp : {&b, &a, &b}) {
    Forbidden f("the elimination");
    ASSERT_FALSE(elim.matches(*qp));
    ASSERT_TRUE(elim.update_pattern(*qp));
    elim.reduce(*qp);
    elim.restrict(full, &reduced);
    ipm.solve(elim.reduced(), &reduced, &sum);
    elim.expand(*qp, reduced, &full);
    EXPECT_EQ(f.stop(), 0);
    EXPECT_EQ(sum.status, OcpIpm::Status::kSolved) << sum.message;
    for (int k = 0; k <= qp->horizon(); ++k)
      for (int i = 0; i < qp->stages[k].nu(); ++i)
        if (qp->stages[k].lbu[i] == qp->stages[k].ubu[i])
          EXPECT_EQ(full.u[k][i], qp->stages[k].lbu[i]);
  }
}

TEST(NoAllocation, InTheCondensingAndExpansionAfterTheFirst) {
  PluginHost host;
  ProblemFile pf = ::galileo::testing::LoadProblem(testing::kTwoPhases, host);
  LgrTranscription nlp(pf.problem);
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  testing::Linearization lin;
  ASSERT_TRUE(testing::linearize(nlp, false, &lin));
  const std::vector<double>&x = lin.x, &grad = lin.grad, &g = lin.g, &jac = lin.jac,
        &hess = lin.hess;
  StageStructure structure;
  std::string why;
  ASSERT_TRUE(nlp.stage_structure(&structure, &why)) << why;

  StageCondenser cond(nlp, structure);
  OcpQp qp;
  ASSERT_TRUE(cond.condense(x.data(), grad.data(), g.data(), jac.data(), hess.data(), &qp, &why))
      << why;
  OcpIpm ipm(qp);
  OcpQpSolution qs;
  const OcpIpm::Summary r = ipm.solve(qp, &qs);
  ASSERT_EQ(r.status, OcpIpm::Status::kSolved) << r.message;
  std::vector<double> dx(n), lam(m), blam(n);
  cond.expand(qs, dx.data(), lam.data(), blam.data());
  const OcpQp first_qp = qp;
  const std::vector<double> first_dx = dx, first_lam = lam, first_blam = blam;

  Forbidden f("StageCondenser::condense and expand");
  bool ok = true;
  for (int repeat = 0; repeat < 2; ++repeat) {
    ok = ok && cond.condense(x.data(), grad.data(), g.data(), jac.data(), hess.data(), &qp, &why);
    cond.expand(qs, dx.data(), lam.data(), blam.data());
  }
  EXPECT_EQ(f.stop(), 0);
  EXPECT_TRUE(ok) << why;
  EXPECT_TRUE(dx == first_dx && lam == first_lam && blam == first_blam);
  for (std::size_t k = 0; k < qp.stages.size(); ++k) {
    const OcpQpStage &a = qp.stages[k], &b = first_qp.stages[k];
    EXPECT_TRUE(a.Q == b.Q && a.S == b.S && a.R == b.R && a.q == b.q && a.r == b.r && a.A == b.A &&
                a.B == b.B && a.b == b.b && a.C == b.C && a.D == b.D && a.lg == b.lg &&
                a.ug == b.ug)
        << "stage " << k;
  }
}

// The backend as compiled into this executable, through its registration function.
std::shared_ptr<NlpBackend> compiled_in_backend() {
  PluginRegistrar registrar;
  const auto reg = reinterpret_cast<void (*)(PluginRegistrar&)>(
      reinterpret_cast<std::intptr_t>(galileo_register_plugins));
  reg(registrar);
  for (const PluginEntry& e : registrar.entries())
    if (e.kind == PluginKind::kBackend && e.name == "ocp_sqp") return e.backend(Config::map());
  return nullptr;
}

// SQP iteration 1 on (iteration 0 sizes the QP, its solution and the interior-point solver),
// from the Hessian (the first thing an iteration does once the iterate is found not to have
// converged) to the next iteration's callback: the condensing, the QP, the expansion, the
// line search and the next iterate's convergence test.
TEST(NoAllocation, InSqpIterationsAfterTheFirst) {
  const std::shared_ptr<NlpBackend> backend = compiled_in_backend();
  ASSERT_TRUE(backend);
  // Gauss-Newton where every cost is a sum of squares (Bryson-Denham's is linear).
  const std::pair<const char*, HessianStrategy> runs[] = {
      {"van_der_pol", HessianStrategy::kExact},
      {"van_der_pol", HessianStrategy::kGaussNewton},
      {"bryson_denham", HessianStrategy::kExact},
      {"hypersensitive", HessianStrategy::kExact},
      {"hypersensitive", HessianStrategy::kGaussNewton}};
  for (const auto& [name, h] : runs) {
    SCOPED_TRACE(std::string(name) + ", " + to_string(h));
    PluginHost host;
    ProblemFile pf = load_problem_file(
        ::galileo::testing::SourcePath(std::string("examples/") + name + ".yaml"), host);
    LgrTranscription transcription(pf.problem);
    std::unique_ptr<GaussNewtonNlp> gauss_newton;
    if (h == HessianStrategy::kGaussNewton)
      gauss_newton = std::make_unique<GaussNewtonNlp>(transcription);
    UnguardedNlp nlp(gauss_newton ? *gauss_newton : static_cast<Nlp&>(transcription));
    SolverOptions o = pf.solver;
    o.hessian = h;
    std::unique_ptr<Forbidden> region;
    std::vector<long> news;
    bool armed = false;
    o.on_iteration = [&](const IterationInfo& info) {
      if (region) news.push_back(region->stop());
      region.reset();
      armed = info.iteration >= 1;
      return true;
    };
    nlp.before_hessian = [&] {
      if (armed) region = std::make_unique<Forbidden>("an SQP iteration");
      armed = false;
    };
    NlpSolution sol;
    const SolverSummary s = backend->solve(nlp, o, &sol);
    region.reset();
    ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
    EXPECT_GE(news.size(), 2u) << s.message;
    for (std::size_t i = 0; i < news.size(); ++i)
      EXPECT_EQ(news[i], 0) << "operator new in SQP iteration " << i + 1;
  }
}

// The real-time iteration's feedback, from reading the new bounds to the step (the first
// thing it does, and the iteration callback after it): no allocation, every time.
TEST(NoAllocation, InAFeedbackOnItsPreparation) {
  const std::shared_ptr<NlpBackend> backend = compiled_in_backend();
  ASSERT_TRUE(backend);
  for (const HessianStrategy h : {HessianStrategy::kExact, HessianStrategy::kGaussNewton}) {
    SCOPED_TRACE(to_string(h));
    PluginHost host;
    ProblemFile pf =
        load_problem_file(::galileo::testing::SourcePath("examples/hypersensitive.yaml"), host);
    LgrTranscription transcription(pf.problem);
    std::unique_ptr<GaussNewtonNlp> gauss_newton;
    if (h == HessianStrategy::kGaussNewton)
      gauss_newton = std::make_unique<GaussNewtonNlp>(transcription);
    UnguardedNlp nlp(gauss_newton ? *gauss_newton : static_cast<Nlp&>(transcription));
    SolverOptions o = pf.solver;
    o.hessian = h;
    std::unique_ptr<Forbidden> region;
    long news = -1;
    bool armed = false;
    nlp.before_bounds = [&] {
      if (armed) region = std::make_unique<Forbidden>("a feedback");
      armed = false;
    };
    o.on_iteration = [&](const IterationInfo&) {
      if (region) news = region->stop();
      region.reset();
      return true;
    };
    for (int cycle = 0; cycle < 2; ++cycle) {
      std::string why;
      ASSERT_TRUE(backend->prepare(nlp, o, &why)) << why;
      armed = true;
      news = -1;
      NlpSolution sol;
      const SolverSummary s = backend->feedback(nlp, o, &sol);
      region.reset();
      ASSERT_EQ(s.status, SolverStatus::kMaxIterations) << s.message;
      EXPECT_EQ(news, 0) << "operator new in the feedback of cycle " << cycle;
    }
  }
}

}  // namespace
}  // namespace galileo::qp
