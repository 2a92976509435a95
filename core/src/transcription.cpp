#include "galileo/core/transcription.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <type_traits>
#include <typeinfo>
#include <unordered_map>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/lgr.hpp"

namespace galileo {
namespace {

using Eigen::MatrixXd;

// Deduplicating (row, col) -> position map for triplet structures: open addressing with
// linear probing in one flat table. The MPC transcribes a new problem every cycle; a node-
// based std::unordered_map spent a third of that cycle allocating and freeing its nodes.
class TripletIndex {
 public:
  int get(int r, int c) {
    if (e_.use_count() > 1) e_ = std::make_shared<Entries>(*e_);  // adopted: copy on write
    std::vector<int>& rows = e_->rows;
    std::vector<int>& cols = e_->cols;
    if (2 * (rows.size() + 1) > slots_.size()) grow();
    const unsigned long long key = pack(r, c);
    for (std::size_t i = slot_of(key);; i = (i + 1) & (slots_.size() - 1)) {
      Slot& s = slots_[i];
      if (s.index < 0) {
        s = {key, static_cast<int>(rows.size())};
        rows.push_back(r);
        cols.push_back(c);
        return s.index;
      }
      if (s.key == key) return s.index;
    }
  }
  int lower(int r, int c) { return get(std::max(r, c), std::min(r, c)); }
  // The entries of `other`, shared (an MPC's next transcription of the same shape); the
  // lookup table is rebuilt from them if get() is called again.
  void adopt(const TripletIndex& other) {
    e_ = other.e_;
    slots_.clear();
  }
  const std::vector<int>& rows() const { return e_->rows; }
  const std::vector<int>& cols() const { return e_->cols; }
  std::size_t size() const { return e_->rows.size(); }

 private:
  struct Slot {
    unsigned long long key = 0;
    int index = -1;
  };
  static unsigned long long pack(int r, int c) {
    return (static_cast<unsigned long long>(static_cast<unsigned>(r)) << 32) | static_cast<unsigned>(c);
  }
  // Fibonacci hashing: the product's top bits depend on every bit of the key.
  std::size_t slot_of(unsigned long long key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  // Doubles the table (a power of two, at most half full) and re-inserts every entry.
  void grow() {
    slots_.assign(std::max<std::size_t>(1024, 2 * slots_.size()), Slot{});
    shift_ = 64;
    for (std::size_t n = slots_.size(); n > 1; n >>= 1) --shift_;
    for (std::size_t k = 0; k < e_->rows.size(); ++k) {
      const unsigned long long key = pack(e_->rows[k], e_->cols[k]);
      std::size_t i = slot_of(key);
      while (slots_[i].index >= 0) i = (i + 1) & (slots_.size() - 1);
      slots_[i] = {key, static_cast<int>(k)};
    }
  }
  struct Entries {
    std::vector<int> rows, cols;
  };
  std::shared_ptr<Entries> e_ = std::make_shared<Entries>();
  std::vector<Slot> slots_;
  int shift_ = 64;
};

enum class BlockKind { kCollocation, kStartPath, kTerminal, kLinkage, kBoundary };

// A dense AD block: outputs F(z), where z = Z * x[vars] is a linear function of a few NLP
// variables. Jacobian and Hessian of the NLP follow as J_F Z and Z^T H_F Z.
struct Block {
  BlockKind kind;
  int phase = 0, segment = 0, point = 0;
  int nz = 0, nout = 0;
  std::vector<int> vars;
  MatrixXd Z;
  // Z is the identity: z is the block's variables in their order, each with coefficient 1 (a
  // collocation point's state and control). Its derivatives are then the variables' own, with
  // no product by Z: the Go1's 200 Hz real-time iteration prepared in 15% less time.
  bool identity_z = false;
  std::vector<int> row;       // per output: constraint row, or -1 (objective terms)
  int other = -1;   // linkage: next phase; boundary: index
  int res_out = 0;  // the first objective residual's output
  int n_res = 0;
  // Where the block's derivatives go in the sparse matrices: made by layout(), or shared
  // with the block of a transcription of the same shape (an MPC's last cycle), not copied.
  struct Index {
    std::vector<int> jac_idx;      // nout x nvars, row-major; -1 for non-constraint outputs
    std::vector<int> hess_idx;     // lower triangle over vars: a * (a + 1) / 2 + b
    // Kind-specific.
    std::vector<int> jac_extra;    // defects: (d + 1) x nv for D terms; linkage: nv for -I
    std::vector<int> jac_T;        // defects: nv entries in the duration column
    std::vector<int> hess_T;       // collocation: nvars entries (T, var)
    int res_begin = -1;            // first objective residual of this block, if any
    std::vector<int> res_jac_idx;  // n_res x nvars, then n_res for T (collocation, free T)
  };
  std::shared_ptr<Index> ix;
  // Cached evaluations: Fv at the values point, F1/Jz/Jv at the first-order point.
  std::vector<double> z, Fv, F1;
  // Sized, not zeroed: every evaluation writes them whole (zeroing them was a quarter of
  // laying out an MPC cycle's transcription).
  Eigen::VectorXd Jz, Jv;
};

struct PhaseData {
  const Phase* ph = nullptr;
  std::string label;
  int nx = 0, ndx = 0, nu = 0, N = 0, d = 0, du = 0;
  TangentOde form = TangentOde::kExact;
  bool ambient = false;  // normalized: the variables are ambient points
  int nv = 0;            // state variables per node: ndx, or nx when ambient
  int n_amb = 0;         // manifold equalities per collocation point (ambient only)
  LgrSegment seg{1};
  std::vector<double> unodes;
  MatrixXd Iu;                                      // d x (du + 1)
  std::vector<std::pair<int, double>> start_ctrl;   // u(t0) = sum coef * u_node
  bool has_initial_control = true;
  std::vector<double> frac, cum;
  int T_index = -1;
  double T_fixed = 1.0;
  std::vector<double> x0;
  std::vector<int> state_var, control_var;
  std::vector<int> mu_var;  // normalized: per collocation point, n_amb normal velocities
  int var_begin = 0, var_end = 0;
  std::unique_ptr<DynamicsData> data;
  const Dynamics* data_of = nullptr;  // the dynamics object `data` was made by
  int n_path = 0, n_path_start = 0;
  // Collocation block outputs: [state rate (nv); L; path (n_path); manifold (n_amb);
  // least-squares residuals of the running costs (n_res)].
  int off_amb = 0, off_res = 0, n_res = 0;
  int n_res_terminal = 0;  // residuals of the terminal costs
  // Guess support.
  std::vector<std::vector<double>> guess_dx;  // per guess sample, tangent at x0
  std::vector<double> guess_s;
  std::vector<std::vector<double>> guess_u;
  // Values refreshed at each evaluation.
  double t0 = 0.0, T = 1.0;
};

template <class T>
void plus_m(const Manifold& m, const double* x0, const T* dx, T* out) {
  if constexpr (std::is_same_v<T, double>) m.plus(x0, dx, out, nullptr, nullptr);
  else m.plus(x0, dx, out);
}

template <class T>
void minus_m(const Manifold& m, const T* y, const double* x0, T* out) {
  if constexpr (std::is_same_v<T, double>) m.minus(y, x0, out, nullptr, nullptr);
  else m.minus(y, x0, out);
}

// The ambient state at a node from its variables: x0 (+) dx, or the variables themselves.
template <class T>
void to_state(const PhaseData& pd, const T* z, T* x) {
  if (pd.ambient) std::copy(z, z + pd.nx, x);
  else plus_m(*pd.ph->manifold, pd.x0.data(), z, x);
}

// The variables of a node that holds the ambient state x: x (-) x0, or x itself.
template <class T>
void from_state(const PhaseData& pd, const T* x, T* z) {
  if (pd.ambient) std::copy(x, x + pd.nx, z);
  else minus_m(*pd.ph->manifold, x, pd.x0.data(), z);
}

}  // namespace

struct LgrTranscription::Impl {
  Problem problem;
  std::vector<PhaseData> P;
  std::vector<Block> blocks;
  int n = 0, m = 0;
  std::vector<double> xl, xu, gl, gu, x_init;
  TripletIndex jac, hess, res_jac;
  int n_res = 0;  // objective residuals of least-squares costs
  std::vector<int> row_block;  // constraint row -> block (for names)
  std::vector<int> col_of;     // make_block's scratch: variable -> column, else -1
  std::vector<double> values_x, first_x;
  bool values_valid = false, first_valid = false, values_ok = false, first_ok = false;
  std::string failure;
  AdScratch scratch;
  std::vector<double> pool_d;
  std::vector<Jet1> pool_1;
  std::vector<Jet2> pool_2;
  std::vector<double> w_buf, hz_buf, hzz_buf, hv_buf;
  std::vector<const double*> ptr_d;
  std::vector<const Jet1*> ptr_1;
  std::vector<const Jet2*> ptr_2;

  Impl(const Problem& prob, const Impl* like);
  bool reused = false;
  std::uint64_t structure_id = 0;

  template <class T>
  std::vector<T>& pool() {
    if constexpr (std::is_same_v<T, double>) return pool_d;
    else if constexpr (std::is_same_v<T, Jet1>) return pool_1;
    else return pool_2;
  }
  template <class T>
  std::vector<const T*>& ptrs() {
    if constexpr (std::is_same_v<T, double>) return ptr_d;
    else if constexpr (std::is_same_v<T, Jet1>) return ptr_1;
    else return ptr_2;
  }

  double point_time(const PhaseData& pd, int k, double tau) const {
    return pd.t0 + pd.T * (pd.cum[k] + pd.frac[k] * tau);
  }

