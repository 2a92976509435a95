// The gait schedule: each named gait becomes the right phase sequence (which feet may carry
// force in each phase, read from the phases' control bounds), explicit lists and errors,
// a start for an MPC, a swing landing in the region it is aimed at, and on a stand that
// needs the friction limit, the smooth cone holds where the pyramid's corners are used.
#include <gtest/gtest.h>

#include <cmath>

#include "galileo/core/error.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

const std::string kGo1Feet =
    "    feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
    " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]\n";

std::string go1_schedule(const std::string& extra) {
  return "schedule:\n  type: gait\n  dynamics:\n    type: centroidal\n    model: " +
         testing::SourcePath("models/go1/go1.xml") + "\n" + kGo1Feet + extra;
}

std::string srb_schedule(const std::string& extra) {
  return "schedule:\n  type: gait\n  dynamics:\n    type: single_rigid_body\n    model: " +
         testing::SourcePath("models/go1/go1.xml") + "\n" + kGo1Feet + extra;
}

// Per phase, per foot: whether its normal force may be positive.
std::vector<std::vector<bool>> loaded_feet(const Problem& p, int feet) {
  std::vector<std::vector<bool>> out;
  for (const Phase& ph : p.phases) {
    std::vector<bool> row;
    for (int f = 0; f < feet; ++f) row.push_back(ph.control_upper[3 * f + 2] > 0);
    out.push_back(row);
  }
  return out;
}

TEST(GaitSchedule, NamedQuadrupedGaitsBecomePhases) {
  // Feet in the order FR, FL, RR, RL.
  const std::vector<std::pair<std::string, std::vector<std::vector<bool>>>> gaits = {
      {"stand", {{true, true, true, true}}},
      {"trot", {{false, true, true, false}, {true, false, false, true}}},
      {"pace", {{false, true, false, true}, {true, false, true, false}}},
      {"bound", {{false, false, true, true}, {true, true, false, false}}},
      {"pronk", {{true, true, true, true}, {false, false, false, false}}},
  };
  PluginHost host;
  for (const auto& [gait, cycle] : gaits) {
    const ProblemFile pf = testing::LoadProblem(
        go1_schedule("  gait: " + gait + "\n  cycles: 2\n  settle: 0.1\n  finish: 0.2\n"), host);
    std::vector<std::vector<bool>> expected{{true, true, true, true}};
    for (int c = 0; c < 2; ++c) expected.insert(expected.end(), cycle.begin(), cycle.end());
    expected.push_back({true, true, true, true});
    EXPECT_EQ(loaded_feet(pf.problem, 4), expected) << gait;
    EXPECT_EQ(pf.problem.phases.front().duration.value, 0.1) << gait;
    EXPECT_EQ(pf.problem.phases.back().duration.value, 0.2) << gait;
  }
}

TEST(GaitSchedule, ExplicitListsAndDurationsCycle) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(
      go1_schedule("  gait: [[FR_foot, FL_foot, RR_foot], [FL_foot, RR_foot, RL_foot], []]\n"
                   "  settle: 0\n  phase_duration: [0.2, 0.1]\n"),
      host);
  EXPECT_EQ(
      loaded_feet(pf.problem, 4),
      (std::vector<std::vector<bool>>{
          {true, true, true, false}, {false, true, true, true}, {false, false, false, false}}));
  ASSERT_EQ(pf.problem.phases.size(), 3u);
  EXPECT_EQ(pf.problem.phases[0].duration.value, 0.2);
  EXPECT_EQ(pf.problem.phases[1].duration.value, 0.1);
  EXPECT_EQ(pf.problem.phases[2].duration.value, 0.2);
}

TEST(GaitSchedule, PhasesAreNamedFromTheFirstPhaseNumber) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(
      go1_schedule("  gait: trot\n  settle: 0\n  first_phase_number: 7\n"), host);
  ASSERT_EQ(pf.problem.phases.size(), 2u);
  EXPECT_EQ(pf.problem.phases[0].name, "phase7");
  EXPECT_EQ(pf.problem.phases[1].name, "phase8");
  // The feet that land at the second phase's start are put down there.
  ASSERT_EQ(pf.problem.boundary.size(), 1u);
  EXPECT_EQ(pf.problem.boundary[0].points[0].phase, 1);
  EXPECT_THROW(testing::LoadProblem(go1_schedule("  gait: trot\n  first_phase_number: -1\n"), host),
               Error);
}

