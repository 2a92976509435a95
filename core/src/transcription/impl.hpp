#pragma once

// The LGR transcription's internals, shared by the files of core/src/transcription/:
// layout (variables, rows, blocks and their sparsity), values (bounds, guesses, fixed
// states), block evaluation and its derivatives, the NLP's evaluations, the stage structure
// and sampling.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/lgr.hpp"
#include "galileo/core/tape_derivatives.hpp"
#include "galileo/core/transcription.hpp"

namespace galileo {
namespace transcription_detail {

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
    return (static_cast<unsigned long long>(static_cast<unsigned>(r)) << 32) |
           static_cast<unsigned>(c);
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

// What the taped strategy knows of a block's derivatives: the union of the sparsity of its
// recordings at the layout's points, the seeds made from it, and those recordings' hashes.
struct BlockPattern {
  TapeSparsity sparsity;
  HessianSeeds seeds;
  std::vector<std::uint64_t> hashes;  // increasing
};

// What detect_patterns learnt, shared by the transcriptions made `like` one another (an MPC's
// cycles, whose blocks record the same few ways): patterns by recording, their unions by
// sets of recordings, and the pattern made for a block from its recording at x_init.
struct PatternCache {
  static constexpr std::size_t kMaxRecordings = 4096;  // then it starts anew
  std::unordered_map<std::uint64_t, std::shared_ptr<const TapeSparsity>> by_hash;
  std::map<std::vector<std::uint64_t>, std::shared_ptr<const BlockPattern>> by_hashes;
  std::unordered_map<std::uint64_t, std::shared_ptr<const BlockPattern>> by_initial;
};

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
  std::vector<int> row;  // per output: constraint row, or -1 (objective terms)
  int other = -1;        // linkage: next phase; boundary: index
  int par_z = -1;        // where the static parameters begin in z (none: -1)
  // Where the durations begin in z: collocation and start, the free ones t depends on
  // (PhaseData::time_vars); boundary, each point's phase duration (a fixed one a constant).
  int t_z = -1;
  int res_out = 0;  // the first objective residual's output
  int n_res = 0;
  // Where the block's derivatives go in the sparse matrices: made by layout(), or shared
  // with the block of a transcription of the same shape (an MPC's last cycle), not copied.
  struct Index {
    // The entries of the block's pattern on constraint rows: offset r * nvars + c in Jv and
    // the triplet; the first jac_scaled are the defects' (scaled by -h).
    std::vector<int> jac_src, jac_dst;
    int jac_scaled = 0;
    // The lower triangle's entries of the pattern: offset a + c * nvars in Hv, the triplet.
    std::vector<int> hess_src, hess_dst;
    // Kind-specific.
    std::vector<int> jac_extra;  // defects: (d + 1) x nv for D terms; linkage: nv for -I
    std::vector<int> jac_T;      // defects: nv entries in the duration column
    // Collocation: the entries from jac_integral on are the integral rows' (scaled by h w);
    // with a free duration, jac_T_integral their entries in its column.
    int jac_integral = 0;
    std::vector<int> jac_T_integral;
    std::vector<int> hess_T;       // collocation: nvars entries (T, var)
    int T_column = -1;             // collocation: T's column when t depends on it (z has it)
    int res_begin = -1;            // first objective residual of this block, if any
    std::vector<int> res_jac_idx;  // n_res x nvars, then n_res for T (collocation, free T)
    std::shared_ptr<const BlockPattern> pattern;  // taped; nullptr: every entry (dense_forward)
  };
  std::shared_ptr<Index> ix;
  // Taped: hashes of recordings found inside the pattern besides those it was made from
  // (other operations, not another sparsity: a branch, or a constant that became 0).
  std::vector<std::uint64_t> verified;
  // Taped: the block's last recording, kept (when the transcription's budget allows) for the
  // Hessian at the first-order point (a backend asks for both at each iterate) and for the
  // first derivatives at the initial point, recorded by the layout's check.
  std::unique_ptr<Tape> kept;
  std::vector<Taped> kept_out;
  // Cached evaluations: Fv at the values point, F1/Jz/Jv at the first-order point; Jz and
  // Jv row-major (nout x nz, nout x nvars).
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
  MatrixXd Iu;                                     // d x (du + 1)
  std::vector<std::pair<int, double>> start_ctrl;  // u(t0) = sum coef * u_node
  bool has_initial_control = true;
  std::vector<double> frac, cum;
  int T_index = -1;
  double T_fixed = 1.0;
  // A phase with a time-varying term and free durations in it or before it: the durations
  // t depends on, in time order, which its collocation and start blocks take as inputs, and
  // start_time plus the fixed durations before it.
  std::vector<int> time_vars;
  double fixed_before = 0.0;
  std::vector<double> x0;
  std::vector<int> state_var, control_var;
  std::vector<int> mu_var;  // normalized: per collocation point, n_amb normal velocities
  int var_begin = 0, var_end = 0;
  std::unique_ptr<DynamicsData> data;
  const Dynamics* data_of = nullptr;  // the dynamics object `data` was made by
  int n_path = 0, n_path_start = 0;
  // Collocation block outputs: [state rate (nv); L; path (n_path); manifold (n_amb);
  // least-squares residuals of the running costs (n_res); integrands (n_int)]. The integral
  // constraints' n_int rows, from int_row on, are sums over the phase's collocation blocks.
  int off_amb = 0, off_res = 0, n_res = 0;
  int off_int = 0, n_int = 0, int_row = 0;
  int n_res_terminal = 0;  // residuals of the terminal costs
  // Guess support.
  std::vector<std::vector<double>> guess_dx;  // per guess sample, tangent at x0
  std::vector<double> guess_s;
  std::vector<std::vector<double>> guess_u;
  // Values refreshed at each evaluation.
  double t0 = 0.0, T = 1.0;
};

// The static parameters of z (from b.par_z) behind a state buffer of the block.
template <class T>
void put_parameters(const Block& b, int npar, const T* z, T* after) {
  if (npar > 0) std::copy(z + b.par_z, z + b.par_z + npar, after);
}

// The time at fraction s of the phase (s = cum + frac tau; 0 at its start), as a function of
// the free durations in z when the block has them (b.t_z), else the constant t.
template <class T>
T active_time(const PhaseData& pd, const Block& b, const T* z, double s, double t) {
  if (b.t_z < 0) return T(t);
  T out(pd.fixed_before + (pd.T_index >= 0 ? 0.0 : pd.T_fixed * s));
  for (std::size_t k = 0; k < pd.time_vars.size(); ++k) {
    const bool own = pd.time_vars[k] == pd.T_index;
    if (!own)
      out += z[b.t_z + k];
    else if (s != 0.0)
      out += s * z[b.t_z + k];
  }
  return out;
}

template <class T>
void plus_m(const Manifold& m, const double* x0, const T* dx, T* out) {
  if constexpr (std::is_same_v<T, double>)
    m.plus(x0, dx, out, nullptr, nullptr);
  else
    m.plus(x0, dx, out);
}

template <class T>
void minus_m(const Manifold& m, const T* y, const double* x0, T* out) {
  if constexpr (std::is_same_v<T, double>)
    m.minus(y, x0, out, nullptr, nullptr);
  else
    m.minus(y, x0, out);
}

// The ambient state at a node from its variables: x0 (+) dx, or the variables themselves.
template <class T>
void to_state(const PhaseData& pd, const T* z, T* x) {
  if (pd.ambient)
    std::copy(z, z + pd.nx, x);
  else
    plus_m(*pd.ph->manifold, pd.x0.data(), z, x);
}

// The variables of a node that holds the ambient state x: x (-) x0, or x itself.
template <class T>
void from_state(const PhaseData& pd, const T* x, T* z) {
  if (pd.ambient)
    std::copy(x, x + pd.nx, z);
  else
    minus_m(*pd.ph->manifold, x, pd.x0.data(), z);
}

}  // namespace transcription_detail

