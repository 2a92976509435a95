#pragma once

// From an Nlp with a StageStructure to the stage QP of its SQP subproblem, and back.
//
// Each stage's transition rows (a segment's collocation defects, or a phase linkage) are
// solved for its interior variables and the next stage's state with one LU of their square
// Jacobian ("lifted collocation", Quirynen, Gros, Houska & Diehl, Math. Prog. Comp. 9(4),
// 2017): with v = (state, controls) and s = (interior, next state),
//   J_v dv + J_s ds + c = 0  =>  ds = Gamma dv + gamma,  Gamma = -J_s^-1 J_v, gamma = -J_s^-1 c,
// and the rows of Gamma for the next state are the stage's A and B. The Hessian and rows of
// the stage are condensed through T = [I; Gamma]: H~ = T^T H T, g~ = T^T (g + H [0; gamma]).
// Bounds on interior variables become general rows. After the QP, the multipliers of the
// transition rows come back from the transposed LU:
//   mu = -J_s^-T (H dw + g + E^T lambda)_s - J_s^-T [0; pi_k].
// Every objective term, Hessian entry and row goes to the earliest stage whose variables
// (state, controls, interior, next state) hold all of its variables. A carried state entry
// (StageStructure) is a control of the stage before, whose B copies it there.

#include <Eigen/Core>
#include <Eigen/LU>
#include <string>
#include <vector>

#include "galileo/core/nlp.hpp"
#include "galileo/qp/ocp_qp.hpp"

namespace galileo::qp {

class StageCondenser {
 public:
  /// Analyses the structure against nlp's sparsity and bounds; throws galileo::Error naming
  /// the row or entry that fits no stage, or a transition that is not square.
  StageCondenser(const Nlp& nlp, const StageStructure& structure);

  /// Takes the bounds of nlp, an NLP with the structure (stages, sparsity) this condenser
  /// was built for, which the caller checks. False if the new bounds change what the
  /// analysis depends on (a transition row no longer an equality, an interior variable that
  /// gains or loses a bound): the condenser must then be built anew. Allocates nothing.
  bool rebind(const Nlp& nlp);
  /// The same from bounds already read (n and m entries).
  bool rebind(const double* x_lower, const double* x_upper, const double* g_lower,
              const double* g_upper);

  /// Builds *qp (sized by the first call) at x from the gradient, the constraint values g,
  /// and the Jacobian and Hessian values in nlp's triplet order. False (and *error) if a
  /// transition Jacobian is singular. Works in buffers sized by the constructor: allocates
  /// nothing once *qp has its sizes (except to describe a singular stage).
  bool condense(const double* x, const double* grad, const double* g, const double* jac,
                const double* hess, OcpQp* qp, std::string* error);

  /// Rewrites the bounds of *qp, built by condense() at x, from the variable bounds taken
  /// last (rebind): the real-time iteration's feedback, where only they change. Everything
  /// else in *qp stays. False if *qp has another stage count. Allocates nothing.
  bool update_bounds(const double* x, OcpQp* qp) const;

  /// The full step dx (n) from the QP's solution, the multipliers of every constraint
  /// (m, in the Lagrangian f + lambda^T g) and the signed bound multipliers (n: > 0 at an
  /// upper bound, < 0 at a lower one). Allocates nothing.
  void expand(const OcpQpSolution& s, double* dx, double* lambda, double* bound_lambda);

  int num_stages() const { return static_cast<int>(st_.size()); }

 private:
  struct Entry {
    int stage, a, b;  // Jacobian: local row, local column; Hessian: local pair
  };
  // A rectangle of a stage's H or E columns nv on (c0 counted from nv) that holds nonzeros.
  // The products with Gamma run over these alone: a collocation point's entries touch only
  // its own variables, and on the Go1's segments (degree 3) the rectangles hold 29% of
  // H's columns nv on.
  struct Block {
    int r0, rows, c0, cols;
  };
  // Rectangles covering the entries (row, column >= nv) of a matrix of `rows` rows and nv + nt
  // columns: runs of columns with the same rows, split into runs of rows; one rectangle of
  // everything where they would cover more than half of it.
  static std::vector<Block> cover(const std::vector<std::pair<int, int>>& entries, int rows, int nv,
                                  int nt);
  struct Stage {
    std::vector<int> vars;  // state, controls, interior, next state but its carried part
    int ns = 0, nc = 0, ni = 0, nn = 0;
    int nf = 0;                   // next state entries the transition determines (not carried)
    int carried = 0;              // own state entries carried from the previous stage's controls
    std::vector<int> carry_cols;  // per carried entry of the next state: its control here
    std::vector<int> transition;  // rows
    std::vector<int> rows;        // other rows assigned here
    std::vector<int> bounded_interior;  // local indices of interior variables with bounds
    Eigen::MatrixXd J, H, Gamma, T;     // transition Jacobian, Hessian, ds/dv, [I; Gamma]
    Eigen::MatrixXd HT, Ht, ET;         // H T, T^T H T, E T
    Eigen::VectorXd grad, c, gamma, w0, gw, gt, shift;
    Eigen::VectorXd dv, dw, force, rhs;     // expand()'s workspace
    Eigen::MatrixXd E;                      // rows x vars
    std::vector<Block> h_blocks, e_blocks;  // cover H's and E's columns nv on
    Eigen::MatrixXd Js;                     // J's square part, the one lu factorizes
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
    Eigen::VectorXd rc_v, rc_t, rc_y, rc_sign, rc_old;  // rcond()'s workspace
  };

  // The constructor's pieces, in order.
  struct Analysis;
  void assign_owners(const Nlp& nlp, const StageStructure& structure, Analysis* an);
  void build_stages(const Nlp& nlp, const StageStructure& structure, Analysis* an);
  void index_jacobian(const Nlp& nlp, Analysis* an,
                      std::vector<std::vector<std::pair<int, int>>>* e_entries);
  void index_hessian(const Nlp& nlp, const Analysis& an,
                     std::vector<std::vector<std::pair<int, int>>>* h_entries);
  void mark_first_triplets();
  void allocate_stages(const std::vector<std::vector<std::pair<int, int>>>& e_entries,
                       const std::vector<std::vector<std::pair<int, int>>>& h_entries);

  // Eigen's PartialPivLU::rcond() of st.lu (which allocates) in st's buffers.
  static double rcond(Stage& st, double norm_1);
  // rebind()'s check and swap of the bounds in new_xl_ ... new_gu_.
  bool take_bounds();

  int n_ = 0, m_ = 0;
  std::vector<double> xl_, xu_, gl_, gu_;
  std::vector<double> new_xl_, new_xu_, new_gl_, new_gu_;  // rebind()'s, swapped with the above
  std::vector<Stage> st_;
  std::vector<Entry> jac_, hess_;       // per triplet; stage -1: not used (a row of no stage)
  std::vector<int> jac_is_transition_;  // per Jacobian triplet: 1 if into J, 0 if into E
  // Per triplet, whether it is the first to reach its entry (Hessian: bit 0 for (a, b), bit 1
  // for (b, a)): that one assigns, later ones add, and J, H and E need no zeroing (entries
  // no triplet reaches stay the constructor's zeros).
  std::vector<char> jac_first_, hess_first_;
  std::vector<int> grad_stage_, grad_local_;
};

}  // namespace galileo::qp