  template <class T>
  void eval(const Block& b, const T* z, T* out);

  void refresh_times(const double* x);
  bool ensure_values(const double* x);
  bool ensure_first(const double* x);
  void load_z(Block& b, const double* x) const;
  std::string describe_block(const Block& b, int output) const;

  void layout(const Impl* like);
  bool same_shape(const Impl& o) const;
  // Whether a transcription of q would have this one's layout (same_shape), from q alone.
  bool fits(const Problem& q) const;
  // What a phase's values set up (its mesh fractions, fixed duration, dynamics data and
  // guess), the variables' bounds and initial point, and the rows' bounds: everything
  // layout() takes from the problem that is not its shape.
  void phase_values(PhaseData& pd);
  void variable_values();
  void row_bounds();
  void make_block(Block& b, const std::vector<std::vector<std::pair<int, double>>>& comps);
  void index_block(Block& b);
  void build_guess(PhaseData& pd);
  void guess_state(const PhaseData& pd, double s, double* vars) const;
  void fixed_node_values(const PhaseData& pd, const FixedState& f, std::vector<double>* out) const;
  // The phase's state bounds on the nv variables of a state node (any: they are the same),
  // in its reference chart; entries without a bound are left as they are.
  void state_bounds(const PhaseData& pd, double* lo, double* hi) const;
  // The first variable of f's node.
  int node_variable(const FixedState& f) const;
  // Bounds (and the initial point) of f's node: its value where given. `lo` and `hi` hold the
  // node's nv bounds without it (the state bounds), which the value must respect; they may
  // be the node's own entries of xl and xu, each read before it is written.
  void fix_state(const FixedState& f, const double* lo, const double* hi);
  void guess_control(const PhaseData& pd, double s, double* u) const;
  void segment_controls(const PhaseData& pd, const double* x, int k, MatrixXd* U) const;
  PhaseTrajectory sample(int p, const double* x, bool dense, int samples) const;
};

// ---------------------------------------------------------------------------------------
// Block evaluation: one templated function for double, Jet1 and Jet2.

template <class T>
void LgrTranscription::Impl::eval(const Block& b, const T* z, T* out) {
  std::vector<T>& buf = pool<T>();
  const PhaseData& pd = P[b.phase];
  const Phase& ph = *pd.ph;
  switch (b.kind) {
    case BlockKind::kCollocation: {
      // Outputs: the state rate the defect needs (nv), L, path constraints, and for the
      // normalized baseline the manifold's equalities.
      T* x = buf.data();
      T* xi = x + pd.nx;
      const T* u = z + pd.nv;
      const double t = point_time(pd, b.segment, pd.seg.nodes[b.point]);
      to_state(pd, z, x);
      ph.dynamics->evaluate(t, x, u, xi, pd.data.get());
      switch (pd.form) {
        case TangentOde::kExact:  // d(dx)/dt = J_r(dx)^-1 xi
          ph.manifold->right_jacobian_inverse_times(z, xi, out);
          break;
        case TangentOde::kFirstOrder:  // d(dx)/dt ~= xi
          std::copy(xi, xi + pd.ndx, out);
          break;
        case TangentOde::kNormalized: {  // dx/dt = v(x, xi) + G(x)^T mu, ambient
          T* normal = xi + pd.ndx;
          ph.manifold->ambient_velocity(x, xi, out);
          ph.manifold->ambient_normals_times(x, u + pd.nu, normal);
          for (int i = 0; i < pd.nx; ++i) out[i] += normal[i];
          break;
        }
      }
      T L(0.0);
      for (const auto& c : ph.running_costs) L += c.term->evaluate(t, x, u);
      out[pd.nv] = L;
      int o = pd.nv + 1;
      for (const auto& c : ph.path_constraints) {
        c.term->evaluate(t, x, u, out + o);
        o += c.term->size();
      }
      if (pd.n_amb > 0) ph.manifold->ambient_constraints(x, out + o);
      o = pd.off_res;
      for (const auto& c : ph.running_costs) {
        const int k = c.term->num_residuals();
        if (k == 0) continue;
        c.term->residuals(t, x, u, out + o);
        o += k;
      }
      break;
    }
    case BlockKind::kStartPath: {
      T* x = buf.data();
      to_state(pd, z, x);
      const T* u = z + pd.nv;
      int o = 0;
      for (const auto& c : ph.path_constraints) {
        if (!c.include_start) continue;
        c.term->evaluate(pd.t0, x, u, out + o);
        o += c.term->size();
      }
      break;
    }
    case BlockKind::kTerminal: {
      T* x = buf.data();
      to_state(pd, z, x);
      T phi(0.0);
      for (const auto& c : ph.terminal_costs) phi += c.term->evaluate(x, z[pd.nv]);
      out[0] = phi;
      int o = 1;
      for (const auto& c : ph.terminal_costs) {
        const int k = c.term->num_residuals();
        if (k == 0) continue;
        c.term->residuals(x, z[pd.nv], out + o);
        o += k;
      }
      break;
    }
    case BlockKind::kLinkage: {
      const PhaseData& next = P[b.other];
      T* x = buf.data();
      T* y = x + pd.nx;
      to_state(pd, z, x);
      if (ph.jump) ph.jump->evaluate(x, y);
      else
        for (int i = 0; i < pd.nx; ++i) y[i] = x[i];
      from_state(next, y, out);
      break;
    }
    case BlockKind::kBoundary: {
      const BoundaryEntry& be = problem.boundary[b.other];
      std::vector<const T*>& pts = ptrs<T>();
      pts.resize(be.points.size());
      T* x = buf.data();
      const T* zk = z;
      for (std::size_t k = 0; k < be.points.size(); ++k) {
        const PhaseData& pk = P[be.points[k].phase];
        to_state(pk, zk, x);
        pts[k] = x;
        zk += pk.nv;
        x += pk.nx;
      }
      be.term->evaluate(pts.data(), out);
      break;
    }
  }
}

// ---------------------------------------------------------------------------------------
// Layout.

LgrTranscription::Impl::Impl(const Problem& prob, const Impl* like) : problem(prob) {
  problem.validate();
  layout(like);
}

// Everything the sparsity indices below are computed from (index_block and the linear
// parts): equal here means equal indices.
bool LgrTranscription::Impl::same_shape(const Impl& o) const {
  if (n != o.n || m != o.m || P.size() != o.P.size() || blocks.size() != o.blocks.size()) return false;
  for (std::size_t p = 0; p < P.size(); ++p) {
    const PhaseData &a = P[p], &b = o.P[p];
    if (a.nv != b.nv || a.d != b.d || a.N != b.N || a.T_index != b.T_index || a.state_var != b.state_var ||
        a.control_var != b.control_var)
      return false;
  }
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const Block &a = blocks[i], &b = o.blocks[i];
    if (a.kind != b.kind || a.phase != b.phase || a.segment != b.segment || a.point != b.point ||
        a.other != b.other || a.nout != b.nout || a.n_res != b.n_res || a.res_out != b.res_out ||
        a.vars != b.vars || a.row != b.row)
      return false;
  }
  return true;
}

void LgrTranscription::Impl::make_block(
    Block& b, const std::vector<std::vector<std::pair<int, double>>>& comps) {
  b.nz = static_cast<int>(comps.size());
  // Each variable's column in the block, through a table over all variables (-1 between
  // blocks): a hash map allocated a node per variable of every block, every MPC cycle.
  col_of.resize(n, -1);
  for (const auto& comp : comps)
    for (const auto& [v, c] : comp)
      if (col_of[v] < 0) {
        col_of[v] = static_cast<int>(b.vars.size());
        b.vars.push_back(v);
      }
  b.Z = MatrixXd::Zero(b.nz, static_cast<int>(b.vars.size()));
  for (int i = 0; i < b.nz; ++i)
    for (const auto& [v, c] : comps[i]) b.Z(i, col_of[v]) += c;
  b.identity_z = b.nz == static_cast<int>(b.vars.size());
  for (int i = 0; i < b.nz && b.identity_z; ++i)
    b.identity_z = comps[i].size() == 1 && comps[i][0].second == 1.0 && col_of[comps[i][0].first] == i;
  for (int v : b.vars) col_of[v] = -1;
  b.z.assign(b.nz, 0.0);
  b.Fv.assign(b.nout, 0.0);
  b.F1.assign(b.nout, 0.0);
  b.Jz.resize(b.identity_z ? 0 : static_cast<Eigen::Index>(b.nout) * b.nz);  // Z = I: Jv holds it
  b.Jv.resize(static_cast<Eigen::Index>(b.nout) * static_cast<Eigen::Index>(b.vars.size()));
}

void LgrTranscription::Impl::index_block(Block& b) {
  const int nv = static_cast<int>(b.vars.size());
  b.ix->jac_idx.assign(static_cast<std::size_t>(b.nout) * nv, -1);
  for (int r = 0; r < b.nout; ++r) {
    if (b.row[r] < 0) continue;
    for (int c = 0; c < nv; ++c) b.ix->jac_idx[r * nv + c] = jac.get(b.row[r], b.vars[c]);
  }
  b.ix->hess_idx.assign(static_cast<std::size_t>(nv) * (nv + 1) / 2, -1);
  for (int a = 0; a < nv; ++a)
    for (int c = 0; c <= a; ++c) b.ix->hess_idx[a * (a + 1) / 2 + c] = hess.lower(b.vars[a], b.vars[c]);
}

void LgrTranscription::Impl::layout(const Impl* like) {
  const int np = static_cast<int>(problem.phases.size());
  P.resize(np);
  std::size_t pool_size = 0;
  int v = 0;
  for (int p = 0; p < np; ++p) {
    PhaseData& pd = P[p];
    const Phase& ph = problem.phases[p];
    pd.ph = &ph;
    pd.nx = ph.dynamics->nx();
    pd.ndx = ph.dynamics->ndx();
    pd.nu = ph.dynamics->nu();
    pd.form = ph.tangent_ode;
    pd.ambient = pd.form == TangentOde::kNormalized;
    pd.nv = pd.ambient ? pd.nx : pd.ndx;
    pd.n_amb = pd.ambient ? ph.manifold->num_ambient_constraints() : 0;
    pd.N = ph.segments;
    pd.d = ph.state_degree;
    pd.du = ph.effective_control_degree();
    pd.seg = LgrSegment(pd.d);
    pd.unodes = control_nodes(pd.du);
    pd.Iu = interpolation_matrix(
        pd.unodes, std::vector<double>(pd.seg.nodes.begin() + 1, pd.seg.nodes.end()));
    pd.has_initial_control = pd.du < pd.d;
    if (pd.has_initial_control) {
      pd.start_ctrl = {{0, 1.0}};
    } else {
      // u(t0) does not enter the collocation equations: extrapolate it from the first
      // segment's other control nodes (a polynomial of degree d_u - 1).
      const std::vector<double> rest(pd.unodes.begin() + 1, pd.unodes.end());
      const MatrixXd E = interpolation_matrix(rest, {0.0});
      for (int i = 0; i < pd.du; ++i) pd.start_ctrl.emplace_back(i + 1, E(0, i));
    }
    for (const auto& c : ph.path_constraints) {
      pd.n_path += c.term->size();
      if (c.include_start) pd.n_path_start += c.term->size();
    }
    pd.off_amb = pd.nv + 1 + pd.n_path;
    pd.off_res = pd.off_amb + pd.n_amb;
    for (const auto& c : ph.running_costs) pd.n_res += c.term->num_residuals();
    for (const auto& c : ph.terminal_costs) pd.n_res_terminal += c.term->num_residuals();

    // Variables in time order.
    pd.var_begin = v;
    pd.state_var.assign(pd.N * pd.d + 1, -1);
    pd.control_var.assign(pd.N * pd.du + 1, -1);
    pd.state_var[0] = v;
    v += pd.nv;
    if (pd.has_initial_control) {
      pd.control_var[0] = v;
      v += pd.nu;
    }
    pd.mu_var.assign(pd.N * pd.d, -1);
    auto add_state_node = [&](int k, int i) {
      pd.state_var[k * pd.d + i] = v;
      v += pd.nv;
      if (pd.n_amb > 0) {
        pd.mu_var[k * pd.d + i - 1] = v;
        v += pd.n_amb;
      }
    };
    for (int k = 0; k < pd.N; ++k) {
      for (int i = 1; i < pd.d; ++i) add_state_node(k, i);
      for (int i = 1; i < pd.du; ++i) {
        pd.control_var[k * pd.du + i] = v;
        v += pd.nu;
      }
      add_state_node(k, pd.d);
      pd.control_var[(k + 1) * pd.du] = v;
      v += pd.nu;
    }
    if (ph.duration.free) pd.T_index = v++;
    pd.var_end = v;
    phase_values(pd);
  }
  n = v;
  // Scratch for intermediate AD values (states, velocities, jump images) of any block.
  int max_nx = 0, max_ndx = 0;
  for (const auto& pd : P) {
    max_nx = std::max(max_nx, pd.nx);
    max_ndx = std::max(max_ndx, pd.ndx);
  }
  pool_size = 2 * static_cast<std::size_t>(max_nx + max_ndx) + 8;

  variable_values();

  // Blocks and constraint rows, in time order.
  int row = 0;
  auto add_rows = [&](Block& b, int count) {
    for (int r = 0; r < count; ++r) b.row.push_back(row++);
  };
  auto state_comps = [&](const PhaseData& pd, int g,
                         std::vector<std::vector<std::pair<int, double>>>& comps) {
    for (int i = 0; i < pd.nv; ++i) comps.push_back({{pd.state_var[g] + i, 1.0}});
  };
  auto control_comps = [&](const PhaseData& pd, const std::vector<std::pair<int, double>>& nodes,
                           std::vector<std::vector<std::pair<int, double>>>& comps) {
    for (int r = 0; r < pd.nu; ++r) {
      std::vector<std::pair<int, double>> comp;
      for (const auto& [node, coef] : nodes) {
        if (pd.control_var[node] < 0) throw Error("internal: missing control node");
        comp.emplace_back(pd.control_var[node] + r, coef);
      }
      comps.push_back(comp);
    }
  };

  for (int p = 0; p < np; ++p) {
    PhaseData& pd = P[p];
    const Phase& ph = *pd.ph;
    if (pd.n_path_start > 0) {
      Block b;
      b.kind = BlockKind::kStartPath;
      b.phase = p;
      b.nout = pd.n_path_start;
      add_rows(b, pd.n_path_start);
      std::vector<std::vector<std::pair<int, double>>> comps;
      state_comps(pd, 0, comps);
      control_comps(pd, pd.start_ctrl, comps);
      make_block(b, comps);
      blocks.push_back(std::move(b));
    }
    for (int k = 0; k < pd.N; ++k) {
      for (int j = 1; j <= pd.d; ++j) {
        Block b;
        b.kind = BlockKind::kCollocation;
        b.phase = p;
        b.segment = k;
        b.point = j;
        b.nout = pd.off_res + pd.n_res;
        add_rows(b, pd.nv);
        b.row.push_back(-1);  // running cost
        add_rows(b, pd.n_path);
        // The manifold's equalities, unless bounds fix the whole node (the final state): a
        // row on fixed variables alone would be empty for the solver and break LICQ.
        const int var0 = pd.state_var[k * pd.d + j];
        bool fixed = true;
        for (int i = 0; i < pd.nv; ++i) fixed = fixed && xl[var0 + i] == xu[var0 + i];
        if (fixed) b.row.insert(b.row.end(), pd.n_amb, -1);
        else add_rows(b, pd.n_amb);
        b.row.insert(b.row.end(), pd.n_res, -1);  // objective residuals
        b.res_out = pd.off_res;
        b.n_res = pd.n_res;
        std::vector<std::vector<std::pair<int, double>>> comps;
        state_comps(pd, k * pd.d + j, comps);
        std::vector<std::pair<int, double>> nodes;
        for (int i = 0; i <= pd.du; ++i)
          if (pd.Iu(j - 1, i) != 0.0) nodes.emplace_back(k * pd.du + i, pd.Iu(j - 1, i));
        control_comps(pd, nodes, comps);
        for (int i = 0; i < pd.n_amb; ++i) comps.push_back({{pd.mu_var[k * pd.d + j - 1] + i, 1.0}});
        make_block(b, comps);
        blocks.push_back(std::move(b));
      }
    }
    if (!ph.terminal_costs.empty()) {
      Block b;
      b.kind = BlockKind::kTerminal;
      b.phase = p;
      b.nout = 1 + pd.n_res_terminal;
      b.row.assign(b.nout, -1);
      b.res_out = 1;
      b.n_res = pd.n_res_terminal;
      std::vector<std::vector<std::pair<int, double>>> comps;
      state_comps(pd, pd.N * pd.d, comps);
      if (pd.T_index >= 0) comps.push_back({{pd.T_index, 1.0}});
      else comps.push_back({});
      make_block(b, comps);
      blocks.push_back(std::move(b));
    }
    if (p + 1 < np) {
      Block b;
      b.kind = BlockKind::kLinkage;
      b.phase = p;
      b.other = p + 1;
      b.nout = P[p + 1].nv;
      add_rows(b, b.nout);
      std::vector<std::vector<std::pair<int, double>>> comps;
      state_comps(pd, pd.N * pd.d, comps);
      make_block(b, comps);
      blocks.push_back(std::move(b));
    }
  }
  for (std::size_t bi = 0; bi < problem.boundary.size(); ++bi) {
    const BoundaryEntry& be = problem.boundary[bi];
    Block b;
    b.kind = BlockKind::kBoundary;
    b.phase = be.points.front().phase;
    b.other = static_cast<int>(bi);
    b.nout = be.term->size();
    add_rows(b, b.nout);
    std::vector<std::vector<std::pair<int, double>>> comps;
    std::size_t total_nx = 0;
    for (const auto& pt : be.points) {
      const PhaseData& pk = P[pt.phase];
      state_comps(pk, pt.side == EventSide::kStart ? 0 : pk.N * pk.d, comps);
      total_nx += pk.nx;
    }
    pool_size = std::max(pool_size, total_nx + 8);
    make_block(b, comps);
    blocks.push_back(std::move(b));
  }
  m = row;
  row_bounds();

  pool_d.resize(pool_size);
  pool_1.resize(pool_size);
  pool_2.resize(pool_size);
  if (like != nullptr && same_shape(*like)) {
    reused = true;
    structure_id = like->structure_id;
    jac.adopt(like->jac);
    hess.adopt(like->hess);
    res_jac.adopt(like->res_jac);
    n_res = like->n_res;
    row_block = like->row_block;
    for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
      Block& b = blocks[bi];
      const Block& o = like->blocks[bi];
      b.ix = o.ix;
    }
    return;
  }
  // Sparsity: block parts, then the kind-specific linear parts.
  structure_id = Nlp::new_structure_id();
  row_block.assign(m, -1);
  for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
    Block& b = blocks[bi];
    b.ix = std::make_shared<Block::Index>();
    index_block(b);
    for (int r : b.row)
      if (r >= 0) row_block[r] = static_cast<int>(bi);
    const PhaseData& pd = P[b.phase];
    const int nv = static_cast<int>(b.vars.size());
    if (b.kind == BlockKind::kCollocation) {
      b.ix->jac_extra.assign((pd.d + 1) * pd.nv, -1);
      for (int i = 0; i <= pd.d; ++i)
        for (int r = 0; r < pd.nv; ++r)
          b.ix->jac_extra[i * pd.nv + r] = jac.get(b.row[r], pd.state_var[b.segment * pd.d + i] + r);
      if (pd.T_index >= 0) {
        for (int r = 0; r < pd.nv; ++r) b.ix->jac_T.push_back(jac.get(b.row[r], pd.T_index));
        for (int c = 0; c < nv; ++c) b.ix->hess_T.push_back(hess.lower(pd.T_index, b.vars[c]));
      }
    } else if (b.kind == BlockKind::kLinkage) {
      const PhaseData& next = P[b.other];
      for (int r = 0; r < next.nv; ++r) b.ix->jac_extra.push_back(jac.get(b.row[r], next.state_var[0] + r));
    }
    if (b.n_res > 0) {
      b.ix->res_begin = n_res;
      for (int r = 0; r < b.n_res; ++r)
        for (int c = 0; c < nv; ++c) b.ix->res_jac_idx.push_back(res_jac.get(n_res + r, b.vars[c]));
      if (b.kind == BlockKind::kCollocation && pd.T_index >= 0)
        for (int r = 0; r < b.n_res; ++r) b.ix->res_jac_idx.push_back(res_jac.get(n_res + r, pd.T_index));
      n_res += b.n_res;
    }
  }
}

