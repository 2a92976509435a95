// Block derivatives, by the strategy the transcription was made with: taped (recordings,
// their sparsity and coloured forward-over-reverse Hessians) or dense_forward (dual numbers
// on the whole block).
#include <map>
#include <random>
#include <unordered_map>

#include "impl.hpp"

namespace galileo {
namespace {

// Every entry: the pattern of a block whose recording failed at layout, where nothing is
// known of its structure.
TapeSparsity dense_sparsity(int nz, int nout) {
  TapeSparsity s;
  s.n_in = nz;
  s.jacobian.assign(nout, {});
  for (auto& row : s.jacobian)
    for (int c = 0; c < nz; ++c) row.push_back(c);
  for (int r = 0; r < nz; ++r)
    for (int c = 0; c <= r; ++c) s.hessian.emplace_back(r, c);
  s.footprint.assign(nz, 1);
  return s;
}

// How far the layout's extra points lie from the initial point, relative to 1 + |x|, and
// how many there are: enough for a branch on a sign or a threshold near the guess to show
// both of its sides in the union of the recordings' patterns.
constexpr double kSpread = 0.25;
constexpr int kExtraPoints = 2;

}  // namespace

std::uint64_t LgrTranscription::Impl::record(const Block& b, const double* z, Tape& t, Taped* out) {
  t.clear();
  for (int i = 0; i < b.nz; ++i) tape_in[i] = t.input(z[i]);
  std::fill(out, out + b.nout, Taped());
  eval(b, tape_in.data(), out);
  return tape_structure_hash(t, b.nz, out, b.nout);
}

bool LgrTranscription::Impl::inside(Block& b, const BlockPattern& p, std::uint64_t hash,
                                    const Tape& t, const Taped* out) {
  if (std::binary_search(p.hashes.begin(), p.hashes.end(), hash) ||
      std::find(b.verified.begin(), b.verified.end(), hash) != b.verified.end())
    return true;
  // Other operations: fine while they depend on no more than the pattern says, since the
  // seeds' recovery then still holds.
  if (!p.sparsity.contains(tape_sparsity(t, b.nz, out, b.nout))) return false;
  if (b.verified.size() >= 8) b.verified.erase(b.verified.begin());
  b.verified.push_back(hash);
  return true;
}

bool LgrTranscription::Impl::check_structure(Block& b, std::uint64_t hash, const Tape& t,
                                             const Taped* out) {
  if (inside(b, *b.ix->pattern, hash, t, out)) return true;
  failure =
      "the derivatives of " + describe_block(b, -1) +
      " depend on variables they did not depend on where the sparsity was detected (a branch on "
      "values that changes which variables an output uses?); solver.derivatives: dense_forward "
      "takes every entry of each block";
  return false;
}

bool LgrTranscription::Impl::patterns_fit(const Impl& o) {
  // The recordings go where the first derivatives at x_init then find them.
  if (&o != this) give_tapes(o.keep_tapes, &o);
  kept_valid = false;
  refresh_times(x_init.data());
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    Block& b = blocks[i];
    const Block& ob = o.blocks[i];
    if (&b != &ob) b.verified = ob.verified;
    load_z(b, x_init.data());
    Tape& t = b.kept ? *b.kept : tape;
    Taped* out = b.kept ? b.kept_out.data() : tape_out.data();
    std::uint64_t h = 0;
    try {
      h = record(b, b.z.data(), t, out);
    } catch (...) {
      return false;  // analysed anew, which leaves the error to the solve
    }
    if (!inside(b, *ob.ix->pattern, h, t, out)) return false;
  }
  kept_x = x_init;
  kept_valid = keep_tapes;
  return true;
}

void LgrTranscription::Impl::give_tapes(bool keep, const Impl* hint) {
  keep_tapes = keep;
  kept_valid = false;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    Block& b = blocks[i];
    if (keep && !b.kept) b.kept = std::make_unique<Tape>();
    if (!keep) b.kept.reset();
    b.kept_out.resize(keep ? b.nout : 0);
    if (keep && hint != nullptr && i < hint->blocks.size() && hint->blocks[i].kept)
      b.kept->reserve(hint->blocks[i].kept->size());
  }
}

