#include "galileo/core/tape_derivatives.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "galileo/core/error.hpp"

namespace galileo {
namespace {

using Word = std::uint64_t;

int words_for(int n) { return (n + 63) / 64; }

// The row stride of the sweeps for p seeds: p rounded up to one the kernels are built for.
int stride_for(int p) {
  for (int s : {4, 8, 12, 16, 20, 24, 32, 40, 48, 64})
    if (p <= s) return s;
  return (p + 3) / 4 * 4;
}

// Calls f(i) for each bit i set in the W words at `w`.
template <class F>
void for_each_bit(const Word* w, int W, const F& f) {
  for (int k = 0; k < W; ++k)
    for (Word x = w[k]; x != 0; x &= x - 1) f(64 * k + __builtin_ctzll(x));
}

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  return h * 0xFF51AFD7ED558CCDull;
}

// A symmetric n x n boolean matrix, a row of words per vertex.
class BitMatrix {
 public:
  BitMatrix(int n) : n_(n), W_(words_for(n)), bits_(static_cast<std::size_t>(n) * W_, 0) {}
  void set(int r, int c) { row(r)[c / 64] |= Word{1} << (c % 64); }
  bool test(int r, int c) const { return (row(r)[c / 64] >> (c % 64)) & 1u; }
  Word* row(int r) { return bits_.data() + static_cast<std::size_t>(r) * W_; }
  const Word* row(int r) const { return bits_.data() + static_cast<std::size_t>(r) * W_; }
  int words() const { return W_; }
  int degree(int r) const {
    int d = 0;
    for (int k = 0; k < W_; ++k) d += __builtin_popcountll(row(r)[k]);
    return d;
  }

 private:
  int n_, W_;
  std::vector<Word> bits_;
};

}  // namespace

// ---------------------------------------------------------------------------------------
// Sparsity.

void Tape::grow() {
  storage_.resize(std::max<std::size_t>(1024, 2 * storage_.size()));
  nodes_ = storage_.data();
  capacity_ = static_cast<int>(storage_.size());
}

std::uint64_t tape_structure_hash(const Tape& tape, int n_in, const Taped* out, int n_out) {
  // Four independent lanes (node k in lane k % 4), so that the multiplications overlap.
  std::uint64_t lane[4] = {0x5EED, 0xC0FFEE, 0xFACADE, 0xBEEF};
  const TapeNode* nodes = tape.nodes();
  const int L = tape.size();
  auto word = [](const TapeNode& node) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(node.a)) << 32) ^
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(node.b)) << 3) ^ node.kind;
  };
  int k = 0;
  for (; k + 4 <= L; k += 4)
    for (int j = 0; j < 4; ++j) lane[j] = (lane[j] ^ word(nodes[k + j])) * 0x9E3779B97F4A7C15ull;
  for (; k < L; ++k) lane[0] = (lane[0] ^ word(nodes[k])) * 0x9E3779B97F4A7C15ull;
  std::uint64_t h = mix(static_cast<std::uint64_t>(n_in), static_cast<std::uint64_t>(L));
  for (std::uint64_t l : lane) h = mix(h, l);
  h = mix(h, static_cast<std::uint64_t>(n_out));
  for (int r = 0; r < n_out; ++r)
    h = mix(
        h, static_cast<std::uint64_t>(static_cast<std::uint32_t>(out[r].active() ? out[r].i : -1)));
  return h;
}