using namespace transcription_detail;  // NOLINT(google-build-using-namespace): internal

struct LgrTranscription::Impl {
  Problem problem;
  std::vector<PhaseData> P;
  std::vector<Block> blocks;
  int n = 0, m = 0;
  // The static parameters: npar variables from par_var on, the NLP's last; every block's z
  // ends with them, and the terms see them behind each state buffer (terms.hpp).
  int npar = 0, par_var = 0;
  std::vector<double> xl, xu, gl, gu, x_init;
  TripletIndex jac, hess, res_jac;
  int n_res = 0;               // objective residuals of least-squares costs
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

  DerivativeStrategy strategy = DerivativeStrategy::kTaped;
  Tape tape;
  TapeSweeper sweeper;
  std::vector<Taped> tape_in, tape_out, pool_3;
  std::vector<const Taped*> ptr_3;

  Impl(const Problem& prob, const Impl* like, DerivativeStrategy derivatives,
       const std::atomic<bool>* interrupt = nullptr);
  // Set during construction only (TranscriptionOptions::interrupt).
  const std::atomic<bool>* interrupt = nullptr;
  void check_interrupt() const {
    if (interrupt != nullptr && interrupt->load(std::memory_order_relaxed))
      throw TranscriptionInterrupted();
  }
  bool reused = false;
  std::uint64_t structure_id = 0;

