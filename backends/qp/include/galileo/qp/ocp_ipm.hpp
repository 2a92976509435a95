#pragma once

// A primal-dual interior-point solver for the stage QP (ocp_qp.hpp): Mehrotra's
// predictor-corrector [Nocedal & Wright, 2nd ed., section 16.6], each Newton system reduced
// to the equality-constrained stage LQ and solved by the Riccati recursion [Rao, Wright & Rawlings,
// JOTA 99(3), 1998; Frison & Diehl, HPIPM, IFAC 2020]. Every bound and general row is a pair of
// one-sided rows with slacks t and multipliers lambda >= 0; sides at +-infinity are masked out;
// rows with equal bounds are regularized equalities (Options::equality_regularization). Cold start
// (z = 0, pi = 0) or warm from given multipliers (Options::warm_start), one step length for primal
// and dual. Workspaces are sized at construction and a
// solve into a solution already sized for the QP allocates nothing (solve(qp, z, summary);
// tests/backends/ocp_sqp/no_allocation_test.cpp checks it under EIGEN_RUNTIME_NO_MALLOC).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "galileo/qp/ocp_qp.hpp"
#include "galileo/qp/riccati.hpp"

namespace galileo::qp {

class OcpIpm {
 public:
  struct Options {
    int max_iterations = 50;
    double tol_stationarity = 1e-8;     ///< |H z + g + A^T pi + V^T lambda|_inf
    double tol_feasibility = 1e-8;      ///< dynamics and row residuals, inf-norm
    double tol_complementarity = 1e-8;  ///< mean of t_i lambda_i
    double initial_mu = 10.0;           ///< lambda = initial_mu / t at the start
    double initial_slack = 0.1;         ///< smallest starting slack
    double min_step = 1e-12;
    /// A multiplier above this while the rows stay violated: reported as infeasible
    /// (an interior-point method has no certificate of infeasibility).
    double divergence_multiplier = 1e10;
    /// At the iteration limit, rows still violated and a multiplier above this: infeasible.
    double infeasible_multiplier = 1e6;
    /// An unblocked (full), downhill Newton step of a near-singular or regularized system
    /// longer than this times (1 + |z|): unbounded (no curvature along a feasible ray).
    double unbounded_step = 1e6;
    /// Rows with equal bounds are equalities with one multiplier y, regularized as in the
    /// proximal method of multipliers: V dz - delta dy = -(V z - bound). Their Sigma stays
    /// 1 / delta (a pair of one-sided rows would drive it to infinity and take the
    /// recursion's accuracy with it), and duplicated equalities share their multiplier.
    double equality_regularization = 1e-8;
    /// Iterative-refinement steps on each corrector's Newton system (as HPIPM's robust modes).
    int refinement_steps = 1;
    /// A refinement step is solved only when the system's residual exceeds this times
    /// max(1, its right-hand side's inf-norm). On the Go1's MPC 86% of the systems are
    /// already that accurate (the early iterations': Sigma is still moderate), and skipping
    /// their solve left the iterations as they were.
    double refinement_tolerance = 1e-12;
    /// Start from the row multipliers in *solution on entry (signed as solve() returns them,
    /// e.g. the last cycle's QP of an MPC) instead of cold; a solution not sized for the QP
    /// starts cold, and so does a second attempt when the warm one fails
    /// (Summary::cold_restart). The primal point still starts at z = 0, pi = 0; each
    /// one-sided row's slack t and multiplier lambda start centred at warm_start_mu:
    ///   t = max(t0, mu_w / max(lambda0, sqrt(mu_w))),  lambda = max(lambda0, mu_w / t),
    /// so t lambda >= mu_w, with t0 the row's slack at z = 0 and lambda0 its old multiplier.
    /// On the Go1's MPC 0.1 took 7.9 iterations a QP against 10.7 cold (1: 7.6, 1e-3: 9.5,
    /// pairs near their boundary blocking the first steps); on van der Pol's SQP 65 in all
    /// warm within the solve and 63 also across solves, against 70 cold.
    bool warm_start = false;
    double warm_start_mu = 0.1;
    Riccati::Options riccati;
  };
  enum class Status {
    kSolved,
    kMaxIterations,
    kMinStep,     ///< the step to the boundary became too short
    kInfeasible,  ///< multipliers diverged while the constraints stayed violated
    kSingular,    ///< the Riccati recursion failed even with regularization
    kUnbounded,   ///< a feasible downhill ray without curvature (Options::unbounded_step)
    kNumerical,   ///< a non-finite number appeared
    kInvalid,     ///< the QP was refused (OcpQp::check)
  };
  struct Summary {
    Status status = Status::kInvalid;
    int iterations = 0;
    double objective = 0.0;
    double res_stationarity = 0.0, res_dynamics = 0.0, res_rows = 0.0, mu = 0.0;
    double max_multiplier = 0.0;
    bool regularized = false;  ///< some Newton system was solved with regularization
    /// A warm start (Options::warm_start) did not solve it, a cold start followed: the
    /// status is the cold start's, the iterations are both starts'.
    bool cold_restart = false;
    std::string message;
  };

  /// Sizes from qp (which later solves must share).
  explicit OcpIpm(const OcpQp& qp);
  OcpIpm(const OcpQp& qp, Options options);

