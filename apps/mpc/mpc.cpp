#include "galileo/mpc/mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "galileo/core/error.hpp"
#include "galileo/core/problem_file.hpp"
#include "galileo/core/solve.hpp"

namespace galileo::mpc {
namespace {

// Linear interpolation of a phase's samples at time t (inside its span).
void interpolate(const PhaseTrajectory& tr, double t, std::vector<double>* x,
                 std::vector<double>* u) {
  const auto it = std::upper_bound(tr.t.begin(), tr.t.end(), t);
  const std::size_t hi =
      std::min<std::size_t>(std::max<std::ptrdiff_t>(it - tr.t.begin(), 1), tr.t.size() - 1);
  const std::size_t lo = hi - 1;
  const double span = tr.t[hi] - tr.t[lo];
  const double s = span > 0 ? std::clamp((t - tr.t[lo]) / span, 0.0, 1.0) : 0.0;
  x->resize(tr.x[lo].size());
  u->resize(tr.u[lo].size());
  for (std::size_t i = 0; i < x->size(); ++i) (*x)[i] = (1 - s) * tr.x[lo][i] + s * tr.x[hi][i];
  for (std::size_t i = 0; i < u->size(); ++i) (*u)[i] = (1 - s) * tr.u[lo][i] + s * tr.u[hi][i];
}

// A measured start beyond the first phase's state bounds (MuJoCo's joint limits are soft)
// taken at them: the plan could not start from it.
void clamp_into_bounds(const Phase& first, std::vector<double>* x) {
  for (std::size_t i = 0; i < x->size(); ++i) {
    if (i < first.state_lower.size()) (*x)[i] = std::max((*x)[i], first.state_lower[i]);
    if (i < first.state_upper.size()) (*x)[i] = std::min((*x)[i], first.state_upper[i]);
  }
}

// The MPC's defaults, each where the user's keys do not give it: without a terminal state
// the costs alone pull the plan back, so the pose weighs more than the offline defaults.
void apply_defaults(const Config& params, legged::GaitWeights* w) {
  const Config* given = params.find("weights");
  const auto unset = [given](const char* key) { return given == nullptr || !given->has(key); };
  if (unset("position")) w->position = 1.0e4;
  if (unset("orientation")) w->orientation = 1.0e3;
}

// A measurement or command that is not finite is refused rather than planned from.
void check_finite(const std::vector<double>* x, const Mpc::Command& command) {
  if (x != nullptr && !std::all_of(x->begin(), x->end(), [](double v) { return std::isfinite(v); }))
    throw Error("the MPC's start state is not finite");
  if (!std::isfinite(command.forward) || !std::isfinite(command.lateral) ||
      !std::isfinite(command.yaw_rate))
    throw Error("the MPC's command (forward, lateral, yaw_rate) is not finite");
}

}  // namespace

double heading_of(const double* q) {
  return std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
}

void merge_defaults(Config into, const Config& defaults) {
  for (const std::string& key : defaults.keys()) {
    const Config& d = defaults.at(key);
    if (!into.has(key))
      into.set(key, d);
    else if (d.is_map() && into.find(key)->is_map())
      merge_defaults(*into.find(key), d);
  }
}

Mpc::Mpc(PluginHost& host, Options options) : host_(host), options_(std::move(options)) {
  backend_ = options_.backend_instance ? options_.backend_instance
                                       : host_.make_backend(options_.backend, Config::map());
  // Primal and dual warm start: the problem's guess is the last plan shifted, and each
  // solve starts from the last one's multipliers (Ipopt: 9.4 iterations an update on the
  // Go1's trot against 15.7 from the shifted plan alone).
  workspace_.warm_multipliers = options_.dual_warm_start;
  std::string why;
  if (!backend_->validate(options_.solver, &why)) throw Error("MPC solver options: " + why);
  const Config& feet = options_.dynamics.at("feet");
  for (std::size_t i = 0; i < feet.size(); ++i) {
    const Config& f = feet[i];
    if (f.is_scalar())
      feet_.push_back(f.as_string());
    else if (f.has("site"))
      feet_.push_back(f.at("site").as_string());
    else
      feet_.push_back(f.get("name", f.at("body").as_string()));
  }
  rigid_body_ = options_.dynamics.at("type").as_string() == "single_rigid_body";
  if (options_.horizon_phases < 1) throw Error("the MPC needs at least one horizon phase");
  set_gait(0.0, options_.gait, options_.phase_duration);
  read_schedule();
}

void Mpc::read_schedule() {
  // The user's node itself, under `schedule` as the problem loader had it: its keys are read
  // and checked here, and its messages name the user's file.
  Config params = options_.schedule;
  if (!params.is_map()) params.fail("the MPC's schedule keys must be a map");
  for (const char* key :
       {"type", "dynamics", "gait", "phase_duration", "settle", "finish", "first_phase_elapsed",
        "first_phase_number", "segments", "degree", "start", "goal", "height"})
    if (params.has(key))
      params.find(key)->fail(
          std::string("'") + key +
          "' is set by the MPC (from the gait, the mesh, the measured state and the command)");
  // The reader needs a gait; each update replaces it, as it does the mesh.
  Config gait = Config::sequence();
  for (const auto& set : options_.gait) {
    Config stance = Config::sequence();
    for (const std::string& name : set) stance.push_back(Config::scalar(name));
    gait.push_back(stance);
  }
  params.set("dynamics", options_.dynamics);
  params.set("gait", gait);
  Config root = Config::map();
  root.set("schedule", params);
  const Config& dyn_spec = params.at("dynamics");
  if (!dyn_spec.is_map()) dyn_spec.fail("dynamics: a legged dynamics spec {type: centroidal, ...}");
  const std::string dyn_type = dyn_spec.at("type").as_string();
  if (dyn_type != "centroidal" && dyn_type != "single_rigid_body")
    dyn_spec.at("type").fail("the gait schedule needs type: centroidal or single_rigid_body");
  model_ = std::make_unique<const legged::CentroidalModel>(
      legged::CentroidalModel::from_config(dyn_spec));
  dyn_spec.check_all_used();
  gait_template_ = legged::read_gait_request(params, *model_);
  // Unset, the controls' degree follows the mesh's, which the updates set.
  if (!params.has("control_degree")) gait_template_.control_degree.reset();
  apply_defaults(params, &gait_template_.weights);
  schedule_where_ = params.location();
  // One problem from the home pose checks the keys' values before any update.
  const Config first =
      legged::write_gait(request(horizon(0.0), 0.0, nullptr, Command{}), *model_, schedule_where_);
  params.check_all_used();
  load_problem(first, host_, ".", &last_problem_);
}

void Mpc::set_gait(double t, const std::vector<std::vector<std::string>>& gait,
                   double phase_duration) {
  if (gait.empty()) throw Error("the MPC needs a gait (stance sets of one cycle)");
  if (!(phase_duration > 0)) throw Error("the MPC needs a positive phase duration");
  GaitSpan span;
  span.duration = phase_duration;
  for (const auto& set : gait) {
    std::vector<bool> mask(feet_.size(), false);
    for (const std::string& name : set) {
      const auto it = std::find(feet_.begin(), feet_.end(), name);
      if (it == feet_.end())
        throw Error("gait: '" + name + "' is not one of the contacts" + did_you_mean(name, feet_));
      mask[it - feet_.begin()] = true;
    }
    span.stance.push_back(mask);
  }
  if (gaits_.empty()) {
    gaits_.push_back(std::move(span));
    return;
  }
  const std::size_t s = span_at(t);
  const GaitSpan& g = gaits_[s];
  // The first boundary of the running gait at or after t (a phase is never cut short).
  const double k = std::ceil((t - g.start) / g.duration - 1e-9);
  span.start = g.start + std::max(0.0, k) * g.duration;
  gaits_.resize(s + 1);
  if (span.start <= g.start + 1e-12)
    gaits_[s] = std::move(span);
  else
    gaits_.push_back(std::move(span));
}

std::size_t Mpc::span_at(double t) const {
  std::size_t s = 0;
  while (s + 1 < gaits_.size() && gaits_[s + 1].start <= t + 1e-12) ++s;
  return s;
}

Mpc::Plan Mpc::horizon(double t) const {
  // The gait clock: the contact phase t is in, and what is left of it.
  std::size_t s = span_at(t);
  const GaitSpan* g = &gaits_[s];
  long k = static_cast<long>(std::floor((t - g->start) / g->duration));
  double remaining = g->start + (k + 1) * g->duration - t;
  if (remaining < 1e-9 * g->duration) {  // on a boundary, up to rounding
    ++k;
    remaining += g->duration;
  }
  Plan next;
  next.t0 = t;
  next.first_number = k;
  for (std::size_t i = 0; i < s; ++i)  // spans begin on their predecessors' boundaries
    next.first_number += std::lround((gaits_[i + 1].start - gaits_[i].start) / gaits_[i].duration);
  double start = t;
  for (int p = 0; p < options_.horizon_phases; ++p) {
    next.phase_start.push_back(start);
    next.stance.push_back(g->stance[static_cast<std::size_t>(k) % g->stance.size()]);
    start += p == 0 ? remaining : g->duration;
    ++k;
    if (s + 1 < gaits_.size() && start >= gaits_[s + 1].start - 1e-9) {
      g = &gaits_[++s];
      k = 0;
    }
  }
  next.phase_start.push_back(start);
  return next;
}

legged::GaitRequest Mpc::request(const Plan& next, double elapsed,
                                 const std::vector<double>* x_measured,
                                 const Command& command) const {
  check_finite(x_measured, command);
  legged::GaitRequest r = gait_template_;
  r.gait.clear();
  r.phase_duration.clear();
  for (std::size_t p = 0; p < next.stance.size(); ++p) {
    std::vector<int> stance;
    for (std::size_t f = 0; f < feet_.size(); ++f)
      if (next.stance[p][f]) stance.push_back(static_cast<int>(f));
    r.gait.push_back(stance);
    r.phase_duration.push_back(next.phase_start[p + 1] - next.phase_start[p]);
  }
  r.settle = 0.0;
  r.first_phase_elapsed = elapsed;
  r.first_phase_number = static_cast<int>(next.first_number);
  r.segments = options_.segments;
  r.degree = options_.degree;
  if (x_measured != nullptr) {
    r.start.state = *x_measured;
    const std::vector<double>& home = model_->robot().home;
    if (rigid_body_)
      r.start.feet_on_ground = true;
    else
      r.start.joints.assign(home.begin() + 7, home.end());  // the posture to return to
    r.start.swing_targets = swing_targets(next);
    if (std::isfinite(command.heading)) {
      // The same heading within half a turn of the measured one: the path turns the short way.
      const double yaw = heading_of(x_measured->data() + 9);
      r.start.yaw = yaw + std::remainder(command.heading - yaw, 2 * M_PI);
    }
  }
  r.goal.velocity = Eigen::Vector2d(command.forward, command.lateral);
  r.goal.yaw_rate = command.yaw_rate;
  r.goal.at_rest = false;
  if (std::isfinite(command.height))
    r.height = command.height;
  else
    r.home_height = true;
  return r;
}

ProblemFile Mpc::write_problem(const legged::GaitRequest& request) {
  return load_problem(legged::write_gait(request, *model_, schedule_where_), host_, ".",
                      &last_problem_);
}

std::map<int, Eigen::Vector2d> Mpc::swing_targets(const Plan& next) const {
  std::map<int, Eigen::Vector2d> targets;
  // The rigid body's feet are states; the full kinematics' are where feet_positions says.
  if (!plan_.valid || (!rigid_body_ && !options_.feet_positions)) return targets;
  std::size_t p = 0;  // the plan's phase at next's start
  while (p + 1 < plan_.stance.size() && next.t0 >= plan_.phase_start[p + 1]) ++p;
  for (std::size_t f = 0; f < feet_.size(); ++f) {
    if (next.stance[0][f] || plan_.stance[p][f]) continue;  // not a swing the plan had begun
    std::size_t q = p + 1;
    while (q < plan_.stance.size() && !plan_.stance[q][f]) ++q;
    if (q == plan_.stance.size()) continue;  // it lands beyond the plan
    std::vector<double> x, u;
    std::vector<bool> stance;
    sample(plan_, plan_.phase_start[q], &x, &u, &stance);
    if (rigid_body_) {
      targets[static_cast<int>(f)] = Eigen::Vector2d(x[13 + 3 * f], x[14 + 3 * f]);
    } else {
      const std::vector<double> p = options_.feet_positions(x);
      if (p.size() != 3 * feet_.size())
        throw Error("feet_positions gave " + std::to_string(p.size()) + " numbers for " +
                    std::to_string(feet_.size()) + " feet (x, y, z each)");
      targets[static_cast<int>(f)] = Eigen::Vector2d(p[3 * f], p[3 * f + 1]);
    }
  }
  return targets;
}

bool Mpc::skip(double t, const Plan& next) const {
  // The last moments of a phase are not replanned: the current plan holds them, and merging
  // them into the next phase would put its stance feet down early, wherever they are.
  return plan_.valid && next.phase_start[1] - t < options_.min_first_phase &&
         plan_.phase_start.back() > next.phase_start[1];
}

ProblemFile Mpc::problem_at(double t, const Plan& next, const std::vector<double>& x_start,
                            const Command& command) {
  const double elapsed = std::max(0.0, gaits_[span_at(t)].duration - (next.phase_start[1] - t));
  ProblemFile pf = write_problem(request(next, elapsed, &x_start, command));
  for (FixedState& f : pf.problem.fixed_states)
    if (f.point.phase == 0 && f.point.side == EventSide::kStart && !f.tangent)
      clamp_into_bounds(pf.problem.phases[0], &f.value);
  // Warm start: the previous plan at the new phases' times (held at its end beyond it). A
  // phase's last point takes the plan's left limit there: the phase's own forces. The next
  // phase's (other feet in stance) had each cycle's QP move the stance feet's forces there
  // from zero to their load, which blocked its steps (3 of 8 interior-point iterations).
  // A phase the plan does not reach (the one a phase switch appends) keeps the schedule's
  // nominal guess: the plan's end state held over it, with the last phase's forces, took
  // the Go1's trot 10-12 interior-point iterations at each switch instead of 5.
  if (plan_.valid) {
    constexpr int kGuessPoints = 9;
    for (std::size_t p = 0; p < pf.problem.phases.size(); ++p) {
      if (next.phase_start[p] >= plan_.phase_start.back() - 1e-9) continue;
      PhaseGuess& g = pf.problem.phases[p].guess;
      g.s.clear();
      g.x.clear();
      g.u.clear();
      for (int j = 0; j < kGuessPoints; ++j) {
        const double s = static_cast<double>(j) / (kGuessPoints - 1);
        std::vector<double> x, u;
        std::vector<bool> ignored;
        sample(plan_, next.phase_start[p] + s * (next.phase_start[p + 1] - next.phase_start[p]), &x,
               &u, &ignored, j == kGuessPoints - 1);
        g.s.push_back(s);
        g.x.push_back(x);
        g.u.push_back(u);
      }
    }
  }
  return pf;
}

void Mpc::accept(const SolveResult& r, double t, Plan next, Summary* sum) {
  sum->solver = r.summary;
  const bool at_bound = r.summary.status == SolverStatus::kMaxIterations ||
                        r.summary.status == SolverStatus::kTimeLimit;
  if (r.summary.converged() ||
      (at_bound && r.summary.max_constraint_violation < options_.usable_violation)) {
    next.dense = r.dense;
    for (std::size_t p = 0; p < next.dense.phases.size(); ++p)
      for (double& ti : next.dense.phases[p].t) ti += t;
    next.valid = true;
    plan_ = std::move(next);
    sum->used = true;
  } else {
    ++failures_;
  }
}

Mpc::Summary Mpc::update(double t, const std::vector<double>& x_measured, const Command& command) {
  const auto t_build = std::chrono::steady_clock::now();
  prepared_.valid = false;
  Summary sum;
  Plan next = horizon(t);
  if (skip(t, next)) {
    sum.skipped = true;
    return sum;
  }
  ProblemFile pf = problem_at(t, next, x_measured, command);
  sum.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_build).count();
  const SolveResult r = solve_problem(pf.problem, *backend_, options_.solver, 10, &workspace_);
  last_problem_ = std::move(pf);
  sum.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_build).count();
  accept(r, t, std::move(next), &sum);
  return sum;
}

