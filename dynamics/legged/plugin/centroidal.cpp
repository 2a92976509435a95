// Centroidal momentum dynamics with full kinematics (docs/legged.md), the legged model of
// the paper:
//   x = (h, base pose, q_j):  h = (L, K) linear momentum and angular momentum about the CoM
//       (world axes), the base pose on r3xso3 (default, the paper's F_exp) or se3, joint angles;
//   u = (one input per contact: a world-frame force f_i (point feet) or wrench (f_i, tau_i)
//       (flat feet), then joint rates v_j);
//   L' = sum f_i + M g,   K' = sum (p_i - c) x f_i + tau_i,
//   base twist (v_b, w_b) = the one that gives momentum h with joint rates v_j (A_G^-1),
//   q_j' = v_j.
// The contacts' kinds and the robot come from the parameters:
//   model: path of an MJCF or URDF file (relative to the problem file), feet: a list of
//   {site, type: point | flat, radius, half_length, half_width}, base: r3xso3 | se3,
//   gravity: [0, 0, -9.81].
#include <galileo/plugin/plugin.hpp>

#include <filesystem>

#include "centroidal.hpp"
#include "galileo/core/error.hpp"

namespace galileo::legged {

Centroidal::Centroidal(const Config& p) : model_(CentroidalModel::from_config(p)) {}

}  // namespace galileo::legged

GALILEO_PLUGIN(registrar) {
  galileo::legged::register_legged_terms(registrar);
  galileo::legged::register_single_rigid_body(registrar);
  registrar.add_dynamics("centroidal", GALILEO_VERSION,
                         "centroidal momentum dynamics with full kinematics of a legged robot; "
                         "parameters model, feet, base, gravity",
                         [](const galileo::Config& p) -> std::shared_ptr<galileo::Dynamics> {
                           return std::make_shared<galileo::legged::Centroidal>(p);
                         });
}