  /// Solves qp into *solution (resized if needed). Multipliers of the rows come back in
  /// solution->lam_* as lambda_upper - lambda_lower, so that at the solution
  /// H z + g + [B^T; A^T] pi_k - [0; pi_{k-1}] + [I; 0] lam_u + [0; I] lam_x + [D C]^T lam_g = 0.
  Summary solve(const OcpQp& qp, OcpQpSolution* solution);
  /// The same into *summary, whose message keeps its capacity: with kMessageCapacity
  /// reserved there and *solution sized for qp, the solve allocates nothing (except to
  /// describe a QP that check() refuses).
  void solve(const OcpQp& qp, OcpQpSolution* solution, Summary* summary);
  static constexpr std::size_t kMessageCapacity = 512;

  Options& options() { return options_; }
  const Options& options() const { return options_; }
  /// Whether qp has the sizes this solver was made for.
  bool fits(const OcpQp& qp) const;
  static std::string to_string(Status s);

 private:
  static const char* name(Status s);
  // The first stage whose sizes differ from the solver's; kFits, or kOtherHorizon when the
  // stage counts differ.
  static constexpr int kFits = -1, kOtherHorizon = -2;
  int misfit(const OcpQp& qp) const;
  struct Stage {
    int nu = 0, nx = 0, ng = 0;
    Eigen::MatrixXd H;                   // [R S; S^T Q] + V^T Sigma V
    Eigen::VectorXd lo, hi, ml, mu, me;  // row bounds over v = (u, x, D u + C x); masks 1/0
    Eigen::VectorXd y, dy, re;           // equality rows: multiplier, step, residual
    Eigen::VectorXd v, tl, tu, ll, lu;   // row values, slacks, multipliers
    Eigen::VectorXd rl, ru, rg, gbar, w, dv, dtl, dtu, dll, dlu;
    Eigen::VectorXd rb;  // dynamics residual to the next stage
    Eigen::MatrixXd W;   // Sigma^(1/2) [D C] of the dense general rows
    // The general rows by density, sorted once per solve: dense ones go into W, sparse ones
    // (kSparseRow entries or fewer, e.g. a friction cone on one force) by their entries.
    Eigen::VectorXi dense_rows, sparse_rows, sparse_start, sparse_col;
    Eigen::VectorXd sparse_val;
    int n_dense = 0, n_sparse = 0;
    Eigen::VectorXd Ru, Sx, Qx;  // objective_of's products
  };

  // The iterations from z = 0 and the cold or warm start of the slacks and multipliers
  // (warm: from each stage's w, see take_multipliers).
  void iterate(const OcpQp& qp, OcpQpSolution* z, Summary* out, bool warm);
  // iterate()'s pieces: the start, the residuals and stopping tests, H + Sigma, the step,
  // the multipliers and message at the end.
  void start(const OcpQp& qp, const OcpQpSolution& z, bool warm);
  bool stop(const OcpQp& qp, const OcpQpSolution& z, int it, Summary* out, bool* is_feasible);
  void barrier_hessians(const OcpQp& qp);
  void take_step(double a, OcpQpSolution* z);
  void finish(const OcpQp& qp, OcpQpSolution* z, Summary* out);
  static void clear(Summary* sum);
  void sort_rows(const OcpQpStage& q, Stage* s) const;
  // True if z has qp's sizes; then the signed multipliers of z's rows go into each stage's w.
  bool take_multipliers(const OcpQp& qp, const OcpQpSolution& z);
  // Hbar += [D C]^T Sigma [D C] (lower triangle), Sigma the rows' entries of s.dv.
  void add_rows_term(const OcpQpStage& q, Stage& s, Eigen::MatrixXd* Hbar) const;
  void residuals(const OcpQp& qp, const OcpQpSolution& s);
  void row_values(const OcpQpStage& q, const Eigen::VectorXd& u, const Eigen::VectorXd& x,
                  Eigen::VectorXd* v) const;
  // V^T y added to out (size nu + nx).
  void add_rows_transposed(const OcpQpStage& q, const Eigen::VectorXd& y,
                           Eigen::VectorXd* out) const;
  // Newton direction into step_ for the complementarity targets (affine: sigma_mu = 0,
  // with_correction: Mehrotra's second-order term from the last affine step).
  void direction(const OcpQp& qp, double sigma_mu, bool with_correction);
  void refine(const OcpQp& qp);
  bool unbounded_ray(const OcpQp& qp, const OcpQpSolution& z) const;
  // objective(qp, z) with the products in st_'s buffers instead of temporaries.
  double objective_of(const OcpQp& qp, const OcpQpSolution& z);
  double max_step() const;
  double complementarity_after(double alpha) const;
  double complementarity() const;

  Options options_;
  Riccati riccati_;
  Riccati::Summary factorization_;  // its message has room reserved: no allocation
  std::vector<Stage> st_;
  std::vector<Eigen::MatrixXd> Hbar_;  // lower triangles: each stage's H + V^T Sigma V
  std::vector<Eigen::VectorXd> gbar_, rb_;
  std::vector<Eigen::VectorXd> res_g_, res_b_;
  OcpQpSolution step_, correction_;
  int n_ineq_ = 0;
};

}  // namespace galileo::qp
