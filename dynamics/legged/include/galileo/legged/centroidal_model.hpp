#pragma once

// The centroidal model of a legged robot as the dynamics plugins and the legged terms use it:
// the robot, its contacts, the layout of state and control, and the dynamics, templated on
// the scalar (see dynamics/legged/plugin/centroidal.cpp for the equations).

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "galileo/core/config.hpp"
#include "galileo/core/dynamics.hpp"
#include "galileo/legged/kinematics.hpp"

namespace galileo::legged {

/// Buffers for the four scalar types. The model owns one set that its dynamics and legged
/// terms share (single-threaded, like the NLP that evaluates them).
struct CentroidalData final : DynamicsData {
  explicit CentroidalData(const RobotModel& r) : d0(r), d1(r), d2(r), d3(r) {}
  KinematicsData<double> d0;
  KinematicsData<Jet1> d1;
  KinematicsData<Jet2> d2;
  KinematicsData<Taped> d3;
  std::vector<double> x0;  // the configurations the buffers hold
  std::vector<Jet1> x1;
  std::vector<Jet2> x2;
  std::vector<Taped> x3;
  std::vector<double> config;  // a dual configuration's values
  template <class T>
  KinematicsData<T>& get() {
    if constexpr (std::is_same_v<T, double>)
      return d0;
    else if constexpr (std::is_same_v<T, Jet1>)
      return d1;
    else if constexpr (std::is_same_v<T, Jet2>)
      return d2;
    else
      return d3;
  }
  template <class T>
  std::vector<T>& last() {
    if constexpr (std::is_same_v<T, double>)
      return x0;
    else if constexpr (std::is_same_v<T, Jet1>)
      return x1;
    else if constexpr (std::is_same_v<T, Jet2>)
      return x2;
    else
      return x3;
  }
};

class CentroidalModel {
 public:
  /// From plugin parameters: model (path, relative to the problem file), feet, base, gravity.
  static CentroidalModel from_config(const Config& params);
  CentroidalModel(RobotModel robot, std::string base_manifold, Eigen::Vector3d gravity);

  const RobotModel& robot() const { return robot_; }
  const std::string& base_manifold() const { return base_; }
  const Eigen::Vector3d& gravity() const { return gravity_; }
  int num_contacts() const { return static_cast<int>(robot_.contacts.size()); }
  /// 3 per point contact, 6 per flat contact.
  int contact_inputs(int i) const {
    return robot_.contacts[i].spec.type == ContactType::kFlat ? 6 : 3;
  }
  int contact_offset(int i) const { return offsets_[i]; }
  int num_contact_inputs() const { return offsets_.back(); }
  std::vector<std::string> state_names() const;
  std::vector<std::string> control_names() const;
  std::unique_ptr<DynamicsData> create_data() const {
    return std::make_unique<CentroidalData>(robot_);
  }
  CentroidalModel(const CentroidalModel& other)
      : CentroidalModel(other.robot_, other.base_, other.gravity_) {}

  // State layout: h (6) at 0, base position (3) at 6, quaternion (4) at 9, joints at 13.
  static constexpr int kMomentum = 0, kPosition = 6, kQuaternion = 9, kJoints = 13;

  /// Kinematics of a state into the data's buffers of scalar T. The dynamics and the legged
  /// terms of a collocation point see the same state one after the other, so the last
  /// configuration is remembered and not recomputed (compared value by value, derivative
  /// parts included).
  template <class T>
  KinematicsData<T>& kinematics(const T* x, DynamicsData* data) const {
    CentroidalData& cd = *static_cast<CentroidalData*>(data);
    KinematicsData<T>& kd = cd.get<T>();
    std::vector<T>& last = cd.last<T>();
    const int n = 7 + robot_.num_joints();
    if (static_cast<int>(last.size()) == n &&
        std::memcmp(last.data(), x + kPosition, n * sizeof(T)) == 0)
      return kd;
    if constexpr (!std::is_same_v<T, double>) {
      // A pass of derivatives along directions the configuration does not move in (a
      // control's): the kinematics' derivatives vanish and its values are the doubles', a
      // quarter of the dual passes per collocation point of a full-kinematics NLP.
      if (std::all_of(x + kPosition, x + kPosition + n,
                      [](const T& v) { return carries_no_derivative(v); })) {
        std::vector<double>&xd = cd.last<double>(), &q = cd.config;
        q.resize(n);
        for (int i = 0; i < n; ++i) q[i] = value_of(x[kPosition + i]);
        if (xd != q) {
          compute_kinematics(robot_, q.data(), q.data() + 3, q.data() + 7, cd.get<double>());
          xd = q;
        }
        promote(cd.get<double>(), &kd);
        last.assign(x + kPosition, x + kPosition + n);
        return kd;
      }
    }
    compute_kinematics(robot_, x + kPosition, x + kQuaternion, x + kJoints, kd);
    last.assign(x + kPosition, x + kPosition + n);
    return kd;
  }
  /// A data object shared by everything evaluated on this model in one thread (the dynamics
  /// and the legged terms of a phase), so that they share the kinematics cache. Made on the
  /// first call: a model only read for its layout (the single rigid body's, the gait
  /// schedule's, three per MPC cycle) never sizes the kinematics buffers.
  DynamicsData* shared_data() const {
    if (!shared_) shared_ = std::make_unique<CentroidalData>(robot_);
    return shared_.get();
  }

  /// xi = (h', base twist (v_b, w_b), v_j), with the kinematics in `data` (nullptr: the
  /// model's shared data).
  template <class T>
  void evaluate(const T* x, const T* u, T* xi, DynamicsData* data) const {
    const KinematicsData<T>& kd = kinematics(x, data ? data : shared_data());
    Vec3<T> force = kd.mass * gravity_.template cast<T>();
    Vec3<T> torque = Vec3<T>::Zero();
    for (int i = 0; i < num_contacts(); ++i) {
      const T* fi = u + offsets_[i];
      const Vec3<T> f(fi[0], fi[1], fi[2]);
      const RobotModel::Contact& c = robot_.contacts[i];
      const Vec3<T> arm = kd.p[c.body] + kd.R[c.body] * c.pos.template cast<T>() - kd.com;
      force += f;
      torque += arm.cross(f);
      if (c.spec.type == ContactType::kFlat) torque += Vec3<T>(fi[3], fi[4], fi[5]);
    }
    for (int i = 0; i < 3; ++i) {
      xi[i] = force[i];
      xi[3 + i] = torque[i];
    }
    const T* vj = u + num_contact_inputs();
    Vec3<T> v_b, w_b;
    base_twist(kd, x + kMomentum, vj, &v_b, &w_b);
    for (int i = 0; i < 3; ++i) {
      xi[6 + i] = v_b[i];
      xi[9 + i] = w_b[i];
    }
    for (int k = 0; k < robot_.num_joints(); ++k) xi[12 + k] = vj[k];
  }

 private:
  RobotModel robot_;
  std::string base_;
  Eigen::Vector3d gravity_;
  std::vector<int> offsets_;  // per contact, into u; the last entry is the total
  mutable std::unique_ptr<DynamicsData> shared_;
};

}  // namespace galileo::legged