void LgrTranscription::Impl::phase_values(PhaseData& pd) {
  const Phase& ph = *pd.ph;
  pd.label = "phase '" + (ph.name.empty() ? std::to_string(&pd - P.data()) : ph.name) + "'";
  pd.frac = ph.segment_fractions.empty() ? std::vector<double>(pd.N, 1.0) : ph.segment_fractions;
  double total = 0;
  for (double f : pd.frac) total += f;
  pd.cum.assign(pd.N, 0.0);
  double acc = 0;
  for (int k = 0; k < pd.N; ++k) {
    pd.frac[k] /= total;
    pd.cum[k] = acc;
    acc += pd.frac[k];
  }
  pd.T_fixed = ph.duration.value;
  if (pd.data_of != ph.dynamics.get()) {
    pd.data = ph.dynamics->create_data();
    pd.data_of = ph.dynamics.get();
  }
  build_guess(pd);
}

void LgrTranscription::Impl::variable_values() {
  xl.assign(n, -kInfinity);
  xu.assign(n, kInfinity);
  x_init.assign(n, 0.0);
  for (PhaseData& pd : P) {
    const Phase& ph = *pd.ph;
    const int nstate = pd.N * pd.d + 1;
    for (int g = 0; g < nstate; ++g) {
      const int k = std::min(g / pd.d, pd.N - 1);
      const double tau = pd.seg.nodes[g - k * pd.d];
      const double s = pd.cum[k] + pd.frac[k] * tau;
      guess_state(pd, s, &x_init[pd.state_var[g]]);
      state_bounds(pd, &xl[pd.state_var[g]], &xu[pd.state_var[g]]);
    }
    for (int c = 0; c <= pd.N * pd.du; ++c) {
      if (pd.control_var[c] < 0) continue;
      const int k = std::min(c / pd.du, pd.N - 1);
      const double tau = pd.unodes[c - k * pd.du];
      guess_control(pd, pd.cum[k] + pd.frac[k] * tau, &x_init[pd.control_var[c]]);
      for (int i = 0; i < pd.nu; ++i) {
        if (!ph.control_lower.empty()) xl[pd.control_var[c] + i] = ph.control_lower[i];
        if (!ph.control_upper.empty()) xu[pd.control_var[c] + i] = ph.control_upper[i];
      }
    }
    if (pd.T_index >= 0) {
      xl[pd.T_index] = ph.duration.lower;
      xu[pd.T_index] = ph.duration.upper;
      x_init[pd.T_index] = ph.duration.value;
    }
  }
  // Fixed states become bounds on the variables of their node.
  for (const FixedState& f : problem.fixed_states) {
    const int v0 = node_variable(f);
    fix_state(f, &xl[v0], &xu[v0]);
  }
  for (int i = 0; i < n; ++i) x_init[i] = std::min(std::max(x_init[i], xl[i]), xu[i]);
}