bool Mpc::prepare(double t, const Command& command, std::string* why_not) {
  const auto t0 = std::chrono::steady_clock::now();
  prepared_ = Prepared();
  std::string why;
  auto refuse = [&](const std::string& reason) {
    if (why_not != nullptr) *why_not = reason;
    return false;
  };
  if (!plan_.valid) return refuse("no plan yet to predict the state from");
  if (options_.solver.max_iterations != 1)
    return refuse("the split is the real-time iteration's: max_iterations must be 1");
  if (!backend_split_) return refuse(options_.backend + " has no preparation/feedback split");
  Prepared p;
  p.t = t;
  p.next = horizon(t);
  if (skip(t, p.next)) {
    p.skipped = p.valid = true;
    prepared_ = std::move(p);
    return true;
  }
  std::vector<double> x_predicted, u;
  std::vector<bool> stance;
  sample(t, &x_predicted, &u, &stance);
  ProblemFile pf = problem_at(t, p.next, x_predicted, command);
  const std::vector<FixedState>& fixed = pf.problem.fixed_states;
  const auto start = std::find_if(fixed.begin(), fixed.end(), [](const FixedState& f) {
    return f.point.phase == 0 && f.point.side == EventSide::kStart && !f.tangent;
  });
  if (start == fixed.end())
    return refuse("the problem has no fixed start state to feed the measurement into");
  p.start_index = static_cast<std::size_t>(start - fixed.begin());
  if (start->value.size() != x_predicted.size())
    return refuse("the start state is not the whole state");
  p.start_value = start->value;
  const bool prepared = prepare_problem(pf.problem, *backend_, options_.solver, &workspace_, &why);
  last_problem_ = std::move(pf);
  if (!prepared) {
    backend_split_ = false;  // not asked again
    return refuse(why);
  }
  p.valid = true;
  p.prepare_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  prepared_ = std::move(p);
  return true;
}

