#pragma once

// Forward kinematics, centre of mass and the centroidal momentum matrix of a RobotModel,
// templated on the scalar so that Galileo's dual numbers differentiate them (Orin,
// Goswami and Lee 2013).
//
// Configuration: base position p (world), base quaternion (w, x, y, z), joint angles q.
// Velocity: the base twist (v_b, w_b) in the base frame (what the se3 and r3xso3 manifolds
// integrate) and joint rates. Momentum h = (L, K): linear momentum, and angular momentum
// about the centre of mass, in world axes. With the composite inertia I_c about the CoM,
//   L = M R v_b + M (R w_b) x (p - c) + A_L q',    K = I_c R w_b + A_K q',
// where the joint columns A = [A_L; A_K] come from each joint's subtree turning rigidly
// about its axis. All buffers live in KinematicsData: evaluation does not allocate.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "galileo/legged/robot_model.hpp"

namespace galileo::legged {

template <class T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <class T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

template <class T>
Mat3<T> skew(const Vec3<T>& v) {
  Mat3<T> S;
  S << T(0.0), -v.z(), v.y(), v.z(), T(0.0), -v.x(), -v.y(), v.x(), T(0.0);
  return S;
}

/// Rotation matrix of a quaternion (w, x, y, z), normalized first.
template <class T>
Mat3<T> rotation_of(const T* q) {
  using std::sqrt;
  const T n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const T w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  Mat3<T> R;
  R << 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
      2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
      2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y);
  return R;
}

/// Rotation by angle about a unit axis (Rodrigues).
template <class T>
Mat3<T> axis_rotation(const Eigen::Vector3d& a, const T& angle) {
  using std::cos;
  using std::sin;
  const T c = cos(angle), s = sin(angle), v = 1.0 - c;
  Mat3<T> R;
  R << c + a.x() * a.x() * v, a.x() * a.y() * v - a.z() * s, a.x() * a.z() * v + a.y() * s,
      a.y() * a.x() * v + a.z() * s, c + a.y() * a.y() * v, a.y() * a.z() * v - a.x() * s,
      a.z() * a.x() * v - a.y() * s, a.z() * a.y() * v + a.x() * s, c + a.z() * a.z() * v;
  return R;
}

// Symmetric 3x3 results computed on their upper triangle and mirrored: a third fewer
// operations (and nodes on a tape), and exactly symmetric.

/// A B^T for A B^T symmetric (R I R^T with A = R I, B = R).
template <class T>
Mat3<T> symmetric_product(const Mat3<T>& A, const Mat3<T>& B) {
  Mat3<T> S;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      S(i, j) = A(i, 0) * B(j, 0) + A(i, 1) * B(j, 1) + A(i, 2) * B(j, 2);
      if (j != i) S(j, i) = S(i, j);
    }
  return S;
}

/// S + m (|c|^2 I - c c^T): S with a point mass m at c added (parallel axes), sign -1 to
/// take it away.
template <class T>
Mat3<T> plus_point_mass(const Mat3<T>& S, const T& m, const Vec3<T>& c, double sign = 1.0) {
  const T s = c.squaredNorm();
  Mat3<T> out;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      const T p = i == j ? T(s - c[i] * c[i]) : T(-(c[i] * c[j]));
      out(i, j) = S(i, j) + sign * (m * p);
      if (j != i) out(j, i) = out(i, j);
    }
  return out;
}

/// S += A for symmetric S and A.
template <class T>
void add_symmetric(Mat3<T>& S, const Mat3<T>& A) {
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      S(i, j) += A(i, j);
      if (j != i) S(j, i) = S(i, j);
    }
}

