#include "impl.hpp"

namespace galileo {

// ---------------------------------------------------------------------------------------
// Layout.

LgrTranscription::Impl::Impl(const Problem& prob, const Impl* like, DerivativeStrategy derivatives,
                             const std::atomic<bool>* stop)
    : problem(prob), strategy(resolved(derivatives)), interrupt(stop) {
  problem.validate();
  layout(like);
  interrupt = nullptr;
}

// Everything the sparsity indices below are computed from (index_block and the linear
// parts): equal here means equal indices (with patterns_fit for the taped strategy).
bool LgrTranscription::Impl::same_shape(const Impl& o) const {
  if (strategy != o.strategy || n != o.n || m != o.m || npar != o.npar || P.size() != o.P.size() ||
      blocks.size() != o.blocks.size())
    return false;
  for (std::size_t p = 0; p < P.size(); ++p) {
    const PhaseData &a = P[p], &b = o.P[p];
    if (a.nv != b.nv || a.d != b.d || a.N != b.N || a.T_index != b.T_index ||
        a.state_var != b.state_var || a.control_var != b.control_var)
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
  check_interrupt();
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
    b.identity_z =
        comps[i].size() == 1 && comps[i][0].second == 1.0 && col_of[comps[i][0].first] == i;
  for (int v : b.vars) col_of[v] = -1;
  b.z.assign(b.nz, 0.0);
  b.Fv.assign(b.nout, 0.0);
  b.F1.assign(b.nout, 0.0);
  b.Jz.resize(b.identity_z ? 0 : static_cast<Eigen::Index>(b.nout) * b.nz);  // Z = I: Jv holds it
  if (static_cast<int>(tape_in.size()) < b.nz) tape_in.resize(b.nz);
  if (static_cast<int>(tape_out.size()) < b.nout) tape_out.resize(b.nout);
  b.Jv.resize(static_cast<Eigen::Index>(b.nout) * static_cast<Eigen::Index>(b.vars.size()));
}

void LgrTranscription::Impl::index_block(Block& b, const std::vector<char>& jac_mask,
                                         const std::vector<char>& hess_mask) {
  const int nv = static_cast<int>(b.vars.size());
  const bool colloc = b.kind == BlockKind::kCollocation;
  const int defects = colloc ? P[b.phase].nv : 0;
  const int integrands = colloc ? P[b.phase].off_int : b.nout;  // the integral rows' first output
  Block::Index& ix = *b.ix;
  for (int r = 0; r < b.nout; ++r) {
    if (b.row[r] < 0) continue;
    for (int c = 0; c < nv; ++c) {
      if (!jac_mask[r * nv + c]) continue;
      ix.jac_src.push_back(r * nv + c);
      ix.jac_dst.push_back(jac.get(b.row[r], b.vars[c]));
      if (r < defects) ++ix.jac_scaled;
      if (r < integrands) ++ix.jac_integral;
    }
  }
  for (int a = 0; a < nv; ++a)
    for (int c = 0; c <= a; ++c)
      if (hess_mask[a * (a + 1) / 2 + c]) {
        ix.hess_src.push_back(a + c * nv);
        ix.hess_dst.push_back(hess.lower(b.vars[a], b.vars[c]));
      }
}

namespace {

using Comps = std::vector<std::vector<std::pair<int, double>>>;

// Appends the static parameters to a block's inputs: the last of every block's z.
void parameter_comps(int npar, int par_var, Block& b, Comps& comps) {
  if (npar == 0) return;
  b.par_z = static_cast<int>(comps.size());
  for (int i = 0; i < npar; ++i) comps.push_back({{par_var + i, 1.0}});
}

// Appends the free durations the time of a time-varying phase depends on.
void time_comps(const PhaseData& pd, Block& b, Comps& comps) {
  if (pd.time_vars.empty()) return;
  b.t_z = static_cast<int>(comps.size());
  for (int v : pd.time_vars) comps.push_back({{v, 1.0}});
}

// Appends the next `count` constraint rows to b.
void add_rows(Block& b, int count, int* row) {
  for (int r = 0; r < count; ++r) b.row.push_back((*row)++);
}

// A block's inputs, each a linear combination of variables: the state node g...
void state_comps(const PhaseData& pd, int g,
                 std::vector<std::vector<std::pair<int, double>>>& comps) {
  for (int i = 0; i < pd.nv; ++i) comps.push_back({{pd.state_var[g] + i, 1.0}});
}

// ...and the controls interpolated from control nodes with their coefficients.
void control_comps(const PhaseData& pd, const std::vector<std::pair<int, double>>& nodes,
                   std::vector<std::vector<std::pair<int, double>>>& comps) {
  for (int r = 0; r < pd.nu; ++r) {
    std::vector<std::pair<int, double>> comp;
    for (const auto& [node, coef] : nodes) {
      if (pd.control_var[node] < 0) throw Error("internal: missing control node");
      comp.emplace_back(pd.control_var[node] + r, coef);
    }
    comps.push_back(comp);
  }
}

}  // namespace

void LgrTranscription::Impl::layout(const Impl* like) {
  const int np = static_cast<int>(problem.phases.size());
  P.resize(np);
  int v = 0;
  for (int p = 0; p < np; ++p) layout_phase(p, &v);
  npar = static_cast<int>(problem.parameters.size());
  par_var = v;
  n = v + npar;
  std::vector<int> free_so_far;
  for (PhaseData& pd : P) {
    if (pd.T_index >= 0) free_so_far.push_back(pd.T_index);
    if (pd.ph->time_varying()) pd.time_vars = free_so_far;
  }
  // Scratch for intermediate AD values (states and parameters, velocities, jump images) of
  // any block.
  int max_nx = 0, max_ndx = 0;
  for (const auto& pd : P) {
    max_nx = std::max(max_nx, pd.nx);
    max_ndx = std::max(max_ndx, pd.ndx);
  }
  std::size_t pool_size = 2 * static_cast<std::size_t>(max_nx + max_ndx + npar + 1) + 8;

  variable_values();
  pool_size = std::max(pool_size, layout_blocks());
  row_bounds();

  pool_d.resize(pool_size);
  pool_1.resize(pool_size);
  pool_2.resize(pool_size);
  pool_3.resize(pool_size);
  if (like != nullptr && same_shape(*like) &&
      (strategy != DerivativeStrategy::kTaped || patterns_fit(*like))) {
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
    cache = like->cache;
    return;
  }
  index_blocks(like);
}

// Phase p's sizes, control interpolation and variables (from *next_var on, in time order).
void LgrTranscription::Impl::layout_phase(int p, int* next_var) {
  int& v = *next_var;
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
  pd.Iu = interpolation_matrix(pd.unodes,
                               std::vector<double>(pd.seg.nodes.begin() + 1, pd.seg.nodes.end()));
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
  pd.off_int = pd.off_res + pd.n_res;
  for (const auto& c : ph.integral_constraints) pd.n_int += c.term->size();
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

// The blocks and constraint rows, in time order; returns the scratch the boundary blocks need.
std::size_t LgrTranscription::Impl::layout_blocks() {
  const int np = static_cast<int>(P.size());
  std::size_t pool_size = 0;
  int row = 0;
  for (int p = 0; p < np; ++p) {
    PhaseData& pd = P[p];
    const Phase& ph = *pd.ph;
    if (pd.n_path_start > 0) {
      Block b;
      b.kind = BlockKind::kStartPath;
      b.phase = p;
      b.nout = pd.n_path_start;
      add_rows(b, pd.n_path_start, &row);
      std::vector<std::vector<std::pair<int, double>>> comps;
      state_comps(pd, 0, comps);
      control_comps(pd, pd.start_ctrl, comps);
      parameter_comps(npar, par_var, b, comps);
      time_comps(pd, b, comps);
      make_block(b, comps);
      blocks.push_back(std::move(b));
    }
    pd.int_row = row;
    row += pd.n_int;
    for (int k = 0; k < pd.N; ++k)
      for (int j = 1; j <= pd.d; ++j) blocks.push_back(collocation_block(p, k, j, &row));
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
      if (pd.T_index >= 0)
        comps.push_back({{pd.T_index, 1.0}});
      else
        comps.push_back({});
      parameter_comps(npar, par_var, b, comps);
      make_block(b, comps);
      blocks.push_back(std::move(b));
    }
    if (p + 1 < np) {
      Block b;
      b.kind = BlockKind::kLinkage;
      b.phase = p;
      b.other = p + 1;
      b.nout = P[p + 1].nv;
      add_rows(b, b.nout, &row);
      std::vector<std::vector<std::pair<int, double>>> comps;
      state_comps(pd, pd.N * pd.d, comps);
      parameter_comps(npar, par_var, b, comps);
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
    add_rows(b, b.nout, &row);
    std::vector<std::vector<std::pair<int, double>>> comps;
    std::size_t total_nx = 0;
    for (const auto& pt : be.points) {
      const PhaseData& pk = P[pt.phase];
      state_comps(pk, pt.side == EventSide::kStart ? 0 : pk.N * pk.d, comps);
      total_nx += pk.nx;
    }
    pool_size = std::max(pool_size, total_nx + 8);
    parameter_comps(npar, par_var, b, comps);
    b.t_z = static_cast<int>(comps.size());
    for (const auto& pt : be.points) {
      const int T = P[pt.phase].T_index;
      comps.push_back(T >= 0 ? std::vector<std::pair<int, double>>{{T, 1.0}}
                             : std::vector<std::pair<int, double>>{});
    }
    make_block(b, comps);
    blocks.push_back(std::move(b));
  }
  m = row;
  return pool_size;
}

// Collocation point j of segment k of phase p: the defect rows, the running cost, the path
// constraints, the manifold's equalities, the objective residuals, the integrands.
Block LgrTranscription::Impl::collocation_block(int p, int k, int j, int* row) {
  const PhaseData& pd = P[p];
  Block b;
  b.kind = BlockKind::kCollocation;
  b.phase = p;
  b.segment = k;
  b.point = j;
  b.nout = pd.off_int + pd.n_int;
  add_rows(b, pd.nv, row);
  b.row.push_back(-1);  // running cost
  add_rows(b, pd.n_path, row);
  // The manifold's equalities, unless bounds fix the whole node (the final state): a
  // row on fixed variables alone would be empty for the solver and break LICQ.
  const int var0 = pd.state_var[k * pd.d + j];
  bool fixed = true;
  for (int i = 0; i < pd.nv; ++i) fixed = fixed && xl[var0 + i] == xu[var0 + i];
  if (fixed)
    b.row.insert(b.row.end(), pd.n_amb, -1);
  else
    add_rows(b, pd.n_amb, row);
  b.row.insert(b.row.end(), pd.n_res, -1);  // objective residuals
  for (int i = 0; i < pd.n_int; ++i) b.row.push_back(pd.int_row + i);
  b.res_out = pd.off_res;
  b.n_res = pd.n_res;
  std::vector<std::vector<std::pair<int, double>>> comps;
  state_comps(pd, k * pd.d + j, comps);
  std::vector<std::pair<int, double>> nodes;
  for (int i = 0; i <= pd.du; ++i)
    if (pd.Iu(j - 1, i) != 0.0) nodes.emplace_back(k * pd.du + i, pd.Iu(j - 1, i));
  control_comps(pd, nodes, comps);
  for (int i = 0; i < pd.n_amb; ++i) comps.push_back({{pd.mu_var[k * pd.d + j - 1] + i, 1.0}});
  parameter_comps(npar, par_var, b, comps);
  time_comps(pd, b, comps);
  make_block(b, comps);
  return b;
}

// The sparsity: block parts, then the kind-specific linear parts.
void LgrTranscription::Impl::index_blocks(const Impl* like) {
  structure_id = Nlp::new_structure_id();
  row_block.assign(m, -1);
  for (Block& b : blocks) b.ix = std::make_shared<Block::Index>();
  if (strategy == DerivativeStrategy::kTaped)
    detect_patterns(like != nullptr && like->strategy == strategy ? like : nullptr);
  std::vector<char> jac_mask, hess_mask;
  for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
    check_interrupt();
    Block& b = blocks[bi];
    variable_masks(b, &jac_mask, &hess_mask);
    index_block(b, jac_mask, hess_mask);
    for (int r : b.row)
      if (r >= 0) row_block[r] = static_cast<int>(bi);
    const PhaseData& pd = P[b.phase];
    const int nv = static_cast<int>(b.vars.size());
    if (b.kind == BlockKind::kCollocation) {
      b.ix->jac_extra.assign((pd.d + 1) * pd.nv, -1);
      for (int i = 0; i <= pd.d; ++i)
        for (int r = 0; r < pd.nv; ++r)
          b.ix->jac_extra[i * pd.nv + r] =
              jac.get(b.row[r], pd.state_var[b.segment * pd.d + i] + r);
      if (pd.T_index >= 0) {
        for (int r = 0; r < pd.nv; ++r) b.ix->jac_T.push_back(jac.get(b.row[r], pd.T_index));
        for (int i = 0; i < pd.n_int; ++i)
          b.ix->jac_T_integral.push_back(jac.get(pd.int_row + i, pd.T_index));
        for (int c = 0; c < nv; ++c) {
          b.ix->hess_T.push_back(hess.lower(pd.T_index, b.vars[c]));
          if (b.vars[c] == pd.T_index) b.ix->T_column = c;
        }
      }
    } else if (b.kind == BlockKind::kLinkage) {
      const PhaseData& next = P[b.other];
      for (int r = 0; r < next.nv; ++r)
        b.ix->jac_extra.push_back(jac.get(b.row[r], next.state_var[0] + r));
    }
    if (b.n_res > 0) {
      b.ix->res_begin = n_res;
      for (int r = 0; r < b.n_res; ++r)
        for (int c = 0; c < nv; ++c)
          b.ix->res_jac_idx.push_back(
              jac_mask[(b.res_out + r) * nv + c] ? res_jac.get(n_res + r, b.vars[c]) : -1);
      if (b.kind == BlockKind::kCollocation && pd.T_index >= 0)
        for (int r = 0; r < b.n_res; ++r)
          b.ix->res_jac_idx.push_back(res_jac.get(n_res + r, pd.T_index));
      n_res += b.n_res;
    }
  }
}

bool LgrTranscription::Impl::fits(const Problem& q) const {
  if (q.phases.size() != P.size() || q.boundary.size() != problem.boundary.size() ||
      static_cast<int>(q.parameters.size()) != npar)
    return false;
  for (std::size_t p = 0; p < P.size(); ++p) {
    const PhaseData& pd = P[p];
    const Phase &a = q.phases[p], &b = problem.phases[p];
    // A normalized phase's rows depend on which nodes its fixed states fix whole.
    if (pd.ambient || a.tangent_ode != pd.form || a.dynamics->nx() != pd.nx ||
        a.dynamics->ndx() != pd.ndx || a.dynamics->nu() != pd.nu || a.segments != pd.N ||
        a.state_degree != pd.d || a.effective_control_degree() != pd.du ||
        a.duration.free != (pd.T_index >= 0) || a.time_varying() != b.time_varying() ||
        a.path_constraints.size() != b.path_constraints.size() ||
        a.integral_constraints.size() != b.integral_constraints.size() ||
        a.terminal_costs.empty() != b.terminal_costs.empty())
      return false;
    for (std::size_t c = 0; c < a.integral_constraints.size(); ++c)
      if (a.integral_constraints[c].term->size() != b.integral_constraints[c].term->size())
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
      if (a.points[k].phase != b.points[k].phase || a.points[k].side != b.points[k].side)
        return false;
  }
  return true;
}

}  // namespace galileo