// Defects, linkages and manifold equalities are equalities to zero; the terms' rows take
// their own bounds, in the order the blocks list their rows.
void LgrTranscription::Impl::row_bounds() {
  gl.assign(m, 0.0);
  gu.assign(m, 0.0);
  auto put = [&](const Block& b, int out, const std::vector<double>& lo, const std::vector<double>& hi) {
    for (std::size_t r = 0; r < lo.size(); ++r, ++out) {
      gl[b.row[out]] = lo[r];
      gu[b.row[out]] = hi[r];
    }
    return out;
  };
  for (const Block& b : blocks) {
    int out = 0;
    if (b.kind == BlockKind::kStartPath) {
      for (const auto& c : P[b.phase].ph->path_constraints)
        if (c.include_start) out = put(b, out, c.term->lower(), c.term->upper());
    } else if (b.kind == BlockKind::kCollocation) {
      out = P[b.phase].nv + 1;
      for (const auto& c : P[b.phase].ph->path_constraints) out = put(b, out, c.term->lower(), c.term->upper());
    } else if (b.kind == BlockKind::kBoundary) {
      const BoundaryConstraint& t = *problem.boundary[b.other].term;
      put(b, out, t.lower(), t.upper());
    }
  }
}

bool LgrTranscription::Impl::fits(const Problem& q) const {
  if (q.phases.size() != P.size() || q.boundary.size() != problem.boundary.size()) return false;
  for (std::size_t p = 0; p < P.size(); ++p) {
    const PhaseData& pd = P[p];
    const Phase &a = q.phases[p], &b = problem.phases[p];
    // A normalized phase's rows depend on which nodes its fixed states fix whole.
    if (pd.ambient || a.tangent_ode != pd.form || a.dynamics->nx() != pd.nx || a.dynamics->ndx() != pd.ndx ||
        a.dynamics->nu() != pd.nu || a.segments != pd.N || a.state_degree != pd.d ||
        a.effective_control_degree() != pd.du || a.duration.free != (pd.T_index >= 0) ||
        a.path_constraints.size() != b.path_constraints.size() ||
        a.terminal_costs.empty() != b.terminal_costs.empty())
      return false;
    for (std::size_t c = 0; c < a.path_constraints.size(); ++c)
      if (a.path_constraints[c].term->size() != b.path_constraints[c].term->size() ||
          a.path_constraints[c].include_start != b.path_constraints[c].include_start)
        return false;
    int n_res = 0, n_res_terminal = 0;
    for (const auto& c : a.running_costs) n_res += c.term->num_residuals();
    for (const auto& c : a.terminal_costs) n_res_terminal += c.term->num_residuals();
    if (n_res != pd.n_res || n_res_terminal != pd.n_res_terminal) return false;
  }
  for (std::size_t i = 0; i < q.boundary.size(); ++i) {
    const BoundaryEntry &a = q.boundary[i], &b = problem.boundary[i];
    if (a.term->size() != b.term->size() || a.points.size() != b.points.size()) return false;
    for (std::size_t k = 0; k < a.points.size(); ++k)
      if (a.points[k].phase != b.points[k].phase || a.points[k].side != b.points[k].side) return false;
  }
  return true;
}

void LgrTranscription::Impl::build_guess(PhaseData& pd) {
  const Phase& ph = *pd.ph;
  const Manifold& man = *ph.manifold;
  const PhaseGuess& g = ph.guess;
  const int p = static_cast<int>(&pd - P.data());
  // Default guess: the fixed start and end states where the problem gives them, interpolated
  // linearly in the tangent space of the reference; the identity elsewhere.
  std::vector<double> start(pd.nx), end;
  man.identity(start.data());
  auto apply_ambient = [&](std::vector<double>& x, EventSide side) {
    for (const auto& f : problem.fixed_states) {
      if (f.point.phase != p || f.point.side != side || f.tangent) continue;
      for (int a = 0; a < pd.nx; ++a)
        if (!std::isnan(f.value[a])) x[a] = f.value[a];
    }
  };
  apply_ambient(start, EventSide::kStart);
  end = start;
  apply_ambient(end, EventSide::kEnd);

  if (!ph.reference.empty()) pd.x0 = ph.reference;
  else if (!g.x.empty()) pd.x0 = g.x.front();
  else pd.x0 = start;

  std::vector<double> dx(pd.ndx);
  pd.guess_dx.clear();
  pd.guess_u.clear();
  if (!g.x.empty()) {
    pd.guess_s = g.s;
    for (const auto& x : g.x) {
      man.minus(x.data(), pd.x0.data(), dx.data(), nullptr, nullptr);
      pd.guess_dx.push_back(dx);
    }
  } else {
    pd.guess_s = {0.0, 1.0};
    for (const auto* x : {&start, &end}) {
      man.minus(x->data(), pd.x0.data(), dx.data(), nullptr, nullptr);
      pd.guess_dx.push_back(dx);
    }
    // Tangent fixed states say the way to go (e.g. the long way round).
    for (const auto& f : problem.fixed_states) {
      if (f.point.phase != p || !f.tangent) continue;
      auto& target = pd.guess_dx[f.point.side == EventSide::kStart ? 0 : 1];
      for (int i = 0; i < pd.ndx; ++i)
        if (!std::isnan(f.value[i])) target[i] = f.value[i];
    }
  }
  if (!g.u.empty()) pd.guess_u = g.u;
}