Mpc::Summary Mpc::feedback(double t, const std::vector<double>& x_measured,
                           const Command& command) {
  const auto t0 = std::chrono::steady_clock::now();
  Prepared p = std::move(prepared_);
  prepared_ = Prepared();
  // Prepared for another time, or the gait changed since (set_gait): a whole update.
  const Plan now = horizon(t);
  bool same = p.valid && std::fabs(p.t - t) < 1e-9 && now.stance == p.next.stance &&
              now.phase_start.size() == p.next.phase_start.size();
  for (std::size_t k = 0; same && k < now.phase_start.size(); ++k)
    same = std::fabs(now.phase_start[k] - p.next.phase_start[k]) < 1e-9;
  if (!same) return update(t, x_measured, command);
  Summary sum;
  sum.prepared = true;
  sum.prepare_s = p.prepare_s;
  if (p.skipped) {
    sum.skipped = true;
    return sum;
  }
  std::vector<double> start = x_measured;
  // The schedule puts the rigid body's measured stance feet down on their ground where they
  // are above it (feet_on_ground; foot f's height is state 15 + 3 f). The prepared start
  // has them there, the plan's stance feet being on it: the lower of the two heights.
  if (rigid_body_)
    for (std::size_t f = 0; f < feet_.size(); ++f)
      if (p.next.stance[0][f])
        start[15 + 3 * f] = std::min(start[15 + 3 * f], p.start_value[15 + 3 * f]);
  clamp_into_bounds(last_problem_.problem.phases[0], &start);
  workspace_.transcription->set_fixed_state(p.start_index, start);
  const SolveResult r = feedback_problem(*backend_, options_.solver, &workspace_);
  sum.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  accept(r, t, std::move(p.next), &sum);
  return sum;
}

bool Mpc::sample(const Plan& plan, double t, std::vector<double>* x, std::vector<double>* u,
                 std::vector<bool>* stance, bool left_limit) {
  if (!plan.valid) return false;
  const std::size_t n = plan.dense.phases.size();
  std::size_t p = 0;
  while (p + 1 < n && (left_limit ? t > plan.phase_start[p + 1] : t >= plan.phase_start[p + 1]))
    ++p;
  interpolate(plan.dense.phases[p], t, x, u);
  *stance = plan.stance[p];
  return true;
}

}  // namespace galileo::mpc