void LgrTranscription::Impl::detect_patterns(const Impl* like) {
  if (like != nullptr && like->cache) cache = like->cache;
  if (!cache || cache->by_hash.size() > PatternCache::kMaxRecordings)
    cache = std::make_shared<PatternCache>();
  std::vector<std::vector<double>> points{x_init};
  std::mt19937_64 rng(0x6A11EE0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < kExtraPoints; ++k) {
    std::vector<double> x = x_init;
    for (int i = 0; i < n; ++i) {
      const double step = kSpread * (1.0 + std::abs(x_init[i])) * u(rng);
      if (xl[i] < xu[i]) x[i] = std::min(std::max(x_init[i] + step, xl[i]), xu[i]);
    }
    points.push_back(std::move(x));
  }
  // The recordings at x_init go where the first derivatives there find them (kept tapes,
  // given back if they turn out over the budget).
  give_tapes(true, like);
  std::size_t initial_bytes = 0;
  bool all_recorded = true;  // at x_init: else the kept tapes are not the first derivatives'
  for (Block& b : blocks) {
    check_interrupt();
    Tape& t0 = b.kept ? *b.kept : tape;
    Taped* out0 = b.kept ? b.kept_out.data() : tape_out.data();
    std::vector<std::uint64_t> hashes;
    std::uint64_t initial = 0;
    for (const std::vector<double>& x : points) {
      const bool first = &x == &points.front();
      // A recording at x_init seen before (an MPC's earlier cycle): its pattern.
      if (!first && initial != 0 && cache->by_initial.count(initial) > 0) break;
      Tape& t = first ? t0 : tape;
      Taped* out = first ? out0 : tape_out.data();
      refresh_times(x.data());
      load_z(b, x.data());
      std::uint64_t h = 0;
      try {
        h = record(b, b.z.data(), t, out);
      } catch (...) {
        if (first) all_recorded = false;
        continue;
      }
      if (first) {
        initial = h;
        initial_bytes += static_cast<std::size_t>(t.size()) * sizeof(TapeNode);
      }
      auto& known = cache->by_hash[h];
      if (!known) known = std::make_shared<TapeSparsity>(tape_sparsity(t, b.nz, out, b.nout));
      hashes.push_back(h);
    }
    if (initial != 0) {
      if (const auto it = cache->by_initial.find(initial); it != cache->by_initial.end()) {
        b.ix->pattern = it->second;
        continue;
      }
    }
    std::sort(hashes.begin(), hashes.end());
    hashes.erase(std::unique(hashes.begin(), hashes.end()), hashes.end());
    // A block never recorded has its own (dense) pattern; the others share by recordings,
    // whose hashes cover the block's sizes.
    std::shared_ptr<const BlockPattern> own;
    std::shared_ptr<const BlockPattern>& shared = hashes.empty() ? own : cache->by_hashes[hashes];
    if (!shared) {
      auto p = std::make_shared<BlockPattern>();
      p->hashes = hashes;
      if (hashes.empty()) {
        p->sparsity = dense_sparsity(b.nz, b.nout);
      } else {
        p->sparsity = *cache->by_hash[hashes.front()];
        for (std::size_t k = 1; k < hashes.size(); ++k)
          p->sparsity.merge(*cache->by_hash[hashes[k]]);
      }
      p->seeds = hessian_seeds(p->sparsity);
      shared = std::move(p);
    }
    if (initial != 0) cache->by_initial[initial] = shared;
    b.ix->pattern = shared;
  }
  refresh_times(x_init.data());
  if (initial_bytes > kKeptTapeBytes) {
    give_tapes(false, nullptr);
  } else {
    kept_x = x_init;
    kept_valid = all_recorded;
  }
}