void LgrTranscription::Impl::state_bounds(const PhaseData& pd, double* lo, double* hi) const {
  const Phase& ph = *pd.ph;
  for (int i = 0; i < pd.ndx; ++i) {
    const int a = ph.manifold->euclidean_coordinate(i);
    if (a < 0) continue;
    const int v = pd.ambient ? a : i;
    const double shift = pd.ambient ? 0.0 : pd.x0[a];
    if (!ph.state_lower.empty()) lo[v] = ph.state_lower[a] - shift;
    if (!ph.state_upper.empty()) hi[v] = ph.state_upper[a] - shift;
  }
}

int LgrTranscription::Impl::node_variable(const FixedState& f) const {
  const PhaseData& pd = P[f.point.phase];
  return pd.state_var[f.point.side == EventSide::kStart ? 0 : pd.N * pd.d];
}

void LgrTranscription::Impl::fix_state(const FixedState& f, const double* lo, const double* hi) {
  const PhaseData& pd = P[f.point.phase];
  const int v0 = node_variable(f);
  std::vector<double> fixed;  // per variable of the node; NaN = free
  fixed_node_values(pd, f, &fixed);
  for (int i = 0; i < pd.nv; ++i) {
    if (std::isnan(fixed[i])) continue;
    const int var = v0 + i;
    if (fixed[i] < lo[i] - 1e-12 || fixed[i] > hi[i] + 1e-12)
      throw Error("fixed state '" + f.name + "' violates the state bounds of " + pd.label +
                  " (variable " + std::to_string(i) + ")");
    xl[var] = xu[var] = x_init[var] = fixed[i];
  }
}

void LgrTranscription::Impl::fixed_node_values(const PhaseData& pd, const FixedState& f,
                                               std::vector<double>* out) const {
  const Manifold& man = *pd.ph->manifold;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<bool> euclid_ambient(pd.nx, false);
  for (int i = 0; i < pd.ndx; ++i)
    if (man.euclidean_coordinate(i) >= 0) euclid_ambient[man.euclidean_coordinate(i)] = true;
  auto check_together = [&](int given, int missing) {
    if (given > 0 && missing > 0)
      throw Error("fixed state '" + f.name + "': the non-Euclidean coordinates of " + man.name() +
                  " must be given all together");
  };
  // The tangent value of the node (dx in the reference chart), NaN where free.
  std::vector<double> dx(pd.ndx, nan);
  if (f.tangent) {
    dx = f.value;
    int given = 0, missing = 0;
    for (int i = 0; i < pd.ndx; ++i)
      if (man.euclidean_coordinate(i) < 0) (std::isnan(dx[i]) ? missing : given)++;
    if (pd.ambient) check_together(given, missing);
  } else {
    int given = 0, missing = 0;
    std::vector<double> filled = f.value;
    for (int a = 0; a < pd.nx; ++a) {
      if (!euclid_ambient[a]) (std::isnan(f.value[a]) ? missing : given)++;
      if (std::isnan(filled[a])) filled[a] = pd.x0[a];
    }
    check_together(given, missing);
    if (pd.ambient) {
      *out = f.value;  // ambient variables: each given coordinate is a bound
      return;
    }
    // y (-) x0 in the reference chart; on a product, each block depends on its own coordinates.
    std::vector<double> d(pd.ndx);
    man.minus(filled.data(), pd.x0.data(), d.data(), nullptr, nullptr);
    for (int i = 0; i < pd.ndx; ++i) {
      const int a = man.euclidean_coordinate(i);
      const bool known = a >= 0 ? !std::isnan(f.value[a]) : given > 0;
      if (known) dx[i] = d[i];
    }
  }
  if (!pd.ambient) {
    *out = dx;
    return;
  }
  // Ambient variables from a tangent value: x0 (+) dx, free coordinates left free.
  std::vector<double> full(pd.ndx), x(pd.nx);
  for (int i = 0; i < pd.ndx; ++i) full[i] = std::isnan(dx[i]) ? 0.0 : dx[i];
  man.plus(pd.x0.data(), full.data(), x.data(), nullptr, nullptr);
  out->assign(pd.nx, nan);
  for (int i = 0; i < pd.ndx; ++i) {
    const int a = man.euclidean_coordinate(i);
    if (a >= 0 && !std::isnan(dx[i])) (*out)[a] = x[a];
  }
  bool others_given = false;
  for (int i = 0; i < pd.ndx; ++i)
    if (man.euclidean_coordinate(i) < 0 && !std::isnan(dx[i])) others_given = true;
  for (int a = 0; a < pd.nx; ++a)
    if (!euclid_ambient[a] && others_given) (*out)[a] = x[a];
}

namespace {
// Piecewise-linear interpolation of samples at increasing s (constant outside).
void interpolate(const std::vector<double>& s, const std::vector<std::vector<double>>& v,
                 double at, double* out) {
  const std::size_t n = v.front().size();
  if (s.size() == 1 || at <= s.front()) {
    std::copy(v.front().begin(), v.front().end(), out);
    return;
  }
  if (at >= s.back()) {
    std::copy(v.back().begin(), v.back().end(), out);
    return;
  }
  std::size_t i = std::upper_bound(s.begin(), s.end(), at) - s.begin() - 1;
  const double w = (at - s[i]) / (s[i + 1] - s[i]);
  for (std::size_t k = 0; k < n; ++k) out[k] = (1 - w) * v[i][k] + w * v[i + 1][k];
}
}  // namespace

void LgrTranscription::Impl::guess_state(const PhaseData& pd, double s, double* vars) const {
  if (!pd.ambient) {
    interpolate(pd.guess_s, pd.guess_dx, s, vars);
    return;
  }
  std::vector<double> dx(pd.ndx);
  interpolate(pd.guess_s, pd.guess_dx, s, dx.data());
  pd.ph->manifold->plus(pd.x0.data(), dx.data(), vars, nullptr, nullptr);
}

void LgrTranscription::Impl::guess_control(const PhaseData& pd, double s, double* u) const {
  if (!pd.guess_u.empty()) {
    interpolate(pd.ph->guess.s, pd.guess_u, s, u);
    return;
  }
  for (int i = 0; i < pd.nu; ++i) u[i] = 0.0;
}

// ---------------------------------------------------------------------------------------
// Evaluation.

void LgrTranscription::Impl::refresh_times(const double* x) {
  double t = problem.start_time;
  for (auto& pd : P) {
    pd.t0 = t;
    pd.T = pd.T_index >= 0 ? x[pd.T_index] : pd.T_fixed;
    t += pd.T;
  }
}

void LgrTranscription::Impl::load_z(Block& b, const double* x) const {
  const int nv = static_cast<int>(b.vars.size());
  if (b.identity_z) {
    for (int i = 0; i < b.nz; ++i) b.z[i] = x[b.vars[i]];
  } else {
    for (int i = 0; i < b.nz; ++i) {
      double s = 0;
      for (int c = 0; c < nv; ++c) s += b.Z(i, c) * x[b.vars[c]];
      b.z[i] = s;
    }
  }
  // A fixed duration enters the terminal block as a constant.
  if (b.kind == BlockKind::kTerminal && P[b.phase].T_index < 0) b.z[b.nz - 1] = P[b.phase].T_fixed;
}

std::string LgrTranscription::Impl::describe_block(const Block& b, int output) const {
  const PhaseData& pd = P[b.phase];
  const Phase& ph = *pd.ph;
  std::ostringstream os;
  switch (b.kind) {
    case BlockKind::kCollocation: {
      os << pd.label << ", segment " << b.segment << ", collocation point " << b.point
         << " (t = " << point_time(pd, b.segment, pd.seg.nodes[b.point]) << "): ";
      if (output < 0) os << "evaluation";
      else if (output < pd.nv)
        os << "dynamics '" << (ph.dynamics_name.empty() ? std::string("?") : ph.dynamics_name)
           << "' (state rate " << output << ")";
      else if (output == pd.nv) os << "running cost";
      else if (output > pd.nv + pd.n_path) os << "manifold equality " << output - pd.nv - pd.n_path - 1;
      else {
        int o = output - pd.nv - 1;
        for (const auto& c : ph.path_constraints) {
          if (o < c.term->size()) {
            os << "path constraint '" << c.name << "' row " << o;
            break;
          }
          o -= c.term->size();
        }
      }
      break;
    }
    case BlockKind::kStartPath:
      os << pd.label << ", start (t = " << pd.t0 << "): path constraint row " << output;
      break;
    case BlockKind::kTerminal:
      os << pd.label << ", end: terminal cost";
      break;
    case BlockKind::kLinkage:
      os << pd.label << " -> " << P[b.other].label << ": jump/linkage row " << output;
      break;
    case BlockKind::kBoundary:
      os << "boundary constraint '" << problem.boundary[b.other].name << "' row " << output;
      break;
  }
  return os.str();
}

bool LgrTranscription::Impl::ensure_values(const double* x) {
  if (values_valid && std::memcmp(values_x.data(), x, sizeof(double) * n) == 0) return values_ok;
  values_x.assign(x, x + n);
  values_valid = true;
  values_ok = true;
  refresh_times(x);
  for (Block& b : blocks) {
    load_z(b, x);
    eval(b, b.z.data(), b.Fv.data());
    for (int r = 0; r < b.nout; ++r) {
      if (!std::isfinite(b.Fv[r])) {
        failure = "non-finite value at " + describe_block(b, r);
        values_ok = false;
        return false;
      }
    }
  }
  return true;
}

