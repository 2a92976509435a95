#pragma once

#include <memory>
#include <vector>

#include "galileo/core/export.hpp"
#include "galileo/core/manifold.hpp"

namespace galileo {

/// M_1 x ... x M_k: points and tangent vectors are the concatenations of the factors'
/// (e.g. R^6 x SE(3) x R^12 for a quadruped's centroidal state); every operation acts blockwise
/// and Jacobians are block diagonal. Built from a list in the problem file.
class GALILEO_API ProductManifold final : public Manifold {
 public:
  explicit ProductManifold(std::vector<std::shared_ptr<const Manifold>> factors);

  const std::vector<std::shared_ptr<const Manifold>>& factors() const { return factors_; }

  std::string name() const override;
  int nx() const override { return nx_; }
  int ndx() const override { return ndx_; }
  void identity(double* x) const override;
  void plus(const double* x, const double* dx, double* out, double* J_out_x,
            double* J_out_dx) const override;
  void minus(const double* y, const double* x, double* out, double* J_out_y,
             double* J_out_x) const override;
  void exp(const double* dx, double* out, double* J_out_dx) const override;
  void log(const double* x, double* out, double* J_out_x) const override;
  bool is_group() const override;
  void compose(const double* a, const double* b, double* out, double* J_out_a,
               double* J_out_b) const override;
  void inverse(const double* x, double* out, double* J_out_x) const override;
  void right_jacobian(const double* dx, double* J) const override;
  void right_jacobian_inverse(const double* dx, double* J) const override;
  void plus(const double* x0, const Jet1* dx, Jet1* out) const override;
  void plus(const double* x0, const Jet2* dx, Jet2* out) const override;
  void minus(const Jet1* y, const double* x0, Jet1* out) const override;
  void minus(const Jet2* y, const double* x0, Jet2* out) const override;
  void plus(const double* x0, const Taped* dx, Taped* out) const override;
  void minus(const Taped* y, const double* x0, Taped* out) const override;
  void tangent_rate(const double* x0, const double* dx, const double* xi,
                    double* out) const override;
  void tangent_rate(const double* x0, const Jet1* dx, const Jet1* xi, Jet1* out) const override;
  void tangent_rate(const double* x0, const Jet2* dx, const Jet2* xi, Jet2* out) const override;
  void tangent_rate(const double* x0, const Taped* dx, const Taped* xi, Taped* out) const override;
  void ambient_velocity(const double* x, const double* xi, double* xdot) const override;
  void ambient_velocity(const Jet1* x, const Jet1* xi, Jet1* xdot) const override;
  void ambient_velocity(const Jet2* x, const Jet2* xi, Jet2* xdot) const override;
  void ambient_velocity(const Taped* x, const Taped* xi, Taped* xdot) const override;
  int num_ambient_constraints() const override { return nc_; }
  void ambient_constraints(const double* x, double* c) const override;
  void ambient_constraints(const Jet1* x, Jet1* c) const override;
  void ambient_constraints(const Jet2* x, Jet2* c) const override;
  void ambient_constraints(const Taped* x, Taped* c) const override;
  void ambient_normals_times(const double* x, const double* mu, double* out) const override;
  void ambient_normals_times(const Jet1* x, const Jet1* mu, Jet1* out) const override;
  void ambient_normals_times(const Jet2* x, const Jet2* mu, Jet2* out) const override;
  void ambient_normals_times(const Taped* x, const Taped* mu, Taped* out) const override;
  int euclidean_coordinate(int i) const override;
  using Manifold::minus;
  using Manifold::plus;

 private:
  // Applies f(factor, ambient offset, tangent offset, constraint offset) to each factor.
  template <class F>
  void each(const F& f) const;
  // Block-diagonal Jacobian assembly: f(factor, ambient offset, tangent offset, block) fills
  // each factor's ndx_k x ndx_k block of the ndx x ndx matrix J (nothing when J is nullptr).
  template <class F>
  void block_diagonal(double* J, const F& f) const;
  template <class T>
  void plus_t(const double* x0, const T* dx, T* out) const;
  template <class T>
  void minus_t(const T* y, const double* x0, T* out) const;
  template <class T>
  void rate_t(const double* x0, const T* dx, const T* xi, T* out) const;
  template <class T>
  void ambient_velocity_t(const T* x, const T* xi, T* xdot) const;
  template <class T>
  void ambient_constraints_t(const T* x, T* c) const;
  template <class T>
  void normals_times_t(const T* x, const T* mu, T* out) const;

  std::vector<std::shared_ptr<const Manifold>> factors_;
  std::vector<int> ax_, at_, ac_;  // offsets: ambient, tangent, constraints
  int nx_ = 0, ndx_ = 0, nc_ = 0;
};

}  // namespace galileo