TapeSparsity tape_sparsity(const Tape& tape, int n_in, const Taped* out, int n_out) {
  const int L = tape.size(), W = words_for(n_in);
  TapeSparsity s;
  s.n_in = n_in;
  s.hash = tape_structure_hash(tape, n_in, out, n_out);
  s.footprint.assign(n_in, 0);
  s.nodes = L;
  std::vector<Word> dep(static_cast<std::size_t>(L) * W, 0);
  BitMatrix H(n_in);
  auto dep_of = [&](int k) { return dep.data() + static_cast<std::size_t>(k) * W; };
  // Adds dep(x) x dep(y) to H.
  auto outer = [&](int x, int y) {
    const Word *dx = dep_of(x), *dy = dep_of(y);
    for_each_bit(dx, W, [&](int i) {
      Word* row = H.row(i);
      for (int k = 0; k < W; ++k) row[k] |= dy[k];
    });
    for_each_bit(dy, W, [&](int i) {
      Word* row = H.row(i);
      for (int k = 0; k < W; ++k) row[k] |= dx[k];
    });
  };
  for (int k = 0; k < L; ++k) {
    const TapeNode& node = tape.node(k);
    Word* d = dep_of(k);
    if (node.a < 0) {
      if (k < n_in) d[k / 64] = Word{1} << (k % 64);
    } else {
      const Word* da = dep_of(node.a);
      for (int w = 0; w < W; ++w) d[w] = da[w];
      if (node.b >= 0) {
        const Word* db = dep_of(node.b);
        for (int w = 0; w < W; ++w) d[w] |= db[w];
      }
      if (node.kind & TapeNode::kAA) outer(node.a, node.a);
      if (node.kind & TapeNode::kAB) outer(node.a, node.b);
      if (node.kind & TapeNode::kBB) outer(node.b, node.b);
    }
    for_each_bit(d, W, [&](int i) { ++s.footprint[i]; });
  }
  s.jacobian.resize(n_out);
  for (int r = 0; r < n_out; ++r)
    if (out[r].active())
      for_each_bit(dep_of(out[r].i), W, [&](int i) { s.jacobian[r].push_back(i); });
  for (int r = 0; r < n_in; ++r)
    for (int c = 0; c <= r; ++c)
      if (H.test(r, c)) s.hessian.emplace_back(r, c);
  return s;
}

void TapeSparsity::merge(const TapeSparsity& other) {
  for (std::size_t r = 0; r < jacobian.size() && r < other.jacobian.size(); ++r) {
    std::vector<int> u;
    std::set_union(jacobian[r].begin(), jacobian[r].end(), other.jacobian[r].begin(),
                   other.jacobian[r].end(), std::back_inserter(u));
    jacobian[r] = std::move(u);
  }
  std::vector<std::pair<int, int>> u;
  std::set_union(hessian.begin(), hessian.end(), other.hessian.begin(), other.hessian.end(),
                 std::back_inserter(u));
  hessian = std::move(u);
  for (std::size_t i = 0; i < footprint.size() && i < other.footprint.size(); ++i)
    footprint[i] = std::max(footprint[i], other.footprint[i]);
  nodes = std::max(nodes, other.nodes);
}

bool TapeSparsity::contains(const TapeSparsity& other) const {
  if (other.jacobian.size() != jacobian.size()) return false;
  for (std::size_t r = 0; r < jacobian.size(); ++r)
    if (!std::includes(jacobian[r].begin(), jacobian[r].end(), other.jacobian[r].begin(),
                       other.jacobian[r].end()))
      return false;
  return std::includes(hessian.begin(), hessian.end(), other.hessian.begin(), other.hessian.end());
}

// ---------------------------------------------------------------------------------------
// Seeds.