bool LgrTranscription::Impl::ensure_first(const double* x) {
  if (first_valid && std::memcmp(first_x.data(), x, sizeof(double) * n) == 0) return first_ok;
  first_x.assign(x, x + n);
  first_valid = true;
  first_ok = true;
  refresh_times(x);
  for (Block& b : blocks) {
    load_z(b, x);
    auto f = [&](const auto* z, auto* out) { eval(b, z, out); };
    // With Z the identity, Jv (row-major) is Jz itself, written there directly.
    const bool ok = b.identity_z
                        ? ad_jacobian(f, b.nz, b.nout, b.z.data(), b.F1.data(), b.Jv.data(), scratch, true)
                        : ad_jacobian(f, b.nz, b.nout, b.z.data(), b.F1.data(), b.Jz.data(), scratch);
    const int nv = static_cast<int>(b.vars.size());
    if (!b.identity_z) {
      Eigen::Map<const MatrixXd> Jz(b.Jz.data(), b.nout, b.nz);
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Jv(
          b.Jv.data(), b.nout, nv);
      Jv.noalias() = Jz * b.Z;
    }
    if (!ok) {
      int bad = -1;
      for (int r = 0; r < b.nout && bad < 0; ++r) {
        if (!std::isfinite(b.F1[r])) bad = r;
        for (int c = 0; c < b.nz && bad < 0; ++c)
          if (!std::isfinite(b.identity_z ? b.Jv[r * b.nz + c] : b.Jz[r + c * b.nout])) bad = r;
      }
      failure = "non-finite derivative at " + describe_block(b, bad);
      first_ok = false;
      return false;
    }
  }
  // The values at x are now known too.
  for (Block& b : blocks) b.Fv = b.F1;
  values_x = first_x;
  values_valid = true;
  values_ok = true;
  return true;
}

// ---------------------------------------------------------------------------------------

LgrTranscription::LgrTranscription(const Problem& problem)
    : impl_(std::make_unique<Impl>(problem, nullptr)) {}
LgrTranscription::LgrTranscription(const Problem& problem, const LgrTranscription* like)
    : impl_(std::make_unique<Impl>(problem, like != nullptr ? like->impl_.get() : nullptr)) {}
bool LgrTranscription::reused_structure() const { return impl_->reused; }

bool LgrTranscription::rebind(const Problem& problem) {
  Impl& I = *impl_;
  problem.validate();
  if (!I.fits(problem)) return false;
  I.problem = problem;  // the same number of phases: their storage stays where P points
  for (PhaseData& pd : I.P) {
    pd.ph = &I.problem.phases[&pd - I.P.data()];
    I.phase_values(pd);
  }
  I.variable_values();
  I.row_bounds();
  I.values_valid = I.first_valid = false;  // the same x has other values now
  I.failure.clear();
  return true;
}
std::uint64_t LgrTranscription::structure_id() const { return impl_->structure_id; }
LgrTranscription::~LgrTranscription() = default;

int LgrTranscription::num_variables() const { return impl_->n; }
int LgrTranscription::num_constraints() const { return impl_->m; }

void LgrTranscription::bounds(double* x_lower, double* x_upper, double* g_lower,
                              double* g_upper) const {
  std::copy(impl_->xl.begin(), impl_->xl.end(), x_lower);
  std::copy(impl_->xu.begin(), impl_->xu.end(), x_upper);
  std::copy(impl_->gl.begin(), impl_->gl.end(), g_lower);
  std::copy(impl_->gu.begin(), impl_->gu.end(), g_upper);
}

void LgrTranscription::initial_point(double* x) const {
  std::copy(impl_->x_init.begin(), impl_->x_init.end(), x);
}

bool LgrTranscription::objective(const double* x, double* f) {
  Impl& I = *impl_;
  if (!I.ensure_values(x)) return false;
  I.refresh_times(x);
  double sum = 0;
  for (const Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    if (b.kind == BlockKind::kCollocation)
      sum += pd.T * pd.frac[b.segment] * pd.seg.weights[b.point - 1] * b.Fv[pd.nv];
    else if (b.kind == BlockKind::kTerminal)
      sum += b.Fv[0];
  }
  *f = sum;
  return true;
}

bool LgrTranscription::gradient(const double* x, double* grad) {
  Impl& I = *impl_;
  if (!I.ensure_first(x)) return false;
  I.refresh_times(x);
  std::fill(grad, grad + I.n, 0.0);
  for (const Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    const int nv = static_cast<int>(b.vars.size());
    if (b.kind == BlockKind::kCollocation) {
      const double wq = pd.frac[b.segment] * pd.seg.weights[b.point - 1];
      for (int c = 0; c < nv; ++c) grad[b.vars[c]] += pd.T * wq * b.Jv[pd.nv * nv + c];
      if (pd.T_index >= 0) grad[pd.T_index] += wq * b.F1[pd.nv];
    } else if (b.kind == BlockKind::kTerminal) {
      for (int c = 0; c < nv; ++c) grad[b.vars[c]] += b.Jv[c];
    }
  }
  return true;
}

bool LgrTranscription::constraints(const double* x, double* g) {
  Impl& I = *impl_;
  if (!I.ensure_values(x)) return false;
  I.refresh_times(x);
  for (const Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    switch (b.kind) {
      case BlockKind::kCollocation: {
        const double h = pd.T * pd.frac[b.segment];
        for (int r = 0; r < pd.nv; ++r) {
          double s = -h * b.Fv[r];
          for (int i = 0; i <= pd.d; ++i)
            s += pd.seg.D(b.point - 1, i) * x[pd.state_var[b.segment * pd.d + i] + r];
          g[b.row[r]] = s;
        }
        for (int q = pd.nv + 1; q < b.nout; ++q)
          if (b.row[q] >= 0) g[b.row[q]] = b.Fv[q];
        break;
      }
      case BlockKind::kTerminal:
        break;
      case BlockKind::kLinkage: {
        const PhaseData& next = I.P[b.other];
        for (int r = 0; r < b.nout; ++r) g[b.row[r]] = b.Fv[r] - x[next.state_var[0] + r];
        break;
      }
      default:
        for (int r = 0; r < b.nout; ++r) g[b.row[r]] = b.Fv[r];
    }
  }
  return true;
}

int LgrTranscription::jacobian_nonzeros() const { return static_cast<int>(impl_->jac.size()); }

void LgrTranscription::jacobian_structure(int* rows, int* cols) const {
  std::copy(impl_->jac.rows().begin(), impl_->jac.rows().end(), rows);
  std::copy(impl_->jac.cols().begin(), impl_->jac.cols().end(), cols);
}

bool LgrTranscription::jacobian(const double* x, double* values) {
  Impl& I = *impl_;
  if (!I.ensure_first(x)) return false;
  I.refresh_times(x);
  std::fill(values, values + I.jac.size(), 0.0);
  for (const Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    const int nv = static_cast<int>(b.vars.size());
    double scale = 1.0;
    int scaled_rows = 0;
    if (b.kind == BlockKind::kCollocation) {
      scale = -pd.T * pd.frac[b.segment];
      scaled_rows = pd.nv;
      for (int i = 0; i <= pd.d; ++i)
        for (int r = 0; r < pd.nv; ++r)
          values[b.ix->jac_extra[i * pd.nv + r]] += pd.seg.D(b.point - 1, i);
      for (std::size_t r = 0; r < b.ix->jac_T.size(); ++r)
        values[b.ix->jac_T[r]] += -pd.frac[b.segment] * b.F1[r];
    } else if (b.kind == BlockKind::kLinkage) {
      for (int idx : b.ix->jac_extra) values[idx] += -1.0;
    }
    for (int r = 0; r < b.nout; ++r) {
      if (b.row[r] < 0) continue;
      const double s = r < scaled_rows ? scale : 1.0;
      for (int c = 0; c < nv; ++c) values[b.ix->jac_idx[r * nv + c]] += s * b.Jv[r * nv + c];
    }
  }
  return true;
}

int LgrTranscription::hessian_nonzeros() const { return static_cast<int>(impl_->hess.size()); }

void LgrTranscription::hessian_structure(int* rows, int* cols) const {
  std::copy(impl_->hess.rows().begin(), impl_->hess.rows().end(), rows);
  std::copy(impl_->hess.cols().begin(), impl_->hess.cols().end(), cols);
}

