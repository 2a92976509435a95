#pragma once

// A legged robot's kinematic tree and inertias, read from any model MuJoCo loads (MJCF or
// URDF, through mj_loadXML), plus the contacts a problem file names. Plain data: the
// templated kinematics in kinematics.hpp evaluate it on any scalar.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <utility>
#include <vector>
#include "galileo/core/constants.hpp"

namespace galileo::legged {

enum class ContactType {
  kPoint,  ///< 3-D force at a point (a foot sphere's centre; radius to the ground)
  kFlat,   ///< 6-D wrench at a sole's centre; a rectangle of half sizes in its frame
};

/// A contact the user names: a site of the model and its kind.
struct ContactSpec {
  std::string site;  ///< the site, and the foot's name everywhere else
  ContactType type = ContactType::kPoint;
  double radius = 0.0;       ///< point: distance from the site to the ground in stance
  double half_length = 0.0;  ///< flat: sole half size along the site's x
  double half_width = 0.0;   ///< flat: along the site's y
  std::string body;          ///< instead of a site: a body (URDF has no sites) ...
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< ... and a point in its frame

  static ContactSpec point(std::string site, double radius) {
    ContactSpec s;
    s.site = std::move(site);
    s.radius = radius;
    return s;
  }
  static ContactSpec flat(std::string site, double half_length, double half_width) {
    ContactSpec s;
    s.site = std::move(site);
    s.type = ContactType::kFlat;
    s.half_length = half_length;
    s.half_width = half_width;
    return s;
  }
};

struct RobotModel {
  struct Body {
    std::string name;
    int parent = -1;          ///< index into bodies; -1 for the floating base
    Eigen::Vector3d pos;      ///< frame origin in the parent's frame (zero joint angle)
    Eigen::Quaterniond quat;  ///< frame orientation in the parent's frame
    double mass = 0.0;
    Eigen::Vector3d com;      ///< centre of mass in the body frame
    Eigen::Matrix3d inertia;  ///< about the centre of mass, in the body frame
    int joint = -1;           ///< the hinge joint moving this body, or -1 (welded)
    int source_id = -1;       ///< the body's id in the MuJoCo model it came from
  };
  struct Joint {
    std::string name;
    int body = 0;
    Eigen::Vector3d axis;    ///< unit axis in the body frame
    Eigen::Vector3d anchor;  ///< a point on the axis, in the body frame
    double lower = -kInfinity;
    double upper = kInfinity;
    double effort = kInfinity;  ///< from the joint's motor
    /// What drives the joint: nothing, a torque motor (MuJoCo <motor>: fixed gain, no
    /// bias) or another actuator (a position or velocity servo).
    enum class Drive { kNone, kTorque, kServo } drive = Drive::kNone;
  };
  struct Contact {
    ContactSpec spec;
    int body = 0;
    Eigen::Vector3d pos;  ///< in the body frame
    Eigen::Matrix3d rot;  ///< contact frame in the body frame (z: the sole's normal)
  };

  std::string name;
  std::string path;
  std::vector<Body> bodies;   ///< bodies[0] is the floating base; parents before children
  std::vector<Joint> joints;  ///< the actuated hinge joints, in the model's qpos order
  std::vector<Contact> contacts;
  double total_mass = 0.0;
  /// qpos of the keyframe "home" if the model has one: base position, quaternion
  /// (w, x, y, z), joint angles.
  std::vector<double> home;

  int num_joints() const { return static_cast<int>(joints.size()); }

  /// Loads `path`; the contacts name sites of the model. Throws galileo::Error saying what
  /// is wrong (the file, MuJoCo's message, an unknown site listing the known ones, a joint
  /// that is not a hinge, a second tree).
  static RobotModel load(const std::string& path, const std::vector<ContactSpec>& contacts);
};

}  // namespace galileo::legged
