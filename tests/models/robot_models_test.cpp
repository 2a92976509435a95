// The bundled robot models load in MuJoCo 2.2.2 and stand in their home keyframe.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>

#include "testing/testing.hpp"

namespace galileo {
namespace {

struct ModelCase {
  std::string path;
  double total_mass;  // summed from the public descriptions the model was written from
  std::vector<std::string> feet;
  double foot_height;  // site height above the floor when standing
  double kp, kd;       // a joint PD hold that keeps it standing
  friend void PrintTo(const ModelCase& c, std::ostream* os) { *os << c.path; }
};

class RobotModels : public ::testing::TestWithParam<ModelCase> {};

TEST_P(RobotModels, LoadAndStandInTheHomeKeyframe) {
  const ModelCase& c = GetParam();
  char err[1000] = "";
  std::unique_ptr<mjModel, void (*)(mjModel*)> model(
      mj_loadXML(testing::SourcePath(c.path).c_str(), nullptr, err, sizeof err), mj_deleteModel);
  ASSERT_TRUE(model) << err;
  mjModel* m = model.get();
  std::unique_ptr<mjData, void (*)(mjData*)> data(mj_makeData(m), mj_deleteData);
  mjData* d = data.get();
  const int key = mj_name2id(m, mjOBJ_KEY, "home");
  ASSERT_GE(key, 0) << "no home keyframe";
  mj_resetDataKeyframe(m, d, key);
  mj_forward(m, d);
  double mass = 0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(mass, c.total_mass, 1e-3);
  EXPECT_EQ(m->nu, 12);
  for (const auto& foot : c.feet) {
    const int s = mj_name2id(m, mjOBJ_SITE, foot.c_str());
    ASSERT_GE(s, 0) << foot;
    EXPECT_NEAR(d->site_xpos[3 * s + 2], c.foot_height, 1e-4) << foot << " touches the floor";
  }
  EXPECT_GE(d->ncon, static_cast<int>(c.feet.size()));
  // Torque-controlled: a joint PD hold within the torque limits keeps it up for 2 s.
  const double z0 = d->qpos[2];
  for (int i = 0; i < 2000; ++i) {
    for (int a = 0; a < m->nu; ++a) {
      const int j = m->actuator_trnid[2 * a];
      const int qa = m->jnt_qposadr[j], va = m->jnt_dofadr[j];
      const double tau = c.kp * (m->key_qpos[key * m->nq + qa] - d->qpos[qa]) - c.kd * d->qvel[va];
      d->ctrl[a] =
          std::min(std::max(tau, m->actuator_ctrlrange[2 * a]), m->actuator_ctrlrange[2 * a + 1]);
    }
    mj_step(m, d);
  }
  EXPECT_GT(d->qpos[2], z0 - 0.05) << "the base sank";
  EXPECT_GT(d->qpos[3], 0.99) << "the base tipped over";
}

INSTANTIATE_TEST_SUITE_P(
    Bundled, RobotModels,
    ::testing::Values(
        ModelCase{"models/go1/go1.xml",
                  12.743448,
                  {"FR_foot", "FL_foot", "RR_foot", "RL_foot"},
                  0.023,
                  60,
                  2},
        ModelCase{"models/humanoid/humanoid.xml", 130.131, {"l_sole", "r_sole"}, 0.0, 3000, 100}),
    [](const auto& info) {
      return info.index == 0 ? std::string("go1") : std::string("humanoid");
    });

}  // namespace
}  // namespace galileo
