#include "impl.hpp"

namespace galileo {

bool LgrTranscription::stage_structure(StageStructure* out, std::string* why_not) const {
  out->stages.clear();
  if (impl_->npar > 0) {
    *why_not = "the problem has no stage structure: its static parameters couple every stage";
    return false;
  }
  for (const PhaseData& pd : impl_->P) {
    std::string reason;
    if (pd.T_index >= 0)
      reason = "its duration is free";
    else if (pd.ambient)
      reason = "it is normalized";
    else if (pd.n_int > 0)
      reason = "its integral constraints couple all of its stages";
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

std::string phase_key(const Phase& ph, std::size_t p) {
  return ph.name.empty() ? "#" + std::to_string(p) : ph.name;
}

// Two phases whose variables and rows are laid out alike (layout()).
bool alike(const PhaseData& a, const PhaseData& b) {
  if (a.nx != b.nx || a.nv != b.nv || a.nu != b.nu || a.N != b.N || a.d != b.d || a.du != b.du ||
      a.form != b.form || (a.T_index < 0) != (b.T_index < 0) ||
      a.var_end - a.var_begin != b.var_end - b.var_begin ||
      a.ph->path_constraints.size() != b.ph->path_constraints.size() || a.n_int != b.n_int)
    return false;
  for (std::size_t i = 0; i < a.ph->path_constraints.size(); ++i) {
    const PathConstraintEntry &x = a.ph->path_constraints[i], &y = b.ph->path_constraints[i];
    if (typeid(*x.term) != typeid(*y.term) || x.include_start != y.include_start ||
        x.term->size() != y.term->size())
      return false;
  }
  return true;
}

}  // namespace

LgrTranscription::Correspondence LgrTranscription::correspondence(
    const LgrTranscription& earlier) const {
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
  for (int i = 0; i < now.npar; ++i)  // parameters by name
    for (int j = 0; j < old.npar; ++j)
      if (now.problem.parameters[i].name == old.problem.parameters[j].name)
        c.variables[now.par_var + i] = old.par_var + j;
  // Blocks of corresponding phases (a linkage: both of its phases; a boundary constraint:
  // its type, size and every point), row by row.
  auto same_points = [&](const BoundaryEntry& x, const BoundaryEntry& y) {
    if (typeid(*x.term) != typeid(*y.term) || x.term->size() != y.term->size() ||
        x.points.size() != y.points.size())
      return false;
    for (std::size_t k = 0; k < x.points.size(); ++k)
      if (phase[x.points[k].phase] != y.points[k].phase || x.points[k].side != y.points[k].side)
        return false;
    return true;
  };
  auto matches = [&](const Block& b, const Block& o) {
    if (b.kind != o.kind || phase[b.phase] != o.phase || b.segment != o.segment ||
        b.point != o.point)
      return false;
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

}  // namespace galileo