TEST(GaitSchedule, BadGaitsAreLocatedErrors) {
  PluginHost host;
  const auto expect = [&](const std::string& extra, const std::string& part) {
    try {
      testing::LoadProblem(go1_schedule(extra), host);
      FAIL() << "accepted: " << extra;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect("  gait: walk\n", "not known for 4 feet");
  expect("  gait: [[FR_foot, FL_fot]]\n", "'FL_fot' is not one of the feet");
  expect("  gait: trot\n  cycles: 0\n", "cycles must be at least 1");
  // A 756-byte file of 1e5 cycles ran out of memory writing the schedule's phases.
  expect("  gait: trot\n  cycles: 100000\n", "100000 cycles of 2 phases are more than 1000 phases");
  expect("  gait: trot\n  phase_duration: [0.3, -0.1]\n", "phase durations must be positive");
  expect("  gait: trot\n  terrain: {regions: [{vertices: [[0, 0], [1, 0]]}]}\n",
         "at least 3 vertices");
}

TEST(GaitSchedule, StartsFromAGivenStateTowardsAVelocityForAnMpc) {
  PluginHost host;
  const ProblemFile home = testing::LoadProblem(go1_schedule("  gait: trot\n"), host);
  ASSERT_EQ(home.problem.fixed_states.size(), 2u);  // at rest at both ends
  std::vector<double> x = home.problem.fixed_states.front().value;
  x[8] -= 0.03;  // the base 3 cm low, moving
  x[0] = 1.0;
  std::string state = "[";
  for (double v : x) state += std::to_string(v) + ",";
  state.back() = ']';
  const ProblemFile pf = testing::LoadProblem(
      go1_schedule("  gait: trot\n  settle: 0\n  first_phase_elapsed: 0.1\n  height: home\n"
                   "  start: {state: " +
                   state +
                   "}\n"
                   "  goal: {velocity: [0.3, 0], at_rest: false}\n"),
      host);
  ASSERT_EQ(pf.problem.fixed_states.size(), 1u) << "a final state was fixed";
  for (std::size_t i = 0; i < x.size(); ++i)
    EXPECT_NEAR(pf.problem.fixed_states.front().value[i], x[i], 1e-5) << i;
  // The nominal motion returns to the home height and moves at 0.3 m/s over the 0.6 s.
  const PhaseGuess& last = pf.problem.phases.back().guess;
  EXPECT_NEAR(last.x.back()[8], home.problem.fixed_states.front().value[8], 1e-9);
  EXPECT_NEAR(last.x.back()[6] - x[6], 0.3 * 0.6, 1e-9);
  try {
    testing::LoadProblem(go1_schedule("  gait: trot\n  first_phase_elapsed: -1\n"), host);
    FAIL() << "a negative elapsed time was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("first_phase_elapsed"), std::string::npos) << e.what();
  }
}

// From a given state the nominal posture is that state's joints, unless `joints` says
// otherwise (`home`: the keyframe's): an MPC's measured legs are mid-swing.
TEST(GaitSchedule, AGivenStatesJointsAreThePostureUnlessJointsAreGiven) {
  PluginHost host;
  const ProblemFile home = testing::LoadProblem(go1_schedule("  gait: stand\n"), host);
  std::vector<double> x = home.problem.fixed_states.front().value;
  const std::vector<double> q_home(x.begin() + 13, x.end());
  x[13 + 1] += 0.2;  // a thigh lifted
  std::string state = "[";
  for (double v : x) state += std::to_string(v) + ",";
  state.back() = ']';
  for (const std::string joints : {"", ", joints: home"}) {
    const ProblemFile pf = testing::LoadProblem(
        go1_schedule("  gait: stand\n  settle: 0\n  start: {state: " + state + joints + "}\n"),
        host);
    // The nominal guess's end: the posture held; the start: the given state.
    const std::vector<double>& end = pf.problem.phases.back().guess.x.back();
    const std::vector<double> q_end(end.begin() + 13, end.end());
    if (joints.empty()) {
      EXPECT_NEAR(q_end[1], x[13 + 1], 1e-5);  // as written, to 6 decimals
    } else {
      for (std::size_t j = 0; j < q_home.size(); ++j) EXPECT_NEAR(q_end[j], q_home[j], 1e-9) << j;
    }
    EXPECT_NEAR(pf.problem.fixed_states.front().value[13 + 1], x[13 + 1], 1e-5)
        << "the start moved";
  }
}

// A foot swinging at the start lands in the region it is aimed at (an MPC's last plan's
// landing), not in the one holding its nominal foothold. The rigid body's guess shows it:
// the foot lands on that region's height, moved inside it, and the base's home height
// follows the feet's mean ground.
TEST(GaitSchedule, ASwingLandsInTheRegionItIsAimedAt) {
  PluginHost host;
  const std::string base =
      "  gait: trot\n  settle: 0\n  height: home\n"
      "  terrain: {margin: 0.02, regions: [{height: 0, vertices: [[-1, -1], [0.25, -1], [0.25, 1], "
      "[-1, 1]]},"
      " {height: 0.05, vertices: [[0.3, -1], [2, -1], [2, 1], [0.3, 1]]}]}\n";
  const ProblemFile nominal = testing::LoadProblem(srb_schedule(base), host);
  const ProblemFile aimed = testing::LoadProblem(
      srb_schedule(base + "  start: {swing_targets: {FR_foot: [0.4, -0.13]}}\n"), host);
  ASSERT_EQ(nominal.problem.phases.size(), 2u);
  // The trot's first phase stands on FL and RR; FR (state 13-15) lands at the second's start.
  const std::vector<double>& x_nominal = nominal.problem.phases[1].guess.x.front();
  const std::vector<double>& x_aimed = aimed.problem.phases[1].guess.x.front();
  const double radius = 0.023;
  ASSERT_LT(x_nominal[13], 0.25) << "the nominal foothold should lie in the lower region";
  EXPECT_NEAR(x_nominal[15], radius, 1e-12);
  EXPECT_NEAR(x_aimed[15], 0.05 + radius, 1e-12);
  EXPECT_GE(x_aimed[13], 0.3 + 0.02 - 1e-12) << "the foothold is not inside the aimed region";
  // Of the four feet one is 0.05 higher at that instant.
  EXPECT_NEAR(x_aimed[8] - x_nominal[8], 0.05 / 4, 1e-12);
  // A swing the schedule does not see land ends over its aimed region too.
  const std::string one_phase =
      "  gait: [[FL_foot, RR_foot]]\n" + base.substr(base.find("  settle"));
  const ProblemFile in_air = testing::LoadProblem(
      srb_schedule(one_phase + "  start: {swing_targets: {FR_foot: [0.4, -0.13]}}\n"), host);
  ASSERT_EQ(in_air.problem.phases.size(), 1u);
  EXPECT_NEAR(in_air.problem.phases[0].guess.x.back()[15], 0.05 + radius, 1e-12);
  // Only a swinging foot has a target, and it is named.
  for (const auto& [target, part] : std::vector<std::pair<std::string, std::string>>{
           {"{FL_foot: [0, 0]}", "'FL_foot' is in stance at the start"},
           {"{FR_fot: [0, 0]}", "'FR_fot' is not one of the feet"},
           {"[0.4, 0]", "swing_targets: a map"}}) {
    try {
      testing::LoadProblem(srb_schedule(base + "  start: {swing_targets: " + target + "}\n"), host);
      ADD_FAILURE() << "accepted " << target;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  }
}

// A given state's stance feet are where it has them: on the full kinematics as on the rigid
// body, the first phase imposes no region on them (an MPC's measured foot may stand before a
// riser); from the nominal start it does, a row per edge of its region.
TEST(GaitSchedule, AGivenStatesStanceFeetGetNoRegion) {
  PluginHost host;
  const std::string base =
      "  gait: trot\n  settle: 0\n"
      "  terrain: {margin: 0.02, regions: [{height: 0, vertices: [[-1, -1], [2, -1], [2, 1], [-1, "
      "1]]}]}\n";
  const ProblemFile nominal = testing::LoadProblem(go1_schedule(base), host);
  std::vector<double> x = nominal.problem.fixed_states.front().value;
  std::string state = "[";
  for (double v : x) state += std::to_string(v) + ",";
  state.back() = ']';
  const ProblemFile given =
      testing::LoadProblem(go1_schedule(base + "  start: {state: " + state + "}\n"), host);
  // The first phase stands on two feet, each with four edges.
  const int rows_nominal = nominal.problem.phases[0].path_constraints.front().term->size();
  const int rows_given = given.problem.phases[0].path_constraints.front().term->size();
  EXPECT_EQ(rows_nominal - rows_given, 2 * 4);
  // Later stances are the schedule's: their regions are imposed either way.
  EXPECT_EQ(nominal.problem.phases[1].path_constraints.front().term->size(),
            given.problem.phases[1].path_constraints.front().term->size());
}

// Largest f_t - mu f_z over the feet and collocation points of a solved stand.
// An MPC's cycles ask one schedule object (load_problem's reuse). It keeps its robot model
// while the dynamics spec is the same, and writes what a new schedule writes: for other
// values, for other feet (a model of its own) and back. A spec with an unknown key is
// refused each time, not only when its model is first built.
TEST(GaitSchedule, AKeptScheduleWritesWhatANewOneWrites) {
  PluginHost host;
  const std::string reordered =
      testing::Replaced(go1_schedule("  gait: trot\n  cycles: 1\n"),
                        "{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023}",
                        "{site: FL_foot, radius: 0.023}, {site: FR_foot, radius: 0.023}");
  const std::vector<std::string> texts = {
      go1_schedule("  gait: trot\n  cycles: 1\n"),
      go1_schedule("  gait: trot\n  cycles: 2\n  settle: 0.2\n"), reordered,
      go1_schedule("  gait: trot\n  cycles: 1\n")};
  auto params = [](const std::string& text) {
    Config c = Config::from_yaml_string(text, "test.yaml").at("schedule");
    c.at("type");
    return c;
  };
  std::shared_ptr<Schedule> kept;
  std::vector<Config> written;
  for (const std::string& text : texts) {
    const Schedule* before = kept.get();
    const Config out = host.run_schedule("gait", params(text), &kept);
    ASSERT_NE(kept, nullptr);
    if (before != nullptr) EXPECT_EQ(kept.get(), before) << "a new object was made";
    EXPECT_TRUE(out.same_content(host.run_schedule("gait", params(text)))) << text;
    written.push_back(out);
  }
  EXPECT_FALSE(written[0].same_content(written[1]));
  EXPECT_FALSE(written[0].same_content(written[2])) << "the feet's order made no difference";
  EXPECT_TRUE(written[0].same_content(written[3]));

  const std::string typo =
      testing::Replaced(texts[0], "    type: centroidal\n", "    type: centroidal\n    modle: x\n");
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      host.run_schedule("gait", params(typo), &kept);
      ADD_FAILURE() << "the unknown key went unreported, attempt " << attempt;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("unknown key 'modle'"), std::string::npos) << e.what();
    }
  }

  // Through the loader: the next load asks the last one's object.
  const ProblemFile first =
      load_problem(Config::from_yaml_string(texts[0], "test.yaml"), host, ".");
  const ProblemFile next =
      load_problem(Config::from_yaml_string(texts[1], "test.yaml"), host, ".", &first);
  ASSERT_NE(first.schedule, nullptr);
  EXPECT_EQ(next.schedule.get(), first.schedule.get());
  EXPECT_EQ(next.problem.phases[0].dynamics.get(), first.problem.phases[0].dynamics.get());
}

