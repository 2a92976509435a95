// The gait schedule's reader: its parameters, read and checked where they are written.
#include <algorithm>
#include <cmath>

#include "gait_detail.hpp"
#include "galileo/core/error.hpp"
#include "galileo/legged/gait.hpp"

namespace galileo::legged {
namespace {

using detail::contains;
using detail::first_stance;
using detail::has_phases;

void read_gait(const Config& params, const CentroidalModel& model, GaitRequest* r) {
  const Config& gait = params.at("gait");
  if (gait.is_sequence()) {
    for (std::size_t k = 0; k < gait.size(); ++k) {
      std::vector<int> set;
      for (const std::string& site : gait[k].as_strings()) {
        const int i = foot_index(model, site);
        if (i < 0) gait[k].fail("'" + site + "' is not one of the feet");
        set.push_back(i);
      }
      r->gait.push_back(set);
    }
    return;
  }
  const std::string name = gait.as_string();
  const int feet = model.num_contacts();
  r->gait = named_gait(name, feet);
  if (r->gait.empty())
    gait.fail("gait '" + name + "' is not known for " + std::to_string(feet) +
              " feet (four feet: stand, trot, pace, bound, pronk; two feet: stand, walk; or a list "
              "of stance sets)");
  r->cycles = params.get("cycles", r->cycles);
  if (r->cycles < 1) params.at("cycles").fail("cycles must be at least 1");
  if (static_cast<double>(r->cycles) * r->gait.size() > GaitRequest::kMaxPhases)
    params.at("cycles").fail(std::to_string(r->cycles) + " cycles of " +
                             std::to_string(r->gait.size()) + " phases are more than " +
                             std::to_string(GaitRequest::kMaxPhases) + " phases");
}

void read_durations(const Config& params, GaitRequest* r) {
  if (const Config* d = params.find("phase_duration")) {
    r->phase_duration = d->is_sequence() ? d->as_vector() : std::vector<double>{d->as_double()};
    if (r->phase_duration.empty()) d->fail("expected a duration or a non-empty list of them");
  }
  for (double d : r->phase_duration)
    if (!(d > 0)) params.at("phase_duration").fail("phase durations must be positive");
  r->settle = params.get("settle", r->settle);
  r->finish = params.get("finish", r->finish);
  if (r->settle < 0 || r->finish < 0) params.fail("settle and finish must not be negative");
  if (!has_phases(*r))
    params.at("gait").fail("no phases: the gait is empty and there is no settle or finish phase");
}

void read_start(const Config& params, const CentroidalModel& model, GaitRequest* r) {
  const Config* s = params.find("start");
  if (s == nullptr) return;
  const RobotModel& robot = model.robot();
  const int nj = robot.num_joints();
  GaitStart& start = r->start;
  if (const Config* p = s->find("position")) {
    const auto v = p->as_vector(3);
    start.position = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (const Config* y = s->find("yaw")) start.yaw = y->as_double();
  if (const Config* q = s->find("joints")) {
    if (q->is_scalar() && q->as_string() == "home")
      start.joints.assign(robot.home.begin() + 7, robot.home.end());
    else
      start.joints = q->as_vector(nj);
  }
  if (const Config* x = s->find("state"))
    start.state = x->as_vector(13 + (r->rigid_body ? 3 * model.num_contacts() : nj));
  start.feet_on_ground = s->get("feet_on_ground", false);
  if (start.feet_on_ground && (!r->rigid_body || start.state.empty()))
    s->at("feet_on_ground")
        .fail("feet_on_ground applies to a given rigid-body state (start.state)");
}

void read_goal(const Config& params, GaitGoal* goal) {
  const Config* g = params.find("goal");
  if (g == nullptr) return;
  if (const Config* d = g->find("displacement")) {
    const auto v = d->as_vector(3);
    goal->displacement = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (const Config* v = g->find("velocity")) {
    const auto xy = v->as_vector(2);
    goal->velocity = Eigen::Vector2d(xy[0], xy[1]);
  }
  goal->yaw = g->get("yaw", goal->yaw);
  goal->yaw_rate = g->get("yaw_rate", goal->yaw_rate);
  goal->at_rest = g->get("at_rest", goal->at_rest);
}

// A key's value read into a request must satisfy `ok`, said by `what` at the key (a default
// is valid): the problem the schedule writes would otherwise refuse it at a key the user
// never wrote, or solve nonsense.
void require(const Config& map, const char* key, bool ok, const char* what) {
  if (!ok && map.has(key)) map.at(key).fail(std::string(key) + " " + what);
}

// Friction, terrain, limits and the mesh.
void read_limits(const Config& params, GaitRequest* r) {
  r->friction = params.get("friction", r->friction);
  r->cone = params.get("cone", r->cone);
  r->terrain = Terrain::from_config(params.find("terrain"));
  r->clearance = params.get("clearance", r->clearance);
  r->max_force = params.get("max_force", r->max_force);
  if (r->rigid_body) {
    r->foot_velocity_limit = params.get("foot_velocity_limit", r->foot_velocity_limit);
    if (const Config* reach = params.find("reach")) {
      r->reach = reach->as_vector(3);
      for (double v : r->reach)
        if (!(v > 0)) reach->fail("reach: three positive half sizes (m)");
    }
  } else {
    r->joint_velocity_limit = params.get("joint_velocity_limit", r->joint_velocity_limit);
  }
  r->segments = params.get("segments", r->segments);
  r->degree = params.get("degree", r->degree);
  r->control_degree = params.get("control_degree", r->degree);
  require(params, "friction", r->friction > 0, "must be positive");
  require(params, "cone", r->cone == "pyramid" || r->cone == "smooth", "must be pyramid or smooth");
  require(params, "clearance", r->clearance >= 0, "must not be negative (m)");
  require(params, "max_force", r->max_force > 0, "must be positive (N)");
  require(params, "foot_velocity_limit", r->foot_velocity_limit > 0, "must be positive (m/s)");
  require(params, "joint_velocity_limit", r->joint_velocity_limit > 0, "must be positive (rad/s)");
  require(params, "segments", r->segments >= 1, "must be at least 1");
  require(params, "degree", r->degree >= 1 && r->degree <= 40, "must be in [1, 40]");
  require(params, "control_degree", *r->control_degree >= 1 && *r->control_degree <= r->degree,
          "must be in [1, degree]");
}

// The rigid body's weights and the full kinematics' have keys of their own.
void read_weights(const Config& params, bool rigid_body, GaitWeights* w) {
  const Config* c = params.find("weights");
  if (c == nullptr) return;
  w->momentum = c->get("momentum", w->momentum);
  w->position = c->get("position", w->position);
  w->orientation = c->get("orientation", w->orientation);
  w->force = c->get("force", w->force);
  if (rigid_body) {
    w->feet = c->get("feet", w->feet);
    w->foot_velocity = c->get("foot_velocity", w->foot_velocity);
  } else {
    w->joints = c->get("joints", w->joints);
    w->joint_rate = c->get("joint_rate", w->joint_rate);
    w->feet = c->get("feet", w->feet);
  }
  for (const auto& [key, value] : {std::pair<const char*, double>{"momentum", w->momentum},
                                   {"position", w->position},
                                   {"orientation", w->orientation},
                                   {"force", w->force},
                                   {"joints", w->joints},
                                   {"joint_rate", w->joint_rate},
                                   {"foot_velocity", w->foot_velocity},
                                   {"feet", w->feet}})
    require(*c, key, value >= 0, "must not be negative (a weight)");
}

void read_swing_targets(const Config& params, const CentroidalModel& model, GaitRequest* r) {
  const Config* s = params.find("start");
  const Config* targets = s != nullptr ? s->find("swing_targets") : nullptr;
  if (targets == nullptr) return;
  if (!targets->is_map()) targets->fail("swing_targets: a map {foot site: [x, y]}");
  std::vector<std::string> sites;
  for (int i = 0; i < model.num_contacts(); ++i)
    sites.push_back(model.robot().contacts[i].spec.site);
  const std::vector<int> stance = first_stance(*r, model.num_contacts());
  for (const std::string& site : targets->keys()) {
    const Config& xy = targets->at(site);
    const int i = foot_index(model, site);
    if (i < 0) xy.fail("'" + site + "' is not one of the feet" + did_you_mean(site, sites));
    if (contains(stance, i))
      xy.fail("'" + site + "' is in stance at the start: only a swinging foot has a target");
    const auto aim = xy.as_vector(2);
    r->start.swing_targets[i] = Eigen::Vector2d(aim[0], aim[1]);
  }
}

}  // namespace

// In the order the keys were always read, so that of several errors the same one is told.
GaitRequest read_gait_request(const Config& params, const CentroidalModel& model) {
  GaitRequest r;
  r.dynamics = params.at("dynamics");
  r.rigid_body = r.dynamics.at("type").as_string() == "single_rigid_body";
  read_gait(params, model, &r);
  read_durations(params, &r);
  if (model.robot().home.empty())
    params.fail("the robot model has no 'home' keyframe to start from");
  read_start(params, model, &r);
  read_goal(params, &r.goal);
  r.first_phase_elapsed = params.get("first_phase_elapsed", r.first_phase_elapsed);
  if (r.first_phase_elapsed < 0)
    params.at("first_phase_elapsed").fail("first_phase_elapsed must not be negative");
  r.first_phase_number = params.get("first_phase_number", r.first_phase_number);
  if (r.first_phase_number < 0)
    params.at("first_phase_number").fail("first_phase_number must not be negative");
  read_limits(params, &r);
  read_weights(params, r.rigid_body, &r.weights);
  // The nominal base height: the start's, a number, or `home`, e.g. for an MPC that starts
  // from a measured state and should return to its standing height.
  if (const Config* h = params.find("height")) {
    if (h->is_scalar() && h->as_string() == "home")
      r.home_height = true;
    else
      r.height = h->as_double();
  }
  read_swing_targets(params, model, &r);
  return r;
}

}  // namespace galileo::legged