HessianSeeds hessian_seeds(const TapeSparsity& pattern) {
  const int n = pattern.n_in;
  HessianSeeds s;
  s.colour.assign(n, -1);
  s.entries = pattern.hessian;
  BitMatrix adj(n);
  for (const auto& [r, c] : pattern.hessian) {
    adj.set(r, c);
    adj.set(c, r);
  }
  std::vector<int> order;
  for (int v = 0; v < n; ++v)
    if (adj.degree(v) > 0) order.push_back(v);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return adj.degree(a) > adj.degree(b); });

  // Greedy colouring: v joins the first group in which every entry that has both ends
  // coloured stays readable from one of its two columns (direct recovery); a new group
  // always works. Entry {r, u} is readable from u's group k at row r when u is the only
  // member of k adjacent to r.
  std::vector<std::vector<int>> groups;
  auto count_adjacent = [&](const std::vector<int>& group, int extra, int r) {
    int k = 0;
    for (int g : group) k += adj.test(r, g);
    if (extra >= 0) k += adj.test(r, extra);
    return k;
  };
  for (int v : order) {
    int chosen = static_cast<int>(groups.size());
    for (int k = 0; k < static_cast<int>(groups.size()); ++k) {
      const std::vector<int>& G = groups[k];
      bool ok = true;
      auto readable = [&](int u, int r) {
        if (count_adjacent(G, v, r) == 1) return true;  // from u's column (in G + v)
        // From r's column: its group is G + v when r is in it.
        const bool r_in = r == v || s.colour[r] == k;
        return r_in ? count_adjacent(G, v, u) == 1
                    : count_adjacent(groups[s.colour[r]], -1, u) == 1;
      };
      auto check_member = [&](int u) {
        for_each_bit(adj.row(u), adj.words(), [&](int r) {
          if (ok && (r == v || s.colour[r] >= 0) && !readable(u, r)) ok = false;
        });
      };
      for (int u : G)
        if (ok) check_member(u);
      if (ok) check_member(v);
      if (ok) {
        chosen = k;
        break;
      }
    }
    if (chosen == static_cast<int>(groups.size())) groups.emplace_back();
    groups[chosen].push_back(v);
    s.colour[v] = chosen;
  }

  // Readings: from the column of the vertex coloured first (the heavier one) where both are
  // possible. A vertex no entry is read from loses its seed (which only lowers the counts the
  // other readings rely on); colours left without seeds are dropped.
  std::vector<int> position(n, 0);
  for (std::size_t k = 0; k < order.size(); ++k) position[order[k]] = static_cast<int>(k);
  std::vector<char> column_used(n, 0);
  s.read_input.resize(s.entries.size());
  s.read_colour.resize(s.entries.size());
  for (std::size_t e = 0; e < s.entries.size(); ++e) {
    const auto [r, c] = s.entries[e];
    const bool via_c = count_adjacent(groups[s.colour[c]], -1, r) == 1;
    const bool via_r = count_adjacent(groups[s.colour[r]], -1, c) == 1;
    if (!via_c && !via_r) throw Error("internal: a Hessian entry the colouring cannot recover");
    const bool take_c = via_c && (!via_r || position[c] <= position[r]);
    s.read_input[e] = take_c ? r : c;
    s.read_colour[e] = take_c ? s.colour[c] : s.colour[r];
    column_used[take_c ? c : r] = 1;
  }
  std::vector<int> renumber(groups.size(), -1);
  for (int v = 0; v < n; ++v) {
    if (s.colour[v] < 0) continue;
    if (!column_used[v]) {
      s.colour[v] = -1;
      continue;
    }
    int& k = renumber[s.colour[v]];
    if (k < 0) k = s.colours++;
    s.colour[v] = k;
  }
  for (int& c : s.read_colour) c = renumber[c];

  // Jacobian groups: runs of the inputs sorted by decreasing footprint, chosen by dynamic
  // programming over the cost of a sweep, its stride times its heaviest input's footprint
  // (the nodes it reaches, about) plus a visit of every node.
  std::vector<int> by_weight(n);
  std::iota(by_weight.begin(), by_weight.end(), 0);
  const std::vector<int>& fp = pattern.footprint;
  std::stable_sort(by_weight.begin(), by_weight.end(), [&](int a, int b) { return fp[a] > fp[b]; });
  const double visit = 2.0 * (n > 0 ? fp[by_weight.front()] : 0);
  std::vector<double> best(n + 1, 0.0);  // best[i]: inputs i.. in groups
  std::vector<int> cut(n + 1, n);
  for (int i = n - 1; i >= 0; --i) {
    best[i] = -1.0;
    for (int j = i + 1; j <= n; ++j) {
      const double c = visit + stride_for(j - i) * static_cast<double>(fp[by_weight[i]]) + best[j];
      if (best[i] < 0.0 || c < best[i]) {
        best[i] = c;
        cut[i] = j;
      }
    }
  }
  for (int i = 0; i < n; i = cut[i]) {
    s.groups.emplace_back(by_weight.begin() + i, by_weight.begin() + cut[i]);
    s.group_everywhere.push_back(2 * fp[by_weight[i]] >= pattern.nodes);
  }
  int reach = 0;
  for (int v = 0; v < n; ++v)
    if (s.colour[v] >= 0) reach = std::max(reach, fp[v]);
  s.colours_everywhere = 2 * reach >= pattern.nodes;
  return s;
}