/// Everything the kinematics computes for one configuration. Positions are relative to the
/// base origin p (world axes), which keeps sums of inertias free of cancellation wherever
/// the robot is; add p for world positions.
template <class T>
struct KinematicsData {
  explicit KinematicsData(const RobotModel& r)
      : R(r.bodies.size()),
        p(r.bodies.size()),
        c(r.bodies.size()),
        sub_mass(r.bodies.size()),
        sub_mc(r.bodies.size()),
        sub_J(r.bodies.size()),
        axis(r.joints.size()),
        anchor(r.joints.size()),
        A(6, r.joints.size()) {}
  Vec3<T> base;                 ///< p, the base origin in the world
  std::vector<Mat3<T>> R;       ///< body orientations in the world
  std::vector<Vec3<T>> p;       ///< body origins, relative to the base origin
  std::vector<Vec3<T>> c;       ///< body centres of mass, relative to the base origin
  std::vector<T> sub_mass;      ///< subtree masses
  std::vector<Vec3<T>> sub_mc;  ///< subtree sum of m c
  std::vector<Mat3<T>> sub_J;   ///< subtree inertia about the base origin
  std::vector<Vec3<T>> axis;    ///< joint axes in the world
  std::vector<Vec3<T>> anchor;  ///< points on the joint axes, relative to the base origin
  T mass;
  Vec3<T> com;                            ///< CoM relative to the base origin
  Mat3<T> Ic;                             ///< composite inertia about the CoM, world axes
  Eigen::Matrix<T, 6, Eigen::Dynamic> A;  ///< joint columns of the centroidal momentum matrix
};

/// Body frames, joint axes and the centroidal quantities (mass, com, Ic, A) at (p, quat, q).
template <class T>
void compute_kinematics(const RobotModel& r, const T* base_pos, const T* base_quat, const T* q,
                        KinematicsData<T>& d) {
  const int nb = static_cast<int>(r.bodies.size());
  d.base = Vec3<T>(base_pos[0], base_pos[1], base_pos[2]);
  for (int i = 0; i < nb; ++i) {
    const RobotModel::Body& b = r.bodies[i];
    if (b.parent < 0) {
      d.R[i] = rotation_of(base_quat);
      d.p[i].setZero();
    } else {
      const Mat3<T> Rq = d.R[b.parent] * b.quat.toRotationMatrix().template cast<T>();
      const Vec3<T> origin = d.p[b.parent] + d.R[b.parent] * b.pos.template cast<T>();
      if (b.joint >= 0) {
        // A hinge turns the body about its axis through the anchor (MuJoCo's convention).
        const RobotModel::Joint& j = r.joints[b.joint];
        const Mat3<T> Rj = axis_rotation(j.axis, q[b.joint]);
        d.R[i] = Rq * Rj;
        d.p[i] = origin + Rq * (j.anchor.template cast<T>() - Rj * j.anchor.template cast<T>());
        d.axis[b.joint] = Rq * j.axis.template cast<T>();
        d.anchor[b.joint] = d.p[i] + d.R[i] * j.anchor.template cast<T>();
      } else {
        d.R[i] = Rq;
        d.p[i] = origin;
      }
    }
    d.c[i] = d.p[i] + d.R[i] * b.com.template cast<T>();
    // Own inertia about the base origin: R I R^T + m (|c|^2 I - c c^T).
    const Mat3<T> RI = d.R[i] * b.inertia.template cast<T>();
    d.sub_mass[i] = T(b.mass);
    d.sub_mc[i] = b.mass * d.c[i];
    d.sub_J[i] = plus_point_mass(symmetric_product(RI, d.R[i]), T(b.mass), d.c[i]);
  }
  for (int i = nb - 1; i > 0; --i) {
    const int par = r.bodies[i].parent;
    d.sub_mass[par] += d.sub_mass[i];
    d.sub_mc[par] += d.sub_mc[i];
    add_symmetric(d.sub_J[par], d.sub_J[i]);
  }
  d.mass = d.sub_mass[0];
  d.com = d.sub_mc[0] / d.mass;
  d.Ic = plus_point_mass(d.sub_J[0], d.mass, d.com, -1.0);
  for (int k = 0; k < r.num_joints(); ++k) {
    // Joint k turns its subtree S rigidly about axis a through anchor o.
    const int b = r.joints[k].body;
    const T m = d.sub_mass[b];
    const Vec3<T> cs = d.sub_mc[b] / m;
    const Mat3<T> Is = plus_point_mass(d.sub_J[b], m, cs, -1.0);
    const Vec3<T>& a = d.axis[k];
    const Vec3<T> vs = a.cross(cs - d.anchor[k]);  // velocity of the subtree's CoM
    d.A.template block<3, 1>(0, k) = m * vs;
    d.A.template block<3, 1>(3, k) = Is * a + m * (cs - d.com).cross(vs);
  }
}

