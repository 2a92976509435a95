#include "impl.hpp"
#include "galileo/core/constants.hpp"

namespace galileo {

// ---------------------------------------------------------------------------------------

TranscriptionInterrupted::TranscriptionInterrupted()
    : std::runtime_error("interrupted while the problem was transcribed") {}

LgrTranscription::LgrTranscription(const Problem& problem, const Options& options)
    : impl_(std::make_unique<Impl>(problem, nullptr, options.derivatives, options.interrupt)) {}
LgrTranscription::LgrTranscription(const Problem& problem, const LgrTranscription* like,
                                   const Options& options)
    : impl_(std::make_unique<Impl>(problem, like != nullptr ? like->impl_.get() : nullptr,
                                   options.derivatives, options.interrupt)) {}
bool LgrTranscription::reused_structure() const { return impl_->reused; }
DerivativeStrategy LgrTranscription::derivatives() const { return impl_->strategy; }

void LgrTranscription::Impl::bind(const Problem& q) {
  problem = q;  // the same number of phases: their storage stays where P points
  for (PhaseData& pd : P) {
    pd.ph = &problem.phases[&pd - P.data()];
    phase_values(pd);
  }
  variable_values();
  row_bounds();
  values_valid = first_valid = kept_valid = false;  // the same x has other values now
  failure.clear();
}

bool LgrTranscription::rebind(const Problem& problem) {
  Impl& I = *impl_;
  problem.validate();
  if (!I.fits(problem)) return false;
  if (I.strategy != DerivativeStrategy::kTaped) {
    I.bind(problem);
    return true;
  }
  // The taped sparsity holds while the blocks' recordings at the new initial point lie inside
  // their patterns; else the problem has another shape, and the old one comes back.
  const Problem old = I.problem;
  I.bind(problem);
  if (!I.patterns_fit(I)) {
    I.bind(old);
    return false;
  }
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

std::string LgrTranscription::failure_message() const { return impl_->failure; }

std::string LgrTranscription::variable_name(int i) const {
  const Impl& I = *impl_;
  for (const PhaseData& pd : I.P) {
    if (i < pd.var_begin || i >= pd.var_end) continue;
    if (i == pd.T_index) return pd.label + " duration";
    for (std::size_t g = 0; g < pd.state_var.size(); ++g)
      if (i >= pd.state_var[g] && i < pd.state_var[g] + pd.nv)
        return pd.label + " state node " + std::to_string(g) +
               (pd.ambient ? " ambient " : " tangent ") + std::to_string(i - pd.state_var[g]);
    for (std::size_t c = 0; c < pd.control_var.size(); ++c)
      if (pd.control_var[c] >= 0 && i >= pd.control_var[c] && i < pd.control_var[c] + pd.nu)
        return pd.label + " control node " + std::to_string(c) + " " +
               pd.ph->dynamics->control_names()[i - pd.control_var[c]];
  }
  if (i >= I.par_var && i < I.par_var + I.npar)
    return "parameter '" + I.problem.parameters[i - I.par_var].name + "'";
  return Nlp::variable_name(i);
}

std::string LgrTranscription::constraint_name(int j) const {
  const Impl& I = *impl_;
  if (j < 0 || j >= I.m || I.row_block[j] < 0) return Nlp::constraint_name(j);
  const Block& b = I.blocks[I.row_block[j]];
  int output = 0;
  for (int r = 0; r < b.nout; ++r)
    if (b.row[r] == j) output = r;
  return I.describe_block(b, output, true);
}

const Problem& LgrTranscription::problem() const { return impl_->problem; }

double max_constraint_violation(Nlp& nlp, const double* x) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  std::vector<double> xl(n), xu(n), gl(m), gu(m), g(m);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  if (!nlp.constraints(x, g.data())) return kNaN;
  double v = 0;
  for (int i = 0; i < n; ++i) v = std::max({v, xl[i] - x[i], x[i] - xu[i]});
  for (int j = 0; j < m; ++j) v = std::max({v, gl[j] - g[j], g[j] - gu[j]});
  return v;
}

}  // namespace galileo