// ---------------------------------------------------------------------------------------
// Sweeps. Rows of tangents and adjoint tangents have a stride S, the seeds' width rounded up:
// with S known at compile time the loops over it are unrolled and vectorized. S = 0 is the
// run-time stride s.

namespace {

// The vector updates of the sweeps, on rows that do not overlap (a node's operands come
// before it): restrict lets them vectorize. W is the row length.
template <int W>
struct Rows {
  static void set(double* __restrict t, double a, const double* __restrict x, int w) {
    for (int d = 0; d < (W > 0 ? W : w); ++d) t[d] = a * x[d];
  }
  static void set(double* __restrict t, double a, const double* __restrict x, double b,
                  const double* __restrict y, int w) {
    for (int d = 0; d < (W > 0 ? W : w); ++d) t[d] = a * x[d] + b * y[d];
  }
  static void add(double* __restrict t, double a, const double* __restrict x, int w) {
    for (int d = 0; d < (W > 0 ? W : w); ++d) t[d] += a * x[d];
  }
  static void add(double* __restrict t, double a, const double* __restrict x, double b,
                  const double* __restrict y, int w) {
    for (int d = 0; d < (W > 0 ? W : w); ++d) t[d] += a * x[d] + b * y[d];
  }
  static void add(double* __restrict t, double a, const double* __restrict x, double b,
                  const double* __restrict y, double c, const double* __restrict z, int w) {
    for (int d = 0; d < (W > 0 ? W : w); ++d) t[d] += a * x[d] + b * y[d] + c * z[d];
  }
};

template <int S>
struct Kernels {
  using R = Rows<S>;
  // Forward tangents of every node after the n inputs, whose rows are all set (zero for the
  // inputs not seeded): no branch on which operands have tangents.
  static void forward_everywhere(const TapeNode* nodes, int n, int L, double* T, int s) {
    const int w = S > 0 ? S : s;
    for (int k = n; k < L; ++k) {
      const TapeNode& node = nodes[k];
      double* t = T + static_cast<std::size_t>(k) * w;
      if (node.a < 0)  // an input recorded late: no seed
        for (int d = 0; d < w; ++d) t[d] = 0.0;
      else if (node.b >= 0)
        R::set(t, node.da, T + static_cast<std::size_t>(node.a) * w, node.db,
               T + static_cast<std::size_t>(node.b) * w, w);
      else
        R::set(t, node.da, T + static_cast<std::size_t>(node.a) * w, w);
    }
  }

  // Forward tangents of every node after the n inputs, whose rows are set (touched).
  static void forward(const TapeNode* nodes, int n, int L, double* T, unsigned char* touched,
                      int s) {
    const int w = S > 0 ? S : s;
    for (int k = n; k < L; ++k) {
      const TapeNode& node = nodes[k];
      const bool ta = node.a >= 0 && touched[node.a];
      const bool tb = node.b >= 0 && touched[node.b];
      if (!ta && !tb) continue;
      touched[k] = 1;
      double* t = T + static_cast<std::size_t>(k) * w;
      if (ta && tb)
        R::set(t, node.da, T + static_cast<std::size_t>(node.a) * w, node.db,
               T + static_cast<std::size_t>(node.b) * w, w);
      else
        R::set(t, ta ? node.da : node.db, T + static_cast<std::size_t>(ta ? node.a : node.b) * w,
               w);
    }
  }

