#pragma once

#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/export.hpp"

namespace galileo {

/// Per-evaluation scratch a model may need (Crocoddyl's Model/Data split): created once per
/// evaluation context by Dynamics::create_data(), so that evaluation never allocates.
class GALILEO_API DynamicsData {
 public:
  virtual ~DynamicsData() = default;
};

/// What a dynamics factory knows about the problem: its static parameters by name, whose
/// values the transcription passes behind the state, x[nx() + i] (as for terms, TermContext).
struct DynamicsContext {
  std::vector<std::string> parameters;
  /// Whether the caller passes t behind the parameters, x[nx() + parameters.size()], as the
  /// call's scalar (as TermContext::active_time).
  bool active_time = false;
};

/// Continuous dynamics xi = f(t, x, u), where xi is the body (right-trivialized) velocity in
/// the tangent space at x: for a vector space simply dx/dt.
///
/// Buffers: x has nx() entries (ambient coordinates of the phase manifold), followed by the
/// problem's static parameters and the time (DynamicsContext), u has nu(), xi has ndx().
/// `data` is what create_data() returned (may be nullptr).
class GALILEO_API Dynamics {
 public:
  virtual ~Dynamics() = default;

  virtual int nx() const = 0;
  virtual int ndx() const = 0;
  virtual int nu() const = 0;
  /// nx() and nu() names, used as column names in outputs.
  virtual std::vector<std::string> state_names() const;
  virtual std::vector<std::string> control_names() const;
  /// The manifold to use when the problem file names none, as YAML (e.g. "euclidean").
  virtual std::string default_manifold() const { return "euclidean"; }
  /// Whether f depends on t. A time-varying model is refused in phases whose start time or
  /// duration is free unless it reads t from its state buffer (DynamicsContext::active_time)
  /// and says so: time_differentiable(), whose derivatives in the durations then follow.
  virtual bool time_varying() const { return false; }
  virtual bool time_differentiable() const { return false; }
  virtual std::unique_ptr<DynamicsData> create_data() const { return nullptr; }

  virtual void evaluate(double t, const double* x, const double* u, double* xi,
                        DynamicsData* data) const = 0;
  virtual void evaluate(double t, const Jet1* x, const Jet1* u, Jet1* xi,
                        DynamicsData* data) const = 0;
  virtual void evaluate(double t, const Jet2* x, const Jet2* u, Jet2* xi,
                        DynamicsData* data) const = 0;
  virtual void evaluate(double t, const Taped* x, const Taped* u, Taped* xi,
                        DynamicsData* data) const = 0;
};

namespace detail {
// Detection of the optional members of a templated model.
template <class M, class = void>
struct has_ndx : std::false_type {};
template <class M>
struct has_ndx<M, std::void_t<decltype(std::declval<const M&>().ndx())>> : std::true_type {};
template <class M, class = void>
struct has_state_names : std::false_type {};
template <class M>
struct has_state_names<M, std::void_t<decltype(std::declval<const M&>().state_names())>>
    : std::true_type {};
template <class M, class = void>
struct has_control_names : std::false_type {};
template <class M>
struct has_control_names<M, std::void_t<decltype(std::declval<const M&>().control_names())>>
    : std::true_type {};
template <class M, class = void>
struct has_default_manifold : std::false_type {};
template <class M>
struct has_default_manifold<M, std::void_t<decltype(std::declval<const M&>().default_manifold())>>
    : std::true_type {};
template <class M, class = void>
struct has_time_differentiable : std::false_type {};
template <class M>
struct has_time_differentiable<
    M, std::void_t<decltype(std::declval<const M&>().time_differentiable())>> : std::true_type {};
template <class M, class = void>
struct has_time_varying : std::false_type {};
template <class M>
struct has_time_varying<M, std::void_t<decltype(std::declval<const M&>().time_varying())>>
    : std::true_type {};
}  // namespace detail

/// Turns a model written once, templated on the scalar, into a Dynamics:
///
///   struct Model {
///     int nx() const; int nu() const;              // ndx() optional, defaults to nx()
///     template <class T> void operator()(double t, const T* x, const T* u, T* xi) const;
///     std::vector<std::string> state_names() const;   // optional
///     std::vector<std::string> control_names() const; // optional
///     bool time_varying() const;                      // optional, default false
///     bool time_differentiable() const;               // optional, default false
///     std::string default_manifold() const;           // optional, default "euclidean"
///   };
template <class Model>
class DynamicsT final : public Dynamics {
 public:
  template <class... Args>
  explicit DynamicsT(Args&&... args) : model_(std::forward<Args>(args)...) {}

  int nx() const override { return model_.nx(); }
  int ndx() const override {
    if constexpr (detail::has_ndx<Model>::value)
      return model_.ndx();
    else
      return model_.nx();
  }
  int nu() const override { return model_.nu(); }
  std::vector<std::string> state_names() const override {
    if constexpr (detail::has_state_names<Model>::value)
      return model_.state_names();
    else
      return Dynamics::state_names();
  }
  std::vector<std::string> control_names() const override {
    if constexpr (detail::has_control_names<Model>::value)
      return model_.control_names();
    else
      return Dynamics::control_names();
  }
  std::string default_manifold() const override {
    if constexpr (detail::has_default_manifold<Model>::value)
      return model_.default_manifold();
    else
      return Dynamics::default_manifold();
  }
  bool time_varying() const override {
    if constexpr (detail::has_time_varying<Model>::value)
      return model_.time_varying();
    else
      return false;
  }
  bool time_differentiable() const override {
    if constexpr (detail::has_time_differentiable<Model>::value)
      return model_.time_differentiable();
    else
      return false;
  }
  void evaluate(double t, const double* x, const double* u, double* xi,
                DynamicsData*) const override {
    model_(t, x, u, xi);
  }
  void evaluate(double t, const Jet1* x, const Jet1* u, Jet1* xi, DynamicsData*) const override {
    model_(t, x, u, xi);
  }
  void evaluate(double t, const Jet2* x, const Jet2* u, Jet2* xi, DynamicsData*) const override {
    model_(t, x, u, xi);
  }
  void evaluate(double t, const Taped* x, const Taped* u, Taped* xi, DynamicsData*) const override {
    model_(t, x, u, xi);
  }
  const Model& model() const { return model_; }

 private:
  Model model_;
};

}  // namespace galileo
