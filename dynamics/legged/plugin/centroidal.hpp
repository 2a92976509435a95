#pragma once

// The `centroidal` dynamics of a legged robot and the terms that need its kinematics, all in
// one plugin library (the terms find the model through the phase's dynamics).

#include <galileo/plugin/plugin.hpp>

#include "galileo/legged/centroidal_model.hpp"

namespace galileo::legged {

class Centroidal final : public Dynamics {
 public:
  explicit Centroidal(const Config& p);

  int nx() const override { return 13 + model_.robot().num_joints(); }
  int ndx() const override { return 12 + model_.robot().num_joints(); }
  int nu() const override { return model_.num_contact_inputs() + model_.robot().num_joints(); }
  std::vector<std::string> state_names() const override { return model_.state_names(); }
  std::vector<std::string> control_names() const override { return model_.control_names(); }
  std::string default_manifold() const override {
    return "[{type: euclidean, dim: 6}, " + model_.base_manifold() +
           ", {type: euclidean, dim: " + std::to_string(model_.robot().num_joints()) + "}]";
  }
  // The model's shared data serves the dynamics and the legged terms of this phase alike,
  // so that a collocation point computes its kinematics once.
  void evaluate(double, const double* x, const double* u, double* xi,
                DynamicsData*) const override {
    model_.evaluate(x, u, xi, model_.shared_data());
  }
  void evaluate(double, const Jet1* x, const Jet1* u, Jet1* xi, DynamicsData*) const override {
    model_.evaluate(x, u, xi, model_.shared_data());
  }
  void evaluate(double, const Jet2* x, const Jet2* u, Jet2* xi, DynamicsData*) const override {
    model_.evaluate(x, u, xi, model_.shared_data());
  }
  void evaluate(double, const Taped* x, const Taped* u, Taped* xi, DynamicsData*) const override {
    model_.evaluate(x, u, xi, model_.shared_data());
  }
  const CentroidalModel& model() const { return model_; }

 private:
  CentroidalModel model_;
};

/// Registers the legged terms (legged_contact) and the gait schedule.
void register_legged_terms(PluginRegistrar& registrar);
/// Registers the single_rigid_body dynamics.
void register_single_rigid_body(PluginRegistrar& registrar);
/// legged_contact and legged_touchdown for a single_rigid_body phase; nullptr if the
/// phase's dynamics is not single_rigid_body.
std::shared_ptr<PathConstraint> make_srb_contact(const Config& p, const TermContext& ctx);
std::shared_ptr<BoundaryConstraint> make_srb_touchdown(const Config& p, const TermContext& point);

}  // namespace galileo::legged