double worst_cone(const SolveResult& r, double mu) {
  double worst = -1e9;
  for (const PhaseTrajectory& tr : r.trajectory.phases)
    for (std::size_t i = 1; i < tr.t.size(); ++i)  // u at t0 is extrapolated
      for (int f = 0; f < 4; ++f) {
        const double* F = tr.u[i].data() + 3 * f;
        worst = std::max(worst, std::hypot(F[0], F[1]) - mu * F[2]);
      }
  return worst;
}

TEST(GaitSchedule, TheSmoothConeHoldsWhereThePyramidsCornersWouldNot) {
  // A diagonal shift on low friction (mu = 0.1) needs tangential forces at the cone's limit.
  PluginHost host;
  const auto solve = [&](const std::string& cone) {
    const SolveResult r = testing::SolveYaml(
        "solver: {tolerance: 1.0e-6, constraint_tolerance: 1.0e-6, max_iterations: 300}\n" +
            go1_schedule("  gait: stand\n  settle: 0\n  phase_duration: 0.6\n  segments: 2\n"
                         "  cone: " +
                         cone +
                         "\n  friction: 0.1\n"
                         "  goal: {displacement: [0.04, 0.04, 0]}\n"),
        host);
    EXPECT_EQ(r.summary.status, SolverStatus::kSuccess) << cone << ": " << r.summary.message;
    return worst_cone(r, 0.1);
  };
  const double smooth = solve("smooth"), pyramid = solve("pyramid");
  EXPECT_LT(smooth, 1e-6);
  EXPECT_GT(smooth, -1e-3) << "the cone is not active: the test would not tell the cones apart";
  EXPECT_GT(pyramid, 1e-2) << "the pyramid's corners (|f_t| up to sqrt(2) mu f_z) were not used";
}

}  // namespace
}  // namespace galileo
