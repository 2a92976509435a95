// Our templated kinematics against MuJoCo's own numbers on random configurations: body
// frames (xpos, xmat), the centre of mass (subtree_com), contact points and their
// velocities (site_xpos, mj_jacSite), the centroidal momentum (mj_subtreeVel, and cinert with
// cvel), and the CoM Jacobian (mj_jacSubtreeCom). Also: derivatives by AD against MuJoCo.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "galileo/legged/kinematics.hpp"
#include "testing/testing.hpp"

namespace galileo::legged {
namespace {

struct Case {
  std::string path;
  std::vector<ContactSpec> contacts;
  friend void PrintTo(const Case& c, std::ostream* os) { *os << c.path; }
};

class VersusMujoco : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    const std::string path = testing::SourcePath(GetParam().path);
    robot_ = std::make_unique<RobotModel>(RobotModel::load(path, GetParam().contacts));
    char err[1000];
    m_ = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
    ASSERT_NE(m_, nullptr) << err;
    d_ = mj_makeData(m_);
  }
  void TearDown() override {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  // A random configuration within the joint ranges and a random velocity, set in MuJoCo.
  void randomize(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::Quaterniond q(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
    double* qpos = d_->qpos;
    qpos[0] = 3 * u(rng);
    qpos[1] = 3 * u(rng);
    qpos[2] = 1 + u(rng);
    qpos[3] = q.w();
    qpos[4] = q.x();
    qpos[5] = q.y();
    qpos[6] = q.z();
    for (int k = 0; k < robot_->num_joints(); ++k) {
      const auto& j = robot_->joints[k];
      const double s = 0.5 * (1 + u(rng));
      qpos[7 + k] = std::isfinite(j.lower) ? j.lower + s * (j.upper - j.lower) : 3 * u(rng);
    }
    for (int i = 0; i < m_->nv; ++i) d_->qvel[i] = 2 * u(rng);
    mj_forward(m_, d_);
    mj_subtreeVel(m_, d_);
  }
  std::unique_ptr<RobotModel> robot_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
};

TEST_P(VersusMujoco, FramesComMomentumAndContactsAgree) {
  const RobotModel& r = *robot_;
  std::mt19937 rng(41);
  KinematicsData<double> kd(r);
  for (int sample = 0; sample < 25; ++sample) {
    randomize(rng);
    compute_kinematics(r, d_->qpos, d_->qpos + 3, d_->qpos + 7, kd);
    for (std::size_t b = 0; b < r.bodies.size(); ++b) {
      const int id = r.bodies[b].source_id;
      const Eigen::Vector3d p = kd.base + kd.p[b];
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(p[i], d_->xpos[3 * id + i], 1e-10) << r.bodies[b].name;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(kd.R[b](i, j), d_->xmat[9 * id + 3 * i + j], 1e-10);
    }
    const int base = r.bodies[0].source_id;
    const Eigen::Vector3d com = kd.base + kd.com;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(com[i], d_->subtree_com[3 * base + i], 1e-10);
    EXPECT_NEAR(kd.mass, r.total_mass, 1e-12);

    // MuJoCo's free joint: qvel = (world linear velocity of the base, body angular velocity).
    const Eigen::Matrix3d& R = kd.R[0];
    const Eigen::Vector3d v_world(d_->qvel[0], d_->qvel[1], d_->qvel[2]);
    const Eigen::Vector3d w_b(d_->qvel[3], d_->qvel[4], d_->qvel[5]);
    const Eigen::Vector3d v_b = R.transpose() * v_world;
    const Eigen::Matrix<double, 6, 1> h = centroidal_momentum(kd, v_b, w_b, d_->qvel + 6);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(h[i], r.total_mass * d_->subtree_linvel[3 * base + i], 1e-10) << "linear";
      EXPECT_NEAR(h[3 + i], d_->subtree_angmom[3 * base + i], 1e-10) << "angular about the CoM";
    }
    // The same from MuJoCo's com-based inertias and velocities (about subtree_com[root]):
    // K = sum I_O w + mc x v,  L = sum m v - mc x w  with cinert = (I_O, mc, m), cvel = (w, v).
    Eigen::Vector3d L = Eigen::Vector3d::Zero(), K = Eigen::Vector3d::Zero();
    for (int b = 1; b < m_->nbody; ++b) {
      const double* ci = d_->cinert + 10 * b;
      Eigen::Matrix3d IO;
      IO << ci[0], ci[3], ci[4], ci[3], ci[1], ci[5], ci[4], ci[5], ci[2];
      const Eigen::Vector3d mc(ci[6], ci[7], ci[8]);
      const Eigen::Vector3d w(d_->cvel[6 * b], d_->cvel[6 * b + 1], d_->cvel[6 * b + 2]);
      const Eigen::Vector3d v(d_->cvel[6 * b + 3], d_->cvel[6 * b + 4], d_->cvel[6 * b + 5]);
      K += IO * w + mc.cross(v);
      L += ci[9] * v - mc.cross(w);
    }
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(h[i], L[i], 1e-10) << "linear from cinert, cvel";
      EXPECT_NEAR(h[3 + i], K[i], 1e-10) << "angular from cinert, cvel";
    }
    // Base twist from momentum inverts the momentum map.
    Eigen::Vector3d v_back, w_back;
    base_twist(kd, h.data(), d_->qvel + 6, &v_back, &w_back);
    EXPECT_LT((v_back - v_b).norm(), 1e-10);
    EXPECT_LT((w_back - w_b).norm(), 1e-10);

    // Contacts: positions and velocities.
    std::vector<double> jacp(3 * m_->nv), jacr(3 * m_->nv);
    for (std::size_t i = 0; i < r.contacts.size(); ++i) {
      const ContactSpec& spec = r.contacts[i].spec;
      const Eigen::Vector3d x = contact_position(r, kd, static_cast<int>(i));
      if (spec.body.empty()) {
        const int s = mj_name2id(m_, mjOBJ_SITE, spec.site.c_str());
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(x[k], d_->site_xpos[3 * s + k], 1e-10);
        mj_jacSite(m_, d_, jacp.data(), jacr.data(), s);
      } else {  // a point on a body: xpos + xmat offset
        const int b = mj_name2id(m_, mjOBJ_BODY, spec.body.c_str());
        mjtNum point[3];
        for (int k = 0; k < 3; ++k) {
          point[k] = d_->xpos[3 * b + k];
          for (int j = 0; j < 3; ++j) point[k] += d_->xmat[9 * b + 3 * k + j] * spec.offset[j];
          EXPECT_NEAR(x[k], point[k], 1e-10);
        }
        mj_jac(m_, d_, jacp.data(), jacr.data(), point, b);
      }
      const Eigen::Vector3d w_world = R * w_b;
      const Eigen::Vector3d v =
          contact_velocity(r, kd, static_cast<int>(i), v_world, w_world, d_->qvel + 6);
      const Eigen::Vector3d w =
          contact_angular_velocity(r, kd, static_cast<int>(i), w_world, d_->qvel + 6);
      for (int k = 0; k < 3; ++k) {
        double vm = 0, wm = 0;
        for (int j = 0; j < m_->nv; ++j) {
          vm += jacp[k * m_->nv + j] * d_->qvel[j];
          wm += jacr[k * m_->nv + j] * d_->qvel[j];
        }
        EXPECT_NEAR(v[k], vm, 1e-10) << "contact velocity";
        EXPECT_NEAR(w[k], wm, 1e-10) << "contact angular velocity";
      }
    }
    // CoM Jacobian, joint columns: A_L / M.
    std::vector<double> jcom(3 * m_->nv);
    mj_jacSubtreeCom(m_, d_, jcom.data(), base);
    for (int k = 0; k < r.num_joints(); ++k)
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(kd.A(i, k) / kd.mass, jcom[i * m_->nv + 6 + k], 1e-10);
  }
}