  template <class T>
  std::vector<T>& pool() {
    if constexpr (std::is_same_v<T, double>)
      return pool_d;
    else if constexpr (std::is_same_v<T, Jet1>)
      return pool_1;
    else if constexpr (std::is_same_v<T, Jet2>)
      return pool_2;
    else
      return pool_3;
  }
  template <class T>
  std::vector<const T*>& ptrs() {
    if constexpr (std::is_same_v<T, double>)
      return ptr_d;
    else if constexpr (std::is_same_v<T, Jet1>)
      return ptr_1;
    else if constexpr (std::is_same_v<T, Jet2>)
      return ptr_2;
    else
      return ptr_3;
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
  // What output `output` of b is (-1: the block's evaluation); `row`: as the name of its
  // constraint row (an integral constraint's row is its phase's, not b's point's).
  std::string describe_block(const Block& b, int output, bool row = false) const;
  /// Whether v[0..n) is finite; if not, `failure` names the first bad entry, `where(e)` its
  /// place (evaluation.cpp: products with the durations can overflow past finite models).
  template <class Where>
  bool finite_result(const double* v, std::size_t n, const char* what, const Where& where);

  // Block derivatives (derivatives.cpp), at b.z. block_first: F1, Jz and Jv; block_hessian:
  // hz_buf = d^2/dz^2 sum_r w_r F_r (nz x nz). False, with `failure` set, when a value or
  // derivative is not finite or (taped) a recording leaves the block's pattern.
  bool block_first(Block& b, bool recorded = false);
  bool block_hessian(Block& b, const double* w);
  // Taped: records b's evaluation at z into t, tape_in and out; the structure hash.
  std::uint64_t record(const Block& b, const double* z, Tape& t, Taped* out);
  std::uint64_t record(const Block& b, const double* z) {
    return record(b, z, tape, tape_out.data());
  }
  // Whether the recording in t (of b, with outputs out and that hash) lies inside
  // `pattern`; remembered in b.verified.
  bool inside(Block& b, const BlockPattern& pattern, std::uint64_t hash, const Tape& t,
              const Taped* out);
  bool check_structure(Block& b, std::uint64_t hash, const Tape& t, const Taped* out);
  // Blocks keep their first-order recordings (Block::kept) when all of them together fit in
  // kKeptTapeBytes; decided by the layout from the recordings' sizes at the initial point.
  static constexpr std::size_t kKeptTapeBytes = std::size_t{256} << 20;
  bool keep_tapes = false;
  // Where every block's kept recording was made, when kept_valid.
  std::vector<double> kept_x;
  bool kept_valid = false;
  // Taped: whether every block's recording at x_init lies inside the pattern of the same
  // block of `o` (a transcription of the same shape, or this one before a rebind).
  bool patterns_fit(const Impl& o);
  // Sets keep_tapes and gives each block its tape (reserved as large as `hint`'s, a
  // transcription of the same shape) or takes it.
  void give_tapes(bool keep, const Impl* hint);
  // Taped, at layout: every block's pattern, from its recordings at x_init and at points
  // spread within the variables' bounds, or from the cache for a recording at x_init seen
  // before (shared with `like`'s).
  void detect_patterns(const Impl* like);
  std::shared_ptr<PatternCache> cache;
  // The entries of the block's variables that its pattern has: Jv (nout x nvars) and the
  // lower triangle of Hv.
  void variable_masks(const Block& b, std::vector<char>* jac, std::vector<char>* hess) const;

  void layout(const Impl* like);
  // The pieces of layout(): a phase's variables, the blocks and rows (returning the scratch
  // the boundary blocks need), one collocation block, the sparsity indices.
  void layout_phase(int p, int* next_var);
  std::size_t layout_blocks();
  Block collocation_block(int p, int k, int j, int* row);
  void index_blocks(const Impl* like);
  bool same_shape(const Impl& o) const;
  // Whether a transcription of q would have this one's layout (same_shape), from q alone.
  bool fits(const Problem& q) const;
  // What a phase's values set up (its mesh fractions, fixed duration, dynamics data and
  // guess), the variables' bounds and initial point, and the rows' bounds: everything
  // layout() takes from the problem that is not its shape.
  void phase_values(PhaseData& pd);
  // Takes q, of this layout (fits), in place of the problem, with its values.
  void bind(const Problem& q);
  void variable_values();
  void row_bounds();
  void make_block(Block& b, const std::vector<std::vector<std::pair<int, double>>>& comps);
  void index_block(Block& b, const std::vector<char>& jac_mask, const std::vector<char>& hess_mask);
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

}  // namespace galileo