bool LgrTranscription::hessian(const double* x, double sigma, const double* lambda,
                               double* values) {
  Impl& I = *impl_;
  if (!I.ensure_first(x)) return false;
  I.refresh_times(x);
  std::fill(values, values + I.hess.size(), 0.0);
  for (Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    const int nv = static_cast<int>(b.vars.size());
    I.w_buf.assign(b.nout, 0.0);
    double* w = I.w_buf.data();
    if (b.kind == BlockKind::kCollocation) {
      const double h = pd.T * pd.frac[b.segment];
      const double wq = pd.seg.weights[b.point - 1];
      for (int r = 0; r < pd.nv; ++r) w[r] = -h * lambda[b.row[r]];
      w[pd.nv] = sigma * h * wq;
      for (int q = pd.nv + 1; q < b.nout; ++q) w[q] = b.row[q] >= 0 ? lambda[b.row[q]] : 0.0;
      // d^2/dT d(var): the defects and the cost are linear in T = h / frac.
      for (int c = 0; c < static_cast<int>(b.ix->hess_T.size()); ++c) {
        double s = sigma * wq * b.Jv[pd.nv * nv + c];
        for (int r = 0; r < pd.nv; ++r) s -= lambda[b.row[r]] * b.Jv[r * nv + c];
        values[b.ix->hess_T[c]] += pd.frac[b.segment] * s;
      }
    } else if (b.kind == BlockKind::kTerminal) {
      w[0] = sigma;
    } else {
      for (int r = 0; r < b.nout; ++r) w[r] = lambda[b.row[r]];
    }
    bool any = false;
    for (int r = 0; r < b.nout; ++r) any = any || w[r] != 0.0;
    if (!any) continue;
    I.load_z(b, x);
    I.hz_buf.resize(static_cast<std::size_t>(b.nz) * b.nz);
    auto f = [&](const auto* z, auto* out) { I.eval(b, z, out); };
    if (!ad_hessian(f, b.nz, b.nout, b.z.data(), w, I.hz_buf.data(), I.scratch)) {
      I.failure = "non-finite second derivative at " + I.describe_block(b, -1);
      return false;
    }
    // Hv = Z^T Hz Z into preallocated buffers (no allocation per evaluation once warm); with
    // Z the identity, Hv is Hz.
    if (!b.identity_z) {
      I.hzz_buf.resize(static_cast<std::size_t>(b.nz) * nv);
      I.hv_buf.resize(static_cast<std::size_t>(nv) * nv);
      Eigen::Map<const MatrixXd> Hz(I.hz_buf.data(), b.nz, b.nz);
      Eigen::Map<MatrixXd> HzZ(I.hzz_buf.data(), b.nz, nv);
      Eigen::Map<MatrixXd> Hv(I.hv_buf.data(), nv, nv);
      HzZ.noalias() = Hz * b.Z;
      Hv.noalias() = b.Z.transpose() * HzZ;
    }
    const Eigen::Map<const MatrixXd> Hb(b.identity_z ? I.hz_buf.data() : I.hv_buf.data(), nv, nv);
    for (int a = 0; a < nv; ++a)
      for (int c = 0; c <= a; ++c) values[b.ix->hess_idx[a * (a + 1) / 2 + c]] += Hb(a, c);
  }
  return true;
}

int LgrTranscription::num_residuals() const { return impl_->n_res; }

// Collocation residuals carry the quadrature weight: sqrt(h_k w_j) r, h_k = T f_k.
bool LgrTranscription::residuals(const double* x, double* r) {
  Impl& I = *impl_;
  if (!I.ensure_values(x)) return false;
  I.refresh_times(x);
  for (const Block& b : I.blocks) {
    if (b.n_res == 0) continue;
    const PhaseData& pd = I.P[b.phase];
    const double scale =
        b.kind == BlockKind::kCollocation
            ? std::sqrt(pd.T * pd.frac[b.segment] * pd.seg.weights[b.point - 1])
            : 1.0;
    for (int i = 0; i < b.n_res; ++i) r[b.ix->res_begin + i] = scale * b.Fv[b.res_out + i];
  }
  return true;
}

int LgrTranscription::residual_jacobian_nonzeros() const {
  return static_cast<int>(impl_->res_jac.size());
}

void LgrTranscription::residual_jacobian_structure(int* rows, int* cols) const {
  std::copy(impl_->res_jac.rows().begin(), impl_->res_jac.rows().end(), rows);
  std::copy(impl_->res_jac.cols().begin(), impl_->res_jac.cols().end(), cols);
}

bool LgrTranscription::residual_jacobian(const double* x, double* values) {
  Impl& I = *impl_;
  if (!I.ensure_first(x)) return false;
  I.refresh_times(x);
  std::fill(values, values + I.res_jac.size(), 0.0);
  for (const Block& b : I.blocks) {
    if (b.n_res == 0) continue;
    const PhaseData& pd = I.P[b.phase];
    const int nv = static_cast<int>(b.vars.size());
    const bool colloc = b.kind == BlockKind::kCollocation;
    const double fw = colloc ? pd.frac[b.segment] * pd.seg.weights[b.point - 1] : 1.0;
    const double scale = colloc ? std::sqrt(pd.T * fw) : 1.0;
    for (int i = 0; i < b.n_res; ++i)
      for (int c = 0; c < nv; ++c)
        values[b.ix->res_jac_idx[i * nv + c]] += scale * b.Jv[(b.res_out + i) * nv + c];
    if (colloc && pd.T_index >= 0) {
      // d/dT sqrt(T f w) r = sqrt(f w) / (2 sqrt(T)) r
      const double dscale = 0.5 * std::sqrt(fw / pd.T);
      for (int i = 0; i < b.n_res; ++i)
        values[b.ix->res_jac_idx[b.n_res * nv + i]] += dscale * b.F1[b.res_out + i];
    }
  }
  return true;
}

bool LgrTranscription::stage_structure(StageStructure* out, std::string* why_not) const {
  out->stages.clear();
  for (const PhaseData& pd : impl_->P) {
    std::string reason;
    if (pd.T_index >= 0) reason = "its duration is free";
    else if (pd.ambient) reason = "it is normalized";
    if (!reason.empty()) {
      *why_not = pd.label + " has no stage structure: " + reason;
      out->stages.clear();
      return false;
    }
  }
  auto node = [](const PhaseData& pd, int g) {
    std::vector<int> v(pd.nv);
    for (int i = 0; i < pd.nv; ++i) v[i] = pd.state_var[g] + i;
    return v;
  };
  const int np = static_cast<int>(impl_->P.size());
  std::vector<int> segment_stage;  // first stage of each phase
  for (int p = 0; p < np; ++p) {
    const PhaseData& pd = impl_->P[p];
    segment_stage.push_back(static_cast<int>(out->stages.size()));
    const std::string name = pd.ph->name.empty() ? std::to_string(p) : pd.ph->name;
    // Below the state degree a segment's first control node is the last one of the segment
    // before (layout()): the knot carries it (StageStructure). The phase's first is a control.
    const bool shared = pd.du < pd.d;
    for (int k = 0; k < pd.N; ++k) {
      StageStructure::Stage st;
      st.label = name + "/" + std::to_string(k);
      st.state = node(pd, k * pd.d);
      if (shared && k > 0)
        for (int c = 0; c < pd.nu; ++c) st.state.push_back(pd.control_var[k * pd.du] + c);
      for (int i = shared && k == 0 ? 0 : 1; i <= pd.du; ++i)
        for (int c = 0; c < pd.nu; ++c) st.controls.push_back(pd.control_var[k * pd.du + i] + c);
      for (int i = 1; i < pd.d; ++i)
        for (int v : node(pd, k * pd.d + i)) st.interior.push_back(v);
      out->stages.push_back(std::move(st));
    }
    StageStructure::Stage end;
    end.label = name + "/end";
    end.state = node(pd, pd.N * pd.d);
    out->stages.push_back(std::move(end));
  }
  // Transition rows: the defects of each collocation block, and the linkages.
  for (const Block& b : impl_->blocks) {
    const PhaseData& pd = impl_->P[b.phase];
    if (b.kind == BlockKind::kCollocation) {
      auto& t = out->stages[segment_stage[b.phase] + b.segment].transition;
      t.insert(t.end(), b.row.begin(), b.row.begin() + pd.nv);
    } else if (b.kind == BlockKind::kLinkage) {
      auto& t = out->stages[segment_stage[b.phase] + pd.N].transition;
      t.insert(t.end(), b.row.begin(), b.row.end());
    }
  }
  return true;
}

namespace {

std::string phase_key(const Phase& ph, std::size_t p) { return ph.name.empty() ? "#" + std::to_string(p) : ph.name; }

// Two phases whose variables and rows are laid out alike (layout()).
bool alike(const PhaseData& a, const PhaseData& b) {
  if (a.nx != b.nx || a.nv != b.nv || a.nu != b.nu || a.N != b.N || a.d != b.d || a.du != b.du ||
      a.form != b.form || (a.T_index < 0) != (b.T_index < 0) || a.var_end - a.var_begin != b.var_end - b.var_begin ||
      a.ph->path_constraints.size() != b.ph->path_constraints.size())
    return false;
  for (std::size_t i = 0; i < a.ph->path_constraints.size(); ++i) {
    const PathConstraintEntry &x = a.ph->path_constraints[i], &y = b.ph->path_constraints[i];
    if (typeid(*x.term) != typeid(*y.term) || x.include_start != y.include_start || x.term->size() != y.term->size())
      return false;
  }
  return true;
}

}  // namespace