TEST_P(VersusMujoco, AutomaticDerivativesOfTheCentreOfMassMatchMujoco) {
  // d com / d q_k by AD of compute_kinematics equals MuJoCo's CoM Jacobian column k.
  const RobotModel& r = *robot_;
  std::mt19937 rng(43);
  randomize(rng);
  const int nj = r.num_joints();
  KinematicsData<Jet1> kd(r);
  std::vector<Jet1> pos(3), quat(4), q(nj);
  for (int i = 0; i < 3; ++i) pos[i] = Jet1(d_->qpos[i]);
  for (int i = 0; i < 4; ++i) quat[i] = Jet1(d_->qpos[3 + i]);
  std::vector<double> jcom(3 * m_->nv);
  mj_jacSubtreeCom(m_, d_, jcom.data(), r.bodies[0].source_id);
  for (int k0 = 0; k0 < nj; k0 += kJetWidth) {
    for (int k = 0; k < nj; ++k) {
      q[k] = Jet1(d_->qpos[7 + k]);
      if (k >= k0 && k < k0 + kJetWidth) q[k].v[k - k0] = 1.0;
    }
    compute_kinematics(r, pos.data(), quat.data(), q.data(), kd);
    for (int k = k0; k < std::min(nj, k0 + kJetWidth); ++k)
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(kd.com[i].v[k - k0], jcom[i * m_->nv + 6 + k], 1e-10);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Robots, VersusMujoco,
    ::testing::Values(
        Case{"models/go1/go1.xml", {{"FR_foot"}, {"FL_foot"}, {"RR_foot"}, {"RL_foot"}}},
        Case{"models/humanoid/humanoid.xml",
             {{"l_sole", ContactType::kFlat, 0, 0.1302, 0.0643},
              {"r_sole", ContactType::kFlat, 0, 0.1302, 0.0643}}},
        // URDF: feet as points on bodies.
        Case{"tests/dynamics/data/biped.urdf",
             {{"l_foot", ContactType::kPoint, 0.02, 0, 0, "l_shank", {0.01, 0, -0.3}},
              {"r_foot", ContactType::kPoint, 0.02, 0, 0, "r_shank", {0, 0.01, -0.3}}}}),
    [](const auto& info) {
      return std::string(info.index == 0 ? "go1" : info.index == 1 ? "humanoid" : "urdf_biped");
    });

TEST(RobotModelLoad, ErrorsNameTheProblem) {
  try {
    RobotModel::load(testing::SourcePath("models/go1/go1.xml"), {{"FR_toe"}});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no site 'FR_toe'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("FR_foot"), std::string::npos) << e.what();
  }
  try {
    ContactSpec foot;
    foot.site = "toe";
    foot.body = "FR_toe";
    RobotModel::load(testing::SourcePath("models/go1/go1.xml"), {foot});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no body 'FR_toe'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("FR_calf"), std::string::npos) << e.what();
  }
  try {
    RobotModel::load(testing::SourcePath("models/missing.xml"), {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not load"), std::string::npos) << e.what();
  }
}

TEST(RobotModelLoad, AChangedFileIsReadAgain) {
  // Compiled models are cached per file; editing the file must not serve the old model.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "galileo_model_cache_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path copy = dir / "go1.xml";
  std::filesystem::copy_file(testing::SourcePath("models/go1/go1.xml"), copy,
                             std::filesystem::copy_options::overwrite_existing);
  const double m1 = RobotModel::load(copy.string(), {}).total_mass;
  EXPECT_EQ(RobotModel::load(copy.string(), {}).total_mass, m1);
  std::ifstream in(copy);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::string trunk = "mass=\"5.204\"";
  ASSERT_NE(text.find(trunk), std::string::npos);
  text.replace(text.find(trunk), trunk.size(), "mass=\"6.204\"");
  std::ofstream(copy) << text;
  std::filesystem::last_write_time(
      copy, std::filesystem::last_write_time(copy) + std::chrono::seconds(2));
  EXPECT_NEAR(RobotModel::load(copy.string(), {}).total_mass, m1 + 1.0, 1e-12);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace galileo::legged