/// `from` as constants of scalar T (derivatives zero).
template <class T>
void promote(const KinematicsData<double>& from, KinematicsData<T>* to) {
  to->base = from.base.template cast<T>();
  for (std::size_t i = 0; i < from.R.size(); ++i) {
    to->R[i] = from.R[i].template cast<T>();
    to->p[i] = from.p[i].template cast<T>();
    to->c[i] = from.c[i].template cast<T>();
    to->sub_mass[i] = T(from.sub_mass[i]);
    to->sub_mc[i] = from.sub_mc[i].template cast<T>();
    to->sub_J[i] = from.sub_J[i].template cast<T>();
  }
  for (std::size_t k = 0; k < from.axis.size(); ++k) {
    to->axis[k] = from.axis[k].template cast<T>();
    to->anchor[k] = from.anchor[k].template cast<T>();
  }
  to->mass = T(from.mass);
  to->com = from.com.template cast<T>();
  to->Ic = from.Ic.template cast<T>();
  to->A = from.A.template cast<T>();
}

/// World position of contact i (its site).
template <class T>
Vec3<T> contact_position(const RobotModel& r, const KinematicsData<T>& d, int i) {
  const RobotModel::Contact& c = r.contacts[i];
  return d.base + d.p[c.body] + d.R[c.body] * c.pos.template cast<T>();
}

/// World orientation of contact i's frame.
template <class T>
Mat3<T> contact_rotation(const RobotModel& r, const KinematicsData<T>& d, int i) {
  const RobotModel::Contact& c = r.contacts[i];
  return d.R[c.body] * c.rot.template cast<T>();
}

/// World velocity of contact i's point for the base twist (linear velocity of the base
/// origin v_p and angular velocity w, both world axes) and joint rates qd.
template <class T>
Vec3<T> contact_velocity(const RobotModel& r, const KinematicsData<T>& d, int i, const Vec3<T>& v_p,
                         const Vec3<T>& w, const T* qd) {
  const RobotModel::Contact& c = r.contacts[i];
  const Vec3<T> x = d.p[c.body] + d.R[c.body] * c.pos.template cast<T>();
  Vec3<T> v = v_p + w.cross(x);
  for (int b = c.body; b > 0; b = r.bodies[b].parent) {
    const int k = r.bodies[b].joint;
    if (k >= 0) v += d.axis[k].cross(x - d.anchor[k]) * qd[k];
  }
  return v;
}

/// Angular velocity of contact i's frame, world axes.
template <class T>
Vec3<T> contact_angular_velocity(const RobotModel& r, const KinematicsData<T>& d, int i,
                                 const Vec3<T>& w, const T* qd) {
  Vec3<T> out = w;
  for (int b = r.contacts[i].body; b > 0; b = r.bodies[b].parent) {
    const int k = r.bodies[b].joint;
    if (k >= 0) out += d.axis[k] * qd[k];
  }
  return out;
}

/// The centroidal momentum h = (L, K) of a motion: base twist in the base frame, joint rates.
template <class T>
Eigen::Matrix<T, 6, 1> centroidal_momentum(const KinematicsData<T>& d, const Vec3<T>& v_b,
                                           const Vec3<T>& w_b, const T* qd) {
  const Mat3<T>& R = d.R[0];
  const Vec3<T> w = R * w_b;
  Eigen::Matrix<T, 6, 1> h;
  h.template head<3>() = d.mass * (R * v_b + w.cross(d.com));
  h.template tail<3>() = d.Ic * w;
  for (int k = 0; k < d.A.cols(); ++k) h += d.A.col(k) * qd[k];
  return h;
}

/// The base twist (v_b, w_b), base frame, that gives momentum h with joint rates qd:
///   w = I_c^-1 (K - A_K qd),   R v_b = (L - A_L qd) / M + c x w   (c relative to the base).
template <class T>
void base_twist(const KinematicsData<T>& d, const T* h, const T* qd, Vec3<T>* v_b, Vec3<T>* w_b) {
  Eigen::Matrix<T, 6, 1> rest;
  for (int i = 0; i < 6; ++i) rest[i] = h[i];
  for (int k = 0; k < d.A.cols(); ++k) rest -= d.A.col(k) * qd[k];
  const Vec3<T> w = d.Ic.inverse() * rest.template tail<3>();
  const Mat3<T>& R = d.R[0];
  *w_b = R.transpose() * w;
  *v_b = R.transpose() * (rest.template head<3>() / d.mass + d.com.cross(w));
}

}  // namespace galileo::legged