void LgrTranscription::Impl::variable_masks(const Block& b, std::vector<char>* jac_mask,
                                            std::vector<char>* hess_mask) const {
  const int nv = static_cast<int>(b.vars.size());
  const std::size_t tri = static_cast<std::size_t>(nv) * (nv + 1) / 2;
  const BlockPattern* p = b.ix->pattern.get();
  if (p == nullptr) {
    jac_mask->assign(static_cast<std::size_t>(b.nout) * nv, 1);
    hess_mask->assign(tri, 1);
    return;
  }
  jac_mask->assign(static_cast<std::size_t>(b.nout) * nv, 0);
  hess_mask->assign(tri, 0);
  auto mark = [&](int a, int c) {
    if (a < c) std::swap(a, c);
    (*hess_mask)[static_cast<std::size_t>(a) * (a + 1) / 2 + c] = 1;
  };
  if (b.identity_z) {
    for (int r = 0; r < b.nout; ++r)
      for (int c : p->sparsity.jacobian[r]) (*jac_mask)[r * nv + c] = 1;
    for (const auto& [r, c] : p->sparsity.hessian) mark(r, c);
    return;
  }
  // Through z = Z x: Jv = Jz Z and Hv = Z^T Hz Z.
  std::vector<std::vector<int>> uses(b.nz);  // the variables each z depends on
  for (int i = 0; i < b.nz; ++i)
    for (int c = 0; c < nv; ++c)
      if (b.Z(i, c) != 0.0) uses[i].push_back(c);
  for (int r = 0; r < b.nout; ++r)
    for (int i : p->sparsity.jacobian[r])
      for (int c : uses[i]) (*jac_mask)[r * nv + c] = 1;
  for (const auto& [i, j] : p->sparsity.hessian)
    for (int a : uses[i])
      for (int c : uses[j]) mark(a, c);
}

bool LgrTranscription::Impl::block_first(Block& b, bool recorded) {
  // With Z the identity, Jv (row-major) is Jz itself, written there directly.
  double* J = b.identity_z ? b.Jv.data() : b.Jz.data();
  bool ok = true;
  if (strategy == DerivativeStrategy::kTaped) {
    Tape& t = b.kept ? *b.kept : tape;
    Taped* out = b.kept ? b.kept_out.data() : tape_out.data();
    if (!recorded && !check_structure(b, record(b, b.z.data(), t, out), t, out)) return false;
    for (int r = 0; r < b.nout; ++r) b.F1[r] = out[r].v;
    ok = sweeper.jacobian(t, b.ix->pattern->seeds, out, b.nout, J);
    for (int r = 0; r < b.nout; ++r) ok = ok && std::isfinite(b.F1[r]);
  } else {
    auto f = [&](const auto* z, auto* out) { eval(b, z, out); };
    ok = ad_jacobian(f, b.nz, b.nout, b.z.data(), b.F1.data(), J, scratch, true);
  }
  const int nv = static_cast<int>(b.vars.size());
  if (!b.identity_z) {
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    Eigen::Map<const RowMajor> Jz(b.Jz.data(), b.nout, b.nz);
    Eigen::Map<RowMajor> Jv(b.Jv.data(), b.nout, nv);
    Jv.noalias() = Jz * b.Z;
  }
  if (!ok) {
    int bad = -1;
    for (int r = 0; r < b.nout && bad < 0; ++r) {
      if (!std::isfinite(b.F1[r])) bad = r;
      for (int c = 0; c < b.nz && bad < 0; ++c)
        if (!std::isfinite(J[r * b.nz + c])) bad = r;
    }
    failure = "non-finite derivative at " + describe_block(b, bad);
  }
  return ok;
}

bool LgrTranscription::Impl::block_hessian(Block& b, const double* w) {
  hz_buf.resize(static_cast<std::size_t>(b.nz) * b.nz);
  bool ok = true;
  if (strategy == DerivativeStrategy::kTaped) {
    // The first-order point's recording, where it was kept (the caller evaluated there).
    if (b.kept) {
      ok = sweeper.hessian(*b.kept, b.ix->pattern->seeds, b.kept_out.data(), b.nout, w,
                           hz_buf.data());
    } else {
      if (!check_structure(b, record(b, b.z.data()), tape, tape_out.data())) return false;
      ok = sweeper.hessian(tape, b.ix->pattern->seeds, tape_out.data(), b.nout, w, hz_buf.data());
    }
  } else {
    auto f = [&](const auto* z, auto* out) { eval(b, z, out); };
    ok = ad_hessian(f, b.nz, b.nout, b.z.data(), w, hz_buf.data(), scratch);
  }
  if (!ok) failure = "non-finite second derivative at " + describe_block(b, -1);
  return ok;
}

}  // namespace galileo