LgrTranscription::Correspondence LgrTranscription::correspondence(const LgrTranscription& earlier) const {
  const Impl &now = *impl_, &old = *earlier.impl_;
  Correspondence c;
  c.variables.assign(now.n, -1);
  c.constraints.assign(now.m, -1);
  // Phases: by name, where the earlier problem has exactly one of that name.
  std::unordered_map<std::string, int> by_name;
  for (std::size_t q = 0; q < old.P.size(); ++q) {
    const auto [it, fresh] = by_name.emplace(phase_key(*old.P[q].ph, q), static_cast<int>(q));
    if (!fresh) it->second = -1;
  }
  std::vector<int> phase(now.P.size(), -1);
  for (std::size_t p = 0; p < now.P.size(); ++p) {
    const auto it = by_name.find(phase_key(*now.P[p].ph, p));
    if (it == by_name.end() || it->second < 0 || !alike(now.P[p], old.P[it->second])) continue;
    phase[p] = it->second;
    const PhaseData &a = now.P[p], &b = old.P[it->second];
    for (int i = a.var_begin; i < a.var_end; ++i) c.variables[i] = b.var_begin + (i - a.var_begin);
  }
  // Blocks of corresponding phases (a linkage: both of its phases; a boundary constraint:
  // its type, size and every point), row by row.
  auto same_points = [&](const BoundaryEntry& x, const BoundaryEntry& y) {
    if (typeid(*x.term) != typeid(*y.term) || x.term->size() != y.term->size() || x.points.size() != y.points.size())
      return false;
    for (std::size_t k = 0; k < x.points.size(); ++k)
      if (phase[x.points[k].phase] != y.points[k].phase || x.points[k].side != y.points[k].side) return false;
    return true;
  };
  auto matches = [&](const Block& b, const Block& o) {
    if (b.kind != o.kind || phase[b.phase] != o.phase || b.segment != o.segment || b.point != o.point) return false;
    if (b.kind == BlockKind::kLinkage) return phase[b.other] == o.other;
    if (b.kind == BlockKind::kBoundary)
      return same_points(now.problem.boundary[b.other], old.problem.boundary[o.other]);
    return true;
  };
  std::size_t from = 0;  // blocks come in time order in both: search on from the last match
  for (const Block& b : now.blocks) {
    if (phase[b.phase] < 0) continue;
    std::size_t k = 0;
    for (; k < old.blocks.size(); ++k)
      if (matches(b, old.blocks[(from + k) % old.blocks.size()])) break;
    if (k == old.blocks.size()) continue;
    from = (from + k) % old.blocks.size();
    const Block& o = old.blocks[from];
    if (o.row.size() != b.row.size()) continue;
    for (std::size_t r = 0; r < b.row.size(); ++r)
      if (b.row[r] >= 0 && o.row[r] >= 0) c.constraints[b.row[r]] = o.row[r];
  }
  return c;
}

std::string LgrTranscription::failure_message() const { return impl_->failure; }

std::string LgrTranscription::variable_name(int i) const {
  const Impl& I = *impl_;
  for (const PhaseData& pd : I.P) {
    if (i < pd.var_begin || i >= pd.var_end) continue;
    if (i == pd.T_index) return pd.label + " duration";
    for (std::size_t g = 0; g < pd.state_var.size(); ++g)
      if (i >= pd.state_var[g] && i < pd.state_var[g] + pd.nv)
        return pd.label + " state node " + std::to_string(g) + (pd.ambient ? " ambient " : " tangent ") +
               std::to_string(i - pd.state_var[g]);
    for (std::size_t c = 0; c < pd.control_var.size(); ++c)
      if (pd.control_var[c] >= 0 && i >= pd.control_var[c] && i < pd.control_var[c] + pd.nu)
        return pd.label + " control node " + std::to_string(c) + " " +
               pd.ph->dynamics->control_names()[i - pd.control_var[c]];
  }
  return Nlp::variable_name(i);
}

std::string LgrTranscription::constraint_name(int j) const {
  const Impl& I = *impl_;
  if (j < 0 || j >= I.m || I.row_block[j] < 0) return Nlp::constraint_name(j);
  const Block& b = I.blocks[I.row_block[j]];
  int output = 0;
  for (int r = 0; r < b.nout; ++r)
    if (b.row[r] == j) output = r;
  return I.describe_block(b, output);
}

LgrTranscription::Counts LgrTranscription::counts() const {
  Counts c;
  for (const PhaseData& pd : impl_->P) {
    c.state_variables += pd.nv * (pd.N * pd.d + 1);
    c.control_variables += pd.nu * (pd.N * pd.du + (pd.has_initial_control ? 1 : 0));
    c.duration_variables += pd.T_index >= 0 ? 1 : 0;
    c.normal_velocity_variables += pd.N * pd.d * pd.n_amb;
    c.defect_constraints += pd.N * pd.d * pd.nv;

    c.path_constraints += pd.N * pd.d * pd.n_path + pd.n_path_start;
  }
  for (const Block& b : impl_->blocks) {
    if (b.kind == BlockKind::kLinkage) c.linkage_constraints += b.nout;
    if (b.kind == BlockKind::kBoundary) c.boundary_constraints += b.nout;
    if (b.kind == BlockKind::kCollocation) {
      const PhaseData& pd = impl_->P[b.phase];
      for (int q = pd.off_amb; q < pd.off_amb + pd.n_amb; ++q) c.manifold_constraints += b.row[q] >= 0;
    }
  }
  return c;
}

std::vector<double> LgrTranscription::durations(const double* x) const {
  std::vector<double> out;
  for (const PhaseData& pd : impl_->P) out.push_back(pd.T_index >= 0 ? x[pd.T_index] : pd.T_fixed);
  return out;
}

const Problem& LgrTranscription::problem() const { return impl_->problem; }

void LgrTranscription::set_fixed_state(std::size_t index, const std::vector<double>& value) {
  Impl& m = *impl_;
  const std::size_t count = m.problem.fixed_states.size();
  if (index >= count)
    throw Error("set_fixed_state: there is no fixed state " + std::to_string(index) + " (the problem has " +
                std::to_string(count) + ")");
  FixedState f = m.problem.fixed_states[index];
  if (value.size() != f.value.size())
    throw Error("set_fixed_state: '" + f.name + "' has " + std::to_string(f.value.size()) + " entries, got " +
                std::to_string(value.size()));
  for (std::size_t i = 0; i < value.size(); ++i)
    if (std::isnan(value[i]) != std::isnan(f.value[i]))
      throw Error("set_fixed_state: entry " + std::to_string(i) + " of '" + f.name +
                  "' would change between free and fixed, which changes the NLP's structure");
  f.value = value;
  // The node's bounds without the fixed state: the state bounds in the reference chart.
  const PhaseData& pd = m.P[f.point.phase];
  std::vector<double> lo(pd.nv, -kInfinity), hi(pd.nv, kInfinity);
  m.state_bounds(pd, lo.data(), hi.data());
  m.fix_state(f, lo.data(), hi.data());
  m.problem.fixed_states[index].value = value;
}

void LgrTranscription::Impl::segment_controls(const PhaseData& pd, const double* x, int k,
                                              MatrixXd* U) const {
  U->resize(pd.du + 1, pd.nu);
  for (int i = 0; i <= pd.du; ++i) {
    const int node = k * pd.du + i;
    if (pd.control_var[node] >= 0) {
      for (int r = 0; r < pd.nu; ++r) (*U)(i, r) = x[pd.control_var[node] + r];
    } else {
      for (int r = 0; r < pd.nu; ++r) {
        double s = 0;
        for (const auto& [nd, coef] : pd.start_ctrl) s += coef * x[pd.control_var[nd] + r];
        (*U)(i, r) = s;
      }
    }
  }
}

PhaseTrajectory LgrTranscription::Impl::sample(int p, const double* x, bool dense,
                                               int samples) const {
  const PhaseData& pd = P[p];
  const Phase& ph = *pd.ph;
  PhaseTrajectory out;
  out.name = ph.name;
  out.state_names = ph.dynamics->state_names();
  out.control_names = ph.dynamics->control_names();
  double t0 = problem.start_time;
  for (int q = 0; q < p; ++q) t0 += P[q].T_index >= 0 ? x[P[q].T_index] : P[q].T_fixed;
  const double T = pd.T_index >= 0 ? x[pd.T_index] : pd.T_fixed;
  std::vector<double> xs(pd.nx), dx(pd.nv), us(pd.nu);
  MatrixXd U;
  auto emit = [&](double t) {
    out.t.push_back(t);
    out.x.push_back(xs);
    out.u.push_back(us);
  };
  for (int k = 0; k < pd.N; ++k) {
    segment_controls(pd, x, k, &U);
    std::vector<double> taus;
    if (dense) {
      const int count = samples + (k == pd.N - 1 ? 1 : 0);
      for (int s = 0; s < count; ++s) taus.push_back(static_cast<double>(s) / samples);
    } else {
      if (k == 0) taus.push_back(0.0);
      for (int j = 1; j <= pd.d; ++j) taus.push_back(pd.seg.nodes[j]);
    }
    const MatrixXd Es = interpolation_matrix(pd.seg.nodes, taus);
    const MatrixXd Eu = interpolation_matrix(pd.unodes, taus);
    for (std::size_t s = 0; s < taus.size(); ++s) {
      for (int r = 0; r < pd.nv; ++r) {
        double v = 0;
        for (int i = 0; i <= pd.d; ++i) v += Es(s, i) * x[pd.state_var[k * pd.d + i] + r];
        dx[r] = v;
      }
      to_state(pd, dx.data(), xs.data());
      for (int r = 0; r < pd.nu; ++r) us[r] = Eu.row(s).dot(U.col(r));
      emit(t0 + T * (pd.cum[k] + pd.frac[k] * taus[s]));
    }
  }
  return out;
}

Trajectory LgrTranscription::collocation_trajectory(const double* x) const {
  Trajectory t;
  for (int p = 0; p < static_cast<int>(impl_->P.size()); ++p)
    t.phases.push_back(impl_->sample(p, x, false, 0));
  return t;
}

Trajectory LgrTranscription::dense_trajectory(const double* x, int samples_per_segment) const {
  if (samples_per_segment < 1) throw Error("dense samples per segment must be at least 1");
  Trajectory t;
  for (int p = 0; p < static_cast<int>(impl_->P.size()); ++p)
    t.phases.push_back(impl_->sample(p, x, true, samples_per_segment));
  return t;
}

double max_constraint_violation(Nlp& nlp, const double* x) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  std::vector<double> xl(n), xu(n), gl(m), gu(m), g(m);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  if (!nlp.constraints(x, g.data())) return std::numeric_limits<double>::quiet_NaN();
  double v = 0;
  for (int i = 0; i < n; ++i) v = std::max({v, xl[i] - x[i], x[i] - xu[i]});
  for (int j = 0; j < m; ++j) v = std::max({v, gl[j] - g[j], g[j] - gu[j]});
  return v;
}

}  // namespace galileo