  // Adds phi_x Adot + c1 r1 + c2 r2 to operand x's adjoint tangent row, zeroed on first use;
  // the terms with a zero coefficient are left out.
  static void update(double* A, unsigned char* at, int x, double dx, const double* Ak, double c1,
                     const double* r1, double c2, const double* r2, int w) {
    double* r = A + static_cast<std::size_t>(x) * w;
    if (!at[x]) {
      for (int d = 0; d < w; ++d) r[d] = 0.0;
      at[x] = 1;
    }
    if (c1 == 0.0) {
      c1 = c2;
      r1 = r2;
      c2 = 0.0;
    }
    if (Ak == nullptr) {
      if (c2 != 0.0)
        R::add(r, c1, r1, c2, r2, w);
      else
        R::add(r, c1, r1, w);
    } else if (c1 == 0.0) {
      R::add(r, dx, Ak, w);
    } else if (c2 == 0.0) {
      R::add(r, dx, Ak, c1, r1, w);
    } else {
      R::add(r, dx, Ak, c1, r1, c2, r2, w);
    }
  }

  // Second-order adjoints (forward over reverse) for out = phi(a, b):
  //   abar_a += phi_a abar,  Adot_a += phi_a Adot + abar (phi_aa Tdot_a + phi_ab Tdot_b),
  // and the same for b.
  static void reverse(const TapeNode* nodes, int n, int L, const double* T,
                      const unsigned char* touched, double* abar, double* A, unsigned char* at,
                      int s) {
    const int w = S > 0 ? S : s;
    for (int k = L - 1; k >= n; --k) {
      const double ak = abar[k];
      const bool atk = at[k];
      if (ak == 0.0 && !atk) continue;
      const TapeNode& node = nodes[k];
      if (node.a < 0) continue;
      const double* Ak = atk ? A + static_cast<std::size_t>(k) * w : nullptr;
      const bool second = ak != 0.0 && node.kind != 0;
      const bool ta = touched[node.a], tb = node.b >= 0 && touched[node.b];
      const double* Ta = T + static_cast<std::size_t>(node.a) * w;
      const double* Tb = T + static_cast<std::size_t>(node.b >= 0 ? node.b : 0) * w;
      abar[node.a] += node.da * ak;
      const double caa = second && ta && (node.kind & TapeNode::kAA) ? ak * node.haa : 0.0;
      const double cab = second && tb && (node.kind & TapeNode::kAB) ? ak * node.hab : 0.0;
      if (atk || caa != 0.0 || cab != 0.0) update(A, at, node.a, node.da, Ak, caa, Ta, cab, Tb, w);
      if (node.b < 0) continue;
      abar[node.b] += node.db * ak;
      const double cba = second && ta && (node.kind & TapeNode::kAB) ? ak * node.hab : 0.0;
      const double cbb = second && tb && (node.kind & TapeNode::kBB) ? ak * node.hbb : 0.0;
      if (atk || cba != 0.0 || cbb != 0.0) update(A, at, node.b, node.db, Ak, cba, Ta, cbb, Tb, w);
    }
  }
};

// Calls f(Kernels<S>{}) with the stride s.
template <class F>
void with_stride(int s, const F& f) {
  switch (s) {
    case 4:
      return f(Kernels<4>{});
    case 8:
      return f(Kernels<8>{});
    case 12:
      return f(Kernels<12>{});
    case 16:
      return f(Kernels<16>{});
    case 20:
      return f(Kernels<20>{});
    case 24:
      return f(Kernels<24>{});
    case 32:
      return f(Kernels<32>{});
    case 40:
      return f(Kernels<40>{});
    case 48:
      return f(Kernels<48>{});
    case 64:
      return f(Kernels<64>{});
    default:
      return f(Kernels<0>{});
  }
}

}  // namespace

int TapeSweeper::forward(const Tape& tape, const HessianSeeds& seeds,
                         const std::vector<int>& inputs, bool coloured, int p, bool everywhere) {
  const int L = tape.size(), n = static_cast<int>(seeds.colour.size()), s = stride_for(p);
  const std::size_t need = static_cast<std::size_t>(L) * s;
  if (tangent_.size() < need) tangent_.resize(need);
  if (everywhere) {
    touched_.assign(L, 1);
    std::fill(tangent_.begin(), tangent_.begin() + static_cast<std::size_t>(n) * s, 0.0);
    for (std::size_t d = 0; d < inputs.size(); ++d) {
      const int j = inputs[d];
      tangent_[static_cast<std::size_t>(j) * s +
               (coloured ? seeds.colour[j] : static_cast<int>(d))] = 1.0;
    }
    with_stride(s, [&](auto kernels) {
      kernels.forward_everywhere(tape.nodes(), n, L, tangent_.data(), s);
    });
    return s;
  }
  touched_.assign(L, 0);
  for (std::size_t d = 0; d < inputs.size(); ++d) {
    const int j = inputs[d];
    double* t = tangent_.data() + static_cast<std::size_t>(j) * s;
    std::fill(t, t + s, 0.0);
    t[coloured ? seeds.colour[j] : static_cast<int>(d)] = 1.0;
    touched_[j] = 1;
  }
  with_stride(s, [&](auto kernels) {
    kernels.forward(tape.nodes(), n, L, tangent_.data(), touched_.data(), s);
  });
  return s;
}

bool TapeSweeper::jacobian(const Tape& tape, const HessianSeeds& seeds, const Taped* out, int n_out,
                           double* J) {
  const int n = static_cast<int>(seeds.colour.size());
  std::fill(J, J + static_cast<std::size_t>(n_out) * n, 0.0);
  for (std::size_t g = 0; g < seeds.groups.size(); ++g) {
    const std::vector<int>& group = seeds.groups[g];
    const int p = static_cast<int>(group.size());
    const int s = forward(tape, seeds, group, false, p, seeds.group_everywhere[g]);
    for (int r = 0; r < n_out; ++r) {
      if (!out[r].active() || !touched_[out[r].i]) continue;
      const double* t = tangent_.data() + static_cast<std::size_t>(out[r].i) * s;
      const double c = out[r].c;  // the output's scale of its node
      for (int d = 0; d < p; ++d) J[static_cast<std::size_t>(r) * n + group[d]] = c * t[d];
    }
  }
  bool finite = true;
  for (std::size_t e = 0; e < static_cast<std::size_t>(n_out) * n; ++e)
    finite = finite && std::isfinite(J[e]);
  return finite;
}

bool TapeSweeper::hessian(const Tape& tape, const HessianSeeds& seeds, const Taped* out, int n_out,
                          const double* w, double* H) {
  const int n = static_cast<int>(seeds.colour.size()), L = tape.size(), p = seeds.colours;
  std::fill(H, H + static_cast<std::size_t>(n) * n, 0.0);
  if (p == 0) return true;
  direction_.clear();
  for (int j = 0; j < n; ++j)
    if (seeds.colour[j] >= 0) direction_.push_back(j);
  const int s = forward(tape, seeds, direction_, true, p, seeds.colours_everywhere);
  const std::size_t need = static_cast<std::size_t>(L) * s;
  if (adjoint_tangent_.size() < need) adjoint_tangent_.resize(need);
  adjoint_.assign(L, 0.0);
  adjoint_touched_.assign(L, 0);
  for (int r = 0; r < n_out; ++r)
    if (w[r] != 0.0 && out[r].active()) adjoint_[out[r].i] += w[r] * out[r].c;
  with_stride(s, [&](auto kernels) {
    kernels.reverse(tape.nodes(), n, L, tangent_.data(), touched_.data(), adjoint_.data(),
                    adjoint_tangent_.data(), adjoint_touched_.data(), s);
  });
  const double* A = adjoint_tangent_.data();
  bool finite = true;
  for (std::size_t e = 0; e < seeds.entries.size(); ++e) {
    const auto [r, c] = seeds.entries[e];
    const int i = seeds.read_input[e];
    const double v =
        adjoint_touched_[i] ? A[static_cast<std::size_t>(i) * s + seeds.read_colour[e]] : 0.0;
    finite = finite && std::isfinite(v);
    H[static_cast<std::size_t>(r) * n + c] = v;
    H[static_cast<std::size_t>(c) * n + r] = v;
  }
  return finite;
}

}  // namespace galileo
